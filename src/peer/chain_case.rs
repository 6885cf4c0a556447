//! The 1D chain of chapter 3 as a LIGGGHTS case: the deck, and the comparison
//! of LIGGGHTS's static state with hotpress's.
//!
//! Choices (docs/peers.md): particles on the x axis of a 3D box, y = z = 0, and
//! `fix setforce NULL 0 0` so the compressed chain cannot buckle; both walls are
//! square mesh walls of a rigid wall type; the right wall moves by eps L0 at
//! constant speed over five wave crossings, then stays.

use super::deck::{Constraint, Deck, DeckMaterial, DeckParticle, DeckStages, DeckWall};
use super::dump::Frame;
use super::law::{self, Conduction};
use crate::chain::{ChainSolution, ChainSpec};
use crate::error::{Error, Result};
use serde::Serialize;

/// Density and heat capacity of the presets (peer-only inputs: a static state
/// does not depend on them; the dynamics that reach it do).
pub fn density_kg_per_m3(material: &str) -> f64 {
    match material {
        "aluminium" => 2700.0,
        "teflon" => 2200.0,
        _ => 8000.0,
    }
}

/// The stopping tolerances and step caps of a chain run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainRunOptions {
    pub mech_tolerance: f64,
    pub thermal_tolerance: f64,
    /// Cap on LIGGGHTS timesteps per stage (mechanical, thermal).
    pub max_steps: u64,
    pub restitution: f64,
}

impl Default for ChainRunOptions {
    fn default() -> Self {
        ChainRunOptions {
            mech_tolerance: 1e-6,
            thermal_tolerance: 1e-5,
            max_steps: 20_000_000,
            restitution: 0.3,
        }
    }
}

/// LIGGGHTS's conductances on a hotpress chain state: left wall, pairs, right wall.
pub fn liggghts_conductances(spec: &ChainSpec, sol: &ChainSolution, mode: Conduction) -> Vec<f64> {
    let (kp, kw) = mode.conductivities(spec.material.conductivity_w_per_mk);
    let n = sol.particles.len();
    let r = spec.radius_m;
    let mut h = Vec::with_capacity(n + 1);
    h.push(law::wall_conductance(kp, kw, r, sol.contacts[0].overlap_m));
    for i in 1..n {
        h.push(law::pair_conductance(kp, kp, r, r, sol.particles[i].x_m - sol.particles[i - 1].x_m));
    }
    h.push(law::wall_conductance(kp, kw, r, sol.contacts[n].overlap_m));
    h
}

/// The steady heat flow (W, right to left) LIGGGHTS's law predicts on the
/// hotpress geometry: all contacts in series.
pub fn predicted_heat_flow(spec: &ChainSpec, sol: &ChainSolution, mode: Conduction, t_left: f64, t_right: f64) -> f64 {
    let resist: f64 = liggghts_conductances(spec, sol, mode).iter().map(|h| 1.0 / h).sum();
    (t_right - t_left) / resist
}

