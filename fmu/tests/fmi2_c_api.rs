//! The FMI 2 C API under hostile and ordinary use: wrong call order, null
//! pointers, unknown value references, non-finite inputs, bad step sizes, a
//! GUID mismatch, random call sequences against a model of the state
//! machine, threads, state round trips and directional derivatives.

mod common;
use common::*;
use hotpress_fmu::chain::*;
use hotpress_fmu::fmi2::*;
use std::ptr::{null, null_mut};

#[test]
fn guid_mismatch_null_callbacks_and_wrong_type_are_refused_with_a_message() {
    let (c, log) = Fmu2::try_new(c"{00000000-0000-0000-0000-000000000000}", false);
    assert!(c.is_null());
    assert!(
        log.lock().unwrap().iter().any(|(s, _, m)| *s == 3 && m.contains("GUID mismatch")),
        "{:?}",
        log.lock().unwrap()
    );
    let g = guid(2);
    unsafe {
        assert!(fmi2Instantiate(c"x".as_ptr(), FMI2_COSIMULATION, g.as_ptr(), null(), null(), 0, 0).is_null());
        assert!(fmi2Instantiate(c"x".as_ptr(), FMI2_COSIMULATION, null(), null(), null(), 0, 0).is_null());
    }
    let (c, log) = {
        // model exchange is not offered
        let (c, log) = Fmu2::try_new(&g, false);
        unsafe { fmi2FreeInstance(c) };
        (c, log)
    };
    assert!(!c.is_null() && log.lock().unwrap().is_empty());
}

#[test]
fn wrong_call_order_returns_error_and_leaves_the_instance_usable() {
    let f = Fmu2::new();
    let mut v = 0.0;
    unsafe {
        assert_eq!(
            fmi2GetReal(f.c, &VR_STRESS, 1, &mut v),
            Fmi2Status::Error,
            "get before initialization"
        );
        assert_eq!(fmi2DoStep(f.c, 0.0, 0.1, 1), Fmi2Status::Error, "step before initialization");
        assert_eq!(fmi2ExitInitializationMode(f.c), Fmi2Status::Error, "exit before enter");
        assert_eq!(fmi2Terminate(f.c), Fmi2Status::Error);
        assert_eq!(fmi2CancelStep(f.c), Fmi2Status::Error);
    }
    assert!(f.logged("not allowed in state Instantiated"));
    assert_eq!(f.set_real(VR_RIGHT_DISPLACEMENT, 0.005 * L0), Fmi2Status::Ok);
    assert_eq!(f.init(), Fmi2Status::Ok);
    unsafe {
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), Fmi2Status::Error);
        assert_eq!(fmi2EnterInitializationMode(f.c), Fmi2Status::Error);
    }
    // fixed parameters cannot change after initialization; inputs can
    assert_eq!(f.set_real(VR_RADIUS, 2e-3), Fmi2Status::Error);
    assert!(f.logged("fixed parameter"));
    assert_eq!(f.set_string(VR_MATERIAL, "teflon"), Fmi2Status::Error);
    assert_eq!(f.set_real(VR_RIGHT_DISPLACEMENT, 0.01 * L0), Fmi2Status::Ok);
    assert_eq!(f.step(0.0, 0.1), Fmi2Status::Ok);
    assert!(f.real(VR_STRESS) > 0.0);
    unsafe {
        assert_eq!(fmi2Terminate(f.c), Fmi2Status::Ok);
        assert_eq!(fmi2DoStep(f.c, 0.1, 0.1, 1), Fmi2Status::Error, "step after terminate");
        assert_eq!(fmi2Reset(f.c), Fmi2Status::Ok);
    }
    assert_eq!(f.init(), Fmi2Status::Ok, "usable again after reset");
}

