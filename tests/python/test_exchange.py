"""Exchanging the FMUs and the treadmill system with partner labs.

- self-description: modelDescription.xml metadata and documentation/index.html;
- `legsim info` on the FMUs, on a foreign FMI 2.0 FMU and on treadmill.ssp;
- the .ssv round trip through a text editor and `legsim run`, and the refusal of malformed
  files and unknown names;
- the .ssd and .ssv files against the SSP 1.0 XML schemas (fmpy ships them);
- the FMI cross-check layout of tools/crosscheck, imported by fmpy and validated with fmpy's
  vendor-repository validator.
"""

import csv
import datetime
import io
import json
import pathlib
import re
import subprocess
import sys
import zipfile

import fmpy
import pytest
from fmpy import read_model_description
from lxml import etree

from conftest import ROOT

MODELS = ["ImpedanceController", "ProsthesisPlant"]
SSP_SCHEMA = pathlib.Path(fmpy.__file__).parent / "ssp" / "schema"
SSD_XSD = SSP_SCHEMA / "SystemStructureDescription.xsd"  # SSP 1.0 (the 1.1 one is ...11.xsd)
SSV_XSD = SSP_SCHEMA / "SystemStructureParameterValues.xsd"


def run(legsim, *args, check=True):
    result = subprocess.run([str(legsim), *map(str, args)], capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"legsim {' '.join(map(str, args))} failed:\n{result.stderr}")
    return result


# --- self-description ---------------------------------------------------------------------------

@pytest.mark.parametrize("model", MODELS)
def test_model_description_carries_the_metadata(fmu_dir, model):
    md = read_model_description(str(fmu_dir / f"{model}.fmu"), validate=True)
    for field in ["version", "author", "copyright", "license", "generationTool",
                  "generationDateAndTime", "description"]:
        assert getattr(md, field), f"{model}: {field} missing"
    assert md.generationTool.startswith("legsim-fmi2 ")
    stamp = datetime.datetime.strptime(md.generationDateAndTime, "%Y-%m-%dT%H:%M:%SZ")
    assert 2020 <= stamp.year <= 2100
    committed = (ROOT / "modelDescription" / f"{model}.xml").read_text()
    assert f'guid="{md.guid}"' in committed, "packaged and committed descriptions differ"


@pytest.mark.parametrize("model", MODELS)
def test_documentation_explains_every_variable(fmu_dir, model):
    fmu = fmu_dir / f"{model}.fmu"
    md = read_model_description(str(fmu))
    with zipfile.ZipFile(fmu) as z:
        html = z.read("documentation/index.html").decode()
    for needle in [md.guid, f"version</th><td>{md.version}", md.license,
                   "Interface versioning", "start (default)", "positive"]:
        assert needle in html, f"{model}: {needle!r} not in the documentation"
    assert re.search(r"Anil Kumar|Winter", html), "no literature reference"
    assert "<script" not in html and "http" not in html, "must be self-contained"
    rows = {m.group(1): m.group(0) for m in re.finditer(r"<tr><td><code>([^<]+)</code>.*</tr>", html)}
    for v in md.modelVariables:
        name = v.name.replace("&", "&amp;")
        assert name in rows, f"{model}: {v.name} not documented"
        if v.unit:
            assert f"<td>{v.unit}</td>" in rows[name], f"{v.name}: unit"
        if v.start is not None and v.type == "Real":
            assert repr(float(v.start)) in rows[name] or v.start in rows[name], f"{v.name}: start"


# --- legsim info ----------------------------------------------------------------------------

def carried_platforms(fmu):
    """The `binaries/` folders of an archive that hold a file (what `legsim info` lists)."""
    with zipfile.ZipFile(fmu) as z:
        return sorted({n.split("/")[1] for n in z.namelist()
                       if n.startswith("binaries/") and n.count("/") >= 2 and not n.endswith("/")})


