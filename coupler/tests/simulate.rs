//! `simulate` on the trivial C FMU: known answers, inputs, partial results.

mod common;

use approx::assert_relative_eq;
use hotpress_coupler::input_csv::InputTable;
use hotpress_coupler::{simulate, Error, Fmu, ImportOptions, SimOptions, Status};

/// 0 to 1 s in steps of 0.1 s with k = 3 and the input `input`, no logging, no watchdog.
fn ramp_options(input: InputTable) -> SimOptions {
    SimOptions {
        start_time: 0.0,
        stop_time: 1.0,
        step: 0.1,
        start_values: vec![("k".into(), "3".into())],
        input: Some(input),
        logging_on: false,
        step_timeout: None,
    }
}

#[test]
fn integrates_an_interpolated_input_on_the_fmpy_grid() {
    for version in [2u8, 3] {
        let fmu = Fmu::load(&common::trivial_fmu(version), &ImportOptions::default()).unwrap();
        // u(t) = 2 t on [0, 1]; the FMU's Euler step uses u at the step start.
        let input = InputTable::parse("time,u\n0,0\n1,2\n").unwrap();
        let o = ramp_options(input);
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
        step_timeout: None,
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
        step_timeout: None,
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
            step_timeout: None,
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

/// A doStep that does not return (the trivial FMU sleeps 60 s from
/// t >= stall_at): the watchdog stops the run after the timeout, naming the
/// call, the step and the time, and keeps the samples before it. 2 s is far
/// above the trivial FMU's calls (microseconds) even on a loaded machine,
/// and far below the stall, so the outcome cannot depend on timing.
fn stalls_at_step_5(version: u8) {
    let fmu = Fmu::load(&common::trivial_fmu(version), &ImportOptions::default()).unwrap();
    let o = SimOptions {
        start_time: 0.0,
        stop_time: 1.0,
        step: 0.1,
        start_values: vec![("stall_at".into(), "0.35".into()), ("u".into(), "1".into())],
        input: None,
        logging_on: false,
        step_timeout: Some(std::time::Duration::from_secs(2)),
    };
    let f = simulate(&fmu, &o).unwrap_err();
    let call = if version == 2 { "fmi2DoStep" } else { "fmi3DoStep" };
    match &f.error {
        Error::Stalled {
            call: c,
            model,
            step,
            time,
            timeout_s,
        } => {
            assert_eq!((*c, model.as_str(), *step, *timeout_s), (call, "trivial", 5, 2.0));
            // the fifth step starts at 4 * 0.1 = 0.4 exactly
            assert_eq!(*time, 0.4);
        }
        other => panic!("FMI {version}: {other}"),
    }
    // samples at t = 0, 0.1, ..., 0.4, taken before the stalled step
    assert_eq!(f.partial.rows.len(), 5);
    assert_eq!(f.time, 0.4);
    assert_relative_eq!(f.partial.column("y").unwrap()[4], 0.4, epsilon = 1e-12);
    let msg = f.to_string();
    assert!(
        msg.contains(&format!("{call} of FMU \"trivial\" did not return within 2 s (step 5, at t = 0.4)"))
            && msg.contains("cannot be interrupted in-process")
            && msg.contains("5 samples kept"),
        "{msg}"
    );
}

#[test]
fn a_stalled_fmi2_step_stops_the_run_after_the_timeout() {
    stalls_at_step_5(2);
}

#[test]
fn a_stalled_fmi3_step_stops_the_run_after_the_timeout() {
    stalls_at_step_5(3);
}

/// Under the watchdog (the calls on a worker thread) a run gives the same
/// table bit for bit as without it, and a failure the same error and rows.
#[test]
fn the_watchdog_changes_no_result() {
    for version in [2u8, 3] {
        let fmu = Fmu::load(&common::trivial_fmu(version), &ImportOptions::default()).unwrap();
        let input = InputTable::parse("time,u\n0,0\n1,2\n").unwrap();
        let mut o = ramp_options(input);
        let inline = simulate(&fmu, &o).unwrap();
        o.step_timeout = Some(std::time::Duration::from_secs(60));
        let watched = simulate(&fmu, &o).unwrap();
        assert_eq!(watched.names, inline.names);
        assert_eq!(watched.rows, inline.rows, "FMI {version}");

        o.start_values.push(("fail_at".into(), "0.45".into()));
        let failed = simulate(&fmu, &o).unwrap_err();
        o.step_timeout = None;
        let failed_inline = simulate(&fmu, &o).unwrap_err();
        assert_eq!(failed.to_string(), failed_inline.to_string());
        assert_eq!(failed.partial.rows, failed_inline.partial.rows);
        assert_eq!(failed.time, failed_inline.time);
        assert!(matches!(failed.error, Error::Fmi { status: Status::Error, .. }));
    }
}
