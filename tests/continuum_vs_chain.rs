//! The rods against the chain they stand for (sections 4.4, 5.4), N = 20
//! SS304 particles of R_ref = 3.175 mm, h_w = 1e7 (the chain default).

use approx::assert_relative_eq;
use hotpress::continuum::bench::reference_chain;
use hotpress::continuum::comparison::{self, Setup};
use hotpress::effective::{AlphaForm, ExpansionModel, Packing};
use hotpress::load_path::PathOptions;

const CONV: usize = 0;
const APPROX: usize = 1;
const FULL: usize = 2;

fn setup() -> Setup {
    Setup {
        chain: reference_chain(),
        models: vec![
            ExpansionModel::Conventional,
            ExpansionModel::Improved(AlphaForm::Approx),
            ExpansionModel::Improved(AlphaForm::Full),
        ],
        cells: 200,
        packing: Packing::default(),
        path: PathOptions::default(),
    }
}

#[test]
fn isothermal_emt_stress_is_0_854_of_the_chain() {
    // chain: C_n/6 eps^(3/2) exactly; EMT (4.10): C_n pi (0.02025/pi^2)^(1/2) eps^(3/2), ratio 6 (0.02025)^(1/2)
    for eps in [0.005, 0.05] {
        let p = comparison::point(&setup(), eps, 0.0).unwrap();
        for m in [CONV, APPROX] {
            assert_relative_eq!(1.0 + p.rods[m].stress_rel, 6.0 * 0.02025f64.sqrt(), max_relative = 1e-8);
        }
        // 5.25 reproduces the pair law: the chain's value exactly
        assert!(p.rods[FULL].stress_rel.abs() < 1e-8, "{}", p.rods[FULL].stress_rel);
    }
}

#[test]
fn conventional_overestimates_about_1_5x_at_low_strain_and_high_gradient() {
    let p = comparison::point(&setup(), 0.005, 1200.0).unwrap();
    let r = 1.0 + p.rods[CONV].stress_rel;
    // the dissertation's figure 5.5 reads "about 1.5"; we measure 1.48 (N = 20)
    assert!((1.4..1.6).contains(&r), "conventional / chain = {r}");
    assert!(p.rods[APPROX].stress_rel.abs() < p.rods[CONV].stress_rel.abs());
}

#[test]
fn full_alpha_tilde_follows_the_chain_over_the_grid() {
    // what is left between the 5.25 rod and the chain: per-particle versus
    // continuous temperatures, the wall contacts and h_w = 1e7, and k~
    // lacking the (1 + alpha theta)^(1/3) of the heated contact radius
    // (0.7 % at alpha theta = 0.02): bounds 0.5 % stress, 1 % heat.
    let eps: Vec<f64> = (0..6).map(|i| 0.005 + 0.019 * i as f64).collect();
    let dts = [0.0, 300.0, 1200.0];
    for p in comparison::grid(&setup(), &eps, &dts).unwrap() {
        assert!(p.rods[FULL].stress_rel.abs() < 5e-3, "{p:?}");
        if p.delta_t_k > 0.0 {
            assert!(p.rods[FULL].heat_rel.abs() < 1e-2, "{p:?}");
            // the optimum alpha sits near 3/5 alpha (the 5/3 of the EMT moduli)
            let f = p.fit.unwrap();
            assert!((0.55..0.7).contains(&f.ratio), "{f:?}");
        }
    }
}
