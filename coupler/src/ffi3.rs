//! The raw FMI 3.0 C interface (fmi3PlatformTypes.h, fmi3FunctionTypes.h),
//! co-simulation subset, resolved from a loaded FMU binary.

#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

use std::ffi::{c_char, c_int, c_void};

use libloading::Library;

use crate::error::Error;
use crate::ffi2::{optional, required};

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float64 = f64;
pub type fmi3Float32 = f32;
pub type fmi3Int32 = i32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
/// C99 `bool`: one byte, 0 or 1.
pub type fmi3Boolean = bool;
pub type fmi3String = *const c_char;
pub type fmi3Byte = u8;
pub type fmi3Status = c_int;

/// Not variadic in FMI 3.0 (the message is preformatted).
pub type fmi3LogMessageCallback = unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);
pub type fmi3IntermediateUpdateCallback = unsafe extern "C" fn(
    fmi3InstanceEnvironment,
    fmi3Float64,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Float64,
);

pub type fmi3GetVersionTYPE = unsafe extern "C" fn() -> *const c_char;
pub type fmi3SetDebugLoggingTYPE = unsafe extern "C" fn(fmi3Instance, fmi3Boolean, usize, *const fmi3String) -> fmi3Status;
pub type fmi3InstantiateCoSimulationTYPE = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    *const fmi3ValueReference,
    usize,
    fmi3InstanceEnvironment,
    Option<fmi3LogMessageCallback>,
    Option<fmi3IntermediateUpdateCallback>,
) -> fmi3Instance;
pub type fmi3FreeInstanceTYPE = unsafe extern "C" fn(fmi3Instance);
pub type fmi3EnterInitializationModeTYPE =
    unsafe extern "C" fn(fmi3Instance, fmi3Boolean, fmi3Float64, fmi3Float64, fmi3Boolean, fmi3Float64) -> fmi3Status;
pub type fmi3ExitInitializationModeTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
pub type fmi3TerminateTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
pub type fmi3ResetTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;

/// `fmi3GetX(instance, vrs, nvr, values, nValues)` for every scalar type.
pub type fmi3GetTYPE<T> = unsafe extern "C" fn(fmi3Instance, *const fmi3ValueReference, usize, *mut T, usize) -> fmi3Status;
/// `fmi3SetX(instance, vrs, nvr, values, nValues)` for every scalar type.
pub type fmi3SetTYPE<T> = unsafe extern "C" fn(fmi3Instance, *const fmi3ValueReference, usize, *const T, usize) -> fmi3Status;

pub type fmi3GetFMUStateTYPE = unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status;
pub type fmi3SetFMUStateTYPE = unsafe extern "C" fn(fmi3Instance, fmi3FMUState) -> fmi3Status;
pub type fmi3FreeFMUStateTYPE = unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status;
pub type fmi3SerializedFMUStateSizeTYPE = unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut usize) -> fmi3Status;
pub type fmi3SerializeFMUStateTYPE = unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut fmi3Byte, usize) -> fmi3Status;
pub type fmi3DeserializeFMUStateTYPE = unsafe extern "C" fn(fmi3Instance, *const fmi3Byte, usize, *mut fmi3FMUState) -> fmi3Status;
pub type fmi3GetDirectionalDerivativeTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3ValueReference,
    usize,
    *const fmi3Float64,
    usize,
    *mut fmi3Float64,
    usize,
) -> fmi3Status;
pub type fmi3DoStepTYPE = unsafe extern "C" fn(
    fmi3Instance,
    fmi3Float64,
    fmi3Float64,
    fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Float64,
) -> fmi3Status;

