//! modelDescription.xml of the test model: well-formed, consistent with the declaration and
//! with the rules of FMI 2.0; the GUID; the HTML documentation.
#![cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]

mod slave_support;

use std::collections::HashMap;

use legsim_fmi2::description::{
    documentation_html, guid, interface_guid, model_description_xml, validate,
};
use legsim_fmi2::model::{Causality, Initial, VarType, Variability};
use legsim_fmi2::{Model, Variable};
use quick_xml::Reader;
use quick_xml::events::Event;
use slave_support::{Lag, lag_info};

/// One element of the parsed XML: its path of ancestors, name and attributes.
#[derive(Debug, Clone)]
struct Element {
    path: String,
    name: String,
    attributes: HashMap<String, String>,
}

fn parse(xml: &str) -> Vec<Element> {
    let mut reader = Reader::from_str(xml);
    let mut stack: Vec<String> = Vec::new();
    let mut elements = Vec::new();
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) => {
                elements.push(element(&stack, &e));
                stack.push(e.name().as_ref().to_owned());
            }
            Event::Empty(e) => elements.push(element(&stack, &e)),
            Event::End(e) => {
                let name = e.name().as_ref().to_owned();
                assert_eq!(stack.pop(), Some(name), "balanced tags");
            }
            Event::Eof => break,
            _ => {}
        }
    }
    assert!(stack.is_empty());
    elements
}

fn element(stack: &[String], e: &quick_xml::events::BytesStart<'_>) -> Element {
    let attributes = e
        .attributes()
        .map(|a| {
            let a = a.expect("valid attribute");
            let key = a.key.as_ref().to_owned();
            let value = a
                .normalized_value(quick_xml::XmlVersion::Implicit1_0)
                .unwrap()
                .into_owned();
            (key, value)
        })
        .collect();
    Element {
        path: stack.join("/"),
        name: e.name().as_ref().to_owned(),
        attributes,
    }
}

fn find<'a>(elements: &'a [Element], path: &str, name: &str) -> Vec<&'a Element> {
    elements
        .iter()
        .filter(|e| e.path == path && e.name == name)
        .collect()
}

fn attr<'a>(e: &'a Element, key: &str) -> Option<&'a str> {
    e.attributes.get(key).map(String::as_str)
}

#[test]
fn root_and_capabilities() {
    let xml = model_description_xml::<Lag>();
    assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>"));
    let elements = parse(&xml);
    let root = &find(&elements, "", "fmiModelDescription")[0];
    assert_eq!(attr(root, "fmiVersion"), Some("2.0"));
    assert_eq!(attr(root, "guid"), Some(guid::<Lag>().as_str()));
    assert_eq!(attr(root, "variableNamingConvention"), Some("structured"));
    assert_eq!(attr(root, "numberOfEventIndicators"), Some("0"));
    assert!(
        attr(root, "generationTool")
            .unwrap()
            .starts_with("legsim-fmi2 ")
    );
    assert_eq!(
        attr(root, "generationDateAndTime"),
        Some(legsim_fmi2::description::RELEASE_DATE_AND_TIME)
    );
    let cs = &find(&elements, "fmiModelDescription", "CoSimulation")[0];
    for (key, value) in [
        ("modelIdentifier", "TestLag"),
        ("needsExecutionTool", "false"),
        ("canHandleVariableCommunicationStepSize", "false"),
        ("canInterpolateInputs", "false"),
        ("maxOutputDerivativeOrder", "0"),
        ("canRunAsynchronuously", "false"),
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("canNotUseMemoryManagementFunctions", "true"),
        ("canGetAndSetFMUstate", "true"),
        ("canSerializeFMUstate", "true"),
        ("providesDirectionalDerivative", "true"),
    ] {
        assert_eq!(attr(cs, key), Some(value), "{key}");
    }
    let experiment = &find(&elements, "fmiModelDescription", "DefaultExperiment")[0];
    assert_eq!(attr(experiment, "stepSize"), Some("0.01"));
    assert_eq!(attr(experiment, "stopTime"), Some("10.0"));
    let categories: Vec<_> = find(&elements, "fmiModelDescription/LogCategories", "Category")
        .iter()
        .map(|e| attr(e, "name").unwrap().to_owned())
        .collect();
    assert_eq!(
        categories,
        [
            "logEvents",
            "logStatusWarning",
            "logStatusDiscard",
            "logStatusError",
            "logStatusFatal",
            "logAll",
            "logLag"
        ]
    );
}

