//! The chain benchmark of issue 2: N = 10 .. 1e6 at eps = 0.02, T 293 -> 593 K,
//! SS304, with the O(N) block-tridiagonal path beside a general sparse LU.

use super::{memory, time, BenchRow};
use crate::chain::{predictor, Chain, ChainLoad, ChainSpec};
use crate::linear::{BlockTridiagonal, SparseLu};
use crate::load_path::PathOptions;
use crate::material::Material;

fn spec(n: usize) -> ChainSpec {
    ChainSpec::new(Material::ss304(), n, 3.175e-3)
}

/// The chain's first guess in a benchmark run.
#[derive(Clone, Copy, PartialEq)]
pub enum Guess {
    /// The solver's own (uniform force and heat flow): Newton has nothing left to do.
    Series,
    /// The affine spread of the wall moves: Newton iterates (3 times), so
    /// the linear solvers are compared on real factorisations.
    Affine,
}

fn guess(g: Guess) -> &'static dyn crate::load_path::Predictor<1> {
    match g {
        Guess::Series => &predictor::Series,
        Guess::Affine => &predictor::Affine,
    }
}

/// Solves one chain from its reference state (build + solve), returning Newton iterations.
pub fn solve_once(n: usize, g: Guess) -> usize {
    let s = spec(n);
    let load = ChainLoad::strain(&s, 0.02, 293.0, 593.0).expect("valid load");
    let mut c = Chain::new(s).expect("valid chain");
    let mut jac = BlockTridiagonal::<2>::new();
    c.solve_guessed(load, &PathOptions::default(), &mut jac, guess(g))
        .expect("converges")
        .newton_iterations
}

/// The same solve with faer's general sparse LU instead of the block-tridiagonal kernel.
pub fn solve_once_sparse(n: usize, g: Guess) -> Result<usize, String> {
    let s = spec(n);
    let load = ChainLoad::strain(&s, 0.02, 293.0, 593.0).expect("valid load");
    let mut c = Chain::new(s).expect("valid chain");
    let mut lu = SparseLu::<2>::new();
    lu.set_pattern(n, (1..n).map(|i| (i - 1, i)));
    c.solve_guessed(load, &PathOptions::default(), &mut lu, guess(g))
        .map(|r| r.newton_iterations)
        .map_err(|e| e.to_string())
}

/// Largest chain the sparse-LU comparison iterates on: from the affine guess
/// at 1e6 its Newton does not converge (the LU's round-off on 2e6 unknowns)
/// and takes ~260 s a run (docs/performance.md), so it is left out there.
const SPARSE_MAX_N: usize = 100_000;

/// Rows for the given sizes; `repeats` timed runs each (fewer for the largest).
/// First the solver as it runs (series guess), then Newton from the affine
/// guess, each with the block-tridiagonal kernel beside faer's sparse LU.
pub fn run(sizes: &[usize], repeats: usize) -> Vec<BenchRow> {
    let mut rows = Vec::new();
    for (g, prefix, what) in [
        (Guess::Series, "chain", "build + solve"),
        (
            Guess::Affine,
            "chain from the affine guess",
            "build + solve, Newton from the affine guess",
        ),
    ] {
        for &n in sizes {
            let reps = if n >= 1_000_000 { repeats.min(5) } else { repeats };
            let reps = if g == Guess::Affine { reps.min(3) } else { reps };
            memory::reset_peak();
            let (t, it) = time(reps, || solve_once(n, g));
            let block = format!("{prefix} (block-tridiagonal)");
            rows.push(BenchRow {
                case: block.clone(),
                size: n,
                median_s: t.median_s,
                min_s: t.min_s,
                max_s: t.max_s,
                cpu_median_s: t.cpu_median_s,
                peak_memory_bytes: memory::peak_rss_bytes(),
                iterations: it,
                baseline: String::new(),
                ratio: None,
                note: format!("SS304, eps 0.02, 293 -> 593 K, R 3.175 mm, {what}"),
            });
            if g == Guess::Affine && n > SPARSE_MAX_N {
                continue;
            }
            memory::reset_peak();
            let (ts, it) = time(reps.min(3), || solve_once_sparse(n, g));
            let ratio = ts.median_s / t.median_s;
            let (it, note) = match it {
                Ok(i) => (
                    i,
                    "same system, general sparse LU; ratio = sparse / block-tridiagonal time".to_string(),
                ),
                Err(e) => (0, format!("sparse LU path did not converge: {e}")),
            };
            rows.push(BenchRow {
                case: format!("{prefix} (faer sparse LU)"),
                size: n,
                median_s: ts.median_s,
                min_s: ts.min_s,
                max_s: ts.max_s,
                cpu_median_s: ts.cpu_median_s,
                peak_memory_bytes: memory::peak_rss_bytes(),
                iterations: it,
                baseline: block,
                ratio: Some(ratio),
                note,
            });
        }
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
