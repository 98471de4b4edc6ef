//! One scalar variable: its declaration (name, type, causality, variability, unit, bounds,
//! start, documentation) and how the layer reads and writes it.

/// The type of a variable (FMI 2.0's names; the FMI 3.0 shell writes Float64, Int32, Boolean).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// A real number (`fmi2Real`, FMI 3.0 `Float64`).
    Real,
    /// An integer (`fmi2Integer`, FMI 3.0 `Int32`), carried as a whole f64.
    Integer,
    /// A Boolean, carried as 0.0 or 1.0.
    Boolean,
    /// Text: read and written through [`Variable::text`], never through `get`/`set`.
    String,
}

/// What a variable is for (FMI 2.0, 2.2.7; the same in FMI 3.0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set by the master before (fixed) or during (tunable) the run.
    Parameter,
    /// Computed from parameters.
    CalculatedParameter,
    /// Set by the master at each communication point.
    Input,
    /// Computed by the model, read by the master.
    Output,
    /// Inside the model, readable for inspection.
    Local,
    /// The independent variable (time).
    Independent,
}

/// When a variable's value may change (FMI 2.0, 2.2.7; the same in FMI 3.0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Never.
    Constant,
    /// Only before the exit of initialization mode.
    Fixed,
    /// Also between steps (a tunable parameter).
    Tunable,
    /// Only at communication points.
    Discrete,
    /// At any time (Real variables only).
    Continuous,
}

/// How a variable's start value is meant (FMI 2.0, 2.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// The start value is the value.
    Exact,
    /// The start value is a guess the model may change during initialization.
    Approx,
    /// The model computes the value; no start value.
    Calculated,
}

/// Setter: stores a value the layer has checked against the declaration ([`Variable::write`]:
/// finite for parameters, within the declared `min`/`max` and above an open bound declared
/// with [`Variable::above`], whole for Integer and Boolean), so most setters are a plain field
/// write. A setter refines the check only where the declaration cannot say it (an enumerated
/// code); `Err` names the problem and leaves the model unchanged. An input's setter must do
/// only that (its getter then returns the value, and setting the previous value back
/// succeeds): the layer undoes a partly refused set of several inputs by setting the previous
/// values back instead of cloning the model.
pub type Setter<M> = fn(&mut M, f64) -> Result<(), String>;
/// Getter: reads the current value (outputs are up to date: the layer calls
/// [`crate::Model::calculate_values`] first when inputs changed).
pub type Getter<M> = fn(&M) -> f64;

/// Getter of a String variable: the current text (the layer copies it into a NUL-terminated
/// buffer of the instance for `fmi2GetString`; a text with a NUL byte is refused there).
pub type TextGetter<M> = fn(&M) -> &str;
/// Setter of a String variable: checks and stores the text; `Err` names the problem and
/// leaves the model unchanged.
pub type TextSetter<M> = fn(&mut M, &str) -> Result<(), String>;

/// How a String variable is read, written and started.
pub struct TextAccess<M> {
    /// The current text.
    pub get: TextGetter<M>,
    /// Stores a text; `None` for a text that cannot be set.
    pub set: Option<TextSetter<M>>,
    /// The declared start text.
    pub start: Option<&'static str>,
}

/// One scalar variable. Integer and Boolean values travel as f64 through `get`/`set`
/// (Booleans as 0.0/1.0); the layer converts at the C boundary. String variables travel as
/// text through [`Variable::text`] (their `get`, `set`, `start`, `min`, `max` are unused).
pub struct Variable<M> {
    /// The variable's name (an FMI structured name such as `k[0]`), unique in the model.
    pub name: &'static str,
    /// One line for the description and the documentation: meaning, sign, convention.
    pub description: &'static str,
    /// The type.
    pub var_type: VarType,
    /// What the variable is for.
    pub causality: Causality,
    /// When it may change.
    pub variability: Variability,
    /// `None` lets the layer use the standard's default for the causality/variability pair.
    pub initial: Option<Initial>,
    /// Unit name as in the contract, e.g. "rad", "N.m", "N.m.s/rad"; `None` for dimensionless.
    pub unit: Option<&'static str>,
    /// The start value (written to the description and applied through [`Variable::write`]).
    pub start: Option<f64>,
    /// The smallest admissible value, enforced by [`Variable::check`].
    pub min: Option<f64>,
    /// The largest admissible value, enforced by [`Variable::check`].
    pub max: Option<f64>,
    /// An open lower bound `x > above`, which FMI's closed `min` cannot state: enforced by
    /// [`Variable::check`], not written to the description (declare `min` as well).
    pub above: Option<f64>,
    /// Reads the current value.
    pub get: Getter<M>,
    /// Stores a checked value; call it through [`Variable::write`].
    pub set: Option<Setter<M>>,
    /// For outputs: the names of the inputs it depends on *directly* (feedthrough).
    /// Empty for outputs that depend only on the state (no direct feedthrough). Written as the
    /// output's `dependencies` in `<Outputs>` and, with every exact parameter, in
    /// `<InitialUnknowns>` (so an empty list means: no input, at initialization as well).
    pub depends_on: &'static [&'static str],
    /// For String variables: getter, setter and start text; `None` for the other types.
    pub text: Option<TextAccess<M>>,
    /// [`Variable::admits_any`], kept by the constructors and the builder methods so that
    /// `check` tests one flag for an unbounded input (`validate` holds it against the fields).
    unbounded: bool,
}

