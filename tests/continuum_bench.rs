//! Prints the continuum benchmark table (no assertions on time; run with
//! `cargo test --release --test continuum_bench -- --ignored --nocapture`,
//! or through `hotpress bench` once it calls `hotpress::continuum::bench::run`).

#[test]
#[ignore = "benchmark: run explicitly"]
fn continuum_benchmarks() {
    println!("| case | size | median (s) | min (s) | max (s) | CPU median (s) | runs | vs target | note |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---|");
    for r in hotpress::continuum::bench::run() {
        let ratio = r.ratio.map_or("-".to_string(), |x| format!("{x:.3}"));
        println!(
            "| {} | {} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {} | {} | {} |",
            r.case, r.size, r.median_s, r.min_s, r.max_s, r.cpu_median_s, r.iterations, ratio, r.note
        );
    }
}
