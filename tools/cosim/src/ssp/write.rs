//! Writing `.ssv` parameter sets and packing `.ssp` archives.

use super::raw::RawSsd;
use super::*;

fn escape(text: &str) -> String {
    quick_xml::escape::escape(text).into_owned()
}

/// The `.ssv` text of a parameter set (`name` is the ParameterSet's name, which
/// `legsim run --parameter-set` and libcosim select by).
pub fn ssv_text(name: &str, parameters: &[Parameter]) -> String {
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<ssv:ParameterSet xmlns:ssv=\"{SSV_NAMESPACE}\" version=\"1.0\" name=\"{}\">",
        escape(name)
    );
    out.push_str("  <ssv:Parameters>\n");
    for p in parameters {
        let value = match &p.value {
            ParameterValue::Real(v) => format!("<ssv:Real value=\"{v:?}\"/>"),
            ParameterValue::Integer(v) => format!("<ssv:Integer value=\"{v}\"/>"),
            ParameterValue::Boolean(v) => format!("<ssv:Boolean value=\"{v}\"/>"),
            ParameterValue::String(v) => format!("<ssv:String value=\"{}\"/>", escape(v)),
        };
        let _ = writeln!(
            out,
            "    <ssv:Parameter name=\"{}\">{value}</ssv:Parameter>",
            escape(&p.name)
        );
    }
    out.push_str("  </ssv:Parameters>\n</ssv:ParameterSet>\n");
    out
}

