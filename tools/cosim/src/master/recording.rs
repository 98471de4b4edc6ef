//! The recorded columns: which instance buffer or coupling-stage read holds each value at a
//! communication point. An FMI 3.0 array has a column per element, `instance.name[i]` or
//! `instance.name[i,j,...]`: indices from 1, the last one fastest (row-major, the order of
//! FMI 3.0's serialisation and of its get calls).

use anyhow::{Context, Result, anyhow, bail};
use legsim_import::ModelVariable;
use legsim_import::{CallError, ScalarType};
use legsim_model::Causality;

use super::buffers::{Buffers, Kind, Slot, element_count, kind_of};
use super::members::{Member, member_index};
use super::stages::{Link, Stage, unit_conversion};
use crate::recorder::Cell;
use crate::ssp::LinearTransformation;
use legsim_import::component::Instance;

/// Where a recorded column's value is after the coupling at `t`.
#[derive(Debug, Clone, Copy)]
enum Source {
    /// Read by the recording: instance, slot in its buffers.
    Own(usize, Slot),
    /// Read by a coupling stage and unchanged since: stage, instance, slot in its reads.
    Stage(usize, usize, Slot),
}

/// The recorded columns, resolved to per-instance read buffers.
pub(super) struct Recording {
    pub(super) columns: Vec<String>,
    buffers: Vec<Buffers>,
    sources: Vec<Source>,
    /// Per column, the conversion of a substitute's value into the unit of the FMU it replaces
    /// (the column is the system's variable, in the system's unit).
    units: Vec<Option<LinearTransformation>>,
}

fn default_columns(members: &[Member]) -> Vec<String> {
    members
        .iter()
        .flat_map(|m| {
            m.description()
                .variables
                .iter()
                .filter(|v| v.causality == Causality::Output && v.scalar_type != ScalarType::Clock)
                .map(move |v| format!("{}.{}", m.name, m.system_name(&v.name)))
        })
        .collect()
}

/// The stage read of output `vr` (of `kind`) of `instance` that still holds its value after
/// the coupling: a link's source read whose directly depended-on inputs are not set by that
/// stage or any later one.
fn stage_source(
    instance: usize,
    kind: Kind,
    vr: u32,
    reuse: &Reuse,
    members: &[Member],
) -> Option<Source> {
    let d = members[instance].description();
    reuse
        .links
        .iter()
        .zip(reuse.stages_of)
        .filter(|(l, _)| {
            l.from == instance
                && d.variables[l.output].value_reference == vr
                && kind_of(&d.variables[l.output], d).ok() == Some(kind)
        })
        .find_map(|(l, &s)| {
            let deps: Vec<u32> = d
                .direct_input_dependencies(l.output)
                .iter()
                .map(|&i| d.variables[i].value_reference)
                .collect();
            let set_later = reuse.stages[s..].iter().any(|stage| {
                let w = &stage.writes[instance];
                w.all_vrs().any(|v| deps.contains(&v))
            });
            let reads = &reuse.stages[s].reads[instance];
            let index = match kind {
                Kind::Real => reads.real_vrs.iter().position(|&v| v == vr),
                Kind::Int => reads.int_vrs.iter().position(|&v| v == vr),
                Kind::Bool => reads.bool_vrs.iter().position(|&v| v == vr),
                Kind::Text => reads.text_vrs.iter().position(|&v| v == vr),
                // Read by the recording itself (a stage's group holds other elements too).
                Kind::Other(_) => None,
            }?;
            (!set_later).then_some(Source::Stage(s, instance, Slot { kind, index }))
        })
}

/// What [`stage_source`] needs of the coupling.
pub(super) struct Reuse<'a> {
    pub(super) links: &'a [Link],
    pub(super) stages_of: &'a [usize],
    pub(super) stages: &'a [Stage],
}

/// The recording of `record` (`None`: every output of every component); a substitute's
/// values converted into the units of the FMU it replaces unless `keep_units`.
pub(super) fn build_recording(
    members: &[Member],
    record: Option<&[String]>,
    reuse: &Reuse,
    keep_units: bool,
) -> Result<Recording> {
    let requested = match record {
        Some(r) => r.to_vec(),
        None => default_columns(members),
    };
    let mut buffers: Vec<Buffers> = members.iter().map(|_| Buffers::default()).collect();
    let mut sources = Vec::new();
    let mut units = Vec::new();
    let mut columns = Vec::with_capacity(requested.len());
    for column in &requested {
        let (m, variable) = record_target(members, column)?;
        let context = || format!("--record {column:?}");
        // The header is always INSTANCE.VARIABLE (the contract's), also for a bare name.
        let name = format!("{}.{variable}", members[m].name);
        let d = members[m].description();
        if let Some((var, offset)) = array_element(&members[m], variable).with_context(context)? {
            let first = buffers[m].slot_of(
                kind_of(var, d)?,
                var.value_reference,
                element_count(var, d)?,
            );
            columns.push(name);
            sources.push(Source::Own(m, first.at(offset)));
            units.push(None);
            continue;
        }
        let (_, var) = members[m].variable(variable).with_context(context)?;
        let kind = kind_of(var, d).with_context(context)?;
        if let Kind::Other(_) = kind {
            let first = buffers[m].slot_of(kind, var.value_reference, element_count(var, d)?);
            let array = !var.dimensions.is_empty();
            for (k, label) in element_names(&name, &d.shape(var)?, array) {
                columns.push(label);
                sources.push(Source::Own(m, first.at(k)));
                units.push(None);
            }
            continue;
        }
        columns.push(name);
        let source = stage_source(m, kind, var.value_reference, reuse, members)
            .unwrap_or_else(|| Source::Own(m, buffers[m].slot(kind, var.value_reference)));
        sources.push(source);
        let unit = match (kind, members[m].replaced_variable(variable), keep_units) {
            (Kind::Real, Some(replaced), false) => {
                unit_conversion((var, members[m].description()), replaced)
                    .with_context(|| format!("--record {column:?}"))?
            }
            _ => None,
        };
        units.push(unit);
    }
    Ok(Recording {
        columns,
        buffers,
        sources,
        units,
    })
}

