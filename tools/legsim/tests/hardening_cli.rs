//! Issue 18, "nothing a user typed may destroy results, hang, or crash": `legsim` as a process
//! on small systems of the test FMUs (and the packaged treadmill), with hostile options.
//!
//! Every command runs under a timeout (a hang fails the test, it does not stall it). The
//! binary is `$LEGSIM` when set (what `tests/run` builds), else this crate's.

mod common;

use common::{legsim_bin, legsim_within};

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use legsim_test_models::fault;
use legsim_test_models::harness::LOOP_SYSTEM as LOOP;
use legsim_test_models::harness::{self, TestFmu};

fn legsim(args: &[&str]) -> Output {
    legsim_within(args, Duration::from_secs(60))
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A failure: non-zero exit and an error message containing every needle.
fn assert_fails_with(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert!(
        !o.status.success(),
        "exit 0, expected a failure; stderr: {e}"
    );
    assert!(e.contains("legsim: error"), "no error message: {e}");
    for n in needles {
        assert!(e.contains(n), "{n:?} missing in: {e}");
    }
}

/// The test FMUs in the resources/ of every system here.
const FMUS: [TestFmu; 3] = [TestFmu::FirstOrder, TestFmu::Gain, TestFmu::Faulty];

/// An unpacked SSP directory with the test FMUs in resources/ and `elements` as its system.
fn system(elements: &str, experiment: &str) -> harness::SystemDir {
    harness::system_dir(&FMUS, elements, experiment)
}

const EXPERIMENT: &str = r#"<ssd:DefaultExperiment startTime="0" stopTime="1"/>"#;

const OLD: &str = "time,old\n0,1\n";

/// Writes the "results of an earlier run" to `path`.
fn old_results(path: &Path) {
    fs::write(path, OLD).unwrap();
}

fn assert_untouched(path: &Path) {
    assert_eq!(
        fs::read_to_string(path).unwrap_or_else(|e| panic!("{} is gone: {e}", path.display())),
        OLD,
        "{} was changed",
        path.display()
    );
}

/// Files in `dir` whose name starts with `prefix` and ends with `.partial`.
fn partials(dir: &Path, prefix: &str) -> Vec<PathBuf> {
    fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy().into_owned();
            n.starts_with(prefix) && n.ends_with(".partial")
        })
        .collect()
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

// Defect 1: a failed run never destroys an existing --out; partial rows stay readable.

#[test]
fn a_run_that_fails_before_any_row_leaves_an_existing_out_as_it_was() {
    let dir = system(LOOP, EXPERIMENT);
    let keep = dir.path().join("keep.csv");
    let broken = tempfile::tempdir().unwrap();
    fs::write(broken.path().join("SystemStructure.ssd"), "<ssd:Sys").unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec![p(dir.path()), "--param", "ode.nosuch=1"], "nosuch"),
        (vec![p(dir.path()), "--stop-time=-1"], "--stop-time"),
        (vec![p(broken.path())], "SystemStructure.ssd"),
    ];
    for (args, needle) in cases {
        old_results(&keep);
        let mut all = vec!["run"];
        all.extend(args);
        all.extend(["--step", "0.01", "--out", p(&keep)]);
        let o = legsim(&all);
        assert_fails_with(&o, &[needle]);
        assert_untouched(&keep);
        assert!(
            partials(dir.path(), "keep.csv").is_empty(),
            "nothing computed, nothing kept"
        );
    }
}

#[test]
fn a_run_that_fails_before_any_row_creates_no_out() {
    let dir = system(LOOP, EXPERIMENT);
    let out = dir.path().join("new.csv");
    let o = legsim(&[
        "run",
        p(dir.path()),
        "--param",
        "ode.nosuch=1",
        "--out",
        p(&out),
    ]);
    assert_fails_with(&o, &["nosuch"]);
    assert!(!out.exists(), "an empty {} was left", out.display());
}

#[test]
fn a_run_that_fails_midway_keeps_its_rows_beside_an_existing_out() {
    let dir = system(harness::FAULTY_SYSTEM, EXPERIMENT);
    let keep = dir.path().join("keep.csv");
    old_results(&keep);
    let mode = format!("bad.mode={}", fault::ERROR);
    let o = legsim(&[
        "run",
        p(dir.path()),
        "--step",
        "0.1",
        "--param",
        &mode,
        "--param",
        "bad.fail_time=0.5",
        "--out",
        p(&keep),
    ]);
    assert_fails_with(&o, &["fmi2DoStep", "the rows so far are in", ".partial"]);
    assert_untouched(&keep);
    let kept = partials(dir.path(), "keep.csv.");
    assert_eq!(kept.len(), 1, "{kept:?}");
    assert!(stderr(&o).contains(p(&kept[0])), "{}", stderr(&o));
    let text = fs::read_to_string(&kept[0]).unwrap();
    assert_eq!(
        text.lines().count(),
        1 + 6,
        "header and t = 0 .. 0.5:\n{text}"
    );
}

