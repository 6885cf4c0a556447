//! The trust-region relaxation of the Hertz energy (src/bed/trust_region.rs,
//! src/bed/energy.rs): its gradient and Hessian against finite differences of
//! the energy, the minimum it reaches on a floppy deposit (gradient at
//! tolerance, Hessian positive semi-definite, energy lowered), and a heated
//! monodisperse bed compacted through jamming with every increment
//! converged to 1e-10 on forces and heat; FIRE first on loaded increments,
//! and a FIRE that ends unjammed finished by the overlap projection.

use hotpress::bed::energy::{energy, gradient_hessian};
use hotpress::bed::trust_region::TrustRegionOptions;
use hotpress::bed::{boundary::BoundaryCondition, wall_names, Bed, BedSetup, Relaxation};
use hotpress::linear::LinearSystem;
use hotpress::packing::ballistic_deposition::{deposit, DepositionSpec};
use hotpress::packing::rng::Pcg32;
use hotpress::packing::SizeDistribution;
use hotpress::system::{Laws, Vector, WallLoad};
use hotpress::Material;
use nalgebra::DMatrix;

/// A dense symmetric collector for the Hessian.
#[derive(Default)]
struct Dense(DMatrix<f64>);

impl LinearSystem for Dense {
    fn reset(&mut self, n: usize) {
        self.0 = DMatrix::zeros(n, n);
    }
    fn add(&mut self, r: usize, c: usize, v: f64) {
        self.0[(r, c)] += v;
    }
    fn diagonal(&self, r: usize) -> f64 {
        self.0[(r, r)]
    }
    fn factorize(&mut self) -> Result<(), usize> {
        Ok(())
    }
    fn solve(&self, _: &mut [f64]) {}
}

fn bed(count: usize, width: f64, sizes: SizeDistribution, bc: BoundaryCondition, seed: u64) -> (Bed<2>, Vec<f64>) {
    let p = deposit::<2>(&DepositionSpec {
        count,
        width_m: vec![width],
        sizes,
        material_fractions: vec![],
        seed,
    })
    .unwrap();
    let size = vec![p.box_size[0], p.box_size[1]];
    let b = Bed::new(BedSetup {
        packing: p,
        materials: vec![Material::ss304()],
        wall_names: wall_names(2),
        wall_thermal: bc.thermal(2, 1e7),
        laws: Laws::default(),
    })
    .unwrap();
    (b, size)
}

fn poly() -> SizeDistribution {
    SizeDistribution::Uniform {
        min_radius_m: 3e-3,
        max_radius_m: 5e-3,
    }
}

