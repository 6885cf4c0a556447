//! The FMU's cost per communication step against the library called
//! directly: a 100-particle ss304 chain driven through a 1000-step press
//! stroke (strain 0 -> 2 %, right wall 293 -> 450 K). Prints one table.
//!
//!     cargo bench -p hotpress-fmu --bench fmu_stroke
//!
//! "library" = Chain::solve + Chain::solution per step (what a Rust user
//! does); "FMI 2"/"FMI 3" = set two inputs, doStep, get the five design.md
//! outputs through the C API. Median over the warm steps (the first 10 of
//! each run skipped) of 5 runs.

use hotpress::chain::{Chain, ChainLoad, ChainSpec};
use hotpress::load_path::PathOptions;
use hotpress::material::Material;
use hotpress_fmu::chain::*;
use hotpress_fmu::fmi2::*;
use hotpress_fmu::fmi3::*;
use hotpress_fmu::model;
use hotpress_fmu::model_description::token;
use std::ffi::CString;
use std::time::Instant;

const N: usize = 100;
const R: f64 = DEFAULT_RADIUS_M;
const STEPS: usize = 1000;
const RUNS: usize = 5;
const WARMUP: usize = 10;

fn load(i: usize) -> (f64, f64) {
    let s = i as f64 / STEPS as f64;
    (0.02 * s * 2.0 * N as f64 * R, 293.0 + 157.0 * s)
}

