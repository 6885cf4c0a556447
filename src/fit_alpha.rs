//! The optimum thermal expansion of section 4.6: the alpha that makes the
//! conventional continuum displacement (4.37) closest, in least squares
//! (4.38, 4.39), to the particle displacements of the chain at the particle
//! centres.
//!
//! u_cont(x) = alpha p(x) + q(x) with p = (5/6)(Delta T/L0) x^2 - (5/6) Delta T x
//! and q = -eps x is linear in alpha, so the minimiser of
//! F = sum_i (u_i - u_cont(x_i))^2 is exact: alpha_opt = sum p (u - q) / sum p^2.
//! The displacement 4.37 does not involve the stress; alpha only shapes the
//! parabola between the fixed ends u(0) = 0 and u(L0) = -eps L0.

use crate::chain::ChainSolution;
use crate::effective::positive;
use crate::effective::THERMAL_STRAIN_FACTOR;
use crate::error::{Error, Result};
use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AlphaFit {
    /// alpha_opt (1/K).
    pub alpha_opt: f64,
    /// alpha_opt / alpha of the particles.
    pub ratio: f64,
    /// F = sum of squared residuals at alpha_opt (m^2), eq. 4.39.
    pub residual_m2: f64,
    /// sqrt(F / n) over the total wall displacement eps L0: the misfit left.
    pub rms_relative: f64,
    pub points: usize,
}

/// The shape functions of 4.37: u = alpha p(x) + q(x).
fn shape(x: f64, length_m: f64, eps: f64, delta_t: f64) -> (f64, f64) {
    let c = 0.5 * THERMAL_STRAIN_FACTOR * delta_t;
    (c * x * x / length_m - c * x, -eps * x)
}

/// Fits alpha to displacements `u` (along x, m) at reference positions `x` (m, from the fixed left end).
pub fn fit(x: &[f64], u: &[f64], length_m: f64, eps: f64, delta_t: f64, alpha_bulk: f64) -> Result<AlphaFit> {
    if x.len() != u.len() || x.is_empty() {
        return Err(Error::invalid(
            "displacements",
            format!("{} positions, {} displacements", x.len(), u.len()),
            "as many displacements as positions, at least one",
        ));
    }
    if !(delta_t.is_finite() && delta_t != 0.0) {
        return Err(Error::invalid(
            "delta_t",
            delta_t,
            "nonzero: with T_N = T_0 the displacement 4.37 does not depend on alpha",
        ));
    }
    let (mut spp, mut spr) = (0.0, 0.0);
    for (&xi, &ui) in x.iter().zip(u) {
        let (p, q) = shape(xi, length_m, eps, delta_t);
        spp += p * p;
        spr += p * (ui - q);
    }
    if !positive(spp) {
        return Err(Error::invalid("positions", "all at the ends", "some points inside (0, L0)"));
    }
    let alpha = spr / spp;
    let f: f64 = x
        .iter()
        .zip(u)
        .map(|(&xi, &ui)| {
            let (p, q) = shape(xi, length_m, eps, delta_t);
            (ui - alpha * p - q).powi(2)
        })
        .sum();
    let scale = (eps * length_m).abs().max(f64::MIN_POSITIVE);
    Ok(AlphaFit {
        alpha_opt: alpha,
        ratio: if alpha_bulk != 0.0 { alpha / alpha_bulk } else { f64::NAN },
        residual_m2: f,
        rms_relative: (f / x.len() as f64).sqrt() / scale,
        points: x.len(),
    })
}

/// Fits alpha to a solved chain (left wall fixed), Delta T = T_right - T_left.
pub fn fit_chain(sol: &ChainSolution, length_m: f64, delta_t: f64, alpha_bulk: f64) -> Result<AlphaFit> {
    let x: Vec<f64> = sol.particles.iter().map(|p| p.x_m - p.displacement_m).collect();
    let u: Vec<f64> = sol.particles.iter().map(|p| p.displacement_m).collect();
    fit(&x, &u, length_m, sol.strain, delta_t, alpha_bulk)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn recovers_a_known_alpha_from_a_synthetic_field() {
        let (l, eps, dt, a) = (0.1, 0.02, 600.0, 11.0e-6);
        let x: Vec<f64> = (0..25).map(|i| (2 * i + 1) as f64 * l / 50.0).collect();
        let u: Vec<f64> = x
            .iter()
            .map(|&xi| {
                let (p, q) = shape(xi, l, eps, dt);
                a * p + q
            })
            .collect();
        let f = fit(&x, &u, l, eps, dt, 17.3e-6).unwrap();
        assert_relative_eq!(f.alpha_opt, a, max_relative = 1e-12);
        assert!(f.residual_m2 < 1e-30, "{}", f.residual_m2);
        // noise of zero mean leaves alpha close and a positive residual
        let noisy: Vec<f64> = u
            .iter()
            .enumerate()
            .map(|(i, v)| v + if i % 2 == 0 { 1e-7 } else { -1e-7 })
            .collect();
        let g = fit(&x, &noisy, l, eps, dt, 17.3e-6).unwrap();
        assert_relative_eq!(g.alpha_opt, a, max_relative = 0.05);
        assert!(g.residual_m2 > 0.0);
    }

    #[test]
    fn bad_input_is_refused() {
        assert!(fit(&[0.1], &[0.0], 1.0, 0.01, 0.0, 1e-5)
            .unwrap_err()
            .to_string()
            .contains("delta_t"));
        assert!(fit(&[0.1, 0.2], &[0.0], 1.0, 0.01, 10.0, 1e-5).is_err());
        assert!(fit(&[0.0, 1.0], &[0.0, -0.01], 1.0, 0.01, 10.0, 1e-5)
            .unwrap_err()
            .to_string()
            .contains("positions"));
    }
}
