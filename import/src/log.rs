//! The one log sink of both backends: what an FMU sends to its logger callback lands in a
//! bounded per-instance buffer (`LogSink`), whose recent lines every [`crate::CallError`]
//! carries. The callbacks themselves differ by version (FMI 2.0's is variadic), so each backend
//! has its own, and both push here.

use std::collections::VecDeque;
use std::ffi::{CStr, c_char, c_int, c_void};
use std::fmt;
use std::sync::Mutex;

use legsim_model::Status;

/// Lines kept per instance: enough context for a failure report, bounded memory.
pub const LOG_CAPACITY: usize = 64;

/// One message the FMU sent to the logger.
#[derive(Debug, Clone, PartialEq)]
pub struct LogLine {
    /// The status the FMU logged with; `None` for a value outside the standard's enumeration.
    pub status: Option<Status>,
    /// The message category (`logStatusError`, `logEvents`, ...), as the FMU sent it.
    pub category: String,
    /// The message text.
    pub message: String,
}

impl fmt::Display for LogLine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let status = match self.status {
            Some(s) => format!("{s:?}"),
            None => "?".into(),
        };
        write!(f, "[{status}] [{}] {}", self.category, self.message)
    }
}

/// What the instance environment (`componentEnvironment` in FMI 2.0, `instanceEnvironment`
/// in FMI 3.0) points at: one per instance, boxed and never moved while the instance lives,
/// so the FMU may call back at any time.
pub(crate) struct LogSink {
    lines: Mutex<VecDeque<LogLine>>,
    echo: bool,
}

impl LogSink {
    pub(crate) fn new(echo: bool) -> Self {
        LogSink {
            lines: Mutex::new(VecDeque::with_capacity(LOG_CAPACITY)),
            echo,
        }
    }

    pub(crate) fn push(&self, line: LogLine) {
        if self.echo {
            eprintln!("{line}");
        }
        // A poisoned lock only means an earlier push panicked; the buffer is still usable.
        let mut lines = self.lines.lock().unwrap_or_else(|e| e.into_inner());
        if lines.len() == LOG_CAPACITY {
            lines.pop_front();
        }
        lines.push_back(line);
    }

    pub(crate) fn recent(&self) -> Vec<LogLine> {
        let lines = self.lines.lock().unwrap_or_else(|e| e.into_inner());
        lines.iter().cloned().collect()
    }

    /// The sink as the opaque environment pointer handed to the FMU.
    pub(crate) fn as_environment(&self) -> *mut c_void {
        self as *const LogSink as *mut c_void
    }

    /// Pushes a line the FMU sent through a C callback: a panic must not unwind into the
    /// FMU's C frames, so one is caught here (and the line dropped).
    pub(crate) fn push_from_callback(&self, line: LogLine) {
        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.push(line)));
    }
}

/// Reads a C string the FMU passed; null becomes empty.
///
/// # Safety
/// `p` is null or points at a NUL-terminated string valid for the duration of the call.
pub(crate) unsafe fn c_text(p: *const c_char) -> String {
    if p.is_null() {
        return String::new();
    }
    // SAFETY: non-null and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// The status of a raw C `fmi2Status` / `fmi3Status` (the same enumeration in both versions);
/// `None` for a value outside it.
pub(crate) fn status_from_raw(raw: c_int) -> Option<Status> {
    match raw {
        0 => Some(Status::Ok),
        1 => Some(Status::Warning),
        2 => Some(Status::Discard),
        3 => Some(Status::Error),
        4 => Some(Status::Fatal),
        _ => None,
    }
}
