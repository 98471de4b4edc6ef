//! `modelDescription.xml` and `documentation/index.html`, generated from a model's
//! [`ModelInfo`], and the GUID that ties the binary to its description.
//!
//! The output is reproducible: `generationDateAndTime` is the release date
//! [`RELEASE_DATE_AND_TIME`] unless the caller passes another one (`legsim fmu` passes the
//! date of `SOURCE_DATE_EPOCH` when that is set, see [`date_and_time_from_unix`]), so the
//! committed descriptions change exactly when the declaration or the release does.
//!
//! Interface versioning: the GUID ([`guid`]) is a hash of the interface, and a model's
//! `version` is meant to change exactly when the GUID does (the project's test
//! each model's `src/releases.rs` holds its released pairs). A declaration the
//! standard forbids (a causality /
//! variability pair that does not exist, a missing start value, an unknown unit, ...) is a
//! programming error: the generators panic with [`validate`]'s message.

use std::fmt::Write as _;

use legsim_model::interface::is_utc_date_and_time;
use legsim_model::logger::LAYER_CATEGORIES;
use legsim_model::validate::effective_initial;
use legsim_model::{Causality, Initial, Model, ModelInfo, VarType, Variable};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};

// The version-free parts of a description live in the model core; re-exported here, where
// the generators of both FMI versions have always found them.
pub use legsim_model::interface::{
    DEFAULT_RELEASE, RELEASE_DATE_AND_TIME, Release, date_and_time_from_unix, guid, interface_guid,
};
pub use legsim_model::units;
pub use legsim_model::validate::{causality_name, initial_name, validate, variability_name};

/// `generationTool` attribute.
pub const GENERATION_TOOL: &str = concat!("legsim-fmi2 ", env!("CARGO_PKG_VERSION"));

/// The complete modelDescription.xml of model `M` (UTF-8, with XML declaration), dated
/// [`RELEASE_DATE_AND_TIME`].
///
/// # Panics
/// If the declaration is invalid (see [`validate`]).
pub fn model_description_xml<M: Model>() -> String {
    model_description_xml_for::<M>(&DEFAULT_RELEASE)
}

/// [`model_description_xml`] with the given release data.
///
/// # Panics
/// If the declaration is invalid (see [`validate`]) or the date is not
/// `YYYY-MM-DDThh:mm:ssZ`.
pub fn model_description_xml_for<M: Model>(release: &Release<'_>) -> String {
    assert!(
        is_utc_date_and_time(release.date_and_time),
        "generationDateAndTime {:?} is not YYYY-MM-DDThh:mm:ssZ",
        release.date_and_time
    );
    let info = M::info();
    if let Err(problem) = validate(info) {
        panic!(
            "invalid declaration of model {}: {problem}",
            info.model_identifier
        );
    }
    let mut xml = Xml(Writer::new_with_indent(Vec::new(), b' ', 2));
    xml.event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)));
    xml.open(
        "fmiModelDescription",
        &root_attributes(info, &guid::<M>(), release),
    );
    xml.empty("CoSimulation", &co_simulation_attributes(info));
    write_unit_definitions(&mut xml, info);
    write_log_categories(&mut xml, info);
    xml.empty("DefaultExperiment", &default_experiment_attributes(info));
    write_model_variables(&mut xml, info);
    write_model_structure(&mut xml, info);
    xml.close("fmiModelDescription");
    let mut text = String::from_utf8(xml.0.into_inner()).expect("quick-xml writes UTF-8");
    text.push('\n');
    text
}

// ---------------------------------------------------------------------------------------------
// XML
// ---------------------------------------------------------------------------------------------

struct Xml(Writer<Vec<u8>>);

type Attributes<'a> = Vec<(&'static str, String)>;

impl Xml {
    fn event(&mut self, event: Event<'_>) {
        self.0
            .write_event(event)
            .expect("writing to a Vec cannot fail");
    }

    fn start<'a>(name: &'a str, attributes: &[(&str, String)]) -> BytesStart<'a> {
        let mut start = BytesStart::new(name);
        for (key, value) in attributes {
            start.push_attribute((*key, value.as_str()));
        }
        start
    }

    fn open(&mut self, name: &str, attributes: &[(&str, String)]) {
        self.event(Event::Start(Self::start(name, attributes)));
    }

    fn empty(&mut self, name: &str, attributes: &[(&str, String)]) {
        self.event(Event::Empty(Self::start(name, attributes)));
    }

    fn close(&mut self, name: &str) {
        self.event(Event::End(BytesEnd::new(name)));
    }
}

fn real(v: f64) -> String {
    assert!(v.is_finite(), "non-finite number {v} in the description");
    // Debug is the shortest round-trip form and uses an exponent for very large/small values,
    // both valid xs:double.
    format!("{v:?}")
}

