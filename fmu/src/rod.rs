//! The rod FMU `hotpress_rod`: the adapter between a variable table and
//! `hotpress::continuum::Rod`, the 1D thermoelastic continuum that stands
//! for a chain of `n_particles` spheres of `radius` (L0 = 2 N R, A = (2 R)^2).
//! Its inputs and outputs carry the chain FMU's names and value references,
//! so either can sit in the same place of a system. By default both ends
//! take a displacement and a temperature (the chain's load); per end, the
//! tunable switches `*.force_given` and `*.heat_flow_given` make it take
//! `*.applied_force` / `*.applied_heat_flow` instead (Neumann ends: what a
//! Dirichlet-Neumann coupling asks of the rod), and `*.end_displacement` /
//! `*.end_temperature` report where the end then is (equal to the inputs
//! at a held end).
//!
//! States: in memory a `Rod` clone (exact). Serialised: the boundary
//! conditions the rod was last solved at; deserialising re-solves the rod there from its
//! reference state to rebuild the warm start, so a restored rod continues to
//! within the rod's Newton tolerance (1e-12), not bit for bit (the library
//! keeps the warm start private).
//! Directional derivatives: central differences of full rod solves (cheap).

use crate::logging::Logger;
use crate::model::{Model, ModelError, ModelInfo, Snapshot};
use crate::state_bytes::{Reader, Writer};
use crate::variables::{Causality as C, Start as S, Value, Values, VarType as T, Variability as V, Variable};
use hotpress::chain::ChainSpec;
use hotpress::continuum::{EndCondition, Mechanical, Rod, RodBoundary, RodSolution, RodSpec, Thermal};
use hotpress::effective::{AlphaForm, ExpansionModel};
use hotpress::material::{Material, PRESETS};

pub use crate::chain::{
    INPUTS, VR_CONVERGED, VR_LEFT_DISPLACEMENT, VR_LEFT_FORCE, VR_LEFT_HEAT_FLOW, VR_LEFT_TEMPERATURE, VR_MATERIAL, VR_N,
    VR_NEWTON_ITERATIONS, VR_RADIUS, VR_RIGHT_DISPLACEMENT, VR_RIGHT_FORCE, VR_RIGHT_HEAT_FLOW, VR_RIGHT_TEMPERATURE, VR_STRESS, VR_TIME,
    VR_T_REF,
};
pub const VR_CELLS: u32 = 4;
pub const VR_MODEL: u32 = 17;
pub const VR_ALPHA: u32 = 18;
pub const VR_CONTACT: u32 = 19;
/// Probes at nodes round(f M), f = 0, 1/4, 1/2, 3/4, 1: temperature and displacement.
pub const VR_PROBES: u32 = 20;
pub const PROBE_FRACTIONS: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];
/// Per end (left, right): the switches, the Neumann inputs, the end's state.
pub const VR_FORCE_GIVEN: [u32; 2] = [50, 51];
pub const VR_HEAT_FLOW_GIVEN: [u32; 2] = [52, 53];
pub const VR_APPLIED_FORCE: [u32; 2] = [54, 55];
pub const VR_APPLIED_HEAT_FLOW: [u32; 2] = [56, 57];
pub const VR_END_DISPLACEMENT: [u32; 2] = [58, 59];
pub const VR_END_TEMPERATURE: [u32; 2] = [60, 61];

/// Every input: the chain's four (displacements, temperatures), then the
/// applied forces and heat flows.
pub const ROD_INPUTS: [u32; 8] = [
    INPUTS[0],
    INPUTS[1],
    INPUTS[2],
    INPUTS[3],
    VR_APPLIED_FORCE[0],
    VR_APPLIED_FORCE[1],
    VR_APPLIED_HEAT_FLOW[0],
    VR_APPLIED_HEAT_FLOW[1],
];

const MODELS: &str = "conventional, improved, improved-full, first-order, fitted";

const fn output(name: &'static str, vr: u32, unit: &'static str, d: &'static str) -> Variable {
    Variable::new(name, vr, T::Real, C::Output, V::Continuous)
        .unit(unit)
        .describe(d)
        .depends(&ROD_INPUTS)
}

