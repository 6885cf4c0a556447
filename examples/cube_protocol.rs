//! The chapter 6 report's 3D cube, increment by increment: monodisperse 4 mm
//! SS304 spheres deposited on a square floor sized for a cube, compacted
//! with the report's protocol (4% steps to 8%, 1% to 12%, then 0.5%; the
//! top wall ramped to `t_hot` by 8%), every increment from the affine
//! predictor, with the trust region alone on loaded increments ("tr", as
//! the report's 2D page was made) or FIRE first ("fire", the solver's
//! default). Prints where the time goes, per increment, until `past` of
//! compaction past jamming (docs/beds.md, "Chapter 6", the 3D item).
//!
//!     cargo run --release --example cube_protocol -- N tr|fire [t_hot past fire_tolerance fire_iterations]
//!
//! With `HP_COMPARE_LAGGED=1` the path runs without the lagged-factor step
//! (`TrustRegionOptions::lagged`) and each loaded increment is also run
//! from the same state with it, at two tolerances: paired counts and CPU.
//! With `HP_SERIAL=1` the switchable kernels stay off rayon's pool
//! (`hotpress::parallel`), for paired runs with and without them.
//! With `HP_JUMP=x` the first increment after one whose projection stalled
//! (unjammed, near jamming) goes x of strain further in one step.
//! With `HP_TRUNCATED=1` the trust region takes unconverged CG steps as
//! they stand (`TrustRegionOptions::truncated_cg`).
//! With `HP_LOG=debug` (or `trace`) the solver's log goes to stderr, each
//! line stamped with the seconds since the start.
//! With `HP_SEED=s` the deposit's seed is s (1 by default; the chapter 6
//! report's cubes are seeds 1-3); with `HP_NO_HARMONIC=1` a FIRE that ends
//! unjammed is not finished with the harmonic law (`Bed::harmonic_finish`).
//! `HP_SWEEP_FIRE`, `HP_NO_VERGE` and `HP_NO_ROUGH` as in
//! examples/common/bed_switches.rs.

#[path = "common/bed_switches.rs"]
mod bed_switches;
use hotpress::analysis::summarize;
use hotpress::bed::boundary::BoundaryCondition;
use hotpress::bed::predictor::Predictor;
use hotpress::bed::{wall_names, Bed, BedSetup};
use hotpress::bench::thread_cpu_s;
use hotpress::material::Material;
use hotpress::packing::ballistic_deposition::{deposit, DepositionSpec};
use hotpress::packing::SizeDistribution;
use hotpress::report::chapter6::{cube_side, next_strain, wall_temperature};
use hotpress::system::Laws;

