"""The OpenSim export and import, checked with OpenSim itself (the `opensim` wheel, pinned in
tests/requirements.txt).

A `legsim run` of the treadmill with the prescribed limb (set A, 10 strides, the demo's
protocol; the whole body of the default system: test_opensim_whole_body.py) writes its OpenSim
files (`--opensim`); then:
- the model loads and initialises, with the plant's mass and coordinates;
- playing the motion through the model puts the contact markers where the plant's own outputs
  say the foot was (`foot_clearance` = the lower of heel and toe, `foot_angle` = the sole's
  angle), to 1e-9 m and 1e-9 rad: the same kinematics evaluated twice, the only differences the
  motion file's 11 significant digits;
- OpenSim's InverseDynamicsTool on the motion and the ground reaction gives back the ankle
  torque the plant applied (see test_inverse_dynamics_gives_back_the_ankle_torque for the
  tolerance).
"""

import csv
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest
from conftest import prescribed_limb_args

osim = pytest.importorskip("opensim")

STRIDE = 1.3


@pytest.fixture(scope="module")
def exported(legsim, treadmill_ssp, tmp_path_factory, read_results):
    out = tmp_path_factory.mktemp("opensim")
    csv_path = out / "A.csv"
    subprocess.run(
        [str(legsim), "run", str(treadmill_ssp), "--parameter-set", "A_tuned",
         "--stop-time", repr(10 * STRIDE), "--step", "0.001",
         "--param", f"controller.stride_period={STRIDE}", "--param", f"plant.stride_period={STRIDE}",
         "--param", "plant.belt_speed=0.7", "--param", "plant.body_mass=68",
         "--param", "plant.body_height=1.7", *prescribed_limb_args(),
         "--out", str(csv_path), "--opensim", str(out)],
        check=True, capture_output=True)
    return out, read_results(csv_path)


def coordinates_at(model, state, table, row):
    labels = list(table.getColumnLabels())
    values = table.getRowAtIndex(row)
    for j, label in enumerate(labels):
        c = model.getCoordinateSet().get(label)
        rotational = c.getMotionType() == osim.Coordinate.Rotational
        c.setValue(state, np.radians(values[j]) if rotational else values[j], False)
    model.realizePosition(state)


