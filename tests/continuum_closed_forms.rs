//! The numerical rod against the closed forms of chapters 4-5 (4.4-4.6,
//! 4.10, sign-corrected 5.33/5.34, and the 5.25 closed form), with the order
//! of convergence under refinement.

use approx::assert_relative_eq;
use hotpress::chain::ChainSpec;
use hotpress::continuum::closed_form::{self, Loading};
use hotpress::continuum::{self, RodBoundary, RodSolution, RodSpec};
use hotpress::effective::{AlphaForm, ExpansionModel};
use hotpress::Material;
use std::f64::consts::PI;

fn spec(m: Material, cells: usize, model: ExpansionModel) -> RodSpec {
    RodSpec::for_chain(&ChainSpec::new(m, 20, 3.175e-3), cells, model)
}

fn solve(s: &RodSpec, eps: f64, t0: f64, tn: f64) -> RodSolution {
    continuum::solve(s.clone(), &RodBoundary::strain(s, eps, t0, tn)).unwrap()
}

fn loading(s: &RodSpec, eps: f64, t0: f64, tn: f64) -> Loading {
    Loading {
        c_n: s.material.c_n(),
        phi_z: PI,
        alpha: s.material.expansion_per_k,
        eps,
        theta_0: t0 - s.t_ref_k,
        theta_n: tn - s.t_ref_k,
        length_m: s.length_m,
    }
}

#[test]
fn conventional_rod_is_exact_for_any_mesh() {
    // the conventional strain is linear in theta, so the mid-point rule is exact
    for cells in [1usize, 3, 50] {
        for (eps, t0, tn) in [(0.005, 293.0, 1493.0), (0.05, 293.0, 333.0), (0.02, 500.0, 300.0)] {
            let s = spec(Material::ss304(), cells, ExpansionModel::Conventional);
            let r = solve(&s, eps, t0, tn);
            let l = loading(&s, eps, t0, tn);
            // round-off of a few Newton steps on a 1e-12 tolerance
            assert_relative_eq!(r.stress_pa, closed_form::conventional_stress(&l).unwrap(), max_relative = 1e-10);
            for n in &r.nodes {
                let want = closed_form::conventional_displacement(&l, n.x_m);
                assert!(
                    (n.displacement_m - want).abs() <= 1e-10 * eps * s.length_m,
                    "u({}) = {} vs {}",
                    n.x_m,
                    n.displacement_m,
                    want
                );
                let tw = closed_form::temperature(&l, n.x_m) + s.t_ref_k;
                assert_relative_eq!(n.temperature_k, tw, max_relative = 1e-12);
            }
            // heat: k~ A Delta T / L0 (4.5 with 4.34), positive from right to left
            let k = hotpress::effective::conductivity(s.conductance, 15.0, s.material.c_n(), r.stress_pa).unwrap();
            assert_relative_eq!(r.heat_flow_w, k * s.area_m2 * (tn - t0) / s.length_m, max_relative = 1e-10);
        }
    }
}

#[test]
fn first_order_rod_is_exact() {
    let s = spec(Material::ss304(), 7, ExpansionModel::Improved(AlphaForm::FirstOrder));
    let r = solve(&s, 0.005, 293.0, 1493.0);
    assert_relative_eq!(
        r.stress_pa,
        closed_form::first_order_stress(&loading(&s, 0.005, 293.0, 1493.0)),
        max_relative = 1e-10
    );
}

