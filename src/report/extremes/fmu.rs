//! The FMU family: the chain and rod FMUs of `hotpress fmu --out target/fmu`
//! driven through the coupler's importer (what `hotpress sim` and
//! `hotpress couple` do: the real user path). Each cell instantiates the FMU,
//! sets its parameters, sets the wall inputs and takes one doStep; the load
//! path takes four doSteps on one instance (compact, heat, unload, cool).
//!
//! Checks on every step that returns OK: the outputs are finite, both walls
//! carry the same force, the heat into the two walls sums to zero, and the
//! outputs equal the library's solve at the same load to 1e-8 (the FMU wraps
//! the same solver; only the load stepping on a failed first try differs).
//! Validity warnings arrive through the FMU's `logValidity` log category.
//! A step the FMU refuses (Discard/Error) is a refused cell with the FMU's
//! message. Without packed FMUs every cell is `Skipped`.

use super::{guarded, rel_diff, Cell, Family, Outcome, Size};
use crate::chain::{self, ChainSpec};
use crate::continuum::{self, RodBoundary, RodSpec};
use crate::effective::{AlphaForm, ExpansionModel};
use crate::load_path::PathOptions;
use crate::material::Material;
use hotpress_coupler::{Fmu, ImportOptions, Instance};
use std::path::Path;
use std::sync::Arc;

/// Which of our FMUs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    Chain,
    Rod,
}

const R: f64 = 3.175e-3;
const N: usize = 10;
const ROD_CELLS: usize = 20;

struct Outputs {
    left_force: f64,
    right_force: f64,
    left_heat: f64,
    right_heat: f64,
    stress: f64,
    iterations: usize,
    warnings: Vec<String>,
}

fn instance(fmu: &Arc<Fmu>, which: Which, material: &str, h_w: f64) -> Result<Instance, hotpress_coupler::Error> {
    let mut i = Instance::new(fmu, "extremes", true)?;
    i.set_by_name("n_particles", &N.to_string())?;
    i.set_by_name("material", material)?;
    i.set_by_name("radius", &format!("{R:e}"))?;
    i.set_by_name("T_ref", "293")?;
    match which {
        Which::Chain => i.set_by_name("h_wall", &format!("{h_w:e}"))?,
        Which::Rod => {
            i.set_by_name("cells", &ROD_CELLS.to_string())?;
            i.set_by_name("model", "improved-full")?;
        }
    }
    i.initialize(0.0, None)?;
    Ok(i)
}

fn step(i: &mut Instance, t: f64, eps: f64, t_left: f64, t_right: f64) -> Result<Outputs, hotpress_coupler::Error> {
    let seen = i.log().len();
    i.set_real_by_name("left.displacement", 0.0)?;
    i.set_real_by_name("right.displacement", eps * 2.0 * N as f64 * R)?;
    i.set_real_by_name("left.temperature", t_left)?;
    i.set_real_by_name("right.temperature", t_right)?;
    i.do_step(t, 1.0)?;
    let kinds = ["contact-radius:", "temperature:", "expansion-domain:", "no-contact:", "rattlers:"];
    let warnings = i
        .log()
        .into_iter()
        .skip(seen)
        .filter(|l| kinds.iter().any(|k| l.contains(k)))
        .collect();
    Ok(Outputs {
        left_force: i.get_real_by_name("left.force")?,
        right_force: i.get_real_by_name("right.force")?,
        left_heat: i.get_real_by_name("left.heat_flow")?,
        right_heat: i.get_real_by_name("right.heat_flow")?,
        stress: i.get_real_by_name("stress")?,
        iterations: i.get_by_name("newton_iterations")? as usize,
        warnings,
    })
}

