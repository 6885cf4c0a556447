//! The bench's polydisperse load path (R 3-5 mm SS304, compacted `eps` in
//! `steps` increments, top wall to 493 K) with the trust region's step
//! solved by the Cholesky ("direct") or by CG first, block-Jacobi ("cg")
//! or incomplete-Cholesky ("ic") preconditioned, and loaded
//! increments relaxed by FIRE first ("fire", the default) or by the trust
//! region alone ("tr"): the figures of docs/performance.md, "The inexact
//! step" and "FIRE before the trust region".
//!
//!     cargo run --release --example bed_step_solver -- D N direct|cg|ic [eps steps cg_tolerance fire|tr fire_tolerance]
//!
//! With `HP_CG_MAX=k` CG may take k iterations before a fallback to the Cholesky (default 100);
//! with `HP_TRUNCATED=1` an unconverged CG step is taken as it stands instead;
//! with `HP_LOG=debug` (or `trace`) the solver's log goes to stderr, stamped
//! with the seconds since the start. `HP_SWEEP_FIRE`, `HP_NO_VERGE` and
//! `HP_NO_ROUGH` as in examples/common/bed_switches.rs.

#[path = "common/bed_switches.rs"]
mod bed_switches;
use hotpress::bed::bench::{load_path_with, poly_box_width, PathSpec};
use hotpress::bed::trust_region::{CgPreconditioner, TrustRegionOptions};
use hotpress::bed::{Bed, IncrementReport};
use hotpress::packing::SizeDistribution;

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    hotpress::trace_log::from_env("HP_LOG");
    let usage = "usage: bed_step_solver D N direct|cg|ic [eps steps cg_tolerance fire|tr fire_tolerance]";
    let d: usize = a.first().and_then(|s| s.parse().ok()).expect(usage);
    let n: usize = a.get(1).and_then(|s| s.parse().ok()).expect(usage);
    let mut tr = TrustRegionOptions {
        iterative_from_unknowns: match a.get(2).map(String::as_str) {
            Some("direct") => [usize::MAX; 2],
            Some("cg") | Some("ic") => [0; 2],
            _ => panic!("{usage}"),
        },
        ..Default::default()
    };
    if a[2] == "ic" {
        tr.preconditioner = CgPreconditioner::IncompleteCholesky;
    }
    let eps: f64 = a.get(3).map_or(0.12, |s| s.parse().expect(usage));
    let steps: usize = a.get(4).map_or(12, |s| s.parse().expect(usage));
    if let Some(t) = a.get(5) {
        tr.cg.rel_tolerance = t.parse().expect(usage);
    }
    // HP_TRUNCATED=1: an unconverged CG step taken as it stands (no fallback)
    tr.truncated_cg = std::env::var_os("HP_TRUNCATED").is_some();
    // HP_CG_MAX=k: CG's iterations before a fallback to the Cholesky
    if let Ok(k) = std::env::var("HP_CG_MAX") {
        tr.cg.max_iterations = k.parse().expect("HP_CG_MAX: an iteration count");
    }
    let fire_first = match a.get(6).map(String::as_str) {
        None | Some("fire") => true,
        Some("tr") => false,
        _ => panic!("{usage}"),
    };
    let fire_tolerance: Option<f64> = a.get(7).map(|s| s.parse().expect(usage));
    let sizes = SizeDistribution::Uniform {
        min_radius_m: 3e-3,
        max_radius_m: 5e-3,
    };
    // one line per load step on stderr: long runs show where they are
    let mut show = |k: usize, r: &[IncrementReport], cpu: f64| {
        for x in r {
            let t = x.trust_region.unwrap_or_default();
            let p = x.projection.unwrap_or_default();
            eprintln!(
                "step {k}: jammed {}, {} sweeps (unjammed {}), {} FIRE and {} trust-region iterations, {} heat sweeps ({} FIRE first), {} Newton; {cpu:.1} s CPU",
                x.jammed, p.sweeps, p.converged, x.fire.iterations, t.iterations, x.coupling_sweeps, x.fire_sweeps, x.newton_iterations
            );
        }
    };
    let path = PathSpec {
        n,
        sizes,
        width: poly_box_width(d, n),
        eps,
        steps,
        t_hot: 493.0,
    };
    let (wall, cpu, note) = match d {
        2 => load_path_with::<2>(&path, &|b| tune(b, &tr, fire_first, fire_tolerance), &mut show),
        3 => load_path_with::<3>(&path, &|b| tune(b, &tr, fire_first, fire_tolerance), &mut show),
        _ => panic!("{usage}"),
    };
    let peak = hotpress::bed::bench::peak_memory().map_or(f64::NAN, |b| b as f64 / 1e6);
    println!(
        "D={d} N={n} {}: wall {wall:.2} s, CPU {cpu:.2} s, peak RSS {peak:.1} MB\n{note}",
        a[2]
    );
}

fn tune<const D: usize>(bed: &mut Bed<D>, tr: &TrustRegionOptions, fire_first: bool, fire_tolerance: Option<f64>) {
    bed.trust_region = *tr;
    if !fire_first {
        bed.jammed_fire = None;
    }
    if let (Some(f), Some(t)) = (bed.jammed_fire.as_mut(), fire_tolerance) {
        f.force_tolerance = t;
    }
    bed_switches::apply(bed);
}