def test_the_model_loads_and_initialises(exported):
    out, _ = exported
    model = osim.Model(str(out / "A.osim"))
    state = model.initSystem()
    names = [model.getCoordinateSet().get(i).getName() for i in range(model.getNumCoordinates())]
    assert names == ["pelvis_tilt", "pelvis_tx", "pelvis_ty", "socket_compression_r",
                     "hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
    assert model.getTotalMass(state) == pytest.approx(68.0, abs=1e-9)
    assert {model.getMarkerSet().get(i).getName() for i in range(model.getMarkerSet().getSize())} \
        == {"heel_contact_r", "toe_contact_r"}


def test_the_motion_puts_the_foot_where_the_plant_had_it(exported):
    out, results = exported
    model = osim.Model(str(out / "A.osim"))
    state = model.initSystem()
    motion = osim.TimeSeriesTable(str(out / "A_motion.mot"))
    assert motion.getTableMetaDataAsString("inDegrees") == "yes"
    heel = model.getMarkerSet().get("heel_contact_r")
    toe = model.getMarkerSet().get("toe_contact_r")
    clearance, angle = results["plant.foot_clearance"], results["plant.foot_angle"]
    worst_height, worst_angle = 0.0, 0.0
    for row in range(0, motion.getNumRows(), 20):
        coordinates_at(model, state, motion, row)
        h, t = heel.getLocationInGround(state), toe.getLocationInGround(state)
        worst_height = max(worst_height, abs(min(h.get(1), t.get(1)) - clearance[row]))
        sole = np.arctan2(t.get(1) - h.get(1), t.get(0) - h.get(0))
        worst_angle = max(worst_angle, abs(sole - angle[row]))
    assert worst_height < 1e-9, worst_height
    assert worst_angle < 1e-9, worst_angle


def test_inverse_dynamics_gives_back_the_ankle_torque(exported):
    """ID's ankle moment (dorsiflexion positive) against the plant's torque on the foot:
    -(applied_torque + stop_torque), less the drive's reflected rotor inertia times the ankle's
    acceleration, which the model leaves out (0.05 kg m^2, the plant's default). Over strides
    6-8: measured RMS 0.19 N.m against a peak of 69 N.m, 99th percentile 0.54 N.m, largest 3.5
    N.m at a heel strike, where the tool's spline accelerations smooth the contact impact. The
    limits (RMS 0.5 N.m, 99th percentile 1.5 N.m) leave a factor of about 2.5 on those; without
    the rotor term the RMS error is several times larger, so the test tells the two apart."""
    out, results = exported
    tool = osim.InverseDynamicsTool()
    tool.setModelFileName(str(out / "A.osim"))
    tool.setCoordinatesFileName(str(out / "A_motion.mot"))
    tool.setExternalLoadsFileName(str(out / "A_grf.xml"))
    tool.setLowpassCutoffFrequency(-1.0)
    tool.setStartTime(6 * STRIDE)
    tool.setEndTime(8 * STRIDE)
    tool.setResultsDir(str(out))
    tool.setOutputGenForceFileName("A_id.sto")
    assert tool.run()
    id_table = osim.TimeSeriesTable(str(out / "A_id.sto"))
    t_id = np.array(id_table.getIndependentColumn())
    moment = id_table.getDependentColumn("ankle_angle_r_moment").to_numpy()
    t = results["time"]
    acceleration = np.gradient(results["plant.ankle_velocity"], t)
    on_foot = -(results["plant.applied_torque"] + results["plant.stop_torque"])
    expected = np.interp(t_id, t, on_foot - 0.05 * acceleration)
    error = moment - expected
    rms = float(np.sqrt(np.mean(error ** 2)))
    print(f"inverse dynamics: RMS {rms:.3f} N.m against the applied torque")
    assert np.max(np.abs(expected)) > 40.0
    assert rms < 0.5, rms
    assert np.percentile(np.abs(error), 99) < 1.5
    without_rotor = moment - np.interp(t_id, t, on_foot)
    assert np.sqrt(np.mean(without_rotor ** 2)) > 2 * rms


def test_an_opensim_storage_round_trips_through_estimate_as_the_csv_does(legsim, tmp_path):
    """A known stride (Winter's ankle angle and moment, the estimator's own reference data) is
    written once as the generic CSV and once by OpenSim's STOFileAdapter as inverse-kinematics
    and inverse-dynamics results: three strides in time, the angle in degrees (inDegrees=yes),
    the moment as OpenSim's generalized force (dorsiflexion positive, so minus the contract's
    plantarflexor-positive torque), cut at --events. Both give the same estimate."""
    period = 1.2
    with open(pathlib.Path(__file__).resolve().parents[2] / "data"
              / "winter2009_reference_every3.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    n = len(rows) - 1  # the last row is the next heel strike, the first again
    fraction = np.arange(n) / n
    angle = np.radians([float(r["ankle_deg"]) for r in rows[:n]])
    # Winter's moment on the foot, plantarflexor negative: the contract's torque is minus it.
    torque = -np.array([float(r["ankle_moment_on_foot_Nm"]) for r in rows[:n]])
    generic = tmp_path / "stride.csv"
    with open(generic, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["gait_fraction", "angle", "torque"])
        w.writerows(zip(fraction, angle, torque))

    table = osim.TimeSeriesTable()
    table.setColumnLabels(osim.StdVectorString(["ankle_angle_r", "ankle_angle_r_moment"]))
    for stride in range(3):
        for k in range(n):
            table.appendRow((stride + fraction[k]) * period,
                            osim.RowVector([float(np.degrees(angle[k])), float(-torque[k])]))
    table.appendRow(3 * period, osim.RowVector([float(np.degrees(angle[0])), float(-torque[0])]))
    table.addTableMetaDataString("inDegrees", "yes")
    sto = tmp_path / "inverse_dynamics.sto"
    osim.STOFileAdapter.write(table, str(sto))

    def estimate(*args):
        out = tmp_path / f"{args[1].replace('.', '_')}.json"
        subprocess.run([str(legsim), "estimate", *args, "--set", "B", "--no-plot",
                        "--out", str(out)], check=True, capture_output=True)
        return json.loads(out.read_text())

    from_csv = estimate("--data", str(generic), "--stride-period", repr(period))
    events = ",".join(repr(s * period) for s in range(4))
    from_sto = estimate("--data", str(sto), "--events", events)
    assert from_sto["status"] == from_csv["status"]
    assert from_sto["n_samples"] == from_csv["n_samples"]
    # The angle goes to degrees and back (a change in the last bits), and the stance
    # polynomials' coefficients are ill-conditioned (that rounding moves the 4th-order damping
    # coefficients by up to 2e-6 relative): the fit agrees to 1e-6, the coefficients to 1e-4.
    for key in ("cost", "rmse", "r2", "theta_eq"):
        assert np.allclose(from_sto[key], from_csv[key], rtol=1e-6, atol=1e-9), key
    for key in ("k", "d"):
        assert np.allclose(from_sto[key], from_csv[key], rtol=1e-4, atol=1e-6), key
