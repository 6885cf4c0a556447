//! Newton-Raphson on displacements and temperatures together (section 3.3),
//! globalised for Hertz contacts (physics.md section 5): a residual scaled
//! per equation type, a tiny Levenberg shift for unloaded contacts and
//! rattlers, a step limit that keeps loaded contacts from snapping open in one
//! iteration, and a backtracking line search on the scaled residual.

use crate::assembly::{self, Scales};
use crate::geometry::{Geometry, Increment};
use crate::linear::LinearSystem;
use crate::system::{ParticleSystem, Vector, WallLoad};

/// Settings of one Newton solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonOptions {
    /// Convergence when max |force residual| / max contact force and
    /// max |heat residual| / max contact heat flow are both below this.
    pub tolerance: f64,
    pub max_iterations: usize,
    /// Levenberg shift, relative to the largest contact stiffness (and
    /// conductance), added only to rows whose diagonal is below it: rows of
    /// rattlers and touching contacts. A shift on every row would slow the
    /// long-wavelength modes of long chains (eigenvalues ~ k / N^2).
    pub shift: f64,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        NewtonOptions {
            tolerance: 1e-10,
            max_iterations: 40,
            shift: 1e-9,
        }
    }
}

/// The unknowns of a solve: the geometry (displacements folded into its base)
/// and every particle's temperature.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct State<const D: usize> {
    pub geometry: Geometry<D>,
    pub temperatures_k: Vec<f64>,
}

impl<const D: usize> State<D> {
    /// Applies increments of displacement and temperature at the given wall loads.
    pub fn commit(&mut self, sys: &ParticleSystem<D>, du: &[Vector<D>], dtheta: &[f64], loads: &[WallLoad]) {
        self.geometry.commit(sys, Increment { du, dtheta }, loads);
        for (t, d) in self.temperatures_k.iter_mut().zip(dtheta) {
            *t += d;
        }
    }
}

/// Residuals after a Newton solve, converged or not.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NewtonReport {
    pub iterations: usize,
    /// max |force residual| / max contact force.
    pub force_residual: f64,
    /// max |heat residual| / max contact heat flow.
    pub heat_residual: f64,
    /// The particle with the largest scaled residual.
    pub worst_particle: usize,
    pub converged: bool,
    pub scales_max_force: f64,
    pub scales_max_heat: f64,
}

/// Scratch space reused across iterations and load steps (no allocation in the loop).
#[derive(Debug, Default, Clone)]
pub struct Workspace<const D: usize> {
    residual: Vec<f64>,
    trial: Vec<f64>,
    step: Vec<f64>,
    du: Vec<Vector<D>>,
    dtheta: Vec<f64>,
    /// The load path's restore point.
    pub(crate) saved: Option<State<D>>,
}

fn measure<const D: usize>(res: &[f64], free: &[bool], s: &Scales) -> (f64, f64, usize, f64) {
    let b = D + 1;
    let fs = s.max_force.max(f64::MIN_POSITIVE);
    let qs = s.max_heat.max(f64::MIN_POSITIVE);
    let (mut rf, mut rq, mut worst, mut worst_v, mut merit) = (0.0f64, 0.0f64, 0, -1.0, 0.0);
    for (i, chunk) in res.chunks_exact(b).enumerate() {
        let mut pv = 0.0f64;
        for (c, &r) in chunk.iter().enumerate() {
            if !free[i * b + c] {
                continue;
            }
            let v = if c < D { r / fs } else { r / qs };
            merit += v * v;
            pv = pv.max(v.abs());
            if c < D {
                rf = rf.max(v.abs());
            } else {
                rq = rq.max(v.abs());
            }
        }
        if pv > worst_v {
            worst_v = pv;
            worst = i;
        }
    }
    (rf, rq, worst, merit)
}

