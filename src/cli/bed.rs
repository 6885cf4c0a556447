//! `hotpress bed SCENE --json PATH [--vtk DIR] [--plot DIR]`: solves a scene's
//! load path and writes a summary per load step (coordination, packing
//! fraction, wall forces, stresses and heat flows, P(f) with beta, q/<q>),
//! VTK files and force/heat-chain pictures per step. A line per load step
//! goes to stderr as it ends (a 1e5-particle bed's jamming step takes
//! minutes); `--log` adds the solver's own log, stamped with the seconds.

use anyhow::Context;
use hotpress::bed::run::{run as run_scene, write_outputs};
use hotpress::scene::Scene;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct BedArgs {
    /// Scene file (TOML).
    pub scene: PathBuf,
    /// Results (JSON).
    #[arg(long)]
    pub json: PathBuf,
    /// Folder for VTK files (particles_NNN.vtk, contacts_NNN.vtk per load step).
    #[arg(long)]
    pub vtk: Option<PathBuf>,
    /// Folder for force- and heat-chain pictures (PNG) per load step.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// The solver's log on stderr at debug level (FIRE, projection, trust
    /// region, heat sweeps and Newton per increment), each line stamped
    /// with the seconds since the start.
    #[arg(long)]
    pub log: bool,
}

/// The stderr line of a finished load step.
fn progress<const D: usize>(k: usize, bed: &hotpress::bed::Bed<D>, t0: std::time::Instant) {
    let rattlers = bed.rattler.iter().filter(|&&r| r).count();
    eprintln!(
        "load step {k} done at {:.1} s: {}, {rattlers} rattlers of {} particles",
        t0.elapsed().as_secs_f64(),
        if bed.jammed { "jammed" } else { "unjammed" },
        bed.n_particles()
    );
}

pub fn run(a: BedArgs) -> anyhow::Result<()> {
    let scene = Scene::from_file(&a.scene)?;
    if a.log && !hotpress::trace_log::install(log::LevelFilter::Debug) {
        anyhow::bail!("--log: a logger is already installed");
    }
    let t0 = std::time::Instant::now();
    let mut io_err: Option<anyhow::Error> = None;
    let json = match scene.dimension {
        2 => {
            let (_, r) = run_scene::<2>(&scene, |k, bed| {
                progress(k, bed, t0);
                if let Err(e) = write_outputs(bed, k, a.vtk.as_deref(), a.plot.as_deref()) {
                    io_err.get_or_insert(e);
                }
            })?;
            (serde_json::to_string_pretty(&r)?, r.error)
        }
        _ => {
            let (_, r) = run_scene::<3>(&scene, |k, bed| {
                progress(k, bed, t0);
                if let Err(e) = write_outputs(bed, k, a.vtk.as_deref(), a.plot.as_deref()) {
                    io_err.get_or_insert(e);
                }
            })?;
            (serde_json::to_string_pretty(&r)?, r.error)
        }
    };
    hotpress::atomic_write::write(&a.json, json.0.as_bytes()).with_context(|| format!("writing {}", a.json.display()))?;
    if let Some(e) = io_err {
        return Err(e);
    }
    if let Some(e) = json.1 {
        anyhow::bail!("{e} (partial results in {})", a.json.display());
    }
    Ok(())
}
