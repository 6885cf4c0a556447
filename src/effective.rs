//! Effective properties of a granular bed for the continuum (chapters 4-5):
//! C_n, the effective-medium moduli (4.7-4.9) for either packing-fraction
//! definition (4.11, 4.13) and any coordination number, the effective
//! conductivity of the three thermal contact models (4.34-4.36), the EMT
//! stress (4.10) and the effective thermal expansion alpha~ (5.25, 5.26 and
//! its first-order form 3/5 alpha).
//!
//! Signs: compression positive (sigma > 0), theta = T - T_ref. Every formula
//! checks its domain and returns [`OutOfDomain`] naming the formula and the
//! condition when a state falls outside it; none returns NaN.

use crate::error::{Error, Result};
use crate::laws::ConductanceModel;
use crate::material::Material;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A state outside a formula's domain.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{formula}: {condition} does not hold ({state})")]
pub struct OutOfDomain {
    pub formula: &'static str,
    pub condition: &'static str,
    pub state: String,
}

/// x > 0, false for NaN (domain checks must refuse NaN).
pub(crate) fn positive(x: f64) -> bool {
    x > 0.0
}

/// x >= 0, false for NaN.
pub(crate) fn non_negative(x: f64) -> bool {
    x >= 0.0
}

fn out(formula: &'static str, condition: &'static str, state: String) -> OutOfDomain {
    OutOfDomain { formula, condition, state }
}

/// C_n = 4 mu/(1 - nu) = 2E/(1 - nu^2) (eq. 4.7).
pub fn c_n(m: &Material) -> f64 {
    m.c_n()
}

/// Which packing fraction the effective medium uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum PackingDefinition {
    /// phi = pi/6, the simple cubic reference cell (eq. 4.11): the default.
    #[default]
    Reference,
    /// phi = pi/(6 (1 - eps)), the cell shrunk by the compaction (eq. 4.13).
    Compacted,
}

/// The effective medium: a packing-fraction definition and a coordination number Z.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Packing {
    pub definition: PackingDefinition,
    /// Coordination number Z (6 for simple cubic).
    pub coordination: f64,
}

impl Default for Packing {
    fn default() -> Self {
        Packing {
            definition: PackingDefinition::Reference,
            coordination: 6.0,
        }
    }
}

impl Packing {
    pub fn validate(&self) -> Result<()> {
        crate::error::check_range("coordination", self.coordination, 0.0, false, 1e3, true)?;
        Ok(())
    }

    /// phi (4.11 or 4.13) at compaction ratio eps (only 4.13 uses it; eps < 1).
    pub fn fraction(&self, eps: f64) -> std::result::Result<f64, OutOfDomain> {
        match self.definition {
            PackingDefinition::Reference => Ok(PI / 6.0),
            PackingDefinition::Compacted => {
                if eps.is_finite() && eps < 1.0 {
                    Ok(PI / (6.0 * (1.0 - eps)))
                } else {
                    Err(out("packing fraction (4.13)", "eps < 1", format!("eps = {eps}")))
                }
            }
        }
    }

    /// phi Z.
    pub fn phi_z(&self, eps: f64) -> std::result::Result<f64, OutOfDomain> {
        Ok(self.fraction(eps)? * self.coordination)
    }
}

fn check_stress(formula: &'static str, sigma: f64) -> std::result::Result<(), OutOfDomain> {
    if sigma.is_finite() && sigma >= 0.0 {
        Ok(())
    } else {
        Err(out(
            formula,
            "sigma >= 0 (a granular bed carries no tension)",
            format!("sigma = {sigma} Pa"),
        ))
    }
}

/// lambda~ + 2 mu~ = 3/(20 pi) C_n (phi Z)^(2/3) (6 pi sigma / C_n)^(1/3) (eq. 4.8).
pub fn p_wave_modulus(cn: f64, phi_z: f64, sigma: f64) -> std::result::Result<f64, OutOfDomain> {
    check_stress("lambda~ + 2 mu~ (4.8)", sigma)?;
    Ok(3.0 / (20.0 * PI) * cn * phi_z.powf(2.0 / 3.0) * (6.0 * PI * sigma / cn).cbrt())
}

/// 3 lambda~ + 2 mu~ = 1/(4 pi) C_n (phi Z)^(2/3) (6 pi sigma / C_n)^(1/3) (eq. 4.9).
pub fn thermal_modulus(cn: f64, phi_z: f64, sigma: f64) -> std::result::Result<f64, OutOfDomain> {
    check_stress("3 lambda~ + 2 mu~ (4.9)", sigma)?;
    Ok(1.0 / (4.0 * PI) * cn * phi_z.powf(2.0 / 3.0) * (6.0 * PI * sigma / cn).cbrt())
}

