//! One FMU on a fixed communication step, like `fmpy.simulate_fmu` for a
//! co-simulation FMU: same call order, same time grid, same input
//! interpolation, same output columns, so the two agree to rounding.

use std::sync::Arc;
use std::time::Duration;

use crate::error::{Error, Status};
use crate::fmu::Fmu;
use crate::input_csv::{isclose, InputTable};
use crate::instance::Instance;
use crate::model_description::{Causality, FmiVersion, VarType, Variability, Variable};
use crate::output_csv::Table;
use crate::simulate_watchdog::{self, Probe};

#[derive(Debug, Clone, Default)]
pub struct SimOptions {
    pub start_time: f64,
    pub stop_time: f64,
    /// Communication step (fmpy's output_interval).
    pub step: f64,
    /// (variable name, value as text), applied before initialisation.
    pub start_values: Vec<(String, String)>,
    pub input: Option<InputTable>,
    /// Call fmiSetDebugLogging-style verbose logging at instantiation.
    pub logging_on: bool,
    /// The longest one FMI call may take. `Some`: the FMU's calls run on a
    /// worker thread and a call that outlasts this stops the run with
    /// `Error::Stalled` (see `simulate_watchdog`); `None`: no watchdog, the
    /// calls run on the caller's thread.
    pub step_timeout: Option<Duration>,
}

/// A run that failed part-way: the samples taken before the failure and
/// the error.
#[derive(Debug, thiserror::Error)]
#[error("{error} (simulation stopped at t = {time}, {} samples kept)", partial.rows.len())]
pub struct SimFailure {
    pub partial: Table,
    pub time: f64,
    #[source]
    pub error: Error,
}

/// The output variables fmpy records by default, in fmpy's column order:
/// grouped by type (FMI 2.0: Real, Integer, Boolean; FMI 3.0: Float32,
/// Float64, Int8 ... UInt64, Boolean), modelDescription order within a
/// type; String outputs and a variable named `time` are left out.
pub fn output_variables(fmu: &Fmu) -> Result<Vec<&Variable>, Error> {
    let order: &[VarType] = match fmu.md.fmi_version {
        FmiVersion::V2 => &[VarType::Real, VarType::Integer, VarType::Boolean],
        FmiVersion::V3 => &[
            VarType::Float32,
            VarType::Float64,
            VarType::Int8,
            VarType::UInt8,
            VarType::Int16,
            VarType::UInt16,
            VarType::Int32,
            VarType::UInt32,
            VarType::Int64,
            VarType::UInt64,
            VarType::Boolean,
        ],
    };
    let group = |v: &Variable| {
        let t = match (v.var_type, fmu.md.fmi_version) {
            (VarType::Enumeration, FmiVersion::V2) => VarType::Integer,
            (VarType::Enumeration, FmiVersion::V3) => VarType::Int64,
            (t, _) => t,
        };
        order.iter().position(|&o| o == t)
    };
    let mut outs: Vec<(usize, usize, &Variable)> = Vec::new();
    for (i, v) in fmu.md.variables.iter().enumerate() {
        if v.causality != Causality::Output || v.name == "time" {
            continue;
        }
        if v.dimensions > 0 {
            return Err(Error::Usage(format!(
                "output {:?} is an array; array outputs are not supported",
                v.name
            )));
        }
        if let Some(g) = group(v) {
            outs.push((g, i, v));
        }
    }
    outs.sort_by_key(|&(g, i, _)| (g, i));
    Ok(outs.into_iter().map(|(_, _, v)| v).collect())
}

/// The inputs fed from the table: (variable, column, discrete?). As in
/// fmpy: inputs and tunable parameters whose name is a column; float
/// variables that are not discrete/tunable are interpolated.
fn input_bindings<'a>(fmu: &'a Fmu, table: &InputTable, warn_missing: bool) -> Vec<(&'a Variable, usize, bool)> {
    let mut out = Vec::new();
    for v in &fmu.md.variables {
        if v.causality != Causality::Input && v.variability != Variability::Tunable {
            continue;
        }
        let Some(j) = table.column(&v.name) else {
            if warn_missing && v.causality == Causality::Input {
                log::warn!("missing input for variable {:?}", v.name);
            }
            continue;
        };
        let discrete = !v.var_type.is_float() || matches!(v.variability, Variability::Discrete | Variability::Tunable);
        out.push((v, j, discrete));
    }
    out
}