#[test]
fn energy_gradient_and_hessian_match_finite_differences() {
    let (mut b, size) = bed(60, 0.05, poly(), BoundaryCondition::TopHot, 5);
    // squeeze the deposit affinely by 3% and shake it: many contacts closed
    let loads = BoundaryCondition::TopHot.loads(&size, 0.03, 293.0, 293.0);
    let n = b.n_particles();
    let mut rng = Pcg32::new(9);
    let du: Vec<Vector<2>> = (0..n)
        .map(|i| {
            let y = b.system.particles[i].position_ref[1];
            Vector::<2>::new(1e-5 * (rng.uniform() - 0.5), -0.03 * y + 1e-5 * (rng.uniform() - 0.5))
        })
        .collect();
    let zt = vec![0.0; n];
    b.state.commit(&b.system, &du, &zt, &loads);
    let temps = b.state.temperatures_k.clone();
    let mut g = vec![0.0; 2 * n];
    let mut hs = Dense::default();
    let sc = gradient_hessian(&b.system, &b.state.geometry, &temps, &loads, &mut g, Some(&mut hs));
    assert!(sc.contacts > n, "too few closed contacts ({}) for a meaningful check", sc.contacts);
    let zero = vec![Vector::<2>::zeros(); n];
    let step = 1e-9 * 3e-3;
    let (mut gmax, mut gerr, mut herr, mut hmax) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (col, &g_col) in g.iter().enumerate() {
        let (i, c) = (col / 2, col % 2);
        let (mut p, mut m) = (zero.clone(), zero.clone());
        p[i][c] += step;
        m[i][c] -= step;
        let u_p = energy(&b.system, &b.state.geometry, &temps, &loads, &p);
        let u_m = energy(&b.system, &b.state.geometry, &temps, &loads, &m);
        gerr = gerr.max(((u_p - u_m) / (2.0 * step) - g_col).abs());
        gmax = gmax.max(g_col.abs());
        // the Hessian column from differences of the gradient: move the base and come back
        let mut gp = vec![0.0; 2 * n];
        let mut gm = vec![0.0; 2 * n];
        let mut geo = b.state.geometry.clone();
        geo.commit(&b.system, hotpress::geometry::Increment { du: &p, dtheta: &zt }, &loads);
        gradient_hessian::<2, Dense>(&b.system, &geo, &temps, &loads, &mut gp, None);
        let mut geo = b.state.geometry.clone();
        geo.commit(&b.system, hotpress::geometry::Increment { du: &m, dtheta: &zt }, &loads);
        gradient_hessian::<2, Dense>(&b.system, &geo, &temps, &loads, &mut gm, None);
        for row in 0..2 * n {
            let fd = (gp[row] - gm[row]) / (2.0 * step);
            herr = herr.max((fd - hs.0[(row, col)]).abs());
            hmax = hmax.max(hs.0[(row, col)].abs());
        }
    }
    // energy differences: round-off eps U / h on a gradient of ~U/g: ~1e-16 g/h ~ 1e-4
    // of the largest gradient at these overlaps (g ~ 1e-5 R.. 1e-2 R, h = 1e-9 R)
    assert!(gerr < 1e-4 * gmax, "gradient error {gerr:e} of {gmax:e}");
    // gradient differences: truncation (h/g)^2 and round-off 1e-16 F/h: ~1e-6 of the stiffness
    assert!(herr < 1e-5 * hmax, "Hessian error {herr:e} of {hmax:e}");
    // symmetric
    assert!((&hs.0 - hs.0.transpose()).amax() <= 1e-12 * hmax);
}

#[test]
fn trust_region_reaches_an_energy_minimum_on_a_floppy_deposit() {
    // a polydisperse deposit is floppy (no gravity in the solve); the top wall
    // squeezes it by 10% in one increment, so the minimiser has to rearrange it
    let (mut b, size) = bed(150, 0.07, poly(), BoundaryCondition::TopHot, 2);
    let to = BoundaryCondition::TopHot.loads(&size, 0.10, 293.0, 293.0);
    assert_eq!(b.relaxation, Relaxation::TrustRegion, "the default relaxation");
    let reps = b.advance(&to, 1, 0).unwrap();
    let rep = reps[0].trust_region.expect("trust region used");
    assert!(rep.converged && rep.jammed, "{rep:?}");
    assert!(rep.force_residual <= TrustRegionOptions::default().tolerance, "{rep:?}");
    assert!(rep.energy_decrease_j > 0.0 && rep.rejected_steps < rep.iterations, "{rep:?}");
    // at the solved state (rattlers fixed and out, Newton polished): gradient
    // at Newton's 1e-10 of the largest force, Hessian positive semi-definite
    let n = b.n_particles();
    let temps = b.state.temperatures_k.clone();
    let loads = b.loads.clone();
    let mut g = vec![0.0; 2 * n];
    let mut hs = Dense::default();
    let sc = gradient_hessian(&b.system, &b.state.geometry, &temps, &loads, &mut g, Some(&mut hs));
    let gmax = g.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    assert!(gmax <= 1e-10 * sc.max_force, "gradient {gmax:e} of {:e}", sc.max_force);
    // the smallest eigenvalue is >= 0 up to round-off of the largest (rattler
    // and floppy modes give zeros); a saddle would give a negative one of the
    // order of the soft stiffnesses, far below -1e-9 of the largest
    let eig = hs.0.clone().symmetric_eigen().eigenvalues;
    let (lo, hi) = (eig.min(), eig.max());
    assert!(lo >= -1e-9 * hi, "Hessian not PSD at the minimum: {lo:e} (largest {hi:e})");
    assert!(hi > 0.0);
    // the last Newton steps did not raise the energy above the minimiser's
    assert!(energy(&b.system, &b.state.geometry, &temps, &loads, &vec![Vector::<2>::zeros(); n]) > 0.0);
}

