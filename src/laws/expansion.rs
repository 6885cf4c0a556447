//! Thermal expansion of a particle's radius (eqs. 2.8/2.34 linear, 2.30 volumetric).

use serde::{Deserialize, Serialize};

/// How a particle's radius follows its temperature.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ExpansionLaw {
    /// R = R_ref (1 + alpha theta)  (eqs. 2.8, 2.34)
    #[default]
    Linear,
    /// R = R_ref (1 + 3 alpha theta)^(1/3)  (eq. 2.30)
    Volumetric,
    /// R = R_ref: the athermal case, mechanics decoupled from heat.
    None,
}

impl ExpansionLaw {
    /// Radius change R - R_ref and its derivative dR/dtheta, theta = T - T_ref.
    /// Returned as a change, not a radius, so that overlaps of 1e-9 R stay
    /// exact (see `contact.rs`). Outside the volumetric law's domain
    /// (1 + 3 alpha theta <= 0) the radius change saturates at -R_ref and the
    /// derivative is zero; validity checks flag such states.
    #[inline(always)]
    pub fn radius_change(self, r_ref: f64, alpha: f64, theta: f64) -> (f64, f64) {
        match self {
            ExpansionLaw::Linear => (r_ref * alpha * theta, r_ref * alpha),
            ExpansionLaw::Volumetric => {
                let x = 3.0 * alpha * theta;
                if x <= -1.0 {
                    return (-r_ref, 0.0);
                }
                // (1+x)^(1/3) - 1 without cancellation for small x.
                let l = x.ln_1p() / 3.0;
                let dr = r_ref * l.exp_m1();
                (dr, r_ref * alpha * (-2.0 * l).exp())
            }
            ExpansionLaw::None => (0.0, 0.0),
        }
    }

    /// True when this law couples the mechanics to the temperatures for a material.
    pub fn couples(self, alpha: f64) -> bool {
        self != ExpansionLaw::None && alpha != 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn linear_and_volumetric_agree_to_first_order() {
        let (dl, _) = ExpansionLaw::Linear.radius_change(1e-3, 1e-5, 1.0);
        let (dv, _) = ExpansionLaw::Volumetric.radius_change(1e-3, 1e-5, 1.0);
        // differ at second order: alpha^2 theta^2 R = 1e-13 relative to dl 1e-8: 1e-5 rel
        assert_relative_eq!(dl, dv, max_relative = 2e-5);
        assert_eq!(ExpansionLaw::None.radius_change(1e-3, 1e-5, 100.0), (0.0, 0.0));
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for law in [ExpansionLaw::Linear, ExpansionLaw::Volumetric] {
            for theta in [-300.0, 0.0, 50.0, 900.0] {
                let (r, alpha, h) = (3e-3, 250e-6, 1e-4);
                let (_, d) = law.radius_change(r, alpha, theta);
                let fd = (law.radius_change(r, alpha, theta + h).0 - law.radius_change(r, alpha, theta - h).0) / (2.0 * h);
                // central difference error ~ h^2 f''' ~ 1e-8 relative here
                assert_relative_eq!(d, fd, max_relative = 1e-7);
            }
        }
    }

    #[test]
    fn volumetric_exact_value() {
        let (dv, _) = ExpansionLaw::Volumetric.radius_change(1.0, 0.1, 1.0);
        assert_relative_eq!(1.0 + dv, 1.3f64.cbrt(), max_relative = 1e-15);
    }
}
