//! `legsim run MODEL.fmu`: one FMU run alone on its DefaultExperiment (issue 17), as fmpy and
//! OMSimulator take it, with `--param NAME=VALUE`, the usual overrides, and `legsim info` on
//! the same file.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use legsim_test_models::harness::{self, TestFmu};

const LEGSIM: &str = env!("CARGO_BIN_EXE_legsim");

/// FirstOrder.fmu (`x' = (u - x) / T`, DefaultExperiment 0..1 s, step 0.01 s).
fn first_order() -> &'static Path {
    &harness::fmus([TestFmu::FirstOrder])[0]
}

fn legsim(args: &[&str], fmu: &Path, out: Option<&Path>) -> Output {
    let mut command = Command::new(LEGSIM);
    command.arg("run").arg(fmu).args(args);
    if let Some(out) = out {
        command.arg("--out").arg(out);
    }
    command.output().unwrap()
}

/// The header and the rows of a result CSV.
fn read_csv(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().expect("a header").to_string();
    let rows = lines
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn one_fmu_runs_on_its_default_experiment_with_param() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.csv");
    let o = legsim(
        &["--param", "x0=2", "--param", "T=0.5"],
        first_order(),
        Some(&out),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, rows) = read_csv(&out);
    assert_eq!(header, "time,FirstOrder.x");
    // 0..1 s at 0.01 s: the modelDescription's DefaultExperiment.
    assert_eq!(rows.len(), 101);
    assert_eq!(rows[100][0], 1.0);
    for row in &rows {
        let exact = 2.0 * (-row[0] / 0.5).exp();
        assert!((row[1] - exact).abs() < 1e-12, "{row:?} vs {exact}");
    }
}

#[test]
fn options_override_the_default_experiment_and_names_may_be_qualified() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.csv");
    let args = [
        "--stop-time",
        "0.5",
        "--step",
        "0.1",
        "--param",
        "FirstOrder.x0=1",
        "--record",
        "x,FirstOrder.T",
    ];
    let o = legsim(&args, first_order(), Some(&out));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, rows) = read_csv(&out);
    assert_eq!(header, "time,FirstOrder.x,FirstOrder.T");
    assert_eq!(rows.len(), 6);
    assert!((rows[5][0] - 0.5).abs() < 1e-12);
    assert!((rows[5][1] - (-0.5f64).exp()).abs() < 1e-12);
    assert_eq!(rows[5][2], 1.0);
}

#[test]
fn the_start_time_comes_from_the_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let so = harness::build_cdylib("legsim-test-fmu-first-order", "legsim_test_fmu_first_order");
    let xml = legsim_fmi2::description::model_description_xml::<legsim_test_models::FirstOrder>();
    let shifted = xml.replacen(r#"startTime="0.0""#, r#"startTime="0.5""#, 1);
    assert_ne!(shifted, xml, "the description has startTime=\"0.0\"");
    let fmu = dir.path().join("Late.fmu");
    harness::pack_fmu_with_description(&so, "FirstOrder", &shifted, &fmu);
    let out = dir.path().join("x.csv");
    let o = legsim(&["--param", "x0=1"], &fmu, Some(&out));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, rows) = read_csv(&out);
    assert_eq!(
        header, "time,Late.x",
        "the component is named after the file"
    );
    assert_eq!(rows.len(), 51);
    assert_eq!(rows[0][0], 0.5);
    assert_eq!(rows[50][0], 1.0);
}

#[test]
fn a_bad_param_name_is_refused_by_name_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.csv");
    let o = legsim(&["--param", "tau=0.5"], first_order(), Some(&out));
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    for needle in ["--param tau=0.5", "no variable \"tau\"", "u, T, x0"] {
        assert!(stderr.contains(needle), "{needle:?} missing in: {stderr}");
    }
    assert!(!out.exists(), "no CSV for a run that never started");
    let o = legsim(&["--param", "x=1"], first_order(), None);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && stderr.contains("not settable"),
        "{stderr}"
    );
}

#[test]
fn info_reads_the_same_fmu() {
    let o = Command::new(LEGSIM)
        .arg("info")
        .arg(first_order())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("FirstOrder") && stdout.contains("x0"),
        "{stdout}"
    );
}

