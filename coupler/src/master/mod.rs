//! Master algorithms: drive a system of FMU instances over communication
//! steps, exchanging connection values between steps (Jacobi,
//! Gauss-Seidel) or iterating each step to a fixed point with rollback
//! through FMU states (iterative / strong coupling).

pub mod aitken;
pub mod gauss_seidel;
pub mod iqn_ils;
pub mod iterative;
pub mod jacobi;
pub mod newton;

use std::sync::Arc;

use crate::error::Error;
use crate::fmu::{Fmu, ImportOptions};
use crate::input_csv::isclose;
use crate::instance::Instance;
use crate::model_description::Causality;
use crate::output_csv::Table;
use crate::system::{resolve_connections, Algorithm, Connection, SystemSpec};

/// How one communication step went.
#[derive(Debug, Clone, PartialEq)]
pub struct StepReport {
    /// Time at the end of the step.
    pub time: f64,
    /// Evaluations of all components in this step (1 for Jacobi/GS).
    pub iterations: usize,
    /// Largest |output - guessed input| over connections at the end
    /// (0 for Jacobi/GS, which do not iterate).
    pub residual: f64,
    pub converged: bool,
}

/// A running system: instances and resolved connections.
pub struct Cosim {
    pub names: Vec<String>,
    pub instances: Vec<Instance>,
    pub connections: Vec<Connection>,
    /// Recorded columns: (component, variable index), named comp.var.
    pub recorded: Vec<(usize, usize)>,
}

#[derive(Debug, thiserror::Error)]
#[error("{error} (co-simulation stopped at t = {time}, {} samples kept)", partial.rows.len())]
pub struct CosimFailure {
    pub partial: Table,
    pub reports: Vec<StepReport>,
    pub time: f64,
    #[source]
    pub error: Error,
}

#[derive(Debug)]
pub struct CosimResult {
    pub table: Table,
    pub reports: Vec<StepReport>,
}

impl Cosim {
    /// Loads, instantiates, parameterises and initialises every component.
    pub fn new(spec: &SystemSpec) -> Result<Cosim, Error> {
        let options = ImportOptions {
            preload: spec.preload.clone(),
            ..Default::default()
        };
        let mut fmus: Vec<Arc<Fmu>> = Vec::new();
        for c in &spec.components {
            let fmu =
                Fmu::load(&c.fmu, &options).map_err(|e| Error::Usage(format!("component {:?} ({}): {e}", c.name, c.fmu.display())))?;
            fmus.push(fmu);
        }
        let connections = resolve_connections(spec, &fmus)?;
        let mut instances = Vec::new();
        for (c, fmu) in spec.components.iter().zip(&fmus) {
            let mut inst = Instance::new(fmu, &c.name, false)?;
            inst.setup_experiment(spec.start_time, Some(spec.stop_time), None)?;
            let mut params: Vec<_> = c.parameters.iter().collect();
            params.sort_by(|a, b| a.0.cmp(b.0)); // deterministic order
            for (name, value) in params {
                let v = fmu.variable(name)?;
                inst.set_from_str(v, &value.as_text())?;
            }
            inst.enter_initialization_mode()?;
            inst.exit_initialization_mode()?;
            instances.push(inst);
        }
        let mut recorded = Vec::new();
        if spec.outputs.is_empty() {
            for (ci, fmu) in fmus.iter().enumerate() {
                for (vi, v) in fmu.md.variables.iter().enumerate() {
                    if v.causality == Causality::Output && v.dimensions == 0 && v.var_type != crate::VarType::String {
                        recorded.push((ci, vi));
                    }
                }
            }
        } else {
            for port in &spec.outputs {
                let (c, v) = crate::system::split_port(port).map_err(|e| Error::Usage(e.to_string()))?;
                let ci = spec
                    .components
                    .iter()
                    .position(|x| x.name == c)
                    .ok_or_else(|| Error::Usage(format!("outputs: no component named {c:?}")))?;
                let vi = fmus[ci]
                    .md
                    .variables
                    .iter()
                    .position(|x| x.name == v)
                    .ok_or_else(|| Error::UnknownVariable(port.clone()))?;
                recorded.push((ci, vi));
            }
        }
        let mut cosim = Cosim {
            names: spec.components.iter().map(|c| c.name.clone()).collect(),
            instances,
            connections,
            recorded,
        };
        // Initial exchange, so the first step starts from consistent inputs.
        let z = cosim.read_connections()?;
        cosim.write_connections(&z, None)?;
        Ok(cosim)
    }

