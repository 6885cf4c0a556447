//! Gauss-Seidel coupling: components step in the system file's order, each
//! taking the newest outputs of those already stepped.

use super::{Cosim, StepReport};
use crate::error::Error;

pub fn step(cosim: &mut Cosim, t: f64, h: f64) -> Result<StepReport, Error> {
    for i in 0..cosim.instances.len() {
        let z = cosim.read_connections()?;
        cosim.write_connections(&z, Some(i))?;
        cosim.instances[i].do_step(t, h)?;
    }
    // Leave every input at the end-of-step outputs for the next step.
    let z = cosim.read_connections()?;
    cosim.write_connections(&z, None)?;
    Ok(StepReport {
        time: t + h,
        iterations: 1,
        residual: 0.0,
        converged: true,
    })
}
