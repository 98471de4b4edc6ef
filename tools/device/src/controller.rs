//! The controller FMU and parameter application, through the master's importer.

use legsim_import::Component;
use std::path::Path;

use anyhow::{Context, Result, anyhow, bail};
use legsim_cosim::params::{Given, ParamOverride, settable_variable, typed_value};
use legsim_cosim::ssp::parse_ssv;
use legsim_import::fmi2::Instance;
use legsim_import::fmu::Fmu;
use legsim_import::{InstanceOptions, ModelVariable, ScalarType, Value};
use legsim_model::Causality;

use crate::mapping::{NameMapping, Resolved};

/// Controller inputs, in the order of a sensor frame.
pub const INPUTS: [&str; 3] = ["ankle_angle", "ankle_velocity", "heel_force"];
/// Controller outputs read every period (the first is the torque).
pub const OUTPUTS: [&str; 5] = ["ankle_torque", "phase", "stiffness", "damping", "theta_eq"];
/// Every contract signal the device connects on the controller.
const CONNECTED: [&str; 8] = [
    INPUTS[0], INPUTS[1], INPUTS[2], OUTPUTS[0], OUTPUTS[1], OUTPUTS[2], OUTPUTS[3], OUTPUTS[4],
];

/// One named parameter value, from an .ssv, the TOML config or `--param`.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamAssignment {
    /// The FMU's variable (or a contract name the mapping maps).
    pub name: String,
    /// A typed value of the file, or a `--param` text (typed against the variable, as the
    /// co-simulation master types it).
    pub value: Given,
    /// Where it came from: the file, or the option and its text.
    pub origin: String,
}

/// Reads an `.ssv` file as assignments (names may carry an `<instance>.` prefix, which is
/// stripped when it is `prefix`).
pub fn ssv_assignments(path: &Path, prefix: &str) -> Result<Vec<ParamAssignment>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let set = parse_ssv(&text).with_context(|| path.display().to_string())?;
    Ok(set
        .parameters
        .into_iter()
        .map(|p| ParamAssignment {
            name: p
                .name
                .strip_prefix(&format!("{prefix}."))
                .map(str::to_string)
                .unwrap_or(p.name),
            value: Given::Binding(p.value),
            origin: path.display().to_string(),
        })
        .collect())
}

/// The `option` override `o` on the device's instance `instance`: its target is the FMU's
/// variable `NAME`, or `INSTANCE.NAME` as `legsim run` names it in the treadmill.
pub fn override_assignment(o: &ParamOverride, instance: &str, option: &str) -> ParamAssignment {
    ParamAssignment {
        name: o.name_in(instance).unwrap_or(o.target()).to_owned(),
        value: Given::Override(o.clone()),
        origin: format!("{option} {o}"),
    }
}

/// `a`'s value for the FMU's variable `var`, as a number (what the device's FMI 2.0 calls
/// and a mapping's scale take); a String is refused.
fn number(a: &ParamAssignment, var: &ModelVariable, fmu: &Fmu) -> Result<f64> {
    match typed_value(&a.value, var, &fmu.description)?.get(0) {
        Value::Number(v) => Ok(v),
        _ => bail!("String parameters are not supported by the device"),
    }
}

