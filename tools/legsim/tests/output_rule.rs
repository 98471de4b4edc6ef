//! Issue 30, class 1, "one output rule, in one place, used by every command": every output
//! option of every command set to each of the command's inputs, to a FIFO and to a private
//! character device (`mknod c 1 3` in a temporary directory, never the real /dev/null).
//!
//! Each command runs under a timeout (a hang fails the test). The binary is `$LEGSIM` when set
//! (what `tests/run` builds), else this crate's.

mod common;

use common::legsim_within;

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

use legsim_test_models::harness::LOOP_SYSTEM as LOOP;
use legsim_test_models::harness::{self, TestFmu};

fn text(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn s(path: &Path) -> String {
    path.to_str().unwrap().to_string()
}

/// Every file below `path` (or `path` itself) with its bytes: what must be the same after a
/// refused command.
fn snapshot(path: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    if path.is_dir() {
        let mut entries: Vec<PathBuf> = fs::read_dir(path)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        entries.iter().flat_map(|e| snapshot(e)).collect()
    } else {
        vec![(path.to_path_buf(), fs::read(path).unwrap_or_default())]
    }
}

const EXPERIMENT: &str = r#"<ssd:DefaultExperiment startTime="0" stopTime="1"/>"#;

/// A sweep's runs.csv of one run (for merge and plot).
const RUNS: &str = "run,controller.alpha,peak_torque_nm,status,error\n0,1,50,ok,\n";

/// The inputs of every command, in one private directory (copies: a regression here must not
/// destroy the shared test FMUs).
struct Inputs {
    dir: tempfile::TempDir,
    system: harness::SystemDir,
    unpacked_fmu: PathBuf,
    treadmill: PathBuf,
    controller: PathBuf,
    plant: PathBuf,
}

impl Inputs {
    fn new() -> Inputs {
        let dir = tempfile::tempdir().unwrap();
        let system = harness::system_dir(&[TestFmu::FirstOrder, TestFmu::Gain], LOOP, EXPERIMENT);
        let unpacked_fmu = dir.path().join("Gain");
        unzip(&system.path().join("resources/Gain.fmu"), &unpacked_fmu);
        let shipped = harness::treadmill_ssp();
        let fmus = shipped.parent().unwrap();
        let copy = |name: &str| {
            let to = dir.path().join(name);
            fs::copy(fmus.join(name), &to).unwrap();
            to
        };
        let treadmill = copy("treadmill.ssp");
        let controller = copy("ImpedanceController.fmu");
        let plant = copy("ProsthesisPlant.fmu");
        let winter = harness::workspace_root().join("data/winter2009_reference_every3.csv");
        for name in ["data.csv", "moments.sto", "forces.mot", "reference.csv"] {
            fs::copy(&winter, dir.path().join(name)).unwrap();
        }
        fs::write(dir.path().join("a.csv"), RUNS).unwrap();
        fs::write(dir.path().join("b.csv"), RUNS).unwrap();
        let replay: String = (0..100)
            .map(|k| format!("{},0,0,0\n", k as f64 * 0.001))
            .collect();
        fs::write(
            dir.path().join("replay.csv"),
            format!("time,ankle_angle,ankle_velocity,heel_force\n{replay}"),
        )
        .unwrap();
        fs::write(dir.path().join("mapping.toml"), "").unwrap();
        Inputs {
            dir,
            system,
            unpacked_fmu,
            treadmill,
            controller,
            plant,
        }
    }

    fn file(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }
}

fn unzip(archive: &Path, to: &Path) {
    let mut zip = zip::ZipArchive::new(fs::File::open(archive).unwrap()).unwrap();
    zip.extract(to).unwrap();
}

/// A command's arguments with one output at the given path.
type Build = Box<dyn Fn(&Path) -> Vec<String>>;

/// One output option of one command: its arguments with that output at `out`, and the
/// inputs it reads (each of which the output is set to in turn).
struct Case {
    name: &'static str,
    option: &'static str,
    inputs: Vec<PathBuf>,
    args: Build,
}

fn words(list: &[&str]) -> Vec<String> {
    list.iter().map(|w| w.to_string()).collect()
}

/// `list` with `out` after `option` (and the paths given as paths).
fn with(list: &[&str], option: &str, out: &Path) -> Vec<String> {
    let mut v = words(list);
    if option.is_empty() {
        v.push(s(out));
    } else {
        v.extend([option.to_string(), s(out)]);
    }
    v
}

/// Every command's output options. `run` and `device` are short runs; the others are refused
/// before anything runs or end quickly.
fn cases(i: &Inputs) -> Vec<Case> {
    let sys = s(i.system.path());
    let ssd = s(&i.system.path().join("SystemStructure.ssd"));
    let fmu_dir = s(&i.unpacked_fmu);
    let treadmill = s(&i.treadmill);
    let controller = s(&i.controller);
    let plant = s(&i.plant);
    let data = s(&i.file("data.csv"));
    let moments = s(&i.file("moments.sto"));
    let forces = s(&i.file("forces.mot"));
    let reference = s(&i.file("reference.csv"));
    let (a, b) = (s(&i.file("a.csv")), s(&i.file("b.csv")));
    let replay = s(&i.file("replay.csv"));
    let mapping = s(&i.file("mapping.toml"));
    let sys_files = vec![
        i.system.path().to_path_buf(),
        i.system.path().join("SystemStructure.ssd"),
        i.system.path().join("resources/Gain.fmu"),
        i.system.path().join("resources/new.ssv"),
    ];
    let mut fmu_files = vec![
        i.unpacked_fmu.join("modelDescription.xml"),
        i.unpacked_fmu.join("binaries/linux64/new.so"),
    ];
    fmu_files.extend(
        fs::read_dir(i.unpacked_fmu.join("binaries/linux64"))
            .unwrap()
            .map(|e| e.unwrap().path()),
    );
    let case = |name, option, inputs: Vec<PathBuf>, f: Build| Case {
        name,
        option,
        inputs,
        args: f,
    };
    vec![
        case("run SSP dir", "--out", sys_files.clone(), {
            let sys = sys.clone();
            Box::new(move |o| with(&["run", &sys, "--step", "0.1"], "--out", o))
        }),
        case("run SSD", "--out", sys_files[1..].to_vec(), {
            let ssd = ssd.clone();
            Box::new(move |o| with(&["run", &ssd, "--step", "0.1"], "--out", o))
        }),
        case("run unpacked FMU", "--out", fmu_files.clone(), {
            let f = fmu_dir.clone();
            Box::new(move |o| with(&["run", &f, "--step", "0.1"], "--out", o))
        }),
        case(
            "run --controller",
            "--out",
            vec![i.controller.clone(), i.file("mapping.toml")],
            {
                let (t, c, m) = (treadmill.clone(), controller.clone(), mapping.clone());
                Box::new(move |o| {
                    with(
                        &[
                            "run",
                            &t,
                            "--stop-time",
                            "0.01",
                            "--controller",
                            &c,
                            "--mapping",
                            &m,
                        ],
                        "--out",
                        o,
                    )
                })
            },
        ),
        case(
            "run --opensim",
            "--opensim",
            vec![i.system.path().join("resources")],
            {
                let sys = sys.clone();
                let out = s(&i.file("run.csv"));
                Box::new(move |o| {
                    with(
                        &["run", &sys, "--step", "0.1", "--out", &out],
                        "--opensim",
                        o,
                    )
                })
            },
        ),
        case("sweep", "--out", vec![i.treadmill.clone()], {
            let t = treadmill.clone();
            Box::new(move |o| {
                with(
                    &[
                        "sweep",
                        &t,
                        "--grid",
                        "controller.alpha=1",
                        "--stop-time",
                        "4",
                        "--average-last",
                        "1",
                    ],
                    "--out",
                    o,
                )
            })
        }),
        case("sweep --parquet", "--parquet", vec![i.treadmill.clone()], {
            let t = treadmill.clone();
            let out = s(&i.file("runs.csv"));
            Box::new(move |o| {
                with(
                    &[
                        "sweep",
                        &t,
                        "--grid",
                        "controller.alpha=1",
                        "--stop-time",
                        "4",
                        "--average-last",
                        "1",
                        "--out",
                        &out,
                    ],
                    "--parquet",
                    o,
                )
            })
        }),
        case(
            "sweep merge",
            "--out",
            vec![i.file("a.csv"), i.file("b.csv")],
            {
                let (a, b) = (a.clone(), b.clone());
                Box::new(move |o| with(&["sweep", "merge", &a, &b], "--out", o))
            },
        ),
        case("sweep plot", "--out", vec![i.file("a.csv")], {
            let a = a.clone();
            Box::new(move |o| {
                with(
                    &["sweep", "plot", &a, "--metric", "peak_torque_nm"],
                    "--out",
                    o,
                )
            })
        }),
        case(
            "estimate",
            "--out",
            vec![
                i.file("data.csv"),
                i.file("moments.sto"),
                i.file("forces.mot"),
            ],
            Box::new(move |o| {
                with(
                    &[
                        "estimate",
                        "--data",
                        &data,
                        "--moments",
                        &moments,
                        "--forces",
                        &forces,
                        "--set",
                        "C",
                        "--no-plot",
                    ],
                    "--out",
                    o,
                )
            }),
        ),
        case(
            "tune",
            "--out",
            vec![i.treadmill.clone(), i.file("reference.csv")],
            {
                let t = treadmill.clone();
                Box::new(move |o| {
                    with(
                        &[
                            "tune",
                            &t,
                            "--tune",
                            "controller.alpha=0.5:1.5",
                            "--target",
                            "winter",
                            "--reference",
                            &reference,
                            "--max-iters",
                            "0",
                            "--stop-time",
                            "0.5",
                        ],
                        "--out",
                        o,
                    )
                })
            },
        ),
        case(
            "device --log",
            "--log",
            vec![
                i.controller.clone(),
                i.plant.clone(),
                i.file("mapping.toml"),
            ],
            {
                let (c, p, m) = (controller.clone(), plant.clone(), mapping.clone());
                Box::new(move |o| {
                    with(
                        &[
                            "device",
                            "--controller",
                            &c,
                            "--sil",
                            &p,
                            "--mapping",
                            &m,
                            "--as-fast-as-possible",
                            "--duration",
                            "0.05",
                        ],
                        "--log",
                        o,
                    )
                })
            },
        ),
        case(
            "device --report",
            "--report",
            vec![i.controller.clone(), i.file("replay.csv")],
            {
                let c = controller.clone();
                Box::new(move |o| {
                    with(
                        &[
                            "device",
                            "--controller",
                            &c,
                            "--replay",
                            &replay,
                            "--as-fast-as-possible",
                            "--duration",
                            "0.05",
                        ],
                        "--report",
                        o,
                    )
                })
            },
        ),
    ]
}

#[test]
fn every_output_set_to_every_input_is_refused_and_the_input_kept() {
    let inputs = Inputs::new();
    for case in cases(&inputs) {
        for input in &case.inputs {
            // What the refused command must leave as it was: the input and, for a file inside
            // a directory input, that directory.
            let kept = if input.exists() {
                input.clone()
            } else {
                input.parent().unwrap().to_path_buf()
            };
            let before = snapshot(&kept);
            let args = (case.args)(input);
            let o = legsim_within(&args, Duration::from_secs(60));
            let e = text(&o);
            let label = format!("{} {} = {}", case.name, case.option, input.display());
            assert!(!o.status.success(), "{label}: exit 0: {e}");
            assert!(
                e.contains(case.option),
                "{label}: the option is not named: {e}"
            );
            assert!(e.contains("input"), "{label}: the clash is not said: {e}");
            assert_eq!(snapshot(&kept), before, "{label}: the input changed");
        }
    }
}

#[test]
fn two_outputs_of_one_command_are_refused_as_one_file() {
    let inputs = Inputs::new();
    let both = inputs.file("both");
    let o = legsim_within(
        &words(&[
            "device",
            "--controller",
            &s(&inputs.controller),
            "--sil",
            &s(&inputs.plant),
            "--as-fast-as-possible",
            "--duration",
            "0.05",
            "--log",
            &s(&both),
            "--report",
            &s(&inputs.dir.path().join(".").join("both")),
        ]),
        Duration::from_secs(60),
    );
    let e = text(&o);
    assert!(
        !o.status.success() && e.contains("--log") && e.contains("--report"),
        "{e}"
    );
    assert!(!both.exists(), "written although refused");
    let o = legsim_within(
        &words(&[
            "sweep",
            &s(&inputs.treadmill),
            "--grid",
            "controller.alpha=1",
            "--out",
            &s(&inputs.file("r.csv")),
            "--parquet",
            &s(&both),
            "--plot",
            &s(&both),
        ]),
        Duration::from_secs(60),
    );
    let e = text(&o);
    assert!(
        !o.status.success() && e.contains("--parquet") && e.contains("--plot"),
        "{e}"
    );
}

/// A private character device with the numbers of /dev/null (1, 3) in its own directory, or
/// `None` where nodes cannot be made (not root): then the FIFO cases still run.
fn private_null(dir: &Path) -> Option<PathBuf> {
    let node = dir.join("null");
    let made = Command::new("mknod")
        .args([s(&node).as_str(), "c", "1", "3"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|st| st.success());
    made.then_some(node)
}

fn kind(path: &Path) -> String {
    use std::os::unix::fs::FileTypeExt;
    let t = fs::symlink_metadata(path).unwrap().file_type();
    if t.is_char_device() {
        "char device".into()
    } else if t.is_fifo() {
        "fifo".into()
    } else {
        format!("{t:?}")
    }
}

/// The command ended (no hang), the target is still what it was, and nothing (a sidecar, a
/// `.partial`) was put beside it.
fn assert_kept_special(label: &str, o: &Output, target: &Path, was: &str, option: &str) {
    let e = text(o);
    assert_eq!(kind(target), was, "{label}: the target was replaced: {e}");
    let beside: Vec<PathBuf> = fs::read_dir(target.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p != target)
        .collect();
    assert!(
        beside.is_empty(),
        "{label}: files beside the target: {beside:?}"
    );
    assert!(
        o.status.success() || e.contains(option) || e.contains(&s(target)),
        "{label}: failed without naming the target: {e}"
    );
}

/// Opens `fifo` for reading in a thread and drains it, as `cat fifo` would.
fn drain(fifo: &Path) -> std::thread::JoinHandle<usize> {
    let fifo = fifo.to_path_buf();
    std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = fs::File::open(&fifo).and_then(|mut f| f.read_to_end(&mut v));
        v.len()
    })
}

