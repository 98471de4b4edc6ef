//! Logging to the master's callback without touching the heap.
//!
//! Messages are formatted into a fixed stack buffer and handed to the master's printf-style
//! logger as `logger(env, instanceName, status, category, "%s", message)`, so a `%` in a
//! message can never be read as a conversion.

use std::ffi::{CStr, CString, c_char};
use std::fmt::{self, Write};

use crate::model::{Logger, Status};
use crate::types::{fmi2CallbackFunctions, fmi2Status};

/// Longest message passed to the master, including the terminating NUL; longer ones are cut.
pub const MESSAGE_CAPACITY: usize = 1024;
/// Longest category name (without NUL) a model may declare.
pub const CATEGORY_CAPACITY: usize = 63;

/// The layer's own categories, in bit order (bit i of the mask); declared in the model core.
pub use legsim_model::logger::{LAYER_CATEGORIES, MAX_CATEGORIES};
const LOG_ALL: usize = 5;

/// Where log messages go: the master's callback, filtered by the enabled categories.
pub struct LogContext {
    instance_name: CString,
    callbacks: fmi2CallbackFunctions,
    model_categories: &'static [(&'static str, &'static str)],
    enabled: u64,
}

impl LogContext {
    pub fn new(
        instance_name: CString,
        callbacks: fmi2CallbackFunctions,
        model_categories: &'static [(&'static str, &'static str)],
        logging_on: bool,
    ) -> Self {
        let mut context = LogContext {
            instance_name,
            callbacks,
            model_categories,
            enabled: 0,
        };
        context.set_all(logging_on);
        context
    }

    pub fn instance_name(&self) -> &CStr {
        &self.instance_name
    }

    pub fn category_count(&self) -> usize {
        LAYER_CATEGORIES.len() + self.model_categories.len()
    }

    fn all_bits(&self) -> u64 {
        match self.category_count() {
            n if n >= 64 => u64::MAX,
            n => (1u64 << n) - 1,
        }
    }

    pub fn set_all(&mut self, on: bool) {
        self.enabled = if on { self.all_bits() } else { 0 };
    }

    /// The bit index of a category name, layer categories first.
    pub fn category_index(&self, name: &[u8]) -> Option<usize> {
        LAYER_CATEGORIES
            .iter()
            .chain(self.model_categories.iter())
            .position(|(n, _)| n.as_bytes() == name)
    }

    /// Enables or disables one category; `logAll` stands for every category.
    pub fn set_category(&mut self, index: usize, on: bool) {
        let bits = if index == LOG_ALL {
            self.all_bits()
        } else {
            1u64 << index
        };
        if on {
            self.enabled |= bits;
        } else {
            self.enabled &= !bits;
        }
    }

    pub fn enabled_mask(&self) -> u64 {
        self.enabled
    }

    pub fn set_enabled_mask(&mut self, mask: u64) {
        self.enabled = mask & self.all_bits();
    }

    /// Errors are reported whatever the settings (as the Reference FMUs do); everything else
    /// only when its category is enabled. Undeclared categories count as `logAll`.
    fn passes(&self, status: Status, category: &str) -> bool {
        if status >= Status::Error {
            return true;
        }
        let index = self.category_index(category.as_bytes()).unwrap_or(LOG_ALL);
        self.enabled & (1u64 << index) != 0
    }

    pub fn log(&self, status: Status, category: &str, args: fmt::Arguments<'_>) {
        let Some(logger) = self.callbacks.logger else {
            return;
        };
        if !self.passes(status, category) {
            return;
        }
        let mut message = StackMessage::new();
        // A failing Display impl only truncates the message; logging must not fail the call.
        let _ = message.write_fmt(args);
        let mut category_buf = [0u8; CATEGORY_CAPACITY + 1];
        let category = nul_terminated(category, &mut category_buf);
        // SAFETY: the logger was handed to fmi2Instantiate by the master, which guarantees it
        // stays callable for the instance's lifetime. Every string argument is NUL-terminated
        // and outlives the call, and the message is passed through a literal "%s" format, so
        // the variadic part is exactly one `const char*` as the format requires.
        unsafe {
            logger(
                self.callbacks.componentEnvironment,
                self.instance_name.as_ptr(),
                status_to_fmi2(status),
                category,
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }
}

/// A [`Logger`] borrowing the context, handed to the model's callbacks.
pub struct Sink<'a>(pub &'a LogContext);

impl Logger for Sink<'_> {
    fn log(&mut self, status: Status, category: &'static str, args: fmt::Arguments<'_>) {
        self.0.log(status, category, args);
    }
}

pub fn status_to_fmi2(status: Status) -> fmi2Status {
    match status {
        Status::Ok => fmi2Status::fmi2OK,
        Status::Warning => fmi2Status::fmi2Warning,
        Status::Discard => fmi2Status::fmi2Discard,
        Status::Error => fmi2Status::fmi2Error,
        Status::Fatal => fmi2Status::fmi2Fatal,
    }
}

/// Copies `text` into `buf` with a terminating NUL (cut to fit, interior NULs replaced).
fn nul_terminated(text: &str, buf: &mut [u8]) -> *const c_char {
    let n = text.len().min(buf.len() - 1);
    for (dst, &src) in buf.iter_mut().zip(&text.as_bytes()[..n]) {
        *dst = if src == 0 { b'?' } else { src };
    }
    buf[n] = 0;
    buf.as_ptr().cast()
}

/// A message buffer on the stack: always NUL-terminated, cut at a UTF-8 character boundary.
pub struct StackMessage {
    buf: [u8; MESSAGE_CAPACITY],
    len: usize,
}

impl StackMessage {
    pub fn new() -> Self {
        StackMessage {
            buf: [0; MESSAGE_CAPACITY],
            len: 0,
        }
    }

    pub fn as_str(&self) -> &str {
        // Only whole characters of `&str`s are ever copied in, NULs replaced by '?'.
        std::str::from_utf8(&self.buf[..self.len]).unwrap_or("")
    }

    pub fn as_ptr(&self) -> *const c_char {
        self.buf.as_ptr().cast()
    }
}

impl Default for StackMessage {
    fn default() -> Self {
        Self::new()
    }
}

impl Write for StackMessage {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let room = MESSAGE_CAPACITY - 1 - self.len;
        let mut n = s.len().min(room);
        while !s.is_char_boundary(n) {
            n -= 1;
        }
        for (dst, &src) in self.buf[self.len..].iter_mut().zip(&s.as_bytes()[..n]) {
            *dst = if src == 0 { b'?' } else { src };
        }
        self.len += n;
        self.buf[self.len] = 0;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_messages_are_cut_at_a_char_boundary_and_nul_terminated() {
        let mut m = StackMessage::new();
        for _ in 0..600 {
            m.write_str("é").unwrap();
        }
        assert_eq!(m.as_str().len(), MESSAGE_CAPACITY - 2);
        assert_eq!(m.buf[m.len], 0);
    }

    #[test]
    fn interior_nuls_are_replaced() {
        let mut m = StackMessage::new();
        write!(m, "a\0b").unwrap();
        assert_eq!(m.as_str(), "a?b");
    }
}
