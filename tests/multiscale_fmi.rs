//! The coupled chain through FMI (chain zones and rod as FMU instances)
//! against the same scheme with in-process components. Needs the FMUs packed
//! by `hotpress fmu --out target/fmu` (scripts/test does it first); without
//! them the test says so and passes vacuously.

use hotpress::chain::ChainSpec;
use hotpress::material::Material;
use hotpress::multiscale::fmi;
use hotpress::multiscale::setup::{self, CaseSpec, ComponentBackend};
use hotpress_coupler::multiscale::driver::{DriverOptions, Zones};
use hotpress_coupler::multiscale::Scheme;
use std::path::Path;

#[test]
fn fmi_components_give_the_in_process_answer() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fmu");
    let (cp, rp) = (root.join("fmi2/hotpress_chain.fmu"), root.join("fmi2/hotpress_rod.fmu"));
    if !cp.is_file() || !rp.is_file() {
        eprintln!("skipped: no FMUs in {} (run hotpress fmu --out target/fmu)", root.display());
        return;
    }
    let chain = fmi::load(&cp).unwrap();
    let rod = fmi::load(&rp).unwrap();
    let spec = ChainSpec::new(Material::preset("ss304").unwrap(), 3000, 3.175e-3);
    let case = CaseSpec::new(spec, 0.005, 293.0, 1493.0);
    let o = DriverOptions {
        scheme: Scheme::Newton,
        interface_tolerance: 1e-9,
        max_iterations: 100,
        steps: 1,
        heat_floor_w: 1e-12,
    };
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
        // the FMU's interface wall has h_w = 1e7 instead of the in-process
        // perfect contact plane: ~1e-2 of one contact's resistance, ~1e-5 of
        // this column's; everything else is the same code through FMI
        assert!(
            (a.stress_pa - b.stress_pa).abs() <= 1e-6 * a.stress_pa,
            "{zones:?}: {} vs {}",
            a.stress_pa,
            b.stress_pa
        );
        assert!(
            (a.heat_flow_w - b.heat_flow_w).abs() <= 1e-4 * a.heat_flow_w.abs(),
            "{zones:?}: {} vs {}",
            a.heat_flow_w,
            b.heat_flow_w
        );
        if zones == Zones::Fixed(40, 40) {
            // the FMI run's field is made again in-process at its interface
            // values: its field errors are the in-process run's, up to the
            // same h_w difference (~1e-5 of the column's resistance, so ~1e-5
            // of dT in temperature and less in displacement)
            let full = setup::run_full(&case).unwrap();
            let (ea, eb) = (setup::errors(&case, &a, &full), setup::errors(&case, &b, &full));
            assert!(!ea.field_reconstructed && eb.field_reconstructed);
            assert!(
                (ea.displacement_max_rel - eb.displacement_max_rel).abs() <= 1e-5,
                "{ea:?} vs {eb:?}"
            );
            assert!((ea.temperature_max_rel - eb.temperature_max_rel).abs() <= 1e-4, "{ea:?} vs {eb:?}");
        }
    }
}
