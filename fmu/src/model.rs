//! What the FMI glue needs from a model, and nothing FMI-specific: a
//! variable table, initialisation from parameters, a step to the inputs'
//! values, states that can be copied and serialised, and sensitivities of
//! outputs to inputs. One small adapter per model implements it
//! (`chain.rs`, `rod.rs`); the glue (`fmi2.rs`, `fmi3.rs`) knows no physics.

use crate::logging::Logger;
use crate::state_bytes::{Reader, Writer};
use crate::variables::{Values, Variable};
use std::any::Any;

/// A model state the glue keeps for GetFMUstate (opaque to it).
pub type Snapshot = Box<dyn Any + Send>;

/// Why a model call failed.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    /// The solver did not converge: the step is discarded, the state is unchanged.
    Discard(String),
    /// Bad parameters or a call the model cannot serve.
    Error(String),
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModelError::Discard(m) | ModelError::Error(m) => f.write_str(m),
        }
    }
}

pub trait Model: Send {
    /// Checks a parameter value beyond its declared range (e.g. a material name).
    fn check(&self, vr: u32, values: &Values) -> Result<(), String> {
        let _ = (vr, values);
        Ok(())
    }

    /// Leaving initialisation: build the model from the parameters, solve at
    /// the inputs, write the outputs.
    fn initialize(&mut self, values: &mut Values, log: &Logger) -> Result<(), ModelError>;

    /// One communication step [t, t + h]: the equilibrium at the inputs'
    /// current values, from the state at t; writes the outputs.
    fn do_step(&mut self, values: &mut Values, t: f64, h: f64, log: &Logger) -> Result<(), ModelError>;

    /// A copy of the internal state (not the variable values, which the glue keeps).
    fn snapshot(&self) -> Snapshot;
    fn restore(&mut self, s: &Snapshot) -> Result<(), ModelError>;
    fn write_snapshot(&self, s: &Snapshot, w: &mut Writer);
    fn read_snapshot(&self, r: &mut Reader, values: &Values) -> Result<Snapshot, String>;

    /// d(unknowns)/d(knowns) . seed at the current state (outputs w.r.t. inputs).
    fn directional_derivative(
        &mut self,
        values: &Values,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError>;

    /// Sizes of array variables (FMI 3), from the current structural parameters.
    fn array_len(&self, var: &Variable, values: &Values) -> usize;

    /// Computes the array variables from the current state (called by the
    /// glue when a host reads an array whose values a step left empty).
    fn fill_arrays(&self, values: &mut Values) {
        let _ = values;
    }
}

/// A model the library can instantiate.
pub struct ModelInfo {
    /// modelIdentifier and modelName.
    pub name: &'static str,
    pub description: &'static str,
    pub variables: &'static [Variable],
    /// A fresh model of this description (scene models read their scene from `context`).
    pub create: fn(&'static ModelInfo) -> Box<dyn Model>,
    /// Default experiment (start, stop, step) for modelDescription.xml.
    pub default_experiment: (f64, f64, f64),
    /// What a model built at run time needs beyond its table (a scene FMU's scene).
    pub context: Option<Box<dyn Any + Send + Sync>>,
}

/// Every model this library exports.
pub fn models() -> &'static [ModelInfo] {
    &MODELS
}

const N_MODELS: usize = 2;
static MODELS: [ModelInfo; N_MODELS] = [crate::chain::INFO, crate::rod::INFO];

pub fn find(name: &str) -> Option<&'static ModelInfo> {
    models().iter().find(|m| m.name == name)
}

/// The token of built-in model `k` for FMI 2 / 3, made once per process
/// and only when asked: each is a hash of the whole generated
/// modelDescription.xml, ~1e6 instructions per model, which every
/// instantiation paid before.
fn builtin_token(k: usize, fmi: u32) -> &'static str {
    #[allow(clippy::declare_interior_mutable_const)] // only as the array's initialiser
    const EMPTY: [std::sync::OnceLock<String>; 2] = [std::sync::OnceLock::new(), std::sync::OnceLock::new()];
    static TOKENS: [[std::sync::OnceLock<String>; 2]; N_MODELS] = [EMPTY; N_MODELS];
    TOKENS[k][usize::from(fmi != 2)].get_or_init(|| crate::model_description::token(&models()[k], fmi))
}

/// The built-in model a binary in `root/binaries/*/` is named after, if any.
fn binary_model(root: &std::path::Path) -> Option<usize> {
    for platform in std::fs::read_dir(root.join("binaries")).ok()?.flatten() {
        for file in std::fs::read_dir(platform.path()).ok()?.flatten() {
            let path = file.path();
            let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
            if let Some(k) = models().iter().position(|m| m.name == stem) {
                return Some(k);
            }
        }
    }
    None
}

/// The model whose GUID (FMI 2) / instantiation token (FMI 3) is `token`:
/// one of the built-in models, or the scene model described by
/// `resources/scene.toml` when the FMU carries one (a scene FMU). `what`
/// names the token in messages ("GUID" or "instantiationToken").
pub fn for_token(token: &str, fmi: u32, resources: Option<&std::path::Path>, what: &str) -> Result<(&'static ModelInfo, String), String> {
    let mut known = Vec::new();
    // the model the FMU's binary is named after first (binaries/<platform>/<model>.so
    // beside resources/): the others' tokens need not be made at all
    let hint = resources.and_then(|r| r.parent()).and_then(binary_model);
    let mut order: Vec<usize> = (0..models().len()).collect();
    if let Some(h) = hint {
        order.sort_by_key(|&k| k != h);
    }
    for k in order {
        let m = &models()[k];
        let t = builtin_token(k, fmi);
        if t == token {
            return Ok((m, t.to_string()));
        }
        known.push(format!("{} {t}", m.name));
    }
    if let Some(scene) = resources.map(|r| r.join(crate::bed::SCENE_FILE)).filter(|p| p.is_file()) {
        let info = crate::bed::info_for_scene_file(&scene)?;
        let t = crate::model_description::token(info, fmi);
        if t == token {
            return Ok((info, t));
        }
        known.push(format!("{} of {} {t}", info.name, scene.display()));
    }
    Err(format!(
        "{what} mismatch: '{token}' is not a model of this binary (it provides {}); the FMU's modelDescription.xml and binary (or resources/{}) do not belong together",
        known.join(", "),
        crate::bed::SCENE_FILE
    ))
}
