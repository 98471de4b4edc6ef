"""The measurements of tools/bench (which builds, packages and then runs this with the venv's
Python): prints the table and writes BENCHMARKS.md. See tools/bench --help.

Every figure is the median of several samples; the spread is min..max over the samples (and,
for criterion, the interquartile range). A/B comparisons are interleaved (legsim, fmpy,
libcosim, legsim, fmpy, libcosim, ...) and their ratios are taken per round.
"""

import argparse
import datetime
import glob
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
PY = sys.executable


def log(msg):
    print(f"[bench] {msg}", file=sys.stderr, flush=True)


# --- statistics and formatting ------------------------------------------------------------------

def summary(samples):
    s = sorted(samples)
    n = len(s)
    q = statistics.quantiles(s, n=4, method="inclusive") if n >= 2 else [s[0]] * 3
    return {"median": statistics.median(s), "min": s[0], "max": s[-1], "q1": q[0], "q3": q[2],
            "n": n, "samples": list(samples)}


def fmt_time(seconds):
    a = abs(seconds)
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("µs", 1e-6), ("ns", 1e-9)):
        if a >= scale or unit == "ns":
            v = seconds / scale
            return f"{v:.3g} {unit}" if v < 100 else f"{v:.0f} {unit}"
    return f"{seconds} s"


def fmt_num(v, unit=""):
    text = f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"
    return f"{text}{unit}"


class Table:
    def __init__(self):
        self.rows = []  # (group, what, median text, spread text, n, target text, verdict)

    def time(self, group, what, s, target=None, limit=None, note=""):
        verdict = "" if limit is None else ("met" if s["median"] <= limit else "MISSED")
        self.rows.append((group, what + note, fmt_time(s["median"]),
                          f"{fmt_time(s['min'])} .. {fmt_time(s['max'])}", s["n"],
                          target or "", verdict))

    def value(self, group, what, s, unit, target=None, ok=None):
        verdict = "" if ok is None else ("met" if ok(s["median"]) else "MISSED")
        self.rows.append((group, what, fmt_num(s["median"], unit),
                          f"{fmt_num(s['min'], unit)} .. {fmt_num(s['max'], unit)}", s["n"],
                          target or "", verdict))

    def text(self, group, what, median, spread="", n="", target="", verdict=""):
        self.rows.append((group, what, median, spread, n, target, verdict))

    def markdown(self):
        head = ("benchmark", "figure", "median", "spread (min .. max)", "n", "target", "")
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for r in self.rows:
            lines.append("| " + " | ".join(str(c) for c in r) + " |")
        return "\n".join(lines)

    def plain(self):
        head = ("benchmark", "figure", "median", "spread (min .. max)", "n", "target", "")
        rows = [head] + [tuple(str(c) for c in r) for r in self.rows]
        w = [max(len(r[i]) for r in rows) for i in range(len(head))]
        out = []
        for k, r in enumerate(rows):
            out.append("  ".join(c.ljust(w[i]) for i, c in enumerate(r)).rstrip())
            if k == 0:
                out.append("  ".join("-" * x for x in w))
        return "\n".join(out)


# --- the machine -------------------------------------------------------------------------------

def machine():
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mhz = ""
    try:
        m = re.search(r"cpu MHz\s*:\s*([\d.]+)", Path("/proc/cpuinfo").read_text())
        mhz = f", {float(m.group(1)):.0f} MHz" if m else ""
    except OSError:
        pass
    rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()
    return {
        "cpu": cpu + mhz,
        "cores": os.cpu_count(),
        "kernel": platform.release(),
        "date": datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
        "rustc": rustc,
        "python": platform.python_version(),
    }


# --- runners -----------------------------------------------------------------------------------

def wall(cmd, **kw):
    return wall_cpu(cmd, **kw)[0]


def wall_cpu(cmd, **kw):
    """Wall time and CPU time (user + sys, from wait4) of a child process."""
    started = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, **kw)
    _, status, usage = os.wait4(p.pid, 0)
    elapsed = time.perf_counter() - started
    p.returncode = os.waitstatus_to_exitcode(status)
    err = p.stderr.read().decode(errors="replace")
    p.stderr.close()
    if p.returncode != 0:
        raise RuntimeError(f"{cmd} failed ({p.returncode}):\n{err[-3000:]}")
    return elapsed, usage.ru_utime + usage.ru_stime