@pytest.mark.parametrize("model", MODELS)
def test_info_reports_what_the_fmu_declares(legsim, fmu_dir, model):
    fmu = fmu_dir / f"{model}.fmu"
    md = read_model_description(str(fmu))
    info = json.loads(run(legsim, "info", fmu, "--json").stdout)
    assert info["guid"] == md.guid
    assert info["version"] == md.version and info["license"] == md.license
    assert "linux64" in info["platforms"]
    assert info["platforms"] == carried_platforms(fmu)  # as packaged (tests/platforms: all four)
    assert dict(info["co_simulation"])["modelIdentifier"] == model
    assert info["model_exchange"] is None
    by_name = {v["name"]: v for v in info["variables"]}
    assert [v["name"] for v in info["variables"]] == [v.name for v in md.modelVariables]
    for v in md.modelVariables:
        i = by_name[v.name]
        assert (i["causality"], i["variability"], i["type"]) == (v.causality, v.variability, v.type)
        assert i["unit"] == v.unit, v.name
        assert i["start"] == v.start, v.name

    text = run(legsim, "info", fmu).stdout
    for needle in [md.guid, "Co-Simulation", "linux64", md.version, md.author,
                   "canGetAndSetFMUstate", "Generation Date"]:
        assert needle in text, needle
    lines = {line.split()[0]: line for line in text.splitlines()[1:] if line.startswith("  ")
             and line.split()}
    for v in md.modelVariables:
        assert v.name in lines, v.name
        assert v.causality in lines[v.name].split(), v.name
        if v.unit:
            assert v.unit in lines[v.name].split(), v.name


FOREIGN_MD = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Foreign" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}"
  author="someone else" version="3.1" generationTool="another tool" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="ForeignME" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="ForeignCS" canHandleVariableCommunicationStepSize="true"/>
  <TypeDefinitions><SimpleType name="Mode"><Enumeration><Item name="a" value="1"/></Enumeration></SimpleType></TypeDefinitions>
  <DefaultExperiment stopTime="3"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="local" initial="exact"><Real start="1" unit="m"/></ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="1"><Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="2" causality="parameter" variability="fixed"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="3" causality="parameter" variability="fixed"><String start="hello"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="4" causality="input"><Real start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Derivatives><Unknown index="2"/></Derivatives></ModelStructure>
