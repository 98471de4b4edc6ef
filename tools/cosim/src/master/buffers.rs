//! Value references and values grouped by FMI type, so that each instance is read and written
//! with one batched call per type. Scalar Real, Integer, Boolean and String variables (of
//! either version) have their own groups (the loop's common case); the other FMI 3.0 types and
//! arrays of every type go in one [`Group`] per type, an array's elements in a row.

use anyhow::{Result, bail};
use legsim_import::Component;
use legsim_import::{CallError, ModelDescription, ModelVariable, ScalarType, Value, Values};

use crate::recorder::Cell;
use legsim_import::component::Instance;

/// Value references and values of one type group, for batched get/set calls.
#[derive(Debug, Default)]
pub(super) struct Buffers {
    pub(super) real_vrs: Vec<u32>,
    pub(super) real: Vec<f64>,
    pub(super) int_vrs: Vec<u32>,
    pub(super) int: Vec<i32>,
    pub(super) bool_vrs: Vec<u32>,
    pub(super) boolean: Vec<i32>,
    pub(super) text_vrs: Vec<u32>,
    /// Reused Strings: a read refills them in place (allocating only for a longer text).
    pub(super) text: Vec<String>,
    /// The other FMI 3.0 types and the arrays, one group per type.
    pub(super) others: Vec<Group>,
}

/// The variables of one FMI 3.0 type that are read or set with [`Component::get_values`]:
/// each value reference's elements start at its entry of `starts` in `values`.
#[derive(Debug)]
pub(super) struct Group {
    pub(super) ty: ScalarType,
    pub(super) vrs: Vec<u32>,
    pub(super) starts: Vec<usize>,
    pub(super) values: Values,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Real,
    Int,
    Bool,
    Text,
    /// An FMI 3.0 variable of another type, or an array: its type's [`Group`].
    Other(ScalarType),
}

/// A value in [`Buffers`]: its type group and index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Slot {
    pub(super) kind: Kind,
    pub(super) index: usize,
}

impl Slot {
    /// The slot `k` values after this one (an array's element `k`, row-major).
    pub(super) fn at(self, k: usize) -> Slot {
        Slot {
            index: self.index + k,
            ..self
        }
    }
}

/// The group of `variable` of `d`: FMI 2.0's types and FMI 3.0's scalar Float64, Int32,
/// Boolean and String in their own; every other FMI 3.0 type, Enumeration included (an
/// `Int64` there), and every array in [`Kind::Other`]. A Clock has no value to move.
pub(crate) fn kind_of(variable: &ModelVariable, d: &ModelDescription) -> Result<Kind> {
    let fmi3 = d.fmi_version.starts_with("3.");
    let ty = variable.scalar_type;
    Ok(match ty {
        ScalarType::Clock => bail!(
            "variable {:?}: a Clock has no value legsim's master moves",
            variable.name
        ),
        _ if fmi3 && !variable.dimensions.is_empty() => Kind::Other(ty),
        ScalarType::Real => Kind::Real,
        ScalarType::Integer => Kind::Int,
        ScalarType::Enumeration if !fmi3 => Kind::Int,
        ScalarType::Boolean => Kind::Bool,
        ScalarType::String => Kind::Text,
        _ if fmi3 => Kind::Other(ty),
        _ => bail!(
            "variable {:?}: {} is not an FMI 2.0 type",
            variable.name,
            ty.element_name("3.0")
        ),
    })
}

/// The number of values `variable` has: 1 for a scalar, its elements for an array.
pub(crate) fn element_count(variable: &ModelVariable, d: &ModelDescription) -> Result<usize> {
    Ok(d.shape(variable)?.iter().product())
}

