//! Long random call sequences against every model (chain, rod, scene bed)
//! in FMI 2 and FMI 3, on many threads at once: hostile inputs and
//! parameters (NaN, +-inf, +-1e300, out of range), zero, negative and
//! non-finite step sizes, wrong communication points, null pointers,
//! states saved, restored and serialised at random. An oracle of the
//! standard's state machine predicts each status: Error for every hostile
//! argument and every call in a state that does not allow it, Ok for every
//! legal call at physically sane loads; at extreme but in-range loads (walls
//! crushed through the bed, 1e5 K) a step may succeed, be discarded or be
//! refused, and the oracle follows what it returned. Always: never Fatal,
//! never a crash, never a caught panic in the log, finite outputs after
//! every successful step, and the same seed gives the same transcript on
//! every thread (instances are independent).

mod common;
use common::*;
use hotpress_fmu::fmi2::*;
use hotpress_fmu::fmi3::*;
use hotpress_fmu::model::ModelInfo;
use hotpress_fmu::variables::{Causality, VarType};
use std::ffi::{c_void, CString};
use std::ptr::null_mut;

#[derive(Clone, Copy, PartialEq, Debug)]
enum P {
    Instantiated,
    Init,
    Step,
    Failed,
    Terminated,
}

const OK: i32 = 0;
const DISCARD: i32 = 2;
const ERROR: i32 = 3;

/// One FMI version's calls, statuses as integers (0 OK .. 4 Fatal).
trait Api {
    fn enter_init(&self) -> i32;
    fn exit_init(&self) -> i32;
    fn step(&self, t: f64, h: f64) -> i32;
    fn terminate(&self) -> i32;
    fn reset(&self) -> i32;
    fn set_real(&self, vr: u32, x: f64) -> i32;
    fn set_int(&self, vr: u32, x: i32) -> i32;
    fn get_real(&self, vr: u32) -> (i32, f64);
    fn get_real_null(&self) -> i32;
    fn get_state(&self, s: &mut *mut c_void) -> i32;
    fn set_state(&self, s: *mut c_void) -> i32;
    fn free_state(&self, s: &mut *mut c_void) -> i32;
    /// Serialise `s`, read it back as a new state, set it, free it.
    fn roundtrip(&self, s: *mut c_void) -> i32;
    fn log_has(&self, needle: &str) -> bool;
    fn last_log(&self) -> String;
}

impl Api for Fmu2 {
    fn enter_init(&self) -> i32 {
        unsafe {
            let a = fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0) as i32;
            a.max(fmi2EnterInitializationMode(self.c) as i32)
        }
    }
    fn exit_init(&self) -> i32 {
        unsafe { fmi2ExitInitializationMode(self.c) as i32 }
    }
    fn step(&self, t: f64, h: f64) -> i32 {
        unsafe { fmi2DoStep(self.c, t, h, 0) as i32 }
    }
    fn terminate(&self) -> i32 {
        unsafe { fmi2Terminate(self.c) as i32 }
    }
    fn reset(&self) -> i32 {
        unsafe { fmi2Reset(self.c) as i32 }
    }
    fn set_real(&self, vr: u32, x: f64) -> i32 {
        Fmu2::set_real(self, vr, x) as i32
    }
    fn set_int(&self, vr: u32, x: i32) -> i32 {
        Fmu2::set_int(self, vr, x) as i32
    }
    fn get_real(&self, vr: u32) -> (i32, f64) {
        let mut v = f64::NAN;
        (unsafe { fmi2GetReal(self.c, &vr, 1, &mut v) } as i32, v)
    }
    fn get_real_null(&self) -> i32 {
        let mut v = 0.0;
        unsafe { fmi2GetReal(self.c, std::ptr::null(), 1, &mut v) as i32 }
    }
    fn get_state(&self, s: &mut *mut c_void) -> i32 {
        unsafe { fmi2GetFMUstate(self.c, s) as i32 }
    }
    fn set_state(&self, s: *mut c_void) -> i32 {
        unsafe { fmi2SetFMUstate(self.c, s) as i32 }
    }
    fn free_state(&self, s: &mut *mut c_void) -> i32 {
        unsafe { fmi2FreeFMUstate(self.c, s) as i32 }
    }
    fn roundtrip(&self, s: *mut c_void) -> i32 {
        unsafe {
            let mut n = 0;
            let a = fmi2SerializedFMUstateSize(self.c, s, &mut n) as i32;
            if a != OK {
                return a;
            }
            let mut buf = vec![0 as Fmi2Byte; n];
            let b = fmi2SerializeFMUstate(self.c, s, buf.as_mut_ptr(), n) as i32;
            if b != OK {
                return b;
            }
            let mut t: Fmi2FmuState = null_mut();
            let c = fmi2DeSerializeFMUstate(self.c, buf.as_ptr(), n, &mut t) as i32;
            if c != OK {
                return c;
            }
            let d = fmi2SetFMUstate(self.c, t) as i32;
            d.max(fmi2FreeFMUstate(self.c, &mut t) as i32)
        }
    }
    fn log_has(&self, needle: &str) -> bool {
        self.logged(needle)
    }
    fn last_log(&self) -> String {
        format!("{:?}", Fmu2::last_log(self))
    }
}

