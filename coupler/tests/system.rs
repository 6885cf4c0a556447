//! Master algorithms on two trivial C FMUs in a loop, whose discrete
//! answers are known exactly. Each FMU integrates x' = k u by one forward
//! Euler step with u held, y = x. With k1 = 1, k2 = -1 and u1 = y2,
//! u2 = y1 (an oscillator, A = [[0, 1], [-1, 0]]):
//! - Jacobi is explicit Euler:       x+ = (I + hA) x
//! - Gauss-Seidel is symplectic Euler: x1+ = x1 + h x2, x2+ = x2 - h x1+
//! - iterative coupling is implicit Euler: x+ = (I - hA)^-1 x

mod common;

use approx::assert_relative_eq;
use hotpress_coupler::{run_system, Error, SystemSpec};

fn system(algorithm: &str, acceleration: &str, extra: &str) -> SystemSpec {
    let fmu = common::trivial_fmu(2);
    let text = format!(
        r#"
        stop_time = 1.0
        step = 0.1
        algorithm = "{algorithm}"
        acceleration = "{acceleration}"
        tolerance = 1e-14
        max_iterations = 200
        outputs = ["a.y", "b.y"]
        {extra}
        [[components]]
        name = "a"
        fmu = "{fmu}"
        parameters = {{ k = 1.0 }}
        [[components]]
        name = "b"
        fmu = "{fmu}"
        parameters = {{ k = -1.0 }}
        [[connections]]
        from = "b.y"
        to = "a.u"
        [[connections]]
        from = "a.y"
        to = "b.u"
        "#,
        fmu = fmu.display()
    );
    SystemSpec::parse(&text, std::path::Path::new("/")).unwrap()
}

/// The scheme's answer after `steps` steps from x = (1, 0).
fn expected(algorithm: &str, steps: usize, h: f64) -> (f64, f64) {
    let (mut x1, mut x2) = (1.0f64, 0.0f64);
    for _ in 0..steps {
        (x1, x2) = match algorithm {
            "jacobi" => (x1 + h * x2, x2 - h * x1),
            "gauss-seidel" => {
                let n1 = x1 + h * x2;
                (n1, x2 - h * n1)
            }
            _ => {
                // (I - hA)^-1 with A = [[0,1],[-1,0]]: det = 1 + h^2.
                let d = 1.0 + h * h;
                ((x1 + h * x2) / d, (x2 - h * x1) / d)
            }
        };
    }
    (x1, x2)
}

fn with_start(mut s: SystemSpec) -> SystemSpec {
    // The C FMU's state x is a local variable; set it like a parameter.
    s.components[0]
        .parameters
        .insert("x".into(), hotpress_coupler::system::ParamValue::Float(1.0));
    s
}

#[test]
fn each_algorithm_reproduces_its_discrete_scheme_exactly() {
    for (alg, acc) in [
        ("jacobi", "none"),
        ("gauss-seidel", "none"),
        ("iterative", "none"),
        ("iterative", "aitken"),
        ("iterative", "iqn-ils"),
        ("iterative", "newton"),
    ] {
        let r = run_system(&with_start(system(alg, acc, ""))).unwrap();
        let last = r.table.rows.last().unwrap();
        assert_relative_eq!(last[0], 1.0, epsilon = 1e-12);
        let (e1, e2) = expected(alg, 10, 0.1);
        let tol = if alg == "iterative" { 1e-12 } else { 1e-14 };
        assert!(
            (last[1] - e1).abs() < tol && (last[2] - e2).abs() < tol,
            "{alg}/{acc}: got ({}, {}), expected ({e1}, {e2})",
            last[1],
            last[2]
        );
        assert_eq!(r.reports.len(), 10);
        if alg == "iterative" {
            assert!(r.reports.iter().all(|s| s.converged && s.residual <= 1e-14));
            assert!(r.reports.iter().all(|s| s.iterations > 1));
        }
    }
}

