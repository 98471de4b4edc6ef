//! examples/treadmill/SystemStructure.ssd: packs with generated parameter sets and reads back
//! with the contract's closed loop, the default set, the alternative sets of the controller and
//! of the subject (`resources/subject/`), and the stride_period mapping (a separate `.ssm`);
//! SSP 1.0 as every master reads it: one binding per component, both fixed-step annotations.

use std::path::Path;

use legsim_cosim::params::{Given, binding_assignments, override_assignments};
use legsim_cosim::ssp::{Parameter, ParameterValue};
use legsim_cosim::{Package, SetFile, pack_with_sets};

const SETS: [&str; 8] = [
    "A_optimized",
    "A_tuned",
    "B_optimized",
    "B_tuned",
    "C_optimized",
    "C_tuned",
    "D_optimized",
    "D_tuned",
];

/// The sets with an adapted subject and its stride.
const SUBJECTS: [&str; 4] = ["A_tuned", "B_tuned", "C_tuned", "D_tuned"];

#[test]
fn the_treadmill_system_packs_and_reads_back() {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/treadmill");
    let dir = tempfile::tempdir().unwrap();
    let fmus: Vec<_> = ["ImpedanceController.fmu", "ProsthesisPlant.fmu"]
        .iter()
        .map(|n| {
            let p = dir.path().join(n);
            std::fs::write(&p, b"placeholder").unwrap();
            p
        })
        .collect();
    let mut sets: Vec<_> = SETS
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let k0 = Parameter {
                name: "k[0]".into(),
                value: ParameterValue::Real(i as f64),
            };
            SetFile::new(*name, vec![k0])
        })
        .collect();
    for (i, name) in SUBJECTS.iter().enumerate() {
        let gain = Parameter {
            name: "gain_sol_force".into(),
            value: ParameterValue::Real(10.0 + i as f64),
        };
        let stride = Parameter {
            name: "stride_period".into(),
            value: ParameterValue::Real(2.0 + i as f64),
        };
        sets.push(SetFile::new(*name, vec![gain, stride]).in_folder("subject"));
    }
    let ssp = dir.path().join("treadmill.ssp");
    pack_with_sets(&examples, &sets, &fmus, &ssp).unwrap();
    let package = Package::open(&ssp).unwrap();
    let s = &package.structure;
    let loop_: Vec<String> = s
        .connections
        .iter()
        .map(|c| format!("{} -> {}", c.start, c.end))
        .collect();
    assert_eq!(
        loop_,
        [
            "plant.ankle_angle -> controller.ankle_angle",
            "plant.ankle_velocity -> controller.ankle_velocity",
            "plant.heel_force -> controller.heel_force",
            "controller.ankle_torque -> plant.ankle_torque",
            // Read by the controller only with phase_mode = 1 (state-based phase).
            "plant.thigh_angle -> controller.thigh_angle",
        ]
    );
    assert_eq!(s.experiment.stop_time, Some(32.0));
    assert_eq!(s.experiment.base_step_size, Some(0.001));
    // One binding in the SSD (B_tuned), the seven other sets as alternatives beside it.
    let controller = s.component("controller").unwrap();
    assert_eq!(controller.bindings.len(), 8);
    let written: Vec<_> = controller.bindings.iter().filter(|b| b.in_ssd).collect();
    assert_eq!(written.len(), 1);
    assert_eq!(written[0].set.name, "B_tuned");
    assert_eq!(written[0].source.as_deref(), Some("resources/B_tuned.ssv"));
    // The plant: the subject adapted to B in the SSD, those of A, C and D beside it.
    let plant = &s.component("plant").unwrap().bindings;
    assert_eq!(plant.len(), 4);
    assert!(plant[0].in_ssd && plant[0].set.name == "B_tuned");
    assert_eq!(
        plant[0].source.as_deref(),
        Some("resources/subject/B_tuned.ssv")
    );

    // The system's mapping is resources/gait.ssm, referenced by source.
    let ssd = std::fs::read_to_string(examples.join("SystemStructure.ssd")).unwrap();
    assert!(ssd.contains(r#"<ssd:ParameterMapping source="resources/gait.ssm"/>"#));
    assert!(!ssd.contains("<ssm:"), "no inline mapping");
    assert_eq!(ssd.matches("<ssd:ParameterBinding ").count(), 3);
    assert!(ssd.contains(r#"<ssc:Annotation type="org.openmodelica">"#));
    assert!(ssd.contains(r#"<oms:FixedStepMaster description="oms-ma" stepSize="0.001""#));
    assert!(ssd.contains(r#"<ssc:Annotation type="com.opensimulationplatform">"#));
    assert_eq!(s.system_bindings[0].mapping.len(), 2);
    let default = binding_assignments(s, None).unwrap();
    let k0: Vec<_> = default.iter().filter(|a| a.variable == "k[0]").collect();
    assert_eq!(k0.len(), 1, "only the SSD's binding applies by default");
    assert!(k0[0].origin.contains("B_tuned"), "{}", k0[0].origin);
    let periods: Vec<_> = default
        .iter()
        .filter(|a| a.variable == "stride_period")
        .map(|a| (a.instance.as_str(), a.value.clone()))
        .collect();
    // The system's stride (B's subject's) to both FMUs, then the subject's own file's.
    let b_stride = Given::Binding(ParameterValue::Real(1.5946666666666667));
    assert_eq!(
        periods,
        [
            ("controller", b_stride.clone()),
            ("plant", b_stride.clone()),
            ("plant", Given::Binding(ParameterValue::Real(3.0)))
        ]
    );
    for name in SETS {
        let chosen = binding_assignments(s, Some(name)).unwrap();
        let k0: Vec<_> = chosen.iter().filter(|a| a.variable == "k[0]").collect();
        assert_eq!(k0.len(), 1, "{name}");
        let i = SETS.iter().position(|n| *n == name).unwrap();
        let ssv = Given::Binding(ParameterValue::Real(i as f64));
        assert_eq!(k0[0].value, ssv, "{name}");
        // A tuned set brings its subject; an optimised one keeps B's.
        let subject: Vec<_> = chosen
            .iter()
            .filter(|a| a.variable == "gain_sol_force")
            .collect();
        assert_eq!(subject.len(), 1, "{name}");
        let j = SUBJECTS.iter().position(|n| *n == name).unwrap_or(1);
        assert_eq!(
            subject[0].value,
            Given::Binding(ParameterValue::Real(10.0 + j as f64)),
            "{name}"
        );
        // The system's stride period applies whatever the set, before the components'.
        let system = chosen.iter().filter(|a| a.variable == "stride_period");
        assert_eq!(system.count(), 3, "{name}");
    }
    let o =
        override_assignments(s, Some("A_tuned"), &["stride_period=1.2".parse().unwrap()]).unwrap();
    assert_eq!(o.len(), 2);
}
