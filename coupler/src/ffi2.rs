//! The raw FMI 2.0 C interface (fmi2TypesPlatform.h, fmi2FunctionTypes.h),
//! resolved from a loaded FMU binary. Everything here is `unsafe` to call;
//! the safe layer is `instance.rs`.

#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

use std::ffi::{c_char, c_int, c_uint, c_void};

use libloading::Library;

use crate::error::Error;

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2String = *const c_char;
pub type fmi2Byte = c_char;
pub type fmi2Status = c_int;
pub type fmi2Type = c_int;
pub type fmi2StatusKind = c_int;

pub const fmi2CoSimulation: fmi2Type = 1;
pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
pub const fmi2Terminated: fmi2StatusKind = 3;

/// The C logger is variadic (`const char* message, ...`, a printf format):
/// the importer's is a C trampoline (see `logger::hotpress_coupler_fmi2_logger`).
pub type fmi2CallbackLogger = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
pub type fmi2CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
pub type fmi2CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
pub type fmi2StepFinished = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status);

#[repr(C)]
pub struct fmi2CallbackFunctions {
    pub logger: Option<fmi2CallbackLogger>,
    pub allocateMemory: Option<fmi2CallbackAllocateMemory>,
    pub freeMemory: Option<fmi2CallbackFreeMemory>,
    pub stepFinished: Option<fmi2StepFinished>,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

pub type fmi2GetTypesPlatformTYPE = unsafe extern "C" fn() -> *const c_char;
pub type fmi2GetVersionTYPE = unsafe extern "C" fn() -> *const c_char;
pub type fmi2SetDebugLoggingTYPE = unsafe extern "C" fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
pub type fmi2InstantiateTYPE = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
pub type fmi2FreeInstanceTYPE = unsafe extern "C" fn(fmi2Component);
pub type fmi2SetupExperimentTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> fmi2Status;
pub type fmi2EnterInitializationModeTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
pub type fmi2ExitInitializationModeTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
pub type fmi2TerminateTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
pub type fmi2ResetTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
pub type fmi2GetRealTYPE = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Real) -> fmi2Status;
pub type fmi2GetIntegerTYPE = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Integer) -> fmi2Status;
pub type fmi2GetBooleanTYPE = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Boolean) -> fmi2Status;
pub type fmi2GetStringTYPE = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2String) -> fmi2Status;
pub type fmi2SetRealTYPE = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Real) -> fmi2Status;
pub type fmi2SetIntegerTYPE = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer) -> fmi2Status;
pub type fmi2SetBooleanTYPE = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Boolean) -> fmi2Status;
pub type fmi2SetStringTYPE = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2String) -> fmi2Status;
pub type fmi2GetFMUstateTYPE = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
pub type fmi2SetFMUstateTYPE = unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
pub type fmi2FreeFMUstateTYPE = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
pub type fmi2SerializedFMUstateSizeTYPE = unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
pub type fmi2SerializeFMUstateTYPE = unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
pub type fmi2DeSerializeFMUstateTYPE = unsafe extern "C" fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
pub type fmi2GetDirectionalDerivativeTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2ValueReference,
    usize,
    *const fmi2Real,
    *mut fmi2Real,
) -> fmi2Status;
pub type fmi2DoStepTYPE = unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
pub type fmi2CancelStepTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
pub type fmi2GetRealStatusTYPE = unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Real) -> fmi2Status;
pub type fmi2GetBooleanStatusTYPE = unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;

/// The function table of one FMI 2.0 co-simulation binary. Required
/// functions are plain pointers (loading fails without them); the optional
/// ones (state, derivatives, status queries) are `Option`s, since many FMUs
/// ship stubs or omit them and say so in their capability flags.
#[derive(Clone, Copy)]
pub struct Fmi2Api {
    pub fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE,
    pub fmi2GetVersion: fmi2GetVersionTYPE,
    pub fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE,
    pub fmi2Instantiate: fmi2InstantiateTYPE,
    pub fmi2FreeInstance: fmi2FreeInstanceTYPE,
    pub fmi2SetupExperiment: fmi2SetupExperimentTYPE,
    pub fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE,
    pub fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE,
    pub fmi2Terminate: fmi2TerminateTYPE,
    pub fmi2Reset: fmi2ResetTYPE,
    pub fmi2GetReal: fmi2GetRealTYPE,
    pub fmi2GetInteger: fmi2GetIntegerTYPE,
    pub fmi2GetBoolean: fmi2GetBooleanTYPE,
    pub fmi2GetString: fmi2GetStringTYPE,
    pub fmi2SetReal: fmi2SetRealTYPE,
    pub fmi2SetInteger: fmi2SetIntegerTYPE,
    pub fmi2SetBoolean: fmi2SetBooleanTYPE,
    pub fmi2SetString: fmi2SetStringTYPE,
    pub fmi2DoStep: fmi2DoStepTYPE,
    pub fmi2CancelStep: Option<fmi2CancelStepTYPE>,
    pub fmi2GetFMUstate: Option<fmi2GetFMUstateTYPE>,
    pub fmi2SetFMUstate: Option<fmi2SetFMUstateTYPE>,
    pub fmi2FreeFMUstate: Option<fmi2FreeFMUstateTYPE>,
    pub fmi2SerializedFMUstateSize: Option<fmi2SerializedFMUstateSizeTYPE>,
    pub fmi2SerializeFMUstate: Option<fmi2SerializeFMUstateTYPE>,
    pub fmi2DeSerializeFMUstate: Option<fmi2DeSerializeFMUstateTYPE>,
    pub fmi2GetDirectionalDerivative: Option<fmi2GetDirectionalDerivativeTYPE>,
    pub fmi2GetRealStatus: Option<fmi2GetRealStatusTYPE>,
    pub fmi2GetBooleanStatus: Option<fmi2GetBooleanStatusTYPE>,
}