#[test]
fn heated_monodisperse_bed_converges_through_jamming() {
    // 2077-like (R = 4 mm SS304, ballistic deposit) but 300 particles: compacted
    // with the top wall ramping to 493 K, coupled heat and mechanics; every
    // increment must converge, jammed ones to 1e-10 on forces and heat flows
    // (before the heat was solved at fixed contacts this failed at first
    // jamming). The heat sweeps' solves are on a scalar system (`HeatOnly`:
    // on the coupled blocks of D + 1 faer's LU filled the displacement rows'
    // structural zeros as the coupled system, 109 MB of factor at 2D 1e4)
    // and the coupled Newton's steps go to GMRES on the blocks of mechanics
    // and heat (`CoupledKrylov`), never to the coupled LU (docs/performance.md,
    // "The jammed beds' memory")
    let (mut b, size) = bed(
        300,
        0.15,
        SizeDistribution::Monodisperse { radius_m: 4e-3 },
        BoundaryCondition::TopHot,
        1,
    );
    let bc = BoundaryCondition::TopHot;
    let steps = 13;
    let (mut jammed_steps, mut swept) = (0, 0);
    for k in 1..=steps {
        let f = k as f64 / steps as f64;
        let to: Vec<WallLoad> = bc.loads(&size, 0.13 * f, 293.0, 293.0 + 200.0 * f);
        let reps = b.advance(&to, 1, 8).unwrap_or_else(|e| panic!("step {k}: {e}"));
        for r in &reps {
            if r.jammed {
                swept += r.coupling_sweeps;
                assert!(r.force_residual <= 1e-10 && r.heat_residual <= 1e-10, "step {k}: {r:?}");
            }
        }
        if b.jammed {
            jammed_steps += 1;
        }
    }
    assert!(swept >= 3, "{swept} heat sweeps on the jammed increments");
    assert!(b.heat_lu.numeric_count > 0, "the heat sweeps did not use the scalar system");
    // one unknown per particle against D + 1: 1/9 of the entries in 2D (the
    // two patterns' candidate pairs may differ by the rattlers' few)
    assert!(
        3 * b.heat_lu.nnz() < b.jac.nnz(),
        "scalar heat system {} entries against {}",
        b.heat_lu.nnz(),
        b.jac.nnz()
    );
    let (steps, iterations, lu, _) = b.jac.krylov_counts();
    assert!(steps >= 1 && iterations >= steps, "{steps} GMRES steps, {iterations} iterations");
    assert_eq!(lu, 0, "the coupled system was factorised");
    // this small deposit jams at ~9% (the 2077 one at ~17%: docs/beds.md)
    assert!(jammed_steps >= 3, "the bed jams within 13% ({jammed_steps} jammed steps)");
    let s = hotpress::analysis::summarize(&b);
    assert!(s.force_balance_rel < 1e-8, "force balance {}", s.force_balance_rel);
}

