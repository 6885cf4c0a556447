//! FIRE (Bitzek et al. 2006) on the Hertz energy U = sum 8/15 E* sqrt(R*) g^(5/2)
//! (physics.md section 1) with the radii fixed by the current temperatures:
//! the globalisation of the mechanics for floppy, frictionless random beds
//! (physics.md section 5). It rearranges the bed freely until it jams (or
//! until every overlap has relaxed: an unjammed bed carries no load), then
//! hands a near-equilibrium state to Newton. Positions are absolute here:
//! FIRE only has to get close; Newton then works on the relative geometry.

use crate::laws::{hertz, wall};
use crate::neighbors::MovingPairs;
use crate::system::{ParticleSystem, Vector, WallLoad};

#[derive(Debug, Clone, Copy)]
pub struct FireOptions {
    /// Stop when max |net force| <= this times the mean contact force (jammed).
    pub force_tolerance: f64,
    /// Stop when every overlap is below this times the particle radius (unjammed).
    pub overlap_tolerance: f64,
    pub max_iterations: usize,
    /// The largest time step (unit masses).
    pub time_step: FireTimeStep,
    /// The contact law FIRE relaxes.
    pub law: FireLaw,
}

/// The contact law of FIRE's forces. Both vanish at touching, so an
/// unjammed bed's relaxed states (every overlap zero) are the same; only a
/// jammed one's equilibrium is Hertz's alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FireLaw {
    /// Hertz's (physics.md section 1): the bed's mechanics.
    Hertz,
    /// F = k g with k each contact's Hertz stiffness at an overlap of 1e-3
    /// of its effective radius: a stiffness that does not vanish at
    /// touching, so the last overlaps of a bed that fits relax
    /// geometrically, where Hertz's (F ~ g^(3/2), stiffness ~ g^(1/2))
    /// relax algebraically.
    Harmonic,
}

/// FIRE's largest time step, from the stiffnesses of the current contacts.
/// The explicit (semi-implicit Euler) step is stable below 2/sqrt(lambda_max)
/// of the Hessian; Gershgorin bounds lambda_max by max_i 2 sum_c k_c over
/// particle i's contacts c, so c/sqrt(max_i sum_c k_c) is stable for
/// c < sqrt(2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FireTimeStep {
    /// c / sqrt(largest contact stiffness): blind to how many contacts a
    /// particle has (0.3: the rule the driven beds' figures were made with).
    StiffestContact(f64),
    /// c / sqrt(largest sum of a particle's contact stiffnesses), the
    /// Gershgorin bound: the same margin in 2D and 3D.
    StiffestParticle(f64),
    /// Each particle's own mass: the sum of its contact stiffnesses, made
    /// again at every iteration (Jacobi preconditioning, floored at
    /// `MASS_FLOOR` of the largest), and the step c in those units. The
    /// Gershgorin bound of M^-1 K is 2 in every row, so c < sqrt(2) is
    /// stable as above, and a lightly loaded particle moves at its own
    /// pace instead of the stiffest one's. FIRE's mixing is then done in
    /// the mass metric (|v|_M, |f|_M^-1: plain FIRE in the coordinates
    /// M^(1/2) x). The velocity is kept when the mass changes, so a
    /// contact that closes raises the particle's kinetic energy: not
    /// dissipative, unlike the rest of FIRE. Keeping the momentum instead
    /// was tried and did not make the masses pay on the chapter 6 cubes
    /// (docs/performance.md, "FIRE with per-particle masses").
    ParticleMasses(f64),
}

