//! The chain benchmark of issue 2: N = 10 .. 1e6 at eps = 0.02, T 293 -> 593 K,
//! SS304, with the O(N) block-tridiagonal path beside a general sparse LU.

use super::{memory, time, BenchRow};
use crate::chain::{Chain, ChainLoad, ChainSpec};
use crate::linear::SparseLu;
use crate::load_path::PathOptions;
use crate::material::Material;

fn spec(n: usize) -> ChainSpec {
    ChainSpec::new(Material::ss304(), n, 3.175e-3)
}

/// Solves one chain from its reference state (build + solve), returning Newton iterations.
pub fn solve_once(n: usize) -> usize {
    let s = spec(n);
    let load = ChainLoad::strain(&s, 0.02, 293.0, 593.0).expect("valid load");
    let mut c = Chain::new(s).expect("valid chain");
    c.solve(load, &PathOptions::default()).expect("converges").newton_iterations
}

/// The same solve with faer's general sparse LU instead of the block-tridiagonal kernel.
pub fn solve_once_sparse(n: usize) -> Result<usize, String> {
    let s = spec(n);
    let load = ChainLoad::strain(&s, 0.02, 293.0, 593.0).expect("valid load");
    let mut c = Chain::new(s).expect("valid chain");
    let mut lu = SparseLu::<2>::new();
    lu.set_pattern(n, (1..n).map(|i| (i - 1, i)));
    c.solve_with(load, &PathOptions::default(), &mut lu)
        .map(|r| r.newton_iterations)
        .map_err(|e| e.to_string())
}

/// Largest chain the sparse-LU comparison runs on: at 1e6 it does not
/// converge and takes ~260 s a run (docs/performance.md), so it is left out.
const SPARSE_MAX_N: usize = 100_000;

/// Rows for the given sizes; `repeats` timed runs each (fewer for the largest).
pub fn run(sizes: &[usize], repeats: usize) -> Vec<BenchRow> {
    let mut rows = Vec::new();
    for &n in sizes {
        let reps = if n >= 1_000_000 { repeats.min(5) } else { repeats };
        memory::reset_peak();
        let (t, it) = time(reps, || solve_once(n));
        rows.push(BenchRow {
            case: "chain (block-tridiagonal)".into(),
            size: n,
            median_s: t.median_s,
            min_s: t.min_s,
            max_s: t.max_s,
            cpu_median_s: t.cpu_median_s,
            peak_memory_bytes: memory::peak_rss_bytes(),
            iterations: it,
            baseline: String::new(),
            ratio: None,
            note: "SS304, eps 0.02, 293 -> 593 K, R 3.175 mm, build + solve".into(),
        });
        if n > SPARSE_MAX_N {
            continue;
        }
        memory::reset_peak();
        let (ts, it) = time(reps.min(3), || solve_once_sparse(n));
        let ratio = ts.median_s / t.median_s;
        let (it, note) = match it {
            Ok(i) => (
                i,
                "same system, general sparse LU; ratio = sparse / block-tridiagonal time".to_string(),
            ),
            Err(e) => (0, format!("sparse LU path did not converge: {e}")),
        };
        rows.push(BenchRow {
            case: "chain (faer sparse LU)".into(),
            size: n,
            median_s: ts.median_s,
            min_s: ts.min_s,
            max_s: ts.max_s,
            cpu_median_s: ts.cpu_median_s,
            peak_memory_bytes: memory::peak_rss_bytes(),
            iterations: it,
            baseline: "chain (block-tridiagonal)".into(),
            ratio: Some(ratio),
            note,
        });
    }
    rows
}

/// Least-squares exponent b of t = a N^b over rows with N >= n_min.
pub fn fitted_exponent(rows: &[BenchRow], case: &str, n_min: usize) -> Option<f64> {
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.size >= n_min && r.case == case)
        .map(|r| ((r.size as f64).ln(), r.median_s.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
    let (mx, my) = (sx / n, sy / n);
    let (num, den) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + (p.0 - mx) * (p.1 - my), b + (p.0 - mx).powi(2)));
    Some(num / den)
}
