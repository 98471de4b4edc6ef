//! Connections resolved to instances and variables, and grouped into the coupling stages that
//! run at every communication point.

use anyhow::{Context, Result, bail};
use legsim_import::{CallError, ModelDescription, ModelVariable};
use legsim_model::Causality;

use super::Coupling;
use super::buffers::{Buffers, Kind, Slot, element_count, kind_of};
use super::members::{Member, member_index};
use crate::ssp::{LinearTransformation, SystemStructure};
use legsim_import::component::Instance;

/// One resolved connection: from a slot of the stage's reads of one instance to a slot of the
/// stage's writes of another.
#[derive(Debug, Clone, Copy)]
pub(super) struct Copy {
    pub(super) from: usize,
    pub(super) from_slot: Slot,
    pub(super) to: usize,
    pub(super) to_slot: Slot,
    /// The connection's transformation (Real copies only).
    pub(super) linear: Option<LinearTransformation>,
    /// The values it copies: 1, or an array's elements ([`Kind::Other`] only).
    pub(super) count: usize,
}

/// A set of connections executed together.
#[derive(Debug)]
pub(super) struct Stage {
    pub(super) reads: Vec<Buffers>,
    pub(super) writes: Vec<Buffers>,
    pub(super) copies: Vec<Copy>,
}

impl Stage {
    fn new(instances: usize) -> Stage {
        Stage {
            reads: (0..instances).map(|_| Buffers::default()).collect(),
            writes: (0..instances).map(|_| Buffers::default()).collect(),
            copies: Vec::new(),
        }
    }

    /// Gets the sources, copies, sets the targets: all reads come before the first set.
    #[inline]
    fn execute(&mut self, instances: &mut [Instance]) -> Result<(), CallError> {
        self.read_and_copy(instances)?;
        for (buffers, instance) in self.writes.iter().zip(instances.iter_mut()) {
            buffers.write(instance)?;
        }
        Ok(())
    }

    /// Gets the sources and copies them into the targets' buffers, setting nothing.
    #[inline]
    fn read_and_copy(&mut self, instances: &mut [Instance]) -> Result<(), CallError> {
        for (buffers, instance) in self.reads.iter_mut().zip(instances.iter_mut()) {
            buffers.read(instance)?;
        }
        for c in &self.copies {
            let src = &self.reads[c.from];
            let dst = &mut self.writes[c.to];
            match c.to_slot.kind {
                Kind::Real => {
                    let x = src.real[c.from_slot.index];
                    // Untransformed values are copied as they are (bits, NaN payloads, -0.0).
                    dst.real[c.to_slot.index] = c.linear.map_or(x, |l| l.apply(x));
                }
                Kind::Int => dst.int[c.to_slot.index] = src.int[c.from_slot.index],
                Kind::Bool => dst.boolean[c.to_slot.index] = src.boolean[c.from_slot.index],
                // In place: allocates only when a longer text than before arrives.
                Kind::Text => dst.text[c.to_slot.index].clone_from(&src.text[c.from_slot.index]),
                Kind::Other(ty) => {
                    let from = &src.group(ty).values;
                    let to = &mut dst.group_mut(ty).values;
                    // One kind on both sides (resolve_links), so one variant: always copied.
                    to.copy_from(c.to_slot.index, from, c.from_slot.index, c.count);
                }
            }
        }
        Ok(())
    }
}

/// A connection resolved to instance and variable indices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Link {
    pub(super) from: usize,
    pub(super) output: usize,
    pub(super) to: usize,
    pub(super) input: usize,
    pub(super) linear: Option<LinearTransformation>,
}

