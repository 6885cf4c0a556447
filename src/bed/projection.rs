//! Overlap projection: the cheap relaxation of an unjammed increment.
//!
//! Until a frictionless bed jams it carries no load, and any overlap-free
//! arrangement at the new walls is an equilibrium of it (physics.md
//! section 5). The trust region (`trust_region.rs`) reaches one by
//! minimising the Hertz energy, ~100 factorised iterations per 1% of stroke
//! on the 2077 bed (docs/performance.md) because the energy is soft near
//! touching (stiffness ~ overlap^(1/2)) and contacts open and close at
//! every step. This reaches one by projecting instead: Gauss-Seidel sweeps
//! over the candidate pairs and walls, each overlapping pair pushed apart
//! along its centre line, half each, each particle in a wall pushed out of
//! it. At `over_relaxation` 1 a push ends at touching (plus `slack_rel`):
//! the least Euclidean motion the contact requires, like the trust
//! region's identity damping, and the hard-contact limit of the overdamped
//! path. Over-relaxed (SOR, default 1.95) a push overshoots, leaving the
//! pair a gap of up to 0.95 of its overlap: the arrangement reached is an
//! overlap-free one near the predictor, not the nearest. A sweep costs
//! O(pairs): ~0.1 ms at 2077 discs against ~4 ms for a trust-region
//! iteration's factorisation.
//!
//! A jammed bed has no overlap-free arrangement: its overlaps stop
//! shrinking, the projection says so (`converged: false`), and the energy
//! minimisation and Newton take over from where it stopped.

use crate::neighbors::MovingPairs;
use crate::system::{ParticleSystem, Vector, WallLoad};
use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ProjectionOptions {
    /// Most sweeps over the contacts.
    pub max_sweeps: usize,
    /// A projected contact is left open by this times its contact distance,
    /// so that round-off of the positions (~1e-16 of the box, 1e-14 of a
    /// radius) cannot leave it overlapping.
    pub slack_rel: f64,
    /// Every `stall_window` sweeps the summed overlap must be below
    /// `stall_factor` times its value at the last check; if not, the
    /// over-relaxation is halved towards 1, and below 1.2 the bed is taken
    /// as jammed (it cannot fit).
    pub stall_window: usize,
    pub stall_factor: f64,
    /// Over-relaxation of each push (1 = to touching; SOR), halved towards
    /// 1 at a stall before the bed is called jammed. The affine predictor
    /// squeezes every contact along the stroke alike and the overlaps relax
    /// like a diffusion through the bed: plain Gauss-Seidel needs ~L^2
    /// sweeps across L particles, SOR near 2 ~L. Scanned on the 2077 bed's
    /// 8% stroke: 1.87 / 1.9 / 1.93 / 1.95 / 1.96 / 1.99 took 7709 / 4847 /
    /// 2363 / 2160 / 2099 / 1973 sweeps; 2D 1e4 (5%) and 3D 2000 (12%) the
    /// same from 1.95 (docs/performance.md).
    pub over_relaxation: f64,
    /// Largest push of one contact in one sweep, relative to the smallest radius.
    pub step_cap_rel: f64,
}

