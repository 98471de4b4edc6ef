//! A partner lab's controller FMU under the contract's names: a mapping from the contract's
//! signals and parameters (CONTRACT.md, ImpedanceController) onto the FMU's variable names,
//! checked against its modelDescription, with unit conversion where both sides declare
//! convertible units (tools/device/README.md, "Another lab's controller").

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result, anyhow, bail};
use legsim_import::{ModelDescription, ModelVariable, ScalarType};
use legsim_model::Causality;
use legsim_model::units::base_unit;

/// What the contract says of one name the device uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    Input,
    Output,
    /// A parameter; `true` for the Integer ones.
    Parameter {
        integer: bool,
    },
}

/// The contract's role and unit of `name` (docs/CONTRACT.md, ImpedanceController: the table
/// of [`crate::contract`]); a dimensionless one's unit is `1`.
fn contract(name: &str) -> Option<(Role, &'static str)> {
    let e = crate::contract::controller_entry(name)?;
    let role = match e.causality {
        "input" => Role::Input,
        "output" => Role::Output,
        _ => Role::Parameter { integer: e.integer },
    };
    Some((role, e.unit.unwrap_or("1")))
}

/// One contract name resolved onto the FMU: its variable and `fmu = contract * scale`.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
    pub name: String,
    pub value_reference: u32,
    pub scalar_type: ScalarType,
    pub scale: f64,
}

/// Contract name -> the FMU's variable name, in the order given (later entries win).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NameMapping {
    entries: BTreeMap<String, (String, String)>,
}

impl NameMapping {
    /// Adds `contract = fmu_name`; `origin` names where it came from, for the messages.
    pub fn insert(&mut self, contract_name: &str, fmu_name: &str, origin: &str) -> Result<()> {
        if contract(contract_name).is_none() {
            bail!(
                "{origin}: {contract_name:?} is not a signal or parameter of the contract \
                 (ankle_angle, ankle_velocity, heel_force, ankle_torque, phase, stiffness, \
                 damping, theta_eq, or a parameter such as stride_period, k[0], theta_eq[1])"
            );
        }
        let entry = (fmu_name.to_string(), origin.to_string());
        self.entries.insert(contract_name.to_string(), entry);
        Ok(())
    }

    /// `CONTRACT=FMU_NAME` (the `--map` option).
    pub fn insert_option(&mut self, text: &str) -> Result<()> {
        let (contract_name, fmu_name) = text
            .split_once('=')
            .ok_or_else(|| anyhow!("--map {text:?}: expected CONTRACT_NAME=FMU_NAME"))?;
        let origin = format!("--map {text}");
        self.insert(contract_name.trim(), fmu_name.trim(), &origin)
    }

    /// A TOML table of `contract_name = "FMU_NAME"` (a mapping file, or `[map]` of the config).
    pub fn insert_table(&mut self, table: &toml::Table, origin: &str) -> Result<()> {
        for (contract_name, value) in table {
            let Some(fmu_name) = value.as_str() else {
                bail!(
                    "{origin}: {contract_name} = {value}: expected the FMU's variable name as a string"
                );
            };
            self.insert(
                contract_name,
                fmu_name,
                &format!("{origin}: {contract_name}"),
            )?;
        }
        Ok(())
    }

    /// Reads a mapping file: a TOML table of `contract_name = "FMU_NAME"`.
    pub fn insert_file(&mut self, path: &Path) -> Result<()> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read the mapping {}", path.display()))?;
        let table: toml::Table =
            toml::from_str(&text).with_context(|| path.display().to_string())?;
        self.insert_table(&table, &path.display().to_string())
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Each contract name and the FMU's variable name for it, in the contract names' order.
    pub fn pairs(&self) -> impl Iterator<Item = (&str, &str)> {
        self.entries
            .iter()
            .map(|(contract, (fmu, _))| (contract.as_str(), fmu.as_str()))
    }

