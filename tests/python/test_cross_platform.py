"""The FMUs' Windows, macOS and ARM Linux binaries (`legsim fmu --platforms all`), each
checked against the linux64 result of the same run (issue 31).

- Windows: a C driver (tests/cross/fmi_loop.c) built with gcc and with MinGW-w64 plays the
  master's Jacobi loop over the FMI 2.0 C API, natively on the linux64 binaries and under wine
  on the win64 DLLs. The controller replaying the linux64 run's plant outputs is bit for bit the
  linux64 controller; the closed loop's signals agree to 1e-12 of each signal's range (the
  plant's maths library differs); misuse and a panic return their statuses and the process lives.
- ARM64 Linux: the aarch64 `legsim` (target/cross, built by tests/platforms) on the aarch64 binaries
  under qemu-user: `legsim run treadmill.ssp` on the prescribed limb equals the x86-64 run to
  the same tolerance, on the default whole body to the bound its amplification allows, and
  `legsim device --sil` completes with no fault.
- macOS, which cannot run here: static checks of the universal darwin64 dylib and of FMI 3.0's
  two per-architecture folders: the exports, the minimum OS, the linked libraries, the slices and
  the ad-hoc code signature (every page hash recomputed).

Each test skips, saying why, where its tools or the cross-built binaries are absent: tests/run
builds the Windows binaries (its smoke), tests/platforms builds every platform's and sets
LEGSIM_CROSS_SUITE=1, under which an absent binary or tool fails the test instead.
"""

import csv
import hashlib
import json
import os
import pathlib
import re
import shutil
import struct
import subprocess
import xml.etree.ElementTree as ET
import zipfile

import pytest
from conftest import prescribed_limb_args

ROOT = pathlib.Path(__file__).resolve().parents[2]
DRIVER = ROOT / "tests" / "cross" / "fmi_loop.c"
STAND_IN = ROOT / "tests" / "cross" / "bcryptprimitives.c"
CROSS = ROOT / "target" / "cross"
MODELS = ["ImpedanceController", "ProsthesisPlant"]
# The closed loop of examples/treadmill: (from, from connector, to connector).
LOOP = [
    ("plant", "ankle_angle", "ankle_angle"),
    ("plant", "ankle_velocity", "ankle_velocity"),
    ("plant", "heel_force", "heel_force"),
    ("plant", "thigh_angle", "thigh_angle"),
    ("controller", "ankle_torque", "ankle_torque"),
]
RANGE_TOLERANCE = 1e-12


def _absent(reason):
    """Skips (tests/run) or, in the cross-platform suite (tests/platforms), fails."""
    if os.environ.get("LEGSIM_CROSS_SUITE") == "1":
        pytest.fail(f"{reason}: the cross-platform suite needs it")
    pytest.skip(f"{reason} (tests/platforms builds every platform)")


def _need(*tools):
    missing = [t for t in tools if shutil.which(t) is None]
    if missing:
        _absent(f"{', '.join(missing)} not installed")


def _unpacked(fmu, folder, tmp_path_factory):
    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
        if not any(n.startswith(f"binaries/{folder}/") for n in names):
            _absent(f"{fmu.name} has no binaries/{folder}")
        out = tmp_path_factory.mktemp(fmu.stem)
        z.extractall(out)
    return out


def _description(root):
    xml = ET.parse(root / "modelDescription.xml").getroot()
    guid = xml.get("guid") or xml.get("instantiationToken")
    refs = {v.get("name"): int(v.get("valueReference"))
            for v in xml.iter() if v.get("valueReference") is not None}
    return guid, refs


@pytest.fixture(scope="module")
def unpacked(fmu_dir, tmp_path_factory):
    return {m: _unpacked(fmu_dir / f"{m}.fmu", "win64", tmp_path_factory) for m in MODELS}


def _connections(unpacked):
    _, c = _description(unpacked["ImpedanceController"])
    _, p = _description(unpacked["ProsthesisPlant"])
    out = []
    for source, start, end in LOOP:
        if source == "plant":
            out.append(f"p{p[start]}:c{c[end]}")
        else:
            out.append(f"c{c[start]}:p{p[end]}")
    return out


