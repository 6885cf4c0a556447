//! The reduced extremes matrix of issue 8 for the chain: every cell
//! converges with balances holding, converges with a validity warning, or is
//! refused with an error that names the cause; none panics, hangs or is
//! unbalanced, and nothing non-finite reaches a result.

use hotpress::report::extremes::{self, Outcome};

#[test]
fn every_cell_of_the_reduced_matrix_is_converged_flagged_or_refused() {
    let cells = extremes::matrix(false);
    assert!(cells.len() > 200);
    for c in &cells {
        assert_ne!(c.outcome, Outcome::Unbalanced, "{c:?}");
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
