//! The FMI 3 C API: token check, state machine (configuration, initialization,
//! event and step modes), arrays sized by the structural parameter, nValues
//! checks, unsupported functions, Discard with terminateSimulation, state
//! round trips and directional derivatives.

mod common;
use common::*;
use hotpress_fmu::chain::*;
use hotpress_fmu::fmi3::*;
use std::ptr::{null, null_mut};

#[test]
fn token_mismatch_and_other_interface_types_give_null_with_a_message() {
    let (c, log) = Fmu3::with_token(c"{nope}");
    assert!(c.is_null());
    assert!(log
        .lock()
        .unwrap()
        .iter()
        .any(|(s, _, m)| *s == 3 && m.contains("instantiationToken mismatch")));
    let g = guid(3);
    unsafe {
        assert!(fmi3InstantiateModelExchange(c"x".as_ptr(), g.as_ptr(), null(), false, false, null_mut(), None).is_null());
    }
    // the FMI 2 GUID is not an FMI 3 token
    let (c, _) = Fmu3::with_token(&guid(2));
    assert!(c.is_null());
}

#[test]
fn structural_parameter_sizes_the_particle_arrays() {
    let f = Fmu3::new();
    unsafe {
        assert_eq!(fmi3EnterConfigurationMode(f.c), Fmi3Status::Ok);
        let n: u64 = 25;
        assert_eq!(fmi3SetUInt64(f.c, &VR_N, 1, &n, 1), Fmi3Status::Ok);
        // a fixed parameter is not settable in configuration mode
        assert_eq!(f.set_real(VR_RADIUS, 1e-3), Fmi3Status::Error);
        assert_eq!(fmi3ExitConfigurationMode(f.c), Fmi3Status::Ok);
    }
    assert_eq!(f.set_real(VR_RIGHT_DISPLACEMENT, 0.01 * 50.0 * DEFAULT_RADIUS_M), Fmi3Status::Ok);
    assert_eq!(f.init(), Fmi3Status::Ok);
    unsafe {
        let mut x = vec![0.0; 25];
        assert_eq!(
            fmi3GetFloat64(f.c, &VR_POSITIONS, 1, x.as_mut_ptr(), 24),
            Fmi3Status::Error,
            "nValues must match"
        );
        assert!(f.logged("nValues = 24"));
        assert_eq!(fmi3GetFloat64(f.c, &VR_POSITIONS, 1, x.as_mut_ptr(), 25), Fmi3Status::Ok);
        assert!(x.windows(2).all(|w| w[1] > w[0]), "positions left to right");
        let mut fc = vec![0.0; 25];
        assert_eq!(fmi3GetFloat64(f.c, &VR_CONTACT_FORCES, 1, fc.as_mut_ptr(), 25), Fmi3Status::Ok);
        // isothermal chain without body forces: every contact carries the wall force
        let right = f.real(VR_RIGHT_FORCE);
        for v in &fc {
            assert!((v - right).abs() <= 1e-9 * right, "{v} vs {right}");
        }
        // scalars and arrays in one call
        let vrs = [VR_STRESS, VR_TEMPERATURES, VR_TIME];
        let mut all = vec![0.0; 27];
        assert_eq!(fmi3GetFloat64(f.c, vrs.as_ptr(), 3, all.as_mut_ptr(), 27), Fmi3Status::Ok);
        assert_eq!(all[1], 293.0);
        let mut n = 0u64;
        assert_eq!(fmi3GetUInt64(f.c, &VR_N, 1, &mut n, 1), Fmi3Status::Ok);
        assert_eq!(n, 25);
        // arrays are not settable
        assert_eq!(fmi3SetFloat64(f.c, &VR_TEMPERATURES, 1, all.as_ptr(), 1), Fmi3Status::Error);
    }
}

