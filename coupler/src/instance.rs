//! The safe instance type over the raw FMI 2.0 / 3.0 calls: one API for
//! both versions (FMI 2.0 Real/Integer/Boolean map to FMI 3.0
//! Float64/Int32/Boolean), every status checked.

use std::ffi::{c_void, CStr, CString};
use std::ptr;
use std::sync::Arc;

use crate::error::{Error, Status};
use crate::ffi2::{self, fmi2CallbackFunctions};
use crate::ffi3;
use crate::fmu::{file_uri, Api, Fmu};
use crate::logger::{self, LogSink};
use crate::model_description::{VarType, Variable};

/// A saved FMU state (fmi2FMUstate / fmi3FMUState). Free it with
/// `Instance::free_state`; the FMU releases any left at fmiFreeInstance.
#[derive(Debug)]
pub struct FmuState(*mut c_void);

/// What fmi3DoStep reports besides its status (FMI 2.0: all false).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepOutcome {
    pub terminate_requested: bool,
    pub early_return: bool,
    pub last_successful_time: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Instantiated,
    Initializing,
    Stepping,
    Terminated,
    /// After Error: only freeing is allowed.
    Failed,
    /// After Fatal: no call at all is allowed, not even freeing.
    Fatal,
}

pub struct Instance {
    fmu: Arc<Fmu>,
    raw: *mut c_void,
    /// Boxed so its address (the FMU's environment pointer) is stable; it
    /// must outlive `raw`, which Drop guarantees by freeing `raw` first.
    sink: Box<LogSink>,
    /// FMI 2.0 keeps a pointer to the callbacks for the instance's life.
    _callbacks: Option<Box<fmi2CallbackFunctions>>,
    phase: Phase,
    experiment: Experiment,
}

#[derive(Debug, Clone, Copy)]
struct Experiment {
    start: f64,
    stop: Option<f64>,
    tolerance: Option<f64>,
}

impl Instance {
    /// Instantiates a co-simulation instance named `name`.
    pub fn new(fmu: &Arc<Fmu>, name: &str, logging_on: bool) -> Result<Instance, Error> {
        let c_name = cstring(name)?;
        let c_guid = cstring(&fmu.md.guid)?;
        let sink = Box::new(match &fmu.api {
            Api::V2(_) => LogSink::new_fmi2(name, fmu.clone()),
            Api::V3(_) => LogSink::new(name),
        });
        let env = &*sink as *const LogSink as *mut c_void;
        let resources = fmu.dir().join("resources");
        let (raw, callbacks, function) = match &fmu.api {
            Api::V2(api) => {
                let callbacks = Box::new(fmi2CallbackFunctions {
                    logger: Some(logger::hotpress_coupler_fmi2_logger),
                    allocateMemory: Some(logger::fmi2_allocate),
                    freeMemory: Some(logger::fmi2_free),
                    stepFinished: None,
                    componentEnvironment: env,
                });
                let location = cstring(&file_uri(&resources))?;
                // SAFETY: all pointers are valid for the call; callbacks and
                // sink outlive the instance (see Drop).
                let raw = unsafe {
                    (api.fmi2Instantiate)(
                        c_name.as_ptr(),
                        ffi2::fmi2CoSimulation,
                        c_guid.as_ptr(),
                        location.as_ptr(),
                        &*callbacks,
                        ffi2::fmi2False,
                        if logging_on { ffi2::fmi2True } else { ffi2::fmi2False },
                    )
                };
                (raw, Some(callbacks), "fmi2Instantiate")
            }
            Api::V3(api) => {
                // FMI 3.0 wants a native path ending in a separator.
                let mut path = resources.display().to_string();
                path.push('/');
                let location = cstring(&path)?;
                // SAFETY: as above.
                let raw = unsafe {
                    (api.fmi3InstantiateCoSimulation)(
                        c_name.as_ptr(),
                        c_guid.as_ptr(),
                        location.as_ptr(),
                        false,
                        logging_on,
                        false,
                        false,
                        ptr::null(),
                        0,
                        env,
                        Some(logger::fmi3_log_message),
                        None,
                    )
                };
                (raw, None, "fmi3InstantiateCoSimulation")
            }
        };
        if raw.is_null() {
            return Err(Error::InstantiateFailed {
                function,
                instance: name.to_string(),
                log: sink.snapshot(),
            });
        }
        Ok(Instance {
            fmu: fmu.clone(),
            raw,
            sink,
            _callbacks: callbacks,
            phase: Phase::Instantiated,
            experiment: Experiment {
                start: 0.0,
                stop: None,
                tolerance: None,
            },
        })
    }

