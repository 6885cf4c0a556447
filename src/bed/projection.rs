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
//! along its centre line to touching (plus `slack_rel`), half each, each
//! particle in a wall pushed out of it: the least Euclidean motion the
//! contact requires, like the trust region's identity damping, and the
//! hard-contact limit of the overdamped path. A sweep costs O(pairs):
//! ~0.1 ms at 2077 discs against ~4 ms for a trust-region iteration's
//! factorisation.
//!
//! The sweeps are accelerated by momentum: before each sweep every particle
//! moves on by beta_k times its motion in the last one, beta_k = (k - 1) /
//! (k + 2) (Nesterov), and k restarts from 0 whenever the summed overlap
//! rises (the adaptive restart of O'Donoghue and Candes, 2015, "Adaptive
//! restart for accelerated gradient schemes"), which is what keeps the
//! momentum safe where contacts open and close. Plain Gauss-Seidel needs
//! ~L^2 sweeps for a bed L particles across (the overlaps relax like a
//! diffusion); momentum brings that towards L. It replaced over-relaxation
//! (SOR at omega 1.95-1.99, tuned by bed width), which took 52 164 sweeps
//! for the 6% increment of a 2D bed of 1e5 discs where this takes 1350
//! (docs/performance.md, "Momentum in place of over-relaxation").
//!
//! A sweep goes over the pairs in an order that keeps each particle's
//! pairs in sequence but rarely puts two pairs of one particle next to
//! each other (`independent_order`): the same pushes to the bit, without
//! one long chain of dependent operations through a particle's pairs.
//!
//! A jammed bed has no overlap-free arrangement: its summed overlap stops
//! falling, the projection says so (`converged: false`), and the energy
//! minimisation and Newton take over from where it stopped.

use crate::neighbors::MovingPairs;
use crate::system::{ParticleSystem, Vector, WallLoad};
use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ProjectionOptions {
    /// Most sweeps over the contacts for a bed up to `reference_width`
    /// particles across, and (L / reference_width)^2 times this for a
    /// bed L = N^(1/D) across: a safety net for the worst case of
    /// Gauss-Seidel (~L^2 sweeps); a bed that cannot fit is caught by the
    /// stall test long before.
    pub max_sweeps: usize,
    /// The width (particles across) of the sweep cap's rule: the 2077 bed
    /// is 46 across.
    pub reference_width: f64,
    /// A projected contact is left open by this times its contact distance,
    /// so that round-off of the positions (~1e-16 of the box, 1e-14 of a
    /// radius) cannot leave it overlapping.
    pub slack_rel: f64,
    /// Every `stall_window` sweeps the summed overlap must be below
    /// `stall_factor` times its value at the last check, else the bed is
    /// taken as jammed (it cannot fit). An unjammed bed's summed overlap
    /// falls ~0.3-0.5x per 200 sweeps (2D 1e4 and 1e5); a jammed one's
    /// 0.95-0.97x, then flattens to 0.999x, at its least overlap
    /// (docs/performance.md). Calling an unjammed bed jammed costs time
    /// (the energy minimisation finds the same kind of state), not accuracy.
    pub stall_window: usize,
    pub stall_factor: f64,
    /// Largest push of one contact in one sweep, relative to the smallest radius.
    pub step_cap_rel: f64,
    /// The sweeps accelerated by momentum (module comment); off, plain
    /// Gauss-Seidel.
    pub momentum: bool,
}

impl Default for ProjectionOptions {
    fn default() -> Self {
        ProjectionOptions {
            max_sweeps: 5000,
            reference_width: 50.0,
            slack_rel: 1e-9,
            stall_window: 200,
            stall_factor: 0.9,
            step_cap_rel: 0.1,
            momentum: true,
        }
    }
}

