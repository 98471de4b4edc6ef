//! From the XML shapes to [`SystemStructure`] and [`ParameterSet`]: parsing, validation, and
//! reading the `.ssv` and `.ssm` files a system refers to.

use super::raw::*;
use super::*;

fn parse_kind(kind: &str, name: &str) -> Result<ConnectorKind> {
    Ok(match kind {
        "input" => ConnectorKind::Input,
        "output" => ConnectorKind::Output,
        "parameter" => ConnectorKind::Parameter,
        "calculatedParameter" => ConnectorKind::CalculatedParameter,
        "inout" => ConnectorKind::Inout,
        "unspecified" => ConnectorKind::Unspecified,
        other => bail!("connector {name}: unknown kind {other:?}"),
    })
}

fn convert_connectors(raw: Option<RawConnectors>) -> Result<Vec<Connector>> {
    raw.map(|c| c.connectors)
        .unwrap_or_default()
        .into_iter()
        .map(|c| {
            Ok(Connector {
                kind: parse_kind(&c.kind, &c.name)?,
                name: c.name,
            })
        })
        .collect()
}

fn parse_value(raw: RawParameter) -> Result<Parameter> {
    let name = raw.name;
    let bad =
        |what: &str, v: &str| anyhow::anyhow!("parameter {name}: {v:?} is not a valid {what}");
    let value = if let Some(v) = raw.real {
        ParameterValue::Real(v.value.trim().parse().map_err(|_| bad("Real", &v.value))?)
    } else if let Some(v) = raw.integer {
        ParameterValue::Integer(
            v.value
                .trim()
                .parse()
                .map_err(|_| bad("Integer", &v.value))?,
        )
    } else if let Some(v) = raw.boolean {
        ParameterValue::Boolean(match v.value.trim() {
            "true" | "1" => true,
            "false" | "0" => false,
            _ => return Err(bad("Boolean", &v.value)),
        })
    } else if let Some(v) = raw.string {
        ParameterValue::String(v.value)
    } else if raw.enumeration.is_some() {
        bail!("parameter {name}: Enumeration values are not supported");
    } else {
        bail!("parameter {name}: no value element");
    };
    Ok(Parameter { name, value })
}

fn convert_set(raw: RawParameterSet) -> Result<ParameterSet> {
    if let Some(v) = &raw.version
        && v != "1.0"
    {
        bail!("ParameterSet {}: version {v:?}, expected \"1.0\"", raw.name);
    }
    let parameters = raw
        .parameters
        .map(|p| p.parameters)
        .unwrap_or_default()
        .into_iter()
        .map(parse_value)
        .collect::<Result<Vec<_>>>()?;
    Ok(ParameterSet {
        name: raw.name,
        parameters,
    })
}

/// Parses the text of an `.ssv` file.
pub fn parse_ssv(text: &str) -> Result<ParameterSet> {
    let raw: RawParameterSet =
        quick_xml::de::from_str(text).context("not a readable ssv:ParameterSet")?;
    convert_set(raw)
}

fn read_ssv(root: &Path, source: &str) -> Result<ParameterSet> {
    let path = resolve_resource(root, source)?;
    let text =
        fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
    parse_ssv(&text).with_context(|| path.display().to_string())
}

fn read_mapping(root: &Path, raw: RawMappingRef) -> Result<Vec<MappingEntry>> {
    let mapping = match (raw.inline, raw.source) {
        (Some(inline), _) => inline,
        (None, Some(source)) => {
            let path = resolve_resource(root, &source)?;
            let text = fs::read_to_string(&path)
                .with_context(|| format!("cannot read {}", path.display()))?;
            quick_xml::de::from_str(&text).with_context(|| path.display().to_string())?
        }
        (None, None) => RawMapping {
            entries: Vec::new(),
        },
    };
    Ok(mapping
        .entries
        .into_iter()
        .map(|e| MappingEntry {
            source: e.source,
            target: e.target,
        })
        .collect())
}

