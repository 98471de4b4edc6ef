//! SSP 1.0: reading `SystemStructure.ssd` and `.ssv` parameter sets, writing `.ssv` files and
//! packing `.ssp` archives. See the crate README for the supported subset.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::Deserialize;

use crate::archive::{self, EntrySource, Limits, Unpacked};

pub const SSD_NAMESPACE: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
pub const SSC_NAMESPACE: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
pub const SSV_NAMESPACE: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
pub const SSM_NAMESPACE: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterMapping";
pub const OSP_NAMESPACE: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";
/// The namespace of OMSimulator's `org.openmodelica` annotations (`oms:FixedStepMaster`).
pub const OMS_NAMESPACE: &str =
    "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";
pub const FMU_MIME: &str = "application/x-fmu-sharedlibrary";

/// A parameter value of an `.ssv` file.
#[derive(Debug, Clone, PartialEq)]
pub enum ParameterValue {
    Real(f64),
    Integer(i64),
    Boolean(bool),
    String(String),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub value: ParameterValue,
}

/// `ssv:ParameterSet`.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterSet {
    pub name: String,
    pub parameters: Vec<Parameter>,
}

/// One `ssm:MappingEntry`: the source parameter `source` is applied as `target`.
#[derive(Debug, Clone, PartialEq)]
pub struct MappingEntry {
    pub source: String,
    pub target: String,
}

/// `ssd:ParameterBinding`, with its parameter set already read; or an alternative to a
/// component's binding: an `.ssv` file beside it that no element of the SSD binds (see
/// [`parse_ssd`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterBinding {
    /// The `source` attribute (`None` for inline `ssd:ParameterValues`).
    pub source: Option<String>,
    /// The `prefix` attribute (empty when absent).
    pub prefix: String,
    /// The parameter set, read from `source` or inline.
    pub set: ParameterSet,
    /// The `ssd:ParameterMapping` entries, inline or from its `.ssm` `source`.
    pub mapping: Vec<MappingEntry>,
    /// `false` for an alternative (an unbound `.ssv` file in the package), which applies only
    /// when a parameter set name selects it; `true` for a binding written in the SSD.
    pub in_ssd: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConnectorKind {
    Input,
    Output,
    Parameter,
    CalculatedParameter,
    Inout,
    Unspecified,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Connector {
    pub name: String,
    pub kind: ConnectorKind,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    pub name: String,
    pub source: String,
    pub bindings: Vec<ParameterBinding>,
    pub connectors: Vec<Connector>,
}

/// A connection end: `element` is `None` for a connector of the system itself.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Endpoint {
    pub element: Option<String>,
    pub connector: String,
}

impl std::fmt::Display for Endpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.element {
            Some(e) => write!(f, "{e}.{}", self.connector),
            None => write!(f, "{}", self.connector),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    pub start: Endpoint,
    pub end: Endpoint,
    /// The `ssc:LinearTransformation` the value passes through, if the connection has one.
    pub linear: Option<LinearTransformation>,
}

/// `ssc:LinearTransformation` on a connection (SSP 1.0, SystemStructureCommon): the end connector
/// gets `factor * x + offset` of the start connector's `x`, on Real connectors; what converts a
/// plant's radians into a controller's degrees (`factor` 57.29577951308232).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearTransformation {
    /// Default 1.
    pub factor: f64,
    /// Default 0.
    pub offset: f64,
}

impl LinearTransformation {
    /// `factor * x + offset`, rounded after the product and after the sum (no fused
    /// multiply-add), as libcosim computes it.
    #[inline]
    pub fn apply(self, x: f64) -> f64 {
        self.factor * x + self.offset
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Experiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    /// `osp:FixedStepAlgorithm baseStepSize` of the OSP annotation.
    pub base_step_size: Option<f64>,
}

/// A parsed `SystemStructure.ssd` (one flat system of FMU components).
#[derive(Debug, Clone, PartialEq)]
pub struct SystemStructure {
    pub name: String,
    pub system_name: String,
    pub components: Vec<Component>,
    pub system_connectors: Vec<Connector>,
    pub system_bindings: Vec<ParameterBinding>,
    pub connections: Vec<Connection>,
    pub experiment: Experiment,
}

impl SystemStructure {
    pub fn component(&self, name: &str) -> Option<&Component> {
        self.components.iter().find(|c| c.name == name)
    }
}

/// An `.ssp` archive unpacked (or an unpacked directory) and its system structure.
#[derive(Debug)]
pub struct Package {
    root: PathBuf,
    _unpacked: Option<Unpacked>,
    pub structure: SystemStructure,
}

impl Package {
    /// Opens an `.ssp` file, an unpacked SSP directory, or a bare `.ssd` file; or one FMU (an
    /// `.fmu` file, or an unpacked FMU directory without a SystemStructure.ssd) as a system of
    /// one component ([`Package::single_fmu`]).
    pub fn open(path: &Path) -> Result<Package> {
        if is_single_fmu(path) {
            return Package::single_fmu(path);
        }
        let (root, ssd, unpacked) = if path.is_dir() {
            (path.to_path_buf(), path.join("SystemStructure.ssd"), None)
        } else if path.extension().is_some_and(|e| e == "ssd") {
            let root = path.parent().unwrap_or(Path::new(".")).to_path_buf();
            (root, path.to_path_buf(), None)
        } else {
            let unpacked = archive::unpack(path, Limits::default())?;
            let root = unpacked.path().to_path_buf();
            (
                root.clone(),
                root.join("SystemStructure.ssd"),
                Some(unpacked),
            )
        };
        let text = fs::read_to_string(&ssd)
            .with_context(|| format!("{}: no readable SystemStructure.ssd", path.display()))?;
        let structure = parse_ssd(&text, &root).with_context(|| format!("{}", ssd.display()))?;
        Ok(Package {
            root,
            _unpacked: unpacked,
            structure,
        })
    }

