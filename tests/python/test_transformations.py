"""Connection transformations and unit conversion (issue 33, item 5): another lab's controller
in degrees on our plant in radians.

The partner test FMU (target/test-fmus/PartnerController.fmu: our controller law under other
names, angles in degrees, test-fmus/models/src/partner.rs) gets the plant's ankle angle and
velocity through `ssc:LinearTransformation factor="57.29577951308232"` (180/pi), or through
plain connections that the master converts from the two FMUs' unit definitions (rad into deg).
Run by `legsim run`, that system equals the SI system with our ImpedanceController (both at their
FMUs' defaults: set B on the prescribed residual limb); libcosim, which implements the
transformation, and OMSimulator, which converts the units an SSD declares, give the same runs.
"""

import math
import pathlib
import subprocess
import zipfile

import numpy as np
import pytest

from conftest import ROOT

STEP = 1e-3
# 0.8 s: before the first point where libcosim's integer-nanosecond clock puts the controller's
# phase on the other side of a section end (test_master_crosscheck.py, 0.819 s).
STOP = 0.8
DEGREES = 180 / math.pi

SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations"
    xmlns:oms="https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"
    version="1.0" name="partner">
  <ssd:System name="partner">
    <ssd:Elements>
      <ssd:Component name="controller" source="resources/{controller}" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors>
{controller_connectors}
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="plant" source="resources/ProsthesisPlant.fmu" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors>
{plant_connectors}
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
{connections}
    </ssd:Connections>
    <ssd:Annotations>
      <ssc:Annotation type="org.openmodelica">
        <oms:Annotations>
          <oms:SimulationInformation>
            <oms:FixedStepMaster description="oms-ma" stepSize="{step}" absoluteTolerance="0.0001" relativeTolerance="0.0001"/>
          </oms:SimulationInformation>
        </oms:Annotations>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:System>
{units}  <ssd:DefaultExperiment startTime="0" stopTime="{stop}">
    <ssd:Annotations>
      <ssc:Annotation type="com.opensimulationplatform">
        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{step}"/></osp:Algorithm>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""


def connection(start, start_connector, end, end_connector, factor=None):
    head = (f'      <ssd:Connection startElement="{start}" startConnector="{start_connector}" '
            f'endElement="{end}" endConnector="{end_connector}"')
    if factor is None:
        return head + "/>"
    return head + f'>\n        <ssc:LinearTransformation factor="{factor!r}"/>\n      </ssd:Connection>'


# The connectors' units, as their FMUs declare them, and those units' definitions (SSP 1.0's
# ssc:Unit, FMI's BaseUnit), for an SSD that declares them too (OMSimulator converts from those).
CONNECTOR_UNITS = {"ankle_angle": "rad", "ankle_velocity": "rad/s", "heel_force": "N",
                   "ankle_torque": "N.m", "AnkleAngle": "deg", "AnkleVelocity": "deg/s",
                   "HeelLoad": "N", "MotorTorque": "N.m"}
UNITS = """  <ssd:Units>
    <ssc:Unit name="rad"><ssc:BaseUnit rad="1"/></ssc:Unit>
    <ssc:Unit name="rad/s"><ssc:BaseUnit s="-1" rad="1"/></ssc:Unit>
    <ssc:Unit name="deg"><ssc:BaseUnit rad="1" factor="0.017453292519943295"/></ssc:Unit>
    <ssc:Unit name="deg/s"><ssc:BaseUnit s="-1" rad="1" factor="0.017453292519943295"/></ssc:Unit>
    <ssc:Unit name="N"><ssc:BaseUnit kg="1" m="1" s="-2"/></ssc:Unit>
    <ssc:Unit name="N.m"><ssc:BaseUnit kg="1" m="2" s="-2"/></ssc:Unit>
  </ssd:Units>
"""


def connectors(element, connections, units):
    """The Real connectors of `element` its connections name (libcosim resolves a connection
    through its components' declared connectors), with their units if `units`."""
    found = []
    for c in connections:
        attrs = dict(part.split("=", 1) for part in c.split()[1:5])
        for end, kind in (("start", "output"), ("end", "input")):
            if attrs[f"{end}Element"].strip('"') == element:
                name = attrs[f"{end}Connector"].strip('"/>')
                real = f'<ssc:Real unit="{CONNECTOR_UNITS[name]}"/>' if units else "<ssc:Real/>"
                found.append(f'          <ssd:Connector name="{name}" kind="{kind}">{real}'
                             "</ssd:Connector>")
    return "\n".join(found)