/// The element-to-element connections of `system`, checked: output to input, same type, one
/// connection per input, a transformation on Real connectors only. A Real connection between
/// different units of one quantity converts its value (`convert_units`, [`unit_conversion`])
/// unless it has its own transformation. Connections from system parameters are left to the
/// assignments.
pub(super) fn resolve_links(
    system: &SystemStructure,
    members: &[Member],
    convert_units: bool,
    notes: &mut Vec<String>,
) -> Result<Vec<Link>> {
    let mut links = Vec::new();
    for c in &system.connections {
        let context = || format!("connection {} -> {}", c.start, c.end);
        let (Some(start), Some(end)) = (&c.start.element, &c.end.element) else {
            let is_parameter = c.start.element.is_none()
                && system.system_connectors.iter().any(|s| {
                    s.name == c.start.connector && s.kind == crate::ssp::ConnectorKind::Parameter
                });
            if is_parameter && c.linear.is_some() {
                bail!(
                    "{}: a transformation on a connection from a system parameter is not \
                     supported (give the parameter's value in the component's unit)",
                    context()
                );
            }
            if is_parameter {
                continue; // routed as a parameter before initialization
            }
            bail!(
                "{}: connections to system connectors are supported only from parameters",
                context()
            );
        };
        let from = member_index(members, start).with_context(context)?;
        let to = member_index(members, end).with_context(context)?;
        // A substitute without one of its optional variables: the connection is left out.
        let lacks = |m: &Member, name: &str| m.is_optional(name) && m.variable(name).is_err();
        if lacks(&members[from], &c.start.connector) || lacks(&members[to], &c.end.connector) {
            notes.push(format!(
                "{}: left out (the FMU in the component's place has no such optional variable)",
                context()
            ));
            continue;
        }
        let (output, out_var) = members[from]
            .variable(&c.start.connector)
            .with_context(context)?;
        let (input, in_var) = members[to]
            .variable(&c.end.connector)
            .with_context(context)?;
        if out_var.causality != Causality::Output {
            bail!("{}: {} is not an output", context(), c.start);
        }
        if in_var.causality != Causality::Input {
            bail!("{}: {} is not an input", context(), c.end);
        }
        let (from_d, to_d) = (members[from].description(), members[to].description());
        let out_kind = kind_of(out_var, from_d).with_context(context)?;
        if out_kind != kind_of(in_var, to_d).with_context(context)? {
            bail!(
                "{}: the types differ ({} is {}, {} is {}); a connection joins variables of one type",
                context(),
                c.start,
                type_name(out_var, from_d),
                c.end,
                type_name(in_var, to_d)
            );
        }
        let (out_shape, in_shape) = (from_d.shape(out_var)?, to_d.shape(in_var)?);
        if out_shape != in_shape {
            bail!(
                "{}: the array sizes differ ({} is {out_shape:?}, {} is {in_shape:?})",
                context(),
                c.start,
                c.end
            );
        }
        if links.iter().any(|l: &Link| l.to == to && l.input == input) {
            bail!("{}: {} already has a connection", context(), c.end);
        }
        if c.linear.is_some() && out_kind != Kind::Real {
            bail!(
                "{}: ssc:LinearTransformation needs Real connectors; {} is {:?}",
                context(),
                c.start,
                out_var.scalar_type
            );
        }
        let converted = match (c.linear, convert_units) {
            (None, true) if out_kind == Kind::Real => unit_conversion(
                (out_var, members[from].description()),
                (in_var, members[to].description()),
            )
            .with_context(context)?,
            _ => None,
        };

        links.push(Link {
            from,
            output,
            to,
            input,
            linear: c.linear.or(converted),
        });
    }
    Ok(links)
}

/// A variable's type for a message: its element name in its FMU's FMI version (`Float32`,
/// `Integer`, ...), the version when it is an Enumeration (FMI 2.0 moves Integers, FMI 3.0
/// Int64s), and the sizes of an array.
fn type_name(variable: &ModelVariable, d: &ModelDescription) -> String {
    let mut name = variable.scalar_type.element_name(&d.fmi_version).to_owned();
    if variable.scalar_type == legsim_import::ScalarType::Enumeration {
        name = format!("an FMI {} {name}", d.fmi_version);
    }
    match d.shape(variable) {
        Ok(shape) if !variable.dimensions.is_empty() => format!("{name} array {shape:?}"),
        _ => name,
    }
}

/// The conversion of a value in `from`'s unit into `to`'s, from the units' `<BaseUnit>`s in
/// their FMUs' descriptions: `None` when the units are the same, or one is undeclared or has no
/// base unit (nothing known to convert); an error when they measure different quantities.
/// In the base units `v_si = f v + o`, so `v_to = (f_from v + o_from - o_to) / f_to`.
pub(super) fn unit_conversion(
    (out_var, out_description): (&ModelVariable, &ModelDescription),
    (in_var, in_description): (&ModelVariable, &ModelDescription),
) -> Result<Option<LinearTransformation>> {
    let (Some(from), Some(to)) = (&out_var.unit, &in_var.unit) else {
        return Ok(None);
    };
    if from == to {
        return Ok(None);
    }
    let base = |d: &ModelDescription, unit: &str| {
        let units = &d.declared.unit_definitions;
        units.iter().find(|u| u.name == unit).and_then(|u| u.base)
    };
    let (Some(a), Some(b)) = (base(out_description, from), base(in_description, to)) else {
        return Ok(None);
    };
    if a.exponents != b.exponents {
        bail!(
            "{} is in {from} ({}) and {} in {to} ({}): they measure different quantities \
             (connect matching variables, or give the connection an ssc:LinearTransformation and \
             run with --no-unit-conversion)",
            out_var.name,
            a.quantity(),
            in_var.name,
            b.quantity()
        );
    }
    let linear = LinearTransformation {
        factor: a.factor / b.factor,
        offset: (a.offset - b.offset) / b.factor,
    };
    Ok((linear.factor != 1.0 || linear.offset != 0.0).then_some(linear))
}

