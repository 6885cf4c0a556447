//! Typed errors of the hotpress library.

use thiserror::Error;

/// Everything that can go wrong in the library. Messages name the field and
/// the allowed range, or the load step, residual and particle.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// An input value is outside its allowed range.
    #[error("invalid {field}: {value} (allowed: {allowed})")]
    InvalidInput { field: String, value: String, allowed: String },
    /// A named thing (material, model) is unknown.
    #[error("unknown {what} '{name}' (known: {known})")]
    Unknown { what: String, name: String, known: String },
    /// Newton did not converge, even after cutting the load step.
    #[error(
        "no convergence at load step {step} (load fraction {fraction:.6}) after {iterations} \
         iterations: force residual {force_residual:.3e}, heat residual {heat_residual:.3e} \
         (scaled; tolerance {tolerance:.1e}), worst particle {worst_particle}; \
         state left at load fraction {reached:.6}"
    )]
    NoConvergence {
        step: usize,
        /// The load fraction (0..1 of the requested move) that failed.
        fraction: f64,
        /// The last converged load fraction, where the state was left.
        reached: f64,
        iterations: usize,
        force_residual: f64,
        heat_residual: f64,
        tolerance: f64,
        worst_particle: usize,
    },
    /// No convergence where the physics has no loaded steady state (the
    /// solver's own error, with the diagnosis of why).
    #[error("{solver}: {diagnosis}")]
    NoSteadyState { diagnosis: String, solver: Box<Error> },
    /// The linear system is singular (a floating cluster the solver could not fix out).
    #[error("singular system at particle {particle}: {reason}")]
    Singular { particle: usize, reason: String },
    /// A file could not be parsed.
    #[error("{file}: {message}")]
    Parse { file: String, message: String },
}

pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub fn invalid(field: &str, value: impl std::fmt::Display, allowed: &str) -> Self {
        Error::InvalidInput {
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }
}

/// Checks that `value` is finite and inside `[lo, hi]` (or `(lo, hi)` where
/// the bound flags say so); returns an [`Error::InvalidInput`] naming `field`.
pub fn check_range(field: &str, value: f64, lo: f64, lo_inclusive: bool, hi: f64, hi_inclusive: bool) -> Result<f64> {
    let lo_ok = if lo_inclusive { value >= lo } else { value > lo };
    let hi_ok = if hi_inclusive { value <= hi } else { value < hi };
    if value.is_finite() && lo_ok && hi_ok {
        Ok(value)
    } else {
        let lb = if lo_inclusive { "[" } else { "(" };
        let hb = if hi_inclusive { "]" } else { ")" };
        Err(Error::invalid(field, value, &format!("finite, in {lb}{lo}, {hi}{hb}")))
    }
}