def python_loop(master, ssp, steps, cpu=None):
    out = subprocess.run([PY, str(HERE / "loops.py"), master, str(ssp), "--steps", str(steps)],
                         check=True, capture_output=True, text=True).stdout
    r = json.loads(out.strip().splitlines()[-1])
    if cpu is not None:
        cpu.append(r["loop_cpu_s"] / steps)
    return r["loop_s"]


def pack_ssp(system_dir, fmus, out):
    """Zips an SSP directory (SystemStructure.ssd, resources/) with the given FMUs in resources/."""
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        for f in sorted(Path(system_dir).rglob("*")):
            if f.is_file():
                z.write(f, f.relative_to(system_dir).as_posix())
        for fmu in fmus:
            z.write(fmu, f"resources/{Path(fmu).name}")
    return out


def criterion(cfg, package="legsim", bench_name="fmu_step"):
    """cargo bench -p PACKAGE --bench BENCH; per-iteration times of every sample from sample.json."""
    home = cfg.work / f"criterion-{bench_name}"
    shutil.rmtree(home, ignore_errors=True)
    extra = ["--warm-up-time", "1", "--measurement-time", "2", "--sample-size", "20"] if cfg.quick else []
    if cfg.quick and bench_name == "subject":
        extra = ["--warm-up-time", "1", "--measurement-time", "5", "--sample-size", "10"]
    env = dict(os.environ, CRITERION_HOME=str(home), LEGSIM_FMU_DIR=str(cfg.fmus))
    log(f"cargo bench -p {package} --bench {bench_name} (criterion)")
    subprocess.run(["cargo", "bench", "-q", "-p", package, "--bench", bench_name, "--", "--noplot",
                    *extra], check=True, cwd=ROOT, env=env, stdout=sys.stderr)
    results = {}
    for bench in glob.glob(str(home / "**" / "new" / "benchmark.json"), recursive=True):
        title = json.loads(Path(bench).read_text())["title"]
        sample = json.loads((Path(bench).parent / "sample.json").read_text())
        per_iter = [t / i * 1e-9 for t, i in zip(sample["times"], sample["iters"])]
        results[title] = summary(per_iter)
    return results


def estimator_bench(cfg):
    log("cargo bench -p legsim --bench estimate")
    out = subprocess.run(["cargo", "bench", "-q", "-p", "legsim", "--bench", "estimate", "--",
                          *(["--quick"] if cfg.quick else [])],
                         check=True, cwd=ROOT, capture_output=True, text=True)
    results = {}
    for line in out.stdout.splitlines():
        if line.startswith("BENCH_JSON "):
            r = json.loads(line[len("BENCH_JSON "):])
            results[r["name"]] = summary(r["samples_s"])
    return results


def cvxpy_qp(cfg):
    log("cvxpy + Clarabel on the same QP")
    out = subprocess.run([PY, str(HERE / "qp_cvxpy.py"), "--repeats", str(cfg.qp_repeats)],
                         check=True, capture_output=True, text=True).stdout
    r = json.loads(out.strip().splitlines()[-1])
    return {k: summary(r[k]) for k in ("fresh", "resolve", "clarabel")}


