//! Results are never half-written (issue 8): every JSON/CSV/VTK/PNG writer
//! of src/cli and src/report goes through src/atomic_write.rs (a temporary
//! file in the target's folder, renamed over it). Here, through the CLI: a
//! run that fails leaves the previous result as it was, and a write that
//! fails leaves neither a partial file nor a temporary behind.

mod common;

use common::cli::hotpress;
use std::path::Path;

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

const GOOD: [&str; 10] = [
    "chain",
    "--material",
    "ss304",
    "--particles",
    "10",
    "--strain",
    "0.01",
    "--t-right",
    "593",
    "--json",
];

#[test]
fn a_failed_run_leaves_the_previous_results_intact() {
    let d = tempfile::tempdir().unwrap();
    let json = d.path().join("out.json");
    let csv = d.path().join("out.csv");
    let j = json.to_str().unwrap();
    let c = csv.to_str().unwrap();
    let mut args = GOOD.to_vec();
    args.extend([j, "--csv", c]);
    let ok = hotpress(&args);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let (before_json, before_csv) = (std::fs::read(&json).unwrap(), std::fs::read(&csv).unwrap());
    let files = entries(d.path());
    // a refused solve (teflon, one wall cooled below T_ref at a small stroke: no
    // steady state; see docs/extremes) and an invalid flag, both to the same files
    for bad in [
        vec![
            "chain",
            "--material",
            "teflon",
            "--particles",
            "10",
            "--strain",
            "0.02",
            "--t-right",
            "93",
            "--json",
            j,
            "--csv",
            c,
        ],
        vec![
            "chain",
            "--material",
            "ss304",
            "--particles",
            "10",
            "--strain",
            "0.01",
            "--radius=-1",
            "--json",
            j,
            "--csv",
            c,
        ],
    ] {
        let out = hotpress(&bad);
        assert!(!out.status.success(), "{bad:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.trim().is_empty(), "a failure says why");
        assert_eq!(std::fs::read(&json).unwrap(), before_json, "{bad:?} touched the JSON");
        assert_eq!(std::fs::read(&csv).unwrap(), before_csv, "{bad:?} touched the CSV");
        assert_eq!(entries(d.path()), files, "{bad:?} left files behind");
    }
}

#[test]
fn a_failed_write_leaves_no_partial_file_or_temporary() {
    let d = tempfile::tempdir().unwrap();
    // the target is a non-empty directory: the rename must fail, and the
    // temporary beside it must be removed
    let target = d.path().join("out.json");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("keep"), b"x").unwrap();
    let mut args = GOOD.to_vec();
    args.push(target.to_str().unwrap());
    let out = hotpress(&args);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("out.json"), "the error names the file: {err}");
    assert_eq!(entries(d.path()), vec!["out.json".to_string()]);
    assert_eq!(entries(&target), vec!["keep".to_string()]);
}
