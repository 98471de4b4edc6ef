"""`legsim run` against other masters on the treadmill system (treadmill.ssp).

1. A Python master on fmpy's FMU2Slave that replicates tools/cosim's documented timing
   (tools/cosim/README.md, "Coupling and what each CSV row means"; tools/cosim/src/master.rs):
   at t_n = t0 + n*h run the coupling stages (Jacobi: one stage; Gauss-Seidel: stages ordered by
   the ModelStructure's direct dependencies), record the row, then doStep(t_n, h) on every
   instance. Same FMUs, same calls in the same order: the results must agree to 1e-9.
2. fmpy.ssp.simulate_ssp, a Jacobi master with a different start and row convention.
3. libcosim (libcosimpy), whose fixed-step algorithm is Jacobi after the first step.
"""

import csv
import json
import pathlib
import subprocess
import zipfile
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from conftest import ROOT
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

STOP = 4.0  # about three strides of 1.3 s
STEP = 1e-3
SET = "B_tuned"
SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
SSV = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"
SSM = "{http://ssp-standard.org/SSP1/SystemStructureParameterMapping}"
OSP = "{http://opensimulationplatform.com/SSP/OSPAnnotations}"


# --- legsim run --------------------------------------------------------------------------------

def read_result_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(x) for x in r] for r in rows[1:]])


def legsim_run(legsim, ssp, out, coupling, *extra, stop=STOP):
    subprocess.run(
        [str(legsim), "run", str(ssp), "--stop-time", repr(stop), "--coupling", coupling,
         "--parameter-set", SET, "--out", str(out), *extra],
        check=True, capture_output=True)
    columns, data = read_result_csv(out)
    return {c: data[:, i] for i, c in enumerate(columns)}, columns


# --- the SSD, read independently with xml.etree -------------------------------------------------

def ssp_text(ssp, name):
    with zipfile.ZipFile(ssp) as z:
        return z.read(name).decode()


def parse_ssv(text):
    """[(name, python value)] of an .ssv, in document order."""
    out = []
    for p in ET.fromstring(text).iter(SSV + "Parameter"):
        (v,) = list(p)
        tag = v.tag[len(SSV):]
        raw = v.get("value")
        value = {"Real": float, "Integer": int, "Boolean": lambda s: s == "true"}[tag](raw)
        out.append((p.get("name"), value))
    return out


class System:
    """Components, connections and the parameter assignments of one parameter set, following
    the rules of tools/cosim/README.md ("Parameter sets")."""

    def __init__(self, ssp, parameter_set):
        self.ssp = ssp
        root = ET.fromstring(ssp_text(ssp, "SystemStructure.ssd"))
        system = root.find(SSD + "System")
        self.components = [(c.get("name"), c.get("source"))
                           for c in system.find(SSD + "Elements").findall(SSD + "Component")]
        self.connections = [
            (c.get("startElement"), c.get("startConnector"), c.get("endElement"),
             c.get("endConnector"))
            for c in system.find(SSD + "Connections").findall(SSD + "Connection")]
        step = root.find(f".//{OSP}FixedStepAlgorithm")
        self.base_step = float(step.get("baseStepSize")) if step is not None else None
        # System-level bindings first (qualified names, mapping entries inline or in a
        # separate .ssm), then each component's binding named `parameter_set` (else all of its
        # bindings: the shipped SSD has one per component).
        self.assignments = []
        for binding in self._selected(system, parameter_set):
            mapping = [(m.get("source"), m.get("target")) for m in binding.iter(SSM + "MappingEntry")]
            ref = binding.find(SSD + "ParameterMapping")
            if ref is not None and ref.get("source"):  # a separate .ssm file
                ssm = ET.fromstring(ssp_text(ssp, ref.get("source")))
                mapping += [(m.get("source"), m.get("target")) for m in ssm.iter(SSM + "MappingEntry")]
            for name, value in parse_ssv(ssp_text(ssp, binding.get("source"))):
                targets = [t for s, t in mapping if s == name] or [name]
                for t in targets:
                    instance, variable = t.split(".", 1)
                    self.assignments.append((instance, variable, value))
        for c in system.find(SSD + "Elements").findall(SSD + "Component"):
            for binding in self._selected(c, parameter_set):
                for name, value in parse_ssv(ssp_text(ssp, binding.get("source"))):
                    self.assignments.append((c.get("name"), name, value))

    def _selected(self, element, parameter_set):
        bindings = element.find(SSD + "ParameterBindings")
        if bindings is None:
            return []
        bindings = bindings.findall(SSD + "ParameterBinding")
        named = [b for b in bindings
                 if ET.fromstring(ssp_text(self.ssp, b.get("source"))).get("name") == parameter_set]
        return named or bindings  # SSP 1.0: every binding, in document order


