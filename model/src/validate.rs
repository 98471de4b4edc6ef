//! The rules a declaration must follow (those of FMI 2.0, which the FMI 3.0 variants keep):
//! causality/variability pairs, `initial` and start values, names, units, bounds and
//! dependencies. A declaration that breaks one is a programming error: the generators of both
//! FMI versions panic with [`validate`]'s message, and each model's tests call it.

use crate::info::ModelInfo;
use crate::logger::{LAYER_CATEGORIES, MAX_CATEGORIES};
use crate::variable::{Causality, Initial, VarType, Variability, Variable};

/// The `initial` of a variable: declared, or the standard's default (FMI 2.0, 2.2.7; FMI 3.0
/// keeps the table); `None` where the attribute is not allowed (inputs, the independent
/// variable).
pub fn effective_initial<M>(var: &Variable<M>) -> Option<Initial> {
    use Causality::*;
    use Variability::*;
    match (var.causality, var.variability) {
        (Input, _) | (Independent, _) => None,
        (_, Constant) | (Parameter, _) => Some(var.initial.unwrap_or(Initial::Exact)),
        _ => Some(var.initial.unwrap_or(Initial::Calculated)),
    }
}

/// The standard's cases of the causality/variability table (FMI 2.0, 2.2.7): which `initial`
/// values are allowed, and whether a start value may or must be given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum InitialCase {
    /// initial = exact only.
    A,
    /// approx or calculated.
    B,
    /// exact, approx or calculated.
    C,
    /// No initial; start required (inputs).
    D,
    /// No initial, no start (the independent variable).
    E,
}

fn initial_case(causality: Causality, variability: Variability) -> Option<InitialCase> {
    use Causality::*;
    use InitialCase::*;
    use Variability::*;
    match (causality, variability) {
        (Output | Local, Constant) => Some(A),
        (Parameter, Fixed | Tunable) => Some(A),
        (CalculatedParameter | Local, Fixed | Tunable) => Some(B),
        (Output | Local, Discrete | Continuous) => Some(C),
        (Input, Discrete | Continuous) => Some(D),
        (Independent, Continuous) => Some(E),
        _ => None,
    }
}

fn initial_allowed(case: InitialCase, initial: Initial) -> bool {
    match case {
        InitialCase::A => initial == Initial::Exact,
        InitialCase::B => initial != Initial::Exact,
        InitialCase::C => true,
        InitialCase::D | InitialCase::E => false,
    }
}

fn needs_start(case: InitialCase, initial: Option<Initial>) -> bool {
    case == InitialCase::D || matches!(initial, Some(Initial::Exact | Initial::Approx))
}

/// Checks a declaration against the rules of FMI 2.0 that the generated description must
/// follow; `Err` names the first offending variable.
pub fn validate<M>(info: &ModelInfo<M>) -> Result<(), String> {
    if info.log_categories.len() + LAYER_CATEGORIES.len() > MAX_CATEGORIES {
        return Err("too many log categories".into());
    }
    for (i, var) in info.variables.iter().enumerate() {
        if info.variables[..i].iter().any(|v| v.name == var.name) {
            return Err(format!("`{}` is declared twice", var.name));
        }
        if var.admits_any() != var.admits_any_by_its_fields() {
            return Err(format!(
                "`{}`: min, max, above or causality were changed after the builder methods \
                 (the layer's check would be stale): declare them with the builder methods",
                var.name
            ));
        }
        validate_variable(info, var).map_err(|problem| format!("`{}`: {problem}", var.name))?;
    }
    Ok(())
}

