//! The reduced extremes matrices of issue 8 for the bed, the rod, the
//! coupled chain and the FMU path (the chain's are in extremes_chain.rs):
//! every cell is converged with its balances holding (per particle or cell,
//! and overall, to 1e-8), flagged with a validity warning, or refused with
//! an error naming the cause; none panics or is unbalanced. The FMU cells
//! need `hotpress fmu --out target/fmu` (scripts/test runs it first) and
//! are skipped, and said so, without it.

use hotpress::report::extremes::{bed, coupled, fmu, rod, Cell, Outcome, Size};
use std::path::Path;

/// Every cell converged, flagged, refused with a cause, or skipped; all the
/// offenders are listed at once.
fn assert_sound(cells: &[Cell]) {
    let bad: Vec<String> = cells
        .iter()
        .filter(|c| {
            !matches!(
                c.outcome,
                Outcome::Converged | Outcome::Flagged | Outcome::Refused | Outcome::Skipped
            ) || (c.outcome == Outcome::Refused && c.message.is_empty())
        })
        .map(|c| format!("{c:?}"))
        .collect();
    assert!(bad.is_empty(), "{} unsound cells:\n{}", bad.len(), bad.join("\n"));
}

fn ok(c: &Cell) -> bool {
    matches!(c.outcome, Outcome::Converged | Outcome::Flagged)
}

/// The cells `pick` selects must all converge (or be flagged); all offenders at once.
fn assert_converge<'a>(cells: impl IntoIterator<Item = &'a Cell>, what: &str) {
    let bad: Vec<String> = cells.into_iter().filter(|c| !ok(c)).map(|c| format!("{c:?}")).collect();
    assert!(bad.is_empty(), "{what}: {} cells not converged:\n{}", bad.len(), bad.join("\n"));
}

/// Known failures (reported to the lead, src/bed): the bed solver refuses
/// lattices that the chain they are made of solves, with "no convergence at
/// load step 0 (load fraction 1.000000) after 0 iterations" (the step and
/// fraction are placeholders, not the failing increment):
/// - heated lattices at small strain: 2D square 3x3 and 3D simple cubic
///   2x2x2 of ss304 at eps = 1e-3 (and 0.02, the load path's heat stage)
///   with the top wall 1200 K hotter;
/// - the teflon/conductor checkerboards (stiffness ratio 1e2, conductivity
///   ratio 500): 2D 4x4 when heated or cooled, 3D 2x2x2 at every strain,
///   cold too.
///
/// The full list is docs/extremes/bed.md (`hotpress report extremes`). Run
/// with --ignored.
#[test]
#[ignore = "known failures in src/bed; see the comment"]
fn heated_and_mixed_lattices_converge() {
    use hotpress::packing::lattice::LatticeKind::{SimpleCubic, Square};
    let cells = [
        bed::run_cell(&bed::lattice_case::<2>(Square, [3, 3], false), 1e-3, 1200.0, 1e7),
        bed::run_cell(&bed::lattice_case::<3>(SimpleCubic, [2, 2, 2], false), 1e-3, 1200.0, 1e7),
        bed::run_cell(&bed::lattice_case::<2>(Square, [4, 4], true), 1e-3, 1200.0, 1e7),
        bed::run_cell(&bed::lattice_case::<3>(SimpleCubic, [2, 2, 2], true), 1e-3, 0.0, 1e7),
    ];
    assert_converge(cells.iter(), "known bed failures");
}

#[test]
fn bed_cells_balance_or_are_refused() {
    let cells = bed::matrix(Size::Reduced);
    assert_sound(&cells);
    // cold lattices of one material compressed by 1e-3 and 0.1 converge in 2D and 3D
    for name in ["2D Square 3x3", "3D SimpleCubic 2x2x2"] {
        assert!(cells.iter().any(|c| c.case == name), "{name}");
        assert_converge(cells.iter().filter(|c| c.case == name && c.eps > 0.0 && c.dt_k == 0.0), name);
    }
    // the 2D checkerboard cold, the 3D lattice hot at 0.1
    assert_converge(
        cells
            .iter()
            .filter(|c| c.case == "2D Square 4x4 mixed" && c.eps > 0.0 && c.dt_k == 0.0),
        "2D mixed, cold",
    );
    assert_converge(
        cells.iter().filter(|c| c.case == "3D SimpleCubic 2x2x2" && c.eps == 0.1),
        "3D at 0.1",
    );
    // pulled apart: no load, nothing refused
    assert_converge(cells.iter().filter(|c| c.eps < 0.0 && !c.case.contains("path")), "pulled apart");
    // N = 1 and 2
    assert_converge(cells.iter().filter(|c| c.n <= 2), "N = 1, 2");
    // the load paths' compaction stage
    assert_converge(cells.iter().filter(|c| c.case.contains("path 1")), "compaction stage");
}

#[test]
fn rod_cells_balance_or_name_the_formula_left() {
    let cells = rod::matrix(Size::Reduced);
    assert_sound(&cells);
    assert_converge(
        cells
            .iter()
            .filter(|c| c.eps > 0.0 && c.eps <= 0.1 && c.dt_k >= 0.0 && c.dt_k <= 1200.0),
        "rod",
    );
    // teflon at 5293 K: alpha theta = 1.25 leaves the domain of 5.26, named in the refusal
    let past: Vec<_> = cells
        .iter()
        .filter(|c| c.material == "teflon" && c.dt_k == 5000.0 && c.case.starts_with("improved approx"))
        .collect();
    assert_eq!(past.len(), 1);
    assert_eq!(past[0].outcome, Outcome::Refused, "{:?}", past[0]);
    assert!(past[0].message.contains("5.26"), "{:?}", past[0]);
    assert_converge(cells.iter().filter(|c| c.case.contains("path")), "rod load path");
}