fn apply_inputs(
    inst: &mut Instance,
    table: &InputTable,
    bindings: &[(&Variable, usize, bool)],
    time: f64,
    after_event: bool,
) -> Result<(), Error> {
    for &(v, j, discrete) in bindings {
        inst.set_f64(v, table.value(j, time, discrete, after_event))?;
    }
    Ok(())
}

/// Records the outputs at `time`. A NaN output is garbage, not a result:
/// the run stops there with the variable and time, and the row is not kept
/// (the rows before it are). Infinities are kept: an output may be one
/// legitimately (a perfect conductance), and they compare and print.
fn sample(inst: &mut Instance, outs: &[&Variable], time: f64, probe: &mut Probe) -> Result<(), Error> {
    let mut row = Vec::with_capacity(outs.len() + 1);
    row.push(time);
    for v in outs {
        let x = inst.get_as_f64(v)?;
        if x.is_nan() {
            return Err(Error::NanOutput {
                variable: v.name.clone(),
                time,
                instance: inst.name().to_string(),
                log: inst.log(),
            });
        }
        row.push(x);
    }
    probe.row(row);
    Ok(())
}

fn validate(o: &SimOptions) -> Result<(), Error> {
    if !(o.step.is_finite() && o.step > 0.0) {
        return Err(Error::Usage(format!("--step must be a positive number, got {}", o.step)));
    }
    if !(o.stop_time.is_finite() && o.stop_time >= o.start_time) {
        return Err(Error::Usage(format!(
            "--stop-time must be a number >= the start time {}, got {}",
            o.start_time, o.stop_time
        )));
    }
    Ok(())
}

/// Runs `fmu` from start to stop. On failure the samples already taken are
/// returned with the error. With `o.step_timeout` the FMU's calls run on a
/// worker thread under a watchdog (`simulate_watchdog`).
pub fn simulate(fmu: &Arc<Fmu>, o: &SimOptions) -> Result<Table, Box<SimFailure>> {
    let fail = |partial: Table, time: f64, error: Error| Box::new(SimFailure { partial, time, error });
    if let Err(e) = validate(o) {
        return Err(fail(Table::default(), o.start_time, e));
    }
    let names = match output_variables(fmu) {
        Ok(v) => v.iter().map(|v| v.name.clone()).collect(),
        Err(e) => return Err(fail(Table::default(), o.start_time, e)),
    };
    let table = Table::new(names);
    let (table, time, result) = match o.step_timeout {
        Some(timeout) => simulate_watchdog::run_watched(fmu, o, table, timeout),
        None => {
            let mut probe = Probe::inline(table, o.start_time);
            let result = run_probed(fmu, o, &mut probe);
            let (table, time) = probe.into_parts();
            (table, time, result)
        }
    };
    match result {
        Ok(()) => Ok(table),
        Err(e) => Err(fail(table, time, e)),
    }
}

/// The run itself, reporting each FMI call and each sample to `probe`.
pub(crate) fn run_probed(fmu: &Arc<Fmu>, o: &SimOptions, probe: &mut Probe) -> Result<(), Error> {
    let outs = output_variables(fmu)?;
    let calls = Calls::of(fmu.md.fmi_version);
    let mut time = o.start_time;
    probe.call(calls.instantiate, 0, time);
    let mut inst = Instance::new(fmu, fmu.model_identifier(), o.logging_on)?;
    let result = run(fmu, o, &outs, &calls, &mut inst, probe, &mut time);
    probe.time = time;
    // Freeing (and, after a failure, terminating first: `Instance`'s Drop)
    // is watched too.
    probe.call(calls.free_instance, probe.step(), time);
    drop(inst);
    result
}

