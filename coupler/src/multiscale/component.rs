//! The port view of a component: a 1D body with a left and a right end.
//! Conventions (those of the hotpress chain and rod FMUs): displacements are
//! motions of an end *into* the body, forces are compressive on the end,
//! heat flows leave the body through the end.

use super::Result;

/// One end quantity of a component.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Port {
    LeftDisplacement,
    LeftTemperature,
    LeftForce,
    LeftHeatFlow,
    RightDisplacement,
    RightTemperature,
    RightForce,
    RightHeatFlow,
}

impl Port {
    /// The FMI variable name of the port (design.md's chain FMU names).
    pub fn fmi_name(self) -> &'static str {
        match self {
            Port::LeftDisplacement => "left.displacement",
            Port::LeftTemperature => "left.temperature",
            Port::LeftForce => "left.force",
            Port::LeftHeatFlow => "left.heat_flow",
            Port::RightDisplacement => "right.displacement",
            Port::RightTemperature => "right.temperature",
            Port::RightForce => "right.force",
            Port::RightHeatFlow => "right.heat_flow",
        }
    }
}

/// A component of the multiscale column. A particle zone takes the two
/// displacements and temperatures and gives forces and heat flows; the rod
/// takes, per end, either the displacement or the force and either the
/// temperature or the heat flow (the last port set for an end decides).
pub trait InterfaceComponent {
    /// A name for diagnostics.
    fn name(&self) -> &str;
    /// Sets an input port.
    fn set(&mut self, port: Port, value: f64) -> Result<()>;
    /// Solves the equilibrium at the inputs set (one co-simulation step from
    /// the current state).
    fn step(&mut self) -> Result<()>;
    /// Reads a port after `step` (inputs read back what was set).
    fn get(&mut self, port: Port) -> Result<f64>;
    /// Saves the state (one checkpoint slot) / restores it.
    fn save(&mut self) -> Result<()>;
    fn restore(&mut self) -> Result<()>;
    /// d output / d input at the current state, if the component provides
    /// it (FMI directional derivatives); `None` lets the scheme difference.
    fn derivative(&mut self, _output: Port, _input: Port) -> Result<Option<f64>> {
        Ok(None)
    }
    /// d outputs / d input (one column of the sensitivities), if provided;
    /// an FMU answers it in one fmiGetDirectionalDerivative call.
    fn derivatives(&mut self, outputs: &[Port], input: Port) -> Result<Option<Vec<f64>>> {
        let mut col = Vec::with_capacity(outputs.len());
        for &o in outputs {
            match self.derivative(o, input)? {
                Some(d) => col.push(d),
                None => return Ok(None),
            }
        }
        Ok(Some(col))
    }
    /// (reference x from the component's left end, displacement along x,
    /// temperature) at its particle centres or nodes, if it exposes them
    /// (for the field errors against the full chain).
    fn profile(&mut self) -> Result<Option<Vec<[f64; 3]>>> {
        Ok(None)
    }
    /// The validity warnings of the last solve (contact radius beyond the
    /// small-contact range, temperatures outside the material's range, ...),
    /// "kind: message" each. Default: none.
    fn warnings(&mut self) -> Result<Vec<String>> {
        Ok(Vec::new())
    }
    /// How much the round-off of the end heat flows is amplified: the
    /// conductance they are differenced over over the body's whole
    /// conductance. A rod of M equal cells gives its end heat flow as
    /// G_cell (T_0 - T_1) with G_cell = M G, so an ulp of a nodal
    /// temperature moves it as much as M ulps of an end temperature do
    /// (the Newton interface scheme's round-off floor, schemes.rs). None
    /// (the default): no amplification known beyond the ulps of the
    /// temperatures themselves.
    fn heat_flow_roundoff_gain(&self) -> Option<f64> {
        None
    }
}