/// The library's answer at the same load: (stress, heat into the right wall).
fn library(which: Which, material: &Material, h_w: f64, eps: f64, t_left: f64, t_right: f64) -> Option<(f64, f64)> {
    let mut spec = ChainSpec::new(material.clone(), N, R);
    spec.h_wall_left = h_w;
    spec.h_wall_right = h_w;
    match which {
        Which::Chain => chain::solve(spec, eps, t_left, t_right, &PathOptions::default())
            .ok()
            .map(|s| (s.stress_pa, s.right_heat_flow_w)),
        Which::Rod => {
            let rs = RodSpec::for_chain(&spec, ROD_CELLS, ExpansionModel::Improved(AlphaForm::Full));
            let bc = RodBoundary::strain(&rs, eps, t_left, t_right);
            continuum::solve(rs, &bc).ok().map(|s| (s.stress_pa, s.right.heat_flow_w))
        }
    }
}

#[allow(clippy::too_many_arguments)]
/// `stress_floor`: the smallest stress compared at its own scale (see `load_path`).
fn classify(
    cell: &mut Cell,
    o: &Outputs,
    which: Which,
    material: &Material,
    h_w: f64,
    eps: f64,
    t_left: f64,
    t_right: f64,
    stress_floor: f64,
) {
    cell.iterations = o.iterations;
    cell.worst_residual = 0.0;
    let vals = [o.left_force, o.right_force, o.left_heat, o.right_heat, o.stress];
    // heat relative to the larger of the heat flows and one contact's heat
    // across 1 K (2 a k with a = R sqrt(eps), eq. 2.10): with equal wall
    // temperatures the heat flows are round-off with no scale of their own
    let contact_1k = 2.0 * R * eps.abs().max(1e-6).sqrt() * material.conductivity_w_per_mk;
    let heat_scale = o.left_heat.abs().max(o.right_heat.abs()).max(contact_1k);
    let mut bad = if vals.iter().all(|v| v.is_finite()) {
        rel_diff(o.left_force, o.right_force, 1e-300).max((o.left_heat + o.right_heat).abs() / heat_scale.max(1e-300))
    } else {
        f64::INFINITY
    };
    let mut note = String::new();
    match library(which, material, h_w, eps, t_left, t_right) {
        Some((s, q)) => {
            let d = rel_diff(o.stress, s, stress_floor).max(rel_diff(o.right_heat, q, contact_1k));
            if d > 1e-8 {
                note = format!("differs from the library by {d:.3e}");
                bad = f64::INFINITY;
            }
        }
        None => note = "the library refuses this load (the FMU solved it with more increments)".into(),
    }
    cell.classify(bad, &o.warnings);
    if bad > super::BALANCE_TOLERANCE {
        note = format!(
            "{note}; outputs: force {:e} / {:e} N, heat {:e} / {:e} W, stress {:e} Pa",
            o.left_force, o.right_force, o.left_heat, o.right_heat, o.stress
        );
    }
    if !note.is_empty() {
        cell.message = if cell.message.is_empty() {
            note
        } else {
            format!("{}; {note}", cell.message)
        };
    }
}

fn label(dir: &Path, fmu: &Path) -> String {
    fmu.strip_prefix(dir).unwrap_or(fmu).display().to_string()
}

pub fn run_cell(fmu: &Arc<Fmu>, case: &str, which: Which, material: &Material, eps: f64, dt_k: f64, h_w: f64) -> Cell {
    let cell = Cell::new(Family::Fmu, case, &material.name, N, R, eps, dt_k, h_w);
    guarded(cell, |cell| {
        let mut i = match instance(fmu, which, &material.name, h_w) {
            Ok(i) => i,
            Err(e) => return cell.refuse(e),
        };
        match step(&mut i, 0.0, eps, 293.0, 293.0 + dt_k) {
            Ok(o) => classify(cell, &o, which, material, h_w, eps, 293.0, 293.0 + dt_k, 1e-300),
            Err(e) => cell.refuse_cooled(e, material.expansion_per_k),
        }
    })
}

