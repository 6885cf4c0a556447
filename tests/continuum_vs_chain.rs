//! The rods against the chain they stand for (sections 4.4, 5.4).

use hotpress::continuum::bench::reference_chain;
use hotpress::continuum::comparison::{self, Setup};
use hotpress::effective::{AlphaForm, ExpansionModel, Packing};
use hotpress::load_path::PathOptions;

fn setup() -> Setup {
    Setup {
        chain: reference_chain(),
        models: vec![
            ExpansionModel::Conventional,
            ExpansionModel::Improved(AlphaForm::Approx),
            ExpansionModel::Improved(AlphaForm::Full),
            ExpansionModel::Improved(AlphaForm::FirstOrder),
        ],
        cells: 400,
        packing: Packing::default(),
        path: PathOptions::default(),
    }
}

#[test]
fn print_points() {
    let s = setup();
    for (e, d) in [
        (0.005, 0.0),
        (0.005, 40.0),
        (0.005, 1200.0),
        (0.025, 1200.0),
        (0.1, 1200.0),
        (0.1, 0.0),
    ] {
        let p = comparison::point(&s, e, d).unwrap();
        eprint!(
            "eps {e} dT {d}: chain {:.4e} Pa {:.4e} W |",
            p.chain_stress_pa, p.chain_heat_flow_w
        );
        for r in &p.rods {
            eprint!(" {}: {:+.4} {:+.4} |", r.model, r.stress_rel, r.heat_rel);
        }
        eprintln!();
    }
}
