//! Contact and particle laws of chapter 2, each with its derivatives for the
//! analytic Jacobian. Pure functions of scalars: no geometry, no I/O.

pub mod conductance;
pub mod expansion;
pub mod hertz;
pub mod wall;

pub use conductance::ConductanceModel;
pub use expansion::ExpansionLaw;
