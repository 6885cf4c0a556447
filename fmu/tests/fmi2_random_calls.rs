//! Thousands of random FMI 2 calls against a model of the standard's state
//! machine: every call returns exactly the status the oracle expects (OK,
//! Discard or Error), never Fatal, never a crash.

mod common;
use common::*;
use hotpress_fmu::chain::*;
use hotpress_fmu::fmi2::*;
use std::ptr::null_mut;

#[derive(Clone, Copy, PartialEq, Debug)]
enum P {
    Instantiated,
    Init,
    Step,
    Failed,
    Terminated,
}

#[derive(Clone, Copy)]
struct Oracle {
    phase: P,
    time: f64,
    disp: f64,
}

fn ok_if(c: bool) -> Fmi2Status {
    if c {
        Fmi2Status::Ok
    } else {
        Fmi2Status::Error
    }
}

#[test]
fn random_call_sequences_always_return_the_status_the_standard_names() {
    let mut calls = 0;
    for seed in 1..=12u64 {
        let f = Fmu2::new();
        let mut rng = Rng(seed * 0x9E37_79B9_7F4A_7C15);
        let mut o = Oracle {
            phase: P::Instantiated,
            time: 0.0,
            disp: 0.0,
        };
        let mut saved: Option<(Fmi2FmuState, Oracle)> = None;
        let disps = [0.0, 0.004 * L0, 0.008 * L0, 1.5 * L0];
        for _ in 0..400 {
            calls += 1;
            let k = rng.pick(16);
            let (got, want): (Fmi2Status, Fmi2Status) = unsafe {
                match k {
                    0 => (fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), ok_if(o.phase == P::Instantiated)),
                    1 => {
                        let w = ok_if(o.phase == P::Instantiated);
                        if o.phase == P::Instantiated {
                            o.phase = P::Init;
                        }
                        (fmi2EnterInitializationMode(f.c), w)
                    }
                    2 => {
                        // wrong state, or no initial equilibrium
                        let w = if o.phase != P::Init || o.disp > L0 {
                            Fmi2Status::Error
                        } else {
                            o.phase = P::Step;
                            Fmi2Status::Ok
                        };
                        (fmi2ExitInitializationMode(f.c), w)
                    }
                    3 | 4 => {
                        let w = if o.phase != P::Step {
                            Fmi2Status::Error
                        } else if o.disp > L0 {
                            o.phase = P::Failed;
                            Fmi2Status::Discard
                        } else {
                            o.time += 0.1;
                            Fmi2Status::Ok
                        };
                        let t = o.time - if w == Fmi2Status::Ok { 0.1 } else { 0.0 };
                        (fmi2DoStep(f.c, t, 0.1, 0), w)
                    }
                    5 => (fmi2DoStep(f.c, o.time, -(rng.pick(3) as f64) * 0.1, 0), Fmi2Status::Error),
                    6 => {
                        let d = disps[rng.pick(disps.len())];
                        let w = ok_if(matches!(o.phase, P::Instantiated | P::Init | P::Step));
                        if w == Fmi2Status::Ok {
                            o.disp = d;
                        }
                        (f.set_real(VR_RIGHT_DISPLACEMENT, d), w)
                    }
                    7 => {
                        let t = [293.0, 350.0, f64::NAN, -1.0][rng.pick(4)];
                        let w = ok_if(matches!(o.phase, P::Instantiated | P::Init | P::Step) && t > 0.0);
                        (
                            f.set_real(VR_LEFT_TEMPERATURE, 293.0).max_ok(f.set_real(VR_RIGHT_TEMPERATURE, t)),
                            w.max_ok(Fmi2Status::Ok),
                        )
                    }
                    8 => {
                        let mut v = 0.0;
                        (
                            fmi2GetReal(f.c, &VR_STRESS, 1, &mut v),
                            ok_if(matches!(o.phase, P::Init | P::Step | P::Failed | P::Terminated)),
                        )
                    }
                    9 => {
                        let w = ok_if(matches!(o.phase, P::Step | P::Failed));
                        if w == Fmi2Status::Ok {
                            o.phase = P::Terminated;
                        }
                        (fmi2Terminate(f.c), w)
                    }
                    10 => {
                        if rng.pick(4) == 0 {
                            o = Oracle {
                                phase: P::Instantiated,
                                time: 0.0,
                                disp: 0.0,
                            };
                            (fmi2Reset(f.c), Fmi2Status::Ok)
                        } else {
                            (
                                f.set_real(VR_RADIUS, DEFAULT_RADIUS_M),
                                ok_if(matches!(o.phase, P::Instantiated | P::Init)),
                            )
                        }
                    }
                    11 => {
                        let mut s = saved.map_or(null_mut(), |x| x.0);
                        let st = fmi2GetFMUstate(f.c, &mut s);
                        saved = Some((s, o));
                        (st, Fmi2Status::Ok)
                    }
                    12 => match saved {
                        Some((s, so)) => {
                            o = so;
                            (fmi2SetFMUstate(f.c, s), Fmi2Status::Ok)
                        }
                        None => (fmi2SetFMUstate(f.c, null_mut()), Fmi2Status::Error),
                    },
                    13 => {
                        let mut b = 0;
                        (
                            fmi2GetBooleanStatus(f.c, FMI2_TERMINATED, &mut b),
                            ok_if(matches!(o.phase, P::Step | P::Failed | P::Terminated)),
                        )
                    }
                    14 => {
                        let mut v = 0.0;
                        let vr = [1000u32, VR_TIME, VR_POSITIONS][rng.pick(3)];
                        (fmi2GetReal(f.c, &vr, 1, &mut v), Fmi2Status::Error)
                    }
                    _ => {
                        let mut d = 0.0;
                        let st = fmi2GetDirectionalDerivative(f.c, &VR_STRESS, 1, &VR_RIGHT_DISPLACEMENT, 1, &1.0, &mut d);
                        (st, ok_if(matches!(o.phase, P::Step | P::Failed | P::Terminated)))
                    }
                }
            };
            assert_eq!(
                got,
                want,
                "seed {seed}, call kind {k}, oracle {:?}; log {:?}",
                o.phase,
                f.last_log()
            );
        }
        if let Some((mut s, _)) = saved {
            unsafe { assert_eq!(fmi2FreeFMUstate(f.c, &mut s), Fmi2Status::Ok) };
        }
    }
    assert!(calls >= 4000);
}

trait MaxOk {
    fn max_ok(self, other: Self) -> Self;
}
impl MaxOk for Fmi2Status {
    /// The worse of two statuses (Error dominates OK).
    fn max_ok(self, other: Self) -> Self {
        if self as i32 >= other as i32 {
            self
        } else {
            other
        }
    }
}
