//! L-BFGS (Nocedal 1980; Nocedal & Wright, Numerical Optimization, alg. 7.4
//! and 7.5) on the Hertz energy U = sum 8/15 E* sqrt(R*) g^(5/2) (physics.md
//! section 1), radii fixed by the current temperatures: a quasi-Newton
//! alternative to FIRE (`fire.rs`) for the loaded relaxations, with the same
//! options, stops and report, so `Bed` can run either (`Bed::minimiser`).
//!
//! FIRE is a damped first-order dynamics: near jamming its iterations grow
//! with the softest modes of the packing. L-BFGS builds a curvature model
//! from the last `memory` steps and takes Newton-like steps along them.
//! Globalisation: a backtracking (Armijo) line search on the energy, whose
//! change is summed per contact from the change of each overlap
//! (`energy_change`), so the test holds to the round-off of the decrease,
//! not of the total energy; every particle's step capped at
//! `STEP_CAP` of the smallest radius (the candidate lists stay valid, and no
//! particle jumps a contact); a direction that is not a descent direction,
//! or a failed line search, restarts from steepest descent.

use super::fire::{FireLaw, FireOptions, FireReport};
use crate::laws::{hertz, wall};
use crate::neighbors::{overlap_of, MovingPairs};
use crate::system::{ParticleSystem, Vector, WallLoad};

/// Curvature pairs kept (Nocedal & Wright: 3-20 usually enough).
pub const MEMORY: usize = 10;
/// Largest move of one particle in one step, relative to the smallest radius.
const STEP_CAP: f64 = 0.1;
/// Candidate-list margin, relative to the smallest radius: > 2 STEP_CAP, so
/// a list rebuilt at a trial point still holds the base point's contacts.
const MARGIN: f64 = 0.3;
/// Armijo's sufficient decrease.
const ARMIJO: f64 = 1e-4;
/// Backtracking halvings before a line search is given up.
const MAX_HALVINGS: usize = 30;

/// c (g1^(5/2) - g0^(5/2)) from the overlaps and their square roots, free
/// of cancellation: with a = sqrt(g1), b = sqrt(g0), a^5 - b^5 = (a - b)
/// (a^4 + a^3 b + a^2 b^2 + a b^3 + b^4) and a - b = (g1 - g0) / (a + b).
/// (`energy::energy_change_of` is the same to round-off through ln_1p and
/// exp_m1, three times the cost of this loop's force.)
#[inline]
fn energy_change(c: f64, g0: f64, b: f64, g1: f64, a: f64) -> f64 {
    let sum = a + b;
    if sum == 0.0 {
        return 0.0;
    }
    let (a2, b2) = (a * a, b * b);
    c * (g1 - g0) / sum * (a2 * a2 + a2 * a * b + a2 * b2 + a * b2 * b + b2 * b2)
}

/// What one evaluation found: the force scales of the stops and the
/// Gershgorin bound of the Hessian (the first step's scale).
#[derive(Debug, Clone, Copy, Default)]
struct Scales {
    f_max: f64,
    mean_f: f64,
    max_overlap_rel: f64,
    k_top: f64,
}

/// The bed's energy on a moving candidate list: per-pair constants and the
/// overlaps of the base point, to sum energy changes against.
struct Landscape<'a, const D: usize> {
    sys: &'a ParticleSystem<D>,
    radii: &'a [f64],
    fixed: &'a [bool],
    planes: Vec<f64>,
    list: MovingPairs<D>,
    /// Per candidate pair: (E*, R*, the energy's coefficient 8/15 E* sqrt(R*)).
    pc: Vec<(f64, f64, f64)>,
    /// Per particle: the plane modulus (walls' law) and 8/15 E sqrt(R).
    wall_c: Vec<(f64, f64)>,
    /// The base point's overlaps: per candidate pair, then per plane per near particle.
    /// (g, sqrt g), 0 where apart.
    g_pairs: Vec<(f64, f64)>,
    g_walls: Vec<Vec<(f64, f64)>>,
    /// The last evaluated point's, the base's once it is accepted.
    g_pairs_new: Vec<(f64, f64)>,
    g_walls_new: Vec<Vec<(f64, f64)>>,
    k_sum: Vec<f64>,
}

