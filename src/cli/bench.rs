//! `hotpress bench [CASE]`: runs the benchmarks and prints one table.

use anyhow::{Context, Result};
use hotpress::bench::{self, BenchRow};

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq)]
pub enum BenchCase {
    All,
    Chain,
    Continuum,
    Bed,
    /// LIGGGHTS side by side (`--peer-cases`; LIGGGHTS is installed with apt if missing).
    Peer,
    /// The README's main job (`hotpress couple --check-full`) as its own process at 1e5 and 1e6.
    Couple,
    /// Print one table of row files (`--from`: `hotpress bench --json` and the cargo benches' HOTPRESS_BENCH_JSON).
    Merge,
}

#[derive(clap::Args)]
pub struct BenchArgs {
    #[arg(value_enum, default_value_t = BenchCase::All)]
    pub case: BenchCase,
    /// Timed repeats per case (the median is reported).
    #[arg(long, default_value_t = 7)]
    pub repeats: usize,
    /// Largest chain (default 1e6).
    #[arg(long, default_value_t = 1_000_000)]
    pub max_n: usize,
    /// Largest 2D and 3D polydisperse beds (default 1e3; 1e4 and 1e5 take minutes).
    #[arg(long, default_value_t = 1_000)]
    pub max_bed: usize,
    /// Peer cases for the `peer` rows (chain1000 takes minutes, bed2077 about a quarter of an hour).
    #[arg(long, value_enum, value_delimiter = ',', default_value = "chain10")]
    pub peer_cases: Vec<hotpress::peer::PeerCase>,
    /// Directory for the peer runs' decks, dumps and reports.
    #[arg(long, default_value = "target/peer")]
    pub peer_out: std::path::PathBuf,
    /// Also write the rows as JSON.
    #[arg(long)]
    pub json: Option<std::path::PathBuf>,
    /// `merge`: the JSON row files to print as one table, in order.
    #[arg(long, value_delimiter = ',')]
    pub from: Vec<std::path::PathBuf>,
}

pub fn run(a: BenchArgs) -> Result<()> {
    let mut rows: Vec<BenchRow> = Vec::new();
    if a.case == BenchCase::Merge {
        if a.from.is_empty() {
            anyhow::bail!("bench merge: --from needs at least one JSON row file");
        }
        for p in &a.from {
            let text = std::fs::read_to_string(p).with_context(|| format!("bench merge: reading {}", p.display()))?;
            let r: Vec<BenchRow> =
                serde_json::from_str(&text).with_context(|| format!("bench merge: {} is not a list of bench rows", p.display()))?;
            rows.extend(r);
        }
        print_table(&rows);
        return Ok(());
    }
    if matches!(a.case, BenchCase::All | BenchCase::Chain) {
        let sizes: Vec<usize> = [10, 1_000, 100_000, 1_000_000].into_iter().filter(|&n| n <= a.max_n).collect();
        let r = bench::chain::run(&sizes, a.repeats);
        for case in [
            "chain (block-tridiagonal)",
            "chain (faer sparse LU)",
            "chain from the affine guess (block-tridiagonal)",
            "chain from the affine guess (faer sparse LU)",
        ] {
            if let Some(b) = bench::chain::fitted_exponent(&r, case, 1000) {
                eprintln!("{case}: fitted exponent of time vs N over N >= 1e3: {b:.3}");
            }
        }
        rows.extend(r);
    }
    if matches!(a.case, BenchCase::All | BenchCase::Continuum) {
        rows.extend(hotpress::continuum::bench::run());
    }
    if matches!(a.case, BenchCase::All | BenchCase::Bed) {
        let sizes: Vec<usize> = [1_000, 10_000, 100_000].into_iter().filter(|&n| n <= a.max_bed).collect();
        rows.extend(hotpress::bed::bench::rows(&sizes, &sizes, a.repeats.min(3)));
    }
    if matches!(a.case, BenchCase::All | BenchCase::Peer) {
        let opts = hotpress::peer::PeerOptions {
            hotpress_repeats: a.repeats,
            ..Default::default()
        };
        rows.extend(hotpress::peer::bench_rows(&a.peer_cases, &a.peer_out, &opts)?);
    }
    if matches!(a.case, BenchCase::All | BenchCase::Couple) {
        let sizes: Vec<usize> = [100_000, 1_000_000].into_iter().filter(|&n| n <= a.max_n).collect();
        let exe = std::env::current_exe()?;
        rows.extend(bench::couple::rows(&exe, &sizes, a.repeats)?);
    }
    print_table(&rows);
    if let Some(p) = &a.json {
        hotpress::atomic_write::write(p, serde_json::to_string_pretty(&rows)?.as_bytes())?;
    }
    Ok(())
}

fn print_table(rows: &[BenchRow]) {
    println!(
        "| case | size | median (s) | min (s) | max (s) | CPU median (s) | peak memory (MB) | iterations | compared with | ratio | note |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---|");
    for r in rows {
        println!(
            "| {} | {} | {:.4e} | {:.4e} | {:.4e} | {:.4e} | {} | {} | {} | {} | {} |",
            r.case,
            r.size,
            r.median_s,
            r.min_s,
            r.max_s,
            r.cpu_median_s,
            r.peak_memory_bytes
                .map(|b| format!("{:.1}", b as f64 / 1e6))
                .unwrap_or_else(|| "-".into()),
            r.iterations,
            r.baseline,
            r.ratio.map(|x| format!("{x:.2}")).unwrap_or_else(|| "-".into()),
            r.note
        );
    }
}