impl<M> Variable<M> {
    /// A Real variable with the common defaults; refine with the builder methods.
    pub fn real(
        name: &'static str,
        causality: Causality,
        variability: Variability,
        get: Getter<M>,
    ) -> Self {
        Variable {
            name,
            description: "",
            var_type: VarType::Real,
            causality,
            variability,
            initial: None,
            unit: None,
            start: None,
            min: None,
            max: None,
            above: None,
            get,
            set: None,
            depends_on: &[],
            text: None,
            unbounded: causality != Causality::Parameter,
        }
    }

    /// An Integer variable (see [`Variable::real`]).
    pub fn integer(
        name: &'static str,
        causality: Causality,
        variability: Variability,
        get: Getter<M>,
    ) -> Self {
        Variable {
            var_type: VarType::Integer,
            unbounded: false,
            ..Self::real(name, causality, variability, get)
        }
    }

    /// A Boolean variable, read and written as 0.0 and 1.0 (see [`Variable::real`]).
    pub fn boolean(
        name: &'static str,
        causality: Causality,
        variability: Variability,
        get: Getter<M>,
    ) -> Self {
        Variable {
            var_type: VarType::Boolean,
            unbounded: false,
            ..Self::real(name, causality, variability, get)
        }
    }

    /// A String variable; give it a setter and a start text with [`Variable::text_setter`]
    /// and [`Variable::text_start`].
    pub fn string(
        name: &'static str,
        causality: Causality,
        variability: Variability,
        get: TextGetter<M>,
    ) -> Self {
        Variable {
            var_type: VarType::String,
            text: Some(TextAccess {
                get,
                set: None,
                start: None,
            }),
            unbounded: false,
            // Never called: the layer refuses numeric access to a String variable by type.
            ..Self::real(name, causality, variability, |_| f64::NAN)
        }
    }

    /// Whether `x` fits the declaration: a parameter's value is finite, a bounded value lies
    /// in `[min, max]` and above an open bound (NaN never does), an Integer or Boolean is
    /// whole. An input without bounds takes any value (what a model does with a non-finite
    /// input is its own rule). `Err` names the variable, the value and the bound.
    #[inline]
    pub fn check(&self, x: f64) -> Result<(), String> {
        if self.admits(x) {
            Ok(())
        } else {
            Err(self.refusal(x))
        }
    }

    /// Whether [`Variable::check`] accepts every value (NaN included): a Real that is not a
    /// parameter and has no bound. `check` then tests only this flag (a master's every input
    /// set, in either shell).
    #[inline]
    pub fn admits_any(&self) -> bool {
        self.unbounded
    }

    /// [`Variable::admits_any`] from the fields (the flag is kept in step with them by the
    /// builders; [`crate::validate::validate`] checks that it is).
    pub fn admits_any_by_its_fields(&self) -> bool {
        self.causality != Causality::Parameter
            && self.var_type == VarType::Real
            && self.min.is_none()
            && self.max.is_none()
            && self.above.is_none()
    }

    /// The test of [`Variable::check`] without its message: on a master's every input set,
    /// so a few comparisons and no call.
    #[inline]
    fn admits(&self, x: f64) -> bool {
        // An unbounded input (a master's every step) admits every value: one flag test.
        self.unbounded
            || ((self.causality != Causality::Parameter || x.is_finite())
                && (self.var_type == VarType::Real || x.fract() == 0.0 || !x.is_finite())
                && self.min.is_none_or(|lo| x >= lo)
                && self.max.is_none_or(|hi| x <= hi)
                && self.above.is_none_or(|lo| x > lo))
    }