/// Strings.fmu: String variables of every causality (test-fmus/models/src/strings.rs).
fn strings() -> &'static Path {
    &harness::fmus([TestFmu::Strings])[0]
}

/// The header and the records of a CSV with quoted text fields.
fn read_records(path: &Path) -> (Vec<String>, Vec<csv::StringRecord>) {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader.records().map(Result::unwrap).collect();
    (header, rows)
}

#[test]
fn string_outputs_are_recorded_as_quoted_text() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.csv");
    let o = legsim(&["--stop-time", "0.02"], strings(), Some(&out));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = fs::read_to_string(&out).unwrap();
    assert!(
        text.starts_with(
            "time,Strings.message,Strings.length,Strings.y\n0.0,\"id: none\",8.0,0.0\n"
        ),
        "{text}"
    );
    assert_eq!(text.lines().count(), 4, "{text}");
}

#[test]
fn string_parameters_and_inputs_are_set_with_param_and_every_causality_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.csv");
    let label = r#"a "quoted", text"#;
    let args = [
        "--stop-time",
        "0.02",
        "--param",
        "prefix=3.50",
        "--param",
        &format!("label={label}"),
        "--record",
        "prefix,banner,label,message,length,previous",
    ];
    let o = legsim(&args, strings(), Some(&out));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, rows) = read_records(&out);
    let names = ["prefix", "banner", "label", "message", "length", "previous"];
    let expected: Vec<String> = std::iter::once("time".to_string())
        .chain(names.iter().map(|n| format!("Strings.{n}")))
        .collect();
    assert_eq!(header, expected);
    assert_eq!(rows.len(), 3);
    // A number for a String variable is taken as written ("3.50", not 3.5).
    let message = format!("3.50{label}");
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(&row[1], "3.50");
        assert_eq!(&row[2], "<3.50>");
        assert_eq!(&row[3], label);
        assert_eq!(&row[4], message);
        assert_eq!(
            row[5].parse::<f64>().unwrap(),
            message.chars().count() as f64
        );
        // The local: the label of the last step (none before the first).
        assert_eq!(&row[6], if i == 0 { "" } else { label });
    }
}

#[test]
fn bad_string_values_are_refused_by_name() {
    let long = "x".repeat(legsim_test_models::MAX_PREFIX + 1);
    let o = legsim(&["--param", &format!("prefix={long}")], strings(), None);
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("--param prefix=") && stderr.contains("longer than 64"),
        "{stderr}"
    );
    let o = legsim(&["--param", "length=3"], strings(), None);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && stderr.contains("not settable"),
        "{stderr}"
    );
}

/// fmpy's FMU2Slave on Strings.fmu: set prefix and label, then at t = 0, 0.01, 0.02 (each
/// after the step to it) print message and previous, one line each, tab-separated.
const FMPY_STRINGS: &str = r#"
import sys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
path, prefix, label = sys.argv[1:4]
md = read_model_description(path)
vr = {v.name: v.valueReference for v in md.modelVariables}
s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
              modelIdentifier=md.coSimulation.modelIdentifier, instanceName="s")
s.instantiate()
s.setupExperiment(startTime=0.0)
s.setString([vr["prefix"]], [prefix])
s.setString([vr["label"]], [label])
s.enterInitializationMode()
s.exitInitializationMode()
for n in range(3):
    if n > 0:
        s.doStep(currentCommunicationPoint=(n - 1) * 0.01, communicationStepSize=0.01)
    texts = s.getString([vr["message"], vr["previous"]])
    print("\t".join(t.decode("utf-8") for t in texts))
s.terminate()
s.freeInstance()
"#;

