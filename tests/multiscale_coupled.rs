//! The coupled chain (particle zones | rod | particle zones) against its
//! limits and against the full particle chain, in-process components.

use hotpress::chain::ChainSpec;
use hotpress::continuum::{Rod, RodBoundary, RodSpec};
use hotpress::material::Material;
use hotpress::multiscale::setup::{self, CaseSpec, ComponentBackend};
use hotpress_coupler::multiscale::driver::{DriverOptions, Zones};
use hotpress_coupler::multiscale::Scheme;

fn case(material: &str, n: usize, eps: f64, dt: f64) -> CaseSpec {
    let spec = ChainSpec::new(Material::preset(material).unwrap(), n, 3.175e-3);
    CaseSpec::new(spec, eps, 293.0, 293.0 + dt)
}

fn opts(scheme: Scheme) -> DriverOptions {
    DriverOptions {
        scheme,
        interface_tolerance: 1e-9,
        max_iterations: 100,
        steps: 1,
        heat_floor_w: 1e-12,
    }
}

#[test]
fn zones_of_nothing_are_the_pure_rod() {
    let c = case("ss304", 200, 0.005, 1200.0);
    let r = setup::run_coupled(&c, ComponentBackend::InProcess, Zones::Fixed(0, 0), opts(Scheme::Newton)).unwrap();
    let spec = RodSpec::for_chain(&c.chain, 200, c.expansion);
    let bc = RodBoundary::strain(&spec, c.eps, c.t_left_k, c.t_right_k);
    let rod = Rod::new(spec).unwrap().solve(&bc).unwrap();
    // the same rod solve: equal to round-off
    assert!(
        (r.stress_pa - rod.stress_pa).abs() <= 1e-12 * rod.stress_pa,
        "{} vs {}",
        r.stress_pa,
        rod.stress_pa
    );
    assert!((r.heat_flow_w - rod.heat_flow_w).abs() <= 1e-12 * rod.heat_flow_w.abs());
    assert_eq!(r.result.continuum_particles, 200);
}

#[test]
fn zones_of_everything_are_the_full_chain() {
    let c = case("ss304", 200, 0.005, 1200.0);
    let full = setup::run_full(&c).unwrap();
    for z in [(200, 0), (120, 80)] {
        let r = setup::run_coupled(&c, ComponentBackend::InProcess, Zones::Fixed(z.0, z.1), opts(Scheme::Newton)).unwrap();
        let e = setup::errors(&c, &r, &full);
        assert!(e.stress_rel <= 1e-12 && e.heat_flow_rel <= 1e-12, "{z:?}: {e:?}");
        assert!(e.displacement_max_rel <= 1e-12, "{e:?}");
        assert_eq!(r.result.continuum_particles, 0);
    }
}

#[test]
fn every_scheme_converges_to_the_same_interface() {
    let c = case("ss304", 400, 0.025, 1200.0);
    let mut answers = Vec::new();
    for s in [Scheme::Newton, Scheme::IqnIls, Scheme::GaussSeidelAitken] {
        let r = setup::run_coupled(&c, ComponentBackend::InProcess, Zones::Fixed(20, 20), opts(s)).unwrap();
        println!(
            "{s:?}: {} iterations, stress {:.6e}, heat {:.6e}",
            r.result.interface_iterations, r.stress_pa, r.heat_flow_w
        );
        answers.push((r.stress_pa, r.heat_flow_w));
    }
    for a in &answers[1..] {
        // interface tolerance 1e-9 on the zones' scale: answers agree to ~1e-7
        assert!((a.0 - answers[0].0).abs() <= 1e-6 * answers[0].0, "{answers:?}");
        assert!((a.1 - answers[0].1).abs() <= 1e-6 * answers[0].1.abs(), "{answers:?}");
    }
}