/// Relative stress errors on meshes of 4, 8, ..., 128 cells and the observed orders.
fn orders(model: ExpansionModel, m: Material, want: impl Fn(&Loading) -> f64, eps: f64, tn: f64) -> Vec<f64> {
    let errs: Vec<f64> = [4usize, 8, 16, 32, 64, 128]
        .iter()
        .map(|&c| {
            let s = spec(m.clone(), c, model);
            let r = solve(&s, eps, 293.0, tn);
            ((r.stress_pa - want(&loading(&s, eps, 293.0, tn))) / r.stress_pa).abs()
        })
        .collect();
    eprintln!("{model:?}: errors {errs:?}");
    errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

#[test]
fn improved_approx_converges_at_second_order_to_5_34() {
    // teflon at Delta T = 300 K: alpha theta up to 0.075, a strongly curved (1 - alpha theta)^(-1/3)
    let p = orders(
        ExpansionModel::Improved(AlphaForm::Approx),
        Material::teflon(),
        |l| closed_form::improved_approx_stress(l).unwrap(),
        0.01,
        593.0,
    );
    eprintln!("orders {p:?}");
    // the mid-point rule is second order; the band allows the pre-asymptotic first pair
    for o in &p {
        assert!((1.9..2.1).contains(o), "observed order {o}");
    }
}

#[test]
fn improved_full_converges_at_second_order_to_its_closed_form() {
    let p = orders(
        ExpansionModel::Improved(AlphaForm::Full),
        Material::teflon(),
        |l| closed_form::improved_full_stress(l).unwrap(),
        0.01,
        593.0,
    );
    eprintln!("orders {p:?}");
    for o in &p {
        assert!((1.9..2.1).contains(o), "observed order {o}");
    }
}

#[test]
fn improved_approx_displacement_matches_5_33() {
    let s = spec(Material::teflon(), 4000, ExpansionModel::Improved(AlphaForm::Approx));
    let (eps, tn) = (0.01, 593.0);
    let r = solve(&s, eps, 293.0, tn);
    let l = loading(&s, eps, 293.0, tn);
    for n in r.nodes.iter().step_by(400) {
        let want = closed_form::improved_approx_displacement(&l, n.x_m).unwrap();
        // second-order error at 4000 cells: ~ (1/4000)^2 relative to eps L0, well below 1e-6
        assert!(
            (n.displacement_m - want).abs() <= 1e-6 * eps * s.length_m,
            "u({}) = {} vs {}",
            n.x_m,
            n.displacement_m,
            want
        );
    }
}

#[test]
fn closed_forms_have_the_limits_of_section_5_3() {
    let s = spec(Material::ss304(), 1, ExpansionModel::Conventional);
    let mut l = loading(&s, 0.02, 293.0, 293.0);
    let emt = closed_form::conventional_stress(&l).unwrap();
    // Delta T -> 0: 5.34 -> 4.10
    l.theta_n = 1e-7;
    assert_relative_eq!(closed_form::improved_approx_stress(&l).unwrap(), emt, max_relative = 1e-9);
    // alpha -> 0 with a gradient: 5.34 -> 4.10
    l.theta_n = 1200.0;
    l.alpha = 1e-15;
    let emt0 = closed_form::conventional_stress(&l).unwrap();
    assert_relative_eq!(closed_form::improved_approx_stress(&l).unwrap(), emt0, max_relative = 1e-9);
    // 5.25 tends to the chain's isothermal C_n/6 eps^(3/2), not to the EMT value
    assert_relative_eq!(
        closed_form::improved_full_stress(&l).unwrap(),
        s.material.c_n() / 6.0 * 0.02f64.powf(1.5),
        max_relative = 1e-9
    );
}

#[test]
fn a_long_fine_rod_converges_to_the_closed_form() {
    // 99 900 particles of 3.175 mm (634 m) in 2000 cells at eps = 0.1 and a
    // uniform temperature: the compatibility row sums 2000 terms of ~0.03 m
    // to ~63 m against a tolerance of 1e-12 m (its scale is capped at 1 m).
    // A plain sum drifted by ~5e-12 m with s, and Newton cycled at that
    // level until its iteration cap (the rod of `hotpress couple
    // --particles 100000 --strain 0.1 --rod-cells 2000` failed so); the
    // compensated sum is good to a few ulps of the total, and the answer
    // is the closed form's to the round-off of a few Newton steps (1e-10,
    // as for the short rods above)
    for cells in [100usize, 2000] {
        let s = RodSpec::for_chain(
            &ChainSpec::new(Material::ss304(), 99_900, 3.175e-3),
            cells,
            ExpansionModel::Conventional,
        );
        let r = continuum::solve(s.clone(), &RodBoundary::strain(&s, 0.1, 293.0, 293.0)).unwrap_or_else(|e| panic!("{cells} cells: {e}"));
        let l = loading(&s, 0.1, 293.0, 293.0);
        assert_relative_eq!(r.stress_pa, closed_form::conventional_stress(&l).unwrap(), max_relative = 1e-10);
    }
}