/// A value of a [`Group`] as a CSV cell: 64-bit integers exactly, a Binary as its bytes.
#[inline]
fn cell(value: Value<'_>) -> Cell<'_> {
    match value {
        Value::Number(v) => Cell::Number(v),
        Value::Int(v) => Cell::Int(v),
        Value::UInt(v) => Cell::UInt(v),
        Value::Text(t) => Cell::Text(t),
        Value::Bytes(b) => Cell::Bytes(b),
    }
}

impl Buffers {
    /// The slot of scalar `vr` of a Real, Int, Bool or Text kind, added if new.
    pub(super) fn slot(&mut self, kind: Kind, vr: u32) -> Slot {
        self.slot_of(kind, vr, 1)
    }

    /// The slot of `vr`'s first value (of `count`, for [`Kind::Other`]), added if new.
    pub(super) fn slot_of(&mut self, kind: Kind, vr: u32, count: usize) -> Slot {
        let (vrs, len) = match kind {
            Kind::Real => (&mut self.real_vrs, self.real.len()),
            Kind::Int => (&mut self.int_vrs, self.int.len()),
            Kind::Bool => (&mut self.bool_vrs, self.boolean.len()),
            Kind::Text => (&mut self.text_vrs, self.text.len()),
            Kind::Other(ty) => return self.other_slot(ty, vr, count),
        };
        if let Some(index) = vrs.iter().position(|&v| v == vr) {
            return Slot { kind, index };
        }
        vrs.push(vr);
        debug_assert_eq!(vrs.len(), len + 1);
        match kind {
            Kind::Real => self.real.push(0.0),
            Kind::Int => self.int.push(0),
            Kind::Bool => self.boolean.push(0),
            Kind::Text => self.text.push(String::new()),
            Kind::Other(_) => unreachable!("returned above"),
        }
        Slot { kind, index: len }
    }

    /// The slot of `vr`'s first element in the group of `ty`, the group and the variable
    /// added if new.
    fn other_slot(&mut self, ty: ScalarType, vr: u32, count: usize) -> Slot {
        let kind = Kind::Other(ty);
        let g = match self.others.iter().position(|g| g.ty == ty) {
            Some(g) => g,
            None => {
                self.others.push(Group {
                    ty,
                    vrs: Vec::new(),
                    starts: Vec::new(),
                    values: Values::new(ty, 0).expect("kind_of gives no Clock a kind"),
                });
                self.others.len() - 1
            }
        };
        let group = &mut self.others[g];
        if let Some(i) = group.vrs.iter().position(|&v| v == vr) {
            return Slot {
                kind,
                index: group.starts[i],
            };
        }
        let index = group.values.len();
        group.vrs.push(vr);
        group.starts.push(index);
        group.values.grow(count);
        Slot { kind, index }
    }

    /// The group of `ty` (one that [`Buffers::slot_of`] made).
    #[inline]
    pub(super) fn group(&self, ty: ScalarType) -> &Group {
        let g = self.others.iter().find(|g| g.ty == ty);
        g.expect("a slot of this kind made its group")
    }

    /// The group of `ty`, to change its values.
    #[inline]
    pub(super) fn group_mut(&mut self, ty: ScalarType) -> &mut Group {
        let g = self.others.iter_mut().find(|g| g.ty == ty);
        g.expect("a slot of this kind made its group")
    }

    /// Every value reference in these buffers, of every group.
    pub(super) fn all_vrs(&self) -> impl Iterator<Item = u32> + '_ {
        let scalars = [
            &self.real_vrs,
            &self.int_vrs,
            &self.bool_vrs,
            &self.text_vrs,
        ];
        let others = self.others.iter().map(|g| &g.vrs);
        scalars.into_iter().chain(others).flatten().copied()
    }

    /// The value in `slot` as a CSV cell (a Boolean as 0 or 1).
    // The loop's hot calls (here, in stages.rs and recording.rs) are marked inline: split
    // over modules they were no longer inlined into the coupling (4 % more instructions per
    // step of the trivial loop under callgrind).
    #[inline]
    pub(super) fn value(&self, slot: Slot) -> Cell<'_> {
        Cell::Number(match slot.kind {
            Kind::Real => self.real[slot.index],
            Kind::Int => f64::from(self.int[slot.index]),
            Kind::Bool => f64::from(i32::from(self.boolean[slot.index] != 0)),
            Kind::Text => return Cell::Text(&self.text[slot.index]),
            Kind::Other(ty) => return cell(self.group(ty).values.get(slot.index)),
        })
    }

    /// Gets every value from `instance`: one call per type group that has any.
    #[inline]
    pub(super) fn read(&mut self, instance: &mut Instance) -> Result<(), CallError> {
        if !self.real_vrs.is_empty() {
            instance.get_real(&self.real_vrs, &mut self.real)?;
        }
        if !self.int_vrs.is_empty() {
            instance.get_integer(&self.int_vrs, &mut self.int)?;
        }
        if !self.bool_vrs.is_empty() {
            instance.get_boolean(&self.bool_vrs, &mut self.boolean)?;
        }
        if !self.text_vrs.is_empty() {
            instance.get_string(&self.text_vrs, &mut self.text)?;
        }
        for g in &mut self.others {
            instance.get_values(&g.vrs, &mut g.values)?;
        }
        Ok(())
    }

    /// Sets every value in `instance`: one call per type group that has any.
    #[inline]
    pub(super) fn write(&self, instance: &mut Instance) -> Result<(), CallError> {
        if !self.real_vrs.is_empty() {
            instance.set_real(&self.real_vrs, &self.real)?;
        }
        if !self.int_vrs.is_empty() {
            instance.set_integer(&self.int_vrs, &self.int)?;
        }
        if !self.bool_vrs.is_empty() {
            instance.set_boolean(&self.bool_vrs, &self.boolean)?;
        }
        if !self.text_vrs.is_empty() {
            instance.set_string(&self.text_vrs, &self.text)?;
        }
        for g in &self.others {
            instance.set_values(&g.vrs, &g.values)?;
        }
        Ok(())
    }
}