#[test]
fn wrong_state_order_and_bad_arguments_return_error() {
    let f = Fmu3::new();
    unsafe {
        let mut v = 0.0;
        assert_eq!(fmi3GetFloat64(f.c, &VR_STRESS, 1, &mut v, 1), Fmi3Status::Error);
        assert_eq!(f.step(0.0, 0.1).0, Fmi3Status::Error);
        assert_eq!(fmi3ExitInitializationMode(f.c), Fmi3Status::Error);
        assert_eq!(fmi3EnterStepMode(f.c), Fmi3Status::Error);
        assert_eq!(fmi3SetFloat64(f.c, &VR_RIGHT_DISPLACEMENT, 1, &f64::NAN, 1), Fmi3Status::Error);
        assert_eq!(fmi3SetFloat64(f.c, &VR_RIGHT_DISPLACEMENT, 1, &0.0, 2), Fmi3Status::Error);
        assert_eq!(fmi3SetFloat64(f.c, null(), 1, &0.0, 1), Fmi3Status::Error);
        assert_eq!(fmi3SetFloat64(null_mut(), &VR_RIGHT_DISPLACEMENT, 1, &0.0, 1), Fmi3Status::Error);
        assert_eq!(fmi3SetInt8(f.c, &VR_N, 1, &1, 1), Fmi3Status::Error);
        assert_eq!(fmi3SetFloat64(f.c, &VR_TIME, 1, &1.0, 1), Fmi3Status::Error, "time is not settable");
        assert_eq!(fmi3SetFloat64(f.c, &77, 1, &1.0, 1), Fmi3Status::Error);
    }
    assert_eq!(f.init(), Fmi3Status::Ok);
    unsafe {
        let n: u64 = 5;
        assert_eq!(
            fmi3SetUInt64(f.c, &VR_N, 1, &n, 1),
            Fmi3Status::Error,
            "structural parameter after init"
        );
        assert_eq!(fmi3EnterConfigurationMode(f.c), Fmi3Status::Error, "no reconfiguration");
        assert_eq!(fmi3EnterEventMode(f.c), Fmi3Status::Error, "event mode not requested");
        let (mut a, mut b, mut c2, mut last) = (false, false, false, 0.0);
        assert_eq!(
            fmi3DoStep(f.c, 0.0, 0.1, true, null_mut(), &mut b, &mut c2, &mut last),
            Fmi3Status::Error
        );
        assert_eq!(
            fmi3DoStep(f.c, 0.0, -0.1, true, &mut a, &mut b, &mut c2, &mut last),
            Fmi3Status::Error
        );
        assert_eq!(
            fmi3DoStep(f.c, 0.3, 0.1, true, &mut a, &mut b, &mut c2, &mut last),
            Fmi3Status::Error
        );
    }
    assert_eq!(f.step(0.0, 0.1).0, Fmi3Status::Ok);
    assert_eq!(f.real(VR_TIME), 0.1);
}

#[test]
fn unsupported_functions_log_and_return_error() {
    let f = Fmu3::new();
    assert_eq!(f.init(), Fmi3Status::Ok);
    unsafe {
        let mut x = 0.0;
        let mut n = 0usize;
        assert_eq!(fmi3GetContinuousStates(f.c, &mut x, 1), Fmi3Status::Error);
        assert_eq!(fmi3GetNumberOfContinuousStates(f.c, &mut n), Fmi3Status::Error);
        assert_eq!(fmi3SetTime(f.c, 1.0), Fmi3Status::Error);
        assert_eq!(
            fmi3GetAdjointDerivative(f.c, &VR_STRESS, 1, &VR_RIGHT_DISPLACEMENT, 1, &1.0, 1, &mut x, 1),
            Fmi3Status::Error
        );
        assert_eq!(fmi3GetClock(f.c, &VR_STRESS, 1, &mut false), Fmi3Status::Error);
        assert_eq!(fmi3ActivateModelPartition(f.c, 0, 0.0), Fmi3Status::Error);
        assert_eq!(fmi3GetOutputDerivatives(f.c, &VR_STRESS, 1, &1, &mut x, 1), Fmi3Status::Error);
    }
    assert!(f.logged("not supported: model exchange"));
    // dependencies: every output depends on the four inputs
    unsafe {
        let mut n = 0;
        assert_eq!(fmi3GetNumberOfVariableDependencies(f.c, VR_STRESS, &mut n), Fmi3Status::Ok);
        assert_eq!(n, 4);
        let (mut e1, mut ind, mut e2, mut k) = ([0usize; 4], [0u32; 4], [0usize; 4], [0i32; 4]);
        assert_eq!(
            fmi3GetVariableDependencies(
                f.c,
                VR_STRESS,
                e1.as_mut_ptr(),
                ind.as_mut_ptr(),
                e2.as_mut_ptr(),
                k.as_mut_ptr(),
                4
            ),
            Fmi3Status::Ok
        );
        assert_eq!(ind, INPUTS);
    }
}