impl<'a, const D: usize> Landscape<'a, D> {
    fn new(sys: &'a ParticleSystem<D>, positions: &[Vector<D>], radii: &'a [f64], loads: &[WallLoad], fixed: &'a [bool]) -> Self {
        let r_min = radii.iter().copied().fold(f64::INFINITY, f64::min);
        let planes: Vec<f64> = sys.walls.iter().zip(loads).map(|(w, wl)| wl.displacement_m + w.offset_ref).collect();
        let with_normals = sys.walls.iter().zip(&planes).map(|(w, &p)| (w.normal, p)).collect();
        let list = MovingPairs::with_planes(positions, radii, MARGIN * r_min, with_normals);
        let wall_c = (0..positions.len())
            .map(|i| {
                let e = sys.material_of(i).plane_modulus();
                (e, 8.0 / 15.0 * e * radii[i].sqrt())
            })
            .collect();
        let mut l = Landscape {
            sys,
            radii,
            fixed,
            planes,
            list,
            pc: Vec::new(),
            wall_c,
            g_pairs: Vec::new(),
            g_walls: Vec::new(),
            g_pairs_new: Vec::new(),
            g_walls_new: Vec::new(),
            k_sum: vec![0.0; positions.len()],
        };
        l.pair_constants();
        l
    }

    fn pair_constants(&mut self) {
        let (sys, radii) = (self.sys, self.radii);
        self.pc = self
            .list
            .pairs
            .iter()
            .map(|&(m, k)| {
                let es = crate::material::pair_modulus(sys.material_of(m), sys.material_of(k));
                let rs = radii[m] * radii[k] / (radii[m] + radii[k]);
                (es, rs, 8.0 / 15.0 * es * rs.sqrt())
            })
            .collect();
    }

    fn wall_overlap(&self, w: usize, x: &Vector<D>, i: usize) -> f64 {
        self.radii[i] - (self.sys.walls[w].normal.dot(x) - self.planes[w])
    }

    /// Records the overlaps at `base` (the accepted point) on the current list.
    fn set_base(&mut self, base: &[Vector<D>]) {
        self.g_pairs = self
            .list
            .pairs
            .iter()
            .map(|&(m, k)| overlap_of(base, self.radii, m, k).map_or((0.0, 0.0), |(_, _, g)| (g, g.sqrt())))
            .collect();
        self.g_walls = (0..self.planes.len())
            .map(|w| {
                self.list.near_planes[w]
                    .iter()
                    .map(|&i| {
                        let g = self.wall_overlap(w, &base[i], i).max(0.0);
                        (g, g.sqrt())
                    })
                    .collect()
            })
            .collect();
    }

    /// The last evaluated point becomes the base.
    fn accept(&mut self) {
        std::mem::swap(&mut self.g_pairs, &mut self.g_pairs_new);
        std::mem::swap(&mut self.g_walls, &mut self.g_walls_new);
    }

