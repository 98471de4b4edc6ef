"""Connection transformations (issue 33, item 5): another lab's controller in degrees on our
plant in radians, through `ssc:LinearTransformation` in the SSD.

The partner test FMU (target/test-fmus/PartnerController.fmu: our controller law under other
names, angles in degrees, test-fmus/models/src/partner.rs) gets the plant's ankle angle and
velocity through `factor="57.29577951308232"` (180/pi). Run by `legsim run`, that system equals
the SI system with our ImpedanceController (both at their FMUs' defaults: set B on the prescribed
residual limb), and libcosim, which implements the same transformation, gives the same run.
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
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="{stop}">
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


def connectors(element, connections):
    """The Real connectors of `element` its connections name (libcosim resolves a connection
    through its components' declared connectors)."""
    found = []
    for c in connections:
        attrs = dict(part.split("=", 1) for part in c.split()[1:5])
        for end, kind in (("start", "output"), ("end", "input")):
            if attrs[f"{end}Element"].strip('"') == element:
                name = attrs[f"{end}Connector"].strip('"/>')
                found.append(f'          <ssd:Connector name="{name}" kind="{kind}"><ssc:Real/>'
                             "</ssd:Connector>")
    return "\n".join(found)


def pack(path, controller_fmu, plant_fmu, connections):
    ssd = SSD.format(controller=controller_fmu.name, connections="\n".join(connections),
                     controller_connectors=connectors("controller", connections),
                     plant_connectors=connectors("plant", connections), stop=STOP, step=STEP)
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
    lc = pytest.importorskip("libcosimpy.CosimExecution")
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    _, degrees = systems
    ours = run(legsim, degrees, tmp_path / "degrees.csv", read_results,
               "--record", "controller.AnkleAngle,plant.ankle_torque,plant.ankle_angle")
    log_output_level(CosimLogLevel.ERROR)
    execution = lc.CosimExecution.from_ssp_file(str(degrees))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    index = {i.name.decode(): i.index for i in execution.slave_infos()}
    refs = {n: {v.name.decode(): v.reference for v in execution.slave_variables(i)}
            for n, i in index.items()}
    # The inputs as set (the transformed angle, the torque the controller commanded) and an
    # output of the plant.
    columns = [("controller", "AnkleAngle"), ("plant", "ankle_torque"), ("plant", "ankle_angle")]
    rows = []
    for _ in range(int(round(STOP / STEP))):
        assert execution.step()
        rows.append([observer.last_real_values(index[i], [refs[i][v]])[0] for i, v in columns])
    theirs = np.array(rows)
    # libcosim's sample i holds the outputs after its step to (i + 1) h, legsim's row i + 1, and
    # the inputs as set before it, legsim's row i (test_master_crosscheck.py, Jacobi).
    expected = [ours["controller.AnkleAngle"][:-1], ours["plant.ankle_torque"][:-1],
                ours["plant.ankle_angle"][1:]]
    for k, x in enumerate(expected):
        scale = max(1.0, float(np.max(np.abs(x))))
        err = float(np.max(np.abs(theirs[:, k] - x)))
        print(f"libcosim {'.'.join(columns[k])}: {err:.3g} of {scale:.4g}")
        assert err <= 1e-9 * scale, (columns[k], err, scale)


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
