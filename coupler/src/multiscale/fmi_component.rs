//! An [`InterfaceComponent`] over an FMI co-simulation instance: ports map
//! to the variables of the same name (or as a [`PortBinding`] says: an FMU
//! whose end takes either a displacement or a force reads the one set
//! through a Boolean switch), `step` is one doStep, save/restore are
//! fmiGetFMUstate/fmiSetFMUstate, derivatives are fmiGetDirectionalDerivative.

use super::component::{InterfaceComponent, Port};
use super::{MultiscaleError, Result};
use crate::{FmuState, Instance};
use std::collections::HashMap;

/// How one port reaches an FMU's variables: `set` writes the Real `input`
/// (and first the Boolean `switch` to its value, when the FMU's end takes
/// this port or another through a switch), `get` reads the Real `output`.
#[derive(Debug, Clone, Copy)]
pub struct PortBinding<'a> {
    pub port: Port,
    pub input: &'a str,
    pub output: &'a str,
    pub switch: Option<(&'a str, bool)>,
}

impl PortBinding<'static> {
    /// The port's own variable for both (the chain FMU's ports).
    pub fn same_name(port: Port) -> Self {
        PortBinding {
            port,
            input: port.fmi_name(),
            output: port.fmi_name(),
            switch: None,
        }
    }
}

pub struct FmiComponent {
    name: String,
    instance: Instance,
    /// Per port: the input written by `set` (with its switch), the output read by `get`.
    inputs: HashMap<Port, (u32, Option<(u32, bool)>)>,
    outputs: HashMap<Port, u32>,
    time: f64,
    saved: Option<(FmuState, f64)>,
    /// The instance's directional derivatives are used when the FMU provides them.
    use_derivatives: bool,
    /// The `logValidity` messages of the last doStep (the instance must have
    /// that category's debug logging on for the FMU to send them).
    warnings: Vec<String>,
    /// Validity reporting on demand: (the category, the categories to keep
    /// quiet). Reporting costs the FMU a validity check per doStep, so
    /// `warnings()` turns it on for one replay of the last evaluation only.
    validity: Option<(String, Vec<String>)>,
    /// The inputs set since the last restore, and those of the last step
    /// if it started from a restore (which the multiscale schemes always do).
    pending: Vec<(Port, f64)>,
    restored: bool,
    replay: Option<Vec<(Port, f64)>>,
    /// `heat_flow_roundoff_gain`, as the one who built the instance knows it.
    heat_roundoff_gain: Option<f64>,
}

/// The log line's prefix of a validity message (`LogSink`'s "[status] category: ").
const VALIDITY: &str = "] logValidity: ";

impl FmiComponent {
    /// Wraps an initialised instance (in step mode) whose ports exist as Real variables.
    pub fn new(name: &str, instance: Instance, ports: &[Port]) -> Result<Self> {
        let bindings: Vec<PortBinding> = ports.iter().map(|&p| PortBinding::same_name(p)).collect();
        Self::with_bindings(name, instance, &bindings)
    }

    /// Wraps an initialised instance (in step mode) with its ports bound as given.
    pub fn with_bindings(name: &str, instance: Instance, bindings: &[PortBinding]) -> Result<Self> {
        let err = |e: crate::Error| MultiscaleError::Component {
            component: name.to_string(),
            message: e.to_string(),
        };
        let (mut inputs, mut outputs) = (HashMap::new(), HashMap::new());
        for b in bindings {
            let switch = match b.switch {
                Some((var, on)) => {
                    let v = instance.fmu().variable(var).map_err(err)?;
                    if v.var_type != crate::model_description::VarType::Boolean {
                        return Err(MultiscaleError::Component {
                            component: name.to_string(),
                            message: format!("the switch {var} of port {} is {:?}, not Boolean", b.port.fmi_name(), v.var_type),
                        });
                    }
                    Some((v.value_reference, on))
                }
                None => None,
            };
            inputs.insert(b.port, (instance.real_vr(b.input).map_err(err)?, switch));
            outputs.insert(b.port, instance.real_vr(b.output).map_err(err)?);
        }
        let use_derivatives = instance.fmu().capabilities().provides_directional_derivative;
        Ok(FmiComponent {
            name: name.into(),
            instance,
            inputs,
            outputs,
            time: 0.0,
            saved: None,
            use_derivatives,
            warnings: Vec::new(),
            validity: None,
            pending: Vec::new(),
            restored: false,
            replay: None,
            heat_roundoff_gain: None,
        })
    }

    pub fn instance(&mut self) -> &mut Instance {
        &mut self.instance
    }

    /// `warnings()` replays the last evaluation with debug logging on for
    /// `category` only (`quiet` turned off first: FMUs that keep one loggingOn
    /// flag would otherwise send those too) and returns its messages.
    pub fn with_validity_logging(mut self, category: &str, quiet: &[&str]) -> Self {
        self.validity = Some((category.to_string(), quiet.iter().map(|q| q.to_string()).collect()));
        self
    }

    /// Reports `gain` as the heat flows' round-off amplification (a rod FMU:
    /// its cell count; [`InterfaceComponent::heat_flow_roundoff_gain`]).
    pub fn with_heat_flow_roundoff_gain(mut self, gain: f64) -> Self {
        self.heat_roundoff_gain = Some(gain);
        self
    }

    /// Uses (or not) the FMU's directional derivatives.
    pub fn with_derivatives(mut self, on: bool) -> Self {
        self.use_derivatives = on && self.use_derivatives;
        self
    }