/// Sets one parameter before initialization, type-checked against the modelDescription. A
/// contract name that `mapping` maps goes to the FMU's variable, converted to its unit.
pub fn apply(
    fmu: &Fmu,
    instance: &mut Instance,
    a: &ParamAssignment,
    mapping: &NameMapping,
) -> Result<()> {
    let context = || format!("{}: {}", a.origin, a.name);
    if let Some(target) = mapping
        .parameter(&fmu.description, &a.name)
        .with_context(context)?
    {
        let var = fmu
            .description
            .variable(&target.name)
            .with_context(|| format!("{}: {} is no variable", context(), target.name))?;
        let v = number(a, var, fmu).with_context(context)?;
        return apply_mapped(instance, v, &target).with_context(context);
    }
    let name = instance.name().to_owned();
    let var = settable_variable(&fmu.description, &name, &a.name, &a.name)
        .with_context(|| a.origin.clone())?;
    let context = || format!("{}: {name}.{}", a.origin, a.name);
    let v = number(a, var, fmu).with_context(context)?;
    let vr = [var.value_reference];
    match var.scalar_type {
        ScalarType::Real => instance.set_real(&vr, &[v]),
        // The typing checked that it is whole and in range, and 0 or 1 for a Boolean.
        ScalarType::Integer | ScalarType::Enumeration => instance.set_integer(&vr, &[v as i32]),
        ScalarType::Boolean => instance.set_boolean(&vr, &[i32::from(v == 1.0)]),
        other => bail!(
            "{}: {} parameters are not supported",
            context(),
            other.element_name(&fmu.description.fmi_version)
        ),
    }
    .map_err(anyhow::Error::from)
    .with_context(context)
}

/// Sets a mapped parameter: `v * scale` on the FMU's variable (Real or Integer, as the
/// mapping checked).
fn apply_mapped(instance: &mut Instance, v: f64, target: &Resolved) -> Result<()> {
    let vr = [target.value_reference];
    let scaled = v * target.scale;
    match target.scalar_type {
        ScalarType::Real => instance.set_real(&vr, &[scaled]),
        _ if v.fract() != 0.0 || v.abs() > f64::from(i32::MAX) => {
            bail!("{v} is not an Integer ({} is one)", target.name)
        }
        _ => instance.set_integer(&vr, &[v as i32]),
    }
    .map_err(anyhow::Error::from)
    .with_context(|| format!("as {} = {scaled}", target.name))
}

/// Value references of `names`, each a Real variable of causality `causality`.
pub fn real_vrs<const N: usize>(
    fmu: &Fmu,
    names: [&str; N],
    causality: Causality,
) -> Result<[u32; N]> {
    let mut out = [0u32; N];
    for (slot, name) in out.iter_mut().zip(names) {
        let var = fmu
            .description
            .variable(name)
            .ok_or_else(|| anyhow!("{} has no variable {name:?}", fmu.model_identifier()))?;
        if var.scalar_type != ScalarType::Real || var.causality != causality {
            bail!(
                "{}: {name} is not a Real {:?} (it is {:?} {:?})",
                fmu.model_identifier(),
                causality,
                var.scalar_type,
                var.causality
            );
        }
        *slot = var.value_reference;
    }
    Ok(out)
}

/// Opens, validates and instantiates an FMU, applies the assignments and initializes it at
/// time 0 (the same calls, in the same order, as the co-simulation master).
pub fn open_and_initialize(
    path: &Path,
    instance_name: &str,
    assignments: &[ParamAssignment],
    echo_log: bool,
) -> Result<(Fmu, Instance)> {
    let none = NameMapping::default();
    open_and_initialize_mapped(path, instance_name, assignments, &none, &[], echo_log)
}

/// [`open_and_initialize`] with the parameter names of `mapping` (checked first, whole, with
/// the contract signals the device `connected` on this FMU: `NameMapping::check`).
pub fn open_and_initialize_mapped(
    path: &Path,
    instance_name: &str,
    assignments: &[ParamAssignment],
    mapping: &NameMapping,
    connected: &[&str],
    echo_log: bool,
) -> Result<(Fmu, Instance)> {
    let fmu = Fmu::open(path).with_context(|| format!("{instance_name}: {}", path.display()))?;
    mapping
        .check(&fmu.description, connected)
        .with_context(|| format!("the name mapping onto {}", path.display()))?;
    // Debug categories only with echo_log: the importer keeps each log line as Strings, which
    // would allocate inside the loop. Errors are reported by the FMU whatever the setting.
    let options = InstanceOptions {
        logging_on: echo_log,
        echo_log,
    };
    let mut instance = fmu
        .instantiate(instance_name, &options)
        .with_context(|| format!("instantiating {instance_name} ({})", fmu.model_identifier()))?;
    instance.setup_experiment(0.0, None)?;
    for a in assignments {
        apply(&fmu, &mut instance, a, mapping)?;
    }
    instance.enter_initialization_mode()?;
    instance.exit_initialization_mode()?;
    Ok((fmu, instance))
}

