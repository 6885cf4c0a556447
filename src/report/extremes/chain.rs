//! The chain family: strains from walls pulled apart to eps = 0.5, wall
//! temperature differences from 0 to 1200 K and cooling below T_ref, h_w from
//! 0 to 1e12, teflon with alpha Delta T up to 0.3 (linear against volumetric),
//! radii from 1 um to 1 m, N in {1, 2, 1e6}; and the load path that
//! compacts, heats, unloads and cools.

use super::{guarded, rel_diff, Cell, Family, Outcome, Size};
use crate::chain::{self, Chain, ChainLoad, ChainSolution, ChainSpec};
use crate::laws::ExpansionLaw;
use crate::load_path::PathOptions;
use crate::material::Material;

/// Relative force and heat imbalance over every contact of the chain (1D:
/// every contact carries the same force and heat in equilibrium, so
/// neighbouring contacts differing is a particle out of balance); infinite
/// when an output is not finite.
///
/// Heat imbalances are relative to the larger of the largest heat flow and
/// the heat one contact carries across 1 K (2 a k, eq. 2.10): with every wall
/// at one temperature the heat flows are round-off (~1e-15 W) and have no
/// scale of their own.
pub fn imbalance(sol: &ChainSolution, conductivity_w_per_mk: f64) -> f64 {
    let f = sol.contacts.iter().map(|c| c.force_n.abs()).fold(0.0, f64::max);
    let a = sol.contacts.iter().map(|c| c.contact_radius_m).fold(0.0, f64::max);
    let q = sol
        .contacts
        .iter()
        .map(|c| c.heat_flow_w.abs())
        .fold(2.0 * a * conductivity_w_per_mk * 1.0, f64::max);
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
        && sol.contacts.iter().all(|c| c.force_n.is_finite() && c.heat_flow_w.is_finite())
        && sol.stress_pa.is_finite()
        && sol.heat_flow_w.is_finite();
    if finite {
        worst
    } else {
        f64::INFINITY
    }
}

fn record(cell: &mut Cell, sol: &ChainSolution, k: f64) {
    cell.iterations = sol.newton_iterations;
    cell.worst_residual = sol.force_residual.max(sol.heat_residual);
    let warnings: Vec<String> = sol.warnings.iter().map(|w| w.message.clone()).collect();
    cell.classify(imbalance(sol, k), &warnings);
}

#[allow(clippy::too_many_arguments)]
pub fn run_cell(material: Material, n: usize, radius_m: f64, eps: f64, dt_k: f64, h_w: f64, expansion: ExpansionLaw) -> Cell {
    let mut cell = Cell::new(Family::Chain, "", &material.name, n, radius_m, eps, dt_k, h_w);
    cell.expansion = expansion;
    guarded(cell, |cell| {
        let k = material.conductivity_w_per_mk;
        let alpha = material.expansion_per_k;
        let mut spec = ChainSpec::new(material, n, radius_m);
        spec.h_wall_left = h_w;
        spec.h_wall_right = h_w;
        spec.expansion = expansion;
        match chain::solve(spec, eps, 293.0, 293.0 + dt_k, &PathOptions::default()) {
            Ok(sol) => record(cell, &sol, k),
            Err(e) => cell.refuse_cooled(e, alpha),
        }
    })
}

/// Compact (cold), heat the right wall, unload to eps/4 and then to eps = 0
/// (hot), cool back to T_ref (the exactly touching state), cool both walls
/// below it (a slack chain). Each stage
/// warm-starts from the last, and must equal a solve from the reference
/// state at the same load (1D elasticity with one equilibrium: no path
/// dependence) to 1e-8.
pub fn load_path(material: Material, n: usize, eps: f64, dt_k: f64) -> Vec<Cell> {
    let t0 = 293.0;
    let stages = [
        ("path 1 compact", eps, t0, t0),
        ("path 2 heat", eps, t0, t0 + dt_k),
        ("path 3 unload", eps / 4.0, t0, t0 + dt_k),
        ("path 4 unload to touching", 0.0, t0, t0 + dt_k),
        ("path 5 cool to touching", 0.0, t0, t0),
        ("path 6 cool below T_ref", 0.0, t0 - 100.0, t0 - 100.0),
    ];
    let spec = ChainSpec::new(material.clone(), n, 3.175e-3);
    let mut chain = Chain::new(spec.clone()).ok();
    let mut cells = Vec::new();
    // the largest wall force of the path so far (see the fresh-solve check)
    let mut path_force = 0.0f64;
    for (name, e, tl, tr) in stages {
        let cell = Cell::new(Family::Chain, name, &material.name, n, spec.radius_m, e, tr - tl, spec.h_wall_left);
        cells.push(guarded(cell, |cell| {
            let Some(ch) = chain.as_mut() else {
                cell.refuse("an earlier stage failed");
                return;
            };
            let load = match ChainLoad::strain(&spec, e, tl, tr) {
                Ok(l) => l,
                Err(err) => return cell.refuse(err),
            };
            if let Err(err) = ch.solve(load, &PathOptions::default()) {
                cell.refuse(format!("{err} (warm start from the previous stage)"));
                chain = None;
                return;
            }
            let sol = ch.solution();
            path_force = path_force.max(sol.wall_force_n.abs());
            record(cell, &sol, material.conductivity_w_per_mk);
            if matches!(cell.outcome, Outcome::Converged | Outcome::Flagged) {
                if let Ok(fresh) = chain::solve(spec.clone(), e, tl, tr, &PathOptions::default()) {
                    // relative to the larger force, but not below 1e-8 of the
                    // path's largest: the touching state's forces (1e-20 N
                    // warm, 0 fresh) are round-off of the overlaps the path
                    // left and have no scale of their own (as the heat floor)
                    let scale_f = fresh.wall_force_n.abs().max(sol.wall_force_n.abs()).max(1e-8 * path_force);
                    let a = sol.contacts.iter().map(|c| c.contact_radius_m).fold(0.0, f64::max);
                    let q_floor = (2.0 * a * material.conductivity_w_per_mk).max(1e-300);
                    let d = rel_diff(sol.wall_force_n, fresh.wall_force_n, scale_f.max(1e-300)).max(rel_diff(
                        sol.heat_flow_w,
                        fresh.heat_flow_w,
                        q_floor,
                    ));
                    if d > 1e-8 {
                        cell.outcome = Outcome::Unbalanced;
                        cell.message = format!("warm-started answer differs from a fresh solve by {d:.3e}");
                    }
                }
            }
        }));
    }
    cells
}

/// The chain matrix: `Full` adds the million-particle chains and more strains.
pub fn matrix(size: Size) -> Vec<Cell> {
    let full = size == Size::Full;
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
    cells.extend(load_path(Material::ss304(), 10, 0.02, 1200.0));
    cells.extend(load_path(Material::teflon(), 10, 0.02, 300.0));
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
