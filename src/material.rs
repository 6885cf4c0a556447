//! Particle materials: elastic, thermal and expansion properties (table 3.1),
//! the three presets and user-defined materials from TOML.

use crate::error::{check_range, Error, Result};
use serde::{Deserialize, Serialize};

/// An isotropic, linear elastic, heat-conducting material.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Name used in reports and the CLI.
    pub name: String,
    /// Young's modulus E (Pa).
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio nu.
    pub poisson_ratio: f64,
    /// Thermal conductivity k (W/mK).
    pub conductivity_w_per_mk: f64,
    /// Linear thermal expansion coefficient alpha (1/K).
    pub expansion_per_k: f64,
    /// Highest temperature at which the properties are trusted (K): past it a
    /// solution is flagged, not refused (e.g. teflon softens near 600 K).
    #[serde(default = "default_max_temperature")]
    pub max_temperature_k: f64,
}

fn default_max_temperature() -> f64 {
    f64::INFINITY
}

/// Names of the built-in presets.
pub const PRESETS: [&str; 3] = ["ss304", "aluminium", "teflon"];

impl Material {
    /// SS304 stainless steel (table 3.1).
    pub fn ss304() -> Self {
        Material {
            name: "ss304".into(),
            youngs_modulus_pa: 193e9,
            poisson_ratio: 0.29,
            conductivity_w_per_mk: 15.0,
            expansion_per_k: 17.3e-6,
            max_temperature_k: 1670.0, // solidus of 304
        }
    }

    /// Aluminium (table 3.1).
    pub fn aluminium() -> Self {
        Material {
            name: "aluminium".into(),
            youngs_modulus_pa: 62e9,
            poisson_ratio: 0.33,
            conductivity_w_per_mk: 243.0,
            expansion_per_k: 23.6e-6,
            max_temperature_k: 933.0, // melting point
        }
    }

    /// PTFE, teflon (table 3.1).
    pub fn teflon() -> Self {
        Material {
            name: "teflon".into(),
            youngs_modulus_pa: 2.25e9,
            poisson_ratio: 0.33,
            conductivity_w_per_mk: 0.5,
            expansion_per_k: 250e-6,
            max_temperature_k: 600.0, // melts near 600 K
        }
    }

    /// A preset by name (`ss304`, `aluminium`/`aluminum`, `teflon`/`ptfe`).
    pub fn preset(name: &str) -> Result<Self> {
        match name.to_ascii_lowercase().as_str() {
            "ss304" => Ok(Self::ss304()),
            "aluminium" | "aluminum" => Ok(Self::aluminium()),
            "teflon" | "ptfe" => Ok(Self::teflon()),
            _ => Err(Error::Unknown {
                what: "material".into(),
                name: name.into(),
                known: PRESETS.join(", "),
            }),
        }
    }

    /// Parses one material from TOML text (the fields of [`Material`]) and validates it.
    pub fn from_toml(text: &str) -> Result<Self> {
        let m: Material = toml::from_str(text).map_err(|e| Error::Parse {
            file: "material".into(),
            message: e.to_string(),
        })?;
        m.validate()?;
        Ok(m)
    }

    /// Checks every property against its physical range.
    pub fn validate(&self) -> Result<()> {
        let p = |f: &str| format!("material.{f}");
        check_range(&p("youngs_modulus_pa"), self.youngs_modulus_pa, 0.0, false, f64::MAX, true)?;
        check_range(&p("poisson_ratio"), self.poisson_ratio, 0.0, true, 0.5, false)?;
        check_range(&p("conductivity_w_per_mk"), self.conductivity_w_per_mk, 0.0, false, f64::MAX, true)?;
        check_range(&p("expansion_per_k"), self.expansion_per_k, 0.0, true, 1e-2, true)?;
        if self.max_temperature_k.is_nan() || self.max_temperature_k <= 0.0 {
            return Err(Error::invalid(&p("max_temperature_k"), self.max_temperature_k, "> 0"));
        }
        Ok(())
    }

    /// Plane-strain modulus E/(1 - nu^2), the material's share of E* (eq. 2.6).
    pub fn plane_modulus(&self) -> f64 {
        self.youngs_modulus_pa / (1.0 - self.poisson_ratio * self.poisson_ratio)
    }

    /// C_n = 2E/(1 - nu^2) of the effective-medium theory (section 4).
    pub fn c_n(&self) -> f64 {
        2.0 * self.plane_modulus()
    }
}

/// Effective modulus of a pair, E* = ((1-nu_m^2)/E_m + (1-nu_n^2)/E_n)^-1 (eq. 2.6).
pub fn pair_modulus(m: &Material, n: &Material) -> f64 {
    1.0 / (1.0 / m.plane_modulus() + 1.0 / n.plane_modulus())
}

/// Harmonic-mean conductivity k* = 2 k_m k_n / (k_m + k_n) (physics.md on eq. 2.11).
pub fn pair_conductivity(m: &Material, n: &Material) -> f64 {
    let (a, b) = (m.conductivity_w_per_mk, n.conductivity_w_per_mk);
    2.0 * a * b / (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid() {
        for p in PRESETS {
            Material::preset(p).unwrap().validate().unwrap();
        }
    }

    #[test]
    fn unknown_preset_names_the_known_ones() {
        let e = Material::preset("gold").unwrap_err().to_string();
        assert!(e.contains("gold") && e.contains("ss304"), "{e}");
    }

    #[test]
    fn bad_poisson_ratio_is_rejected_with_field_and_range() {
        let mut m = Material::ss304();
        m.poisson_ratio = 0.5;
        let e = m.validate().unwrap_err().to_string();
        assert!(e.contains("poisson_ratio") && e.contains("0.5"), "{e}");
        m.poisson_ratio = f64::NAN;
        assert!(m.validate().is_err());
    }

    #[test]
    fn toml_material_round_trip_and_unknown_key() {
        let t = "name = 'x'\nyoungs_modulus_pa = 1e9\npoisson_ratio = 0.3\nconductivity_w_per_mk = 1.0\nexpansion_per_k = 1e-5\n";
        let m = Material::from_toml(t).unwrap();
        assert_eq!(m.max_temperature_k, f64::INFINITY);
        let e = Material::from_toml(&format!("{t}colour = 'red'\n")).unwrap_err().to_string();
        assert!(e.contains("colour"), "{e}");
    }

    #[test]
    fn equal_materials_give_k_star_equal_k() {
        let m = Material::ss304();
        assert!((pair_conductivity(&m, &m) - 15.0).abs() < 1e-12);
        assert!((pair_modulus(&m, &m) - m.plane_modulus() / 2.0).abs() < 1e-3);
    }
}