#[test]
fn variables_follow_the_declaration_and_the_initial_table() {
    let info = Lag::info();
    let elements = parse(&model_description_xml::<Lag>());
    let variables = find(
        &elements,
        "fmiModelDescription/ModelVariables",
        "ScalarVariable",
    );
    let types: Vec<_> = elements
        .iter()
        .filter(|e| e.path == "fmiModelDescription/ModelVariables/ScalarVariable")
        .collect();
    assert_eq!(variables.len(), info.variables.len());
    for (vr, (var, (sv, ty))) in info
        .variables
        .iter()
        .zip(variables.iter().zip(&types))
        .enumerate()
    {
        assert_eq!(attr(sv, "name"), Some(var.name));
        assert_eq!(attr(sv, "valueReference"), Some(vr.to_string().as_str()));
        let initial = attr(sv, "initial");
        match var.causality {
            Causality::Parameter => assert_eq!(initial, Some("exact"), "{}", var.name),
            Causality::Input => assert_eq!(initial, None, "{}", var.name),
            Causality::Output => assert_eq!(initial, Some("calculated"), "{}", var.name),
            _ => {}
        }
        // Start exactly where initial is exact/approx or for inputs.
        let has_start = attr(ty, "start").is_some();
        assert_eq!(has_start, initial != Some("calculated"), "{}", var.name);
        let expected_type = match var.var_type {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        };
        assert_eq!(ty.name, expected_type);
        assert_eq!(attr(ty, "unit"), var.unit);
    }
    let enabled = types[slave_support::ENABLED as usize];
    assert_eq!(attr(enabled, "start"), Some("true"));
    let n = types[slave_support::N as usize];
    assert_eq!(
        (attr(n, "start"), attr(n, "min"), attr(n, "max")),
        (Some("3"), Some("1"), Some("4"))
    );
    let tau = types[slave_support::TAU as usize];
    assert_eq!(attr(tau, "min"), Some("0.001"));
}

#[test]
fn every_unit_is_defined_with_base_units() {
    let elements = parse(&model_description_xml::<Lag>());
    let units: HashMap<_, _> = find(&elements, "fmiModelDescription/UnitDefinitions", "Unit")
        .iter()
        .map(|u| (attr(u, "name").unwrap().to_owned(), u.path.clone()))
        .collect();
    for var in &Lag::info().variables {
        if let Some(unit) = var.unit {
            assert!(units.contains_key(unit), "unit {unit} defined");
        }
    }
    let base: Vec<_> = find(
        &elements,
        "fmiModelDescription/UnitDefinitions/Unit",
        "BaseUnit",
    );
    assert_eq!(base.len(), units.len());
    let newton_metre = base
        .iter()
        .find(|b| attr(b, "kg") == Some("1") && attr(b, "m") == Some("2"))
        .expect("N.m");
    assert_eq!(attr(newton_metre, "s"), Some("-2"));
}

