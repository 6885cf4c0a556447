//! The rod FMU through the C API: a stroke runs, states round-trip (exactly
//! in memory; to the rod's Newton tolerance through serialization, which
//! re-solves the warm start), derivatives agree with the library's sensitivity.

mod common;
use hotpress_fmu::fmi2::*;
use hotpress_fmu::model;
use hotpress_fmu::model_description::token;
use hotpress_fmu::rod::*;
use std::ffi::CString;
use std::ptr::{null, null_mut};

fn rod() -> Fmi2Component {
    let g = CString::new(token(model::find("hotpress_rod").unwrap(), 2)).unwrap();
    let cb = Box::leak(Box::new(Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: null_mut(),
    }));
    let c = unsafe { fmi2Instantiate(c"rod".as_ptr(), FMI2_COSIMULATION, g.as_ptr(), null(), cb, 0, 0) };
    assert!(!c.is_null());
    unsafe {
        fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
        fmi2EnterInitializationMode(c);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok);
    }
    c
}

const L0: f64 = 2.0 * 10.0 * hotpress_fmu::chain::DEFAULT_RADIUS_M;

unsafe fn step(c: Fmi2Component, i: usize) -> Vec<f64> {
    let s = i as f64 / 20.0;
    let vrs = [VR_RIGHT_DISPLACEMENT, VR_RIGHT_TEMPERATURE];
    fmi2SetReal(c, vrs.as_ptr(), 2, [0.02 * s * L0, 293.0 + 100.0 * s].as_ptr());
    assert_eq!(fmi2DoStep(c, (i - 1) as f64 * 0.05, 0.05, 1), Fmi2Status::Ok);
    let outs = [VR_STRESS, VR_LEFT_HEAT_FLOW, VR_RIGHT_HEAT_FLOW, VR_PROBES + 4];
    let mut v = [0.0; 4];
    fmi2GetReal(c, outs.as_ptr(), 4, v.as_mut_ptr());
    v.to_vec()
}

#[test]
fn rod_states_round_trip_in_memory_exactly_and_serialized_to_tolerance() {
    unsafe {
        let a = rod();
        for i in 1..=10 {
            step(a, i);
        }
        let mut s: Fmi2FmuState = null_mut();
        assert_eq!(fmi2GetFMUstate(a, &mut s), Fmi2Status::Ok);
        let mut n = 0;
        fmi2SerializedFMUstateSize(a, s, &mut n);
        let mut bytes = vec![0 as Fmi2Byte; n];
        assert_eq!(fmi2SerializeFMUstate(a, s, bytes.as_mut_ptr(), n), Fmi2Status::Ok);
        let rest: Vec<Vec<f64>> = (11..=20).map(|i| step(a, i)).collect();
        assert_eq!(fmi2SetFMUstate(a, s), Fmi2Status::Ok);
        let again: Vec<Vec<f64>> = (11..=20).map(|i| step(a, i)).collect();
        assert_eq!(rest, again, "in-memory state: bit for bit");
        let b = rod();
        let mut s2: Fmi2FmuState = null_mut();
        assert_eq!(fmi2DeSerializeFMUstate(b, bytes.as_ptr(), n, &mut s2), Fmi2Status::Ok);
        assert_eq!(fmi2SetFMUstate(b, s2), Fmi2Status::Ok);
        let restored: Vec<Vec<f64>> = (11..=20).map(|i| step(b, i)).collect();
        for (x, y) in rest.iter().flatten().zip(restored.iter().flatten()) {
            // warm start rebuilt from the reference state: equal to the rod's tolerance 1e-12
            assert!((x - y).abs() <= 1e-10 * x.abs().max(1e-12), "{x} vs {y}");
        }
        fmi2FreeFMUstate(a, &mut s);
        fmi2FreeFMUstate(b, &mut s2);
        fmi2FreeInstance(a);
        fmi2FreeInstance(b);
    }
}

#[test]
fn rod_stress_sensitivity_is_positive_and_matches_a_secant() {
    unsafe {
        let c = rod();
        let mut s10 = 0.0;
        for i in 1..=10 {
            s10 = step(c, i)[0];
        }
        let mut d = 0.0;
        assert_eq!(
            fmi2GetDirectionalDerivative(c, &VR_STRESS, 1, &VR_RIGHT_DISPLACEMENT, 1, &1.0, &mut d),
            Fmi2Status::Ok
        );
        let mut s: Fmi2FmuState = null_mut();
        fmi2GetFMUstate(c, &mut s);
        let h = 1e-5 * L0;
        let x = 0.02 * 0.5 * L0;
        let vrs = [VR_RIGHT_DISPLACEMENT];
        fmi2SetReal(c, vrs.as_ptr(), 1, &(x + h));
        fmi2DoStep(c, 0.5, 0.05, 1);
        let mut sp = 0.0;
        fmi2GetReal(c, &VR_STRESS, 1, &mut sp);
        // a forward secant over 1e-5 L0 against the derivative: agrees to the curvature, 1e-3
        assert!(d > 0.0 && ((sp - s10) / h - d).abs() <= 1e-3 * d, "{d} vs {}", (sp - s10) / h);
        fmi2FreeFMUstate(c, &mut s);
        fmi2FreeInstance(c);
    }
}
