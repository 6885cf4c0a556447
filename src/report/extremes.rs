//! `hotpress report extremes`: the chain pushed to the edges of the model
//! (issue 8): every cell either converges and passes the balance checks,
//! converges with a validity warning, or is refused with an error that names
//! the cause. No cell may panic or hang (every solve has iteration and
//! step-cutting limits).

use crate::chain::{self, ChainSolution, ChainSpec};
use crate::laws::ExpansionLaw;
use crate::load_path::PathOptions;
use crate::material::Material;
use anyhow::Result;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// One cell of the matrix.
#[derive(Debug, Clone)]
pub struct Cell {
    pub material: String,
    pub n: usize,
    pub radius_m: f64,
    pub eps: f64,
    pub dt_k: f64,
    pub h_w: f64,
    pub expansion: ExpansionLaw,
    pub outcome: Outcome,
    pub iterations: usize,
    pub time_s: f64,
    pub worst_residual: f64,
    /// Warning or error text.
    pub message: String,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Converged, balances hold, no warning.
    Converged,
    /// Converged, balances hold, with a validity warning.
    Flagged,
    /// Refused with an error naming the cause.
    Refused,
    /// Converged but a balance check failed: a bug.
    Unbalanced,
}

/// Relative force and heat imbalance over every contact of the chain (1D:
/// every contact carries the same force and heat in equilibrium).
pub fn imbalance(sol: &ChainSolution) -> f64 {
    let f = sol.contacts.iter().map(|c| c.force_n.abs()).fold(0.0, f64::max);
    let q = sol.contacts.iter().map(|c| c.heat_flow_w.abs()).fold(0.0, f64::max);
    let mut worst = 0.0f64;
    for w in sol.contacts.windows(2) {
        if f > 0.0 {
            worst = worst.max((w[0].force_n - w[1].force_n).abs() / f);
        }
        if q > 0.0 {
            worst = worst.max((w[0].heat_flow_w - w[1].heat_flow_w).abs() / q);
        }
    }
    let finite = sol
        .particles
        .iter()
        .all(|p| p.x_m.is_finite() && p.temperature_k.is_finite() && p.radius_m.is_finite())
        && sol.stress_pa.is_finite()
        && sol.heat_flow_w.is_finite();
    if finite {
        worst
    } else {
        f64::INFINITY
    }
}

#[allow(clippy::too_many_arguments)]
pub fn run_cell(material: Material, n: usize, radius_m: f64, eps: f64, dt_k: f64, h_w: f64, expansion: ExpansionLaw) -> Cell {
    let mut spec = ChainSpec::new(material.clone(), n, radius_m);
    spec.h_wall_left = h_w;
    spec.h_wall_right = h_w;
    spec.expansion = expansion;
    let t0 = Instant::now();
    let r = chain::solve(spec, eps, 293.0, 293.0 + dt_k, &PathOptions::default());
    let time_s = t0.elapsed().as_secs_f64();
    let mut cell = Cell {
        material: material.name,
        n,
        radius_m,
        eps,
        dt_k,
        h_w,
        expansion,
        outcome: Outcome::Refused,
        iterations: 0,
        time_s,
        worst_residual: f64::NAN,
        message: String::new(),
    };
    match r {
        Ok(sol) => {
            cell.iterations = sol.newton_iterations;
            cell.worst_residual = sol.force_residual.max(sol.heat_residual);
            // the solver's scaled tolerance is 1e-10; contact-by-contact sums allow 1e-8
            let bad = imbalance(&sol);
            cell.outcome = if bad > 1e-8 {
                cell.message = format!("imbalance {bad:.3e}");
                Outcome::Unbalanced
            } else if !sol.warnings.is_empty() {
                cell.message = sol.warnings.iter().map(|w| w.message.clone()).collect::<Vec<_>>().join("; ");
                Outcome::Flagged
            } else {
                Outcome::Converged
            };
        }
        Err(e) => cell.message = e.to_string(),
    }
    cell
}