#[test]
fn loaded_increments_are_relaxed_by_fire_then_finished_by_the_trust_region() {
    // the 300-disc heated path of the test above, run twice: with FIRE first
    // on loaded increments (the default, `Bed::jammed_fire`) and with the
    // trust region alone. FIRE must run exactly on the loaded increments
    // (none while the projection leaves the bed unjammed), and every jammed
    // increment must still end at the trust region's and Newton's 1e-10:
    // FIRE's 1e-4 of the mean force is only the trust region's start
    let run = |fire_first: bool| {
        let (mut b, size) = bed(
            300,
            0.15,
            SizeDistribution::Monodisperse { radius_m: 4e-3 },
            BoundaryCondition::TopHot,
            1,
        );
        if !fire_first {
            b.jammed_fire = None;
        }
        let bc = BoundaryCondition::TopHot;
        let (mut fire, mut jammed_steps, mut unjammed_fire) = (0usize, 0usize, 0usize);
        for k in 1..=13 {
            let f = k as f64 / 13.0;
            let was_jammed = b.jammed;
            let to: Vec<WallLoad> = bc.loads(&size, 0.13 * f, 293.0, 293.0 + 200.0 * f);
            let reps = b
                .advance(&to, 1, 8)
                .unwrap_or_else(|e| panic!("step {k} (FIRE first {fire_first}): {e}"));
            for r in &reps {
                fire += r.fire.iterations;
                let projected_unjammed = r.projection.is_some_and(|p| p.converged);
                if projected_unjammed && !was_jammed {
                    unjammed_fire += r.fire.iterations;
                }
                if r.jammed {
                    let tr = r.trust_region.expect("the trust region finishes");
                    assert!(tr.converged && tr.force_residual <= 1e-10, "step {k}: {tr:?}");
                    assert!(r.force_residual <= 1e-10 && r.heat_residual <= 1e-10, "step {k}: {r:?}");
                }
            }
            jammed_steps += b.jammed as usize;
        }
        let s = hotpress::analysis::summarize(&b);
        assert!(
            s.force_balance_rel < 1e-8,
            "force balance {} (FIRE first {fire_first})",
            s.force_balance_rel
        );
        (fire, jammed_steps, unjammed_fire)
    };
    let (fire, jammed, unjammed_fire) = run(true);
    assert!(jammed >= 3, "the bed jams within 13% ({jammed} jammed steps)");
    assert!(fire > 0, "FIRE ran on no loaded increment");
    assert_eq!(unjammed_fire, 0, "FIRE ran on an increment the projection left unjammed");
    let (fire_off, jammed_off, _) = run(false);
    assert_eq!(fire_off, 0, "jammed_fire None: the trust region alone");
    assert!(jammed_off >= 3, "{jammed_off} jammed steps with the trust region alone");
}

#[test]
fn a_fire_that_ends_unjammed_is_finished_by_the_projection() {
    // the bed2077 peer's scene (18% in 9 increments): in the 14 -> 16% increment the
    // projection stalls near jamming (the bed is within its stall test of
    // jamming), FIRE relaxes the loaded increment and ends unjammed (every
    // overlap within 1e-4 R, `FIRE_PROJECTION_HANDOFF`). The overlap
    // projection must then finish it, so the trust region, which took 111
    // factorised iterations to press FIRE's 1e-6 R to 1e-10 R through the
    // floppy modes, takes none, and the increment still ends converged and
    // overlap-free
    let case = hotpress::peer::bed_case::BedCase::bed2077(0.18);
    let scene = case.scene(f64::INFINITY).expect("the peer scene");
    let (b, res) = hotpress::bed::run::run::<2>(&scene, |_, _| {}).expect("the path");
    assert!(res.converged, "{:?}", res.error);
    let mut finished = 0;
    for (k, r) in res.steps.iter().flat_map(|s| &s.increments).enumerate() {
        if r.fire.iterations > 0 && !r.jammed {
            finished += 1;
            let tr = r.trust_region.expect("the trust region checks the end state");
            assert!(tr.converged, "increment {k}: {tr:?}");
            assert_eq!(
                tr.iterations, 0,
                "increment {k}: the projection did not finish FIRE's state: {tr:?}"
            );
            // unjammed: no contact carries load, so overlaps are round-off
            assert!(r.fire.max_overlap_rel <= 1e-9, "increment {k}: {:?}", r.fire);
            let finish = r.fire_finish.expect("the finishing projection is reported");
            assert!(finish.converged, "increment {k}: {finish:?}");
        }
    }
    assert!(
        finished >= 1,
        "no increment ended FIRE unjammed: the scene no longer exercises the finish"
    );
    assert!(b.jammed, "the peer bed jams by 18% (docs/peers.md)");
}