def pack(path, controller_fmu, plant_fmu, connections, units=False):
    ssd = SSD.format(controller=controller_fmu.name, connections="\n".join(connections),
                     controller_connectors=connectors("controller", connections, units),
                     plant_connectors=connectors("plant", connections, units),
                     units=UNITS if units else "", stop=STOP, step=STEP)
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        z.write(controller_fmu, f"resources/{controller_fmu.name}")
        z.write(plant_fmu, "resources/ProsthesisPlant.fmu")
    return path


@pytest.fixture(scope="module")
def partner_fmu():
    path = ROOT / "target" / "test-fmus" / "PartnerController.fmu"
    if not path.exists():
        pytest.fail(f"{path} not found: tests/run packs it (legsim-test-models' pack_release)")
    return path


@pytest.fixture(scope="module")
def systems(controller_fmu, plant_fmu, partner_fmu, tmp_path_factory):
    """The SI system and the partner's, in degrees through the transformations."""
    d = tmp_path_factory.mktemp("transformations")
    si = pack(d / "si.ssp", controller_fmu, plant_fmu, [
        connection("plant", "ankle_angle", "controller", "ankle_angle"),
        connection("plant", "ankle_velocity", "controller", "ankle_velocity"),
        connection("plant", "heel_force", "controller", "heel_force"),
        connection("controller", "ankle_torque", "plant", "ankle_torque"),
    ])
    degrees = pack(d / "degrees.ssp", partner_fmu, plant_fmu, [
        connection("plant", "ankle_angle", "controller", "AnkleAngle", DEGREES),
        connection("plant", "ankle_velocity", "controller", "AnkleVelocity", DEGREES),
        connection("plant", "heel_force", "controller", "HeelLoad"),
        connection("controller", "MotorTorque", "plant", "ankle_torque"),
    ])
    return si, degrees


def run(legsim, ssp, out, read_results, *extra):
    subprocess.run([str(legsim), "run", str(ssp), "--out", str(out), *extra], check=True,
                   capture_output=True)
    return read_results(out)


def test_a_controller_in_degrees_through_linear_transformations_equals_the_si_run(
        legsim, systems, read_results, tmp_path):
    si, degrees = systems
    a = run(legsim, si, tmp_path / "si.csv", read_results)
    b = run(legsim, degrees, tmp_path / "degrees.csv", read_results)
    assert len(a["time"]) == len(b["time"]) == int(round(STOP / STEP)) + 1
    # The partner converts back with to_radians: (x * 180/pi) * pi/180 is x to the last bits.
    pairs = [("plant.ankle_angle", "plant.ankle_angle"), ("plant.heel_force", "plant.heel_force"),
             ("controller.ankle_torque", "controller.MotorTorque"),
             ("plant.applied_torque", "plant.applied_torque")]
    for si_column, partner_column in pairs:
        x, y = a[si_column], b[partner_column]
        scale = max(1.0, float(np.max(np.abs(x))))
        err = float(np.max(np.abs(x - y)))
        print(f"{partner_column}: {err:.3g} of {scale:.4g}")
        assert err <= 1e-9 * scale, (partner_column, err, scale)
    # The controller saw degrees: its stiffness output is per degree (N.m/deg), 1/57.3 of ours.
    assert np.allclose(b["controller.Stiffness"] * DEGREES, a["controller.stiffness"], rtol=1e-12)