@pytest.fixture(scope="module")
def drivers(tmp_path_factory):
    """fmi_loop built natively and for Windows, with the test-only bcryptprimitives stand-in."""
    _need("gcc", "x86_64-w64-mingw32-gcc", "wine")
    out = tmp_path_factory.mktemp("drivers")
    subprocess.run(["gcc", "-O1", "-Wall", "-Werror", "-o", out / "fmi_loop", DRIVER, "-ldl"],
                   check=True)
    subprocess.run(["x86_64-w64-mingw32-gcc", "-O1", "-Wall", "-Werror", "-o",
                    out / "fmi_loop.exe", DRIVER], check=True)
    subprocess.run(["x86_64-w64-mingw32-gcc", "-shared", "-O1", "-o",
                    out / "bcryptprimitives.dll", STAND_IN, "-ladvapi32"], check=True)
    return out


def _wine_env(tmp_path_factory):
    env = dict(os.environ)
    env["WINEPREFIX"] = str(tmp_path_factory.getbasetemp() / "wineprefix")
    env["WINEDEBUG"] = "-all"
    return env


def _wine(drivers, args, tmp_path_factory, **kwargs):
    return subprocess.run(["wine", str(drivers / "fmi_loop.exe"), *map(str, args)],
                          env=_wine_env(tmp_path_factory), capture_output=True, text=True,
                          timeout=600, **kwargs)


def _lib(root, folder, model, ext):
    return root / "binaries" / folder / f"{model}.{ext}"


def _loop_args(unpacked, folder, ext, out):
    c, p = unpacked["ImpedanceController"], unpacked["ProsthesisPlant"]
    return ["loop", _lib(c, folder, "ImpedanceController", ext), _description(c)[0],
            _lib(p, folder, "ProsthesisPlant", ext), _description(p)[0], "3", "0.001", out,
            *_connections(unpacked)]


def _columns(path):
    """A CSV's columns by name (the driver's, or `legsim run`'s without its `#` lines)."""
    lines = [l for l in path.read_text().splitlines() if not l.startswith("#")]
    rows = list(csv.reader(lines))
    return {name: [float(r[i]) for r in rows[1:]] for i, name in enumerate(rows[0])}


def _worst_relative_difference(a, b):
    """The largest difference of any column, relative to that column's range in `a`."""
    assert a.keys() == b.keys()
    worst = (0.0, None)
    for name in a:
        x, y = a[name], b[name]
        assert len(x) == len(y), name
        span = (max(x) - min(x)) or 1.0
        diff = max(abs(p - q) for p, q in zip(x, y)) / span
        worst = max(worst, (diff, name), key=lambda w: w[0])
    return worst


@pytest.fixture(scope="module")
def linux64_loop(unpacked, drivers, tmp_path_factory):
    out = tmp_path_factory.mktemp("linux64") / "loop.csv"
    subprocess.run([drivers / "fmi_loop", *map(str, _loop_args(unpacked, "linux64", "so", out))],
                   check=True, timeout=600)
    return out


def test_windows_dlls_export_the_fmi2_functions_alone(unpacked):
    _need("x86_64-w64-mingw32-objdump")
    for model, root in unpacked.items():
        dll = _lib(root, "win64", model, "dll")
        table = subprocess.run(["x86_64-w64-mingw32-objdump", "-p", str(dll)], check=True,
                               capture_output=True, text=True).stdout
        exports = table.split("[Ordinal/Name Pointer] Table")[1].split("\n\n")[0]
        names = re.findall(r"\]\s+(\S+)", exports)
        assert len(names) == 34 and all(n.startswith("fmi2") for n in names), (model, names)


def test_windows_closed_loop_equals_linux64(unpacked, drivers, linux64_loop, tmp_path_factory):
    out = tmp_path_factory.mktemp("win64") / "loop.csv"
    args = _loop_args(unpacked, r"win64", "dll", out)
    run = _wine(drivers, args, tmp_path_factory, cwd=drivers)
    assert run.returncode == 0, run.stderr[-2000:]
    native, windows = _columns(linux64_loop), _columns(out)
    assert len(native["time"]) == 3001
    diff, column = _worst_relative_difference(native, windows)
    assert diff <= RANGE_TOLERANCE, f"{column} differs by {diff:.2e} of its range"


def test_windows_controller_is_bit_for_bit_linux64s(unpacked, drivers, linux64_loop,
                                                    tmp_path_factory):
    """Fed the linux64 run's plant outputs, the win64 controller gives the very same torque."""
    c = unpacked["ImpedanceController"]
    out = tmp_path_factory.mktemp("replay") / "replay.csv"
    args = ["replay", _lib(c, "win64", "ImpedanceController", "dll"), _description(c)[0],
            linux64_loop, "3", "0.001", out, *_connections(unpacked)]
    run = _wine(drivers, args, tmp_path_factory, cwd=drivers)
    assert run.returncode == 0, run.stderr[-2000:]
    assert out.read_bytes() == linux64_loop.read_bytes()


