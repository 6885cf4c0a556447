//! Test hosts that drive the FMI C API the way an importer does, capturing
//! the FMU's log messages. They call the exported `extern "C"` functions of
//! the library (the same symbols the .so exports; `exports.rs` checks those).
#![allow(dead_code)]

use hotpress_fmu::chain;
use hotpress_fmu::fmi2::*;
use hotpress_fmu::fmi3::*;
use hotpress_fmu::model;
use hotpress_fmu::model_description;
use std::ffi::{c_void, CStr, CString};
use std::os::raw::c_char;
use std::sync::Mutex;

pub type Log = Mutex<Vec<(i32, String, String)>>;

/// FMI 2 logger: C-variadic in the header; on x86-64 System V a variadic
/// call passes these six pointer/int arguments exactly like a fixed one, so a
/// fixed-argument function reads the "%s" argument correctly.
extern "C" fn log2(
    env: *mut c_void,
    _name: *const c_char,
    status: Fmi2Status,
    cat: *const c_char,
    _fmt: *const c_char,
    msg: *const c_char,
) {
    let log = unsafe { &*(env as *const Log) };
    let s = |p: *const c_char| unsafe { CStr::from_ptr(p).to_string_lossy().into_owned() };
    log.lock().unwrap().push((status as i32, s(cat), s(msg)));
}

extern "C" fn log3(env: *mut c_void, status: Fmi3Status, cat: *const c_char, msg: *const c_char) {
    let log = unsafe { &*(env as *const Log) };
    let s = |p: *const c_char| unsafe { CStr::from_ptr(p).to_string_lossy().into_owned() };
    log.lock().unwrap().push((status as i32, s(cat), s(msg)));
}

type VariadicLogger = unsafe extern "C" fn(*mut c_void, Fmi2String, Fmi2Status, Fmi2String, Fmi2String, ...);

/// `log2` seen through the header's variadic type (see its comment).
const LOGGER: VariadicLogger = unsafe {
    std::mem::transmute::<extern "C" fn(*mut c_void, *const c_char, Fmi2Status, *const c_char, *const c_char, *const c_char), VariadicLogger>(
        log2,
    )
};

pub fn chain_info() -> &'static model::ModelInfo {
    model::find("hotpress_chain").unwrap()
}

pub fn guid(fmi: u32) -> CString {
    CString::new(model_description::token(chain_info(), fmi)).unwrap()
}

pub struct Fmu2 {
    pub c: Fmi2Component,
    pub log: Box<Log>,
    callbacks: Box<Fmi2CallbackFunctions>,
}

unsafe impl Send for Fmu2 {}

impl Fmu2 {
    pub fn try_new(guid: &CStr, logging_on: bool) -> (Fmi2Component, Box<Log>) {
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let cb = Box::new(Fmi2CallbackFunctions {
            logger: Some(LOGGER),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*log as *const Log as *mut c_void,
        });
        let c = unsafe {
            fmi2Instantiate(
                c"test".as_ptr(),
                FMI2_COSIMULATION,
                guid.as_ptr(),
                c"file:///tmp/hotpress%20res".as_ptr(),
                &*cb,
                0,
                logging_on as i32,
            )
        };
        std::mem::forget(cb); // the instance may keep the environment pointer; tests are short
        (c, log)
    }

    /// An instance of the model with GUID `guid`, resources at the FMI 2 URI `res`.
    pub fn for_model(guid: &CStr, res: Option<&CStr>) -> Self {
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let callbacks = Box::new(Fmi2CallbackFunctions {
            logger: Some(LOGGER),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*log as *const Log as *mut c_void,
        });
        let r = res.map_or(std::ptr::null(), |r| r.as_ptr());
        let c = unsafe { fmi2Instantiate(c"test".as_ptr(), FMI2_COSIMULATION, guid.as_ptr(), r, &*callbacks, 0, 0) };
        assert!(!c.is_null(), "instantiate failed: {:?}", log.lock().unwrap());
        Fmu2 { c, log, callbacks }
    }

    pub fn new() -> Self {
        Self::for_model(&guid(2), None)
    }

    pub fn set_real(&self, vr: u32, v: f64) -> Fmi2Status {
        unsafe { fmi2SetReal(self.c, &vr, 1, &v) }
    }
    pub fn real(&self, vr: u32) -> f64 {
        let mut v = f64::NAN;
        let s = unsafe { fmi2GetReal(self.c, &vr, 1, &mut v) };
        assert_eq!(s, Fmi2Status::Ok, "get {vr}: {:?}", self.last_log());
        v
    }
    pub fn reals(&self, vrs: &[u32]) -> Vec<f64> {
        vrs.iter().map(|v| self.real(*v)).collect()
    }
    pub fn set_int(&self, vr: u32, v: i32) -> Fmi2Status {
        unsafe { fmi2SetInteger(self.c, &vr, 1, &v) }
    }
    pub fn set_string(&self, vr: u32, v: &str) -> Fmi2Status {
        let s = CString::new(v).unwrap();
        let p = s.as_ptr();
        unsafe { fmi2SetString(self.c, &vr, 1, &p) }
    }
    pub fn init(&self) -> Fmi2Status {
        unsafe {
            let s = fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0);
            assert_eq!(s, Fmi2Status::Ok);
            let s = fmi2EnterInitializationMode(self.c);
            assert_eq!(s, Fmi2Status::Ok);
            fmi2ExitInitializationMode(self.c)
        }
    }
    pub fn step(&self, t: f64, h: f64) -> Fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, 1) }
    }
    pub fn last_log(&self) -> Option<(i32, String, String)> {
        self.log.lock().unwrap().last().cloned()
    }
    pub fn logged(&self, needle: &str) -> bool {
        self.log.lock().unwrap().iter().any(|(_, _, m)| m.contains(needle))
    }
}

