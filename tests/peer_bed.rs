//! The bed deck writer and the bed dump reader (issue 9).
//!
//! - a tiny polydisperse 2D bed (40 discs, jammed by a 15 % stroke, solved by
//!   hotpress in ~10 ms): the deck's physics lines, walls and stroke are
//!   asserted, and its commands against a snapshot with the numbers masked
//!   (the numbers follow hotpress's solution, which the bed solver's rework may move);
//! - if `liggghts` is on PATH the deck runs (about 2 s) and LIGGGHTS's own
//!   static state obeys the balances and the laws;
//! - the reader parses real LIGGGHTS 3.8 dumps of that bed (tests/fixtures/peer/bed40/).

mod common;

use hotpress::peer::bed_case::{self, BedCase, BedRunOptions, ReadContext, INSULATED_FACTOR};
use hotpress::peer::bed_report;
use hotpress::peer::deck::{Constraint, Deck};
use hotpress::peer::law::{Conduction, CONDUCTANCE_RATIO, RIGID_FACTOR};
use hotpress::peer::{dump, run};
use std::path::{Path, PathBuf};

fn tiny() -> BedCase {
    BedCase {
        dimension: 2,
        count: 40,
        width_m: [0.05, 0.0],
        r_min_m: 3e-3,
        r_max_m: 5e-3,
        strain: 0.15,
        t_hot_k: 493.0,
        seed: 1,
    }
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/peer/bed40")
}

fn tiny_deck() -> (f64, Deck) {
    let case = tiny();
    let (_, start, end) = bed_report::hotpress_bed::<2>(&case, f64::INFINITY, 1).unwrap();
    assert!(end.jammed, "the tiny bed must jam by 15 % for the deck to have scales");
    let top = end.loads[3].displacement_m;
    let modes = [Conduction::Calibrated, Conduction::AsIs];
    (
        top,
        bed_case::deck::<2>(&case, &start, &end, &modes, &BedRunOptions::default()).unwrap(),
    )
}

fn values(input: &str, prefix: &str, skip: usize) -> Vec<f64> {
    let line = input
        .lines()
        .find(|l| l.starts_with(prefix))
        .unwrap_or_else(|| panic!("no line {prefix}"));
    line.split_whitespace().skip(skip).map(|s| s.parse().unwrap()).collect()
}

#[test]
fn deck_of_a_tiny_bed_has_the_physics_lines() {
    let (travel, deck) = tiny_deck();
    let input = deck.input();
    let k = 15.0;
    // types: particles (k / sqrt(2 pi)), held walls (1e6 k), insulated walls (1e-9 k); walls rigid
    let ks = values(&input, "fix m_k ", 6);
    let want = [k / CONDUCTANCE_RATIO, k * RIGID_FACTOR, k * INSULATED_FACTOR];
    for (a, b) in ks.iter().zip(want) {
        assert!((a - b).abs() <= 1e-12 * b, "{ks:?} vs {want:?}");
    }
    assert_eq!(values(&input, "fix m_E ", 6), vec![193e9, 193e15, 193e15]);
    // the as-is stage redefines the conductivities: k for particles and held walls
    let second = input.split("# stage 4").nth(1).expect("a second thermal stage");
    let ks2 = values(second.trim_start_matches(|c| c != '\n').trim_start(), "fix m_k ", 6);
    assert_eq!(ks2[..2], [k, k]);
    // walls: bottom and top held (type 2) at 293 / 493 K, the sides insulated (type 3)
    for (name, ty, t) in [("left", 3, 293.0), ("right", 3, 293.0), ("bottom", 2, 293.0), ("top", 2, 493.0)] {
        let l = format!("fix w_{name} all mesh/surface/stress file wall_{name}.stl type {ty} temperature {t:e}");
        assert!(input.contains(&l), "missing: {l}");
    }
    // the top wall travels the stroke downwards over the motion stage, at constant speed
    let v = values(&input, "fix mv_top ", 7);
    let moved = v[1] * deck.stages.move_steps as f64 * deck.stages.timestep_s;
    assert!(
        (moved + travel).abs() < 1e-12 && v[0] == 0.0 && v[2] == 0.0,
        "{v:?}: {moved} vs {travel}"
    );
    assert_eq!(
        input.lines().filter(|l| l.starts_with("fix mv_")).count(),
        1,
        "only the top wall moves"
    );
    // 2D: every centre in z = 0, forces in z removed
    assert_eq!(deck.constraint, Constraint::Plane);
    assert!(input.contains("fix plane all setforce NULL NULL 0.0"));
    assert!(deck.particles.iter().all(|p| p.position_m[2] == 0.0));
    assert_eq!(deck.particles.len(), 40);
    deck.validate().unwrap();
}

#[test]
fn deck_commands_match_their_snapshot() {
    // Every command and keyword LIGGGHTS reads, numbers masked; regenerate with
    // HOTPRESS_UPDATE_SNAPSHOTS=1 after a deliberate change, and rerun on LIGGGHTS.
    let (_, deck) = tiny_deck();
    // (numbers inside words too: `c_fmax/2.5e3` is a force scale from a solve)
    let masked: String = deck.input().lines().map(|l| common::numbers::skeleton(l).0 + "\n").collect();
    let path = fixtures().join("deck_commands.snapshot");
    if std::env::var_os("HOTPRESS_UPDATE_SNAPSHOTS").is_some() {
        std::fs::write(&path, &masked).unwrap();
    }
    assert_eq!(masked, std::fs::read_to_string(&path).unwrap());
}

