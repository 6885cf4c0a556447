//! Installing and running LIGGGHTS, and reading the per-stage timings from its log.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Names the Debian package's binary has had.
pub const BINARIES: [&str; 2] = ["liggghts", "lmp_auto"];

/// The LIGGGHTS binary on PATH, if any.
pub fn find_binary() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    for dir in std::env::split_paths(&path) {
        for b in BINARIES {
            let p = dir.join(b);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

/// Finds LIGGGHTS, installing the Debian package (`apt-get update`, then
/// `apt-get install -y liggghts`) when it is missing.
pub fn ensure_installed() -> Result<PathBuf> {
    if let Some(p) = find_binary() {
        return Ok(p);
    }
    eprintln!("liggghts not on PATH: apt-get update && apt-get install -y liggghts (may take minutes)");
    let ok = |c: &mut Command| c.status().map(|s| s.success()).unwrap_or(false);
    if !ok(Command::new("apt-get").arg("update")) || !ok(Command::new("apt-get").args(["install", "-y", "liggghts"])) {
        bail!("could not install the Debian package liggghts with apt-get (needs root and network)");
    }
    find_binary().context("liggghts installed but no binary (liggghts or lmp_auto) on PATH")
}

/// Loop time and timesteps of one stage, summed over its `run`s.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct StageTime {
    pub loop_s: f64,
    pub steps: u64,
    pub runs: usize,
    /// Residual history of the stage, (timestep, residual), from the thermo lines.
    #[serde(skip)]
    pub history: Vec<(u64, f64)>,
}

impl StageTime {
    /// Steps still needed to bring the residual to `tol`, extrapolated from the
    /// exponential decay over the last third of the history; None when it is
    /// already below `tol` or does not decay.
    pub fn extrapolated_steps_to(&self, tol: f64) -> Option<f64> {
        let h = &self.history;
        let &(s1, r1) = h.last()?;
        if r1 < tol || h.len() < 6 {
            return None;
        }
        let &(s0, r0) = &h[h.len() - h.len() / 3 - 1];
        let rate = (r0 / r1).ln() / (s1 - s0) as f64;
        (rate > 0.0).then(|| (r1 / tol).ln() / rate)
    }

    /// Loop time per step (s).
    pub fn per_step_s(&self) -> f64 {
        self.loop_s / self.steps.max(1) as f64
    }
}

/// What one LIGGGHTS run cost.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct LiggghtsRun {
    /// Wall time of the whole process, start-up and output included (s).
    pub process_s: f64,
    /// CPU time (user + system) of the process (s): on a shared machine, what it costs.
    pub process_cpu_s: f64,
    pub moving: StageTime,
    pub mechanical: StageTime,
    pub thermal: StageTime,
    /// The second thermal stage of a deck that has one (`SecondThermal`).
    pub thermal2: StageTime,
    /// The residuals the deck printed when each stage ended.
    pub mech_residual: Option<f64>,
    pub thermal_residual: Option<f64>,
    pub thermal2_residual: Option<f64>,
}

impl LiggghtsRun {
    /// Loop time of the three stages (what a user waits for the static state).
    pub fn stages_s(&self) -> f64 {
        self.moving.loop_s + self.mechanical.loop_s + self.thermal.loop_s
    }
}

/// Reads `Loop time of X on P procs for N steps` lines between the
/// `HOTPRESS_STAGE` markers the deck prints.
pub fn parse_log(text: &str) -> LiggghtsRun {
    let mut run = LiggghtsRun::default();
    let mut stage: Option<&str> = None;
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("HOTPRESS_STAGE ") {
            let words: Vec<&str> = rest.split_whitespace().collect();
            match words.as_slice() {
                [s, "begin", ..] => {
                    stage = Some(match *s {
                        "move" => "move",
                        "mech" => "mech",
                        "thermal2" => "thermal2",
                        _ => "thermal",
                    })
                }
                ["mech", "end", "rF", v, ..] => {
                    run.mech_residual = v.parse().ok();
                    stage = None;
                }
                ["thermal", "end", "rQ", v, ..] => {
                    run.thermal_residual = v.parse().ok();
                    stage = None;
                }
                ["thermal2", "end", "rQ", v, ..] => {
                    run.thermal2_residual = v.parse().ok();
                    stage = None;
                }
                _ => stage = None,
            }
            continue;
        }
        // thermo lines: step cpu ke v_rF v_rQ ...
        let w: Vec<&str> = line.split_whitespace().collect();
        if w.len() >= 5 {
            if let (Ok(step), Ok(rf), Ok(rq)) = (w[0].parse::<u64>(), w[3].parse::<f64>(), w[4].parse::<f64>()) {
                let (st, r) = match stage {
                    Some("mech") => (&mut run.mechanical, rf),
                    Some("thermal") => (&mut run.thermal, rq),
                    Some("thermal2") => (&mut run.thermal2, rq),
                    _ => continue,
                };
                if st.history.last().map(|l| l.0) != Some(step) {
                    st.history.push((step, r));
                }
                continue;
            }
        }
        if let Some(rest) = line.strip_prefix("Loop time of ") {
            let w: Vec<&str> = rest.split_whitespace().collect();
            // "X on P procs for N steps with M atoms"
            let (Some(t), Some(n)) = (
                w.first().and_then(|s| s.parse::<f64>().ok()),
                w.get(5).and_then(|s| s.parse::<u64>().ok()),
            ) else {
                continue;
            };
            let st = match stage {
                Some("move") => &mut run.moving,
                Some("mech") => &mut run.mechanical,
                Some("thermal") => &mut run.thermal,
                Some("thermal2") => &mut run.thermal2,
                _ => continue,
            };
            st.loop_s += t;
            st.steps += n;
            st.runs += 1;
        }
    }
    run
}