</fmiModelDescription>
"""


def test_info_reads_any_fmi2_fmu(legsim, tmp_path):
    fmu = tmp_path / "Foreign.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.writestr("modelDescription.xml", FOREIGN_MD)
        z.writestr("binaries/win64/ForeignCS.dll", b"")
        z.writestr("binaries/darwin64/ForeignCS.dylib", b"")
        z.writestr("sources/model.c", "")
    info = json.loads(run(legsim, "info", fmu, "--json").stdout)
    assert info["platforms"] == ["c-code", "darwin64", "win64"]
    assert dict(info["model_exchange"])["modelIdentifier"] == "ForeignME"
    assert info["continuous_states"] == 1
    types = {v["name"]: (v["type"], v["causality"], v["start"]) for v in info["variables"]}
    assert types == {"x": ("Real", "local", "1"), "der(x)": ("Real", "local", None),
                     "mode": ("Enumeration", "parameter", "1"),
                     "label": ("String", "parameter", "hello"), "u": ("Real", "input", "0")}
    text = run(legsim, "info", fmu).stdout
    assert "Co-Simulation, Model Exchange" in text and "c-code, darwin64, win64" in text

    old = tmp_path / "Old.fmu"
    with zipfile.ZipFile(old, "w") as z:
        z.writestr("modelDescription.xml", FOREIGN_MD.replace('fmiVersion="2.0"', 'fmiVersion="1.0"'))
    result = run(legsim, "info", old, check=False)
    assert result.returncode != 0 and "1.0" in result.stderr and "FMI 2.0" in result.stderr


def test_info_reports_the_system_and_its_parameter_sets(legsim, treadmill_ssp):
    info = json.loads(run(legsim, "info", treadmill_ssp, "--json").stdout)
    assert [c["name"] for c in info["components"]] == ["controller", "plant"]
    for c in info["components"]:
        assert "linux64" in c["fmu"]["platforms"] and c["fmu"]["guid"].startswith("{")
    sets = [(p["name"], p["bound_on"]) for p in info["parameter_sets"]]
    assert ("gait", "system") in sets
    controller_sets = [n for n, on in sets if on == "controller"]
    assert len(controller_sets) == 8 and controller_sets[0] == "B_tuned"
    # SSP 1.0: the SSD binds B_tuned only; the seven others are alternatives beside it. The
    # plant: the subject adapted to B, those adapted to A, C and D beside it.
    defaults = [(p["name"], p["bound_on"]) for p in info["parameter_sets"] if p["default"]]
    assert defaults == [("gait", "system"), ("B_tuned", "controller"), ("B_tuned", "plant")], \
        defaults
    plant_sets = [n for n, on in sets if on == "plant"]
    assert plant_sets == ["B_tuned", "A_tuned", "C_tuned", "D_tuned"], plant_sets
    assert info["default_experiment"]["stop_time"] == 32.0  # 20 strides of the subject adapted to B (1.595 s) and the closing heel strike
    text = run(legsim, "info", treadmill_ssp).stdout
    for needle in ["Parameter Sets", "A_tuned", "plant.ankle_angle -> controller.ankle_angle",
                   "resources/ImpedanceController.fmu"]:
        assert needle in text, needle
    values = run(legsim, "info", treadmill_ssp, "--parameters").stdout
    assert "k[0] = " in values


# --- .ssv round trip --------------------------------------------------------------------------

@pytest.fixture()
def unpacked_ssp(treadmill_ssp, tmp_path):
    out = tmp_path / "treadmill"
    with zipfile.ZipFile(treadmill_ssp) as z:
        z.extractall(out)
    return out


def ssv_values(text):
    """name -> value text of every ssv:Parameter (a plain regex: what a partner sees)."""
    return dict(re.findall(r'<ssv:Parameter name="([^"]+)">\s*<ssv:\w+ value="([^"]+)"', text))


def recorded(legsim, system, set_name, names, *extra):
    out = run(legsim, "run", system, "--parameter-set", set_name, "--stop-time", "0.002",
              "--record", ",".join(f"controller.{n}" for n in names), *extra).stdout
    rows = list(csv.DictReader(io.StringIO(out)))
    return {n: rows[0][f"controller.{n}"] for n in names}


def test_ssv_is_applied_unchanged(legsim, unpacked_ssp):
    text = (unpacked_ssp / "resources" / "A_tuned.ssv").read_text()
    values = ssv_values(text)
    assert len(values) > 20
    got = recorded(legsim, unpacked_ssp, "A_tuned", list(values))
    for name, value in values.items():
        assert float(got[name]) == float(value), (name, value, got[name])


def test_ssv_edited_in_a_text_editor_round_trips(legsim, unpacked_ssp):
    path = unpacked_ssp / "resources" / "A_tuned.ssv"
    text = path.read_text()
    # What an editor session leaves: a comment, tabs, CRLF line ends, a BOM, two new values
    # typed by hand (one in exponent notation).
    original = text
    text = re.sub(r'(<ssv:Parameter name="k\[0\]">\s*<ssv:Real value=")[^"]+', r"\g<1>123.456", text)
    text = re.sub(r'(<ssv:Parameter name="gamma">\s*<ssv:Real value=")[^"]+', r"\g<1>2.5e1", text)
    assert ssv_values(text)["k[0]"] == "123.456" and ssv_values(text)["gamma"] == "2.5e1"
    assert ssv_values(original)["gamma"] != "25.0"
    text = text.replace("<ssv:Parameters>", "<!-- edited by a partner lab -->\n\t<ssv:Parameters>")
    text = text.replace("\n", "\r\n")
    path.write_bytes(b"\xef\xbb\xbf" + text.encode())  # a BOM, as Notepad writes
    got = recorded(legsim, unpacked_ssp, "A_tuned", ["k[0]", "gamma"])
    assert float(got["k[0]"]) == 123.456 and float(got["gamma"]) == 25.0
    # and the edited set repacks into an .ssp that runs the same
    repacked = unpacked_ssp.parent / "edited.ssp"
    with zipfile.ZipFile(repacked, "w", zipfile.ZIP_DEFLATED) as z:
        for f in sorted(unpacked_ssp.rglob("*")):
            if f.is_file():
                z.write(f, f.relative_to(unpacked_ssp).as_posix())
    assert recorded(legsim, repacked, "A_tuned", ["k[0]"])["k[0]"] == got["k[0]"]


@pytest.mark.parametrize("edit, named", [
    (lambda t: t.replace('name="k[0]"', 'name="k[42]"'), "k[42]"),
    (lambda t: t.replace('name="gamma"', 'name="gama"'), "gama"),
    (lambda t: re.sub(r'(name="alpha">\s*<ssv:Real value=")[^"]+', r"\g<1>0.5x", t), "alpha"),
    (lambda t: re.sub(r'(name="n_sections">\s*<ssv:Integer value=")[^"]+', r"\g<1>2.5", t),
     "n_sections"),
    (lambda t: t.replace("</ssv:Parameters>", ""), "A_tuned.ssv"),
])
def test_malformed_ssv_is_refused_by_name(legsim, unpacked_ssp, edit, named):
    path = unpacked_ssp / "resources" / "A_tuned.ssv"
    text = path.read_text()
    edited = edit(text)
    assert edited != text, "the edit did not apply"
    path.write_text(edited)
    result = run(legsim, "run", unpacked_ssp, "--parameter-set", "A_tuned", "--stop-time", "0.002",
                 check=False)
    assert result.returncode != 0, "a malformed .ssv was accepted"
    assert named in result.stderr, result.stderr


# --- SSP 1.0 schemas ----------------------------------------------------------------------------

def schema(path):
    return etree.XMLSchema(etree.parse(str(path)))


def assert_valid(xsd, document, what):
    if not xsd.validate(document):
        raise AssertionError(f"{what} violates the SSP 1.0 schema:\n"
                             + "\n".join(str(e) for e in xsd.error_log))


def test_schemas_are_ssp_1_0():
    for path in [SSD_XSD, SSV_XSD]:
        text = path.read_text()
        assert "Version: 1.0" in text, path


def test_ssd_validates_against_the_ssp_1_0_schema(treadmill_ssp):
    xsd = schema(SSD_XSD)
    committed = etree.parse(str(ROOT / "examples" / "treadmill" / "SystemStructure.ssd"))
    assert_valid(xsd, committed, "examples/treadmill/SystemStructure.ssd")
    with zipfile.ZipFile(treadmill_ssp) as z:
        packed = etree.fromstring(z.read("SystemStructure.ssd"))
    assert_valid(xsd, packed, "the SSD in treadmill.ssp")


def test_ssv_files_validate_against_the_ssp_1_0_schema(treadmill_ssp):
    xsd = schema(SSV_XSD)
    with zipfile.ZipFile(treadmill_ssp) as z:
        names = [n for n in z.namelist() if n.endswith(".ssv")]
        assert len(names) == 13, names  # eight paper sets, gait.ssv, four adapted subjects
        for name in names:
            assert_valid(xsd, etree.fromstring(z.read(name)), name)


def test_schema_check_catches_a_broken_ssd():
    xsd = schema(SSD_XSD)
    text = (ROOT / "examples" / "treadmill" / "SystemStructure.ssd").read_bytes()
    broken = text.replace(b'kind="input"', b'kind="in"', 1)
    assert not xsd.validate(etree.fromstring(broken))


# --- FMI cross-check ----------------------------------------------------------------------------

def test_crosscheck_layout_passes_fmpy(legsim, fmu_dir, tmp_path):
    from fmpy.cross_check.validate_vendor_repo import validate_repo

    out = tmp_path / "xc"
    result = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "crosscheck"), "--out", str(out),
         "--fmu-dir", str(fmu_dir), "--legsim", str(legsim), "--fmpy-results"],
        capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    version = run(legsim, "--version").stdout.split()[-1]
    for model in MODELS:
        d = out / "fmus" / "2.0" / "cs" / "linux64" / "legsim" / version / model
        for suffix in [".fmu", "_ref.csv", "_ref.opt", "_in.csv", "_cc.sh"]:
            assert (d / f"{model}{suffix}").is_file(), (model, suffix)
        assert (d / "ReadMe.md").is_file()
        for f in d.iterdir():
            limit = 10e6 if f.suffix == ".fmu" else 1e6
            assert f.stat().st_size < limit, f
        res = (out / "results" / "2.0" / "cs" / "linux64" / "FMPy" / fmpy.__version__ / "legsim"
               / version / model)
        assert (res / "passed").is_file(), (res / "ReadMe.md").read_text()
    fmu_count, result_count, problems = validate_repo(str(out))
    assert (fmu_count, result_count) == (2, 2)
    assert problems == [], problems
