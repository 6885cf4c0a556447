//! The coupled chain through FMI (chain zones and rod as FMU instances)
//! against the same scheme with in-process components. Needs the FMUs packed
//! by `hotpress fmu --out target/fmu` (scripts/test does it first); without
//! them the test says so and passes vacuously.

use hotpress::chain::ChainSpec;
use hotpress::material::Material;
use hotpress::multiscale::fmi;
use hotpress::multiscale::setup::{self, CaseSpec, ComponentBackend};
use hotpress_coupler::multiscale::driver::{DriverOptions, Zones};
use hotpress_coupler::multiscale::{InterfaceComponent, Port, Scheme};
use std::path::Path;
use std::sync::Arc;

/// The chain and rod FMUs of `version` ("fmi2" or "fmi3") that `hotpress
/// fmu --out target/fmu` packed (scripts/test does it first), loaded; None,
/// said on stderr, when they are not there (the test then passes vacuously).
fn fmus(version: &str) -> Option<(Arc<hotpress_coupler::Fmu>, Arc<hotpress_coupler::Fmu>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fmu").join(version);
    let (cp, rp) = (root.join("hotpress_chain.fmu"), root.join("hotpress_rod.fmu"));
    if !cp.is_file() || !rp.is_file() {
        eprintln!("skipped: no FMUs in {} (run hotpress fmu --out target/fmu)", root.display());
        return None;
    }
    Some((fmi::load(&cp).unwrap(), fmi::load(&rp).unwrap()))
}

/// Newton at the interface to 1e-9, one load step: the options both FMI tests use.
fn newton_options() -> DriverOptions {
    DriverOptions {
        scheme: Scheme::Newton,
        interface_tolerance: 1e-9,
        max_iterations: 100,
        steps: 1,
        heat_floor_w: 1e-12,
    }
}

#[test]
fn fmi_components_give_the_in_process_answer() {
    let Some((chain, rod)) = fmus("fmi2") else { return };
    let spec = ChainSpec::new(Material::preset("ss304").unwrap(), 3000, 3.175e-3);
    let case = CaseSpec::new(spec, 0.005, 293.0, 1493.0);
    let o = newton_options();
    for zones in [Zones::Fixed(0, 0), Zones::Fixed(40, 40), Zones::Fixed(3000, 0)] {
        let a = setup::run_coupled(&case, ComponentBackend::InProcess, zones, o).unwrap();
        let b = setup::run_coupled(
            &case,
            ComponentBackend::Fmi {
                chain: chain.clone(),
                rod: Some(rod.clone()),
            },
            zones,
            o,
        )
        .unwrap();
        // the same code through FMI, but for the interface wall: the FMU's
        // conductance range stops at 1e12 where the in-process contact plane
        // is perfect, which is ~2e-7 of one contact's resistance, ~1e-11 of
        // this column's (measured: heat flow 1.6e-11, stress 1.5e-13; with
        // the real wall's 1e7 there, as before the per-wall parameters, they
        // were 1.6e-6 and 1.0e-8). Both runs solve the interface to 1e-9 of
        // the zones' scales, which bounds what else may differ.
        assert!(
            (a.stress_pa - b.stress_pa).abs() <= 1e-9 * a.stress_pa,
            "{zones:?}: {} vs {}",
            a.stress_pa,
            b.stress_pa
        );
        assert!(
            (a.heat_flow_w - b.heat_flow_w).abs() <= 1e-9 * a.heat_flow_w.abs(),
            "{zones:?}: {} vs {}",
            a.heat_flow_w,
            b.heat_flow_w
        );
        if zones == Zones::Fixed(40, 40) {
            // the FMI run's field is made again in-process at its interface
            // values: its field errors are the in-process run's, up to the
            // interface tolerance (measured 5.4e-12 in displacement, 2.8e-13
            // in temperature; 5.4e-7 and 2.9e-8 with the 1e7 wall)
            let full = setup::run_full(&case).unwrap();
            let (ea, eb) = (setup::errors(&case, &a, &full), setup::errors(&case, &b, &full));
            assert!(!ea.field_reconstructed && eb.field_reconstructed);
            assert!(
                (ea.displacement_max_rel - eb.displacement_max_rel).abs() <= 1e-9,
                "{ea:?} vs {eb:?}"
            );
            assert!((ea.temperature_max_rel - eb.temperature_max_rel).abs() <= 1e-9, "{ea:?} vs {eb:?}");
        }
    }
}

