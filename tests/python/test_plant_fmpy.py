"""ProsthesisPlant.fmu in fmpy: validation, the contract's variables, and the plant alone under
a recorded torque (zero, and a PD law on Winter's ankle angle) for a few strides."""

import csv
import re
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import DATA

STEP = 1e-3
PERIOD = 1.3
STRIDES = 3  # the run is 3 * 1.3 s; a 4th heel strike may fall on its last sample


def test_validates_cleanly(plant_fmu):
    problems = validate_fmu(str(plant_fmu))
    assert problems == [], problems


def test_model_description_matches_contract(plant_fmu):
    md = read_model_description(str(plant_fmu))
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None
    assert md.coSimulation.modelIdentifier == "ProsthesisPlant"
    by_name = {v.name: v for v in md.modelVariables}
    contract = [
        ("ankle_torque", "input", "N.m"),
        ("ankle_angle", "output", "rad"), ("ankle_velocity", "output", "rad/s"),
        ("heel_force", "output", "N"), ("toe_force", "output", "N"),
        ("grf_x", "output", "N"), ("grf_y", "output", "N"),
        ("ankle_power", "output", "W"), ("applied_torque", "output", "N.m"),
        ("foot_clearance", "output", "m"), ("gait_phase", "output", None),
        ("belt_speed", "parameter", "m/s"), ("body_mass", "parameter", "kg"),
        ("body_height", "parameter", "m"), ("stride_period", "parameter", "s"),
        ("limb_length_offset", "parameter", "m"),
    ]
    for name, causality, unit in contract:
        v = by_name[name]
        assert v.causality == causality, name
        assert v.unit == unit, name
        assert v.type == "Real", name
    starts = {n: float(by_name[n].start) for n in
              ["belt_speed", "body_mass", "body_height", "stride_period", "limb_length_offset"]}
    assert starts == {"belt_speed": 0.7, "body_mass": 68.0, "body_height": 1.7,
                      "stride_period": 1.3, "limb_length_offset": 0.0}
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    assert inputs == ["ankle_torque"]
    # No output depends directly on the input: the loop has no algebraic part on the plant side.
    for o in md.outputs:
        assert o.dependencies is not None, f"{o.variable.name}: no dependencies attribute"
        assert [d.name for d in o.dependencies] == [], o.variable.name


def winter_torque(t):
    """A torque from a PD law on Winter's ankle angle (periodic over PERIOD): what an impedance
    controller roughly commands, recorded in advance."""
    w = np.genfromtxt(DATA / "winter2009_reference_every3.csv", delimiter=",", names=True)
    frac = w["stride_percent"] / 100.0
    ang = np.radians(w["ankle_deg"])
    s = (t / PERIOD) % 1.0
    xp = np.concatenate([frac - 1.0, frac, frac + 1.0])
    theta = np.interp(s, xp, np.concatenate([ang, ang, ang]))
    theta_dot = np.gradient(theta, STEP)
    return np.clip(150.0 * (theta + 0.1) + 2.0 * theta_dot, -100.0, 100.0)