#[test]
fn a_completed_run_replaces_the_out_and_leaves_no_temporary_file() {
    let dir = system(LOOP, EXPERIMENT);
    let out = dir.path().join("out.csv");
    old_results(&out);
    let o = legsim(&["run", p(dir.path()), "--step", "0.1", "--out", p(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(fs::read_to_string(&out).unwrap().lines().count(), 1 + 11);
    assert!(partials(dir.path(), "out.csv").is_empty());
}

// Defect 2: an output equal to an input is refused, naming both.

#[test]
fn an_out_equal_to_an_input_is_refused_naming_both() {
    let dir = system(LOOP, EXPERIMENT);
    let ssd = dir.path().join("SystemStructure.ssd");
    let ssd_text = fs::read_to_string(&ssd).unwrap();
    // The SSD itself, by two spellings; the directory's SSD.
    let dotted = dir.path().join("resources/../SystemStructure.ssd");
    for (system, out) in [
        (&ssd, &ssd),
        (&ssd, &dotted),
        (&dir.path().to_path_buf(), &ssd),
    ] {
        let o = legsim(&["run", p(system), "--step", "0.1", "--out", p(out)]);
        assert_fails_with(&o, &["--out", p(out), p(system)]);
        assert_eq!(fs::read_to_string(&ssd).unwrap(), ssd_text);
    }
    // An .ssp archive as its own output.
    let ssp = harness::treadmill_ssp();
    let copy = dir.path().join("self.ssp");
    fs::copy(&ssp, &copy).unwrap();
    let before = fs::read(&copy).unwrap();
    let o = legsim(&["run", p(&copy), "--stop-time", "0.1", "--out", p(&copy)]);
    assert_fails_with(&o, &["--out", "self.ssp", "input"]);
    assert_eq!(fs::read(&copy).unwrap(), before);
    // sweep: its system; sweep merge: a shard.
    let o = legsim(&[
        "sweep",
        p(&copy),
        "--grid",
        "controller.alpha=1",
        "--out",
        p(&copy),
    ]);
    assert_fails_with(&o, &["--out", "self.ssp"]);
    assert_eq!(fs::read(&copy).unwrap(), before);
    let shard = dir.path().join("shard.csv");
    old_results(&shard);
    let o = legsim(&["sweep", "merge", p(&shard), "--out", p(&shard)]);
    assert_fails_with(&o, &["--out", "shard.csv"]);
    assert_untouched(&shard);
}

#[test]
fn estimate_refuses_to_write_over_its_data() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("v.csv");
    let winter = harness::workspace_root().join("data/winter2009_reference_every3.csv");
    fs::copy(&winter, &data).unwrap();
    let before = fs::read(&data).unwrap();
    // --out itself, and the .ssv written beside --out.
    let ssv_data = dir.path().join("v.ssv");
    fs::copy(&winter, &ssv_data).unwrap();
    for (data, out) in [
        (&data, data.clone()),
        (&ssv_data, dir.path().join("v.json")),
    ] {
        let o = legsim(&[
            "estimate",
            "--data",
            p(data),
            "--set",
            "C",
            "--no-plot",
            "--out",
            p(&out),
        ]);
        assert_fails_with(&o, &[p(data)]);
        assert_eq!(fs::read(data).unwrap(), before);
    }
}

// The numeric options of `legsim run` and `legsim estimate`: each value either refused with
// a message that names the option or a bounded, correct run; never a hang, never a lost file.

/// `option` without its dashes, as messages may spell it (`--grid-step`, `grid step`,
/// `grid_step`): the stderr is lowercased with `_` and spaces as `-`.
fn names_option(stderr: &str, option: &str) -> bool {
    let norm = stderr.to_lowercase().replace(['_', ' '], "-");
    norm.contains(option.trim_start_matches('-'))
}

const NUMBERS: &[&str] = &[
    "nan", "NaN", "inf", "-inf", "-1", "0", "-0", "1e308", "1e-300", "1e-12", "4.9e-324",
];

#[test]
fn numeric_options_of_run_are_refused_by_name_or_run_bounded() {
    let dir = system(LOOP, EXPERIMENT);
    let out = dir.path().join("results.csv");
    for option in [
        "--stop-time",
        "--step",
        "--coupling-tolerance",
        "--min-step",
    ] {
        for value in NUMBERS {
            old_results(&out);
            let arg = format!("{option}={value}");
            let mut args = vec!["run", p(dir.path()), arg.as_str(), "--out", p(&out)];
            if option != "--step" {
                args.extend(["--step", "0.01"]);
            }
            let o = legsim_within(&args, Duration::from_secs(30));
            let case = format!("legsim run {arg}");
            if o.status.success() {
                // A bounded, correct run: a header and rows with increasing times.
                let text = fs::read_to_string(&out).unwrap();
                let times: Vec<f64> = text
                    .lines()
                    .skip(1)
                    .map(|l| l.split(',').next().unwrap().parse().unwrap())
                    .collect();
                assert!(!times.is_empty(), "{case}: no rows");
                assert!(
                    times.windows(2).all(|w| w[1] > w[0]),
                    "{case}: times {times:?}"
                );
            } else {
                let e = stderr(&o);
                assert!(
                    names_option(&e, option),
                    "{case}: the message does not name it: {e}"
                );
                assert_untouched(&out);
            }
            assert!(partials(dir.path(), "results.csv").is_empty(), "{case}");
        }
    }
}

#[test]
fn numeric_options_of_estimate_are_refused_by_name_or_run_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let data = harness::workspace_root().join("data/winter2009_reference_every3.csv");
    let out = dir.path().join("params.json");
    let options = [
        "--stance-end",
        "--lipschitz",
        "--grid-step",
        "--grid-points",
        "--stride-period",
        "--theta-eq",
        "--theta-eq-bounds",
        "--sections",
        "--order-k",
        "--order-d",
        "--reflected-inertia",
    ];
    let mut values: Vec<String> = NUMBERS.iter().map(|s| s.to_string()).collect();
    values.extend(["100000000".into(), "18446744073709551616".into()]);
    for option in options {
        for value in &values {
            old_results(&out);
            let value = match option {
                // Two values where two are expected (the second a valid one).
                "--theta-eq-bounds" => format!("{value},1"),
                _ => value.clone(),
            };
            let arg = format!("{option}={value}");
            let mut args = vec![
                "estimate",
                "--data",
                p(&data),
                "--no-plot",
                "--out",
                p(&out),
            ];
            if option != "--sections" {
                args.extend(["--set", "C"]);
            }
            if option == "--theta-eq" {
                // Set C has two sections.
                args.push("--theta-eq=0");
            }
            args.push(&arg);
            // --theta-eq twice would be refused by clap: put both in one list.
            let joined;
            if option == "--theta-eq" {
                args.pop();
                args.pop();
                joined = format!("--theta-eq={value},0");
                args.push(&joined);
            }
            let o = legsim_within(&args, Duration::from_secs(60));
            let case = format!("legsim estimate {}", args[6..].join(" "));
            if o.status.success() {
                let text = fs::read_to_string(&out).unwrap();
                assert!(text.contains("theta_eq"), "{case}: {text}");
            } else {
                let e = stderr(&o);
                assert!(
                    names_option(&e, option),
                    "{case}: the message does not name it: {e}"
                );
                assert_untouched(&out);
            }
        }
    }
}

// Defect 10: a sweep with a misspelt name is refused before the first run; a sweep in which
// every run failed exits non-zero.

#[test]
fn a_sweep_with_a_misspelt_name_is_refused_before_the_first_run() {
    let ssp = harness::treadmill_ssp();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("runs.csv");
    for (option, value) in [
        ("--grid", "controller.alpah=0.8,1.2"),
        ("--grid", "nosuch.alpha=1"),
        ("--param", "controller.gama=15"),
    ] {
        let mut args = vec!["sweep", p(&ssp), "--stop-time", "4", "--out", p(&out)];
        if option == "--param" {
            args.extend(["--grid", "controller.alpha=1"]);
        }
        args.extend([option, value]);
        let started = Instant::now();
        let o = legsim(&args);
        let name = value.split('=').next().unwrap();
        let short = name.rsplit('.').next().unwrap();
        assert_fails_with(&o, &[short]);
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "{value}: ran first?"
        );
        assert!(!out.exists(), "{value}: runs.csv written");
    }
}

