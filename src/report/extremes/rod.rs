//! The continuum rod family (src/continuum): the conventional rod and the
//! improved one (alpha~ of eqs. 5.25 and 5.26) at the chain's strains and
//! temperatures, one cell and many, teflon up to and past the domain of
//! alpha~ (1 - alpha theta > 0 for 5.26), and the load path that compacts,
//! heats, unloads and cools. The rod's ends are held at the wall
//! temperatures (Dirichlet: h_w is shown as inf).
//!
//! Balance checks on every converged cell, cell by cell: the heat through
//! each cell, k~ A Delta T / Delta x with k~ of the (uniform) stress, equals
//! the rod's heat flow; each cell's strain equals its constitutive law
//! a(theta) - b(theta) c0 sigma^(2/3) at its mid temperature; the cells'
//! strains add up to the imposed compaction.

use super::{guarded, rel_diff, Cell, Family, Outcome, Size};
use crate::continuum::constitutive::LawConstants;
use crate::continuum::{Rod, RodBoundary, RodSolution, RodSpec};
use crate::effective::{AlphaForm, ExpansionModel};
use crate::laws::ConductanceModel;
use crate::material::Material;

fn spec(material: &Material, n: usize, cells: usize, model: ExpansionModel) -> RodSpec {
    let mut c = crate::chain::ChainSpec::new(material.clone(), n, 3.175e-3);
    c.conductance = ConductanceModel::BatchelorObrien;
    RodSpec::for_chain(&c, cells, model)
}

/// Worst relative imbalance of a rod solution (infinite when not finite).
pub fn imbalance(spec: &RodSpec, sol: &RodSolution, eps: f64) -> f64 {
    let finite = sol.stress_pa.is_finite()
        && sol.heat_flow_w.is_finite()
        && sol
            .nodes
            .iter()
            .all(|n| n.displacement_m.is_finite() && n.temperature_k.is_finite());
    if !finite {
        return f64::INFINITY;
    }
    let m = sol.cells;
    let dx = spec.length_m / m as f64;
    let mut worst = 0.0f64;
    // ends: the same force, heat in equals heat out
    worst = worst.max(rel_diff(sol.left.force_n, sol.right.force_n, 1e-300));
    let q_floor = sol.heat_flow_w.abs().max(1e-300);
    worst = worst.max((sol.left.heat_flow_w + sol.right.heat_flow_w).abs() / q_floor);
    if !sol.contact {
        // lost contact: nothing is carried (the nodes are a placeholder)
        let carried = sol.stress_pa.abs() + sol.heat_flow_w.abs();
        return if carried == 0.0 { worst } else { f64::INFINITY };
    }
    let t_max = sol.nodes.iter().map(|n| n.temperature_k.abs()).fold(0.0, f64::max);
    // strains relative to the largest of the imposed, the thermal and the elastic strain
    let thermal = spec.material.expansion_per_k * sol.nodes.iter().map(|n| (n.temperature_k - spec.t_ref_k).abs()).fold(0.0, f64::max);
    let total = -(sol.nodes[m].displacement_m - sol.nodes[0].displacement_m) / spec.length_m;
    let k = sol.conductivity_w_per_mk;
    let law = LawConstants::new(spec.expansion, &spec.material, sol.phi_z);
    let s = law.compliance(sol.stress_pa);
    let strain_scale = eps.abs().max(thermal).max(s).max(1e-12);
    worst = worst.max((total - eps).abs() / strain_scale);
    // a cell's heat from its nodal temperatures loses the digits of
    // T / Delta T_cell (temperatures are absolute): allow 64 ulps of T
    let q_round = k * spec.area_m2 * 64.0 * f64::EPSILON * t_max / dx;
    let q_scale = sol.heat_flow_w.abs().max(q_round / super::BALANCE_TOLERANCE).max(1e-300);
    for w in sol.nodes.windows(2) {
        let q = k * spec.area_m2 * (w[1].temperature_k - w[0].temperature_k) / dx;
        if sol.heat_flow_w != 0.0 || q != 0.0 {
            worst = worst.max((q - sol.heat_flow_w).abs() / q_scale);
        }
        let theta = 0.5 * (w[0].temperature_k + w[1].temperature_k) - spec.t_ref_k;
        let Ok(cl) = law.at(theta) else {
            return f64::INFINITY;
        };
        let strain = (w[1].displacement_m - w[0].displacement_m) / dx;
        let expected = cl.a - cl.b * s;
        worst = worst.max((strain - expected).abs() / strain_scale);
    }
    worst
}

fn record(cell: &mut Cell, spec: &RodSpec, sol: &RodSolution, eps: f64) {
    cell.iterations = sol.newton_iterations;
    cell.worst_residual = if sol.converged { 0.0 } else { f64::NAN };
    if !sol.converged {
        return cell.refuse("rod Newton did not converge");
    }
    let warnings: Vec<String> = sol.warnings.iter().map(|w| w.message.clone()).collect();
    cell.classify(imbalance(spec, sol, eps), &warnings);
}

