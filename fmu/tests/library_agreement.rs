//! The FMU path equals the library: the chain FMU, driven through the C API,
//! gives `hotpress::chain::solve`'s numbers at the same loads, exactly when
//! it initialises at the load (the same computation) and to 1e-9 relative at
//! the end of a warm-started stroke (both converged to Newton's 1e-10).

mod common;
use common::*;
use hotpress::chain::{solve, ChainSpec};
use hotpress::load_path::PathOptions;
use hotpress::material::Material;
use hotpress_fmu::chain::*;
use hotpress_fmu::fmi2::Fmi2Status;

#[test]
fn fmu_outputs_equal_the_library_for_three_materials() {
    for (mat, strain, tl, tr) in [
        ("ss304", 0.01, 293.0, 293.0),
        ("aluminium", 0.005, 300.0, 450.0),
        ("teflon", 0.02, 350.0, 300.0),
    ] {
        let spec = ChainSpec::new(Material::preset(mat).unwrap(), 10, DEFAULT_RADIUS_M);
        let lib = solve(spec, strain, tl, tr, &PathOptions::default()).unwrap();
        // direct
        let f = Fmu2::new();
        assert_eq!(f.set_string(VR_MATERIAL, mat), Fmi2Status::Ok);
        f.set_real(VR_RIGHT_DISPLACEMENT, strain * L0);
        f.set_real(VR_LEFT_TEMPERATURE, tl);
        f.set_real(VR_RIGHT_TEMPERATURE, tr);
        assert_eq!(f.init(), Fmi2Status::Ok);
        assert_eq!(f.real(VR_STRESS), lib.stress_pa, "{mat}: same computation, same bits");
        assert_eq!(f.real(VR_RIGHT_FORCE), lib.wall_force_n);
        assert_eq!(-f.real(VR_RIGHT_HEAT_FLOW), lib.heat_flow_w);
        // stroke of 40 steps
        let g = Fmu2::new();
        g.set_string(VR_MATERIAL, mat);
        assert_eq!(g.init(), Fmi2Status::Ok);
        for i in 1..=40 {
            let s = i as f64 / 40.0;
            g.set_real(VR_RIGHT_DISPLACEMENT, s * strain * L0);
            g.set_real(VR_LEFT_TEMPERATURE, 293.0 + s * (tl - 293.0));
            g.set_real(VR_RIGHT_TEMPERATURE, 293.0 + s * (tr - 293.0));
            assert_eq!(g.step((i - 1) as f64 * 0.025, 0.025), Fmi2Status::Ok);
        }
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
        assert!(
            rel(g.real(VR_STRESS), lib.stress_pa) < 1e-9,
            "{mat}: {} vs {}",
            g.real(VR_STRESS),
            lib.stress_pa
        );
        if lib.heat_flow_w != 0.0 {
            assert!(rel(-g.real(VR_RIGHT_HEAT_FLOW), lib.heat_flow_w) < 1e-9, "{mat}");
        }
    }
}
