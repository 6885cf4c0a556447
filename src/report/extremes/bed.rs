//! The bed family (through the public API of src/bed): small lattices in 2D
//! and 3D, a mixed bed of a soft insulator and a stiff conductor (stiffness
//! ratio 1e2, conductivity ratio 500), a small random (deposited) bed, beds
//! pulled apart, N in {1, 2}; strains, wall temperatures and h_w as for the
//! chain; and the load path that compacts, heats, unloads and cools.
//!
//! Balance checks on every converged cell: the residual of every particle
//! in the solve (force and heat, relative to the largest contact force and
//! heat flow), the walls' forces as a vector and their heat flows summed.

use super::{guarded, Cell, Family, Outcome, Size};
use crate::analysis;
use crate::assembly;
use crate::bed::{boundary::BoundaryCondition, wall_names, Bed, BedSetup, IncrementReport};
use crate::linear::DenseSystem;
use crate::material::Material;
use crate::packing::ballistic_deposition::{deposit, DepositionSpec};
use crate::packing::lattice::{lattice, LatticeKind};
use crate::packing::{Packing, SizeDistribution};
use crate::system::{Laws, WallLoad};

/// A stiff conductor against teflon: E x 100 and k x 500 of teflon's, the
/// ratios the issue asks for (ss304 against teflon is 86 and 30, aluminium
/// against teflon 28 and 486; neither pair has both).
pub fn stiff_conductor() -> Material {
    let t = Material::teflon();
    Material {
        name: "stiff-conductor".into(),
        youngs_modulus_pa: 100.0 * t.youngs_modulus_pa,
        poisson_ratio: 0.29,
        conductivity_w_per_mk: 500.0 * t.conductivity_w_per_mk,
        expansion_per_k: 17.3e-6,
        max_temperature_k: 1670.0,
    }
}

/// What a bed case is built from.
#[derive(Debug, Clone)]
pub struct BedCase<const D: usize> {
    pub name: String,
    pub packing: Packing<D>,
    pub materials: Vec<Material>,
    /// Lattices carry load through collinear contacts: keep their "rattlers".
    pub remove_rattlers: bool,
}

impl<const D: usize> BedCase<D> {
    fn material_label(&self) -> String {
        self.materials.iter().map(|m| m.name.as_str()).collect::<Vec<_>>().join("/")
    }

    fn bed(&self, h_w: f64) -> crate::Result<Bed<D>> {
        let setup = BedSetup {
            packing: self.packing.clone(),
            materials: self.materials.clone(),
            wall_names: wall_names(D),
            wall_thermal: BoundaryCondition::TopHot.thermal(D, h_w),
            laws: Laws::default(),
        };
        let mut bed = Bed::new(setup)?;
        bed.remove_rattlers = self.remove_rattlers;
        Ok(bed)
    }

    fn loads(&self, eps: f64, t_hot: f64) -> Vec<WallLoad> {
        BoundaryCondition::TopHot.loads(self.packing.box_size.as_slice(), eps, 293.0, t_hot)
    }
}

/// A lattice case; `mixed` alternates teflon and the stiff conductor.
pub fn lattice_case<const D: usize>(kind: LatticeKind, counts: [usize; D], mixed: bool) -> BedCase<D> {
    let mut packing = lattice::<D>(kind, counts, 4e-3).expect("valid lattice");
    let materials = if mixed {
        for (i, m) in packing.materials.iter_mut().enumerate() {
            // a checkerboard: every contact is teflon against the conductor
            let idx = packing.positions[i].iter().map(|x| (x / 8e-3).floor() as usize).sum::<usize>();
            *m = idx % 2;
        }
        vec![Material::teflon(), stiff_conductor()]
    } else {
        vec![Material::ss304()]
    };
    let label = counts.iter().map(|c| c.to_string()).collect::<Vec<_>>().join("x");
    BedCase {
        name: format!("{D}D {kind:?} {label}{}", if mixed { " mixed" } else { "" }),
        packing,
        materials,
        remove_rattlers: false,
    }
}