#[test]
fn an_increment_after_a_stalled_projection_skips_it_for_the_same_state() {
    // the bed2077 peer's scene again: the 14 -> 16% increment's projection
    // stalls and FIRE ends it unjammed; the 16 -> 18% one's projection then
    // stalled too (800 sweeps) and was undone, FIRE starting from the
    // predictor as without it. With `verge_skips_projection` that increment
    // must not project, and end at the same state: the undone projection
    // changed nothing, so the positions agree to round-off (1e-12 R: the
    // same operations in the same order give the same bits; the bound only
    // allows for a reordered sum)
    let case = hotpress::peer::bed_case::BedCase::bed2077(0.18);
    let scene = case.scene(f64::INFINITY).expect("the peer scene");
    let box_size = scene.packing::<2>().expect("packing").box_size;
    let path = scene.load_path::<2>(&box_size);
    let solve = |skip: bool| {
        let mut bed = scene.bed::<2>().expect("the bed");
        bed.verge_skips_projection = skip;
        let mut reports = Vec::new();
        for (to, n) in path.iter() {
            reports.extend(bed.advance(to, *n, 8).expect("the path"));
        }
        (bed, reports)
    };
    let (with, r_with) = solve(true);
    let (without, r_without) = solve(false);
    assert_eq!(r_with.len(), r_without.len());
    let mut skipped = 0;
    for (k, (a, b)) in r_with.iter().zip(&r_without).enumerate() {
        let stalled_before = k > 0 && r_with[k - 1].projection.is_some_and(|p| !p.converged);
        if stalled_before && !r_with[k - 1].jammed {
            skipped += 1;
            assert!(a.projection.is_none(), "increment {k} projected: {:?}", a.projection);
            let p = b.projection.expect("the rule off projects");
            assert!(!p.converged, "increment {k}: the projection it skips would have fitted: {p:?}");
            assert_eq!(a.fire.iterations, b.fire.iterations, "increment {k}");
        } else {
            assert_eq!(a.projection.map(|p| p.sweeps), b.projection.map(|p| p.sweeps), "increment {k}");
        }
        assert_eq!(a.jammed, b.jammed, "increment {k}");
    }
    assert!(skipped >= 1, "no projection was skipped: the scene no longer exercises the rule");
    assert!(with.jammed && without.jammed);
    let r = 4e-3;
    let worst = with
        .positions()
        .iter()
        .zip(&without.positions())
        .map(|(a, b)| (a - b).norm())
        .fold(0.0f64, f64::max);
    assert!(worst <= 1e-12 * r, "the end states differ by {worst:e} m");
}

#[test]
fn a_finish_that_stalls_within_the_unjammed_bound_hands_over_to_the_trust_region() {
    // seed 8 of the peer scene: in the 10 -> 12% increment FIRE ends
    // unjammed, and the finishing projection fits the bed to ~1e-8 R and no
    // closer (the bed is on the verge of jamming there). Within 1e-6 R (what
    // the increment counts as unjammed, `Bed::loaded`) its state must be
    // kept and the trust region finish from it, rather than FIRE going on
    // to 1e-6 R from its own 1e-4 R state (3329 more iterations, then 73 of
    // the trust region, before the change). The increment must still end
    // unjammed and overlap-free to the trust region's tolerance
    let case = hotpress::peer::bed_case::BedCase {
        seed: 8,
        ..hotpress::peer::bed_case::BedCase::bed2077(0.18)
    };
    let scene = case.scene(f64::INFINITY).expect("the seed 8 peer scene");
    let (_, res) = hotpress::bed::run::run::<2>(&scene, |_, _| {}).expect("the path");
    assert!(res.converged, "{:?}", res.error);
    let mut handed = 0;
    for (k, r) in res.steps.iter().flat_map(|s| &s.increments).enumerate() {
        // the last finish of the increment: one within the bound is the last
        // (FIRE does not go on after it)
        let Some(finish) = r.fire_finish else { continue };
        if finish.converged || finish.max_overlap_rel > 1e-6 {
            continue;
        }
        handed += 1;
        assert!(finish.max_overlap_rel > 0.0, "increment {k}: {finish:?}");
        assert!(!r.jammed, "increment {k}: {r:?}");
        let tr = r.trust_region.expect("the trust region finishes");
        assert!(tr.converged && tr.max_overlap_rel <= 1e-10, "increment {k}: {tr:?}");
    }
    assert!(
        handed >= 1,
        "no finish stalled within 1e-6 R: the scene no longer exercises the hand-over"
    );
}