fn boolean(b: bool) -> String {
    b.to_string()
}

/// Attributes with a value; empty texts are left out.
fn non_empty(pairs: &[(&'static str, &str)]) -> Attributes<'static> {
    pairs
        .iter()
        .filter(|(_, v)| !v.is_empty())
        .map(|&(k, v)| (k, v.to_owned()))
        .collect()
}

fn root_attributes<M>(
    info: &ModelInfo<M>,
    guid: &str,
    release: &Release<'_>,
) -> Attributes<'static> {
    non_empty(&[
        ("fmiVersion", "2.0"),
        ("modelName", info.model_name),
        ("guid", guid),
        ("description", info.description),
        ("author", info.author),
        ("version", info.version),
        ("copyright", info.copyright),
        ("license", info.license),
        ("generationTool", &release.generation_tool(GENERATION_TOOL)),
        ("generationDateAndTime", release.date_and_time),
        ("variableNamingConvention", "structured"),
        ("numberOfEventIndicators", "0"),
    ])
}

fn co_simulation_attributes<M>(info: &ModelInfo<M>) -> Attributes<'static> {
    vec![
        ("modelIdentifier", info.model_identifier.to_owned()),
        ("needsExecutionTool", boolean(false)),
        (
            "canHandleVariableCommunicationStepSize",
            boolean(info.can_handle_variable_communication_step_size),
        ),
        ("canInterpolateInputs", boolean(false)),
        ("maxOutputDerivativeOrder", "0".into()),
        ("canRunAsynchronuously", boolean(false)),
        ("canBeInstantiatedOnlyOncePerProcess", boolean(false)),
        ("canNotUseMemoryManagementFunctions", boolean(true)),
        ("canGetAndSetFMUstate", boolean(true)),
        ("canSerializeFMUstate", boolean(true)),
        (
            "providesDirectionalDerivative",
            boolean(info.provides_directional_derivative),
        ),
    ]
}

/// Units in order of first use.
fn used_units<M>(info: &ModelInfo<M>) -> Vec<&'static str> {
    let mut names: Vec<&'static str> = Vec::new();
    for unit in info.variables.iter().filter_map(|v| v.unit) {
        if !names.contains(&unit) {
            names.push(unit);
        }
    }
    names
}

fn write_unit_definitions<M>(xml: &mut Xml, info: &ModelInfo<M>) {
    let names = used_units(info);
    if names.is_empty() {
        return;
    }
    xml.open("UnitDefinitions", &[]);
    for name in names {
        let base = units::base_unit(name).unwrap_or_else(|| panic!("unknown unit `{name}`"));
        xml.open("Unit", &[("name", name.to_owned())]);
        let mut attributes: Attributes = units::BASE_NAMES
            .iter()
            .zip(base.exponents)
            .filter(|(_, e)| *e != 0)
            .map(|(&n, e)| (n, e.to_string()))
            .collect();
        if base.factor != 1.0 {
            attributes.push(("factor", real(base.factor)));
        }
        xml.empty("BaseUnit", &attributes);
        xml.close("Unit");
    }
    xml.close("UnitDefinitions");
}

fn write_log_categories<M>(xml: &mut Xml, info: &ModelInfo<M>) {
    xml.open("LogCategories", &[]);
    for (name, description) in LAYER_CATEGORIES.iter().chain(info.log_categories) {
        xml.empty(
            "Category",
            &non_empty(&[("name", name), ("description", description)]),
        );
    }
    xml.close("LogCategories");
}

fn default_experiment_attributes<M>(info: &ModelInfo<M>) -> Attributes<'static> {
    let e = &info.default_experiment;
    let mut attributes = vec![
        ("startTime", real(e.start_time)),
        ("stopTime", real(e.stop_time)),
    ];
    if let Some(tolerance) = e.tolerance {
        attributes.push(("tolerance", real(tolerance)));
    }
    attributes.push(("stepSize", real(e.step_size)));
    attributes
}

fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Real",
        VarType::Integer => "Integer",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
    }
}

/// A value of the variable's type as the XML (and the documentation) writes it.
fn typed_value(t: VarType, v: f64) -> String {
    match t {
        VarType::Real => real(v),
        VarType::Integer => format!("{}", v as i64),
        VarType::Boolean => boolean(v != 0.0),
        // A String's value is text (TextAccess::start), never a number.
        VarType::String => String::new(),
    }
}

