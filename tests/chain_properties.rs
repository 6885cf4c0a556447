//! Balances, symmetry, path independence and the touching state of the chain.

use approx::assert_relative_eq;
use hotpress::chain::{self, Chain, ChainLoad, ChainSolution, ChainSpec};
use hotpress::laws::ExpansionLaw;
use hotpress::load_path::{PathOptions, SolvePath};
use hotpress::Material;

fn spec(m: Material, n: usize) -> ChainSpec {
    ChainSpec::new(m, n, 3.175e-3)
}

/// Every particle in force and heat balance, and the walls agree. The solver
/// converges to a scaled residual of 1e-10, so 1e-9 relative is the right check.
fn assert_balanced(sol: &ChainSolution) {
    let f = sol.wall_force_n.abs().max(1e-300);
    let q = sol.heat_flow_w.abs().max(1e-300);
    for w in sol.contacts.windows(2) {
        assert!(
            (w[0].force_n - w[1].force_n).abs() <= 1e-9 * f,
            "force balance: {} vs {}",
            w[0].force_n,
            w[1].force_n
        );
        assert!(
            (w[0].heat_flow_w - w[1].heat_flow_w).abs() <= 1e-9 * q,
            "heat balance: {} vs {}",
            w[0].heat_flow_w,
            w[1].heat_flow_w
        );
    }
    assert!((sol.left_force_n - sol.right_force_n).abs() <= 1e-9 * f);
    // heat in at one wall = heat out at the other
    assert!((sol.left_heat_flow_w + sol.right_heat_flow_w).abs() <= 1e-9 * q);
    assert!(sol.particles.iter().all(|p| p.x_m.is_finite() && p.temperature_k.is_finite()));
}

#[test]
fn coupled_chains_balance_for_every_material() {
    for m in [Material::ss304(), Material::aluminium(), Material::teflon()] {
        for (eps, tr) in [(0.02, 593.0f64), (0.005, 1493.0), (0.1, 393.0)] {
            let tr = if m.name == "teflon" { tr.min(393.0) } else { tr };
            let sol = chain::solve(spec(m.clone(), 25), eps, 293.0, tr, &PathOptions::default()).unwrap();
            assert_eq!(sol.path, Some(SolvePath::Coupled));
            assert!(sol.converged && sol.force_residual <= 1e-10 && sol.heat_residual <= 1e-10);
            assert_balanced(&sol);
        }
    }
}

#[test]
fn wall_resistance_in_series_matches_the_closed_form_for_any_h() {
    // alpha = 0: uniform overlaps; Q = dT / (2 R_wall + (N-1)/(2 a k)), R_wall = 1/(4 a k) + 1/(h pi a^2)
    let (n, r, eps, k) = (12usize, 3.175e-3, 0.03, 15.0);
    let a = r * f64::sqrt(eps);
    for h in [1.0, 1e3, 1e5, 1e7, 1e12] {
        let mut s = spec(Material::ss304(), n);
        s.expansion = ExpansionLaw::None;
        s.h_wall_left = h;
        s.h_wall_right = h;
        let sol = chain::solve(s, eps, 293.0, 693.0, &PathOptions::default()).unwrap();
        let rw = 1.0 / (4.0 * a * k) + 1.0 / (h * std::f64::consts::PI * a * a);
        let q = 400.0 / (2.0 * rw + (n - 1) as f64 / (2.0 * a * k));
        assert_relative_eq!(sol.heat_flow_w, q, max_relative = 1e-9);
        assert_balanced(&sol);
    }
}

#[test]
fn insulated_walls_carry_no_heat() {
    let mut s = spec(Material::ss304(), 8);
    s.h_wall_left = 0.0;
    s.h_wall_right = 0.0;
    let sol = chain::solve(s, 0.02, 293.0, 893.0, &PathOptions::default()).unwrap();
    assert_eq!(sol.heat_flow_w, 0.0);
    assert_eq!(sol.path, Some(SolvePath::MechanicsOnly));
    assert!(sol.contacts.iter().all(|c| c.heat_flow_w == 0.0));
}

#[test]
fn mirror_symmetry_swapping_walls_and_temperatures() {
    let s = spec(Material::aluminium(), 15);
    let l0 = s.length_ref();
    let mut a = Chain::new(s.clone()).unwrap();
    a.solve(
        ChainLoad {
            left_displacement_m: 0.0,
            right_displacement_m: 0.03 * l0,
            t_left_k: 293.0,
            t_right_k: 700.0,
        },
        &PathOptions::default(),
    )
    .unwrap();
    let mut b = Chain::new(s).unwrap();
    b.solve(
        ChainLoad {
            left_displacement_m: 0.03 * l0,
            right_displacement_m: 0.0,
            t_left_k: 700.0,
            t_right_k: 293.0,
        },
        &PathOptions::default(),
    )
    .unwrap();
    let (sa, sb) = (a.solution(), b.solution());
    assert_relative_eq!(sa.stress_pa, sb.stress_pa, max_relative = 1e-9);
    assert_relative_eq!(sa.heat_flow_w, -sb.heat_flow_w, max_relative = 1e-9);
    let n = sa.particles.len();
    let l = l0 * (1.0 - 0.03);
    for i in 0..n {
        let (p, q) = (&sa.particles[i], &sb.particles[n - 1 - i]);
        assert_relative_eq!(p.temperature_k, q.temperature_k, max_relative = 1e-9);
        // positions mirror about the centre of the compacted box [0, L] vs [0.03 L0, L0]
        assert_relative_eq!(p.x_m, l0 - q.x_m, max_relative = 1e-9);
        let _ = l;
    }
}