impl FireOptions {
    /// FIRE as the first stage of a loaded increment, the trust region
    /// finishing (`Bed::jammed_fire`): to 1e-4 of the mean contact force
    /// (15% faster than 1e-3 on 2000-particle 2D and 3D paths, the same
    /// on the 2077 bed and 2D 1e4, 1e-5 no faster than 1e-4:
    /// docs/performance.md, "FIRE before the trust region") within a
    /// budget of 1e6 iterations, the step 0.85 of the Gershgorin bound
    /// (half the iterations of `StiffestContact(0.3)` in 2D, 3/4 in 3D).
    ///
    /// A mass per particle (`ParticleMasses(1.2)`) took 2.0x fewer
    /// iterations than this on fixed 3D increments and 1.2x fewer in 2D,
    /// and less CPU on three 3D paths, but more on both 2D paths measured
    /// and 2.2x the CPU over the chapter 6 report's six cubes (one 7.5x):
    /// not the default (docs/performance.md, "FIRE with per-particle
    /// masses").
    ///
    /// The budget was 1e5: the jamming increment of a 4000-sphere cube ran
    /// FIRE to it and then 1892 trust-region iterations (374 s CPU); FIRE
    /// converges there in 2.25e5 iterations and the trust region finishes
    /// in 24 (73 s). An iteration of FIRE costs a force evaluation, one of
    /// the trust region a factorisation (docs/performance.md, "FIRE's
    /// budget").
    pub fn before_trust_region() -> Self {
        FireOptions {
            force_tolerance: 1e-4,
            overlap_tolerance: 1e-6,
            max_iterations: 1_000_000,
            time_step: FireTimeStep::StiffestParticle(1.2),
            law: FireLaw::Hertz,
        }
    }
}

impl Default for FireOptions {
    fn default() -> Self {
        FireOptions {
            force_tolerance: 1e-3,
            overlap_tolerance: 1e-6,
            max_iterations: 200_000,
            time_step: FireTimeStep::StiffestContact(0.3),
            law: FireLaw::Hertz,
        }
    }
}

#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct FireReport {
    pub iterations: usize,
    /// max |net force| / mean contact force at the end.
    pub force_residual: f64,
    /// Largest overlap / radius at the end.
    pub max_overlap_rel: f64,
    pub jammed: bool,
    pub converged: bool,
}

impl FireReport {
    /// `later`'s end, with the iterations of both (a relaxation in stages).
    pub fn followed_by(self, later: FireReport) -> FireReport {
        FireReport {
            iterations: self.iterations + later.iterations,
            ..later
        }
    }
}

/// The smallest mass of `FireTimeStep::ParticleMasses`, relative to the
/// largest: a particle with no or only grazing contacts would otherwise
/// take unbounded steps (the step cap still holds it). 1e-3 and 1e-1 gave
/// the same iterations within 5% on the 2D fixed increments of
/// docs/performance.md ("FIRE with per-particle masses").
const MASS_FLOOR: f64 = 1e-2;

/// `FireLaw::Harmonic`'s force and stiffness at overlap `g` > 0, for a
/// contact whose Hertz constants are E* and R* (a wall's: the plane modulus
/// and the sphere's radius, as `wall::force`).
#[inline]
fn harmonic(e_star: f64, r_star: f64, g: f64) -> hertz::HertzForce {
    // Hertz's stiffness 2 E* sqrt(R* g) at g = 1e-3 R*
    let k = 2.0 * e_star * r_star * 1e-3f64.sqrt();
    hertz::HertzForce {
        force: k * g,
        d_overlap: k,
        d_radius: 0.0,
    }
}

/// A candidate pair's constants, made with the pair list: its Hertz
/// constants E* and R*, its contact distance r_m + r_k and 1 / min(r_m, r_k)
/// (the overlap's scale, a product in the loop instead of a division).
#[derive(Debug, Clone, Copy)]
struct PairConst {
    e_star: f64,
    r_star: f64,
    reach: f64,
    inv_r_min: f64,
}

/// What FIRE's stopping tests and step rules take from the contacts of
/// one force evaluation.
#[derive(Debug, Clone, Copy, Default)]
struct ContactSums {
    /// Summed contact force and the contacts counted.
    sum_f: f64,
    n_c: usize,
    /// The stiffest contact.
    k_max: f64,
    /// Largest overlap / smaller radius.
    max_ov: f64,
}

/// What the pair forces add into: each particle's force and summed
/// stiffness, and the contact sums.
struct Accumulators<'a, const D: usize> {
    f: &'a mut [Vector<D>],
    k_sum: &'a mut [f64],
    sums: ContactSums,
}