#[test]
fn event_mode_when_requested() {
    let log: Box<Log> = Box::default();
    let g = guid(3);
    unsafe {
        let c = fmi3InstantiateCoSimulation(
            c"ev".as_ptr(),
            g.as_ptr(),
            null(),
            false,
            false,
            true,
            false,
            null(),
            0,
            null_mut(),
            None,
            None,
        );
        assert!(!c.is_null());
        assert_eq!(fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0), Fmi3Status::Ok);
        assert_eq!(fmi3ExitInitializationMode(c), Fmi3Status::Ok);
        let mut b = [true; 5];
        let mut t = 1.0;
        assert_eq!(
            fmi3UpdateDiscreteStates(c, &mut b[0], &mut b[1], &mut b[2], &mut b[3], &mut b[4], &mut t),
            Fmi3Status::Ok
        );
        assert_eq!(b, [false; 5]);
        let (mut a, mut term, mut e, mut last) = (false, false, false, 0.0);
        assert_eq!(
            fmi3DoStep(c, 0.0, 0.1, true, &mut a, &mut term, &mut e, &mut last),
            Fmi3Status::Error,
            "in event mode"
        );
        assert_eq!(fmi3EnterStepMode(c), Fmi3Status::Ok);
        assert_eq!(fmi3DoStep(c, 0.0, 0.1, true, &mut a, &mut term, &mut e, &mut last), Fmi3Status::Ok);
        assert_eq!(fmi3EnterEventMode(c), Fmi3Status::Ok);
        fmi3FreeInstance(c);
    }
    drop(log);
}

#[test]
fn discard_sets_terminate_and_last_successful_time_and_rolls_back() {
    let f = Fmu3::new();
    assert_eq!(f.init(), Fmi3Status::Ok);
    f.set_real(VR_RIGHT_DISPLACEMENT, 0.01 * L0);
    assert_eq!(f.step(0.0, 0.25).0, Fmi3Status::Ok);
    let mut s: Fmi3FmuState = null_mut();
    unsafe { assert_eq!(fmi3GetFMUState(f.c, &mut s), Fmi3Status::Ok) };
    let stress = f.real(VR_STRESS);
    f.set_real(VR_RIGHT_DISPLACEMENT, 1.5 * L0);
    let (st, term, last) = f.step(0.25, 0.25);
    assert_eq!((st, term, last), (Fmi3Status::Discard, true, 0.25));
    assert_eq!(f.real(VR_STRESS), stress);
    assert_eq!(f.step(0.25, 0.25).0, Fmi3Status::Error, "no step after a discard");
    unsafe {
        assert_eq!(fmi3SetFMUState(f.c, s), Fmi3Status::Ok);
        assert_eq!(fmi3FreeFMUState(f.c, &mut s), Fmi3Status::Ok);
    }
    f.set_real(VR_RIGHT_DISPLACEMENT, 0.012 * L0);
    assert_eq!(f.step(0.25, 0.25), (Fmi3Status::Ok, false, 0.5));
    unsafe { assert_eq!(fmi3Terminate(f.c), Fmi3Status::Ok) };
}