# --- the Python master -------------------------------------------------------------------------

class Instance:
    def __init__(self, name, fmu_path, unzip_root):
        self.name = name
        self.md = read_model_description(str(fmu_path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        unzip = extract(str(fmu_path), unzipdir=str(unzip_root / name))
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=unzip,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=name)
        self.outputs = [v.name for v in self.md.modelVariables if v.causality == "output"]

    def deps(self, output):
        """Inputs `output` depends on directly (no `dependencies` attribute: every input)."""
        for o in self.md.outputs:
            if o.variable.name == output:
                if o.dependencies is None:
                    return {v.name for v in self.md.modelVariables if v.causality == "input"}
                return {d.name for d in o.dependencies}
        raise KeyError(output)

    def get(self, names):
        out = []
        for n in names:  # one variable at a time: the order of reads has no side effect
            v = self.vars[n]
            if v.type == "Real":
                out.append(self.fmu.getReal([v.valueReference])[0])
            elif v.type in ("Integer", "Enumeration"):
                out.append(float(self.fmu.getInteger([v.valueReference])[0]))
            else:
                out.append(float(bool(self.fmu.getBoolean([v.valueReference])[0])))
        return out

    def set(self, name, value):
        v = self.vars[name]
        if v.type == "Real":
            self.fmu.setReal([v.valueReference], [float(value)])
        elif v.type in ("Integer", "Enumeration"):
            self.fmu.setInteger([v.valueReference], [int(value)])
        else:
            self.fmu.setBoolean([v.valueReference], [bool(value)])


def stages_of(connections, instances, coupling):
    """Per connection, the stage it runs in: 0 for Jacobi; for Gauss-Seidel one more than the
    latest connection feeding an input that the source output depends on."""
    if coupling == "jacobi":
        return [0] * len(connections)
    stage = {}

    def of(i, path=()):
        if i in stage:
            return stage[i]
        assert i not in path, "algebraic loop"
        src, out, _, _ = connections[i]
        deps = instances[src].deps(out)
        feeding = [j for j, (_, _, dst, inp) in enumerate(connections) if dst == src and inp in deps]
        stage[i] = max((of(j, path + (i,)) + 1 for j in feeding), default=0)
        return stage[i]

    return [of(i) for i in range(len(connections))]


def python_master(ssp, tmp_path, coupling, stop=STOP, parameter_set=SET, zero_start=False,
                  extra=()):
    """Runs the system as tools/cosim/src/master.rs does; returns {column: array}.
    `zero_start`: at t0 every connection carries 0.0 instead of its source (fmpy.ssp's start).
    `extra`: more `instance.variable` columns (inputs, parameters) after the outputs."""
    system = System(ssp, parameter_set)
    unpacked = tmp_path / "ssp"
    with zipfile.ZipFile(ssp) as z:
        z.extractall(unpacked)
    instances = {name: Instance(name, unpacked / source, tmp_path / "fmus")
                 for name, source in system.components}
    h = system.base_step
    assert h == STEP
    n_steps = int(np.floor(stop / h + 1e-9))
    for inst in instances.values():
        inst.fmu.instantiate()
        inst.fmu.setupExperiment(startTime=0.0, stopTime=stop)
    for instance, variable, value in system.assignments:
        instances[instance].set(variable, value)
    for inst in instances.values():
        inst.fmu.enterInitializationMode()
    for inst in instances.values():
        inst.fmu.exitInitializationMode()

    stage = stages_of(system.connections, instances, coupling)
    stages = [[c for c, s in zip(system.connections, stage) if s == k]
              for k in range(max(stage) + 1)]
    columns = [f"{name}.{o}" for name, inst in instances.items() for o in inst.outputs]
    extra = [c.split(".", 1) for c in extra]
    rows = []
    for n in range(n_steps + 1):
        t = n * h
        for connections in stages:
            # Read every source of the stage, then set every target.
            values = [0.0 if zero_start and n == 0 else instances[src].get([out])[0]
                      for src, out, _, _ in connections]
            for (_, _, dst, inp), value in zip(connections, values):
                instances[dst].set(inp, value)
        row = [t]
        for inst in instances.values():
            row.extend(inst.get(inst.outputs))
        row.extend(instances[i].get([v])[0] for i, v in extra)
        rows.append(row)
        if n == n_steps:
            break
        for inst in instances.values():
            inst.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    for inst in instances.values():
        inst.fmu.terminate()
        inst.fmu.freeInstance()
    data = np.array(rows)
    columns = ["time"] + columns + [f"{i}.{v}" for i, v in extra]
    return {c: data[:, i] for i, c in enumerate(columns)}, columns


def max_differences(a, b, columns, rows=slice(None), b_rows=None):
    b_rows = rows if b_rows is None else b_rows
    return {c: float(np.max(np.abs(a[c][rows] - b[c][b_rows]))) for c in columns}


# --- 1. the Python master: the same calls, the same numbers -------------------------------------

@pytest.mark.parametrize("coupling", ["jacobi", "gauss-seidel"])
def test_python_master_reproduces_legsim_run(legsim, treadmill_ssp, tmp_path, coupling):
    ref, ref_columns = legsim_run(legsim, treadmill_ssp, tmp_path / "legsim.csv", coupling)
    got, columns = python_master(treadmill_ssp, tmp_path, coupling)
    assert columns == ref_columns
    assert len(got["time"]) == len(ref["time"]) == int(round(STOP / STEP)) + 1
    diff = max_differences(got, ref, columns)
    print(f"{coupling}: max |python - legsim| = {max(diff.values()):.3g} "
          f"(worst column {max(diff, key=diff.get)})")
    bad = {c: d for c, d in diff.items() if not d <= 1e-9}
    assert not bad, bad
    # The run must exercise the loop: heel strikes reset the phase, the torque moves.
    assert np.count_nonzero(np.diff(ref["controller.phase"]) < -0.5) >= 2
    assert np.ptp(ref["controller.ankle_torque"]) > 10.0


def test_couplings_differ_by_the_documented_delay(legsim, treadmill_ssp, tmp_path):
    """Jacobi: the plant receives over [t, t+h] the torque the controller showed before its
    inputs at t were set; Gauss-Seidel: exactly the row's controller.ankle_torque."""
    record = ["--record", "controller.ankle_torque,plant.ankle_torque"]
    jac, _ = legsim_run(legsim, treadmill_ssp, tmp_path / "j.csv", "jacobi", *record)
    gs, _ = legsim_run(legsim, treadmill_ssp, tmp_path / "gs.csv", "gauss-seidel", *record)
    assert np.array_equal(gs["plant.ankle_torque"], gs["controller.ankle_torque"])
    assert not np.array_equal(jac["plant.ankle_torque"], jac["controller.ankle_torque"])


def test_ssd_is_well_formed_xml(treadmill_ssp):
    """SystemStructure.ssd must be XML 1.0: fmpy.ssp (lxml) and xml.etree reject a comment that
    contains "--" (e.g. `--parameter-set` in the header comment); legsim's quick-xml and
    libcosim accept it, so only a strict parser notices."""
    text = ssp_text(treadmill_ssp, "SystemStructure.ssd")
    bad = [i + 1 for i, line in enumerate(text.splitlines())
           if "--" in line.replace("<!--", "").replace("-->", "")]
    assert not bad, f"'--' inside an XML comment on SystemStructure.ssd line(s) {bad}"
    ET.fromstring(text)


# --- where two masters' time arithmetic puts the phase on different sides of a section end ---

def boundary_split(p, times_a, times_b, t_hs=0.0):
    """First index where s = (t - t_hs)/stride_period, computed from two representations of
    the same communication times, falls on different sides of a section end or stance end
    (the controller's choice there is decided by the last bit of t)."""
    ends = [p["stance_end"]] + [p[f"section_end[{j}]"] for j in range(int(p["n_sections"]) - 1)]
    T = p["stride_period"]
    for i, (a, b) in enumerate(zip(times_a, times_b)):
        sa, sb = (a - t_hs) / T, (b - t_hs) / T
        if any((sa < e) != (sb < e) for e in ends):
            return i
    return len(times_a)


def controller_parameters(ssp):
    values = {v: val for inst, v, val in System(ssp, SET).assignments if inst == "controller"}
    return values


def first_heel_strike(ref):
    return int(np.argmax(np.diff(ref["controller.phase"]) < -0.5)) + 1


# --- 2. fmpy.ssp.simulate_ssp ------------------------------------------------------------------

CONNECTORS = ["controller.ankle_angle", "controller.ankle_velocity", "controller.heel_force",
              "controller.ankle_torque", "plant.ankle_torque", "plant.ankle_angle",
              "plant.ankle_velocity", "plant.heel_force"]


def run_fmpy_ssp(ssp):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet

    # fmpy ignores the SSD's bindings; pass the same assignments (qualified names) explicitly.
    system = System(ssp, SET)
    ps = ParameterSet(name=SET, parameters=[
        Parameter(name=f"{i}.{v}", value=val) for i, v, val in system.assignments])
    return simulate_ssp(str(ssp), stop_time=STOP, step_size=STEP, parameter_set=ps)


def test_fmpy_ssp_agrees_with_legsim_jacobi(legsim, treadmill_ssp, tmp_path):
    """fmpy.ssp's loop (fmpy/ssp/simulation.py): every connector starts at 0.0; per step each
    component gets its inputs from the connectors, doStep(time, h), outputs to the connectors;
    then connections copy; the row labelled `time` holds the values *after* the step, i.e. at
    time + h; time is accumulated (time += h). That is legsim's Jacobi loop with
      (1) the row shifted by one step (fmpy row i <-> legsim row i + 1),
      (2) the plant's torque over [0, h] = 0.0 instead of the controller's start-value torque
          (the controller's inputs start at 0.0 in both: the plant's initial outputs are 0),
      (3) doStep times accumulated, which moves the phase across a section end one step
          earlier or later wherever the last bit of t decides it.
    In fmpy's `controller.ankle_torque` connector is the torque read right after the
    controller's step, i.e. legsim's (Jacobi) `plant.ankle_torque` at the next row.
    Tolerance: the effect of (2) alone, measured with the Python master that reproduces legsim
    exactly, over the first stride (before (3) and the heel strike whose step (2) can shift)."""
    res = run_fmpy_ssp(treadmill_ssp)
    record = ["--record", ",".join(CONNECTORS + ["controller.phase"])]
    ref, _ = legsim_run(legsim, treadmill_ssp, tmp_path / "legsim.csv", "jacobi", *record)
    n = int(round(STOP / STEP))
    assert len(res) >= n
    assert np.allclose(res["time"][:n], ref["time"][:n], atol=1e-9)
    zero, _ = python_master(treadmill_ssp, tmp_path, "jacobi", zero_start=True,
                            extra=CONNECTORS)

    p = controller_parameters(treadmill_ssp)
    hs = first_heel_strike(ref)
    accumulated = np.cumsum(np.full(n + 1, STEP)) - STEP  # fmpy's doStep times
    window = min(hs, boundary_split(p, accumulated, np.arange(n + 1) * STEP)) - 1
    assert window > 1000, window
    fmpy_rows, ref_rows = slice(0, window), slice(1, window + 1)
    source = {c: c for c in CONNECTORS}
    source["controller.ankle_torque"] = "plant.ankle_torque"
    for c in CONNECTORS:
        got = res[c][fmpy_rows]
        want = ref[source[c]][ref_rows]
        diff = float(np.max(np.abs(got - want)))
        # The start effect (2), from the Python master (identical to legsim) with fmpy's start.
        effect = float(np.max(np.abs(zero[source[c]][ref_rows] - want)))
        # fmpy against that master: only (3) could separate them, and not in this window.
        clone = float(np.max(np.abs(got - zero[source[c]][ref_rows])))
        print(f"fmpy.ssp {c}: max |fmpy - legsim| = {diff:.3g} over t <= {window * STEP:.3f} s"
              f" (start effect {effect:.3g}; |fmpy - zero-start master| = {clone:.3g})")
        assert clone <= 1e-9 * max(1.0, np.max(np.abs(want))), (c, clone)
        assert diff <= 1e-9 + 1.01 * effect, (c, diff, effect)
    whole = {c: float(np.max(np.abs(res[c][:n] - ref[source[c]][1:n + 1]))) for c in CONNECTORS}
    print("fmpy.ssp whole run, max |fmpy - legsim|:", {c: f"{d:.3g}" for c, d in whole.items()})


# --- 3. libcosim ------------------------------------------------------------------------------

LIBCOSIM_COLUMNS = ["plant.ankle_angle", "plant.ankle_velocity", "plant.heel_force",
                    "plant.applied_torque", "plant.ankle_torque", "controller.phase",
                    "controller.stride_period", "plant.stride_period"]


def run_libcosim(ssp, steps, columns=LIBCOSIM_COLUMNS):
    """libcosim on the .ssp itself (cosim_ssp_execution_create; step from the OSP
    FixedStepAlgorithm baseStepSize): `columns` (INSTANCE.VARIABLE) as arrays. A last-value
    observer read after every step gives, at sample i, the values after the step to
    t = (i + 1) h."""
    lc = pytest.importorskip("libcosimpy.CosimExecution")
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    execution = lc.CosimExecution.from_ssp_file(str(ssp))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    index = {i.name.decode(): i.index for i in execution.slave_infos()}
    refs = {n: {v.name.decode(): v.reference for v in execution.slave_variables(i)}
            for n, i in index.items()}
    cols = [c.split(".", 1) for c in columns]
    rows = []
    for _ in range(steps):
        assert execution.step()
        rows.append([observer.last_real_values(index[i], [refs[i][v]])[0] for i, v in cols])
    assert execution.status().current_time == int(round(steps * STEP * 1e9))
    data = np.array(rows)
    return {c: data[:, k] for k, c in enumerate(columns)}


def libcosim_and_legsim(legsim, treadmill_ssp, tmp_path):
    n = int(round(STOP / STEP))
    got = run_libcosim(treadmill_ssp, n)
    ref, _ = legsim_run(legsim, treadmill_ssp, tmp_path / "legsim.csv", "jacobi",
                        "--record", ",".join(LIBCOSIM_COLUMNS))
    return n, got, ref


def test_libcosim_agrees_with_legsim_jacobi(legsim, treadmill_ssp, tmp_path):
    """libcosim's fixed-step algorithm: initialization transfers the outputs to the inputs (so
    over [0, h] the plant gets the controller's start-value torque, as in legsim's Jacobi
    row 0), then per step every slave does doStep(t, h) and the outputs read after the step
    are transferred. Its sample i is legsim's Jacobi row i + 1, the plant's input torque
    included (its observer shows the input torque as set, legsim's row i). libcosim's time is integer nanoseconds (t = n * 1e6 ns / 1e9), legsim's is
    n * 0.001: the two agree to 1e-9 up to the first point where that last bit puts the phase on
    the other side of a section or stance end (with the paper's 1.3 s stride: t = 0.819 s,
    819 * 0.001 / 1.3 = 0.63 exactly, 0.819 / 1.3 = 0.6299999999999999). libcosim applies a
    component's first binding only, not the system's: the stride period, which the shipped
    system's tuned sets carry in both components' files, reaches both FMUs all the same."""
    n, got, ref = libcosim_and_legsim(legsim, treadmill_ssp, tmp_path)
    p = controller_parameters(treadmill_ssp)
    stride = p["stride_period"]
    assert np.all(got["controller.stride_period"] == stride), stride
    assert np.all(got["plant.stride_period"] == stride), stride
    assert np.all(ref["plant.stride_period"] == stride), stride
    ns = np.arange(n + 1)
    # The first section or stance end where the last bit of t decides the branch, or the
    # prosthetic foot's first contact (heel force through 20 N), which amplifies an ulp of the
    # torque (test_libcosim_agrees_with_legsim_over_the_whole_run), whichever comes first.
    split = boundary_split(p, ns * STEP, ns * 1_000_000 / 1e9)
    contact = int(np.argmax(ref["plant.heel_force"] > 20.0))
    split = min(split, contact)
    assert split > 100, split
    # Samples 0 .. split-1 are the rows 1 .. split: their steps used torques decided before the
    # split point's communication time.
    for c in LIBCOSIM_COLUMNS:
        # libcosim's observer shows an input as last set, i.e. the torque that drove the step
        # to (i + 1) h: legsim's row i.
        shift = 0 if c == "plant.ankle_torque" else 1
        diff = float(np.max(np.abs(got[c][:split] - ref[c][shift:split + shift])))
        whole = float(np.max(np.abs(got[c] - ref[c][shift:n + shift])))
        print(f"libcosim {c}: max |libcosim - legsim jacobi| = {diff:.3g} for t <= "
              f"{split * STEP:.3f} s; whole run {whole:.3g}")
        assert diff <= 1e-9, (c, diff)


# The growth of an ulp over the run, relative to each signal's range, as test_omsimulator.py's
# TOLERANCE bounds it. Measured here on the default system: 1.7e-6 (the heel force, 1.5e-3 N
# of 869 N, at a contact), 1.3e-7 the ankle angle; a margin of 6.
WHOLE_RUN_TOLERANCE = 1e-5


# The controller snaps a phase within 1e-9 of a section end onto it, so libcosim's
# integer-nanosecond time and legsim's n*h choose the same branch where s lands on an end.
def test_libcosim_agrees_with_legsim_over_the_whole_run(legsim, treadmill_ssp, tmp_path):
    """Over 4 s (two heel strikes) every physical signal agrees to WHOLE_RUN_TOLERANCE of its
    own range (max |signal|, at least 1). The two masters' communication times differ in the
    last bit (integer nanoseconds vs n * h), so the controller's time-based phase differs by an
    ulp; the stiff foot contact and the whole body amplify that over the run (on the
    neuromuscular subject, the default system: WHOLE_RUN_TOLERANCE's numbers; on the
    prescribed limb of earlier releases the heel force differed by ~2e-9 N of ~1e3 N). The
    phase differs only at the heel-strike samples: the controller resets s when the new
    heel-force sample is set, which legsim's row shows (s = 0) and libcosim's observer,
    reading the outputs after the step and before the next transfer, does not yet (s near 1)."""
    n, got, ref = libcosim_and_legsim(legsim, treadmill_ssp, tmp_path)
    for c in LIBCOSIM_COLUMNS:
        shift = 0 if c == "plant.ankle_torque" else 1
        diff = np.abs(got[c] - ref[c][shift:n + shift])
        if c == "controller.phase":
            strikes = ref[c][shift:n + shift] == 0.0
            assert 2 <= np.sum(strikes) <= 4 and np.all(got[c][strikes] > 0.95)
            diff = diff[~strikes]
        scale = max(1.0, float(np.max(np.abs(ref[c]))))
        print(f"libcosim {c}: {np.max(diff) / scale:.3g} of {scale:.4g}")
        assert np.max(diff) <= WHOLE_RUN_TOLERANCE * scale, (c, np.max(diff), scale)


# --- the adapted subjects' strides -------------------------------------------------------------

def set_file_value(ssp, resource, name):
    return dict(parse_ssv(ssp_text(ssp, resource)))[name]


@pytest.mark.parametrize("paper_set", ["A", "B", "C", "D"])
def test_each_tuned_set_walks_at_its_adapted_subjects_synchronised_stride(legsim, treadmill_ssp,
                                                                          tmp_path, paper_set):
    """treadmill.ssp's tuned sets carry the stride of the subject adapted to them
    (prosthesis_plant::amputee::ADAPTED_STRIDES, measured with the demo): the demo's
    synchronisation rule (tools/demo/src/subject.rs), reimplemented here on `legsim run` of the
    same set, gives it back to the bit. The warm-up: 6 strides at the subject's 1.58 s with the
    demo's protocol (which the set's files hold: subject, gains, substep, variability); its
    stride: the mean duration of the prosthetic strides (wraps of plant.gait_phase) after the
    first 2, the record's start not a boundary."""
    name = f"{paper_set}_tuned"
    own, strides = 1.58, 6
    out = tmp_path / "warm_up.csv"
    subprocess.run([str(legsim), "run", str(treadmill_ssp), "--parameter-set", name,
                    "--param", f"stride_period={own!r}", "--stop-time", repr((strides + 0.05) * own),
                    "--step", "0.001", "--record", "plant.gait_phase", "--out", str(out)],
                   check=True, capture_output=True)
    _, data = read_result_csv(out)
    time, phase = data[:, 0], data[:, 1]
    wraps = [i + 1 for i in range(len(phase) - 1) if phase[i + 1] < phase[i] - 0.5]
    durations = [time[b] - time[a] for a, b in zip(wraps, wraps[1:])]
    assert len(durations) > 2, durations
    used = durations[2:]
    measured = sum(used) / len(used)
    controller = set_file_value(treadmill_ssp, f"resources/{name}.ssv", "stride_period")
    subject = set_file_value(treadmill_ssp, f"resources/subject/{name}.ssv", "stride_period")
    assert controller == subject == measured, (controller, subject, measured)


def test_the_demos_warm_ups_give_back_every_stride_on_record(legsim, tmp_path):
    """Every adapted run of the demo (the four sets and the three variants) reads its stride on
    record (prosthesis_plant::amputee::ADAPTED_STRIDES) instead of walking its warm-up. With a
    --param that changes nothing (the protocol's own belt speed) the demo walks every warm-up
    again: each gives the stride on record back to the bit."""
    walks = {}
    for name, extra in [("on_record", []), ("walked", ["--param", "plant.belt_speed=0.7"])]:
        out = tmp_path / name
        run = subprocess.run([str(legsim), "demo", "--no-build", "--strides", "3",
                              "--out", str(out), *extra],
                             cwd=ROOT, capture_output=True, text=True, timeout=600)
        assert run.returncode == 0, run.stderr[-3000:]
        walks[name] = json.loads((out / "summary.json").read_text())["walks"]
    adapted = sorted(k for k in walks["on_record"] if k.endswith("_adapted"))
    assert len(adapted) == 7, adapted
    for run in adapted:
        recorded, walked = walks["on_record"][run], walks["walked"][run]
        assert recorded["stride_from"] == "adapted-record", (run, recorded)
        assert walked["stride_from"] == "warm-up", (run, walked)
        assert walked["warm_up_stride_s"] == recorded["warm_up_stride_s"], (run, walked, recorded)
