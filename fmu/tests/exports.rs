//! The built shared library exports every function of both standards (fmpy
//! resolves them all and fails on one missing), and the packer's entry point
//! gives exactly the model description the crate generates. Needs
//! target/release/libhotpress_fmu.so (scripts/test builds it first).

use hotpress_fmu::{model, model_description};
use std::path::PathBuf;

const FMI2: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

const FMI3: &[&str] = &[
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

fn library() -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/release/libhotpress_fmu.so");
    assert!(
        p.is_file(),
        "{} missing: run `cargo build --release --workspace` first (scripts/test does)",
        p.display()
    );
    p
}

#[test]
fn every_fmi2_and_fmi3_function_is_exported() {
    let lib = unsafe { libloading::Library::new(library()).unwrap() };
    let mut missing = Vec::new();
    for name in FMI2.iter().chain(FMI3.iter()) {
        if unsafe { lib.get::<*const ()>(name.as_bytes()) }.is_err() {
            missing.push(*name);
        }
    }
    assert!(missing.is_empty(), "not exported: {missing:?}");
    let distinct: std::collections::BTreeSet<_> = FMI3.iter().collect();
    assert_eq!((distinct.len(), FMI3.len()), (75, 75), "the FMI 3.0 API has 75 functions");
}

#[test]
fn the_packer_entry_point_returns_the_generated_description() {
    let lib = unsafe { libloading::Library::new(library()).unwrap() };
    type Describe = unsafe extern "C" fn(*const std::os::raw::c_char, i32, *mut u8, usize) -> isize;
    let describe: libloading::Symbol<Describe> = unsafe { lib.get(b"hotpress_fmu_model_description").unwrap() };
    for m in model::models() {
        let name = std::ffi::CString::new(m.name).unwrap();
        for fmi in [2, 3] {
            let n = unsafe { describe(name.as_ptr(), fmi, std::ptr::null_mut(), 0) };
            let mut buf = vec![0u8; n as usize];
            assert_eq!(unsafe { describe(name.as_ptr(), fmi, buf.as_mut_ptr(), buf.len()) }, n);
            assert_eq!(String::from_utf8(buf).unwrap(), model_description::generate(m, fmi as u32).0);
        }
        assert_eq!(unsafe { describe(name.as_ptr(), 4, std::ptr::null_mut(), 0) }, -1);
    }
    assert_eq!(unsafe { describe(c"nope".as_ptr(), 2, std::ptr::null_mut(), 0) }, -1);
}

#[test]
fn the_scene_entry_point_describes_a_scene_or_says_why_not() {
    let lib = unsafe { libloading::Library::new(library()).unwrap() };
    type Describe = unsafe extern "C" fn(*const std::os::raw::c_char, i32, *mut u8, usize, *mut u8, usize, *mut usize) -> isize;
    let describe: libloading::Symbol<Describe> = unsafe { lib.get(b"hotpress_fmu_scene_description").unwrap() };
    let scene = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/lattice_2d.toml");
    let path = std::ffi::CString::new(scene.to_str().unwrap()).unwrap();
    let info = hotpress_fmu::bed::info_for_scene_file(&scene).unwrap();
    let (mut err, mut err_len) = (vec![0u8; 256], 0usize);
    for fmi in [2, 3] {
        let n = unsafe {
            describe(
                path.as_ptr(),
                fmi,
                std::ptr::null_mut(),
                0,
                err.as_mut_ptr(),
                err.len(),
                &mut err_len,
            )
        };
        assert!(n > 0);
        let mut buf = vec![0u8; n as usize];
        let m = unsafe {
            describe(
                path.as_ptr(),
                fmi,
                buf.as_mut_ptr(),
                buf.len(),
                err.as_mut_ptr(),
                err.len(),
                &mut err_len,
            )
        };
        assert_eq!(m, n);
        assert_eq!(String::from_utf8(buf).unwrap(), model_description::generate(info, fmi as u32).0);
    }
    let n = unsafe {
        describe(
            c"/nonexistent/scene.toml".as_ptr(),
            2,
            std::ptr::null_mut(),
            0,
            err.as_mut_ptr(),
            err.len(),
            &mut err_len,
        )
    };
    assert_eq!(n, -1);
    assert!(String::from_utf8_lossy(&err[..err_len]).contains("/nonexistent/scene.toml"));
}