impl Default for ProjectionOptions {
    fn default() -> Self {
        ProjectionOptions {
            max_sweeps: 5000,
            slack_rel: 1e-9,
            stall_window: 500,
            stall_factor: 1.0,
            over_relaxation: 1.95,
            step_cap_rel: 0.1,
        }
    }
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ProjectionReport {
    pub sweeps: usize,
    /// Candidate-pair rebuilds (a particle moved half the margin).
    pub rebuilds: usize,
    /// Stalls at which the over-relaxation was reduced.
    pub omega_cuts: usize,
    /// Largest overlap / smaller radius found by the last sweep (0 when converged).
    pub max_overlap_rel: f64,
    /// Every contact open: the bed is unjammed at these walls.
    pub converged: bool,
}

/// Projects `positions` (absolute) until no pair or wall overlaps, walls at
/// `loads`, radii `radii`; particles with `fixed[i]` do not move.
pub fn project<const D: usize>(
    sys: &ParticleSystem<D>,
    positions: &mut [Vector<D>],
    radii: &[f64],
    loads: &[WallLoad],
    fixed: &[bool],
    opts: &ProjectionOptions,
) -> ProjectionReport {
    let n = positions.len();
    let mut rep = ProjectionReport::default();
    if n == 0 {
        rep.converged = true;
        return rep;
    }
    let r_min = radii.iter().copied().fold(f64::INFINITY, f64::min);
    let margin = 0.5 * r_min;
    let planes: Vec<f64> = sys.walls.iter().zip(loads).map(|(w, l)| w.offset_ref + l.displacement_m).collect();
    // the particles within the margin of each wall, rebuilt with the pairs
    let near_walls = |x: &[Vector<D>]| -> Vec<Vec<usize>> {
        sys.walls
            .iter()
            .zip(&planes)
            .map(|(w, &plane)| {
                (0..n)
                    .filter(|&i| !fixed[i] && w.normal.dot(&x[i]) - plane < radii[i] + margin)
                    .collect()
            })
            .collect()
    };
    let mut list = MovingPairs::new(positions, radii, margin);
    let mut at_walls = near_walls(positions);
    let mut last_check = f64::INFINITY;
    let mut omega = opts.over_relaxation;
    let cap = opts.step_cap_rel * r_min;
    for sweep in 1..=opts.max_sweeps {
        rep.sweeps = sweep;
        let (mut worst, mut total) = (0.0f64, 0.0f64);
        for &(m, k) in &list.pairs {
            if fixed[m] && fixed[k] {
                continue;
            }
            let d = positions[k] - positions[m];
            let reach = radii[m] + radii[k];
            let l2 = d.norm_squared();
            if l2 >= reach * reach || l2 == 0.0 {
                continue;
            }
            let len = l2.sqrt();
            let overlap = reach - len;
            worst = worst.max(overlap / radii[m].min(radii[k]));
            total += overlap;
            // capped: a deep overlap is undone over several sweeps instead
            // of throwing a particle across its neighbours
            let push = d * ((omega * (reach * (1.0 + opts.slack_rel) - len)).min(cap) / len);
            match (fixed[m], fixed[k]) {
                (false, false) => {
                    positions[m] -= push * 0.5;
                    positions[k] += push * 0.5;
                }
                (true, _) => positions[k] += push,
                (_, true) => positions[m] -= push,
            }
        }
        for ((w, &plane), near) in sys.walls.iter().zip(&planes).zip(&at_walls) {
            for &i in near {
                let overlap = radii[i] - (w.normal.dot(&positions[i]) - plane);
                if overlap <= 0.0 {
                    continue;
                }
                worst = worst.max(overlap / radii[i]);
                total += overlap;
                positions[i] += w.normal * (omega * (overlap + opts.slack_rel * radii[i])).min(cap);
            }
        }
        rep.max_overlap_rel = worst;
        if total == 0.0 {
            // a sweep that moved nothing: every contact is open
            rep.max_overlap_rel = 0.0;
            rep.converged = true;
            return rep;
        }
        if sweep % opts.stall_window == 0 {
            if total >= opts.stall_factor * last_check {
                // over-relaxed sweeps can cycle where contacts switch:
                // relax less before calling the bed jammed
                if omega - 1.0 < 0.2 {
                    return rep;
                }
                omega = 1.0 + 0.5 * (omega - 1.0);
                rep.omega_cuts += 1;
            }
            last_check = total;
        }
        if list.refresh(positions, radii) {
            at_walls = near_walls(positions);
            rep.rebuilds += 1;
        }
    }
    rep
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Material;
    use crate::system::{Laws, Particle, Wall, WallThermal};

    /// Discs of radius `r` in a box [0, w] x [0, w] (bottom wall at y = 0).
    fn system(centres: &[[f64; 2]], r: f64, w: f64) -> (ParticleSystem<2>, Vec<WallLoad>) {
        let particles = centres
            .iter()
            .map(|c| Particle {
                position_ref: Vector::<2>::new(c[0], c[1]),
                radius_ref: r,
                material: 0,
            })
            .collect();
        let mut walls = Vec::new();
        for c in 0..2 {
            for high in [false, true] {
                let mut normal = Vector::<2>::zeros();
                normal[c] = if high { -1.0 } else { 1.0 };
                walls.push(Wall {
                    name: format!("{c}{high}"),
                    normal,
                    offset_ref: if high { -w } else { 0.0 },
                    thermal: WallThermal::Insulated,
                    candidates: Vec::new(),
                });
            }
        }
        let loads = vec![
            WallLoad {
                displacement_m: 0.0,
                temperature_k: 293.0
            };
            4
        ];
        (
            ParticleSystem::new(vec![Material::ss304()], particles, walls, Laws::default()),
            loads,
        )
    }

    fn positions(sys: &ParticleSystem<2>) -> Vec<Vector<2>> {
        sys.particles.iter().map(|p| p.position_ref).collect()
    }

    #[test]
    fn a_pair_is_pushed_apart_along_its_centre_line_half_each() {
        // 1e-3 overlap, tilted: at omega 1 both move 5e-4 along the line and
        // end touching plus the slack (round-off of 1e-16 relative)
        let (r, ov) = (1.0, 1e-3);
        let dir = Vector::<2>::new(0.6, 0.8);
        let a = Vector::<2>::new(10.0, 10.0);
        let b = a + dir * (2.0 * r - ov);
        let (sys, loads) = system(&[[a[0], a[1]], [b[0], b[1]]], r, 20.0);
        let mut x = positions(&sys);
        let opts = ProjectionOptions {
            over_relaxation: 1.0,
            ..Default::default()
        };
        let rep = project(&sys, &mut x, &[r, r], &loads, &[false, false], &opts);
        assert!(rep.converged && rep.sweeps == 2, "{rep:?}");
        let gap = (x[1] - x[0]).norm() - 2.0 * r;
        assert!((gap - 2.0 * opts.slack_rel).abs() < 1e-14, "gap {gap:e}");
        for (moved, sign) in [(x[0] - a, -1.0), (x[1] - b, 1.0)] {
            let along = dir * (sign * 0.5 * (ov + 2.0 * opts.slack_rel));
            assert!((moved - along).norm() < 1e-14, "{moved:?} vs {along:?}");
        }
        // over-relaxed the push overshoots: the gap is 0.95 of the overlap
        let mut y = positions(&sys);
        let rep = project(&sys, &mut y, &[r, r], &loads, &[false, false], &Default::default());
        assert!(rep.converged, "{rep:?}");
        let gap = (y[1] - y[0]).norm() - 2.0 * r;
        let omega = ProjectionOptions::default().over_relaxation;
        let expected = (omega - 1.0) * ov + omega * 2.0 * r * opts.slack_rel;
        assert!((gap - expected).abs() < 1e-14, "gap {gap:e}, expected {expected:e}");
    }

    #[test]
    fn a_particle_in_a_wall_is_pushed_out_and_a_fixed_one_stays() {
        let r = 1.0;
        let (sys, loads) = system(&[[5.0, 0.5], [5.0, 2.2]], r, 10.0);
        let mut x = positions(&sys);
        // uncapped: one push to touching plus the slack
        let opts = ProjectionOptions {
            over_relaxation: 1.0,
            step_cap_rel: 1.0,
            ..Default::default()
        };
        // the first disc 0.5 into the bottom wall and fixed; the second
        // overlaps it by 0.3 and takes the whole push
        let rep = project(&sys, &mut x, &[r, r], &loads, &[true, false], &opts);
        assert!(rep.converged, "{rep:?}");
        assert_eq!(x[0], Vector::<2>::new(5.0, 0.5));
        assert!((x[1][1] - (0.5 + 2.0 * (1.0 + opts.slack_rel))).abs() < 1e-14, "{x:?}");
        // free, the first leaves the wall, then pushes the second
        let mut x = positions(&sys);
        let rep = project(&sys, &mut x, &[r, r], &loads, &[false, false], &opts);
        assert!(rep.converged, "{rep:?}");
        assert!(x[0][1] >= r && (x[1] - x[0]).norm() >= 2.0 * r, "{x:?}");
    }

    #[test]
    fn a_bed_that_cannot_fit_is_reported_not_converged() {
        // three discs of radius 1 in a box 5.5 wide: they need 6
        let (sys, loads) = system(&[[1.0, 1.0], [2.8, 1.0], [4.6, 1.0]], 1.0, 5.5);
        let mut x = positions(&sys);
        let rep = project(&sys, &mut x, &[1.0; 3], &loads, &[false; 3], &Default::default());
        assert!(!rep.converged && rep.max_overlap_rel > 0.05, "{rep:?}");
        assert!(
            rep.sweeps < ProjectionOptions::default().max_sweeps,
            "the stall was not seen: {rep:?}"
        );
        assert!(x.iter().all(|p| p.iter().all(|v| v.is_finite())));
    }
}
