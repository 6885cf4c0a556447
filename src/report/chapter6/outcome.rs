//! One case's run along the stroke, and beta read off it at a given
//! top-wall stress (how two cases are compared: beta grows steeply with the
//! distance from jamming, so equal strains past a jamming point known to
//! 0.5% are not equal states).

use crate::analysis::distribution::Fit;
use crate::analysis::BedSummary;
use serde::{Deserialize, Serialize};

#[derive(Clone, Serialize, Deserialize)]
pub struct Step {
    pub eps: f64,
    /// Top-wall temperature (K).
    pub t_top: f64,
    pub s: BedSummary,
}

#[derive(Clone, Serialize, Deserialize)]
pub struct Outcome {
    pub name: String,
    pub dim: usize,
    pub t_hot: f64,
    pub seed: u64,
    pub particles: usize,
    pub phi0: f64,
    pub steps: Vec<Step>,
    /// First strain at which the bed carried load.
    pub jam: Option<f64>,
    pub cpu_s: f64,
    pub wall_s: f64,
    /// Largest scaled force and heat residuals over the increments.
    pub max_residual: (f64, f64),
    pub error: Option<String>,
}

/// A jammed state along the stroke with enough forces for a fit.
pub struct PathPoint {
    pub past_jamming: f64,
    pub stress_pa: f64,
    pub beta: Fit,
}

impl Outcome {
    /// The final state, when the case finished.
    pub fn last(&self) -> Option<&Step> {
        self.steps.last().filter(|_| self.error.is_none())
    }
    pub fn beta(&self) -> Option<Fit> {
        self.last().map(|s| s.s.force_distribution.beta_mle)
    }
    pub fn gamma(&self) -> Option<Fit> {
        self.last().map(|s| s.s.heat_distribution.power_law)
    }
    pub fn top_stress(&self, st: &Step) -> f64 {
        st.s.walls[2 * self.dim - 1].stress_pa
    }
    pub fn path(&self) -> Vec<PathPoint> {
        let j = self.jam.unwrap_or(0.0);
        self.steps
            .iter()
            .filter(|s| s.s.jammed && s.s.force_distribution.beta_mle.samples > 20 && self.top_stress(s) > 0.0)
            .map(|s| PathPoint {
                past_jamming: s.eps - j,
                stress_pa: self.top_stress(s),
                beta: s.s.force_distribution.beta_mle,
            })
            .collect()
    }
    fn stress_range(&self) -> Option<(f64, f64)> {
        let p = self.path();
        let lo = p.iter().map(|x| x.stress_pa).fold(f64::INFINITY, f64::min);
        let hi = p.iter().map(|x| x.stress_pa).fold(0.0, f64::max);
        (hi > 0.0).then_some((lo, hi))
    }
    /// beta at top-wall stress `p`, interpolated linearly in ln p between
    /// the bracketing states (None outside the path's range).
    pub fn beta_at(&self, p: f64) -> Option<Fit> {
        let path = self.path();
        if let Some(x) = path.iter().find(|x| x.stress_pa == p) {
            return Some(x.beta);
        }
        path.windows(2).find_map(|w| {
            let (a, b) = (&w[0], &w[1]);
            let (lo, hi) = (a.stress_pa.min(b.stress_pa), a.stress_pa.max(b.stress_pa));
            if !(p >= lo && p <= hi && hi > lo) {
                return None;
            }
            let s = (p / a.stress_pa).ln() / (b.stress_pa / a.stress_pa).ln();
            Some(Fit {
                value: a.beta.value + s * (b.beta.value - a.beta.value),
                std_error: a.beta.std_error + s * (b.beta.std_error - a.beta.std_error),
                samples: a.beta.samples.min(b.beta.samples),
            })
        })
    }
}

/// The largest top-wall stress every one of `cases` reaches along its
/// jammed path (None when their ranges do not overlap).
pub fn common_stress(cases: &[&Outcome]) -> Option<f64> {
    let r: Vec<(f64, f64)> = cases.iter().map(|c| c.stress_range()).collect::<Option<_>>()?;
    let lo = r.iter().map(|x| x.0).fold(0.0, f64::max);
    let hi = r.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
    (hi >= lo && !r.is_empty()).then_some(hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::distribution::ForceDistribution;
    use crate::analysis::WallSummary;

    fn step(eps: f64, stress: f64, beta: f64) -> Step {
        let wall = |name: &str, stress_pa: f64| WallSummary {
            name: name.into(),
            force_n: 0.0,
            stress_pa,
            heat_w: 0.0,
            contacts: 1,
        };
        let s = BedSummary {
            particles: 10,
            rattlers: 0,
            jammed: true,
            contacts: 20,
            coordination: 4.0,
            packing_fraction: 0.85,
            walls: vec![wall("left", 0.0), wall("right", 0.0), wall("bottom", stress), wall("top", stress)],
            heat_balance_w: 0.0,
            force_balance_rel: 0.0,
            force_distribution: ForceDistribution {
                beta_mle: Fit {
                    value: beta,
                    std_error: 0.1 * beta,
                    samples: 100,
                },
                ..Default::default()
            },
            heat_distribution: Default::default(),
            mean_temperature_k: 293.0,
        };
        Step { eps, t_top: 293.0, s }
    }

    fn outcome(points: &[(f64, f64, f64)]) -> Outcome {
        Outcome {
            name: "t".into(),
            dim: 2,
            t_hot: 293.0,
            seed: 1,
            particles: 10,
            phi0: 0.7,
            steps: points.iter().map(|&(e, p, b)| step(e, p, b)).collect(),
            jam: Some(points[0].0),
            cpu_s: 0.0,
            wall_s: 0.0,
            max_residual: (0.0, 0.0),
            error: None,
        }
    }

    #[test]
    fn beta_is_interpolated_in_log_stress_and_not_extrapolated() {
        let o = outcome(&[(0.1, 1e6, 1.0), (0.105, 1e8, 3.0)]);
        // halfway in ln p: 1e7 -> halfway in beta (exact in f64 up to rounding)
        let b = o.beta_at(1e7).unwrap();
        assert!((b.value - 2.0).abs() < 1e-12, "{}", b.value);
        assert!(o.beta_at(1e5).is_none() && o.beta_at(2e8).is_none());
        assert_eq!(o.beta_at(1e8).unwrap().value, 3.0);
    }

    #[test]
    fn the_common_stress_is_the_largest_both_reach() {
        let a = outcome(&[(0.1, 1e6, 1.0), (0.105, 1e8, 3.0)]);
        let b = outcome(&[(0.1, 2e6, 1.0), (0.105, 5e7, 3.0)]);
        assert_eq!(common_stress(&[&a, &b]), Some(5e7));
        let c = outcome(&[(0.1, 2e8, 1.0), (0.105, 5e8, 3.0)]);
        assert_eq!(common_stress(&[&a, &c]), None);
    }
}