impl<const D: usize> Accumulators<'_, D> {
    /// Contact (m, k): normal `nrm` from m to k, its force and stiffness,
    /// its overlap / min r.
    #[inline(always)]
    fn add(&mut self, m: usize, k: usize, nrm: &Vector<D>, force: f64, stiff: f64, overlap_rel: f64) {
        self.f[k] += nrm * force;
        self.f[m] -= nrm * force;
        self.sums.sum_f += force;
        self.sums.n_c += 1;
        self.sums.k_max = self.sums.k_max.max(stiff);
        self.k_sum[m] += stiff;
        self.k_sum[k] += stiff;
        self.sums.max_ov = self.sums.max_ov.max(overlap_rel);
    }
}

/// Pairs evaluated together by `pair_forces`.
const LANES: usize = 4;

/// The pair contacts' forces and stiffnesses added into `acc`, for
/// Hertz's law (`HERTZ`) or the harmonic one. The pairs go in groups of
/// `LANES`: the square roots and divisions of a group (each a long
/// latency: two square roots a contact, and a division per component of
/// its normal) are independent, in fixed-size arrays the compiler turns into packed
/// instructions, and only the sums and the scatter into `f` are done pair
/// by pair, in the pairs' order: the same floating-point operations, in
/// the same order, as one pair at a time (`overlap_of`, `hertz::force`),
/// so the iterations are the same to the bit. A pair apart (or at
/// coincident centres) is computed on and left out of the sums. On a CPU
/// with AVX2 Hertz's groups go through `pair_forces_avx2` (5% of the
/// bed2077 peer scene's CPU), elsewhere through the portable
/// `pair_forces_in`.
fn pair_forces<const D: usize, const HERTZ: bool>(
    pairs: &[(usize, usize)],
    consts: &[PairConst],
    positions: &[Vector<D>],
    acc: &mut Accumulators<D>,
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above)
        unsafe { pair_forces_avx2::<D, HERTZ>(pairs, consts, positions, acc) };
        return;
    }
    pair_forces_in::<D, HERTZ>(pairs, consts, positions, acc);
}

/// `pair_forces` for Hertz's law with AVX2 where the CPU has it: the
/// lanes' square roots and divisions four to an instruction, the same
/// IEEE operations in the same order as `pair_forces_in` (no fused
/// multiply-adds), so the same bits; the pairs past the last full group
/// by `pair_forces_in`, after the groups, as in order.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn pair_forces_avx2<const D: usize, const HERTZ: bool>(
    pairs: &[(usize, usize)],
    consts: &[PairConst],
    positions: &[Vector<D>],
    acc: &mut Accumulators<D>,
) {
    use std::arch::x86_64::*;
    if !HERTZ {
        pair_forces_in::<D, HERTZ>(pairs, consts, positions, acc);
        return;
    }
    let full = pairs.len() / 4 * 4;
    let (four_thirds, two, zero) = (_mm256_set1_pd(4.0 / 3.0), _mm256_set1_pd(2.0), _mm256_setzero_pd());
    for (group, pc) in pairs[..full].chunks_exact(4).zip(consts[..full].chunks_exact(4)) {
        let mut dc = [[0.0f64; 4]; D];
        let mut l2 = [0.0f64; 4];
        for j in 0..4 {
            let (m, k) = group[j];
            let d = positions[k] - positions[m];
            for c in 0..D {
                dc[c][j] = d[c];
            }
            l2[j] = d.norm_squared();
        }
        let lanes = |x: [f64; 4]| _mm256_loadu_pd(x.as_ptr());
        let reach = lanes([pc[0].reach, pc[1].reach, pc[2].reach, pc[3].reach]);
        let e_star = lanes([pc[0].e_star, pc[1].e_star, pc[2].e_star, pc[3].e_star]);
        let r_star = lanes([pc[0].r_star, pc[1].r_star, pc[2].r_star, pc[3].r_star]);
        let len = _mm256_sqrt_pd(lanes(l2));
        let g = _mm256_sub_pd(reach, len);
        // hertz::force: s = sqrt(R* g), F = 4/3 E* s g, dF/dg = 2 E* s
        let s = _mm256_sqrt_pd(_mm256_mul_pd(r_star, _mm256_max_pd(g, zero)));
        let force = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(four_thirds, e_star), s), g);
        let stiff = _mm256_mul_pd(_mm256_mul_pd(two, e_star), s);
        let (mut ga, mut fa, mut ka) = ([0.0f64; 4], [0.0f64; 4], [0.0f64; 4]);
        _mm256_storeu_pd(ga.as_mut_ptr(), g);
        _mm256_storeu_pd(fa.as_mut_ptr(), force);
        _mm256_storeu_pd(ka.as_mut_ptr(), stiff);
        let mut nrm = [Vector::<D>::zeros(); 4];
        for (c, dcc) in dc.iter().enumerate() {
            let mut q = [0.0f64; 4];
            _mm256_storeu_pd(q.as_mut_ptr(), _mm256_div_pd(lanes(*dcc), len));
            for j in 0..4 {
                nrm[j][c] = q[j];
            }
        }
        for j in 0..4 {
            let (m, k) = group[j];
            let reach_j = pc[j].reach;
            if l2[j] >= reach_j * reach_j || l2[j] == 0.0 {
                continue;
            }
            let (fj, kj) = if ga[j] <= 0.0 { (0.0, 0.0) } else { (fa[j], ka[j]) };
            acc.add(m, k, &nrm[j], fj, kj, ga[j] * pc[j].inv_r_min);
        }
    }
    pair_forces_in::<D, HERTZ>(&pairs[full..], &consts[full..], positions, acc);
}

