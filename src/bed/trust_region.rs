//! Levenberg-Marquardt (trust-region) Newton on the Hertz energy at fixed
//! temperatures: the minimal-motion globalisation of the mechanics for
//! floppy frictionless beds (physics.md section 5).
//!
//! Each iteration solves (H + lambda I) dx = -grad U with the sparse Hessian
//! of `energy.rs` (sparse Cholesky, blocks of D, symbolic analysis reused
//! while the candidate pairs stay the same; on large 3D beds first by
//! conjugate gradients preconditioned by IC(0) (or block Jacobi) to a
//! relative residual, an inexact step, falling back to the Cholesky where
//! they do not converge: see `TrustRegionOptions::iterative_from_unknowns`
//! and `preconditioner`) and accepts the step when U
//! falls; lambda follows the ratio rho of actual to predicted decrease
//! (Nielsen's rule: lambda *= max(1/3, 1 - (2 rho - 1)^3) on success, x2, x4,
//! ... on failure). With lambda large the step is steepest descent of
//! length |grad|/lambda (overdamped, no inertia); where the contact network is
//! rigid lambda falls to ~0 and the step is Newton's, converging
//! quadratically. Floppy modes are zero modes of H to which the gradient is
//! orthogonal, so they take no motion: particles move only as far as the
//! overlaps require. This is unlike FIRE, whose inertia lets a floppy bed flow
//! and crystallise before it jams (docs/beds.md).
//!
//! A step moves no particle by more than `step_cap_rel` R_min (the model is
//! local: contacts open and close), and the candidate pairs are rebuilt when
//! a particle has moved 0.4 of the neighbour margin since the last rebuild.

use super::energy::{energy_change, gradient_hessian, EnergyScales};
use super::Bed;
use crate::geometry::Increment;
use crate::linear::block_pattern::BlockMatrix;
use crate::linear::{BlockCg, BlockIncompleteCholesky, CgOptions, CgOutcome, LinearSystem};
use crate::system::Vector;
use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrustRegionOptions {
    /// Jammed and converged when max |grad U| <= this times the largest contact force.
    pub tolerance: f64,
    /// Unjammed when every overlap is below this times its smaller radius (the bed carries no load).
    pub overlap_tolerance: f64,
    pub max_iterations: usize,
    /// lambda at the start, relative to the largest contact stiffness.
    pub initial_damping: f64,
    /// Largest motion of one particle in one step, relative to the smallest radius.
    pub step_cap_rel: f64,
    /// An accepted step is also tried this many times as long (1 = never),
    /// and taken when it lowers U more: 3/2 is exact for contacts unloading
    /// to touching (see `minimise_energy`).
    pub extension: f64,
    /// Solve the damped system by conjugate gradients first when the bed
    /// has at least this many unknowns ([2D, 3D]; usize::MAX = never). A
    /// direct factorisation of a 3D contact graph costs ~N^2 flops (nested
    /// separators of N^(2/3)), one CG iteration ~N: the Cholesky was 78% of
    /// an iteration at 2000 spheres, 91% at 1e4 (docs/performance.md).
    pub iterative_from_unknowns: [usize; 2],
    /// CG's preconditioner where CG goes first.
    pub preconditioner: CgPreconditioner,
    /// The inner solve: converged at |r| <= rel_tolerance |grad U|; beyond
    /// max_iterations the iteration falls back to the Cholesky, and so do
    /// later iterations while lambda is no larger than where CG last failed.
    pub cg: CgOptions,
    /// An unconverged CG step is taken as it stands (truncated, Steihaug)
    /// instead of falling back to the Cholesky.
    pub truncated_cg: bool,
    /// Where CG first is on and block Jacobi does not converge: CG
    /// preconditioned by the Cholesky factor of an earlier iteration (the
    /// same pattern; another damping, stiffnesses a step away) before a new
    /// factorisation. A factor of H + lambda' I preconditions H + lambda I
    /// to a condition number of at most lambda' / lambda, 3 after one
    /// accepted step's fall of the damping, so a few triangular solves
    /// replace a factorisation (`None`, the default: factorise; measured,
    /// it saved factorisations but not time).
    pub lagged: Option<CgOptions>,
}

