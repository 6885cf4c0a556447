//! `hotpress peer liggghts`: the contract on bad input (no LIGGGHTS run needed).

use std::process::Command;

fn hotpress(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hotpress")).args(args).output().unwrap();
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn beds_are_refused_until_the_bed_solver_lands() {
    let dir = tempfile::tempdir().unwrap();
    let (ok, err) = hotpress(&["peer", "liggghts", "--case", "bed2077", "--out", dir.path().to_str().unwrap()]);
    assert!(!ok && err.contains("bed2077") && err.contains("not done"), "{err}");
}

#[test]
fn bad_tolerances_name_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let (ok, err) = hotpress(&[
        "peer",
        "liggghts",
        "--case",
        "chain10",
        "--out",
        dir.path().to_str().unwrap(),
        "--mech-tolerance",
        "2",
    ]);
    assert!(!ok && err.contains("mech-tolerance") && err.contains("0 < tolerance < 1"), "{err}");
    let (ok, err) = hotpress(&["peer", "liggghts", "--case", "chain7", "--out", "x"]);
    assert!(!ok && err.contains("chain10"), "{err}");
}
