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

/// Former failures of src/bed, all converged and balanced now (to the
/// matrix's 1e-8 per particle and overall, `assert_converge`):
/// - heated lattices at small strain: 2D square 3x3 and 3D simple cubic
///   2x2x2 of ss304 at eps = 1e-3 and 0.02 with the top wall 1200 K hotter
///   (refused once with "no convergence at load step 0 ...");
/// - the teflon/conductor checkerboards (stiffness ratio 1e2, conductivity
///   ratio 500), 2D 4x4 heated or cooled, 3D 2x2x2 at every strain, cold
///   and hot; cooled, the 2D one was reported unjammed while carrying 2.9 kN
///   (its heat shrank particles after the relaxation);
/// - strain 1e-6 and a wall 1e-6 K hotter: gaps and temperature steps
///   recomputed from absolute positions and temperatures at every rebuild
///   left a residual of 6e-10 of the force and 1e-5 of the heat, above
///   Newton's 1e-10 (src/bed now keeps them relative).
#[test]
fn heated_and_mixed_lattices_converge() {
    use hotpress::packing::lattice::LatticeKind::{SimpleCubic, Square};
    let square = bed::lattice_case::<2>(Square, [3, 3], false);
    let cube = bed::lattice_case::<3>(SimpleCubic, [2, 2, 2], false);
    let board = bed::lattice_case::<2>(Square, [4, 4], true);
    let cube_board = bed::lattice_case::<3>(SimpleCubic, [2, 2, 2], true);
    let mut cells = Vec::new();
    for eps in [1e-6, 1e-3, 0.02] {
        cells.push(bed::run_cell(&square, eps, 1200.0, 1e7));
        cells.push(bed::run_cell(&cube, eps, 1200.0, 1e7));
    }
    for eps in [1e-6, 1e-3, 0.02, 0.1] {
        for dt in [1e-6, 1200.0, -200.0] {
            cells.push(bed::run_cell(&board, eps, dt, 1e7));
        }
    }
    for eps in [-0.01, 0.0, 1e-6, 1e-3, 0.02, 0.1] {
        for dt in [0.0, 1e-6, 1200.0] {
            cells.push(bed::run_cell(&cube_board, eps, dt, 1e7));
        }
    }
    assert_eq!(cells.len(), 36);
    assert_converge(cells.iter(), "heated and mixed lattices");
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

/// The coupled chain with particle zones on the unloaded cases (ss304,
/// N = 200, zones 20,20, Newton), once refused: walls 1% apart and
/// isothermal (the rod held at interface values of a slack column did not
/// converge) and eps = 0 with the right wall 1200 K hotter (the interface
/// displacement scale was the zero stroke). The slack column returns zero
/// force and heat exactly, as the full chain does; the heated one converges
/// and agrees with the full chain to the rod's own error at 20 + 20 of 200
/// particles (8.8e-4 in stress, 3.0e-3 in heat flow measured; 1e-2 is the
/// issue's accuracy target).
#[test]
fn the_coupled_chain_with_zones_returns_the_unloaded_answer() {
    use hotpress::multiscale::setup::{self, CaseSpec, ComponentBackend};
    use hotpress_coupler::multiscale::driver::{DriverOptions, Zones};
    use hotpress_coupler::multiscale::Scheme;
    let m = hotpress::Material::ss304();
    let cells = [
        coupled::run_cell(&m, 200, (20, 20), Scheme::Newton, -0.01, 0.0),
        coupled::run_cell(&m, 200, (20, 20), Scheme::Newton, 0.0, 1200.0),
    ];
    assert_converge(cells.iter(), "coupled, unloaded");
    let options = DriverOptions {
        scheme: Scheme::Newton,
        interface_tolerance: 1e-8,
        max_iterations: 50,
        steps: 1,
        heat_floor_w: 0.0,
    };
    for (eps, dt) in [(-0.01, 0.0), (0.0, 1200.0)] {
        let case = CaseSpec::new(hotpress::chain::ChainSpec::new(m.clone(), 200, 3.175e-3), eps, 293.0, 293.0 + dt);
        let c = setup::run_coupled(&case, ComponentBackend::InProcess, Zones::Fixed(20, 20), options).unwrap();
        let full = setup::run_full(&case).unwrap();
        assert!(c.stress_pa.is_finite() && c.heat_flow_w.is_finite());
        if full.stress_pa == 0.0 {
            // slack: exactly the full chain's zero
            assert_eq!((c.stress_pa, c.heat_flow_w), (0.0, 0.0), "eps {eps}, dT {dt}");
        } else {
            let e = setup::errors(&case, &c, &full);
            assert!(e.stress_rel <= 1e-2 && e.heat_flow_rel <= 1e-2, "eps {eps}, dT {dt}: {e:?}");
        }
    }
}
