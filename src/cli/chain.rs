//! `hotpress chain`: one chain, or a sweep of chains, from the command line.

use anyhow::{bail, Context, Result};
use clap::Args;
use hotpress::atomic_write;
use hotpress::chain::{self, ChainSolution, ChainSpec};
use hotpress::laws::{ConductanceModel, ExpansionLaw};
use hotpress::load_path::PathOptions;
use hotpress::Material;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The chain flags of design.md, shared by `chain`, `continuum`, `fit-alpha` and `couple`.
#[derive(Args, Clone, Debug)]
pub struct ChainFlags {
    /// Preset (ss304, aluminium, teflon) or a TOML file with a material.
    #[arg(long, default_value = "ss304")]
    pub material: String,
    /// Number of particles N.
    #[arg(long, default_value_t = 10)]
    pub particles: usize,
    /// Reference radius R_ref (m).
    #[arg(long, default_value_t = 3.175e-3, allow_negative_numbers = true)]
    pub radius: f64,
    /// Compaction ratio eps: the right wall moves by eps L0 (negative pulls the walls apart).
    #[arg(long, default_value_t = 0.02, allow_negative_numbers = true)]
    pub strain: f64,
    /// Left wall temperature (K).
    #[arg(long, default_value_t = 293.0, allow_negative_numbers = true)]
    pub t_left: f64,
    /// Right wall temperature (K).
    #[arg(long, default_value_t = 293.0, allow_negative_numbers = true)]
    pub t_right: f64,
    /// Wall surface conductance h_w (W/m2K), both walls; 0 insulates.
    #[arg(long, default_value_t = 1e7, allow_negative_numbers = true)]
    pub h_wall: f64,
    #[arg(long, value_enum, default_value_t = ConductanceModel::BatchelorObrien)]
    pub conductance: ConductanceModel,
    #[arg(long, value_enum, default_value_t = ExpansionLaw::Linear)]
    pub expansion: ExpansionLaw,
    /// Reference temperature T_ref (K).
    #[arg(long, default_value_t = 293.0, allow_negative_numbers = true)]
    pub t_ref: f64,
    /// Load steps from the touching state (cut automatically on failure).
    #[arg(long, default_value_t = 1)]
    pub steps: usize,
}

impl ChainFlags {
    pub fn material(&self) -> Result<Material> {
        if self.material.ends_with(".toml") {
            let text = std::fs::read_to_string(&self.material).with_context(|| format!("reading material file {}", self.material))?;
            Ok(Material::from_toml(&text).with_context(|| format!("material file {}", self.material))?)
        } else {
            Ok(Material::preset(&self.material)?)
        }
    }

    pub fn spec(&self) -> Result<ChainSpec> {
        let mut s = ChainSpec::new(self.material()?, self.particles, self.radius);
        s.h_wall_left = self.h_wall;
        s.h_wall_right = self.h_wall;
        s.conductance = self.conductance;
        s.expansion = self.expansion;
        s.t_ref_k = self.t_ref;
        s.validate()?;
        Ok(s)
    }

    pub fn path_options(&self) -> Result<PathOptions> {
        if self.steps == 0 || self.steps > 100_000 {
            bail!("invalid steps: {} (allowed: 1 to 100000)", self.steps);
        }
        Ok(PathOptions {
            steps: self.steps,
            ..PathOptions::default()
        })
    }
}

#[derive(Args)]
pub struct ChainArgs {
    #[command(flatten)]
    pub chain: ChainFlags,
    /// Write the result as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write the particle table here and the contact table beside it (`<stem>_contacts.csv`);
    /// with --sweep, the sweep table.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write figures (PNG) of the solution into this folder.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Sweep one flag: `strain=0.005:0.1:20`, `t-right=293:1493:13`, `h-wall=1:1e7:15:log`.
    #[arg(long)]
    pub sweep: Option<String>,
}

pub fn run(a: ChainArgs) -> Result<()> {
    if let Some(s) = &a.sweep {
        return run_sweep(&a, s);
    }
    let spec = a.chain.spec()?;
    let sol = chain::solve(spec, a.chain.strain, a.chain.t_left, a.chain.t_right, &a.chain.path_options()?)?;
    for w in &sol.warnings {
        eprintln!("warning: {}", w.message);
    }
    if let Some(p) = &a.json {
        atomic_write::write(p, serde_json::to_string_pretty(&sol)?.as_bytes()).with_context(|| format!("writing {}", p.display()))?;
    }
    if let Some(p) = &a.csv {
        write_tables(&sol, p)?;
    }
    if let Some(d) = &a.plot {
        hotpress::report::chapter3::plot_solution(&sol, d)?;
    }
    if a.json.is_none() {
        println!(
            "stress {:.6e} Pa, heat flow {:.6e} W, wall force {:.6e} N, {} Newton iterations ({:?})",
            sol.stress_pa,
            sol.heat_flow_w,
            sol.wall_force_n,
            sol.newton_iterations,
            sol.path.map(|p| format!("{p:?}")).unwrap_or_default()
        );
    }
    Ok(())
}

