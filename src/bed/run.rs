//! A whole scene run: the bed, its load path step by step, a summary per
//! load step (the `hotpress bed` JSON), optional VTK and pictures per step.

use super::{Bed, IncrementReport};
use crate::analysis::{summarize, BedSummary};
use crate::error::Result;
use crate::scene::Scene;
use crate::system::WallLoad;
use serde::Serialize;
use std::path::Path;

#[derive(Debug, Clone, Serialize)]
pub struct StepResult {
    pub step: usize,
    pub loads: Vec<WallLoadOut>,
    pub increments: Vec<IncrementReport>,
    pub summary: BedSummary,
    pub wall_time_s: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct WallLoadOut {
    pub wall: String,
    pub displacement_m: f64,
    pub temperature_k: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct RunResult {
    pub dimension: usize,
    pub particles: usize,
    pub initial_packing_fraction: f64,
    pub rattler_temperature: &'static str,
    pub steps: Vec<StepResult>,
    pub converged: bool,
    pub error: Option<String>,
    pub final_particles: Vec<ParticleOut>,
}

#[derive(Debug, Clone, Serialize)]
pub struct ParticleOut {
    pub position_m: Vec<f64>,
    pub radius_m: f64,
    pub temperature_k: f64,
    pub rattler: bool,
}

pub const RATTLER_TEMPERATURE_RULE: &str = "mean of non-rattler neighbours within 0.4 R_min; unchanged if none";

/// Runs the load path; `each` is called after every load step (VTK, pictures).
pub fn run<const D: usize>(scene: &Scene, mut each: impl FnMut(usize, &Bed<D>)) -> Result<(Bed<D>, RunResult)> {
    let mut bed = scene.bed::<D>()?;
    let box_size = scene.packing::<D>()?.box_size;
    let path = scene.load_path::<D>(&box_size);
    let phi0 = crate::analysis::summarize(&bed).packing_fraction;
    let mut steps = Vec::new();
    let mut error = None;
    for (k, (to, inc)) in path.iter().enumerate() {
        let t0 = std::time::Instant::now();
        match bed.advance(to, *inc, 8) {
            Ok(increments) => {
                steps.push(step_result(&bed, k + 1, to, increments, t0.elapsed().as_secs_f64()));
                each(k + 1, &bed);
            }
            Err(e) => {
                error = Some(format!("load step {}: {e}", k + 1));
                break;
            }
        }
    }
    let pos = bed.positions();
    let radii = bed.radii();
    let final_particles = (0..bed.n_particles())
        .map(|i| ParticleOut {
            position_m: pos[i].iter().copied().collect(),
            radius_m: radii[i],
            temperature_k: bed.state.temperatures_k[i],
            rattler: bed.rattler[i],
        })
        .collect();
    let res = RunResult {
        dimension: D,
        particles: bed.n_particles(),
        initial_packing_fraction: phi0,
        rattler_temperature: RATTLER_TEMPERATURE_RULE,
        converged: error.is_none(),
        steps,
        error,
        final_particles,
    };
    Ok((bed, res))
}

fn step_result<const D: usize>(bed: &Bed<D>, step: usize, to: &[WallLoad], increments: Vec<IncrementReport>, t: f64) -> StepResult {
    StepResult {
        step,
        loads: to
            .iter()
            .zip(&bed.system.walls)
            .map(|(l, w)| WallLoadOut {
                wall: w.name.clone(),
                displacement_m: l.displacement_m,
                temperature_k: l.temperature_k,
            })
            .collect(),
        increments,
        summary: summarize(bed),
        wall_time_s: t,
    }
}

/// VTK and pictures of a step into the given folders.
pub fn write_outputs<const D: usize>(bed: &Bed<D>, step: usize, vtk: Option<&Path>, plot: Option<&Path>) -> anyhow::Result<()> {
    let tag = format!("_{step:03}");
    if let Some(d) = vtk {
        crate::vtk::write(bed, d, &tag)?;
    }
    if let Some(d) = plot {
        std::fs::create_dir_all(d)?;
        super::picture::draw(
            bed,
            &d.join(format!("force_chains{tag}.png")),
            super::picture::Chains::Force,
            &format!("force chains, load step {step}"),
            900,
        )?;
        super::picture::draw(
            bed,
            &d.join(format!("heat_chains{tag}.png")),
            super::picture::Chains::Heat,
            &format!("heat chains, load step {step}"),
            900,
        )?;
    }
    Ok(())
}
