//! The system's components opened once per distinct FMU file.

use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result, anyhow, bail};
use legsim_import::{ModelDescription, ModelVariable};

use crate::master::Substitute;
use crate::ssp::Package;
use legsim_import::component::Fmu;

/// An instance with what the master knows about it.
pub(super) struct Member {
    pub(super) name: String,
    pub(super) fmu: Arc<Fmu>,
    /// In a substitute's place ([`crate::master::Substitute`]): the system's names of its
    /// variables -> the FMU's, and the replaced FMU (whose units the system's values are in).
    pub(super) substitute: Option<Substituted>,
}

/// A member that is another FMU than the system names.
pub(super) struct Substituted {
    pub(super) names: BTreeMap<String, String>,
    pub(super) optional: Vec<String>,
    pub(super) replaced: Arc<Fmu>,
}

impl Member {
    pub(super) fn description(&self) -> &ModelDescription {
        &self.fmu.description
    }

    /// The FMU's name of the system's variable `name` (the same but for a substitute's mapped
    /// ones).
    pub(super) fn fmu_name<'a>(&'a self, name: &'a str) -> &'a str {
        self.substitute
            .as_ref()
            .and_then(|s| s.names.get(name))
            .map_or(name, String::as_str)
    }

    /// The system's name of the FMU's variable `name` (a substitute's mapping reversed).
    pub(super) fn system_name<'a>(&'a self, name: &'a str) -> &'a str {
        self.substitute
            .as_ref()
            .and_then(|s| s.names.iter().find(|(_, fmu)| *fmu == name))
            .map_or(name, |(system, _)| system.as_str())
    }

    /// Whether the system's variable `name` may be missing from a substitute, its connections
    /// then left out.
    pub(super) fn is_optional(&self, name: &str) -> bool {
        self.substitute
            .as_ref()
            .is_some_and(|s| s.optional.iter().any(|o| o == name))
    }

    /// The replaced FMU's declaration of the system's variable `name`, for a substitute.
    pub(super) fn replaced_variable(
        &self,
        name: &str,
    ) -> Option<(&ModelVariable, &ModelDescription)> {
        let replaced = &self.substitute.as_ref()?.replaced.description;
        let index = replaced.variable_index(name)?;
        Some((&replaced.variables[index], replaced))
    }

    /// The index and declaration of the system's variable `name`; the error names instance and
    /// model (and the FMU's name of it, for a substitute's mapped one).
    pub(super) fn variable(&self, name: &str) -> Result<(usize, &ModelVariable)> {
        let d = self.description();
        let fmu_name = self.fmu_name(name);
        d.variable_index(fmu_name)
            .map(|i| (i, &d.variables[i]))
            .ok_or_else(|| {
                let shown = if fmu_name == name {
                    format!("{name:?}")
                } else {
                    format!("{fmu_name:?} (the system's {name:?})")
                };
                anyhow!(
                    "instance {} ({}) has no variable {shown}",
                    self.name,
                    d.model_name
                )
            })
    }
}

/// The system's components in SSD order; components of one FMU file share one unpacked
/// [`Fmu`]; `substitute`'s component is its FMU instead.
pub(super) fn open_members(
    package: &Package,
    substitute: Option<&Substitute>,
) -> Result<Vec<Member>> {
    let mut cache: HashMap<PathBuf, Arc<Fmu>> = HashMap::new();
    let mut open = |path: PathBuf, name: &str| -> Result<Arc<Fmu>> {
        if let Some(f) = cache.get(&path) {
            return Ok(f.clone());
        }
        let f = Arc::new(Fmu::open(&path).with_context(|| format!("component {name}"))?);
        cache.insert(path, f.clone());
        Ok(f)
    };
    let mut members = Vec::new();
    for component in &package.structure.components {
        let path = package.component_path(component)?;
        let fmu = open(path, &component.name)?;
        let member = match substitute.filter(|s| s.component == component.name) {
            None => Member {
                name: component.name.clone(),
                fmu,
                substitute: None,
            },
            Some(s) => Member {
                name: component.name.clone(),
                fmu: open(s.fmu.clone(), &component.name)
                    .with_context(|| format!("the FMU in its place, {}", s.fmu.display()))?,
                substitute: Some(Substituted {
                    names: s.names.clone(),
                    optional: s.optional.clone(),
                    replaced: fmu,
                }),
            },
        };
        members.push(member);
    }
    if members.is_empty() {
        bail!("the system has no components");
    }
    if let Some(s) = substitute
        && !members.iter().any(|m| m.name == s.component)
    {
        bail!(
            "the system has no component {:?} to put {} in the place of",
            s.component,
            s.fmu.display()
        );
    }
    Ok(members)
}

/// The index of the component named `name`.
pub(super) fn member_index(members: &[Member], name: &str) -> Result<usize> {
    members
        .iter()
        .position(|m| m.name == name)
        .ok_or_else(|| anyhow!("no component named {name:?}"))
}
