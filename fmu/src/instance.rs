//! The version-independent core of an FMU instance: the model, the current
//! values, time, the logger, and the checks every setter applies (known
//! value reference, right type, settable now, finite and in range, accepted
//! by the model). FMU states (`FmuState`) and their serialization live here
//! too; each version's glue adds its own state machine on top.

use crate::logging::{Level, Logger};
use crate::model::{Model, ModelError, ModelInfo, Snapshot};
use crate::state_bytes::{self, Reader, Writer};
use crate::variables::{Causality, Value, Values, VarType, Variable};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// A failed call: the status it returns and the message logged with it.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    Discard(String),
    Error(String),
}

impl From<ModelError> for Failure {
    fn from(e: ModelError) -> Self {
        match e {
            ModelError::Discard(m) => Failure::Discard(m),
            ModelError::Error(m) => Failure::Error(m),
        }
    }
}

pub type Outcome<T> = Result<T, Failure>;

pub fn error<T>(msg: impl Into<String>) -> Outcome<T> {
    Err(Failure::Error(msg.into()))
}

/// A saved FMU state: values, time, the model's snapshot and the glue's phase.
pub struct FmuState {
    pub values: Values,
    pub time: f64,
    pub phase: u32,
    pub model: Snapshot,
}

pub struct Core {
    pub info: &'static ModelInfo,
    pub token: String,
    pub fmi: u32,
    pub name: String,
    pub model: Box<dyn Model>,
    pub values: Values,
    pub time: f64,
    pub log: Logger,
    pub resources: Option<PathBuf>,
    /// Strings handed out by the last GetString (valid until the next call).
    pub string_buffer: Vec<std::ffi::CString>,
    /// Set once the model has been built from its parameters.
    pub initialized: bool,
}

impl Core {
    pub fn new(info: &'static ModelInfo, token: String, fmi: u32, name: String, log: Logger, resources: Option<PathBuf>) -> Self {
        Core {
            info,
            token,
            fmi,
            name,
            model: (info.create)(info),
            values: Values::new(info.variables),
            time: 0.0,
            log,
            resources,
            string_buffer: Vec::new(),
            initialized: false,
        }
    }

    /// Back to the freshly instantiated model (Reset).
    pub fn reset(&mut self) {
        self.model = (self.info.create)(self.info);
        self.values = Values::new(self.info.variables);
        self.time = 0.0;
        self.initialized = false;
    }

    pub fn fail(&self, f: &Failure) {
        match f {
            Failure::Discard(m) => self.log.status(Level::Discard, m),
            Failure::Error(m) => self.log.status(Level::Error, m),
        }
    }

