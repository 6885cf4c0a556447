//! FIRE's iterations on fixed loaded increments, to compare its settings
//! without the chaos of a whole path (docs/performance.md, "FIRE before the
//! trust region"). The bench's polydisperse bed (R 3-5 mm SS304, seed 1) is
//! compacted athermally in 1% increments to each `eps0` (past jamming) by
//! the trust region alone; from that state a further 0.5%, 1% and 2% of
//! affine compaction is relaxed by FIRE (`FireOptions::before_trust_region`
//! but to 1e-3 of the mean force) with each time-step rule, from the same
//! start: one step for all at 0.85 of the Gershgorin bound, and a mass per
//! particle (its contact stiffnesses) at 0.71 and 0.85 of it
//! (docs/performance.md, "FIRE with per-particle masses").
//!
//!     cargo run --release --example fire_increment -- D N eps0 [eps0 ...]

use hotpress::bed::bench::{bench_bed, poly_deposit};
use hotpress::bed::boundary::BoundaryCondition;
use hotpress::bed::fire::{relax, FireOptions, FireTimeStep};

const RULES: [(&str, FireTimeStep); 3] = [
    ("1.2/sqrt(max sum k)", FireTimeStep::StiffestParticle(1.2)),
    ("masses sum k, 1.0", FireTimeStep::ParticleMasses(1.0)),
    ("masses sum k, 1.2", FireTimeStep::ParticleMasses(1.2)),
];

fn run<const D: usize>(n: usize, eps0: f64, totals: &mut [(usize, f64)]) {
    let p = poly_deposit::<D>(n).expect("deposit");
    let bc = BoundaryCondition::TopHot;
    let (mut bed, size) = bench_bed::<D>(p).expect("bed");
    bed.jammed_fire = None;
    let steps = (eps0 / 0.01).round().max(1.0) as usize;
    for k in 1..=steps {
        let e = eps0 * k as f64 / steps as f64;
        bed.advance(&bc.loads(&size, e, 293.0, 293.0), 1, 8).expect("compaction");
    }
    let start = bed.positions();
    let radii = bed.radii();
    let fixed = vec![false; n];
    for deps in [0.005, 0.01, 0.02] {
        let loads = bc.loads(&size, eps0 + deps, 293.0, 293.0);
        // affine about the bottom wall (the box's floor at 0)
        let s = (1.0 - eps0 - deps) / (1.0 - eps0);
        for (k, (name, rule)) in RULES.iter().enumerate() {
            let mut pos = start.clone();
            for x in pos.iter_mut() {
                x[D - 1] *= s;
            }
            // to 1e-3 of the mean force, as the rules were compared
            let opts = FireOptions {
                time_step: *rule,
                force_tolerance: 1e-3,
                ..FireOptions::before_trust_region()
            };
            let c0 = hotpress::bench::thread_cpu_s();
            let r = relax(&bed.system, &mut pos, &radii, &loads, &fixed, &opts);
            let cpu = hotpress::bench::thread_cpu_s() - c0;
            totals[k].0 += r.iterations;
            totals[k].1 += cpu;
            println!(
                "| {D} | {n} | {eps0} (jammed {}) | {deps} | {name} | {} | {} | {cpu:.3} |",
                bed.jammed, r.iterations, r.converged
            );
        }
    }
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: fire_increment D N eps0 [eps0 ...]";
    let d: usize = a.first().and_then(|s| s.parse().ok()).expect(usage);
    let n: usize = a.get(1).and_then(|s| s.parse().ok()).expect(usage);
    let eps: Vec<f64> = a[2..].iter().map(|s| s.parse().expect(usage)).collect();
    assert!(!eps.is_empty(), "{usage}");
    println!("| D | N | from | further | time step | FIRE iterations | converged | CPU (s) |\n|---|---:|---|---:|---|---:|---|---:|");
    let mut totals = vec![(0usize, 0.0f64); RULES.len()];
    for &e in &eps {
        match d {
            2 => run::<2>(n, e, &mut totals),
            3 => run::<3>(n, e, &mut totals),
            _ => panic!("{usage}"),
        }
    }
    for ((name, _), (its, cpu)) in RULES.iter().zip(&totals) {
        println!("total {name}: {its} FIRE iterations, {cpu:.2} s CPU");
    }
}
