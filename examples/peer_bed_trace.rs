//! The peer's bed2077 scene (docs/peers.md), its increments one by one:
//! where hotpress's time goes on the case LIGGGHTS is measured against.
//!
//! With `HP_LOG=debug` the solver's log goes to stderr; `HP_SWEEP_FIRE`,
//! `HP_NO_VERGE` and `HP_NO_ROUGH` as in examples/common/bed_switches.rs.
//!
//!     cargo run --release --example peer_bed_trace -- [strain seed]
#[path = "common/bed_switches.rs"]
mod bed_switches;
use hotpress::peer::bed_case::BedCase;

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    hotpress::trace_log::from_env("HP_LOG");
    let mut case = BedCase::bed2077(a.first().map_or(0.18, |s| s.parse().expect("strain")));
    if let Some(s) = a.get(1) {
        case.seed = s.parse().expect("seed");
    }
    let scene = case.scene(f64::INFINITY).expect("scene");
    let mut bed = scene.bed::<2>().expect("bed");
    bed_switches::apply(&mut bed);
    let box_size = scene.packing::<2>().expect("packing").box_size;
    let path = scene.load_path::<2>(&box_size);
    let t0 = std::time::Instant::now();
    // advance returns a load step's reports at its end: the time is the step's
    for (to, n) in path.iter() {
        let reports = bed.advance(to, *n, 8).expect("advance");
        println!("load step: {} increments, {:.3} s", reports.len(), t0.elapsed().as_secs_f64());
        for (k, r) in reports.iter().enumerate() {
            println!(
                "increment {:2}: jammed {} fire {:6} rough {:?} finish {:?} harmonic {:?} proj {:?} tr {:?} newton {} sweeps {}",
                k + 1,
                r.jammed,
                r.fire.iterations,
                r.fire_rough.as_ref().map(|f| f.iterations),
                r.fire_finish.as_ref().map(|p| p.sweeps),
                r.fire_harmonic.as_ref().map(|f| f.iterations),
                r.projection.as_ref().map(|p| (p.sweeps, p.max_overlap_rel)),
                r.trust_region.as_ref().map(|t| t.iterations),
                r.newton_iterations,
                r.coupling_sweeps
            );
        }
    }
}
