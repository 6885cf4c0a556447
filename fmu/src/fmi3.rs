//! The FMI 3.0 C API (every function of fmi3Functions.h), written against
//! the standard's headers by hand. Co-simulation is implemented; model
//! exchange and scheduled execution instantiation return NULL with a log
//! message, and every function the model does not support logs and returns
//! fmi3Error. The co-simulation state machine is enforced; no panic crosses
//! the boundary (a caught panic is logged and puts the instance into the
//! error state).

#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use crate::instance::{cstr, error, Core, Failure, FmuState, Outcome, FIRST_INITIALIZED_PHASE};
use crate::logging::{Level, Logger, Sink};
use crate::model;
use crate::variables::{Causality, Value, VarType, Variability, Variable};
use std::ffi::{c_void, CString};
use std::os::raw::c_char;
use std::panic::catch_unwind;

pub type Fmi3Instance = *mut c_void;
pub type Fmi3InstanceEnvironment = *mut c_void;
pub type Fmi3FmuState = *mut c_void;
pub type Fmi3ValueReference = u32;
pub type Fmi3Float64 = f64;
pub type Fmi3Boolean = bool;
pub type Fmi3String = *const c_char;
pub type Fmi3Byte = u8;
pub type Fmi3Binary = *const u8;

#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi3Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

pub type Fmi3LogMessageCallback = Option<unsafe extern "C" fn(Fmi3InstanceEnvironment, Fmi3Status, Fmi3String, Fmi3String)>;
pub type Fmi3IntermediateUpdateCallback =
    Option<unsafe extern "C" fn(Fmi3InstanceEnvironment, f64, bool, bool, bool, bool, *mut bool, *mut f64)>;
pub type Fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(Fmi3InstanceEnvironment)>;
pub type Fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;

/// The co-simulation states of FMI 3.0 (section 4.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Instantiated = 1,
    ConfigurationMode = 2,
    InitializationMode = 3,
    EventMode = FIRST_INITIALIZED_PHASE as isize,
    StepMode = FIRST_INITIALIZED_PHASE as isize + 1,
    /// doStep returned Discard with terminateSimulation: read, terminate or roll back.
    StepDiscarded = FIRST_INITIALIZED_PHASE as isize + 2,
    Terminated = FIRST_INITIALIZED_PHASE as isize + 3,
    Error = 900,
}

use Phase::*;

impl Phase {
    fn from_u32(p: u32) -> Option<Phase> {
        [
            Instantiated,
            ConfigurationMode,
            InitializationMode,
            EventMode,
            StepMode,
            StepDiscarded,
            Terminated,
        ]
        .into_iter()
        .find(|x| *x as u32 == p)
    }
}

const MAGIC: u64 = 0x686f_7470_7265_7333; // "hotpres3"
const STATE_MAGIC: u64 = 0x6870_5f73_7461_7433;

struct Instance {
    magic: u64,
    core: Core,
    phase: Phase,
    event_mode_used: bool,
}

struct SavedState {
    magic: u64,
    state: FmuState,
}

struct HostLogger {
    cb: unsafe extern "C" fn(Fmi3InstanceEnvironment, Fmi3Status, Fmi3String, Fmi3String),
    env: Fmi3InstanceEnvironment,
}
// The environment pointer is only handed back to the host's own callback.
unsafe impl Send for HostLogger {}
unsafe impl Sync for HostLogger {}

fn sink(h: HostLogger) -> Sink {
    Box::new(move |level, category, message| {
        let h = &h; // capture the whole logger (Send), not its raw fields
        let status = match level {
            Level::Ok => Fmi3Status::Ok,
            Level::Warning => Fmi3Status::Warning,
            Level::Discard => Fmi3Status::Discard,
            Level::Error => Fmi3Status::Error,
            Level::Fatal => Fmi3Status::Fatal,
        };
        let cat = CString::new(category).unwrap_or_default();
        let msg = CString::new(message.replace('\0', " ")).unwrap_or_default();
        unsafe { (h.cb)(h.env, status, cat.as_ptr(), msg.as_ptr()) };
    })
}

