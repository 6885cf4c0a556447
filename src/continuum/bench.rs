//! Benchmarks of the rod and of the continuum-vs-particle grid, for
//! `hotpress bench` (issue 3 targets: a rod of 1e4 cells in <= 5 ms; a
//! 25 x 25 (eps, Delta T) grid of chain + both continua in <= 10 s).

use super::comparison::{self, Setup};
use super::{Rod, RodBoundary, RodSpec};
use crate::bench::{time, BenchRow};
use crate::chain::ChainSpec;
use crate::effective::{AlphaForm, ExpansionModel, Packing};
use crate::load_path::PathOptions;
use crate::Material;

/// Times `f` (after one warm-up run) into a ledger row; `target_s` is the target, if any.
fn row<F: FnMut()>(case: &str, size: usize, repeats: usize, target_s: Option<f64>, mut f: F) -> BenchRow {
    f(); // warm-up
    let (t, ()) = time(repeats, f);
    BenchRow {
        case: case.into(),
        size,
        median_s: t.median_s,
        min_s: t.min_s,
        max_s: t.max_s,
        cpu_median_s: t.cpu_median_s,
        peak_memory_bytes: None,
        iterations: repeats,
        baseline: target_s.map_or_else(|| "-".into(), |x| format!("target {x} s")),
        ratio: target_s.map(|x| t.median_s / x),
        note: String::new(),
    }
}

/// The chain the benchmarks and the report use: SS304, R_ref = 3.175 mm, N = 20.
pub fn reference_chain() -> ChainSpec {
    ChainSpec::new(Material::ss304(), 20, 3.175e-3)
}

/// A rod of `cells` cells, improved (5.26), eps = 0.02, Delta T = 600 K, solved from its reference state.
pub fn rod_case(cells: usize) -> BenchRow {
    let spec = RodSpec::for_chain(&reference_chain(), cells, ExpansionModel::Improved(AlphaForm::Approx));
    let bc = RodBoundary::strain(&spec, 0.02, 293.0, 893.0);
    let mut iters = 0;
    let reps = if cells <= 10_000 { 200 } else { 10 };
    let target = (cells == 10_000).then_some(5e-3);
    let mut row = row("rod", cells, reps, target, || {
        let r = Rod::new(spec.clone()).and_then(|mut r| r.solve(&bc)).expect("rod solves");
        iters = r.newton_iterations;
    });
    row.note =
        format!("improved (5.26), eps 0.02, dT 600 K, both ends displacement + temperature, {iters} Newton iteration(s), incl. Rod::new");
    row
}

/// The same rod with a force on the right end and a heat flow out of the left
/// end (the coupling's Neumann options): Newton iterates on T and s together.
pub fn rod_mixed_case(cells: usize) -> BenchRow {
    use super::{EndCondition, Mechanical, Thermal};
    let spec = RodSpec::for_chain(&reference_chain(), cells, ExpansionModel::Improved(AlphaForm::Approx));
    let probe = Rod::new(spec.clone())
        .and_then(|mut r| r.solve(&RodBoundary::strain(&spec, 0.02, 293.0, 893.0)))
        .expect("rod solves");
    let bc = RodBoundary {
        left: EndCondition {
            mechanical: Mechanical::Displacement(0.0),
            thermal: Thermal::HeatFlow(probe.left.heat_flow_w),
        },
        right: EndCondition {
            mechanical: Mechanical::Force(probe.right.force_n),
            thermal: Thermal::Temperature(893.0),
        },
    };
    let mut iters = 0;
    let mut row = row("rod (force, heat flow)", cells, 100, Some(5e-3), || {
        let r = Rod::new(spec.clone()).and_then(|mut r| r.solve(&bc)).expect("rod solves");
        iters = r.newton_iterations;
    });
    row.note = format!("left heat flow + right force given, {iters} Newton iterations, incl. Rod::new");
    row
}

/// The 25 x 25 grid: eps 0.004..0.1, Delta T 0..1200 K, chain (N = 20) + conventional + improved rods.
pub fn grid_case(n: usize, cells: usize) -> BenchRow {
    let setup = Setup {
        chain: reference_chain(),
        models: vec![ExpansionModel::Conventional, ExpansionModel::Improved(AlphaForm::Approx)],
        cells,
        packing: Packing::default(),
        path: PathOptions::default(),
    };
    let eps: Vec<f64> = (0..n).map(|i| 0.004 + 0.096 * i as f64 / (n - 1).max(1) as f64).collect();
    let dts: Vec<f64> = (0..n).map(|i| 1200.0 * i as f64 / (n - 1).max(1) as f64).collect();
    let threads = rayon::current_num_threads();
    let mut r = row("comparison grid", n * n, 3, Some(10.0), || {
        comparison::grid(&setup, &eps, &dts).expect("grid solves");
    });
    r.note = format!(
        "{n}x{n} points, chain N=20 + 2 rods of {cells} cells, rayon over points ({threads} threads; CPU is the calling thread's only)"
    );
    r
}

/// All rows of this area.
pub fn run() -> Vec<BenchRow> {
    vec![
        rod_case(100),
        rod_case(10_000),
        rod_mixed_case(10_000),
        rod_case(1_000_000),
        grid_case(25, 200),
    ]
}
