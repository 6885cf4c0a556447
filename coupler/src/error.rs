//! The crate's error type. FMU status failures carry the FMU's own log
//! (the last messages its logger callback received), so a one-line report
//! says what the component itself complained about.

use std::fmt;
use std::path::PathBuf;

use crate::model_description::ParseError;
use crate::zip_unpack::UnpackError;

/// A non-OK status returned by an FMI function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    /// A value outside the standard's enumeration (a broken FMU).
    Other(i32),
}

impl Status {
    /// Maps a C status code; `None` for OK.
    pub fn from_code(code: i32) -> Option<Status> {
        match code {
            0 => None,
            1 => Some(Status::Warning),
            2 => Some(Status::Discard),
            3 => Some(Status::Error),
            4 => Some(Status::Fatal),
            5 => Some(Status::Pending),
            c => Some(Status::Other(c)),
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Warning => write!(f, "Warning"),
            Status::Discard => write!(f, "Discard"),
            Status::Error => write!(f, "Error"),
            Status::Fatal => write!(f, "Fatal"),
            Status::Pending => write!(f, "Pending"),
            Status::Other(c) => write!(f, "invalid status {c}"),
        }
    }
}

/// The FMU's log, formatted for the end of a one-line message.
pub struct LogTail<'a>(pub &'a [String]);

impl fmt::Display for LogTail<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return write!(f, " (the FMU logged nothing)");
        }
        // The last few messages are the ones about the failure.
        let start = self.0.len().saturating_sub(3);
        write!(f, "; FMU log: {}", self.0[start..].join(" | "))
    }
}

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Unpack(#[from] UnpackError),
    #[error(transparent)]
    ModelDescription(#[from] ParseError),
    #[error("cannot read {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("the FMU has no modelDescription.xml at its top level")]
    NoModelDescription,
    #[error("FMU {model:?} does not support co-simulation (no <CoSimulation> element)")]
    NotCoSimulation { model: String },
    #[error("the FMU has no binary for this platform: expected {expected} (platforms in the FMU: {found})")]
    MissingBinary { expected: PathBuf, found: String },
    #[error("cannot load the FMU binary {path}: {source}")]
    Load { path: PathBuf, source: libloading::Error },
    #[error("cannot preload shared library {path}: {source}")]
    Preload { path: PathBuf, source: libloading::Error },
    #[error("the FMU binary lacks the required function {symbol}: {source}")]
    MissingSymbol { symbol: &'static str, source: libloading::Error },
    #[error("{function} returned no instance for {instance:?}{}", LogTail(log))]
    InstantiateFailed {
        function: &'static str,
        instance: String,
        log: Vec<String>,
    },
    #[error("{function} returned {status} (instance {instance:?}){}", LogTail(log))]
    Fmi {
        function: &'static str,
        status: Status,
        instance: String,
        log: Vec<String>,
    },
    /// An output read back as NaN: garbage from the FMU, so the run stops there.
    #[error("output {variable:?} is NaN at t = {time} (instance {instance:?}){}", LogTail(log))]
    NanOutput {
        variable: String,
        time: f64,
        instance: String,
        log: Vec<String>,
    },
    /// An FMI call that did not return within the watchdog's timeout
    /// (`SimOptions::step_timeout`); it cannot be interrupted in-process.
    #[error(
        "{call} of FMU {model:?} did not return within {timeout_s} s (step {step}, at t = {time}); \
         a call into the FMU cannot be interrupted in-process: its thread is abandoned, still in the call"
    )]
    Stalled {
        call: &'static str,
        model: String,
        /// The communication step (1 is the first; 0 before it).
        step: u64,
        time: f64,
        timeout_s: f64,
    },
    #[error("the FMU has no variable named {0:?}")]
    UnknownVariable(String),
    #[error("variable {name:?} is of type {actual}, not {expected}")]
    WrongType {
        name: String,
        actual: String,
        expected: &'static str,
    },
    #[error("invalid value {value:?} for variable {name:?}: {why}")]
    InvalidValue { name: String, value: String, why: String },
    #[error("the FMU does not provide {0} (capability flag false or function missing)")]
    Unsupported(&'static str),
    #[error("{0}")]
    Usage(String),
}

impl Error {
    /// The FMU's log attached to this error, if it has one.
    pub fn fmu_log(&self) -> &[String] {
        match self {
            Error::Fmi { log, .. } | Error::InstantiateFailed { log, .. } | Error::NanOutput { log, .. } => log,
            _ => &[],
        }
    }
}