#[test]
fn a_sweep_in_which_every_run_fails_exits_non_zero() {
    let ssp = harness::treadmill_ssp();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("runs.csv");
    // 0.5 s: no complete stride, so no run has metrics.
    let o = legsim(&[
        "sweep",
        p(&ssp),
        "--grid",
        "controller.alpha=0.9,1.1",
        "--stop-time",
        "0.5",
        "--out",
        p(&out),
    ]);
    assert_fails_with(&o, &["every one of the 2 runs failed"]);
    let text = fs::read_to_string(&out).unwrap();
    assert_eq!(text.matches(",failed,").count(), 2, "{text}");
}

// Defect 6: absurd --jobs refused with the limit; more jobs than runs are not started.

#[test]
fn absurd_sweep_jobs_are_refused_and_jobs_are_capped_by_the_runs() {
    let ssp = harness::treadmill_ssp();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("runs.csv");
    let o = legsim_within(
        &[
            "sweep",
            p(&ssp),
            "--grid",
            "controller.alpha=1",
            "--jobs",
            "100000",
            "--out",
            p(&out),
        ],
        Duration::from_secs(20),
    );
    assert_fails_with(&o, &["--jobs 100000", "256"]);
    let o = legsim(&[
        "sweep",
        p(&ssp),
        "--grid",
        "controller.alpha=1",
        "--stop-time",
        "3",
        "--jobs",
        "200",
        "--out",
        p(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("on 1 threads"), "{}", stderr(&o));
}

#[test]
fn estimate_grid_options_are_capped_with_the_limit_in_the_message() {
    let dir = tempfile::tempdir().unwrap();
    let data = harness::workspace_root().join("data/winter2009_reference_every3.csv");
    let out = dir.path().join("params.json");
    for (arg, needle) in [
        ("--grid-step=1e-9", "1e-4"),
        ("--grid-points=100000000", "1..=1000"),
        ("--grid-points=400", "100000"),
    ] {
        let set = if arg.starts_with("--grid-points=400") {
            "A"
        } else {
            "C"
        };
        let o = legsim_within(
            &[
                "estimate",
                "--data",
                p(&data),
                "--set",
                set,
                "--no-plot",
                "--out",
                p(&out),
                arg,
            ],
            Duration::from_secs(20),
        );
        assert_fails_with(&o, &[arg.split('=').next().unwrap(), needle]);
    }
}

// Defect 11: the message names the bad value, not the solver.

#[test]
fn a_nan_theta_eq_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let data = harness::workspace_root().join("data/winter2009_reference_every3.csv");
    let out = dir.path().join("params.json");
    let o = legsim(&[
        "estimate",
        "--data",
        p(&data),
        "--set",
        "B",
        "--no-plot",
        "--theta-eq",
        "0,nan,0",
        "--out",
        p(&out),
    ]);
    assert_fails_with(&o, &["--theta-eq value 2 of 3 is NaN"]);
}

// Defect 9: a component name with a dot is refused as such (it used to surface as a
// misleading --record error).

#[test]
fn a_component_name_with_a_dot_is_refused_naming_it() {
    let dir = system(&LOOP.replace("\"gain\"", "\"gain.v2\""), EXPERIMENT);
    let o = legsim(&[
        "run",
        p(dir.path()),
        "--step",
        "0.1",
        "--record",
        "gain.v2.y",
    ]);
    assert_fails_with(&o, &["component \"gain.v2\"", "must not contain '.'"]);
    let dup = system(&LOOP.replace("\"gain\"", "\"ode\""), EXPERIMENT);
    let o = legsim(&["run", p(dup.path()), "--step", "0.1"]);
    assert_fails_with(&o, &["two components are named \"ode\""]);
}

// Defect 12: SIGINT, SIGTERM and SIGHUP stop a run cleanly: its temporary directories are
// removed, the rows so far kept, the exit status non-zero.

fn temp_dirs_of(pid: u32) -> Vec<PathBuf> {
    let infix = format!("-{pid}-");
    fs::read_dir(std::env::temp_dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy().into_owned();
            n.starts_with("legsim-") && n.contains(&infix)
        })
        .collect()
}