#[test]
fn coupled_is_close_to_the_full_chain() {
    for (m, n, eps, dt) in [
        ("ss304", 2000, 0.005, 1200.0),
        ("ss304", 2000, 0.025, 1200.0),
        ("teflon", 2000, 0.005, 100.0),
        ("aluminium", 1000, 0.01, 600.0),
    ] {
        let c = case(m, n, eps, dt);
        let full = setup::run_full(&c).unwrap();
        let rod = setup::run_coupled(&c, ComponentBackend::InProcess, Zones::Fixed(0, 0), opts(Scheme::Newton)).unwrap();
        let er = setup::errors(&c, &rod, &full);
        let r = setup::run_coupled(&c, ComponentBackend::InProcess, Zones::Fixed(50, 50), opts(Scheme::Newton)).unwrap();
        let e = setup::errors(&c, &r, &full);
        println!(
            "{m} N={n} eps={eps} dT={dt}: rod {er:?}\n   zones 50,50: {e:?} est {:.3e} iters {}",
            r.result.estimate, r.result.interface_iterations
        );
        assert!(
            e.stress_rel < 0.01 && e.heat_flow_rel < 0.01 && e.displacement_max_rel < 0.01,
            "{e:?}"
        );
    }
}

#[test]
fn evaluations_restart_from_the_saved_state() {
    use hotpress::multiscale::setup::Factory;
    use hotpress_coupler::multiscale::driver::{ZoneFactory, ZoneKind};
    use hotpress_coupler::multiscale::{Interface, InterfaceProblem};
    let c = case("ss304", 300, 0.01, 600.0);
    let mut f = Factory {
        case: &c,
        backend: ComponentBackend::InProcess,
        built: 0,
        setup_s: 0.0,
    };
    let w = c.loads().unwrap();
    let pitch = f.pitch_m();
    let iface = Interface {
        x_ref_m: 30.0 * pitch,
        displacement_scale_m: 1e-6,
        temperature_scale_k: 1.0,
    };
    let mut p = InterfaceProblem {
        left: Some(f.zone(ZoneKind::Left, 30).unwrap()),
        rod: f.rod(270).unwrap(),
        right: None,
        interfaces: vec![iface],
        walls: w,
        evaluations: 0,
    };
    p.save().unwrap();
    let x1 = [-0.01 * 30.0 * pitch, 293.0 + 60.0];
    let x2 = [-0.02 * 30.0 * pitch, 293.0 + 120.0];
    let a = p.left_zone(x1[0], x1[1]).unwrap();
    let _ = p.left_zone(x2[0], x2[1]).unwrap();
    let b = p.left_zone(x1[0], x1[1]).unwrap();
    // the same solve from the same saved state: identical to round-off of Newton's stopping point
    assert!(
        (a[0] - b[0]).abs() <= 1e-12 * a[0].abs() && (a[1] - b[1]).abs() <= 1e-12 * a[1].abs(),
        "{a:?} vs {b:?}"
    );
    let ra = p.rod_dirichlet(&x1).unwrap();
    let _ = p.rod_dirichlet(&x2).unwrap();
    let rb = p.rod_dirichlet(&x1).unwrap();
    for k in 0..4 {
        assert!((ra[k] - rb[k]).abs() <= 1e-10 * ra[k].abs().max(1e-30), "{ra:?} vs {rb:?}");
    }
}

#[test]
fn auto_zones_meet_the_tolerance_or_take_every_particle() {
    let c = case("ss304", 2000, 0.005, 1200.0);
    let full = setup::run_full(&c).unwrap();
    for tol in [0.01, 0.002] {
        let r = setup::run_coupled(
            &c,
            ComponentBackend::InProcess,
            Zones::Auto { tolerance: tol, start: 16 },
            opts(Scheme::Newton),
        )
        .unwrap();
        let e = setup::errors(&c, &r, &full);
        println!(
            "tol {tol}: zones {},{} estimate {:.3e} errors {e:?}",
            r.result.left_particles, r.result.right_particles, r.result.estimate
        );
        // the estimate is conservative here: the measured error is below it, and below tol
        assert!(e.stress_rel.max(e.heat_flow_rel) <= tol, "{e:?}");
        assert!(r.result.estimate <= tol);
    }
}