/// A small deposited 2D bed (polydisperse ss304, rattlers removed).
pub fn random_case(count: usize) -> BedCase<2> {
    let packing = deposit::<2>(&DepositionSpec {
        count,
        width_m: vec![0.05],
        sizes: SizeDistribution::Uniform {
            min_radius_m: 3e-3,
            max_radius_m: 5e-3,
        },
        material_fractions: vec![],
        seed: 3,
    })
    .expect("valid deposition");
    BedCase {
        name: format!("2D deposited {count}"),
        packing,
        materials: vec![Material::ss304()],
        remove_rattlers: true,
    }
}

/// Worst relative imbalance of a solved bed (per particle and over the
/// walls; infinite when an output is not finite) and its warnings.
pub fn check<const D: usize>(bed: &Bed<D>, last: Option<&IncrementReport>) -> (f64, Vec<String>) {
    let n = bed.n_particles();
    let b = D + 1;
    let temps = &bed.state.temperatures_k;
    let recs = bed.contacts();
    let finite = temps.iter().all(|t| t.is_finite())
        && bed.positions().iter().all(|x| x.iter().all(|v| v.is_finite()))
        && recs.iter().all(|r| r.force_n.is_finite() && r.heat_w.is_finite());
    let mut warnings: Vec<String> = crate::validity::check(&bed.system, &recs, temps)
        .into_iter()
        .map(|w| w.message)
        .collect();
    if !finite {
        return (f64::INFINITY, warnings);
    }
    let free = vec![true; n * b];
    let mut res = vec![0.0; n * b];
    let scales = assembly::assemble::<D, DenseSystem>(&bed.system, &bed.state.geometry, None, temps, &bed.loads, &free, &mut res, None);
    let mut worst = 0.0f64;
    let heat_converged = last.is_none_or(|r| r.heat_converged);
    for i in 0..n {
        let row = &res[i * b..(i + 1) * b];
        // rattlers are out of the solve (no pairs, no walls); in an unjammed
        // bed the relaxation leaves overlaps below 1e-6 R and Newton does not solve
        // the mechanics: the bed carries no load, checked below instead
        // (an unjammed bed that still carries load, e.g. one particle
        // between two walls and no pair contact, is checked like a jammed one)
        let loaded = bed.jammed || scales.max_force > 10.0 * unjammed_force_tolerance(bed);
        if loaded && !bed.rattler[i] && scales.max_force > 0.0 {
            let f = row[..D].iter().map(|v| v * v).sum::<f64>().sqrt();
            worst = worst.max(f / scales.max_force);
        }
        // heat relative to the larger of the largest heat flow and one
        // contact's heat across 1 K (with no temperature difference the
        // heat flows are round-off and have no scale of their own)
        let q_scale = scales.max_heat.max(scales.max_conductance * 1.0);
        if heat_converged && q_scale > 0.0 {
            worst = worst.max(row[D].abs() / q_scale);
        }
    }
    let s = analysis::summarize(bed);
    if bed.jammed {
        worst = worst.max(s.force_balance_rel);
    } else {
        // no load-bearing network: every force is at most that of a 1e-6 R
        // overlap (the relaxation's unjammed tolerance), i.e. ~1e-9 of a 1e-3 R contact's
        let f_tol = unjammed_force_tolerance(bed);
        if scales.max_force > 10.0 * f_tol {
            warnings.push(format!(
                "reported unjammed but carries {:.3e} N (more than 10x the force of the relaxation's overlap tolerance, {f_tol:.3e} N): mechanics from the relaxation, not Newton",
                scales.max_force
            ));
        } else {
            warnings.push("unjammed: the bed carries no load (no rigid contact network)".into());
        }
    }
    if !heat_converged {
        // an unjammed increment does no heat solve (no loaded contact
        // conducts, docs/beds.md); a jammed one that reports this failed it
        warnings.push(if bed.jammed {
            "heat solve did not converge: temperatures left as predicted".into()
        } else {
            "unjammed: no contact carries load, none conducts: no heat solve, temperatures kept (undetermined)".into()
        });
    }
    let heat_in: f64 = s.walls.iter().map(|w| w.heat_w.abs()).sum::<f64>() / 2.0;
    let q_scale = heat_in.max(scales.max_conductance * 1.0);
    if heat_converged && q_scale > 0.0 {
        worst = worst.max(s.heat_balance_w.abs() / q_scale);
    }
    (worst, warnings)
}