/// Runs `f` on a live instance under catch_unwind; logs failures.
unsafe fn with(c: Fmi3Instance, func: &str, f: impl FnOnce(&mut Instance) -> Outcome<Fmi3Status>) -> Fmi3Status {
    match Instance::live(c) {
        Some(inst) => crate::instance::guard(inst, func, "fmi3", Fmi3Status::Discard, Fmi3Status::Error, f),
        None => Fmi3Status::Error,
    }
}

crate::instance_plumbing!(Instance, Phase, MAGIC);

/// Which variables may be set in which state. Structural parameters are
/// also accepted in Instantiated, where fmpy and other importers set start values.
fn settable_in(phase: Phase, v: &Variable) -> Result<(), String> {
    let ok = match phase {
        Instantiated => true,
        ConfigurationMode => v.causality == Causality::Structural,
        InitializationMode => v.causality != Causality::Structural,
        StepMode | EventMode => {
            v.causality == Causality::Input || (v.variability == Variability::Tunable && v.causality == Causality::Parameter)
        }
        _ => false,
    };
    if ok {
        Ok(())
    } else {
        match (phase, v.causality) {
            (ConfigurationMode, _) => Err(format!(
                "only structural parameters can be set in configuration mode, not {}",
                v.name
            )),
            (InitializationMode, Causality::Structural) => Err(format!(
                "{} is a structural parameter; set it in Instantiated or Configuration Mode",
                v.name
            )),
            (StepMode | EventMode, _) => Err(format!("{} is a fixed parameter; set it before fmi3ExitInitializationMode", v.name)),
            _ => Err(format!("variables cannot be set in state {phase:?}")),
        }
    }
}