def master_overhead(cfg, ssp):
    """Interleaved rounds on the trivial loop: per-step wall time of each master."""
    h = 1e-3
    legsim, fmpy, libcosim, startup, legsim_whole = [], [], [], [], []
    legsim_cpu, fmpy_cpu, libcosim_cpu = [], [], []
    for r in range(cfg.rounds):
        log(f"master overhead round {r + 1}/{cfg.rounds}: legsim run {cfg.legsim_steps} steps, "
            f"fmpy {cfg.fmpy_steps}, libcosim {cfg.libcosim_steps}")
        # Loop only, like the two peers: the difference of a long and a short run divides out
        # the process start-up (unpacking, loading, instantiation) and the run's set-up.
        short = cfg.legsim_steps // 10
        w1, c1 = wall_cpu([cfg.legsim, "run", ssp, "--stop-time", repr(short * h),
                           "--out", "/dev/null"])
        w, c = wall_cpu([cfg.legsim, "run", ssp, "--stop-time", repr(cfg.legsim_steps * h),
                         "--out", "/dev/null"])
        legsim.append((w - w1) / (cfg.legsim_steps - short))
        legsim_cpu.append((c - c1) / (cfg.legsim_steps - short))
        legsim_whole.append(w / cfg.legsim_steps)
        fmpy.append(python_loop("fmpy", ssp, cfg.fmpy_steps, fmpy_cpu) / cfg.fmpy_steps)
        libcosim.append(python_loop("libcosim", ssp, cfg.libcosim_steps, libcosim_cpu)
                        / cfg.libcosim_steps)
        startup.append(wall([cfg.legsim, "run", ssp, "--stop-time", repr(h), "--out", "/dev/null"]))
    one_col = []
    for r in range(cfg.rounds):
        short = cfg.legsim_steps // 10
        w1 = wall([cfg.legsim, "run", ssp, "--stop-time", repr(short * h),
                   "--record", "first.x", "--out", "/dev/null"])
        w = wall([cfg.legsim, "run", ssp, "--stop-time", repr(cfg.legsim_steps * h),
                  "--record", "first.x", "--out", "/dev/null"])
        one_col.append((w - w1) / (cfg.legsim_steps - short))
    return {
        "legsim": summary(legsim), "fmpy": summary(fmpy), "libcosim": summary(libcosim),
        "legsim_startup": summary(startup), "legsim_one_column": summary(one_col),
        "legsim_whole": summary(legsim_whole),
        "legsim_cpu": summary(legsim_cpu), "fmpy_cpu": summary(fmpy_cpu),
        "libcosim_cpu": summary(libcosim_cpu),
        "ratio_fmpy": summary([f / l for f, l in zip(fmpy, legsim)]),
        "ratio_libcosim": summary([c / l for c, l in zip(libcosim, legsim)]),
    }


def closed_loop(cfg, ssp):
    h, stop = 1e-3, cfg.closed_loop_stop
    steps = int(round(stop / h))
    legsim, fmpy, libcosim, legsim_one = [], [], [], []
    for r in range(cfg.closed_rounds):
        log(f"closed loop round {r + 1}/{cfg.closed_rounds}: treadmill.ssp, {stop:g} s simulated")
        legsim.append(stop / wall([cfg.legsim, "run", ssp, "--stop-time", repr(stop),
                                   "--out", "/dev/null"]))
        fmpy.append(stop / python_loop("fmpy", ssp, steps))
        libcosim.append(stop / python_loop("libcosim", ssp, steps))
        legsim_one.append(stop / wall([cfg.legsim, "run", ssp, "--stop-time", repr(stop),
                                       "--record", "controller.ankle_torque", "--out", "/dev/null"]))
    return {
        "legsim_one_column": summary(legsim_one),
        "legsim": summary(legsim), "fmpy": summary(fmpy), "libcosim": summary(libcosim),
        "ratio_fmpy": summary([a / b for a, b in zip(legsim, fmpy)]),
        "ratio_libcosim": summary([a / b for a, b in zip(legsim, libcosim)]),
    }


def demo_memory(cfg, extra=()):
    rss, walls = [], []
    gnu_time = Path("/usr/bin/time")
    for r in range(cfg.demo_rounds):
        log(f"legsim demo {' '.join(extra)} round {r + 1}/{cfg.demo_rounds}")
        with tempfile.TemporaryDirectory() as out:
            cmd = [cfg.legsim, "demo", "--out", out, "--no-build", *extra]
            if gnu_time.exists():
                started = time.perf_counter()
                p = subprocess.run([str(gnu_time), "-v", *cmd], cwd=ROOT, stdout=subprocess.DEVNULL,
                                   stderr=subprocess.PIPE, text=True)
                walls.append(time.perf_counter() - started)
                if p.returncode != 0:
                    raise RuntimeError(f"legsim demo failed:\n{p.stderr[-3000:]}")
                m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr)
                rss.append(int(m.group(1)) * 1024)
            else:
                import resource
                before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
                walls.append(wall(cmd, cwd=ROOT))
                after = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
                # ru_maxrss of children is the largest child so far (kB on Linux).
                rss.append(max(after, before) * 1024)
    return {"rss": summary(rss), "wall": summary(walls),
            "how": "/usr/bin/time -v" if gnu_time.exists() else "getrusage(RUSAGE_CHILDREN)"}


