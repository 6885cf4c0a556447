//! The overlap projection of unjammed increments (src/bed/projection.rs,
//! `Bed::projection`): an unjammed bed ends overlap-free with no
//! trust-region iteration, at zero load like the trust region's own
//! answer; a bed that jams is handed to the trust region and converges as
//! without the projection.

use hotpress::bed::projection::{ProjectionOptions, ProjectionReport};
use hotpress::bed::{boundary::BoundaryCondition, wall_names, Bed, BedSetup};
use hotpress::packing::ballistic_deposition::{deposit, DepositionSpec};
use hotpress::packing::lattice::{lattice, LatticeKind};
use hotpress::packing::{Packing, SizeDistribution};
use hotpress::system::{Laws, WallLoad, WallThermal};
use hotpress::Material;

fn bed(p: Packing<2>, thermal: Vec<WallThermal>) -> Bed<2> {
    Bed::new(BedSetup {
        packing: p,
        materials: vec![Material::ss304()],
        wall_names: wall_names(2),
        wall_thermal: thermal,
        laws: Laws::default(),
    })
    .unwrap()
}

fn deposit_300() -> Packing<2> {
    discs(300, 0.1, 3)
}

/// A polydisperse (R 3-5 mm) deposit of `count` discs on a floor `width_m` wide.
fn discs(count: usize, width_m: f64, seed: u64) -> Packing<2> {
    deposit::<2>(&DepositionSpec {
        count,
        width_m: vec![width_m],
        sizes: SizeDistribution::Uniform {
            min_radius_m: 3e-3,
            max_radius_m: 5e-3,
        },
        material_fractions: vec![],
        seed,
    })
    .unwrap()
}

/// Largest overlap / smaller radius over every pair and wall, from the
/// absolute positions and radii (not the solver's relative geometry).
fn largest_overlap(b: &Bed<2>) -> f64 {
    let (x, r) = (b.positions(), b.radii());
    let mut worst = f64::NEG_INFINITY;
    for m in 0..x.len() {
        for n in m + 1..x.len() {
            worst = worst.max((r[m] + r[n] - (x[n] - x[m]).norm()) / r[m].min(r[n]));
        }
        for (w, wall) in b.system.walls.iter().enumerate() {
            let plane = wall.offset_ref + b.loads[w].displacement_m;
            worst = worst.max((r[m] - (wall.normal.dot(&x[m]) - plane)) / r[m]);
        }
    }
    worst
}

#[test]
fn unjammed_increments_end_overlap_free_without_the_trust_region() {
    // a polydisperse deposit squeezed 3% in 3 increments, the top wall
    // heated: far from jamming (deposits of this kind jam at 9-17%)
    let bc = BoundaryCondition::TopHot;
    let p = deposit_300();
    let size = vec![p.box_size[0], p.box_size[1]];
    let to = bc.loads(&size, 0.03, 293.0, 393.0);
    let mut b = bed(p.clone(), bc.thermal(2, 1e7));
    let reps = b.advance(&to, 3, 0).unwrap();
    assert_eq!(reps.len(), 3);
    for r in &reps {
        let pr = r.projection.expect("projected");
        assert!(pr.converged && pr.max_overlap_rel == 0.0, "{pr:?}");
        let tr = r.trust_region.expect("trust region");
        assert!(tr.converged && !tr.jammed && tr.iterations == 0, "{tr:?}");
        assert!(!r.jammed && r.newton_iterations == 0, "{r:?}");
    }
    // every contact open, every particle inside the walls: the bed touches
    // nothing (its overlaps are <= 0 to round-off of the coordinates,
    // 1e-16 of 0.1 m against the projection's slack of 1e-9 R)
    let worst = largest_overlap(&b);
    assert!(worst < 0.0, "largest overlap {worst:e} R");
    let s = hotpress::analysis::summarize(&b);
    assert!(s.walls.iter().all(|w| w.force_n == 0.0), "{:?}", s.walls);
    // the trust region alone reaches another overlap-free arrangement
    // (the floppy path is not unique), also at no load
    let mut alone = bed(p, bc.thermal(2, 1e7));
    alone.projection = None;
    let reps = alone.advance(&to, 3, 0).unwrap();
    assert!(reps.iter().all(|r| !r.jammed && r.projection.is_none()));
    let iterations: usize = reps.iter().map(|r| r.trust_region.unwrap().iterations).sum();
    assert!(iterations > 0);
    assert!(largest_overlap(&alone) <= 1e-10, "the trust region's tolerance");
}

