//! `hotpress continuum`: the continuum rod that stands for a chain
//! (L0 = 2 N R_ref, A = (2 R_ref)^2), with the chain flags of design.md.

use anyhow::{bail, Context, Result};
use clap::Args;
use hotpress::continuum::{self, RodBoundary, RodSpec};
use hotpress::effective::{AlphaForm, ExpansionModel, Packing, PackingDefinition};
use hotpress::laws::ExpansionLaw;
use std::path::PathBuf;

use super::chain::ChainFlags;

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
    pub chain: ChainFlags,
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
    let chain = a.chain.spec()?;
    a.chain.path_options()?; // validates --steps, which the rod itself does not use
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
        hotpress::atomic_write::write(&p, serde_json::to_string_pretty(&v)?.as_bytes())
            .with_context(|| format!("writing {}", p.display()))?;
    }
    Ok(())
}
