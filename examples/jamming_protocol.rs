//! Where the chapter 6 deposits jam, and what they carry past it, with the
//! trust region alone on loaded increments and with FIRE first
//! (`Bed::jammed_fire`): 2077 monodisperse 4 mm SS304 discs on a 0.4 m
//! floor (seeds 1-3), compacted athermally in 0.5% steps to `eps_max`
//! (docs/performance.md, "FIRE before the trust region").
//!
//!     cargo run --release --example jamming_protocol -- [eps_max]

use hotpress::analysis::summarize;
use hotpress::bed::bench::bench_bed;
use hotpress::bed::boundary::BoundaryCondition;
use hotpress::packing::ballistic_deposition::{deposit, DepositionSpec};
use hotpress::packing::SizeDistribution;

fn main() {
    let eps_max: f64 = std::env::args().nth(1).map_or(0.20, |s| s.parse().expect("eps_max"));
    println!(
        "| seed | loaded increments | jams at | top wall force at {:.1}% (N) | Z | beta (ML) | CPU (s) |",
        100.0 * eps_max
    );
    println!("|---|---|---:|---:|---:|---:|---:|");
    for seed in 1..=3 {
        for fire_first in [false, true] {
            let p = deposit::<2>(&DepositionSpec {
                count: 2077,
                width_m: vec![0.4],
                sizes: SizeDistribution::Monodisperse { radius_m: 4e-3 },
                material_fractions: vec![],
                seed,
            })
            .expect("deposit");
            let bc = BoundaryCondition::TopHot;
            let (mut bed, size) = bench_bed::<2>(p).expect("bed");
            bed.predictor = hotpress::bed::predictor::Predictor::Affine; // as the chapter 6 report
            if !fire_first {
                bed.jammed_fire = None;
            }
            let c0 = hotpress::bench::thread_cpu_s();
            let steps = (eps_max / 0.005).round() as usize;
            let mut jam = None;
            for k in 1..=steps {
                let e = 0.005 * k as f64;
                bed.advance(&bc.loads(&size, e, 293.0, 293.0), 1, 8).expect("increment");
                if bed.jammed && jam.is_none() {
                    jam = Some(e);
                }
            }
            let cpu = hotpress::bench::thread_cpu_s() - c0;
            let s = summarize(&bed);
            let top = s.walls.iter().find(|w| w.name == "top").map_or(f64::NAN, |w| w.force_n);
            println!(
                "| {seed} | {} | {} | {top:.4e} | {:.3} | {:.3} +/- {:.3} | {cpu:.1} |",
                if fire_first { "FIRE first" } else { "trust region alone" },
                jam.map_or("-".to_string(), |e| format!("{:.1}%", 100.0 * e)),
                s.coordination,
                s.force_distribution.beta_mle.value,
                s.force_distribution.beta_mle.std_error
            );
        }
    }
}
