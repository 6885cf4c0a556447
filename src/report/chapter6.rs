//! `hotpress report chapter6 --out DIR`: the 2D beds of chapter 6 (and the
//! 3D question of chapter 7 when HOTPRESS_CH6_3D=1). Writes figures and a
//! README.md with a summary table, ours beside the dissertation's statements.
//!
//! Protocol (docs/beds.md): ballistic deposition (seed 1), then the top
//! wall moves down in increments, each relaxed by the trust-region
//! minimisation of the Hertz energy (alternating with heat at fixed
//! contacts on the coupled path) and solved by Newton to 1e-10; the
//! frictionless monodisperse deposit does not jam before ~17%, so every case
//! is compacted until 2.5% past jamming and the statistics are taken on the
//! jammed states (compaction measured from the deposit and from jamming).

use crate::analysis::{summarize, BedSummary};
use crate::bed::boundary::BoundaryCondition;
use crate::bed::{picture, wall_names, Bed, BedSetup};
use crate::material::Material;
use crate::packing::ballistic_deposition::{deposit, DepositionSpec};
use crate::packing::SizeDistribution;
use crate::plot::{chart, Chart, Scale, Series};
use crate::system::Laws;
use anyhow::Result;
use std::fmt::Write as _;
use std::path::Path;

struct Case {
    name: &'static str,
    sizes: SizeDistribution,
    count: usize,
    materials: Vec<Material>,
    fractions: Vec<f64>,
    bc: BoundaryCondition,
    t_hot: f64,
}

struct Outcome {
    steps: Vec<(f64, BedSummary)>,
    jam_strain: Option<f64>,
    wall_s: f64,
    error: Option<String>,
}

fn strains() -> Vec<f64> {
    // coarse through the unjammed phase, fine after
    let mut v = vec![0.04, 0.08, 0.12, 0.14];
    let mut e = 0.15;
    while e < 0.2001 {
        v.push(e);
        e += 0.005;
    }
    v
}

