//! The contract's variables (docs/CONTRACT.md, "ImpedanceController" and "ProsthesisPlant"):
//! what a controller or a plant must provide to run in the treadmill system, the demo, the
//! sweeps and the device runtime under these names. One table: the device's name mapping
//! ([`crate::mapping`]) resolves a partner's names against it, and `legsim info --role` checks
//! an FMU against it.

use serde::Serialize;

/// One variable of the contract.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Entry {
    pub name: &'static str,
    /// FMI causality: `input`, `output` or `parameter`.
    pub causality: &'static str,
    /// The unit (`None`: dimensionless).
    pub unit: Option<&'static str>,
    /// An Integer parameter (the rest are Real).
    pub integer: bool,
    /// What the closed loop needs it for (empty: a parameter the tools set).
    pub role: &'static str,
}

const fn entry(
    name: &'static str,
    causality: &'static str,
    unit: Option<&'static str>,
    role: &'static str,
) -> Entry {
    Entry {
        name,
        causality,
        unit,
        integer: false,
        role,
    }
}

/// An Integer parameter's entry.
const fn integer(name: &'static str) -> Entry {
    Entry {
        integer: true,
        ..entry(name, "parameter", None, "")
    }
}

/// The controller's contract (its arrays element by element).
pub fn controller() -> Vec<Entry> {
    let mut v = vec![
        entry("ankle_angle", "input", Some("rad"), "from the plant"),
        entry("ankle_velocity", "input", Some("rad/s"), "from the plant"),
        entry(
            "heel_force",
            "input",
            Some("N"),
            "from the plant: heel strike",
        ),
        entry(
            "thigh_angle",
            "input",
            Some("rad"),
            "from the plant (state-based phase)",
        ),
        entry("ankle_torque", "output", Some("N.m"), "to the plant"),
        entry("phase", "output", None, "recorded: the gait phase s"),
        entry("stiffness", "output", Some("N.m/rad"), "recorded"),
        entry("damping", "output", Some("N.m.s/rad"), "recorded"),
        entry("theta_eq", "output", Some("rad"), "recorded"),
    ];
    const K: [&str; 9] = [
        "k[0]", "k[1]", "k[2]", "k[3]", "k[4]", "k[5]", "k[6]", "k[7]", "k[8]",
    ];
    const D: [&str; 9] = [
        "d[0]", "d[1]", "d[2]", "d[3]", "d[4]", "d[5]", "d[6]", "d[7]", "d[8]",
    ];
    v.extend(K.map(|n| entry(n, "parameter", Some("N.m/rad"), "")));
    v.extend(D.map(|n| entry(n, "parameter", Some("N.m.s/rad"), "")));
    v.extend([
        entry("stance_end", "parameter", None, ""),
        integer("n_sections"),
        entry("section_end[0]", "parameter", None, ""),
        entry("section_end[1]", "parameter", None, ""),
        entry("section_end[2]", "parameter", None, ""),
        entry("theta_eq[0]", "parameter", Some("rad"), ""),
        entry("theta_eq[1]", "parameter", Some("rad"), ""),
        entry("theta_eq[2]", "parameter", Some("rad"), ""),
        entry("theta_eq[3]", "parameter", Some("rad"), ""),
        entry("alpha", "parameter", None, ""),
        entry("beta", "parameter", None, ""),
        entry("gamma", "parameter", Some("N.m/rad"), ""),
        entry(
            "stride_period",
            "parameter",
            Some("s"),
            "the synchronisation sets it",
        ),
        entry("heel_strike_threshold", "parameter", Some("N"), ""),
        entry("torque_limit", "parameter", Some("N.m"), ""),
        entry("eq_blend", "parameter", None, ""),
        integer("phase_mode"),
    ]);
    v
}

/// The plant's contract.
pub fn plant() -> Vec<Entry> {
    vec![
        entry("ankle_torque", "input", Some("N.m"), "from the controller"),
        entry("ankle_angle", "output", Some("rad"), "to the controller"),
        entry(
            "ankle_velocity",
            "output",
            Some("rad/s"),
            "to the controller",
        ),
        entry("heel_force", "output", Some("N"), "to the controller"),
        entry("thigh_angle", "output", Some("rad"), "to the controller"),
        entry("toe_force", "output", Some("N"), "analysis, OpenSim export"),
        entry("grf_x", "output", Some("N"), "analysis, OpenSim export"),
        entry("grf_y", "output", Some("N"), "analysis: events, GRF humps"),
        entry("ankle_power", "output", Some("W"), "analysis"),
        entry("applied_torque", "output", Some("N.m"), "analysis"),
        entry("foot_clearance", "output", Some("m"), "analysis"),
        entry("gait_phase", "output", None, "analysis: strides"),
        entry("belt_speed", "parameter", Some("m/s"), "the protocol"),
        entry("body_mass", "parameter", Some("kg"), "the protocol"),
        entry("body_height", "parameter", Some("m"), "the protocol"),
        entry("stride_period", "parameter", Some("s"), "the protocol"),
        entry("limb_length_offset", "parameter", Some("m"), ""),
        integer("subject"),
    ]
}