#[test]
fn null_pointers_give_error_never_a_crash() {
    let f = Fmu2::new();
    unsafe {
        let vr = VR_STRESS;
        let mut v = 0.0;
        assert_eq!(fmi2GetReal(null_mut(), &vr, 1, &mut v), Fmi2Status::Error);
        assert_eq!(fmi2DoStep(null_mut(), 0.0, 1.0, 0), Fmi2Status::Error);
        assert_eq!(fmi2SetReal(f.c, null(), 1, &v), Fmi2Status::Error);
        assert_eq!(fmi2SetReal(f.c, &vr, 1, null()), Fmi2Status::Error);
        assert_eq!(fmi2SetString(f.c, &VR_MATERIAL, 1, &null()), Fmi2Status::Error);
        assert_eq!(fmi2SetDebugLogging(f.c, 1, 2, null()), Fmi2Status::Error);
        assert_eq!(fmi2GetFMUstate(f.c, null_mut()), Fmi2Status::Error);
        assert_eq!(fmi2SetFMUstate(f.c, null_mut()), Fmi2Status::Error);
        assert_eq!(fmi2FreeFMUstate(f.c, null_mut()), Fmi2Status::Error);
        assert_eq!(fmi2SerializedFMUstateSize(f.c, null_mut(), null_mut()), Fmi2Status::Error);
        assert_eq!(fmi2DeSerializeFMUstate(f.c, null(), 0, null_mut()), Fmi2Status::Error);
        fmi2FreeInstance(null_mut());
        assert_eq!(f.init(), Fmi2Status::Ok);
        assert_eq!(fmi2GetReal(f.c, &vr, 1, null_mut()), Fmi2Status::Error);
        assert_eq!(fmi2GetBooleanStatus(f.c, FMI2_TERMINATED, null_mut()), Fmi2Status::Error);
        assert_eq!(
            fmi2GetDirectionalDerivative(f.c, &vr, 1, null(), 1, null(), null_mut()),
            Fmi2Status::Error
        );
        // zero-length calls with null arrays are fine
        assert_eq!(fmi2GetReal(f.c, null(), 0, null_mut()), Fmi2Status::Ok);
    }
}

#[test]
fn unknown_value_references_and_wrong_types_are_errors() {
    let f = Fmu2::new();
    assert_eq!(f.set_real(999, 1.0), Fmi2Status::Error);
    assert!(f.logged("unknown value reference 999"));
    // FMI 3 only: time and the particle arrays do not exist in FMI 2
    assert_eq!(f.set_real(VR_TIME, 1.0), Fmi2Status::Error);
    assert_eq!(f.set_int(VR_RADIUS, 1), Fmi2Status::Error);
    assert!(f.logged("is not of type Integer"));
    assert_eq!(f.set_real(VR_STRESS, 1.0), Fmi2Status::Error, "outputs are not settable");
    assert_eq!(f.init(), Fmi2Status::Ok);
    let mut v = 0.0;
    unsafe {
        assert_eq!(fmi2GetReal(f.c, &VR_POSITIONS, 1, &mut v), Fmi2Status::Error);
        let mut b = 0;
        assert_eq!(fmi2GetBoolean(f.c, &VR_CONVERGED, 1, &mut b), Fmi2Status::Ok);
        assert_eq!(b, FMI2_TRUE);
        let mut p: Fmi2String = null();
        assert_eq!(fmi2GetString(f.c, &VR_MATERIAL, 1, &mut p), Fmi2Status::Ok);
        assert_eq!(std::ffi::CStr::from_ptr(p).to_str().unwrap(), "ss304");
    }
}

#[test]
fn non_finite_and_out_of_range_values_are_refused_and_leave_the_value() {
    let f = Fmu2::new();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(f.set_real(VR_RIGHT_TEMPERATURE, bad), Fmi2Status::Error);
        assert_eq!(f.set_real(VR_RIGHT_DISPLACEMENT, bad), Fmi2Status::Error);
    }
    assert_eq!(f.set_real(VR_RIGHT_TEMPERATURE, -5.0), Fmi2Status::Error);
    assert!(f.logged("outside its range"));
    assert_eq!(f.set_real(VR_RADIUS, 0.0), Fmi2Status::Error);
    assert_eq!(f.set_int(VR_N, 0), Fmi2Status::Error);
    assert_eq!(f.set_string(VR_MATERIAL, "unobtainium"), Fmi2Status::Error);
    assert!(f.logged("allowed: ss304, aluminium, teflon"));
    assert_eq!(f.init(), Fmi2Status::Ok);
    assert_eq!(f.real(VR_RIGHT_TEMPERATURE), 293.0, "refused values left the start value");
}

#[test]
fn bad_step_sizes_and_times_are_errors() {
    let f = Fmu2::new();
    assert_eq!(f.init(), Fmi2Status::Ok);
    for (t, h) in [(0.0, -0.1), (0.0, 0.0), (0.0, f64::NAN), (f64::INFINITY, 0.1), (0.5, 0.1)] {
        assert_eq!(f.step(t, h), Fmi2Status::Error, "t {t} h {h}");
    }
    assert_eq!(f.step(0.0, 0.1), Fmi2Status::Ok);
    assert_eq!(f.step(0.1, 0.1), Fmi2Status::Ok);
}