/// The coupled answer carries its components' validity warnings: teflon
/// compacted 1% has contact radii a/R ~ 0.21-0.22, past the 0.2 the small
/// contact laws assume, in both zones and the rod; ss304 at 0.5% (a/R ~
/// 0.03) has none.
#[test]
fn validity_warnings_reach_the_coupled_result() {
    let c = case("teflon", 1000, 0.01, 300.0);
    let r = setup::run_coupled(&c, ComponentBackend::InProcess, Zones::Fixed(16, 16), opts(Scheme::Newton)).unwrap();
    for who in ["left zone", "rod", "right zone"] {
        assert!(
            r.result.warnings.iter().any(|w| w.starts_with(who) && w.contains("contact-radius")),
            "{who}: {:?}",
            r.result.warnings
        );
    }
    let c = case("ss304", 1000, 0.005, 0.0);
    let r = setup::run_coupled(&c, ComponentBackend::InProcess, Zones::Fixed(16, 16), opts(Scheme::Newton)).unwrap();
    assert!(r.result.warnings.is_empty(), "{:?}", r.result.warnings);
}

/// zones 20,20, ss304, eps = 0, Delta T = 1e-6 K: the only load is the
/// blocked expansion of 1e-6 K, so the fluxes carry the round-off of the
/// absolute temperatures (ulp(293 K) / 1e-7 K ~ 1e-7 relative) and Newton's
/// step stalls at ~3e-6 of the displacement scale, far above the 1e-10
/// tolerance. The interface iteration stops at the round-off floor instead
/// of refusing (schemes.rs, `roundoff_floor`).
#[test]
fn the_interface_at_a_microkelvin_stops_at_round_off_and_matches_the_full_chain() {
    use hotpress::multiscale::setup::Factory;
    use hotpress_coupler::multiscale::driver::{ZoneFactory, ZoneKind};
    use hotpress_coupler::multiscale::schemes::{self, SchemeOptions};
    use hotpress_coupler::multiscale::{Interface, InterfaceProblem};
    let c = case("ss304", 200, 0.0, 1e-6);
    let full = setup::run_full(&c).unwrap();
    let mut f = Factory {
        case: &c,
        backend: ComponentBackend::InProcess,
        built: 0,
        setup_s: 0.0,
    };
    let w = c.loads().unwrap();
    let pitch = f.pitch_m();
    // the driver's scales (driver.rs `layout`): a tenth of the blocked expansion, a tenth of 1 K
    let iface = |x: f64| Interface {
        x_ref_m: x,
        displacement_scale_m: f.expansion_m(&w) * 0.1,
        temperature_scale_k: 0.1,
    };
    let interfaces = vec![iface(20.0 * pitch), iface(180.0 * pitch)];
    let mut p = InterfaceProblem {
        left: Some(f.zone(ZoneKind::Left, 20).unwrap()),
        rod: f.rod(160).unwrap(),
        right: Some(f.zone(ZoneKind::Right, 20).unwrap()),
        interfaces,
        walls: w,
        evaluations: 0,
    };
    p.save().unwrap();
    let mut x = p.linear_guess(200.0 * pitch);
    let o = SchemeOptions {
        scheme: Scheme::Newton,
        tolerance: 1e-10,
        max_iterations: 100,
        omega_start: 0.1,
    };
    let rep = schemes::solve(&mut p, &mut x, &o, 1).unwrap();
    let zone = p.zone_fluxes(&x).unwrap();
    let fw = full.solution.wall_force_n;
    let (el, er) = ((zone[0] - fw).abs() / fw, (zone[2] - fw).abs() / fw);
    println!(
        "{} iterations, step {:.3e}; zone forces {:.6e} {:.6e}, full {fw:.6e}: {el:.2e} {er:.2e}",
        rep.iterations, rep.residual, zone[0], zone[2]
    );
    // stopped at the floor (the step is above the tolerance) long before the limit (100)
    assert!(rep.iterations <= 20 && rep.residual > o.tolerance && rep.residual < 1e-4, "{rep:?}");
    // measured 3.9e-6 and 4.0e-6 (5.2e-6 before the floor counted the rod's
    // cells): the rod's model error at this load (the teflon twin: 3.2e-6)
    // plus ~1e-6 of round-off; 1e-5 bounds both
    assert!(el <= 1e-5 && er <= 1e-5, "{el:.2e} {er:.2e}");
}