fn run(
    fmu: &Arc<Fmu>,
    o: &SimOptions,
    outs: &[&Variable],
    calls: &Calls,
    inst: &mut Instance,
    probe: &mut Probe,
    time: &mut f64,
) -> Result<(), Error> {
    let empty = InputTable {
        names: vec![],
        time: vec![0.0],
        columns: vec![],
    };
    let input = o.input.as_ref().unwrap_or(&empty);
    // without an input table the inputs keep their start values: nothing is missing
    let bindings = input_bindings(fmu, input, o.input.is_some());
    let discrete_cols: Vec<usize> = bindings.iter().filter(|b| b.2).map(|b| b.1).collect();
    let events = if o.input.is_some() {
        input.events(&discrete_cols)
    } else {
        vec![f64::INFINITY]
    };

    probe.call(calls.setup_experiment, 0, *time);
    inst.setup_experiment(o.start_time, Some(o.stop_time), None)?;
    probe.call(calls.set_start_values, 0, *time);
    for (name, value) in &o.start_values {
        let v = fmu.variable(name)?;
        inst.set_from_str(v, value)?;
    }
    probe.call(calls.enter_initialization, 0, *time);
    inst.enter_initialization_mode()?;
    probe.call(calls.set_inputs, 0, *time);
    apply_inputs(inst, input, &bindings, *time, false)?;
    probe.call(calls.exit_initialization, 0, *time);
    inst.exit_initialization_mode()?;
    probe.call(calls.get_outputs, 0, *time);
    sample(inst, outs, *time, probe)?;

    let variable_step = fmu.capabilities().can_handle_variable_communication_step_size;
    let mut n_steps: u64 = 0;
    loop {
        if *time > o.stop_time || isclose(*time, o.stop_time) {
            break;
        }
        // The regular grid is start + n*step, not an accumulated sum, so no
        // drift over long runs (and the same points as fmpy).
        let next_regular = o.start_time + (n_steps + 1) as f64 * o.step;
        let mut next = next_regular;
        let next_event = InputTable::next_event(&events, *time);
        if variable_step && next > next_event && !isclose(next, next_event) {
            next = next_event;
        }
        if next > o.stop_time && !isclose(next, o.stop_time) {
            if variable_step {
                next = o.stop_time;
            } else {
                break;
            }
        }
        // the step being taken is number n_steps + 1 (the first is 1)
        let step = n_steps + 1;
        probe.call(calls.set_inputs, step, *time);
        apply_inputs(inst, input, &bindings, *time, true)?;
        probe.call(calls.do_step, step, *time);
        let outcome = match inst.do_step(*time, next - *time) {
            Ok(o) => o,
            // As fmpy: an FMI 2.0 Discard with fmi2Terminated set ends the
            // run normally at the FMU's last successful time.
            Err(Error::Fmi {
                status: Status::Discard, ..
            }) if inst.fmi2_terminated_at().is_some() => {
                *time = inst.fmi2_terminated_at().unwrap_or(*time);
                probe.call(calls.get_outputs, step, *time);
                sample(inst, outs, *time, probe)?;
                log::info!("the FMU terminated the simulation at t = {}", *time);
                break;
            }
            Err(e) => return Err(e),
        };
        *time = match outcome.last_successful_time {
            Some(t) if outcome.early_return && t < next => t,
            _ => next,
        };
        probe.call(calls.get_outputs, step, *time);
        sample(inst, outs, *time, probe)?;
        if outcome.terminate_requested {
            log::info!("the FMU requested to terminate at t = {}", *time);
            break;
        }
        if isclose(*time, next_regular) {
            n_steps += 1;
        }
    }
    probe.call(calls.terminate, n_steps, *time);
    inst.terminate()?;
    Ok(())
}

/// The FMI functions behind each stage of the run, as the watchdog names
/// them (the setters and getters depend on the variables' types).
struct Calls {
    instantiate: &'static str,
    setup_experiment: &'static str,
    set_start_values: &'static str,
    enter_initialization: &'static str,
    set_inputs: &'static str,
    exit_initialization: &'static str,
    get_outputs: &'static str,
    do_step: &'static str,
    terminate: &'static str,
    free_instance: &'static str,
}

impl Calls {
    fn of(version: FmiVersion) -> Calls {
        match version {
            FmiVersion::V2 => Calls {
                instantiate: "fmi2Instantiate",
                setup_experiment: "fmi2SetupExperiment",
                set_start_values: "fmi2Set* (start values)",
                enter_initialization: "fmi2EnterInitializationMode",
                set_inputs: "fmi2Set* (inputs)",
                exit_initialization: "fmi2ExitInitializationMode",
                get_outputs: "fmi2Get* (outputs)",
                do_step: "fmi2DoStep",
                terminate: "fmi2Terminate",
                free_instance: "fmi2FreeInstance",
            },
            FmiVersion::V3 => Calls {
                instantiate: "fmi3InstantiateCoSimulation",
                // FMI 3.0 passes the experiment on entering initialisation
                setup_experiment: "fmi3EnterInitializationMode",
                set_start_values: "fmi3Set* (start values)",
                enter_initialization: "fmi3EnterInitializationMode",
                set_inputs: "fmi3Set* (inputs)",
                exit_initialization: "fmi3ExitInitializationMode",
                get_outputs: "fmi3Get* (outputs)",
                do_step: "fmi3DoStep",
                terminate: "fmi3Terminate",
                free_instance: "fmi3FreeInstance",
            },
        }
    }
}
