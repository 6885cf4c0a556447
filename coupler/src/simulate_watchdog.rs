//! The watchdog of `simulate` (`hotpress sim --step-timeout`): the FMU's
//! calls run on a worker thread that announces each call and sends each
//! sample; the caller's thread waits, and a call that does not return
//! within the timeout stops the run with `Error::Stalled` (which FMU, which
//! call, which step and time) and the samples taken before it.
//!
//! A call into the FMU's C code cannot be interrupted in-process: the
//! worker thread is abandoned, still inside the call, with its instance and
//! the loaded library (it holds an `Arc<Fmu>`, so neither is freed under
//! it). The process must exit to reclaim it; `hotpress sim` does. Stopping
//! the call itself would need the FMU in a child process.

use std::sync::mpsc::{self, RecvTimeoutError, Sender};
use std::sync::Arc;
use std::time::Duration;

use crate::error::Error;
use crate::fmu::Fmu;
use crate::output_csv::Table;
use crate::simulate::{run_probed, SimOptions};

/// What the worker tells the watchdog.
enum Event {
    /// `call` is about to be made, in communication step `step` (0: before
    /// the first step), at time `time`.
    Call {
        call: &'static str,
        step: u64,
        time: f64,
    },
    Row(Vec<f64>),
    /// The run ended (its result and the time it reached).
    Done(Result<(), Error>, f64),
}

/// Where the run reports its calls and samples: straight into the table
/// (no watchdog) or to the watchdog's thread.
pub(crate) struct Probe {
    table: Table,
    /// The time the run reached (set by `run_probed`).
    pub(crate) time: f64,
    step: u64,
    tx: Option<Sender<Event>>,
}

impl Probe {
    pub(crate) fn inline(table: Table, start_time: f64) -> Probe {
        Probe {
            table,
            time: start_time,
            step: 0,
            tx: None,
        }
    }

    /// Announces the FMI call about to be made.
    pub(crate) fn call(&mut self, call: &'static str, step: u64, time: f64) {
        self.step = step;
        if let Some(tx) = &self.tx {
            // the watchdog may have given up on the run already: nothing to do
            let _ = tx.send(Event::Call { call, step, time });
        }
    }

    /// The last step announced.
    pub(crate) fn step(&self) -> u64 {
        self.step
    }

    pub(crate) fn row(&mut self, row: Vec<f64>) {
        match &self.tx {
            Some(tx) => {
                let _ = tx.send(Event::Row(row));
            }
            None => self.table.rows.push(row),
        }
    }

    pub(crate) fn into_parts(self) -> (Table, f64) {
        (self.table, self.time)
    }
}

/// Runs the simulation on a worker thread; each FMI call may take at most
/// `timeout`. Returns the samples received, the time reached and the result.
pub(crate) fn run_watched(fmu: &Arc<Fmu>, o: &SimOptions, mut table: Table, timeout: Duration) -> (Table, f64, Result<(), Error>) {
    let (tx, rx) = mpsc::channel();
    let worker_fmu = fmu.clone();
    let worker_options = o.clone();
    let spawned = std::thread::Builder::new().name("fmu-calls".into()).spawn(move || {
        let mut probe = Probe {
            table: Table::default(),
            time: worker_options.start_time,
            step: 0,
            tx: Some(tx.clone()),
        };
        let result = run_probed(&worker_fmu, &worker_options, &mut probe);
        let _ = tx.send(Event::Done(result, probe.time));
    });
    if let Err(e) = spawned {
        let error = Error::Usage(format!("cannot start the thread for the FMU's calls: {e}"));
        return (table, o.start_time, Err(error));
    }
    // the call under way, as last announced
    let (mut call, mut step, mut time) = ("(starting)", 0, o.start_time);
    loop {
        // The clock restarts at each announced call: `timeout` bounds one
        // call (host work between calls is negligible beside it).
        match rx.recv_timeout(timeout) {
            Ok(Event::Call { call: c, step: s, time: t }) => (call, step, time) = (c, s, t),
            Ok(Event::Row(row)) => table.rows.push(row),
            Ok(Event::Done(result, reached)) => return (table, reached, result),
            Err(RecvTimeoutError::Timeout) => {
                let error = Error::Stalled {
                    call,
                    model: fmu.md.model_name.clone(),
                    step,
                    time,
                    timeout_s: timeout.as_secs_f64(),
                };
                return (table, time, Err(error));
            }
            Err(RecvTimeoutError::Disconnected) => {
                // the worker ended without `Done`: it panicked
                let error = Error::Usage(format!(
                    "the thread running the FMU's calls panicked during {call} (step {step}, t = {time})"
                ));
                return (table, time, Err(error));
            }
        }
    }
}