#[test]
fn a_lattice_that_cannot_fit_is_left_to_the_trust_region() {
    // a square lattice compressed 0.4% and heated carries load from the
    // first increment: the projection stalls (unjammed beds only) and the
    // trust region and Newton reach the unique equilibrium, as without it
    let p = lattice::<2>(LatticeKind::Square, [6, 7], 4e-3).unwrap();
    let h = WallThermal::Temperature { h_w: 1e7 };
    let th = vec![WallThermal::Insulated, WallThermal::Insulated, h, h];
    let solve = |projection: bool| {
        let size = p.box_size;
        let mut b = bed(p.clone(), th.clone());
        b.remove_rattlers = false;
        if !projection {
            b.projection = None;
        }
        let mut to = b.loads.clone();
        to[3] = WallLoad {
            displacement_m: 0.004 * size[1],
            temperature_k: 393.0,
        };
        let reps = b.advance(&to, 2, 8).unwrap();
        let s = hotpress::analysis::summarize(&b);
        (
            reps,
            s.walls.iter().map(|w| w.force_n).collect::<Vec<_>>(),
            b.state.temperatures_k.clone(),
        )
    };
    let (reps, fa, ta) = solve(true);
    let pr = reps[0].projection.expect("tried on the first increment");
    assert!(!pr.converged, "{pr:?}");
    assert!(reps.iter().all(|r| r.jammed && r.force_residual <= 1e-10));
    // the second increment starts jammed: no projection
    assert!(reps[1].projection.is_none());
    let (_, fb, tb) = solve(false);
    // both converged to 1e-10 of the largest force: the same state to ~1e-9
    for (a, b) in fa.iter().zip(&fb) {
        assert!((a - b).abs() <= 1e-8 * a.abs().max(1.0), "{a} vs {b}");
    }
    for (a, b) in ta.iter().zip(&tb) {
        assert!((a - b).abs() < 1e-7, "{a} vs {b}");
    }
}

/// Momentum (projection.rs) is what makes the projection pay on wide beds:
/// on a deposit of 1000 discs squeezed 6% in 3 increments it reaches an
/// overlap-free, unjammed bed in ~500 sweeps; plain Gauss-Seidel has not
/// within its cap of 5000 sweeps an increment (overlaps of ~1e-6 R left:
/// the slow, diffusive relaxation momentum exists to cut).
#[test]
fn momentum_reaches_an_overlap_free_bed_in_fewer_sweeps() {
    let p = discs(1000, 0.2, 5);
    let bc = BoundaryCondition::TopHot;
    let size = vec![p.box_size[0], p.box_size[1]];
    let to = bc.loads(&size, 0.06, 293.0, 393.0);
    let run = |momentum: bool| {
        let mut b = bed(p.clone(), bc.thermal(2, 1e7));
        b.projection = b.projection.map(|o| ProjectionOptions { momentum, ..o });
        let reps = b.advance(&to, 3, 0).unwrap();
        let projected: Vec<ProjectionReport> = reps.iter().filter_map(|r| r.projection).collect();
        (b, reps, projected)
    };
    let (b, reps, fast) = run(true);
    assert_eq!(fast.len(), 3);
    assert!(fast.iter().all(|p| p.converged) && reps.iter().all(|r| !r.jammed), "{fast:?}");
    assert!(largest_overlap(&b) < 0.0);
    let sweeps: usize = fast.iter().map(|p| p.sweeps).sum();
    let cap = ProjectionOptions::default().sweep_cap(1000, 2);
    assert!(10 * sweeps <= cap, "momentum took {sweeps} sweeps");
    // plain Gauss-Seidel: the first increment is not overlap-free at the cap
    let (_, _, plain) = run(false);
    assert!(!plain[0].converged && plain[0].sweeps == cap, "{:?}", plain[0]);
}