def test_libcosim_applies_the_same_transformation(legsim, systems, read_results, tmp_path):
    pytest.importorskip("libcosimpy.CosimExecution")
    from test_master_crosscheck import run_libcosim

    _, degrees = systems
    # The inputs as set (the transformed angle, the torque the controller commanded) and an
    # output of the plant.
    columns = ["controller.AnkleAngle", "plant.ankle_torque", "plant.ankle_angle"]
    ours = run(legsim, degrees, tmp_path / "degrees.csv", read_results,
               "--record", ",".join(columns))
    theirs = run_libcosim(degrees, int(round(STOP / STEP)), columns)
    # libcosim's sample i holds the outputs after its step to (i + 1) h, legsim's row i + 1, and
    # the inputs as set before it, legsim's row i (test_master_crosscheck.py, Jacobi).
    expected = {"controller.AnkleAngle": ours["controller.AnkleAngle"][:-1],
                "plant.ankle_torque": ours["plant.ankle_torque"][:-1],
                "plant.ankle_angle": ours["plant.ankle_angle"][1:]}
    for column, x in expected.items():
        scale = max(1.0, float(np.max(np.abs(x))))
        err = float(np.max(np.abs(theirs[column] - x)))
        print(f"libcosim {column}: {err:.3g} of {scale:.4g}")
        assert err <= 1e-9 * scale, (column, err, scale)


PLAIN = [
    connection("plant", "ankle_angle", "controller", "AnkleAngle"),
    connection("plant", "ankle_velocity", "controller", "AnkleVelocity"),
    connection("plant", "heel_force", "controller", "HeelLoad"),
    connection("controller", "MotorTorque", "plant", "ankle_torque"),
]


@pytest.fixture(scope="module")
def converted(plant_fmu, partner_fmu, tmp_path_factory):
    """The partner's system with plain connections: rad into deg left to the units."""
    return pack(tmp_path_factory.mktemp("units") / "units.ssp", partner_fmu, plant_fmu, PLAIN)


def test_connector_units_are_converted_as_the_transformation_does(
        legsim, systems, converted, read_results, tmp_path):
    """plant.ankle_angle is in rad (BaseUnit rad=1), AnkleAngle in deg (rad=1, factor
    0.017453292519943295): the master converts with factor 1/0.017453292519943295, which is
    57.29577951308232 exactly, so the run is the transformation's bit for bit."""
    _, degrees = systems
    explicit = run(legsim, degrees, tmp_path / "explicit.csv", read_results)
    p = subprocess.run([str(legsim), "run", str(converted), "--out", str(tmp_path / "u.csv")],
                       capture_output=True, text=True, check=True)
    assert "plant.ankle_angle -> controller.AnkleAngle [rad] -> [deg]: x 57.29577951308232 + 0" \
        in p.stderr, p.stderr
    assert "ankle_velocity -> controller.AnkleVelocity [rad/s] -> [deg/s]" in p.stderr, p.stderr
    units = read_results(tmp_path / "u.csv")
    for column in explicit:
        assert np.array_equal(explicit[column], units[column]), column
    # Switched off, the controller takes radians for degrees: another gait.
    raw = tmp_path / "raw.csv"
    subprocess.run([str(legsim), "run", str(converted), "--out", str(raw),
                    "--no-unit-conversion"], check=True, capture_output=True)
    raw = read_results(raw)
    assert np.max(np.abs(raw["controller.MotorTorque"] - units["controller.MotorTorque"])) > 1.0


def test_omsimulator_converts_the_units_the_ssd_declares_as_legsim_does(
        legsim, plant_fmu, partner_fmu, read_results, tmp_path):
    """OMSimulator converts between the units the SSD's connectors declare (ssc:Real unit,
    ssd:Units), legsim between the FMUs' own: with the two declaring the same units the runs
    agree, OMSimulator's plant first as `--coupling gauss-seidel` (test_omsimulator.py), to its
    result file's 12 digits. Measured with the OMSimulator of ../shared: it applies no
    ssc:LinearTransformation and converts nothing without the SSD's units (its runs of those
    systems are legsim's --no-unit-conversion run to 5e-11): the SSD here declares them."""
    from test_omsimulator import OMS, read_result, run_oms
    if not OMS.is_file():
        pytest.skip(f"OMSimulator not found at {OMS} (../shared/tools/omsimulator)")
    ssp = pack(tmp_path / "declared.ssp", partner_fmu, plant_fmu, PLAIN, units=True)
    run_oms(OMS, tmp_path, "declared.ssp", "--mode=cs", f"--stopTime={STOP}",
            f"--stepSize={STEP}", "--resultFile=oms.csv")
    theirs = read_result(tmp_path / "oms.csv", STOP)
    out = tmp_path / "legsim.csv"
    subprocess.run([str(legsim), "run", str(ssp), "--coupling", "gauss-seidel", "--record",
                    "controller.AnkleAngle,plant.ankle_angle,controller.MotorTorque", "--out",
                    str(out)], check=True, capture_output=True)
    ours = read_results(out)
    for column in ["controller.AnkleAngle", "plant.ankle_angle", "controller.MotorTorque"]:
        x = ours[column]
        y = theirs["partner.partner." + column][:len(x)]
        scale = max(1.0, float(np.max(np.abs(x))))
        err = float(np.max(np.abs(x - y)))
        print(f"OMSimulator {column}: {err:.3g} of {scale:.4g}")
        assert err <= 1e-9 * scale, (column, err, scale)


