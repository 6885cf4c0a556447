//! The watchdog of `simulate` (`hotpress sim --step-timeout`): the FMU's
//! calls run on a worker thread that records each call (and when it began)
//! and each sample in a shared state; the caller's thread sleeps, and a
//! call that does not return within the timeout stops the run with
//! `Error::Stalled` (which FMU, which call, which step and time) and the
//! samples taken before it.
//!
//! A call into the FMU's C code cannot be interrupted in-process: the
//! worker thread is abandoned, still inside the call, with its instance and
//! the loaded library (it holds an `Arc<Fmu>`, so neither is freed under
//! it). The process must exit to reclaim it; `hotpress sim` does. Stopping
//! the call itself would need the FMU in a child process.

use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use crate::error::Error;
use crate::fmu::Fmu;
use crate::output_csv::Table;
use crate::simulate::{run_probed, SimOptions};

/// What the worker shares with the watchdog. The worker writes it at each
/// call (an uncontended lock and a clock read, no wake-up: the watchdog
/// sleeps until the timeout or the end of the run), so the watchdog costs
/// next to nothing per step.
struct Shared {
    state: Mutex<Watched>,
    ended: Condvar,
}

struct Watched {
    /// The call under way: its name, communication step (0: before the
    /// first step), time, and when it began.
    call: &'static str,
    step: u64,
    time: f64,
    since: Instant,
    rows: Vec<Vec<f64>>,
    /// The run's result and the time it reached, once it has ended.
    ended: Option<(Result<(), Error>, f64)>,
}

fn lock(shared: &Shared) -> MutexGuard<'_, Watched> {
    shared.state.lock().unwrap_or_else(|p| p.into_inner())
}

/// Where the run reports its calls and samples: straight into the table
/// (no watchdog) or into the state the watchdog reads.
pub(crate) struct Probe {
    table: Table,
    /// The time the run reached (set by `run_probed`).
    pub(crate) time: f64,
    step: u64,
    shared: Option<Arc<Shared>>,
}

impl Probe {
    pub(crate) fn inline(table: Table, start_time: f64) -> Probe {
        Probe {
            table,
            time: start_time,
            step: 0,
            shared: None,
        }
    }

    /// Announces the FMI call about to be made.
    pub(crate) fn call(&mut self, call: &'static str, step: u64, time: f64) {
        self.step = step;
        if let Some(shared) = &self.shared {
            let mut w = lock(shared);
            (w.call, w.step, w.time, w.since) = (call, step, time, Instant::now());
        }
    }

    /// The last step announced.
    pub(crate) fn step(&self) -> u64 {
        self.step
    }

    pub(crate) fn row(&mut self, row: Vec<f64>) {
        match &self.shared {
            Some(shared) => lock(shared).rows.push(row),
            None => self.table.rows.push(row),
        }
    }

    pub(crate) fn into_parts(self) -> (Table, f64) {
        (self.table, self.time)
    }
}

/// Runs the simulation on a worker thread; each FMI call may take at most
/// `timeout`. Returns the samples taken, the time reached and the result.
pub(crate) fn run_watched(fmu: &Arc<Fmu>, o: &SimOptions, mut table: Table, timeout: Duration) -> (Table, f64, Result<(), Error>) {
    let shared = Arc::new(Shared {
        state: Mutex::new(Watched {
            call: "(starting)",
            step: 0,
            time: o.start_time,
            since: Instant::now(),
            rows: Vec::new(),
            ended: None,
        }),
        ended: Condvar::new(),
    });
    let (worker_shared, worker_fmu, worker_options) = (shared.clone(), fmu.clone(), o.clone());
    let spawned = std::thread::Builder::new().name("fmu-calls".into()).spawn(move || {
        let mut probe = Probe {
            table: Table::default(),
            time: worker_options.start_time,
            step: 0,
            shared: Some(worker_shared.clone()),
        };
        // a panic is caught so the watchdog learns of it at once
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            run_probed(&worker_fmu, &worker_options, &mut probe)
        }));
        let mut w = lock(&worker_shared);
        let result = result.unwrap_or_else(|_| {
            Err(Error::Usage(format!(
                "the thread running the FMU's calls panicked during {} (step {}, t = {})",
                w.call, w.step, w.time
            )))
        });
        w.ended = Some((result, probe.time));
        worker_shared.ended.notify_one();
    });
    if let Err(e) = spawned {
        let error = Error::Usage(format!("cannot start the thread for the FMU's calls: {e}"));
        return (table, o.start_time, Err(error));
    }
    let mut w = lock(&shared);
    loop {
        if let Some((result, reached)) = w.ended.take() {
            table.rows.append(&mut w.rows);
            return (table, reached, result);
        }
        // `timeout` bounds one call: the clock restarts at each announced
        // call (host work between calls is negligible beside it)
        let elapsed = w.since.elapsed();
        if elapsed >= timeout {
            let error = Error::Stalled {
                call: w.call,
                model: fmu.md.model_name.clone(),
                step: w.step,
                time: w.time,
                timeout_s: timeout.as_secs_f64(),
            };
            table.rows.append(&mut w.rows);
            return (table, w.time, Err(error));
        }
        w = shared.ended.wait_timeout(w, timeout - elapsed).unwrap_or_else(|p| p.into_inner()).0;
    }
}