    /// Why [`Variable::admits`] refused `x`, in the order of the rules.
    #[cold]
    #[inline(never)]
    fn refusal(&self, x: f64) -> String {
        let name = self.name;
        if self.causality == Causality::Parameter && !x.is_finite() {
            return format!("{name} = {x} is not a finite number");
        }
        if self.var_type != VarType::Real && x.fract() != 0.0 && x.is_finite() {
            return format!("{name} = {x} is not an integer");
        }
        let range = match (self.min, self.max, self.above) {
            (Some(lo), Some(hi), _) if !(lo..=hi).contains(&x) => format!("in [{lo}, {hi}]"),
            (Some(lo), None, _) if !(lo..).contains(&x) => format!(">= {lo}"),
            (None, Some(hi), _) if !(..=hi).contains(&x) => format!("<= {hi}"),
            (_, Some(hi), Some(lo)) => format!("in ({lo}, {hi}]"),
            (_, None, Some(lo)) => format!("> {lo}"),
            // Not reached: admits() refused x for one of the rules above.
            _ => "admissible".to_string(),
        };
        format!("{name} = {x} is out of range: it must be {range}")
    }

    /// [`Variable::check`], then the setter: how every tool writes a value (the FMI layers, the
    /// parameter sets, the tests). `Err` when the value is refused or there is no setter.
    #[inline]
    pub fn write(&self, model: &mut M, x: f64) -> Result<(), String> {
        let Some(set) = self.set else {
            return Err(format!("{} cannot be set", self.name));
        };
        self.check(x)?;
        set(model, x)
    }

    /// Whether a start value is declared (a number, or a text for a String variable).
    pub fn has_start(&self) -> bool {
        self.start.is_some() || self.text.as_ref().is_some_and(|t| t.start.is_some())
    }

    /// Whether the variable can be written (a numeric or a text setter).
    pub fn has_setter(&self) -> bool {
        self.set.is_some() || self.text.as_ref().is_some_and(|t| t.set.is_some())
    }

    /// The setter of a String variable (ignored on the other types).
    pub fn text_setter(mut self, s: TextSetter<M>) -> Self {
        if let Some(t) = &mut self.text {
            t.set = Some(s);
        }
        self
    }

    /// The start text of a String variable (ignored on the other types).
    pub fn text_start(mut self, start: &'static str) -> Self {
        if let Some(t) = &mut self.text {
            t.start = Some(start);
        }
        self
    }

    /// The variable's name when it is not the one it was made with: a
    /// [`parameters!`](macro@crate::parameters) entry whose field is short in its block
    /// (`knee.stiffness`) names its variable in full (`knee_stiffness`).
    pub fn named(mut self, name: &'static str) -> Self {
        self.name = name;
        self
    }
    /// The one-line description.
    pub fn description(mut self, d: &'static str) -> Self {
        self.description = d;
        self
    }
    /// The unit (a name of the unit table, [`crate::units`]).
    pub fn unit(mut self, u: &'static str) -> Self {
        self.unit = Some(u);
        self
    }
    /// The start value.
    pub fn start(mut self, v: f64) -> Self {
        self.start = Some(v);
        self
    }
    /// The declared minimum, checked before every set.
    pub fn min(mut self, v: f64) -> Self {
        self.min = Some(v);
        self.unbounded = false;
        self
    }
    /// The declared maximum, checked before every set.
    pub fn max(mut self, v: f64) -> Self {
        self.max = Some(v);
        self.unbounded = false;
        self
    }
    /// An open lower bound, `x > v`, checked before every set (FMI's `min` is closed: declare
    /// it as well, as `min(v)`).
    pub fn above(mut self, v: f64) -> Self {
        self.above = Some(v);
        self.unbounded = false;
        self
    }
    /// An `initial` other than the standard's default for the causality and variability.
    pub fn initial(mut self, i: Initial) -> Self {
        self.initial = Some(i);
        self
    }
    /// The setter (parameters and inputs need one).
    pub fn setter(mut self, s: Setter<M>) -> Self {
        self.set = Some(s);
        self
    }
    /// The inputs an output depends on directly.
    pub fn depends_on(mut self, inputs: &'static [&'static str]) -> Self {
        self.depends_on = inputs;
        self
    }
}