/// The links between different units and the transformation their values go through (the
/// conversion, or the connection's own `ssc:LinearTransformation`), as
/// `from.output -> to.input [unit] -> [unit]: x factor + offset`.
pub(super) fn conversions(links: &[Link], members: &[Member]) -> Vec<String> {
    links
        .iter()
        .filter_map(|l| {
            let linear = l.linear?;
            let out_var = &members[l.from].description().variables[l.output];
            let in_var = &members[l.to].description().variables[l.input];
            let (from, to) = (out_var.unit.as_deref()?, in_var.unit.as_deref()?);
            (from != to).then(|| {
                format!(
                    "{} [{from}] -> [{to}]: x {} + {}",
                    link_name(l, members),
                    linear.factor,
                    linear.offset
                )
            })
        })
        .collect()
}

/// The stage of each link: 0 for Jacobi; for Gauss-Seidel one more than the latest link that
/// feeds an input its source output depends on directly.
pub(super) fn link_stages(
    links: &[Link],
    members: &[Member],
    coupling: Coupling,
) -> Result<Vec<usize>> {
    if coupling == Coupling::Jacobi {
        return Ok(vec![0; links.len()]);
    }
    let feeds: Vec<Vec<usize>> = links
        .iter()
        .map(|l| {
            let deps = members[l.from]
                .description()
                .direct_input_dependencies(l.output);
            links
                .iter()
                .enumerate()
                .filter(|(_, m)| m.to == l.from && deps.contains(&m.input))
                .map(|(j, _)| j)
                .collect()
        })
        .collect();
    let mut stage = vec![None; links.len()];
    for i in 0..links.len() {
        stage_of(i, &feeds, &mut stage, &mut Vec::new(), links, members)?;
    }
    Ok(stage.into_iter().map(|s| s.unwrap_or(0)).collect())
}

/// `from.output -> to.input`, for messages.
pub(super) fn link_name(link: &Link, members: &[Member]) -> String {
    let from = &members[link.from];
    let to = &members[link.to];
    format!(
        "{}.{} -> {}.{}",
        from.name,
        from.description().variables[link.output].name,
        to.name,
        to.description().variables[link.input].name
    )
}

fn stage_of(
    i: usize,
    feeds: &[Vec<usize>],
    stage: &mut [Option<usize>],
    path: &mut Vec<usize>,
    links: &[Link],
    members: &[Member],
) -> Result<usize> {
    if let Some(s) = stage[i] {
        return Ok(s);
    }
    if let Some(start) = path.iter().position(|&p| p == i) {
        let cycle: Vec<String> = path[start..]
            .iter()
            .map(|&j| link_name(&links[j], members))
            .collect();
        bail!(
            "algebraic loop (direct feedthrough around a cycle): {}",
            cycle.join(", ")
        );
    }
    path.push(i);
    let mut s = 0;
    for &j in &feeds[i] {
        s = s.max(stage_of(j, feeds, stage, path, links, members)? + 1);
    }
    path.pop();
    stage[i] = Some(s);
    Ok(s)
}

/// The stages with their buffers and copies; `stages_of` is [`link_stages`]'s answer.
pub(super) fn build_stages(
    links: &[Link],
    stages_of: &[usize],
    members: &[Member],
) -> Result<Vec<Stage>> {
    let count = stages_of.iter().copied().max().map_or(0, |m| m + 1);
    let mut stages: Vec<Stage> = (0..count).map(|_| Stage::new(members.len())).collect();
    for (link, &s) in links.iter().zip(stages_of) {
        let out_var = &members[link.from].description().variables[link.output];
        let in_var = &members[link.to].description().variables[link.input];
        let (from_d, to_d) = (
            members[link.from].description(),
            members[link.to].description(),
        );
        let count = element_count(out_var, from_d)?;
        let stage = &mut stages[s];
        let from_slot = stage.reads[link.from].slot_of(
            kind_of(out_var, from_d)?,
            out_var.value_reference,
            count,
        );
        let to_slot =
            stage.writes[link.to].slot_of(kind_of(in_var, to_d)?, in_var.value_reference, count);
        stage.copies.push(Copy {
            from: link.from,
            from_slot,
            to: link.to,
            to_slot,
            linear: link.linear,
            count,
        });
    }
    Ok(stages)
}

/// Runs every coupling stage, in order.
#[inline]
pub(super) fn couple(stages: &mut [Stage], instances: &mut [Instance]) -> Result<(), CallError> {
    for stage in stages {
        stage.execute(instances)?;
    }
    Ok(())
}

/// [`couple`] without the sets, for the last row of a run an FMU ended: after its
/// `fmi2Discard` the standard allows gets on it, not sets (FMI 2.0, 4.3.2's state machine).
pub(super) fn read_outputs(
    stages: &mut [Stage],
    instances: &mut [Instance],
) -> Result<(), CallError> {
    for stage in stages {
        stage.read_and_copy(instances)?;
    }
    Ok(())
}
