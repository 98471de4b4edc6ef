//! Every released interface of the plant, oldest first: the one place an interface change is
//! recorded. The declaration's `version` is the newest one's, and the test
//! `tools/legsim/tests/interface_versions.rs` fails until a changed interface is appended
//! here (it prints the line to append). Never edit a released line.

use legsim_model::Released;

/// The plant's releases, oldest first.
pub const RELEASES: &[Released] = &[
    Released {
        version: "0.1.0",
        guid: "{afaf63dd-bfb0-84dd-83a4-5869b90bacd2}",
    },
    // stride_period and belt_speed tunable; every parameter bounded.
    Released {
        version: "0.2.0",
        guid: "{51cce96c-804e-86c0-9cfa-347befdcb274}",
    },
    // The reference device (DC-motor envelope, stops, energy ledger), human variability, and
    // residual_limb (the walker: hip impedance, handrail), gait_pattern (Schwartz VerySlow) with
    // their outputs; all appended after the 0.2.0 variables (no value reference moved).
    Released {
        version: "0.3.0",
        guid: "{11256198-e58f-87d2-b259-4631602b9aea}",
    },
    // The knee's range of motion (knee_extension_limit, knee_flexion_limit, knee_stop_torque),
    // appended after the 0.3.0 variables.
    Released {
        version: "0.4.0",
        guid: "{7416d8b1-30f0-85b2-82d1-dc5c8b31fdd7}",
    },
    // The neuromuscular subject: `subject` (2: Geyer and Herr 2010's amputee), the trunk, hip,
    // intact-leg, walking-speed and activation outputs, appended after the 0.4.0 variables.
    Released {
        version: "0.5.0",
        guid: "{8ea1c871-fbc8-8fe9-bfb5-1b210ed0abd0}",
    },
    // The neuromuscular subject's 28 gains as fixed parameters (`gain_<name>`, start: the
    // committed amputee gains), appended after the 0.5.0 variables; a fall or a step off the
    // belt ends the run (fmi2Discard with fmi2Terminated) instead of fmi2Error.
    Released {
        version: "0.6.0",
        guid: "{dc711513-f4fb-8cd5-bc99-4f759aae113a}",
    },
    // The whole body's loads for an inverse dynamics: the intact foot's heel and ball forces,
    // the intact joints' torques (and hip_torque the residual hip's with subject = 2), appended
    // after the 0.6.0 variables.
    Released {
        version: "0.7.0",
        guid: "{02d8b86d-8fd1-89a3-9b83-db54279f6031}",
    },
];
