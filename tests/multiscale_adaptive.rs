//! Zones that grow and shrink along the load path (`Zones::Auto`): heating
//! the right wall to 1200 K above T_ref needs large particle zones at the
//! tolerance asked; cooling back and unloading does not, and the zones
//! shrink again. Every step is checked against the full chain at that
//! step's load (the 1D static problem is path-independent, so the full
//! chain solved straight at the load is the reference).

use hotpress::chain::ChainSpec;
use hotpress::material::Material;
use hotpress::multiscale::setup::{self, CaseSpec, ComponentBackend};
use hotpress_coupler::multiscale::driver::{DriverOptions, LayoutEvent, Zones};
use hotpress_coupler::multiscale::{Scheme, WallLoads};

#[test]
fn zones_grow_when_heated_and_shrink_when_cooled_and_unloaded() {
    let n = 2000;
    let spec = ChainSpec::new(Material::preset("ss304").unwrap(), n, 3.175e-3);
    let case = CaseSpec::new(spec, 0.005, 293.0, 1493.0);
    // (strain, T_right): heat at 0.5% strain, cool back, then unload
    let points = [
        (0.005, 293.0),
        (0.005, 893.0),
        (0.005, 1493.0),
        (0.005, 893.0),
        (0.005, 293.0),
        (0.004, 293.0),
        (0.003, 293.0),
        (0.002, 293.0),
    ];
    let path: Vec<WallLoads> = points.iter().map(|&(e, t)| case.loads_at(e, 293.0, t).unwrap()).collect();
    let tol = 2e-3;
    let o = DriverOptions {
        scheme: Scheme::Newton,
        interface_tolerance: 1e-8,
        max_iterations: 100,
        steps: 1,
        heat_floor_w: case.heat_floor_w(),
    };
    let r = setup::run_coupled_path(
        &case,
        ComponentBackend::InProcess,
        Some(&path),
        Zones::Auto { tolerance: tol, start: 16 },
        o,
    )
    .unwrap();
    let steps = &r.result.steps;
    assert_eq!(steps.len(), points.len());
    let zone = |k: usize| steps[k].left_particles + steps[k].right_particles;
    for s in steps {
        eprintln!("{s:?}");
    }
    // at T_ref the 16-particle start meets the tolerance (the rod is exact when isothermal)
    assert_eq!(zone(0), 32);
    // the hot step needs more particles than the start
    assert!(zone(2) > 4 * 32, "zones at 1200 K: {}", zone(2));
    assert!(steps[1..=2].iter().any(|s| s.layout == LayoutEvent::Grown));
    // and cooling/unloading gives them back, down to the start
    assert!(steps[3..].iter().any(|s| s.layout == LayoutEvent::Shrunk));
    assert!(zone(points.len() - 1) < zone(2));
    assert_eq!(zone(points.len() - 1), 32, "{steps:?}");
    // every step's answer against the full chain at that load: within the
    // tolerance the zones were sized for (heat flow compared absolutely to
    // the heat floor when the walls are at the same temperature)
    for (k, &(eps, t)) in points.iter().enumerate() {
        let mut c = case.clone();
        (c.eps, c.t_right_k) = (eps, t);
        let full = setup::run_full(&c).unwrap();
        let one = setup::run_coupled_path(
            &c,
            ComponentBackend::InProcess,
            None,
            Zones::Fixed(steps[k].left_particles, steps[k].right_particles),
            o,
        )
        .unwrap();
        let es = (one.stress_pa - full.stress_pa).abs() / full.stress_pa;
        let eq = (one.heat_flow_w - full.heat_flow_w).abs() / full.heat_flow_w.abs().max(case.heat_floor_w());
        eprintln!(
            "step {} eps {eps} T {t}: zones {} stress err {es:.2e} heat err {eq:.2e}",
            k + 1,
            zone(k)
        );
        assert!(es <= tol && eq <= tol, "step {}: {es:.2e} {eq:.2e}", k + 1);
    }
    // the path's final answer is the final layout's
    let last = steps.last().unwrap();
    let mut c = case.clone();
    (c.eps, c.t_right_k) = (0.002, 293.0);
    let one = setup::run_coupled(
        &c,
        ComponentBackend::InProcess,
        Zones::Fixed(last.left_particles, last.right_particles),
        o,
    )
    .unwrap();
    assert!(
        (one.stress_pa - r.stress_pa).abs() <= 1e-9 * one.stress_pa,
        "{} vs {}",
        one.stress_pa,
        r.stress_pa
    );
}