fn write_model_variables<M>(xml: &mut Xml, info: &ModelInfo<M>) {
    xml.open("ModelVariables", &[]);
    for (vr, var) in info.variables.iter().enumerate() {
        let mut attributes = vec![
            ("name", var.name.to_owned()),
            ("valueReference", vr.to_string()),
        ];
        if !var.description.is_empty() {
            attributes.push(("description", var.description.to_owned()));
        }
        attributes.push(("causality", causality_name(var.causality).into()));
        attributes.push(("variability", variability_name(var.variability).into()));
        if let Some(initial) = effective_initial(var) {
            attributes.push(("initial", initial_name(initial).into()));
        }
        xml.open("ScalarVariable", &attributes);
        xml.empty(type_name(var.var_type), &type_attributes(var));
        xml.close("ScalarVariable");
    }
    xml.close("ModelVariables");
}

fn type_attributes<M>(var: &Variable<M>) -> Attributes<'static> {
    let mut attributes = Vec::new();
    if let Some(unit) = var.unit {
        attributes.push(("unit", unit.to_owned()));
    }
    let t = var.var_type;
    if let Some(start) = var.start {
        attributes.push(("start", typed_value(t, start)));
    }
    if let Some(start) = var.text.as_ref().and_then(|text| text.start) {
        attributes.push(("start", start.to_owned()));
    }
    for (key, bound) in [("min", var.min), ("max", var.max)] {
        if let Some(v) = bound.filter(|v| v.is_finite()) {
            attributes.push((key, typed_value(t, v)));
        }
    }
    attributes
}

/// 1-based ScalarVariable indices of the inputs an output depends on, ascending.
fn dependency_indices<M>(info: &ModelInfo<M>, var: &Variable<M>) -> Vec<usize> {
    let mut indices: Vec<usize> = var
        .depends_on
        .iter()
        .map(|name| info.value_reference(name).expect("validated") as usize + 1)
        .collect();
    indices.sort_unstable();
    indices.dedup();
    indices
}

/// Outputs with their direct dependencies; InitialUnknowns as FMI 2.0 (2.2.8) lists them for
/// CS (outputs with initial approx/calculated and calculated parameters), each with an
/// explicit `dependencies` attribute (see [`initial_dependency_indices`]): without one, FMI 2.0
/// reads an initial unknown as depending on every known, inputs included, and a master that
/// sorts the initialization by dependencies (OMSimulator) finds an algebraic loop wherever two
/// FMUs feed each other.
fn write_model_structure<M>(xml: &mut Xml, info: &ModelInfo<M>) {
    xml.open("ModelStructure", &[]);
    let outputs: Vec<(usize, &Variable<M>)> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .collect();
    let joined = |indices: Vec<usize>| {
        indices
            .iter()
            .map(usize::to_string)
            .collect::<Vec<_>>()
            .join(" ")
    };
    if !outputs.is_empty() {
        xml.open("Outputs", &[]);
        for (i, var) in &outputs {
            xml.empty(
                "Unknown",
                &[
                    ("index", (i + 1).to_string()),
                    ("dependencies", joined(dependency_indices(info, var))),
                ],
            );
        }
        xml.close("Outputs");
    }
    let initial_unknowns: Vec<(usize, &Variable<M>)> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| is_initial_unknown(v))
        .collect();
    if !initial_unknowns.is_empty() {
        xml.open("InitialUnknowns", &[]);
        for (i, var) in initial_unknowns {
            xml.empty(
                "Unknown",
                &[
                    ("index", (i + 1).to_string()),
                    (
                        "dependencies",
                        joined(initial_dependency_indices(info, var)),
                    ),
                ],
            );
        }
        xml.close("InitialUnknowns");
    }
    xml.close("ModelStructure");
}

/// The knowns of Initialization Mode an initial unknown depends on, 1-based and ascending:
/// the inputs it depends on directly (its `depends_on`, exactly as in `<Outputs>`; none for a
/// calculated parameter) and every parameter with `initial="exact"` (the layer does not know
/// which parameters a model reads at initialization, so all of them: a superset, which FMI 2.0
/// allows, and one that no connection can turn into a loop).
fn initial_dependency_indices<M>(info: &ModelInfo<M>, var: &Variable<M>) -> Vec<usize> {
    let mut indices = dependency_indices(info, var);
    indices.extend(
        info.variables
            .iter()
            .enumerate()
            .filter(|(_, v)| {
                v.causality == Causality::Parameter && effective_initial(v) == Some(Initial::Exact)
            })
            .map(|(i, _)| i + 1),
    );
    indices.sort_unstable();
    indices.dedup();
    indices
}

fn is_initial_unknown<M>(var: &Variable<M>) -> bool {
    match var.causality {
        Causality::Output => matches!(
            effective_initial(var),
            Some(Initial::Approx | Initial::Calculated)
        ),
        Causality::CalculatedParameter => true,
        _ => false,
    }
}

// ---------------------------------------------------------------------------------------------
// HTML
// ---------------------------------------------------------------------------------------------

fn html_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