/// Newton through FMI with the zones' sensitivities from the chain FMU's
/// directional derivatives (`zone_derivatives`, the default) and by
/// differences: both converge the interface to 1e-9 in the same
/// iterations, so their answers agree to that tolerance (measured: to 13
/// digits).
#[test]
fn newton_with_the_fmus_derivatives_gives_the_answer_of_differences() {
    let Some((chain, rod)) = fmus("fmi2") else { return };
    let spec = ChainSpec::new(Material::preset("ss304").unwrap(), 3000, 3.175e-3);
    let mut case = CaseSpec::new(spec, 0.005, 293.0, 1493.0);
    assert!(case.zone_derivatives, "the zones' derivatives are the default");
    case.zone_derivatives = false;
    let run = |case: &CaseSpec| {
        let backend = ComponentBackend::Fmi {
            chain: chain.clone(),
            rod: Some(rod.clone()),
        };
        setup::run_coupled(case, backend, Zones::Fixed(40, 40), newton_options()).unwrap()
    };
    let a = run(&case);
    case.zone_derivatives = true;
    let b = run(&case);
    assert_eq!(a.result.interface_iterations, b.result.interface_iterations);
    assert!(
        (a.stress_pa - b.stress_pa).abs() <= 1e-9 * a.stress_pa,
        "{} vs {}",
        a.stress_pa,
        b.stress_pa
    );
    assert!(
        (a.heat_flow_w - b.heat_flow_w).abs() <= 1e-9 * a.heat_flow_w.abs(),
        "{} vs {}",
        a.heat_flow_w,
        b.heat_flow_w
    );
}

/// The Dirichlet-Neumann schemes through FMI: the rod FMU's ends take the
/// zones' force and heat flow through its switches (`fmi::ROD_BINDINGS`),
/// and each scheme, with either zone alone and with both, gives the
/// in-process answer. Both runs solve the interface to 1e-9 and differ
/// otherwise only by the FMU zone's interface wall (1e12 against a perfect
/// plane: ~1e-11 of this column's resistance, above), so 1e-8 of the stress
/// and of the heat flow bounds their difference.
#[test]
fn dirichlet_neumann_schemes_run_the_rod_fmu() {
    for version in ["fmi2", "fmi3"] {
        let Some((chain, rod)) = fmus(version) else { return };
        let spec = ChainSpec::new(Material::preset("ss304").unwrap(), 1000, 3.175e-3);
        let case = CaseSpec::new(spec, 0.005, 293.0, 893.0);
        for scheme in [Scheme::GaussSeidelAitken, Scheme::IqnIls] {
            let o = DriverOptions {
                scheme,
                ..newton_options()
            };
            for zones in [Zones::Fixed(30, 0), Zones::Fixed(0, 30), Zones::Fixed(30, 30)] {
                let a = setup::run_coupled(&case, ComponentBackend::InProcess, zones, o).unwrap();
                let backend = ComponentBackend::Fmi {
                    chain: chain.clone(),
                    rod: Some(rod.clone()),
                };
                let b = setup::run_coupled(&case, backend, zones, o).unwrap();
                let what = format!("{version} {scheme:?} {zones:?}");
                assert!(
                    b.result.interface_iterations > 1,
                    "{what}: {} iterations",
                    b.result.interface_iterations
                );
                assert!(
                    (a.stress_pa - b.stress_pa).abs() <= 1e-8 * a.stress_pa,
                    "{what}: {} vs {}",
                    a.stress_pa,
                    b.stress_pa
                );
                assert!(
                    (a.heat_flow_w - b.heat_flow_w).abs() <= 1e-8 * a.heat_flow_w.abs(),
                    "{what}: {} vs {}",
                    a.heat_flow_w,
                    b.heat_flow_w
                );
            }
        }
    }
}

