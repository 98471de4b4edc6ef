//! The master on the test FMUs: Jacobi and Gauss-Seidel against their discrete solutions,
//! parameters, recording, packing, and clean stops on FMU failures.

use std::path::Path;

use legsim_cosim::{Coupling, Package, RunOptions, run};
use legsim_test_models::harness::{self, TestFmu};

/// The test FMUs in the resources/ of every system here.
const FMUS: [TestFmu; 3] = [TestFmu::FirstOrder, TestFmu::Gain, TestFmu::Faulty];

const LOOP: &str = r#"
<ssd:Elements>
  <ssd:Component name="ode" source="resources/FirstOrder.fmu">
    <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
      <ssv:ParameterSet version="1.0" name="ode_default"><ssv:Parameters>
        <ssv:Parameter name="T"><ssv:Real value="0.5"/></ssv:Parameter>
        <ssv:Parameter name="x0"><ssv:Real value="0.25"/></ssv:Parameter>
      </ssv:Parameters></ssv:ParameterSet>
    </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
  </ssd:Component>
  <ssd:Component name="gain" source="resources/Gain.fmu"/>
</ssd:Elements>
<ssd:Connections>
  <ssd:Connection startElement="ode" startConnector="x" endElement="gain" endConnector="u"/>
  <ssd:Connection startElement="gain" startConnector="y" endElement="ode" endConnector="u"/>
</ssd:Connections>"#;

const EXPERIMENT: &str = r#"<ssd:DefaultExperiment startTime="0" stopTime="2">
  <ssd:Annotations><ssc:Annotation type="com.opensimulationplatform">
    <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="0.05"/></osp:Algorithm>
  </ssc:Annotation></ssd:Annotations>
</ssd:DefaultExperiment>"#;

struct Table {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn column(&self, name: &str) -> Vec<f64> {
        let i = self
            .header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}"));
        self.rows.iter().map(|r| r[i]).collect()
    }
}

fn parse_csv(text: &str) -> Table {
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    Table { header, rows }
}

fn run_system(
    path: &Path,
    options: &RunOptions,
) -> (anyhow::Result<legsim_cosim::RunSummary>, Table) {
    let package = Package::open(path).unwrap();
    let mut out = Vec::new();
    let result = run(&package, options, &mut out);
    (result, parse_csv(&String::from_utf8(out).unwrap()))
}

fn loop_options(coupling: Coupling) -> RunOptions {
    RunOptions {
        coupling,
        params: vec!["gain.g=0.5".parse().unwrap(), "gain.b=1".parse().unwrap()],
        ..RunOptions::default()
    }
}

/// x_{n+1} = u_n + (x_n - u_n) e^{-h/T}, with u_n the ODE's input over [t_n, t_n + h].
fn ode_step(x: f64, u: f64, h: f64, t: f64) -> f64 {
    u + (x - u) * (-h / t).exp()
}

#[test]
fn gauss_seidel_matches_its_discrete_solution_and_the_analytic_one() {
    let dir = harness::system_dir(&FMUS, LOOP, EXPERIMENT);
    let (result, table) = run_system(dir.path(), &loop_options(Coupling::GaussSeidel));
    let summary = result.unwrap();
    assert_eq!(summary.rows, 41);
    assert_eq!(table.header, ["time", "ode.x", "gain.y"]);
    let (g, b, h, tc) = (0.5, 1.0, 0.05, 0.5);
    let mut x = 0.25;
    for (n, (&xr, &yr)) in table
        .column("ode.x")
        .iter()
        .zip(&table.column("gain.y"))
        .enumerate()
    {
        assert!((xr - x).abs() < 1e-12, "row {n}: x {xr} vs {x}");
        let u = g * x + b;
        assert!((yr - u).abs() < 1e-12, "row {n}: y {yr} vs {u}");
        x = ode_step(x, u, h, tc);
    }
    // Gauss-Seidel with an exact ZOH step is exact for this linear loop up to the hold:
    // close to x(t) = x* + (x0 - x*) e^{-(1-g) t / T}.
    let x_star = b / (1.0 - g);
    let analytic = x_star + (0.25 - x_star) * (-(1.0 - g) * 2.0 / tc).exp();
    let last = *table.column("ode.x").last().unwrap();
    assert!((last - analytic).abs() < 0.02, "{last} vs {analytic}");
    assert_eq!(table.column("time")[40], 2.0);
}

