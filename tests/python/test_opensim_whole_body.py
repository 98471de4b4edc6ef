"""The whole body's OpenSim export (`subject = 2`), checked with OpenSim itself.

A `legsim run` of the treadmill with the neuromuscular amputee (set A, the subject's gains
adapted to it, subject/gains/adapted/A.json; the demo's body substep and heel noise; A's
synchronised stride) writes its OpenSim files (`--opensim`); then:
- the model loads, weighs the body, and has the trunk, both legs and both feet's contact points;
- playing the motion puts the prosthetic foot's contact points where the plant's own outputs say
  the foot was (`foot_clearance`, `foot_angle`), to 1e-9;
- OpenSim's InverseDynamicsTool on the motion and the ground reaction of both feet gives back
  the torques the plant applied on every joint (the prosthesis's ankle and knee, the residual
  hip, the intact hip, knee and ankle) and leaves the pelvis's residual forces small: the
  masses, mass centres, inertias, lengths and contact points of the model are the body's.
"""

import json
import pathlib
import subprocess

import numpy as np
import pytest

osim = pytest.importorskip("opensim")

REPO = pathlib.Path(__file__).resolve().parents[2]
STOP = 12.0
# A's synchronised stride (the mean of its warm-up strides, as `legsim demo` measures it).
STRIDE = 1.7256666666666665
BODY_WEIGHT = 68.0 * 9.81


@pytest.fixture(scope="module")
def exported(legsim, treadmill_ssp, tmp_path_factory, read_results):
    out = tmp_path_factory.mktemp("opensim_body")
    csv_path = out / "A.csv"
    gains = json.loads((REPO / "subject" / "gains" / "adapted" / "A.json").read_text())["gains"]
    params = {
        "plant.subject": 2, "plant.max_substep": 0.00025, "plant.variability": 1,
        "controller.stride_period": STRIDE, "plant.stride_period": 1.58,
        "plant.belt_speed": 0.7, "plant.body_mass": 68, "plant.body_height": 1.7,
        **{f"plant.gain_{name}": value for name, value in gains.items()},
    }
    args = [str(legsim), "run", str(treadmill_ssp), "--parameter-set", "A_tuned",
            "--stop-time", repr(STOP), "--step", "0.001",
            "--out", str(csv_path), "--opensim", str(out)]
    for name, value in params.items():
        args += ["--param", f"{name}={value!r}"]
    subprocess.run(args, check=True, capture_output=True)
    return out, read_results(csv_path)


def test_the_model_is_the_whole_body(exported):
    out, _ = exported
    model = osim.Model(str(out / "A.osim"))
    state = model.initSystem()
    names = [model.getCoordinateSet().get(i).getName() for i in range(model.getNumCoordinates())]
    assert names == ["pelvis_tilt", "pelvis_tx", "pelvis_ty",
                     "hip_flexion_r", "knee_angle_r", "ankle_angle_r",
                     "hip_flexion_l", "knee_angle_l", "ankle_angle_l"]
    assert model.getTotalMass(state) == pytest.approx(68.0, abs=1e-9)
    assert model.getBodySet().getSize() == 7
    assert {model.getMarkerSet().get(i).getName() for i in range(model.getMarkerSet().getSize())} \
        == {"heel_contact_r", "toe_contact_r", "heel_contact_l", "ball_contact_l"}


def test_the_motion_puts_the_prosthetic_foot_where_the_plant_had_it(exported):
    out, results = exported
    model = osim.Model(str(out / "A.osim"))
    state = model.initSystem()
    motion = osim.TimeSeriesTable(str(out / "A_motion.mot"))
    labels = list(motion.getColumnLabels())
    heel = model.getMarkerSet().get("heel_contact_r")
    toe = model.getMarkerSet().get("toe_contact_r")
    clearance, angle = results["plant.foot_clearance"], results["plant.foot_angle"]
    worst_height, worst_angle = 0.0, 0.0
    for row in range(0, motion.getNumRows(), 20):
        values = motion.getRowAtIndex(row)
        for j, label in enumerate(labels):
            c = model.getCoordinateSet().get(label)
            rotational = c.getMotionType() == osim.Coordinate.Rotational
            c.setValue(state, np.radians(values[j]) if rotational else values[j], False)
        model.realizePosition(state)
        h, t = heel.getLocationInGround(state), toe.getLocationInGround(state)
        worst_height = max(worst_height, abs(min(h.get(1), t.get(1)) - clearance[row]))
        sole = np.arctan2(t.get(1) - h.get(1), t.get(0) - h.get(0))
        worst_angle = max(worst_angle, abs(sole - angle[row]))
    assert worst_height < 1e-9, worst_height
    assert worst_angle < 1e-9, worst_angle


