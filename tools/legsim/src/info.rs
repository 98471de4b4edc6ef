//! `legsim info FILE.fmu|FILE.ssp`: what an FMU or an SSP system declares, like `fmpy info`.
//!
//! For an FMU (any FMI 2.0 or FMI 3.0 FMU, not only this project's): the model's metadata (version,
//! author, copyright, license, generation tool and date, GUID), the interface types it
//! implements with their capability flags, the platforms it carries binaries for, the default
//! experiment, and every variable with causality, variability, type (an FMI 3.0 array with its
//! sizes, `Float64[3,3]`), start, unit and range.
//! For an SSP: the system, its components (with a summary of each FMU the package holds),
//! connections, and the parameter sets bound on each element. `--json` prints the same as one
//! JSON document for scripts.
//!
//! An FMU is read through the importer, as the master reads it: the archive in place by
//! `legsim_import::archive::open` (the unpacker's safety rules), the description by
//! `ModelDescription::read`, whose `declared` part carries what a report shows beyond what a
//! master uses (metadata, the interface elements' attributes as written, units, log
//! categories). The report is lenient where the master is not: an FMU without Co-Simulation,
//! without a binary for this platform or with Enumeration variables is shown; it does not
//! validate (use a validator for that). It requires `fmiVersion` 2.0 or 3.x.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use legsim_import::archive::{self, Limits};
use legsim_import::description::declared_version;
use legsim_import::{ModelDescription, ModelVariable};
use serde::Serialize;
use serde_json::{Value, json};

#[derive(clap::Args)]
pub struct Args {
    /// An FMI 2.0 or FMI 3.0 FMU (`.fmu`), an SSP package (`.ssp`), an unpacked SSP directory or a
    /// `SystemStructure.ssd`.
    pub file: PathBuf,
    /// Print one JSON document instead of text.
    #[arg(long)]
    pub json: bool,
    /// For an SSP: also list every parameter value of every parameter set.
    #[arg(long)]
    pub parameters: bool,
    /// For an FMU: check it against the contract's variables of a controller or a plant
    /// (CONTRACT.md): each present with its causality and unit, or what is missing or differs.
    #[arg(long, value_enum)]
    pub role: Option<Role>,
}

/// The contract an FMU is checked against (`--role`).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Controller,
    Plant,
}

pub fn run(args: Args) -> Result<()> {
    let is_fmu = args
        .file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("fmu"));
    if is_fmu {
        let fmu = read_fmu(&args.file)?;
        if let Some(role) = args.role {
            return report_role(&fmu, role, args.json);
        }
        if args.json {
            println!("{}", serde_json::to_string_pretty(&fmu)?);
        } else {
            print!("{}", shown_as_text(&fmu_text(&fmu)));
        }
    } else {
        let ssp = read_ssp(&args.file)?;
        if args.json {
            println!("{}", serde_json::to_string_pretty(&ssp)?);
        } else {
            print!("{}", shown_as_text(&ssp_text(&ssp, args.parameters)));
        }
    }
    Ok(())
}

/// `legsim info X.fmu --role R`: the FMU against the contract's variables of role `R`; exits
/// non-zero when one is missing or differs.
fn report_role(fmu: &FmuInfo, role: Role, json: bool) -> Result<()> {
    let (contract, what) = match role {
        Role::Controller => (legsim_device::contract::controller(), "controller"),
        Role::Plant => (legsim_device::contract::plant(), "plant"),
    };
    let variables: Vec<(String, String, Option<String>)> = fmu
        .variables
        .iter()
        .map(|v| (v.name.clone(), v.causality.clone(), v.unit.clone()))
        .collect();
    let checks = legsim_device::contract::check(&contract, &variables);
    let failing = checks.iter().filter(|c| c.status != "ok").count();
    if json {
        println!("{}", serde_json::to_string_pretty(&checks)?);
    } else {
        let rows: Vec<[String; 4]> = checks
            .iter()
            .map(|c| {
                [
                    c.name.to_owned(),
                    c.causality.to_owned(),
                    c.unit.unwrap_or("-").to_owned(),
                    c.status.clone(),
                ]
            })
            .collect();
        print!(
            "{}",
            shown_as_text(&format!(
                "{} ({}) against the contract of a {what} (CONTRACT.md):\n{}",
                fmu.model_name,
                fmu.fmi_version,
                table(
                    &["contract variable", "causality", "unit", "this FMU"],
                    &rows
                )
            ))
        );
    }
    if failing > 0 {
        bail!(
            "{failing} of the {what} contract's {} variables are missing or differ",
            checks.len()
        );
    }
    Ok(())
}