/// Solves the equilibrium at `loads` from `state` (whose geometry base must
/// already be at these loads). Unknowns with `free[row] == false` keep their value.
pub fn solve<const D: usize, M: LinearSystem>(
    sys: &ParticleSystem<D>,
    state: &mut State<D>,
    loads: &[WallLoad],
    free: &[bool],
    opts: &NewtonOptions,
    jac: &mut M,
    ws: &mut Workspace<D>,
) -> NewtonReport {
    let n = sys.n_unknowns();
    let b = D + 1;
    ws.residual.resize(n, 0.0);
    ws.trial.resize(n, 0.0);
    ws.step.resize(n, 0.0);
    ws.du.resize(sys.n_particles(), Vector::<D>::zeros());
    ws.dtheta.resize(sys.n_particles(), 0.0);
    let mut report = NewtonReport::default();
    // The residual and Jacobian of an accepted trial point are those of the
    // next iterate: assemble once per iteration, not twice. The start is
    // checked on its residual alone: a good guess (the chain's) leaves
    // nothing to do, and then no Jacobian is needed.
    let mut scales = assemble_at(sys, state, loads, free, &mut ws.residual, None::<&mut M>);
    let mut jacobian_current = false;

    for it in 0..=opts.max_iterations {
        let (rf, rq, worst, merit0) = measure::<D>(&ws.residual, free, &scales);
        report = NewtonReport {
            iterations: it,
            force_residual: rf,
            heat_residual: rq,
            worst_particle: worst,
            converged: rf <= opts.tolerance && rq <= opts.tolerance,
            scales_max_force: scales.max_force,
            scales_max_heat: scales.max_heat,
        };
        log::trace!("newton iteration {it}: force {rf:.3e} heat {rq:.3e} worst particle {worst}");
        if report.converged || it == opts.max_iterations {
            return report;
        }
        if !jacobian_current {
            assemble_at(sys, state, loads, free, &mut ws.residual, Some(&mut *jac));
            jacobian_current = true;
        }
        // Levenberg shift on near-empty rows: keeps rattlers and touching
        // contacts (zero stiffness, physics.md section 1) solvable.
        let mu_u = opts.shift * scales.max_stiffness.max(f64::MIN_POSITIVE);
        let mu_t = opts.shift * scales.max_conductance.max(f64::MIN_POSITIVE);
        for i in 0..sys.n_particles() {
            for c in 0..b {
                let r = i * b + c;
                let mu = if c < D { mu_u } else { mu_t };
                if free[r] && jac.diagonal(r).abs() < mu {
                    jac.add(r, r, -mu);
                }
            }
        }
        if let Err(row) = jac.factorize() {
            report.worst_particle = row / b;
            return report;
        }
        for (s, r) in ws.step.iter_mut().zip(&ws.residual) {
            *s = -r;
        }
        jac.solve(&mut ws.step);
        if ws.step.iter().any(|v| !v.is_finite()) {
            return report;
        }
        let mut tau = step_limit(sys, state, loads, &ws.step);

        // Backtracking on the scaled residual, scales frozen at this iterate.
        let fs = scales.max_force.max(f64::MIN_POSITIVE);
        let qs = scales.max_heat.max(f64::MIN_POSITIVE);
        let mut accepted = None;
        for _ in 0..40 {
            for i in 0..sys.n_particles() {
                for c in 0..D {
                    ws.du[i][c] = tau * ws.step[i * b + c];
                }
                ws.dtheta[i] = tau * ws.step[i * b + D];
            }
            let inc = Increment {
                du: &ws.du,
                dtheta: &ws.dtheta,
            };
            let trial_scales = assembly::assemble(
                sys,
                &state.geometry,
                Some(inc),
                &state.temperatures_k,
                loads,
                free,
                &mut ws.trial,
                Some(&mut *jac),
            );
            let mut merit = 0.0;
            for (r, v) in ws.trial.iter().enumerate() {
                if free[r] {
                    let x = if r % b < D { v / fs } else { v / qs };
                    merit += x * x;
                }
            }
            if merit.is_finite() && merit <= (1.0 - 1e-4 * tau) * merit0 {
                accepted = Some(trial_scales);
                break;
            }
            tau *= 0.5;
        }
        let Some(trial_scales) = accepted else {
            log::debug!("line search found no decrease at iteration {it}");
            return report;
        };
        state.commit(sys, &ws.du, &ws.dtheta, loads);
        std::mem::swap(&mut ws.residual, &mut ws.trial);
        scales = trial_scales;
    }
    report
}

/// Residual (and, given one, Jacobian) at the state itself, no increment.
fn assemble_at<const D: usize, M: LinearSystem>(
    sys: &ParticleSystem<D>,
    state: &State<D>,
    loads: &[WallLoad],
    free: &[bool],
    residual: &mut [f64],
    jac: Option<&mut M>,
) -> assembly::Scales {
    assembly::assemble(sys, &state.geometry, None, &state.temperatures_k, loads, free, residual, jac)
}

/// Largest step fraction that keeps every loaded contact at >= 10% of its
/// overlap (to first order): Hertz stiffness vanishes at g = 0, so a full
/// Newton step from a stiff state can fling contacts wide open.
fn step_limit<const D: usize>(sys: &ParticleSystem<D>, state: &State<D>, loads: &[WallLoad], step: &[f64]) -> f64 {
    let b = D + 1;
    let g = &state.geometry;
    let t = &state.temperatures_k;
    let mut tau = 1.0f64;
    let su = |i: usize| Vector::<D>::from_fn(|c, _| step[i * b + c]);
    for (k, p) in sys.pairs.iter().enumerate() {
        let (dr_m, drt_m) = sys.radius_change(p.m, t[p.m]);
        let (dr_n, drt_n) = sys.radius_change(p.n, t[p.n]);
        let overlap = g.pair_gap[k] + dr_m + dr_n;
        if overlap <= 0.0 || g.pair_length[k] <= 0.0 {
            continue;
        }
        let nrm = g.pair_vector[k] / g.pair_length[k];
        let dg = -nrm.dot(&(su(p.n) - su(p.m))) + drt_m * step[p.m * b + D] + drt_n * step[p.n * b + D];
        if overlap + dg < 0.1 * overlap {
            tau = tau.min(0.9 * overlap / -dg);
        }
    }
    for (w, wall) in sys.walls.iter().enumerate() {
        for (c, &i) in wall.candidates.iter().enumerate() {
            let (dr, drt) = sys.radius_change(i, t[i]);
            let overlap = g.wall_gap[w][c] + (loads[w].displacement_m - g.wall_displacement[w]) + dr;
            if overlap <= 0.0 {
                continue;
            }
            let dg = -wall.normal.dot(&su(i)) + drt * step[i * b + D];
            if overlap + dg < 0.1 * overlap {
                tau = tau.min(0.9 * overlap / -dg);
            }
        }
    }
    tau
}
