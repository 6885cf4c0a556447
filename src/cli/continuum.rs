//! `hotpress continuum`: the continuum rod that stands for a chain
//! (L0 = 2 N R_ref, A = (2 R_ref)^2), with the chain flags of design.md.

use anyhow::{bail, Context, Result};
use clap::Args;
use hotpress::chain::ChainSpec;
use hotpress::continuum::{self, RodBoundary, RodSpec};
use hotpress::effective::{AlphaForm, ExpansionModel, Packing, PackingDefinition};
use hotpress::laws::{ConductanceModel, ExpansionLaw};
use hotpress::Material;
use std::path::PathBuf;

/// The chain flags of design.md (the same names and defaults as `hotpress chain`).
#[derive(Args, Clone, Debug)]
pub struct RodChainFlags {
    /// Preset (ss304, aluminium, teflon) or a TOML file with a material.
    #[arg(long, default_value = "ss304")]
    pub material: String,
    /// Number of particles N of the chain the rod stands for (L0 = 2 N R_ref).
    #[arg(long, default_value_t = 10)]
    pub particles: usize,
    /// Reference radius R_ref (m).
    #[arg(long, default_value_t = 3.175e-3)]
    pub radius: f64,
    /// Compaction ratio eps: the right end moves in by eps L0.
    #[arg(long, default_value_t = 0.02, allow_negative_numbers = true)]
    pub strain: f64,
    /// Left end temperature (K).
    #[arg(long, default_value_t = 293.0)]
    pub t_left: f64,
    /// Right end temperature (K).
    #[arg(long, default_value_t = 293.0)]
    pub t_right: f64,
    /// Wall surface conductance h_w (W/m2K): used by the chain; the rod has no wall
    /// resistance (for N >= 10 it changes the chain's heat flow by < 0.1 %, see docs/continuum.md).
    #[arg(long, default_value_t = 1e7)]
    pub h_wall: f64,
    #[arg(long, value_enum, default_value_t = ConductanceModel::BatchelorObrien)]
    pub conductance: ConductanceModel,
    /// linear (the rod's law) or none (alpha = 0); volumetric is a chain-only law.
    #[arg(long, value_enum, default_value_t = ExpansionLaw::Linear)]
    pub expansion: ExpansionLaw,
    /// Reference temperature T_ref (K).
    #[arg(long, default_value_t = 293.0)]
    pub t_ref: f64,
    /// Load steps (chain only; the rod is solved directly by Newton).
    #[arg(long, default_value_t = 1)]
    pub steps: usize,
}

impl RodChainFlags {
    pub fn material(&self) -> Result<Material> {
        if self.material.ends_with(".toml") {
            let text = std::fs::read_to_string(&self.material).with_context(|| format!("reading material file {}", self.material))?;
            Ok(Material::from_toml(&text).with_context(|| format!("material file {}", self.material))?)
        } else {
            Ok(Material::preset(&self.material)?)
        }
    }

    pub fn chain_spec(&self) -> Result<ChainSpec> {
        let mut s = ChainSpec::new(self.material()?, self.particles, self.radius);
        s.h_wall_left = self.h_wall;
        s.h_wall_right = self.h_wall;
        s.conductance = self.conductance;
        s.expansion = self.expansion;
        s.t_ref_k = self.t_ref;
        s.validate()?;
        if self.steps == 0 || self.steps > 100_000 {
            bail!("invalid steps: {} (allowed: 1 to 100000)", self.steps);
        }
        Ok(s)
    }
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelName {
    /// Bulk alpha (4.4-4.6, 4.10).
    Conventional,
    /// alpha~ of chapter 5 (--alpha-form).
    Improved,
    /// A given alpha (--alpha), e.g. from `hotpress fit-alpha`.
    Fitted,
}

#[derive(Args)]
pub struct ContinuumArgs {
    #[command(flatten)]
    pub chain: RodChainFlags,
    #[arg(long, value_enum, default_value_t = ModelName::Improved)]
    pub model: ModelName,
    /// Form of alpha~ for --model improved: full (5.25), approx (5.26), first-order (3/5 alpha).
    #[arg(long, value_enum, default_value_t = AlphaForm::Approx)]
    pub alpha_form: AlphaForm,
    /// Thermal expansion (1/K) for --model fitted.
    #[arg(long)]
    pub alpha: Option<f64>,
    /// Number of cells M.
    #[arg(long, default_value_t = 200)]
    pub cells: usize,
    /// Packing fraction: reference (pi/6, 4.11) or compacted (pi/(6(1 - eps)), 4.13).
    #[arg(long, value_enum, default_value_t = PackingDefinition::Reference)]
    pub packing: PackingDefinition,
    /// Coordination number Z.
    #[arg(long, default_value_t = 6.0)]
    pub coordination: f64,
    /// Write the JSON result here (stdout gets a one-line summary).
    #[arg(long)]
    pub json: Option<PathBuf>,
}

pub fn rod_spec(a: &ContinuumArgs) -> Result<RodSpec> {
    let chain = a.chain.chain_spec()?;
    let model = match (a.model, a.alpha) {
        (ModelName::Fitted, Some(al)) => ExpansionModel::Fitted(al),
        (ModelName::Fitted, None) => {
            bail!("invalid alpha: missing (allowed: --model fitted needs --alpha, in 1/K)")
        }
        (_, Some(_)) => bail!(
            "invalid alpha: given with --model {:?} (allowed: only with --model fitted)",
            a.model
        ),
        (ModelName::Conventional, None) => ExpansionModel::Conventional,
        (ModelName::Improved, None) => ExpansionModel::Improved(a.alpha_form),
    };
    let mut spec = RodSpec::for_chain(&chain, a.cells, model);
    match a.chain.expansion {
        ExpansionLaw::Linear => {}
        ExpansionLaw::None => spec.material.expansion_per_k = 0.0,
        ExpansionLaw::Volumetric => {
            bail!("invalid expansion: volumetric (allowed for the rod: linear, none; alpha~ is derived for the linear law 5.4)")
        }
    }
    spec.packing = Packing {
        definition: a.packing,
        coordination: a.coordination,
    };
    spec.validate()?;
    Ok(spec)
}

pub fn run(a: ContinuumArgs) -> Result<()> {
    let spec = rod_spec(&a)?;
    let bc = RodBoundary::strain(&spec, a.chain.strain, a.chain.t_left, a.chain.t_right);
    let sol = continuum::solve(spec, &bc)?;
    let mut v = serde_json::to_value(&sol)?;
    v["wall_force_n"] = serde_json::json!(sol.right.force_n);
    println!(
        "{}: stress {:.6e} Pa, heat flow {:.6e} W, {} cells, {} Newton iterations{}",
        sol.model,
        sol.stress_pa,
        sol.heat_flow_w,
        sol.cells,
        sol.newton_iterations,
        if sol.warnings.is_empty() {
            String::new()
        } else {
            format!(", {} warning(s)", sol.warnings.len())
        }
    );
    for w in &sol.warnings {
        eprintln!("warning: {}", w.message);
    }
    if let Some(p) = a.json {
        std::fs::write(&p, serde_json::to_string_pretty(&v)?).with_context(|| format!("writing {}", p.display()))?;
    }
    Ok(())
}