/// (3 lambda~ + 2 mu~)/(lambda~ + 2 mu~) = 5/3 for every state (4.8, 4.9): the
/// factor that turns alpha theta into the rod's thermal strain.
pub const THERMAL_STRAIN_FACTOR: f64 = 5.0 / 3.0;

/// The EMT compliance sigma/(lambda~ + 2 mu~) = c0 sigma^(2/3), with
/// c0 = (20 pi/3) (C_n phi Z (6 pi)^(1/2))^(-2/3) (from 4.8): the
/// mechanical strain of the rod, finite and exact at sigma = 0.
pub fn compliance_coefficient(cn: f64, phi_z: f64) -> f64 {
    20.0 * PI / 3.0 * (cn * phi_z * (6.0 * PI).sqrt()).powf(-2.0 / 3.0)
}

/// Effective conductivity k~ = c k (6 sigma / C_n)^(1/3) (eqs. 4.34-4.36, c per model).
pub fn conductivity(model: ConductanceModel, k: f64, cn: f64, sigma: f64) -> std::result::Result<f64, OutOfDomain> {
    check_stress("k~ (4.34-4.36)", sigma)?;
    Ok(model.factor() * k * (6.0 * sigma / cn).cbrt())
}

/// a/R_ref = (6 sigma / C_n)^(1/3) of a simple cubic bed (section 4).
pub fn contact_ratio(cn: f64, sigma: f64) -> f64 {
    (6.0 * sigma.max(0.0) / cn).cbrt()
}

/// The EMT stress of the conventional continuum (eq. 4.10):
/// sigma = phi Z C_n (3/(32 pi^2))^(1/2) |-3/5 eps - alpha (theta_mean)|^(3/2),
/// with eps > 0 in compaction and theta_mean = (T_N + T_0)/2 - T_ref. The
/// printed absolute value would turn a tensile state into a compressive one;
/// here a state where 3/5 eps + alpha theta_mean < 0 (the walls pulled apart
/// farther than the bed expands) is outside the domain.
pub fn emt_stress(cn: f64, phi_z: f64, eps: f64, alpha: f64, theta_mean: f64) -> std::result::Result<f64, OutOfDomain> {
    let x = 0.6 * eps + alpha * theta_mean;
    if !non_negative(x) {
        return Err(out(
            "EMT stress (4.10)",
            "3/5 eps + alpha theta_mean >= 0 (compression)",
            format!("eps = {eps}, alpha theta_mean = {}", alpha * theta_mean),
        ));
    }
    Ok(phi_z * cn * (3.0 / (32.0 * PI * PI)).sqrt() * x.powf(1.5))
}

/// Which form of the effective thermal expansion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum AlphaForm {
    /// Eq. 5.25, from equating the pair stress (5.19) and the EMT stress.
    Full,
    /// Eq. 5.26, the dissertation's approximation (and what 5.32-5.34 use): the default.
    #[default]
    Approx,
    /// The first-order term 3/5 alpha (section 5.2).
    FirstOrder,
}

impl AlphaForm {
    pub fn name(self) -> &'static str {
        match self {
            AlphaForm::Full => "full",
            AlphaForm::Approx => "approx",
            AlphaForm::FirstOrder => "first-order",
        }
    }
}

/// One state at which alpha~ is evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlphaState {
    /// Bulk alpha (1/K).
    pub alpha: f64,
    /// sigma (Pa, compression positive).
    pub sigma: f64,
    /// theta = T - T_ref (K).
    pub theta: f64,
    pub c_n: f64,
    pub phi_z: f64,
}

