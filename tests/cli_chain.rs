//! `hotpress chain` from the outside: the design.md JSON contract, sweeps,
//! and bad input (non-zero exit, one clear line naming the field).

mod common;

use common::cli::hotpress;

#[test]
fn json_has_the_contract_fields() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("c.json");
    let out = hotpress(&[
        "chain",
        "--material",
        "ss304",
        "--particles",
        "10",
        "--radius",
        "0.003175",
        "--strain",
        "0.02",
        "--t-left",
        "293",
        "--t-right",
        "593",
        "--json",
        p.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap();
    for k in [
        "stress_pa",
        "heat_flow_w",
        "wall_force_n",
        "converged",
        "newton_iterations",
        "particles",
        "contacts",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["particles"].as_array().unwrap().len(), 10);
    assert_eq!(v["contacts"].as_array().unwrap().len(), 11);
    for k in ["x_m", "temperature_k", "radius_m"] {
        assert!(v["particles"][0][k].is_number());
    }
    for k in ["overlap_m", "force_n", "contact_radius_m", "heat_flow_w"] {
        assert!(v["contacts"][0][k].is_number());
    }
    // T_right > T_left: heat flows towards the left wall, positive
    assert!(v["heat_flow_w"].as_f64().unwrap() > 0.0);
    assert_eq!(v["converged"], true);
}

#[test]
fn sweep_writes_one_table() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("s.csv");
    let out = hotpress(&["chain", "--sweep", "strain=0.005:0.1:5", "--csv", p.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let t = std::fs::read_to_string(&p).unwrap();
    let lines: Vec<&str> = t.lines().collect();
    assert_eq!(lines.len(), 6);
    assert!(lines[0].starts_with("strain,stress_pa"));
    // stress grows with strain
    let s: Vec<f64> = lines[1..].iter().map(|l| l.split(',').nth(1).unwrap().parse().unwrap()).collect();
    assert!(s.windows(2).all(|w| w[1] > w[0]));
}

#[test]
fn bad_input_exits_non_zero_naming_the_field() {
    let cases: &[(&[&str], &str)] = &[
        (&["--particles", "0"], "particles"),
        (&["--radius", "-1"], "radius"),
        (&["--radius", "NaN"], "radius"),
        (&["--strain", "1.0"], "strain"),
        (&["--strain", "inf"], "strain"),
        (&["--t-right", "-5"], "t_right"),
        (&["--material", "unobtainium"], "material"),
        (&["--h-wall", "-1"], "h_wall"),
        (&["--steps", "0"], "steps"),
    ];
    for (args, field) in cases {
        let mut a = vec!["chain"];
        a.extend_from_slice(args);
        let out = hotpress(&a);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} should fail");
        assert!(err.contains(field), "{args:?}: '{err}' should name {field}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: one line: {err}");
    }
}

#[test]
fn material_file_with_poisson_one_half_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("m.toml");
    std::fs::write(
        &p,
        "name = 'rubber'\nyoungs_modulus_pa = 1e7\npoisson_ratio = 0.5\nconductivity_w_per_mk = 0.2\nexpansion_per_k = 1e-4\n",
    )
    .unwrap();
    let out = hotpress(&["chain", "--material", p.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("poisson_ratio") && err.contains("0.5"), "{err}");
}
