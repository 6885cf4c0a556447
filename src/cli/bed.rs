//! `hotpress bed SCENE --json PATH [--vtk DIR] [--plot DIR]`: solves a scene's
//! load path and writes a summary per load step (coordination, packing
//! fraction, wall forces, stresses and heat flows, P(f) with beta, q/<q>),
//! VTK files and force/heat-chain pictures per step.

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
}

pub fn run(a: BedArgs) -> anyhow::Result<()> {
    let scene = Scene::from_file(&a.scene)?;
    let mut io_err: Option<anyhow::Error> = None;
    let json = match scene.dimension {
        2 => {
            let (_, r) = run_scene::<2>(&scene, |k, bed| {
                if let Err(e) = write_outputs(bed, k, a.vtk.as_deref(), a.plot.as_deref()) {
                    io_err.get_or_insert(e);
                }
            })?;
            (serde_json::to_string_pretty(&r)?, r.error)
        }
        _ => {
            let (_, r) = run_scene::<3>(&scene, |k, bed| {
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