#[test]
fn jacobi_matches_its_discrete_solution_with_the_one_step_delay() {
    let dir = harness::system_dir(&FMUS, LOOP, EXPERIMENT);
    let (result, table) = run_system(dir.path(), &loop_options(Coupling::Jacobi));
    result.unwrap();
    let (g, b, h, tc) = (0.5, 1.0, 0.05, 0.5);
    let mut x = 0.25;
    // The gain's input before the first communication point is its start value 0.
    let mut gain_input = 0.0;
    for (n, (&xr, &yr)) in table
        .column("ode.x")
        .iter()
        .zip(&table.column("gain.y"))
        .enumerate()
    {
        assert!((xr - x).abs() < 1e-12, "row {n}: x {xr} vs {x}");
        // Sampled before the inputs at t_n are set: the gain's output of the old input.
        let u = g * gain_input + b;
        gain_input = x;
        // The row shows the outputs after the inputs at t_n were set.
        assert!((yr - (g * x + b)).abs() < 1e-12, "row {n}: y {yr}");
        x = ode_step(x, u, h, tc);
    }
}

#[test]
fn gauss_seidel_and_jacobi_differ_only_by_the_coupling_delay() {
    let dir = harness::system_dir(&FMUS, LOOP, EXPERIMENT);
    let (_, gs) = run_system(dir.path(), &loop_options(Coupling::GaussSeidel));
    let (_, j) = run_system(dir.path(), &loop_options(Coupling::Jacobi));
    let (a, b) = (gs.column("ode.x"), j.column("ode.x"));
    assert_eq!(a[0], b[0]);
    assert_ne!(a[5], b[5]);
    assert!((a[40] - b[40]).abs() < 0.05);
}

#[test]
fn record_selects_columns_and_stop_and_step_override_the_ssd() {
    let dir = harness::system_dir(&FMUS, LOOP, EXPERIMENT);
    let options = RunOptions {
        record: Some(vec!["gain.y".into(), "ode.T".into()]),
        stop_time: Some(0.5),
        step: Some(0.1),
        ..loop_options(Coupling::Jacobi)
    };
    let (result, table) = run_system(dir.path(), &options);
    result.unwrap();
    assert_eq!(table.header, ["time", "gain.y", "ode.T"]);
    assert_eq!(table.column("time"), [0.0, 0.1, 0.2, 0.3, 0.4, 0.5]);
    assert!(table.column("ode.T").iter().all(|&t| t == 0.5));
}

#[test]
fn unknown_parameters_and_columns_are_named_in_the_error() {
    let dir = harness::system_dir(&FMUS, LOOP, EXPERIMENT);
    let package = Package::open(dir.path()).unwrap();
    let bad = RunOptions {
        params: vec!["gain.nope=1".parse().unwrap()],
        ..RunOptions::default()
    };
    let e = format!("{:#}", run(&package, &bad, Vec::new()).unwrap_err());
    assert!(e.contains("gain.nope"), "{e}");
    let bad = RunOptions {
        params: vec!["nobody.g=1".parse().unwrap()],
        ..RunOptions::default()
    };
    let e = format!("{:#}", run(&package, &bad, Vec::new()).unwrap_err());
    assert!(e.contains("nobody.g"), "{e}");
    let bad = RunOptions {
        params: vec!["ode.x=1".parse().unwrap()],
        ..RunOptions::default()
    };
    let e = format!("{:#}", run(&package, &bad, Vec::new()).unwrap_err());
    assert!(e.contains("ode.x") && e.contains("not settable"), "{e}");
    let bad = RunOptions {
        record: Some(vec!["ode.nothing".into()]),
        ..RunOptions::default()
    };
    let e = format!("{:#}", run(&package, &bad, Vec::new()).unwrap_err());
    assert!(e.contains("ode.nothing"), "{e}");
}