/// The thermal strain of the improved rod, (5/3) alpha~ theta, for a form:
/// finite at theta = 0 where alpha~ of 5.25 is not (see [`alpha_tilde`]).
/// From 5.25: alpha theta + (20 pi/3) (sigma/C_n)^(2/3) [(phi Z (6 pi)^(1/2))^(-2/3)
///            - 3/(20 pi) (6/(1 + alpha theta)^(1/2))^(2/3)];
/// from 5.26: alpha theta + (20 pi/3) (sigma/(C_n phi Z (6 pi)^(1/2)))^(2/3) [1 - (1 - alpha theta)^(-1/3)];
/// first order: alpha theta.
pub fn thermal_strain_tilde(form: AlphaForm, s: AlphaState) -> std::result::Result<f64, OutOfDomain> {
    check_stress("alpha~", s.sigma)?;
    let at = s.alpha * s.theta;
    match form {
        AlphaForm::FirstOrder => Ok(at),
        AlphaForm::Approx => {
            if !positive(1.0 - at) {
                return Err(out(
                    "alpha~ (5.26)",
                    "1 - alpha (T - T_ref) > 0",
                    format!("alpha (T - T_ref) = {at}"),
                ));
            }
            let comp = compliance_coefficient(s.c_n, s.phi_z) * s.sigma.powf(2.0 / 3.0);
            // 1 - (1 - x)^(-1/3) = -expm1(-ln(1 - x)/3), exact for small x
            Ok(at + comp * (-(-(-at).ln_1p() / 3.0).exp_m1()))
        }
        AlphaForm::Full => {
            if !positive(1.0 + at) {
                return Err(out(
                    "alpha~ (5.25)",
                    "1 + alpha (T - T_ref) > 0",
                    format!("alpha (T - T_ref) = {at}"),
                ));
            }
            let comp = compliance_coefficient(s.c_n, s.phi_z) * s.sigma.powf(2.0 / 3.0);
            let pair = (6.0 * s.sigma / s.c_n).powf(2.0 / 3.0) * (1.0 + at).powf(-1.0 / 3.0);
            Ok(at + comp - pair)
        }
    }
}

/// alpha~ itself (1/K): [`thermal_strain_tilde`] / (5/3 theta).
/// At theta = 0 the first-order and 5.26 forms take their limits (3/5 alpha and
/// 3/5 alpha - (4 pi/3) alpha (sigma/(C_n phi Z (6 pi)^(1/2)))^(2/3)); 5.25 has a
/// pole there whenever sigma > 0 (its bracket does not vanish), which is out of its domain.
pub fn alpha_tilde(form: AlphaForm, s: AlphaState) -> std::result::Result<f64, OutOfDomain> {
    if s.theta != 0.0 {
        return Ok(thermal_strain_tilde(form, s)? / (THERMAL_STRAIN_FACTOR * s.theta));
    }
    check_stress("alpha~", s.sigma)?;
    match form {
        AlphaForm::FirstOrder => Ok(0.6 * s.alpha),
        AlphaForm::Approx => {
            let x = (s.sigma / (s.c_n * s.phi_z * (6.0 * PI).sqrt())).powf(2.0 / 3.0);
            Ok(0.6 * s.alpha - 4.0 * PI / 3.0 * s.alpha * x)
        }
        AlphaForm::Full => {
            if s.sigma == 0.0 {
                Ok(0.6 * s.alpha)
            } else {
                Err(out(
                    "alpha~ (5.25)",
                    "T != T_ref when sigma > 0 (5.25 has a pole at T = T_ref)",
                    format!("sigma = {} Pa", s.sigma),
                ))
            }
        }
    }
}

/// The expansion the continuum rod uses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExpansionModel {
    /// Bulk alpha in the conventional continuum (4.4-4.6, 4.10).
    Conventional,
    /// alpha~ of chapter 5 in one of its forms.
    Improved(AlphaForm),
    /// A given alpha (1/K) in the conventional law, e.g. alpha_opt of section 4.6.
    Fitted(f64),
}

impl ExpansionModel {
    pub fn validate(&self) -> Result<()> {
        if let ExpansionModel::Fitted(a) = *self {
            crate::error::check_range("alpha", a, -1e-2, true, 1e-2, true)?;
        }
        Ok(())
    }

    pub fn name(&self) -> String {
        match self {
            ExpansionModel::Conventional => "conventional".into(),
            ExpansionModel::Improved(f) => format!("improved ({})", f.name()),
            ExpansionModel::Fitted(a) => format!("fitted (alpha = {a:.4e} 1/K)"),
        }
    }
}

