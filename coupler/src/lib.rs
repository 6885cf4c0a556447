//! hotpress-coupler: a generic FMI 2.0 / 3.0 co-simulation importer and
//! master algorithms. It speaks only FMI to its components and never
//! depends on the hotpress solver crate.
//!
//! Layers, bottom up: `zip_unpack` (the archive, safely), `model_description`
//! (the XML as typed data), `ffi2` / `ffi3` (the raw C functions), `fmu`
//! (a loaded FMU), `instance` (the safe per-instance API), then
//! `simulate` (one FMU, like `fmpy simulate`) and `system` + `master`
//! (several FMUs connected).

pub mod bench;
pub mod error;
pub mod ffi2;
pub mod ffi3;
pub mod fmu;
pub mod input_csv;
pub mod instance;
pub mod logger;
pub mod master;
pub mod model_description;
pub mod multiscale;
pub mod output_csv;
pub mod simulate;
mod simulate_watchdog;
pub mod system;
pub mod unpack_cache;
pub mod zip_unpack;

pub use error::{Error, Status};
pub use fmu::{Fmu, ImportOptions};
pub use instance::{FmuState, Instance, StepOutcome};
pub use master::{run as run_system, CosimFailure, CosimResult, StepReport};
pub use model_description::{FmiVersion, ModelDescription, VarType, Variable};
pub use output_csv::Table;
pub use simulate::{simulate, SimFailure, SimOptions};
pub use system::SystemSpec;
