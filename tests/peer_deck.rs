//! The LIGGGHTS deck writer and dump reader (issue 9).
//!
//! - a tiny chain's deck: key lines asserted (rigid wall type, calibrated
//!   conductivity, damping), and the whole deck against a snapshot;
//! - if `liggghts` is on PATH, the deck runs and reaches hotpress's state;
//! - the dump reader parses real LIGGGHTS 3.8 dumps (tests/fixtures/peer/, from
//!   `hotpress peer liggghts --case chain10 --modes calibrated`).

mod common;

use hotpress::chain::{self, ChainSolution, ChainSpec};
use hotpress::laws::ExpansionLaw;
use hotpress::load_path::PathOptions;
use hotpress::peer::chain_case::{self, ChainRunOptions};
use hotpress::peer::law::{Conduction, CONDUCTANCE_RATIO};
use hotpress::peer::{self, dump, run};
use std::path::Path;

fn tiny(n: usize, mode: Conduction) -> (ChainSpec, ChainSolution, hotpress::peer::deck::Deck) {
    let h_w = if mode == Conduction::Calibrated { f64::INFINITY } else { 1e7 };
    let spec = peer::chain_spec(n, ExpansionLaw::None, h_w);
    let sol = chain::solve(spec.clone(), 0.02, 293.0, 593.0, &PathOptions::default()).unwrap();
    let deck = chain_case::deck(&spec, 0.02, 293.0, 593.0, &sol, mode, &ChainRunOptions::default()).unwrap();
    (spec, sol, deck)
}

#[test]
fn deck_of_a_tiny_chain_has_the_physics_lines() {
    let (spec, _, deck) = tiny(3, Conduction::Calibrated);
    let input = deck.input();
    let k = spec.material.conductivity_w_per_mk;
    // particles k / sqrt(2 pi), the wall 1e6 k (perfectly conducting), walls rigid
    let kline = input.lines().find(|l| l.starts_with("fix m_k ")).unwrap();
    let ks: Vec<f64> = kline.split_whitespace().skip(6).map(|s| s.parse().unwrap()).collect();
    assert!(
        (ks[0] - k / CONDUCTANCE_RATIO).abs() < 1e-12 * k && (ks[1] - 1e6 * k).abs() < 1e-6,
        "{kline}"
    );
    let eline = input.lines().find(|l| l.starts_with("fix m_E ")).unwrap();
    let es: Vec<f64> = eline.split_whitespace().skip(6).map(|s| s.parse().unwrap()).collect();
    assert_eq!(es, vec![193e9, 193e15]);
    assert!(input.contains("pair_style gran model hertz tangential no_history"));
    assert!(input.contains("coefficientFriction peratomtypepair 2 0e0 0e0 0e0 0e0"));
    assert!(input.contains("fix line all setforce NULL 0.0 0.0"));
    // the right wall travels eps L0 = 0.02 * 6 R towards the left over the motion stage
    let mv = input.lines().find(|l| l.starts_with("fix mv_right")).unwrap();
    let v: f64 = mv.split_whitespace().nth(7).unwrap().parse().unwrap();
    let travel = v * deck.stages.move_steps as f64 * deck.stages.timestep_s;
    assert!((travel + 0.02 * spec.length_ref()).abs() < 1e-12, "{mv}: {travel}");
    // the data file: 3 atoms touching at the reference state
    let data = deck.data_file();
    assert!(data.contains("3 atoms") && data.contains("2 atom types"));
    assert!(data.contains("\n2 1 6.35e-3 8e3 9.524999999999999e-3 0e0 0e0\n"), "{data}");
}

#[test]
fn deck_matches_its_snapshot() {
    // The snapshot pins every line LIGGGHTS reads; regenerate it with
    // HOTPRESS_UPDATE_SNAPSHOTS=1 after a deliberate change, and rerun on LIGGGHTS.
    let (_, _, deck) = tiny(3, Conduction::AsIs);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/peer/chain3_as_is.in.liggghts");
    if std::env::var_os("HOTPRESS_UPDATE_SNAPSHOTS").is_some() {
        std::fs::write(&path, deck.input()).unwrap();
    }
    let want = std::fs::read_to_string(&path).unwrap();
    let got = deck.input();
    // Text equal, numbers to 1e-12 relative: some (the timestep, the
    // capacities, force scales) come from a solved chain, whose last digits
    // move with the solver's path (a predictor change moved them in the
    // 16th digit).
    let (gl, wl): (Vec<&str>, Vec<&str>) = (got.lines().collect(), want.lines().collect());
    assert_eq!(gl.len(), wl.len(), "line count\n{got}");
    for (g, w) in gl.iter().zip(&wl) {
        let ((gs, gn), (ws, wn)) = (common::numbers::skeleton(g), common::numbers::skeleton(w));
        let same = gs == ws && gn.iter().zip(&wn).all(|(x, y)| (x - y).abs() <= 1e-12 * x.abs().max(y.abs()));
        assert!(same, "deck line differs from the snapshot:\n  got  {g}\n  want {w}");
    }
}

