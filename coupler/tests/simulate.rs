//! `simulate` on the trivial C FMU: known answers, inputs, partial results.

mod common;

use approx::assert_relative_eq;
use hotpress_coupler::input_csv::InputTable;
use hotpress_coupler::{simulate, Error, Fmu, ImportOptions, SimOptions, Status};

#[test]
fn integrates_an_interpolated_input_on_the_fmpy_grid() {
    for version in [2u8, 3] {
        let fmu = Fmu::load(&common::trivial_fmu(version), &ImportOptions::default()).unwrap();
        // u(t) = 2 t on [0, 1]; the FMU's Euler step uses u at the step start.
        let input = InputTable::parse("time,u\n0,0\n1,2\n").unwrap();
        let o = SimOptions {
            start_time: 0.0,
            stop_time: 1.0,
            step: 0.1,
            start_values: vec![("k".into(), "3".into())],
            input: Some(input),
            logging_on: false,
        };
        let t = simulate(&fmu, &o).unwrap();
        assert_eq!(t.names, vec!["y", "n"], "Real before Integer, as fmpy orders them");
        assert_eq!(t.rows.len(), 11);
        assert_eq!(t.rows[10][0], 1.0);
        // y(1) = sum_i h * k * u(t_i) = 0.1*3*2*0.1*(0+1+...+9) = 2.7
        assert_relative_eq!(t.column("y").unwrap()[10], 2.7, epsilon = 1e-12);
        assert_eq!(t.column("n").unwrap()[10], 10.0);
    }
}

#[test]
fn keeps_partial_results_when_the_fmu_fails_mid_run() {
    let fmu = Fmu::load(&common::trivial_fmu(2), &ImportOptions::default()).unwrap();
    let o = SimOptions {
        start_time: 0.0,
        stop_time: 1.0,
        step: 0.1,
        start_values: vec![("fail_at".into(), "0.45".into()), ("u".into(), "1".into())],
        input: None,
        logging_on: false,
    };
    let f = simulate(&fmu, &o).unwrap_err();
    assert!(matches!(f.error, Error::Fmi { status: Status::Error, .. }));
    // Samples at t = 0, 0.1, ..., 0.4 then the step from 0.5 fails.
    assert_eq!(f.partial.rows.len(), 6);
    assert_relative_eq!(f.time, 0.5, epsilon = 1e-15);
    assert_relative_eq!(f.partial.column("y").unwrap()[5], 0.5, epsilon = 1e-12);
    assert!(f.to_string().contains("fail_at reached"), "{f}");
}

#[test]
fn rejects_bad_options_and_unknown_start_values() {
    let fmu = Fmu::load(&common::trivial_fmu(3), &ImportOptions::default()).unwrap();
    let mut o = SimOptions {
        stop_time: 1.0,
        step: 0.0,
        ..Default::default()
    };
    assert!(simulate(&fmu, &o).unwrap_err().to_string().contains("--step"));
    o.step = 0.5;
    o.start_values = vec![("nope".into(), "1".into())];
    assert!(matches!(simulate(&fmu, &o).unwrap_err().error, Error::UnknownVariable(_)));
    o.start_values = vec![("k".into(), "abc".into())];
    assert!(matches!(simulate(&fmu, &o).unwrap_err().error, Error::InvalidValue { .. }));
}

#[test]
fn an_fmi2_discard_with_terminated_ends_the_run_normally_as_in_fmpy() {
    let fmu = Fmu::load(&common::trivial_fmu(2), &ImportOptions::default()).unwrap();
    let o = SimOptions {
        start_time: 0.0,
        stop_time: 1.0,
        step: 0.1,
        start_values: vec![("stop_at".into(), "0.35".into()), ("u".into(), "1".into())],
        input: None,
        logging_on: false,
    };
    let t = simulate(&fmu, &o).unwrap();
    // Samples 0 ... 0.4, then the step from 0.4 ends the run at t = 0.4,
    // sampled once more (fmpy's forced sample).
    assert_eq!(t.rows.len(), 6);
    assert_relative_eq!(t.rows[5][0], 0.4, epsilon = 1e-12);
    assert_relative_eq!(t.column("y").unwrap()[5], 0.4, epsilon = 1e-12);
}

/// An FMU whose output turns NaN mid-run: the run stops there, naming the
/// output and the time, and keeps the samples before it. Here y = x + d u
/// with k = 1e308, d = -1e308, u = 1e308: y(0) = -inf (kept: infinities are
/// values), then x = inf after the first step and y = inf - inf = NaN.
#[test]
fn a_nan_output_stops_the_run_and_keeps_the_samples_before_it() {
    for version in [2u8, 3] {
        let fmu = Fmu::load(&common::trivial_fmu(version), &ImportOptions::default()).unwrap();
        let o = SimOptions {
            start_time: 0.0,
            stop_time: 1.0,
            step: 0.1,
            start_values: vec![
                ("k".into(), "1e308".into()),
                ("d".into(), "-1e308".into()),
                ("u".into(), "1e308".into()),
            ],
            input: None,
            logging_on: false,
        };
        let f = simulate(&fmu, &o).unwrap_err();
        match &f.error {
            Error::NanOutput { variable, time, .. } => {
                assert_eq!(variable, "y");
                assert_relative_eq!(*time, 0.1, epsilon = 1e-15);
            }
            other => panic!("FMI {version}: {other}"),
        }
        assert_eq!(f.partial.rows.len(), 1, "only the sample at t = 0");
        assert_eq!(f.partial.column("y").unwrap()[0], f64::NEG_INFINITY);
        let msg = f.to_string();
        assert!(msg.contains("\"y\" is NaN at t = 0.1") && msg.contains("1 samples kept"), "{msg}");
    }
}