#[test]
fn iqn_ils_needs_fewer_iterations_than_plain_fixed_point() {
    let count = |acc| -> usize {
        run_system(&with_start(system("iterative", acc, "")))
            .unwrap()
            .reports
            .iter()
            .map(|r| r.iterations)
            .sum()
    };
    let (none, iqn) = (count("none"), count("iqn-ils"));
    assert!(iqn < none, "iqn-ils {iqn} vs none {none}");
}

#[test]
fn non_convergence_is_an_error_with_the_residual_and_partial_results() {
    let mut s = with_start(system("iterative", "none", ""));
    s.max_iterations = 2;
    let f = run_system(&s).unwrap_err();
    let msg = f.to_string();
    assert!(msg.contains("did not converge") && msg.contains("t = 0"), "{msg}");
    assert_eq!(f.partial.rows.len(), 1, "only the initial sample");
}

#[test]
fn bad_connections_are_refused() {
    let mut s = system("jacobi", "none", "");
    s.connections[0].from = "b.u".into();
    assert!(matches!(run_system(&s).unwrap_err().error, Error::Usage(m) if m.contains("not an output")));
    let mut s = system("jacobi", "none", "");
    s.connections[0].to = "a.y".into();
    assert!(matches!(run_system(&s).unwrap_err().error, Error::Usage(m) if m.contains("not an input")));
    let mut s = system("jacobi", "none", "");
    s.connections[1].to = "a.u".into();
    assert!(matches!(run_system(&s).unwrap_err().error, Error::Usage(m) if m.contains("connected twice")));
    let mut s = system("jacobi", "none", "");
    s.connections[0].from = "c.y".into();
    assert!(matches!(run_system(&s).unwrap_err().error, Error::Usage(m) if m.contains("no component")));
}

#[test]
fn unit_mismatch_is_refused() {
    let so = std::fs::read(common::trivial_so()).unwrap();
    let md = common::FMI2_MD
        .replace(
            r#"causality="input"><Real start="0"/>"#,
            r#"causality="input"><Real start="0" unit="K"/>"#,
        )
        .replace(r#"causality="output"><Real/>"#, r#"causality="output"><Real unit="m"/>"#);
    let p = common::pack(
        "units.fmu",
        &[("modelDescription.xml", md.into_bytes()), ("binaries/linux64/trivial.so", so)],
    );
    let mut s = system("jacobi", "none", "");
    for c in &mut s.components {
        c.fmu = p.clone();
    }
    let e = run_system(&s).unwrap_err();
    assert!(e.to_string().contains(r#"unit "m" does not match "K""#), "{e}");
}

#[test]
fn newton_with_directional_derivatives_solves_an_algebraic_loop_plain_iteration_cannot() {
    // k = 0: each FMU is algebraic, y = x + d u, so its directional
    // derivative d is the exact dG/dz. The loop z1 = x2 + d2 z2,
    // z2 = x1 + d1 z1 with d1 d2 = -1.5 makes plain iteration diverge.
    let spec = |acc: &str| {
        let mut s = system("iterative", acc, "");
        for (c, (d, x)) in s.components.iter_mut().zip([(1.5, 0.2), (-1.0, 1.0)]) {
            use hotpress_coupler::system::ParamValue::Float;
            c.parameters.insert("k".into(), Float(0.0));
            c.parameters.insert("d".into(), Float(d));
            c.parameters.insert("x".into(), Float(x));
        }
        s
    };
    let r = run_system(&spec("newton")).unwrap();
    // z1 = 0.32, z2 = 0.68: a.y = 0.2 + 1.5 * 0.32, b.y = 1 - 0.68.
    let last = r.table.rows.last().unwrap();
    assert_relative_eq!(last[1], 0.68, epsilon = 1e-14);
    assert_relative_eq!(last[2], 0.32, epsilon = 1e-14);
    // One evaluation, one exact Newton update, one confirming evaluation.
    assert!(r.reports.iter().all(|s| s.iterations <= 2), "{:?}", r.reports);
    let f = run_system(&spec("none")).unwrap_err();
    assert!(f.to_string().contains("did not converge"), "{f}");
}