/// The deck of a chain: `sol` is hotpress's solution of the same case (with
/// alpha = 0), used only for the time step, damping and residual scales.
pub fn deck(
    spec: &ChainSpec,
    eps: f64,
    t_left: f64,
    t_right: f64,
    sol: &ChainSolution,
    mode: Conduction,
    opts: &ChainRunOptions,
) -> Result<Deck> {
    let n = spec.n_particles;
    let r = spec.radius_m;
    let l0 = spec.length_ref();
    let m = &spec.material;
    let rho = density_kg_per_m3(&m.name);
    let mass = rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    // the stiffest contact at the end state, dF/dg = 3/2 F/g (Hertz)
    let k_max = sol
        .contacts
        .iter()
        .filter(|c| c.overlap_m > 0.0)
        .map(|c| 1.5 * c.force_n / c.overlap_m)
        .fold(0.0, f64::max);
    if k_max.is_nan() || k_max <= 0.0 {
        return Err(Error::invalid(
            "strain",
            eps,
            "> 0: the chain must be compressed for a LIGGGHTS comparison",
        ));
    }
    let omega_c = (k_max / mass).sqrt();
    // the highest mode is below 2 omega_c: 20 steps per period of it
    let dt = 2.0 * std::f64::consts::PI / (2.0 * omega_c) / 20.0;
    // the lowest mode of the interior (pair stiffness), critically damped by fix
    // viscous: every mode then decays at least at omega_1 (overdamping it is slower)
    let k_pair = sol.contacts[1..n]
        .iter()
        .filter(|c| c.overlap_m > 0.0)
        .map(|c| 1.5 * c.force_n / c.overlap_m)
        .fold(f64::INFINITY, f64::min);
    let k_pair = if k_pair.is_finite() { k_pair } else { k_max };
    let omega_1 = 2.0 * (k_pair / mass).sqrt() * (std::f64::consts::PI / (2.0 * (n as f64 + 1.0))).sin();
    let gamma = 2.0 * mass * omega_1;
    let move_steps = ((5.0 * n as f64 / omega_c) / dt).ceil().max(100.0) as u64;
    let check_every = ((0.5 / omega_1) / dt).ceil().clamp(50.0, 5000.0) as u64;
    let (kp, kw) = mode.conductivities(m.conductivity_w_per_mk);
    let h = liggghts_conductances(spec, sol, mode);
    let h_node = (0..n).map(|i| h[i] + h[i + 1]).fold(0.0, f64::max);
    // scaled heat capacity: m c = 4 dt sum(H), half the explicit stability limit
    let c_scaled = 4.0 * dt * h_node / mass;
    let e_wall = m.youngs_modulus_pa * law::RIGID_FACTOR;
    let materials = vec![
        DeckMaterial {
            youngs_modulus_pa: m.youngs_modulus_pa,
            poisson_ratio: m.poisson_ratio,
            conductivity_w_per_mk: kp,
            heat_capacity_j_per_kgk: c_scaled,
        },
        DeckMaterial {
            youngs_modulus_pa: e_wall,
            poisson_ratio: m.poisson_ratio,
            conductivity_w_per_mk: kw,
            heat_capacity_j_per_kgk: c_scaled,
        },
    ];
    let particles = (0..n)
        .map(|i| DeckParticle {
            position_m: [(2 * i + 1) as f64 * r, 0.0, 0.0],
            radius_m: r,
            density_kg_per_m3: rho,
            material: 0,
        })
        .collect();
    let wall = |name: &str, x: f64, t: f64, travel: f64| DeckWall {
        name: name.into(),
        axis: 0,
        centre_m: [x, 0.0, 0.0],
        size_m: [3.0 * r; 2],
        temperature_k: t,
        material: 1,
        travel_m: [travel, 0.0, 0.0],
    };
    let max_checks = |every: u64| (opts.max_steps / every).max(1);
    let q_scale = predicted_heat_flow(spec, sol, mode, t_left, t_right).abs().max(1e-300);
    Ok(Deck {
        title: format!(
            "chain of {n} {} spheres, eps {eps}, {t_left} -> {t_right} K, conduction {}",
            m.name,
            mode.label()
        ),
        box_lo_m: [-r, -2.0 * r, -2.0 * r],
        box_hi_m: [l0 + r, 2.0 * r, 2.0 * r],
        materials,
        particles,
        walls: vec![wall("left", 0.0, t_left, 0.0), wall("right", l0, t_right, -eps * l0)],
        initial_temperature_k: spec.t_ref_k,
        constraint: Constraint::Line,
        stages: DeckStages {
            timestep_s: dt,
            restitution: opts.restitution,
            viscous_gamma: gamma,
            move_steps,
            check_every,
            mech_max_checks: max_checks(check_every),
            thermal_max_checks: max_checks(check_every),
            mech_tolerance: opts.mech_tolerance,
            force_scale_n: sol.wall_force_n,
            thermal_tolerance: opts.thermal_tolerance,
            heat_scale_w: q_scale,
        },
        second_thermal: None,
    })
}

/// LIGGGHTS's final chain state, read from its dumps.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LiggghtsChainState {
    pub x_m: Vec<f64>,
    pub temperature_k: Vec<f64>,
    /// Pair contact forces (N) and heat flows (W, towards the left), left to right.
    pub pair_force_n: Vec<f64>,
    pub pair_heat_w: Vec<f64>,
    pub left_force_n: f64,
    pub right_force_n: f64,
    /// Heat from each wall into the chain (W).
    pub left_heat_in_w: f64,
    pub right_heat_in_w: f64,
}