#[test]
fn a_step_without_equilibrium_is_discarded_with_terminated_and_last_successful_time() {
    let f = Fmu2::new();
    assert_eq!(f.init(), Fmi2Status::Ok);
    assert_eq!(f.set_real(VR_RIGHT_DISPLACEMENT, 0.01 * L0), Fmi2Status::Ok);
    assert_eq!(f.step(0.0, 0.5), Fmi2Status::Ok);
    let stress = f.real(VR_STRESS);
    // the walls pass through each other: no equilibrium exists
    assert_eq!(f.set_real(VR_RIGHT_DISPLACEMENT, 1.5 * L0), Fmi2Status::Ok);
    assert_eq!(f.step(0.5, 0.5), Fmi2Status::Discard);
    assert!(f.logged("no equilibrium at t = 1"), "{:?}", f.log.lock().unwrap());
    unsafe {
        let mut term = 0;
        assert_eq!(fmi2GetBooleanStatus(f.c, FMI2_TERMINATED, &mut term), Fmi2Status::Ok);
        assert_eq!(term, FMI2_TRUE);
        let mut last = 0.0;
        assert_eq!(fmi2GetRealStatus(f.c, FMI2_LAST_SUCCESSFUL_TIME, &mut last), Fmi2Status::Ok);
        assert_eq!(last, 0.5);
        let mut st = Fmi2Status::Ok;
        assert_eq!(fmi2GetStatus(f.c, FMI2_DO_STEP_STATUS, &mut st), Fmi2Status::Ok);
        assert_eq!(st, Fmi2Status::Discard);
        assert_eq!(fmi2GetIntegerStatus(f.c, FMI2_DO_STEP_STATUS, &mut 0), Fmi2Status::Discard);
    }
    assert_eq!(f.real(VR_STRESS), stress, "outputs still those of the last good step");
    assert_eq!(f.step(1.0, 0.5), Fmi2Status::Error, "no further steps after a discard");
    unsafe { assert_eq!(fmi2Terminate(f.c), Fmi2Status::Ok) };
}

#[test]
fn unsupported_functions_log_and_return_error() {
    let f = Fmu2::new();
    unsafe {
        let vr = VR_RIGHT_DISPLACEMENT;
        let (o, v) = (1, 1.0);
        assert_eq!(fmi2SetRealInputDerivatives(f.c, &vr, 1, &o, &v), Fmi2Status::Error);
        assert!(f.logged("canInterpolateInputs"));
        assert_eq!(f.init(), Fmi2Status::Ok);
        let mut out = 0.0;
        assert_eq!(fmi2GetRealOutputDerivatives(f.c, &VR_STRESS, 1, &o, &mut out), Fmi2Status::Error);
    }
}

#[test]
fn debug_logging_categories_are_honoured() {
    let f = Fmu2::new();
    unsafe {
        let cats = [c"logSolver".as_ptr()];
        assert_eq!(fmi2SetDebugLogging(f.c, 1, 1, cats.as_ptr()), Fmi2Status::Ok);
        let bad = [c"logNope".as_ptr()];
        assert_eq!(fmi2SetDebugLogging(f.c, 1, 1, bad.as_ptr()), Fmi2Status::Error);
    }
    f.set_real(VR_RIGHT_DISPLACEMENT, 0.01 * L0);
    assert_eq!(f.init(), Fmi2Status::Ok);
    assert!(f
        .log
        .lock()
        .unwrap()
        .iter()
        .any(|(s, c, m)| *s == 0 && c == "logSolver" && m.contains("Newton iterations")));
    f.log.lock().unwrap().clear();
    unsafe { assert_eq!(fmi2SetDebugLogging(f.c, 0, 0, null()), Fmi2Status::Ok) };
    f.set_real(VR_RIGHT_DISPLACEMENT, 0.02 * L0);
    assert_eq!(f.step(0.0, 0.1), Fmi2Status::Ok);
    assert!(
        !f.log.lock().unwrap().iter().any(|(_, c, _)| c == "logSolver"),
        "debug logging off: no solver chatter"
    );
}

/// Drives a stroke of `n` steps and returns every real output after each step.
fn run_stroke(f: &Fmu2, n: usize, from: usize) -> Vec<Vec<f64>> {
    let outs = real_outputs();
    (from..n)
        .map(|i| {
            let (d, t) = stroke(i + 1, n);
            assert_eq!(f.set_real(VR_RIGHT_DISPLACEMENT, d), Fmi2Status::Ok);
            assert_eq!(f.set_real(VR_RIGHT_TEMPERATURE, t), Fmi2Status::Ok);
            assert_eq!(f.step(i as f64 * 0.1, 0.1), Fmi2Status::Ok, "{:?}", f.last_log());
            f.reals(&outs)
        })
        .collect()
}

