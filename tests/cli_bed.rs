//! `hotpress bed`: the stderr line per finished load step, and `--log`.

mod common;

use common::cli::hotpress;

#[test]
fn each_load_step_reports_on_stderr_and_log_adds_the_stamped_solver_log() {
    // a lattice of 10 x 12 under two load steps: two progress lines, jammed
    // (a compressed square lattice carries load in every column)
    let dir = std::env::temp_dir().join(format!("hotpress_cli_bed_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("scene.toml");
    let base = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenes/lattice_square.toml")).unwrap();
    std::fs::write(
        &scene,
        format!("{base}\n[[load]]\nincrements = 2\ntop = {{ strain = 0.02, temperature_k = 393.0 }}\n"),
    )
    .unwrap();
    let json = dir.join("out.json");
    let args = ["bed", scene.to_str().unwrap(), "--json", json.to_str().unwrap()];
    let out = hotpress(&args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("load step ")).collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(
        lines[0].starts_with("load step 1 done at ") && lines[1].starts_with("load step 2 done at "),
        "{err}"
    );
    assert!(lines.iter().all(|l| l.contains(": jammed, 0 rattlers of 120 particles")), "{err}");
    assert!(!err.contains("DEBUG"), "no solver log without --log: {err}");

    let mut with_log = args.to_vec();
    with_log.push("--log");
    let out = hotpress(&with_log);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    // stamped: seconds, the module, the level
    let debug: Vec<&str> = err
        .lines()
        .filter(|l| l.contains(" hotpress::") && l.contains(" DEBUG: "))
        .collect();
    assert!(!debug.is_empty(), "{err}");
    assert!(
        debug
            .iter()
            .all(|l| l.trim_start().split(' ').next().unwrap().parse::<f64>().is_ok()),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