#[test]
fn coupled_cells_balance_or_are_refused() {
    let cells = coupled::matrix(Size::Reduced);
    assert_sound(&cells);
    assert_converge(cells.iter().filter(|c| c.eps > 0.0 && c.dt_k >= 0.0), "coupled");
}

#[test]
fn fmu_cells_balance_and_equal_the_library() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fmu");
    let cells = fmu::matrix(Size::Reduced, &dir);
    assert_sound(&cells);
    if cells.iter().all(|c| c.outcome == Outcome::Skipped) {
        eprintln!("skipped: no FMUs in {} (run hotpress fmu --out target/fmu)", dir.display());
        return;
    }
    assert!(cells.iter().all(|c| c.outcome != Outcome::Skipped), "some FMUs missing");
    assert_converge(
        cells
            .iter()
            .filter(|c| c.eps >= 0.0 && c.eps <= 0.1 && c.dt_k >= 0.0 && c.material == "ss304"),
        "fmu",
    );
}

/// The FMI 2.0 and 3.0 chain FMUs wrap one model: every cell must have the
/// same outcome, and the converged and flagged ones the same message: the
/// validity warnings. FMI 2.0's arrive as
/// "%s" with a variadic argument, which the importer kept literally before
/// its C trampoline (the FMI 2.0 cells were "converged" where FMI 3.0's were
/// "flagged").
#[test]
fn fmi2_and_fmi3_chain_cells_carry_the_same_warnings() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fmu");
    let cells = fmu::matrix(Size::Reduced, &dir);
    if cells.iter().any(|c| c.outcome == Outcome::Skipped) {
        eprintln!("skipped: FMUs missing in {} (run hotpress fmu --out target/fmu)", dir.display());
        return;
    }
    let of = |v: &str| -> Vec<(String, Outcome, String)> {
        cells
            .iter()
            .filter(|c| c.case.starts_with(&format!("{v}/hotpress_chain.fmu")))
            .map(|c| {
                (
                    format!(
                        "{} {} eps {} dT {} h_w {}",
                        c.case.replacen(v, "", 1),
                        c.material,
                        c.eps,
                        c.dt_k,
                        c.h_w
                    ),
                    c.outcome,
                    // a refusal quotes the FMU's log, which names its own calls
                    if c.outcome == Outcome::Refused {
                        String::new()
                    } else {
                        c.message.clone()
                    },
                )
            })
            .collect()
    };
    let (two, three) = (of("fmi2"), of("fmi3"));
    assert!(
        !two.is_empty() && two.len() == three.len(),
        "{} FMI 2.0 cells, {} FMI 3.0",
        two.len(),
        three.len()
    );
    assert!(
        two.iter().any(|c| c.1 == Outcome::Flagged),
        "no flagged cell: the test shows nothing"
    );
    for (a, b) in two.iter().zip(&three) {
        assert_eq!(a, b);
    }
}

#[test]
fn a_rod_warm_started_without_contact_finds_the_contact_heating_closes() {
    // walls 1% apart, right wall +1200 K: expansion closes the gap. From the
    // no-contact reference state the rod must find the same answer as a
    // fresh solve (the rod FMU starts every run from that state); it
    // returned sigma = 0 before the fix in continuum/solver.rs.
    use hotpress::continuum::{solve, Rod, RodBoundary, RodSpec};
    use hotpress::effective::{AlphaForm, ExpansionModel};
    let c = hotpress::chain::ChainSpec::new(hotpress::Material::ss304(), 10, 3.175e-3);
    let sp = RodSpec::for_chain(&c, 20, ExpansionModel::Improved(AlphaForm::Full));
    let bc = RodBoundary::strain(&sp, -0.01, 293.0, 1493.0);
    let fresh = solve(sp.clone(), &bc).unwrap();
    assert!(fresh.contact && fresh.stress_pa > 0.0);
    let mut r = Rod::new(sp.clone()).unwrap();
    let at_rest = r.solve(&RodBoundary::strain(&sp, 0.0, 293.0, 293.0)).unwrap();
    assert!(!at_rest.contact);
    let warm = r.solve(&bc).unwrap();
    // both converge to the rod's 1e-12 tolerance from different starts
    assert!(
        (warm.stress_pa - fresh.stress_pa).abs() <= 1e-9 * fresh.stress_pa,
        "{} vs {}",
        warm.stress_pa,
        fresh.stress_pa
    );
    assert!((warm.heat_flow_w - fresh.heat_flow_w).abs() <= 1e-9 * fresh.heat_flow_w.abs());
}

/// Known failure (reported to the lead, src/multiscale / coupler
/// multiscale): the coupled chain with particle zones refuses the unloaded
/// cases whose answer is zero force and heat (the full chain and the pure
/// rod return it): ss304, N = 200, zones (20, 20), Newton, walls 1% apart
/// and isothermal is refused by the rod component ("component rod (160
/// particles): no convergence ... after 60 iterations"), and eps = 0 with
/// the right wall 1200 K hotter diverges at the interface (scaled residual
/// 2.7e6 after 2 iterations). Run with --ignored.
#[test]
#[ignore = "known failure in the multiscale driver; see the comment"]
fn the_coupled_chain_with_zones_returns_the_unloaded_answer() {
    use hotpress_coupler::multiscale::Scheme;
    let m = hotpress::Material::ss304();
    let cells = [
        coupled::run_cell(&m, 200, (20, 20), Scheme::Newton, -0.01, 0.0),
        coupled::run_cell(&m, 200, (20, 20), Scheme::Newton, 0.0, 1200.0),
    ];
    assert_converge(cells.iter(), "coupled, unloaded");
}