const SETS: &str = r#"
<ssd:Elements>
  <ssd:Component name="gain" source="resources/Gain.fmu">
    <ssd:ParameterBindings>
      <ssd:ParameterBinding source="resources/low.ssv"/>
    </ssd:ParameterBindings>
  </ssd:Component>
  <ssd:Component name="ode" source="resources/FirstOrder.fmu"/>
</ssd:Elements>
<ssd:ParameterBindings>
  <ssd:ParameterBinding source="resources/system.ssv">
    <ssd:ParameterMapping><ssm:ParameterMapping xmlns:ssm="http://ssp-standard.org/SSP1/SystemStructureParameterMapping" version="1.0">
      <ssm:MappingEntry source="tau" target="ode.T"/>
      <ssm:MappingEntry source="tau" target="gain.b"/>
    </ssm:ParameterMapping></ssd:ParameterMapping>
  </ssd:ParameterBinding>
</ssd:ParameterBindings>"#;

#[test]
fn parameter_sets_select_by_name_and_system_parameters_fan_out() {
    let dir = harness::system_dir(&FMUS, SETS, EXPERIMENT);
    let resources = dir.path().join("resources");
    let gain = |g: f64| {
        legsim_cosim::parameters_for::<legsim_test_models::Gain>(&[("g".into(), g)]).unwrap()
    };
    legsim_cosim::write_ssv(&resources, "low", &gain(1.5)).unwrap();
    legsim_cosim::write_ssv(&resources, "high", &gain(3.0)).unwrap();
    let tau = [legsim_cosim::ssp::Parameter {
        name: "tau".into(),
        value: legsim_cosim::ssp::ParameterValue::Real(0.75),
    }];
    legsim_cosim::write_ssv(&resources, "system", &tau).unwrap();
    let record = Some(vec!["gain.g".into(), "gain.b".into(), "ode.T".into()]);
    let first = |options: RunOptions| {
        let (r, t) = run_system(
            dir.path(),
            &RunOptions {
                record: record.clone(),
                stop_time: Some(0.1),
                ..options
            },
        );
        r.unwrap();
        (
            t.column("gain.g")[0],
            t.column("gain.b")[0],
            t.column("ode.T")[0],
        )
    };
    assert_eq!(first(RunOptions::default()), (1.5, 0.75, 0.75));
    let high = RunOptions {
        parameter_set: Some("high".into()),
        ..RunOptions::default()
    };
    assert_eq!(first(high), (3.0, 0.75, 0.75));
    let overridden = RunOptions {
        params: vec!["tau=0.25".parse().unwrap(), "gain.g=7".parse().unwrap()],
        ..RunOptions::default()
    };
    assert_eq!(first(overridden), (7.0, 0.25, 0.25));
    let package = Package::open(dir.path()).unwrap();
    let missing = RunOptions {
        parameter_set: Some("medium".into()),
        ..RunOptions::default()
    };
    let e = format!("{:#}", run(&package, &missing, Vec::new()).unwrap_err());
    assert!(e.contains("medium") && e.contains("low, high"), "{e}");

    // Both sets written in the SSD: SSP 1.0 applies every binding in document order, so the
    // last one wins by default (as OMSimulator does); a name still selects one.
    let both = SETS.replace(
        r#"<ssd:ParameterBinding source="resources/low.ssv"/>"#,
        r#"<ssd:ParameterBinding source="resources/low.ssv"/>
      <ssd:ParameterBinding source="resources/high.ssv"/>"#,
    );
    let dir = harness::system_dir(&FMUS, &both, EXPERIMENT);
    let resources = dir.path().join("resources");
    legsim_cosim::write_ssv(&resources, "low", &gain(1.5)).unwrap();
    legsim_cosim::write_ssv(&resources, "high", &gain(3.0)).unwrap();
    legsim_cosim::write_ssv(&resources, "system", &tau).unwrap();
    let first = |options: RunOptions| {
        let (r, t) = run_system(
            dir.path(),
            &RunOptions {
                record: record.clone(),
                stop_time: Some(0.1),
                ..options
            },
        );
        r.unwrap();
        t.column("gain.g")[0]
    };
    assert_eq!(first(RunOptions::default()), 3.0);
    let low = RunOptions {
        parameter_set: Some("low".into()),
        ..RunOptions::default()
    };
    assert_eq!(first(low), 1.5);
}

