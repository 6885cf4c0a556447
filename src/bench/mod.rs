//! Benchmarks behind `hotpress bench`: each returns rows of one table.
//! Timings are wall-clock medians over repeats on this machine; they are
//! never asserted in tests.

pub mod chain;
pub mod couple;
pub mod memory;

use serde::{Deserialize, Serialize};

/// One row of the performance ledger.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BenchRow {
    pub case: String,
    pub size: usize,
    pub median_s: f64,
    pub min_s: f64,
    pub max_s: f64,
    /// Median CPU time of the benchmarking thread (s), with the CPU rayon's
    /// pool spent for it inside the bed's solves (`parallel.rs`; before
    /// 2026-12-20 the pool's share was not counted): on a shared machine
    /// this is what the case costs, whatever else runs beside it.
    pub cpu_median_s: f64,
    /// Peak resident memory of the process while the case ran (bytes), where measured.
    pub peak_memory_bytes: Option<u64>,
    pub iterations: usize,
    /// What the case is compared against, and the ratio.
    pub baseline: String,
    pub ratio: Option<f64>,
    pub note: String,
}

/// Wall-clock statistics of repeated runs.
pub struct Timing {
    pub median_s: f64,
    pub min_s: f64,
    pub max_s: f64,
    pub cpu_median_s: f64,
}

fn rusage_s(who: libc::c_int) -> f64 {
    let mut ru: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: getrusage writes into the struct we own.
    unsafe { libc::getrusage(who, &mut ru) };
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    tv(ru.ru_utime) + tv(ru.ru_stime)
}

/// CPU time of the calling thread (user + system), seconds, plus the CPU
/// rayon's pool spent for it (`parallel::charging_helpers`): a solve that
/// hands a kernel to the pool waits while the pool works.
pub fn thread_cpu_s() -> f64 {
    own_thread_cpu_s() + crate::parallel::charged_s()
}

/// CPU time of the calling thread alone (user + system), seconds.
pub fn own_thread_cpu_s() -> f64 {
    rusage_s(libc::RUSAGE_THREAD)
}

/// CPU time of the whole process (user + system, every thread), seconds.
pub fn process_cpu_s() -> f64 {
    rusage_s(libc::RUSAGE_SELF)
}

/// Runs `f` `repeats` times and returns its timing and the last result.
pub fn time<T>(repeats: usize, mut f: impl FnMut() -> T) -> (Timing, T) {
    let mut times = Vec::with_capacity(repeats.max(1));
    let mut cpu = Vec::with_capacity(repeats.max(1));
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let c0 = thread_cpu_s();
        let t0 = std::time::Instant::now();
        let r = f();
        times.push(t0.elapsed().as_secs_f64());
        cpu.push(thread_cpu_s() - c0);
        last = Some(r);
    }
    times.sort_by(|a, b| a.total_cmp(b));
    cpu.sort_by(|a, b| a.total_cmp(b));
    let t = Timing {
        median_s: times[times.len() / 2],
        min_s: times[0],
        max_s: *times.last().unwrap(),
        cpu_median_s: cpu[cpu.len() / 2],
    };
    (t, last.unwrap())
}

/// Writes `rows` as JSON to the file named by HOTPRESS_BENCH_JSON, if set:
/// how the cargo benches of the other crates hand their rows to
/// `hotpress bench merge`, which prints the one ledger table.
pub fn write_rows_to_env(rows: &[BenchRow]) -> std::io::Result<()> {
    match std::env::var_os("HOTPRESS_BENCH_JSON") {
        Some(p) => crate::atomic_write::write(std::path::Path::new(&p), serde_json::to_string_pretty(rows)?.as_bytes()),
        None => Ok(()),
    }
}
