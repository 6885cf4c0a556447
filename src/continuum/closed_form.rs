//! Closed forms of the rod (chapters 4-5) for T(0) = T_0, T(L0) = T_N, left
//! end fixed, right end moved in by eps L0 (compression positive, u along x,
//! u(L0) = -eps L0), theta = T - T_ref. They check the numerical rod; they are
//! not the solver.

use crate::effective::positive;
use crate::effective::{self, OutOfDomain};
use std::f64::consts::PI;

/// One loading of the closed forms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Loading {
    pub c_n: f64,
    pub phi_z: f64,
    pub alpha: f64,
    pub eps: f64,
    pub theta_0: f64,
    pub theta_n: f64,
    pub length_m: f64,
}

impl Loading {
    fn dt(&self) -> f64 {
        self.theta_n - self.theta_0
    }
    fn theta_mean(&self) -> f64 {
        0.5 * (self.theta_0 + self.theta_n)
    }
}

/// T(x) = T_0 + (T_N - T_0) x / L0 (eq. 4.5), as theta.
pub fn temperature(l: &Loading, x: f64) -> f64 {
    l.theta_0 + l.dt() * x / l.length_m
}

/// u(x) = (alpha/2)(5/3)(Delta T/L0) x^2 - [eps + (alpha/2)(5/3) Delta T] x (eqs. 4.4, 4.37),
/// with (3 lambda + 2 mu)/(lambda + 2 mu) = 5/3 of the EMT moduli; alpha is
/// the bulk one (conventional) or a fitted one.
pub fn conventional_displacement(l: &Loading, x: f64) -> f64 {
    let c = 0.5 * effective::THERMAL_STRAIN_FACTOR * l.alpha;
    c * l.dt() / l.length_m * x * x - (l.eps + c * l.dt()) * x
}

/// sigma of the conventional rod (eq. 4.6 with the EMT moduli, i.e. eq. 4.10).
pub fn conventional_stress(l: &Loading) -> Result<f64, OutOfDomain> {
    effective::emt_stress(l.c_n, l.phi_z, l.eps, l.alpha, l.theta_mean())
}

/// sigma of the improved rod with alpha~ = 3/5 alpha: (alpha theta_mean + eps) = c0 sigma^(2/3).
pub fn first_order_stress(l: &Loading) -> f64 {
    let c0 = effective::compliance_coefficient(l.c_n, l.phi_z);
    ((l.alpha * l.theta_mean() + l.eps).max(0.0) / c0).powf(1.5)
}

/// mean over the rod of f(theta) where f(theta) = (1 + c alpha theta)^(-1/3),
/// theta linear from theta_0 to theta_N: exact, with the Delta T -> 0 limit.
fn mean_cbrt_inv(alpha_c: f64, t0: f64, tn: f64) -> f64 {
    let (x0, xn) = (alpha_c * t0, alpha_c * tn);
    if (xn - x0).abs() < 1e-9 * (1.0 + x0.abs()) {
        return (1.0 + 0.5 * (x0 + xn)).powf(-1.0 / 3.0);
    }
    1.5 * ((1.0 + xn).powf(2.0 / 3.0) - (1.0 + x0).powf(2.0 / 3.0)) / (xn - x0)
}

/// sigma of the improved rod with alpha~ of 5.26 (eq. 5.34, sign-corrected as in physics.md):
/// sigma = C_n phi Z (6 pi)^(1/2) [alpha Delta T (alpha (theta_0 + theta_N) + 2 eps)
///         / (20 pi ((1 - alpha theta_0)^(2/3) - (1 - alpha theta_N)^(2/3)))]^(3/2),
/// and its Delta T -> 0 limit.
pub fn improved_approx_stress(l: &Loading) -> Result<f64, OutOfDomain> {
    for th in [l.theta_0, l.theta_n] {
        if !positive(1.0 - l.alpha * th) {
            return Err(OutOfDomain {
                formula: "sigma (5.34)",
                condition: "1 - alpha (T - T_ref) > 0",
                state: format!("alpha theta = {}", l.alpha * th),
            });
        }
    }
    let num = l.alpha * l.theta_mean() + l.eps;
    let b = mean_cbrt_inv(-l.alpha, l.theta_0, l.theta_n);
    let s = (num / b).max(0.0);
    // s = (20 pi/3) (sigma/(C_n phi Z (6 pi)^(1/2)))^(2/3)
    Ok(l.c_n * l.phi_z * (6.0 * PI).sqrt() * (3.0 * s / (20.0 * PI)).powf(1.5))
}

/// u(x) of the improved rod with 5.26 (eq. 5.33 sign-corrected):
/// u = alpha (theta_0 x + Delta T x^2/(2 L0)) - S int_0^x (1 - alpha theta)^(-1/3) dx.
pub fn improved_approx_displacement(l: &Loading, x: f64) -> Result<f64, OutOfDomain> {
    let sigma = improved_approx_stress(l)?;
    let s = 20.0 * PI / 3.0 * (sigma / (l.c_n * l.phi_z * (6.0 * PI).sqrt())).powf(2.0 / 3.0);
    let thx = temperature(l, x);
    let integral = x * mean_cbrt_inv(-l.alpha, l.theta_0, thx);
    Ok(l.alpha * (l.theta_0 * x + l.dt() * x * x / (2.0 * l.length_m)) - s * integral)
}

/// sigma of the improved rod with alpha~ of 5.25, derived like 5.34 from
/// du/dx = alpha theta - (6 sigma/C_n)^(2/3) (1 + alpha theta)^(-1/3):
/// sigma = C_n/6 [(alpha theta_mean + eps) / mean((1 + alpha theta)^(-1/3))]^(3/2),
/// mean((1 + alpha theta)^(-1/3)) = 3 ((1 + alpha theta_N)^(2/3) - (1 + alpha theta_0)^(2/3)) / (2 alpha Delta T).
/// It does not depend on phi Z: 5.25 replaces the EMT compliance by the pair law (5.19).
pub fn improved_full_stress(l: &Loading) -> Result<f64, OutOfDomain> {
    for th in [l.theta_0, l.theta_n] {
        if !positive(1.0 + l.alpha * th) {
            return Err(OutOfDomain {
                formula: "sigma (from 5.25)",
                condition: "1 + alpha (T - T_ref) > 0",
                state: format!("alpha theta = {}", l.alpha * th),
            });
        }
    }
    let num = (l.alpha * l.theta_mean() + l.eps).max(0.0);
    Ok(l.c_n / 6.0 * (num / mean_cbrt_inv(l.alpha, l.theta_0, l.theta_n)).powf(1.5))
}