    /// One FMU run alone, as fmpy and OMSimulator take it: a system of one component named
    /// after the file ([`single_component_name`]), no connections and no bindings; the master
    /// takes start, stop and step from the FMU's DefaultExperiment (tools/cosim/README.md,
    /// "One FMU alone").
    pub fn single_fmu(path: &Path) -> Result<Package> {
        let absolute = fs::canonicalize(path)
            .with_context(|| format!("{}: cannot open the FMU", path.display()))?;
        let (Some(root), Some(file)) = (absolute.parent(), absolute.file_name()) else {
            bail!("{}: not an FMU file or directory", path.display());
        };
        let Some(source) = file.to_str() else {
            bail!("{}: the FMU's file name is not UTF-8", path.display());
        };
        let component = Component {
            name: single_component_name(Path::new(file)),
            source: source.to_string(),
            bindings: Vec::new(),
            connectors: Vec::new(),
        };
        Ok(Package {
            root: root.to_path_buf(),
            _unpacked: None,
            structure: SystemStructure {
                name: component.name.clone(),
                system_name: component.name.clone(),
                components: vec![component],
                system_connectors: Vec::new(),
                system_bindings: Vec::new(),
                connections: Vec::new(),
                experiment: Experiment::default(),
            },
        })
    }

    /// The directory the SSD's relative URIs resolve against.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The file a component's `source` names.
    pub fn component_path(&self, component: &Component) -> Result<PathBuf> {
        resolve_resource(&self.root, &component.source)
    }
}

/// Whether `path` names one FMU rather than a system: a file ending `.fmu`, or a directory
/// with a `modelDescription.xml` and no `SystemStructure.ssd`.
pub fn is_single_fmu(path: &Path) -> bool {
    if path.is_dir() {
        return path.join("modelDescription.xml").is_file()
            && !path.join("SystemStructure.ssd").exists();
    }
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("fmu"))
}

/// The component name of an FMU run alone: its file stem (`Gain` for `Gain.fmu`), with the
/// characters a component name cannot hold (`.`, `,`, `=`, control characters; they separate
/// `INSTANCE.VARIABLE`) replaced by `_`; `model` if nothing is left.
pub fn single_component_name(file: &Path) -> String {
    let stem = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name: String = stem
        .chars()
        .map(|c| {
            if matches!(c, '.' | ',' | '=') || c.is_control() {
                '_'
            } else {
                c
            }
        })
        .collect();
    if name.is_empty() {
        "model".into()
    } else {
        name
    }
}

/// A relative URI of the SSD (e.g. `resources/X.fmu`) as a path inside `root`.
pub fn resolve_resource(root: &Path, uri: &str) -> Result<PathBuf> {
    let relative = uri.strip_prefix("./").unwrap_or(uri);
    if relative.contains("://")
        || relative.starts_with('/')
        || relative.split('/').any(|p| p == "..")
    {
        bail!("source {uri:?}: only relative URIs inside the package are supported");
    }
    Ok(root.join(relative))
}

mod raw;
mod read;
mod write;