/// The columns of a variable of `shape`, with each one's element offset: `name` alone for a
/// scalar (`array` false), else `name[i,j,...]` for every element, indices from 1, the last
/// fastest (row-major). A zero-size array has none.
fn element_names(name: &str, shape: &[usize], array: bool) -> Vec<(usize, String)> {
    if !array {
        return vec![(0, name.to_owned())];
    }
    let count: usize = shape.iter().product();
    (0..count)
        .map(|k| {
            let mut rest = k;
            let mut index = vec![0; shape.len()];
            for (i, &n) in shape.iter().enumerate().rev() {
                index[i] = rest % n + 1;
                rest /= n;
            }
            let index: Vec<String> = index.iter().map(usize::to_string).collect();
            (k, format!("{name}[{}]", index.join(",")))
        })
        .collect()
}

/// `name[i,j,...]` of an FMI 3.0 array `name` of `member` (when no variable has that whole
/// name, as an FMI 2.0 `x[1]` may): the array and the element's offset, row-major, indices
/// from 1. `None` when `name` is no element name; an error for an index out of the shape.
fn array_element<'m>(member: &'m Member, name: &str) -> Result<Option<(&'m ModelVariable, usize)>> {
    let d = member.description();
    if d.variable_index(member.fmu_name(name)).is_some() {
        return Ok(None);
    }
    let Some((base, rest)) = name.strip_suffix(']').and_then(|n| n.split_once('[')) else {
        return Ok(None);
    };
    let Ok((_, var)) = member.variable(base) else {
        return Ok(None);
    };
    if var.dimensions.is_empty() {
        return Ok(None); // a scalar: the whole name is unknown, said as such
    }
    let shape = d.shape(var)?;
    let index: Vec<usize> = rest
        .split(',')
        .map(|i| {
            i.trim()
                .parse()
                .map_err(|_| anyhow!("{i:?} is not an index"))
        })
        .collect::<Result<_>>()?;
    let inside = index.len() == shape.len()
        && index
            .iter()
            .zip(&shape)
            .all(|(&i, &n)| (1..=n).contains(&i));
    if !inside {
        bail!("{base} is an array of {shape:?}: indices from 1, one per dimension");
    }
    let offset = index
        .iter()
        .zip(&shape)
        .fold(0, |o, (&i, &n)| o * n + (i - 1));
    Ok(Some((var, offset)))
}

/// The instance and variable of a `--record` column: `INSTANCE.VARIABLE`, or in a system of
/// one component (one FMU run alone) also the bare variable name.
fn record_target<'c>(members: &[Member], column: &'c str) -> Result<(usize, &'c str)> {
    if let [only] = members {
        let bare = column
            .strip_prefix(only.name.as_str())
            .and_then(|rest| rest.strip_prefix('.'));
        return Ok((0, bare.unwrap_or(column)));
    }
    let (instance, variable) = column
        .split_once('.')
        .ok_or_else(|| anyhow!("--record {column:?}: expected INSTANCE.VARIABLE"))?;
    let m = member_index(members, instance).with_context(|| format!("--record {column:?}"))?;
    Ok((m, variable))
}

impl Recording {
    /// Gets the recorded values that no stage read holds.
    #[inline]
    pub(super) fn read(&mut self, instances: &mut [Instance]) -> Result<(), CallError> {
        for (buffers, instance) in self.buffers.iter_mut().zip(instances.iter_mut()) {
            buffers.read(instance)?;
        }
        Ok(())
    }

    /// The row's cells in column order.
    #[inline]
    pub(super) fn values<'a>(&'a self, stages: &'a [Stage]) -> impl Iterator<Item = Cell<'a>> + 'a {
        let cells = self.sources.iter().map(move |&source| match source {
            Source::Own(m, slot) => self.buffers[m].value(slot),
            Source::Stage(s, m, slot) => stages[s].reads[m].value(slot),
        });
        cells
            .zip(&self.units)
            .map(|(cell, unit)| match (cell, unit) {
                (Cell::Number(v), Some(linear)) => Cell::Number(linear.apply(v)),
                (cell, _) => cell,
            })
    }
}

#[cfg(test)]
mod tests {
    use super::element_names;

    #[test]
    fn array_columns_are_row_major_from_one() {
        let names: Vec<String> = element_names("s.A", &[2, 3], true)
            .into_iter()
            .map(|(_, n)| n)
            .collect();
        assert_eq!(
            names,
            [
                "s.A[1,1]", "s.A[1,2]", "s.A[1,3]", "s.A[2,1]", "s.A[2,2]", "s.A[2,3]"
            ]
        );
        assert_eq!(
            element_names("s.y", &[3], true)[2],
            (2, "s.y[3]".to_owned())
        );
        assert_eq!(element_names("s.x", &[], false), [(0, "s.x".to_owned())]);
        assert!(element_names("s.z", &[0, 4], true).is_empty());
    }
}
