//! `hotpress sim FMU`: simulate any co-simulation FMU (FMI 2.0 or 3.0)
//! through the coupler's importer, like `fmpy simulate`; the CSV has a
//! `time` column and one column per output, in fmpy's order.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;
use hotpress_coupler::input_csv::InputTable;
use hotpress_coupler::{simulate, Fmu, ImportOptions, SimOptions};

#[derive(clap::Args)]
pub struct SimArgs {
    /// The .fmu file.
    pub fmu: PathBuf,
    /// Stop time in s.
    #[arg(long)]
    pub stop_time: f64,
    /// Communication step in s (fixed).
    #[arg(long)]
    pub step: f64,
    /// Start time in s.
    #[arg(long, default_value_t = 0.0)]
    pub start_time: f64,
    /// Start value NAME=VALUE (repeatable), set before initialisation.
    #[arg(long = "start", value_name = "NAME=VALUE")]
    pub start: Vec<String>,
    /// Input signals: CSV with header `time,<input names>`, linearly
    /// interpolated as fmpy does.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Output CSV (written atomically; a failed run writes what it computed).
    #[arg(long)]
    pub csv: PathBuf,
    /// Shared library to load with global symbols before the FMU binary
    /// (repeatable). pythonfmu FMUs need libpython this way.
    #[arg(long, value_name = "LIB")]
    pub preload: Vec<PathBuf>,
    /// Ask the FMU for debug logging.
    #[arg(long)]
    pub log: bool,
    /// The longest one FMI call (a doStep, an initialisation) may take, in
    /// s; 0 = no limit. A call that takes longer stops the run with the
    /// call, the step and the time, and the CSV keeps the samples so far.
    #[arg(long, value_name = "SECONDS", default_value_t = 600.0)]
    pub step_timeout: f64,
}

/// `--step-timeout` as the coupler's option: 0 is no watchdog.
fn step_timeout(seconds: f64) -> anyhow::Result<Option<Duration>> {
    if seconds == 0.0 {
        return Ok(None);
    }
    match Duration::try_from_secs_f64(seconds) {
        Ok(d) if seconds.is_finite() => Ok(Some(d)),
        _ => anyhow::bail!("--step-timeout must be 0 (no limit) or a positive finite number of seconds, got {seconds}"),
    }
}

/// Prints what the FMU logs on stderr: the importer hands its messages to
/// the `log` crate (target "fmu", level from the FMI status), and without a
/// logger its warnings (validity, retries) would be lost. Without `--log`
/// only the FMU's warnings: its Discard / Error / Fatal messages end the
/// one-line error of a failed run already (the FMU's last log lines), and
/// a failure stays one line.
struct Stderr;

impl log::Log for Stderr {
    fn enabled(&self, m: &log::Metadata) -> bool {
        if log::max_level() >= log::LevelFilter::Debug {
            true
        } else {
            m.target() == "fmu" && m.level() == log::Level::Warn
        }
    }
    fn log(&self, r: &log::Record) {
        if self.enabled(r.metadata()) {
            eprintln!("{} {}: {}", r.target(), r.level().as_str().to_lowercase(), r.args());
        }
    }
    fn flush(&self) {}
}

static STDERR: Stderr = Stderr;

pub fn run(args: SimArgs) -> anyhow::Result<()> {
    // the FMU's warnings always; every message with --log
    if log::set_logger(&STDERR).is_ok() {
        log::set_max_level(if args.log {
            log::LevelFilter::Debug
        } else {
            log::LevelFilter::Warn
        });
    }
    let step_timeout = step_timeout(args.step_timeout)?;
    let mut start_values = Vec::new();
    for s in &args.start {
        let (name, value) = s.split_once('=').with_context(|| format!("--start {s:?}: expected NAME=VALUE"))?;
        start_values.push((name.trim().to_string(), value.to_string()));
    }
    let input = match &args.input {
        Some(p) => Some(InputTable::read(p)?),
        None => None,
    };
    let options = ImportOptions {
        preload: args.preload.clone(),
        ..Default::default()
    };
    let fmu = Fmu::load(&args.fmu, &options).map_err(|e| anyhow::anyhow!("{}: {e}", args.fmu.display()))?;
    let o = SimOptions {
        start_time: args.start_time,
        stop_time: args.stop_time,
        step: args.step,
        start_values,
        input,
        logging_on: args.log,
        step_timeout,
    };
    match simulate(&fmu, &o) {
        Ok(table) => table
            .write_csv_atomic(&args.csv)
            .with_context(|| format!("cannot write {}", args.csv.display())),
        Err(failure) => {
            if !failure.partial.rows.is_empty() {
                failure
                    .partial
                    .write_csv_atomic(&args.csv)
                    .with_context(|| format!("cannot write {}", args.csv.display()))?;
            }
            // A plain message: the failure's text already includes its cause.
            // After a stall the FMU's thread is still in its call: returning
            // the error ends the process, which is the only way to stop it.
            Err(anyhow::anyhow!("{}: {failure}", args.fmu.display()))
        }
    }
}
