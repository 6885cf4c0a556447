//! `hotpress peer liggghts`: the contract on bad input (no LIGGGHTS run needed).

use std::process::Command;

fn hotpress(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hotpress")).args(args).output().unwrap();
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn bad_strains_name_the_flag_and_range() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let (ok, err) = hotpress(&["peer", "liggghts", "--case", "bed2077", "--out", d, "--strain", "0.7"]);
    assert!(!ok && err.contains("strain") && err.contains("0 < strain < 0.5"), "{err}");
    let (ok, err) = hotpress(&["peer", "liggghts", "--case", "chain10", "--out", d, "--strain", "0.1"]);
    assert!(!ok && err.contains("--strain is for bed cases"), "{err}");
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