/// CPU time of the waited-for children of this process (s).
fn children_cpu_s() -> f64 {
    let mut ru: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: getrusage writes into the struct we own.
    unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut ru) };
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    tv(ru.ru_utime) + tv(ru.ru_stime)
}

/// Runs `in.liggghts` in `dir` (log in `log.liggghts`, screen output in `screen.liggghts`:
/// `-screen none` makes LIGGGHTS 3.8 crash when it reports a mesh), timing the process.
pub fn run_deck(binary: &Path, dir: &Path) -> Result<LiggghtsRun> {
    let c0 = children_cpu_s();
    let t0 = Instant::now();
    let out = Command::new(binary)
        .args(["-in", "in.liggghts", "-log", "log.liggghts", "-screen", "screen.liggghts"])
        .current_dir(dir)
        .env("OMPI_MCA_btl_base_warn_component_unused", "0")
        .output()
        .with_context(|| format!("starting {}", binary.display()))?;
    let process_s = t0.elapsed().as_secs_f64();
    let process_cpu_s = children_cpu_s() - c0;
    let log = std::fs::read_to_string(dir.join("log.liggghts")).unwrap_or_default();
    if !out.status.success() || log.contains("ERROR") {
        let err: Vec<&str> = log.lines().filter(|l| l.contains("ERROR")).collect();
        bail!("liggghts failed in {} ({}): {}", dir.display(), out.status, err.join("; "));
    }
    let mut run = parse_log(&log);
    run.process_s = process_s;
    run.process_cpu_s = process_cpu_s;
    Ok(run)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_stages_are_summed() {
        let log = "HOTPRESS_STAGE move begin\nLoop time of 0.5 on 1 procs for 100 steps with 3 atoms\nHOTPRESS_STAGE move end\n\
                   HOTPRESS_STAGE mech begin\nLoop time of 0.25 on 1 procs for 50 steps with 3 atoms\nLoop time of 0.25 on 1 procs for 50 steps with 3 atoms\n\
                   HOTPRESS_STAGE mech end rF 1.5e-7\nHOTPRESS_STAGE thermal begin\nLoop time of 1 on 1 procs for 10 steps with 3 atoms\n\
                   HOTPRESS_STAGE thermal end rQ 2e-6 rF 1e-7\nLoop time of 9 on 1 procs for 0 steps with 3 atoms\n";
        let r = parse_log(log);
        assert_eq!(
            (r.moving.steps, r.mechanical.steps, r.mechanical.runs, r.thermal.steps),
            (100, 100, 2, 10)
        );
        assert!((r.stages_s() - 2.0).abs() < 1e-12);
        assert_eq!((r.mech_residual, r.thermal_residual), (Some(1.5e-7), Some(2e-6)));
        // a second thermal stage is timed on its own, not added to the first
        let log2 = format!(
            "{log}HOTPRESS_STAGE thermal2 begin\nLoop time of 3 on 1 procs for 30 steps with 3 atoms\nHOTPRESS_STAGE thermal2 end rQ 4e-6 rF 1e-7\n"
        );
        let r2 = parse_log(&log2);
        assert_eq!((r2.thermal.steps, r2.thermal2.steps, r2.thermal2_residual), (10, 30, Some(4e-6)));
        assert!((r2.stages_s() - 2.0).abs() < 1e-12);
    }
}
