//! `hotpress couple`: the design.md JSON contract, --check-full, and bad input.

mod common;

use common::cli::hotpress;

#[test]
fn couple_writes_the_contract_fields_and_checks_against_the_full_chain() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("c.json");
    let o = hotpress(&[
        "couple",
        "--backend",
        "in-process",
        "--particles",
        "3000",
        "--strain",
        "0.005",
        "--t-left",
        "293",
        "--t-right",
        "1493",
        "--zones",
        "auto",
        "--check-full",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    for k in [
        "stress_pa",
        "heat_flow_w",
        "discrete_particles",
        "continuum_particles",
        "interface_iterations",
        "wall_time_s",
    ] {
        assert!(v[k].is_number(), "missing {k}: {v}");
    }
    assert_eq!(
        v["discrete_particles"].as_u64().unwrap() + v["continuum_particles"].as_u64().unwrap(),
        3000
    );
    for k in ["stress_pa", "heat_flow_w", "wall_time_s"] {
        assert!(v["full"][k].is_number(), "missing full.{k}");
    }
    // the 1% targets of the issue (the rod's own error here is ~0.4%)
    for k in ["stress_rel", "heat_flow_rel", "displacement_max_rel"] {
        let e = v["error"][k].as_f64().unwrap();
        assert!(e < 0.01, "{k} = {e}");
    }
}

#[test]
fn fixed_zones_and_every_scheme_run() {
    for s in ["newton", "iqn-ils", "gauss-seidel-aitken"] {
        let o = hotpress(&[
            "couple",
            "--backend",
            "in-process",
            "--particles",
            "500",
            "--strain",
            "0.025",
            "--t-right",
            "1493",
            "--zones",
            "40,40",
            "--scheme",
            s,
        ]);
        assert!(o.status.success(), "{s}: {}", String::from_utf8_lossy(&o.stderr));
    }
}

#[test]
fn bad_input_names_the_field() {
    for (args, field) in [
        (vec!["--zones", "3"], "zones"),
        (vec!["--zones", "a,b"], "zones"),
        (vec!["--scheme", "jacobi"], "scheme"),
        (vec!["--backend", "gpu"], "backend"),
        (vec!["--tolerance", "0"], "tolerance"),
        (vec!["--rod-cells", "0"], "rod-cells"),
        (vec!["--zone-derivatives", "exact"], "zone-derivatives"),
        (vec!["--particles", "0"], "particles"),
    ] {
        let mut a = vec!["couple", "--backend", "in-process"];
        a.extend(args.iter());
        let o = hotpress(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} should fail");
        assert!(err.contains(field), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

/// A load at round-off (eps = 0, 1e-6 K): the run succeeds and says that
/// its interface stopped at the round-off floor; an ordinary load does not.
#[test]
fn couple_says_when_the_interface_stopped_at_the_round_off_floor() {
    let run = |t_right: &str, strain: &str| {
        let o = hotpress(&[
            "couple",
            "--backend",
            "in-process",
            "--particles",
            "200",
            "--zones",
            "20,20",
            "--strain",
            strain,
            "--t-right",
            t_right,
            "--tolerance",
            "1e-10",
            "--steps",
            "1",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    assert!(run("293.000001", "0").contains("stopped at the round-off floor"));
    assert!(!run("593", "0.02").contains("round-off floor"));
}
