//! Importer overhead per doStep on the trivial C FMU (FMI 2.0 and 3.0),
//! and fmpy's on the same FMI 2.0 FMU in the same run when a Python with
//! fmpy is available (HOTPRESS_PYTHON, or the repo's .venv).
//!
//!   cargo bench -p hotpress-coupler --bench step_overhead

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::PathBuf;
use std::process::Command;

const STEPS: usize = 1_000_000;

const FMPY_SCRIPT: &str = r#"
import sys, time, shutil
from fmpy import read_model_description, extract
from fmpy.fmi2 import FMU2Slave
path, steps = sys.argv[1], int(sys.argv[2])
md = read_model_description(path)
d = extract(path)
fmu = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName='b')
fmu.instantiate(); fmu.setupExperiment(startTime=0.0); fmu.enterInitializationMode(); fmu.exitInitializationMode()
h = 1e-3; t = 0.0
t0 = time.perf_counter()
for i in range(steps):
    fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h); t += h
plain = (time.perf_counter() - t0) / steps * 1e9
vin = [0, 3]; vout = [1, 4]
t0 = time.perf_counter()
for i in range(steps):
    fmu.setReal(vin, [1e-9 * i, 0.0]); fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h); fmu.getReal(vout); t += h
with_gs = (time.perf_counter() - t0) / steps * 1e9
fmu.terminate(); fmu.freeInstance(); shutil.rmtree(d, ignore_errors=True)
print(f"{plain:.1f} {with_gs:.1f}")
"#;

fn python() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("HOTPRESS_PYTHON") {
        return Some(p.into());
    }
    let venv = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.venv/bin/python");
    venv.exists().then_some(venv)
}

/// A ledger row as JSON (the fields of `hotpress::bench::BenchRow`; this
/// crate does not depend on hotpress), for `hotpress bench merge`.
fn row(case: &str, steps: usize, ns: f64, baseline: &str, ratio: Option<f64>, note: &str) -> String {
    format!(
        r#"{{"case":{case:?},"size":1,"median_s":{s:e},"min_s":{s:e},"max_s":{s:e},"cpu_median_s":{s:e},"peak_memory_bytes":null,"iterations":{steps},"baseline":{baseline:?},"ratio":{r},"note":{note:?}}}"#,
        s = ns * 1e-9,
        r = ratio.map_or("null".to_string(), |x| format!("{x:e}"))
    )
}

fn write_rows(rows: &[String]) {
    if let Some(p) = std::env::var_os("HOTPRESS_BENCH_JSON") {
        std::fs::write(p, format!("[{}]", rows.join(","))).expect("writing HOTPRESS_BENCH_JSON");
    }
}

fn main() {
    println!("| importer | FMI | steps | ns per doStep | ns per set(2)+doStep+get(2) |");
    println!("|---|---|---|---|---|");
    let mut ours = Vec::new();
    for version in [2u8, 3] {
        let fmu = common::trivial_fmu(version);
        let r = hotpress_coupler::bench::step_overhead(&fmu, ["u", "d"], ["y", "x"], STEPS).expect("benchmark run");
        println!(
            "| hotpress-coupler | {version}.0 | {} | {:.1} | {:.1} |",
            r.steps, r.ns_per_step, r.ns_per_step_with_get_set
        );
        ours.push((version, r));
    }
    let note = "trivial C FMU; wall-clock mean per step over one run of the loop (all four time columns are that mean: CPU not measured separately)";
    let our_rows = |fmpy: Option<f64>| -> Vec<String> {
        ours.iter()
            .map(|(v, r)| {
                row(
                    &format!("importer overhead per doStep, hotpress-coupler (FMI {v}.0, trivial FMU)"),
                    r.steps,
                    r.ns_per_step,
                    if fmpy.is_some() { "fmpy (FMI 2.0), same run" } else { "" },
                    fmpy.map(|f| f / r.ns_per_step),
                    note,
                )
            })
            .collect()
    };
    let Some(py) = python() else {
        println!("(fmpy not measured: no HOTPRESS_PYTHON and no .venv)");
        write_rows(&our_rows(None));
        return;
    };
    let fmpy_steps = STEPS / 10;
    let out = Command::new(&py)
        .args(["-c", FMPY_SCRIPT])
        .arg(common::trivial_fmu(2))
        .arg(fmpy_steps.to_string())
        .output();
    match out {
        Ok(o) if o.status.success() => {
            let s = String::from_utf8_lossy(&o.stdout);
            let v: Vec<&str> = s.split_whitespace().collect();
            println!("| fmpy | 2.0 | {fmpy_steps} | {} | {} |", v[0], v[1]);
            let fmpy: f64 = v[0].parse().unwrap_or(f64::NAN);
            let mut rows = our_rows(Some(fmpy));
            rows.push(row(
                "importer overhead per doStep, fmpy (FMI 2.0, trivial FMU)",
                fmpy_steps,
                fmpy,
                "",
                None,
                note,
            ));
            write_rows(&rows);
        }
        Ok(o) => {
            println!("(fmpy run failed: {})", String::from_utf8_lossy(&o.stderr).trim());
            write_rows(&our_rows(None));
        }
        Err(e) => {
            println!("(cannot run {}: {e})", py.display());
            write_rows(&our_rows(None));
        }
    }
}