# Measured on this run over 4-11 s (RMS N.m, largest applied N.m): prosthetic ankle 0.55 / 91,
# knee 1.40 / 67, residual hip 2.77 / 101; intact hip 5.59 / 111, knee 2.94 / 194, ankle 0.48 /
# 69; pelvis residuals 6.6 N.m (tilt), 7.0 N, 3.9 N (tx, ty) against a body weight of 667 N.
# Their sources, measured: the plant's contact outputs are the forces its last body substep
# applied, a substep (0.25 ms) before the pose they are recorded with (advancing them by a
# quarter sample halves the vertical residual, 3.9 to 1.8 N), and the belt friction's
# substep-rate content, which 1 ms samples cannot carry; both grow up the chain, as each joint
# carries the segments below it. The limits leave a factor of about 2 on the RMS; a model off by
# a segment's mass fails them (measured: 1 kg more on the intact foot moves the intact hip's
# moment by 15.5 N.m RMS and biases the pelvis's vertical residual by 9.9 N).
LIMITS = {
    # generalized force: its RMS error's limit (N.m)
    "ankle_angle_r_moment": 1.2,
    "knee_angle_r_moment": 3.0,
    "hip_flexion_r_moment": 6.0,
    "hip_flexion_l_moment": 11.0,
    "knee_angle_l_moment": 6.0,
    "ankle_angle_l_moment": 1.0,
}


@pytest.fixture(scope="module")
def inverse_dynamics(exported):
    out, results = exported
    end = min(11.0, results["time"][-1] - 0.5)
    tool = osim.InverseDynamicsTool()
    tool.setModelFileName(str(out / "A.osim"))
    tool.setCoordinatesFileName(str(out / "A_motion.mot"))
    tool.setExternalLoadsFileName(str(out / "A_grf.xml"))
    tool.setLowpassCutoffFrequency(-1.0)
    tool.setStartTime(4.0)
    tool.setEndTime(end)
    tool.setResultsDir(str(out))
    tool.setOutputGenForceFileName("A_id.sto")
    assert tool.run()
    table = osim.TimeSeriesTable(str(out / "A_id.sto"))
    return np.array(table.getIndependentColumn()), table


def test_inverse_dynamics_gives_back_every_joint_torque(exported, inverse_dynamics):
    """ID's generalized forces (each positive in its coordinate's direction) against the plant's
    torques on the same coordinates: the prosthetic ankle's -(applied_torque + stop_torque)
    less the drive's reflected rotor inertia (0.05 kg m^2) times the ankle's acceleration, which
    the model leaves out; the knee's controller torque less its stops' (extension positive);
    hip_torque; the intact joints' torques (the ankle's plantarflexor positive, so negated)."""
    _, r = exported
    t_id, table = inverse_dynamics
    t = r["time"]
    ankle_acceleration = np.gradient(r["plant.ankle_velocity"], t)
    expected = {
        "ankle_angle_r_moment": -(r["plant.applied_torque"] + r["plant.stop_torque"])
        - 0.05 * ankle_acceleration,
        "knee_angle_r_moment": r["plant.knee_torque"] - r["plant.knee_stop_torque"],
        "hip_flexion_r_moment": r["plant.hip_torque"],
        "hip_flexion_l_moment": r["plant.intact_hip_torque"],
        "knee_angle_l_moment": r["plant.intact_knee_torque"],
        "ankle_angle_l_moment": -r["plant.intact_ankle_torque"],
    }
    for name, torque in expected.items():
        want = np.interp(t_id, t, torque)
        error = table.getDependentColumn(name).to_numpy() - want
        rms = float(np.sqrt(np.mean(error ** 2)))
        print(f"{name}: RMS {rms:.3f} N.m, largest torque {np.max(np.abs(want)):.1f} N.m")
        assert np.max(np.abs(want)) > 40.0, name
        assert rms < LIMITS[name], (name, rms)
    # The rotor term is told apart on the prosthetic ankle.
    moment = table.getDependentColumn("ankle_angle_r_moment").to_numpy()
    on_foot = -(r["plant.applied_torque"] + r["plant.stop_torque"])
    without_rotor = moment - np.interp(t_id, t, on_foot)
    with_rotor = moment - np.interp(t_id, t, expected["ankle_angle_r_moment"])
    assert np.sqrt(np.mean(without_rotor ** 2)) > 2 * np.sqrt(np.mean(with_rotor ** 2))


def test_the_pelvis_residuals_are_small(inverse_dynamics):
    """With every segment's mass and both feet's ground reactions right, nothing is left for the
    pelvis's residual actuators but the sampling errors above: under 2 % of body weight (N and,
    with a 1 m arm, N.m) in RMS, and no bias (a wrong mass or mass centre is a bias)."""
    _, table = inverse_dynamics
    for name in ("pelvis_tilt_moment", "pelvis_tx_force", "pelvis_ty_force"):
        residual = table.getDependentColumn(name).to_numpy()
        rms = float(np.sqrt(np.mean(residual ** 2)))
        print(f"{name}: RMS {rms:.2f}, mean {np.mean(residual):.2f}")
        assert rms < 0.02 * BODY_WEIGHT, (name, rms)
        assert abs(np.mean(residual)) < 0.002 * BODY_WEIGHT, (name, np.mean(residual))