/// The same microkelvin cell through the whole driver (the extremes
/// matrix's `zones 20,20 newton`, ss304, eps = 0, Delta T = 1e-6 K): the
/// indicator's 20-particle rod stops at its compatibility row's round-off
/// floor (src/continuum/solver.rs) instead of refusing after 60 iterations.
#[test]
fn a_microkelvin_cell_runs_through_the_driver_and_matches_the_full_chain() {
    let c = case("ss304", 200, 0.0, 1e-6);
    let mut o = opts(Scheme::Newton);
    o.interface_tolerance = 1e-10;
    let r = setup::run_coupled(&c, ComponentBackend::InProcess, Zones::Fixed(20, 20), o).unwrap();
    let full = setup::run_full(&c).unwrap();
    let e = setup::errors(&c, &r, &full);
    println!("stress {:.2e}, heat flow {:.2e}", e.stress_rel, e.heat_flow_rel);
    // measured 6.1e-6 and 6.8e-6 (the test above: the rod's model error at
    // this load plus round-off; 3.9e-6 and 1.1e-6 before the floor counted
    // the rod's cells, which stopped an iteration later: 6.8e-6 of the
    // zones' 0.1 uK drop is 12 ulps of 293 K); 1e-5 bounds both
    assert!(
        e.stress_rel <= 1e-5 && e.heat_flow_rel <= 1e-5,
        "{:.2e} {:.2e}",
        e.stress_rel,
        e.heat_flow_rel
    );
}

/// Newton with the zones' own linearisation (`zone_derivatives`, the
/// default: chain/sensitivity.rs) and with differences of zone solves: both
/// converge the interface to 1e-9, so for several materials and loads they
/// end at the same answer to that tolerance, in as many iterations or
/// fewer (exact derivatives cannot need more than differences away from
/// round-off).
#[test]
fn zone_derivatives_give_the_answer_of_differences() {
    for (material, eps, dt) in [
        ("ss304", 0.005, 1200.0),
        ("ss304", 0.025, 1200.0),
        ("teflon", 0.005, 100.0),
        ("aluminium", 0.01, 300.0),
    ] {
        let mut c = case(material, 600, eps, dt);
        assert!(c.zone_derivatives, "the zones' derivatives are the default");
        let run = |c: &CaseSpec| setup::run_coupled(c, ComponentBackend::InProcess, Zones::Fixed(40, 60), opts(Scheme::Newton)).unwrap();
        let a = run(&c);
        c.zone_derivatives = false;
        let b = run(&c);
        let its = |r: &setup::Coupled| r.result.interface_iterations;
        assert!(
            its(&a) <= its(&b),
            "{material} {eps} {dt}: {} iterations against {}",
            its(&a),
            its(&b)
        );
        assert!(
            (a.stress_pa - b.stress_pa).abs() <= 1e-9 * b.stress_pa,
            "{material}: {} vs {}",
            a.stress_pa,
            b.stress_pa
        );
        assert!(
            (a.heat_flow_w - b.heat_flow_w).abs() <= 1e-9 * b.heat_flow_w.abs(),
            "{material}: {} vs {}",
            a.heat_flow_w,
            b.heat_flow_w
        );
    }
}

/// The microkelvin cell where the interface iterate cycles at round-off
/// (aluminium, N = 1e5, eps = 0, Delta T = 1e-6 K, auto zones with the
/// options and the 100-cell rod `hotpress couple` uses): the displacement
/// cycles by 1.4e-6 of its scale against the tolerance 1e-6, above the
/// floor the scheme estimated then, and the run failed after 200
/// iterations; the cycle test (schemes.rs) stopped it, and since the floor
/// counts the rod's cells the floor stops it first (7 iterations instead of
/// 8 on the cycling layout); the answer matches the full chain.
/// 1e-5: the rod's model error at this load plus round-off (the ss304 twin
/// above). (With a 2000-cell rod the cycle is 20x wider: the test below.)
#[test]
fn an_interface_cycling_at_round_off_stops_and_matches_the_full_chain() {
    let mut c = case("aluminium", 100_000, 0.0, 1e-6);
    c.rod_cells_max = 100;
    let o = DriverOptions {
        interface_tolerance: 1e-6,
        max_iterations: 200,
        ..opts(Scheme::Newton)
    };
    let r = setup::run_coupled(
        &c,
        ComponentBackend::InProcess,
        Zones::Auto {
            tolerance: 0.01,
            start: 16,
        },
        o,
    )
    .unwrap();
    let full = setup::run_full(&c).unwrap();
    let e = setup::errors(&c, &r, &full);
    println!("zones {},{}: {e:?}", r.result.left_particles, r.result.right_particles);
    assert!(e.stress_rel <= 1e-5 && e.heat_flow_rel <= 1e-5, "{e:?}");
}

