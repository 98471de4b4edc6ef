//! The system's components opened once per distinct FMU file.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result, anyhow, bail};
use legsim_import::{ModelDescription, ModelVariable};

use crate::ssp::Package;
use legsim_import::component::Fmu;

/// An instance with what the master knows about it.
pub(super) struct Member {
    pub(super) name: String,
    pub(super) fmu: Arc<Fmu>,
}

impl Member {
    pub(super) fn description(&self) -> &ModelDescription {
        &self.fmu.description
    }

    /// The index and declaration of variable `name`; the error names instance and model.
    pub(super) fn variable(&self, name: &str) -> Result<(usize, &ModelVariable)> {
        let d = self.description();
        d.variable_index(name)
            .map(|i| (i, &d.variables[i]))
            .ok_or_else(|| {
                anyhow!(
                    "instance {} ({}) has no variable {name:?}",
                    self.name,
                    d.model_name
                )
            })
    }
}

/// The system's components in SSD order; components of one FMU file share one unpacked
/// [`Fmu`].
pub(super) fn open_members(package: &Package) -> Result<Vec<Member>> {
    let mut cache: HashMap<PathBuf, Arc<Fmu>> = HashMap::new();
    let mut members = Vec::new();
    for component in &package.structure.components {
        let path = package.component_path(component)?;
        let fmu = match cache.get(&path) {
            Some(f) => f.clone(),
            None => {
                let f = Arc::new(
                    Fmu::open(&path).with_context(|| format!("component {}", component.name))?,
                );
                cache.insert(path, f.clone());
                f
            }
        };
        members.push(Member {
            name: component.name.clone(),
            fmu,
        });
    }
    if members.is_empty() {
        bail!("the system has no components");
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
