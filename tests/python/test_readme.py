"""Every command of README.md, run as written (issue 17: `tools/crosscheck --out xc` of the
README failed while the tests only ran a variant of it, with `--fmu-dir`).

The commands are the fenced ``sh`` blocks (each run as one bash script with `set -e`, so a
loop or a line continuation means what it means in a shell) and the inline code spans that
are complete commands: a command word (`legsim` with an option, an executable of the
checkout's tools/ or tests/, `python`, `.venv/bin/python`, `cargo`, `export`, `OMSimulator`)
and no placeholder (`DIR`, `FILE.csv`, `[...]`, `<set>`, `...`). They run in README order in
one temporary directory that links the checkout's tools/, tests/ and .venv (the README's
commands are typed in the checkout; target/ is not linked, so nothing lands in the
checkout's build directory), with `legsim` (LEGSIM, what tests/run built) first on PATH and
the venv's python next. SKIPPED lists the few that cannot run in a test, with the reason;
SUBSTITUTED the one that runs in another form, with the reason. Both must still be in the
README, so that neither list outlives its command.

Time: 53-82 s on the 2-core test machine, measured (`pytest -q tests/python/test_readme.py`;
the longer when `legsim fmu` and the demo's own `cargo build` have something to build): the
sweep block (`legsim fmu`, two sweeps of 121 runs, merge, plot, tuning) about 45 s, the demo
30 s, the cross-check commands 4 s.
"""

import os
import pathlib
import re
import subprocess
import sys
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
TIMEOUT_S = 600  # per block or command; the whole test takes about a minute

SKIPPED = {
    "tests/run": "the full test command itself: it runs this test",
    "tools/bench": "builds the workspace and measures for about 7 minutes, and rewrites the "
                   "checkout's BENCHMARKS.md",
    "tools/bench --quick": "builds the workspace and measures for minutes, and rewrites the "
                           "checkout's BENCHMARKS.md",
    "cargo bench -p legsim --bench fmu_step": "a criterion benchmark of minutes (tools/bench "
                                              "runs it)",
    "cargo build --workspace": "a debug build of the whole workspace, minutes; tests/run has "
                               "built it in release",
    "cargo install --path tools/legsim": "installs into ~/.cargo/bin, outside the test's "
                                         "directory; the test puts the built binary on PATH, "
                                         "the README's other way",
    "cargo test -p legsim-fmi3 --features export": "tests/run runs it (in release) before "
                                                   "the Python tests",
    "legsim cross-build --platforms aarch64-linux -p legsim": "a cross build of minutes into the "
                                                              "checkout's target/cross; tests/platforms "
                                                              "runs it before its Python tests",
    "OMSimulator treadmill.ssp --mode=cs --stopTime=4 --stepSize=0.001 "
    "--resultFile=treadmill.csv": "needs OMSimulator, which is not on a user's PATH; "
                                  "tests/python/test_omsimulator.py runs this command on the "
                                  "shipped package",
}

# `cargo run --release -p legsim -- ARGS` builds the binary tests/run has built (LEGSIM) and
# runs it: the test runs `legsim ARGS`. Running cargo here would build again (`-p` unifies
# features differently from the workspace build) and write target/ of the checkout.
SUBSTITUTED = {
    "cargo run --release -p legsim -- demo --out out": "legsim demo --out out",
}

COMMAND_WORDS = ("legsim ", "tools/", "tests/", "python ", ".venv/bin/python ", "cargo ",
                 "export ", "OMSimulator ")
# An all-capitals word that is not a $VARIABLE (DIR, FILE, SYSTEM, C in C.fmu), or the marks
# of a synopsis.
PLACEHOLDER = re.compile(r"(?<![$\w])[A-Z][A-Z0-9_]*(?!\w)|<|\[|\.\.\.|\\\|")


def without_comment(line: str) -> str:
    """A shell line without its trailing `# comment` (the README has no `#` in arguments)."""
    return re.sub(r"\s+#.*$", "", line).rstrip()


def logical_lines(script: str) -> list:
    """The script's commands, continuation lines joined, comments dropped."""
    joined = re.sub(r"\\\n\s*", " ", script)
    return [without_comment(l).strip() for l in joined.splitlines() if without_comment(l).strip()]