/// `text` with every control character but the line break escaped (`\u{1b}` for ESC): the
/// names and descriptions come from the file, and a terminal must show them, not obey them
/// (an ESC sequence in a description could clear the screen or retitle the window). JSON
/// escapes them already.
fn shown_as_text(text: &str) -> String {
    let mut shown = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_control() && c != '\n' {
            shown.extend(c.escape_unicode());
        } else {
            shown.push(c);
        }
    }
    shown
}

// ---------------------------------------------------------------------------------------------
// FMU
// ---------------------------------------------------------------------------------------------

/// What an FMU declares.
#[derive(Debug, Default, Serialize)]
pub struct FmuInfo {
    pub file: String,
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    pub description: Option<String>,
    pub version: Option<String>,
    pub author: Option<String>,
    pub copyright: Option<String>,
    pub license: Option<String>,
    pub generation_tool: Option<String>,
    pub generation_date_and_time: Option<String>,
    pub variable_naming_convention: Option<String>,
    pub number_of_event_indicators: Option<String>,
    /// `CoSimulation` attributes as written (modelIdentifier and the capability flags).
    pub co_simulation: Option<Vec<(String, String)>>,
    /// `ModelExchange` attributes as written.
    pub model_exchange: Option<Vec<(String, String)>>,
    /// `binaries/<platform>/` directories holding files, plus `c-code` when `sources/` exists.
    pub platforms: Vec<String>,
    pub has_documentation: bool,
    pub default_experiment: Vec<(String, String)>,
    pub units: Vec<String>,
    pub log_categories: Vec<String>,
    pub continuous_states: usize,
    pub variables: Vec<VariableInfo>,
}

/// One `ScalarVariable`.
#[derive(Debug, Default, Clone, Serialize)]
pub struct VariableInfo {
    pub name: String,
    pub value_reference: String,
    pub causality: String,
    pub variability: String,
    pub initial: Option<String>,
    #[serde(rename = "type")]
    pub var_type: String,
    pub start: Option<String>,
    pub unit: Option<String>,
    pub min: Option<String>,
    pub max: Option<String>,
    pub description: Option<String>,
}

fn get(attrs: &[(String, String)], key: &str) -> Option<String> {
    attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone())
}

/// Reads `modelDescription.xml` and the archive layout of an FMU, through the importer's
/// archive reader (the unpacker's safety rules, nothing written to disk) and description.
pub fn read_fmu(path: &Path) -> Result<FmuInfo> {
    let mut archive = archive::open(path, Limits::default())
        .with_context(|| format!("{} is not a readable FMU (a zip archive)", path.display()))?;
    let bytes = archive
        .read("modelDescription.xml")
        .with_context(|| format!("{}: no modelDescription.xml at the root", path.display()))?;
    let xml = String::from_utf8(bytes)
        .with_context(|| format!("{}: modelDescription.xml is not UTF-8", path.display()))?;
    let mut info = parse_model_description(&xml)
        .with_context(|| format!("{}: modelDescription.xml", path.display()))?;
    let names = archive.names();
    info.file = path.display().to_string();
    info.platforms = platforms(names);
    info.has_documentation = names
        .iter()
        .any(|n| n == "documentation/index.html" || n == "documentation/_main.html");
    Ok(info)
}

fn platforms(names: &[String]) -> Vec<String> {
    let mut set = BTreeSet::new();
    for name in names {
        if let Some(rest) = name.strip_prefix("binaries/")
            && let Some((platform, file)) = rest.split_once('/')
            && !platform.is_empty()
            && !file.is_empty()
        {
            set.insert(platform.to_string());
        }
        if name.starts_with("sources/") && name.len() > "sources/".len() {
            set.insert("c-code".to_string());
        }
    }
    set.into_iter().collect()
}

/// Reads an FMI 2.0 or FMI 3.0 `modelDescription.xml` through [`ModelDescription::read`] into
/// what `legsim info` reports; other versions are refused before parsing.
pub fn parse_model_description(xml: &str) -> Result<FmuInfo> {
    let version = declared_version(xml).unwrap_or_default();
    if version != "2.0" && !version.starts_with("3.") {
        bail!("fmiVersion {version:?}: legsim info reads FMI 2.0 and FMI 3.0 FMUs only");
    }
    Ok(fmu_info(ModelDescription::read(xml)?))
}