fn context(n_walls: usize) -> ReadContext {
    ReadContext {
        dimension: 2,
        n_walls,
        youngs_pa: 193e9,
        poisson: 0.29,
        conductivity: 15.0 / CONDUCTANCE_RATIO,
        bottom_m: 0.0,
        top_m: 0.05,
    }
}

/// LIGGGHTS's static state obeys its own balances and laws. Tolerances: the run
/// stops at max |f_i| < 1e-5 <F> and max |q_i| < 1e-5 Q, so with ~40 particles the
/// wall totals balance to ~1e-3; the elastic force differs from Hertz only by the
/// damping term (velocities at rest ~0) and the dump's 17 digits.
fn check_state(atoms: &dump::Frame, pairs: &dump::Frame, walls: &dump::Frame) -> bed_case::BedState {
    let (s, law) = bed_case::read_state(atoms, pairs, walls, &context(4)).unwrap();
    assert!(s.contacts > 20 && s.contacts < 200, "{s:?}");
    let f = &s.wall_force_n;
    assert!(f[3] > 0.0 && (f[2] - f[3]).abs() < 1e-3 * f[3], "top/bottom {f:?}");
    assert!((f[0] - f[1]).abs() < 1e-3 * f[3], "left/right {f:?}");
    let q = &s.wall_heat_w;
    assert!(
        q[3] < 0.0 && (q[2] + q[3]).abs() < 1e-3 * q[2].abs(),
        "heat in at the top, out at the bottom {q:?}"
    );
    // insulated sides: a wall type of 1e-9 k leaks ~1e-8 of the heat through
    assert!(q[0].abs() < 1e-7 * q[2] && q[1].abs() < 1e-7 * q[2], "insulated sides {q:?}");
    assert!(law.hertz_median < 1e-4 && law.conduction_median < 1e-9, "{law:?}");
    assert!(law.conduction_worst < 1e-6, "{law:?}");
    assert!(
        s.beta > 0.0 && s.mean_temperature_k > 293.0 && s.mean_temperature_k < 493.0,
        "{s:?}"
    );
    s
}

#[test]
fn reader_parses_a_real_liggghts_bed_dump() {
    let d = fixtures();
    let atoms = dump::read_last(&d.join("atoms.dump")).unwrap();
    let pairs = dump::read_last(&d.join("pairs.dump")).unwrap();
    let walls = dump::read_last(&d.join("walls.dump")).unwrap();
    assert_eq!(atoms.rows.len(), 40);
    check_state(&atoms, &pairs, &walls);
    // a wall index outside the deck's walls is refused with the file named
    let e = bed_case::read_state(&atoms, &pairs, &walls, &context(2)).unwrap_err().to_string();
    assert!(e.contains("walls.dump") && e.contains("walls 0..2"), "{e}");
}

#[test]
fn liggghts_accepts_and_runs_the_tiny_bed_deck() {
    let Some(binary) = run::find_binary() else {
        eprintln!("liggghts not on PATH: skipped (the snapshot and fixture tests still run)");
        return;
    };
    let (_, deck) = tiny_deck();
    let dir = std::env::temp_dir().join(format!("hotpress_peer_bed40_{}", std::process::id()));
    deck.write(&dir).unwrap();
    let lg = run::run_deck(&binary, &dir).unwrap();
    assert!(lg.mech_residual.unwrap() < 1e-5 && lg.thermal_residual.unwrap() < 1e-5, "{lg:?}");
    assert!(lg.thermal2_residual.unwrap() < 1e-5 && lg.moving.steps == deck.stages.move_steps);
    let rd = |f: &str| dump::read_last(&dir.join(f)).unwrap();
    let cal = check_state(&rd("atoms.dump"), &rd("pairs.dump"), &rd("walls.dump"));
    let mut cx = context(4);
    cx.conductivity = 15.0;
    let (asis, law) = bed_case::read_state(&rd("atoms_as_is.dump"), &rd("pairs_as_is.dump"), &rd("walls_as_is.dump"), &cx).unwrap();
    assert!(law.conduction_median < 1e-9, "{law:?}");
    // the same mechanical state (the bed relaxes on during the second heat stage,
    // within its 1e-5 force residual); as-is conducts more: sqrt(2 pi) on pairs, walls of k (1.25x ours)
    for (a, c) in asis.wall_force_n.iter().zip(&cal.wall_force_n) {
        assert!((a - c).abs() < 1e-3 * c, "{:?} vs {:?}", asis.wall_force_n, cal.wall_force_n);
    }
    let ratio = asis.wall_heat_w[2] / cal.wall_heat_w[2];
    assert!(ratio > 1.25 && ratio < CONDUCTANCE_RATIO, "as-is / calibrated heat {ratio}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_seed_chooses_the_deposit_the_peer_runs() {
    // `--seed`: another seed is another deposit of the same scene (so another
    // deck), the same seed the same one
    let pack = |seed: u64| {
        let case = BedCase { seed, ..tiny() };
        let (_, start, _) = bed_report::hotpress_bed::<2>(&case, f64::INFINITY, 1).unwrap();
        start.positions()
    };
    let (one, again, other) = (pack(1), pack(1), pack(2));
    assert_eq!(one, again, "a seed's deposit is reproducible");
    assert_ne!(one, other, "seeds 1 and 2 gave the same deposit");
    assert!(BedCase { seed: 7, ..tiny() }.scene_toml(f64::INFINITY).contains("\nseed = 7\n"));
}