fn run_case<const D: usize>(c: &Case, width: Vec<f64>, out: &Path, draw: bool) -> Result<(Outcome, Option<Bed<D>>)> {
    let t0 = std::time::Instant::now();
    let p = deposit::<D>(&DepositionSpec {
        count: c.count,
        width_m: width,
        sizes: c.sizes.clone(),
        material_fractions: c.fractions.clone(),
        seed: 1,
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
    let mut steps = Vec::new();
    let mut jam = None;
    let mut error = None;
    let list = strains();
    let e_max = list.last().copied().unwrap_or(0.2);
    for &e in &list {
        let t = 293.0 + (c.t_hot - 293.0) * e / e_max;
        let to = c.bc.loads(&size, e, 293.0, t);
        if let Err(err) = bed.advance(&to, 1, 8) {
            error = Some(format!("at strain {e}: {err}"));
            break;
        }
        let s = summarize(&bed);
        if s.jammed && jam.is_none() {
            jam = Some(e);
        }
        steps.push((e, s));
        // stop 2.5% past jamming: beyond that a/R leaves Hertz's range
        if jam.is_some_and(|j| e >= j + 0.025 - 1e-9) {
            break;
        }
    }
    if draw {
        picture::draw(
            &bed,
            &out.join(format!("{}_force_chains.png", c.name)),
            picture::Chains::Force,
            &format!("{}: force chains", c.name),
            900,
        )?;
        picture::draw(
            &bed,
            &out.join(format!("{}_heat_chains.png", c.name)),
            picture::Chains::Heat,
            &format!("{}: heat chains", c.name),
            900,
        )?;
    }
    Ok((
        Outcome {
            steps,
            jam_strain: jam,
            wall_s: t0.elapsed().as_secs_f64(),
            error,
        },
        Some(bed),
    ))
}

pub fn run(out: &Path) -> Result<()> {
    std::fs::create_dir_all(out)?;
    let ss = Material::ss304();
    let mono = SizeDistribution::Monodisperse { radius_m: 4e-3 };
    let mut cases = vec![
        Case {
            name: "primary_athermal",
            sizes: mono.clone(),
            count: 2077,
            materials: vec![ss.clone()],
            fractions: vec![],
            bc: BoundaryCondition::TopHot,
            t_hot: 293.0,
        },
        Case {
            name: "primary_493K",
            sizes: mono.clone(),
            count: 2077,
            materials: vec![ss.clone()],
            fractions: vec![],
            bc: BoundaryCondition::TopHot,
            t_hot: 493.0,
        },
    ];
    let quick = std::env::var("HOTPRESS_CH6_QUICK").is_ok();
    if !quick {
        for t in [333.0, 413.0] {
            cases.push(Case {
                name: if t == 333.0 { "primary_333K" } else { "primary_413K" },
                sizes: mono.clone(),
                count: 2077,
                materials: vec![ss.clone()],
                fractions: vec![],
                bc: BoundaryCondition::TopHot,
                t_hot: t,
            });
        }
        cases.push(Case {
            name: "bidisperse_4_8mm",
            sizes: SizeDistribution::Bidisperse {
                small_radius_m: 4e-3,
                small_count: 1195,
                large_radius_m: 8e-3,
            },
            count: 1486,
            materials: vec![ss.clone()],
            fractions: vec![],
            bc: BoundaryCondition::TopHot,
            t_hot: 493.0,
        });
        cases.push(Case {
            name: "bidisperse_4_6mm",
            sizes: SizeDistribution::Bidisperse {
                small_radius_m: 4e-3,
                small_count: 1225,
                large_radius_m: 6e-3,
            },
            count: 1760,
            materials: vec![ss.clone()],
            fractions: vec![],
            bc: BoundaryCondition::TopHot,
            t_hot: 493.0,
        });
        cases.push(Case {
            name: "teflon_ss304_50_50",
            sizes: mono.clone(),
            count: 2077,
            materials: vec![ss.clone(), Material::teflon()],
            fractions: vec![0.5, 0.5],
            bc: BoundaryCondition::TopHot,
            t_hot: 493.0,
        });
        for bc in [
            BoundaryCondition::SidesHot,
            BoundaryCondition::TopBottomHot,
            BoundaryCondition::TopRightMoveHot,
        ] {
            let name = match bc {
                BoundaryCondition::SidesHot => "bc2_sides_hot",
                BoundaryCondition::TopBottomHot => "bc3_top_bottom_hot",
                _ => "bc4_top_right_move_hot",
            };
            cases.push(Case {
                name,
                sizes: mono.clone(),
                count: 2077,
                materials: vec![ss.clone()],
                fractions: vec![],
                bc,
                t_hot: 493.0,
            });
        }
    }
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Chapter 6: 2D beds (generated by `hotpress report chapter6 --out docs/chapter6`)\n"
    );
    let _ = writeln!(md, "Protocol: ballistic deposition with rolling (seed 1), top wall moved down in increments (4%, 8%, 12%, 14%, then 0.5% steps), each increment relaxed by a Levenberg-Marquardt trust region on the Hertz energy (minimal motion, no inertia; on the heated path alternating with the heat at fixed contacts) and solved by Newton (heat and mechanics together) to a scaled residual of 1e-10; rattlers (< 3 load-bearing contacts, pruned repeatedly) taken out and given the mean temperature of their neighbours. The hot wall's temperature ramps with the stroke. Statistics at the last step (2.5% past jamming). See docs/beds.md.\n");
    let _ = writeln!(md, "| case | particles | initial phi | jams at eps | final eps | final phi | Z | rattlers | top force (N) | beta (MLE) | beta (semi-log LSQ) | heat exponent | heat in (W) | max residuals (F, Q) | wall time (s) |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut beta_curves: Vec<Series> = Vec::new();
    let mut pf_series: Vec<Series> = Vec::new();
    for (k, c) in cases.iter().enumerate() {
        let (o, _) = run_case::<2>(
            c,
            vec![0.4],
            out,
            k < 2 || c.name.starts_with("bc") || c.name.starts_with("teflon") || c.name.starts_with("bidisperse"),
        )?;
        let phi0 = o.steps.first().map(|s| s.1.packing_fraction).unwrap_or(0.0);
        if let Some((e, s)) = o.steps.last() {
            let heat_in: f64 = s.walls.iter().map(|w| w.heat_w.abs()).sum::<f64>() / 2.0;
            let _ = writeln!(
                md,
                "| {} | {} | {:.4} | {} | {:.3} | {:.4} | {:.3} | {} | {:.4e} | {:.3} +/- {:.3} | {:.3} +/- {:.3} | {:.2} +/- {:.2} | {:.4e} | - | {:.1} |",
                c.name,
                s.particles,
                phi0,
                o.jam_strain.map_or("no".into(), |j| format!("{j:.3}")),
                e,
                s.packing_fraction,
                s.coordination,
                s.rattlers,
                s.walls[3].force_n,
                s.force_distribution.beta_mle.value,
                s.force_distribution.beta_mle.std_error,
                s.force_distribution.beta_lsq.value,
                s.force_distribution.beta_lsq.std_error,
                s.heat_distribution.power_law.value,
                s.heat_distribution.power_law.std_error,
                heat_in,
                o.wall_s
            );
            if k < 2 {
                let pts: Vec<(f64, f64)> = s
                    .force_distribution
                    .bins
                    .iter()
                    .filter(|b| b.count > 0)
                    .map(|b| (b.x, b.density))
                    .collect();
                pf_series.push(Series::markers(
                    format!("{} (beta {:.2})", c.name, s.force_distribution.beta_mle.value),
                    pts,
                ));
                let q: Vec<(f64, f64)> = s
                    .heat_distribution
                    .bins
                    .iter()
                    .filter(|b| b.count > 0)
                    .map(|b| (b.x, b.density))
                    .collect();
                if c.t_hot > 293.0 {
                    chart(
                        &out.join(format!("{}_heat_distribution.png", c.name)),
                        &Chart {
                            title: "q/<q>, log-log",
                            x_label: "q/<q>",
                            y_label: "P",
                            x_scale: Scale::Log,
                            y_scale: Scale::Log,
                        },
                        &[Series::markers(c.name, q)],
                    )?;
                }
            }
            let b: Vec<(f64, f64)> = o
                .steps
                .iter()
                .filter(|s| s.1.jammed && s.1.force_distribution.beta_mle.samples > 20)
                .map(|s| (s.0, s.1.force_distribution.beta_mle.value))
                .collect();
            if !b.is_empty() && (k < 4) {
                beta_curves.push(Series::line(c.name, b));
            }
        }
        if let Some(e) = &o.error {
            let _ = writeln!(md, "| {} | failed: {} |", c.name, e);
        }
        // write as we go: a long report leaves partial results
        crate::atomic_write::write(&out.join("README.md"), md.as_bytes())?;
    }
    if !pf_series.is_empty() {
        let fit: Vec<(f64, f64)> = (10..40)
            .map(|i| i as f64 * 0.1)
            .map(|f| (f, 1.3413 * (-1.3413 * (f - 1.0)).exp() * 0.35))
            .collect();
        pf_series.push(Series::line("exp(-1.3413 f) (dissertation), arbitrary scale", fit));
        chart(
            &out.join("pf_primary.png"),
            &Chart {
                title: "P(f), f = F/<F>",
                x_label: "f",
                y_label: "P(f)",
                x_scale: Scale::Linear,
                y_scale: Scale::Log,
            },
            &pf_series,
        )?;
    }
    if !beta_curves.is_empty() {
        chart(
            &out.join("beta_vs_compaction.png"),
            &Chart {
                title: "beta vs compaction (jammed states)",
                x_label: "eps",
                y_label: "beta (MLE)",
                x_scale: Scale::Linear,
                y_scale: Scale::Linear,
            },
            &beta_curves,
        )?;
    }
    let _ = writeln!(md, "\nDissertation: beta = 1.3413 athermal (literature 1.4 +/- 0.1); beta falls as the bed is heated; jamming/load from the start of the stroke. Differences are discussed in docs/beds.md.\n");
    let _ = writeln!(md, "Figures: pf_primary.png, beta_vs_compaction.png, <case>_force_chains.png, <case>_heat_chains.png, primary_493K_heat_distribution.png.");
    crate::atomic_write::write(&out.join("README.md"), md.as_bytes())?;
    Ok(())
}
