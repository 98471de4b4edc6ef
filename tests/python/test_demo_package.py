"""The paper's experiment from what a lab is given (issue 33, item 1): `legsim demo --ssp FILE` on
the treadmill.ssp `legsim fmu` packed, and `legsim demo` of the executable `legsim fmu --bundle`
writes (treadmill.ssp inside it). From a directory outside the checkout, with a PATH that holds
nothing (no cargo), their results equal the checkout's demo (which packs its own from the release
binaries) byte for byte; no executable holds a path of the checkout."""

import hashlib
import json
import os
import shutil
import subprocess

import pytest

from conftest import ROOT

RUN = ["--set", "B", "--paper-only", "--strides", "4"]
RESULTS = ["results_B.csv", "results_B_adapted.csv"]


@pytest.fixture(scope="module")
def checkout_demo(legsim, tmp_path_factory):
    """The demo in the checkout, packing its own system from the release binaries."""
    ref = tmp_path_factory.mktemp("checkout_demo")
    run = subprocess.run([str(legsim), "demo", "--no-build", "--out", str(ref), *RUN],
                         cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    return ref


def lab(tmp_path):
    """A directory outside the checkout and an environment whose PATH holds nothing."""
    empty = tmp_path / "bin"
    empty.mkdir()
    elsewhere = tmp_path / "lab"
    elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("CARGO", "RUSTC", "LEGSIM_FMU_DIR")}
    env["PATH"] = str(empty)
    env["HOME"] = str(elsewhere)
    return elsewhere, env


def assert_same_results(out, ref):
    for name in RESULTS:
        assert (out / name).read_bytes() == (ref / name).read_bytes(), name


def test_the_demo_runs_from_the_package_alone(legsim, treadmill_ssp, checkout_demo, tmp_path):
    elsewhere, env = lab(tmp_path)
    run = subprocess.run([str(legsim), "demo", "--ssp", str(treadmill_ssp), "--out", "out", *RUN],
                         cwd=elsewhere, env=env, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    assert not (elsewhere / "out" / "treadmill.ssp").exists(), "packed although given a package"
    assert_same_results(elsewhere / "out", checkout_demo)


def test_a_bundled_legsim_runs_the_demo_alone(legsim, checkout_demo, tmp_path):
    made = tmp_path / "made"
    subprocess.run([str(legsim), "fmu", "--out", str(made), "--no-build", "--bundle"],
                   check=True, capture_output=True)
    elsewhere, env = lab(tmp_path)
    bundled = elsewhere / "legsim"
    shutil.copy2(made / "legsim", bundled)
    run = subprocess.run([str(bundled), "demo", "--out", "out", *RUN], cwd=elsewhere, env=env,
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    assert "inside this executable" in run.stderr, run.stderr[-2000:]
    out = elsewhere / "out"
    assert (out / "treadmill.ssp").read_bytes() == (made / "treadmill.ssp").read_bytes()
    assert_same_results(out, checkout_demo)
    # summary.json names the package the runs came from.
    package = json.loads((out / "summary.json").read_text())["metadata"]["package"]
    digest = hashlib.sha256((out / "treadmill.ssp").read_bytes()).hexdigest()
    assert package["sha256"] == digest and package["origin"] == "written by the demo", package
    # Neither the build's executable nor the bundle names the checkout (the treadmill system is
    # compiled in, the source tree found at run time).
    checkout = str(ROOT.resolve()).encode()
    for exe in (legsim, bundled):
        assert checkout not in exe.read_bytes(), f"{exe} holds {checkout!r}"


def test_a_plain_legsim_outside_the_checkout_says_what_it_needs(legsim, tmp_path):
    elsewhere, env = lab(tmp_path)
    plain = elsewhere / "legsim"
    shutil.copy2(legsim, plain)
    run = subprocess.run([str(plain), "demo", "--out", "out", *RUN], cwd=elsewhere, env=env,
                         capture_output=True, text=True, timeout=60)
    assert run.returncode != 0
    assert "cannot find legsim's source tree" in run.stderr, run.stderr
    assert "--bundle" in run.stderr and "--ssp" in run.stderr, run.stderr


def test_a_package_is_an_input_never_an_output(legsim, treadmill_ssp, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    inside = out / "treadmill.ssp"
    inside.write_bytes(treadmill_ssp.read_bytes())
    # The package inside --out is read, not replaced (the demo packs nothing with --ssp).
    run = subprocess.run([str(legsim), "demo", "--ssp", str(inside), "--out", str(out), *RUN],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    assert inside.read_bytes() == treadmill_ssp.read_bytes()
    for conflicting in (["--no-build"], ["--from-csv"], ["--system", str(ROOT / "examples" / "treadmill")]):
        bad = subprocess.run([str(legsim), "demo", "--ssp", str(inside), "--out", str(out),
                              *conflicting], capture_output=True, text=True)
        assert bad.returncode != 0 and "cannot be used with" in bad.stderr, bad.stderr