    pub fn column_names(&self) -> Vec<String> {
        self.recorded
            .iter()
            .map(|&(c, v)| format!("{}.{}", self.names[c], self.instances[c].fmu().md.variables[v].name))
            .collect()
    }

    /// Current value of every connection's source output.
    pub fn read_connections(&mut self) -> Result<Vec<f64>, Error> {
        let mut z = Vec::with_capacity(self.connections.len());
        for c in &self.connections {
            let inst = &mut self.instances[c.from_component];
            let fmu = inst.fmu().clone();
            z.push(inst.get_as_f64(&fmu.md.variables[c.from_variable])?);
        }
        Ok(z)
    }

    /// Sets connection targets from `z`; with `only`, just the inputs of
    /// that component.
    pub fn write_connections(&mut self, z: &[f64], only: Option<usize>) -> Result<(), Error> {
        for (c, &x) in self.connections.iter().zip(z) {
            if only.is_some_and(|o| o != c.to_component) {
                continue;
            }
            let inst = &mut self.instances[c.to_component];
            let fmu = inst.fmu().clone();
            inst.set_f64(&fmu.md.variables[c.to_variable], x)?;
        }
        Ok(())
    }

    fn sample(&mut self, time: f64, table: &mut Table) -> Result<(), Error> {
        let mut row = vec![time];
        for &(c, v) in &self.recorded {
            let inst = &mut self.instances[c];
            let fmu = inst.fmu().clone();
            row.push(inst.get_as_f64(&fmu.md.variables[v])?);
        }
        table.rows.push(row);
        Ok(())
    }
}

/// Runs the system from start to stop with its algorithm.
pub fn run(spec: &SystemSpec) -> Result<CosimResult, Box<CosimFailure>> {
    let fail = |partial, reports, time, error| {
        Box::new(CosimFailure {
            partial,
            reports,
            time,
            error,
        })
    };
    let mut cosim = match Cosim::new(spec) {
        Ok(c) => c,
        Err(e) => return Err(fail(Table::default(), vec![], spec.start_time, e)),
    };
    let mut table = Table::new(cosim.column_names());
    let mut reports = Vec::new();
    let mut time = spec.start_time;
    if let Err(e) = cosim.sample(time, &mut table) {
        return Err(fail(table, reports, time, e));
    }
    let mut n: u64 = 0;
    while !(time > spec.stop_time || isclose(time, spec.stop_time)) {
        // Grid start + n h, the last step shortened to land on stop_time.
        let mut next = spec.start_time + (n + 1) as f64 * spec.step;
        if next > spec.stop_time {
            next = spec.stop_time;
        }
        let h = next - time;
        let step = match spec.algorithm {
            Algorithm::Jacobi => jacobi::step(&mut cosim, time, h),
            Algorithm::GaussSeidel => gauss_seidel::step(&mut cosim, time, h),
            Algorithm::Iterative => iterative::step(&mut cosim, time, h, spec.acceleration, spec.tolerance, spec.max_iterations),
        };
        match step {
            Ok(r) => reports.push(r),
            Err(e) => return Err(fail(table, reports, time, e)),
        }
        time = next;
        n += 1;
        if let Err(e) = cosim.sample(time, &mut table) {
            return Err(fail(table, reports, time, e));
        }
    }
    for inst in &mut cosim.instances {
        if let Err(e) = inst.terminate() {
            return Err(fail(table, reports, time, e));
        }
    }
    Ok(CosimResult { table, reports })
}