fn validate_variable<M>(info: &ModelInfo<M>, var: &Variable<M>) -> Result<(), String> {
    if !is_structured_name(var.name) {
        return Err("not a valid structured name".into());
    }
    let case = initial_case(var.causality, var.variability).ok_or_else(|| {
        format!(
            "causality {:?} with variability {:?} does not exist in FMI 2.0",
            var.causality, var.variability
        )
    })?;
    if var.variability == Variability::Continuous && var.var_type != VarType::Real {
        return Err("only Real variables can be continuous".into());
    }
    if let Some(initial) = var.initial.filter(|&i| !initial_allowed(case, i)) {
        return Err(format!("initial {initial:?} is not allowed here"));
    }
    let initial = effective_initial(var);
    match (needs_start(case, initial), var.has_start()) {
        (true, false) => return Err("a start value is required".into()),
        (false, true) => return Err("a start value is not allowed (initial calculated)".into()),
        _ => {}
    }
    if (var.var_type == VarType::String) != var.text.is_some() {
        return Err("String variables, and only they, are declared with Variable::string".into());
    }
    validate_attributes(var)?;
    let settable = matches!(var.causality, Causality::Parameter | Causality::Input);
    if settable && !var.has_setter() {
        return Err("parameters and inputs need a setter".into());
    }
    validate_dependencies(info, var)
}

fn validate_attributes<M>(var: &Variable<M>) -> Result<(), String> {
    match var.var_type {
        VarType::Real => {
            if let Some(unit) = var.unit.filter(|u| crate::units::base_unit(u).is_none()) {
                return Err(format!("unit `{unit}` is not in the unit table"));
            }
        }
        VarType::Integer | VarType::Boolean | VarType::String if var.unit.is_some() => {
            return Err("only Real variables have a unit in FMI 2.0".into());
        }
        VarType::Boolean | VarType::String if var.min.is_some() || var.max.is_some() => {
            return Err("Boolean and String variables have no min/max".into());
        }
        _ => {}
    }
    let numbers = [var.start, var.min, var.max];
    if numbers.iter().flatten().any(|v| v.is_nan()) {
        return Err("start/min/max must not be NaN".into());
    }
    if var.var_type != VarType::Real && numbers.iter().flatten().any(|v| v.fract() != 0.0) {
        return Err("Integer/Boolean start/min/max must be whole numbers".into());
    }
    if let (Some(lo), Some(hi)) = (var.min, var.max)
        && lo > hi
    {
        return Err(format!("min {lo} > max {hi}"));
    }
    if let Some(start) = var.start
        && (var.min.is_some_and(|lo| start < lo) || var.max.is_some_and(|hi| start > hi))
    {
        return Err(format!("start {start} outside [min, max]"));
    }
    Ok(())
}

fn validate_dependencies<M>(info: &ModelInfo<M>, var: &Variable<M>) -> Result<(), String> {
    if !var.depends_on.is_empty() && var.causality != Causality::Output {
        return Err("only outputs declare dependencies".into());
    }
    for &input in var.depends_on {
        let found = info.variables.iter().find(|v| v.name == input);
        if !found.is_some_and(|v| v.causality == Causality::Input) {
            return Err(format!("depends on `{input}`, which is not an input"));
        }
    }
    Ok(())
}

/// `name := identifier | name "." identifier | name "[" integer {"," integer} "]"`, the
/// subset of FMI 2.0's structured names the models use (no quoted identifiers, no `der(...)`).
fn is_structured_name(name: &str) -> bool {
    name.split('.').all(|part| {
        let (ident, indices) = match part.find('[') {
            Some(i) => (&part[..i], Some(&part[i..])),
            None => (part, None),
        };
        let ident_ok = ident
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && ident.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        let indices_ok = indices.is_none_or(|s| {
            s.strip_prefix('[')
                .and_then(|s| s.strip_suffix(']'))
                .is_some_and(|inner| {
                    inner
                        .split(',')
                        .all(|n| !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()))
                })
        });
        ident_ok && indices_ok
    })
}

/// The attribute value of a causality (the same in FMI 2.0 and 3.0).
pub fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

/// The attribute value of a variability (the same in FMI 2.0 and 3.0).
pub fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

/// The attribute value of an `initial` (the same in FMI 2.0 and 3.0).
pub fn initial_name(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Approx => "approx",
        Initial::Calculated => "calculated",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn structured_names() {
        for ok in ["k[0]", "ankle_angle", "a.b[1,2].c", "_x"] {
            assert!(is_structured_name(ok), "{ok}");
        }
        for bad in ["", "0a", "k[]", "k[a]", "a b", "k[0"] {
            assert!(!is_structured_name(bad), "{bad}");
        }
    }
}