const fn switch(name: &'static str, vr: u32, d: &'static str) -> Variable {
    Variable::new(name, vr, T::Boolean, C::Parameter, V::Tunable)
        .start(S::Bool(false))
        .describe(d)
}

const fn applied(name: &'static str, vr: u32, unit: &'static str, d: &'static str) -> Variable {
    Variable::new(name, vr, T::Real, C::Input, V::Continuous)
        .start(S::Real(0.0))
        .unit(unit)
        .range(Some(-1.0e12), Some(1.0e12))
        .describe(d)
}

pub static VARIABLES: [Variable; 41] = [
    Variable::new("time", VR_TIME, T::Real, C::Independent, V::Continuous)
        .unit("s")
        .describe("Simulation time")
        .only(crate::variables::Versions::Fmi3Only),
    Variable::new("n_particles", VR_N, T::Count, C::Parameter, V::Fixed)
        .start(S::Int(10))
        .range(Some(1.0), Some(1.0e8))
        .describe("Number of spheres the rod stands for: L0 = 2 N R_ref"),
    Variable::new("material", VR_MATERIAL, T::String, C::Parameter, V::Fixed)
        .start(S::Str("ss304"))
        .describe("Particle material preset: ss304, aluminium or teflon (table 3.1)"),
    Variable::new("radius", VR_RADIUS, T::Real, C::Parameter, V::Fixed)
        .start(S::Real(crate::chain::DEFAULT_RADIUS_M))
        .unit("m")
        .range(Some(1.0e-9), Some(10.0))
        .describe("Reference particle radius R_ref: cross-section (2 R_ref)^2"),
    Variable::new("cells", VR_CELLS, T::Integer, C::Parameter, V::Fixed)
        .start(S::Int(50))
        .range(Some(1.0), Some(1.0e7))
        .describe("Number of cells of the numerical rod"),
    Variable::new("T_ref", VR_T_REF, T::Real, C::Parameter, V::Fixed)
        .start(S::Real(293.0))
        .unit("K")
        .range(Some(1.0e-3), Some(1.0e4))
        .describe("Reference temperature"),
    Variable::new("left.displacement", VR_LEFT_DISPLACEMENT, T::Real, C::Input, V::Continuous)
        .start(S::Real(0.0))
        .unit("m")
        .range(Some(-1.0e3), Some(1.0e3))
        .describe("Motion of the left end into the rod"),
    Variable::new("right.displacement", VR_RIGHT_DISPLACEMENT, T::Real, C::Input, V::Continuous)
        .start(S::Real(0.0))
        .unit("m")
        .range(Some(-1.0e3), Some(1.0e3))
        .describe("Motion of the right end into the rod"),
    Variable::new("left.temperature", VR_LEFT_TEMPERATURE, T::Real, C::Input, V::Continuous)
        .start(S::Real(293.0))
        .unit("K")
        .range(Some(1.0e-3), Some(1.0e5))
        .describe("Temperature of the left end"),
    Variable::new("right.temperature", VR_RIGHT_TEMPERATURE, T::Real, C::Input, V::Continuous)
        .start(S::Real(293.0))
        .unit("K")
        .range(Some(1.0e-3), Some(1.0e5))
        .describe("Temperature of the right end"),
    output("left.force", VR_LEFT_FORCE, "N", "Force on the left end, compressive positive"),
    output("right.force", VR_RIGHT_FORCE, "N", "Force on the right end, compressive positive"),
    output("left.heat_flow", VR_LEFT_HEAT_FLOW, "W", "Heat flow from the rod out through the left end"),
    output("right.heat_flow", VR_RIGHT_HEAT_FLOW, "W", "Heat flow from the rod out through the right end"),
    output("stress", VR_STRESS, "Pa", "Compressive stress, uniform along the rod"),
    Variable::new("converged", VR_CONVERGED, T::Boolean, C::Output, V::Discrete)
        .describe("The last step converged")
        .depends(&ROD_INPUTS),
    Variable::new("newton_iterations", VR_NEWTON_ITERATIONS, T::Integer, C::Output, V::Discrete)
        .describe("Newton iterations of the last step")
        .depends(&ROD_INPUTS),
    Variable::new("model", VR_MODEL, T::String, C::Parameter, V::Fixed)
        .start(S::Str("improved"))
        .describe("Thermal expansion of the continuum: conventional, improved (alpha~ 5.26), improved-full (5.25), first-order (3/5 alpha), fitted"),
    Variable::new("alpha", VR_ALPHA, T::Real, C::Parameter, V::Fixed)
        .start(S::Real(0.0))
        .unit("1/K")
        .range(Some(-1.0e-2), Some(1.0e-2))
        .describe("Expansion coefficient for model = fitted"),
    Variable::new("contact", VR_CONTACT, T::Boolean, C::Output, V::Discrete)
        .describe("False when the rod would be in tension (the bed lost contact)")
        .depends(&ROD_INPUTS),
    output("probe_0.temperature", VR_PROBES, "K", "Temperature at the left end"),
    output("probe_0.displacement", VR_PROBES + 1, "m", "Displacement at the left end (along x)"),
    output("probe_25.temperature", VR_PROBES + 2, "K", "Temperature at a quarter of the rod"),
    output("probe_25.displacement", VR_PROBES + 3, "m", "Displacement at a quarter of the rod"),
    output("probe_50.temperature", VR_PROBES + 4, "K", "Temperature at the middle"),
    output("probe_50.displacement", VR_PROBES + 5, "m", "Displacement at the middle"),
    output("probe_75.temperature", VR_PROBES + 6, "K", "Temperature at three quarters of the rod"),
    output("probe_75.displacement", VR_PROBES + 7, "m", "Displacement at three quarters of the rod"),
    output("probe_100.temperature", VR_PROBES + 8, "K", "Temperature at the right end"),
    switch("left.force_given", VR_FORCE_GIVEN[0], "The left end takes left.applied_force instead of left.displacement"),
    switch("right.force_given", VR_FORCE_GIVEN[1], "The right end takes right.applied_force instead of right.displacement"),
    switch("left.heat_flow_given", VR_HEAT_FLOW_GIVEN[0], "The left end takes left.applied_heat_flow instead of left.temperature"),
    switch("right.heat_flow_given", VR_HEAT_FLOW_GIVEN[1], "The right end takes right.applied_heat_flow instead of right.temperature"),
    applied("left.applied_force", VR_APPLIED_FORCE[0], "N", "Force on the left end, compressive positive (with left.force_given)"),
    applied("right.applied_force", VR_APPLIED_FORCE[1], "N", "Force on the right end, compressive positive (with right.force_given)"),
    applied("left.applied_heat_flow", VR_APPLIED_HEAT_FLOW[0], "W", "Heat flow out of the rod through the left end (with left.heat_flow_given)"),
    applied("right.applied_heat_flow", VR_APPLIED_HEAT_FLOW[1], "W", "Heat flow out of the rod through the right end (with right.heat_flow_given)"),
    output("left.end_displacement", VR_END_DISPLACEMENT[0], "m", "Motion of the left end into the rod, as solved"),
    output("right.end_displacement", VR_END_DISPLACEMENT[1], "m", "Motion of the right end into the rod, as solved"),
    output("left.end_temperature", VR_END_TEMPERATURE[0], "K", "Temperature of the left end, as solved"),
    output("right.end_temperature", VR_END_TEMPERATURE[1], "K", "Temperature of the right end, as solved"),
];