def test_windows_misuse_returns_the_statuses_linux64_does(unpacked, drivers, tmp_path_factory):
    c = unpacked["ImpedanceController"]
    guid, refs = _description(c)
    for folder, ext in [("linux64", "so"), ("win64", "dll")]:
        args = ["misuse", _lib(c, folder, "ImpedanceController", ext), guid, refs["ankle_torque"]]
        if folder == "linux64":
            run = subprocess.run([drivers / "fmi_loop", *map(str, args)], capture_output=True,
                                 text=True, timeout=60)
            native = run.stdout
        else:
            run = _wine(drivers, args, tmp_path_factory, cwd=drivers)
            assert run.stdout.replace("\r\n", "\n") == native
        assert run.returncode == 0, run.stdout + run.stderr[-2000:]
        assert "the process lived" in run.stdout


def test_a_panicking_windows_fmu_returns_an_error_and_the_process_lives(drivers, tmp_path_factory):
    """The Faulty test FMU (test-fmus/faulty), cross-built by tests/run, panics in its step."""
    dll = CROSS / "x86_64-pc-windows-gnu" / "release" / "legsim_test_fmu_faulty.dll"
    described = ROOT / "target" / "test-fmus" / "Faulty.fmu"
    if not dll.is_file() or not described.is_file():
        _absent(f"{dll} or {described} not built")
    root = tmp_path_factory.mktemp("faulty")
    zipfile.ZipFile(described).extractall(root)
    guid, refs = _description(root)
    run = _wine(drivers, ["panic", dll, guid, refs["mode"], refs["fail_time"]], tmp_path_factory,
                cwd=drivers)
    assert run.returncode == 0, run.stdout + run.stderr[-2000:]
    # fmi2Error (3) for the step that panicked and for the next call, the instance in its error
    # state, both said through the master's logger, and the process goes on.
    assert "panicking FMU: status 3" in run.stdout and "after it: status 3" in run.stdout
    assert "panic: injected panic" in run.stderr and "in the error state" in run.stderr, \
        run.stderr[-2000:]
    assert "illegal call sequence" in run.stderr, run.stderr[-2000:]
    assert "the process lived" in run.stdout


# ARM64 Linux under qemu-user.

QEMU_SYSROOT = "/usr/aarch64-linux-gnu"


@pytest.fixture(scope="module")
def aarch64_legsim():
    _need("qemu-aarch64")
    exe = CROSS / "aarch64-unknown-linux-gnu" / "release" / "legsim"
    if not exe.is_file():
        _absent(f"{exe} not built")
    return exe


def _qemu(exe, *args, **kwargs):
    return subprocess.run(["qemu-aarch64", "-L", QEMU_SYSROOT, str(exe), *map(str, args)],
                          capture_output=True, text=True, timeout=900, **kwargs)


def _fmi3_treadmill():
    fmi3 = os.environ.get("LEGSIM_FMI3_FMU_DIR")
    path = pathlib.Path(fmi3) / "treadmill.ssp" if fmi3 else None
    if path is None or not path.is_file():
        _absent("no FMI 3.0 treadmill.ssp in LEGSIM_FMI3_FMU_DIR")
    return path


# The whole body (treadmill.ssp's default, the neuromuscular subject) amplifies the maths
# libraries' last-bit differences over a run as it amplifies the masters' clocks' (measured over
# 3 s: 7.2e-10 of the intact ball force's range); on the prescribed limb the runs are identical (0.0).
WHOLE_BODY_TOLERANCE = 1e-7


@pytest.mark.parametrize("subject", ["prescribed", "default"])
@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_aarch64_legsim_runs_the_treadmill_as_x86_64_does(legsim, treadmill_ssp, aarch64_legsim,
                                                          tmp_path, version, subject):
    if version == "3.0":
        treadmill_ssp = _fmi3_treadmill()
    with zipfile.ZipFile(treadmill_ssp) as ssp:
        fmus = [n for n in ssp.namelist() if n.endswith(".fmu")]
        assert fmus, ssp.namelist()
        for name in fmus:
            with ssp.open(name) as inner, zipfile.ZipFile(inner) as fmu:
                if not any(n.startswith("binaries/aarch64-linux/") for n in fmu.namelist()):
                    _absent(f"{name} in {treadmill_ssp} has no aarch64-linux binary")
    native, arm = tmp_path / "x86_64.csv", tmp_path / "aarch64.csv"
    params = prescribed_limb_args() if subject == "prescribed" else []
    subprocess.run([str(legsim), "run", str(treadmill_ssp), "--stop-time", "3", *params,
                    "--out", str(native)], check=True, capture_output=True)
    run = _qemu(aarch64_legsim, "run", treadmill_ssp, "--stop-time", "3", *params, "--out", arm)
    assert run.returncode == 0, run.stderr[-2000:]
    a, b = _columns(native), _columns(arm)
    assert len(a["time"]) > 2000
    diff, column = _worst_relative_difference(a, b)
    tolerance = RANGE_TOLERANCE if subject == "prescribed" else WHOLE_BODY_TOLERANCE
    print(f"aarch64 vs x86_64, {subject}: {column} differs by {diff:.2e} of its range")
    assert diff <= tolerance, f"{column} differs by {diff:.2e} of its range"