#[inline(always)]
fn pair_forces_in<const D: usize, const HERTZ: bool>(
    pairs: &[(usize, usize)],
    consts: &[PairConst],
    positions: &[Vector<D>],
    acc: &mut Accumulators<D>,
) {
    for (group, pc) in pairs.chunks(LANES).zip(consts.chunks(LANES)) {
        let mut d = [Vector::<D>::zeros(); LANES];
        // a lane past the group's end: apart (l2 1 against reach 0)
        let (mut l2, mut reach) = ([1.0f64; LANES], [0.0f64; LANES]);
        let (mut e_star, mut r_star) = ([0.0f64; LANES], [0.0f64; LANES]);
        for (j, (&(m, k), c)) in group.iter().zip(pc).enumerate() {
            d[j] = positions[k] - positions[m];
            l2[j] = d[j].norm_squared();
            reach[j] = c.reach;
            e_star[j] = c.e_star;
            r_star[j] = c.r_star;
        }
        let mut len = [0.0f64; LANES];
        let mut g = [0.0f64; LANES];
        for j in 0..LANES {
            len[j] = l2[j].sqrt();
            g[j] = reach[j] - len[j];
        }
        // force and stiffness (hertz::force; harmonic)
        let (mut force, mut stiff) = ([0.0f64; LANES], [0.0f64; LANES]);
        if HERTZ {
            for j in 0..LANES {
                let s = (r_star[j] * g[j].max(0.0)).sqrt();
                force[j] = 4.0 / 3.0 * e_star[j] * s * g[j];
                stiff[j] = 2.0 * e_star[j] * s;
            }
        } else {
            for j in 0..LANES {
                let h = harmonic(e_star[j], r_star[j], g[j]);
                force[j] = h.force;
                stiff[j] = h.d_overlap;
            }
        }
        // the normal d / len, component by component
        let mut nrm = [Vector::<D>::zeros(); LANES];
        for j in 0..LANES {
            for c in 0..D {
                nrm[j][c] = d[j][c] / len[j];
            }
        }
        for (j, (&(m, k), c)) in group.iter().zip(pc).enumerate() {
            if l2[j] >= reach[j] * reach[j] || l2[j] == 0.0 {
                continue;
            }
            // hertz::force gives nothing at g <= 0 (sqrt rounding at touching)
            let (fj, kj) = if HERTZ && g[j] <= 0.0 { (0.0, 0.0) } else { (force[j], stiff[j]) };
            acc.add(m, k, &nrm[j], fj, kj, g[j] * c.inv_r_min);
        }
    }
}

