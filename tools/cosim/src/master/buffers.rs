//! Value references and values grouped by FMI type, so that each instance is read and written
//! with one batched call per type.

use anyhow::Result;
use legsim_import::Component;
use legsim_import::{CallError, ModelVariable, ScalarType};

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
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
    Real,
    Int,
    Bool,
    Text,
}

/// A value in [`Buffers`]: its type group and index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Slot {
    pub(super) kind: Kind,
    pub(super) index: usize,
}

pub(super) fn kind_of(variable: &ModelVariable) -> Result<Kind> {
    Ok(match variable.scalar_type {
        ScalarType::Real => Kind::Real,
        ScalarType::Integer | ScalarType::Enumeration => Kind::Int,
        ScalarType::Boolean => Kind::Bool,
        ScalarType::String => Kind::Text,
    })
}

impl Buffers {
    /// The slot of `vr`, added if new.
    pub(super) fn slot(&mut self, kind: Kind, vr: u32) -> Slot {
        let (vrs, len) = match kind {
            Kind::Real => (&mut self.real_vrs, self.real.len()),
            Kind::Int => (&mut self.int_vrs, self.int.len()),
            Kind::Bool => (&mut self.bool_vrs, self.boolean.len()),
            Kind::Text => (&mut self.text_vrs, self.text.len()),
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
        }
        Slot { kind, index: len }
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
        Ok(())
    }
}