def test_aarch64_device_runtime_completes_without_a_fault(controller_fmu, plant_fmu,
                                                          aarch64_legsim, tmp_path):
    for fmu in (controller_fmu, plant_fmu):
        with zipfile.ZipFile(fmu) as z:
            if not any(n.startswith("binaries/aarch64-linux/") for n in z.namelist()):
                _absent(f"{fmu.name} has no aarch64-linux binary")
    report = tmp_path / "report.json"
    run = _qemu(aarch64_legsim, "device", "--controller", controller_fmu, "--sil", plant_fmu,
                "--as-fast-as-possible", "--duration", "3", "--report", report)
    assert run.returncode == 0, run.stderr[-2000:]
    summary = json.loads(report.read_text())
    assert summary["fault_count"] == 0, summary
    assert summary["iterations"] == 3000 and summary["stop_reason"] == "duration", summary


# macOS: static checks only (no Mac here).

FMI2_EXPORTS = 34
# Symbols the linker (the Mach-O header, __dso_handle) and the compiler runtime (the
# availability checks behind `if #available`) export from every dylib.
SYSTEM_EXPORTS = {"__mh_dylib_header", "___dso_handle", "___isOSVersionAtLeast",
                  "___isPlatformVersionAtLeast"}
MINIMUM_OS = {"x86_64": "10.12", "arm64": "11.0"}
FAT_MAGIC, MH_MAGIC_64 = 0xCAFEBABE, 0xFEEDFACF
CPU = {0x01000007: "x86_64", 0x0100000C: "arm64"}
LC_CODE_SIGNATURE, CSMAGIC_CODEDIRECTORY, CS_ADHOC = 0x1D, 0xFADE0C02, 0x2


def _macho_slices(data):
    """(architecture, bytes) of each slice of a universal or thin Mach-O file."""
    (magic,) = struct.unpack(">I", data[:4])
    if magic == FAT_MAGIC:
        (count,) = struct.unpack(">I", data[4:8])
        slices = []
        for i in range(count):
            cpu, _, offset, size, _ = struct.unpack(">iiIII", data[8 + 20 * i:28 + 20 * i])
            slices.append((CPU[cpu & 0xFFFFFFFF], data[offset:offset + size]))
        return slices
    assert struct.unpack("<I", data[:4])[0] == MH_MAGIC_64, "not a 64-bit Mach-O"
    return [(CPU[struct.unpack("<I", data[4:8])[0]], data)]


