//! Prints the continuum benchmark table (no assertions on time; run with
//! `cargo test --release --test continuum_bench -- --ignored --nocapture`,
//! or through `hotpress bench` once it calls `hotpress::continuum::bench::run`).

#[test]
#[ignore = "benchmark: run explicitly"]
fn continuum_benchmarks() {
    println!(
        "{:<18} {:>9} {:>12} {:>12} {:>12} {:>5}  note",
        "case", "size", "median_s", "min_s", "max_s", "iters"
    );
    for r in hotpress::continuum::bench::run() {
        println!(
            "{:<18} {:>9} {:>12.3e} {:>12.3e} {:>12.3e} {:>5}  {}",
            r.case, r.size, r.median_s, r.min_s, r.max_s, r.iterations, r.note
        );
    }
}