#[test]
fn serialized_state_continues_identically_in_a_fresh_instance() {
    let outs = real_outputs();
    let drive = |f: &Fmu3, from: usize, to: usize| -> Vec<Vec<f64>> {
        (from..to)
            .map(|i| {
                let (d, t) = stroke(i + 1, 20);
                f.set_real(VR_RIGHT_DISPLACEMENT, d);
                f.set_real(VR_RIGHT_TEMPERATURE, t);
                assert_eq!(f.step(i as f64 * 0.1, 0.1).0, Fmi3Status::Ok);
                outs.iter().map(|v| f.real(*v)).collect()
            })
            .collect()
    };
    let a = Fmu3::new();
    assert_eq!(a.init(), Fmi3Status::Ok);
    drive(&a, 0, 10);
    let bytes = unsafe {
        let mut s: Fmi3FmuState = null_mut();
        assert_eq!(fmi3GetFMUState(a.c, &mut s), Fmi3Status::Ok);
        let mut n = 0;
        assert_eq!(fmi3SerializedFMUStateSize(a.c, s, &mut n), Fmi3Status::Ok);
        let mut b = vec![0u8; n];
        assert_eq!(fmi3SerializeFMUState(a.c, s, b.as_mut_ptr(), n), Fmi3Status::Ok);
        assert_eq!(fmi3FreeFMUState(a.c, &mut s), Fmi3Status::Ok);
        b
    };
    let rest_a = drive(&a, 10, 20);
    let b = Fmu3::new();
    unsafe {
        let mut s: Fmi3FmuState = null_mut();
        assert_eq!(fmi3DeserializeFMUState(b.c, bytes.as_ptr(), bytes.len(), &mut s), Fmi3Status::Ok);
        assert_eq!(fmi3SetFMUState(b.c, s), Fmi3Status::Ok);
        assert_eq!(fmi3FreeFMUState(b.c, &mut s), Fmi3Status::Ok);
    }
    assert_eq!(b.real(VR_TIME), 1.0);
    assert_eq!(drive(&b, 10, 20), rest_a);
    // an FMI 2 state is not an FMI 3 state
    let f2 = Fmu2::new();
    unsafe {
        let mut s: hotpress_fmu::fmi2::Fmi2FmuState = null_mut();
        let mut s3: Fmi3FmuState = null_mut();
        hotpress_fmu::fmi2::fmi2GetFMUstate(f2.c, &mut s);
        let mut n = 0;
        hotpress_fmu::fmi2::fmi2SerializedFMUstateSize(f2.c, s, &mut n);
        let mut buf = vec![0i8; n];
        hotpress_fmu::fmi2::fmi2SerializeFMUstate(f2.c, s, buf.as_mut_ptr(), n);
        assert_eq!(
            fmi3DeserializeFMUState(b.c, buf.as_ptr() as *const u8, n, &mut s3),
            Fmi3Status::Error
        );
        hotpress_fmu::fmi2::fmi2FreeFMUstate(f2.c, &mut s);
    }
}

#[test]
fn directional_derivatives_agree_with_fmi2_and_check_their_arguments() {
    let f = Fmu3::new();
    f.set_real(VR_RIGHT_DISPLACEMENT, 0.01 * L0);
    f.set_real(VR_RIGHT_TEMPERATURE, 400.0);
    assert_eq!(f.init(), Fmi3Status::Ok);
    let outs = [VR_STRESS, VR_RIGHT_HEAT_FLOW, VR_LEFT_FORCE];
    let knowns = [VR_RIGHT_DISPLACEMENT, VR_RIGHT_TEMPERATURE];
    let seed = [1.0, 0.0];
    let mut d = [0.0; 3];
    unsafe {
        assert_eq!(
            fmi3GetDirectionalDerivative(f.c, outs.as_ptr(), 3, knowns.as_ptr(), 2, seed.as_ptr(), 2, d.as_mut_ptr(), 3),
            Fmi3Status::Ok
        );
        assert_eq!(
            fmi3GetDirectionalDerivative(f.c, outs.as_ptr(), 3, knowns.as_ptr(), 2, seed.as_ptr(), 1, d.as_mut_ptr(), 3),
            Fmi3Status::Error
        );
    }
    // compression stiffens: d stress / d displacement > 0; the same solver in FMI 2 gives the same number
    assert!(d[0] > 0.0);
    let g = Fmu2::new();
    g.set_real(VR_RIGHT_DISPLACEMENT, 0.01 * L0);
    g.set_real(VR_RIGHT_TEMPERATURE, 400.0);
    assert_eq!(g.init(), hotpress_fmu::fmi2::Fmi2Status::Ok);
    let mut d2 = [0.0; 3];
    unsafe {
        hotpress_fmu::fmi2::fmi2GetDirectionalDerivative(g.c, outs.as_ptr(), 3, knowns.as_ptr(), 2, seed.as_ptr(), d2.as_mut_ptr());
    }
    assert_eq!(d, d2);
}
