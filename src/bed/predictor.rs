//! The predictor of a load increment: how far each particle is moved before
//! the relaxation starts.
//!
//! - [`Predictor::Affine`]: every coordinate along an axis is mapped from the
//!   current [low wall, high wall] interval to the target one.
//! - [`Predictor::Extrapolated`] (default): after an unjammed increment, the
//!   affine part plus that increment's non-affine motion (its motion less
//!   its own affine part), scaled by the projection of this increment's wall step on the
//!   last one (clamped to [0, 1]: a first increment, a heating-only one or a
//!   reversed one gets the affine predictor alone). A floppy bed's
//!   non-affine motion per 1% increment is as large as the affine part
//!   (rms 0.14-0.44 R) and correlated between increments (0.6-0.9), so the
//!   trust region starts nearer its answer (docs/performance.md, "Beds").
//!   Each particle's extrapolated share is capped at 0.5 R_min: two
//!   particles whose centres are at least 2 R_min apart, moved by at most
//!   0.5 R_min each, keep the sign of their centre vector (d' . d >=
//!   |d| (|d| - R_min) > 0), so no particle is predicted through another.
//!
//! The increments are formed from the walls' moves and the last motion
//! (small), so that committing them keeps the overlaps exact.

use super::Bed;
use crate::system::{Vector, WallLoad};
use serde::Serialize;

/// How a load increment's particles are moved before the relaxation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Predictor {
    /// The walls' increments spread affinely through the box.
    Affine,
    /// Affine plus the last increment's non-affine motion (the default).
    Extrapolated,
}

/// Largest extrapolated motion of one particle, relative to the smallest radius (module comment).
pub const EXTRAPOLATION_CAP_REL: f64 = 0.5;

/// What the last converged increment did: each particle's non-affine
/// motion and each wall's displacement step.
#[derive(Debug, Clone)]
pub struct History<const D: usize> {
    nonaffine: Vec<Vector<D>>,
    wall_step: Vec<f64>,
}

impl<const D: usize> History<D> {
    /// The history of an increment that moved the particles from `start` to
    /// `end` (total displacements) with the affine predictor `affine` and
    /// the wall displacement steps `wall_step`.
    pub fn new(start: &[Vector<D>], end: &[Vector<D>], affine: &[Vector<D>], wall_step: Vec<f64>) -> Self {
        let nonaffine = end.iter().zip(start).zip(affine).map(|((e, s), a)| e - s - a).collect();
        History { nonaffine, wall_step }
    }

    /// The factor of the last non-affine motion for an increment with the
    /// walls' displacement steps `wall_step`: its projection on the last
    /// step, clamped to [0, 1].
    pub fn ratio(&self, wall_step: &[f64]) -> f64 {
        let last: f64 = self.wall_step.iter().map(|x| x * x).sum();
        if last.is_nan() || last <= 0.0 || wall_step.len() != self.wall_step.len() {
            return 0.0;
        }
        let dot: f64 = self.wall_step.iter().zip(wall_step).map(|(a, b)| a * b).sum();
        (dot / last).clamp(0.0, 1.0)
    }

    /// `affine` plus the scaled last non-affine motion, each particle's
    /// share capped at `cap` (m).
    pub fn extrapolate(&self, affine: &[Vector<D>], wall_step: &[f64], cap: f64) -> Vec<Vector<D>> {
        let ratio = self.ratio(wall_step);
        if ratio == 0.0 || self.nonaffine.len() != affine.len() {
            return affine.to_vec();
        }
        affine
            .iter()
            .zip(&self.nonaffine)
            .map(|(a, na)| {
                let v = na * ratio;
                let l = v.norm();
                if l > cap {
                    a + v * (cap / l)
                } else {
                    a + v
                }
            })
            .collect()
    }
}

impl<const D: usize> Bed<D> {
    /// Affine predictor: every coordinate along axis c is mapped from the
    /// current [low wall, high wall] interval to the target one. Returns the
    /// displacement increments, formed from the walls' moves (small) so that
    /// committing them keeps the overlaps exact.
    pub(super) fn affine_prediction(&self, to: &[WallLoad]) -> Vec<Vector<D>> {
        let pos = self.positions();
        let mut du = vec![Vector::<D>::zeros(); pos.len()];
        for c in 0..D {
            let (lo, hi) = (2 * c, 2 * c + 1);
            let lo0 = self.wall_coordinate(lo, &self.loads[lo]);
            let hi0 = self.wall_coordinate(hi, &self.loads[hi]);
            // wall coordinate = (offset_ref + displacement) / normal[c], normal = +-1
            let d_lo = (to[lo].displacement_m - self.loads[lo].displacement_m) / self.system.walls[lo].normal[c];
            let d_hi = (to[hi].displacement_m - self.loads[hi].displacement_m) / self.system.walls[hi].normal[c];
            if d_lo == 0.0 && d_hi == 0.0 {
                continue;
            }
            let rate = (d_hi - d_lo) / (hi0 - lo0);
            for (u, x) in du.iter_mut().zip(&pos) {
                u[c] = d_lo + (x[c] - lo0) * rate;
            }
        }
        du
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extrapolation_scales_caps_and_ignores_reversed_steps() {
        let v = |x: f64, y: f64| Vector::<2>::new(x, y);
        let start = vec![v(0.0, 0.0), v(1.0, 1.0)];
        let affine = vec![v(0.0, -1.0), v(0.0, -2.0)];
        let end = vec![v(0.5, -1.0), v(1.0 + 3.0, 1.0 - 2.0)];
        let h = History::new(&start, &end, &affine, vec![0.0, 0.0, 0.0, -2.0]);
        // non-affine motion: (0.5, 0) and (3, 0)
        let now = vec![v(0.0, -0.5), v(0.0, -1.0)];
        let p = h.extrapolate(&now, &[0.0, 0.0, 0.0, -1.0], 1.0);
        // half the last wall step: half the non-affine motion, the second capped at 1
        assert!((p[0] - v(0.25, -0.5)).norm() < 1e-15, "{:?}", p[0]);
        assert!((p[1] - v(1.0, -1.0)).norm() < 1e-15, "{:?}", p[1]);
        // a reversed step, a heating-only step and a longer one
        assert_eq!(h.ratio(&[0.0, 0.0, 0.0, 1.0]), 0.0);
        assert_eq!(h.ratio(&[0.0; 4]), 0.0);
        assert_eq!(h.ratio(&[0.0, 0.0, 0.0, -4.0]), 1.0);
        assert_eq!(h.extrapolate(&now, &[0.0, 0.0, 0.0, 1.0], 1.0), now);
    }
}
