//! Jumps through the unjammed phase (`Bed::jumps`, src/bed/mod.rs
//! `advance`): a floppy bed compacted through jamming in one move of many
//! increments, with jumps on, covers the whole move, takes a jump only
//! where it ends unjammed (no load, every overlap within the trust
//! region's tolerance), and converges the jammed increments after it as
//! the stepped path does (forces and heat to 1e-10, force balance 1e-8).

use hotpress::bed::trust_region::TrustRegionOptions;
use hotpress::bed::{boundary::BoundaryCondition, wall_names, Bed, BedSetup};
use hotpress::packing::ballistic_deposition::{deposit, DepositionSpec};
use hotpress::packing::SizeDistribution;
use hotpress::system::Laws;
use hotpress::Material;

#[test]
fn jumps_cover_the_move_end_unjammed_and_leave_jamming_to_the_steps() {
    // the 300-disc deposit of bed_relaxation.rs: it jams at ~9% stepped
    let p = deposit::<2>(&DepositionSpec {
        count: 300,
        width_m: vec![0.15],
        sizes: SizeDistribution::Monodisperse { radius_m: 4e-3 },
        material_fractions: vec![],
        seed: 1,
    })
    .unwrap();
    let size = vec![p.box_size[0], p.box_size[1]];
    let bc = BoundaryCondition::TopHot;
    let mut b = Bed::new(BedSetup {
        packing: p,
        materials: vec![Material::ss304()],
        wall_names: wall_names(2),
        wall_thermal: bc.thermal(2, 1e7),
        laws: Laws::default(),
    })
    .unwrap();
    b.jumps = true;
    let n = 13;
    let reps = b
        .advance(&bc.loads(&size, 0.13, 293.0, 493.0), n, 8)
        .unwrap_or_else(|e| panic!("{e}"));
    // the reports cover the move (fractions of it, summed: round-off of 13 terms)
    let total: f64 = reps.iter().map(|r| r.fraction).sum();
    assert!((total - 1.0).abs() < 1e-12, "fractions sum to {total}");
    let step = 1.0 / n as f64;
    let jumps: Vec<_> = reps.iter().filter(|r| r.fraction > step * (1.0 + 1e-9)).collect();
    assert!(!jumps.is_empty(), "no jump taken: {reps:?}");
    let tol = TrustRegionOptions::default().overlap_tolerance;
    for r in &jumps {
        // a jump is an unjammed answer: no load, no heat solve, no Newton
        let tr = r.trust_region.expect("trust region used");
        assert!(!r.jammed && !r.heat_converged && r.newton_iterations == 0, "{r:?}");
        assert!(tr.converged && !tr.jammed && tr.max_overlap_rel <= tol, "{r:?}");
    }
    // the stepped increments after the jumps reach jamming and converge
    assert!(b.jammed, "the bed jams within 13%: {reps:?}");
    for r in reps.iter().filter(|r| r.jammed) {
        assert!(r.force_residual <= 1e-10 && r.heat_residual <= 1e-10, "{r:?}");
    }
    let s = hotpress::analysis::summarize(&b);
    assert!(s.force_balance_rel < 1e-8, "force balance {}", s.force_balance_rel);
}