pub const INFO: ModelInfo = ModelInfo {
    name: "hotpress_rod",
    description: "1D thermoelastic continuum rod standing for a chain of spheres (effective properties of chapters 4-5)",
    variables: &VARIABLES,
    create: |_| Box::new(RodModel::default()),
    default_experiment: (0.0, 1.0, 0.01),
    context: None,
};

#[derive(Default)]
pub struct RodModel {
    rod: Option<(Rod, RodBoundary)>,
}

fn expansion(values: &Values) -> Result<ExpansionModel, String> {
    match values.string(VR_MODEL) {
        "conventional" => Ok(ExpansionModel::Conventional),
        "improved" => Ok(ExpansionModel::Improved(AlphaForm::Approx)),
        "improved-full" => Ok(ExpansionModel::Improved(AlphaForm::Full)),
        "first-order" => Ok(ExpansionModel::Improved(AlphaForm::FirstOrder)),
        "fitted" => Ok(ExpansionModel::Fitted(values.real(VR_ALPHA))),
        m => Err(format!("invalid model '{m}' (allowed: {MODELS})")),
    }
}

fn spec(values: &Values) -> Result<RodSpec, String> {
    let material = Material::preset(values.string(VR_MATERIAL)).map_err(|e| e.to_string())?;
    let n = values.int(VR_N).max(1) as usize;
    let mut chain = ChainSpec::new(material, n, values.real(VR_RADIUS));
    chain.t_ref_k = values.real(VR_T_REF);
    let s = RodSpec::for_chain(&chain, values.int(VR_CELLS).max(1) as usize, expansion(values)?);
    s.validate().map_err(|e| e.to_string())?;
    Ok(s)
}

