//! The cases of the report and how one is run along the stroke.

use super::outcome::{Outcome, Step};
use super::{Options, PAST_JAMMING, T_REF};
use crate::analysis::summarize;
use crate::bed::boundary::BoundaryCondition;
use crate::bed::predictor::Predictor;
use crate::bed::{picture, wall_names, Bed, BedSetup};
use crate::bench::thread_cpu_s;
use crate::material::Material;
use crate::packing::ballistic_deposition::{deposit, DepositionSpec};
use crate::packing::SizeDistribution;
use crate::system::Laws;
use anyhow::Result;
use std::path::Path;

/// The hot wall reaches its temperature here and is held after.
const RAMP_END: f64 = 0.08;
/// A bed not jammed by this strain is reported as a failure.
const MAX_STRAIN: f64 = 0.40;
const R: f64 = 4e-3;

#[derive(Clone)]
pub struct Case {
    pub name: String,
    pub dim: usize,
    /// Floor widths (D - 1 of them).
    pub width_m: Vec<f64>,
    pub sizes: SizeDistribution,
    pub count: usize,
    pub materials: Vec<Material>,
    pub fractions: Vec<f64>,
    pub bc: BoundaryCondition,
    pub t_hot: f64,
    pub seed: u64,
    pub draw: bool,
    /// FIRE first on loaded increments (`Bed::jammed_fire`, the solver's
    /// default); false: the trust region alone, as the 2D page was made.
    pub fire_first: bool,
}

/// The hot wall's temperature at strain `eps` of the report's protocol.
pub fn wall_temperature(t_hot: f64, eps: f64) -> f64 {
    T_REF + (t_hot - T_REF) * (eps / RAMP_END).min(1.0)
}

/// The next strain of the stroke: coarse through the floppy phase, 0.5%
/// steps from 12% and once jammed.
pub fn next_strain(e: f64, jammed: bool) -> f64 {
    if jammed || e >= 0.12 - 1e-9 {
        e + 0.005
    } else if e < RAMP_END - 1e-9 {
        e + 0.04
    } else {
        e + 0.01
    }
}

/// The name of `base`'s case for deposition seed `seed` (seed 1: `base`).
pub(crate) fn tagged(base: &str, seed: u64) -> String {
    if seed == 1 {
        base.to_string()
    } else {
        format!("{base}_seed{seed}")
    }
}

/// The floor side of a cube-shaped 3D deposit of `n` spheres of radius R
/// (a rolling deposit fills ~0.58 of its volume).
pub fn cube_side(n: usize) -> f64 {
    (n as f64 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3) / 0.58).cbrt()
}

pub fn list(o: &Options) -> Vec<Case> {
    let ss = Material::ss304();
    let primary = |name: String, t_hot: f64, seed: u64, draw: bool| Case {
        name,
        dim: 2,
        width_m: vec![0.4],
        sizes: SizeDistribution::Monodisperse { radius_m: R },
        count: 2077,
        materials: vec![ss.clone()],
        fractions: vec![],
        bc: BoundaryCondition::TopHot,
        t_hot,
        seed,
        draw,
        fire_first: false,
    };
    let seeds = if o.quick { 1 } else { o.seeds.max(1) };
    let mut v = Vec::new();
    for seed in 1..=seeds {
        v.push(primary(tagged("primary_athermal", seed), T_REF, seed, seed == 1));
        v.push(primary(tagged("primary_493K", seed), 493.0, seed, seed == 1));
    }
    if o.quick {
        return v;
    }
    v.push(primary("primary_333K".into(), 333.0, 1, false));
    v.push(primary("primary_413K".into(), 413.0, 1, false));
    // The dissertation's bidisperse beds: 4 mm with 8 mm and with 6 mm discs
    // (counts for the same floor and about the same bed height).
    for (name, small, large, count) in [("bidisperse_4_8mm", 1195, 8e-3, 1486), ("bidisperse_4_6mm", 1225, 6e-3, 1760)] {
        v.push(Case {
            name: name.into(),
            sizes: SizeDistribution::Bidisperse {
                small_radius_m: R,
                small_count: small,
                large_radius_m: large,
            },
            count,
            ..primary(String::new(), 493.0, 1, true)
        });
    }
    v.push(Case {
        name: "teflon_ss304_50_50".into(),
        materials: vec![ss.clone(), Material::teflon()],
        fractions: vec![0.5, 0.5],
        ..primary(String::new(), 493.0, 1, true)
    });
    // The four boundary conditions at the dissertation's 393 K (6.6.3).
    for (name, bc) in [
        ("bc1_top_hot", BoundaryCondition::TopHot),
        ("bc2_sides_hot", BoundaryCondition::SidesHot),
        ("bc3_top_bottom_hot", BoundaryCondition::TopBottomHot),
        ("bc4_top_right_move_hot", BoundaryCondition::TopRightMoveHot),
    ] {
        v.push(Case {
            name: name.into(),
            bc,
            ..primary(String::new(), 393.0, 1, true)
        });
    }
    if o.cube > 0 {
        let side = cube_side(o.cube);
        for seed in 1..=o.cube_seeds.max(1) {
            for (base, t_hot) in [("cube3d_athermal", T_REF), ("cube3d_493K", 493.0)] {
                v.push(Case {
                    name: tagged(base, seed),
                    dim: 3,
                    width_m: vec![side, side],
                    count: o.cube,
                    // The trust region alone factorises the 3N x 3N Hessian at
                    // every iteration past jamming: the 2000-sphere cube took
                    // 279-356 s CPU so, the cube of 1e4 did not finish in 85 min;
                    // FIRE first took the 2000 cube's path in 24 s
                    // (examples/cube_protocol.rs, docs/beds.md)
                    fire_first: true,
                    ..primary(String::new(), t_hot, seed, seed == 1)
                });
            }
        }
    }
    if !o.only.is_empty() {
        v.retain(|c| o.only.iter().any(|p| c.name.starts_with(p.as_str())));
    }
    v
}

