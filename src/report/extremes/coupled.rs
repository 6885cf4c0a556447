//! The coupled family (src/multiscale, in-process components, the same
//! driver `hotpress couple` runs): particle zones | rod | particle zones at
//! the chain's strains and temperatures, with zones of nothing (the pure
//! rod), of part of the chain and of all of it (the full chain), the three
//! interface schemes, and the load path that compacts, heats, unloads and
//! cools (each stage a coupled run from the reference state: the driver
//! steps the load itself).
//!
//! Balance checks on every converged cell: both walls carry the same force
//! (the column is in equilibrium), the interface residual is within its
//! tolerance, the field is finite. The distance to the full chain is given
//! in the message (a model error, not a balance: the rod approximates).
//!
//! Validity: a cell is flagged with the components' validity warnings
//! (`CoupledResult::warnings`); where they have none, with the full chain's
//! at the same load, and says so (the rod's range is not the particles').

use super::{guarded, rel_diff, Cell, Family, Size};
use crate::chain::ChainSpec;
use crate::material::Material;
use crate::multiscale::setup::{self, CaseSpec, ComponentBackend};
use hotpress_coupler::multiscale::driver::{DriverOptions, Zones};
use hotpress_coupler::multiscale::Scheme;

const INTERFACE_TOLERANCE: f64 = 1e-10;

fn options(scheme: Scheme) -> DriverOptions {
    DriverOptions {
        scheme,
        interface_tolerance: INTERFACE_TOLERANCE,
        max_iterations: 100,
        steps: 1,
        heat_floor_w: 1e-12,
    }
}

pub fn run_cell(material: &Material, n: usize, zones: (usize, usize), scheme: Scheme, eps: f64, dt_k: f64) -> Cell {
    let spec = ChainSpec::new(material.clone(), n, 3.175e-3);
    let case = format!("zones {},{} {}", zones.0, zones.1, scheme.name());
    let cell = Cell::new(Family::Coupled, case, &material.name, n, spec.radius_m, eps, dt_k, spec.h_wall_left);
    guarded(cell, |cell| {
        let case = CaseSpec::new(spec, eps, 293.0, 293.0 + dt_k);
        let r = match setup::run_coupled(&case, ComponentBackend::InProcess, Zones::Fixed(zones.0, zones.1), options(scheme)) {
            Ok(r) => r,
            Err(e) => return cell.refuse_cooled(format!("{e:#}"), case.chain.material.expansion_per_k),
        };
        cell.iterations = r.result.interface_iterations;
        let residual = r.result.steps.iter().map(|s| s.residual).fold(0.0, f64::max);
        cell.worst_residual = residual;
        let finite = r.stress_pa.is_finite() && r.heat_flow_w.is_finite() && r.result.field.iter().flatten().all(|v| v.is_finite());
        // forces below that of a 1e-6 compaction (sigma = C_n/6 eps^1.5) are
        // compared against it: the interface converges on scaled displacements
        // and temperatures, and F ~ g^1.5 has no relative accuracy as g -> 0
        let f_floor = case.chain.material.c_n() / 6.0 * 1e-9 * case.chain.cell_area();
        let f_scale = r.result.left_force_n.abs().max(r.result.right_force_n.abs()).max(f_floor);
        let mut bad = if finite {
            rel_diff(r.result.left_force_n, r.result.right_force_n, f_scale.max(1e-300))
        } else {
            f64::INFINITY
        };
        // a step may end above the tolerance only at the interface unknowns'
        // round-off floor (a load at round-off); any other excess is a failure
        let over: Vec<_> = r.result.steps.iter().filter(|s| s.residual > INTERFACE_TOLERANCE).collect();
        if over.iter().any(|s| !s.roundoff_floor) {
            bad = bad.max(residual);
        }
        let mut warnings = r.result.warnings.clone();
        if !over.is_empty() && over.iter().all(|s| s.roundoff_floor) {
            cell.message = format!(
                "interface stopped at the round-off floor of its unknowns (scaled step {residual:.1e}, above the tolerance {INTERFACE_TOLERANCE:.0e}: the load is at round-off)"
            );
        }
        let full = setup::run_full(&case);
        if let (true, Ok(full)) = (warnings.is_empty(), &full) {
            if !full.solution.warnings.is_empty() {
                let w: Vec<String> = full.solution.warnings.iter().map(|w| w.message.clone()).collect();
                warnings.push(format!("(full chain at this load) {}", w.join("; ")));
            }
        }
        cell.classify(bad, &warnings);
        let vs = match &full {
            Ok(full) => {
                let e = setup::errors(&case, &r, full);
                format!("vs full chain: stress {:.1e}, heat {:.1e}", e.stress_rel, e.heat_flow_rel)
            }
            Err(e) => format!("full chain refused: {e:#}"),
        };
        cell.message = if cell.message.is_empty() {
            vs
        } else {
            format!("{}; {vs}", cell.message)
        };
    })
}

/// The coupled matrix.
pub fn matrix(size: Size) -> Vec<Cell> {
    let full = size == Size::Full;
    let epss: &[f64] = if full {
        &[-0.01, 0.0, 1e-6, 1e-3, 0.02, 0.1, 0.5]
    } else {
        &[-0.01, 0.0, 1e-3, 0.1]
    };
    let dts: &[f64] = if full {
        &[0.0, 1e-6, 1200.0, -200.0]
    } else {
        &[0.0, 1200.0, -200.0]
    };
    let n = 200;
    let mut out = Vec::new();
    for m in [Material::ss304(), Material::teflon()] {
        for zones in [(0, 0), (20, 20), (200, 0)] {
            for &eps in epss {
                for &dt in dts {
                    out.push(run_cell(&m, n, zones, Scheme::Newton, eps, dt));
                }
            }
        }
    }
    for scheme in [Scheme::GaussSeidelAitken, Scheme::IqnIls] {
        for (eps, dt) in [(0.02, 1200.0), (1e-3, 0.0), (-0.01, 0.0)] {
            out.push(run_cell(&Material::ss304(), n, (20, 20), scheme, eps, dt));
        }
    }
    // N = 1 and 2: zones of one particle and nothing between them
    for (n, z) in [(1, (1, 0)), (2, (1, 1)), (2, (0, 0))] {
        out.push(run_cell(&Material::ss304(), n, z, Scheme::Newton, 0.02, 300.0));
    }
    // the load path: compact, heat, unload, cool (each from the reference)
    for (stage, eps, dt) in [
        ("path 1 compact", 0.02, 0.0),
        ("path 2 heat", 0.02, 1200.0),
        ("path 3 unload", 0.0, 1200.0),
        ("path 4 cool", 0.0, 0.0),
    ] {
        let mut c = run_cell(&Material::ss304(), n, (20, 20), Scheme::Newton, eps, dt);
        c.case = format!("{} {stage}", c.case);
        out.push(c);
    }
    out
}
