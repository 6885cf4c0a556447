//! The FMI 2.0 co-simulation C API (all 34 functions of fmi2Functions.h
//! that a co-simulation FMU exports), written against the standard's
//! headers by hand, with the standard's state machine enforced: a call in a
//! state where the standard does not allow it logs and returns fmi2Error
//! without changing anything. No panic crosses the boundary: every entry
//! runs under `catch_unwind`; a caught panic is logged and puts the instance
//! into the error state (fmi2Error; only Reset or FreeInstance help then).

#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use crate::instance::{cstr, error, Core, Failure, FmuState, Outcome, FIRST_INITIALIZED_PHASE};
use crate::logging::{Level, Logger, Sink};
use crate::model;
use crate::resources;
use crate::variables::{Causality, Value, VarType, Variability, Variable};
use std::ffi::{c_void, CString};
use std::os::raw::{c_char, c_double, c_int, c_uint};
use std::panic::catch_unwind;

pub type Fmi2Component = *mut c_void;
pub type Fmi2ComponentEnvironment = *mut c_void;
pub type Fmi2FmuState = *mut c_void;
pub type Fmi2ValueReference = c_uint;
pub type Fmi2Real = c_double;
pub type Fmi2Integer = c_int;
pub type Fmi2Boolean = c_int;
pub type Fmi2String = *const c_char;
pub type Fmi2Byte = c_char;

pub const FMI2_TRUE: Fmi2Boolean = 1;
pub const FMI2_FALSE: Fmi2Boolean = 0;

#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi2Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

pub const FMI2_MODEL_EXCHANGE: c_int = 0;
pub const FMI2_COSIMULATION: c_int = 1;

pub const FMI2_DO_STEP_STATUS: c_int = 0;
pub const FMI2_PENDING_STATUS: c_int = 1;
pub const FMI2_LAST_SUCCESSFUL_TIME: c_int = 2;
pub const FMI2_TERMINATED: c_int = 3;

/// fmi2CallbackLogger: variadic in C (the message is a printf format).
pub type Fmi2CallbackLogger = Option<unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, Fmi2Status, Fmi2String, Fmi2String, ...)>;

#[repr(C)]
pub struct Fmi2CallbackFunctions {
    pub logger: Fmi2CallbackLogger,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2Status)>,
    pub component_environment: Fmi2ComponentEnvironment,
}

/// The states of the FMI 2 co-simulation state machine (section 4.2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Instantiated = 1,
    InitializationMode = 2,
    StepComplete = FIRST_INITIALIZED_PHASE as isize,
    /// doStep returned Discard (terminated); values may be read, the master terminates or rolls back.
    StepFailed = FIRST_INITIALIZED_PHASE as isize + 1,
    Terminated = FIRST_INITIALIZED_PHASE as isize + 2,
    Error = 900,
}

impl Phase {
    fn from_u32(p: u32) -> Option<Phase> {
        [
            Phase::Instantiated,
            Phase::InitializationMode,
            Phase::StepComplete,
            Phase::StepFailed,
            Phase::Terminated,
        ]
        .into_iter()
        .find(|x| *x as u32 == p)
    }
}

use Phase::*;

const MAGIC: u64 = 0x686f_7470_7265_7332; // "hotpres2"

struct Instance {
    magic: u64,
    core: Core,
    phase: Phase,
    /// After a discarded step: the host must stop (fmi2Terminated).
    terminated: bool,
    last_successful_time: f64,
}

/// Wraps the host's variadic logger; the message goes as a "%s" argument so
/// that '%' in it is never read as a format.
struct HostLogger {
    logger: unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, Fmi2Status, Fmi2String, Fmi2String, ...),
    env: Fmi2ComponentEnvironment,
    name: CString,
}

// The host's environment pointer is only handed back to the host's own callback.
unsafe impl Send for HostLogger {}
unsafe impl Sync for HostLogger {}

fn sink(h: HostLogger) -> Sink {
    Box::new(move |level, category, message| {
        let h = &h; // capture the whole logger (Send), not its raw fields
        let status = match level {
            Level::Ok => Fmi2Status::Ok,
            Level::Warning => Fmi2Status::Warning,
            Level::Discard => Fmi2Status::Discard,
            Level::Error => Fmi2Status::Error,
            Level::Fatal => Fmi2Status::Fatal,
        };
        let cat = CString::new(category).unwrap_or_default();
        let msg = CString::new(message.replace('\0', " ")).unwrap_or_default();
        unsafe { (h.logger)(h.env, h.name.as_ptr(), status, cat.as_ptr(), c"%s".as_ptr(), msg.as_ptr()) };
    })
}