fn convert_binding(raw: RawBinding, root: &Path) -> Result<ParameterBinding> {
    if let Some(mime) = &raw.mime
        && mime != "application/x-ssp-parameter-set"
    {
        bail!("ParameterBinding type {mime:?} is not supported");
    }
    if raw.source_base.as_deref().is_some_and(|b| b != "SSD") {
        bail!("ParameterBinding sourceBase=\"component\" is not supported");
    }
    let set = match (&raw.source, raw.values) {
        (Some(source), _) => read_ssv(root, source)?,
        (None, Some(values)) => convert_set(values.set)?,
        (None, None) => bail!("ParameterBinding without source or ParameterValues"),
    };
    let mapping = raw
        .mapping
        .map(|m| read_mapping(root, m))
        .transpose()?
        .unwrap_or_default();
    Ok(ParameterBinding {
        source: raw.source,
        prefix: raw.prefix.unwrap_or_default(),
        set,
        mapping,
        in_ssd: true,
    })
}

fn convert_bindings(raw: Option<RawBindings>, root: &Path) -> Result<Vec<ParameterBinding>> {
    raw.map(|b| b.bindings)
        .unwrap_or_default()
        .into_iter()
        .map(|b| convert_binding(b, root))
        .collect()
}

/// A component name the master can address: not empty, no `.` (names are written
/// `INSTANCE.VARIABLE` in --param, --record, --grid and the CSV header), no `,` or `=`
/// (separators of those options), no control characters.
fn check_component_name(name: &str) -> Result<()> {
    if name.is_empty() {
        bail!("a component has an empty name");
    }
    if let Some(c) = name
        .chars()
        .find(|c| matches!(c, '.' | ',' | '=') || c.is_control())
    {
        bail!(
            "component {name:?}: the name contains {c:?}; component names must not contain '.', \
             ',' or '=' (they are written INSTANCE.VARIABLE in --param, --record and the CSV \
             header)"
        );
    }
    Ok(())
}

fn convert_component(raw: RawComponent, root: &Path) -> Result<Component> {
    let name = raw.name;
    check_component_name(&name)?;
    if raw.mime.as_deref().is_some_and(|m| m != FMU_MIME) {
        bail!("component {name}: only FMUs ({FMU_MIME}) are supported");
    }
    if raw
        .implementation
        .as_deref()
        .is_some_and(|i| i != "CoSimulation" && i != "any")
    {
        bail!("component {name}: only the CoSimulation implementation is supported");
    }
    Ok(Component {
        connectors: convert_connectors(raw.connectors)
            .with_context(|| format!("component {name}"))?,
        bindings: convert_bindings(raw.bindings, root)
            .with_context(|| format!("component {name}"))?,
        source: raw.source,
        name,
    })
}

fn convert_connection(raw: RawConnection) -> Result<Connection> {
    let mut connection = Connection {
        start: Endpoint {
            element: raw.start_element.filter(|e| !e.is_empty()),
            connector: raw.start_connector,
        },
        end: Endpoint {
            element: raw.end_element.filter(|e| !e.is_empty()),
            connector: raw.end_connector,
        },
        linear: None,
    };
    let context = || format!("connection {} -> {}", connection.start, connection.end);
    for (present, name) in [
        (
            raw.boolean_mapping.is_some(),
            "BooleanMappingTransformation",
        ),
        (
            raw.integer_mapping.is_some(),
            "IntegerMappingTransformation",
        ),
    ] {
        if present {
            bail!(
                "{}: ssc:{name} is not supported (ssc:LinearTransformation is)",
                context()
            );
        }
    }
    if let Some(linear) = raw.linear {
        let number = |text: Option<String>, name: &str, default: f64| -> Result<f64> {
            let Some(text) = text else {
                return Ok(default);
            };
            match text.trim().parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => bail!(
                    "{}: ssc:LinearTransformation {name}=\"{text}\" is not a finite number",
                    context()
                ),
            }
        };
        let factor = number(linear.factor, "factor", 1.0)?;
        let offset = number(linear.offset, "offset", 0.0)?;
        connection.linear = Some(LinearTransformation { factor, offset });
    }
    Ok(connection)
}

fn convert_experiment(raw: Option<RawDefaultExperiment>) -> Experiment {
    let Some(raw) = raw else {
        return Experiment::default();
    };
    let base_step_size = raw
        .annotations
        .into_iter()
        .flat_map(|a| a.annotations)
        .filter(|a| a.kind == "com.opensimulationplatform")
        .filter_map(|a| a.algorithm?.fixed_step)
        .map(|f| f.base_step_size)
        .next();
    Experiment {
        start_time: raw.start_time,
        stop_time: raw.stop_time,
        base_step_size,
    }
}

