//! The hotpress side of the multiscale chain: the components the generic
//! scheme in `hotpress_coupler::multiscale` drives. A particle zone is a
//! chain whose inner wall is the interface; the continuum is the rod with
//! the improved alpha~. Components come in-process (`in_process.rs`, the
//! test double and the reference) or through FMI (`fmi.rs`, what `hotpress
//! couple` uses when the chain FMU is present).
//!
//! The interface contact (docs/multiscale.md): the particle-rod interface is
//! a particle-particle contact cut in half. The zone's interface wall sits on
//! the contact plane and conducts perfectly (h_w = inf): with the ghost
//! construction of physics.md sec. 2 the wall overlap delta = g/2 gives the
//! pair's Hertz force, and 4 a k (T - T_plane) with T_plane = (T_m + T_n)/2
//! is the pair's 2 a k (T_m - T_n). The rod standing for M particles spans
//! contact plane to contact plane: its length 2 M R_ref and (2 R_ref)^2
//! cross-section hold M particles' worth of contacts (M - 1 whole and two
//! halves), the same resistance M / (2 a k) as the chain. Exact for equal
//! radii on both sides of the cut; for unequal (different temperatures) the
//! difference is second order in alpha times the temperature step of one contact.

pub mod bed_band;
pub mod bed_calibration;
pub mod fmi;
pub mod in_process;
pub mod setup;

pub use setup::{CaseSpec, ComponentBackend};