impl Api for Fmu3 {
    fn enter_init(&self) -> i32 {
        unsafe { fmi3EnterInitializationMode(self.c, false, 0.0, 0.0, false, 0.0) as i32 }
    }
    fn exit_init(&self) -> i32 {
        unsafe { fmi3ExitInitializationMode(self.c) as i32 }
    }
    fn step(&self, t: f64, h: f64) -> i32 {
        Fmu3::step(self, t, h).0 as i32
    }
    fn terminate(&self) -> i32 {
        unsafe { fmi3Terminate(self.c) as i32 }
    }
    fn reset(&self) -> i32 {
        unsafe { fmi3Reset(self.c) as i32 }
    }
    fn set_real(&self, vr: u32, x: f64) -> i32 {
        Fmu3::set_real(self, vr, x) as i32
    }
    fn set_int(&self, vr: u32, x: i32) -> i32 {
        unsafe { fmi3SetInt32(self.c, &vr, 1, &x, 1) as i32 }
    }
    fn get_real(&self, vr: u32) -> (i32, f64) {
        let mut v = f64::NAN;
        (unsafe { fmi3GetFloat64(self.c, &vr, 1, &mut v, 1) } as i32, v)
    }
    fn get_real_null(&self) -> i32 {
        let vr = 0u32;
        unsafe { fmi3GetFloat64(self.c, &vr, 1, null_mut(), 1) as i32 }
    }
    fn get_state(&self, s: &mut *mut c_void) -> i32 {
        unsafe { fmi3GetFMUState(self.c, s) as i32 }
    }
    fn set_state(&self, s: *mut c_void) -> i32 {
        unsafe { fmi3SetFMUState(self.c, s) as i32 }
    }
    fn free_state(&self, s: &mut *mut c_void) -> i32 {
        unsafe { fmi3FreeFMUState(self.c, s) as i32 }
    }
    fn roundtrip(&self, s: *mut c_void) -> i32 {
        unsafe {
            let mut n = 0;
            let a = fmi3SerializedFMUStateSize(self.c, s, &mut n) as i32;
            if a != OK {
                return a;
            }
            let mut buf = vec![0u8; n];
            let b = fmi3SerializeFMUState(self.c, s, buf.as_mut_ptr(), n) as i32;
            if b != OK {
                return b;
            }
            let mut t: Fmi3FmuState = null_mut();
            let c = fmi3DeserializeFMUState(self.c, buf.as_ptr(), n, &mut t) as i32;
            if c != OK {
                return c;
            }
            let d = fmi3SetFMUState(self.c, t) as i32;
            d.max(fmi3FreeFMUState(self.c, &mut t) as i32)
        }
    }
    fn log_has(&self, needle: &str) -> bool {
        self.logged(needle)
    }
    fn last_log(&self) -> String {
        format!("{:?}", self.log.lock().unwrap().last())
    }
}

/// A model under test: its inputs with sane and extreme (in range) values,
/// a fixed real parameter with a valid value, and its real outputs.
struct Target {
    name: &'static str,
    info: &'static ModelInfo,
    res2: Option<CString>,
    res3: Option<CString>,
    /// (input, sane values, extreme values)
    inputs: Vec<(u32, Vec<f64>, Vec<f64>)>,
    parameter: (u32, f64),
    /// An Integer / structural parameter and values its range refuses.
    integer: (u32, Vec<i32>),
    outputs: Vec<u32>,
    /// The bed solver may miss an equilibrium at sane loads reached from an
    /// extreme state (FIRE from a scattered bed): Discard is then the answer.
    may_discard: bool,
    calls: usize,
}