def demo_rerun(cfg):
    """The README's first command a second time: `cargo run --release -p legsim -- demo --out
    OUT` after one has built everything and written OUT (cargo's up-to-date checks, the demo's
    own build of the FMU binaries, the experiment)."""
    walls = []
    cmd = ["cargo", "run", "--release", "--quiet", "-p", "legsim", "--"]
    with tempfile.TemporaryDirectory() as out:
        wall([*cmd, "demo", "--out", out], cwd=ROOT)
        for r in range(cfg.demo_rounds):
            log(f"cargo run --release -p legsim -- demo (again) round {r + 1}/{cfg.demo_rounds}")
            walls.append(wall([*cmd, "demo", "--out", out], cwd=ROOT))
    return {"wall": summary(walls)}


def device_loop(cfg):
    """`legsim device` SIL in real time at 1 kHz, once per overrun policy. The overhead is the
    report's per-period `overhead_us` (work minus the controller's FMU calls minus the plant's
    calls), its median over every period of the run."""
    out = {}
    plant = cfg.fmus / "ProsthesisPlant.fmu"
    controller = cfg.fmus / "ImpedanceController.fmu"
    cpu = "1" if (os.cpu_count() or 1) > 1 else "0"
    for policy in ("skip", "catch-up"):
        log(f"legsim device SIL {cfg.device_seconds:g} s at 1 kHz, --on-overrun {policy}")
        with tempfile.TemporaryDirectory() as tmp:
            report = Path(tmp) / "report.json"
            cmd = [cfg.legsim, "device", "--controller", str(controller), "--sil", str(plant),
                   "--rate", "1000", "--duration", str(cfg.device_seconds), "--rt-priority", "80",
                   "--cpu", cpu, "--on-overrun", policy, "--report", str(report)]
            p = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               text=True)
            if p.returncode != 0:
                raise RuntimeError(f"legsim device failed:\n{p.stderr[-3000:]}")
            out[policy] = json.loads(report.read_text())
    return out


# --- main --------------------------------------------------------------------------------------