def test_units_of_different_quantities_are_refused_by_name(
        legsim, plant_fmu, partner_fmu, tmp_path):
    mixed = pack(tmp_path / "mixed.ssp", partner_fmu, plant_fmu, [
        connection("plant", "heel_force", "controller", "AnkleAngle"),
    ])
    p = subprocess.run([str(legsim), "run", str(mixed), "--out", str(tmp_path / "m.csv")],
                       capture_output=True, text=True)
    assert p.returncode != 0, p.stderr
    assert "heel_force is in N (kg.m.s-2) and AnkleAngle in deg (rad)" in p.stderr, p.stderr
    assert "different quantities" in p.stderr, p.stderr
    # Switched off, the values pass as they are.
    subprocess.run([str(legsim), "run", str(mixed), "--out", str(tmp_path / "m.csv"),
                    "--no-unit-conversion", "--stop-time", "0.01"], check=True,
                   capture_output=True)


def test_a_transformation_on_another_type_or_a_mapping_is_refused_by_name(
        legsim, controller_fmu, plant_fmu, tmp_path):
    bad = pack(tmp_path / "mapping.ssp", controller_fmu, plant_fmu, [
        connection("plant", "ankle_angle", "controller", "ankle_angle").replace(
            "/>", '>\n        <ssc:IntegerMappingTransformation/>\n      </ssd:Connection>'),
    ])
    p = subprocess.run([str(legsim), "run", str(bad), "--out", str(tmp_path / "x.csv")],
                       capture_output=True, text=True)
    assert p.returncode != 0 and "IntegerMappingTransformation is not supported" in p.stderr, \
        p.stderr
    garbage = pack(tmp_path / "garbage.ssp", controller_fmu, plant_fmu, [
        connection("plant", "ankle_angle", "controller", "ankle_angle", 1.0).replace(
            'factor="1.0"', 'factor="fast"'),
    ])
    p = subprocess.run([str(legsim), "run", str(garbage), "--out", str(tmp_path / "y.csv")],
                       capture_output=True, text=True)
    assert p.returncode != 0 and 'factor="fast" is not a finite number' in p.stderr, p.stderr


MAPPING = """# contract name = the partner FMU's variable (legsim device --mapping takes the same file)
ankle_angle = "AnkleAngle"
ankle_velocity = "AnkleVelocity"
heel_force = "HeelLoad"
ankle_torque = "MotorTorque"
phase = "GaitPhase"
stiffness = "Stiffness"
damping = "Damping"
theta_eq = "EqAngle"
stride_period = "StridePeriod"
"theta_eq[1]" = "ThetaEq1"
torque_limit = "TorqueLimit"
"""
# `legsim run treadmill.ssp --controller PartnerController.fmu` against the shipped controller
# over 3 s of the default system (set B worn by the neuromuscular subject adapted to it),
# each signal's largest difference relative to max(1, max |signal|): measured 3.6e-10 at most
# (plant.applied_torque; ankle angle 5.8e-12, the controller's torque 4.4e-12): the partner's
# degrees round trip (x 180/pi, then to_radians) changes last bits, which the whole body's foot
# contacts amplify as in the cross-checks (test_master_crosscheck.py).
PARTNER_TOLERANCE = 1e-8