/// Whether the `NAME.XXXXXX.partial` file of the output `name` in `dir` has been written to.
fn partial_has_rows(dir: &Path, name: &str) -> bool {
    fs::read_dir(dir).unwrap().flatten().any(|e| {
        let file = e.file_name().to_string_lossy().into_owned();
        file.starts_with(name)
            && file.ends_with(".partial")
            && e.metadata().is_ok_and(|m| m.len() > 0)
    })
}

#[test]
fn a_signal_stops_a_run_cleanly() {
    let dir = system(
        LOOP,
        r#"<ssd:DefaultExperiment startTime="0" stopTime="100000"/>"#,
    );
    for signal in ["INT", "TERM", "HUP"] {
        let out = dir.path().join(format!("{signal}.csv"));
        let mut child = Command::new(legsim_bin())
            .args(["run", p(dir.path()), "--step", "0.001", "--out", p(&out)])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let pid = child.id();
        // Until the FMUs are unpacked and rows reach the partial output (its first buffered
        // write holds far more than 10 rows). A fixed wait failed once on a loaded machine.
        let started = Instant::now();
        while temp_dirs_of(pid).is_empty()
            || !partial_has_rows(dir.path(), &format!("{signal}.csv"))
        {
            assert!(
                started.elapsed() < Duration::from_secs(20),
                "{signal}: no start"
            );
            assert!(child.try_wait().unwrap().is_none(), "{signal}: ended early");
            std::thread::sleep(Duration::from_millis(20));
        }
        let killed = Command::new("kill")
            .args([format!("-{signal}"), pid.to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let started = Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if started.elapsed() > Duration::from_secs(20) {
                let _ = child.kill();
                panic!("SIG{signal}: the run did not stop");
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let mut err = String::new();
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        assert_eq!(status.code(), Some(1), "SIG{signal}: {status:?} {err}");
        assert!(
            err.contains("interrupted by a signal"),
            "SIG{signal}: {err}"
        );
        assert!(
            temp_dirs_of(pid).is_empty(),
            "SIG{signal}: {:?}",
            temp_dirs_of(pid)
        );
        let rows = fs::read_to_string(&out).unwrap().lines().count();
        assert!(rows > 10, "SIG{signal}: {rows} lines kept");
    }
}

// Defect 4: a truncated or foreign shared library is refused with a message before dlopen
// (it crashed the master with SIGBUS, or was reported as "No such file or directory").

/// A change to an FMU's binary.
type Edit<'a> = &'a dyn Fn(&mut Vec<u8>);

/// FirstOrder.fmu with its binary rewritten by `edit`.
fn with_binary(edit: impl Fn(&mut Vec<u8>), out: &Path) {
    use std::io::Write;
    let [ode, _, _] = harness::fmus(FMUS);
    let mut zip = zip::ZipArchive::new(fs::File::open(ode).unwrap()).unwrap();
    let mut w = zip::ZipWriter::new(fs::File::create(out).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).unwrap();
        let name = entry.name().unwrap().into_owned();
        if entry.is_dir() {
            w.add_directory(name.as_str(), options).unwrap();
            continue;
        }
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes).unwrap();
        if name.ends_with(".so") {
            edit(&mut bytes);
        }
        w.start_file(name.as_str(), options).unwrap();
        w.write_all(&bytes).unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn a_truncated_or_foreign_fmu_binary_is_named_not_a_crash() {
    let host_other: u16 = if cfg!(target_arch = "x86_64") {
        183
    } else {
        62
    };
    let truncate = |b: &mut Vec<u8>| {
        let n = b.len() / 2;
        b.truncate(n)
    };
    let foreign = move |b: &mut Vec<u8>| b[18..20].copy_from_slice(&host_other.to_le_bytes());
    let cases: [(Edit<'_>, &str); 2] = [(&truncate, "truncated"), (&foreign, "built for")];
    for (edit, needle) in cases {
        let dir = system(
            r#"<ssd:Elements><ssd:Component name="ode" source="resources/FirstOrder.fmu"/></ssd:Elements>"#,
            EXPERIMENT,
        );
        with_binary(edit, &dir.path().join("resources/FirstOrder.fmu"));
        let out = dir.path().join("out.csv");
        let o = legsim(&["run", p(dir.path()), "--step", "0.1", "--out", p(&out)]);
        assert_eq!(
            o.status.code(),
            Some(1),
            "{needle}: {:?} {}",
            o.status,
            stderr(&o)
        );
        assert_fails_with(&o, &["cannot load FMU binary", needle]);
        assert!(!out.exists());
    }
}

// Defect 3: a sweep resumes only rows computed with the same fixed options.

#[test]
fn a_sweep_does_not_resume_rows_computed_with_other_fixed_options() {
    let ssp = harness::treadmill_ssp();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("runs.csv");
    let sweep = |extra: &[&str]| {
        let mut args = vec![
            "sweep",
            p(&ssp),
            "--grid",
            "controller.alpha=1",
            "--out",
            p(&out),
        ];
        args.extend(extra);
        legsim(&args)
    };
    let o = sweep(&["--stop-time", "3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let first = fs::read_to_string(&out).unwrap();
    assert!(dir.path().join("runs.csv.options.json").is_file());
    // The same options: resumed (nothing to run).
    let o = sweep(&["--stop-time", "3"]);
    assert!(stderr(&o).contains("1 already done"), "{}", stderr(&o));
    for other in [
        vec!["--stop-time", "3.5"],
        vec!["--stop-time", "3", "--param", "controller.gamma=10"],
        vec!["--stop-time", "3", "--average-last", "1"],
        vec!["--stop-time", "3", "--parameter-set", "A_tuned"],
    ] {
        let o = sweep(&other);
        assert_fails_with(&o, &["other fixed options", "--restart"]);
        assert_eq!(fs::read_to_string(&out).unwrap(), first, "{other:?}");
    }
    let o = sweep(&["--stop-time", "3.5", "--restart"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("0 already done"), "{}", stderr(&o));
    // Issue 30, class 3: without its sidecar, or with a corrupt one, nothing is reused (the
    // rows were reused with a warning, and the new sidecar then vouched for them).
    let now = fs::read_to_string(&out).unwrap();
    let sidecar = dir.path().join("runs.csv.options.json");
    for (record, says) in [(None, "is missing"), (Some("{\"par"), "no readable record")] {
        match record {
            None => fs::remove_file(&sidecar).unwrap(),
            Some(text) => fs::write(&sidecar, text).unwrap(),
        }
        let o = sweep(&["--stop-time", "3.5"]);
        assert_fails_with(&o, &[says, "--restart"]);
        assert_eq!(fs::read_to_string(&out).unwrap(), now, "{says}");
        assert_eq!(
            fs::read_to_string(&sidecar).ok().as_deref(),
            record,
            "{says}"
        );
    }
    // A directory as --out: refused as one, without a word of resuming.
    let o = legsim(&[
        "sweep",
        p(&ssp),
        "--grid",
        "controller.alpha=1",
        "--out",
        p(dir.path()),
    ]);
    assert_fails_with(&o, &["is a directory"]);
    assert!(!stderr(&o).contains("resum"), "{}", stderr(&o));
}

#[test]
fn numeric_options_of_device_are_refused_by_name_or_run_bounded() {
    let ssp = harness::treadmill_ssp();
    let fmus = ssp.parent().unwrap();
    let (controller, plant) = (
        fmus.join("ImpedanceController.fmu"),
        fmus.join("ProsthesisPlant.fmu"),
    );
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("report.json");
    for option in [
        "--rate",
        "--duration",
        "--torque-limit",
        "--torque-rate-limit",
        "--safe-damping",
        "--stop-ramp",
        "--ankle-angle-range",
        "--heel-force-range",
        "--udp-timeout",
        "--max-catch-up",
        "--log-capacity",
    ] {
        for value in numbers_and_counts() {
            let value = value.as_str();
            old_results(&report);
            let value = if option.ends_with("-range") {
                format!("{value}:1")
            } else {
                value.to_string()
            };
            let arg = format!("{option}={value}");
            let mut args = vec![
                "device",
                "--controller",
                p(&controller),
                "--sil",
                p(&plant),
                "--as-fast-as-possible",
                arg.as_str(),
                "--report",
                p(&report),
            ];
            if option != "--duration" {
                args.extend(["--duration", "0.05"]);
            }
            let o = legsim_within(&args, Duration::from_secs(30));
            let case = format!("legsim device {arg}");
            if o.status.success() {
                let text = fs::read_to_string(&report).unwrap();
                let json: serde_json::Value = serde_json::from_str(&text)
                    .unwrap_or_else(|e| panic!("{case}: report is not JSON ({e})"));
                assert!(json.get("iterations").is_some(), "{case}: {text}");
            } else {
                let e = stderr(&o);
                assert!(
                    names_option(&e, option),
                    "{case}: the message does not name it: {e}"
                );
                assert_untouched(&report);
            }
        }
    }
}

/// A wait of 1e300 s over UDP panicked in `Duration::from_secs_f64` (issue 30, class 5: no
/// abort on a number); it is refused by name, as every unbounded count of the device is.
#[test]
fn device_waits_and_counts_beyond_their_bounds_are_refused_by_name() {
    let ssp = harness::treadmill_ssp();
    let controller = ssp.parent().unwrap().join("ImpedanceController.fmu");
    for (option, value) in [
        ("--udp-timeout", "1e300"),
        ("--max-catch-up", "18446744073709551615"),
        ("--log-capacity", "0"),
    ] {
        let arg = format!("{option}={value}");
        let o = legsim_within(
            &[
                "device",
                "--controller",
                p(&controller),
                "--udp",
                "127.0.0.1:9",
                "--as-fast-as-possible",
                "--duration",
                "0.01",
                arg.as_str(),
            ],
            Duration::from_secs(30),
        );
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "legsim device {arg}: {e}");
        assert!(names_option(&e, option), "legsim device {arg}: {e}");
    }
}

// The numeric options of `legsim sweep`, `legsim tune` and `legsim demo`, as those of run,
// estimate and device above.

/// Every value of [`NUMBERS`], then integers beyond any useful count and beyond `u64`.
fn numbers_and_counts() -> Vec<String> {
    let mut values: Vec<String> = NUMBERS.iter().map(|s| s.to_string()).collect();
    values.extend(["100000000".into(), "18446744073709551616".into()]);
    values
}

/// `.partial` files anywhere in `dir` (a failed or finished case must leave none).
fn any_partials(dir: &Path) -> Vec<PathBuf> {
    partials(dir, "")
}

/// One case of a numeric-option table: a refusal that names `option` and left `kept` as it
/// was, or a success that `ok` accepts (a bounded, correct run). A `.partial` file is left
/// only by a failure that computed something and says where it is (then it is removed here).
fn check_case(case: &str, o: &Output, option: &str, kept: &Path, ok: impl Fn() -> String) {
    let e = stderr(o);
    if o.status.success() {
        let problem = ok();
        assert!(problem.is_empty(), "{case}: {problem}");
    } else {
        assert!(
            names_option(&e, option),
            "{case}: the message does not name {option}: {e}"
        );
        assert_untouched(kept);
    }
    for left in any_partials(kept.parent().unwrap()) {
        assert!(
            !o.status.success() && e.contains(p(&left)),
            "{case}: left {left:?} unmentioned: {e}"
        );
        fs::remove_file(left).unwrap();
    }
}

/// `(option as messages name it, the argument with VALUE in it)` of `legsim sweep`.
const SWEEP_OPTIONS: &[(&str, &str)] = &[
    ("--stop-time", "--stop-time=VALUE"),
    ("--step", "--step=VALUE"),
    ("--average-last", "--average-last=VALUE"),
    ("--jobs", "--jobs=VALUE"),
    ("--shard", "--shard=VALUE/2"),
    ("--shard", "--shard=1/VALUE"),
    ("--grid", "--grid=controller.alpha=VALUE"),
    ("--grid", "--grid=controller.alpha=0.9:1.1:VALUE"),
];

#[test]
fn numeric_options_of_sweep_are_refused_by_name_or_run_bounded() {
    let ssp = harness::treadmill_ssp();
    let dir = tempfile::tempdir().unwrap();
    let (out, parquet) = (dir.path().join("runs.csv"), dir.path().join("runs.parquet"));
    let started = Instant::now();
    for (option, template) in SWEEP_OPTIONS {
        for value in numbers_and_counts() {
            let _ = fs::remove_file(&out);
            let _ = fs::remove_file(dir.path().join("runs.csv.options.json"));
            old_results(&parquet);
            let arg = template.replace("VALUE", &value);
            let mut args = vec!["sweep", p(&ssp), &arg, "--out", p(&out)];
            args.extend(["--parquet", p(&parquet)]);
            for (name, default) in [
                ("--grid", "--grid=controller.alpha=1"),
                ("--stop-time", "--stop-time=1.5"),
                ("--average-last", "--average-last=1"),
            ] {
                if *option != name {
                    args.push(default);
                }
            }
            let o = legsim_within(&args, Duration::from_secs(60));
            let case = format!("legsim sweep {arg}");
            check_case(&case, &o, option, &parquet, || {
                let text = fs::read_to_string(&out).unwrap_or_default();
                match text.contains(",ok,") {
                    true => String::new(),
                    false => format!("exit 0 without a successful run: {text}"),
                }
            });
        }
    }
    eprintln!("sweep table: {:.1} s", started.elapsed().as_secs_f64());
}

/// `(option, argument, extra arguments)` of `legsim tune`.
const TUNE_OPTIONS: &[(&str, &str, &[&str])] = &[
    ("--reference-mass", "--reference-mass=VALUE", &[]),
    ("--body-mass", "--body-mass=VALUE", &[]),
    ("--weight-angle", "--weight-angle=VALUE", &[]),
    ("--weight-torque", "--weight-torque=VALUE", &[]),
    (
        "--dorsiflexion-deg",
        "--dorsiflexion-deg=VALUE",
        &["--target", "criterion"],
    ),
    (
        "--clearance",
        "--clearance=VALUE",
        &["--target", "criterion"],
    ),
    ("--stop-time", "--stop-time=VALUE", &[]),
    ("--step", "--step=VALUE", &[]),
    ("--average-last", "--average-last=VALUE", &[]),
    ("--max-iters", "--max-iters=VALUE", &[]),
    ("--tolerance", "--tolerance=VALUE", &[]),
    ("--tune", "--tune=controller.alpha=VALUE:1.5", &[]),
    ("--tune", "--tune=controller.alpha=0.5:VALUE", &[]),
    ("--tune", "--tune=controller.alpha=0.5:1.5:VALUE", &[]),
];

#[test]
fn numeric_options_of_tune_are_refused_by_name_or_run_bounded() {
    let ssp = harness::treadmill_ssp();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tuned");
    fs::create_dir_all(&out).unwrap();
    let history = out.join("history.csv");
    let started = Instant::now();
    for (option, template, extra) in TUNE_OPTIONS {
        for value in numbers_and_counts() {
            old_results(&history);
            let _ = fs::remove_file(out.join("tune.json"));
            let arg = template.replace("VALUE", &value);
            let mut args = vec!["tune", p(&ssp), &arg, "--out", p(&out)];
            args.extend(*extra);
            for (name, default) in [
                ("--tune", "--tune=controller.alpha=0.8:1.2"),
                ("--stop-time", "--stop-time=1.5"),
                ("--average-last", "--average-last=1"),
                ("--max-iters", "--max-iters=1"),
            ] {
                if *option != name {
                    args.push(default);
                }
            }
            let o = legsim_within(&args, Duration::from_secs(60));
            let case = format!("legsim tune {arg} {}", extra.join(" "));
            check_case(&case, &o, option, &history, || {
                let text = fs::read_to_string(out.join("tune.json")).unwrap_or_default();
                match serde_json::from_str::<serde_json::Value>(&text) {
                    Ok(json) if json.get("best").is_some() => String::new(),
                    _ => format!("exit 0 without a tune.json with the best point: {text}"),
                }
            });
        }
    }
    eprintln!("tune table: {:.1} s", started.elapsed().as_secs_f64());
}

#[test]
fn numeric_options_of_demo_are_refused_by_name_or_run_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let summary = dir.path().join("summary.json");
    for option in ["--strides", "--average-last"] {
        for value in numbers_and_counts() {
            old_results(&summary);
            let arg = format!("{option}={value}");
            let args = [
                "demo",
                "--out",
                p(dir.path()),
                "--set",
                "A",
                "--paper-only",
                "--no-build",
                &arg,
            ];
            let o = legsim_within(&args, Duration::from_secs(60));
            let case = format!("legsim demo {arg}");
            check_case(&case, &o, option, &summary, || {
                let text = fs::read_to_string(&summary).unwrap();
                match text.contains("\"sets\"") {
                    true => String::new(),
                    false => format!("exit 0 without a summary: {text}"),
                }
            });
        }
    }
}

// Every output of the demo is replaced whole or not at all: a write that fails midway (here:
// the file size limit, RLIMIT_FSIZE, reached while writing it) leaves the existing file.

/// `legsim ARGS` with writes limited to `kib` KiB per file (SIGXFSZ ignored, so a write
/// beyond it fails with EFBIG as on a full disk).
fn legsim_with_file_limit(kib: u64, args: &[&str]) -> Output {
    let script = format!("trap '' XFSZ; ulimit -f {kib}; exec \"$0\" \"$@\"");
    Command::new("bash")
        .arg("-c")
        .arg(script)
        .arg(legsim_bin())
        .args(args)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

/// Issue 30, class 2: on a full disk (the file size limit reached while writing the results)
/// the message's row count is the complete rows on the disk, and no row is cut short.
#[test]
fn on_a_full_disk_the_run_counts_the_rows_it_kept() {
    let ssp = harness::treadmill_ssp();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.csv");
    // 32 MiB: above every file the run unpacks (a test build's plant library is up to about
    // 20 MB), below the results of 60 s (about 45 MB).
    let o = legsim_with_file_limit(
        32768,
        &["run", p(&ssp), "--stop-time", "60", "--out", p(&out)],
    );
    let e = stderr(&o);
    assert!(!o.status.success(), "{e}");
    let said: usize = e
        .split(" rows were written")
        .next()
        .and_then(|head| head.rsplit(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no row count in: {e}"));
    let text = fs::read_to_string(&out).unwrap();
    assert!(text.ends_with('\n'), "a last line cut short was kept");
    let rows = text.lines().count() - 1;
    assert!(rows > 10, "{rows} rows");
    assert_eq!(said, rows, "{e}");
}

#[test]
fn a_demo_that_fails_while_writing_leaves_its_earlier_outputs_whole() {
    let dir = tempfile::tempdir().unwrap();
    let out = p(dir.path());
    // The prescribed subject walks every stride: each output has content to cut short.
    let common = [
        "--set",
        "A",
        "--paper-only",
        "--average-last",
        "2",
        "--param",
        "plant.subject=0",
    ];
    let mut first = vec!["demo", "--out", out, "--no-build", "--strides", "4"];
    first.extend(common);
    let o = legsim_within(&first, Duration::from_secs(120));
    assert!(o.status.success(), "{}", stderr(&o));
    let size = |name: &str| fs::metadata(dir.path().join(name)).unwrap().len();
    let (summary, csv, png) = (
        size("summary.json"),
        size("gait_cycle.csv"),
        size("gait_cycle.png"),
    );
    // Written in this order; a limit between the earlier files' sizes and the target's
    // makes the target's write the one that fails.
    for (target, before, length) in [
        ("gait_cycle.csv", summary, csv),
        ("gait_cycle.png", summary.max(csv), png),
    ] {
        let kib = before / 1024 + 1;
        assert!(
            kib * 1024 < length,
            "{target}: {length} B, earlier files {before} B"
        );
        let old = fs::read(dir.path().join(target)).unwrap();
        let mut again = vec!["demo", "--out", out, "--from-csv"];
        again.extend(common);
        let o = legsim_with_file_limit(kib, &again);
        let e = stderr(&o);
        assert!(!o.status.success(), "{target}: exit 0 at {kib} KiB: {e}");
        let now = fs::read(dir.path().join(target)).unwrap();
        assert!(
            now == old,
            "{target}: {} B left of {} B",
            now.len(),
            old.len()
        );
        assert!(
            e.contains(target),
            "{target}: the message names no file: {e}"
        );
        assert!(any_partials(dir.path()).is_empty(), "{target}");
    }
}

/// `legsim subject`'s counts and physical options are bounded before anything is allocated or
/// walked (issue 30, class 5): `--population 99999999999` aborted on an 800 GB allocation.
#[test]
fn subject_options_are_refused_by_name_before_allocation() {
    let dir = tempfile::tempdir().unwrap();
    let out = p(dir.path());
    for (option, value) in [
        ("--population", "99999999999"),
        ("--generations", "0"),
        ("--sigma", "nan"),
        ("--duration", "1e9"),
        ("--substep", "0.0003"),
        ("--body-mass", "1000"),
        ("--stride-period", "0.1"),
        ("--speed", "0"),
    ] {
        let o = legsim_within(
            &["subject", "optimize", "--out", out, option, value],
            Duration::from_secs(20),
        );
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{option} {value}: {e}");
        assert!(e.contains(option), "{option} {value}: {e}");
    }
    assert!(fs::read_dir(dir.path()).unwrap().next().is_none());
}

/// `legsim subject respond` changes the paper's controller, so it needs a set, and its change
/// is bounded (the controller's equilibria are bounded to +-30 deg).
#[test]
fn subject_respond_refuses_what_it_cannot_walk() {
    for (args, says) in [
        (vec!["--delta", "0.1"], "--controller-set"),
        (vec!["--controller-set", "B", "--delta", "0"], "--delta"),
        (vec!["--controller-set", "B", "--delta", "inf"], "--delta"),
        (
            vec!["--controller-set", "B", "--equilibrium", "4"],
            "--equilibrium",
        ),
    ] {
        let mut all = vec!["subject", "respond"];
        all.extend(args.iter().copied());
        let o = legsim_within(&all, Duration::from_secs(20));
        let e = stderr(&o);
        assert!(!o.status.success(), "{args:?}: {e}");
        assert!(e.contains(says), "{args:?}: {e}");
    }
}