    /// Checks every entry against `d` (so a wrong one is refused before the FMU runs, also if
    /// the device never uses it), that no two contract names share one FMU variable, counting
    /// the `connected` signals the device reaches by their own names, and that every FMU input
    /// named as one of `connected` is reached by it: `ankle_angle = "thigh_angle"` alone would
    /// feed the angle to the FMU's thigh_angle and leave its own `ankle_angle` at its start
    /// value for the whole run.
    pub fn check(&self, d: &ModelDescription, connected: &[&str]) -> Result<()> {
        let mut targets: BTreeMap<&str, &str> = BTreeMap::new();
        for (contract_name, (fmu_name, origin)) in &self.entries {
            if let Some(other) = targets.insert(fmu_name, contract_name) {
                bail!(
                    "{origin}: {fmu_name:?} is already the FMU variable of {other:?}; one FMU \
                     variable cannot stand for two contract names"
                );
            }
            self.resolve(d, contract_name)?;
        }
        for &name in connected {
            if self.entries.contains_key(name) || d.variable(name).is_none() {
                continue;
            }
            if let Some(other) = targets.get(name) {
                let origin = &self.entries[*other].1;
                bail!(
                    "{origin}: {name:?} is already the FMU variable of {other:?}, and the \
                     device connects the contract's {name:?} to the FMU variable of that name \
                     too; map {name} as well (--map {name}=FMU_NAME)"
                );
            }
            targets.insert(name, name);
        }
        for &name in connected {
            let unreached = d
                .variable(name)
                .is_some_and(|v| v.causality == Causality::Input && !targets.contains_key(name));
            if unreached {
                let by = self.entries.get(name).map_or_else(String::new, |(f, _)| {
                    format!(" (the contract's {name} goes to {f:?})")
                });
                bail!(
                    "the controller {}'s input {name:?} would stay at its start value for the \
                     whole run: no contract signal reaches it{by}; map a signal to it",
                    d.model_name
                );
            }
        }
        Ok(())
    }

    /// The FMU variable that stands for `contract_name` (mapped, else the same name), checked:
    /// it exists, has the contract's causality and type, and a unit convertible to the
    /// contract's (or none).
    pub fn resolve(&self, d: &ModelDescription, contract_name: &str) -> Result<Resolved> {
        let (role, unit) = contract(contract_name)
            .ok_or_else(|| anyhow!("{contract_name:?} is not in the contract"))?;
        let (fmu_name, origin) = match self.entries.get(contract_name) {
            Some((name, origin)) => (name.as_str(), origin.clone()),
            None => (contract_name, format!("contract name {contract_name}")),
        };
        let var = d.variable(fmu_name).ok_or_else(|| {
            let hint = if self.entries.contains_key(contract_name) {
                String::new()
            } else {
                format!(" (map it: --map {contract_name}=FMU_NAME)")
            };
            anyhow!(
                "{origin}: the controller {} has no variable {fmu_name:?}{hint}",
                d.model_name
            )
        })?;
        check_role(var, role, contract_name).with_context(|| origin.clone())?;
        let scale = scale(var, unit, contract_name).with_context(|| origin.clone())?;
        Ok(Resolved {
            name: var.name.clone(),
            value_reference: var.value_reference,
            scalar_type: var.scalar_type,
            scale,
        })
    }

    /// The FMU name and scale of a parameter assignment's name: mapped when the name is a
    /// mapped contract name, else the name as it is (the FMU's own; no conversion).
    pub fn parameter(&self, d: &ModelDescription, name: &str) -> Result<Option<Resolved>> {
        if !self.entries.contains_key(name) {
            return Ok(None);
        }
        self.resolve(d, name).map(Some)
    }
}

fn causality_name(c: Causality) -> &'static str {
    legsim_model::validate::causality_name(c)
}

/// The variable plays the contract's role: an input for a contract input, an output for an
/// output, a settable parameter for a parameter; Real, or Integer for the Integer parameters.
fn check_role(var: &ModelVariable, role: Role, contract_name: &str) -> Result<()> {
    let (causalities, expected): (&[Causality], &str) = match role {
        Role::Input => (&[Causality::Input], "an input"),
        Role::Output => (&[Causality::Output], "an output"),
        Role::Parameter { .. } => (&[Causality::Parameter, Causality::Input], "a parameter"),
    };
    if !causalities.contains(&var.causality) {
        bail!(
            "{:?} is {} {}, but {contract_name} is {expected} of the contract",
            var.name,
            article(causality_name(var.causality)),
            causality_name(var.causality)
        );
    }
    let integer = matches!(role, Role::Parameter { integer: true });
    let type_ok = match var.scalar_type {
        ScalarType::Real => !integer,
        ScalarType::Integer | ScalarType::Enumeration => integer,
        // The contract's values are f64 and i32: no other type (nor an array) carries them.
        _ => false,
    };
    if !type_ok {
        bail!(
            "{:?} is of type {:?}, but {contract_name} is {} in the contract",
            var.name,
            var.scalar_type,
            if integer { "an Integer" } else { "a Real" }
        );
    }
    Ok(())
}

fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

/// `fmu = contract * scale`: 1 when the FMU declares no unit or the contract's; the ratio of
/// the two units' factors when they measure the same quantity; an error when they do not or
/// when the FMU's unit is not one legsim knows (fmi2/src/description/units.rs).
fn scale(var: &ModelVariable, contract_unit: &str, contract_name: &str) -> Result<f64> {
    let Some(unit) = var.unit.as_deref().filter(|u| *u != contract_unit) else {
        return Ok(1.0);
    };
    let ours = base_unit(contract_unit).ok_or_else(|| anyhow!("contract unit {contract_unit}"))?;
    let Some(theirs) = base_unit(unit) else {
        bail!(
            "{:?} is in {unit:?}, a unit legsim cannot convert to {contract_unit} \
             ({contract_name}); known: rad, deg, rad/s, deg/s, N, N.m, N.m/rad, N.m/deg, ...",
            var.name
        );
    };
    if theirs.exponents != ours.exponents {
        bail!(
            "{:?} is in {unit}, but {contract_name} is in {contract_unit}: the units measure \
             different quantities",
            var.name
        );
    }
    Ok(ours.factor / theirs.factor)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn description(variables: &str) -> ModelDescription {
        ModelDescription::parse(&format!(
            r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="Partner" guid="{{x}}">
  <CoSimulation modelIdentifier="Partner"/>
  <ModelVariables>{variables}</ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#
        ))
        .unwrap()
    }

    const PARTNER: &str = r#"
    <ScalarVariable name="Angle" valueReference="1" causality="input" variability="continuous"><Real unit="deg" start="0"/></ScalarVariable>
    <ScalarVariable name="Torque" valueReference="2" causality="output" variability="continuous"><Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="Force" valueReference="3" causality="output" variability="continuous"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="Mode" valueReference="4" causality="input" variability="discrete"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="Period" valueReference="5" causality="parameter" variability="tunable"><Real unit="s" start="1"/></ScalarVariable>
    <ScalarVariable name="Odd" valueReference="6" causality="output" variability="continuous"><Real unit="furlong"/></ScalarVariable>
    <ScalarVariable name="Sections" valueReference="7" causality="parameter" variability="tunable"><Integer start="4"/></ScalarVariable>"#;

    fn mapping(entries: &[(&str, &str)]) -> NameMapping {
        let mut m = NameMapping::default();
        for (c, f) in entries {
            m.insert_option(&format!("{c}={f}")).unwrap();
        }
        m
    }

    fn refusal(entries: &[(&str, &str)], name: &str) -> String {
        let d = description(PARTNER);
        format!("{:#}", mapping(entries).resolve(&d, name).unwrap_err())
    }

    #[test]
    fn mapped_names_resolve_with_their_unit_scale() {
        let d = description(PARTNER);
        let m = mapping(&[
            ("ankle_angle", "Angle"),
            ("ankle_torque", "Torque"),
            ("n_sections", "Sections"),
        ]);
        let angle = m.resolve(&d, "ankle_angle").unwrap();
        assert_eq!((angle.name.as_str(), angle.value_reference), ("Angle", 1));
        assert!((angle.scale - 180.0 / std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(m.resolve(&d, "ankle_torque").unwrap().scale, 1.0);
        assert_eq!(
            m.resolve(&d, "n_sections").unwrap().scalar_type,
            ScalarType::Integer
        );
        m.check(&d, &[]).unwrap();
        assert!(
            m.parameter(&d, "Period").unwrap().is_none(),
            "unmapped: the FMU's own name"
        );
    }

    #[test]
    fn unknown_names_are_refused_by_name() {
        let mut m = NameMapping::default();
        let e = format!("{:#}", m.insert_option("ankle_angel=Angle").unwrap_err());
        assert!(
            e.contains("--map ankle_angel=Angle") && e.contains("not a signal or parameter"),
            "{e}"
        );
        assert!(
            m.insert_option("k[9]=K9").is_err(),
            "k has 9 coefficients, k[0]..k[8]"
        );
        assert!(m.insert_option("k[01]=K1").is_err());
        assert!(m.insert_option("ankle_angle").is_err());
        let e = refusal(&[("ankle_angle", "Angel")], "ankle_angle");
        assert!(
            e.contains("--map ankle_angle=Angel") && e.contains("no variable \"Angel\""),
            "{e}"
        );
        let e = refusal(&[], "heel_force");
        assert!(
            e.contains("no variable \"heel_force\" (map it: --map heel_force=FMU_NAME)"),
            "{e}"
        );
    }

    #[test]
    fn causality_and_type_mismatches_are_refused_by_name() {
        let e = refusal(&[("ankle_angle", "Torque")], "ankle_angle");
        assert!(
            e.contains("\"Torque\" is an output, but ankle_angle is an input"),
            "{e}"
        );
        let e = refusal(&[("ankle_torque", "Angle")], "ankle_torque");
        assert!(
            e.contains("\"Angle\" is an input, but ankle_torque is an output"),
            "{e}"
        );
        let e = refusal(&[("ankle_angle", "Mode")], "ankle_angle");
        assert!(
            e.contains("\"Mode\" is of type Integer, but ankle_angle is a Real"),
            "{e}"
        );
        let e = refusal(&[("stride_period", "Sections")], "stride_period");
        assert!(e.contains("\"Sections\" is of type Integer"), "{e}");
        let e = refusal(&[("n_sections", "Period")], "n_sections");
        assert!(
            e.contains("\"Period\" is of type Real, but n_sections is an Integer"),
            "{e}"
        );
    }

    #[test]
    fn conflicting_and_unknown_units_are_refused() {
        let e = refusal(&[("ankle_torque", "Force")], "ankle_torque");
        assert!(
            e.contains("\"Force\" is in N, but ankle_torque is in N.m"),
            "{e}"
        );
        let e = refusal(&[("phase", "Odd")], "phase");
        assert!(
            e.contains("\"furlong\", a unit legsim cannot convert to 1"),
            "{e}"
        );
    }

    #[test]
    fn one_fmu_variable_cannot_stand_for_two_names() {
        let d = description(PARTNER);
        let m = mapping(&[("ankle_torque", "Torque"), ("stiffness", "Torque")]);
        let e = format!("{:#}", m.check(&d, &[]).unwrap_err());
        assert!(
            e.contains("\"Torque\" is already the FMU variable of"),
            "{e}"
        );
    }

    /// The contract's own names in an FMU, one remapped onto another (issue 30, class 4).
    const OWN_NAMES: &str = r#"
    <ScalarVariable name="ankle_angle" valueReference="1" causality="input" variability="continuous"><Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="thigh_angle" valueReference="2" causality="input" variability="continuous"><Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="ankle_velocity" valueReference="3" causality="input" variability="continuous"><Real unit="rad/s" start="0"/></ScalarVariable>"#;

    #[test]
    fn an_input_the_mapping_leaves_unconnected_is_refused() {
        let d = description(OWN_NAMES);
        let connected = ["ankle_angle", "ankle_velocity", "thigh_angle"];
        let m = mapping(&[("ankle_angle", "thigh_angle")]);
        let e = format!("{:#}", m.check(&d, &connected).unwrap_err());
        assert!(
            e.contains("\"thigh_angle\" is already the FMU variable of"),
            "{e}"
        );
        let e = format!(
            "{:#}",
            m.check(&d, &["ankle_angle", "ankle_velocity"]).unwrap_err()
        );
        assert!(
            e.contains("input \"ankle_angle\" would stay at its start value"),
            "{e}"
        );
        // Swapped both ways, every input is reached once.
        let swapped = mapping(&[
            ("ankle_angle", "thigh_angle"),
            ("thigh_angle", "ankle_angle"),
        ]);
        swapped.check(&d, &connected).unwrap();
        mapping(&[]).check(&d, &connected).unwrap();
    }
}
