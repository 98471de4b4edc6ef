//! The committed `modelDescription/*.xml` are exactly what the variable declarations generate.
//! Regenerate after an interface change with
//! `UPDATE_MODEL_DESCRIPTIONS=1 cargo test -p legsim --test model_descriptions`.

use std::path::Path;

use legsim_fmi2::description::model_description_xml;

fn check(model_identifier: &str, generated: String) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../modelDescription")
        .join(format!("{model_identifier}.xml"));
    if std::env::var_os("UPDATE_MODEL_DESCRIPTIONS").is_some() {
        std::fs::write(&path, &generated).expect("write the model description");
        return;
    }
    let committed = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    assert!(
        committed == generated,
        "{} differs from the generated model description; regenerate it with \
         UPDATE_MODEL_DESCRIPTIONS=1 cargo test -p legsim --test model_descriptions",
        path.display()
    );
}

#[test]
fn controller_model_description_is_current() {
    check(
        "ImpedanceController",
        model_description_xml::<impedance_controller::Controller>(),
    );
}

#[test]
fn plant_model_description_is_current() {
    check(
        "ProsthesisPlant",
        model_description_xml::<prosthesis_plant::Plant>(),
    );
}

/// `(1-based index, causality)` of every ScalarVariable and `(section, index, dependencies)`
/// of every `<Unknown>` of `<Outputs>` and `<InitialUnknowns>` (`None`: attribute absent).
type Structure = (
    Vec<(usize, String)>,
    Vec<(String, usize, Option<Vec<usize>>)>,
);

fn structure(xml: &str) -> Structure {
    let attr = |tag: &str, name: &str| {
        let key = format!(" {name}=\"");
        tag.find(&key).map(|i| {
            let rest = &tag[i + key.len()..];
            rest[..rest.find('"').unwrap()].to_string()
        })
    };
    let variables = xml
        .split("<ScalarVariable")
        .skip(1)
        .enumerate()
        .map(|(i, v)| {
            let tag = &v[..v.find('>').unwrap()];
            (i + 1, attr(tag, "causality").unwrap_or("local".into()))
        })
        .collect();
    let mut unknowns = Vec::new();
    for section in ["Outputs", "InitialUnknowns"] {
        let start = xml.find(&format!("<{section}>")).unwrap();
        let end = xml.find(&format!("</{section}>")).unwrap();
        for u in xml[start..end].split("<Unknown").skip(1) {
            let tag = &u[..u.find("/>").unwrap()];
            let deps = attr(tag, "dependencies").map(|d| {
                d.split_whitespace()
                    .map(|x| x.parse().unwrap())
                    .collect::<Vec<usize>>()
            });
            let index = attr(tag, "index").unwrap().parse().unwrap();
            unknowns.push((section.to_string(), index, deps));
        }
    }
    (variables, unknowns)
}

/// Every output and initial unknown states its dependencies (FMI 2.0 reads a missing
/// attribute as "depends on every known", which OMSimulator turns into an algebraic loop at
/// initialization); the plant's depend on no input; the controller's on the inputs they read.
#[test]
fn model_structure_dependencies_are_explicit_and_true() {
    for (name, xml, feedthrough) in [
        (
            "ProsthesisPlant",
            model_description_xml::<prosthesis_plant::Plant>(),
            false,
        ),
        (
            "ImpedanceController",
            model_description_xml::<impedance_controller::Controller>(),
            true,
        ),
    ] {
        let (variables, unknowns) = structure(&xml);
        let inputs: Vec<usize> = variables
            .iter()
            .filter(|(_, c)| c == "input")
            .map(|(i, _)| *i)
            .collect();
        let outputs = variables.iter().filter(|(_, c)| c == "output").count();
        let initial = unknowns.iter().filter(|u| u.0 == "InitialUnknowns");
        assert_eq!(
            initial.count(),
            outputs,
            "{name}: every output is an initial unknown"
        );
        for (section, index, deps) in &unknowns {
            let deps = deps
                .as_ref()
                .unwrap_or_else(|| panic!("{name}: {section} {index} has no dependencies"));
            let on_inputs: Vec<_> = deps.iter().filter(|d| inputs.contains(d)).collect();
            if !feedthrough {
                assert!(on_inputs.is_empty(), "{name}: {section} {index}: {deps:?}");
            }
            for d in deps {
                let causality = &variables[d - 1].1;
                assert!(
                    causality == "input"
                        || (section == "InitialUnknowns" && causality == "parameter"),
                    "{name}: {section} {index} depends on {d} ({causality})"
                );
            }
        }
        // The same input dependencies at initialization as in step mode.
        for (_, index, deps) in unknowns.iter().filter(|u| u.0 == "Outputs") {
            let initial = unknowns
                .iter()
                .find(|u| u.0 == "InitialUnknowns" && u.1 == *index)
                .unwrap();
            let inputs_of = |d: &Option<Vec<usize>>| -> Vec<usize> {
                d.iter()
                    .flatten()
                    .copied()
                    .filter(|x| inputs.contains(x))
                    .collect()
            };
            assert_eq!(inputs_of(deps), inputs_of(&initial.2), "{name}: {index}");
        }
    }
    // The controller's torque reads the ankle signals: ankle_angle (1) and ankle_velocity (2).
    let (_, unknowns) = structure(&model_description_xml::<impedance_controller::Controller>());
    let torque = unknowns
        .iter()
        .find(|u| u.0 == "Outputs" && u.1 == 4)
        .unwrap();
    assert!(torque.2.as_ref().unwrap().starts_with(&[1, 2, 3]));
}