const R: f64 = 4e-3;

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: cube_protocol N tr|fire [t_hot past fire_tolerance fire_iterations]";
    let n: usize = a.first().and_then(|s| s.parse().ok()).expect(usage);
    let fire_first = match a.get(1).map(String::as_str) {
        Some("fire") => true,
        Some("tr") => false,
        _ => panic!("{usage}"),
    };
    let t_hot: f64 = a.get(2).map_or(293.0, |s| s.parse().expect(usage));
    let past: f64 = a.get(3).map_or(0.025, |s| s.parse().expect(usage));
    hotpress::trace_log::from_env("HP_LOG");
    // HP_SERIAL=1: the kernels off rayon's pool (parallel.rs), for paired runs
    if std::env::var_os("HP_SERIAL").is_some() {
        hotpress::parallel::set_enabled(false);
    }
    let side = cube_side(n);
    let c0 = thread_cpu_s();
    let p = deposit::<3>(&DepositionSpec {
        count: n,
        width_m: vec![side, side],
        sizes: SizeDistribution::Monodisperse { radius_m: R },
        material_fractions: vec![],
        seed: std::env::var("HP_SEED").map_or(1, |s| s.parse().expect("HP_SEED: an integer")),
    })
    .expect("deposit");
    let size: Vec<f64> = p.box_size.iter().copied().collect();
    let bc = BoundaryCondition::TopHot;
    let mut bed = Bed::<3>::new(BedSetup {
        packing: p,
        materials: vec![Material::ss304()],
        wall_names: wall_names(3),
        wall_thermal: bc.thermal(3, 1e7),
        laws: Laws::default(),
    })
    .expect("bed");
    bed.predictor = Predictor::Affine;
    bed.harmonic_finish = std::env::var_os("HP_NO_HARMONIC").is_none();
    bed_switches::apply(&mut bed);
    // HP_TRUNCATED=1: unconverged CG steps taken truncated (no Cholesky fallback)
    bed.trust_region.truncated_cg = std::env::var_os("HP_TRUNCATED").is_some();
    let compare = std::env::var("HP_COMPARE_LAGGED").is_ok();
    if compare {
        bed.trust_region.lagged = None;
    }
    if !fire_first {
        bed.jammed_fire = None;
    }
    if let (Some(t), Some(f)) = (a.get(4), bed.jammed_fire.as_mut()) {
        f.force_tolerance = t.parse().expect(usage);
    }
    if let (Some(m), Some(f)) = (a.get(5), bed.jammed_fire.as_mut()) {
        f.max_iterations = m.parse().expect(usage);
    }
    println!(
        "{n} spheres, floor {side:.4} m, deposit phi {:.4}, deposition {:.1} s CPU",
        summarize(&bed).packing_fraction,
        thread_cpu_s() - c0
    );
    println!("| eps | jammed | sweeps | FIRE its | TR its | factorisations | CG steps (lagged) | Newton | Z | beta | top force (N) | CPU (s) | RSS (MB) |");
    println!("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    // HP_JUMP=x: once an unjammed increment's projection stalls (the bed
    // near jamming, where every relaxation crawls), the next increment
    // goes x further in one step, past the jamming point
    let jump: Option<f64> = std::env::var("HP_JUMP").ok().map(|v| v.parse().expect("HP_JUMP: a strain"));
    let mut stalled = false;
    let (mut e, mut jam, c_path, w_path) = (0.0f64, None::<f64>, thread_cpu_s(), std::time::Instant::now());
    loop {
        e = match jump {
            // the last increment's projection stalled short of jamming: on
            Some(j) if jam.is_none() && stalled => e + j,
            _ => next_strain(e, jam.is_some()),
        };
        let t = wall_temperature(t_hot, e);
        if bed.jammed && compare {
            for lag in [None, Some((1e-6, 25)), Some((1e-3, 50))] {
                let mut b = bed.clone();
                b.trust_region.lagged = lag.map(|(rel_tolerance, max_iterations)| hotpress::linear::CgOptions {
                    rel_tolerance,
                    max_iterations,
                });
                let c = thread_cpu_s();
                let reports = b.advance(&bc.loads(&size, e, 293.0, t), 1, 8).expect("increment");
                let tr = reports
                    .iter()
                    .filter_map(|r| r.trust_region.as_ref())
                    .fold(Default::default(), |a: hotpress::bed::trust_region::TrustRegionReport, r| a.then(r));
                let top = summarize(&b).walls.iter().find(|w| w.name == "top").map_or(f64::NAN, |w| w.force_n);
                println!(
                    "  lagged {lag:?}: TR {} its, {} factorisations, {} CG steps ({} lagged, {} CG its), FIRE {}, top {top:.6e} N, {:.2} s CPU",
                    tr.iterations,
                    tr.factorizations,
                    tr.iterative_steps,
                    tr.lagged_steps,
                    tr.cg_iterations,
                    reports.iter().map(|r| r.fire.iterations).sum::<usize>(),
                    thread_cpu_s() - c
                );
            }
        }
        let c = thread_cpu_s();
        let reports = bed.advance(&bc.loads(&size, e, 293.0, t), 1, 8).expect("increment");
        let cpu = thread_cpu_s() - c;
        let sum = |f: &dyn Fn(&hotpress::bed::IncrementReport) -> usize| reports.iter().map(f).sum::<usize>();
        let s = summarize(&bed);
        stalled = reports.iter().any(|r| r.projection.as_ref().is_some_and(|p| !p.converged));
        if s.jammed && jam.is_none() {
            jam = Some(e);
        }
        let top = s.walls.iter().find(|w| w.name == "top").map_or(f64::NAN, |w| w.force_n);
        println!(
            "| {:.3} | {} | {} | {} | {} | {} | {} ({}) | {} | {:.2} | {:.3} | {top:.3e} | {cpu:.1} | {:.0} |",
            e,
            s.jammed,
            sum(&|r| r.projection.as_ref().map_or(0, |p| p.sweeps)),
            sum(&|r| r.fire.iterations),
            sum(&|r| r.trust_region.as_ref().map_or(0, |t| t.iterations)),
            sum(&|r| r.trust_region.as_ref().map_or(0, |t| t.factorizations)),
            sum(&|r| r.trust_region.as_ref().map_or(0, |t| t.iterative_steps)),
            sum(&|r| r.trust_region.as_ref().map_or(0, |t| t.lagged_steps)),
            sum(&|r| r.newton_iterations),
            s.coordination,
            if s.jammed { s.force_distribution.beta_mle.value } else { f64::NAN },
            hotpress::bench::memory::peak_rss_bytes().map_or(f64::NAN, |b| b as f64 / 1e6),
        );
        if jam.is_some_and(|j| e >= j + past - 1e-9) || e > 0.4 {
            break;
        }
    }
    println!(
        "path {:.1} s CPU ({:.1} s wall), jammed at {:?}",
        thread_cpu_s() - c_path,
        w_path.elapsed().as_secs_f64(),
        jam
    );
}