#[test]
fn model_structure_lists_outputs_and_initial_unknowns() {
    let info = Lag::info();
    let elements = parse(&model_description_xml::<Lag>());
    let outputs = find(
        &elements,
        "fmiModelDescription/ModelStructure/Outputs",
        "Unknown",
    );
    let expected: Vec<usize> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    let indices: Vec<usize> = outputs
        .iter()
        .map(|u| attr(u, "index").unwrap().parse().unwrap())
        .collect();
    assert_eq!(indices, expected);
    let deps: HashMap<usize, &str> = outputs
        .iter()
        .map(|u| {
            (
                attr(u, "index").unwrap().parse().unwrap(),
                attr(u, "dependencies").unwrap(),
            )
        })
        .collect();
    assert_eq!(
        deps[&(slave_support::Z as usize + 1)],
        (slave_support::U + 1).to_string()
    );
    assert_eq!(deps[&(slave_support::Y as usize + 1)], "");
    let initial = find(
        &elements,
        "fmiModelDescription/ModelStructure/InitialUnknowns",
        "Unknown",
    );
    let initial: Vec<usize> = initial
        .iter()
        .map(|u| attr(u, "index").unwrap().parse().unwrap())
        .collect();
    assert_eq!(
        initial, expected,
        "all outputs are calculated, no calculated parameters"
    );
}

#[test]
fn generation_is_reproducible() {
    assert_eq!(
        model_description_xml::<Lag>(),
        model_description_xml::<Lag>()
    );
    assert_eq!(guid::<Lag>(), interface_guid(&lag_info()));
}

#[test]
fn guid_changes_exactly_with_the_interface() {
    let base = interface_guid(&lag_info());
    let changed = |edit: fn(&mut Variable<Lag>)| {
        let mut info = lag_info();
        edit(&mut info.variables[0]);
        interface_guid(&info)
    };
    assert_ne!(changed(|v| v.name = "u2"), base);
    assert_ne!(changed(|v| v.unit = Some("N")), base);
    assert_ne!(changed(|v| v.causality = Causality::Local), base);
    assert_ne!(changed(|v| v.variability = Variability::Discrete), base);
    assert_eq!(
        changed(|v| v.start = Some(42.0)),
        base,
        "start values are not interface"
    );
    assert_eq!(changed(|v| v.description = "other"), base);
    let mut swapped = lag_info();
    swapped.variables.swap(0, 1);
    assert_ne!(
        interface_guid(&swapped),
        base,
        "value references are interface"
    );
    let mut renamed = lag_info();
    renamed.model_identifier = "Other";
    assert_ne!(interface_guid(&renamed), base);
}

#[test]
fn validate_rejects_what_the_standard_forbids() {
    assert_eq!(validate(&lag_info()), Ok(()));
    let problem = |edit: fn(&mut Variable<Lag>), vr: usize| {
        let mut info = lag_info();
        edit(&mut info.variables[vr]);
        validate(&info).unwrap_err()
    };
    let u = slave_support::U as usize;
    let y = slave_support::Y as usize;
    let tau = slave_support::TAU as usize;
    assert!(problem(|v| v.start = None, u).contains("start value is required"));
    assert!(problem(|v| v.set = None, u).contains("need a setter"));
    assert!(problem(|v| v.unit = Some("furlong"), u).contains("not in the unit table"));
    assert!(problem(|v| v.variability = Variability::Tunable, u).contains("does not exist"));
    assert!(problem(|v| v.start = Some(1.0), y).contains("not allowed"));
    assert!(problem(|v| v.initial = Some(Initial::Calculated), tau).contains("not allowed here"));
    assert!(problem(|v| v.start = Some(0.0), tau).contains("outside"));
    assert!(problem(|v| v.depends_on = &["tau"], y).contains("not an input"));
    assert!(problem(|v| v.name = "k[x]", u).contains("structured name"));
    let mut twice = lag_info();
    twice.variables[1].name = "u";
    assert!(validate(&twice).unwrap_err().contains("declared twice"));
}

#[test]
fn documentation_lists_every_variable() {
    let html = documentation_html::<Lag>();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains("<title>Test lag</title>"));
    assert!(html.contains("y' = (u - y) / tau"));
    assert!(html.contains(&guid::<Lag>()));
    for var in &Lag::info().variables {
        assert!(
            html.contains(&format!("<code>{}</code>", var.name)),
            "{}",
            var.name
        );
    }
    assert!(html.contains("input with direct feedthrough to z"));
    assert!(!html.contains("<script"), "self-contained, no scripts");
    assert!(!html.contains("http"), "no external resources");
}
