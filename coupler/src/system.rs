//! A system of connected FMUs, read from TOML:
//!
//! ```toml
//! start_time = 0.0
//! stop_time = 1.0
//! step = 0.01
//! algorithm = "iterative"        # jacobi | gauss-seidel | iterative
//! acceleration = "aitken"        # none | aitken | iqn-ils | newton (iterative only)
//! tolerance = 1e-10              # max |output - input guess| per connection
//! max_iterations = 50
//! preload = ["/usr/lib/libpython3.11.so"]
//! outputs = ["lag1.y"]           # default: every component output
//!
//! [[components]]
//! name = "lag1"
//! fmu = "lag.fmu"                # relative to the TOML file
//! parameters = { T = 0.5, x0 = 1.0 }
//!
//! [[connections]]
//! from = "lag2.y"
//! to = "lag1.u"
//! ```

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::Error;
use crate::model_description::Causality;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    #[default]
    Jacobi,
    GaussSeidel,
    Iterative,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Acceleration {
    None,
    #[default]
    Aitken,
    IqnIls,
    /// Newton with the FMUs' directional derivatives.
    Newton,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum ParamValue {
    Bool(bool),
    Int(i64),
    Float(f64),
    Text(String),
}

impl ParamValue {
    pub fn as_text(&self) -> String {
        match self {
            ParamValue::Bool(b) => b.to_string(),
            ParamValue::Int(i) => i.to_string(),
            // `{:?}` keeps every digit of the f64.
            ParamValue::Float(x) => format!("{x:?}"),
            ParamValue::Text(s) => s.clone(),
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComponentSpec {
    pub name: String,
    pub fmu: PathBuf,
    #[serde(default)]
    pub parameters: HashMap<String, ParamValue>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConnectionSpec {
    pub from: String,
    pub to: String,
}

fn default_tolerance() -> f64 {
    1e-10
}
fn default_max_iterations() -> usize {
    50
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemSpec {
    #[serde(default)]
    pub start_time: f64,
    pub stop_time: f64,
    pub step: f64,
    #[serde(default)]
    pub algorithm: Algorithm,
    #[serde(default)]
    pub acceleration: Acceleration,
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    #[serde(default = "default_max_iterations")]
    pub max_iterations: usize,
    #[serde(default)]
    pub preload: Vec<PathBuf>,
    #[serde(default)]
    pub outputs: Vec<String>,
    pub components: Vec<ComponentSpec>,
    #[serde(default)]
    pub connections: Vec<ConnectionSpec>,
}

#[derive(Debug, thiserror::Error)]
pub enum SystemError {
    #[error("cannot read system file {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("system file {path}: {message}")]
    Toml { path: PathBuf, message: String },
    #[error("system: {0}")]
    Invalid(String),
}

impl SystemSpec {
    /// Reads a system file; relative FMU paths are taken from its folder.
    pub fn read(path: &Path) -> Result<SystemSpec, SystemError> {
        let text = std::fs::read_to_string(path).map_err(|source| SystemError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        SystemSpec::parse(&text, base).map_err(|e| match e {
            SystemError::Toml { message, .. } => SystemError::Toml {
                path: path.to_path_buf(),
                message,
            },
            other => other,
        })
    }

    /// Parses system TOML; relative FMU paths are taken from `base`.
    pub fn parse(text: &str, base: &Path) -> Result<SystemSpec, SystemError> {
        let mut spec: SystemSpec = toml::from_str(text).map_err(|e| SystemError::Toml {
            path: PathBuf::from("<system>"),
            message: e.to_string().replace('\n', " "),
        })?;
        for c in &mut spec.components {
            if c.fmu.is_relative() {
                c.fmu = base.join(&c.fmu);
            }
        }
        spec.validate()?;
        Ok(spec)
    }

    pub fn validate(&self) -> Result<(), SystemError> {
        let bad = |m: String| Err(SystemError::Invalid(m));
        if !(self.step.is_finite() && self.step > 0.0) {
            return bad(format!("step must be > 0, got {}", self.step));
        }
        if !(self.stop_time.is_finite() && self.stop_time >= self.start_time) {
            return bad(format!(
                "stop_time must be >= start_time ({}), got {}",
                self.start_time, self.stop_time
            ));
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return bad(format!("tolerance must be > 0, got {}", self.tolerance));
        }
        if self.max_iterations == 0 {
            return bad("max_iterations must be at least 1".into());
        }
        if self.components.is_empty() {
            return bad("no components".into());
        }
        let mut names = std::collections::HashSet::new();
        for c in &self.components {
            if c.name.is_empty() || c.name.contains('.') {
                return bad(format!("component name {:?} must be non-empty and contain no '.'", c.name));
            }
            if !names.insert(&c.name) {
                return bad(format!("component name {:?} is used twice", c.name));
            }
        }
        Ok(())
    }
}

/// `component.variable` split at the first dot.
pub fn split_port(port: &str) -> Result<(&str, &str), SystemError> {
    port.split_once('.')
        .filter(|(c, v)| !c.is_empty() && !v.is_empty())
        .ok_or_else(|| SystemError::Invalid(format!("{port:?} is not of the form component.variable")))
}

/// A resolved connection: component indices and variable indices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Connection {
    pub from_component: usize,
    pub from_variable: usize,
    pub to_component: usize,
    pub to_variable: usize,
}

/// Resolves and checks connections against the loaded FMUs: the source
/// must be an output, the target an input (or tunable parameter), units
/// must agree where both are given, an input is fed at most once.
pub fn resolve_connections(spec: &SystemSpec, fmus: &[std::sync::Arc<crate::Fmu>]) -> Result<Vec<Connection>, Error> {
    let idx = |name: &str| {
        spec.components
            .iter()
            .position(|c| c.name == name)
            .ok_or_else(|| Error::Usage(format!("system: no component named {name:?}")))
    };
    let mut out = Vec::new();
    let mut fed = std::collections::HashSet::new();
    for c in &spec.connections {
        let (fc, fv) = split_port(&c.from).map_err(|e| Error::Usage(e.to_string()))?;
        let (tc, tv) = split_port(&c.to).map_err(|e| Error::Usage(e.to_string()))?;
        let (fi, ti) = (idx(fc)?, idx(tc)?);
        let src = fmus[fi].variable(fv)?;
        let dst = fmus[ti].variable(tv)?;
        if src.causality != Causality::Output {
            return Err(Error::Usage(format!(
                "system: connection {} -> {}: {} is not an output",
                c.from, c.to, c.from
            )));
        }
        if dst.causality != Causality::Input && dst.causality != Causality::Parameter {
            return Err(Error::Usage(format!(
                "system: connection {} -> {}: {} is not an input",
                c.from, c.to, c.to
            )));
        }
        if let (Some(a), Some(b)) = (&src.unit, &dst.unit) {
            if a != b {
                return Err(Error::Usage(format!(
                    "system: connection {} -> {}: unit {a:?} does not match {b:?}",
                    c.from, c.to
                )));
            }
        }
        if !fed.insert((ti, tv.to_string())) {
            return Err(Error::Usage(format!("system: input {} is connected twice", c.to)));
        }
        let var_index = |f: &crate::Fmu, name: &str| f.md.variables.iter().position(|v| v.name == name).unwrap_or(0);
        out.push(Connection {
            from_component: fi,
            from_variable: var_index(&fmus[fi], fv),
            to_component: ti,
            to_variable: var_index(&fmus[ti], tv),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_system() {
        let s: SystemSpec = toml::from_str(
            r#"
            stop_time = 1.0
            step = 0.1
            algorithm = "gauss-seidel"
            acceleration = "iqn-ils"
            [[components]]
            name = "a"
            fmu = "a.fmu"
            parameters = { k = 2.5, n = 3, on = true, s = "x" }
            [[connections]]
            from = "a.y"
            to = "a.u"
            "#,
        )
        .unwrap();
        s.validate().unwrap();
        assert_eq!(s.algorithm, Algorithm::GaussSeidel);
        assert_eq!(s.acceleration, Acceleration::IqnIls);
        assert_eq!(s.tolerance, 1e-10);
        assert_eq!(s.components[0].parameters["k"].as_text(), "2.5");
        assert_eq!(s.components[0].parameters["n"].as_text(), "3");
        assert_eq!(s.components[0].parameters["on"].as_text(), "true");
        assert_eq!(split_port("a.b.c").unwrap(), ("a", "b.c"));
        assert!(split_port("abc").is_err());
    }

    #[test]
    fn rejects_invalid_systems() {
        let base = "stop_time = 1.0\nstep = 0.1\n[[components]]\nname = \"a\"\nfmu = \"a.fmu\"\n";
        let s: SystemSpec = toml::from_str(&base.replace("0.1", "-1")).unwrap();
        assert!(s.validate().unwrap_err().to_string().contains("step"));
        let s: SystemSpec = toml::from_str(&format!("{base}[[components]]\nname = \"a\"\nfmu = \"b.fmu\"\n")).unwrap();
        assert!(s.validate().unwrap_err().to_string().contains("twice"));
        assert!(toml::from_str::<SystemSpec>(&format!("algorithm = \"magic\"\n{base}")).is_err());
        assert!(toml::from_str::<SystemSpec>(&base.replace("fmu =", "fmuu =")).is_err());
    }
}