fn real_outputs_of(info: &ModelInfo) -> Vec<u32> {
    info.variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == VarType::Real && v.dimension.is_none())
        .map(|v| v.vr)
        .collect()
}

/// The models under test; `full` adds the bed's slow extremes (a bed crushed
/// to 3% of its width, walls at 1e5 K or 1e-3 K), whose failed steps cost the
/// bed solver seconds each (every cut of the load increment relaxes with
/// FIRE again): they run in the ignored long test only.
fn targets(full: bool) -> Vec<Target> {
    use hotpress_fmu::{bed, chain};
    let chain_info = hotpress_fmu::model::find("hotpress_chain").unwrap();
    let rod_info = hotpress_fmu::model::find("hotpress_rod").unwrap();
    let chain_inputs = || {
        vec![
            (chain::VR_LEFT_DISPLACEMENT, vec![0.0, 2e-3 * L0], vec![-1e3, 1.5 * L0]),
            (chain::VR_RIGHT_DISPLACEMENT, vec![1e-4 * L0, 5e-3 * L0], vec![1e3, -1e3, 0.9 * L0]),
            (chain::VR_LEFT_TEMPERATURE, vec![293.0, 350.0], vec![1e-3, 1e5]),
            (chain::VR_RIGHT_TEMPERATURE, vec![293.0, 600.0], vec![1e5]),
        ]
    };
    let (dir, uri, bed_info) = scene_resources("lattice_2d.toml", "random");
    let top = |o| bed::wall_vr(3, o);
    let bottom = |o| bed::wall_vr(2, o);
    vec![
        Target {
            name: "chain",
            info: chain_info,
            res2: None,
            res3: None,
            inputs: chain_inputs(),
            parameter: (chain::VR_RADIUS, chain::DEFAULT_RADIUS_M),
            integer: (chain::VR_N, vec![0, -5, 2_000_000_000]),
            outputs: real_outputs_of(chain_info),
            may_discard: false,
            calls: 1000,
        },
        Target {
            name: "rod",
            info: rod_info,
            res2: None,
            res3: None,
            inputs: chain_inputs(),
            parameter: (chain::VR_RADIUS, chain::DEFAULT_RADIUS_M),
            integer: (hotpress_fmu::rod::VR_CELLS, vec![0, -1, 2_000_000_000]),
            outputs: real_outputs_of(rod_info),
            may_discard: false,
            calls: 1000,
        },
        Target {
            name: "bed",
            info: bed_info,
            res2: Some(uri),
            res3: Some(CString::new(dir.display().to_string()).unwrap()),
            inputs: if full {
                vec![
                    (top(bed::DISPLACEMENT), vec![1e-4, 3e-4], vec![1e3, -1e3, 0.02]),
                    (top(bed::TEMPERATURE), vec![293.0, 393.0], vec![1e5, 1e-3]),
                    (bottom(bed::TEMPERATURE), vec![293.0, 320.0], vec![1e5]),
                    (bed::wall_vr(1, bed::DISPLACEMENT), vec![0.0, 1e-4], vec![-1e3, 0.031]),
                ]
            } else {
                // crossing walls (refused at once) and walls pulled far apart
                vec![
                    (top(bed::DISPLACEMENT), vec![1e-4, 3e-4], vec![1e3, 0.05]),
                    (top(bed::TEMPERATURE), vec![293.0, 393.0], vec![]),
                    (bottom(bed::TEMPERATURE), vec![293.0, 320.0], vec![]),
                    (bed::wall_vr(1, bed::DISPLACEMENT), vec![0.0, 1e-4], vec![1e3]),
                ]
            },
            parameter: (top(bed::H_WALL), 1e6),
            integer: (bed::VR_INCREMENTS, vec![0, -3, 2_000_000_000]),
            outputs: real_outputs_of(bed_info),
            may_discard: true,
            calls: if full { 1000 } else { 400 },
        },
    ]
}

#[derive(Clone)]
struct Oracle {
    phase: P,
    time: f64,
    /// Per input: does it hold an extreme value?
    extreme: Vec<bool>,
}

impl Oracle {
    fn fresh(n_inputs: usize) -> Self {
        Oracle {
            phase: P::Instantiated,
            time: 0.0,
            extreme: vec![false; n_inputs],
        }
    }
    fn any_extreme(&self) -> bool {
        self.extreme.iter().any(|e| *e)
    }
}