@pytest.mark.parametrize("law", ["zero", "pd_winter"])
def test_plant_alone_with_recorded_torque(plant_fmu, law):
    t = np.arange(int(round(PERIOD * STRIDES / STEP)) + 1) * STEP
    tau = np.zeros_like(t) if law == "zero" else winter_torque(t)
    signals = np.array(list(zip(t, tau)), dtype=[("time", "f8"), ("ankle_torque", "f8")])
    out = ["ankle_angle", "ankle_velocity", "heel_force", "toe_force", "grf_x", "grf_y",
           "ankle_power", "applied_torque", "foot_clearance", "gait_phase"]
    res = simulate_fmu(str(plant_fmu), stop_time=float(t[-1]), step_size=STEP,
                       output_interval=STEP, input=signals, output=out)
    assert len(res) >= len(t) - 1
    for name in out:
        assert np.all(np.isfinite(res[name])), name
    # Normal contact forces push, never pull.
    for name in ["heel_force", "toe_force", "grf_y"]:
        assert res[name].min() >= -1e-9, (name, res[name].min())
    # Body weight is carried in stance: peak vertical force at least m g; a floppy ankle
    # (zero torque) slaps the foot down, so the bound is loose there.
    upper = 12.0 if law == "zero" else 3.0
    assert 0.5 * 68 * 9.81 < res["grf_y"].max() < upper * 68 * 9.81
    if law == "zero":
        return  # a foot without ankle torque has no stable stance to count
    # Stance/swing alternate once per stride: contact intervals (gaps under 0.15 s, contact
    # bounces and the heel-to-toe transition, merged) start once per stride, near its start.
    loaded = res["grf_y"] > 20.0
    edges = np.diff(loaded.astype(int))
    on = list(res["time"][1:][edges == 1])
    off = list(res["time"][1:][edges == -1])
    stance_starts = [on[0]] + [b for a, b in zip(off, on[1:]) if b - a >= 0.15]
    assert len(stance_starts) == STRIDES + (1 if on[-1] > STRIDES * PERIOD - 0.1 else 0), on
    for k, start in enumerate(stance_starts):
        assert abs(start - k * PERIOD) < 0.1, (k, start)
    for k in range(STRIDES):
        stride = (res["time"] >= k * PERIOD) & (res["time"] < (k + 1) * PERIOD)
        swing = np.mean(~loaded[stride])
        assert 0.2 < swing < 0.6, (k, swing)
        # The foot is lifted in swing.
        assert res["foot_clearance"][stride].max() > 0.005
    # The prescribed gait's phase runs 0..1 once per stride.
    assert res["gait_phase"].min() >= 0.0 and res["gait_phase"].max() <= 1.0
    # Power convention: ankle_power = -applied_torque * ankle_velocity.
    assert np.allclose(res["ankle_power"], -res["applied_torque"] * res["ankle_velocity"],
                       rtol=1e-9, atol=1e-9)
    if law != "zero":
        assert np.ptp(res["applied_torque"]) > 10.0


def test_a_fall_ends_the_run_in_fmpy_and_legsim_alike(legsim, plant_fmu, tmp_path):
    """The neuromuscular subject (subject = 2) with no ankle torque does not walk for long: the
    plant then asks to end the simulation (fmi2Discard, fmi2Terminated true, its outputs at the
    step's end) and both masters stop there, rows and values equal."""
    stop = 10.0
    out = ["hip_x", "trunk_pitch", "grf_y", "intact_grf_y"]
    theirs = simulate_fmu(str(plant_fmu), stop_time=stop, step_size=STEP, output_interval=STEP,
                          start_values={"subject": 2}, output=out)
    end = float(theirs["time"][-1])
    assert 0.5 < end < stop - 1.0, end
    csv_path = tmp_path / "fall.csv"
    run = subprocess.run([str(legsim), "run", str(plant_fmu), "--param", "subject=2",
                          "--stop-time", str(stop), "--step", str(STEP), "--out", str(csv_path)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    said = re.search(r"instance '\w+' ended the simulation at t = ([0-9.e+-]+) s", run.stderr)
    assert said and abs(float(said.group(1)) - end) < 1e-9, run.stderr
    with open(csv_path, newline="") as f:
        rows = list(csv.reader(f))
    header = [name.split(".", 1)[-1] for name in rows[0]]
    ours = np.array([[float(x) for x in row] for row in rows[1:]])
    assert len(ours) == len(theirs)
    # The communication points differ in their last bits (fmpy adds the step to its time,
    # legsim multiplies it by the step count), and the walk carries that along: measured 1.7e-10
    # of the range at most (hip_x).
    for name in ["time", *out]:
        a, b = ours[:, header.index(name)], theirs[name]
        assert np.max(np.abs(a - b)) <= 1e-8 * max(1.0, np.max(np.abs(b))), name