const ANY_BUT_ERROR: &[Phase] = &[
    Instantiated,
    ConfigurationMode,
    InitializationMode,
    EventMode,
    StepMode,
    StepDiscarded,
    Terminated,
];
const READABLE: &[Phase] = &[
    ConfigurationMode,
    InitializationMode,
    EventMode,
    StepMode,
    StepDiscarded,
    Terminated,
    Error,
];
const SETTABLE: &[Phase] = &[Instantiated, ConfigurationMode, InitializationMode, EventMode, StepMode];

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(c: Fmi3Instance, on: Fmi3Boolean, n: usize, categories: *const Fmi3String) -> Fmi3Status {
    with(c, "fmi3SetDebugLogging", |inst| {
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
        inst.core.log.set_debug_logging(on, &cats).map_err(Failure::Error)?;
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    name: Fmi3String,
    _token: Fmi3String,
    _res: Fmi3String,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    env: Fmi3InstanceEnvironment,
    log: Fmi3LogMessageCallback,
) -> Fmi3Instance {
    let _ = catch_unwind(|| {
        let _ = name;
        let l = Logger::new(logging_on, log.map(|cb| sink(HostLogger { cb, env })));
        l.status(Level::Error, "fmi3InstantiateModelExchange: this FMU supports co-simulation only");
    });
    std::ptr::null_mut()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _name: Fmi3String,
    _token: Fmi3String,
    _res: Fmi3String,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    env: Fmi3InstanceEnvironment,
    log: Fmi3LogMessageCallback,
    _clock: Fmi3ClockUpdateCallback,
    _lock: Fmi3LockPreemptionCallback,
    _unlock: Fmi3LockPreemptionCallback,
) -> Fmi3Instance {
    let _ = catch_unwind(|| {
        let l = Logger::new(logging_on, log.map(|cb| sink(HostLogger { cb, env })));
        l.status(
            Level::Error,
            "fmi3InstantiateScheduledExecution: this FMU supports co-simulation only",
        );
    });
    std::ptr::null_mut()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: Fmi3String,
    token: Fmi3String,
    resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    event_mode_used: Fmi3Boolean,
    _early_return_allowed: Fmi3Boolean,
    _required: *const Fmi3ValueReference,
    _n_required: usize,
    env: Fmi3InstanceEnvironment,
    log: Fmi3LogMessageCallback,
    _intermediate: Fmi3IntermediateUpdateCallback,
) -> Fmi3Instance {
    catch_unwind(|| {
        let logger = Logger::new(logging_on, log.map(|cb| sink(HostLogger { cb, env })));
        let Some(name) = cstr(instance_name).filter(|s| !s.is_empty()) else {
            logger.status(Level::Error, "fmi3InstantiateCoSimulation: instanceName is null or empty");
            return std::ptr::null_mut();
        };
        let Some(token) = cstr(token) else {
            logger.status(Level::Error, "fmi3InstantiateCoSimulation: instantiationToken is null");
            return std::ptr::null_mut();
        };
        // FMI 3 passes a native path; only scene FMUs read from it.
        let res = cstr(resource_path).map(std::path::PathBuf::from);
        let (info, token) = match model::for_token(token, 3, res.as_deref(), "instantiationToken") {
            Ok(x) => x,
            Err(m) => {
                logger.status(Level::Error, &format!("fmi3InstantiateCoSimulation: {m}"));
                return std::ptr::null_mut();
            }
        };
        let core = Core::new(info, token, 3, name.to_string(), logger, res);
        Box::into_raw(Box::new(Instance {
            magic: MAGIC,
            core,
            phase: Instantiated,
            event_mode_used,
        })) as Fmi3Instance
    })
    .unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(c: Fmi3Instance) {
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
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: Fmi3Instance,
    _tol_defined: Fmi3Boolean,
    _tol: f64,
    start: f64,
    stop_defined: Fmi3Boolean,
    stop: f64,
) -> Fmi3Status {
    with(c, "fmi3EnterInitializationMode", |inst| {
        inst.require(&[Instantiated])?;
        if !start.is_finite() {
            return error(format!("startTime {start} is not finite"));
        }
        if stop_defined && (stop.is_nan() || stop < start) {
            return error(format!("stopTime {stop} is before startTime {start}"));
        }
        inst.core.time = start;
        inst.core.values.put(0, Value::Real(start));
        inst.phase = InitializationMode;
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Fmi3Instance) -> Fmi3Status {
    with(c, "fmi3ExitInitializationMode", |inst| {
        inst.require(&[InitializationMode])?;
        let core = &mut inst.core;
        core.model
            .initialize(&mut core.values, &core.log)
            .map_err(|e| Failure::Error(e.to_string()))?;
        core.initialized = true;
        inst.phase = if inst.event_mode_used { EventMode } else { StepMode };
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(c: Fmi3Instance) -> Fmi3Status {
    with(c, "fmi3EnterEventMode", |inst| {
        inst.require(&[StepMode])?;
        if !inst.event_mode_used {
            return error("event mode was not requested at instantiation (eventModeUsed = false)");
        }
        inst.phase = EventMode;
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(c: Fmi3Instance) -> Fmi3Status {
    with(c, "fmi3Terminate", |inst| {
        inst.require(&[EventMode, StepMode, StepDiscarded])?;
        inst.phase = Terminated;
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(c: Fmi3Instance) -> Fmi3Status {
    with(c, "fmi3Reset", |inst| {
        inst.core.reset();
        inst.phase = Instantiated;
        Ok(Fmi3Status::Ok)
    })
}

/// Getters: every value reference's values, flattened; nValues must match.
unsafe fn get<T>(
    c: Fmi3Instance,
    func: &str,
    vr: *const u32,
    n: usize,
    out: *mut T,
    n_values: usize,
    tys: &[VarType],
    tn: &str,
    conv: impl Fn(&Value, &mut Instance, &mut Vec<T>),
) -> Fmi3Status {
    with(c, func, |inst| {
        inst.require(READABLE)?;
        if n == 0 {
            return Ok(Fmi3Status::Ok);
        }
        if vr.is_null() || (n_values > 0 && out.is_null()) {
            return error("null valueReferences or values array");
        }
        let mut vals = Vec::with_capacity(n);
        let mut total = 0usize;
        for i in 0..n {
            let r = *vr.add(i);
            let var = inst.core.typed(r, tys, tn)?;
            if var.causality == Causality::Structural && inst.phase == ConfigurationMode {
                // readable there
            }
            total += inst.core.len_of(var);
            vals.push(inst.core.get(r, tys, tn)?.clone());
        }
        if total != n_values {
            return error(format!("nValues = {n_values}, but the value references hold {total} values"));
        }
        if tn == "String" {
            inst.core.string_buffer.clear();
        }
        let mut flat = Vec::with_capacity(total);
        for v in &vals {
            conv(v, inst, &mut flat);
        }
        if flat.len() != total {
            return error(format!("array values not yet computed ({} of {total})", flat.len()));
        }
        for (i, x) in flat.into_iter().enumerate() {
            out.add(i).write(x);
        }
        Ok(Fmi3Status::Ok)
    })
}

unsafe fn set<T: Copy>(
    c: Fmi3Instance,
    func: &str,
    vr: *const u32,
    n: usize,
    vals: *const T,
    n_values: usize,
    tys: &[VarType],
    tn: &str,
    conv: impl Fn(T) -> Outcome<Value>,
) -> Fmi3Status {
    with(c, func, |inst| {
        inst.require(SETTABLE)?;
        if n == 0 {
            return Ok(Fmi3Status::Ok);
        }
        if vr.is_null() || vals.is_null() {
            return error("null valueReferences or values array");
        }
        if n_values != n {
            return error(format!("nValues = {n_values} for {n} scalar value references"));
        }
        for i in 0..n {
            let v = conv(*vals.add(i))?;
            let phase = inst.phase;
            inst.core.set(*vr.add(i), v, tys, tn, |var| settable_in(phase, var))?;
        }
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(c: Fmi3Instance, vr: *const u32, n: usize, values: *mut f64, nv: usize) -> Fmi3Status {
    get(
        c,
        "fmi3GetFloat64",
        vr,
        n,
        values,
        nv,
        &[VarType::Real],
        "Float64",
        |v, _, out| match v {
            Value::Real(x) => out.push(*x),
            Value::Reals(xs) => out.extend_from_slice(xs),
            _ => {}
        },
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(c: Fmi3Instance, vr: *const u32, n: usize, values: *mut i32, nv: usize) -> Fmi3Status {
    get(c, "fmi3GetInt32", vr, n, values, nv, &[VarType::Integer], "Int32", |v, _, out| {
        if let Value::Int(x) = v {
            out.push((*x).clamp(i32::MIN as i64, i32::MAX as i64) as i32)
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt64(c: Fmi3Instance, vr: *const u32, n: usize, values: *mut u64, nv: usize) -> Fmi3Status {
    get(c, "fmi3GetUInt64", vr, n, values, nv, &[VarType::Count], "UInt64", |v, _, out| {
        if let Value::Int(x) = v {
            out.push((*x).max(0) as u64)
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(c: Fmi3Instance, vr: *const u32, n: usize, values: *mut bool, nv: usize) -> Fmi3Status {
    get(
        c,
        "fmi3GetBoolean",
        vr,
        n,
        values,
        nv,
        &[VarType::Boolean],
        "Boolean",
        |v, _, out| {
            if let Value::Bool(x) = v {
                out.push(*x)
            }
        },
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(c: Fmi3Instance, vr: *const u32, n: usize, values: *mut Fmi3String, nv: usize) -> Fmi3Status {
    get(
        c,
        "fmi3GetString",
        vr,
        n,
        values,
        nv,
        &[VarType::String],
        "String",
        |v, inst, out| {
            if let Value::Str(s) = v {
                inst.core.string_buffer.push(CString::new(s.as_str()).unwrap_or_default());
                out.push(inst.core.string_buffer.last().expect("pushed").as_ptr());
            }
        },
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(c: Fmi3Instance, vr: *const u32, n: usize, values: *const f64, nv: usize) -> Fmi3Status {
    set(c, "fmi3SetFloat64", vr, n, values, nv, &[VarType::Real], "Float64", |x| {
        Ok(Value::Real(x))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(c: Fmi3Instance, vr: *const u32, n: usize, values: *const i32, nv: usize) -> Fmi3Status {
    set(c, "fmi3SetInt32", vr, n, values, nv, &[VarType::Integer], "Int32", |x| {
        Ok(Value::Int(x as i64))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt64(c: Fmi3Instance, vr: *const u32, n: usize, values: *const u64, nv: usize) -> Fmi3Status {
    set(c, "fmi3SetUInt64", vr, n, values, nv, &[VarType::Count], "UInt64", |x| {
        i64::try_from(x)
            .map(Value::Int)
            .map_err(|_| Failure::Error(format!("UInt64 value {x} is out of range")))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(c: Fmi3Instance, vr: *const u32, n: usize, values: *const bool, nv: usize) -> Fmi3Status {
    // read as bytes: a C bool other than 0/1 must not become an invalid Rust bool
    set(
        c,
        "fmi3SetBoolean",
        vr,
        n,
        values as *const u8,
        nv,
        &[VarType::Boolean],
        "Boolean",
        |x| Ok(Value::Bool(x != 0)),
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(c: Fmi3Instance, vr: *const u32, n: usize, values: *const Fmi3String, nv: usize) -> Fmi3Status {
    set(
        c,
        "fmi3SetString",
        vr,
        n,
        values,
        nv,
        &[VarType::String],
        "String",
        |p| match cstr(p) {
            Some(s) => Ok(Value::Str(s.to_string())),
            None => error("string value is null or not UTF-8"),
        },
    )
}

/// Types the models have no variables of: any value reference is unknown.
macro_rules! no_variables_of_type {
    ($get:ident, $set:ident, $t:ty) => {
        #[no_mangle]
        pub unsafe extern "C" fn $get(c: Fmi3Instance, vr: *const u32, n: usize, _values: *mut $t, _nv: usize) -> Fmi3Status {
            with(c, stringify!($get), |inst| {
                inst.require(READABLE)?;
                if n == 0 {
                    return Ok(Fmi3Status::Ok);
                }
                if vr.is_null() {
                    return error("null valueReferences");
                }
                error(format!("value reference {} is not a variable of this type", *vr))
            })
        }
        #[no_mangle]
        pub unsafe extern "C" fn $set(c: Fmi3Instance, vr: *const u32, n: usize, _values: *const $t, _nv: usize) -> Fmi3Status {
            with(c, stringify!($set), |inst| {
                inst.require(SETTABLE)?;
                if n == 0 {
                    return Ok(Fmi3Status::Ok);
                }
                if vr.is_null() {
                    return error("null valueReferences");
                }
                error(format!("value reference {} is not a variable of this type", *vr))
            })
        }
    };
}

no_variables_of_type!(fmi3GetFloat32, fmi3SetFloat32, f32);
no_variables_of_type!(fmi3GetInt8, fmi3SetInt8, i8);
no_variables_of_type!(fmi3GetUInt8, fmi3SetUInt8, u8);
no_variables_of_type!(fmi3GetInt16, fmi3SetInt16, i16);
no_variables_of_type!(fmi3GetUInt16, fmi3SetUInt16, u16);
no_variables_of_type!(fmi3GetUInt32, fmi3SetUInt32, u32);
no_variables_of_type!(fmi3GetInt64, fmi3SetInt64, i64);

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    c: Fmi3Instance,
    vr: *const u32,
    n: usize,
    _sizes: *mut usize,
    _values: *mut Fmi3Binary,
    _nv: usize,
) -> Fmi3Status {
    with(c, "fmi3GetBinary", |inst| {
        inst.require(READABLE)?;
        if n == 0 {
            return Ok(Fmi3Status::Ok);
        }
        if vr.is_null() {
            return error("null valueReferences");
        }
        error(format!("value reference {} is not a Binary variable", *vr))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    c: Fmi3Instance,
    vr: *const u32,
    n: usize,
    _sizes: *const usize,
    _values: *const Fmi3Binary,
    _nv: usize,
) -> Fmi3Status {
    with(c, "fmi3SetBinary", |inst| {
        inst.require(SETTABLE)?;
        if n == 0 {
            return Ok(Fmi3Status::Ok);
        }
        if vr.is_null() {
            return error("null valueReferences");
        }
        error(format!("value reference {} is not a Binary variable", *vr))
    })
}

macro_rules! unsupported {
    ($name:ident ( $($arg:ident : $t:ty),* ), $why:expr) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Fmi3Instance, $($arg: $t),*) -> Fmi3Status {
            $(let _ = $arg;)*
            with(c, stringify!($name), |_inst| error(concat!("not supported: ", $why)))
        }
    };
}

unsupported!(fmi3GetClock(vr: *const u32, n: usize, v: *mut bool), "the model has no clocks");
unsupported!(fmi3SetClock(vr: *const u32, n: usize, v: *const bool), "the model has no clocks");
unsupported!(fmi3GetIntervalDecimal(vr: *const u32, n: usize, i: *mut f64, q: *mut i32), "the model has no clocks");
unsupported!(fmi3GetIntervalFraction(vr: *const u32, n: usize, c2: *mut u64, r: *mut u64, q: *mut i32), "the model has no clocks");
unsupported!(fmi3GetShiftDecimal(vr: *const u32, n: usize, s: *mut f64), "the model has no clocks");
unsupported!(fmi3GetShiftFraction(vr: *const u32, n: usize, c2: *mut u64, r: *mut u64), "the model has no clocks");
unsupported!(fmi3SetIntervalDecimal(vr: *const u32, n: usize, i: *const f64), "the model has no clocks");
unsupported!(fmi3SetIntervalFraction(vr: *const u32, n: usize, c2: *const u64, r: *const u64), "the model has no clocks");
unsupported!(fmi3SetShiftDecimal(vr: *const u32, n: usize, s: *const f64), "the model has no clocks");
unsupported!(fmi3SetShiftFraction(vr: *const u32, n: usize, c2: *const u64, r: *const u64), "the model has no clocks");
unsupported!(fmi3ActivateModelPartition(vr: u32, t: f64), "scheduled execution");
unsupported!(fmi3EnterContinuousTimeMode(), "model exchange");
unsupported!(fmi3CompletedIntegratorStep(no_prior: bool, enter: *mut bool, term: *mut bool), "model exchange");
unsupported!(fmi3SetTime(t: f64), "model exchange");
unsupported!(fmi3SetContinuousStates(x: *const f64, n: usize), "model exchange");
unsupported!(fmi3GetContinuousStateDerivatives(x: *mut f64, n: usize), "model exchange");
unsupported!(fmi3GetEventIndicators(x: *mut f64, n: usize), "model exchange");
unsupported!(fmi3GetContinuousStates(x: *mut f64, n: usize), "model exchange");
unsupported!(fmi3GetNominalsOfContinuousStates(x: *mut f64, n: usize), "model exchange");
unsupported!(fmi3GetNumberOfEventIndicators(n: *mut usize), "model exchange");
unsupported!(fmi3GetNumberOfContinuousStates(n: *mut usize), "model exchange");
unsupported!(
    fmi3GetAdjointDerivative(u: *const u32, nu: usize, k: *const u32, nk: usize, s: *const f64, ns: usize, o: *mut f64, no: usize),
    "providesAdjointDerivatives=\"false\"; use fmi3GetDirectionalDerivative"
);
unsupported!(fmi3GetOutputDerivatives(vr: *const u32, n: usize, o: *const i32, v: *mut f64, nv: usize), "maxOutputDerivativeOrder=\"0\"");

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: Fmi3Instance) -> Fmi3Status {
    with(c, "fmi3EnterConfigurationMode", |inst| {
        if inst.phase == StepMode || inst.phase == EventMode {
            return error("reconfiguration is not supported: the structural parameters are fixed");
        }
        inst.require(&[Instantiated])?;
        inst.phase = ConfigurationMode;
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: Fmi3Instance) -> Fmi3Status {
    with(c, "fmi3ExitConfigurationMode", |inst| {
        inst.require(&[ConfigurationMode])?;
        inst.phase = Instantiated;
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: Fmi3Instance) -> Fmi3Status {
    with(c, "fmi3EvaluateDiscreteStates", |inst| {
        inst.require(&[EventMode, StepMode])?;
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    c: Fmi3Instance,
    need: *mut bool,
    term: *mut bool,
    nominals: *mut bool,
    values: *mut bool,
    next_defined: *mut bool,
    next: *mut f64,
) -> Fmi3Status {
    with(c, "fmi3UpdateDiscreteStates", |inst| {
        inst.require(&[EventMode])?;
        // no discrete states, no events: nothing ever needs an update
        for p in [need, term, nominals, values, next_defined] {
            if !p.is_null() {
                *p = false;
            }
        }
        if !next.is_null() {
            *next = 0.0;
        }
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(c: Fmi3Instance) -> Fmi3Status {
    with(c, "fmi3EnterStepMode", |inst| {
        inst.require(&[EventMode])?;
        inst.phase = StepMode;
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    c: Fmi3Instance,
    t: f64,
    h: f64,
    _no_prior: bool,
    event_needed: *mut bool,
    terminate: *mut bool,
    early: *mut bool,
    last: *mut f64,
) -> Fmi3Status {
    with(c, "fmi3DoStep", |inst| {
        inst.require(&[StepMode])?;
        if event_needed.is_null() || terminate.is_null() || early.is_null() || last.is_null() {
            return error("null output argument (eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime)");
        }
        *event_needed = false;
        *early = false;
        *terminate = false;
        *last = inst.core.time;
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
                core.values.put(0, Value::Real(core.time));
                *last = core.time;
                Ok(Fmi3Status::Ok)
            }
            Err(crate::model::ModelError::Discard(m)) => {
                inst.phase = StepDiscarded;
                *terminate = true;
                *last = t;
                Err(Failure::Discard(format!(
                    "{m}; state kept at t = {t} (lastSuccessfulTime), terminateSimulation = true"
                )))
            }
            Err(e) => Err(e.into()),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(c: Fmi3Instance, vr: u32, n: *mut usize) -> Fmi3Status {
    with(c, "fmi3GetNumberOfVariableDependencies", |inst| {
        inst.require(&[InitializationMode, EventMode, StepMode, StepDiscarded, Terminated])?;
        if n.is_null() {
            return error("nDependencies is null");
        }
        let v = inst.core.variable(vr)?;
        *n = v.depends_on.len();
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    c: Fmi3Instance,
    vr: u32,
    elem_dep: *mut usize,
    independents: *mut u32,
    elem_ind: *mut usize,
    kinds: *mut i32,
    n: usize,
) -> Fmi3Status {
    with(c, "fmi3GetVariableDependencies", |inst| {
        inst.require(&[InitializationMode, EventMode, StepMode, StepDiscarded, Terminated])?;
        let v = inst.core.variable(vr)?;
        if n != v.depends_on.len() {
            return error(format!("nDependencies = {n}, {} has {}", v.name, v.depends_on.len()));
        }
        if n > 0 && (elem_dep.is_null() || independents.is_null() || elem_ind.is_null() || kinds.is_null()) {
            return error("null output array");
        }
        for (i, d) in v.depends_on.iter().enumerate() {
            *elem_dep.add(i) = 0;
            *independents.add(i) = *d;
            *elem_ind.add(i) = 0;
            *kinds.add(i) = 5; // fmi3Dependent
        }
        Ok(Fmi3Status::Ok)
    })
}

unsafe fn saved<'a>(p: Fmi3FmuState) -> Outcome<&'a SavedState> {
    if p.is_null() {
        return error("FMUState is null");
    }
    let s = &*(p as *const SavedState);
    if s.magic != STATE_MAGIC {
        return error("FMUState is not a state of this FMU");
    }
    Ok(s)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    with(c, "fmi3GetFMUState", |inst| {
        inst.require(ANY_BUT_ERROR)?;
        if state.is_null() {
            return error("FMUState pointer is null");
        }
        let s = SavedState {
            magic: STATE_MAGIC,
            state: inst.core.save(inst.phase as u32),
        };
        if !(*state).is_null() {
            let old = &mut *(*state as *mut SavedState);
            if old.magic != STATE_MAGIC {
                return error("*FMUState is neither null nor a state of this FMU");
            }
            *old = s;
        } else {
            *state = Box::into_raw(Box::new(s)) as Fmi3FmuState;
        }
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(c: Fmi3Instance, state: Fmi3FmuState) -> Fmi3Status {
    with(c, "fmi3SetFMUState", |inst| {
        inst.require(ANY_BUT_ERROR)?;
        let s = saved(state)?;
        let p = inst.core.restore(&s.state)?;
        inst.phase = Phase::from_u32(p).unwrap_or(Instantiated);
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    with(c, "fmi3FreeFMUState", |_inst| {
        if state.is_null() {
            return error("FMUState pointer is null");
        }
        if (*state).is_null() {
            return Ok(Fmi3Status::Ok);
        }
        saved(*state)?;
        let mut b = Box::from_raw(*state as *mut SavedState);
        b.magic = 0;
        drop(b);
        *state = std::ptr::null_mut();
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(c: Fmi3Instance, state: Fmi3FmuState, size: *mut usize) -> Fmi3Status {
    with(c, "fmi3SerializedFMUStateSize", |inst| {
        inst.require(ANY_BUT_ERROR)?;
        if size.is_null() {
            return error("size pointer is null");
        }
        *size = inst.core.serialize(&saved(state)?.state).len();
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(c: Fmi3Instance, state: Fmi3FmuState, bytes: *mut u8, size: usize) -> Fmi3Status {
    with(c, "fmi3SerializeFMUState", |inst| {
        inst.require(ANY_BUT_ERROR)?;
        let b = inst.core.serialize(&saved(state)?.state);
        if bytes.is_null() {
            return error("serializedState is null");
        }
        if size < b.len() {
            return error(format!("buffer of {size} bytes is smaller than the state ({} bytes)", b.len()));
        }
        std::ptr::copy_nonoverlapping(b.as_ptr(), bytes, b.len());
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(c: Fmi3Instance, bytes: *const u8, size: usize, state: *mut Fmi3FmuState) -> Fmi3Status {
    with(c, "fmi3DeserializeFMUState", |inst| {
        inst.require(ANY_BUT_ERROR)?;
        if bytes.is_null() || state.is_null() {
            return error("serializedState or FMUState pointer is null");
        }
        let st = inst
            .core
            .deserialize(std::slice::from_raw_parts(bytes, size), |p| Phase::from_u32(p).is_some())?;
        if !(*state).is_null() {
            saved(*state)?;
            drop(Box::from_raw(*state as *mut SavedState));
        }
        *state = Box::into_raw(Box::new(SavedState {
            magic: STATE_MAGIC,
            state: st,
        })) as Fmi3FmuState;
        Ok(Fmi3Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    c: Fmi3Instance,
    unknowns: *const u32,
    n_unknowns: usize,
    knowns: *const u32,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> Fmi3Status {
    with(c, "fmi3GetDirectionalDerivative", |inst| {
        inst.require(&[EventMode, StepMode, StepDiscarded, Terminated])?;
        if n_seed != n_knowns || n_sensitivity != n_unknowns {
            return error(format!("nSeed ({n_seed}) must equal nKnowns ({n_knowns}) and nSensitivity ({n_sensitivity}) nUnknowns ({n_unknowns}) for scalar variables"));
        }
        if n_unknowns == 0 {
            return Ok(Fmi3Status::Ok);
        }
        if unknowns.is_null() || sensitivity.is_null() || (n_knowns > 0 && (knowns.is_null() || seed.is_null())) {
            return error("null array argument");
        }
        let u = std::slice::from_raw_parts(unknowns, n_unknowns);
        let (k, s) = if n_knowns == 0 {
            (&[][..], &[][..])
        } else {
            (
                std::slice::from_raw_parts(knowns, n_knowns),
                std::slice::from_raw_parts(seed, n_seed),
            )
        };
        let mut out = vec![0.0; n_unknowns];
        inst.core.directional_derivative(u, k, s, &mut out)?;
        std::ptr::copy_nonoverlapping(out.as_ptr(), sensitivity, n_unknowns);
        Ok(Fmi3Status::Ok)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_inside_an_entry_is_caught_and_returns_error() {
        let info = model::find("hotpress_chain").unwrap();
        let token = CString::new(crate::model_description::token(info, 3)).unwrap();
        unsafe {
            let c = fmi3InstantiateCoSimulation(
                c"p".as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                None,
                None,
            );
            let s = with(c, "fmi3Test", |_| -> Outcome<Fmi3Status> { panic!("boom") });
            assert_eq!(s, Fmi3Status::Error);
            assert_eq!((*(c as *mut Instance)).phase, Error);
            assert_eq!(fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0), Fmi3Status::Error);
            assert_eq!(fmi3Reset(c), Fmi3Status::Ok);
            fmi3FreeInstance(c);
        }
    }
}
