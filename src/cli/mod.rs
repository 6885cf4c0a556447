//! Subcommands of the `hotpress` binary, one file each.

pub mod bed;
pub mod bench;
pub mod chain;
pub mod continuum;
pub mod cosim;
pub mod couple;
pub mod fit_alpha;
pub mod fmu;
pub mod peer;
pub mod report;
pub mod sim;