pub use read::*;
pub use write::*;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ssv_round_trips() {
        let values = vec![
            Parameter {
                name: "k[0]".into(),
                value: ParameterValue::Real(1.5),
            },
            Parameter {
                name: "theta_eq[1]".into(),
                value: ParameterValue::Real(-0.3428),
            },
            Parameter {
                name: "n_sections".into(),
                value: ParameterValue::Integer(4),
            },
        ];
        let set = parse_ssv(&ssv_text("A_tuned", &values)).unwrap();
        assert_eq!(set.name, "A_tuned");
        assert_eq!(set.parameters, values);
        assert_eq!(set.parameters[0].name, "k[0]");
        assert_eq!(set.parameters[1].value, ParameterValue::Real(-0.3428));
    }

    #[test]
    fn ssd_with_osp_annotation_and_inline_values() {
        let ssd = format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="{SSD_NAMESPACE}" xmlns:ssc="{SSC_NAMESPACE}"
    xmlns:ssv="{SSV_NAMESPACE}" xmlns:osp="{OSP_NAMESPACE}" version="1.0" name="t">
  <ssd:System name="s">
    <ssd:Elements>
      <ssd:Component name="a" source="resources/A.fmu" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors><ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector></ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="p">
                <ssv:Parameters>
                  <ssv:Parameter name="n"><ssv:Integer value="3"/></ssv:Parameter>
                  <ssv:Parameter name="on"><ssv:Boolean value="true"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="b" source="resources/B.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="26">
    <ssd:Annotations>
      <ssc:Annotation type="com.opensimulationplatform">
        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="0.001"/></osp:Algorithm>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>"#
        );
        let s = parse_ssd(&ssd, Path::new(".")).unwrap();
        assert_eq!(s.components.len(), 2);
        assert_eq!(
            s.components[0].bindings[0].set.parameters[0].value,
            ParameterValue::Integer(3)
        );
        assert_eq!(
            s.components[0].bindings[0].set.parameters[1].value,
            ParameterValue::Boolean(true)
        );
        assert_eq!(s.connections[0].end.to_string(), "b.u");
        assert_eq!(s.experiment.stop_time, Some(26.0));
        assert_eq!(s.experiment.base_step_size, Some(0.001));
    }

    /// One connection a -> b with `inner` inside it.
    fn ssd_with_connection(inner: &str) -> String {
        format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="{SSD_NAMESPACE}" xmlns:ssc="{SSC_NAMESPACE}" version="1.0" name="t">
  <ssd:System name="s">
    <ssd:Elements>
      <ssd:Component name="a" source="resources/A.fmu"/><ssd:Component name="b" source="resources/B.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u">{inner}</ssd:Connection>
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>"#
        )
    }

    #[test]
    fn linear_transformations_are_read_with_their_defaults() {
        let read = |inner: &str| parse_ssd(&ssd_with_connection(inner), Path::new("."));
        let linear = |inner: &str| read(inner).unwrap().connections[0].linear;
        assert_eq!(linear(""), None);
        let degrees = r#"<ssc:LinearTransformation factor="57.29577951308232"/>"#;
        let t = linear(degrees).unwrap();
        assert_eq!((t.factor, t.offset), (57.29577951308232, 0.0));
        assert_eq!(
            t.apply(std::f64::consts::PI),
            57.29577951308232 * std::f64::consts::PI
        );
        let kelvin = r#"<ssc:LinearTransformation offset="273.15"/>"#;
        assert_eq!(linear(kelvin).unwrap().apply(20.0), 293.15);
        for (inner, says) in [
            (
                r#"<ssc:LinearTransformation factor="NaN"/>"#,
                r#"factor="NaN" is not a finite number"#,
            ),
            (
                r#"<ssc:LinearTransformation offset="1e999"/>"#,
                r#"offset="1e999" is not a finite number"#,
            ),
            (
                "<ssc:BooleanMappingTransformation/>",
                "ssc:BooleanMappingTransformation is not supported",
            ),
        ] {
            let e = format!("{:#}", read(inner).unwrap_err());
            assert!(e.contains(says) && e.contains("a.y -> b.u"), "{e}");
        }
    }

    fn ssd_with_components(components: &[&str]) -> String {
        let elements: String = components
            .iter()
            .map(|c| format!(r#"<ssd:Component name="{c}" source="resources/A.fmu"/>"#))
            .collect();
        format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="{SSD_NAMESPACE}" version="1.0" name="t">
  <ssd:System name="s"><ssd:Elements>{elements}</ssd:Elements></ssd:System>
</ssd:SystemStructureDescription>"#
        )
    }

    /// Issue 18, defect 9: duplicate component names used to run on (or fail elsewhere), a
    /// dot in a name gave a misleading --record error.
    #[test]
    fn duplicate_and_dotted_component_names_are_refused() {
        let err = parse_ssd(&ssd_with_components(&["a", "b", "a"]), Path::new(".")).unwrap_err();
        let text = format!("{err:#}");
        assert!(text.contains("two components are named \"a\""), "{text}");
        for bad in ["ctl.v2", "a,b", "a=b", ""] {
            let err = parse_ssd(&ssd_with_components(&[bad]), Path::new(".")).unwrap_err();
            let text = format!("{err:#}");
            assert!(
                text.contains("component") && text.contains("name"),
                "{bad:?}: {text}"
            );
        }
        assert!(parse_ssd(&ssd_with_components(&["a", "b_2"]), Path::new(".")).is_ok());
    }

    #[test]
    fn a_single_fmu_is_named_after_its_file() {
        assert_eq!(single_component_name(Path::new("Gain.fmu")), "Gain");
        assert_eq!(
            single_component_name(Path::new("my.model,v=2.fmu")),
            "my_model_v_2"
        );
        assert_eq!(single_component_name(Path::new(".fmu")), "_fmu");
        assert!(is_single_fmu(Path::new("no/such/X.FMU")));
        assert!(!is_single_fmu(Path::new("no/such/treadmill.ssp")));
    }

    #[test]
    fn resources_outside_the_package_are_rejected() {
        assert!(resolve_resource(Path::new("/x"), "../evil.fmu").is_err());
        assert!(resolve_resource(Path::new("/x"), "file:///etc/evil.fmu").is_err());
        assert_eq!(
            resolve_resource(Path::new("/x"), "resources/A.fmu").unwrap(),
            PathBuf::from("/x/resources/A.fmu")
        );
    }
}