const STYLE: &str = "body{font-family:sans-serif;max-width:70em;margin:2em auto;padding:0 1em;\
line-height:1.4}table{border-collapse:collapse;width:100%}th,td{border:1px solid #bbb;\
padding:.25em .5em;text-align:left;vertical-align:top}th{background:#eee}td.n{text-align:right;\
font-family:monospace}code{font-family:monospace}";

/// documentation/index.html of model `M`, dated [`RELEASE_DATE_AND_TIME`]: its metadata, its
/// documentation fragment (the law or physics, sign conventions, sources), a table of every
/// variable with causality, unit, range, start (default) and description, and the interface
/// versioning policy. Self-contained (inline CSS, no scripts, no external resources).
pub fn documentation_html<M: Model>() -> String {
    documentation_html_for::<M>(&DEFAULT_RELEASE)
}

/// [`documentation_html`] with the given release data.
pub fn documentation_html_for<M: Model>(release: &Release<'_>) -> String {
    let info = M::info();
    let title = html_escape(info.model_name);
    let mut html = String::new();
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{title}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{title}</h1>\n\
         <p>{}</p>\n",
        html_escape(info.description)
    );
    let _ = writeln!(
        html,
        "<p>FMI 2.0 Co-Simulation, model identifier <code>{}</code>, version {}, GUID \
         <code>{}</code>. Generated by {GENERATION_TOOL}.</p>",
        html_escape(info.model_identifier),
        html_escape(info.version),
        guid::<M>()
    );
    write_about(&mut html, info, &guid::<M>(), release);
    html.push_str(info.documentation_html);
    html.push_str(
        "\n<h2>Variables</h2>\n<p>Value reference (vr) = position in the declaration. \
<i>start</i> is the default value the FMU starts with (parameters and inputs); outputs and \
calculated variables have none. An empty <i>min</i> or <i>max</i> means unbounded; a set \
outside [min, max] is refused with <code>fmi2Error</code>.</p>\n<table>\n<tr><th>name</th>\
<th>vr</th><th>causality</th><th>variability</th><th>type</th><th>unit</th>\
<th>start (default)</th><th>min</th><th>max</th><th>description</th></tr>\n",
    );
    for (vr, var) in info.variables.iter().enumerate() {
        let number = |v: Option<f64>| {
            v.filter(|v| v.is_finite())
                .map(|v| typed_value(var.var_type, v))
                .unwrap_or_default()
        };
        let _ = writeln!(
            html,
            "<tr><td><code>{}</code></td><td class=\"n\">{vr}</td><td>{}</td><td>{}</td>\
             <td>{}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>\
             <td class=\"n\">{}</td><td>{}</td></tr>",
            html_escape(var.name),
            causality_name(var.causality),
            variability_name(var.variability),
            type_name(var.var_type),
            html_escape(var.unit.unwrap_or("")),
            var.text
                .as_ref()
                .and_then(|t| t.start)
                .map_or_else(|| number(var.start), |t| html_escape(&format!("{t:?}"))),
            number(var.min),
            number(var.max),
            html_escape(var.description)
        );
    }
    html.push_str("</table>\n");
    html.push_str(INTERFACE_POLICY_HTML);
    html.push_str("</body>\n</html>\n");
    html
}

/// The metadata table of the documentation (what modelDescription.xml's root carries).
fn write_about<M>(html: &mut String, info: &ModelInfo<M>, guid: &str, release: &Release<'_>) {
    html.push_str("<h2>About this FMU</h2>\n<table>\n");
    let rows = [
        ("model name", info.model_name),
        ("model identifier", info.model_identifier),
        ("FMI", "2.0, Co-Simulation only"),
        ("version", info.version),
        ("GUID", guid),
        ("author", info.author),
        ("copyright", info.copyright),
        ("license", info.license),
        ("generation tool", GENERATION_TOOL),
        ("generation date and time", release.date_and_time),
        ("platforms", release.platforms),
    ];
    for (key, value) in rows.iter().filter(|(_, v)| !v.is_empty()) {
        let _ = writeln!(
            html,
            "<tr><th>{key}</th><td>{}</td></tr>",
            html_escape(value)
        );
    }
    html.push_str("</table>\n");
}

/// The versioning policy, in the documentation of every FMU.
const INTERFACE_POLICY_HTML: &str = "<h2>Interface versioning</h2>
<p>The GUID is a hash of the interface: the model identifier and, for every variable in value
reference order, its name, type, causality, variability, initial and unit. It changes exactly
when the interface changes; a new start value, range or description keeps it. The FMU's
<code>version</code> changes together with the GUID, and only then, so two FMUs with the same
version are interchangeable in any master and in any system file (SSP, parameter sets) made for
one of them. A master refuses a binary whose GUID differs from its modelDescription.xml.</p>
";