/// Five doSteps on one instance: compact, heat, unload to eps/4 and to
/// eps = 0 (hot), cool to T_ref: the exactly touching state, as the chain's
/// path (`cooling_back_to_the_touching_state_converges`).
pub fn load_path(fmu: &Arc<Fmu>, case: &str, which: Which, material: &Material, eps: f64, dt_k: f64) -> Vec<Cell> {
    let h_w = 1e7;
    let mut inst = instance(fmu, which, &material.name, h_w);
    let stages = [
        ("path 1 compact", eps, 0.0),
        ("path 2 heat", eps, dt_k),
        ("path 3 unload", eps / 4.0, dt_k),
        ("path 4 unload to touching", 0.0, dt_k),
        ("path 5 cool to touching", 0.0, 0.0),
    ];
    let mut out = Vec::new();
    // the largest stress of the path so far: stresses are compared relative
    // to the larger of the two, but not below 1e-8 of it, since the
    // touching state's (1e-15 Pa through the FMU, 0 fresh) are round-off of
    // the overlaps the path left, with no scale of their own (as the chain's)
    let mut path_stress = 0.0f64;
    for (k, (stage, e, dt)) in stages.into_iter().enumerate() {
        let cell = Cell::new(Family::Fmu, format!("{case} {stage}"), &material.name, N, R, e, dt, h_w);
        out.push(guarded(cell, |cell| {
            let i = match inst.as_mut() {
                Ok(i) => i,
                Err(err) => return cell.refuse(format!("{err}")),
            };
            match step(i, k as f64, e, 293.0, 293.0 + dt) {
                Ok(o) => {
                    path_stress = path_stress.max(o.stress.abs());
                    classify(
                        cell,
                        &o,
                        which,
                        material,
                        h_w,
                        e,
                        293.0,
                        293.0 + dt,
                        (1e-8 * path_stress).max(1e-300),
                    )
                }
                Err(err) => cell.refuse(err),
            }
        }));
    }
    out
}

/// The FMU matrix; every cell `Skipped` when `dir` holds no packed FMUs.
pub fn matrix(size: Size, dir: &Path) -> Vec<Cell> {
    let full = size == Size::Full;
    let chain_fmus = [dir.join("fmi2/hotpress_chain.fmu"), dir.join("fmi3/hotpress_chain.fmu")];
    let rod_fmu = dir.join("fmi2/hotpress_rod.fmu");
    let epss: &[f64] = if full {
        &[-0.01, 0.0, 1e-6, 1e-3, 0.02, 0.1, 0.5]
    } else {
        &[-0.01, 0.0, 1e-3, 0.1]
    };
    let dts = [0.0, 1200.0, -200.0];
    let mut out = Vec::new();
    let load = |p: &Path| Fmu::load(p, &ImportOptions::default());
    for p in &chain_fmus {
        let case = label(dir, p);
        let fmu = match load(p) {
            Ok(f) => f,
            Err(e) => {
                let mut c = Cell::new(Family::Fmu, &case, "-", N, R, 0.0, 0.0, 0.0);
                c.outcome = Outcome::Skipped;
                c.message = format!("not loaded ({e}); run `hotpress fmu --out target/fmu`");
                out.push(c);
                continue;
            }
        };
        for m in [Material::ss304(), Material::teflon()] {
            for &eps in epss {
                for dt in dts {
                    out.push(run_cell(&fmu, &case, Which::Chain, &m, eps, dt, 1e7));
                }
            }
            for h in [0.0, 1e12] {
                out.push(run_cell(&fmu, &case, Which::Chain, &m, 0.02, 1200.0, h));
            }
        }
        out.extend(load_path(&fmu, &case, Which::Chain, &Material::ss304(), 0.02, 1200.0));
    }
    let case = label(dir, &rod_fmu);
    match load(&rod_fmu) {
        Ok(fmu) => {
            for m in [Material::ss304(), Material::teflon()] {
                for &eps in epss {
                    for dt in dts {
                        out.push(run_cell(&fmu, &case, Which::Rod, &m, eps, dt, f64::INFINITY));
                    }
                }
            }
            out.extend(load_path(&fmu, &case, Which::Rod, &Material::ss304(), 0.02, 1200.0));
        }
        Err(e) => {
            let mut c = Cell::new(Family::Fmu, &case, "-", N, R, 0.0, 0.0, 0.0);
            c.outcome = Outcome::Skipped;
            c.message = format!("not loaded ({e}); run `hotpress fmu --out target/fmu`");
            out.push(c);
        }
    }
    out
}
