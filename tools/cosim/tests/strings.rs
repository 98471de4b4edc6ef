//! String variables in a system (issue 17): a String output coupled to a String input, a
//! String parameter from an `.ssv`, String columns recorded as quoted CSV text, and the clear
//! errors of a type mismatch and of a number for a String in an `.ssv`.

use legsim_cosim::{Coupling, Package, RunOptions, run};
use legsim_test_models::harness::{self, TestFmu};

/// Two Strings instances `a` -> `b` (`a.message -> b.label`, `a.y -> b.u`); `b_prefix` is
/// the ssv value element of b's prefix; `extra` more connections.
fn system(b_prefix: &str, extra: &str) -> harness::SystemDir {
    let body = format!(
        r#"
<ssd:Elements>
  <ssd:Component name="a" source="resources/Strings.fmu"/>
  <ssd:Component name="b" source="resources/Strings.fmu">
    <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
      <ssv:ParameterSet version="1.0" name="b_set"><ssv:Parameters>
        <ssv:Parameter name="prefix">{b_prefix}</ssv:Parameter>
      </ssv:Parameters></ssv:ParameterSet>
    </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
  </ssd:Component>
</ssd:Elements>
<ssd:Connections>
  <ssd:Connection startElement="a" startConnector="message" endElement="b" endConnector="label"/>
  <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>
  {extra}
</ssd:Connections>
"#
    );
    harness::system_dir(&[TestFmu::Strings], &body, &harness::experiment(0.03))
}

fn run_system(dir: &harness::SystemDir, options: &RunOptions) -> anyhow::Result<String> {
    let package = Package::open(dir.path())?;
    let mut out = Vec::new();
    run(&package, options, &mut out)?;
    Ok(String::from_utf8(out).unwrap())
}

#[test]
fn a_string_output_feeds_a_string_input_and_is_recorded_quoted() {
    let dir = system(r#"<ssv:String value="b, &quot;saw&quot; "/>"#, "");
    let options = RunOptions {
        coupling: Coupling::GaussSeidel,
        record: Some(vec![
            "a.message".into(),
            "b.message".into(),
            "b.length".into(),
        ]),
        params: vec!["a.label=x".parse().unwrap()],
        ..RunOptions::default()
    };
    let csv = run_system(&dir, &options).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("time,a.message,b.message,b.length"));
    let row = r#""id: x","b, ""saw"" id: x",14.0"#;
    let expected = [format!("0.0,{row}"), format!("0.01,{row}")];
    assert_eq!(lines.next(), Some(expected[0].as_str()), "{csv}");
    assert_eq!(lines.next(), Some(expected[1].as_str()), "{csv}");
    assert_eq!(csv.lines().count(), 5, "0 .. 0.03 s at the FMU's 0.01 s");
}

#[test]
fn every_output_is_recorded_by_default_strings_included() {
    let dir = system(r#"<ssv:String value="B:"/>"#, "");
    let csv = run_system(&dir, &RunOptions::default()).unwrap();
    let header = csv.lines().next().unwrap();
    assert_eq!(header, "time,a.message,a.length,a.y,b.message,b.length,b.y");
    // Jacobi: b's label at t = 0 is a's message as read before any input was set (a's own,
    // from its start label): the coupling is the same for texts as for numbers.
    assert!(
        csv.contains("\n0.0,\"id: none\",8.0,0.0,\"B:id: none\",10.0,0.0\n"),
        "{csv}"
    );
}

#[test]
fn a_number_for_a_string_and_a_string_to_a_real_are_refused_by_name() {
    let dir = system(r#"<ssv:Real value="2"/>"#, "");
    let e = format!(
        "{:#}",
        run_system(&dir, &RunOptions::default()).unwrap_err()
    );
    assert!(
        e.contains("b.prefix") && e.contains("is not a String"),
        "{e}"
    );
    let wrong = r#"<ssd:Connection startElement="a" startConnector="message" endElement="b" endConnector="u"/>"#;
    let dir = system(r#"<ssv:String value=""/>"#, wrong);
    let e = format!(
        "{:#}",
        run_system(&dir, &RunOptions::default()).unwrap_err()
    );
    assert!(
        e.contains("a.message -> b.u")
            && e.contains("the types differ (a.message is String, b.u is Real)"),
        "{e}"
    );
}

#[test]
fn a_text_with_a_nul_byte_is_refused_before_the_fmu_sees_it() {
    let dir = system(r#"<ssv:String value=""/>"#, "");
    let options = RunOptions {
        params: vec!["a.label=x\0y".parse().unwrap()],
        ..RunOptions::default()
    };
    let e = format!("{:#}", run_system(&dir, &options).unwrap_err());
    assert!(e.contains("fmi2SetString") && e.contains("NUL byte"), "{e}");
}
