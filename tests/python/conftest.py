"""Shared fixtures: where the packaged FMUs and the legsim binary are.

`tests/run` builds everything and exports LEGSIM (the release binary) and LEGSIM_FMU_DIR
(the directory `legsim fmu` packaged into). Run alone, the fixtures package the FMUs with the
release binary if it exists.
"""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = ROOT / "data"

# `--param` overrides that run treadmill.ssp with the prescribed residual limb at the FMUs'
# own defaults (the default system before issue 28): treadmill.ssp binds the neuromuscular
# subject (as legsim_test_models::harness::PRESCRIBED_LIMB).
PRESCRIBED_LIMB = ["plant.subject=0", "plant.max_substep=0.0002", "plant.variability=0",
                   "stride_period=1.3"]


def prescribed_limb_args() -> list:
    """PRESCRIBED_LIMB as `--param` arguments."""
    return [a for p in PRESCRIBED_LIMB for a in ("--param", p)]


def legsim_path() -> pathlib.Path:
    return pathlib.Path(os.environ.get("LEGSIM", ROOT / "target" / "release" / "legsim"))


@pytest.fixture(scope="session")
def legsim() -> pathlib.Path:
    path = legsim_path()
    if not path.exists():
        pytest.fail(f"legsim binary not found at {path}: run tests/run (or cargo build --release)")
    return path


@pytest.fixture(scope="session")
def fmu_dir(legsim, tmp_path_factory) -> pathlib.Path:
    env = os.environ.get("LEGSIM_FMU_DIR")
    if env and (pathlib.Path(env) / "ImpedanceController.fmu").exists():
        return pathlib.Path(env)
    out = tmp_path_factory.mktemp("fmus")
    subprocess.run([str(legsim), "fmu", "--out", str(out), "--no-build"], check=True)
    return out


@pytest.fixture(scope="session")
def controller_fmu(fmu_dir) -> pathlib.Path:
    return fmu_dir / "ImpedanceController.fmu"


@pytest.fixture(scope="session")
def plant_fmu(fmu_dir) -> pathlib.Path:
    return fmu_dir / "ProsthesisPlant.fmu"


@pytest.fixture(scope="session")
def paper_sets() -> dict:
    return json.loads((DATA / "paper_parameter_sets.json").read_text())


@pytest.fixture(scope="session")
def treadmill_ssp(fmu_dir) -> pathlib.Path:
    """The packaged treadmill system (`legsim fmu --out DIR` writes DIR/treadmill.ssp)."""
    path = fmu_dir / "treadmill.ssp"
    if not path.exists():
        pytest.fail(f"{path} not found: `legsim fmu --out {fmu_dir}` packs it")
    return path


@pytest.fixture(scope="session")
def read_results():
    """A `legsim run` results CSV as column name -> numpy array (its `#` metadata lines, if
    any, left out)."""
    import csv

    import numpy as np

    def read(path):
        with open(path, newline="") as f:
            rows = list(csv.reader(line for line in f if not line.startswith("#")))
        header, data = rows[0], np.array([[float(x) for x in r] for r in rows[1:]])
        return {name: data[:, i] for i, name in enumerate(header)}

    return read
