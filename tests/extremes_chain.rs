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

/// A chain compacted, heated, unloaded while hot to eps = 0 and cooled back
/// to T_ref returns to the touching state (zero force and heat), which a
/// fresh solve gives at once. This was the chain's known failure (Newton met
/// the Hertz singularity dF/dg = 0 at g = 0 as every contact opened to
/// exactly touching, and the load path gave up after 16 cuts: the cold end
/// kept its overlaps in the affine guess while the hot end shrank away, and
/// touching contacts overlapped by round-off carry forces of their own
/// scale, which Newton's scaled residual cannot resolve). The chain predictor
/// now shares the slack of an uncompressed chain along it and writes each
/// contact's opening exactly (src/chain/predictor.rs). Tolerance: the final wall
/// force and heat flow below 1e-8 of the loaded state's (the matrix's
/// balance tolerance; Newton's scaled one is 1e-10), for three materials and
/// N = 2, 10, 100.
#[test]
fn cooling_back_to_the_touching_state_converges() {
    use hotpress::chain::{Chain, ChainLoad, ChainSpec};
    use hotpress::load_path::PathOptions;
    use hotpress::Material;
    for (m, t_hot) in [
        (Material::ss304(), 1493.0),
        (Material::aluminium(), 793.0),
        (Material::teflon(), 493.0),
    ] {
        for n in [2, 10, 100] {
            let spec = ChainSpec::new(m.clone(), n, 3.175e-3);
            let mut ch = Chain::new(spec.clone()).unwrap();
            let mut loaded = (0.0f64, 0.0f64);
            for (eps, t_right) in [(0.02, 293.0), (0.02, t_hot), (0.0, t_hot), (0.0, 293.0)] {
                ch.solve(ChainLoad::strain(&spec, eps, 293.0, t_right).unwrap(), &PathOptions::default())
                    .unwrap_or_else(|e| panic!("{} N = {n}, eps {eps}, T_right {t_right}: {e}", m.name));
                let s = ch.solution();
                loaded = (loaded.0.max(s.wall_force_n.abs()), loaded.1.max(s.heat_flow_w.abs()));
            }
            let s = ch.solution();
            let what = format!(
                "{} N = {n}: force {:e} N of {:e}, heat {:e} W of {:e}",
                m.name, s.wall_force_n, loaded.0, s.heat_flow_w, loaded.1
            );
            assert!(s.converged, "{what}");
            assert!(s.wall_force_n.abs() <= 1e-8 * loaded.0, "{what}");
            assert!(s.heat_flow_w.abs() <= 1e-8 * loaded.1, "{what}");
        }
    }
}

/// Walls pulled apart (or a cooled chain that shrinks away from them) with
/// the walls at different temperatures: no contact carries load, none
/// conducts, so the steady temperatures are undetermined. The answer is
/// the zero-force state, flagged `open-chain`; with equal wall
/// temperatures, or a loaded chain, it is not flagged.
#[test]
fn an_open_chain_between_walls_at_different_temperatures_is_flagged() {
    use hotpress::chain::{Chain, ChainLoad, ChainSpec};
    use hotpress::load_path::PathOptions;
    use hotpress::Material;
    let spec = ChainSpec::new(Material::ss304(), 10, 3.175e-3);
    let flagged = |eps: f64, t_right: f64| {
        let mut ch = Chain::new(spec.clone()).unwrap();
        ch.solve(ChainLoad::strain(&spec, eps, 293.0, t_right).unwrap(), &PathOptions::default())
            .unwrap_or_else(|e| panic!("eps {eps}, T_right {t_right}: {e}"));
        let s = ch.solution();
        (s.wall_force_n, s.warnings.iter().any(|w| w.kind == "open-chain"))
    };
    for (eps, t_right) in [(-1e-2, 693.0), (-1e-2, 93.0), (1e-4, 93.0)] {
        let (force, open) = flagged(eps, t_right);
        assert_eq!(force, 0.0, "eps {eps}, T_right {t_right}");
        assert!(open, "eps {eps}, T_right {t_right}: not flagged");
    }
    for (eps, t_right) in [(-1e-2, 293.0), (0.02, 593.0)] {
        let (_, open) = flagged(eps, t_right);
        assert!(!open, "eps {eps}, T_right {t_right}: flagged");
    }
}

/// Cooling one wall 200 K below T_ref at a stroke below the thermal
/// contraction (ss304: alpha |dT| / 2 = 1.73e-3): the refusal names the
/// cause, not only the residuals; above it the chain converges loaded.
#[test]
fn a_chain_cooled_away_from_its_walls_is_refused_with_the_cause() {
    use hotpress::chain::{Chain, ChainLoad, ChainSpec};
    use hotpress::load_path::PathOptions;
    use hotpress::Material;
    let spec = ChainSpec::new(Material::ss304(), 10, 3.175e-3);
    let mut ch = Chain::new(spec.clone()).unwrap();
    let e = ch
        .solve(ChainLoad::strain(&spec, 1e-3, 293.0, 93.0).unwrap(), &PathOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("no convergence at load step"), "{e}");
    assert!(e.contains("pulls away from the walls"), "{e}");
    let mut ch = Chain::new(spec.clone()).unwrap();
    ch.solve(ChainLoad::strain(&spec, 2e-3, 293.0, 93.0).unwrap(), &PathOptions::default())
        .unwrap();
    assert!(ch.solution().wall_force_n > 0.0);
}
