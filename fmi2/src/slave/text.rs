//! String variables: `fmi2GetString` and `fmi2SetString` on the model's text getters and
//! setters ([`crate::model::TextAccess`]). Safe code; the C pointers are read in `values.rs`.

use super::*;

impl<M: Model> Instance<M> {
    /// Copies the texts of `vrs` into [`Instance::texts`] (each NUL-terminated) and stores a
    /// pointer to each in `out`; the pointers stay valid until the next call.
    pub(super) fn get_texts(
        &mut self,
        func: &str,
        vrs: &[fmi2ValueReference],
        out: &mut [fmi2String],
    ) -> fmi2Status {
        if vrs.is_empty() {
            return fmi2OK;
        }
        let status = self.refresh(func);
        if status > fmi2Warning {
            return status;
        }
        self.texts.clear();
        for &vr in vrs {
            let Some(get) = self.text_getter(func, vr) else {
                return fmi2Error;
            };
            let text = get(&self.model);
            if text.contains('\0') {
                self.log_error(format_args!(
                    "{func}: the text of vr {vr} contains a NUL byte, which C cannot pass"
                ));
                return fmi2Error;
            }
            self.texts.extend_from_slice(text.as_bytes());
            self.texts.push(0);
        }
        // Only now are the texts in place (the buffer may have moved while it grew).
        let mut rest = self.texts.as_slice();
        for slot in out.iter_mut() {
            *slot = rest.as_ptr().cast();
            let end = rest.iter().position(|&b| b == 0).unwrap_or(rest.len());
            rest = rest.get(end + 1..).unwrap_or_default();
        }
        status
    }

    /// The text getter of `vr`, or `None` after logging why it cannot be read now.
    fn text_getter(&self, func: &str, vr: fmi2ValueReference) -> Option<fn(&M) -> &str> {
        let Some(var) = Self::info().variable(vr) else {
            self.log_error(format_args!("{func}: unknown value reference {vr}"));
            return None;
        };
        let Some(text) = var
            .text
            .as_ref()
            .filter(|_| var.var_type == VarType::String)
        else {
            self.log_error(format_args!(
                "{func}: `{}` (vr {vr}) is of type {:?}",
                var.name, var.var_type
            ));
            return None;
        };
        if !self.readable_now(var) {
            self.log_error(format_args!(
                "{func}: `{}` (vr {vr}) has no value before fmi2EnterInitializationMode",
                var.name
            ));
            return None;
        }
        Some(text.get)
    }

    /// Atomic like [`Instance::set_values`]: `value(i)` is the i-th text, or why the C value
    /// is unusable (null, not UTF-8); any refusal restores the model as it was.
    pub(super) fn set_texts<'t>(
        &mut self,
        func: &str,
        vrs: &[fmi2ValueReference],
        value: impl Fn(usize) -> Result<&'t str, &'static str>,
    ) -> fmi2Status {
        if vrs.is_empty() {
            return fmi2OK;
        }
        let backup = self.model.clone();
        let mut touched_parameter = false;
        for (i, &vr) in vrs.iter().enumerate() {
            let result = value(i)
                .map_err(Refusal::BadText)
                .and_then(|text| self.set_text_one(vr, text).map(|p| (p, text)));
            match result {
                Ok((is_parameter, _)) => touched_parameter |= is_parameter,
                Err(refusal) => {
                    self.model = backup;
                    let shown = value(i).unwrap_or_default();
                    self.log_refusal(func, vr, &format_args!("{shown:?}"), refusal);
                    return fmi2Error;
                }
            }
        }
        self.finish_set(func, vrs, backup, touched_parameter)
    }

    fn set_text_one(&mut self, vr: fmi2ValueReference, text: &str) -> Result<bool, Refusal> {
        let var = Self::info().variable(vr).ok_or(Refusal::UnknownVr)?;
        let access = var
            .text
            .as_ref()
            .filter(|_| var.var_type == VarType::String);
        let access = access.ok_or(Refusal::WrongType(var.var_type))?;
        settable_in(var, self.layer.state).map_err(Refusal::NotSettable)?;
        let setter = access.set.ok_or(Refusal::NotSettable("it has no setter"))?;
        setter(&mut self.model, text).map_err(Refusal::Setter)?;
        Ok(var.causality == Causality::Parameter)
    }
}
