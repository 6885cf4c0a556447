//! `hotpress fit-alpha`: the optimum thermal expansion of section 4.6 for
//! one chain, with the chain flags of design.md.

use super::chain::ChainFlags;
use anyhow::{Context, Result};
use clap::Args;
use hotpress::chain;
use hotpress::fit_alpha;
use hotpress::load_path::PathOptions;
use std::path::PathBuf;

#[derive(Args)]
pub struct FitAlphaArgs {
    #[command(flatten)]
    pub chain: ChainFlags,
    /// Write the JSON result here.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

pub fn run(a: FitAlphaArgs) -> Result<()> {
    let spec = a.chain.spec()?;
    a.chain.path_options()?;
    let (l0, alpha) = (spec.length_ref(), spec.material.expansion_per_k);
    let opts = PathOptions {
        steps: a.chain.steps,
        ..PathOptions::default()
    };
    let sol = chain::solve(spec, a.chain.strain, a.chain.t_left, a.chain.t_right, &opts)?;
    for w in &sol.warnings {
        eprintln!("warning: {}", w.message);
    }
    let fit = fit_alpha::fit_chain(&sol, l0, a.chain.t_right - a.chain.t_left, alpha)?;
    println!("alpha_opt {:.6e} 1/K", fit.alpha_opt);
    println!("alpha_opt/alpha {:.4}", fit.ratio);
    println!(
        "residual {:.6e} m^2 (rms {:.3e} of the wall displacement, {} particles)",
        fit.residual_m2, fit.rms_relative, fit.points
    );
    if let Some(p) = a.json {
        let v = serde_json::json!({
            "alpha_opt": fit.alpha_opt, "alpha_ratio": fit.ratio, "residual_m2": fit.residual_m2,
            "rms_relative": fit.rms_relative, "particles": fit.points,
            "chain_stress_pa": sol.stress_pa, "chain_heat_flow_w": sol.heat_flow_w,
        });
        hotpress::atomic_write::write(&p, serde_json::to_string_pretty(&v)?.as_bytes())
            .with_context(|| format!("writing {}", p.display()))?;
    }
    Ok(())
}
