//! What a model logs to. The export shells implement [`Logger`] without touching the heap.

use std::fmt;

use crate::status::Status;

/// The logger a model writes to. The layer's implementation formats into a fixed stack
/// buffer (no heap) and forwards to the master's callback when the category is enabled.
pub trait Logger {
    /// Logs a message of `category` with `status`.
    fn log(&mut self, status: Status, category: &'static str, args: fmt::Arguments<'_>);
}

impl dyn Logger + '_ {
    /// An event (`logEvents`, status OK).
    pub fn event(&mut self, args: fmt::Arguments<'_>) {
        self.log(Status::Ok, "logEvents", args)
    }
    /// A warning (`logStatusWarning`).
    pub fn warning(&mut self, args: fmt::Arguments<'_>) {
        self.log(Status::Warning, "logStatusWarning", args)
    }
    /// An error (`logStatusError`).
    pub fn error(&mut self, args: fmt::Arguments<'_>) {
        self.log(Status::Error, "logStatusError", args)
    }
}

/// A logger that keeps the messages, for tests of models without the C ABI.
#[derive(Debug, Default, Clone)]
pub struct VecLogger {
    /// Every message logged, in order: status, category, text.
    pub messages: Vec<(Status, &'static str, String)>,
}

impl Logger for VecLogger {
    fn log(&mut self, status: Status, category: &'static str, args: fmt::Arguments<'_>) {
        self.messages.push((status, category, args.to_string()));
    }
}

/// The categories every FMU of the layer has, before the model's own, in bit order of the
/// enabled-category mask (the same in FMI 2.0 and 3.0 descriptions).
pub const LAYER_CATEGORIES: [(&str, &str); 6] = [
    (
        "logEvents",
        "Events: heel strikes, mode changes, state transitions of the FMU",
    ),
    ("logStatusWarning", "Messages with status fmi2Warning"),
    ("logStatusDiscard", "Messages with status fmi2Discard"),
    ("logStatusError", "Messages with status fmi2Error"),
    ("logStatusFatal", "Messages with status fmi2Fatal"),
    (
        "logAll",
        "Every message, including those of undeclared categories",
    ),
];

/// The enabled-category mask has one bit per category, so the layer's and the model's
/// categories together must fit in it.
pub const MAX_CATEGORIES: usize = 64;
