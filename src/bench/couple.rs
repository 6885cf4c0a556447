//! The README's main job as a benchmark row: `hotpress couple --check-full`
//! run as its own process (FMUs loaded through FMI, from the unpack cache),
//! so the figure is end to end as a user sees it. One unrecorded run first
//! fills the unpack cache (the first use of an archive unpacks it).

use super::BenchRow;
use anyhow::{bail, Context, Result};
use std::path::Path;
use std::process::Command;

struct Run {
    end_to_end_s: f64,
    end_to_end_cpu_s: f64,
    full_s: f64,
    full_cpu_s: f64,
    iterations: usize,
    worst_error: f64,
}

fn run_once(exe: &Path, n: usize, json: &Path) -> Result<Run> {
    let out = Command::new(exe)
        .args([
            "couple",
            "--particles",
            &n.to_string(),
            "--strain",
            "0.005",
            "--t-left",
            "293",
            "--t-right",
            "1493",
            "--check-full",
            "--json",
        ])
        .arg(json)
        .output()
        .with_context(|| format!("running {} couple", exe.display()))?;
    if !out.status.success() {
        bail!(
            "hotpress couple --particles {n} failed: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(json)?)?;
    let f = |p: &str| {
        v.pointer(p)
            .and_then(|x| x.as_f64())
            .with_context(|| format!("{p} missing in {}", json.display()))
    };
    let e = ["/error/stress_rel", "/error/heat_flow_rel", "/error/displacement_max_rel"]
        .iter()
        .filter_map(|p| v.pointer(p).and_then(|x| x.as_f64()))
        .fold(0.0f64, f64::max);
    Ok(Run {
        end_to_end_s: f("/end_to_end_s")?,
        end_to_end_cpu_s: f("/end_to_end_cpu_s")?,
        full_s: f("/full/wall_time_s")?,
        full_cpu_s: f("/full/cpu_time_s")?,
        iterations: f("/interface_iterations")? as usize,
        worst_error: e,
    })
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// One row per chain size: `repeats` runs of the README command at that size.
pub fn rows(exe: &Path, sizes: &[usize], repeats: usize) -> Result<Vec<BenchRow>> {
    let dir = tempfile_dir()?;
    let json = dir.join("couple.json");
    let mut rows = Vec::new();
    for &n in sizes {
        run_once(exe, n, &json)?; // fills the unpack cache; not recorded
        let runs: Vec<Run> = (0..repeats.max(1)).map(|_| run_once(exe, n, &json)).collect::<Result<_>>()?;
        let wall: Vec<f64> = runs.iter().map(|r| r.end_to_end_s).collect();
        let ratio = median(runs.iter().map(|r| r.full_s / r.end_to_end_s).collect());
        let cpu_ratio = median(runs.iter().map(|r| r.full_cpu_s / r.end_to_end_cpu_s).collect());
        let worst = runs.iter().map(|r| r.worst_error).fold(0.0, f64::max);
        rows.push(BenchRow {
            case: "coupled vs full chain, end to end (FMI, FMU load included; the README command)".into(),
            size: n,
            median_s: median(wall.clone()),
            min_s: wall.iter().copied().fold(f64::INFINITY, f64::min),
            max_s: wall.iter().copied().fold(0.0, f64::max),
            cpu_median_s: median(runs.iter().map(|r| r.end_to_end_cpu_s).collect()),
            peak_memory_bytes: None,
            iterations: runs[0].iterations,
            baseline: format!(
                "full chain {:.3e} s wall, {:.3e} s CPU",
                median(runs.iter().map(|r| r.full_s).collect()),
                median(runs.iter().map(|r| r.full_cpu_s).collect())
            ),
            ratio: Some(ratio),
            note: format!(
                "median of per-run speedups over {} runs (wall; CPU {cpu_ratio:.1}x; target 20x at N >= 1e5); worst error (stress, heat flow, displacement / stroke) {worst:.1e}",
                runs.len()
            ),
        });
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(rows)
}

fn tempfile_dir() -> Result<std::path::PathBuf> {
    let d = std::env::temp_dir().join(format!("hotpress-bench-couple-{}", std::process::id()));
    std::fs::create_dir_all(&d)?;
    Ok(d)
}