/// Runs `f` on a live instance under catch_unwind; logs failures.
unsafe fn with(c: Fmi2Component, func: &str, f: impl FnOnce(&mut Instance) -> Outcome<Fmi2Status>) -> Fmi2Status {
    match Instance::live(c) {
        Some(inst) => crate::instance::guard(inst, func, "fmi2", Fmi2Status::Discard, Fmi2Status::Error, f),
        None => Fmi2Status::Error,
    }
}

crate::instance_plumbing!(Instance, Phase, MAGIC);

const ANY_BUT_ERROR: &[Phase] = &[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated];
const READABLE: &[Phase] = &[InitializationMode, StepComplete, StepFailed, Terminated, Error];
const SETTABLE: &[Phase] = &[Instantiated, InitializationMode, StepComplete];

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    with(c, "fmi2SetDebugLogging", |inst| {
        inst.require(&[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error])?;
        if n > 0 && categories.is_null() {
            return error("categories is null but nCategories > 0");
        }
        let mut cats = Vec::with_capacity(n);
        for i in 0..n {
            match cstr(*categories.add(i)) {
                Some(s) => cats.push(s),
                None => return error(format!("category {i} is null or not UTF-8")),
            }
        }
        inst.core
            .log
            .set_debug_logging(logging_on != FMI2_FALSE, &cats)
            .map_err(Failure::Error)?;
        Ok(Fmi2Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let r = catch_unwind(|| {
        let f = functions.as_ref();
        let name = cstr(instance_name).unwrap_or("").to_string();
        let host = f.and_then(|f| f.logger).map(|l| HostLogger {
            logger: l,
            env: f.map_or(std::ptr::null_mut(), |f| f.component_environment),
            name: CString::new(name.clone()).unwrap_or_default(),
        });
        let log = Logger::new(logging_on != FMI2_FALSE, host.map(sink));
        if f.is_none() {
            return std::ptr::null_mut();
        }
        if instance_name.is_null() || name.is_empty() {
            log.status(Level::Error, "fmi2Instantiate: instanceName is null or empty");
            return std::ptr::null_mut();
        }
        if fmu_type != FMI2_COSIMULATION {
            log.status(
                Level::Error,
                &format!("fmi2Instantiate: fmuType {fmu_type} requested; this FMU supports co-simulation (fmi2CoSimulation = 1) only"),
            );
            return std::ptr::null_mut();
        }
        let Some(guid) = cstr(guid) else {
            log.status(Level::Error, "fmi2Instantiate: fmuGUID is null");
            return std::ptr::null_mut();
        };
        // The chain and rod need no resources: a missing or odd location is
        // only worth a warning (a scene FMU then fails to find its scene below).
        let res = match cstr(resource_location) {
            None => None,
            Some(uri) => match resources::from_fmi2_uri(uri) {
                Ok(p) => Some(p),
                Err(m) => {
                    log.status(
                        Level::Warning,
                        &format!("fmi2Instantiate: {m}; ignored (only scene FMUs read resources)"),
                    );
                    None
                }
            },
        };
        let (info, token) = match model::for_token(guid, 2, res.as_deref(), "GUID") {
            Ok(x) => x,
            Err(m) => {
                log.status(Level::Error, &format!("fmi2Instantiate: {m}"));
                return std::ptr::null_mut();
            }
        };
        let core = Core::new(info, token, 2, name, log, res);
        let inst = Box::new(Instance {
            magic: MAGIC,
            core,
            phase: Instantiated,
            terminated: false,
            last_successful_time: 0.0,
        });
        Box::into_raw(inst) as Fmi2Component
    });
    r.unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(|| {
        let inst = c as *mut Instance;
        if (*inst).magic != MAGIC {
            return;
        }
        (*inst).magic = 0;
        drop(Box::from_raw(inst));
    });
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    tol_defined: Fmi2Boolean,
    tol: Fmi2Real,
    start: Fmi2Real,
    stop_defined: Fmi2Boolean,
    stop: Fmi2Real,
) -> Fmi2Status {
    with(c, "fmi2SetupExperiment", |inst| {
        inst.require(&[Instantiated])?;
        if !start.is_finite() {
            return error(format!("startTime {start} is not finite"));
        }
        if stop_defined != FMI2_FALSE && (stop.is_nan() || stop < start) {
            return error(format!("stopTime {stop} is before startTime {start}"));
        }
        let _ = (tol_defined, tol);
        inst.core.time = start;
        Ok(Fmi2Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    with(c, "fmi2EnterInitializationMode", |inst| {
        inst.require(&[Instantiated])?;
        inst.phase = InitializationMode;
        Ok(Fmi2Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    with(c, "fmi2ExitInitializationMode", |inst| {
        inst.require(&[InitializationMode])?;
        let core = &mut inst.core;
        core.model
            .initialize(&mut core.values, &core.log)
            .map_err(|e| Failure::Error(e.to_string()))?;
        core.initialized = true;
        inst.phase = StepComplete;
        inst.terminated = false;
        inst.last_successful_time = inst.core.time;
        Ok(Fmi2Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    with(c, "fmi2Terminate", |inst| {
        inst.require(&[StepComplete, StepFailed])?;
        inst.phase = Terminated;
        Ok(Fmi2Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    with(c, "fmi2Reset", |inst| {
        inst.core.reset();
        inst.phase = Instantiated;
        inst.terminated = false;
        inst.last_successful_time = 0.0;
        Ok(Fmi2Status::Ok)
    })
}

/// Common shape of the typed getters.
unsafe fn get_values<T>(
    c: Fmi2Component,
    func: &str,
    vr: *const Fmi2ValueReference,
    n: usize,
    out: *mut T,
    tys: &[VarType],
    tn: &str,
    conv: impl Fn(&Value, &mut Instance) -> T,
) -> Fmi2Status {
    with(c, func, |inst| {
        inst.require(READABLE)?;
        if n == 0 {
            return Ok(Fmi2Status::Ok);
        }
        if vr.is_null() || out.is_null() {
            return error("null vr or value array");
        }
        let mut vals = Vec::with_capacity(n);
        for i in 0..n {
            let v = inst.core.get(*vr.add(i), tys, tn)?.clone();
            vals.push(v);
        }
        if tn == "String" {
            inst.core.string_buffer.clear();
        }
        for (i, v) in vals.iter().enumerate() {
            *out.add(i) = conv(v, inst);
        }
        Ok(Fmi2Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, value: *mut Fmi2Real) -> Fmi2Status {
    get_values(c, "fmi2GetReal", vr, n, value, &[VarType::Real], "Real", |v, _| match v {
        Value::Real(x) => *x,
        _ => f64::NAN,
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, value: *mut Fmi2Integer) -> Fmi2Status {
    get_values(
        c,
        "fmi2GetInteger",
        vr,
        n,
        value,
        &[VarType::Integer, VarType::Count],
        "Integer",
        |v, _| match v {
            Value::Int(x) => (*x).clamp(i32::MIN as i64, i32::MAX as i64) as i32,
            _ => 0,
        },
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, value: *mut Fmi2Boolean) -> Fmi2Status {
    get_values(c, "fmi2GetBoolean", vr, n, value, &[VarType::Boolean], "Boolean", |v, _| match v {
        Value::Bool(true) => FMI2_TRUE,
        _ => FMI2_FALSE,
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, value: *mut Fmi2String) -> Fmi2Status {
    get_values(c, "fmi2GetString", vr, n, value, &[VarType::String], "String", |v, inst| {
        let s = match v {
            Value::Str(s) => CString::new(s.as_str()).unwrap_or_default(),
            _ => CString::default(),
        };
        inst.core.string_buffer.push(s);
        inst.core.string_buffer.last().expect("pushed").as_ptr()
    })
}

unsafe fn set_values<T: Copy>(
    c: Fmi2Component,
    func: &str,
    vr: *const Fmi2ValueReference,
    n: usize,
    vals: *const T,
    tys: &[VarType],
    tn: &str,
    conv: impl Fn(T) -> Outcome<Value>,
) -> Fmi2Status {
    with(c, func, |inst| {
        inst.require(SETTABLE)?;
        if n == 0 {
            return Ok(Fmi2Status::Ok);
        }
        if vr.is_null() || vals.is_null() {
            return error("null vr or value array");
        }
        for i in 0..n {
            let v = conv(*vals.add(i))?;
            let phase = inst.phase;
            let rule = |var: &Variable| settable_in(phase, var);
            inst.core.set(*vr.add(i), v, tys, tn, rule)?;
        }
        Ok(Fmi2Status::Ok)
    })
}

fn settable_in(phase: Phase, v: &Variable) -> Result<(), String> {
    let probe_ok = match phase {
        Instantiated | InitializationMode => true,
        StepComplete => v.causality == Causality::Input || v.variability == Variability::Tunable,
        _ => false,
    };
    if probe_ok {
        Ok(())
    } else if phase == StepComplete {
        Err(format!("{} is a fixed parameter; set it before fmi2ExitInitializationMode", v.name))
    } else {
        Err(format!("variables cannot be set in state {phase:?}"))
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, value: *const Fmi2Real) -> Fmi2Status {
    set_values(c, "fmi2SetReal", vr, n, value, &[VarType::Real], "Real", |x| Ok(Value::Real(x)))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const Fmi2Integer,
) -> Fmi2Status {
    set_values(
        c,
        "fmi2SetInteger",
        vr,
        n,
        value,
        &[VarType::Integer, VarType::Count],
        "Integer",
        |x| Ok(Value::Int(x as i64)),
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const Fmi2Boolean,
) -> Fmi2Status {
    set_values(c, "fmi2SetBoolean", vr, n, value, &[VarType::Boolean], "Boolean", |x| {
        Ok(Value::Bool(x != FMI2_FALSE))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, value: *const Fmi2String) -> Fmi2Status {
    set_values(c, "fmi2SetString", vr, n, value, &[VarType::String], "String", |p| match cstr(p) {
        Some(s) => Ok(Value::Str(s.to_string())),
        None => error("string value is null or not UTF-8"),
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    with(c, "fmi2GetFMUstate", |inst| {
        inst.require(ANY_BUT_ERROR)?;
        if state.is_null() {
            return error("FMUstate pointer is null");
        }
        let s = inst.core.save(inst.phase as u32);
        let s = Box::new(SavedState {
            magic: STATE_MAGIC,
            terminated: inst.terminated,
            last: inst.last_successful_time,
            state: s,
        });
        if !(*state).is_null() {
            // fmi2GetFMUstate with an existing state overwrites it in place
            let old = &mut *(*state as *mut SavedState);
            if old.magic == STATE_MAGIC {
                *old = *s;
                return Ok(Fmi2Status::Ok);
            }
            return error("*FMUstate is neither null nor a state of this FMU");
        }
        *state = Box::into_raw(s) as Fmi2FmuState;
        Ok(Fmi2Status::Ok)
    })
}

const STATE_MAGIC: u64 = 0x6870_5f73_7461_7432;

struct SavedState {
    magic: u64,
    terminated: bool,
    last: f64,
    state: FmuState,
}

unsafe fn saved<'a>(p: Fmi2FmuState) -> Outcome<&'a SavedState> {
    if p.is_null() {
        return error("FMUstate is null");
    }
    let s = &*(p as *const SavedState);
    if s.magic != STATE_MAGIC {
        return error("FMUstate is not a state of this FMU");
    }
    Ok(s)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    with(c, "fmi2SetFMUstate", |inst| {
        inst.require(ANY_BUT_ERROR)?;
        let s = saved(state)?;
        let phase = inst.core.restore(&s.state)?;
        inst.phase = Phase::from_u32(phase).unwrap_or(Instantiated);
        inst.terminated = s.terminated;
        inst.last_successful_time = s.last;
        Ok(Fmi2Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    with(c, "fmi2FreeFMUstate", |_inst| {
        if state.is_null() {
            return error("FMUstate pointer is null");
        }
        if (*state).is_null() {
            return Ok(Fmi2Status::Ok);
        }
        saved(*state)?;
        let b = Box::from_raw(*state as *mut SavedState);
        let mut b = b;
        b.magic = 0;
        drop(b);
        *state = std::ptr::null_mut();
        Ok(Fmi2Status::Ok)
    })
}

fn serialize(inst: &Instance, s: &SavedState) -> Vec<u8> {
    let mut bytes = inst.core.serialize(&s.state);
    // glue flags ride behind the sealed core state, in their own small sealed envelope
    let mut w = crate::state_bytes::Writer::new();
    w.bool(s.terminated);
    w.f64(s.last);
    w.u64(bytes.len() as u64);
    let mut out = w.into_bytes();
    out.append(&mut bytes);
    crate::state_bytes::seal("fmi2", &inst.core.token, &out)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: Fmi2Component, state: Fmi2FmuState, size: *mut usize) -> Fmi2Status {
    with(c, "fmi2SerializedFMUstateSize", |inst| {
        inst.require(ANY_BUT_ERROR)?;
        if size.is_null() {
            return error("size pointer is null");
        }
        let s = saved(state)?;
        *size = serialize(inst, s).len();
        Ok(Fmi2Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(c: Fmi2Component, state: Fmi2FmuState, bytes: *mut Fmi2Byte, size: usize) -> Fmi2Status {
    with(c, "fmi2SerializeFMUstate", |inst| {
        inst.require(ANY_BUT_ERROR)?;
        let s = saved(state)?;
        if bytes.is_null() {
            return error("serializedState is null");
        }
        let b = serialize(inst, s);
        if size < b.len() {
            return error(format!(
                "buffer of {size} bytes is smaller than the state ({} bytes, see fmi2SerializedFMUstateSize)",
                b.len()
            ));
        }
        std::ptr::copy_nonoverlapping(b.as_ptr(), bytes as *mut u8, b.len());
        Ok(Fmi2Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    with(c, "fmi2DeSerializeFMUstate", |inst| {
        inst.require(ANY_BUT_ERROR)?;
        if bytes.is_null() || state.is_null() {
            return error("serializedState or FMUstate pointer is null");
        }
        let b = std::slice::from_raw_parts(bytes as *const u8, size);
        let outer = crate::state_bytes::open(b, "fmi2", &inst.core.token).map_err(Failure::Error)?;
        let mut r = crate::state_bytes::Reader::new(outer);
        let terminated = r.bool().map_err(Failure::Error)?;
        let last = r.f64().map_err(Failure::Error)?;
        let n = r.len(1).map_err(Failure::Error)?;
        if outer.len() != 17 + n {
            return error("serialized FMU state has a bad inner length");
        }
        let inner = &outer[17..];
        let st = inst.core.deserialize(inner, |p| Phase::from_u32(p).is_some())?;
        let boxed = Box::new(SavedState {
            magic: STATE_MAGIC,
            terminated,
            last,
            state: st,
        });
        if !(*state).is_null() {
            saved(*state)?;
            drop(Box::from_raw(*state as *mut SavedState));
        }
        *state = Box::into_raw(boxed) as Fmi2FmuState;
        Ok(Fmi2Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    unknown: *const Fmi2ValueReference,
    n_unknown: usize,
    known: *const Fmi2ValueReference,
    n_known: usize,
    dv_known: *const Fmi2Real,
    dv_unknown: *mut Fmi2Real,
) -> Fmi2Status {
    with(c, "fmi2GetDirectionalDerivative", |inst| {
        inst.require(&[StepComplete, StepFailed, Terminated])?;
        if n_unknown == 0 {
            return Ok(Fmi2Status::Ok);
        }
        if unknown.is_null() || dv_unknown.is_null() || (n_known > 0 && (known.is_null() || dv_known.is_null())) {
            return error("null array argument");
        }
        let u = std::slice::from_raw_parts(unknown, n_unknown);
        let (k, s) = if n_known == 0 {
            (&[][..], &[][..])
        } else {
            (
                std::slice::from_raw_parts(known, n_known),
                std::slice::from_raw_parts(dv_known, n_known),
            )
        };
        let mut out = vec![0.0; n_unknown];
        inst.core.directional_derivative(u, k, s, &mut out)?;
        std::ptr::copy_nonoverlapping(out.as_ptr(), dv_unknown, n_unknown);
        Ok(Fmi2Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    n: usize,
    _order: *const Fmi2Integer,
    _value: *const Fmi2Real,
) -> Fmi2Status {
    with(c, "fmi2SetRealInputDerivatives", |inst| {
        inst.require(SETTABLE)?;
        if n == 0 {
            return Ok(Fmi2Status::Ok);
        }
        error("not supported: the FMU does not interpolate inputs (canInterpolateInputs=\"false\")")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    n: usize,
    _order: *const Fmi2Integer,
    _value: *mut Fmi2Real,
) -> Fmi2Status {
    with(c, "fmi2GetRealOutputDerivatives", |inst| {
        inst.require(&[StepComplete, StepFailed, Terminated, Error])?;
        if n == 0 {
            return Ok(Fmi2Status::Ok);
        }
        error("not supported: maxOutputDerivativeOrder=\"0\"")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(c: Fmi2Component, t: Fmi2Real, h: Fmi2Real, _no_prior: Fmi2Boolean) -> Fmi2Status {
    with(c, "fmi2DoStep", |inst| {
        inst.require(&[StepComplete])?;
        if !t.is_finite() || !h.is_finite() {
            return error(format!(
                "currentCommunicationPoint {t} and communicationStepSize {h} must be finite"
            ));
        }
        if h <= 0.0 {
            return error(format!("communicationStepSize {h} must be > 0"));
        }
        let now = inst.core.time;
        if (t - now).abs() > 1e-9 * now.abs().max(t.abs()).max(1.0) {
            return error(format!("currentCommunicationPoint {t} is not the FMU's time {now}"));
        }
        let core = &mut inst.core;
        match core.model.do_step(&mut core.values, t, h, &core.log) {
            Ok(()) => {
                core.time = t + h;
                inst.last_successful_time = core.time;
                Ok(Fmi2Status::Ok)
            }
            Err(crate::model::ModelError::Discard(m)) => {
                // the state stays at t; fmpy and others stop on Terminated = true
                inst.phase = StepFailed;
                inst.terminated = true;
                inst.last_successful_time = t;
                Err(Failure::Discard(format!(
                    "{m}; state kept at t = {t} (fmi2LastSuccessfulTime), fmi2Terminated = true"
                )))
            }
            Err(e) => Err(e.into()),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    with(c, "fmi2CancelStep", |_inst| {
        error("no asynchronous step is in progress (this FMU never returns fmi2Pending)")
    })
}

unsafe fn status<T>(
    c: Fmi2Component,
    func: &str,
    kind: c_int,
    value: *mut T,
    get: impl FnOnce(&Instance, c_int) -> Option<T>,
) -> Fmi2Status {
    with(c, func, |inst| {
        inst.require(&[StepComplete, StepFailed, Terminated])?;
        if value.is_null() {
            return error("value pointer is null");
        }
        match get(inst, kind) {
            Some(v) => {
                *value = v;
                Ok(Fmi2Status::Ok)
            }
            None => Err(Failure::Discard(format!("status kind {kind} is not provided by this function"))),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2Status) -> Fmi2Status {
    status(c, "fmi2GetStatus", kind, value, |inst, k| match k {
        FMI2_DO_STEP_STATUS => Some(if inst.phase == StepFailed {
            Fmi2Status::Discard
        } else {
            Fmi2Status::Ok
        }),
        _ => None,
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2Real) -> Fmi2Status {
    status(c, "fmi2GetRealStatus", kind, value, |inst, k| {
        (k == FMI2_LAST_SUCCESSFUL_TIME).then_some(inst.last_successful_time)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2Integer) -> Fmi2Status {
    status(c, "fmi2GetIntegerStatus", kind, value, |_, _| None)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2Boolean) -> Fmi2Status {
    status(c, "fmi2GetBooleanStatus", kind, value, |inst, k| {
        (k == FMI2_TERMINATED).then_some(if inst.terminated { FMI2_TRUE } else { FMI2_FALSE })
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2String) -> Fmi2Status {
    status(c, "fmi2GetStringStatus", kind, value, |_, _| None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_inside_an_entry_is_caught_logged_and_leaves_the_error_state() {
        let info = model::find("hotpress_chain").unwrap();
        let guid = CString::new(crate::model_description::token(info, 2)).unwrap();
        let cb = Fmi2CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        };
        unsafe {
            let c = fmi2Instantiate(c"p".as_ptr(), FMI2_COSIMULATION, guid.as_ptr(), std::ptr::null(), &cb, 0, 0);
            let got = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
            let g = got.clone();
            (*(c as *mut Instance)).core.log =
                Logger::new(false, Some(Box::new(move |l, _, m| g.lock().unwrap().push((l, m.to_string())))));
            let s = with(c, "fmi2Test", |_| -> Outcome<Fmi2Status> { panic!("boom") });
            assert_eq!(s, Fmi2Status::Error);
            assert_eq!((*(c as *mut Instance)).phase, Error);
            assert!(got
                .lock()
                .unwrap()
                .iter()
                .any(|(l, m)| *l == Level::Error && m.contains("caught panic: boom")));
            // only Reset (or FreeInstance) helps now
            assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Error);
            assert_eq!(fmi2Reset(c), Fmi2Status::Ok);
            assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
            fmi2FreeInstance(c);
        }
    }
}