/// The library's load of step `i`.
fn chain_load(i: usize) -> ChainLoad {
    let (d, t) = load(i);
    ChainLoad {
        left_displacement_m: 0.0,
        right_displacement_m: d,
        t_left_k: 293.0,
        t_right_k: t,
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

/// Wall-clock median per warm step, and CPU time per step (the thread's CPU
/// time over whole runs / steps: getrusage ticks in microseconds, too coarse
/// for one step; less sensitive than wall time to other jobs on the machine).
struct Times {
    wall: Vec<f64>,
    cpu_s: f64,
    steps: usize,
}

impl Times {
    fn new() -> Self {
        Times {
            wall: Vec::new(),
            cpu_s: 0.0,
            steps: 0,
        }
    }
    fn extend(&mut self, o: Times) {
        self.wall.extend(o.wall);
        self.cpu_s += o.cpu_s;
        self.steps += o.steps;
    }
    fn cpu_per_step(&self) -> f64 {
        self.cpu_s / self.steps as f64
    }
}

/// The library's own split: `Chain::solve` alone and `Chain::solution` alone.
fn library_split() -> (f64, f64) {
    let (mut solve, mut solution) = (Vec::new(), Vec::new());
    for _ in 0..RUNS {
        let mut chain = Chain::new(ChainSpec::new(Material::ss304(), N, R)).unwrap();
        for i in 1..=STEPS {
            let l = chain_load(i);
            let t0 = Instant::now();
            chain.solve(l, &PathOptions::default()).unwrap();
            let t1 = Instant::now();
            std::hint::black_box(chain.solution().stress_pa);
            if i > WARMUP {
                solve.push((t1 - t0).as_secs_f64());
                solution.push(t1.elapsed().as_secs_f64());
            }
        }
    }
    (median(solve), median(solution))
}

fn library() -> (Times, usize) {
    let mut times = Vec::new();
    let mut iterations = 0;
    let c0 = hotpress::bench::thread_cpu_s();
    for _ in 0..RUNS {
        let mut chain = Chain::new(ChainSpec::new(Material::ss304(), N, R)).unwrap();
        for i in 1..=STEPS {
            let l = chain_load(i);
            let t0 = Instant::now();
            chain.solve(l, &PathOptions::default()).unwrap();
            let sol = chain.solution();
            std::hint::black_box(sol.stress_pa + sol.left_heat_flow_w);
            if i > WARMUP {
                times.push(t0.elapsed().as_secs_f64());
            }
            iterations += sol.newton_iterations;
        }
    }
    let cpu_s = hotpress::bench::thread_cpu_s() - c0;
    (
        Times {
            wall: times,
            cpu_s,
            steps: RUNS * STEPS,
        },
        iterations,
    )
}

const OUTS: [u32; 5] = [VR_LEFT_FORCE, VR_RIGHT_FORCE, VR_LEFT_HEAT_FLOW, VR_RIGHT_HEAT_FLOW, VR_STRESS];

fn fmi2() -> Times {
    let info = model::find("hotpress_chain").unwrap();
    let g = CString::new(token(info, 2)).unwrap();
    let cb = Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let mut times = Vec::new();
    let mut cpu_s = 0.0;
    unsafe {
        for _ in 0..RUNS {
            let c = fmi2Instantiate(c"bench".as_ptr(), FMI2_COSIMULATION, g.as_ptr(), std::ptr::null(), &cb, 0, 0);
            let n = N as i32;
            fmi2SetInteger(c, &VR_N, 1, &n);
            fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
            fmi2EnterInitializationMode(c);
            fmi2ExitInitializationMode(c);
            let ins = [VR_RIGHT_DISPLACEMENT, VR_RIGHT_TEMPERATURE];
            let mut out = [0.0; 5];
            let c0 = hotpress::bench::thread_cpu_s();
            for i in 1..=STEPS {
                let (d, t) = load(i);
                let t0 = Instant::now();
                fmi2SetReal(c, ins.as_ptr(), 2, [d, t].as_ptr());
                let s = fmi2DoStep(c, (i - 1) as f64 * 1e-3, 1e-3, 1);
                fmi2GetReal(c, OUTS.as_ptr(), 5, out.as_mut_ptr());
                std::hint::black_box(out);
                assert_eq!(s, Fmi2Status::Ok);
                if i > WARMUP {
                    times.push(t0.elapsed().as_secs_f64());
                }
            }
            cpu_s += hotpress::bench::thread_cpu_s() - c0;
            fmi2FreeInstance(c);
        }
    }
    Times {
        wall: times,
        cpu_s,
        steps: RUNS * STEPS,
    }
}

fn fmi3() -> Times {
    let info = model::find("hotpress_chain").unwrap();
    let g = CString::new(token(info, 3)).unwrap();
    let mut times = Vec::new();
    let mut cpu_s = 0.0;
    unsafe {
        for _ in 0..RUNS {
            let c = fmi3InstantiateCoSimulation(
                c"bench".as_ptr(),
                g.as_ptr(),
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
            let n = N as u64;
            fmi3SetUInt64(c, &VR_N, 1, &n, 1);
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0);
            fmi3ExitInitializationMode(c);
            let ins = [VR_RIGHT_DISPLACEMENT, VR_RIGHT_TEMPERATURE];
            let mut out = [0.0; 5];
            let (mut a, mut b, mut e, mut last) = (false, false, false, 0.0);
            let c0 = hotpress::bench::thread_cpu_s();
            for i in 1..=STEPS {
                let (d, t) = load(i);
                let t0 = Instant::now();
                fmi3SetFloat64(c, ins.as_ptr(), 2, [d, t].as_ptr(), 2);
                let s = fmi3DoStep(c, (i - 1) as f64 * 1e-3, 1e-3, true, &mut a, &mut b, &mut e, &mut last);
                fmi3GetFloat64(c, OUTS.as_ptr(), 5, out.as_mut_ptr(), 5);
                std::hint::black_box(out);
                assert_eq!(s, Fmi3Status::Ok);
                if i > WARMUP {
                    times.push(t0.elapsed().as_secs_f64());
                }
            }
            cpu_s += hotpress::bench::thread_cpu_s() - c0;
            fmi3FreeInstance(c);
        }
    }
    Times {
        wall: times,
        cpu_s,
        steps: RUNS * STEPS,
    }
}

fn main() {
    // interleave to share whatever the machine is doing between the three
    let (mut l, mut f2, mut f3) = (Times::new(), Times::new(), Times::new());
    let mut iterations = 0;
    for _ in 0..2 {
        let (t, it) = library();
        l.extend(t);
        iterations += it;
        f2.extend(fmi2());
        f3.extend(fmi3());
    }
    let (solve, solution) = library_split();
    let (ml, m2, m3) = (median(l.wall.clone()), median(f2.wall.clone()), median(f3.wall.clone()));
    println!(
        "chain N={N}, {STEPS}-step stroke, {} runs, {:.2} Newton iterations per step",
        2 * RUNS,
        iterations as f64 / (2 * RUNS * STEPS) as f64
    );
    println!(
        "{:<10} {:>14} {:>12} {:>16} {:>12}",
        "path", "wall us/step", "vs library", "CPU us/step", "vs library"
    );
    println!(
        "{:<10} {:>14.2} {:>12} {:>16.2} {:>12}",
        "library",
        ml * 1e6,
        "",
        l.cpu_per_step() * 1e6,
        ""
    );
    for (name, m, t) in [("FMI 2", m2, &f2), ("FMI 3", m3, &f3)] {
        println!(
            "{:<10} {:>14.2} {:>+11.1}% {:>16.2} {:>+11.1}%",
            name,
            m * 1e6,
            (m / ml - 1.0) * 100.0,
            t.cpu_per_step() * 1e6,
            (t.cpu_per_step() / l.cpu_per_step() - 1.0) * 100.0
        );
    }
    println!(
        "library split (wall median): Chain::solve {:.2} us, Chain::solution {:.2} us",
        solve * 1e6,
        solution * 1e6
    );
    // the same figures as ledger rows, for `hotpress bench merge`
    let row = |case: &str, t: &Times, baseline: Option<f64>| {
        let m = median(t.wall.clone());
        hotpress::bench::BenchRow {
            case: case.into(),
            size: N,
            median_s: m,
            min_s: t.wall.iter().copied().fold(f64::INFINITY, f64::min),
            max_s: t.wall.iter().copied().fold(0.0, f64::max),
            cpu_median_s: t.cpu_per_step(),
            peak_memory_bytes: None,
            iterations: iterations / 2,
            baseline: baseline.map_or(String::new(), |b| format!("library {:.3e} s/step", b)),
            ratio: baseline.map(|b| m / b),
            note: format!(
                "per warm step of a {STEPS}-step stroke, {} runs; CPU column: per step over whole runs; target 20 us",
                2 * RUNS
            ),
        }
    };
    let rows = [
        row("chain step through the library (Chain::solve + solution)", &l, None),
        row("FMU doStep, chain, warm (FMI 2.0: set 2, doStep, get 5)", &f2, Some(ml)),
        row("FMU doStep, chain, warm (FMI 3.0: set 2, doStep, get 5)", &f3, Some(ml)),
    ];
    hotpress::bench::write_rows_to_env(&rows).expect("writing HOTPRESS_BENCH_JSON");
}