/// Builds the state from the atoms, pairs and walls dumps.
pub fn read_state(atoms: &Frame, pairs: &Frame, walls: &Frame) -> Result<LiggghtsChainState> {
    let atoms = atoms.sorted_by_first();
    let x = atoms.column("x")?;
    let t = atoms.column("f_Temp[0]")?;
    let n = x.len();
    let mut pair_force = vec![0.0; n.saturating_sub(1)];
    let mut pair_heat = vec![0.0; n.saturating_sub(1)];
    for row in &pairs.rows {
        let (a, b) = (row[0] as usize, row[1] as usize);
        let (lo, hi) = (a.min(b), a.max(b));
        if hi != lo + 1 || hi > n {
            return Err(Error::Parse {
                file: "pairs.dump".into(),
                message: format!("contact {a}-{b} is not between neighbours of a chain"),
            });
        }
        pair_force[lo - 1] = (row[3] * row[3] + row[4] * row[4] + row[5] * row[5]).sqrt();
        // column 8: heat into atom a from atom b; towards the left is into the lower id
        pair_heat[lo - 1] = if a == lo { row[7] } else { -row[7] };
    }
    let (mut lf, mut rf, mut lq, mut rq) = (0.0, 0.0, 0.0, 0.0);
    for row in &walls.rows {
        let f = (row[3] * row[3] + row[4] * row[4] + row[5] * row[5]).sqrt();
        // column 1: the wall (mesh) index, in the deck's order (left, right)
        if row[0] == 0.0 {
            lf += f;
            lq += row[7];
        } else {
            rf += f;
            rq += row[7];
        }
    }
    Ok(LiggghtsChainState {
        x_m: x,
        temperature_k: t,
        pair_force_n: pair_force,
        pair_heat_w: pair_heat,
        left_force_n: lf,
        right_force_n: rf,
        left_heat_in_w: lq,
        right_heat_in_w: rq,
    })
}

/// One line of a comparison table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompareRow {
    pub quantity: String,
    pub hotpress: f64,
    pub liggghts: f64,
    /// |liggghts - hotpress| / |hotpress| (or the absolute difference where said).
    pub difference: f64,
    pub note: String,
}

fn rel(a: f64, b: f64) -> f64 {
    (b - a).abs() / a.abs().max(1e-300)
}

/// The comparison of one LIGGGHTS run with hotpress.
pub fn compare(
    spec: &ChainSpec,
    sol: &ChainSolution,
    lg: &LiggghtsChainState,
    mode: Conduction,
    t_left: f64,
    t_right: f64,
) -> Vec<CompareRow> {
    let n = sol.particles.len();
    let mut rows = Vec::new();
    let mut push = |q: &str, h: f64, l: f64, d: f64, note: &str| {
        rows.push(CompareRow {
            quantity: q.into(),
            hotpress: h,
            liggghts: l,
            difference: d,
            note: note.into(),
        })
    };
    push(
        "right wall force (N)",
        sol.right_force_n,
        lg.right_force_n,
        rel(sol.right_force_n, lg.right_force_n),
        "relative",
    );
    push(
        "left wall force (N)",
        sol.left_force_n,
        lg.left_force_n,
        rel(sol.left_force_n, lg.left_force_n),
        "relative",
    );
    let fmax = sol.contacts[1..n]
        .iter()
        .zip(&lg.pair_force_n)
        .map(|(c, f)| rel(c.force_n, *f))
        .fold(0.0, f64::max);
    push(
        "contact forces, worst pair (N)",
        sol.contacts[n / 2].force_n,
        lg.pair_force_n.get((n / 2).saturating_sub(1)).copied().unwrap_or(0.0),
        fmax,
        "relative, worst of all pairs (values: middle pair)",
    );
    let g = 2.0 * spec.radius_m * sol.strain.abs();
    let dx = sol
        .particles
        .iter()
        .zip(&lg.x_m)
        .map(|(p, x)| (p.x_m - x).abs())
        .fold(0.0, f64::max);
    push(
        "positions, worst particle (m)",
        sol.particles[n - 1].x_m,
        lg.x_m[n - 1],
        dx / g,
        "max |dx| / (2 R eps), the mean overlap (values: last particle)",
    );
    let span = (t_right - t_left).abs().max(1e-300);
    let dt = sol
        .particles
        .iter()
        .zip(&lg.temperature_k)
        .map(|(p, t)| (p.temperature_k - t).abs())
        .fold(0.0, f64::max);
    push(
        "temperatures, worst particle (K)",
        sol.particles[0].temperature_k,
        lg.temperature_k[0],
        dt / span,
        "max |dT| / (T_right - T_left) (values: first particle)",
    );
    // hotpress heat_flow is right to left, i.e. into the chain at the right wall
    push(
        "heat in at the right wall (W)",
        sol.heat_flow_w,
        lg.right_heat_in_w,
        rel(sol.heat_flow_w, lg.right_heat_in_w),
        "relative",
    );
    push(
        "heat out at the left wall (W)",
        sol.heat_flow_w,
        -lg.left_heat_in_w,
        rel(sol.heat_flow_w, -lg.left_heat_in_w),
        "relative",
    );
    let pred = predicted_heat_flow(spec, sol, mode, t_left, t_right);
    push(
        "LIGGGHTS law on hotpress geometry (W)",
        pred,
        lg.right_heat_in_w,
        rel(pred, lg.right_heat_in_w),
        "relative: confirms the derived law (hotpress column: the prediction)",
    );
    rows
}