impl Drop for Fmu2 {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
        let _ = &self.callbacks;
    }
}

pub struct Fmu3 {
    pub c: Fmi3Instance,
    pub log: Box<Log>,
}

unsafe impl Send for Fmu3 {}

impl Fmu3 {
    pub fn with_token(token: &CStr) -> (Fmi3Instance, Box<Log>) {
        Self::with_token_and_resources(token, None)
    }
    /// An instance of the model with `token`, resources in the folder `res`.
    pub fn for_model(token: &CStr, res: Option<&CStr>) -> Self {
        let (c, log) = Self::with_token_and_resources(token, res);
        assert!(!c.is_null(), "instantiate failed: {:?}", log.lock().unwrap());
        Fmu3 { c, log }
    }
    pub fn with_token_and_resources(token: &CStr, res: Option<&CStr>) -> (Fmi3Instance, Box<Log>) {
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let c = unsafe {
            fmi3InstantiateCoSimulation(
                c"test3".as_ptr(),
                token.as_ptr(),
                res.map_or(std::ptr::null(), |r| r.as_ptr()),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                &*log as *const Log as *mut c_void,
                Some(log3),
                None,
            )
        };
        (c, log)
    }
    pub fn new() -> Self {
        let (c, log) = Self::with_token(&guid(3));
        assert!(!c.is_null(), "instantiate failed: {:?}", log.lock().unwrap());
        Fmu3 { c, log }
    }
    pub fn set_real(&self, vr: u32, v: f64) -> Fmi3Status {
        unsafe { fmi3SetFloat64(self.c, &vr, 1, &v, 1) }
    }
    pub fn real(&self, vr: u32) -> f64 {
        let mut v = f64::NAN;
        let s = unsafe { fmi3GetFloat64(self.c, &vr, 1, &mut v, 1) };
        assert_eq!(s, Fmi3Status::Ok, "get {vr}: {:?}", self.log.lock().unwrap().last());
        v
    }
    pub fn init(&self) -> Fmi3Status {
        unsafe {
            assert_eq!(fmi3EnterInitializationMode(self.c, false, 0.0, 0.0, false, 0.0), Fmi3Status::Ok);
            fmi3ExitInitializationMode(self.c)
        }
    }
    pub fn step(&self, t: f64, h: f64) -> (Fmi3Status, bool, f64) {
        let (mut ev, mut term, mut early, mut last) = (false, false, false, f64::NAN);
        let s = unsafe { fmi3DoStep(self.c, t, h, true, &mut ev, &mut term, &mut early, &mut last) };
        (s, term, last)
    }
    pub fn logged(&self, needle: &str) -> bool {
        self.log.lock().unwrap().iter().any(|(_, _, m)| m.contains(needle))
    }
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) };
    }
}

/// Reference length of the default chain (10 particles of the default radius).
pub const L0: f64 = 2.0 * 10.0 * chain::DEFAULT_RADIUS_M;

/// The real outputs of the chain (design.md's list plus the probes).
pub fn real_outputs() -> Vec<u32> {
    chain::VARIABLES
        .iter()
        .filter(|v| v.causality == hotpress_fmu::variables::Causality::Output && v.ty == hotpress_fmu::variables::VarType::Real)
        .map(|v| v.vr)
        .collect()
}

/// A press stroke: strain and right-wall temperature ramp over `n` steps.
pub fn stroke(i: usize, n: usize) -> (f64, f64) {
    let f = i as f64 / n as f64;
    (0.02 * f * L0, 293.0 + 150.0 * f)
}

/// A scene FMU's resources: a fresh folder holding `fmu/tests/scenes/<scene>`
/// as scene.toml. Returns the folder, the FMI 2 URI and the scene's model.
pub fn scene_resources(scene: &str, tag: &str) -> (std::path::PathBuf, CString, &'static model::ModelInfo) {
    let dir = std::env::temp_dir().join(format!("hotpress_fmu_test_{}_{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes").join(scene);
    std::fs::copy(&src, dir.join(hotpress_fmu::bed::SCENE_FILE)).unwrap();
    let info = hotpress_fmu::bed::info_for_scene_file(&dir.join(hotpress_fmu::bed::SCENE_FILE)).unwrap();
    let uri = CString::new(format!("file://{}", dir.display())).unwrap();
    (dir, uri, info)
}

pub fn token_of(info: &model::ModelInfo, fmi: u32) -> CString {
    CString::new(model_description::token(info, fmi)).unwrap()
}

/// xorshift64: a reproducible stream of call choices per seed.
pub struct Rng(pub u64);
impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    pub fn pick(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}