/// Writes `dir/<name>.ssv` and returns its path.
pub fn write_ssv(dir: &Path, name: &str, parameters: &[Parameter]) -> Result<PathBuf> {
    if name.is_empty() || name.contains(['/', '\\']) || name.starts_with('.') {
        bail!("parameter set name {name:?} cannot be a file name");
    }
    fs::create_dir_all(dir)?;
    let path = dir.join(format!("{name}.ssv"));
    fs::write(&path, ssv_text(name, parameters))
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

/// `(variable name, value)` pairs typed by model `M`'s declaration (an Integer variable gets
/// an `ssv:Integer`, ...); an unknown name or a non-integral Integer value is an error.
pub fn parameters_for<M: legsim_model::Model>(values: &[(String, f64)]) -> Result<Vec<Parameter>> {
    let info = M::info();
    values
        .iter()
        .map(|(name, v)| {
            let var = info
                .variables
                .iter()
                .find(|var| var.name == name)
                .with_context(|| format!("{} has no variable {name:?}", info.model_identifier))?;
            let value = match var.var_type {
                legsim_model::VarType::Real => ParameterValue::Real(*v),
                legsim_model::VarType::Integer if v.fract() == 0.0 => {
                    ParameterValue::Integer(*v as i64)
                }
                legsim_model::VarType::Boolean if *v == 0.0 || *v == 1.0 => {
                    ParameterValue::Boolean(*v == 1.0)
                }
                _ => bail!("{name} = {v} does not fit its type {:?}", var.var_type),
            };
            Ok(Parameter {
                name: name.clone(),
                value,
            })
        })
        .collect()
}

/// A parameter set to pack: `resources/<folder>/<name>.ssv` (`folder` empty: `resources/`
/// itself). A folder holds one element's alternatives beside the set its binding names (see
/// the crate README, "Parameter sets").
#[derive(Debug, Clone, PartialEq)]
pub struct SetFile {
    /// The folder under `resources/`, `/`-separated; empty for `resources/`.
    pub folder: String,
    /// The ParameterSet's name, and the file's stem.
    pub name: String,
    pub parameters: Vec<Parameter>,
}

impl SetFile {
    /// A set in `resources/` itself.
    pub fn new(name: impl Into<String>, parameters: Vec<Parameter>) -> SetFile {
        SetFile {
            folder: String::new(),
            name: name.into(),
            parameters,
        }
    }

    /// The same set in `resources/<folder>/`.
    pub fn in_folder(mut self, folder: impl Into<String>) -> SetFile {
        self.folder = folder.into();
        self
    }

    fn resource(&self) -> String {
        if self.folder.is_empty() {
            format!("resources/{}.ssv", self.name)
        } else {
            format!("resources/{}/{}.ssv", self.folder, self.name)
        }
    }
}

/// Packs an `.ssp` from `ssd_dir` (its SystemStructure.ssd and resources/), the given
/// parameter sets (they replace same-named files the system ships) and the given resource
/// files (the FMUs).
pub fn pack_with_sets(
    ssd_dir: &Path,
    sets: &[SetFile],
    fmu_paths: &[PathBuf],
    out: &Path,
) -> Result<()> {
    let staging = tempfile::tempdir()?;
    let mut files = Vec::new();
    for set in sets {
        let parts = set.folder.split('/');
        if !set.folder.is_empty() && parts.clone().any(|p| p.is_empty() || p == "." || p == "..") {
            bail!(
                "parameter set folder {:?} is not a relative path",
                set.folder
            );
        }
        let path = write_ssv(
            &staging.path().join(&set.folder),
            &set.name,
            &set.parameters,
        )?;
        files.push((set.resource(), path));
    }
    files.extend(fmu_resources(fmu_paths)?);
    pack_files(ssd_dir, files, out)
}

/// Packs an `.ssp` at `out`: `ssd_dir/SystemStructure.ssd` at the root, every file of
/// `ssd_dir/resources/` (its folders included) and the given files (FMUs) under `resources/`.
/// Fails if a component, binding or parameter mapping of the SSD refers to a resource the
/// package would lack.
pub fn pack(ssd_dir: &Path, fmu_paths: &[PathBuf], out: &Path) -> Result<()> {
    pack_files(ssd_dir, fmu_resources(fmu_paths)?, out)
}

/// `resources/<file name>` of each file.
fn fmu_resources(paths: &[PathBuf]) -> Result<Vec<(String, PathBuf)>> {
    paths
        .iter()
        .map(|fmu| {
            let file_name = fmu
                .file_name()
                .with_context(|| format!("{} has no file name", fmu.display()))?;
            Ok((
                format!("resources/{}", file_name.to_string_lossy()),
                fmu.clone(),
            ))
        })
        .collect()
}

/// The SSD, the system's resources, then `extra` (archive name, file), which replace
/// same-named resources.
fn pack_files(ssd_dir: &Path, extra: Vec<(String, PathBuf)>, out: &Path) -> Result<()> {
    let ssd = ssd_dir.join("SystemStructure.ssd");
    let mut entries = vec![(
        "SystemStructure.ssd".to_string(),
        EntrySource::File(ssd.clone()),
    )];
    let resources = ssd_dir.join("resources");
    if resources.is_dir() {
        let mut files = Vec::new();
        resource_files(&resources, "resources", &mut files)?;
        files.sort();
        entries.extend(files.into_iter().map(|(n, p)| (n, EntrySource::File(p))));
    }
    for (name, path) in extra {
        entries.retain(|(n, _)| *n != name);
        entries.push((name, EntrySource::File(path)));
    }
    check_pack_complete(&ssd, &entries)?;
    archive::write_zip(out, &entries)
}

/// Every file under `dir` as (`prefix/relative path`, path), folders walked.
fn resource_files(dir: &Path, prefix: &str, out: &mut Vec<(String, PathBuf)>) -> Result<()> {
    for entry in fs::read_dir(dir).with_context(|| format!("cannot read {}", dir.display()))? {
        let entry = entry?;
        let name = format!("{prefix}/{}", entry.file_name().to_string_lossy());
        let path = entry.path();
        if path.is_dir() {
            resource_files(&path, &name, out)?;
        } else if path.is_file() {
            out.push((name, path));
        }
    }
    Ok(())
}

fn check_pack_complete(ssd: &Path, entries: &[(String, EntrySource)]) -> Result<()> {
    let text = fs::read_to_string(ssd).with_context(|| format!("cannot read {}", ssd.display()))?;
    let raw: RawSsd = quick_xml::de::from_str(&text).with_context(|| ssd.display().to_string())?;
    let has = |uri: &str| {
        let uri = uri.strip_prefix("./").unwrap_or(uri);
        entries.iter().any(|(n, _)| n == uri)
    };
    let components = raw
        .system
        .elements
        .map(|e| e.components)
        .unwrap_or_default();
    let bindings = components
        .iter()
        .flat_map(|c| c.bindings.iter().flat_map(|b| &b.bindings))
        .chain(raw.system.bindings.iter().flat_map(|b| &b.bindings));
    let bindings: Vec<_> = bindings.collect();
    let mappings = bindings
        .iter()
        .filter_map(|b| b.mapping.as_ref()?.source.as_ref());
    for source in components
        .iter()
        .map(|c| &c.source)
        .chain(bindings.iter().filter_map(|b| b.source.as_ref()))
        .chain(mappings)
    {
        if !has(source) {
            bail!(
                "{}: refers to {source}, which is not in the package",
                ssd.display()
            );
        }
    }
    Ok(())
}