    /// Energy gradient (minus the net forces; zero for held particles) at
    /// `x` into `grad`, the energy change from the base point, and the
    /// scales. The list is refreshed at `x` first; if it is rebuilt, the
    /// base overlaps are made again on the new list from `base`.
    fn evaluate(&mut self, x: &[Vector<D>], base: &[Vector<D>], grad: &mut [Vector<D>]) -> (f64, Scales) {
        if self.list.refresh(x, self.radii) {
            self.pair_constants();
            self.set_base(base);
        }
        for g in grad.iter_mut() {
            *g = Vector::<D>::zeros();
        }
        let k_sum = &mut self.k_sum;
        k_sum.fill(0.0);
        self.g_pairs_new.clear();
        self.g_walls_new.resize(self.planes.len(), Vec::new());
        let (mut du, mut sum_f, mut n_c, mut max_ov) = (0.0f64, 0.0f64, 0usize, 0.0f64);
        for ((&(m, k), &(es, rs, c)), &(g0, b)) in self.list.pairs.iter().zip(&self.pc).zip(&self.g_pairs) {
            let Some((d, len, g)) = overlap_of(x, self.radii, m, k) else {
                du += energy_change(c, g0, b, 0.0, 0.0);
                self.g_pairs_new.push((0.0, 0.0));
                continue;
            };
            let a = g.sqrt();
            du += energy_change(c, g0, b, g, a);
            self.g_pairs_new.push((g, a));
            let h = hertz::force(es, rs, g);
            let nrm = d / len;
            // dU/dx_k = -F n (the pair pushes k along n), dU/dx_m = +F n
            grad[k] -= nrm * h.force;
            grad[m] += nrm * h.force;
            sum_f += h.force;
            n_c += 1;
            k_sum[m] += h.d_overlap;
            k_sum[k] += h.d_overlap;
            max_ov = max_ov.max(g / self.radii[m].min(self.radii[k]));
        }
        for (w, near) in self.list.near_planes.iter().enumerate() {
            let normal = self.sys.walls[w].normal;
            let new = &mut self.g_walls_new[w];
            new.clear();
            for (&i, &(g0, b)) in near.iter().zip(&self.g_walls[w]) {
                let delta = self.radii[i] - (normal.dot(&x[i]) - self.planes[w]);
                let (e, c) = self.wall_c[i];
                let g = delta.max(0.0);
                let a = g.sqrt();
                du += energy_change(c, g0, b, g, a);
                new.push((g, a));
                if delta <= 0.0 {
                    continue;
                }
                let h = wall::force(e, self.radii[i], delta);
                grad[i] -= normal * h.force;
                sum_f += h.force;
                n_c += 1;
                k_sum[i] += h.d_overlap;
                max_ov = max_ov.max(delta / self.radii[i]);
            }
        }
        let mut f_max2 = 0.0f64;
        for (g, &held) in grad.iter_mut().zip(self.fixed) {
            if held {
                *g = Vector::<D>::zeros();
            }
            f_max2 = f_max2.max(g.norm_squared());
        }
        let s = Scales {
            f_max: f_max2.sqrt(),
            mean_f: if n_c > 0 { sum_f / n_c as f64 } else { 0.0 },
            max_overlap_rel: max_ov,
            k_top: k_sum.iter().copied().fold(0.0f64, f64::max),
        };
        (du, s)
    }
}

fn dot<const D: usize>(a: &[Vector<D>], b: &[Vector<D>]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x.dot(y)).sum()
}