/// The force of a 1e-6 R overlap (the relaxation's unjammed tolerance, trust
/// region or FIRE) of the stiffest material.
fn unjammed_force_tolerance<const D: usize>(bed: &Bed<D>) -> f64 {
    let r_min = bed.radii().iter().copied().fold(f64::INFINITY, f64::min);
    let e_max = bed.system.materials.iter().map(|m| m.plane_modulus()).fold(0.0, f64::max);
    4.0 / 3.0 * e_max * r_min.sqrt() * (2e-6 * r_min).powf(1.5)
}

fn record<const D: usize>(cell: &mut Cell, bed: &Bed<D>, reports: &[IncrementReport]) {
    cell.iterations = reports.iter().map(|r| r.newton_iterations).sum();
    cell.worst_residual = reports.last().map_or(0.0, |r| r.force_residual.max(r.heat_residual));
    let (bad, warnings) = check(bed, reports.last());
    cell.classify(bad, &warnings);
}

/// One bed solved from its reference state to strain `eps` of the height,
/// the top wall at 293 K + `dt_k`, the bottom at 293 K, sides insulated.
pub fn run_cell<const D: usize>(case: &BedCase<D>, eps: f64, dt_k: f64, h_w: f64) -> Cell {
    let r = case.packing.radii.iter().copied().fold(0.0, f64::max);
    let cell = Cell::new(
        Family::Bed,
        &case.name,
        &case.material_label(),
        case.packing.len(),
        r,
        eps,
        dt_k,
        h_w,
    );
    guarded(cell, |cell| {
        let mut bed = match case.bed(h_w) {
            Ok(b) => b,
            Err(e) => return cell.refuse(e),
        };
        let to = case.loads(eps, 293.0 + dt_k);
        match bed.advance(&to, 2, 8) {
            Ok(reports) => record(cell, &bed, &reports),
            Err(e) => cell.refuse(e),
        }
    })
}

/// Compact (cold), heat the top wall, unload to eps = 0 (hot), cool to
/// T_ref: one bed carried through the four stages, each checked.
pub fn load_path<const D: usize>(case: &BedCase<D>, eps: f64, dt_k: f64) -> Vec<Cell> {
    let stages = [
        ("path 1 compact", eps, 0.0),
        ("path 2 heat", eps, dt_k),
        ("path 3 unload", 0.0, dt_k),
        ("path 4 cool", 0.0, 0.0),
    ];
    let h_w = 1e7;
    let r = case.packing.radii.iter().copied().fold(0.0, f64::max);
    let mut bed = case.bed(h_w);
    let mut cells = Vec::new();
    for (stage, e, dt) in stages {
        let cell = Cell::new(
            Family::Bed,
            format!("{} {stage}", case.name),
            &case.material_label(),
            case.packing.len(),
            r,
            e,
            dt,
            h_w,
        );
        cells.push(guarded(cell, |cell| {
            let b = match bed.as_mut() {
                Ok(b) => b,
                Err(err) => return cell.refuse(format!("{err}")),
            };
            match b.advance(&case.loads(e, 293.0 + dt), 2, 8) {
                Ok(reports) => record(cell, b, &reports),
                Err(err) => {
                    cell.refuse(err);
                    bed = Err(crate::error::Error::invalid("load path", stage, "an earlier stage that converged"));
                }
            }
        }));
    }
    // back at the reference load: an elastic lattice returns to its touching state
    if let (Ok(b), Some(last)) = (&bed, cells.last_mut()) {
        let f = analysis::summarize(b).walls.iter().map(|w| w.force_n).fold(0.0, f64::max);
        if last.outcome != Outcome::Refused && !case.remove_rattlers && f > 1e-9 * e_scale(case) {
            last.outcome = Outcome::Unbalanced;
            last.message = format!("wall force {f:e} N left after unloading and cooling (expected 0)");
        }
    }
    cells
}

