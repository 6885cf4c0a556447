//! The cost of one FIRE iteration over bed sizes, on a fixed amount of
//! work: the bench's polydisperse deposit (R 3-5 mm SS304, seed 1)
//! compressed affinely by `eps` (past jamming: most candidate pairs in
//! contact) and relaxed by exactly `iterations` FIRE iterations
//! (`FireOptions::before_trust_region` with both stopping tests off), so
//! two builds of the kernels can be compared iteration for iteration
//! without the chaos of a path (docs/performance.md, "FIRE's pair forces
//! in groups, the projection's sweeps in an independent order").
//!
//!     cargo run --release --example fire_cost -- D N [eps iterations]

use hotpress::bed::bench::{bench_bed, poly_deposit};
use hotpress::bed::boundary::BoundaryCondition;
use hotpress::bed::fire::{relax, FireOptions};

fn run<const D: usize>(n: usize, eps: f64, iterations: usize) {
    let p = poly_deposit::<D>(n).expect("deposit");
    let (bed, size) = bench_bed::<D>(p).expect("bed");
    let loads = BoundaryCondition::TopHot.loads(&size, eps, 293.0, 293.0);
    let mut pos = bed.positions();
    // affine about the bottom wall (the box's floor at 0)
    for x in pos.iter_mut() {
        x[D - 1] *= 1.0 - eps;
    }
    let radii = bed.radii();
    let fixed = vec![false; n];
    let opts = FireOptions {
        force_tolerance: 0.0,
        overlap_tolerance: 0.0,
        max_iterations: iterations,
        ..FireOptions::before_trust_region()
    };
    let c0 = hotpress::bench::thread_cpu_s();
    let r = relax(&bed.system, &mut pos, &radii, &loads, &fixed, &opts);
    let cpu = hotpress::bench::thread_cpu_s() - c0;
    println!(
        "| {D} | {n} | {eps} | {} | {:.3e} | {:.3} | {:.3} | {:.1} |",
        r.iterations,
        r.force_residual,
        cpu,
        cpu / r.iterations as f64 * 1e3,
        cpu / (r.iterations * n) as f64 * 1e9
    );
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: fire_cost D N [eps iterations]";
    let d: usize = a.first().and_then(|s| s.parse().ok()).expect(usage);
    let n: usize = a.get(1).and_then(|s| s.parse().ok()).expect(usage);
    let eps: f64 = a.get(2).map_or(0.1, |s| s.parse().expect(usage));
    let iterations: usize = a.get(3).map_or(500, |s| s.parse().expect(usage));
    println!("| D | N | eps | FIRE iterations | force residual at the end | CPU (s) | ms per iteration | ns per particle |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    match d {
        2 => run::<2>(n, eps, iterations),
        3 => run::<3>(n, eps, iterations),
        _ => panic!("{usage}"),
    }
}
