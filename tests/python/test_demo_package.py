"""`legsim demo --ssp FILE` runs the paper's experiment from a packaged system, as a lab is given
it (issue 33, item 1): from a directory outside the checkout, with a PATH that holds nothing (no
cargo), on the treadmill.ssp `legsim fmu` packed, its results equal the checkout's demo (which
packs its own from the release binaries) byte for byte."""

import os
import subprocess

import pytest

from conftest import ROOT

RUN = ["--set", "B", "--paper-only", "--strides", "4"]


def test_the_demo_runs_from_the_package_alone(legsim, treadmill_ssp, tmp_path):
    empty = tmp_path / "bin"
    empty.mkdir()
    elsewhere = tmp_path / "lab"
    elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("CARGO", "RUSTC", "LEGSIM_FMU_DIR")}
    env["PATH"] = str(empty)
    run = subprocess.run([str(legsim), "demo", "--ssp", str(treadmill_ssp), "--out", "out", *RUN],
                         cwd=elsewhere, env=env, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    assert not (elsewhere / "out" / "treadmill.ssp").exists(), "packed although given a package"

    ref = tmp_path / "ref"
    checkout = subprocess.run([str(legsim), "demo", "--no-build", "--out", str(ref), *RUN],
                              cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert checkout.returncode == 0, checkout.stderr[-3000:]
    for name in ["results_B.csv", "results_B_adapted.csv"]:
        got, want = (elsewhere / "out" / name).read_bytes(), (ref / name).read_bytes()
        assert got == want, name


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