/// The FMI components' validity warnings reach `CoupledResult::warnings`
/// through the FMUs' `logValidity` category (FMI 2.0 and 3.0): teflon
/// compacted 1% with one wall 300 K hotter has contact radii a/R ~ 0.21-0.22, past the 0.2 the small
/// contact laws assume, in both zones and the rod, and the FMI run names the
/// same kinds per component as the in-process run; ss304 at 0.5% (a/R ~ 0.03)
/// has none. Validity logging is on only for the replay `warnings()` makes,
/// and for `logValidity` only: no call trace or solver chatter is logged.
#[test]
fn fmi_components_report_their_validity_warnings() {
    let o = newton_options();
    let case =
        |m: &str, eps: f64, dt: f64| CaseSpec::new(ChainSpec::new(Material::preset(m).unwrap(), 1000, 3.175e-3), eps, 293.0, 293.0 + dt);
    let kinds = |w: &[String]| {
        let mut k: Vec<String> = w.iter().map(|w| w.split(':').take(2).collect::<Vec<_>>().join(":")).collect();
        k.dedup();
        k
    };
    for version in ["fmi2", "fmi3"] {
        let Some((chain, rod)) = fmus(version) else { return };
        let backend = || ComponentBackend::Fmi {
            chain: chain.clone(),
            rod: Some(rod.clone()),
        };
        let c = case("teflon", 0.01, 300.0);
        let a = setup::run_coupled(&c, ComponentBackend::InProcess, Zones::Fixed(16, 16), o).unwrap();
        let b = setup::run_coupled(&c, backend(), Zones::Fixed(16, 16), o).unwrap();
        for who in ["left zone", "rod", "right zone"] {
            assert!(
                b.result.warnings.iter().any(|w| w.starts_with(who) && w.contains("contact-radius")),
                "{version} {who}: {:?}",
                b.result.warnings
            );
        }
        assert_eq!(kinds(&a.result.warnings), kinds(&b.result.warnings), "{version}");
        let b = setup::run_coupled(&case("ss304", 0.005, 0.0), backend(), Zones::Fixed(16, 16), o).unwrap();
        assert!(b.result.warnings.is_empty(), "{version}: {:?}", b.result.warnings);
        // an instance made as the driver makes them logs validity (teflon at 5%:
        // a/R ~ sqrt(0.05) = 0.22) and nothing chattier
        let p = fmi::ChainParameters {
            n_particles: 20,
            material: "teflon",
            radius_m: 3.175e-3,
            h_wall_left: 1e7,
            h_wall_right: 1e7,
            t_ref_k: 293.0,
        };
        let mut z = fmi::chain(&chain, "zone", &p).unwrap();
        z.save().unwrap();
        z.restore().unwrap();
        z.set(Port::RightDisplacement, 0.05 * 20.0 * 2.0 * 3.175e-3).unwrap();
        z.step().unwrap();
        // validity is reported on demand only: the step itself sent nothing
        assert!(z.instance().log().is_empty(), "{version}: {:?}", z.instance().log());
        let w = z.warnings().unwrap();
        assert!(w.iter().any(|w| w.contains("contact-radius")), "{version}: {w:?}");
        let log = z.instance().log();
        assert!(log.iter().any(|l| l.contains("logValidity")), "{version}: {log:?}");
        assert!(
            !log.iter().any(|l| l.contains("logCalls") || l.contains("logSolver")),
            "{version}: {log:?}"
        );
    }
}

/// Zones of every particle through FMI are one FMU instance of the whole
/// chain, which exposes no field: the field errors rebuild it in process
/// as that one zone between the walls (they were NaN), and they equal the
/// full chain's to its solver's tolerance (1e-9 of the stroke and of dT).
#[test]
fn zones_of_everything_through_fmi_have_field_errors() {
    let Some((chain, rod)) = fmus("fmi2") else { return };
    let spec = ChainSpec::new(Material::preset("ss304").unwrap(), 300, 3.175e-3);
    let case = CaseSpec::new(spec, 0.005, 293.0, 893.0);
    let backend = ComponentBackend::Fmi { chain, rod: Some(rod) };
    let r = setup::run_coupled(&case, backend, Zones::Fixed(300, 0), newton_options()).unwrap();
    let full = setup::run_full(&case).unwrap();
    let e = setup::errors(&case, &r, &full);
    assert!(e.field_reconstructed, "{e:?}");
    assert!(e.displacement_max_rel <= 1e-9 && e.temperature_max_rel <= 1e-9, "{e:?}");
}
