"""The packaged FMU binaries load on older Linux: built for the manylinux2014 baseline
(`legsim fmu --portable`: cargo-zigbuild, target x86_64-unknown-linux-gnu.2.17), they need
no GLIBC symbol version above 2.17 and link nothing but the C runtime libraries.

`objdump -T` lists the dynamic symbols with the version each needs (GLIBC_2.x, GCC_x.y for
libgcc_s, ...); `readelf -d` the NEEDED libraries.
"""

import os
import re
import shutil
import subprocess
import zipfile

import pytest

GLIBC_BASELINE = (2, 17)  # manylinux2014
ALLOWED_NEEDED = re.compile(
    r"^(libc\.so\.6|libm\.so\.6|libpthread\.so\.0|libdl\.so\.2|libgcc_s\.so\.1|"
    r"ld-linux-x86-64\.so\.2)$"
)
MODELS = ["ImpedanceController", "ProsthesisPlant"]


def _tool(name):
    path = shutil.which(name)
    if path is None:
        pytest.fail(f"{name} not found (Debian package binutils)")
    return path


@pytest.fixture(scope="module", params=MODELS)
def binary(request, fmu_dir, tmp_path_factory):
    model = request.param
    fmu = fmu_dir / f"{model}.fmu"
    out = tmp_path_factory.mktemp(model)
    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
        so = f"binaries/linux64/{model}.so"
        assert so in names, names
        z.extract(so, out)
    return out / so


def glibc_versions(so):
    text = subprocess.run([_tool("objdump"), "-T", str(so)], check=True,
                          capture_output=True, text=True).stdout
    return sorted({tuple(int(x) for x in m.split(".")) for m in
                   re.findall(r"\bGLIBC_([0-9]+(?:\.[0-9]+)+)\b", text)})


def needed(so):
    text = subprocess.run([_tool("readelf"), "-d", str(so)], check=True,
                          capture_output=True, text=True).stdout
    return re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", text)


def test_highest_glibc_symbol_version_is_the_baseline(binary):
    versions = glibc_versions(binary)
    assert versions, "no GLIBC symbol versions found: is this an x86-64 glibc binary?"
    highest = max(versions)
    assert highest <= GLIBC_BASELINE, (
        f"{binary.name} needs GLIBC_{'.'.join(map(str, highest))} > 2.17: package with "
        "`legsim fmu --out DIR --portable` (cargo-zigbuild, x86_64-unknown-linux-gnu.2.17)"
    )


def test_links_only_the_c_runtime(binary):
    libs = needed(binary)
    assert "libc.so.6" in libs, libs
    extra = [lib for lib in libs if not ALLOWED_NEEDED.match(lib)]
    assert extra == [], f"{binary.name} links {extra} beyond the C runtime"


def test_is_an_x86_64_shared_object(binary):
    header = binary.read_bytes()[:20]
    assert header[:4] == b"\x7fELF" and header[4] == 2, "not a 64-bit ELF"
    assert int.from_bytes(header[16:18], "little") == 3, "not a shared object (ET_DYN)"
    assert int.from_bytes(header[18:20], "little") == 62, "not x86-64 (EM_X86_64)"


PLATFORM_FILES = {"linux64": "so", "win64": "dll", "darwin64": "dylib", "aarch64-linux": "so"}


def _platforms(fmu):
    with zipfile.ZipFile(fmu) as z:
        return {n.split("/")[1]: n for n in z.namelist()
                if n.startswith("binaries/") and n.count("/") >= 2 and not n.endswith("/")}


def test_the_archives_carry_each_platform_in_its_folder(fmu_dir):
    """linux64 always; the others as `--platforms` packaged them (tests/run: win64 too;
    tests/platforms, LEGSIM_CROSS_SUITE=1: all four), each named `<modelIdentifier>.<ext>` in
    FMI 2.0's folder (FMI 3.0's for ARM Linux)."""
    for model in MODELS:
        platforms = _platforms(fmu_dir / f"{model}.fmu")
        assert "linux64" in platforms, (model, platforms)
        if os.environ.get("LEGSIM_CROSS_SUITE") == "1":
            assert set(platforms) == set(PLATFORM_FILES), (model, sorted(platforms))
        for folder, name in platforms.items():
            assert folder in PLATFORM_FILES, (model, folder)
            assert name == f"binaries/{folder}/{model}.{PLATFORM_FILES[folder]}", name


def test_documentation_and_generation_tool_state_the_platforms(fmu_dir):
    for model in MODELS:
        fmu = fmu_dir / f"{model}.fmu"
        with zipfile.ZipFile(fmu) as z:
            html = z.read("documentation/index.html").decode()
            xml = z.read("modelDescription.xml").decode()
        for folder in _platforms(fmu):
            assert folder in html, (model, folder)
        # In the platform table's order (linux64, win64, darwin64, aarch64-linux).
        missing = [p for p in PLATFORM_FILES if p not in _platforms(fmu)]
        if missing:
            assert f"no binaries for {', '.join(missing)}" in html, model
        tool = re.search(r'generationTool="([^"]*)"', xml).group(1)
        assert re.search(r"rustc \d+\.\d+\.\d+: linux64", tool), tool
        if len(_platforms(fmu)) > 1:
            assert re.search(r"; rustc \d+\.\d+\.\d+: (win64|darwin64|aarch64-linux)", tool), tool
        assert "glibc 2.17" in html, (
            f"{model}: the documentation does not state the glibc 2.17 baseline "
            "(packaged without --portable?)"
        )
