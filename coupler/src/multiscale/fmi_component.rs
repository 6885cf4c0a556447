//! An [`InterfaceComponent`] over an FMI co-simulation instance: ports map
//! to the variables of the same name, `step` is one doStep, save/restore are
//! fmiGetFMUstate/fmiSetFMUstate, derivatives are fmiGetDirectionalDerivative.

use super::component::{InterfaceComponent, Port};
use super::{MultiscaleError, Result};
use crate::{FmuState, Instance};
use std::collections::HashMap;

pub struct FmiComponent {
    name: String,
    instance: Instance,
    vrs: HashMap<Port, u32>,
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
}

/// The log line's prefix of a validity message (`LogSink`'s "[status] category: ").
const VALIDITY: &str = "] logValidity: ";

impl FmiComponent {
    /// Wraps an initialised instance (in step mode) whose ports exist as Real variables.
    pub fn new(name: &str, instance: Instance, ports: &[Port]) -> Result<Self> {
        let mut vrs = HashMap::new();
        for &p in ports {
            let vr = instance.real_vr(p.fmi_name()).map_err(|e| MultiscaleError::Component {
                component: name.to_string(),
                message: e.to_string(),
            })?;
            vrs.insert(p, vr);
        }
        let use_derivatives = instance.fmu().capabilities().provides_directional_derivative;
        Ok(FmiComponent {
            name: name.into(),
            instance,
            vrs,
            time: 0.0,
            saved: None,
            use_derivatives,
            warnings: Vec::new(),
            validity: None,
            pending: Vec::new(),
            restored: false,
            replay: None,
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

    /// Uses (or not) the FMU's directional derivatives.
    pub fn with_derivatives(mut self, on: bool) -> Self {
        self.use_derivatives = on && self.use_derivatives;
        self
    }

    fn vr(&self, p: Port) -> Result<u32> {
        self.vrs.get(&p).copied().ok_or_else(|| MultiscaleError::Component {
            component: self.name.clone(),
            message: format!("no port {}", p.fmi_name()),
        })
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
        let vr = self.vr(port)?;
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
        let (o, i) = (self.vr(output)?, self.vr(input)?);
        let d = self.instance.directional_derivative(&[o], &[i], &[1.0]).map_err(|e| self.err(e))?;
        Ok(Some(d[0]))
    }

    fn derivatives(&mut self, outputs: &[Port], input: Port) -> Result<Option<Vec<f64>>> {
        if !self.use_derivatives {
            return Ok(None);
        }
        let o = outputs.iter().map(|&p| self.vr(p)).collect::<Result<Vec<u32>>>()?;
        let i = self.vr(input)?;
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