/// The cross-check with an independent importer, where the workspace's `.venv` (made by
/// tests/run) or `$LEGSIM_PYTHON` has fmpy; elsewhere it says it skipped and why.
#[test]
fn fmpy_reads_the_texts_legsim_records() {
    let python = std::env::var_os("LEGSIM_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| harness::workspace_root().join(".venv/bin/python"));
    let has_fmpy = Command::new(&python)
        .args(["-c", "import fmpy"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_fmpy {
        eprintln!(
            "skipped: no fmpy at {} (tests/run creates .venv)",
            python.display()
        );
        return;
    }
    let (prefix, label) = ("Grüße, ", r#"a "b""#);
    let o = Command::new(&python)
        .args(["-c", FMPY_STRINGS])
        .arg(strings())
        .args([prefix, label])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let fmpy: Vec<String> = String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.csv");
    let args = [
        "--stop-time",
        "0.02",
        "--param",
        &format!("prefix={prefix}"),
        "--param",
        &format!("label={label}"),
        "--record",
        "message,previous",
    ];
    let run = legsim(&args, strings(), Some(&out));
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let (_, rows) = read_records(&out);
    let ours: Vec<String> = rows
        .iter()
        .map(|r| format!("{}\t{}", &r[1], &r[2]))
        .collect();
    assert_eq!(ours, fmpy);
    assert_eq!(ours[1], format!("{prefix}{label}\t{label}"));
}

#[test]
fn sweep_refuses_an_fmu_alone_by_saying_what_it_needs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("runs.csv");
    let o = Command::new(LEGSIM)
        .arg("sweep")
        .arg(first_order())
        .args(["--grid", "FirstOrder.T=1:2:1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && stderr.contains("need an SSP system"),
        "{stderr}"
    );
    assert!(!out.exists());
}

/// The same `Strings` model as an FMI 3.0 FMU (test-fmus/strings3).
fn strings3() -> &'static Path {
    &harness::fmus([TestFmu::Strings3])[0]
}

#[test]
fn fmi3_strings_run_through_the_fmi3_importer_as_the_fmi2_variant_does() {
    // Every causality of String recorded, a String parameter and input set with --param: the
    // FMI 3.0 importer's fmi3SetString / fmi3GetString give the FMI 2.0 variant's rows exactly.
    let dir = tempfile::tempdir().unwrap();
    let label = r#"a "quoted", text"#;
    let args = [
        "--stop-time",
        "0.03",
        "--param",
        "prefix=3.50",
        "--param",
        &format!("label={label}"),
        "--record",
        "prefix,banner,label,message,length,previous,y",
    ];
    let mut texts = Vec::new();
    for (name, fmu) in [("fmi2", strings()), ("fmi3", strings3())] {
        let out = dir.path().join(format!("{name}.csv"));
        let o = legsim(&args, fmu, Some(&out));
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        texts.push(fs::read_to_string(&out).unwrap());
    }
    assert_eq!(texts[0], texts[1]);
    let (_, rows) = read_records(&dir.path().join("fmi3.csv"));
    assert_eq!(rows.len(), 4);
    assert_eq!(&rows[0][2], "<3.50>");
    assert_eq!(&rows[3][4], format!("3.50{label}"));
    assert_eq!(&rows[3][6], label);
    // (`legsim info` reads FMI 2.0 descriptions only: its reader is the third one issue 19
    // merges into the importer.)
}

#[test]
fn fmi3_bad_string_values_are_refused_by_name() {
    let long = "x".repeat(legsim_test_models::MAX_PREFIX + 1);
    let o = legsim(&["--param", &format!("prefix={long}")], strings3(), None);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("prefix") && err.contains("fmi3SetString"),
        "{err}"
    );
}

/// `legsim info --role` (issue 33, item 6): the shipped FMUs meet their contracts in full (the
/// contract table and the declarations agree); a partner's controller under its own names is
/// told what is missing, by name, with a non-zero exit; a plant checked as a controller fails.
#[test]
fn info_checks_an_fmu_against_its_role() {
    let [controller, plant] = harness::treadmill_fmus();
    let info = |fmu: &Path, role: &str| {
        Command::new(env!("CARGO_BIN_EXE_legsim"))
            .args(["info", fmu.to_str().unwrap(), "--role", role])
            .output()
            .unwrap()
    };
    for (fmu, role) in [(&controller, "controller"), (&plant, "plant")] {
        let o = info(fmu, role);
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{role}: {text}{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            text.contains("ankle_torque") && !text.contains("missing"),
            "{text}"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let partner = harness::partner_controller_fmu(dir.path());
    let o = info(&partner, "controller");
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(!o.status.success(), "{text}");
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("heel_force"))
        .unwrap();
    assert!(line.contains("missing"), "{line}");
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing or differ"));
    assert!(!info(&plant, "controller").status.success());
}