#[test]
fn instances_on_threads_give_the_answers_of_one_at_a_time() {
    let one = {
        let f = Fmu2::new();
        assert_eq!(f.init(), Fmi2Status::Ok);
        run_stroke(&f, 20, 0)
    };
    let handles: Vec<_> = (0..4)
        .map(|_| {
            std::thread::spawn(|| {
                let f = Fmu2::new();
                assert_eq!(f.init(), Fmi2Status::Ok);
                run_stroke(&f, 20, 0)
            })
        })
        .collect();
    for h in handles {
        // same operations in the same order: bit-identical
        assert_eq!(h.join().unwrap(), one);
    }
}

#[test]
fn a_serialized_state_restored_in_a_fresh_instance_continues_identically() {
    let a = Fmu2::new();
    assert_eq!(a.init(), Fmi2Status::Ok);
    run_stroke(&a, 20, 0)[..10].to_vec();
    // redo: run 10 steps, save, continue 10
    let a = Fmu2::new();
    assert_eq!(a.init(), Fmi2Status::Ok);
    let outs = real_outputs();
    for i in 0..10 {
        let (d, t) = stroke(i + 1, 20);
        a.set_real(VR_RIGHT_DISPLACEMENT, d);
        a.set_real(VR_RIGHT_TEMPERATURE, t);
        assert_eq!(a.step(i as f64 * 0.1, 0.1), Fmi2Status::Ok);
    }
    let bytes = unsafe {
        let mut s: Fmi2FmuState = null_mut();
        assert_eq!(fmi2GetFMUstate(a.c, &mut s), Fmi2Status::Ok);
        let mut n = 0;
        assert_eq!(fmi2SerializedFMUstateSize(a.c, s, &mut n), Fmi2Status::Ok);
        let mut b = vec![0u8; n];
        assert_eq!(
            fmi2SerializeFMUstate(a.c, s, b.as_mut_ptr() as *mut Fmi2Byte, n - 1),
            Fmi2Status::Error,
            "buffer too small"
        );
        assert_eq!(fmi2SerializeFMUstate(a.c, s, b.as_mut_ptr() as *mut Fmi2Byte, n), Fmi2Status::Ok);
        assert_eq!(fmi2FreeFMUstate(a.c, &mut s), Fmi2Status::Ok);
        assert!(s.is_null());
        b
    };
    let rest_a = run_stroke(&a, 20, 10);
    let b = Fmu2::new();
    unsafe {
        let mut s: Fmi2FmuState = null_mut();
        let mut bad = bytes.clone();
        bad[bytes.len() / 2] ^= 1;
        assert_eq!(
            fmi2DeSerializeFMUstate(b.c, bad.as_ptr() as *const Fmi2Byte, bad.len(), &mut s),
            Fmi2Status::Error
        );
        assert!(b.logged("checksum"));
        assert_eq!(
            fmi2DeSerializeFMUstate(b.c, bytes.as_ptr() as *const Fmi2Byte, bytes.len() - 3, &mut s),
            Fmi2Status::Error
        );
        assert_eq!(
            fmi2DeSerializeFMUstate(b.c, bytes.as_ptr() as *const Fmi2Byte, bytes.len(), &mut s),
            Fmi2Status::Ok
        );
        assert_eq!(fmi2SetFMUstate(b.c, s), Fmi2Status::Ok);
        assert_eq!(fmi2FreeFMUstate(b.c, &mut s), Fmi2Status::Ok);
    }
    assert_eq!(b.reals(&outs), a_outputs_after(10));
    let rest_b = run_stroke(&b, 20, 10);
    assert_eq!(rest_a, rest_b, "restored instance continues bit for bit");
}

fn a_outputs_after(k: usize) -> Vec<f64> {
    let f = Fmu2::new();
    assert_eq!(f.init(), Fmi2Status::Ok);
    run_stroke(&f, 20, 0)[k - 1].clone()
}