const HOSTILE: [f64; 5] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300];
const BAD_STEPS: [f64; 5] = [0.0, -0.1, f64::NAN, f64::INFINITY, f64::NEG_INFINITY];

/// The statuses of a run's calls, and its last outputs (bits).
type Transcript = (Vec<i32>, Vec<u64>);

/// Runs the target's random calls on one instance.
fn run(api: &dyn Api, t: &Target, seed: u64) -> Transcript {
    let calls = t.calls;
    let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let mut o = Oracle::fresh(t.inputs.len());
    let mut saved: Option<(*mut c_void, Oracle)> = None;
    let mut transcript = Vec::with_capacity(calls);
    let settable = |p: P| matches!(p, P::Instantiated | P::Init | P::Step);
    let readable = |p: P| matches!(p, P::Init | P::Step | P::Failed | P::Terminated);
    for i in 0..calls {
        let k = rng.pick(18);
        let tc = std::time::Instant::now();
        let (got, allowed): (i32, Vec<i32>) = match k {
            0 => {
                let w = if o.phase == P::Instantiated { OK } else { ERROR };
                if w == OK {
                    o.phase = P::Init;
                }
                (api.enter_init(), vec![w])
            }
            1 => {
                let got = api.exit_init();
                let allowed = if o.phase != P::Init {
                    vec![ERROR]
                } else if o.any_extreme() {
                    vec![OK, ERROR]
                } else {
                    vec![OK]
                };
                if o.phase == P::Init && got == OK {
                    o.phase = P::Step;
                }
                (got, allowed)
            }
            2..=5 => {
                let got = api.step(o.time, 0.1);
                let allowed = if o.phase != P::Step {
                    vec![ERROR]
                } else if o.any_extreme() {
                    vec![OK, DISCARD, ERROR]
                } else if t.may_discard {
                    vec![OK, DISCARD]
                } else {
                    vec![OK]
                };
                if o.phase == P::Step {
                    match got {
                        OK => {
                            o.time += 0.1;
                            for vr in &t.outputs {
                                let (s, x) = api.get_real(*vr);
                                assert!(s == OK && x.is_finite(), "{}: output {vr} = {x} after an OK step", t.name);
                            }
                        }
                        DISCARD => o.phase = P::Failed,
                        _ => {}
                    }
                }
                (got, allowed)
            }
            6 => {
                // zero, negative, non-finite step sizes, or the wrong communication point
                let got = if rng.pick(3) == 0 {
                    api.step(o.time + 1.0, 0.1)
                } else {
                    api.step(o.time, BAD_STEPS[rng.pick(BAD_STEPS.len())])
                };
                (got, vec![ERROR])
            }
            7..=9 => {
                let j = rng.pick(t.inputs.len());
                let (vr, sane, extreme) = &t.inputs[j];
                let (x, ext) = if rng.pick(4) == 0 && !extreme.is_empty() {
                    (extreme[rng.pick(extreme.len())], true)
                } else {
                    (sane[rng.pick(sane.len())], false)
                };
                let w = if settable(o.phase) { OK } else { ERROR };
                if w == OK {
                    o.extreme[j] = ext;
                }
                (api.set_real(*vr, x), vec![w])
            }
            10 => {
                let (vr, _, _) = &t.inputs[rng.pick(t.inputs.len())];
                (api.set_real(*vr, HOSTILE[rng.pick(HOSTILE.len())]), vec![ERROR])
            }
            11 => {
                // a fixed parameter: hostile values always refused, a valid one before initialisation only
                let (vr, x) = t.parameter;
                if rng.pick(2) == 0 {
                    (api.set_real(vr, HOSTILE[rng.pick(HOSTILE.len())]), vec![ERROR])
                } else {
                    let w = if matches!(o.phase, P::Instantiated | P::Init) { OK } else { ERROR };
                    (api.set_real(vr, x), vec![w])
                }
            }
            12 => {
                let (vr, bad) = &t.integer;
                (api.set_int(*vr, bad[rng.pick(bad.len())]), vec![ERROR])
            }
            13 => {
                let vr = t.outputs[rng.pick(t.outputs.len())];
                let (s, _) = api.get_real(vr);
                let w = if readable(o.phase) { OK } else { ERROR };
                let bad = [api.get_real(123_456).0, api.get_real_null()];
                (s.max(if bad == [ERROR, ERROR] { s } else { 99 }), vec![w])
            }
            14 => {
                let w = if matches!(o.phase, P::Step | P::Failed) { OK } else { ERROR };
                if w == OK {
                    o.phase = P::Terminated;
                }
                (api.terminate(), vec![w])
            }
            15 => {
                if rng.pick(3) == 0 {
                    o = Oracle::fresh(t.inputs.len());
                    (api.reset(), vec![OK])
                } else {
                    let mut s = saved.as_ref().map_or(null_mut(), |x| x.0);
                    let got = api.get_state(&mut s);
                    saved = Some((s, o.clone()));
                    (got, vec![OK])
                }
            }
            16 => match &saved {
                Some((s, so)) => {
                    o = so.clone();
                    (api.set_state(*s), vec![OK])
                }
                None => (api.set_state(null_mut()), vec![ERROR]),
            },
            _ => match &saved {
                // serialised and read back: the oracle stays at the saved state
                Some((s, so)) => {
                    o = so.clone();
                    (api.roundtrip(*s), vec![OK])
                }
                None => (api.roundtrip(null_mut()), vec![ERROR]),
            },
        };
        assert!(
            allowed.contains(&got),
            "{} seed {seed} call {i} (kind {k}): got status {got}, the standard names {allowed:?}; oracle {:?}; log {}",
            t.name,
            o.phase,
            api.last_log()
        );
        if std::env::var_os("HOSTILE_TIMING").is_some() && tc.elapsed().as_secs_f64() > 0.2 {
            eprintln!(
                "{} seed {seed} call {i} kind {k}: {:.2} s, status {got}, extreme {:?}",
                t.name,
                tc.elapsed().as_secs_f64(),
                o.extreme
            );
        }
        transcript.push(got);
    }
    assert!(!api.log_has("caught panic"), "{}: a panic was caught", t.name);
    if let Some((mut s, _)) = saved {
        assert_eq!(api.free_state(&mut s), OK);
    }
    let last: Vec<u64> = t.outputs.iter().map(|vr| api.get_real(*vr).1.to_bits()).collect();
    (transcript, last)
}