#[test]
fn random_load_paths_end_where_a_direct_solve_ends() {
    let mut seed = 7u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for trial in 0..4 {
        let s = spec(Material::ss304(), 30);
        let l0 = s.length_ref();
        let mut c = Chain::new(s.clone()).unwrap();
        let mut last = ChainLoad::reference(&s);
        for _ in 0..6 {
            last = ChainLoad {
                left_displacement_m: 0.02 * rnd() * l0,
                right_displacement_m: 0.08 * rnd() * l0,
                t_left_k: 293.0 + 600.0 * rnd(),
                t_right_k: 293.0 + 600.0 * rnd(),
            };
            c.solve(last, &PathOptions::default())
                .unwrap_or_else(|e| panic!("trial {trial}: {e}"));
            assert_balanced(&c.solution());
        }
        let mut d = Chain::new(s).unwrap();
        d.solve(
            last,
            &PathOptions {
                steps: 3,
                ..PathOptions::default()
            },
        )
        .unwrap();
        let (a, b) = (c.solution(), d.solution());
        // the equilibrium of a frictionless elastic chain is unique: path independent
        assert_relative_eq!(a.stress_pa, b.stress_pa, max_relative = 1e-9);
        assert_relative_eq!(a.heat_flow_w, b.heat_flow_w, max_relative = 1e-8);
        for (p, q) in a.particles.iter().zip(&b.particles) {
            assert!((p.x_m - q.x_m).abs() <= 1e-12 * l0, "{} vs {}", p.x_m, q.x_m);
        }
    }
}

#[test]
fn touching_state_has_zero_force_and_heat_and_no_nan() {
    let sol = chain::solve(spec(Material::ss304(), 10), 0.0, 293.0, 293.0, &PathOptions::default()).unwrap();
    assert_eq!(sol.stress_pa, 0.0);
    assert_eq!(sol.heat_flow_w, 0.0);
    assert!(sol.converged);
    for (i, p) in sol.particles.iter().enumerate() {
        assert_eq!(p.x_m, (2 * i + 1) as f64 * 3.175e-3);
    }
}

#[test]
fn walls_pulled_apart_carry_nothing() {
    let sol = chain::solve(spec(Material::ss304(), 10), -0.01, 293.0, 593.0, &PathOptions::default()).unwrap();
    assert_eq!(sol.wall_force_n, 0.0);
    assert_eq!(sol.heat_flow_w, 0.0);
    assert!(sol.particles.iter().all(|p| p.x_m.is_finite() && p.temperature_k.is_finite()));
}

#[test]
fn long_chains_reach_the_same_relative_accuracy_as_short_ones() {
    for n in [10usize, 200_000] {
        let sol = chain::solve(spec(Material::ss304(), n), 0.02, 293.0, 593.0, &PathOptions::default()).unwrap();
        assert!(
            sol.force_residual <= 1e-10 && sol.heat_residual <= 1e-10,
            "N = {n}: {} {}",
            sol.force_residual,
            sol.heat_residual
        );
        assert_balanced(&sol);
    }
}

#[test]
fn volumetric_and_linear_expansion_differ_at_second_order() {
    let lin = chain::solve(spec(Material::teflon(), 10), 0.02, 293.0, 393.0, &PathOptions::default()).unwrap();
    let mut s = spec(Material::teflon(), 10);
    s.expansion = ExpansionLaw::Volumetric;
    let vol = chain::solve(s, 0.02, 293.0, 393.0, &PathOptions::default()).unwrap();
    // alpha dT = 0.025: the radius laws differ by ~ alpha^2 dT^2 R ~ 6e-4 R against overlaps ~ 0.04 R
    let rel = (lin.stress_pa - vol.stress_pa).abs() / lin.stress_pa;
    assert!(rel > 1e-4 && rel < 0.2, "relative difference {rel}");
    assert!(vol.stress_pa < lin.stress_pa, "the volumetric law expands less");
}

#[test]
fn the_same_inputs_give_bit_identical_results() {
    let run = || {
        chain::solve(
            spec(Material::teflon(), 50),
            0.03,
            293.0,
            450.0,
            &PathOptions {
                steps: 3,
                ..PathOptions::default()
            },
        )
        .unwrap()
    };
    let (a, b) = (run(), run());
    assert_eq!(serde_json::to_string(&a).unwrap(), serde_json::to_string(&b).unwrap());
}