/// The boundary conditions the variables ask for: per end (0 left, 1
/// right) a displacement or a force, a temperature or a heat flow.
fn boundary(values: &Values) -> RodBoundary {
    let end = |e: usize, d: u32, t: u32| EndCondition {
        mechanical: if values.bool(VR_FORCE_GIVEN[e]) {
            Mechanical::Force(values.real(VR_APPLIED_FORCE[e]))
        } else {
            Mechanical::Displacement(values.real(d))
        },
        thermal: if values.bool(VR_HEAT_FLOW_GIVEN[e]) {
            Thermal::HeatFlow(values.real(VR_APPLIED_HEAT_FLOW[e]))
        } else {
            Thermal::Temperature(values.real(t))
        },
    };
    RodBoundary {
        left: end(0, VR_LEFT_DISPLACEMENT, VR_LEFT_TEMPERATURE),
        right: end(1, VR_RIGHT_DISPLACEMENT, VR_RIGHT_TEMPERATURE),
    }
}

const REAL_OUTPUTS: usize = 18;

fn real_outputs(sol: &RodSolution) -> [(u32, f64); REAL_OUTPUTS] {
    let m = sol.nodes.len() - 1;
    let mut out = [(0u32, 0.0f64); REAL_OUTPUTS];
    out[..5].copy_from_slice(&[
        (VR_LEFT_FORCE, sol.left.force_n),
        (VR_RIGHT_FORCE, sol.right.force_n),
        (VR_LEFT_HEAT_FLOW, sol.left.heat_flow_w),
        (VR_RIGHT_HEAT_FLOW, sol.right.heat_flow_w),
        (VR_STRESS, sol.stress_pa),
    ]);
    for (k, f) in PROBE_FRACTIONS.iter().enumerate() {
        let node = &sol.nodes[(f * m as f64).round() as usize];
        out[5 + 2 * k] = (VR_PROBES + 2 * k as u32, node.temperature_k);
        if k < 4 {
            out[6 + 2 * k] = (VR_PROBES + 2 * k as u32 + 1, node.displacement_m);
        }
    }
    for (e, end) in [sol.left, sol.right].iter().enumerate() {
        out[14 + e] = (VR_END_DISPLACEMENT[e], end.displacement_m);
        out[16 + e] = (VR_END_TEMPERATURE[e], end.temperature_k);
    }
    out
}

fn write_outputs(sol: &RodSolution, values: &mut Values, log: &Logger) {
    for (vr, x) in real_outputs(sol) {
        values.put(vr, Value::Real(x));
    }
    values.put(VR_CONVERGED, Value::Bool(sol.converged));
    values.put(VR_CONTACT, Value::Bool(sol.contact));
    values.put(VR_NEWTON_ITERATIONS, Value::Int(sol.newton_iterations as i64));
    if log.enabled("logValidity") {
        for w in &sol.warnings {
            log.validity(&format!("{}: {}", w.kind, w.message));
        }
    }
}

fn solve(rod: &mut Rod, bc: &RodBoundary, log: &Logger, at: f64) -> Result<RodSolution, ModelError> {
    let mut trial = rod.clone();
    match trial.solve(bc) {
        Ok(sol) => {
            log.solver(&format!(
                "t = {at}: rod ({}) converged in {} Newton iterations",
                sol.model, sol.newton_iterations
            ));
            *rod = trial;
            Ok(sol)
        }
        Err(e) => Err(ModelError::Discard(format!("no rod equilibrium at t = {at}: {e}"))),
    }
}

