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

Feedthrough feeds every variable type of its FMI version through (FMI 3.0: Float32, Float64,
Int8 to UInt64, Boolean, String, Binary, Enumeration; FMI 2.0: Real, Integer, Boolean, String,
Enumeration): each output equals fmpy's at its defaults and with a value other than the default
given to every input (`--param` beside fmpy's start_values). fmpy's simulate_fmu records no
String or Binary column, so the test reads those from the FMU fmpy runs, at every row fmpy
records, and compares them as text (legsim records a Binary as lowercase hex); Int64, UInt64
and FMI 3.0 Enumeration values are compared as exact integers. StateSpace (FMI 3.0 arrays whose
sizes are structural parameters) has a column per element, `StateSpace.y[i]`, which equal
fmpy's array element by element; a structural parameter given with `--param` is refused by
name. Clocks (FMI 3.0 clocks, Scheduled Execution only) is refused by name, exit non-zero.

Each runs the same inside an SSP system (an unpacked directory and an .ssp archive) as alone,
and beside a second FMU in one system. In an SSP, two Feedthroughs with every type's output
connected to its input pass the values given to the first through the second, and two
StateSpaces pass an array element by element; a connection between mismatched types (or an
array and a scalar) is refused by name. `legsim info` shows an array's sizes.
"""

import csv
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
REFERENCE = ROOT.parent / "shared" / "tools" / "reference-fmus"
BOTH = ["BouncingBall", "Dahlquist", "VanDerPol", "Stair", "Resource", "Feedthrough"]
RUNS = [("fmi2", m) for m in BOTH] + [("fmi3", m) for m in BOTH + ["StateSpace"]]
TOLERANCE = 1e-12
TEXT_TYPES = {"String", "Binary"}
# Values other than the FMUs' defaults for every Feedthrough input: (legsim's --param text,
# fmpy's start value).
FEEDTHROUGH_INPUTS = {
    "Float32_continuous_input": ("0.1", 0.1),
    "Float32_discrete_input": ("-2.5e-3", -2.5e-3),
    "Float64_continuous_input": ("0.30000000000000004", 0.1 + 0.2),
    "Float64_discrete_input": ("-1e300", -1e300),
    "Int8_input": ("-128", -128),
    "UInt8_input": ("255", 255),
    "Int16_input": ("-32768", -32768),
    "UInt16_input": ("65535", 65535),
    "Int32_input": ("-2147483648", -2147483648),
    "UInt32_input": ("4294967295", 4294967295),
    "Int64_input": ("-9223372036854775807", -9223372036854775807),
    "UInt64_input": ("18446744073709551615", 18446744073709551615),
    "Boolean_input": ("true", True),
    "String_input": ('a, "quoted" text', 'a, "quoted" text'),
    "Binary_input": ("00ff10", "00ff10"),  # fmpy takes a Binary start value as hex too
    "Enumeration_input": ("2", 2),
}


def reference_fmu(version, model):
    path = REFERENCE / version / f"{model}.fmu"
    if not path.is_file():
        reason = (f"Reference FMU not found at {path} (../shared/tools/reference-fmus from the "
                  "repository root, present in CI): skipped")
        print(reason)
        pytest.skip(reason)
    return path


def read_legsim_csv(path, texts=()):
    """column -> values, the instance prefix (`Model.`) dropped from each column name: the
    columns named in `texts` as their cells' texts, the others as floats."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = [name.split(".", 1)[-1] for name in rows[0]]
    cells = {name: [row[i] for row in rows[1:]] for i, name in enumerate(header)}
    return {name: c if name in texts else np.array([float(x) for x in c])
            for name, c in cells.items()}


def text_outputs(description):
    """The String and Binary outputs: fmpy's simulate_fmu records neither."""
    return [v for v in description.modelVariables
            if v.causality == "output" and v.type in TEXT_TYPES]


def fmpy_run(fmpy, fmu, step, start_values, texts, monkeypatch):
    """fmpy.simulate_fmu's result, and the text outputs' values at each row it records, read
    from the FMU it runs as its recorder samples (a Binary as lowercase hex)."""
    recorded = {v.name: [] for v in texts}
    sample = fmpy.simulation.Recorder.sample

    def sample_texts(recorder, time, force=False):
        sample(recorder, time, force)
        for v in texts:
            value = getattr(recorder.fmu, "get" + v.type)([v.valueReference])[0]
            value = value.hex() if v.type == "Binary" else value
            recorded[v.name].append(value.decode() if isinstance(value, bytes) else value)

    monkeypatch.setattr(fmpy.simulation.Recorder, "sample", sample_texts)
    result = fmpy.simulate_fmu(str(fmu), output_interval=step, start_values=start_values)
    return result, recorded


def exact_integers(description, variable):
    """Whether a float cannot hold every value of the variable's type (compared as integers)."""
    fmi3 = description.fmiVersion.startswith("3.")
    return variable.type in {"Int64", "UInt64"} or (fmi3 and variable.type == "Enumeration")


def compare_with_fmpy(model, description, out, theirs, their_texts):
    """Asserts that every output fmpy records (and every text output) equals legsim's; an array
    element by element (`name[i,j]`, from 1, row-major). The largest difference per column."""
    variables = {v.name: v for v in description.modelVariables}
    ours = read_legsim_csv(out, texts=their_texts.keys())
    assert len(ours["time"]) == len(theirs), (len(ours["time"]), len(theirs))
    # An FMI 3.0 <Alias> (BouncingBall's h_ft) is the variable it aliases: fmpy records it as a
    # column of its own, legsim records the variable once.
    aliases = {v.name: v.alias.name for v in description.modelVariables
               if isinstance(getattr(v, "alias", None), fmpy_variable_type())}
    worst_of = {}
    for name in theirs.dtype.names:
        values = theirs[name]
        shape = values.shape[1:]
        for index in np.ndindex(*shape):
            column = aliases.get(name, name)
            if shape:
                column += "[" + ",".join(str(i + 1) for i in index) + "]"
            b = values[(slice(None), *index)]
            if name in variables and exact_integers(description, variables[name]):
                a = [int(x) for x in read_cells(out, column)]
                assert a == [int(x) for x in b], f"{model} {column}: {a[:3]} != {list(b[:3])}"
                worst_of[column] = 0.0
                continue
            a, b = ours[column], b.astype(float)
            scale = max(1.0, float(np.max(np.abs(b))))
            worst = float(np.max(np.abs(a - b))) / scale
            assert worst <= TOLERANCE, f"{model} {column}: largest difference {worst:.3e}"
            worst_of[column] = worst
    for name, texts in their_texts.items():
        assert ours[name] == texts, f"{model} {name}: {ours[name][:3]} != {texts[:3]}"
        worst_of[name] = 0.0
    print(model, worst_of)
    return worst_of


def fmpy_variable_type():
    import fmpy.model_description

    return fmpy.model_description.ModelVariable


def read_cells(path, column):
    """The texts of one column (`column` without the instance prefix)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    i = [name.split(".", 1)[-1] for name in rows[0]].index(column)
    return [row[i] for row in rows[1:]]


def run_step(fmpy, description, version):
    """The step both tools are given (see the module docstring)."""
    experiment = description.defaultExperiment
    step = float(experiment.stepSize) if experiment and experiment.stepSize else None
    if step is None and version == "fmi3":
        step = fmpy.util.auto_interval(float(experiment.stopTime) - float(experiment.startTime))
    return step


@pytest.mark.parametrize("version,model", RUNS, ids=[f"{v}-{m}" for v, m in RUNS])
def test_equal_to_fmpy(legsim, tmp_path, monkeypatch, version, model):
    fmpy = pytest.importorskip("fmpy")
    fmu = reference_fmu(version, model)
    out = tmp_path / f"{model}.csv"
    description = fmpy.read_model_description(str(fmu))
    step = run_step(fmpy, description, version)
    given = ["--step", str(step)] if step else []
    run = subprocess.run([str(legsim), "run", str(fmu), "--out", str(out), *given],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    theirs, texts = fmpy_run(fmpy, fmu, step, {}, text_outputs(description), monkeypatch)
    compare_with_fmpy(model, description, out, theirs, texts)
    if model == "Stair":
        assert "instance 'Stair' ended the simulation at t = 9 s" in run.stderr, run.stderr
        assert read_legsim_csv(out)["time"][-1] == 9.0
    if model == "StateSpace":
        assert run.stdout == "" and "3 columns" in run.stderr, run.stderr


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_feedthrough_with_every_input_set(legsim, tmp_path, monkeypatch, version):
    """Every Feedthrough input given a value other than its default (`--param` in legsim,
    start_values in fmpy): every output equals fmpy's, so each type's setter and getter moved
    the value through, text and hex included."""
    fmpy = pytest.importorskip("fmpy")
    fmu = reference_fmu(version, "Feedthrough")
    description = fmpy.read_model_description(str(fmu))
    declared = {v.name for v in description.modelVariables}
    inputs = {k: v for k, v in FEEDTHROUGH_INPUTS.items() if k in declared}
    assert len(inputs) == (16 if version == "fmi3" else 6), sorted(inputs)
    step = run_step(fmpy, description, version)
    out = tmp_path / "Feedthrough.csv"
    params = [a for name, (text, _) in inputs.items() for a in ("--param", f"{name}={text}")]
    given = ["--step", str(step)] if step else []
    run = subprocess.run([str(legsim), "run", str(fmu), "--out", str(out), *given, *params],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    start = {name: value for name, (_, value) in inputs.items()}
    theirs, texts = fmpy_run(fmpy, fmu, step, start, text_outputs(description), monkeypatch)
    compare_with_fmpy("Feedthrough", description, out, theirs, texts)
    # Not only equal to fmpy: the values given came through (no default passes this).
    ours = read_legsim_csv(out, texts=texts.keys())
    assert ours["String_output"][-1] == 'a, "quoted" text'
    assert ours["Int32_output"][-1] == -2147483648.0
    if version == "fmi3":
        assert ours["Binary_output"][-1] == "00ff10"
        assert read_cells(out, "UInt64_output")[-1] == "18446744073709551615"


@pytest.mark.parametrize("param,refusal", [
    ("Int8_input=128", '"128" is not a value of type Int8'),
    ("UInt16_input=-1", '"-1" is not a value of type UInt16'),
    ("Binary_input=abc", '"abc" is not a Binary value'),
    ("Boolean_input=maybe", '"maybe" is not a Boolean (true or false)'),
])
def test_feedthrough_refuses_a_value_outside_its_type(legsim, param, refusal):
    fmu = reference_fmu("fmi3", "Feedthrough")
    run = subprocess.run([str(legsim), "run", str(fmu), "--param", param],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode != 0 and run.stdout == ""
    assert refusal in run.stderr and param.split("=")[0] in run.stderr, run.stderr


def test_statespace_structural_parameter_is_refused_and_arrays_take_parameters(legsim, tmp_path):
    """A structural parameter (`n`, the states) is refused by name; an array parameter takes
    one value per element (A's first element doubled changes y[1] only), and a wrong count is
    refused saying how many it needs; `--record` takes one element by its column's name."""
    fmu = reference_fmu("fmi3", "StateSpace")

    def run(*args):
        return subprocess.run([str(legsim), "run", str(fmu), "--stop-time", "1", "--step", "0.5",
                               *args], capture_output=True, text=True, timeout=60)

    refused = run("--param", "n=2")
    assert refused.returncode != 0
    assert "StateSpace.n: a structural parameter" in refused.stderr, refused.stderr
    short = run("--param", "A=2 0 0")
    assert short.returncode != 0
    assert "3 values given for an array of 9 ([3, 3])" in short.stderr, short.stderr
    plain, doubled = tmp_path / "plain.csv", tmp_path / "doubled.csv"
    assert run("--out", str(plain)).returncode == 0
    assert run("--out", str(doubled), "--param", "A=2 0 0 0 1 0 0 0 1").returncode == 0
    a, b = read_legsim_csv(plain), read_legsim_csv(doubled)
    assert list(a) == ["time", "y[1]", "y[2]", "y[3]"]
    assert b["y[1]"][-1] > a["y[1]"][-1]
    assert (b["y[2]"] == a["y[2]"]).all() and (b["y[3]"] == a["y[3]"]).all()
    # One element by its name (`A[2,2]`'s comma is inside its brackets, not between columns).
    some = tmp_path / "some.csv"
    assert run("--out", str(some), "--record", "y[2],A[2,2]").returncode == 0
    c = read_legsim_csv(some)
    assert list(c) == ["time", "y[2]", "A[2,2]"]
    assert (c["y[2]"] == a["y[2]"]).all() and (c["A[2,2]"] == 1.0).all()
    outside = run("--record", "y[4]")
    assert outside.returncode != 0 and "y is an array of [3]" in outside.stderr, outside.stderr


def test_clocks_are_refused_by_name(legsim, tmp_path):
    """Clocks.fmu (FMI 3.0 clocks; Scheduled Execution its only interface) is refused before
    anything runs: the message names the file, what is not supported and the clocked
    variables; no CSV is written."""
    fmu = reference_fmu("fmi3", "Clocks")
    out = tmp_path / "clocks.csv"
    run = subprocess.run([str(legsim), "run", str(fmu), "--out", str(out)],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode != 0
    said = ("Clocks.fmu: clocked variables (Clock type, `clocks` attribute) are not supported "
            "by legsim's master")
    assert said in run.stderr, run.stderr
    assert "without event mode" in run.stderr and "Scheduled Execution" in run.stderr
    assert "inClock1" in run.stderr and "totalInClockTicks" in run.stderr
    assert not out.exists()


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_the_run_says_where_its_step_came_from(legsim, tmp_path, version):
    """Resource gives no stepSize: the run says it took fmpy's rule (0.002 s for its 1 s, as
    --help states); Dahlquist's comes from its DefaultExperiment, --step from the command."""
    for model, args, said in [
        ("Resource", [], "step 0.002 s (fmpy's rule: no step from --step, the SSD or the FMUs"),
        ("Dahlquist", [], "step 0.1 s (the FMUs' DefaultExperiment stepSize)"),
        ("Dahlquist", ["--step", "0.5"], "step 0.5 s (--step)"),
    ]:
        out = tmp_path / f"{model}.csv"
        run = subprocess.run([str(legsim), "run", str(reference_fmu(version, model)),
                              "--out", str(out), *args],
                             capture_output=True, text=True, timeout=60)
        assert run.returncode == 0, run.stderr
        assert said in run.stderr, run.stderr


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_a_step_longer_than_the_run_is_refused_before_anything_runs(legsim, tmp_path, version):
    """Dahlquist's DefaultExperiment is 10 s in steps of 0.1 s. A --step of 100 s, or a
    --stop-time of 0.05 s with the FMU's own step, would take no step: refused by name (where
    the step came from), exit 1, no CSV (it used to write the row at t = 0 and exit 0)."""
    fmu = reference_fmu(version, "Dahlquist")
    for args, names in [
        (["--step", "100"], "--step 100 is longer than the run"),
        (["--stop-time", "0.05"],
         "--step (from the SSD's or the FMUs' DefaultExperiment) 0.1 is longer than the run"),
    ]:
        out = tmp_path / "dahlquist.csv"
        run = subprocess.run([str(legsim), "run", str(fmu), "--out", str(out), *args],
                             capture_output=True, text=True, timeout=60)
        assert run.returncode == 1, (args, run.stderr)
        assert names in run.stderr, run.stderr
        assert not out.exists()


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
    byte, those of the FMU run alone (which test_equal_to_fmpy holds equal to fmpy's); and
    beside a second FMU in one system, its columns equal, cell for cell, those alone."""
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
    # With a second FMU beside it (Feedthrough of the same FMI version; Dahlquist beside
    # Feedthrough), the model's columns are still those of the FMU alone, cell for cell.
    second = "Dahlquist" if model == "Feedthrough" else "Feedthrough"
    shutil.copy(reference_fmu(version, second), system / "resources" / f"{second}.fmu")
    component = f'<ssd:Component name="{model}" source="resources/{model}.fmu"'
    ssd = SSD.format(model=model, start=start, stop=stop).replace(
        component, f'<ssd:Component name="{second}" source="resources/{second}.fmu"/>\n'
                   f'      {component}')
    (system / "SystemStructure.ssd").write_text(ssd)
    both, said = run(system, "two")
    if model == "Stair":
        assert "instance 'Stair' ended the simulation at t = 9 s" in said, said

    def columns(text, prefix):
        rows = list(csv.reader(text.decode().splitlines()))
        keep = [i for i, n in enumerate(rows[0]) if n == "time" or n.startswith(prefix)]
        return [[row[i] for i in keep] for row in rows]

    assert columns(both, f"{model}.") == columns(alone, f"{model}."), \
        f"{model} beside {second} differs from the FMU alone"
    assert any(n.startswith(f"{second}.") for n in both.decode().splitlines()[0].split(","))


TWO = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    version="1.0" name="chain">
  <ssd:System name="chain">
    <ssd:Elements>
      <ssd:Component name="a" source="resources/Feedthrough.fmu"/>
      <ssd:Component name="b" source="resources/Feedthrough.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
{connections}
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="0.1"/>
</ssd:SystemStructureDescription>
"""


def feedthrough_chain(tmp_path, version, pairs):
    """Two Feedthrough instances, a's outputs connected to b's inputs as `pairs` says."""
    import shutil

    system = tmp_path / "chain"
    (system / "resources").mkdir(parents=True)
    shutil.copy(reference_fmu(version, "Feedthrough"), system / "resources" / "Feedthrough.fmu")
    connections = "\n".join(
        f'      <ssd:Connection startElement="a" startConnector="{o}" endElement="b" '
        f'endConnector="{i}"/>' for o, i in pairs)
    (system / "SystemStructure.ssd").write_text(TWO.format(connections=connections))
    return system


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_feedthrough_to_feedthrough_in_an_ssp(legsim, tmp_path, version):
    """In an SSP system with a second Feedthrough, a's output of every type connected to b's
    input of the same type: with a's inputs set (`--param a.X=...`), b's outputs are a's, cell
    for cell (b feeds them straight through within the step, Jacobi coupling reads a first);
    b's inputs then hold the values given, not b's defaults."""
    fmpy = pytest.importorskip("fmpy")
    fmu = reference_fmu(version, "Feedthrough")
    description = fmpy.read_model_description(str(fmu))
    inputs = [v.name for v in description.modelVariables if v.causality == "input"]
    pairs = [(i.replace("_input", "_output"), i) for i in inputs]
    system = feedthrough_chain(tmp_path, version, pairs)
    params = [a for name in inputs for a in ("--param", f"a.{name}={FEEDTHROUGH_INPUTS[name][0]}")]
    out = tmp_path / "chain.csv"
    run = subprocess.run([str(legsim), "run", str(system), "--step", "0.05", "--out", str(out),
                          *params], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3
    for o, _ in pairs:
        for row in rows:
            assert row[f"b.{o}"] == row[f"a.{o}"], (o, row[f"a.{o}"], row[f"b.{o}"])
    assert rows[-1]["b.String_output"] == 'a, "quoted" text'
    assert rows[-1]["b.Int32_output"] == "-2147483648.0"
    if version == "fmi3":
        assert rows[-1]["b.Binary_output"] == "00ff10"
        assert rows[-1]["b.UInt64_output"] == "18446744073709551615"
        assert rows[-1]["b.Int8_output"] == "-128.0"


@pytest.mark.parametrize("version,output,input_,types", [
    ("fmi3", "Float32_continuous_output", "Int8_input", "is Float32, b.Int8_input is Int8"),
    ("fmi3", "Int64_output", "Enumeration_input", "is Int64, b.Enumeration_input is an FMI 3.0 Enumeration"),
    ("fmi3", "Binary_output", "String_input", "is Binary, b.String_input is String"),
    ("fmi2", "Int32_output", "Float64_continuous_input", "is Integer, b.Float64_continuous_input is Real"),
])
def test_a_connection_between_mismatched_types_is_refused_by_name(legsim, tmp_path, version,
                                                                   output, input_, types):
    system = feedthrough_chain(tmp_path, version, [(output, input_)])
    run = subprocess.run([str(legsim), "run", str(system), "--step", "0.05"],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode != 0 and run.stdout == ""
    assert f"connection a.{output} -> b.{input_}: the types differ (a.{output} {types})" \
        in run.stderr, run.stderr


def two_component_system(tmp_path, components, pairs):
    """A system of `components` (instance -> (version, model)) and `pairs` of connections
    ((instance, output), (instance, input))."""
    import shutil

    system = tmp_path / "pair"
    (system / "resources").mkdir(parents=True)
    elements = []
    for name, (version, model) in components.items():
        shutil.copy(reference_fmu(version, model), system / "resources" / f"{model}.fmu")
        elements.append(f'<ssd:Component name="{name}" source="resources/{model}.fmu"/>')
    connections = "\n".join(
        f'<ssd:Connection startElement="{a}" startConnector="{o}" endElement="{b}" '
        f'endConnector="{i}"/>' for (a, o), (b, i) in pairs)
    ssd = TWO.replace('name="chain"', 'name="pair"').replace(
        '      <ssd:Component name="a" source="resources/Feedthrough.fmu"/>\n'
        '      <ssd:Component name="b" source="resources/Feedthrough.fmu"/>',
        "\n".join(elements)).format(connections=connections)
    (system / "SystemStructure.ssd").write_text(ssd)
    return system


def test_an_array_output_feeds_an_array_input_element_by_element(legsim, tmp_path):
    """StateSpace a's output y (3 elements) connected to StateSpace b's input u (3): every row,
    b.u[i] is a.y[i]; b, driven by a's y instead of its default u = (1, 2, 3), computes a
    different y. A Float64 array to a scalar Float64 is refused by name with both shapes."""
    system = two_component_system(
        tmp_path, {"a": ("fmi3", "StateSpace"), "b": ("fmi3", "StateSpace")},
        [(("a", "y"), ("b", "u"))])
    out = tmp_path / "pair.csv"
    run = subprocess.run([str(legsim), "run", str(system), "--step", "0.5", "--stop-time", "2",
                          "--record", "a.y,b.u,b.y", "--out", str(out)],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 5
    for row in rows:
        for i in (1, 2, 3):
            assert row[f"b.u[{i}]"] == row[f"a.y[{i}]"], row
    assert rows[-1]["b.y[1]"] != rows[-1]["a.y[1]"]

    scalar = two_component_system(
        tmp_path / "scalar", {"a": ("fmi3", "StateSpace"), "b": ("fmi3", "Feedthrough")},
        [(("a", "y"), ("b", "Float64_continuous_input"))])
    refused = subprocess.run([str(legsim), "run", str(scalar), "--step", "0.5"],
                             capture_output=True, text=True, timeout=60)
    assert refused.returncode != 0
    assert ("connection a.y -> b.Float64_continuous_input: the types differ (a.y is Float64 "
            "array [3], b.Float64_continuous_input is Float64)") in refused.stderr, refused.stderr


def test_info_shows_array_sizes_and_structural_parameters(legsim):
    import json

    fmu = reference_fmu("fmi3", "StateSpace")
    run = subprocess.run([str(legsim), "info", str(fmu), "--json"], capture_output=True,
                         text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    variables = {v["name"]: v for v in json.loads(run.stdout)["variables"]}
    assert (variables["A"]["type"], variables["y"]["type"]) == ("Float64[3,3]", "Float64[3]")
    assert (variables["n"]["type"], variables["n"]["causality"]) == ("UInt64",
                                                                     "structuralParameter")
