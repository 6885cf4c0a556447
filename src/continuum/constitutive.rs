//! The rod's local constitutive law in the variable the solver uses.
//!
//! With the EMT moduli (4.8, 4.9) the strain of a cell at stress sigma and
//! theta = T - T_ref is du/dx = (5/3) alpha_e theta - sigma/(lambda~ + 2 mu~)
//! (5.31, compression positive), and sigma/(lambda~ + 2 mu~) = c0 sigma^(2/3).
//! In the compliance strain s = c0 sigma^(2/3) every expansion model makes
//! the strain affine in s:
//!     du/dx = a(theta) - b(theta) s
//! - conventional:         a = (5/3) alpha theta,   b = 1            (4.4, 4.37)
//! - fitted alpha_f:       a = (5/3) alpha_f theta, b = 1
//! - improved first order: a = alpha theta,         b = 1            (alpha~ = 3/5 alpha)
//! - improved 5.26:        a = alpha theta,         b = (1 - alpha theta)^(-1/3)   (5.32)
//! - improved 5.25:        a = alpha theta,         b = (6/C_n)^(2/3)/c0 (1 + alpha theta)^(-1/3)
//!
//! So sigma is explicit in the strain and dsigma/dstrain -> 0 at sigma = 0
//! (the Hertz singularity) never enters the Newton matrix. The test
//! `cell_law_matches_effective_formulas` checks these against `effective.rs`.

use crate::effective::positive;
use crate::effective::{AlphaForm, ExpansionModel, OutOfDomain, THERMAL_STRAIN_FACTOR};

/// a, da/dtheta, b, db/dtheta at one cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellLaw {
    pub a: f64,
    pub da: f64,
    pub b: f64,
    pub db: f64,
}

/// The law's constants: bulk alpha, C_n and the compliance coefficient c0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawConstants {
    pub model: ExpansionModel,
    pub alpha: f64,
    pub c_n: f64,
    pub c0: f64,
}

impl LawConstants {
    /// The constants of `material` under `model` at packing phi Z
    /// (c0 from C_n and phi Z: `effective::compliance_coefficient`).
    pub fn new(model: ExpansionModel, material: &crate::Material, phi_z: f64) -> Self {
        let c_n = material.c_n();
        LawConstants {
            model,
            alpha: material.expansion_per_k,
            c_n,
            c0: crate::effective::compliance_coefficient(c_n, phi_z),
        }
    }

    pub fn at(&self, theta: f64) -> Result<CellLaw, OutOfDomain> {
        let at = self.alpha * theta;
        let lin = |al: f64, f: f64| CellLaw {
            a: f * al * theta,
            da: f * al,
            b: 1.0,
            db: 0.0,
        };
        Ok(match self.model {
            ExpansionModel::Conventional => lin(self.alpha, THERMAL_STRAIN_FACTOR),
            ExpansionModel::Fitted(af) => lin(af, THERMAL_STRAIN_FACTOR),
            ExpansionModel::Improved(AlphaForm::FirstOrder) => lin(self.alpha, 1.0),
            ExpansionModel::Improved(AlphaForm::Approx) => {
                if !positive(1.0 - at) {
                    return Err(OutOfDomain {
                        formula: "alpha~ (5.26)",
                        condition: "1 - alpha (T - T_ref) > 0",
                        state: format!("alpha (T - T_ref) = {at}"),
                    });
                }
                let b = (1.0 - at).powf(-1.0 / 3.0);
                CellLaw {
                    a: at,
                    da: self.alpha,
                    b,
                    db: self.alpha / 3.0 * b / (1.0 - at),
                }
            }
            ExpansionModel::Improved(AlphaForm::Full) => {
                if !positive(1.0 + at) {
                    return Err(OutOfDomain {
                        formula: "alpha~ (5.25)",
                        condition: "1 + alpha (T - T_ref) > 0",
                        state: format!("alpha (T - T_ref) = {at}"),
                    });
                }
                let beta = (6.0 / self.c_n).powf(2.0 / 3.0) / self.c0;
                let b = beta * (1.0 + at).powf(-1.0 / 3.0);
                CellLaw {
                    a: at,
                    da: self.alpha,
                    b,
                    db: -self.alpha / 3.0 * b / (1.0 + at),
                }
            }
        })
    }

    /// sigma from the compliance strain s >= 0.
    pub fn stress(&self, s: f64) -> f64 {
        (s.max(0.0) / self.c0).powf(1.5)
    }

    /// s from sigma >= 0.
    pub fn compliance(&self, sigma: f64) -> f64 {
        self.c0 * sigma.max(0.0).powf(2.0 / 3.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::effective::{thermal_strain_tilde, AlphaState};
    use crate::Material;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    #[test]
    fn cell_law_matches_effective_formulas() {
        let m = Material::teflon();
        let cn = m.c_n();
        for form in [AlphaForm::Full, AlphaForm::Approx, AlphaForm::FirstOrder] {
            let k = LawConstants::new(ExpansionModel::Improved(form), &m, PI);
            for (sigma, theta) in [(1e5, 10.0), (3e7, 250.0), (1e6, -100.0)] {
                let law = k.at(theta).unwrap();
                let s = k.compliance(sigma);
                let st = AlphaState {
                    alpha: m.expansion_per_k,
                    sigma,
                    theta,
                    c_n: cn,
                    phi_z: PI,
                };
                let want = thermal_strain_tilde(form, st).unwrap() - s;
                assert_relative_eq!(law.a - law.b * s, want, max_relative = 1e-12, epsilon = 1e-16);
                assert_relative_eq!(k.stress(s), sigma, max_relative = 1e-13);
                // derivatives against central differences (error ~ h^2: 1e-8 relative)
                let h = 1e-3;
                let (p, q) = (k.at(theta + h).unwrap(), k.at(theta - h).unwrap());
                assert_relative_eq!(law.da, (p.a - q.a) / (2.0 * h), max_relative = 1e-7);
                assert_relative_eq!(law.db, (p.b - q.b) / (2.0 * h), max_relative = 1e-6, epsilon = 1e-14);
            }
        }
    }
}