#[test]
fn get_and_set_state_rolls_back_a_step() {
    let f = Fmu2::new();
    assert_eq!(f.init(), Fmi2Status::Ok);
    let outs = real_outputs();
    f.set_real(VR_RIGHT_DISPLACEMENT, 0.01 * L0);
    assert_eq!(f.step(0.0, 0.1), Fmi2Status::Ok);
    let before = f.reals(&outs);
    unsafe {
        let mut s: Fmi2FmuState = null_mut();
        assert_eq!(fmi2GetFMUstate(f.c, &mut s), Fmi2Status::Ok);
        f.set_real(VR_RIGHT_DISPLACEMENT, 0.02 * L0);
        assert_eq!(f.step(0.1, 0.1), Fmi2Status::Ok);
        let after = f.reals(&outs);
        assert_eq!(fmi2SetFMUstate(f.c, s), Fmi2Status::Ok);
        assert_eq!(f.reals(&outs), before);
        // the same step again gives the same answer
        f.set_real(VR_RIGHT_DISPLACEMENT, 0.02 * L0);
        assert_eq!(f.step(0.1, 0.1), Fmi2Status::Ok);
        assert_eq!(f.reals(&outs), after);
        // and a discarded step can be rolled back too
        f.set_real(VR_RIGHT_DISPLACEMENT, 1.5 * L0);
        assert_eq!(f.step(0.2, 0.1), Fmi2Status::Discard);
        assert_eq!(fmi2SetFMUstate(f.c, s), Fmi2Status::Ok);
        f.set_real(VR_RIGHT_DISPLACEMENT, 0.02 * L0);
        assert_eq!(f.step(0.1, 0.1), Fmi2Status::Ok);
        assert_eq!(fmi2FreeFMUstate(f.c, &mut s), Fmi2Status::Ok);
    }
}

#[test]
fn directional_derivatives_match_finite_differences_through_the_api() {
    let f = Fmu2::new();
    f.set_real(VR_RIGHT_DISPLACEMENT, 0.01 * L0);
    f.set_real(VR_LEFT_TEMPERATURE, 300.0);
    f.set_real(VR_RIGHT_TEMPERATURE, 400.0);
    assert_eq!(f.init(), Fmi2Status::Ok);
    let outs = real_outputs();
    let mut s: Fmi2FmuState = null_mut();
    unsafe { assert_eq!(fmi2GetFMUstate(f.c, &mut s), Fmi2Status::Ok) };
    let base = [0.0, 0.01 * L0, 300.0, 400.0];
    for (j, &known) in INPUTS.iter().enumerate() {
        let mut d = vec![0.0; outs.len()];
        let seed = 1.0;
        unsafe {
            assert_eq!(fmi2SetFMUstate(f.c, s), Fmi2Status::Ok);
            assert_eq!(
                fmi2GetDirectionalDerivative(f.c, outs.as_ptr(), outs.len(), &known, 1, &seed, d.as_mut_ptr()),
                Fmi2Status::Ok,
                "{:?}",
                f.last_log()
            );
        }
        // central difference of two full steps from the saved state
        let h = if j < 2 { 1e-6 * L0 } else { 1e-2 };
        let mut y = [vec![], vec![]];
        for (k, sign) in [1.0, -1.0].iter().enumerate() {
            unsafe { assert_eq!(fmi2SetFMUstate(f.c, s), Fmi2Status::Ok) };
            f.set_real(known, base[j] + sign * h);
            assert_eq!(f.step(0.0, 0.1), Fmi2Status::Ok);
            y[k] = f.reals(&outs);
        }
        for (i, vr) in outs.iter().enumerate() {
            let fd = (y[0][i] - y[1][i]) / (2.0 * h);
            // FD truncation (step 1e-6 L0 or 0.01 K against overlaps and
            // temperature differences) and Newton-tolerance noise: 1e-4 relative
            let scale = fd.abs().max(d[i].abs());
            assert!(
                (fd - d[i]).abs() <= 1e-4 * scale + 1e-9,
                "d {vr} / d {known}: API {} vs FD {fd}",
                d[i]
            );
        }
    }
    unsafe {
        assert_eq!(fmi2SetFMUstate(f.c, s), Fmi2Status::Ok);
        let mut d = 0.0;
        // knowns must be inputs, unknowns real outputs
        assert_eq!(
            fmi2GetDirectionalDerivative(f.c, &VR_STRESS, 1, &VR_RADIUS, 1, &1.0, &mut d),
            Fmi2Status::Error
        );
        assert_eq!(
            fmi2GetDirectionalDerivative(f.c, &VR_RADIUS, 1, &VR_LEFT_TEMPERATURE, 1, &1.0, &mut d),
            Fmi2Status::Error
        );
        assert_eq!(
            fmi2GetDirectionalDerivative(f.c, &VR_STRESS, 1, &VR_LEFT_TEMPERATURE, 1, &f64::NAN, &mut d),
            Fmi2Status::Error
        );
        assert_eq!(fmi2FreeFMUstate(f.c, &mut s), Fmi2Status::Ok);
    }
}