impl From<OutOfDomain> for Error {
    fn from(e: OutOfDomain) -> Self {
        Error::invalid(e.formula, e.state, e.condition)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn state(alpha: f64, sigma: f64, theta: f64) -> AlphaState {
        AlphaState {
            alpha,
            sigma,
            theta,
            c_n: Material::ss304().c_n(),
            phi_z: PI,
        }
    }

    #[test]
    fn moduli_ratio_is_five_thirds_and_compliance_matches() {
        let cn = Material::ss304().c_n();
        for sigma in [1.0, 1e5, 3e8] {
            let m = p_wave_modulus(cn, PI, sigma).unwrap();
            let t = thermal_modulus(cn, PI, sigma).unwrap();
            assert_relative_eq!(t / m, THERMAL_STRAIN_FACTOR, max_relative = 1e-14);
            assert_relative_eq!(
                sigma / m,
                compliance_coefficient(cn, PI) * sigma.powf(2.0 / 3.0),
                max_relative = 1e-13
            );
        }
    }

    #[test]
    fn emt_stress_is_the_isothermal_inverse_of_the_compliance() {
        // eps = sigma/(lambda~ + 2 mu~) at theta = 0 must give back 4.10
        let cn = Material::ss304().c_n();
        for eps in [1e-4, 0.005, 0.1] {
            let sigma = emt_stress(cn, PI, eps, 0.0, 0.0).unwrap();
            assert_relative_eq!(compliance_coefficient(cn, PI) * sigma.powf(2.0 / 3.0), eps, max_relative = 1e-13);
        }
        // simple cubic EMT: sigma/eps^1.5 = C_n (0.02025)^(1/2) = 0.1423 C_n vs the chain's C_n/6
        let r = emt_stress(cn, PI, 0.01, 0.0, 0.0).unwrap() / (cn / 6.0 * 0.01f64.powf(1.5));
        assert_relative_eq!(r, 6.0 * 0.02025f64.sqrt(), max_relative = 1e-12);
    }

    #[test]
    fn alpha_tilde_limits_of_section_5_3() {
        let a = 17.3e-6;
        // alpha -> 0: 5.26 and first order vanish, the rod goes back to the EMT result
        for f in [AlphaForm::Approx, AlphaForm::FirstOrder] {
            assert!(alpha_tilde(f, state(1e-14, 1e7, 600.0)).unwrap().abs() < 1e-13);
        }
        // Delta T -> 0 (theta -> 0): 5.26 tends continuously to its limit
        let lim = alpha_tilde(AlphaForm::Approx, state(a, 1e7, 0.0)).unwrap();
        let near = alpha_tilde(AlphaForm::Approx, state(a, 1e7, 1e-6)).unwrap();
        // the next term is O(alpha theta) relative: 1e-11
        assert_relative_eq!(near, lim, max_relative = 1e-9);
        // sigma -> 0: every form is 3/5 alpha
        for f in [AlphaForm::Approx, AlphaForm::FirstOrder, AlphaForm::Full] {
            assert_relative_eq!(alpha_tilde(f, state(a, 0.0, 300.0)).unwrap(), 0.6 * a, max_relative = 1e-14);
        }
    }

    #[test]
    fn full_form_reproduces_the_pair_law_5_19() {
        // with 5.25 the rod's strain alpha theta - (6 sigma/C_n)^(2/3)(1 + alpha theta)^(-1/3) inverts 5.19
        let s = state(17.3e-6, 2e7, 800.0);
        let strain = thermal_strain_tilde(AlphaForm::Full, s).unwrap() - compliance_coefficient(s.c_n, s.phi_z) * s.sigma.powf(2.0 / 3.0);
        let at = s.alpha * s.theta;
        let eps_mn = -strain;
        let sigma_519 = s.c_n / 6.0 * (1.0 + at).sqrt() * (at + eps_mn).powf(1.5);
        assert_relative_eq!(sigma_519, s.sigma, max_relative = 1e-12);
    }

    #[test]
    fn domains_are_reported_not_nan() {
        let e = alpha_tilde(AlphaForm::Approx, state(1e-3, 1e6, 1000.0)).unwrap_err();
        assert!(e.to_string().contains("5.26") && e.to_string().contains("1 - alpha"), "{e}");
        let e = alpha_tilde(AlphaForm::Full, state(1e-3, 1e6, 0.0)).unwrap_err();
        assert!(e.to_string().contains("pole"), "{e}");
        assert!(p_wave_modulus(1e11, PI, -1.0).unwrap_err().to_string().contains("sigma >= 0"));
        assert!(conductivity(ConductanceModel::SiuLee, 1.0, 1e11, f64::NAN).is_err());
        assert!(emt_stress(1e11, PI, -0.1, 1e-5, 10.0).is_err());
        let p = Packing {
            definition: PackingDefinition::Compacted,
            coordination: 6.0,
        };
        assert!(p.fraction(1.0).is_err());
        assert_relative_eq!(p.fraction(0.1).unwrap(), PI / 5.4, max_relative = 1e-15);
    }

    #[test]
    fn conductivity_models_scale_by_their_factors() {
        let cn = Material::ss304().c_n();
        let b = conductivity(ConductanceModel::BatchelorObrien, 15.0, cn, 1e7).unwrap();
        assert_relative_eq!(b, 15.0 * contact_ratio(cn, 1e7), max_relative = 1e-15);
        assert_relative_eq!(
            conductivity(ConductanceModel::ChanTien, 15.0, cn, 1e7).unwrap(),
            0.9454 * b,
            max_relative = 1e-15
        );
        assert_relative_eq!(
            conductivity(ConductanceModel::SiuLee, 15.0, cn, 1e7).unwrap(),
            0.8278 * b,
            max_relative = 1e-15
        );
    }
}