/// Resolves one required symbol; its type is inferred from the field it
/// fills, which is the header's typedef for that function.
pub(crate) fn required<T: Copy>(lib: &Library, name: &'static str) -> Result<T, Error> {
    let mut c_name = name.as_bytes().to_vec();
    c_name.push(0);
    // SAFETY: `T` is the function-pointer type the FMI header declares for
    // `name`; the pointer is only used while `lib` stays loaded.
    let sym = unsafe { lib.get::<T>(&c_name) };
    sym.map(|s| *s).map_err(|source| Error::MissingSymbol { symbol: name, source })
}

/// Resolves an optional symbol (absent: `None`).
pub(crate) fn optional<T: Copy>(lib: &Library, name: &'static str) -> Option<T> {
    required(lib, name).ok()
}

impl Fmi2Api {
    /// Resolves the functions from `lib`. The pointers stay valid as long as
    /// `lib` is loaded; the owner (`Fmu`) keeps both together.
    pub fn load(lib: &Library) -> Result<Fmi2Api, Error> {
        Ok(Fmi2Api {
            fmi2GetTypesPlatform: required(lib, "fmi2GetTypesPlatform")?,
            fmi2GetVersion: required(lib, "fmi2GetVersion")?,
            fmi2SetDebugLogging: required(lib, "fmi2SetDebugLogging")?,
            fmi2Instantiate: required(lib, "fmi2Instantiate")?,
            fmi2FreeInstance: required(lib, "fmi2FreeInstance")?,
            fmi2SetupExperiment: required(lib, "fmi2SetupExperiment")?,
            fmi2EnterInitializationMode: required(lib, "fmi2EnterInitializationMode")?,
            fmi2ExitInitializationMode: required(lib, "fmi2ExitInitializationMode")?,
            fmi2Terminate: required(lib, "fmi2Terminate")?,
            fmi2Reset: required(lib, "fmi2Reset")?,
            fmi2GetReal: required(lib, "fmi2GetReal")?,
            fmi2GetInteger: required(lib, "fmi2GetInteger")?,
            fmi2GetBoolean: required(lib, "fmi2GetBoolean")?,
            fmi2GetString: required(lib, "fmi2GetString")?,
            fmi2SetReal: required(lib, "fmi2SetReal")?,
            fmi2SetInteger: required(lib, "fmi2SetInteger")?,
            fmi2SetBoolean: required(lib, "fmi2SetBoolean")?,
            fmi2SetString: required(lib, "fmi2SetString")?,
            fmi2DoStep: required(lib, "fmi2DoStep")?,
            fmi2CancelStep: optional(lib, "fmi2CancelStep"),
            fmi2GetFMUstate: optional(lib, "fmi2GetFMUstate"),
            fmi2SetFMUstate: optional(lib, "fmi2SetFMUstate"),
            fmi2FreeFMUstate: optional(lib, "fmi2FreeFMUstate"),
            fmi2SerializedFMUstateSize: optional(lib, "fmi2SerializedFMUstateSize"),
            fmi2SerializeFMUstate: optional(lib, "fmi2SerializeFMUstate"),
            fmi2DeSerializeFMUstate: optional(lib, "fmi2DeSerializeFMUstate"),
            fmi2GetDirectionalDerivative: optional(lib, "fmi2GetDirectionalDerivative"),
            fmi2GetRealStatus: optional(lib, "fmi2GetRealStatus"),
            fmi2GetBooleanStatus: optional(lib, "fmi2GetBooleanStatus"),
        })
    }
}
