//! Iterative (strong) coupling: each step is repeated from the states
//! saved at its start until the connection values z held over the step
//! equal the outputs they produce at its end, z = G(z), to `tolerance`.
//! The converged scheme is the implicit (end-of-step) zero-order hold, the
//! same for any component order; Aitken relaxation, IQN-ILS or Newton with
//! the FMUs' directional derivatives speed up the fixed-point iteration.

use super::aitken::Aitken;
use super::iqn_ils::IqnIls;
use super::{Cosim, StepReport};
use crate::error::Error;
use crate::system::Acceleration;

pub fn step(
    cosim: &mut Cosim,
    t: f64,
    h: f64,
    acceleration: Acceleration,
    tolerance: f64,
    max_iterations: usize,
) -> Result<StepReport, Error> {
    let mut states = Vec::with_capacity(cosim.instances.len());
    for inst in &mut cosim.instances {
        states.push(inst.get_state()?);
    }
    let result = iterate(cosim, t, h, acceleration, tolerance, max_iterations, &states);
    for (inst, s) in cosim.instances.iter_mut().zip(states) {
        inst.free_state(s)?;
    }
    result
}

fn iterate(
    cosim: &mut Cosim,
    t: f64,
    h: f64,
    acceleration: Acceleration,
    tolerance: f64,
    max_iterations: usize,
    states: &[crate::FmuState],
) -> Result<StepReport, Error> {
    // First guess: the values at the step's start (held-constant guess).
    let mut z = cosim.read_connections()?;
    let mut aitken = Aitken::new();
    let mut iqn = IqnIls::new();
    let mut residual = f64::INFINITY;
    for k in 1..=max_iterations {
        if k > 1 {
            for (inst, s) in cosim.instances.iter_mut().zip(states) {
                inst.set_state(s)?;
            }
        }
        cosim.write_connections(&z, None)?;
        for inst in &mut cosim.instances {
            inst.do_step(t, h)?;
        }
        let g = cosim.read_connections()?;
        let r: Vec<f64> = g.iter().zip(&z).map(|(a, b)| a - b).collect();
        // NaN must not pass for converged (f64::max would drop it).
        if r.iter().any(|x| !x.is_finite()) {
            return Err(Error::Usage(format!(
                "iterative coupling diverged in the step from t = {t} (non-finite interface values at iteration {k})"
            )));
        }
        residual = r.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        log::debug!("t = {t}: iteration {k}, residual {residual:e}");
        if residual <= tolerance {
            // Accept: components are at t + h having used z ~ g; hand the
            // end-of-step outputs on as the next step's first guess.
            cosim.write_connections(&g, None)?;
            return Ok(StepReport {
                time: t + h,
                iterations: k,
                residual,
                converged: true,
            });
        }
        match acceleration {
            Acceleration::None => z = g,
            Acceleration::Aitken => aitken.update(&mut z, &r),
            Acceleration::IqnIls => iqn.update(&mut z, &r, &g),
            Acceleration::Newton => {
                let jac = super::newton::jacobian(cosim)?;
                if !super::newton::update(&mut z, &r, &jac) {
                    return Err(Error::Usage(format!(
                        "Newton coupling: I - dG/dz is singular in the step from t = {t}"
                    )));
                }
            }
        }
    }
    Err(Error::Usage(format!(
        "iterative coupling did not converge in the step from t = {t}: residual {residual:e} > tolerance {tolerance:e} after {max_iterations} iterations"
    )))
}
