//! Errors of the importer.

use std::ffi::CString;
use std::fmt;
use std::path::PathBuf;

use legsim_model::Status;

use crate::log::LogLine;

/// A failed call of either FMI version: which instance, which function (`fmi2DoStep`,
/// `fmi3DoStep`, ...), when, what it returned, and what the FMU logged just before.
#[derive(Debug, Clone)]
pub struct CallError {
    /// The instance name given at instantiation.
    pub instance: String,
    /// The standard's name of the function called; its prefix also gives the version in which
    /// the status is spelled (`fmi2Error`, `fmi3Error`).
    pub function: &'static str,
    /// The simulation time of the call (the current communication point for `fmi2DoStep`).
    pub time: f64,
    /// The status; `None` when the FMU returned a value outside the standard's enumeration
    /// (kept in `raw_status`) or a null pointer.
    pub status: Option<Status>,
    /// The status as the FMU returned it ([`CallError::REFUSED`] when the importer refused the
    /// call itself or the FMU returned no status).
    pub raw_status: i32,
    /// The instance's most recent log lines, oldest first.
    pub log: Vec<LogLine>,
    /// Extra explanation from the importer (e.g. "returned a null pointer").
    pub note: Option<String>,
}

impl CallError {
    /// The [`CallError::raw_status`] of a call the importer refused itself (or whose result,
    /// a null pointer, carries no status): no FMI status has this value.
    pub const REFUSED: i32 = -1;

    /// A call the importer refused before calling the FMU, or that returned no status (a null
    /// instance): `status` is `None`, `raw_status` [`CallError::REFUSED`], `note` says why, and
    /// the log is empty (add the instance's with [`CallError::with_log`]).
    #[cold]
    pub fn refused(
        instance: impl Into<String>,
        function: &'static str,
        time: f64,
        note: impl Into<String>,
    ) -> CallError {
        CallError {
            instance: instance.into(),
            function,
            time,
            status: None,
            raw_status: Self::REFUSED,
            log: Vec::new(),
            note: Some(note.into()),
        }
    }

    /// The error with the instance's recent log lines.
    pub fn with_log(self, log: Vec<LogLine>) -> CallError {
        CallError { log, ..self }
    }
}

/// The standard's spelling of a status in the version of `function` (`fmi3*` functions
/// return `fmi3OK`, ..., every other `fmi2OK`, ...), for messages.
pub fn status_name(function: &str, status: Option<Status>, raw: i32) -> String {
    let prefix = if function.starts_with("fmi3") {
        "fmi3"
    } else {
        "fmi2"
    };
    let name = match status {
        Some(Status::Ok) => "OK",
        Some(Status::Warning) => "Warning",
        Some(Status::Discard) => "Discard",
        Some(Status::Error) => "Error",
        Some(Status::Fatal) => "Fatal",
        None => return format!("invalid status {raw}"),
    };
    format!("{prefix}{name}")
}

impl fmt::Display for CallError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "instance '{}': {} at t = {} s returned {}",
            self.instance,
            self.function,
            self.time,
            status_name(self.function, self.status, self.raw_status)
        )?;
        if let Some(note) = &self.note {
            write!(f, " ({note})")?;
        }
        if self.log.is_empty() {
            write!(f, "; the FMU logged nothing")?;
        } else {
            write!(f, "; FMU log (most recent last):")?;
            for line in &self.log {
                write!(f, "\n  {line}")?;
            }
        }
        Ok(())
    }
}

impl std::error::Error for CallError {}

/// Why an FMU could not be opened, loaded or instantiated.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// `dlopen` refused the binary.
    #[error("cannot load FMU binary {path}: {source}")]
    Load {
        /// The binary.
        path: PathBuf,
        /// libloading's error.
        #[source]
        source: libloading::Error,
    },
    /// The binary is not a loadable shared library for this machine (checked before
    /// `dlopen`: ELF header, type, machine, and that its tables and segments are inside the
    /// file).
    #[error("cannot load FMU binary {path}: {problem}")]
    Binary {
        /// The binary.
        path: PathBuf,
        /// What is wrong with it.
        problem: String,
    },
    /// A function the standard requires is not exported.
    #[error("FMU binary {path} does not export {symbol}")]
    MissingSymbol {
        /// The binary.
        path: PathBuf,
        /// The function's name.
        symbol: &'static str,
    },
    /// `fmi2GetVersion`, `fmi2GetTypesPlatform` or `fmi3GetVersion` reported another version.
    #[error("FMU binary {path}: {function} returned {found:?}, expected {expected:?}")]
    Version {
        /// The binary.
        path: PathBuf,
        /// The function asked.
        function: &'static str,
        /// What it returned.
        found: String,
        /// What this importer needs.
        expected: String,
    },
    /// A call failed (instantiation, for example).
    #[error(transparent)]
    Call(#[from] CallError),
    /// The modelDescription.xml cannot be read or is inconsistent.
    #[error("modelDescription.xml: {0}")]
    Description(String),
    /// An argument the importer refuses before calling the FMU (a NUL byte in a name, ...).
    #[error("{0}")]
    Invalid(String),
    /// An archive, a file or a description that cannot be read: what and where, outermost
    /// first, each with its cause (`{:#}` prints the whole chain: "archive.fmu: entry ...:
    /// ..."), as the unpacker and the readers build it.
    #[error(transparent)]
    Read(#[from] anyhow::Error),
}

/// `text` as a C string for an FMI call; a NUL byte inside is refused, naming `what`.
pub(crate) fn c_string(what: &str, text: &str) -> Result<CString, ImportError> {
    CString::new(text).map_err(|_| ImportError::Invalid(format!("{what} contains a NUL byte")))
}