fn instance(t: &Target, fmi: u32) -> Box<dyn Api> {
    if fmi == 2 {
        Box::new(Fmu2::for_model(&token_of(t.info, 2), t.res2.as_deref()))
    } else {
        Box::new(Fmu3::for_model(&token_of(t.info, 3), t.res3.as_deref()))
    }
}

#[test]
fn thousands_of_random_calls_on_every_model_and_version_on_many_threads() {
    random_calls_on_threads(&targets(false), 3);
}

/// The bed at its slow extremes too (minutes; not in CI):
/// `cargo test --release -p hotpress-fmu --test hostile_random_calls -- --ignored`.
#[test]
#[ignore]
fn long_random_calls_with_the_bed_at_its_extremes() {
    let all = targets(true);
    random_calls_on_threads(&all[2..], 4);
}

fn random_calls_on_threads(targets: &[Target], seeds: u64) {
    // every (model, version, seed) on its own thread, all at once, each seed twice
    let results: Vec<((usize, u32, u64), Transcript)> = std::thread::scope(|s| {
        let mut hs = Vec::new();
        for (ti, t) in targets.iter().enumerate() {
            for fmi in [2u32, 3] {
                for seed in 1..=seeds {
                    for _copy in 0..2 {
                        hs.push(s.spawn(move || {
                            let t0 = std::time::Instant::now();
                            let r = run(&*instance(t, fmi), t, seed);
                            eprintln!(
                                "{} FMI {fmi} seed {seed}: {} calls in {:.2} s",
                                t.name,
                                t.calls,
                                t0.elapsed().as_secs_f64()
                            );
                            ((ti, fmi, seed), r)
                        }));
                    }
                }
            }
        }
        hs.into_iter().map(|h| h.join().expect("no panic in the harness")).collect()
    });
    let mut calls = 0;
    for pair in results.chunks(2) {
        let ((key, a), (_, b)) = (&pair[0], &pair[1]);
        assert_eq!(
            a, b,
            "{} FMI {} seed {}: two instances on two threads disagree",
            targets[key.0].name, key.1, key.2
        );
        calls += a.0.len() * 2;
        // the run reached stepping, so the legal paths were exercised too
        assert!(a.0.iter().filter(|s| **s == OK).count() > a.0.len() / 4);
    }
    assert!(calls >= 4000, "{calls} calls");
}
