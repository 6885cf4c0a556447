//! The solvers' work on rayon's pool (the large Cholesky factorisations,
//! which this switch governs; faer's sparse LU, the CG products and the
//! neighbour search of large beds, which go parallel by size) and the CPU
//! it costs.
//!
//! A kernel on rayon's pool runs while the solve that called it waits, so
//! that solve's own CPU clock does not see the work. `charging_helpers`
//! charges the pool's CPU over a call to the calling thread
//! (`bench::thread_cpu_s` includes it): the process's CPU less the thread's
//! own, exact when nothing else runs in the process meanwhile. Callers that
//! run solves side by side (`hotpress report chapter6`'s cases) turn the
//! kernels off with `set_enabled(false)`: the cores are taken, and a charge
//! would count the other solves.

use std::cell::Cell;
use std::sync::atomic::{AtomicBool, Ordering};

static ENABLED: AtomicBool = AtomicBool::new(true);

thread_local! {
    static CHARGED_S: Cell<f64> = const { Cell::new(0.0) };
    /// Inside a `charging_helpers` call: an inner one charges nothing more.
    static CHARGING: Cell<bool> = const { Cell::new(false) };
}

/// Lets the switchable kernels use rayon's pool (the default), or not, process-wide.
pub fn set_enabled(on: bool) {
    ENABLED.store(on, Ordering::Relaxed);
}

/// Whether the kernels may use rayon's pool: enabled, and a pool of more than one thread.
pub fn enabled() -> bool {
    ENABLED.load(Ordering::Relaxed) && rayon::current_num_threads() > 1
}

/// CPU time charged to this thread so far (s).
pub fn charged_s() -> f64 {
    CHARGED_S.with(|c| c.get())
}

/// Runs `f`, charging the pool's CPU over it to this thread when the
/// kernels are enabled (module comment). A call inside another charges
/// nothing itself: the outer one counts the whole.
pub fn charging_helpers<T>(f: impl FnOnce() -> T) -> T {
    if !enabled() || CHARGING.with(|c| c.get()) {
        return f();
    }
    let (p0, t0) = (crate::bench::process_cpu_s(), crate::bench::own_thread_cpu_s());
    CHARGING.with(|c| c.set(true));
    // reset even if `f` unwinds, so a later solve on this thread is charged
    struct Done;
    impl Drop for Done {
        fn drop(&mut self) {
            CHARGING.with(|c| c.set(false));
        }
    }
    let r = {
        let _done = Done;
        f()
    };
    let helpers = (crate::bench::process_cpu_s() - p0) - (crate::bench::own_thread_cpu_s() - t0);
    CHARGED_S.with(|c| c.set(c.get() + helpers.max(0.0)));
    r
}

/// Puts the process's setting back when dropped.
pub struct Restore(bool);

impl Restore {
    /// Sets `on` until the guard drops.
    pub fn set(on: bool) -> Self {
        let was = ENABLED.load(Ordering::Relaxed);
        set_enabled(on);
        Restore(was)
    }
}

impl Drop for Restore {
    fn drop(&mut self) {
        set_enabled(self.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A charge inside a charge is counted once: the outer call's whole.
    #[test]
    fn a_nested_charge_counts_once() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        // work on the pool while this thread waits
        let spin = || {
            pool.install(|| {
                rayon::join(
                    || (0..20_000_000u64).fold(0u64, |a, x| a.wrapping_add(x * x)),
                    || (0..20_000_000u64).fold(0u64, |a, x| a.wrapping_add(x ^ 7)),
                )
            })
        };
        if !pool.install(enabled) {
            return; // switched off by another test in this process
        }
        let c0 = charged_s();
        let inner = std::cell::Cell::new(0.0);
        std::hint::black_box(charging_helpers(|| {
            let i0 = charged_s();
            std::hint::black_box(charging_helpers(spin));
            inner.set(charged_s() - i0);
            spin()
        }));
        assert_eq!(inner.get(), 0.0, "the inner call charged");
        assert!(!CHARGING.with(|c| c.get()));
        assert!(charged_s() >= c0);
    }
}