fn model_label(model: ExpansionModel) -> String {
    match model {
        ExpansionModel::Conventional => "conventional".into(),
        ExpansionModel::Improved(f) => format!("improved {}", f.name()),
        ExpansionModel::Fitted(a) => format!("fitted {a:e}"),
    }
}

pub fn run_cell(material: &Material, cells: usize, model: ExpansionModel, eps: f64, dt_k: f64) -> Cell {
    let n = 10;
    let case = format!("{} cells={cells}", model_label(model));
    let cell = Cell::new(Family::Rod, case, &material.name, n, 3.175e-3, eps, dt_k, f64::INFINITY);
    guarded(cell, |cell| {
        let sp = spec(material, n, cells, model);
        let bc = RodBoundary::strain(&sp, eps, 293.0, 293.0 + dt_k);
        match Rod::new(sp.clone()).and_then(|mut r| r.solve(&bc)) {
            Ok(sol) => record(cell, &sp, &sol, eps),
            Err(e) => cell.refuse(e),
        }
    })
}

/// Compact, heat, unload, cool; every stage warm-started from the last and
/// equal to a fresh solve at the same load (the rod is elastic) to 1e-9.
pub fn load_path(material: &Material, model: ExpansionModel, eps: f64, dt_k: f64) -> Vec<Cell> {
    let stages = [
        ("path 1 compact", eps, 0.0),
        ("path 2 heat", eps, dt_k),
        ("path 3 unload", 0.0, dt_k),
        ("path 4 cool", 0.0, 0.0),
    ];
    let cells = 20;
    let sp = spec(material, 10, cells, model);
    let mut rod = Rod::new(sp.clone());
    let mut out = Vec::new();
    for (stage, e, dt) in stages {
        let case = format!("{} cells={cells} {stage}", model_label(model));
        let cell = Cell::new(Family::Rod, case, &material.name, 10, 3.175e-3, e, dt, f64::INFINITY);
        out.push(guarded(cell, |cell| {
            let bc = RodBoundary::strain(&sp, e, 293.0, 293.0 + dt);
            let r = match rod.as_mut() {
                Ok(r) => r,
                Err(err) => return cell.refuse(format!("{err}")),
            };
            match r.solve(&bc) {
                Ok(sol) => {
                    record(cell, &sp, &sol, e);
                    if matches!(cell.outcome, Outcome::Converged | Outcome::Flagged) {
                        if let Ok(fresh) = crate::continuum::solve(sp.clone(), &bc) {
                            let d =
                                rel_diff(sol.stress_pa, fresh.stress_pa, 1e-300).max(rel_diff(sol.heat_flow_w, fresh.heat_flow_w, 1e-300));
                            if d > 1e-9 {
                                cell.outcome = Outcome::Unbalanced;
                                cell.message = format!("warm-started answer differs from a fresh solve by {d:.3e}");
                            }
                        }
                    }
                }
                Err(err) => cell.refuse(err),
            }
        }));
    }
    out
}

/// The rod matrix.
pub fn matrix(size: Size) -> Vec<Cell> {
    let full = size == Size::Full;
    let epss: &[f64] = if full {
        &[-0.01, 0.0, 1e-9, 1e-6, 1e-3, 0.02, 0.1, 0.2, 0.5]
    } else {
        &[-0.01, 0.0, 1e-6, 1e-3, 0.1, 0.5]
    };
    let dts = [0.0, 1e-6, 1200.0, -200.0];
    let models = [
        ExpansionModel::Conventional,
        ExpansionModel::Improved(AlphaForm::Full),
        ExpansionModel::Improved(AlphaForm::Approx),
    ];
    let mut out = Vec::new();
    for m in [Material::ss304(), Material::teflon()] {
        for model in models {
            for &eps in epss {
                for dt in dts {
                    out.push(run_cell(&m, 20, model, eps, dt));
                }
            }
        }
    }
    // one cell and many; teflon past the domain of alpha~ 5.26 (alpha theta = 1.25 at the hot end)
    for model in models {
        out.push(run_cell(&Material::ss304(), 1, model, 0.02, 300.0));
        out.push(run_cell(&Material::ss304(), if full { 100_000 } else { 2000 }, model, 0.02, 300.0));
        out.push(run_cell(&Material::teflon(), 20, model, 0.02, 5000.0));
        out.push(run_cell(&Material::teflon(), 20, model, 0.3, -1000.0));
    }
    for model in models {
        out.extend(load_path(&Material::ss304(), model, 0.02, 1200.0));
    }
    out.extend(load_path(
        &Material::teflon(),
        ExpansionModel::Improved(AlphaForm::Full),
        0.02,
        300.0,
    ));
    out
}