/// Opens `fifo` for writing and closes it, without waiting for a reader: a waiting reader
/// sees end of file.
fn release(fifo: &Path) {
    use std::os::unix::fs::OpenOptionsExt;
    const O_NONBLOCK: i32 = 0o4000; // Linux
    drop(
        fs::OpenOptions::new()
            .write(true)
            .custom_flags(O_NONBLOCK)
            .open(fifo),
    );
}

fn mkfifo(path: &Path) {
    assert!(Command::new("mkfifo").arg(path).status().unwrap().success());
}

#[test]
fn a_device_or_fifo_output_is_written_through_or_refused_never_replaced() {
    let inputs = Inputs::new();
    let mut devices = 0;
    for case in cases(&inputs) {
        let dir = tempfile::tempdir().unwrap();
        if let Some(node) = private_null(dir.path()) {
            devices += 1;
            let o = legsim_within(&(case.args)(&node), Duration::from_secs(120));
            assert_kept_special(
                &format!("{} {} = c 1 3", case.name, case.option),
                &o,
                &node,
                "char device",
                case.option,
            );
        }
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe");
        mkfifo(&fifo);
        let reader = drain(&fifo);
        let o = legsim_within(&(case.args)(&fifo), Duration::from_secs(120));
        assert_kept_special(
            &format!("{} {} = FIFO", case.name, case.option),
            &o,
            &fifo,
            "fifo",
            case.option,
        );
        // A refused FIFO was never opened: release the reader (without blocking: a reader that
        // already saw the command's end of file is gone).
        while !reader.is_finished() {
            release(&fifo);
            std::thread::sleep(Duration::from_millis(10));
        }
        reader.join().unwrap();
    }
    if private_null(tempfile::tempdir().unwrap().path()).is_some() {
        assert!(devices > 0);
    }
}

#[test]
fn the_worst_case_sweep_and_merge_to_a_device_write_through_and_succeed() {
    let inputs = Inputs::new();
    let dir = tempfile::tempdir().unwrap();
    let Some(node) = private_null(dir.path()) else {
        eprintln!("skipped: mknod needs root (the FIFO cases above still ran)");
        return;
    };
    for case in cases(&inputs)
        .into_iter()
        .filter(|c| c.name == "sweep" || c.name == "sweep merge")
    {
        let o = legsim_within(&(case.args)(&node), Duration::from_secs(120));
        assert!(o.status.success(), "{}: {}", case.name, text(&o));
        assert_kept_special(case.name, &o, &node, "char device", case.option);
    }
}

#[test]
fn a_fifo_nobody_reads_does_not_hang_a_sweep() {
    let inputs = Inputs::new();
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    mkfifo(&fifo);
    let case = cases(&inputs)
        .into_iter()
        .find(|c| c.name == "sweep")
        .unwrap();
    let o = legsim_within(&(case.args)(&fifo), Duration::from_secs(60));
    let e = text(&o);
    assert!(!o.status.success() && e.contains("nobody read"), "{e}");
    assert_eq!(kind(&fifo), "fifo");
}