/// The matrix: `full` adds the million-particle chains and more strains.
pub fn matrix(full: bool) -> Vec<Cell> {
    let mut cells = Vec::new();
    let epss: &[f64] = if full {
        &[-0.01, 0.0, 1e-9, 1e-6, 1e-3, 0.02, 0.1, 0.2, 0.5]
    } else {
        &[-0.01, 0.0, 1e-9, 1e-6, 1e-3, 0.1, 0.5]
    };
    let dts = [0.0, 1e-6, 1200.0, -200.0];
    let hs = [0.0, 1.0, 1e7, 1e12];
    for m in [Material::ss304(), Material::teflon()] {
        for &eps in epss {
            for &dt in &dts {
                for &h in &hs {
                    cells.push(run_cell(m.clone(), 10, 3.175e-3, eps, dt, h, ExpansionLaw::Linear));
                }
            }
        }
    }
    // teflon: alpha dT up to 0.3, linear against volumetric
    for law in [ExpansionLaw::Linear, ExpansionLaw::Volumetric] {
        for dt in [400.0, 1200.0] {
            cells.push(run_cell(Material::teflon(), 10, 3.175e-3, 0.02, dt, 1e7, law));
        }
    }
    // radii from 1 um to 1 m, N = 1 and 2
    for r in [1e-6, 1.0] {
        cells.push(run_cell(Material::ss304(), 10, r, 0.02, 300.0, 1e7, ExpansionLaw::Linear));
    }
    for n in [1usize, 2] {
        cells.push(run_cell(Material::ss304(), n, 3.175e-3, 0.02, 300.0, 1e7, ExpansionLaw::Linear));
    }
    if full {
        cells.push(run_cell(
            Material::ss304(),
            1_000_000,
            3.175e-3,
            0.02,
            300.0,
            1e7,
            ExpansionLaw::Linear,
        ));
        cells.push(run_cell(
            Material::teflon(),
            1_000_000,
            3.175e-3,
            0.02,
            100.0,
            1e7,
            ExpansionLaw::Linear,
        ));
    }
    cells
}

pub fn run(out: &Path) -> Result<()> {
    std::fs::create_dir_all(out)?;
    let cells = matrix(true);
    let mut md = String::from("# The extremes matrix (chain)\n\nGenerated by `hotpress report extremes --out docs/extremes`. Each row is one chain solve (left wall 293 K, right wall 293 K + dT, both walls h_w), classified as converged (balances hold to 1e-8 contact by contact), flagged (converged, with a validity warning), or refused (an error naming the cause). `unbalanced` would be a bug; the CI test (`tests/extremes_chain.rs`) runs the reduced matrix and fails on it.\n\n");
    let count = |o: Outcome| cells.iter().filter(|c| c.outcome == o).count();
    writeln!(
        md,
        "Summary: {} cells, {} converged, {} flagged, {} refused, {} unbalanced.\n",
        cells.len(),
        count(Outcome::Converged),
        count(Outcome::Flagged),
        count(Outcome::Refused),
        count(Outcome::Unbalanced)
    )?;
    md.push_str("| material | N | R (m) | eps | dT (K) | h_w | expansion | outcome | Newton it. | time (s) | worst scaled residual | message |\n|---|---:|---:|---:|---:|---:|---|---|---:|---:|---:|---|\n");
    for c in &cells {
        writeln!(
            md,
            "| {} | {} | {:e} | {:e} | {} | {:e} | {:?} | {:?} | {} | {:.2e} | {:.1e} | {} |",
            c.material,
            c.n,
            c.radius_m,
            c.eps,
            c.dt_k,
            c.h_w,
            c.expansion,
            c.outcome,
            c.iterations,
            c.time_s,
            c.worst_residual,
            c.message.replace('|', "/")
        )?;
    }
    md.push_str(
        "\n## What hotpress returns where the physics is ambiguous\n\n\
         - eps = 0 with dT = 0: the touching state, zero force and zero heat (reference gaps within round-off of zero are exactly touching).\n\
         - eps < 0 (walls pulled apart): no contact carries anything; force and heat are zero and the particles stay where the affine predictor put them (the problem has no unique answer for free particles: any positions without overlap are equilibria).\n\
         - h_w = 0: both walls insulated, no heat crosses them, the temperature stays uniform at T_ref (the steady problem with no heat input has no other answer), path `mechanics-only`.\n\
         - Cooling one wall below T_ref at a small stroke (the refused cells): the cold particles shrink by more than the \
         stroke squeezes them. In 1D one open contact unloads the whole chain, and with no contact no heat flows, so the \
         particles would stay at T_ref and not shrink: there is no steady state with a finite contact network; the limit \
         is a chain whose contacts barely touch, with vanishing force and heat. Newton cannot converge to that limit and \
         hotpress refuses the cell, naming the load step, both residuals and the worst particle.\n",
    );
    crate::atomic_write::write(&out.join("README.md"), md.as_bytes())?;
    Ok(())
}