def _verify_adhoc_signature(slice_bytes):
    """Recomputes every page hash of the code directory; returns its identifier."""
    ncmds, sizeofcmds = struct.unpack("<II", slice_bytes[16:24])
    at, signature = 32, None
    for _ in range(ncmds):
        cmd, size = struct.unpack("<II", slice_bytes[at:at + 8])
        if cmd == LC_CODE_SIGNATURE:
            signature = struct.unpack("<II", slice_bytes[at + 8:at + 16])
        at += size
    assert signature, "no LC_CODE_SIGNATURE"
    offset, _ = signature
    blob = slice_bytes[offset:]
    _, _, count = struct.unpack(">III", blob[:12])
    for i in range(count):
        slot, sub = struct.unpack(">II", blob[12 + 8 * i:20 + 8 * i])
        if slot == 0:  # CSSLOT_CODEDIRECTORY
            cd = blob[sub:]
            break
    else:
        raise AssertionError("no code directory")
    (magic, _, _, flags, hash_offset, ident_offset, _, n_code, code_limit, hash_size, hash_type,
     _, page_log2) = struct.unpack(">IIIIIIIIIBBBB", cd[:40])
    assert magic == CSMAGIC_CODEDIRECTORY
    assert flags & CS_ADHOC, f"not ad-hoc signed (flags {flags:#x})"
    assert (hash_type, hash_size) == (2, 32), "not SHA-256"
    page = 1 << page_log2
    assert n_code == -(-code_limit // page)
    for i in range(n_code):
        want = cd[hash_offset + 32 * i:hash_offset + 32 * (i + 1)]
        got = hashlib.sha256(slice_bytes[i * page:min((i + 1) * page, code_limit)]).digest()
        assert got == want, f"page {i} of the signed code does not match its hash"
    return cd[ident_offset:cd.index(b"\0", ident_offset)].decode()


def _llvm(tool):
    for name in (f"llvm-{tool}-22", f"llvm-{tool}"):
        if shutil.which(name):
            return name
    _absent(f"llvm-{tool} not installed (Debian package llvm-22)")


def _mac_binaries(fmu_dir, fmi3_fmu_dir, tmp_path_factory):
    found = []
    for version, folder_dir, folders in [("2.0", fmu_dir, ["darwin64"]),
                                          ("3.0", fmi3_fmu_dir, ["x86_64-darwin",
                                                                 "aarch64-darwin"])]:
        if folder_dir is None:
            continue
        for model in MODELS:
            fmu = folder_dir / f"{model}.fmu"
            with zipfile.ZipFile(fmu) as z:
                for folder in folders:
                    name = f"binaries/{folder}/{model}.dylib"
                    if name in z.namelist():
                        out = tmp_path_factory.mktemp(f"{model}-{folder}")
                        z.extract(name, out)
                        found.append((version, folder, out / name))
    return found


@pytest.fixture(scope="module")
def mac_binaries(fmu_dir, tmp_path_factory):
    fmi3 = os.environ.get("LEGSIM_FMI3_FMU_DIR")
    fmi3_dir = pathlib.Path(fmi3) if fmi3 and pathlib.Path(fmi3).is_dir() else None
    found = _mac_binaries(fmu_dir, fmi3_dir, tmp_path_factory)
    if not found:
        _absent("no darwin binaries packaged")
    return found


def test_mac_binaries_export_the_fmi_functions_and_the_systems_alone(mac_binaries):
    nm = _llvm("nm")
    for version, folder, dylib in mac_binaries:
        for arch in ["x86_64", "arm64"] if folder == "darwin64" else [None]:
            args = [nm, "-gU", str(dylib)] + ([f"--arch={arch}"] if arch else [])
            names = {line.split()[-1] for line in
                     subprocess.run(args, check=True, capture_output=True,
                                    text=True).stdout.splitlines() if line.strip()}
            prefix = "_fmi2" if version == "2.0" else "_fmi3"
            ours = {n for n in names if n.startswith(prefix)}
            assert names - ours <= SYSTEM_EXPORTS, (dylib, sorted(names - ours - SYSTEM_EXPORTS))
            if version == "2.0":
                assert len(ours) == FMI2_EXPORTS, (dylib, arch, sorted(ours))


def test_mac_binaries_have_their_slices_minimum_os_libraries_and_signature(mac_binaries):
    objdump = _llvm("objdump")
    for version, folder, dylib in mac_binaries:
        slices = _macho_slices(dylib.read_bytes())
        archs = [arch for arch, _ in slices]
        expected = {"darwin64": ["x86_64", "arm64"], "x86_64-darwin": ["x86_64"],
                    "aarch64-darwin": ["arm64"]}[folder]
        assert archs == expected, (dylib, archs)
        for arch, data in slices:
            headers = subprocess.run([objdump, "--macho", f"--arch={arch}", "--private-headers",
                                      str(dylib)], check=True, capture_output=True,
                                     text=True).stdout
            minimum = re.search(r"cmd LC_VERSION_MIN_MACOSX\n\s+cmdsize \d+\n\s+version (\S+)"
                                r"|cmd LC_BUILD_VERSION\n(?:.*\n){2}\s+sdk \S+\n\s+minos (\S+)",
                                headers)
            assert minimum, headers
            minimum = minimum.group(1) or minimum.group(2)
            assert minimum == MINIMUM_OS[arch], (dylib, arch, minimum)
            used = subprocess.run([objdump, "--macho", f"--arch={arch}", "--dylibs-used",
                                   str(dylib)], check=True, capture_output=True,
                                  text=True).stdout.splitlines()[2:]  # the file, its own id
            libraries = [line.split()[0] for line in used if line.strip()]
            assert libraries and all(l.startswith("/usr/lib/") for l in libraries), libraries
            assert "/usr/lib/libSystem.B.dylib" in libraries, libraries
            if arch == "arm64":  # Apple silicon runs signed code only
                assert _verify_adhoc_signature(data)
