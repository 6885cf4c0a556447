//! The discrete-continuum multiscale scheme for a column between two walls:
//! particle zones next to the walls, a continuum rod between them, joined at
//! interface walls. Generic over the components: each is an
//! [`InterfaceComponent`] (an FMU through [`FmiComponent`], or an in-process
//! model), addressed only through its end ports (displacement, temperature,
//! force, heat flow at its left and right ends). Nothing here knows about
//! particles or contact laws; the zone sizes and scales come from the caller.
//!
//! Files: `component.rs` (the port trait), `fmi_component.rs` (the FMI
//! implementation over `Instance`), `interface.rs` (the interface problem:
//! zones + rod, evaluations of the Dirichlet-Neumann map and of the
//! Dirichlet-Dirichlet residual), `schemes.rs` (Gauss-Seidel with Aitken,
//! IQN-ILS, Newton), `driver.rs` (load steps, rollback, zone adaptation),
//! `indicator.rs` (the zone-size error indicator).

pub mod component;
pub mod driver;
pub mod fmi_component;
pub mod indicator;
pub mod interface;
pub mod schemes;

pub use component::{InterfaceComponent, Port};
pub use driver::{CoupledResult, Driver, DriverOptions, StepRecord, WallLoads, ZoneFactory, ZoneKind, Zones};
pub use fmi_component::{FmiComponent, PortBinding};
pub use interface::{Interface, InterfaceProblem};
pub use schemes::{Scheme, SchemeReport};

/// Errors of the multiscale scheme: the component's own message, or the
/// scheme's diagnosis (which step, which scheme, the last residual).
#[derive(Debug, thiserror::Error)]
pub enum MultiscaleError {
    #[error("component {component}: {message}")]
    Component { component: String, message: String },
    #[error("interface iteration ({scheme}) did not converge at load step {step} in {iterations} iterations: scaled residual {residual:.3e} > tolerance {tolerance:.1e}")]
    NoConvergence {
        scheme: &'static str,
        step: usize,
        iterations: usize,
        residual: f64,
        tolerance: f64,
    },
    #[error("interface iteration ({scheme}) produced a non-finite value at load step {step}")]
    NotFinite { scheme: &'static str, step: usize },
    #[error("invalid {field}: {value} (allowed: {allowed})")]
    Invalid {
        field: &'static str,
        value: String,
        allowed: &'static str,
    },
}

pub type Result<T> = std::result::Result<T, MultiscaleError>;

impl From<crate::Error> for MultiscaleError {
    fn from(e: crate::Error) -> Self {
        MultiscaleError::Component {
            component: "fmu".into(),
            message: e.to_string(),
        }
    }
}