    fn no_port(&self, p: Port) -> MultiscaleError {
        MultiscaleError::Component {
            component: self.name.clone(),
            message: format!("no port {}", p.fmi_name()),
        }
    }

    /// The output a port is read from.
    fn vr(&self, p: Port) -> Result<u32> {
        self.outputs.get(&p).copied().ok_or_else(|| self.no_port(p))
    }

    /// The input a port is written to, and its switch.
    fn input_vr(&self, p: Port) -> Result<(u32, Option<(u32, bool)>)> {
        self.inputs.get(&p).copied().ok_or_else(|| self.no_port(p))
    }

    fn err(&self, e: crate::Error) -> MultiscaleError {
        MultiscaleError::Component {
            component: self.name.clone(),
            message: e.to_string(),
        }
    }
}

impl InterfaceComponent for FmiComponent {
    fn name(&self) -> &str {
        &self.name
    }

    fn set(&mut self, port: Port, value: f64) -> Result<()> {
        let (vr, switch) = self.input_vr(port)?;
        if let Some((s, on)) = switch {
            self.instance.set_boolean(&[s], &[on]).map_err(|e| self.err(e))?;
        }
        self.instance.set_real(&[vr], &[value]).map_err(|e| self.err(e))?;
        self.pending.push((port, value));
        Ok(())
    }

    fn step(&mut self) -> Result<()> {
        let t = self.time;
        let mark = self.instance.log_mark();
        self.instance.do_step(t, 1.0).map_err(|e| self.err(e))?;
        self.time += 1.0;
        self.warnings = validity_messages(&self.instance.log_since(mark));
        self.replay = if self.restored {
            Some(std::mem::take(&mut self.pending))
        } else {
            None
        };
        self.restored = false;
        Ok(())
    }

    fn get(&mut self, port: Port) -> Result<f64> {
        let vr = self.vr(port)?;
        let mut out = [0.0];
        self.instance.get_real(&[vr], &mut out).map_err(|e| self.err(e))?;
        Ok(out[0])
    }

    fn save(&mut self) -> Result<()> {
        if let Some((old, _)) = self.saved.take() {
            self.instance.free_state(old).map_err(|e| self.err(e))?;
        }
        let s = self.instance.get_state().map_err(|e| self.err(e))?;
        self.saved = Some((s, self.time));
        Ok(())
    }

    fn restore(&mut self) -> Result<()> {
        let (s, t) = self.saved.as_ref().ok_or_else(|| MultiscaleError::Component {
            component: self.name.clone(),
            message: "restore without a saved state".into(),
        })?;
        let t = *t;
        self.instance.set_state(s).map_err(|e| MultiscaleError::Component {
            component: self.name.clone(),
            message: e.to_string(),
        })?;
        self.time = t;
        self.pending.clear();
        self.restored = true;
        self.replay = None;
        Ok(())
    }

    fn derivative(&mut self, output: Port, input: Port) -> Result<Option<f64>> {
        if !self.use_derivatives {
            return Ok(None);
        }
        let (o, i) = (self.vr(output)?, self.input_vr(input)?.0);
        let d = self.instance.directional_derivative(&[o], &[i], &[1.0]).map_err(|e| self.err(e))?;
        Ok(Some(d[0]))
    }

    fn derivatives(&mut self, outputs: &[Port], input: Port) -> Result<Option<Vec<f64>>> {
        if !self.use_derivatives {
            return Ok(None);
        }
        let o = outputs.iter().map(|&p| self.vr(p)).collect::<Result<Vec<u32>>>()?;
        let i = self.input_vr(input)?.0;
        let d = self.instance.directional_derivative(&o, &[i], &[1.0]).map_err(|e| self.err(e))?;
        Ok(Some(d))
    }

    fn warnings(&mut self) -> Result<Vec<String>> {
        let Some((category, quiet)) = self.validity.clone() else {
            return Ok(self.warnings.clone());
        };
        let inputs = self.replay.clone().ok_or_else(|| MultiscaleError::Component {
            component: self.name.clone(),
            message: "validity warnings asked for, but the last step did not start from a restored state (nothing to replay)".into(),
        })?;
        let quiet: Vec<&str> = quiet.iter().map(String::as_str).collect();
        self.instance.set_debug_logging(false, &quiet).map_err(|e| self.err(e))?;
        self.instance
            .set_debug_logging(true, &[category.as_str()])
            .map_err(|e| self.err(e))?;
        // the same evaluation again, from the same state: the same answer, now reported
        self.restore()?;
        for (p, v) in inputs {
            self.set(p, v)?;
        }
        let replayed = self.step();
        self.instance
            .set_debug_logging(false, &[category.as_str()])
            .map_err(|e| self.err(e))?;
        replayed?;
        Ok(self.warnings.clone())
    }

    fn heat_flow_roundoff_gain(&self) -> Option<f64> {
        self.heat_roundoff_gain
    }
}

/// The text of the validity messages among log lines, "kind: message" each.
fn validity_messages(lines: &[String]) -> Vec<String> {
    lines
        .iter()
        .filter_map(|l| l.find(VALIDITY).map(|i| l[i + VALIDITY.len()..].to_string()))
        .collect()
}

impl Drop for FmiComponent {
    fn drop(&mut self) {
        if let Some((s, _)) = self.saved.take() {
            let _ = self.instance.free_state(s);
        }
    }
}