    /// The variable of a value reference, visible in this FMI version.
    pub fn variable(&self, vr: u32) -> Outcome<&'static Variable> {
        match self.values.variable(vr) {
            Some(v) if v.in_version(self.fmi) => Ok(v),
            _ => error(format!("unknown value reference {vr} (model {})", self.info.name)),
        }
    }

    /// The variable of `vr`, which must be of one of the types `tys`.
    pub fn typed(&self, vr: u32, tys: &[VarType], type_name: &str) -> Outcome<&'static Variable> {
        let v = self.variable(vr)?;
        if !tys.contains(&v.ty) || (v.dimension.is_some() && self.fmi == 2) {
            return error(format!("value reference {vr} ({}) is not of type {type_name}", v.name));
        }
        Ok(v)
    }

    /// Sets a value after every check; `allowed` is the glue's state rule.
    pub fn set(
        &mut self,
        vr: u32,
        value: Value,
        tys: &[VarType],
        type_name: &str,
        allowed: impl Fn(&Variable) -> Result<(), String>,
    ) -> Outcome<()> {
        let var = self.typed(vr, tys, type_name)?;
        if !var.settable() {
            return error(format!(
                "{} (value reference {vr}) is {:?}, it cannot be set",
                var.name, var.causality
            ));
        }
        if var.dimension.is_some() {
            return error(format!("{} is an array and cannot be set", var.name));
        }
        allowed(var).map_err(Failure::Error)?;
        match &value {
            Value::Real(x) => Values::check_range(var, *x).map_err(Failure::Error)?,
            Value::Int(x) => Values::check_range(var, *x as f64).map_err(Failure::Error)?,
            _ => {}
        }
        let old = self.values.get(vr).cloned();
        self.values.put(vr, value);
        if let Err(m) = self.model.check(vr, &self.values) {
            if let Some(o) = old {
                self.values.put(vr, o);
            }
            return error(m);
        }
        Ok(())
    }

    /// The value of `vr` for a typed getter. An array the last step left
    /// empty is computed now (models fill them on demand).
    pub fn get(&mut self, vr: u32, tys: &[VarType], type_name: &str) -> Outcome<&Value> {
        let var = self.typed(vr, tys, type_name)?;
        if var.dimension.is_some() && self.initialized {
            let want = self.len_of(var);
            if self.values.reals_mut(vr).is_some_and(|v| v.len() != want) {
                self.model.fill_arrays(&mut self.values);
            }
        }
        Ok(self.values.get(vr).expect("in table"))
    }

    /// Number of scalar values behind a value reference (array length in FMI 3).
    pub fn len_of(&self, var: &Variable) -> usize {
        if var.dimension.is_some() {
            self.model.array_len(var, &self.values)
        } else {
            1
        }
    }

    pub fn save(&self, phase: u32) -> FmuState {
        FmuState {
            values: self.values.clone(),
            time: self.time,
            phase,
            model: self.model.snapshot(),
        }
    }

    pub fn restore(&mut self, s: &FmuState) -> Outcome<u32> {
        self.model.restore(&s.model)?;
        self.values = s.values.clone();
        self.time = s.time;
        self.initialized = s.phase_initialized();
        Ok(s.phase)
    }

    pub fn serialize(&self, s: &FmuState) -> Vec<u8> {
        let mut w = Writer::new();
        w.u32(s.phase);
        w.f64(s.time);
        w.u64(s.values.table().len() as u64);
        for (_, v) in s.values.all() {
            match v {
                Value::Real(x) => {
                    w.u8(0);
                    w.f64(*x)
                }
                Value::Int(x) => {
                    w.u8(1);
                    w.i64(*x)
                }
                Value::Bool(x) => {
                    w.u8(2);
                    w.bool(*x)
                }
                Value::Str(x) => {
                    w.u8(3);
                    w.str(x)
                }
                Value::Reals(x) => {
                    w.u8(4);
                    w.f64s(x)
                }
            }
        }
        self.model.write_snapshot(&s.model, &mut w);
        state_bytes::seal(self.info.name, &self.token, &w.into_bytes())
    }

    pub fn deserialize(&self, bytes: &[u8], valid_phase: impl Fn(u32) -> bool) -> Outcome<FmuState> {
        let payload = state_bytes::open(bytes, self.info.name, &self.token).map_err(Failure::Error)?;
        let mut r = Reader::new(payload);
        let mut inner = || -> Result<FmuState, String> {
            let phase = r.u32()?;
            if !valid_phase(phase) {
                return Err(format!("FMU state has an unknown phase {phase}"));
            }
            let time = r.f64()?;
            let n = r.len(1)?;
            let table = self.info.variables;
            if n != table.len() {
                return Err(format!("FMU state has {n} variables, the model {}", table.len()));
            }
            let mut vals = Vec::with_capacity(n);
            for var in table {
                let v = match (r.u8()?, var.ty, var.dimension.is_some()) {
                    (0, VarType::Real, false) => Value::Real(r.f64()?),
                    (1, VarType::Integer | VarType::Count, _) => Value::Int(r.i64()?),
                    (2, VarType::Boolean, _) => Value::Bool(r.bool()?),
                    (3, VarType::String, _) => Value::Str(r.str()?),
                    (4, VarType::Real, true) => Value::Reals(r.f64s()?),
                    (tag, _, _) => return Err(format!("FMU state value of {} has the wrong type tag {tag}", var.name)),
                };
                vals.push(v);
            }
            let mut values = Values::new(table);
            values.replace_all(vals)?;
            let model = self.model.read_snapshot(&mut r, &values)?;
            r.finish()?;
            Ok(FmuState {
                values,
                time,
                phase,
                model,
            })
        };
        inner().map_err(Failure::Error)
    }

    /// Checks the value references of a directional derivative and delegates.
    pub fn directional_derivative(&mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64], out: &mut [f64]) -> Outcome<()> {
        if !self.initialized {
            return error("directional derivatives need an initialised model (after ExitInitializationMode)");
        }
        for &u in unknowns {
            let v = self.typed(u, &[VarType::Real], "Real")?;
            if v.causality != Causality::Output {
                return error(format!("unknown {} (value reference {u}) is not an output", v.name));
            }
        }
        for &k in knowns {
            let v = self.typed(k, &[VarType::Real], "Real")?;
            if v.causality != Causality::Input {
                return error(format!("known {} (value reference {k}) is not an input", v.name));
            }
        }
        if let Some(s) = seed.iter().find(|s| !s.is_finite()) {
            return error(format!("seed {s} is not finite"));
        }
        self.model.directional_derivative(&self.values, unknowns, knowns, seed, out)?;
        Ok(())
    }
}