impl Model for RodModel {
    fn check(&self, vr: u32, values: &Values) -> Result<(), String> {
        match vr {
            VR_MATERIAL => Material::preset(values.string(VR_MATERIAL)).map(|_| ()).map_err(|_| {
                format!(
                    "invalid material '{}' (allowed: {})",
                    values.string(VR_MATERIAL),
                    PRESETS.join(", ")
                )
            }),
            VR_MODEL => expansion(values).map(|_| ()),
            _ => Ok(()),
        }
    }

    fn initialize(&mut self, values: &mut Values, log: &Logger) -> Result<(), ModelError> {
        let spec = spec(values).map_err(ModelError::Error)?;
        let mut rod = Rod::new(spec).map_err(|e| ModelError::Error(e.to_string()))?;
        let bc = boundary(values);
        bc.validate().map_err(|e| ModelError::Error(e.to_string()))?;
        let sol = solve(&mut rod, &bc, log, 0.0).map_err(|e| ModelError::Error(format!("initial equilibrium: {e}")))?;
        write_outputs(&sol, values, log);
        self.rod = Some((rod, bc));
        Ok(())
    }

    fn do_step(&mut self, values: &mut Values, t: f64, h: f64, log: &Logger) -> Result<(), ModelError> {
        let bc = boundary(values);
        bc.validate().map_err(|e| ModelError::Error(e.to_string()))?;
        let (rod, last) = self
            .rod
            .as_mut()
            .ok_or_else(|| ModelError::Error("the rod is not initialised yet".into()))?;
        let sol = solve(rod, &bc, log, t + h)?;
        *last = bc;
        write_outputs(&sol, values, log);
        Ok(())
    }

    fn snapshot(&self) -> Snapshot {
        Box::new(self.rod.clone())
    }

    fn restore(&mut self, s: &Snapshot) -> Result<(), ModelError> {
        match s.downcast_ref::<Option<(Rod, RodBoundary)>>() {
            Some(r) => {
                self.rod = r.clone();
                Ok(())
            }
            None => Err(ModelError::Error("the FMU state is not a rod state".into())),
        }
    }

    fn write_snapshot(&self, s: &Snapshot, w: &mut Writer) {
        let Some(Some((_, bc))) = s.downcast_ref::<Option<(Rod, RodBoundary)>>() else {
            w.bool(false);
            return;
        };
        w.bool(true);
        for e in [bc.left, bc.right] {
            let (force, d) = match e.mechanical {
                Mechanical::Displacement(d) => (false, d),
                Mechanical::Force(f) => (true, f),
            };
            let (flow, t) = match e.thermal {
                Thermal::Temperature(t) => (false, t),
                Thermal::HeatFlow(q) => (true, q),
            };
            w.bool(force);
            w.f64(d);
            w.bool(flow);
            w.f64(t);
        }
    }

    fn read_snapshot(&self, r: &mut Reader, values: &Values) -> Result<Snapshot, String> {
        if !r.bool()? {
            return Ok(Box::new(None::<(Rod, RodBoundary)>));
        }
        let mut end = || -> Result<EndCondition, String> {
            let mechanical = if r.bool()? {
                Mechanical::Force(r.f64()?)
            } else {
                Mechanical::Displacement(r.f64()?)
            };
            let thermal = if r.bool()? {
                Thermal::HeatFlow(r.f64()?)
            } else {
                Thermal::Temperature(r.f64()?)
            };
            Ok(EndCondition { mechanical, thermal })
        };
        let bc = RodBoundary {
            left: end()?,
            right: end()?,
        };
        let mut rod = Rod::new(spec(values)?).map_err(|e| e.to_string())?;
        rod.solve(&bc).map_err(|e| format!("re-solving the rod of the FMU state: {e}"))?;
        Ok(Box::new(Some((rod, bc))))
    }