impl ProjectionOptions {
    /// The sweep cap for `n` particles in `d` dimensions, L = n^(1/d)
    /// across: `max_sweeps` up to L = `reference_width`, beyond that
    /// growing as L^2.
    pub fn sweep_cap(&self, n: usize, d: usize) -> usize {
        let width = (n.max(1) as f64).powf(1.0 / d.max(1) as f64);
        let wide = (width / self.reference_width).max(1.0);
        (self.max_sweeps as f64 * wide * wide).round() as usize
    }
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ProjectionReport {
    pub sweeps: usize,
    /// Candidate-pair rebuilds (a particle moved half the margin).
    pub rebuilds: usize,
    /// Momentum restarts (the summed overlap rose).
    pub restarts: usize,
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
    let walls: Vec<(Vector<D>, f64)> = sys.walls.iter().zip(&planes).map(|(w, &p)| (w.normal, p)).collect();
    let mut list = MovingPairs::with_planes(positions, radii, margin, walls);
    let mut order = independent_order(&list.pairs, n);
    let mut reach = pair_reach(&order, radii, opts.slack_rel);
    let max_sweeps = opts.sweep_cap(n, D);
    let any_fixed = fixed.iter().any(|&f| f);
    let cap = opts.step_cap_rel * r_min;
    // the positions before the last sweep, for the momentum
    let mut before: Vec<Vector<D>> = positions.to_vec();
    // sweeps since the last restart
    let mut run = 0usize;
    let (mut last_total, mut last_check) = (f64::INFINITY, f64::INFINITY);
    for sweep in 1..=max_sweeps {
        rep.sweeps = sweep;
        // momentum: fixed particles never move, so theirs is zero
        let beta = if run == 0 || !opts.momentum {
            0.0
        } else {
            (run as f64 - 1.0) / (run as f64 + 2.0)
        };
        for (x, b) in positions.iter_mut().zip(before.iter_mut()) {
            let now = *x;
            *x += (now - *b) * beta;
            *b = now;
        }
        run += 1;
        // the candidates for the positions this sweep starts from (the
        // momentum moved them): a sweep that finds no overlap has then
        // seen every pair that could overlap
        if list.refresh(positions, radii) {
            rep.rebuilds += 1;
            order = independent_order(&list.pairs, n);
            reach = pair_reach(&order, radii, opts.slack_rel);
        }
        let (mut worst, mut total) = if any_fixed {
            sweep_pairs::<D, true>(&order, &reach, positions, fixed, cap)
        } else {
            sweep_pairs::<D, false>(&order, &reach, positions, fixed, cap)
        };
        for ((w, &plane), near) in sys.walls.iter().zip(&planes).zip(&list.near_planes) {
            for &i in near {
                if fixed[i] {
                    continue;
                }
                let overlap = radii[i] - (w.normal.dot(&positions[i]) - plane);
                if overlap <= 0.0 {
                    continue;
                }
                worst = worst.max(overlap / radii[i]);
                total += overlap;
                positions[i] += w.normal * (overlap + opts.slack_rel * radii[i]).min(cap);
            }
        }
        rep.max_overlap_rel = worst;
        if total == 0.0 {
            // a sweep that moved nothing: every contact is open
            rep.max_overlap_rel = 0.0;
            rep.converged = true;
            return rep;
        }
        if total > last_total {
            run = 0;
            rep.restarts += 1;
        }
        last_total = total;
        if sweep % opts.stall_window == 0 {
            if total >= opts.stall_factor * last_check {
                return rep;
            }
            last_check = total;
        }
    }
    rep
}

/// `pairs` (of `n` particles) reordered so that a pair rarely follows one
/// that shares a particle with it, each particle's own pairs kept in the
/// order they had. A sweep's push of a pair reads the positions the pushes
/// before it left, so in the sorted order a particle's consecutive pairs
/// (m, k1), (m, k2), ... make one chain of dependent square roots and
/// divisions, and the sweep ran at that chain's latency. Any order that
/// keeps each particle's pairs in sequence gives each push the same
/// inputs, so the same positions to the bit (only the summed overlap is
/// added in another order). Made by list scheduling: a pair is ready when
/// it is next in both of its particles' lists; ready pairs go first in,
/// first out, so one that a pair just released waits behind the others
/// ready, typically pairs far away in the bed.
fn independent_order(pairs: &[(usize, usize)], n: usize) -> Vec<(usize, usize)> {
    // each particle's pairs (their indices, ascending): compressed rows
    let mut start = vec![0usize; n + 1];
    for &(m, k) in pairs {
        start[m + 1] += 1;
        start[k + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut next = start.clone();
    let mut slots = vec![0usize; 2 * pairs.len()];
    for (p, &(m, k)) in pairs.iter().enumerate() {
        for i in [m, k] {
            slots[next[i]] = p;
            next[i] += 1;
        }
    }
    // each particle's first pair not yet ordered
    let mut head = start[..n].to_vec();
    let at_head = |head: &[usize], i: usize, p: usize| head[i] < start[i + 1] && slots[head[i]] == p;
    let mut ready: std::collections::VecDeque<usize> = pairs
        .iter()
        .enumerate()
        .filter(|&(p, &(m, k))| at_head(&head, m, p) && at_head(&head, k, p))
        .map(|(p, _)| p)
        .collect();
    let mut out = Vec::with_capacity(pairs.len());
    while let Some(p) = ready.pop_front() {
        let (m, k) = pairs[p];
        out.push((m, k));
        for i in [m, k] {
            head[i] += 1;
            if head[i] < start[i + 1] {
                let q = slots[head[i]];
                let (a, b) = pairs[q];
                if at_head(&head, a, q) && at_head(&head, b, q) {
                    ready.push_back(q);
                }
            }
        }
    }
    debug_assert_eq!(out.len(), pairs.len());
    out
}

/// A candidate pair's contact distance r_m + r_k, the distance a push
/// leaves it at (that times 1 + `slack_rel`) and 1 / min(r_m, r_k), made
/// with the pair list: the sweep's loads and divisions by the radii were
/// on the chain of dependent operations that runs through a particle's
/// consecutive pairs.
#[derive(Debug, Clone, Copy)]
struct PairReach {
    reach: f64,
    pushed_to: f64,
    inv_r_min: f64,
}

fn pair_reach(pairs: &[(usize, usize)], radii: &[f64], slack_rel: f64) -> Vec<PairReach> {
    pairs
        .iter()
        .map(|&(m, k)| {
            let reach = radii[m] + radii[k];
            PairReach {
                reach,
                pushed_to: reach * (1.0 + slack_rel),
                inv_r_min: 1.0 / radii[m].min(radii[k]),
            }
        })
        .collect()
}

/// One Gauss-Seidel sweep over the candidate pairs: each overlapping pair
/// pushed apart to touching plus the slack (`PairReach::pushed_to`), half
/// each (all of it onto the free one of a held particle), the push capped
/// at `cap`; returns the largest overlap / smaller radius and the summed
/// overlap found. `HELD`: some particle is held (`fixed`), else `fixed` is
/// not read: the bed's projections hold none, and the checks were a tenth
/// of a sweep.
fn sweep_pairs<const D: usize, const HELD: bool>(
    pairs: &[(usize, usize)],
    reach: &[PairReach],
    positions: &mut [Vector<D>],
    fixed: &[bool],
    cap: f64,
) -> (f64, f64) {
    let (mut worst, mut total) = (0.0f64, 0.0f64);
    for (&(m, k), c) in pairs.iter().zip(reach) {
        if HELD && fixed[m] && fixed[k] {
            continue;
        }
        // overlap_of, with the pair's reach
        let d = positions[k] - positions[m];
        let l2 = d.norm_squared();
        if l2 >= c.reach * c.reach || l2 == 0.0 {
            continue;
        }
        let len = l2.sqrt();
        let overlap = c.reach - len;
        worst = worst.max(overlap * c.inv_r_min);
        total += overlap;
        // capped: a deep overlap is undone over several sweeps instead
        // of throwing a particle across its neighbours
        let push = d * ((c.pushed_to - len).min(cap) / len);
        match (HELD && fixed[m], HELD && fixed[k]) {
            (false, false) => {
                positions[m] -= push * 0.5;
                positions[k] += push * 0.5;
            }
            (true, _) => positions[k] += push,
            (_, true) => positions[m] -= push,
        }
    }
    (worst, total)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbors::overlap_of;

    /// The candidate pairs of a 40 x 40 square lattice of touching discs
    /// (right, up and diagonal neighbours), sorted as the list makes them.
    fn lattice_pairs() -> (usize, Vec<(usize, usize)>) {
        let w = 40;
        let mut pairs = Vec::new();
        for i in 0..w * w {
            let (x, y) = (i % w, i / w);
            let mut near = vec![];
            if x + 1 < w {
                near.push(i + 1);
            }
            if y + 1 < w {
                near.extend([i + w].into_iter().chain((x + 1 < w).then_some(i + w + 1)));
                if x > 0 {
                    near.push(i + w - 1);
                }
            }
            near.sort();
            pairs.extend(near.into_iter().map(|k| (i, k)));
        }
        (w * w, pairs)
    }

    /// The reordered pairs are the same pairs, each particle's in its
    /// sorted sequence (what makes the sweep the same to the bit), and
    /// few follow a pair they share a particle with, where in the sorted
    /// order most do.
    #[test]
    fn the_independent_order_keeps_each_particles_sequence_and_breaks_the_chains() {
        let (n, pairs) = lattice_pairs();
        let order = independent_order(&pairs, n);
        let mut a = order.clone();
        a.sort();
        assert_eq!(a, pairs);
        let seq = |list: &[(usize, usize)], i: usize| -> Vec<(usize, usize)> {
            list.iter().copied().filter(|&(m, k)| m == i || k == i).collect()
        };
        for i in 0..n {
            assert_eq!(seq(&order, i), seq(&pairs, i), "particle {i}");
        }
        let chained = |list: &[(usize, usize)]| {
            list.windows(2)
                .filter(|w| w[0].0 == w[1].0 || w[0].0 == w[1].1 || w[0].1 == w[1].0 || w[0].1 == w[1].1)
                .count() as f64
                / (list.len() - 1) as f64
        };
        let (before, after) = (chained(&pairs), chained(&order));
        // 0.75 and 0.001 when written
        assert!(before > 0.7 && after < 0.05, "sorted {before:.3}, reordered {after:.3}");
    }

    /// The sweep with each pair's reach made with the list is the sweep
    /// that read the radii (overlap_of, the slack's product) to the bit:
    /// positions and the summed overlap; the largest overlap, a product
    /// by 1 / min r instead of a quotient, to 1 ulp; and in the
    /// independent order, the same positions. Twenty discs in a row
    /// pressed to 0.9 of their length, every pair a candidate.
    #[test]
    fn a_sweep_is_the_one_that_read_the_radii_to_the_bit() {
        let n = 20;
        let r: Vec<f64> = (0..n).map(|i| 0.6 + 0.02 * ((i * 7) % 11) as f64).collect();
        let mut x: Vec<Vector<2>> = Vec::new();
        let mut at = 0.0;
        for (i, ri) in r.iter().enumerate() {
            at += if i == 0 { *ri } else { 0.9 * (r[i - 1] + ri) };
            x.push(Vector::<2>::new(at, 0.01 * ((i * 3) % 5) as f64));
        }
        let pairs: Vec<(usize, usize)> = (0..n).flat_map(|m| (m + 1..n).map(move |k| (m, k))).collect();
        let (slack, cap) = (1e-9, 0.05);
        let (mut y, start) = (x.clone(), x.clone());
        let (worst, total) = sweep_pairs::<2, false>(&pairs, &pair_reach(&pairs, &r, slack), &mut y, &[], cap);
        let (mut worst0, mut total0) = (0.0f64, 0.0f64);
        for &(m, k) in &pairs {
            let Some((d, len, overlap)) = overlap_of(&x, &r, m, k) else {
                continue;
            };
            let reach = r[m] + r[k];
            worst0 = worst0.max(overlap / r[m].min(r[k]));
            total0 += overlap;
            let push = d * ((reach * (1.0 + slack) - len).min(cap) / len);
            x[m] -= push * 0.5;
            x[k] += push * 0.5;
        }
        assert!(total0 > 0.0);
        assert_eq!(y, x);
        assert_eq!(total, total0);
        assert!((worst - worst0).abs() <= f64::EPSILON * worst0, "{worst} {worst0}");
        // in the independent order: the same positions, the sum reordered
        let order = independent_order(&pairs, n);
        let mut z = start;
        let (worst2, total2) = sweep_pairs::<2, false>(&order, &pair_reach(&order, &r, slack), &mut z, &[], cap);
        assert_eq!(z, x);
        assert_eq!(worst2, worst);
        assert!((total2 - total).abs() <= 1e-14 * total, "{total2} {total}");
    }

    /// Discs of radius `r` in a box [0, w] x [0, w] (bottom wall at y = 0).
    fn system(centres: &[[f64; 2]], r: f64, w: f64) -> (ParticleSystem<2>, Vec<WallLoad>) {
        crate::bed::test_discs::discs_in_box(centres, r, [w, w])
    }

    fn positions(sys: &ParticleSystem<2>) -> Vec<Vector<2>> {
        sys.particles.iter().map(|p| p.position_ref).collect()
    }

    #[test]
    fn a_pair_is_pushed_apart_along_its_centre_line_half_each() {
        // 1e-3 overlap, tilted: both move 5e-4 along the line and end
        // touching plus the slack (round-off of 1e-16 relative); the
        // momentum is zero on the first two sweeps (beta_1 = 0)
        let (r, ov) = (1.0, 1e-3);
        let dir = Vector::<2>::new(0.6, 0.8);
        let a = Vector::<2>::new(10.0, 10.0);
        let b = a + dir * (2.0 * r - ov);
        let (sys, loads) = system(&[[a[0], a[1]], [b[0], b[1]]], r, 20.0);
        let opts = ProjectionOptions::default();
        for momentum in [true, false] {
            let mut x = positions(&sys);
            let o = ProjectionOptions { momentum, ..opts };
            let rep = project(&sys, &mut x, &[r, r], &loads, &[false, false], &o);
            assert!(rep.converged && rep.sweeps == 2 && rep.restarts == 0, "{rep:?}");
            let gap = (x[1] - x[0]).norm() - 2.0 * r;
            assert!((gap - 2.0 * opts.slack_rel).abs() < 1e-14, "gap {gap:e}");
            for (moved, sign) in [(x[0] - a, -1.0), (x[1] - b, 1.0)] {
                let along = dir * (sign * 0.5 * (ov + 2.0 * opts.slack_rel));
                assert!((moved - along).norm() < 1e-14, "{moved:?} vs {along:?}");
            }
        }
    }

    #[test]
    fn a_particle_in_a_wall_is_pushed_out_and_a_fixed_one_stays() {
        let r = 1.0;
        let (sys, loads) = system(&[[5.0, 0.5], [5.0, 2.2]], r, 10.0);
        let mut x = positions(&sys);
        // uncapped: one push to touching plus the slack
        let opts = ProjectionOptions {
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

    /// The sweep cap: 5000 up to 50 across (every chapter 6 bed, every 3D
    /// bed up to 1.25e5), then as L^2.
    #[test]
    fn the_sweep_cap_follows_the_bed_width() {
        let o = ProjectionOptions::default();
        // L = 46 (the 2077 bed), 13 (3D 2000), 46 (3D 1e5): the floor
        for (n, d) in [(2077, 2), (2000, 3), (100_000, 3), (3, 2)] {
            assert_eq!(o.sweep_cap(n, d), 5000, "{n} in {d}D");
        }
        // L = 100, twice the reference: 4 x 5000; L = 316: 5000 (316.2 / 50)^2
        assert_eq!(o.sweep_cap(10_000, 2), 20_000);
        assert_eq!(o.sweep_cap(100_000, 2), 200_000);
    }
}