/// Particle table at `path`, contact table at `<stem>_contacts.csv`.
pub fn write_tables(sol: &ChainSolution, path: &Path) -> Result<()> {
    let mut s = String::from("index,x_m,displacement_m,temperature_k,radius_m\n");
    for (i, p) in sol.particles.iter().enumerate() {
        writeln!(s, "{i},{:e},{:e},{:e},{:e}", p.x_m, p.displacement_m, p.temperature_k, p.radius_m)?;
    }
    atomic_write::write(path, s.as_bytes()).with_context(|| format!("writing {}", path.display()))?;
    let mut c = String::from("index,overlap_m,force_n,contact_radius_m,heat_flow_w\n");
    for (i, k) in sol.contacts.iter().enumerate() {
        writeln!(
            c,
            "{i},{:e},{:e},{:e},{:e}",
            k.overlap_m, k.force_n, k.contact_radius_m, k.heat_flow_w
        )?;
    }
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("chain");
    let cp = path.with_file_name(format!("{stem}_contacts.csv"));
    atomic_write::write(&cp, c.as_bytes()).with_context(|| format!("writing {}", cp.display()))?;
    Ok(())
}

/// A parsed `--sweep name=start:stop:count[:log]`.
pub struct Sweep {
    pub name: String,
    pub values: Vec<f64>,
}

pub fn parse_sweep(s: &str) -> Result<Sweep> {
    let (name, range) = s
        .split_once('=')
        .with_context(|| format!("invalid sweep '{s}': expected NAME=START:STOP:COUNT[:log]"))?;
    let parts: Vec<&str> = range.split(':').collect();
    if !(3..=4).contains(&parts.len()) {
        bail!("invalid sweep '{s}': expected NAME=START:STOP:COUNT[:log]");
    }
    let start: f64 = parts[0].parse().with_context(|| format!("invalid sweep start '{}'", parts[0]))?;
    let stop: f64 = parts[1].parse().with_context(|| format!("invalid sweep stop '{}'", parts[1]))?;
    let count: usize = parts[2].parse().with_context(|| format!("invalid sweep count '{}'", parts[2]))?;
    let log = parts.get(3) == Some(&"log");
    if parts.len() == 4 && !log {
        bail!("invalid sweep spacing '{}': allowed: log", parts[3]);
    }
    if !(1..=100_000).contains(&count) || !start.is_finite() || !stop.is_finite() || (log && (start <= 0.0 || stop <= 0.0)) {
        bail!("invalid sweep '{s}': count 1 to 100000, finite bounds (positive for log)");
    }
    let values = (0..count)
        .map(|i| {
            let f = if count == 1 { 0.0 } else { i as f64 / (count - 1) as f64 };
            if log {
                (start.ln() + f * (stop.ln() - start.ln())).exp()
            } else {
                start + f * (stop - start)
            }
        })
        .collect();
    let name = match name {
        "strain" | "t-right" | "t-left" | "h-wall" => name.to_string(),
        _ => bail!("invalid sweep variable '{name}' (allowed: strain, t-right, t-left, h-wall)"),
    };
    Ok(Sweep { name, values })
}

fn run_sweep(a: &ChainArgs, s: &str) -> Result<()> {
    let sweep = parse_sweep(s)?;
    let bar = indicatif::ProgressBar::new(sweep.values.len() as u64);
    if sweep.values.len() < 5 {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let mut table = format!(
        "{},stress_pa,heat_flow_w,wall_force_n,converged,newton_iterations,warnings\n",
        sweep.name.replace('-', "_")
    );
    let mut rows = Vec::new();
    for &v in &sweep.values {
        let mut f = a.chain.clone();
        match sweep.name.as_str() {
            "strain" => f.strain = v,
            "t-right" => f.t_right = v,
            "t-left" => f.t_left = v,
            _ => f.h_wall = v,
        }
        let sol = chain::solve(f.spec()?, f.strain, f.t_left, f.t_right, &f.path_options()?)
            .with_context(|| format!("sweep point {}={v}", sweep.name))?;
        writeln!(
            table,
            "{v:e},{:e},{:e},{:e},{},{},{}",
            sol.stress_pa,
            sol.heat_flow_w,
            sol.wall_force_n,
            sol.converged,
            sol.newton_iterations,
            sol.warnings.len()
        )?;
        rows.push(
            serde_json::json!({ "value": v, "stress_pa": sol.stress_pa, "heat_flow_w": sol.heat_flow_w,
            "wall_force_n": sol.wall_force_n, "converged": sol.converged, "newton_iterations": sol.newton_iterations,
            "warnings": sol.warnings }),
        );
        bar.inc(1);
    }
    bar.finish_and_clear();
    if let Some(p) = &a.csv {
        atomic_write::write(p, table.as_bytes())?;
    }
    if let Some(p) = &a.json {
        let doc = serde_json::json!({ "variable": sweep.name, "points": rows });
        atomic_write::write(p, serde_json::to_string_pretty(&doc)?.as_bytes())?;
    }
    if a.csv.is_none() && a.json.is_none() {
        print!("{table}");
    }
    Ok(())
}