    fn directional_derivative(
        &mut self,
        values: &Values,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        let (rod, bc0) = self
            .rod
            .as_ref()
            .ok_or_else(|| ModelError::Error("the rod is not initialised yet".into()))?;
        let _ = values;
        let mut acc = real_outputs(&rod.clone().solve(bc0).map_err(|e| ModelError::Error(e.to_string()))?).map(|(v, _)| (v, 0.0));
        let l0 = rod.spec().length_m;
        for (k, s) in knowns.iter().zip(seed) {
            if *s == 0.0 {
                continue;
            }
            let j = ROD_INPUTS
                .iter()
                .position(|i| i == k)
                .ok_or_else(|| ModelError::Error(format!("value reference {k} is not an input")))?;
            // an input the end's switch does not read has no effect: a zero column
            let (end, force_or_heat) = (j % 2, j >= 4);
            let ec = if end == 0 { &bc0.left } else { &bc0.right };
            let active = match (j / 2) % 2 {
                0 => matches!(ec.mechanical, Mechanical::Displacement(_)) != force_or_heat,
                _ => matches!(ec.thermal, Thermal::Temperature(_)) != force_or_heat,
            };
            if !active {
                continue;
            }
            let h = match j {
                0 | 1 => 1e-6 * l0,
                2 | 3 => 1e-4 * values.real(VR_LEFT_TEMPERATURE).max(values.real(VR_RIGHT_TEMPERATURE)),
                // a relative step on the given force or heat flow (at zero
                // the rod is unloaded there and has no stiffness to difference)
                _ => 1e-6 * values.real(*k).abs().max(f64::MIN_POSITIVE.sqrt()),
            };
            let at = |x: f64| -> Result<[(u32, f64); REAL_OUTPUTS], ModelError> {
                let mut bc = *bc0;
                let e = if end == 0 { &mut bc.left } else { &mut bc.right };
                match (&mut e.mechanical, &mut e.thermal, j) {
                    (Mechanical::Displacement(d), _, 0 | 1) | (Mechanical::Force(d), _, 4 | 5) => *d += x,
                    (_, Thermal::Temperature(t), 2 | 3) | (_, Thermal::HeatFlow(t), 6 | 7) => *t += x,
                    _ => unreachable!("inactive inputs are skipped above"),
                }
                Ok(real_outputs(
                    &rod.clone()
                        .solve(&bc)
                        .map_err(|e| ModelError::Error(format!("directional derivative: {e}")))?,
                ))
            };
            let (p, m) = (at(h)?, at(-h)?);
            for (o, (a, b)) in acc.iter_mut().zip(p.iter().zip(&m)) {
                o.1 += s * (a.1 - b.1) / (2.0 * h);
            }
        }
        for (o, u) in out.iter_mut().zip(unknowns) {
            *o = acc
                .iter()
                .find(|(v, _)| v == u)
                .map(|x| x.1)
                .ok_or_else(|| ModelError::Error(format!("value reference {u} is not a real output")))?;
        }
        Ok(())
    }

