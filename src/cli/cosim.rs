//! `hotpress cosim SYSTEM.toml --csv out.csv`: run a system of FMUs (see
//! hotpress_coupler::system for the file format) with Jacobi, Gauss-Seidel
//! or iterative coupling, and report the iteration per step.

use std::fmt::Write;
use std::path::PathBuf;

use anyhow::Context;
use hotpress_coupler::{run_system, StepReport, SystemSpec};

#[derive(clap::Args)]
pub struct CosimArgs {
    /// The system file (TOML).
    pub system: PathBuf,
    /// Output CSV: `time` and one column per recorded `component.variable`.
    #[arg(long)]
    pub csv: PathBuf,
    /// Per-step iteration report (CSV: time,iterations,residual,converged 0/1).
    #[arg(long)]
    pub iterations: Option<PathBuf>,
}

fn write_report(path: &std::path::Path, reports: &[StepReport]) -> anyhow::Result<()> {
    let mut f = String::from("time,iterations,residual,converged\n");
    for r in reports {
        writeln!(f, "{:?},{},{:e},{}", r.time, r.iterations, r.residual, r.converged as u8)?;
    }
    hotpress::atomic_write::write(path, f.as_bytes()).with_context(|| format!("cannot write {}", path.display()))
}

pub fn run(args: CosimArgs) -> anyhow::Result<()> {
    let spec = SystemSpec::read(&args.system)?;
    match run_system(&spec) {
        Ok(result) => {
            result
                .table
                .write_csv_atomic(&args.csv)
                .with_context(|| format!("cannot write {}", args.csv.display()))?;
            if let Some(p) = &args.iterations {
                write_report(p, &result.reports)?;
            }
            let n = result.reports.len().max(1);
            let total: usize = result.reports.iter().map(|r| r.iterations).sum();
            let max = result.reports.iter().map(|r| r.iterations).max().unwrap_or(0);
            let worst = result.reports.iter().map(|r| r.residual).fold(0.0f64, f64::max);
            println!(
                "{} steps, iterations per step: mean {:.2}, max {max}; largest final residual {worst:.2e}",
                result.reports.len(),
                total as f64 / n as f64
            );
            Ok(())
        }
        Err(failure) => {
            if !failure.partial.rows.is_empty() {
                failure.partial.write_csv_atomic(&args.csv)?;
            }
            if let Some(p) = &args.iterations {
                write_report(p, &failure.reports)?;
            }
            Err(anyhow::anyhow!("{}: {failure}", args.system.display()))
        }
    }
}