pub fn run(c: &Case, out: &Path) -> Result<Outcome> {
    match c.dim {
        2 => run_d::<2>(c, out),
        _ => run_d::<3>(c, out),
    }
}

fn run_d<const D: usize>(c: &Case, out: &Path) -> Result<Outcome> {
    let (t0, c0) = (std::time::Instant::now(), thread_cpu_s());
    let p = deposit::<D>(&DepositionSpec {
        count: c.count,
        width_m: c.width_m.clone(),
        sizes: c.sizes.clone(),
        material_fractions: c.fractions.clone(),
        seed: c.seed,
    })?;
    let size: Vec<f64> = p.box_size.iter().copied().collect();
    let setup = BedSetup {
        packing: p,
        materials: c.materials.clone(),
        wall_names: wall_names(D),
        wall_thermal: c.bc.thermal(D, 1e7),
        laws: Laws::default(),
    };
    let mut bed = Bed::<D>::new(setup)?;
    // The report's protocol: every increment from the affine predictor. A
    // floppy bed's path is chaotic, so the extrapolated predictor (the
    // solver's default, ~10% fewer iterations on average) reaches other
    // jammed states; pinned so that the page's figures are reproducible.
    bed.predictor = Predictor::Affine;
    // and, for the 2D cases, the trust region alone on loaded increments,
    // as the page was made: FIRE first (the solver's default since
    // 2026-12-18, 1.5-3x faster past jamming) reaches other jammed states
    // of the same path
    if !c.fire_first {
        bed.jammed_fire = None;
    }
    let phi0 = summarize(&bed).packing_fraction;
    let (mut steps, mut jam, mut error) = (Vec::new(), None, None);
    let mut max_residual = (0.0f64, 0.0f64);
    let mut e: f64 = 0.0;
    loop {
        let next = next_strain(e, jam.is_some());
        if next > MAX_STRAIN + 1e-9 {
            error = Some(format!("not jammed by {:.0}% compaction", 100.0 * MAX_STRAIN));
            break;
        }
        e = next;
        let t = wall_temperature(c.t_hot, e);
        let to = c.bc.loads(&size, e, T_REF, t);
        match bed.advance(&to, 1, 8) {
            Ok(reports) => {
                for r in &reports {
                    max_residual.0 = max_residual.0.max(r.force_residual);
                    max_residual.1 = max_residual.1.max(r.heat_residual);
                }
            }
            Err(err) => {
                error = Some(format!("at strain {e:.3}: {err}"));
                break;
            }
        }
        let mut s = summarize(&bed);
        if !s.jammed {
            // an unjammed state's forces are round-off: their histogram is
            // meaningless (and can hold 1e4 bins); its statistics are kept
            s.force_distribution.bins.clear();
            s.heat_distribution.bins.clear();
        }
        if s.jammed && jam.is_none() {
            jam = Some(e);
        }
        steps.push(Step { eps: e, t_top: t, s });
        if jam.is_some_and(|j| e >= j + PAST_JAMMING - 1e-9) {
            break;
        }
    }
    if c.draw {
        for (chains, what) in [(picture::Chains::Force, "force"), (picture::Chains::Heat, "heat")] {
            picture::draw(
                &bed,
                &out.join(format!("{}_{what}_chains.png", c.name)),
                chains,
                &format!("{}: {what} chains", c.name),
                900,
            )?;
        }
    }
    Ok(Outcome {
        name: c.name.clone(),
        dim: D,
        t_hot: c.t_hot,
        seed: c.seed,
        particles: c.count,
        phi0,
        steps,
        jam,
        cpu_s: thread_cpu_s() - c0,
        wall_s: t0.elapsed().as_secs_f64(),
        max_residual,
        error,
    })
}