/// The same microkelvin cell with a 2000-cell rod (`rod_cells_max = 2000`,
/// `hotpress couple ... --rod-cells 2000`). The width of the round-off
/// 2-cycle is the rod's: it gives its end heat flow as G_cell (T_0 - T_1)
/// of absolute nodal temperatures, G_cell = cells x its conductance, so the
/// heat flow is a staircase of steps G_cell ulp(293 K), and the interface
/// temperature 2-cycles by 325 ulps (16 with 100 cells), the displacement
/// by 2.7e-5 of its scale (1.4e-6 with 100). Before the floor counted the
/// rod's cells (schemes.rs, `roundoff_floor`) this failed in both forms
/// below after 200 iterations ("scaled residual 1.579e-5 > tolerance
/// 1.0e-6" with auto zones, 2.731e-5 with the zones fixed), the cycle
/// being 16x and 27x the tolerance, beyond the cycle test's 2x.
///
/// - auto zones: converges, and the answer is the full chain's to 1e-5,
///   the bound of the 100-cell test above (measured 0: the indicator grows
///   the zones to the whole chain, as it does with 100 cells);
/// - the layout that cycled (25916 + 25916 particles, the auto zones' first
///   growth), zones fixed: stops at the round-off floor in a few iterations,
///   at the answer of the same layout with a 100-cell rod to 1e-4. Measured
///   1.8e-5 in stress and 2.8e-5 in heat flow. The two rods'
///   discretisations differ by less than 1e-5 (100 against 500 cells:
///   2.4e-6 and 8.4e-6); the rest is where on the rod's staircase the
///   iterate stopped: within the cycle, whose 325 ulps of T (1.85e-11 K)
///   are 7e-5 of the zones' temperature drop (0.27 uK; the heat flow is
///   proportional to it) and 4e-5 of the mean rise (0.5 uK; the thermal
///   force is): 1e-4 bounds both. (Against
///   the full chain this layout is 2.8e-2 off in stress: the rod's model
///   error, which is why the auto zones grow.)
///
/// ~1 s in release, as scripts/test runs the tests.
#[test]
fn a_2000_cell_rod_cycling_at_round_off_stops_at_the_floor_and_matches() {
    let mut c = case("aluminium", 100_000, 0.0, 1e-6);
    c.rod_cells_max = 2000;
    let o = DriverOptions {
        interface_tolerance: 1e-6,
        max_iterations: 200,
        ..opts(Scheme::Newton)
    };
    let auto = Zones::Auto {
        tolerance: 0.01,
        start: 16,
    };
    let r = setup::run_coupled(&c, ComponentBackend::InProcess, auto, o).unwrap();
    let full = setup::run_full(&c).unwrap();
    let e = setup::errors(&c, &r, &full);
    println!("auto: zones {},{}: {e:?}", r.result.left_particles, r.result.right_particles);
    assert!(e.stress_rel <= 1e-5 && e.heat_flow_rel <= 1e-5, "{e:?}");

    let zones = Zones::Fixed(25_916, 25_916);
    let a = setup::run_coupled(&c, ComponentBackend::InProcess, zones, o).unwrap();
    let step = &a.result.steps[0];
    assert!(step.roundoff_floor && step.interface_iterations <= 20, "{step:?}");
    c.rod_cells_max = 100;
    let b = setup::run_coupled(&c, ComponentBackend::InProcess, zones, o).unwrap();
    let (es, eq) = (
        (a.stress_pa - b.stress_pa).abs() / b.stress_pa,
        (a.heat_flow_w - b.heat_flow_w).abs() / b.heat_flow_w.abs(),
    );
    println!(
        "fixed: {} iterations, step {:.3e}; 2000 against 100 cells: stress {es:.2e}, heat flow {eq:.2e}",
        step.interface_iterations, step.residual
    );
    assert!(es <= 1e-4 && eq <= 1e-4, "{es:.2e} {eq:.2e}");
}
