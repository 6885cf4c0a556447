//! Contact conductance (eqs. 2.9, 2.10) and the three thermal contact models
//! of section 4.5 as a factor c on it: H = c 2 a k* between particles and
//! c 4 a k for the conduction part at a wall.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ConductanceModel {
    /// Batchelor & O'Brien (eq. 4.34), c = 1: the default.
    #[default]
    BatchelorObrien,
    /// Chan & Tien (eq. 4.35), c = 0.9454.
    ChanTien,
    /// Siu & Lee (eq. 4.36), c = 0.8278.
    SiuLee,
}

impl ConductanceModel {
    /// The factor c that makes a simple cubic chain reproduce eqs. 4.34-4.36.
    pub fn factor(self) -> f64 {
        match self {
            ConductanceModel::BatchelorObrien => 1.0,
            ConductanceModel::ChanTien => 0.9454,
            ConductanceModel::SiuLee => 0.8278,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ConductanceModel::BatchelorObrien => "batchelor-obrien",
            ConductanceModel::ChanTien => "chan-tien",
            ConductanceModel::SiuLee => "siu-lee",
        }
    }
}

/// Particle-particle conductance H = c 2 a k* (eq. 2.10 with k* the harmonic mean).
#[inline]
pub fn pair(c: f64, k_star: f64, a: f64) -> f64 {
    c * 2.0 * a * k_star
}