/// What preconditions the trust region's CG steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum CgPreconditioner {
    /// Each particle's own D x D block (no memory beyond the matrix's diagonal).
    BlockJacobi,
    /// Block IC(0) on the Hessian's own pattern (`linear/incomplete_cholesky.rs`):
    /// as much memory as the lower half of the matrix, no fill.
    IncompleteCholesky,
}

impl TrustRegionOptions {
    /// Whether a bed of dimension `d` with `unknowns` unknowns tries CG first.
    pub fn iterative_for(&self, d: usize, unknowns: usize) -> bool {
        match d {
            2 => unknowns >= self.iterative_from_unknowns[0],
            3 => unknowns >= self.iterative_from_unknowns[1],
            _ => false,
        }
    }
}

impl Default for TrustRegionOptions {
    fn default() -> Self {
        TrustRegionOptions {
            tolerance: 1e-10,
            // the force of a 1e-10 R overlap is 3e-11 of a 1e-3 R one's: an
            // unloaded lattice is back at touching to ~1e-10 of its load
            // (at 1e-6 R, 3e-5: the extremes' unloading check failed)
            overlap_tolerance: 1e-10,
            max_iterations: 2000,
            initial_damping: 1e-2,
            step_cap_rel: 0.05,
            extension: 1.5,
            iterative_from_unknowns: [usize::MAX, 3000],
            preconditioner: CgPreconditioner::IncompleteCholesky,
            truncated_cg: false,
            // 1e-1 took 4x the iterations of the exact step on 3D beds of
            // 1000-2000 spheres, 1e-2 1.8x, 1e-3 1.6x (docs/performance.md)
            cg: CgOptions {
                rel_tolerance: 1e-2,
                max_iterations: 100,
            },
            // off: on the 2000-sphere cube past jamming, each increment from
            // the same state, Some(1e-3 in 50) took 1-3 factorisations
            // instead of 5-13 for the same iterations and top force, but
            // the same CPU; on the cube of 1e4 its triangular solves were
            // 53% of the run and a factorisation 2.5% (docs/performance.md,
            // "The chapter 6 cube at 1e4")
            lagged: None,
        }
    }
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct TrustRegionReport {
    pub iterations: usize,
    pub factorizations: usize,
    pub rejected_steps: usize,
    /// Accepted steps taken extended (`TrustRegionOptions::extension`).
    pub extended_steps: usize,
    /// Steps solved inexactly by conjugate gradients (not factorised).
    pub iterative_steps: usize,
    /// CG iterations (matrix-vector products) over the minimisation.
    pub cg_iterations: usize,
    /// CG solves that did not converge and fell back to the Cholesky.
    pub cg_fallbacks: usize,
    /// CG solves that did not converge and were taken truncated (`TrustRegionOptions::truncated_cg`).
    pub truncated_steps: usize,
    /// Incomplete factorisations restarted with a diagonal shift (`CgPreconditioner::IncompleteCholesky`).
    pub ic_restarts: usize,
    /// Steps solved by CG preconditioned with an earlier factor
    /// (`TrustRegionOptions::lagged`; among `iterative_steps`).
    pub lagged_steps: usize,
    /// Candidate-pair rebuilds during the minimisation.
    pub rebuilds: usize,
    /// max |grad U| / largest contact force at the end.
    pub force_residual: f64,
    /// Largest overlap / radius at the end.
    pub max_overlap_rel: f64,
    /// U(start) - U(end) (J; per unit thickness of nothing: the 2D discs are spheres).
    pub energy_decrease_j: f64,
    /// lambda / largest stiffness at the end.
    pub final_damping_rel: f64,
    pub jammed: bool,
    pub converged: bool,
}

impl TrustRegionReport {
    /// This minimisation followed by `later` (from where this one ended):
    /// the counts summed, the end state's figures `later`'s.
    pub fn then(&self, later: &TrustRegionReport) -> TrustRegionReport {
        TrustRegionReport {
            iterations: self.iterations + later.iterations,
            factorizations: self.factorizations + later.factorizations,
            rejected_steps: self.rejected_steps + later.rejected_steps,
            extended_steps: self.extended_steps + later.extended_steps,
            rebuilds: self.rebuilds + later.rebuilds,
            iterative_steps: self.iterative_steps + later.iterative_steps,
            cg_iterations: self.cg_iterations + later.cg_iterations,
            cg_fallbacks: self.cg_fallbacks + later.cg_fallbacks,
            truncated_steps: self.truncated_steps + later.truncated_steps,
            ic_restarts: self.ic_restarts + later.ic_restarts,
            lagged_steps: self.lagged_steps + later.lagged_steps,
            energy_decrease_j: self.energy_decrease_j + later.energy_decrease_j,
            ..*later
        }
    }
}

impl<const D: usize> Bed<D> {
    /// Minimises the Hertz energy over the particle positions at the
    /// current temperatures and wall loads, from the current state; the
    /// candidate pairs are those of every particle (no rattler excluded).
    pub fn minimise_energy(&mut self, opts: &TrustRegionOptions) -> TrustRegionReport {
        let n = self.n_particles();
        let nd = n * D;
        let temps = self.state.temperatures_k.clone();
        let loads = self.loads.clone();
        let zeros = vec![0.0; n];
        let r_min = self.system.particles.iter().map(|p| p.radius_ref).fold(f64::INFINITY, f64::min);
        let margin = self.margin_rel * r_min;
        let cap = opts.step_cap_rel * r_min;
        let mut grad = vec![0.0; nd];
        let mut step = vec![0.0; nd];
        let iterative = opts.iterative_for(D, nd);
        let mut cg = BlockCg::<D>::new();
        let mut ic = BlockIncompleteCholesky::<D>::new();
        let mut rhs = vec![0.0; if iterative { nd } else { 0 }];
        let mut a_step = vec![0.0; rhs.len()];
        // CG did not converge at this damping: below it, factorise directly
        let mut cg_floor = 0.0f64;
        let mut du = vec![Vector::<D>::zeros(); n];
        let mut du_ext = vec![Vector::<D>::zeros(); n];
        let mut moved = vec![Vector::<D>::zeros(); n];
        let mut rep = TrustRegionReport::default();
        // already relaxed (an unjammed bed the projection left overlap-free):
        // no Hessian, whose pattern alone is 130 MB at 1e5 spheres
        let sc =
            gradient_hessian::<D, crate::linear::SparseCholesky<D>>(&self.system, &self.state.geometry, &temps, &loads, &mut grad, None);
        if sc.contacts == 0 || sc.max_overlap_rel <= opts.overlap_tolerance {
            rep.force_residual = force_residual(&grad, &sc);
            rep.max_overlap_rel = sc.max_overlap_rel;
            rep.converged = true;
            return rep;
        }
        self.mech_lu.set_pattern(n, self.system.pairs.iter().map(|p| (p.m, p.n)));
        let mut sc = gradient_hessian(
            &self.system,
            &self.state.geometry,
            &temps,
            &loads,
            &mut grad,
            Some(&mut self.mech_lu),
        );
        let mut lambda = f64::NAN;
        let mut on_diagonal = 0.0;
        let mut nu = 2.0;
        for it in 0..=opts.max_iterations {
            rep.iterations = it;
            rep.max_overlap_rel = sc.max_overlap_rel;
            rep.force_residual = force_residual(&grad, &sc);
            if sc.contacts == 0 || sc.max_overlap_rel <= opts.overlap_tolerance {
                rep.converged = true;
                rep.jammed = false;
                break;
            }
            if rep.force_residual <= opts.tolerance {
                rep.converged = true;
                rep.jammed = true;
                break;
            }
            if it == opts.max_iterations {
                break;
            }
            let k_scale = sc.max_stiffness.max(f64::MIN_POSITIVE);
            if !lambda.is_finite() {
                lambda = opts.initial_damping * k_scale;
            }
            // a floor keeps rattler rows (no contact, zero gradient) regular
            lambda = lambda.max(1e-12 * k_scale);
            rep.final_damping_rel = lambda / k_scale;
            if lambda > 1e12 * k_scale {
                break;
            }
            for r in 0..nd {
                self.mech_lu.add(r, r, lambda - on_diagonal);
            }
            on_diagonal = lambda;
            // d^T H d of an inexact step (None: the step solves the system exactly)
            let mut curvature = None;
            if iterative && lambda > cg_floor {
                for (b, g) in rhs.iter_mut().zip(&grad) {
                    *b = -g;
                }
                let a = self.mech_lu.assembled();
                let out = match opts.preconditioner {
                    CgPreconditioner::IncompleteCholesky if ic.factor(a) => {
                        cg.solve_with(a, &rhs, &mut step, &opts.cg, |r, z| ic.apply(r, z))
                    }
                    _ => cg.solve(a, &rhs, &mut step, &opts.cg),
                };
                rep.cg_iterations += out.iterations();
                match out {
                    CgOutcome::Converged { .. } => {
                        curvature = Some(step_curvature(a, &step, &mut a_step, lambda));
                        rep.iterative_steps += 1;
                    }
                    CgOutcome::NotPositiveDefinite { .. } => {
                        // as a failed Cholesky: H + lambda I is indefinite
                        lambda *= nu;
                        nu *= 2.0;
                        rep.rejected_steps += 1;
                        continue;
                    }
                    CgOutcome::NotConverged { .. } if opts.truncated_cg => {
                        // Steihaug: CG's last iterate from 0 lowers the quadratic model
                        // (each iterate does, on a positive definite system); take it
                        curvature = Some(step_curvature(a, &step, &mut a_step, lambda));
                        rep.iterative_steps += 1;
                        rep.truncated_steps += 1;
                    }
                    CgOutcome::NotConverged { .. } => {
                        rep.cg_fallbacks += 1;
                        cg_floor = lambda;
                    }
                }
            }
            if let (true, None, Some(lag)) = (iterative, curvature, opts.lagged) {
                for (b, g) in rhs.iter_mut().zip(&grad) {
                    *b = -g;
                }
                match self.mech_lu.solve_lagged(&mut cg, &rhs, &mut step, &lag) {
                    Some(CgOutcome::Converged { iterations }) => {
                        rep.cg_iterations += iterations;
                        curvature = Some(step_curvature(self.mech_lu.assembled(), &step, &mut a_step, lambda));
                        rep.iterative_steps += 1;
                        rep.lagged_steps += 1;
                    }
                    Some(CgOutcome::NotPositiveDefinite { iterations }) => {
                        // p^T A p <= 0 whatever the preconditioner: A is indefinite
                        rep.cg_iterations += iterations;
                        lambda *= nu;
                        nu *= 2.0;
                        rep.rejected_steps += 1;
                        continue;
                    }
                    Some(CgOutcome::NotConverged { iterations }) => rep.cg_iterations += iterations,
                    None => {}
                }
            }
            if curvature.is_none() {
                if self.mech_lu.factorize().is_err() {
                    lambda *= nu;
                    nu *= 2.0;
                    rep.rejected_steps += 1;
                    continue;
                }
                rep.factorizations += 1;
                for (s, g) in step.iter_mut().zip(&grad) {
                    *s = -g;
                }
                self.mech_lu.solve(&mut step);
            }
            if step.iter().any(|v| !v.is_finite()) {
                lambda *= nu;
                nu *= 2.0;
                rep.rejected_steps += 1;
                continue;
            }
            let mut smax = 0.0f64;
            for i in 0..n {
                let l2: f64 = (0..D).map(|c| step[i * D + c] * step[i * D + c]).sum();
                smax = smax.max(l2);
            }
            let smax = smax.sqrt();
            let alpha = if smax > cap { cap / smax } else { 1.0 };
            let gd: f64 = grad.iter().zip(&step).map(|(g, s)| g * s).sum();
            let dd: f64 = step.iter().map(|s| s * s).sum();
            // quadratic model at s = alpha d; an exact step has H d = -g - lambda d
            let dhd = curvature.unwrap_or(-gd - lambda * dd);
            let pred = -(alpha * gd + 0.5 * alpha * alpha * dhd);
            for i in 0..n {
                for c in 0..D {
                    du[i][c] = alpha * step[i * D + c];
                }
            }
            let mut actual = -energy_change(&self.system, &self.state.geometry, &temps, &loads, &du);
            let rho = if pred > 0.0 { actual / pred } else { -1.0 };
            // the extended step: where the contacts unload towards touching
            // the energy is homogeneous of degree 5/2 about the relaxed state,
            // H (x - x*) = 3/2 grad U, and 3/2 of the Newton step lands on it
            // (the Newton step alone only divides every overlap by 3)
            let ext = opts.extension;
            if ext > 1.0 && rho > 1e-4 && alpha * ext * smax <= cap {
                for (e, d) in du_ext.iter_mut().zip(&du) {
                    *e = d * ext;
                }
                let ae = -energy_change(&self.system, &self.state.geometry, &temps, &loads, &du_ext);
                if ae > actual {
                    actual = ae;
                    std::mem::swap(&mut du, &mut du_ext);
                    rep.extended_steps += 1;
                }
            }
            log::trace!(
                "trust region {it}: residual {:.3e}, overlap {:.3e} R, lambda {:.3e} k, rho {rho:.3}, alpha {alpha:.3}, {}",
                rep.force_residual,
                sc.max_overlap_rel,
                lambda / k_scale,
                if curvature.is_some() { "CG" } else { "Cholesky" }
            );
            if rho > 1e-4 {
                self.state
                    .geometry
                    .commit(&self.system, Increment { du: &du, dtheta: &zeros }, &loads);
                rep.energy_decrease_j += actual;
                let mut far = false;
                for (m, d) in moved.iter_mut().zip(&du) {
                    *m += d;
                    far |= m.norm() > 0.4 * margin;
                }
                if far {
                    self.rebuild(None);
                    self.mech_lu.set_pattern(n, self.system.pairs.iter().map(|p| (p.m, p.n)));
                    moved.fill(Vector::<D>::zeros());
                    rep.rebuilds += 1;
                }
                sc = gradient_hessian(
                    &self.system,
                    &self.state.geometry,
                    &temps,
                    &loads,
                    &mut grad,
                    Some(&mut self.mech_lu),
                );
                on_diagonal = 0.0;
                if alpha == 1.0 {
                    lambda *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
                }
                nu = 2.0;
            } else {
                lambda *= nu;
                nu *= 2.0;
                rep.rejected_steps += 1;
            }
        }
        rep.ic_restarts = ic.restarts;
        rep
    }
}

/// d^T H d of an inexact step d, from A = H + lambda I (one product with A).
fn step_curvature<const B: usize>(a: &BlockMatrix<B>, step: &[f64], a_step: &mut [f64], lambda: f64) -> f64 {
    a.mul_vec_symmetric(step, a_step);
    let dad: f64 = step.iter().zip(a_step.iter()).map(|(d, q)| d * q).sum();
    let dd: f64 = step.iter().map(|d| d * d).sum();
    dad - lambda * dd
}

/// max |grad U| relative to the largest contact force (0 without contacts).
fn force_residual(grad: &[f64], sc: &EnergyScales) -> f64 {
    let gmax = grad.iter().fold(0.0f64, |a, &g| a.max(g.abs()));
    if sc.max_force > 0.0 {
        gmax / sc.max_force
    } else {
        0.0
    }
}