/// Relaxes `positions` (absolute, per particle) with walls at `loads`,
/// radii `radii`; particles with `fixed[i]` do not move. `opts` as FIRE's
/// (tolerances and budget; its time step is not used); only Hertz's law.
pub fn relax<const D: usize>(
    sys: &ParticleSystem<D>,
    positions: &mut [Vector<D>],
    radii: &[f64],
    loads: &[WallLoad],
    fixed: &[bool],
    opts: &FireOptions,
) -> FireReport {
    assert_eq!(opts.law, FireLaw::Hertz, "L-BFGS relaxes Hertz's law only");
    let n = positions.len();
    let mut report = FireReport::default();
    if n == 0 {
        report.converged = true;
        return report;
    }
    let r_min = radii.iter().copied().fold(f64::INFINITY, f64::min);
    let cap = STEP_CAP * r_min;
    let mut land = Landscape::new(sys, positions, radii, loads, fixed);
    land.set_base(positions);
    let mut x: Vec<Vector<D>> = positions.to_vec();
    let mut grad = vec![Vector::<D>::zeros(); n];
    let (_, mut sc) = land.evaluate(&x, positions, &mut grad);
    // memory: (s, y, 1 / y.s), oldest first
    let mut mem: std::collections::VecDeque<(Vec<Vector<D>>, Vec<Vector<D>>, f64)> = Default::default();
    let mut dir = vec![Vector::<D>::zeros(); n];
    let mut trial = x.clone();
    let mut grad_t = grad.clone();
    let memory = MEMORY;
    let mut alpha = vec![0.0f64; memory];
    let (mut evaluations, mut restarts, mut capped) = (1usize, 0usize, 0usize);
    for it in 0..=opts.max_iterations {
        report.iterations = it;
        report.max_overlap_rel = sc.max_overlap_rel;
        report.force_residual = if sc.mean_f > 0.0 { sc.f_max / sc.mean_f } else { 0.0 };
        if sc.max_overlap_rel <= opts.overlap_tolerance {
            report.jammed = false;
            report.converged = true;
            break;
        }
        if report.force_residual <= opts.force_tolerance {
            report.jammed = true;
            report.converged = true;
            break;
        }
        if it == opts.max_iterations {
            break;
        }
        // the two-loop recursion: dir = -H grad
        let mut accepted = false;
        for attempt in 0..2 {
            for (d, g) in dir.iter_mut().zip(&grad) {
                *d = -g;
            }
            if attempt == 0 && !mem.is_empty() {
                for (j, (s, y, rho)) in mem.iter().enumerate().rev() {
                    alpha[j] = rho * dot(s, &dir);
                    for (d, yi) in dir.iter_mut().zip(y) {
                        *d -= yi * alpha[j];
                    }
                }
                let (s, y, _) = mem.back().expect("not empty");
                let gamma = dot(s, y) / dot(y, y);
                for d in dir.iter_mut() {
                    *d *= gamma;
                }
                for (j, (s, y, rho)) in mem.iter().enumerate() {
                    let b = rho * dot(y, &dir);
                    for (d, si) in dir.iter_mut().zip(s) {
                        *d += si * (alpha[j] - b);
                    }
                }
            } else {
                // steepest descent at the Gershgorin step 1 / lambda_max bound
                mem.clear();
                let k = sc.k_top.max(f64::MIN_POSITIVE);
                for d in dir.iter_mut() {
                    *d /= k;
                }
            }
            for (d, &held) in dir.iter_mut().zip(fixed) {
                if held {
                    *d = Vector::<D>::zeros();
                }
            }
            let slope = dot(&grad, &dir);
            if !(slope < 0.0) {
                continue;
            }
            let longest = dir.iter().map(|d| d.norm()).fold(0.0f64, f64::max);
            let mut t = if longest > cap { cap / longest } else { 1.0 };
            capped += usize::from(longest > cap);
            for _ in 0..MAX_HALVINGS {
                for ((p, xi), d) in trial.iter_mut().zip(&x).zip(&dir) {
                    *p = xi + d * t;
                }
                let (du, st) = land.evaluate(&trial, &x, &mut grad_t);
                evaluations += 1;
                if du <= ARMIJO * t * slope {
                    // the curvature pair, kept where the energy curved up along it
                    let s: Vec<Vector<D>> = dir.iter().map(|d| d * t).collect();
                    let y: Vec<Vector<D>> = grad_t.iter().zip(&grad).map(|(a, b)| a - b).collect();
                    let ys = dot(&y, &s);
                    if ys > 0.0 {
                        if mem.len() == memory {
                            mem.pop_front();
                        }
                        mem.push_back((s, y, 1.0 / ys));
                    }
                    std::mem::swap(&mut x, &mut trial);
                    std::mem::swap(&mut grad, &mut grad_t);
                    land.accept();
                    sc = st;
                    accepted = true;
                    break;
                }
                t *= 0.5;
            }
            if accepted {
                break;
            }
            restarts += 1;
        }
        if !accepted {
            // no descent from here at round-off: the last state stands
            break;
        }
    }
    positions.copy_from_slice(&x);
    log::debug!("L-BFGS: {evaluations} evaluations, {restarts} restarts from steepest descent, {capped} steps capped");
    report
}