/// The function table of one FMI 3.0 co-simulation binary.
#[derive(Clone, Copy)]
pub struct Fmi3Api {
    pub fmi3GetVersion: fmi3GetVersionTYPE,
    pub fmi3SetDebugLogging: fmi3SetDebugLoggingTYPE,
    pub fmi3InstantiateCoSimulation: fmi3InstantiateCoSimulationTYPE,
    pub fmi3FreeInstance: fmi3FreeInstanceTYPE,
    pub fmi3EnterInitializationMode: fmi3EnterInitializationModeTYPE,
    pub fmi3ExitInitializationMode: fmi3ExitInitializationModeTYPE,
    pub fmi3Terminate: fmi3TerminateTYPE,
    pub fmi3Reset: fmi3ResetTYPE,
    pub fmi3GetFloat64: fmi3GetTYPE<fmi3Float64>,
    pub fmi3SetFloat64: fmi3SetTYPE<fmi3Float64>,
    pub fmi3GetFloat32: fmi3GetTYPE<fmi3Float32>,
    pub fmi3SetFloat32: fmi3SetTYPE<fmi3Float32>,
    pub fmi3GetInt8: fmi3GetTYPE<i8>,
    pub fmi3SetInt8: fmi3SetTYPE<i8>,
    pub fmi3GetUInt8: fmi3GetTYPE<u8>,
    pub fmi3SetUInt8: fmi3SetTYPE<u8>,
    pub fmi3GetInt16: fmi3GetTYPE<i16>,
    pub fmi3SetInt16: fmi3SetTYPE<i16>,
    pub fmi3GetUInt16: fmi3GetTYPE<u16>,
    pub fmi3SetUInt16: fmi3SetTYPE<u16>,
    pub fmi3GetInt32: fmi3GetTYPE<fmi3Int32>,
    pub fmi3SetInt32: fmi3SetTYPE<fmi3Int32>,
    pub fmi3GetUInt32: fmi3GetTYPE<u32>,
    pub fmi3SetUInt32: fmi3SetTYPE<u32>,
    pub fmi3GetInt64: fmi3GetTYPE<fmi3Int64>,
    pub fmi3SetInt64: fmi3SetTYPE<fmi3Int64>,
    pub fmi3GetUInt64: fmi3GetTYPE<fmi3UInt64>,
    pub fmi3SetUInt64: fmi3SetTYPE<fmi3UInt64>,
    pub fmi3GetBoolean: fmi3GetTYPE<fmi3Boolean>,
    pub fmi3SetBoolean: fmi3SetTYPE<fmi3Boolean>,
    pub fmi3GetString: fmi3GetTYPE<fmi3String>,
    pub fmi3SetString: fmi3SetTYPE<fmi3String>,
    pub fmi3DoStep: fmi3DoStepTYPE,
    pub fmi3GetFMUState: Option<fmi3GetFMUStateTYPE>,
    pub fmi3SetFMUState: Option<fmi3SetFMUStateTYPE>,
    pub fmi3FreeFMUState: Option<fmi3FreeFMUStateTYPE>,
    pub fmi3SerializedFMUStateSize: Option<fmi3SerializedFMUStateSizeTYPE>,
    pub fmi3SerializeFMUState: Option<fmi3SerializeFMUStateTYPE>,
    pub fmi3DeserializeFMUState: Option<fmi3DeserializeFMUStateTYPE>,
    pub fmi3GetDirectionalDerivative: Option<fmi3GetDirectionalDerivativeTYPE>,
}

impl Fmi3Api {
    pub fn load(lib: &Library) -> Result<Fmi3Api, Error> {
        Ok(Fmi3Api {
            fmi3GetVersion: required(lib, "fmi3GetVersion")?,
            fmi3SetDebugLogging: required(lib, "fmi3SetDebugLogging")?,
            fmi3InstantiateCoSimulation: required(lib, "fmi3InstantiateCoSimulation")?,
            fmi3FreeInstance: required(lib, "fmi3FreeInstance")?,
            fmi3EnterInitializationMode: required(lib, "fmi3EnterInitializationMode")?,
            fmi3ExitInitializationMode: required(lib, "fmi3ExitInitializationMode")?,
            fmi3Terminate: required(lib, "fmi3Terminate")?,
            fmi3Reset: required(lib, "fmi3Reset")?,
            fmi3GetFloat64: required(lib, "fmi3GetFloat64")?,
            fmi3SetFloat64: required(lib, "fmi3SetFloat64")?,
            fmi3GetFloat32: required(lib, "fmi3GetFloat32")?,
            fmi3SetFloat32: required(lib, "fmi3SetFloat32")?,
            fmi3GetInt8: required(lib, "fmi3GetInt8")?,
            fmi3SetInt8: required(lib, "fmi3SetInt8")?,
            fmi3GetUInt8: required(lib, "fmi3GetUInt8")?,
            fmi3SetUInt8: required(lib, "fmi3SetUInt8")?,
            fmi3GetInt16: required(lib, "fmi3GetInt16")?,
            fmi3SetInt16: required(lib, "fmi3SetInt16")?,
            fmi3GetUInt16: required(lib, "fmi3GetUInt16")?,
            fmi3SetUInt16: required(lib, "fmi3SetUInt16")?,
            fmi3GetInt32: required(lib, "fmi3GetInt32")?,
            fmi3SetInt32: required(lib, "fmi3SetInt32")?,
            fmi3GetUInt32: required(lib, "fmi3GetUInt32")?,
            fmi3SetUInt32: required(lib, "fmi3SetUInt32")?,
            fmi3GetInt64: required(lib, "fmi3GetInt64")?,
            fmi3SetInt64: required(lib, "fmi3SetInt64")?,
            fmi3GetUInt64: required(lib, "fmi3GetUInt64")?,
            fmi3SetUInt64: required(lib, "fmi3SetUInt64")?,
            fmi3GetBoolean: required(lib, "fmi3GetBoolean")?,
            fmi3SetBoolean: required(lib, "fmi3SetBoolean")?,
            fmi3GetString: required(lib, "fmi3GetString")?,
            fmi3SetString: required(lib, "fmi3SetString")?,
            fmi3DoStep: required(lib, "fmi3DoStep")?,
            fmi3GetFMUState: optional(lib, "fmi3GetFMUState"),
            fmi3SetFMUState: optional(lib, "fmi3SetFMUState"),
            fmi3FreeFMUState: optional(lib, "fmi3FreeFMUState"),
            fmi3SerializedFMUStateSize: optional(lib, "fmi3SerializedFMUStateSize"),
            fmi3SerializeFMUState: optional(lib, "fmi3SerializeFMUState"),
            fmi3DeserializeFMUState: optional(lib, "fmi3DeserializeFMUState"),
            fmi3GetDirectionalDerivative: optional(lib, "fmi3GetDirectionalDerivative"),
        })
    }
}
