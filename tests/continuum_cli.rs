//! `hotpress continuum` and `hotpress fit-alpha` through the binary: the
//! JSON contract of issue 3 and one-line errors.

mod common;

use common::cli::hotpress;

#[test]
fn continuum_writes_the_json_contract() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("rod.json");
    for model in [
        vec!["--model", "conventional"],
        vec!["--model", "improved", "--alpha-form", "full"],
        vec!["--model", "fitted", "--alpha", "1.04e-5"],
    ] {
        let mut args = vec![
            "continuum",
            "--particles",
            "20",
            "--strain",
            "0.005",
            "--t-right",
            "1493",
            "--cells",
            "50",
            "--json",
            json.to_str().unwrap(),
        ];
        args.extend(model.iter());
        let o = hotpress(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert!(v["stress_pa"].as_f64().unwrap() > 0.0);
        // T_right > T_left: heat flows right to left, positive
        assert!(v["heat_flow_w"].as_f64().unwrap() > 0.0);
        let nodes = v["nodes"].as_array().unwrap();
        assert_eq!(nodes.len(), 51);
        let last = &nodes[50];
        let l0 = 2.0 * 20.0 * 3.175e-3;
        assert!((last["x_m"].as_f64().unwrap() - l0).abs() < 1e-12);
        assert!((last["displacement_m"].as_f64().unwrap() + 0.005 * l0).abs() < 1e-12 * l0);
        assert!((last["temperature_k"].as_f64().unwrap() - 1493.0).abs() < 1e-9);
    }
}

#[test]
fn fit_alpha_prints_alpha_ratio_and_residual() {
    let o = hotpress(&["fit-alpha", "--particles", "20", "--strain", "0.02", "--t-right", "1493"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("alpha_opt ") && s.contains("alpha_opt/alpha 0.60") && s.contains("residual"),
        "{s}"
    );
}

#[test]
fn bad_flags_fail_with_one_line() {
    for args in [
        vec!["continuum", "--model", "fitted"],
        vec!["continuum", "--cells", "0"],
        vec!["continuum", "--expansion", "volumetric"],
        vec!["fit-alpha", "--t-right", "293"],
    ] {
        let o = hotpress(&args);
        assert!(!o.status.success(), "{args:?}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(e.trim().lines().count(), 1, "{args:?}: {e}");
        assert!(e.starts_with("error: "), "{e}");
    }
}