def test_a_partner_controller_in_the_treadmill_under_the_contracts_names(
        legsim, treadmill_ssp, partner_fmu, read_results, tmp_path):
    """`--controller FILE.fmu --mapping FILE.toml` puts the partner in the treadmill's
    `controller`: the system keeps the contract's names (its connections, B_tuned's parameters,
    the CSV's columns, in the contract's units), the mapping says the partner's. Its own values
    are set B's: the parameters B_tuned.ssv sets that it lacks are reported, not set, and the
    run equals the shipped controller's."""
    mapping = tmp_path / "partner.toml"
    mapping.write_text(MAPPING)
    si = run(legsim, treadmill_ssp, tmp_path / "si.csv", read_results, "--stop-time", "3")
    p = subprocess.run([str(legsim), "run", str(treadmill_ssp), "--stop-time", "3",
                        "--controller", str(partner_fmu), "--mapping", str(mapping),
                        "--out", str(tmp_path / "partner.csv")], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "plant.thigh_angle -> controller.thigh_angle: left out" in p.stderr, p.stderr
    assert "not set (a binding's parameters" in p.stderr and "controller.k[0]" in p.stderr
    assert "controller.theta_eq[1]: -0.2617 rad set as -14.99430549857364" in p.stderr, p.stderr
    partner = read_results(tmp_path / "partner.csv")
    for column in ["plant.ankle_angle", "plant.heel_force", "plant.applied_torque",
                   "controller.ankle_torque", "controller.phase", "controller.stiffness",
                   "controller.damping", "controller.theta_eq"]:
        x, y = si[column], partner[column]
        scale = max(1.0, float(np.max(np.abs(x))))
        err = float(np.max(np.abs(x - y)))
        print(f"partner {column}: {err:.3g} of {scale:.4g}")
        assert err <= PARTNER_TOLERANCE * scale, (column, err, scale)
    # A --param the partner cannot take is an error that names it (never skipped).
    bad = subprocess.run([str(legsim), "run", str(treadmill_ssp), "--stop-time", "0.01",
                          "--controller", str(partner_fmu), "--mapping", str(mapping),
                          "--param", "controller.k[0]=1", "--out", str(tmp_path / "x.csv")],
                         capture_output=True, text=True)
    assert bad.returncode != 0 and "k[0]" in bad.stderr, bad.stderr


def test_the_demo_with_the_partner_reproduces_set_b(legsim, partner_fmu, read_results,
                                                    tmp_path):
    """`legsim demo --controller`: on the prescribed limb the partner's set B equals the
    shipped controller's to 1e-9 of each signal's range (measured 2.4e-13; push-off power
    180.19805206295817 W against ...806). On the neuromuscular subject the two runs part from
    the last bits (the degrees round trip): 1e-12 of the ankle angle at 1.5 s, 1e-9 at 3.8 s,
    1e-6 at 5.0 s, 1e-3 at 11.5 s, a heel strike a step apart at 13 s: the whole body's walk
    grows a last-bit difference about a thousandfold every 1.2 s, as between two masters
    (test_master_crosscheck.py), so there the demo's numbers agree as gaits, not as bits."""
    from conftest import prescribed_limb_args
    mapping = tmp_path / "partner.toml"
    mapping.write_text(MAPPING)
    common = ["demo", "--no-build", "--paper-only", "--set", "B", "--strides", "6",
              "--average-last", "4", *prescribed_limb_args()]
    ours, theirs = tmp_path / "ours", tmp_path / "partner"
    subprocess.run([str(legsim), *common, "--out", str(ours)], check=True, capture_output=True,
                   cwd=ROOT)
    subprocess.run([str(legsim), *common, "--out", str(theirs), "--controller", str(partner_fmu),
                    "--mapping", str(mapping)], check=True, capture_output=True, cwd=ROOT)
    import json

    a, b = read_results(ours / "results_B.csv"), read_results(theirs / "results_B.csv")
    assert len(a["time"]) == len(b["time"])
    shared = [c for c in a if c in b]
    assert len(shared) >= len(a) - 3  # the partner lacks the three condition flags
    for c in shared:
        scale = max(1.0, float(np.max(np.abs(a[c]))))
        assert np.max(np.abs(a[c] - b[c])) <= 1e-9 * scale, c
    summary = json.loads((theirs / "summary.json").read_text())
    assert summary["metadata"]["controller"]["fmu"].endswith("PartnerController.fmu")
    power = [json.loads((d / "summary.json").read_text())["sets"]["B"]["power"]["peak_push_off_w"]
             for d in (ours, theirs)]
    assert abs(power[0] - power[1]) <= 1e-9 * abs(power[0]), power