/// The parameter sets a component can be switched to: SSP 1.0 gives an element no alternative
/// bindings (a tool applies every binding, in order), so the SSD binds one set per component
/// and the alternatives are `.ssv` files in the directory of that binding's `source` (e.g.
/// `resources/A_tuned.ssv` beside `resources/B_tuned.ssv`) that no binding of the SSD names.
/// They are appended to the component's bindings with `in_ssd: false`, in file-name order;
/// the parameter set name of `legsim run --parameter-set` selects one instead of the default
/// (see `params`). A file that does not read as an `.ssv` is refused, naming it.
fn add_alternative_sets(
    components: &mut [Component],
    system_bindings: &[ParameterBinding],
    root: &Path,
) -> Result<()> {
    let normal = |uri: &str| uri.strip_prefix("./").unwrap_or(uri).to_string();
    let bound: Vec<String> = components
        .iter()
        .flat_map(|c| &c.bindings)
        .chain(system_bindings)
        .filter_map(|b| b.source.as_deref().map(normal))
        .collect();
    for component in components.iter_mut() {
        let Some(default) = component.bindings.first().and_then(|b| b.source.clone()) else {
            continue;
        };
        let default = normal(&default);
        let dir_uri = default.rsplit_once('/').map_or("", |(d, _)| d).to_string();
        let dir = resolve_resource(root, if dir_uri.is_empty() { "." } else { &dir_uri })?;
        let Ok(entries) = fs::read_dir(&dir) else {
            continue;
        };
        let mut files: Vec<String> = entries
            .filter_map(|e| e.ok())
            .filter(|e| e.path().is_file())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".ssv"))
            .collect();
        files.sort();
        for file in files {
            let uri = if dir_uri.is_empty() {
                file
            } else {
                format!("{dir_uri}/{file}")
            };
            if bound.contains(&uri) {
                continue;
            }
            let set = read_ssv(root, &uri)
                .with_context(|| format!("component {}: parameter set {uri}", component.name))?;
            component.bindings.push(ParameterBinding {
                source: Some(uri),
                prefix: String::new(),
                set,
                mapping: Vec::new(),
                in_ssd: false,
            });
        }
    }
    Ok(())
}

/// Parses `SystemStructure.ssd`; `root` resolves the relative URIs of parameter bindings and
/// holds the alternative parameter sets of the components (see `add_alternative_sets`).
pub fn parse_ssd(text: &str, root: &Path) -> Result<SystemStructure> {
    let raw: RawSsd =
        quick_xml::de::from_str(text).context("not a readable ssd:SystemStructureDescription")?;
    if raw.version != "1.0" {
        bail!(
            "SystemStructureDescription version {:?}, expected \"1.0\"",
            raw.version
        );
    }
    let elements = raw.system.elements;
    if elements.as_ref().is_some_and(|e| !e.systems.is_empty()) {
        bail!("nested ssd:System elements are not supported");
    }
    let components = elements
        .map(|e| e.components)
        .unwrap_or_default()
        .into_iter()
        .map(|c| convert_component(c, root))
        .collect::<Result<Vec<_>>>()?;
    let mut seen = std::collections::HashSet::new();
    for c in &components {
        if !seen.insert(c.name.as_str()) {
            bail!(
                "two components are named {:?}: component names must be unique in the system",
                c.name
            );
        }
    }
    let connections = raw
        .system
        .connections
        .map(|c| c.connections)
        .unwrap_or_default()
        .into_iter()
        .map(convert_connection)
        .collect::<Result<Vec<_>>>()?;
    let system_bindings =
        convert_bindings(raw.system.bindings, root).context("system parameter bindings")?;
    let mut components = components;
    add_alternative_sets(&mut components, &system_bindings, root)?;
    Ok(SystemStructure {
        name: raw.name,
        system_name: raw.system.name,
        components,
        system_connectors: convert_connectors(raw.system.connectors)?,
        system_bindings,
        connections,
        experiment: convert_experiment(raw.default_experiment),
    })
}

// ---- writing ----
