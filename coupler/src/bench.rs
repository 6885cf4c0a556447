//! Importer overhead per doStep, for `cargo bench -p hotpress-coupler`
//! and the root `hotpress bench`: a trivial FMU stepped many times, with
//! and without a few get/set calls around each step. The FMU's own work
//! is a few additions, so the time is the importer's (plus the FFI call).

use std::path::Path;
use std::time::Instant;

use crate::error::Error;
use crate::fmu::{Fmu, ImportOptions};
use crate::instance::Instance;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOverhead {
    pub steps: usize,
    /// Mean wall time of one `do_step` alone.
    pub ns_per_step: f64,
    /// Mean wall time of set 2 reals + `do_step` + get 2 reals.
    pub ns_per_step_with_get_set: f64,
}

/// Steps the FMU at `path` (which must have Real variables `inputs[0..2]`
/// and `outputs[0..2]`) `steps` times each way.
pub fn step_overhead(path: &Path, inputs: [&str; 2], outputs: [&str; 2], steps: usize) -> Result<StepOverhead, Error> {
    let fmu = Fmu::load(path, &ImportOptions::default())?;
    let mut inst = Instance::new(&fmu, "bench", false)?;
    inst.initialize(0.0, None)?;
    let in_vr = [inst.real_vr(inputs[0])?, inst.real_vr(inputs[1])?];
    let out_vr = [inst.real_vr(outputs[0])?, inst.real_vr(outputs[1])?];
    let h = 1e-3;
    // Warm up caches and branch predictors.
    for i in 0..1000 {
        inst.do_step(i as f64 * h, h)?;
    }
    let mut t = 1.0;
    let start = Instant::now();
    for _ in 0..steps {
        inst.do_step(t, h)?;
        t += h;
    }
    let plain = start.elapsed().as_nanos() as f64 / steps as f64;
    let mut y = [0.0; 2];
    let start = Instant::now();
    for i in 0..steps {
        inst.set_real(&in_vr, &[1e-9 * i as f64, 0.0])?;
        inst.do_step(t, h)?;
        inst.get_real(&out_vr, &mut y)?;
        t += h;
    }
    let with = start.elapsed().as_nanos() as f64 / steps as f64;
    std::hint::black_box(y);
    Ok(StepOverhead {
        steps,
        ns_per_step: plain,
        ns_per_step_with_get_set: with,
    })
}
