//! Jacobi coupling: every component steps with the inputs from the start
//! of the step (all in parallel in principle), then outputs are exchanged.

use super::{Cosim, StepReport};
use crate::error::Error;

pub fn step(cosim: &mut Cosim, t: f64, h: f64) -> Result<StepReport, Error> {
    for inst in &mut cosim.instances {
        inst.do_step(t, h)?;
    }
    let z = cosim.read_connections()?;
    cosim.write_connections(&z, None)?;
    Ok(StepReport {
        time: t + h,
        iterations: 1,
        residual: 0.0,
        converged: true,
    })
}
