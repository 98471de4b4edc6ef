//! The status a model reports, as both FMI versions know it.

/// Model-facing status, mapped one to one onto `fmi2Status`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Status {
    /// All is well.
    Ok,
    /// Done, with something the master should know (logged).
    Warning,
    /// The step was not done (`fmi2DoStep` only; elsewhere the layer makes it an error).
    Discard,
    /// The call failed; the instance is unusable until reset.
    Error,
    /// The model is corrupted; every instance is unusable.
    Fatal,
}

impl Status {
    /// The worse of two statuses (the order of the standard: OK < Warning < Discard < Error < Fatal).
    pub fn worst(self, other: Status) -> Status {
        self.max(other)
    }
}