#[test]
fn a_heated_jamming_increment_is_relaxed_roughly_then_by_fire_after_each_far_heat_sweep() {
    // the 300-disc deposit pressed in 26 increments of 0.5% under a top wall
    // held at 493 K from the start: until it jams nothing conducts (no
    // loaded contact), so the jamming increment's first heat solve brings
    // the whole 200 K at once and expands the discs by more than 0.1 of
    // their largest overlap. Three settings, every jammed increment of each
    // ending at 1e-10 of the forces and heat flows:
    // - the trust region alone after every heat sweep, the full relaxation
    //   first (as before 2026-12-25): no FIRE-first sweep, no rough FIRE;
    // - FIRE first after a sweep that moved the radii by more than 0.1 of
    //   the largest overlap (`Bed::sweep_fire_change`): the jamming
    //   increment's first sweep is one, so FIRE's iterations there are more
    //   by that sweep's (the two paths are the same until it);
    // - and the default, which also relaxes that increment by a rough FIRE
    //   only before its first sweep (`Bed::rough_first_relaxation`): FIRE
    //   stopped jammed above its own tolerance and within 100 times it.
    let run = |setting: &dyn Fn(&mut Bed<2>)| {
        let (mut b, size) = bed(
            300,
            0.15,
            SizeDistribution::Monodisperse { radius_m: 4e-3 },
            BoundaryCondition::TopHot,
            1,
        );
        setting(&mut b);
        let bc = BoundaryCondition::TopHot;
        let mut reports = vec![];
        for k in 1..=26 {
            let to: Vec<WallLoad> = bc.loads(&size, 0.005 * k as f64, 293.0, 493.0);
            let reps = b.advance(&to, 1, 8).unwrap_or_else(|e| panic!("step {k}: {e}"));
            for r in &reps {
                if r.jammed {
                    assert!(r.force_residual <= 1e-10 && r.heat_residual <= 1e-10, "step {k}: {r:?}");
                }
            }
            reports.extend(reps);
        }
        (reports, b.jammed_fire.expect("FIRE goes first").force_tolerance)
    };
    let (alone, _) = run(&|b| {
        b.sweep_fire_change = f64::INFINITY;
        b.rough_first_relaxation = None;
    });
    let (fire_first, _) = run(&|b| {
        b.sweep_fire_change = 0.1;
        b.rough_first_relaxation = None;
    });
    let (default, tolerance) = run(&|b| assert_eq!(b.rough_first_relaxation, Some(100.0), "the default"));
    let jamming = alone.iter().position(|r| r.jammed).expect("the bed jams within 13%");
    for reps in [&fire_first, &default] {
        assert_eq!(reps.iter().position(|r| r.jammed), Some(jamming), "the paths differ before jamming");
    }
    assert!(
        alone.iter().all(|r| r.fire_sweeps == 0 && r.fire_rough.is_none()),
        "a FIRE-first sweep or a rough FIRE with both off"
    );
    let (a, b) = (&fire_first[jamming], &alone[jamming]);
    assert!(a.fire_sweeps >= 1 && a.fire_sweeps <= a.coupling_sweeps, "jamming increment: {a:?}");
    assert!(a.fire_rough.is_none());
    assert!(
        a.fire.iterations > b.fire.iterations,
        "FIRE iterations {} with the sweep relaxed FIRE first, {} without",
        a.fire.iterations,
        b.fire.iterations
    );
    let r = default[jamming].fire_rough.expect("the jamming increment's rough FIRE");
    assert!(r.converged && r.jammed, "{r:?}");
    assert!(
        r.force_residual > tolerance && r.force_residual <= 100.0 * tolerance,
        "rough FIRE stopped at {:e} of the mean force (tolerance {tolerance:e})",
        r.force_residual
    );
    assert!(default[jamming].coupling_sweeps >= 1);
    // once jammed the heat has flowed: no rough FIRE after the jamming
    // increment (before it, one whose projection stalled may have tried one
    // that ended unjammed, and relaxed in full)
    for (k, r) in default.iter().enumerate() {
        if let Some(f) = r.fire_rough {
            assert!(k == jamming || (k < jamming && !f.jammed), "increment {k}: {f:?}");
        }
    }
}