    pub fn fmu(&self) -> &Arc<Fmu> {
        &self.fmu
    }

    pub fn name(&self) -> &str {
        &self.sink.instance_name
    }

    /// The FMU's log so far (bounded, oldest first).
    pub fn log(&self) -> Vec<String> {
        self.sink.snapshot()
    }

    /// A mark in the FMU's log: [`Instance::log_since`] returns what came after it.
    pub fn log_mark(&self) -> usize {
        self.sink.pushed()
    }

    /// The FMU's messages since `mark` (at most the last 200), oldest first.
    pub fn log_since(&self, mark: usize) -> Vec<String> {
        self.sink.since(mark)
    }

    /// fmi2SetDebugLogging / fmi3SetDebugLogging: with no categories `on`
    /// applies to all of them, else only to the named ones.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), Error> {
        self.usable()?;
        let names = categories.iter().map(|c| cstring(c)).collect::<Result<Vec<CString>, Error>>()?;
        let ptrs: Vec<*const std::ffi::c_char> = names.iter().map(|c| c.as_ptr()).collect();
        let (name, s) = match &self.fmu.api {
            // SAFETY: ptrs holds ptrs.len() C strings that outlive the call.
            Api::V2(api) => ("fmi2SetDebugLogging", unsafe {
                (api.fmi2SetDebugLogging)(
                    self.raw,
                    if on { ffi2::fmi2True } else { ffi2::fmi2False },
                    ptrs.len(),
                    ptrs.as_ptr(),
                )
            }),
            // SAFETY: as above.
            Api::V3(api) => ("fmi3SetDebugLogging", unsafe {
                (api.fmi3SetDebugLogging)(self.raw, on, ptrs.len(), ptrs.as_ptr())
            }),
        };
        self.check(name, s)
    }

    fn check(&mut self, function: &'static str, code: i32) -> Result<(), Error> {
        match Status::from_code(code) {
            None => Ok(()),
            Some(Status::Warning) => {
                log::warn!("{}: {function} returned Warning", self.name());
                Ok(())
            }
            Some(status) => {
                match status {
                    Status::Fatal => self.phase = Phase::Fatal,
                    Status::Error | Status::Other(_) => self.phase = Phase::Failed,
                    _ => {}
                }
                Err(Error::Fmi {
                    function,
                    status,
                    instance: self.name().to_string(),
                    log: self.sink.snapshot(),
                })
            }
        }
    }

    fn usable(&self) -> Result<(), Error> {
        match self.phase {
            Phase::Failed | Phase::Fatal => Err(Error::Usage(format!(
                "instance {:?} failed earlier and cannot be used",
                self.name()
            ))),
            _ => Ok(()),
        }
    }

    /// Start time, optional stop time and tolerance (FMI 2.0
    /// fmi2SetupExperiment; FMI 3.0 passes them on entering initialisation).
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>, tolerance: Option<f64>) -> Result<(), Error> {
        self.usable()?;
        self.experiment = Experiment { start, stop, tolerance };
        if let Api::V2(api) = &self.fmu.api {
            let f = api.fmi2SetupExperiment;
            // SAFETY: raw is a live instance.
            let s = unsafe {
                f(
                    self.raw,
                    tolerance.is_some() as i32,
                    tolerance.unwrap_or(0.0),
                    start,
                    stop.is_some() as i32,
                    stop.unwrap_or(0.0),
                )
            };
            self.check("fmi2SetupExperiment", s)?;
        }
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), Error> {
        self.usable()?;
        let e = self.experiment;
        let (name, s) = match &self.fmu.api {
            // SAFETY: raw is a live instance.
            Api::V2(api) => ("fmi2EnterInitializationMode", unsafe {
                (api.fmi2EnterInitializationMode)(self.raw)
            }),
            Api::V3(api) => ("fmi3EnterInitializationMode", unsafe {
                (api.fmi3EnterInitializationMode)(
                    self.raw,
                    e.tolerance.is_some(),
                    e.tolerance.unwrap_or(0.0),
                    e.start,
                    e.stop.is_some(),
                    e.stop.unwrap_or(0.0),
                )
            }),
        };
        self.check(name, s)?;
        self.phase = Phase::Initializing;
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), Error> {
        self.usable()?;
        let (name, s) = match &self.fmu.api {
            // SAFETY: raw is a live instance.
            Api::V2(api) => ("fmi2ExitInitializationMode", unsafe { (api.fmi2ExitInitializationMode)(self.raw) }),
            Api::V3(api) => ("fmi3ExitInitializationMode", unsafe { (api.fmi3ExitInitializationMode)(self.raw) }),
        };
        self.check(name, s)?;
        // Instantiated with eventModeUsed = false, an FMI 3.0 FMU is now in
        // Step Mode, like an FMI 2.0 one.
        self.phase = Phase::Stepping;
        Ok(())
    }

    /// Setup, enter and exit initialisation in one go.
    pub fn initialize(&mut self, start: f64, stop: Option<f64>) -> Result<(), Error> {
        self.setup_experiment(start, stop, None)?;
        self.enter_initialization_mode()?;
        self.exit_initialization_mode()
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), Error> {
        assert_eq!(vrs.len(), out.len(), "one value per value reference");
        self.usable()?;
        let (name, s) = match &self.fmu.api {
            // SAFETY: vrs and out hold vrs.len() elements each.
            Api::V2(api) => ("fmi2GetReal", unsafe {
                (api.fmi2GetReal)(self.raw, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
            }),
            Api::V3(api) => ("fmi3GetFloat64", unsafe {
                (api.fmi3GetFloat64)(self.raw, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
            }),
        };
        self.check(name, s)
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Error> {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        self.usable()?;
        let (name, s) = match &self.fmu.api {
            // SAFETY: vrs and values hold vrs.len() elements each.
            Api::V2(api) => ("fmi2SetReal", unsafe {
                (api.fmi2SetReal)(self.raw, vrs.as_ptr(), vrs.len(), values.as_ptr())
            }),
            Api::V3(api) => ("fmi3SetFloat64", unsafe {
                (api.fmi3SetFloat64)(self.raw, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len())
            }),
        };
        self.check(name, s)
    }

    /// FMI 2.0 Integer / FMI 3.0 Int32.
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), Error> {
        assert_eq!(vrs.len(), out.len(), "one value per value reference");
        self.usable()?;
        let (name, s) = match &self.fmu.api {
            // SAFETY: sizes as asserted.
            Api::V2(api) => ("fmi2GetInteger", unsafe {
                (api.fmi2GetInteger)(self.raw, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
            }),
            Api::V3(api) => ("fmi3GetInt32", unsafe {
                (api.fmi3GetInt32)(self.raw, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
            }),
        };
        self.check(name, s)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), Error> {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        self.usable()?;
        let (name, s) = match &self.fmu.api {
            // SAFETY: sizes as asserted.
            Api::V2(api) => ("fmi2SetInteger", unsafe {
                (api.fmi2SetInteger)(self.raw, vrs.as_ptr(), vrs.len(), values.as_ptr())
            }),
            Api::V3(api) => ("fmi3SetInt32", unsafe {
                (api.fmi3SetInt32)(self.raw, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len())
            }),
        };
        self.check(name, s)
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<(), Error> {
        assert_eq!(vrs.len(), out.len(), "one value per value reference");
        self.usable()?;
        let (name, s) = match &self.fmu.api {
            Api::V2(api) => {
                let mut ints = vec![0i32; vrs.len()];
                // SAFETY: sizes as asserted.
                let s = unsafe { (api.fmi2GetBoolean)(self.raw, vrs.as_ptr(), vrs.len(), ints.as_mut_ptr()) };
                for (o, i) in out.iter_mut().zip(&ints) {
                    *o = *i != 0;
                }
                ("fmi2GetBoolean", s)
            }
            Api::V3(api) => {
                // Read as bytes: a misbehaving FMU could write a value other
                // than 0/1, which would be undefined behaviour as `bool`.
                let mut bytes = vec![0u8; vrs.len()];
                let get: ffi3::fmi3GetTYPE<u8> =
                    // SAFETY: bool and u8 have the same size and ABI.
                    unsafe { std::mem::transmute(api.fmi3GetBoolean) };
                // SAFETY: sizes as asserted.
                let s = unsafe { get(self.raw, vrs.as_ptr(), vrs.len(), bytes.as_mut_ptr(), bytes.len()) };
                for (o, b) in out.iter_mut().zip(&bytes) {
                    *o = *b != 0;
                }
                ("fmi3GetBoolean", s)
            }
        };
        self.check(name, s)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), Error> {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        self.usable()?;
        let (name, s) = match &self.fmu.api {
            Api::V2(api) => {
                let ints: Vec<i32> = values.iter().map(|&b| b as i32).collect();
                // SAFETY: sizes as asserted.
                ("fmi2SetBoolean", unsafe {
                    (api.fmi2SetBoolean)(self.raw, vrs.as_ptr(), vrs.len(), ints.as_ptr())
                })
            }
            // SAFETY: sizes as asserted.
            Api::V3(api) => ("fmi3SetBoolean", unsafe {
                (api.fmi3SetBoolean)(self.raw, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len())
            }),
        };
        self.check(name, s)
    }

    pub fn get_string(&mut self, vr: u32) -> Result<String, Error> {
        self.usable()?;
        let mut p: *const std::ffi::c_char = ptr::null();
        let (name, s) = match &self.fmu.api {
            // SAFETY: one value reference, one out pointer.
            Api::V2(api) => ("fmi2GetString", unsafe { (api.fmi2GetString)(self.raw, &vr, 1, &mut p) }),
            Api::V3(api) => ("fmi3GetString", unsafe { (api.fmi3GetString)(self.raw, &vr, 1, &mut p, 1) }),
        };
        self.check(name, s)?;
        if p.is_null() {
            return Ok(String::new());
        }
        // SAFETY: the FMU returns a C string valid until its next call.
        Ok(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }

    pub fn set_string(&mut self, vr: u32, value: &str) -> Result<(), Error> {
        self.usable()?;
        let c = cstring(value)?;
        let p = c.as_ptr();
        let (name, s) = match &self.fmu.api {
            // SAFETY: one value reference, one string.
            Api::V2(api) => ("fmi2SetString", unsafe { (api.fmi2SetString)(self.raw, &vr, 1, &p) }),
            Api::V3(api) => ("fmi3SetString", unsafe { (api.fmi3SetString)(self.raw, &vr, 1, &p, 1) }),
        };
        self.check(name, s)
    }

    /// Reads any numeric or boolean scalar as f64 (booleans 0/1), the way a
    /// result table stores it.
    pub fn get_as_f64(&mut self, v: &Variable) -> Result<f64, Error> {
        let vr = [v.value_reference];
        macro_rules! get3 {
            ($f:ident, $t:ty) => {{
                let Api::V3(api) = &self.fmu.api else { unreachable!() };
                let mut x: [$t; 1] = [Default::default()];
                // SAFETY: one value reference, one value.
                let s = unsafe { (api.$f)(self.raw, vr.as_ptr(), 1, x.as_mut_ptr(), 1) };
                self.check(stringify!($f), s)?;
                x[0] as f64
            }};
        }
        Ok(match v.var_type {
            VarType::Real | VarType::Float64 => {
                let mut x = [0.0];
                self.get_real(&vr, &mut x)?;
                x[0]
            }
            VarType::Integer | VarType::Enumeration if self.is_v2() => {
                let mut x = [0];
                self.get_integer(&vr, &mut x)?;
                x[0] as f64
            }
            VarType::Boolean => {
                let mut x = [false];
                self.get_boolean(&vr, &mut x)?;
                x[0] as u8 as f64
            }
            VarType::Float32 => get3!(fmi3GetFloat32, f32),
            VarType::Int8 => get3!(fmi3GetInt8, i8),
            VarType::UInt8 => get3!(fmi3GetUInt8, u8),
            VarType::Int16 => get3!(fmi3GetInt16, i16),
            VarType::UInt16 => get3!(fmi3GetUInt16, u16),
            VarType::Int32 => get3!(fmi3GetInt32, i32),
            VarType::UInt32 => get3!(fmi3GetUInt32, u32),
            VarType::Int64 | VarType::Enumeration => get3!(fmi3GetInt64, i64),
            VarType::UInt64 => get3!(fmi3GetUInt64, u64),
            other => {
                return Err(Error::WrongType {
                    name: v.name.clone(),
                    actual: format!("{other:?}"),
                    expected: "a numeric or Boolean type",
                })
            }
        })
    }

    /// Sets any scalar from its text form (start values, `--start`).
    pub fn set_from_str(&mut self, v: &Variable, text: &str) -> Result<(), Error> {
        let invalid = |why: &str| Error::InvalidValue {
            name: v.name.clone(),
            value: text.to_string(),
            why: why.to_string(),
        };
        let t = text.trim();
        match v.var_type {
            VarType::String => self.set_string(v.value_reference, text),
            VarType::Boolean => {
                let b = match t {
                    "true" | "1" => true,
                    "false" | "0" => false,
                    _ => return Err(invalid("expected true, false, 1 or 0")),
                };
                self.set_boolean(&[v.value_reference], &[b])
            }
            ty if ty.is_float() => {
                let x: f64 = t.parse().map_err(|_| invalid("expected a real number"))?;
                self.set_f64(v, x)
            }
            _ => {
                // Integers: parse exactly, then range-check in set_f64's
                // integer path via i128 to keep u64/i64 exact.
                let x: i128 = t.parse().map_err(|_| invalid("expected an integer"))?;
                self.set_integer_any(v, x)
            }
        }
    }

    /// Sets a numeric scalar from an f64 (connections, inputs). Integer
    /// and boolean targets take the value rounded toward zero.
    pub fn set_f64(&mut self, v: &Variable, x: f64) -> Result<(), Error> {
        match v.var_type {
            VarType::Real | VarType::Float64 => self.set_real(&[v.value_reference], &[x]),
            VarType::Float32 => {
                let Api::V3(api) = &self.fmu.api else {
                    unreachable!("Float32 exists only in FMI 3.0")
                };
                let vals = [x as f32];
                // SAFETY: one value reference, one value.
                let s = unsafe { (api.fmi3SetFloat32)(self.raw, &v.value_reference, 1, vals.as_ptr(), 1) };
                self.check("fmi3SetFloat32", s)
            }
            VarType::Boolean => self.set_boolean(&[v.value_reference], &[x != 0.0]),
            VarType::String | VarType::Binary | VarType::Clock => Err(Error::WrongType {
                name: v.name.clone(),
                actual: format!("{:?}", v.var_type),
                expected: "a numeric or Boolean type",
            }),
            _ => {
                if !x.is_finite() {
                    return Err(Error::InvalidValue {
                        name: v.name.clone(),
                        value: x.to_string(),
                        why: "not a finite number".into(),
                    });
                }
                self.set_integer_any(v, x.trunc() as i128)
            }
        }
    }

    fn set_integer_any(&mut self, v: &Variable, x: i128) -> Result<(), Error> {
        let out_of_range = || Error::InvalidValue {
            name: v.name.clone(),
            value: x.to_string(),
            why: format!("out of range for {:?}", v.var_type),
        };
        let vr = v.value_reference;
        macro_rules! set3 {
            ($f:ident, $t:ty) => {{
                let Api::V3(api) = &self.fmu.api else { unreachable!() };
                let val: $t = <$t>::try_from(x).map_err(|_| out_of_range())?;
                // SAFETY: one value reference, one value.
                let s = unsafe { (api.$f)(self.raw, &vr, 1, &val, 1) };
                self.check(stringify!($f), s)
            }};
        }
        match v.var_type {
            VarType::Integer | VarType::Enumeration if self.is_v2() => {
                let val = i32::try_from(x).map_err(|_| out_of_range())?;
                self.set_integer(&[vr], &[val])
            }
            VarType::Int8 => set3!(fmi3SetInt8, i8),
            VarType::UInt8 => set3!(fmi3SetUInt8, u8),
            VarType::Int16 => set3!(fmi3SetInt16, i16),
            VarType::UInt16 => set3!(fmi3SetUInt16, u16),
            VarType::Int32 => set3!(fmi3SetInt32, i32),
            VarType::UInt32 => set3!(fmi3SetUInt32, u32),
            VarType::Int64 | VarType::Enumeration => set3!(fmi3SetInt64, i64),
            VarType::UInt64 => set3!(fmi3SetUInt64, u64),
            VarType::Boolean => self.set_boolean(&[vr], &[x != 0]),
            _ => Err(Error::WrongType {
                name: v.name.clone(),
                actual: format!("{:?}", v.var_type),
                expected: "an integer type",
            }),
        }
    }

    fn is_v2(&self) -> bool {
        matches!(self.fmu.api, Api::V2(_))
    }

    /// The value reference of a float variable named `name`.
    pub fn real_vr(&self, name: &str) -> Result<u32, Error> {
        let v = self.fmu.variable(name)?;
        if !matches!(v.var_type, VarType::Real | VarType::Float64) {
            return Err(Error::WrongType {
                name: name.to_string(),
                actual: format!("{:?}", v.var_type),
                expected: "Real / Float64",
            });
        }
        Ok(v.value_reference)
    }

    pub fn get_real_by_name(&mut self, name: &str) -> Result<f64, Error> {
        let vr = self.real_vr(name)?;
        let mut x = [0.0];
        self.get_real(&[vr], &mut x)?;
        Ok(x[0])
    }

    pub fn set_real_by_name(&mut self, name: &str, value: f64) -> Result<(), Error> {
        let vr = self.real_vr(name)?;
        self.set_real(&[vr], &[value])
    }

    /// Any scalar by name, as f64 (see `get_as_f64`).
    pub fn get_by_name(&mut self, name: &str) -> Result<f64, Error> {
        let fmu = self.fmu.clone();
        let v = fmu.variable(name)?;
        self.get_as_f64(v)
    }

    /// Any scalar by name, from its text form.
    pub fn set_by_name(&mut self, name: &str, text: &str) -> Result<(), Error> {
        let fmu = self.fmu.clone();
        let v = fmu.variable(name)?;
        self.set_from_str(v, text)
    }

    /// One communication step from `t` to `t + h`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome, Error> {
        self.usable()?;
        match &self.fmu.api {
            Api::V2(api) => {
                let f = api.fmi2DoStep;
                // SAFETY: raw is a live instance.
                let s = unsafe { f(self.raw, t, h, ffi2::fmi2True) };
                self.check("fmi2DoStep", s)?;
                Ok(StepOutcome::default())
            }
            Api::V3(api) => {
                let f = api.fmi3DoStep;
                let (mut event, mut terminate, mut early) = (0u8, 0u8, 0u8);
                let mut last = t + h;
                // Out-flags are read as bytes so a non-0/1 value is harmless.
                let f: unsafe extern "C" fn(
                    *mut c_void,
                    f64,
                    f64,
                    bool,
                    *mut u8,
                    *mut u8,
                    *mut u8,
                    *mut f64,
                ) -> i32 =
                    // SAFETY: *mut bool and *mut u8 have the same ABI.
                    unsafe { std::mem::transmute(f) };
                // SAFETY: raw is live, out pointers point to locals.
                let s = unsafe { f(self.raw, t, h, true, &mut event, &mut terminate, &mut early, &mut last) };
                self.check("fmi3DoStep", s)?;
                Ok(StepOutcome {
                    terminate_requested: terminate != 0,
                    early_return: early != 0,
                    last_successful_time: (early != 0).then_some(last),
                })
            }
        }
    }

    /// After an FMI 2.0 doStep returned Discard: whether the FMU asks to
    /// end the simulation (fmi2GetBooleanStatus(fmi2Terminated)) and, if
    /// so, its last successful time (fmi2GetRealStatus). `None` when the
    /// FMU does not say (or for FMI 3.0, whose doStep reports it directly).
    pub fn fmi2_terminated_at(&mut self) -> Option<f64> {
        let Api::V2(api) = &self.fmu.api else {
            return None;
        };
        let (Some(get_bool), Some(get_real)) = (api.fmi2GetBooleanStatus, api.fmi2GetRealStatus) else {
            return None;
        };
        let mut terminated = 0;
        // SAFETY: out pointer to a local; raw is live.
        if unsafe { get_bool(self.raw, ffi2::fmi2Terminated, &mut terminated) } != 0 || terminated == 0 {
            return None;
        }
        let mut t = 0.0;
        // SAFETY: as above.
        if unsafe { get_real(self.raw, ffi2::fmi2LastSuccessfulTime, &mut t) } != 0 {
            return None;
        }
        Some(t)
    }

    fn require_state(&self) -> Result<(), Error> {
        if !self.fmu.capabilities().can_get_and_set_fmu_state {
            return Err(Error::Unsupported("FMU state get/set"));
        }
        Ok(())
    }

    pub fn get_state(&mut self) -> Result<FmuState, Error> {
        self.require_state()?;
        self.usable()?;
        let mut st: *mut c_void = ptr::null_mut();
        let (name, s) = match &self.fmu.api {
            Api::V2(api) => {
                let f = api.fmi2GetFMUstate.ok_or(Error::Unsupported("fmi2GetFMUstate"))?;
                // SAFETY: out pointer to a local.
                ("fmi2GetFMUstate", unsafe { f(self.raw, &mut st) })
            }
            Api::V3(api) => {
                let f = api.fmi3GetFMUState.ok_or(Error::Unsupported("fmi3GetFMUState"))?;
                // SAFETY: out pointer to a local.
                ("fmi3GetFMUState", unsafe { f(self.raw, &mut st) })
            }
        };
        self.check(name, s)?;
        Ok(FmuState(st))
    }

    pub fn set_state(&mut self, state: &FmuState) -> Result<(), Error> {
        self.require_state()?;
        self.usable()?;
        let (name, s) = match &self.fmu.api {
            Api::V2(api) => {
                let f = api.fmi2SetFMUstate.ok_or(Error::Unsupported("fmi2SetFMUstate"))?;
                // SAFETY: state came from this instance.
                ("fmi2SetFMUstate", unsafe { f(self.raw, state.0) })
            }
            Api::V3(api) => {
                let f = api.fmi3SetFMUState.ok_or(Error::Unsupported("fmi3SetFMUState"))?;
                // SAFETY: state came from this instance.
                ("fmi3SetFMUState", unsafe { f(self.raw, state.0) })
            }
        };
        self.check(name, s)
    }

    pub fn free_state(&mut self, state: FmuState) -> Result<(), Error> {
        let mut p = state.0;
        if matches!(self.phase, Phase::Fatal) {
            return Ok(());
        }
        let (name, s) = match &self.fmu.api {
            Api::V2(api) => {
                let f = api.fmi2FreeFMUstate.ok_or(Error::Unsupported("fmi2FreeFMUstate"))?;
                // SAFETY: state came from this instance and is freed once.
                ("fmi2FreeFMUstate", unsafe { f(self.raw, &mut p) })
            }
            Api::V3(api) => {
                let f = api.fmi3FreeFMUState.ok_or(Error::Unsupported("fmi3FreeFMUState"))?;
                // SAFETY: as above.
                ("fmi3FreeFMUState", unsafe { f(self.raw, &mut p) })
            }
        };
        self.check(name, s)
    }

    pub fn serialize_state(&mut self, state: &FmuState) -> Result<Vec<u8>, Error> {
        if !self.fmu.capabilities().can_serialize_fmu_state {
            return Err(Error::Unsupported("FMU state serialization"));
        }
        self.usable()?;
        let mut size = 0usize;
        match &self.fmu.api {
            Api::V2(api) => {
                let fsize = api
                    .fmi2SerializedFMUstateSize
                    .ok_or(Error::Unsupported("fmi2SerializedFMUstateSize"))?;
                let fser = api.fmi2SerializeFMUstate.ok_or(Error::Unsupported("fmi2SerializeFMUstate"))?;
                // SAFETY: out pointer to a local.
                let s = unsafe { fsize(self.raw, state.0, &mut size) };
                self.check("fmi2SerializedFMUstateSize", s)?;
                let mut buf = vec![0u8; size];
                // SAFETY: buf holds `size` bytes.
                let s = unsafe { fser(self.raw, state.0, buf.as_mut_ptr().cast(), size) };
                self.check("fmi2SerializeFMUstate", s)?;
                Ok(buf)
            }
            Api::V3(api) => {
                let fsize = api
                    .fmi3SerializedFMUStateSize
                    .ok_or(Error::Unsupported("fmi3SerializedFMUStateSize"))?;
                let fser = api.fmi3SerializeFMUState.ok_or(Error::Unsupported("fmi3SerializeFMUState"))?;
                // SAFETY: out pointer to a local.
                let s = unsafe { fsize(self.raw, state.0, &mut size) };
                self.check("fmi3SerializedFMUStateSize", s)?;
                let mut buf = vec![0u8; size];
                // SAFETY: buf holds `size` bytes.
                let s = unsafe { fser(self.raw, state.0, buf.as_mut_ptr(), size) };
                self.check("fmi3SerializeFMUState", s)?;
                Ok(buf)
            }
        }
    }

    pub fn deserialize_state(&mut self, bytes: &[u8]) -> Result<FmuState, Error> {
        if !self.fmu.capabilities().can_serialize_fmu_state {
            return Err(Error::Unsupported("FMU state serialization"));
        }
        self.usable()?;
        let mut st: *mut c_void = ptr::null_mut();
        let (name, s) = match &self.fmu.api {
            Api::V2(api) => {
                let f = api.fmi2DeSerializeFMUstate.ok_or(Error::Unsupported("fmi2DeSerializeFMUstate"))?;
                // SAFETY: bytes is valid for its length.
                ("fmi2DeSerializeFMUstate", unsafe {
                    f(self.raw, bytes.as_ptr().cast(), bytes.len(), &mut st)
                })
            }
            Api::V3(api) => {
                let f = api.fmi3DeserializeFMUState.ok_or(Error::Unsupported("fmi3DeserializeFMUState"))?;
                // SAFETY: bytes is valid for its length.
                ("fmi3DeserializeFMUState", unsafe {
                    f(self.raw, bytes.as_ptr(), bytes.len(), &mut st)
                })
            }
        };
        self.check(name, s)?;
        Ok(FmuState(st))
    }

    /// Directional derivative d(unknowns)/d(knowns) · seed.
    pub fn directional_derivative(&mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64]) -> Result<Vec<f64>, Error> {
        assert_eq!(knowns.len(), seed.len(), "one seed value per known");
        if !self.fmu.capabilities().provides_directional_derivative {
            return Err(Error::Unsupported("directional derivatives"));
        }
        self.usable()?;
        let mut out = vec![0.0; unknowns.len()];
        let (name, s) = match &self.fmu.api {
            Api::V2(api) => {
                let f = api
                    .fmi2GetDirectionalDerivative
                    .ok_or(Error::Unsupported("fmi2GetDirectionalDerivative"))?;
                // SAFETY: all slices sized as the call states.
                ("fmi2GetDirectionalDerivative", unsafe {
                    f(
                        self.raw,
                        unknowns.as_ptr(),
                        unknowns.len(),
                        knowns.as_ptr(),
                        knowns.len(),
                        seed.as_ptr(),
                        out.as_mut_ptr(),
                    )
                })
            }
            Api::V3(api) => {
                let f = api
                    .fmi3GetDirectionalDerivative
                    .ok_or(Error::Unsupported("fmi3GetDirectionalDerivative"))?;
                // SAFETY: all slices sized as the call states.
                ("fmi3GetDirectionalDerivative", unsafe {
                    f(
                        self.raw,
                        unknowns.as_ptr(),
                        unknowns.len(),
                        knowns.as_ptr(),
                        knowns.len(),
                        seed.as_ptr(),
                        seed.len(),
                        out.as_mut_ptr(),
                        out.len(),
                    )
                })
            }
        };
        self.check(name, s)?;
        Ok(out)
    }

    pub fn terminate(&mut self) -> Result<(), Error> {
        self.usable()?;
        let (name, s) = match &self.fmu.api {
            // SAFETY: raw is a live instance.
            Api::V2(api) => ("fmi2Terminate", unsafe { (api.fmi2Terminate)(self.raw) }),
            Api::V3(api) => ("fmi3Terminate", unsafe { (api.fmi3Terminate)(self.raw) }),
        };
        self.check(name, s)?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    pub fn reset(&mut self) -> Result<(), Error> {
        self.usable()?;
        let (name, s) = match &self.fmu.api {
            // SAFETY: raw is a live instance.
            Api::V2(api) => ("fmi2Reset", unsafe { (api.fmi2Reset)(self.raw) }),
            Api::V3(api) => ("fmi3Reset", unsafe { (api.fmi3Reset)(self.raw) }),
        };
        self.check(name, s)?;
        self.phase = Phase::Instantiated;
        Ok(())
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        match self.phase {
            // The standard forbids every call after Fatal; leaking the
            // instance is the only compliant choice.
            Phase::Fatal => return,
            Phase::Initializing | Phase::Stepping => {
                // Terminate before freeing, as fmpy does; a failure here
                // cannot be reported from Drop, only logged.
                if let Err(e) = self.terminate() {
                    log::warn!("{e}");
                }
                if self.phase == Phase::Fatal {
                    return;
                }
            }
            _ => {}
        }
        // SAFETY: raw is live and freed exactly once; sink and callbacks
        // are dropped after this, when the FMU can no longer call them.
        match &self.fmu.api {
            Api::V2(api) => unsafe { (api.fmi2FreeInstance)(self.raw) },
            Api::V3(api) => unsafe { (api.fmi3FreeInstance)(self.raw) },
        }
    }
}

fn cstring(s: &str) -> Result<CString, Error> {
    CString::new(s).map_err(|_| Error::Usage(format!("{s:?} contains a NUL byte")))
}