/// The report of a description (the archive's parts are the caller's).
fn fmu_info(md: ModelDescription) -> FmuInfo {
    let variables = md.variables.iter().map(|v| variable_info(v, &md)).collect();
    let d = md.declared;
    FmuInfo {
        fmi_version: md.fmi_version,
        model_name: md.model_name,
        guid: md.guid,
        description: md.description,
        generation_tool: md.generation_tool,
        version: d.version,
        author: d.author,
        copyright: d.copyright,
        license: d.license,
        generation_date_and_time: d.generation_date_and_time,
        variable_naming_convention: d.variable_naming_convention,
        number_of_event_indicators: d.number_of_event_indicators,
        co_simulation: d.co_simulation,
        model_exchange: d.model_exchange,
        default_experiment: d.default_experiment,
        units: d.units,
        log_categories: d.log_categories,
        continuous_states: d.continuous_states,
        variables,
        ..FmuInfo::default()
    }
}

fn variable_info(v: &ModelVariable, md: &ModelDescription) -> VariableInfo {
    VariableInfo {
        name: v.name.clone(),
        value_reference: v.value_reference.to_string(),
        causality: match v.structural {
            true => "structuralParameter".to_owned(),
            false => v.causality_name().to_string(),
        },
        variability: v.variability_name().to_string(),
        initial: v.initial.clone(),
        var_type: type_text(v, md),
        start: v.start.clone(),
        unit: v.unit.clone(),
        min: v.min.clone(),
        max: v.max.clone(),
        description: v.description.clone(),
    }
}

/// The variable's type as FMI names it, an array's sizes after it (`Float64[3,3]`; a size a
/// structural parameter sets as that parameter's start, `?` where it has none).
fn type_text(v: &ModelVariable, md: &ModelDescription) -> String {
    let name = v.scalar_type.element_name(&md.fmi_version);
    if v.dimensions.is_empty() {
        return name.to_owned();
    }
    let sizes = match md.shape(v) {
        Ok(shape) => shape.iter().map(usize::to_string).collect::<Vec<_>>(),
        Err(_) => vec!["?".to_owned(); v.dimensions.len()],
    };
    format!("{name}[{}]", sizes.join(","))
}

fn flag_list(attrs: &[(String, String)]) -> String {
    let mut out = String::new();
    for (key, value) in attrs.iter().filter(|(k, _)| k != "modelIdentifier") {
        out.push_str(&format!("    {key:<42} {value}\n"));
    }
    out
}

fn text_or_dash(v: &Option<String>) -> &str {
    v.as_deref().filter(|s| !s.is_empty()).unwrap_or("-")
}

/// The human-readable report of an FMU.
pub fn fmu_text(fmu: &FmuInfo) -> String {
    let mut out = String::new();
    let mut row = |key: &str, value: &str| out.push_str(&format!("  {key:<20} {value}\n"));
    let types: Vec<&str> = [
        fmu.co_simulation.as_ref().map(|_| "Co-Simulation"),
        fmu.model_exchange.as_ref().map(|_| "Model Exchange"),
    ]
    .into_iter()
    .flatten()
    .collect();
    let platforms = if fmu.platforms.is_empty() {
        "none".to_string()
    } else {
        fmu.platforms.join(", ")
    };
    let [inputs, outputs, parameters] = ["input", "output", "parameter"]
        .map(|c| fmu.variables.iter().filter(|v| v.causality == c).count());
    row("File", &fmu.file);
    row("FMI Version", &fmu.fmi_version);
    row("FMI Type", &types.join(", "));
    row("Model Name", &fmu.model_name);
    row("Description", text_or_dash(&fmu.description));
    row("Version", text_or_dash(&fmu.version));
    row("Author", text_or_dash(&fmu.author));
    row("Copyright", text_or_dash(&fmu.copyright));
    row("License", text_or_dash(&fmu.license));
    row("GUID", &fmu.guid);
    row("Generation Tool", text_or_dash(&fmu.generation_tool));
    row(
        "Generation Date",
        text_or_dash(&fmu.generation_date_and_time),
    );
    row("Platforms", &platforms);
    row(
        "Documentation",
        if fmu.has_documentation { "yes" } else { "no" },
    );
    row("Continuous States", &fmu.continuous_states.to_string());
    row(
        "Event Indicators",
        fmu.number_of_event_indicators.as_deref().unwrap_or("0"),
    );
    row(
        "Variables",
        &format!(
            "{} ({inputs} inputs, {outputs} outputs, {parameters} parameters)",
            fmu.variables.len()
        ),
    );
    if !fmu.log_categories.is_empty() {
        row("Log Categories", &fmu.log_categories.join(", "));
    }
    if !fmu.default_experiment.is_empty() {
        out.push_str("\nDefault Experiment\n");
        for (key, value) in &fmu.default_experiment {
            out.push_str(&format!("  {key:<20} {value}\n"));
        }
    }
    for (title, attrs) in [
        ("Co-Simulation", &fmu.co_simulation),
        ("Model Exchange", &fmu.model_exchange),
    ] {
        if let Some(attrs) = attrs {
            out.push_str(&format!(
                "\nCapabilities ({title}, modelIdentifier {})\n",
                get(attrs, "modelIdentifier").unwrap_or_default()
            ));
            out.push_str(&flag_list(attrs));
        }
    }
    out.push_str("\nVariables\n");
    let header = [
        "Name",
        "VR",
        "Causality",
        "Variability",
        "Type",
        "Start",
        "Unit",
        "Min",
        "Max",
        "Description",
    ];
    let rows: Vec<[String; 10]> = fmu
        .variables
        .iter()
        .map(|v| {
            [
                v.name.clone(),
                v.value_reference.clone(),
                v.causality.clone(),
                v.variability.clone(),
                v.var_type.clone(),
                v.start.clone().unwrap_or_default(),
                v.unit.clone().unwrap_or_default(),
                v.min.clone().unwrap_or_default(),
                v.max.clone().unwrap_or_default(),
                v.description.clone().unwrap_or_default(),
            ]
        })
        .collect();
    out.push_str(&table(&header, &rows));
    out
}