/// The controller contract's entry named `name`.
pub fn controller_entry(name: &str) -> Option<Entry> {
    controller().into_iter().find(|e| e.name == name)
}

/// How an FMU's variable meets one contract entry.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Check {
    pub name: &'static str,
    pub causality: &'static str,
    pub unit: Option<&'static str>,
    pub role: &'static str,
    /// `ok`, `missing`, or what differs.
    pub status: String,
}

/// Each entry of `contract` against the FMU's variables `(name, causality, unit)`.
pub fn check(contract: &[Entry], variables: &[(String, String, Option<String>)]) -> Vec<Check> {
    contract
        .iter()
        .map(|e| {
            let status = match variables.iter().find(|(n, _, _)| n == e.name) {
                None => "missing".to_owned(),
                Some((_, causality, _)) if causality != e.causality => {
                    format!("is {causality}, the contract's is {}", e.causality)
                }
                Some((_, _, unit)) if e.unit.is_some() && unit.as_deref() != e.unit => format!(
                    "unit {}, the contract's is {} (a mapping converts it: legsim device --map)",
                    unit.as_deref().unwrap_or("none"),
                    e.unit.unwrap_or("none")
                ),
                Some(_) => "ok".to_owned(),
            };
            Check {
                name: e.name,
                causality: e.causality,
                unit: e.unit,
                role: e.role,
                status,
            }
        })
        .collect()
}

/// The contract as a markdown document (docs/CONTRACT.md is this, checked by a test).
#[cfg(test)]
fn markdown() -> String {
    let mut out = String::from(
        "# The contract of the treadmill system\n\n\
         What a controller or a plant FMU must declare to run in the treadmill system, `legsim \
         demo`, `sweep`, `tune` and `legsim device` under these names (another lab's FMU under \
         other names or units runs in the device runtime through a mapping: tools/device/README.md, \
         *Another lab's controller*). `legsim info X.fmu --role controller|plant` checks an FMU \
         against it. Generated from tools/device/src/contract.rs; a test keeps the two equal and \
         the shipped FMUs meeting it.\n\n\
         Conventions: SI units; the ankle angle dorsiflexion positive, 0 with the sole \
         perpendicular to the shank; the ankle torque plantarflexor positive (it decreases the \
         angle).\n",
    );
    for (title, entries) in [
        ("ImpedanceController", controller()),
        ("ProsthesisPlant", plant()),
    ] {
        out.push_str(&format!(
            "\n## {title}\n\n| name | causality | unit | in the loop |\n|---|---|---|---|\n"
        ));
        for e in entries {
            out.push_str(&format!(
                "| `{}` | {} | {} | {} |\n",
                e.name,
                e.causality,
                e.unit.unwrap_or("-"),
                if e.role.is_empty() { "-" } else { e.role }
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/CONTRACT.md is the table above (`UPDATE_CONTRACT=1` rewrites it).
    #[test]
    fn the_documented_contract_is_the_checked_one() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/CONTRACT.md");
        let generated = markdown();
        if std::env::var_os("UPDATE_CONTRACT").is_some() {
            std::fs::write(&path, &generated).unwrap();
        }
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == generated,
            "{} differs from the contract tools/device/src/contract.rs declares; regenerate it \
             with UPDATE_CONTRACT=1 cargo test -p legsim-device contract",
            path.display()
        );
    }

    #[test]
    fn a_missing_a_wrong_causality_and_a_wrong_unit_are_named() {
        let fmu = vec![
            (
                "ankle_torque".to_owned(),
                "input".to_owned(),
                Some("N.m".to_owned()),
            ),
            (
                "ankle_angle".to_owned(),
                "input".to_owned(),
                Some("rad".to_owned()),
            ),
            (
                "heel_force".to_owned(),
                "output".to_owned(),
                Some("kN".to_owned()),
            ),
        ];
        let c = check(&plant(), &fmu);
        let status = |n: &str| c.iter().find(|x| x.name == n).unwrap().status.clone();
        assert_eq!(status("ankle_torque"), "ok");
        assert!(status("ankle_angle").contains("is input"));
        assert!(status("heel_force").contains("unit kN"));
        assert_eq!(status("grf_y"), "missing");
    }
}