    fn array_len(&self, var: &Variable, values: &Values) -> usize {
        var.dimension.map_or(1, |d| values.int(d).max(0) as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rod_outputs_are_the_library_solution() {
        let mut v = Values::new(&VARIABLES);
        v.put(VR_RIGHT_DISPLACEMENT, Value::Real(0.01 * 20.0 * crate::chain::DEFAULT_RADIUS_M));
        v.put(VR_RIGHT_TEMPERATURE, Value::Real(400.0));
        let mut m = RodModel::default();
        m.initialize(&mut v, &Logger::silent()).unwrap();
        let chain = ChainSpec::new(Material::ss304(), 10, crate::chain::DEFAULT_RADIUS_M);
        let spec = RodSpec::for_chain(&chain, 50, ExpansionModel::Improved(AlphaForm::Approx));
        let sol = hotpress::continuum::solve(spec.clone(), &RodBoundary::strain(&spec, 0.01, 293.0, 400.0)).unwrap();
        assert_eq!(v.real(VR_STRESS), sol.stress_pa);
        assert_eq!(v.real(VR_RIGHT_HEAT_FLOW), sol.right.heat_flow_w);
        assert!(sol.stress_pa > 0.0);
    }

    /// The rod held at both ends (1% and 293 -> 400 K), then its left end
    /// given the force and heat flow it carried: it goes back to where it
    /// was held, to the rod's Newton tolerance (1e-12 of its residual
    /// scales; asserted at 1e-9 of the stroke and of the temperature span),
    /// the inputs the switches do not read are ignored, a snapshot carries
    /// the kinds of the ends, and d u / d F at a force-given end is the
    /// inverse of d F / d u at a held one (central differences, relative
    /// steps of 1e-6: 1e-6 relative).
    #[test]
    fn a_force_and_heat_flow_given_end_returns_to_where_it_was_held() {
        let stroke = 0.01 * 20.0 * crate::chain::DEFAULT_RADIUS_M;
        let mut v = Values::new(&VARIABLES);
        v.put(VR_RIGHT_DISPLACEMENT, Value::Real(stroke));
        v.put(VR_RIGHT_TEMPERATURE, Value::Real(400.0));
        let mut m = RodModel::default();
        let log = Logger::silent();
        m.initialize(&mut v, &log).unwrap();
        let (f, q) = (v.real(VR_LEFT_FORCE), v.real(VR_LEFT_HEAT_FLOW));
        assert!(f > 0.0 && q.abs() > 0.0, "{f} {q}");
        assert_eq!(v.real(VR_END_DISPLACEMENT[0]), 0.0);
        assert_eq!(v.real(VR_END_TEMPERATURE[0]), 293.0);
        let mut dfdu = [0.0];
        m.directional_derivative(&v, &[VR_LEFT_FORCE], &[VR_LEFT_DISPLACEMENT], &[1.0], &mut dfdu)
            .unwrap();
        // left end: force given (temperature still held), wrong displacement input
        v.put(VR_FORCE_GIVEN[0], Value::Bool(true));
        v.put(VR_APPLIED_FORCE[0], Value::Real(f));
        v.put(VR_LEFT_DISPLACEMENT, Value::Real(0.3 * stroke));
        m.do_step(&mut v, 0.0, 1.0, &log).unwrap();
        assert!(
            v.real(VR_END_DISPLACEMENT[0]).abs() <= 1e-9 * stroke,
            "{}",
            v.real(VR_END_DISPLACEMENT[0])
        );
        assert!((v.real(VR_LEFT_FORCE) - f).abs() <= 1e-12 * f);
        let mut dudf = [0.0];
        m.directional_derivative(&v, &[VR_END_DISPLACEMENT[0]], &[VR_APPLIED_FORCE[0]], &[1.0], &mut dudf)
            .unwrap();
        assert!((dudf[0] * dfdu[0] - 1.0).abs() <= 1e-6, "{} x {}", dudf[0], dfdu[0]);
        // an input the end does not read: a zero column
        let mut zero = [1.0];
        m.directional_derivative(&v, &[VR_END_DISPLACEMENT[0]], &[VR_LEFT_DISPLACEMENT], &[1.0], &mut zero)
            .unwrap();
        assert_eq!(zero[0], 0.0);
        // and the heat flow given too
        v.put(VR_HEAT_FLOW_GIVEN[0], Value::Bool(true));
        v.put(VR_APPLIED_HEAT_FLOW[0], Value::Real(q));
        v.put(VR_LEFT_TEMPERATURE, Value::Real(350.0));
        m.do_step(&mut v, 1.0, 1.0, &log).unwrap();
        assert!(
            v.real(VR_END_DISPLACEMENT[0]).abs() <= 1e-9 * stroke,
            "{}",
            v.real(VR_END_DISPLACEMENT[0])
        );
        assert!(
            (v.real(VR_END_TEMPERATURE[0]) - 293.0).abs() <= 1e-9 * 107.0,
            "{}",
            v.real(VR_END_TEMPERATURE[0])
        );
        assert!((v.real(VR_LEFT_HEAT_FLOW) - q).abs() <= 1e-9 * q.abs());
        // the serialised state keeps the ends' kinds
        let mut w = Writer::new();
        m.write_snapshot(&m.snapshot(), &mut w);
        let bytes = w.into_bytes();
        let back = m.read_snapshot(&mut Reader::new(&bytes), &v).unwrap();
        let Some(Some((_, bc))) = back.downcast_ref::<Option<(Rod, RodBoundary)>>() else {
            panic!("not a rod state")
        };
        assert_eq!(bc.left.mechanical, Mechanical::Force(f));
        assert_eq!(bc.left.thermal, Thermal::HeatFlow(q));
        assert_eq!(bc.right.mechanical, Mechanical::Displacement(stroke));
    }
}