/// Left-aligned columns; the last column is not padded.
fn table<const N: usize>(header: &[&str; N], rows: &[[String; N]]) -> String {
    let mut widths = header.map(str::len);
    for row in rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let line = |cells: Vec<&str>| {
        let mut s = String::from(" ");
        for (i, cell) in cells.iter().enumerate() {
            if i + 1 == N {
                s.push(' ');
                s.push_str(cell);
            } else {
                s.push_str(&format!(" {cell:<w$}", w = widths[i]));
            }
        }
        s.truncate(s.trim_end().len());
        s.push('\n');
        s
    };
    let mut out = line(header.to_vec());
    for row in rows {
        out.push_str(&line(row.iter().map(String::as_str).collect()));
    }
    out
}

// ---------------------------------------------------------------------------------------------
// SSP
// ---------------------------------------------------------------------------------------------

/// What an SSP system declares.
#[derive(Debug, Serialize)]
pub struct SspInfo {
    pub file: String,
    pub name: String,
    pub system: String,
    pub default_experiment: Value,
    pub components: Vec<ComponentInfo>,
    pub connections: Vec<String>,
    /// Parameter sets in document order, with where each is bound.
    pub parameter_sets: Vec<ParameterSetInfo>,
}

#[derive(Debug, Serialize)]
pub struct ComponentInfo {
    pub name: String,
    pub source: String,
    pub connectors: Vec<(String, String)>,
    /// The FMU behind the component, when the package holds it.
    pub fmu: Option<Value>,
}

#[derive(Debug, Serialize)]
pub struct ParameterSetInfo {
    pub name: String,
    /// `system` or the component's name.
    pub bound_on: String,
    pub source: Option<String>,
    /// `true` for a binding the SSD writes (applied by default), `false` for an alternative
    /// `.ssv` that `--parameter-set` selects.
    pub default: bool,
    pub parameters: Vec<(String, String)>,
}

fn value_text(v: &legsim_cosim::ssp::ParameterValue) -> String {
    use legsim_cosim::ssp::ParameterValue::*;
    match v {
        Real(x) => format!("{x:?}"),
        Integer(i) => i.to_string(),
        Boolean(b) => b.to_string(),
        String(s) => format!("{s:?}"),
    }
}

fn kind_name(kind: legsim_cosim::ssp::ConnectorKind) -> &'static str {
    use legsim_cosim::ssp::ConnectorKind::*;
    match kind {
        Input => "input",
        Output => "output",
        Parameter => "parameter",
        CalculatedParameter => "calculatedParameter",
        Inout => "inout",
        Unspecified => "unspecified",
    }
}