/// Phases at or above this value mean the model has been initialised (set by the glues).
pub const FIRST_INITIALIZED_PHASE: u32 = 100;

impl FmuState {
    fn phase_initialized(&self) -> bool {
        self.phase >= FIRST_INITIALIZED_PHASE
    }
}

/// A NUL-terminated UTF-8 C string, or None for null or invalid UTF-8.
///
/// # Safety
/// `p` is null or points to a NUL-terminated string that outlives `'a`.
pub unsafe fn cstr<'a>(p: *const std::os::raw::c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        std::ffi::CStr::from_ptr(p).to_str().ok()
    }
}

/// The state check, the entry guard's hooks and the live-instance cast of a
/// version's `Instance` (fields `magic`, `core`, `phase`; its phase `Error`),
/// written once for both glues.
#[macro_export]
macro_rules! instance_plumbing {
    ($inst:ident, $phase:ty, $magic:expr) => {
        impl $inst {
            fn require(&self, allowed: &[$phase]) -> $crate::instance::Outcome<()> {
                $crate::instance::require(self.phase, allowed)
            }

            /// The instance behind a handle the host passed, if it is a live one of ours.
            unsafe fn live<'a>(c: *mut std::ffi::c_void) -> Option<&'a mut $inst> {
                if c.is_null() {
                    return None;
                }
                let inst = &mut *(c as *mut $inst);
                (inst.magic == $magic).then_some(inst)
            }
        }

        impl $crate::instance::Entry for $inst {
            fn core_mut(&mut self) -> &mut Core {
                &mut self.core
            }
            fn phase_name(&self) -> String {
                format!("{:?}", self.phase)
            }
            fn enter_error_state(&mut self) {
                self.phase = <$phase>::Error;
            }
        }
    };
}

/// What the entry guard needs from a version's instance.
pub trait Entry {
    fn core_mut(&mut self) -> &mut Core;
    /// The state-machine state, for logCalls.
    fn phase_name(&self) -> String;
    /// After a caught panic: only Reset and FreeInstance work then.
    fn enter_error_state(&mut self);
}

/// The part every FMI entry point of both versions shares, on a live
/// instance: logCalls, `catch_unwind`, a failure logged with the function's
/// name and returned as `discard` / `error`, a caught panic logged and the
/// instance put into the error state (`prefix` names the version's Reset).
pub fn guard<I: Entry, S: Copy>(inst: &mut I, func: &str, prefix: &str, discard: S, error: S, f: impl FnOnce(&mut I) -> Outcome<S>) -> S {
    if inst.core_mut().log.enabled("logCalls") {
        let msg = format!("{func} (state {})", inst.phase_name());
        inst.core_mut().log.log(Level::Ok, "logCalls", &msg);
    }
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(Ok(s)) => s,
        Ok(Err(e)) => {
            let (status, failure) = match e {
                Failure::Discard(m) => (discard, Failure::Discard(format!("{func}: {m}"))),
                Failure::Error(m) => (error, Failure::Error(format!("{func}: {m}"))),
            };
            inst.core_mut().fail(&failure);
            status
        }
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            inst.enter_error_state();
            inst.core_mut().log.status(
                Level::Error,
                &format!(
                    "{func}: internal error (caught panic: {what}); the instance is in the error state, call {prefix}Reset or {prefix}FreeInstance"
                ),
            );
            error
        }
    }
}

/// The state check of both glues: Ok in an allowed state, else an Error naming both.
pub fn require<P: PartialEq + std::fmt::Debug>(phase: P, allowed: &[P]) -> Outcome<()> {
    if allowed.contains(&phase) {
        Ok(())
    } else {
        error(format!("not allowed in state {phase:?} (allowed in: {allowed:?})"))
    }
}
