"""The FMI standard's Reference FMUs run in `legsim run` as in fmpy.

They are at ../shared/tools/reference-fmus/{fmi2,fmi3} from the repository root (built from
modelica/Reference-FMUs, see the README there); where the folder is absent (outside CI) every
test here skips and says why. Each run uses the FMU's own DefaultExperiment (step and stop time)
in both tools (its stepSize passed to both explicitly, since fmpy doubles a step that makes
more than 1000 rows; where the FMU gives none, neither tool is given one: both pick fmpy's
default, 0.002 s for Resource's 1 s; for FMI 3.0 fmpy 0.3.32 takes the whole run as one step
then, so both are given that 0.002 s), and every output must be equal to fmpy's: exactly, or to 1e-12 of the signal's
range (printing and parsing a double in decimal).

Stair asks to end the simulation at t = 9 s (FMI 2.0: fmi2Discard from fmi2DoStep, then
fmi2Terminated true; FMI 3.0: terminateSimulation). fmpy then records one more row, at
fmi2LastSuccessfulTime (FMI 2.0) or the step's end (FMI 3.0), and stops; `legsim run` must do
the same, exit 0 and say which instance ended the run and when.

Each runs the same inside an SSP system (an unpacked directory and an .ssp archive) as alone.

Not here yet (issue 29): Feedthrough (types other than Float64, Int32, Boolean, String),
StateSpace (arrays) and Clocks.
"""

import csv
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
REFERENCE = ROOT.parent / "shared" / "tools" / "reference-fmus"
RUNS = [("fmi2", m) for m in ["BouncingBall", "Dahlquist", "VanDerPol", "Stair", "Resource"]] + [
    ("fmi3", m) for m in ["BouncingBall", "Dahlquist", "VanDerPol", "Stair", "Resource"]
]
TOLERANCE = 1e-12


def reference_fmu(version, model):
    path = REFERENCE / version / f"{model}.fmu"
    if not path.is_file():
        reason = (f"Reference FMU not found at {path} (../shared/tools/reference-fmus from the "
                  "repository root, present in CI): skipped")
        print(reason)
        pytest.skip(reason)
    return path


def read_legsim_csv(path):
    """column -> values, the instance prefix (`Model.`) dropped from each column name."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = [name.split(".", 1)[-1] for name in rows[0]]
    values = np.array([[float(x) for x in row] for row in rows[1:]])
    return {name: values[:, i] for i, name in enumerate(header)}


@pytest.mark.parametrize("version,model", RUNS, ids=[f"{v}-{m}" for v, m in RUNS])
def test_equal_to_fmpy(legsim, tmp_path, version, model):
    fmpy = pytest.importorskip("fmpy")
    fmu = reference_fmu(version, model)
    out = tmp_path / f"{model}.csv"
    experiment = fmpy.read_model_description(str(fmu)).defaultExperiment
    step = float(experiment.stepSize) if experiment and experiment.stepSize else None
    if step is None and version == "fmi3":
        step = fmpy.util.auto_interval(float(experiment.stopTime) - float(experiment.startTime))
    given = ["--step", str(step)] if step else []
    run = subprocess.run([str(legsim), "run", str(fmu), "--out", str(out), *given],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    ours = read_legsim_csv(out)
    theirs = fmpy.simulate_fmu(str(fmu), output_interval=step)  # None: fmpy's own default
    assert len(ours["time"]) == len(theirs), (len(ours["time"]), len(theirs))
    # An FMI 3.0 <Alias> (BouncingBall's h_ft) is the variable it aliases: fmpy records it as a
    # column of its own, legsim records the variable once.
    aliases = {v.name: v.alias.name for v in fmpy.read_model_description(str(fmu)).modelVariables
               if isinstance(getattr(v, "alias", None), fmpy.model_description.ModelVariable)}
    for name in theirs.dtype.names:
        a, b = ours[aliases.get(name, name)], theirs[name].astype(float)
        scale = max(1.0, float(np.max(np.abs(b))))
        worst = float(np.max(np.abs(a - b))) / scale
        assert worst <= TOLERANCE, f"{model} {name}: largest difference {worst:.3e}"
    if model == "Stair":
        assert "instance 'Stair' ended the simulation at t = 9 s" in run.stderr, run.stderr
        assert ours["time"][-1] == 9.0


SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    version="1.0" name="reference">
  <ssd:System name="reference">
    <ssd:Elements>
      <ssd:Component name="{model}" source="resources/{model}.fmu"
          type="application/x-fmu-sharedlibrary"/>
    </ssd:Elements>
  </ssd:System>
  <ssd:DefaultExperiment startTime="{start}" stopTime="{stop}"/>
</ssd:SystemStructureDescription>
"""


@pytest.mark.parametrize("version,model", RUNS, ids=[f"{v}-{m}" for v, m in RUNS])
def test_inside_an_ssp_as_alone(legsim, tmp_path, version, model):
    """Each Reference FMU as the one component of an SSP system (an unpacked SSP directory and
    the same as an .ssp archive), its DefaultExperiment the FMU's: the results equal, byte for
    byte, those of the FMU run alone (which test_equal_to_fmpy holds equal to fmpy's)."""
    import shutil
    import zipfile

    fmpy = pytest.importorskip("fmpy")
    fmu = reference_fmu(version, model)
    experiment = fmpy.read_model_description(str(fmu)).defaultExperiment
    start = float(experiment.startTime) if experiment and experiment.startTime else 0.0
    stop = float(experiment.stopTime)
    step = float(experiment.stepSize) if experiment and experiment.stepSize else None
    if step is None:
        step = float(fmpy.util.auto_interval(stop - start))
    system = tmp_path / "system"
    (system / "resources").mkdir(parents=True)
    shutil.copy(fmu, system / "resources" / f"{model}.fmu")
    (system / "SystemStructure.ssd").write_text(SSD.format(model=model, start=start, stop=stop))
    archive = tmp_path / "system.ssp"
    with zipfile.ZipFile(archive, "w") as z:
        for path in system.rglob("*"):
            z.write(path, path.relative_to(system))

    def run(target, name):
        out = tmp_path / f"{name}.csv"
        r = subprocess.run([str(legsim), "run", str(target), "--step", repr(step),
                            "--out", str(out)], capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        return out.read_bytes(), r.stderr

    alone, _ = run(fmu, "alone")
    for target, name in [(system, "directory"), (archive, "archive")]:
        inside, said = run(target, name)
        assert inside == alone, f"{model} in an SSP {name} differs from the FMU alone"
        if model == "Stair":
            assert "instance 'Stair' ended the simulation at t = 9 s" in said, said
