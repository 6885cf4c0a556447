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
    /// Most sweeps over the contacts for a bed up to `reference_width`
    /// particles across, and (L / reference_width)^2 times this for a
    /// bed L = N^(1/D) across: the sweeps of an unjammed increment grow
    /// with L, by more than L as the bed nears jamming (2D at omega 1.99,
    /// L = 316: 1674, 21 002, 46 312 sweeps at 3, 4, 5% of stroke), and
    /// the trust region that takes over at the cap costs far more there.
    /// A bed that cannot fit is caught by the stall test, not the cap.
    pub max_sweeps: usize,
    /// The width (particles across) at which `max_sweeps` and
    /// `over_relaxation` were tuned: the 2077 bed is 46 across.
    pub reference_width: f64,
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
    /// sweeps across L particles, SOR near its optimum ~L. The optimum of a
    /// Laplacian, 2 - 2 pi / L, is not this problem's: `over_relaxation`
    /// up to `reference_width` across, 2 - (2 - over_relaxation) L_ref / L
    /// beyond, at most `over_relaxation_max`, fitted to scans
    /// (docs/performance.md): on the 2077 bed (L = 46) 1.87 / 1.9 / 1.93 /
    /// 1.95 / 1.99 took 7709 / 4847 / 2363 / 2160 / 1973 sweeps for the 8%
    /// stroke; 2D 1e4 (L = 100, 5%)
    /// 1.9 / 1.95 / 1.97 / 1.99 took 19 500 / 9800 / 8100 / 7800; 2D 1e5
    /// (L = 316) 1.95 / 1.99 took 44 427 / 21 002 for the 4% increment; 3D
    /// 2000 (L = 13) 1.9 / 1.95 took 868 / 752.
    pub over_relaxation: f64,
    pub over_relaxation_max: f64,
    /// Largest push of one contact in one sweep, relative to the smallest radius.
    pub step_cap_rel: f64,
}

impl Default for ProjectionOptions {
    fn default() -> Self {
        ProjectionOptions {
            max_sweeps: 5000,
            reference_width: 50.0,
            slack_rel: 1e-9,
            stall_window: 500,
            stall_factor: 1.0,
            over_relaxation: 1.95,
            over_relaxation_max: 1.99,
            step_cap_rel: 0.1,
        }
    }
}

impl ProjectionOptions {
    /// The over-relaxation and the sweep cap for `n` particles in `d`
    /// dimensions, L = n^(1/d) across: 1.95 and 5000 up to L = 50 (the
    /// 2077 bed, every 3D bed up to 1.25e5 particles); beyond, omega rises
    /// towards 1.99 and the cap as L^2.
    pub fn for_bed(&self, n: usize, d: usize) -> (f64, usize) {
        let width = (n.max(1) as f64).powf(1.0 / d.max(1) as f64);
        let wide = (width / self.reference_width).max(1.0);
        let omega = (2.0 - (2.0 - self.over_relaxation) / wide).min(self.over_relaxation_max.max(self.over_relaxation));
        let sweeps = (self.max_sweeps as f64 * wide * wide).round() as usize;
        (omega, sweeps)
    }
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ProjectionReport {
    pub sweeps: usize,
    /// Candidate-pair rebuilds (a particle moved half the margin).
    pub rebuilds: usize,
    /// Stalls at which the over-relaxation was reduced.
    pub omega_cuts: usize,
    /// The over-relaxation it started with (`ProjectionOptions::for_bed`).
    pub over_relaxation: f64,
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
    let (mut omega, max_sweeps) = opts.for_bed(n, D);
    rep.over_relaxation = omega;
    let cap = opts.step_cap_rel * r_min;
    for sweep in 1..=max_sweeps {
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

    /// The size rule: the measured settings at the sizes they were measured
    /// at, 1.95 and 5000 sweeps where every bench bed and chapter 6 bed lies.
    #[test]
    fn over_relaxation_and_sweep_cap_follow_the_bed_width() {
        let o = ProjectionOptions::default();
        // L = 46 (the 2077 bed), 13 (3D 2000), 46 (3D 1e5): the floor
        for (n, d) in [(2077, 2), (2000, 3), (100_000, 3), (3, 2)] {
            assert_eq!(o.for_bed(n, d), (1.95, 5000), "{n} in {d}D");
        }
        // L = 100, twice the reference: 2 - 0.05 / 2 = 1.975, 4 x 5000 sweeps
        let (w, s) = o.for_bed(10_000, 2);
        assert!((w - 1.975).abs() < 1e-12 && s == 20_000, "{w} {s}");
        // L = 316: omega capped at 1.99, 5000 (316.2 / 50)^2 = 200 000 sweeps
        let (w, s) = o.for_bed(100_000, 2);
        assert!(w == 1.99 && s == 200_000, "{w} {s}");
    }
}
