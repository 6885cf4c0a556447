//! `hotpress report chapter6` end to end on its smallest cases: a cube of
//! 100 spheres, athermal and at 493 K, run on both cores; `--only` replaces
//! its cases in OUT/cases.json and keeps the others.

use hotpress::report::chapter6::{run, Options};

fn cases(dir: &std::path::Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(dir.join("cases.json")).expect("cases.json");
    serde_json::from_str(&text).expect("json")
}

#[test]
fn a_small_cube_jams_and_only_replaces_its_own_cases() {
    let dir = tempfile::tempdir().unwrap();
    let o = Options {
        cube: 100,
        cube_seeds: 1,
        only: vec!["cube3d".into()],
        ..Default::default()
    };
    run(dir.path(), &o).expect("report");
    let first = cases(dir.path());
    let names: Vec<&str> = first.iter().map(|c| c["name"].as_str().unwrap()).collect();
    // in the list's order although the two ran side by side
    assert_eq!(names, ["cube3d_athermal", "cube3d_493K"]);
    for c in &first {
        assert!(c["error"].is_null(), "{}", c["error"]);
        assert_eq!(c["particles"], 100);
        let jam = c["jam"].as_f64().expect("jammed");
        let last = c["steps"].as_array().unwrap().last().unwrap();
        // each case stops 2.5% past its jamming, jammed
        assert!((last["eps"].as_f64().unwrap() - jam - 0.025).abs() < 1e-9);
        assert_eq!(last["s"]["jammed"], true);
    }
    assert!(dir.path().join("README.md").exists());
    assert!(dir.path().join("cube3d_493K_force_chains.png").exists());
    // run the hot case again alone: the athermal case is kept as it was
    let again = Options {
        only: vec!["cube3d_493K".into()],
        ..o
    };
    run(dir.path(), &again).expect("report");
    let second = cases(dir.path());
    assert_eq!(second.len(), 2);
    assert_eq!(second[0], first[0], "the case not run again is kept byte for byte");
    assert_eq!(second[1]["name"], "cube3d_493K");
    // a real rerun: its timing is its own (CPU and wall cannot both repeat to the ns)
    assert!(second[1]["wall_s"] != first[1]["wall_s"] || second[1]["cpu_s"] != first[1]["cpu_s"]);
}