fn run_faulty(mode: i32) -> (String, Table) {
    let dir = harness::system_dir(&FMUS, harness::FAULTY_SYSTEM, EXPERIMENT);
    let options = RunOptions {
        params: vec![
            format!("bad.mode={mode}").parse().unwrap(),
            "bad.fail_time=0.5".parse().unwrap(),
        ],
        step: Some(0.1),
        ..RunOptions::default()
    };
    let (result, table) = run_system(dir.path(), &options);
    (format!("{:#}", result.unwrap_err()), table)
}

#[test]
fn an_fmu_error_stops_the_master_with_every_row_so_far() {
    let (e, table) = run_faulty(legsim_test_models::fault::ERROR);
    // Rows t = 0 .. 0.5 were written before the failing step from 0.5.
    assert_eq!(table.column("time"), [0.0, 0.1, 0.2, 0.3, 0.4, 0.5]);
    for needle in [
        "'bad'",
        "fmi2DoStep",
        "t = 0.5",
        "fmi2Error",
        "injected error",
        "6 rows",
    ] {
        assert!(e.contains(needle), "{needle:?} missing in: {e}");
    }
}

#[test]
fn a_discard_stops_the_fixed_step_master() {
    let (e, table) = run_faulty(legsim_test_models::fault::DISCARD);
    assert_eq!(table.rows.len(), 6);
    assert!(e.contains("fmi2Discard") && e.contains("fmi2DoStep"), "{e}");
}

#[test]
fn a_panic_inside_the_fmu_stops_the_master_cleanly() {
    let (e, table) = run_faulty(legsim_test_models::fault::PANIC);
    assert_eq!(table.rows.len(), 6);
    assert!(
        e.contains("'bad'") && e.contains("fmi2DoStep") && e.contains("injected panic"),
        "{e}"
    );
}

#[test]
fn a_packed_ssp_runs_like_the_directory() {
    let dir = harness::system_dir(&FMUS, LOOP, EXPERIMENT);
    let out = tempfile::tempdir().unwrap();
    let ssp = out.path().join("loop.ssp");
    let [ode, gain, _] = harness::fmus(FMUS);
    // The directory's resources/ holds the FMUs already; pass them explicitly too.
    legsim_cosim::pack(dir.path(), &[ode.clone(), gain.clone()], &ssp).unwrap();
    let (r1, a) = run_system(&ssp, &loop_options(Coupling::GaussSeidel));
    let (r2, b) = run_system(dir.path(), &loop_options(Coupling::GaussSeidel));
    r1.unwrap();
    r2.unwrap();
    assert_eq!(a.rows, b.rows);
}

#[test]
fn an_algebraic_loop_is_rejected_for_gauss_seidel() {
    let body = r#"
<ssd:Elements>
  <ssd:Component name="g1" source="resources/Gain.fmu"/>
  <ssd:Component name="g2" source="resources/Gain.fmu"/>
</ssd:Elements>
<ssd:Connections>
  <ssd:Connection startElement="g1" startConnector="y" endElement="g2" endConnector="u"/>
  <ssd:Connection startElement="g2" startConnector="y" endElement="g1" endConnector="u"/>
</ssd:Connections>"#;
    let dir = harness::system_dir(&FMUS, body, EXPERIMENT);
    let package = Package::open(dir.path()).unwrap();
    let gs = RunOptions {
        coupling: Coupling::GaussSeidel,
        ..RunOptions::default()
    };
    let e = format!("{:#}", run(&package, &gs, Vec::new()).unwrap_err());
    assert!(e.contains("algebraic loop"), "{e}");
    // Jacobi breaks the loop with its one-step delay.
    run(&package, &RunOptions::default(), Vec::new()).unwrap();
}
