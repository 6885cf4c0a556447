//! Load stepping (section 3.3): the walls move and heat from the current
//! state to the target in increments, each warm-started from the last, with
//! automatic step cutting when Newton fails; and the choice of which
//! equations a scene needs at all ("model only what a scene requires").

use crate::error::{Error, Result};
use crate::linear::LinearSystem;
use crate::newton::{self, NewtonOptions, NewtonReport, State, Workspace};
use crate::system::{ParticleSystem, Vector, WallLoad, WallThermal};
use serde::Serialize;

/// Which equations were solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolvePath {
    /// Mechanics and heat together (thermal expansion couples them).
    Coupled,
    /// No thermal expansion: mechanics first, then one (linear) heat solve on the final contacts.
    MechanicsThenHeat,
    /// Every wall at one temperature (or all insulated): uniform temperature, mechanics only.
    MechanicsOnly,
}

/// Guesses the state at the next load from the current one.
pub trait Predictor<const D: usize> {
    /// Fills `du` (displacement increments from the current base) for the
    /// move `from` -> `to`, and `temps` (absolute temperatures) unless
    /// `temps_given`: then the solve path has fixed them already (uniform,
    /// or held while the mechanics is solved alone) and `du` must fit them.
    #[allow(clippy::too_many_arguments)]
    fn predict(
        &self,
        sys: &ParticleSystem<D>,
        state: &State<D>,
        from: &[WallLoad],
        to: &[WallLoad],
        temps_given: bool,
        du: &mut [Vector<D>],
        temps: &mut [f64],
    );