/// The controller instance with its value references and output buffer.
pub struct Controller {
    // Field order: the instance is dropped before the FMU's unpacked directory and library.
    pub instance: Instance,
    pub fmu: Fmu,
    inputs: [u32; 3],
    outputs: [u32; 5],
    /// FMU unit per contract unit of each input and output (1 without a mapping).
    input_scale: [f64; 3],
    output_scale: [f64; 5],
    /// The inputs in the FMU's units, for the set call.
    scaled: [f64; 3],
    /// The last outputs read ([`OUTPUTS`] order), in the contract's units.
    pub values: [f64; 5],
    /// The contract's signals as this FMU carries them (the mapping applied), for the report.
    pub signals: Vec<MappedSignal>,
}

/// One contract signal on the controller FMU: its variable and `fmu = contract * scale`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MappedSignal {
    pub contract: &'static str,
    pub fmu_variable: String,
    pub scale: f64,
}

/// Value references and scales of the contract names `names` on the FMU (mapped or not), and
/// each as a [`MappedSignal`] appended to `signals`.
fn resolve_all<const N: usize>(
    fmu: &Fmu,
    mapping: &NameMapping,
    names: [&'static str; N],
    signals: &mut Vec<MappedSignal>,
) -> Result<([u32; N], [f64; N])> {
    let mut vrs = [0u32; N];
    let mut scales = [1.0; N];
    for (i, name) in names.into_iter().enumerate() {
        let r = mapping.resolve(&fmu.description, name)?;
        (vrs[i], scales[i]) = (r.value_reference, r.scale);
        signals.push(MappedSignal {
            contract: name,
            fmu_variable: r.name,
            scale: r.scale,
        });
    }
    Ok((vrs, scales))
}

impl Controller {
    /// Opens the controller FMU; `mapping` names its variables for the contract's signals
    /// and parameters (empty: it uses the contract's names and units).
    pub fn open(
        path: &Path,
        assignments: &[ParamAssignment],
        mapping: &NameMapping,
        echo_log: bool,
    ) -> Result<Self> {
        let (fmu, instance) = open_and_initialize_mapped(
            path,
            "controller",
            assignments,
            mapping,
            &CONNECTED,
            echo_log,
        )?;
        let mut signals = Vec::new();
        let (inputs, input_scale) = resolve_all(&fmu, mapping, INPUTS, &mut signals)?;
        let (outputs, output_scale) = resolve_all(&fmu, mapping, OUTPUTS, &mut signals)?;
        Ok(Controller {
            instance,
            fmu,
            inputs,
            outputs,
            input_scale,
            output_scale,
            scaled: [0.0; 3],
            values: [0.0; 5],
            signals,
        })
    }

    /// Sets the sensor values (contract units), converted to the FMU's units.
    pub fn set_inputs(&mut self, sensors: &[f64; 3]) -> Result<(), legsim_import::CallError> {
        for ((s, v), k) in self.scaled.iter_mut().zip(sensors).zip(self.input_scale) {
            *s = v * k;
        }
        self.instance.set_real(&self.inputs, &self.scaled)
    }

    /// Reads the outputs into [`Controller::values`], converted to the contract's units.
    pub fn read_outputs(&mut self) -> Result<(), legsim_import::CallError> {
        self.instance.get_real(&self.outputs, &mut self.values)?;
        for (v, k) in self.values.iter_mut().zip(self.output_scale) {
            *v /= k;
        }
        Ok(())
    }
}