#[test]
fn bad_decks_are_refused_with_the_field() {
    let (_, _, mut deck) = tiny(3, Conduction::AsIs);
    deck.particles[1].position_m[0] = 1.0;
    let e = deck.validate().unwrap_err().to_string();
    assert!(e.contains("particle 1 position[0]"), "{e}");
    let (_, _, mut deck) = tiny(3, Conduction::AsIs);
    deck.stages.restitution = 0.0;
    assert!(deck.validate().unwrap_err().to_string().contains("restitution"));
    // LIGGGHTS's `run N` is 32-bit: a count past it failed inside LIGGGHTS ("Invalid run command N value")
    let (_, _, mut deck) = tiny(3, Conduction::AsIs);
    deck.stages.move_steps = 15_071_698_823;
    let e = deck.validate().unwrap_err().to_string();
    assert!(e.contains("stages.move_steps") && e.contains("2147483647"), "{e}");
    let spec = peer::chain_spec(3, ExpansionLaw::None, 1e7);
    let sol = chain::solve(spec.clone(), 0.0, 293.0, 293.0, &PathOptions::default()).unwrap();
    let e = chain_case::deck(&spec, 0.0, 293.0, 293.0, &sol, Conduction::AsIs, &ChainRunOptions::default()).unwrap_err();
    assert!(e.to_string().contains("strain"), "{e}");
}

fn fixture(name: &str) -> dump::Frame {
    dump::read_last(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/peer").join(name)).unwrap()
}

#[test]
fn reads_a_real_liggghts_dump() {
    let atoms = fixture("atoms.dump");
    let pairs = fixture("pairs.dump");
    let walls = fixture("walls.dump");
    assert_eq!((atoms.rows.len(), pairs.rows.len(), walls.rows.len()), (10, 9, 2));
    assert_eq!(atoms.columns[..4], ["id", "type", "x", "y"]);
    let st = chain_case::read_state(&atoms, &pairs, &walls).unwrap();
    // isothermal closed form without expansion (physics.md sec 3): F = (C_n/6) eps^1.5 (2R)^2;
    // the run stopped at max |f_i| / F < 1e-6, so every force is within ~1e-5 of it
    let m = hotpress::Material::ss304();
    let f = 2.0 * m.youngs_modulus_pa / (1.0 - m.poisson_ratio.powi(2)) / 6.0 * 0.02f64.powf(1.5) * (2.0 * 3.175e-3f64).powi(2);
    for g in st.pair_force_n.iter().chain([&st.left_force_n, &st.right_force_n]) {
        assert!((g / f - 1.0).abs() < 1e-5, "{g} vs {f}");
    }
    // steady state: heat in at the right = heat out at the left, and along every contact
    let q = st.right_heat_in_w;
    assert!(q > 0.0 && (st.left_heat_in_w + q).abs() < 1e-4 * q, "{:?}", st);
    for h in &st.pair_heat_w {
        assert!((h / q - 1.0).abs() < 1e-4, "{h} vs {q}");
    }
    // temperatures rise to the right, within the wall temperatures
    assert!(st.temperature_k.windows(2).all(|w| w[1] > w[0]));
    assert!(st.temperature_k[0] > 293.0 && st.temperature_k[9] < 593.0);
    // and the calibrated law reproduces hotpress's heat flow to O(g/R): eps/4 = 0.5 %
    let spec = peer::chain_spec(10, ExpansionLaw::None, f64::INFINITY);
    let sol = chain::solve(spec, 0.02, 293.0, 593.0, &PathOptions::default()).unwrap();
    let d = (q / sol.heat_flow_w - 1.0).abs();
    assert!((d - 0.005).abs() < 5e-4, "{d}");
}

#[test]
fn liggghts_accepts_the_deck_and_reaches_hotpress_state() {
    let Some(bin) = run::find_binary() else {
        eprintln!("liggghts not on PATH: only the snapshot test of the deck runs");
        return;
    };
    let (spec, sol, deck) = tiny(3, Conduction::Calibrated);
    let dir = tempfile::tempdir().unwrap();
    deck.write(dir.path()).unwrap();
    let r = run::run_deck(&bin, dir.path()).unwrap();
    assert!(
        r.mechanical.steps > 0 && r.mech_residual.unwrap() < 1e-6 && r.thermal_residual.unwrap() < 1e-5,
        "{r:?}"
    );
    let st = chain_case::read_state(
        &dump::read_last(&dir.path().join("atoms.dump")).unwrap(),
        &dump::read_last(&dir.path().join("pairs.dump")).unwrap(),
        &dump::read_last(&dir.path().join("walls.dump")).unwrap(),
    )
    .unwrap();
    let rows = chain_case::compare(&spec, &sol, &st, Conduction::Calibrated, 293.0, 593.0);
    // mechanics identical to the damping tolerance; heat to the O(g/R) = eps/4 of the lens area
    for row in &rows {
        let tol = if row.quantity.contains("heat") && !row.quantity.contains("law") {
            6e-3
        } else {
            1e-4
        };
        assert!(row.difference < tol, "{row:?}");
    }
}