/// A force scale: a 1e-3 R overlap of the stiffest material.
fn e_scale<const D: usize>(case: &BedCase<D>) -> f64 {
    let r = case.packing.radii.iter().copied().fold(0.0, f64::max);
    let e = case.materials.iter().map(|m| m.plane_modulus()).fold(0.0, f64::max);
    4.0 / 3.0 * e * r.sqrt() * (1e-3 * r).powf(1.5)
}

/// The bed matrix.
pub fn matrix(size: Size) -> Vec<Cell> {
    let full = size == Size::Full;
    let epss: &[f64] = if full {
        &[-0.01, 0.0, 1e-6, 1e-3, 0.02, 0.1]
    } else {
        &[-0.01, 0.0, 1e-3, 0.1]
    };
    let dts: &[f64] = if full {
        &[0.0, 1e-6, 1200.0, -200.0]
    } else {
        &[0.0, 1200.0, -200.0]
    };
    let hs: &[f64] = if full { &[0.0, 1.0, 1e7, 1e12] } else { &[0.0, 1e7, 1e12] };
    let mut cells = Vec::new();
    let sweep2 = |case: &BedCase<2>, cells: &mut Vec<Cell>| {
        for &eps in epss {
            for &dt in dts {
                for &h in hs {
                    cells.push(run_cell(case, eps, dt, h));
                }
            }
        }
    };
    let square = lattice_case::<2>(LatticeKind::Square, [3, 3], false);
    let mixed = lattice_case::<2>(LatticeKind::Square, [4, 4], true);
    sweep2(&square, &mut cells);
    sweep2(&mixed, &mut cells);
    let cube = lattice_case::<3>(LatticeKind::SimpleCubic, [2, 2, 2], false);
    let cube_mixed = lattice_case::<3>(LatticeKind::SimpleCubic, [2, 2, 2], true);
    for c3 in [&cube, &cube_mixed] {
        for &eps in epss {
            for dt in [0.0, 1200.0] {
                cells.push(run_cell(c3, eps, dt, 1e7));
            }
        }
    }
    // N = 1 and 2, in 2D and 3D
    for counts in [[1, 1], [1, 2]] {
        let c = lattice_case::<2>(LatticeKind::Square, counts, false);
        for eps in [-0.01, 0.02] {
            cells.push(run_cell(&c, eps, 300.0, 1e7));
        }
    }
    for counts in [[1, 1, 1], [1, 1, 2]] {
        let c = lattice_case::<3>(LatticeKind::SimpleCubic, counts, false);
        cells.push(run_cell(&c, 0.02, 300.0, 1e7));
    }
    // a random bed: unjammed at small strain, jammed (or not) at large
    let random = random_case(if full { 60 } else { 25 });
    for eps in [-0.01, 1e-3, 0.1] {
        cells.push(run_cell(&random, eps, 200.0, 1e7));
    }
    cells.extend(load_path(&square, 0.02, 1200.0));
    cells.extend(load_path(&mixed, 0.02, 300.0));
    cells.extend(load_path(&cube, 0.02, 1200.0));
    if full {
        cells.extend(load_path(&random, 0.1, 200.0));
    }
    cells
}