/// Reads an SSP package, an unpacked SSP directory or a `.ssd` file.
pub fn read_ssp(path: &Path) -> Result<SspInfo> {
    let package = legsim_cosim::Package::open(path)?;
    let s = &package.structure;
    let components = s
        .components
        .iter()
        .map(|c| {
            let fmu = package
                .component_path(c)
                .ok()
                .filter(|p| p.is_file())
                .map(|p| -> Result<Value> {
                    let f = read_fmu(&p)?;
                    Ok(json!({
                        "model_name": f.model_name,
                        "version": f.version,
                        "guid": f.guid,
                        "generation_tool": f.generation_tool,
                        "platforms": f.platforms,
                        "variables": f.variables.len(),
                    }))
                })
                .transpose()
                .with_context(|| format!("component {}", c.name))?;
            Ok(ComponentInfo {
                name: c.name.clone(),
                source: c.source.clone(),
                connectors: c
                    .connectors
                    .iter()
                    .map(|k| (k.name.clone(), kind_name(k.kind).to_string()))
                    .collect(),
                fmu,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let bound = s
        .system_bindings
        .iter()
        .map(|b| ("system".to_string(), b))
        .chain(
            s.components
                .iter()
                .flat_map(|c| c.bindings.iter().map(|b| (c.name.clone(), b))),
        );
    let parameter_sets = bound
        .map(|(bound_on, b)| ParameterSetInfo {
            name: b.set.name.clone(),
            bound_on,
            source: b.source.clone(),
            default: b.in_ssd,
            parameters: b
                .set
                .parameters
                .iter()
                .map(|p| (p.name.clone(), value_text(&p.value)))
                .collect(),
        })
        .collect();
    let e = &s.experiment;
    Ok(SspInfo {
        file: path.display().to_string(),
        name: s.name.clone(),
        system: s.system_name.clone(),
        default_experiment: json!({
            "start_time": e.start_time,
            "stop_time": e.stop_time,
            "base_step_size": e.base_step_size,
        }),
        components,
        connections: s
            .connections
            .iter()
            .map(|c| format!("{} -> {}", c.start, c.end))
            .collect(),
        parameter_sets,
    })
}

/// The human-readable report of an SSP system.
pub fn ssp_text(ssp: &SspInfo, with_values: bool) -> String {
    let mut out = String::new();
    out.push_str(&format!("  {:<20} {}\n", "File", ssp.file));
    out.push_str(&format!("  {:<20} {}\n", "SSP Version", "1.0"));
    out.push_str(&format!("  {:<20} {}\n", "Name", ssp.name));
    out.push_str(&format!("  {:<20} {}\n", "System", ssp.system));
    let e = &ssp.default_experiment;
    for (label, key) in [
        ("Start Time", "start_time"),
        ("Stop Time", "stop_time"),
        ("Step Size", "base_step_size"),
    ] {
        if let Some(v) = e[key].as_f64() {
            out.push_str(&format!("  {label:<20} {v}\n"));
        }
    }
    out.push_str("\nComponents\n");
    for c in &ssp.components {
        out.push_str(&format!("  {} ({})\n", c.name, c.source));
        if let Some(f) = &c.fmu {
            out.push_str(&format!(
                "    FMU {} version {} GUID {}, platforms {}\n",
                f["model_name"].as_str().unwrap_or(""),
                f["version"].as_str().unwrap_or("-"),
                f["guid"].as_str().unwrap_or(""),
                f["platforms"]
                    .as_array()
                    .map(|a| a
                        .iter()
                        .filter_map(Value::as_str)
                        .collect::<Vec<_>>()
                        .join(", "))
                    .unwrap_or_default()
            ));
        } else {
            out.push_str("    (not in the package)\n");
        }
        for (name, kind) in &c.connectors {
            out.push_str(&format!("    {kind:<8} {name}\n"));
        }
    }
    out.push_str("\nConnections\n");
    for c in &ssp.connections {
        out.push_str(&format!("  {c}\n"));
    }
    out.push_str("\nParameter Sets\n");
    for p in &ssp.parameter_sets {
        out.push_str(&format!(
            "  {:<14} on {:<12} {} ({} parameters{})\n",
            p.name,
            p.bound_on,
            p.source.as_deref().unwrap_or("inline"),
            p.parameters.len(),
            if p.default {
                ", default"
            } else {
                ", with --parameter-set"
            }
        ));
        if with_values {
            for (name, value) in &p.parameters {
                out.push_str(&format!("    {name} = {value}\n"));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_sequences_from_a_file_are_shown_not_obeyed() {
        let shown = shown_as_text("title \u{1b}]0;owned\u{7}\tand \u{1b}[2J\nnext line\n");
        assert_eq!(
            shown,
            "title \\u{1b}]0;owned\\u{7}\\u{9}and \\u{1b}[2J\nnext line\n"
        );
        assert!(!shown.chars().any(|c| c.is_control() && c != '\n'));
    }

    const MD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{x}" version="2" author="a &amp; b">
  <ModelExchange modelIdentifier="M"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0"><Real start="1" unit="m" min="0"/></ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="1"><Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="s" valueReference="2" causality="parameter" variability="fixed">
      <String start="a b"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure><Derivatives><Unknown index="2"/></Derivatives></ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn reads_a_foreign_model_exchange_description() {
        let info = parse_model_description(MD).unwrap();
        assert_eq!(info.author.as_deref(), Some("a & b"));
        assert!(info.co_simulation.is_none() && info.model_exchange.is_some());
        assert_eq!(info.continuous_states, 1);
        let x = &info.variables[0];
        assert_eq!(
            (
                x.causality.as_str(),
                x.variability.as_str(),
                x.var_type.as_str()
            ),
            ("local", "continuous", "Real")
        );
        assert_eq!(
            (x.start.as_deref(), x.unit.as_deref(), x.min.as_deref()),
            (Some("1"), Some("m"), Some("0"))
        );
        assert_eq!(info.variables[2].var_type, "String");
        assert_eq!(info.variables[2].start.as_deref(), Some("a b"));
        let text = fmu_text(&info);
        assert!(text.contains("Model Exchange") && text.contains("der(x)"));
    }

    #[test]
    fn refuses_other_fmi_versions_and_roots() {
        let v1 = MD.replace("fmiVersion=\"2.0\"", "fmiVersion=\"1.0\"");
        let e = parse_model_description(&v1).unwrap_err().to_string();
        assert!(e.contains("\"1.0\"") && e.contains("FMI 2.0"), "{e}");
        let v4 = MD.replace("fmiVersion=\"2.0\"", "fmiVersion=\"4.0\"");
        assert!(parse_model_description(&v4).is_err());
        assert!(parse_model_description("<fmiModelDescriptio/>").is_err());
        assert!(parse_model_description("<a><b></a>").is_err());
    }

    const MD3: &str = r#"<fmiModelDescription fmiVersion="3.0" modelName="T" instantiationToken="{t}"
      author="me" version="1.2">
  <CoSimulation modelIdentifier="T" canGetAndSetFMUState="true"/>
  <DefaultExperiment stopTime="2.0"/>
  <ModelVariables>
    <Float64 name="x" valueReference="7" causality="output" initial="exact" start="1" min="-5"/>
    <Float64 name="der(x)" valueReference="8" derivative="7"/>
    <Int32 name="n" valueReference="9" causality="parameter" variability="fixed" max="3"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="7"/>
    <ContinuousStateDerivative valueReference="8"/>
    <EventIndicator valueReference="7"/>
  </ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn reads_an_fmi3_description_with_its_own_type_names() {
        let info = parse_model_description(MD3).unwrap();
        assert_eq!(
            (info.fmi_version.as_str(), info.guid.as_str()),
            ("3.0", "{t}")
        );
        assert_eq!(info.version.as_deref(), Some("1.2"));
        assert_eq!(
            info.co_simulation.as_deref(),
            Some(
                &[
                    ("modelIdentifier".into(), "T".into()),
                    ("canGetAndSetFMUState".into(), "true".into())
                ][..]
            )
        );
        assert_eq!(info.default_experiment, [("stopTime".into(), "2.0".into())]);
        assert_eq!(info.continuous_states, 1);
        assert_eq!(info.number_of_event_indicators.as_deref(), Some("1"));
        let types: Vec<_> = info.variables.iter().map(|v| v.var_type.as_str()).collect();
        assert_eq!(types, ["Float64", "Float64", "Int32"]);
        let x = &info.variables[0];
        assert_eq!(
            (
                x.value_reference.as_str(),
                x.initial.as_deref(),
                x.min.as_deref()
            ),
            ("7", Some("exact"), Some("-5"))
        );
        assert_eq!(info.variables[2].max.as_deref(), Some("3"));
        assert!(fmu_text(&info).contains("Float64"));
    }

    #[test]
    fn platforms_come_from_the_binaries_and_sources() {
        let names = [
            "binaries/linux64/M.so",
            "binaries/win64/",
            "sources/m.c",
            "modelDescription.xml",
        ]
        .map(String::from);
        assert_eq!(platforms(&names), ["c-code", "linux64"]);
    }
}