    /// Moves `state` to the guess at `to`: by default [`Predictor::predict`]
    /// committed as increments. A predictor that knows each contact's
    /// overlap and temperature step writes them instead: formed as
    /// differences of displacements and temperatures they carry only the
    /// round-off of those (in a chain of 1e6 particles the far end moves
    /// 1e5 overlaps; 5e-7 of an overlap measured).
    #[allow(clippy::too_many_arguments)]
    fn advance(
        &self,
        sys: &ParticleSystem<D>,
        state: &mut State<D>,
        from: &[WallLoad],
        to: &[WallLoad],
        temps_given: bool,
        du: &mut [Vector<D>],
        temps: &mut [f64],
    ) {
        self.predict(sys, state, from, to, temps_given, du, temps);
        for (t, s) in temps.iter_mut().zip(&state.temperatures_k) {
            *t -= s; // absolute guess -> increment
        }
        state.commit(sys, du, temps, to);
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathOptions {
    /// Equal load increments to start with.
    pub steps: usize,
    /// Halvings of an increment allowed before giving up.
    pub max_cuts: usize,
    pub newton: NewtonOptions,
}

impl Default for PathOptions {
    fn default() -> Self {
        PathOptions {
            steps: 1,
            max_cuts: 16,
            newton: NewtonOptions::default(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PathReport {
    pub path: SolvePath,
    /// Load increments that converged.
    pub steps: usize,
    /// Increments that failed and were halved.
    pub cuts: usize,
    /// Newton iterations summed over every converged increment (and the heat solve).
    pub newton_iterations: usize,
    pub force_residual: f64,
    pub heat_residual: f64,
}

/// The equations the scene needs at `loads`.
pub fn choose_path<const D: usize>(sys: &ParticleSystem<D>, loads: &[WallLoad]) -> (SolvePath, Option<f64>) {
    let mut held: Vec<f64> = sys
        .walls
        .iter()
        .zip(loads)
        .filter(|(w, _)| !matches!(w.thermal, WallThermal::Insulated) && w.thermal.h_w() > 0.0)
        .map(|(_, l)| l.temperature_k)
        .collect();
    held.dedup();
    let uniform = match held.as_slice() {
        [] => None,
        [t, rest @ ..] if rest.iter().all(|r| r == t) => Some(*t),
        _ => {
            return if sys.expansion_couples() {
                (SolvePath::Coupled, None)
            } else {
                (SolvePath::MechanicsThenHeat, None)
            }
        }
    };
    (SolvePath::MechanicsOnly, uniform)
}

fn mask<const D: usize>(sys: &ParticleSystem<D>, mech: bool, heat: bool) -> Vec<bool> {
    (0..sys.n_unknowns()).map(|r| if r % (D + 1) < D { mech } else { heat }).collect()
}

/// Moves the state from the loads `from` to `to`.
#[allow(clippy::too_many_arguments)]
pub fn solve<const D: usize, M: LinearSystem>(
    sys: &ParticleSystem<D>,
    state: &mut State<D>,
    from: &[WallLoad],
    to: &[WallLoad],
    opts: &PathOptions,
    predictor: &dyn Predictor<D>,
    jac: &mut M,
    ws: &mut Workspace<D>,
) -> Result<PathReport> {
    for (i, (f, t)) in from.iter().zip(to).enumerate() {
        for (name, v) in [("displacement_m", t.displacement_m), ("temperature_k", t.temperature_k)] {
            if !v.is_finite() {
                return Err(Error::invalid(&format!("wall {} {name}", sys.walls[i].name), v, "finite"));
            }
        }
        let _ = f;
    }
    let (path, uniform) = choose_path(sys, to);
    let free = match path {
        SolvePath::Coupled => mask(sys, true, true),
        _ => mask(sys, true, false),
    };
    let mut report = PathReport {
        path,
        steps: 0,
        cuts: 0,
        newton_iterations: 0,
        force_residual: 0.0,
        heat_residual: 0.0,
    };
    let n = sys.n_particles();
    let mut du = vec![Vector::<D>::zeros(); n];
    let mut temps = vec![0.0; n];
    let interp = |lam: f64| -> Vec<WallLoad> {
        from.iter()
            .zip(to)
            .map(|(a, b)| WallLoad {
                displacement_m: a.displacement_m + lam * (b.displacement_m - a.displacement_m),
                temperature_k: a.temperature_k + lam * (b.temperature_k - a.temperature_k),
            })
            .collect()
    };
    let steps = opts.steps.max(1);
    let full = 1.0 / steps as f64;
    let (mut lam, mut dlam) = (0.0f64, full);
    let mut current = from.to_vec();
    let mut step_index = 0usize;
    while lam < 1.0 {
        let lam_try = if lam + dlam > 1.0 - 1e-12 { 1.0 } else { lam + dlam };
        let target = interp(lam_try);
        // restore point for a cut; clone_from reuses the buffers of the last one
        match ws.saved.as_mut() {
            Some(s) => s.clone_from(state),
            None => ws.saved = Some(state.clone()),
        }
        let temps_given = if let Some(t) = uniform {
            temps.fill(t);
            true
        } else if path != SolvePath::Coupled {
            temps.copy_from_slice(&state.temperatures_k);
            true
        } else {
            false
        };
        predictor.advance(sys, state, &current, &target, temps_given, &mut du, &mut temps);
        let r: NewtonReport = newton::solve(sys, state, &target, &free, &opts.newton, jac, ws);
        report.force_residual = r.force_residual;
        report.heat_residual = r.heat_residual;
        if r.converged {
            report.newton_iterations += r.iterations;
            report.steps += 1;
            step_index += 1;
            lam = lam_try;
            current = target;
            dlam = (dlam * 2.0).min(full);
        } else {
            state.clone_from(ws.saved.as_ref().expect("saved above"));
            report.cuts += 1;
            dlam *= 0.5;
            if report.cuts > opts.max_cuts {
                return Err(Error::NoConvergence {
                    step: step_index + 1,
                    fraction: lam_try,
                    reached: lam,
                    iterations: r.iterations,
                    force_residual: r.force_residual,
                    heat_residual: r.heat_residual,
                    tolerance: opts.newton.tolerance,
                    worst_particle: r.worst_particle,
                });
            }
        }
    }
    if path == SolvePath::MechanicsThenHeat {
        let heat = mask(sys, false, true);
        let r = newton::solve(sys, state, to, &heat, &opts.newton, jac, ws);
        report.newton_iterations += r.iterations;
        report.heat_residual = r.heat_residual;
        if !r.converged {
            return Err(Error::NoConvergence {
                step: step_index + 1,
                fraction: 1.0,
                reached: 1.0,
                iterations: r.iterations,
                force_residual: r.force_residual,
                heat_residual: r.heat_residual,
                tolerance: opts.newton.tolerance,
                worst_particle: r.worst_particle,
            });
        }
    }
    Ok(report)
}
