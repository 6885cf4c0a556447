//! The chain against the closed forms of physics.md section 3.

use approx::assert_relative_eq;
use hotpress::chain::{self, ChainSpec};
use hotpress::laws::{ConductanceModel, ExpansionLaw};
use hotpress::load_path::{PathOptions, SolvePath};
use hotpress::Material;

fn opts() -> PathOptions {
    PathOptions::default()
}

#[test]
fn isothermal_stress_is_cn_over_six_eps_three_halves_for_any_n() {
    for n in [1usize, 2, 10, 101, 5000] {
        for eps in [1e-6, 0.005, 0.02, 0.1] {
            let m = Material::ss304();
            let cn = m.c_n();
            let sol = chain::solve(ChainSpec::new(m, n, 3.175e-3), eps, 293.0, 293.0, &opts()).unwrap();
            // exact closed form; the solver's tolerance is 1e-10 on the scaled residual
            assert_relative_eq!(sol.stress_pa, cn / 6.0 * eps.powf(1.5), max_relative = 1e-9);
            let g = 2.0 * 3.175e-3 * eps;
            for (i, c) in sol.contacts.iter().enumerate() {
                let want = if i == 0 || i == n { g / 2.0 } else { g };
                assert_relative_eq!(c.overlap_m, want, max_relative = 1e-9);
            }
            assert_eq!(sol.path, Some(SolvePath::MechanicsOnly));
        }
    }
}

#[test]
fn heat_through_uniform_contacts_is_2akdt_over_n() {
    for model in [
        ConductanceModel::BatchelorObrien,
        ConductanceModel::ChanTien,
        ConductanceModel::SiuLee,
    ] {
        for n in [1usize, 3, 20, 400] {
            let r = 3.175e-3;
            let eps = 0.02;
            let mut spec = ChainSpec::new(Material::ss304(), n, r);
            spec.expansion = ExpansionLaw::None;
            spec.h_wall_left = f64::INFINITY;
            spec.h_wall_right = f64::INFINITY;
            spec.conductance = model;
            let sol = chain::solve(spec, eps, 293.0, 593.0, &opts()).unwrap();
            let a = r * eps.sqrt();
            let q = model.factor() * 2.0 * a * 15.0 * 300.0 / n as f64;
            assert_relative_eq!(sol.heat_flow_w, q, max_relative = 1e-9);
            assert_relative_eq!(sol.left_heat_flow_w, q, max_relative = 1e-9);
            assert_eq!(sol.path, Some(SolvePath::MechanicsThenHeat));
        }
    }
}
