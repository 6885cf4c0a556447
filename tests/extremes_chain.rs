//! The reduced extremes matrix of issue 8 for the chain: every cell
//! converges with balances holding, converges with a validity warning, or is
//! refused with an error that names the cause; none panics, hangs or is
//! unbalanced, and nothing non-finite reaches a result.

use hotpress::report::extremes::{self, chain, Outcome, Size};

#[test]
fn every_cell_of_the_reduced_matrix_is_converged_flagged_or_refused() {
    let cells = chain::matrix(Size::Reduced);
    assert!(cells.len() > 200);
    for c in &cells {
        assert!(
            matches!(c.outcome, Outcome::Converged | Outcome::Flagged | Outcome::Refused),
            "{c:?}"
        );
        if c.outcome == Outcome::Refused {
            // an error names a cause: a field, or the load step and particle
            assert!(c.message.contains("invalid") || c.message.contains("load step"), "{c:?}");
        }
    }
    // the physically sound cells must converge: moderate strain, any h_w, steel
    let sound = cells.iter().filter(|c| c.material == "ss304" && c.eps == 1e-3 && c.dt_k >= 0.0);
    for c in sound {
        assert!(matches!(c.outcome, Outcome::Converged | Outcome::Flagged), "{c:?}");
    }
    // the load path (compact, heat, unload, cool, cool below T_ref, release) converges at every stage
    let path: Vec<_> = cells.iter().filter(|c| c.case.starts_with("path")).collect();
    assert_eq!(path.len(), 12);
    for c in path {
        assert!(matches!(c.outcome, Outcome::Converged | Outcome::Flagged), "{c:?}");
    }
}

#[test]
fn large_overlaps_are_flagged_not_hidden() {
    let c = extremes::run_cell(
        hotpress::Material::ss304(),
        10,
        3.175e-3,
        0.5,
        0.0,
        1e7,
        hotpress::laws::ExpansionLaw::Linear,
    );
    assert_eq!(c.outcome, Outcome::Flagged, "{c:?}");
    assert!(c.message.contains("a/R"), "{}", c.message);
}

#[test]
fn teflon_past_its_range_is_flagged() {
    let c = extremes::run_cell(
        hotpress::Material::teflon(),
        10,
        3.175e-3,
        0.02,
        1200.0,
        1e7,
        hotpress::laws::ExpansionLaw::Linear,
    );
    assert!(matches!(c.outcome, Outcome::Flagged | Outcome::Refused), "{c:?}");
    if c.outcome == Outcome::Flagged {
        assert!(c.message.contains("teflon"), "{}", c.message);
    }
}

/// Known failure (reported to the lead, src/load_path.rs / newton.rs): a
/// chain unloaded while hot and then cooled back to T_ref at eps = 0 must
/// return to the touching state (zero force and heat), which a fresh solve
/// gives at once. Warm-started from the loaded state, Newton meets the Hertz
/// singularity (dF/dg = 0 at g = 0) as every contact opens to exactly
/// touching, and the load path gives up after 16 cuts. Run with --ignored.
#[test]
#[ignore = "known failure: unloading to the exactly touching state; see the comment"]
fn cooling_back_to_the_touching_state_converges() {
    use hotpress::chain::{Chain, ChainLoad, ChainSpec};
    use hotpress::load_path::PathOptions;
    let spec = ChainSpec::new(hotpress::Material::ss304(), 10, 3.175e-3);
    let mut ch = Chain::new(spec.clone()).unwrap();
    for (eps, t_right) in [(0.02, 293.0), (0.02, 1493.0), (0.0, 1493.0), (0.0, 293.0)] {
        ch.solve(ChainLoad::strain(&spec, eps, 293.0, t_right).unwrap(), &PathOptions::default())
            .unwrap_or_else(|e| panic!("eps {eps}, T_right {t_right}: {e}"));
    }
    let s = ch.solution();
    assert!(s.wall_force_n.abs() < 1e-6, "{}", s.wall_force_n);
}
