//! hotpress: static equilibrium and steady heat conduction of granular beds
//! that are pressed and heated at once (Hertz contacts, contact conductance,
//! thermal expansion of every particle), solved by Newton; the same bed as a
//! 1D thermoelastic continuum; analysis of force and heat chains.
//!
//! The physics is in `physics.md`; equation numbers are the dissertation's.

pub mod error;
pub mod material;
pub mod multiscale;

pub use error::{Error, Result};
pub use material::Material;
pub mod analysis;
pub mod assembly;
pub mod atomic_write;
pub mod bed;
pub mod bench;
pub mod chain;
pub mod contact;
pub mod continuum;
pub mod effective;
pub mod fit_alpha;
pub mod geometry;
pub mod laws;
pub mod linear;
pub mod load_path;
pub mod neighbors;
pub mod newton;
pub mod packing;
pub mod parallel;
pub mod peer;
pub mod plot;
pub mod report;
pub mod scene;
pub mod system;
pub mod trace_log;
pub mod validity;
pub mod vtk;
