//! The peer's bed2077 scene (docs/peers.md), its increments one by one:
//! where hotpress's time goes on the case LIGGGHTS is measured against.
//!
//!     cargo run --release --example peer_bed_trace -- [strain seed]
use hotpress::peer::bed_case::BedCase;

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    hotpress::bench::trace_log::from_env("HP_LOG");
    let mut case = BedCase::bed2077(a.first().map_or(0.18, |s| s.parse().expect("strain")));
    if let Some(s) = a.get(1) {
        case.seed = s.parse().expect("seed");
    }
    let scene = case.scene(f64::INFINITY).expect("scene");
    let mut bed = scene.bed::<2>().expect("bed");
    if std::env::var_os("HP_LBFGS").is_some() {
        bed.minimiser = hotpress::bed::Minimiser::Lbfgs;
    }
    let box_size = scene.packing::<2>().expect("packing").box_size;
    let path = scene.load_path::<2>(&box_size);
    let t0 = std::time::Instant::now();
    for (to, n) in path.iter() {
        for r in bed.advance(to, *n, 8).expect("advance") {
            let t = t0.elapsed().as_secs_f64();
            println!(
                "{t:8.3} s  frac {:.4} jammed {} fire {:6} rough {:?} finish {:?} harmonic {:?} proj {:?} tr {:?} newton {} sweeps {}",
                r.fraction,
                r.jammed,
                r.fire.iterations,
                r.fire_rough.as_ref().map(|f| f.iterations),
                r.fire_finish.as_ref().map(|p| p.sweeps),
                r.fire_harmonic.as_ref().map(|f| f.iterations),
                r.projection.as_ref().map(|p| p.sweeps),
                r.trust_region.as_ref().map(|t| t.iterations),
                r.newton_iterations,
                r.coupling_sweeps
            );
        }
    }
}