def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--quick", action="store_true")
    p.add_argument("--target-dir", type=Path, default=ROOT / "target")
    p.add_argument("--out", type=Path, default=ROOT / "BENCHMARKS.md")
    p.add_argument("--json", type=Path, help="also write every sample as JSON")
    a = p.parse_args()

    cfg = argparse.Namespace(quick=a.quick)
    cfg.legsim = str(a.target_dir / "release" / "legsim")
    cfg.fmus = a.target_dir / "fmus"
    cfg.work = a.target_dir / "bench"
    cfg.work.mkdir(parents=True, exist_ok=True)
    if a.quick:
        cfg.rounds, cfg.legsim_steps, cfg.fmpy_steps, cfg.libcosim_steps = 2, 200_000, 10_000, 20_000
        cfg.closed_rounds, cfg.closed_loop_stop, cfg.demo_rounds, cfg.qp_repeats = 1, 5.0, 1, 3
        cfg.device_seconds = 2.0
    else:
        cfg.rounds, cfg.legsim_steps, cfg.fmpy_steps, cfg.libcosim_steps = 5, 1_000_000, 100_000, 200_000
        # 30 s: within treadmill.ssp's DefaultExperiment (32 s); its subject, adapted to B,
        # steps off the belt at 44 s.
        cfg.closed_rounds, cfg.closed_loop_stop, cfg.demo_rounds, cfg.qp_repeats = 3, 30.0, 3, 15
        cfg.device_seconds = 60.0

    trivial = pack_ssp(HERE / "trivial_loop",
                       [cfg.work / "fmus" / "FirstOrder.fmu", cfg.work / "fmus" / "Gain.fmu"],
                       cfg.work / "trivial_loop.ssp")
    treadmill = cfg.fmus / "treadmill.ssp"

    info = machine()
    load_before = os.getloadavg()
    started = time.perf_counter()
    crit = criterion(cfg)
    subject = criterion(cfg, "legsim-subject", "subject")
    est = estimator_bench(cfg)
    cvx = cvxpy_qp(cfg)
    master = master_overhead(cfg, trivial)
    closed = closed_loop(cfg, treadmill)
    # The prescribed limb, which the < 2 s target was set for; the default, the neuromuscular
    # subject with its variants at both exposures, beside it.
    demo = demo_memory(cfg, ("--param", "plant.subject=0"))
    demo_default = demo_memory(cfg)
    # Issue 28's targets for the experiment on the neuromuscular subject (the default): the four
    # sets at first exposure and adapted, the adapted gains and their strides read, not
    # recomputed; and the README's command run a second time.
    demo_subject = demo_memory(cfg, ("--paper-only",))
    rerun = demo_rerun(cfg)
    device = device_loop(cfg)
    total = time.perf_counter() - started
    load_after = os.getloadavg()

    t = Table()
    ctrl = next(v for k, v in crit.items() if k.startswith("controller step"))
    plant = next(v for k, v in crit.items() if k.startswith("plant"))
    t.time("controller FMU", "one step: 3 setReal, doStep, 1 getReal (C ABI, criterion)", ctrl,
           "<= 100 ns", 100e-9)
    t.time("plant FMU", "one 1 ms step: 1 setReal, doStep, 3 getReal (C ABI, criterion)", plant,
           "<= 5 µs", 5e-6)
    subject_step = next(v for k, v in subject.items() if k.startswith("plant step with"))
    subject_walk = next(v for k, v in subject.items() if "20 s" in k)
    t.time("neuromuscular subject", "one 1 ms plant step with subject = 2 (5 substeps; in "
           "process, criterion)", subject_step, "<= 20 µs", 20e-6)
    t.time("neuromuscular subject", "one optimisation walk: 20 s at 0.7 m/s, able-bodied, one "
           "core (criterion)", subject_walk, "<= 0.5 s", 0.5)
    t.time("master overhead", f"legsim run, per step, loop only ({cfg.legsim_steps} minus "
           f"{cfg.legsim_steps // 10} steps: difference of two process wall times; CSV of both "
           "outputs to /dev/null)", master["legsim"], "<= 0.2 µs", 0.2e-6)
    t.time("master overhead", "legsim run, same with --record first.x (one CSV column)",
           master["legsim_one_column"])
    t.time("master overhead", f"legsim run, whole process wall time / {cfg.legsim_steps} steps "
           "(start-up included)", master["legsim_whole"])
    t.time("master overhead", "legsim run, whole process for 1 step (startup, not in the "
           "per-step figure's subtraction)", master["legsim_startup"])
    t.time("master overhead", f"fmpy FMU2Slave Python loop, per step ({cfg.fmpy_steps} steps, "
           "loop only)", master["fmpy"])
    t.time("master overhead", f"libcosim simulate_until, per step ({cfg.libcosim_steps} steps, "
           "loop only)", master["libcosim"])
    t.time("master overhead", "CPU time (user + sys) per step: legsim run (loop only, as above)",
           master["legsim_cpu"])
    t.time("master overhead", "CPU time per step: fmpy loop (loop only)", master["fmpy_cpu"])
    t.time("master overhead", "CPU time per step: libcosim (loop only, all threads)",
           master["libcosim_cpu"])
    t.value("master overhead", "fmpy / legsim, per round", master["ratio_fmpy"], "x", ">= 35x",
            lambda v: v >= 35)
    t.value("master overhead", "libcosim / legsim, per round", master["ratio_libcosim"], "x",
            ">= 200x", lambda v: v >= 200)
    stop = f"{cfg.closed_loop_stop:g} s"
    t.value("closed loop", f"legsim run treadmill.ssp --stop-time {stop}: real-time factor",
            closed["legsim"], "x")
    t.value("closed loop", "legsim run, same with --record controller.ankle_torque (one column "
            "instead of all 33)", closed["legsim_one_column"], "x")
    t.value("closed loop", f"fmpy loop, {stop}: real-time factor (loop only)", closed["fmpy"], "x")
    t.value("closed loop", f"libcosim, {stop}: real-time factor (loop only)", closed["libcosim"], "x")
    t.value("closed loop", "legsim / fmpy speed, per round", closed["ratio_fmpy"], "x")
    t.value("closed loop", "legsim / libcosim speed, per round", closed["ratio_libcosim"], "x")
    qp = est["estimator: one inner QP"]
    t.time("estimator", "one inner QP, Rust (set B, paper's theta_eq, tight tolerances)", qp)
    t.time("estimator", "same QP, cvxpy + Clarabel: build + solve", cvx["fresh"])
    t.time("estimator", "same QP, cvxpy: re-solve of the built problem", cvx["resolve"])
    t.time("estimator", "same QP, Clarabel's solve time inside cvxpy", cvx["clarabel"])
    n = min(len(qp["samples"]), len(cvx["fresh"]["samples"]))
    ratio = summary([c / r for c, r in zip(cvx["fresh"]["samples"][:n], qp["samples"][:n])])
    t.value("estimator", "cvxpy build + solve / Rust QP", ratio, "x", ">= 10x", lambda v: v >= 10)
    ratio_re = summary([c / r for c, r in zip(cvx["resolve"]["samples"][:n], qp["samples"][:n])])
    t.value("estimator", "cvxpy re-solve / Rust QP", ratio_re, "x")
    t.time("estimator", "all four sets A-D on Winter's stride (outer search + QPs)",
           est["estimator: all four sets"], "< 1 s", 1.0)
    t.value("memory", "legsim demo --no-build --param plant.subject=0 (the prescribed limb: 4 "
            f"sets + 3 beyond-paper variants x 20 strides): peak RSS ({demo['how']})",
            {k: (v / 2**20 if k in ("median", "min", "max") else v) for k, v in demo["rss"].items()},
            " MiB")
    t.time("memory", "legsim demo --no-build --param plant.subject=0: wall time", demo["wall"],
           "< 2 s", 2.0)
    t.value("memory", "legsim demo --no-build (the default, the neuromuscular subject: 4 sets and "
            "3 variants, first exposure and adapted, warm-ups): peak RSS",
            {k: (v / 2**20 if k in ("median", "min", "max") else v)
             for k, v in demo_default["rss"].items()}, " MiB")
    t.time("memory", "legsim demo --no-build: wall time", demo_default["wall"])
    t.time("memory", "legsim demo --no-build --paper-only (the default subject, 4 sets at first "
           "exposure, after their warm-ups, and adapted, at their strides on record): wall time",
           demo_subject["wall"], "< 3 s", 3.0)
    t.time("memory", "cargo run --release -p legsim -- demo --out OUT, a second time (cargo's "
           "checks, the demo's FMU build, the full demo): wall time", rerun["wall"], "< 5 s", 5.0)
    for policy, r in device.items():
        secs = f"{cfg.device_seconds:g} s"
        rate = r["achieved_rate_hz"]
        off = abs(rate - 1000.0) / 1000.0
        t.text("device loop", f"SIL at 1 kHz for {secs}, --on-overrun {policy}: achieved rate "
               f"({r['iterations']} periods, {r['overruns']} overruns, {r['deadline_misses']} "
               "deadline misses)", f"{rate:.2f} Hz", f"{100 * off:.3f} % off", 1,
               "within 0.1 %", "met" if off <= 1e-3 else "MISSED")
        o = r["overhead_us"]
        t.text("device loop", f"--on-overrun {policy}: loop overhead beyond the FMU calls, per "
               "period (report overhead_us; mean exact, percentiles 100 ns buckets)",
               f"{o['p50']:.2g} µs (mean {o['mean']:.3g} µs)", f"p99 {o['p99']:.3g} µs, max "
               f"{o['max']:.3g} µs", o["samples"], "<= 2 µs", "met" if o["mean"] <= 2 else "MISSED")
        j = r["wake_jitter_us"]
        f = r["fmu_calls_us"]
        t.text("device loop", f"--on-overrun {policy}: wake-up jitter p50 / p99 / p99.9; "
               "controller FMU calls per period p50 / p99",
               f"{j['p50']:.3g} / {j['p99']:.3g} / {j['p999']:.3g} µs",
               f"max {j['max']:.4g} µs; FMU {f['p50']:.2g} / {f['p99']:.2g} µs", j["samples"])

    mode = "quick (--quick: short smoke run, fewer samples)" if a.quick else "full"
    header = (f"Machine: {info['cpu']}, {info['cores']} logical cores, Linux {info['kernel']}; "
              f"{info['rustc']}; Python {info['python']}.\nDate: {info['date']}. Mode: {mode}; "
              f"measurements took {total:.0f} s.\nLoad average (1 min) "
              f"{load_before[0]:.2f} before, {load_after[0]:.2f} after (other processes share "
              f"the {info['cores']} cores when this is above 0).")
    print()
    print(header)
    print()
    print(t.plain())
    missed = [r for r in t.rows if r[6] == "MISSED"]
    print()
    print(f"{sum(r[6] == 'met' for r in t.rows)} targets met, {len(missed)} missed"
          + (": " + "; ".join(f"{r[0]}: {r[1]}" for r in missed) if missed else ""))

    md = [
        "# Benchmarks",
        "",
        "Generated by `tools/bench`" + (" --quick" if a.quick else "")
        + " (do not edit by hand; see tools/bench --help).",
        "",
        header.replace("\n", "  \n"),
        "",
        t.markdown(),
        "",
        "How each figure is taken:",
        "",
        "- FMU steps: criterion (`cargo bench -p legsim --bench fmu_step`) through the C ABI with "
        "the importer of legsim-fmi2, on the packaged FMUs; median and range of criterion's "
        "per-iteration sample means.",
        "- Master overhead: the two trivial test FMUs (FirstOrder x' = (u - x)/T and Gain "
        "y = u + 1, in a loop; tools/bench.d/trivial_loop) packed as target/bench/trivial_loop.ssp. "
        "`legsim run` is timed as whole processes (unpack, load, run, CSV to /dev/null) of N "
        "and N/10 steps; the per-step figure is the difference of the two wall times over the "
        "difference of the steps (loop only, like the peers' figures), and the whole-process "
        "figure is reported beside it; the fmpy loop (tools/bench.d/loops.py) and "
        "libcosim (`simulate_until`) are timed around the stepping only. Rounds are interleaved "
        "(legsim, fmpy, libcosim, ...) and the ratios taken per round.",
        "- Closed loop: examples/treadmill as packaged by `legsim fmu` (treadmill.ssp), same "
        "three masters; real-time factor = simulated time / wall time.",
        "- Estimator: `cargo bench -p legsim --bench estimate` (batches of solves of one QP; the "
        "whole estimation of the four sets), against tools/bench.d/qp_cvxpy.py (the same QP as "
        "tests/python/test_estimate_cvxpy.py).",
        "- Memory: peak RSS and wall time of `legsim demo --out TMP --no-build` (the demo packages "
        "the FMUs, runs 4 sets and the 3 beyond-paper variants x 20 strides in parallel, analyses and plots).",
        "- Device loop: `legsim device --sil` with both packaged FMUs at 1 kHz in real time "
        "(`--rt-priority 80 --cpu 1`, each applied when permitted), once with `--on-overrun "
        "skip` and once with `catch-up`; figures from its report.json. The overhead is measured "
        "inside the loop per period: work minus the controller's FMU calls minus the transport "
        "(the plant FMU's calls), so it includes the clock reads that measure it. A VM is no "
        "real-time platform: the achieved rate with `skip` depends on how often the hypervisor "
        "stalls the vCPU by more than a period.",
        "",
    ]
    a.out.write_text("\n".join(md))
    log(f"wrote {a.out}")
    if a.json:
        a.json.write_text(json.dumps({"machine": info, "criterion": crit, "estimator": est,
                                      "cvxpy": cvx, "master": master, "closed_loop": closed,
                                      "demo": demo, "demo_subject": demo_subject, "demo_rerun": rerun,
                                      "device": device}, indent=1))


if __name__ == "__main__":
    main()