/// Relaxes `positions` (absolute, per particle) with walls at `loads`,
/// radii `radii`; particles with `fixed[i]` do not move.
pub fn relax<const D: usize>(
    sys: &ParticleSystem<D>,
    positions: &mut [Vector<D>],
    radii: &[f64],
    loads: &[WallLoad],
    fixed: &[bool],
    opts: &FireOptions,
) -> FireReport {
    let n = positions.len();
    let r_min = radii.iter().copied().fold(f64::INFINITY, f64::min);
    // the walls do not move during a relaxation: their planes are fixed
    let planes: Vec<(Vector<D>, f64)> = sys
        .walls
        .iter()
        .zip(loads)
        .map(|(w, wl)| (w.normal, wl.displacement_m + w.offset_ref))
        .collect();
    let mut list = MovingPairs::with_planes(positions, radii, 0.3 * r_min, planes);
    // per-pair constants, rebuilt with the pairs
    let consts = |pairs: &[(usize, usize)]| -> Vec<PairConst> {
        pairs
            .iter()
            .map(|&(m, k)| PairConst {
                e_star: crate::material::pair_modulus(sys.material_of(m), sys.material_of(k)),
                r_star: radii[m] * radii[k] / (radii[m] + radii[k]),
                reach: radii[m] + radii[k],
                inv_r_min: 1.0 / radii[m].min(radii[k]),
            })
            .collect()
    };
    let mut pc = consts(&list.pairs);
    let e_star: Vec<f64> = (0..n).map(|i| sys.material_of(i).plane_modulus()).collect();
    let mut v = vec![Vector::<D>::zeros(); n];
    // per particle: the sum of its contacts' stiffnesses (Gershgorin)
    let mut k_sum = vec![0.0f64; n];
    let mut f = vec![Vector::<D>::zeros(); n];
    // 1 for every particle, except with `FireTimeStep::ParticleMasses`
    let mut mass = vec![1.0f64; n];
    let unit_mass = !matches!(opts.time_step, FireTimeStep::ParticleMasses(_));
    let (f_inc, f_dec, alpha0, f_alpha, n_min) = (1.1, 0.5, 0.1, 0.99, 5usize);
    let mut alpha = alpha0;
    let mut since_neg = 0usize;
    let mut report = FireReport::default();
    let mut dt = 0.0;
    let mut dt_max = 0.0;
    let step_cap = 0.02 * r_min;
    for it in 0..=opts.max_iterations {
        // forces and the scales
        for x in f.iter_mut() {
            *x = Vector::<D>::zeros();
        }
        k_sum.fill(0.0);
        let mut acc = Accumulators {
            f: &mut f,
            k_sum: &mut k_sum,
            sums: ContactSums::default(),
        };
        match opts.law {
            FireLaw::Hertz => pair_forces::<D, true>(&list.pairs, &pc, positions, &mut acc),
            FireLaw::Harmonic => pair_forces::<D, false>(&list.pairs, &pc, positions, &mut acc),
        }
        let ContactSums {
            mut sum_f,
            mut n_c,
            mut k_max,
            mut max_ov,
        } = acc.sums;
        for (w, (wl, near)) in sys.walls.iter().zip(loads.iter().zip(&list.near_planes)) {
            let plane = wl.displacement_m + w.offset_ref;
            for &i in near {
                if radii[i] < w.normal.dot(&positions[i]) - plane {
                    continue;
                }
                let delta = radii[i] - (w.normal.dot(&positions[i]) - plane);
                if delta <= 0.0 {
                    continue;
                }
                let h = match opts.law {
                    FireLaw::Hertz => wall::force(e_star[i], radii[i], delta),
                    FireLaw::Harmonic => harmonic(e_star[i], radii[i], delta),
                };
                f[i] += w.normal * h.force;
                sum_f += h.force;
                n_c += 1;
                k_max = k_max.max(h.d_overlap);
                k_sum[i] += h.d_overlap;
                max_ov = max_ov.max(delta / radii[i]);
            }
        }
        // max |f| from the squares: sqrt is monotonic and correctly rounded
        let mut f_max2 = 0.0f64;
        for i in 0..n {
            if fixed[i] {
                f[i] = Vector::<D>::zeros();
            }
            f_max2 = f_max2.max(f[i].norm_squared());
        }
        let f_max = f_max2.sqrt();
        let mean_f = if n_c > 0 { sum_f / n_c as f64 } else { 0.0 };
        report.iterations = it;
        report.max_overlap_rel = max_ov;
        report.force_residual = if mean_f > 0.0 { f_max / mean_f } else { 0.0 };
        if max_ov <= opts.overlap_tolerance {
            report.jammed = false;
            report.converged = true;
            return report;
        }
        if report.force_residual <= opts.force_tolerance {
            report.jammed = true;
            report.converged = true;
            return report;
        }
        if it == opts.max_iterations {
            break;
        }
        // the stable explicit step is 2/sqrt(lambda_max of M^-1 K)
        // only the rules that use it pay for this pass (not StiffestContact's driven beds)
        let k_top = || k_sum.iter().copied().fold(0.0f64, f64::max).max(f64::MIN_POSITIVE);
        let dt_stable = match opts.time_step {
            FireTimeStep::StiffestContact(c) => c / k_max.max(f64::MIN_POSITIVE).sqrt(),
            FireTimeStep::StiffestParticle(c) => c / k_top().sqrt(),
            FireTimeStep::ParticleMasses(c) => c,
        };
        if let FireTimeStep::ParticleMasses(_) = opts.time_step {
            let floor = MASS_FLOOR * k_top();
            for (m, k) in mass.iter_mut().zip(&k_sum) {
                *m = k.max(floor);
            }
        }
        if dt == 0.0 {
            dt = 0.2 * dt_stable;
        }
        dt_max = dt_stable.max(dt_max * 0.0 + dt_stable);
        // FIRE mixing
        // P = f.v and the norms of the mass metric, |v|_M and |f|_M^-1, in
        // one pass (each sum in particle order, as three passes would add)
        let (mut p, mut vn2, mut fn2) = (-0.0f64, -0.0f64, -0.0f64);
        if unit_mass {
            // x / 1 and 1 x are exact: the sums below without the masses
            for i in 0..n {
                p += f[i].dot(&v[i]);
                vn2 += v[i].norm_squared();
                fn2 += f[i].norm_squared();
            }
        } else {
            for i in 0..n {
                p += f[i].dot(&v[i]);
                vn2 += mass[i] * v[i].norm_squared();
                fn2 += f[i].norm_squared() / mass[i];
            }
        }
        let (vn, fnorm) = (vn2.sqrt(), fn2.sqrt());
        if p > 0.0 {
            if fnorm > 0.0 {
                if unit_mass {
                    let mix = alpha * vn / fnorm;
                    for i in 0..n {
                        v[i] = v[i] * (1.0 - alpha) + f[i] * mix;
                    }
                } else {
                    for i in 0..n {
                        v[i] = v[i] * (1.0 - alpha) + f[i] * (alpha * vn / (fnorm * mass[i]));
                    }
                }
            }
            since_neg += 1;
            if since_neg > n_min {
                dt = (dt * f_inc).min(dt_max);
                alpha *= f_alpha;
            }
        } else {
            since_neg = 0;
            dt *= f_dec;
            alpha = alpha0;
            for x in v.iter_mut() {
                *x = Vector::<D>::zeros();
            }
        }
        dt = dt.min(dt_max);
        // semi-implicit Euler, the step capped so no particle jumps a contact;
        // the length's square root only near the cap (a step just under it
        // in |dx|^2 by round-off is taken to the exact test)
        let near_cap = step_cap * step_cap * (1.0 - 1e-12);
        for i in 0..n {
            if fixed[i] {
                continue;
            }
            v[i] += f[i] * (dt / mass[i]);
            let mut dx = v[i] * dt;
            if dx.norm_squared() > near_cap {
                let l = dx.norm();
                if l > step_cap {
                    dx *= step_cap / l;
                    v[i] *= step_cap / l;
                }
            }
            positions[i] += dx;
        }
        if list.refresh(positions, radii) {
            pc = consts(&list.pairs);
        }
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbors::overlap_of;

    /// 23 discs (spheres) at seeded random places in a patch `side`
    /// across, radii 0.5-1 and every pair a candidate: most apart, some
    /// tens overlapping (39 in 2D 6 across, 54 in 3D 4 across), one pair
    /// at coincident centres; 253 pairs, not a multiple of `LANES`.
    fn patch<const D: usize>(side: f64) -> (Vec<Vector<D>>, Vec<f64>, Vec<(usize, usize)>) {
        let mut rng = crate::packing::rng::Pcg32::new(12345);
        let mut x: Vec<Vector<D>> = (0..22).map(|_| Vector::<D>::from_fn(|_, _| side * rng.uniform())).collect();
        x.push(x[3]);
        let r: Vec<f64> = (0..x.len()).map(|_| 0.5 + 0.5 * rng.uniform()).collect();
        let pairs = (0..x.len()).flat_map(|m| (m + 1..x.len()).map(move |k| (m, k))).collect();
        (x, r, pairs)
    }

    /// The grouped kernel (with AVX2 and without) is the one-pair-at-a-time loop it replaced
    /// (overlap_of, hertz::force / harmonic) to the bit: forces,
    /// stiffness sums, the summed force, the count and the stiffest
    /// contact; the largest overlap, a product by 1 / min r instead of a
    /// quotient, to 1 ulp. In 2D and 3D.
    #[test]
    fn the_grouped_pair_forces_are_the_pairwise_loop_to_the_bit() {
        grouped_against_pairwise::<2>(6.0);
        grouped_against_pairwise::<3>(4.0);
    }

    fn grouped_against_pairwise<const D: usize>(side: f64) {
        let (x, r, pairs) = patch::<D>(side);
        let e = 1.0e11;
        let pc: Vec<PairConst> = pairs
            .iter()
            .map(|&(m, k)| PairConst {
                e_star: e,
                r_star: r[m] * r[k] / (r[m] + r[k]),
                reach: r[m] + r[k],
                inv_r_min: 1.0 / r[m].min(r[k]),
            })
            .collect();
        // the dispatcher (AVX2 where the CPU has it) and the portable kernel
        for (hertz_law, portable) in [(true, false), (true, true), (false, false), (false, true)] {
            let n = x.len();
            let (mut f, mut ks) = (vec![Vector::<D>::zeros(); n], vec![0.0; n]);
            let mut acc = Accumulators {
                f: &mut f,
                k_sum: &mut ks,
                sums: ContactSums::default(),
            };
            match (hertz_law, portable) {
                (true, false) => pair_forces::<D, true>(&pairs, &pc, &x, &mut acc),
                (true, true) => pair_forces_in::<D, true>(&pairs, &pc, &x, &mut acc),
                (false, false) => pair_forces::<D, false>(&pairs, &pc, &x, &mut acc),
                (false, true) => pair_forces_in::<D, false>(&pairs, &pc, &x, &mut acc),
            }
            let sums = acc.sums;
            let (mut f0, mut ks0, mut s0) = (vec![Vector::<D>::zeros(); n], vec![0.0; n], ContactSums::default());
            for (&(m, k), c) in pairs.iter().zip(&pc) {
                let Some((d, len, g)) = overlap_of(&x, &r, m, k) else { continue };
                let h = if hertz_law {
                    hertz::force(c.e_star, c.r_star, g)
                } else {
                    harmonic(c.e_star, c.r_star, g)
                };
                let nrm = d / len;
                f0[k] += nrm * h.force;
                f0[m] -= nrm * h.force;
                s0.sum_f += h.force;
                s0.n_c += 1;
                s0.k_max = s0.k_max.max(h.d_overlap);
                ks0[m] += h.d_overlap;
                ks0[k] += h.d_overlap;
                s0.max_ov = s0.max_ov.max(g / r[m].min(r[k]));
            }
            assert!(s0.n_c > 20 && s0.n_c < pairs.len() - 20, "a patch of both kinds: {}", s0.n_c);
            assert_eq!(f, f0, "hertz {hertz_law}, portable {portable}");
            assert_eq!(ks, ks0, "hertz {hertz_law}, portable {portable}");
            assert_eq!((sums.sum_f, sums.n_c, sums.k_max), (s0.sum_f, s0.n_c, s0.k_max));
            assert!(
                (sums.max_ov - s0.max_ov).abs() <= f64::EPSILON * s0.max_ov,
                "{} {}",
                sums.max_ov,
                s0.max_ov
            );
        }
    }

    /// A row of 20 discs of radius 1 between the side walls of a box
    /// 40 (1 + 1e-6) long: it fits with a slack of 2e-6 R a disc, and it
    /// starts with the discs shifted along the row by up to 1e-3, some
    /// pairs overlapping 2e-3 R, so that the row must share out its slack.
    fn row() -> (ParticleSystem<2>, Vec<WallLoad>, Vec<Vector<2>>) {
        let (n, length) = (20, 40.0 * (1.0 + 1e-6));
        let centres: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                let shift = if i % 2 == 0 { 1e-3 } else { -1e-3 };
                let shift = if i == 0 || i == n - 1 {
                    0.0
                } else {
                    shift * ((i * 7) % 5) as f64 / 4.0
                };
                [length * (2 * i + 1) as f64 / (2 * n) as f64 + shift, 5.0]
            })
            .collect();
        let (sys, loads) = crate::bed::test_discs::discs_in_box(&centres, 1.0, [length, 10.0]);
        let x = sys.particles.iter().map(|p| p.position_ref).collect();
        (sys, loads, x)
    }

    /// The harmonic law's reason to be: where the bed fits, its last
    /// overlaps relax geometrically and Hertz's algebraically (a contact's
    /// stiffness ~ overlap^(1/2) vanishes as it opens). Both end
    /// overlap-free to the trust region's 1e-10 R, and the last four
    /// decades (1e-6 -> 1e-10 R) take the harmonic FIRE at least a quarter
    /// fewer iterations than Hertz's (70 against 125 when written). On this
    /// uniform row the contacts soften together; a random bed's spread of
    /// overlaps is where Hertz's crawls most (the 1e4 cube's increment:
    /// 2.3x fewer iterations a decade, docs/performance.md).
    #[test]
    fn the_harmonic_law_relaxes_a_row_that_barely_fits_in_fewer_iterations() {
        let (sys, loads, start) = row();
        let radii = vec![1.0; start.len()];
        let fixed = vec![false; start.len()];
        let mut tail = Vec::new();
        for law in [FireLaw::Hertz, FireLaw::Harmonic] {
            let mut its = [0; 2];
            for (k, tol) in [1e-6, 1e-10].into_iter().enumerate() {
                let opts = FireOptions {
                    overlap_tolerance: tol,
                    law,
                    ..FireOptions::before_trust_region()
                };
                let mut x = start.clone();
                let rep = relax(&sys, &mut x, &radii, &loads, &fixed, &opts);
                assert!(rep.converged && !rep.jammed && rep.max_overlap_rel <= tol, "{law:?}: {rep:?}");
                for i in 1..x.len() {
                    assert!((x[i] - x[i - 1]).norm() >= 2.0 * (1.0 - tol), "{law:?}: {i}");
                }
                its[k] = rep.iterations;
            }
            tail.push(its[1] - its[0]);
        }
        assert!(
            4 * tail[1] < 3 * tail[0],
            "1e-6 -> 1e-10 R: Hertz {} against harmonic {} iterations",
            tail[0],
            tail[1]
        );
    }
}
