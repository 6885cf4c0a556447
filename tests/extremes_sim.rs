//! `hotpress sim` at the edges (issue 8): an FMU whose output turns NaN, or
//! whose doStep stalls, stops the run with the variable (the call) and the
//! time and keeps the samples before it; the FMI 2.0 chain FMU's validity
//! warnings reach stderr, formatted.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

fn hotpress() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hotpress"))
}

/// The trivial FMU's variables that the test uses (the value references of
/// coupler/tests/common/mod.rs).
const MODEL_DESCRIPTION: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="trivial" guid="{trivial-guid}">
  <CoSimulation modelIdentifier="trivial"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="k" valueReference="2" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="d" valueReference="3" causality="parameter" variability="fixed"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="stall_at" valueReference="10" causality="parameter" variability="fixed"><Real start="1e300"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2"/></Outputs></ModelStructure>
</fmiModelDescription>"#;

/// The coupler's trivial C FMU (coupler/tests/fixtures), built and packed for
/// FMI 2.0 in `dir`: y = x + d u, x' = k u.
fn trivial_fmu(dir: &Path) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let so = dir.join("trivial.so");
    let status = Command::new("cc")
        .args(["-shared", "-fPIC", "-O2", "-o"])
        .arg(&so)
        .arg(root.join("coupler/tests/fixtures/trivial_fmu.c"))
        .status()
        .expect("a C compiler (cc)");
    assert!(status.success());
    let md = MODEL_DESCRIPTION;
    let path = dir.join("trivial2.fmu");
    let mut w = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    w.start_file("modelDescription.xml", opts).unwrap();
    w.write_all(md.as_bytes()).unwrap();
    w.start_file("binaries/linux64/trivial.so", opts).unwrap();
    w.write_all(&std::fs::read(&so).unwrap()).unwrap();
    w.finish().unwrap();
    path
}

/// k = 1e308, d = -1e308, u = 1e308: y(0) = -inf, then x = inf and
/// y = inf - inf = NaN after the first step (t = 0.1).
#[test]
fn a_nan_output_stops_hotpress_sim_and_keeps_the_csv_so_far() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = trivial_fmu(dir.path());
    let csv = dir.path().join("out.csv");
    let out = hotpress()
        .arg("sim")
        .arg(&fmu)
        .args([
            "--stop-time",
            "1",
            "--step",
            "0.1",
            "--start",
            "k=1e308",
            "--start",
            "d=-1e308",
            "--start",
            "u=1e308",
            "--csv",
        ])
        .arg(&csv)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("output \"y\" is NaN at t = 0.1") && err.contains("1 samples kept"),
        "{err}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows.len(), 2, "the header and the sample at t = 0:\n{text}");
    assert!(rows[1].starts_with("0.0,-inf"), "{text}");
}

/// A doStep that stalls (the trivial FMU sleeps 60 s from t >= stall_at):
/// `--step-timeout 2` stops the run after 2 s with the call, the step and the
/// time, writes the 5 samples before it and exits non-zero, although the
/// FMU's thread is still asleep in its call. 2 s is far above the FMU's
/// calls (microseconds) and far below the stall.
#[test]
fn a_stalled_step_stops_hotpress_sim_and_keeps_the_csv_so_far() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = trivial_fmu(dir.path());
    let csv = dir.path().join("out.csv");
    let run = |timeout: &str| {
        hotpress()
            .arg("sim")
            .arg(&fmu)
            .args(["--stop-time", "1", "--step", "0.1"])
            .arg(format!("--step-timeout={timeout}"))
            .args(["--start", "stall_at=0.35", "--start", "u=1", "--start", "k=1", "--csv"])
            .arg(&csv)
            .output()
            .unwrap()
    };
    let out = run("2");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("fmi2DoStep of FMU \"trivial\" did not return within 2 s (step 5, at t = 0.4)")
            && err.contains("cannot be interrupted in-process")
            && err.contains("5 samples kept"),
        "{err}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows.len(), 6, "the header and the samples at t = 0 ... 0.4:\n{text}");
    assert!(rows[5].starts_with("0.4,0.4"), "{text}");

    for bad in ["-1", "nan", "inf"] {
        let out = run(bad);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains("--step-timeout must be 0 (no limit) or a positive"),
            "{bad}: {err}"
        );
    }
}

/// The FMI 2.0 chain FMU logs its validity warnings as "%s" with the text as
/// a variadic argument; `hotpress sim --log` must print the text (it printed
/// nothing: no logger, and "%s" before the importer's C trampoline).
/// Needs `hotpress fmu --out target/fmu` (scripts/test runs it first).
#[test]
fn the_fmi2_chain_fmus_validity_warnings_reach_stderr() {
    let fmu = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fmu/fmi2/hotpress_chain.fmu");
    if !fmu.exists() {
        eprintln!("skipped: no {} (run hotpress fmu --out target/fmu)", fmu.display());
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // eps = 0.1 of 10 particles of R = 3.175 mm: a/R = sqrt(eps) = 0.316 > 0.2
    let out = hotpress()
        .arg("sim")
        .arg(&fmu)
        .args([
            "--stop-time",
            "1",
            "--step",
            "1",
            "--log",
            "--start",
            "n_particles=10",
            "--start",
            "radius=3.175e-3",
        ])
        .args(["--start", "right.displacement=6.35e-3", "--csv"])
        .arg(dir.path().join("c.csv"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("logValidity: contact-radius: contact radius a/R = 0.316"), "{err}");
    assert!(!err.contains("%s"), "{err}");
}