def is_command(span: str) -> bool:
    """Whether an inline code span is a complete command rather than a name or a synopsis."""
    if not span.startswith(COMMAND_WORDS) or PLACEHOLDER.search(span):
        return False
    first = span.split()[0]
    if first.startswith(("tools/", "tests/")):
        path = ROOT / first
        return path.is_file() and os.access(path, os.X_OK)
    if first == "legsim":
        return " -" in span  # `legsim run` names the command, `legsim fmu --out d` runs it
    return True


def readme_items() -> list:
    """("block", script) and ("command", text) in README order."""
    items, block, fence = [], [], False
    for line in README.read_text().splitlines():
        if line.startswith("```"):
            if fence and block is not None:
                items.append(("block", "\n".join(block) + "\n"))
            fence = not fence
            block = [] if fence and line.strip() == "```sh" else None
            continue
        if fence:
            if block is not None:
                block.append(line)
            continue
        for span in re.findall(r"`([^`]+)`", line):
            if is_command(span):
                items.append(("command", span))
    return items


def all_commands(items) -> list:
    out = []
    for kind, text in items:
        out.extend(logical_lines(text) if kind == "block" else [text])
    return out


def runnable(kind: str, text: str) -> str:
    """The script to run: skipped commands removed, substituted ones replaced."""
    if kind == "command":
        lines = [text]
    else:
        lines = re.sub(r"\\\n\s*", " ", text).splitlines()
    kept = []
    for line in lines:
        command = without_comment(line).strip()
        if command in SKIPPED:
            continue
        kept.append(SUBSTITUTED.get(command, line))
    return "\n".join(kept).strip()


def outputs_of(script: str) -> list:
    """The files the script's `--out` options name (those without shell expansion)."""
    return [p for p in re.findall(r"--out\s+(\S+)", script) if not re.search(r"[$*]", p)]


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    d = tmp_path_factory.mktemp("readme")
    for name in ["tools", "tests", ".venv"]:
        if (ROOT / name).exists():
            (d / name).symlink_to(ROOT / name)
    return d


def env_with_legsim(legsim: pathlib.Path) -> dict:
    env = dict(os.environ)
    paths = [str(legsim.resolve().parent), str(pathlib.Path(sys.executable).parent)]
    env["PATH"] = os.pathsep.join(paths + [env.get("PATH", "")])
    env["LEGSIM"] = str(legsim.resolve())
    return env


def test_the_skip_lists_name_commands_of_the_readme():
    commands = all_commands(readme_items())
    for command in list(SKIPPED) + list(SUBSTITUTED):
        assert command in commands, f"not a command of README.md any more: {command!r}"


def test_the_extraction_finds_the_commands_a_newcomer_types():
    commands = all_commands(readme_items())
    for expected in ["tools/crosscheck --out xc", "legsim fmu --out fmus",
                     "python -m fmpy.cross_check.validate_vendor_repo xc"]:
        assert expected in commands, commands
    # Synopses and names are not commands.
    assert not any(c.startswith("legsim run SYSTEM.ssp") for c in commands)
    assert "legsim sweep merge" not in commands


def test_every_command_of_the_readme_runs_as_written(legsim, workdir):
    env = env_with_legsim(legsim)
    timings = []
    for kind, text in readme_items():
        script = runnable(kind, text)
        if not script:
            continue
        started = time.monotonic()
        result = subprocess.run(["bash", "-c", "set -euo pipefail\n" + script], cwd=workdir,
                                env=env, capture_output=True, text=True, timeout=TIMEOUT_S)
        timings.append((time.monotonic() - started, script.splitlines()[0]))
        assert result.returncode == 0, (
            f"README command failed (exit {result.returncode}):\n{script}\n"
            f"--- stderr:\n{result.stderr[-4000:]}"
        )
        for out in outputs_of(script):
            assert (workdir / out).exists(), f"{script}\ndid not write {out}"
    for seconds, first in sorted(timings, reverse=True)[:5]:
        print(f"{seconds:6.1f} s  {first}")
    # What the README says of these commands' results.
    assert (workdir / "out" / "summary.json").is_file()
    assert (workdir / "alpha_beta.png").stat().st_size > 10_000
    assert any((workdir / "xc" / "results").rglob("passed"))
