//! `hotpress report tradeoff --out docs/tradeoff`: the speed/accuracy trade
//! of the multiscale chain, measured. For chains of N = 1e3 .. 1e6 at the
//! dissertation's demanding loads, the full chain and the coupled chain
//! (fixed zone sizes and the auto zones at several tolerances) are solved in
//! the same run; each point has its wall time and its errors against the
//! full chain. Writes tradeoff.csv, tradeoff.json, tradeoff.md (tables,
//! including the iterations of each interface scheme) and one
//! error-vs-time plot per load with the Pareto front and the auto choice.
//!
//! Components run in-process here (the chain FMU is not buildable on this
//! branch yet); `hotpress couple --backend fmi` runs the same scheme through FMI.

use crate::atomic_write;
use crate::chain::ChainSpec;
use crate::material::Material;
use crate::multiscale::setup::{self, CaseSpec, ComponentBackend, Errors};
use crate::plot::{self, Chart, Scale, Series};
use anyhow::{Context, Result};
use hotpress_coupler::multiscale::driver::{DriverOptions, Zones};
use hotpress_coupler::multiscale::Scheme;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

#[derive(Debug, Clone, Serialize)]
pub struct Point {
    pub load: String,
    pub n: usize,
    /// "fixed" or "auto".
    pub kind: String,
    pub tolerance: Option<f64>,
    pub scheme: String,
    pub left_particles: usize,
    pub right_particles: usize,
    pub interface_iterations: usize,
    pub wall_time_s: f64,
    pub full_wall_time_s: f64,
    pub speedup: f64,
    /// Thread CPU time of the coupled run and of the full chain (s): the
    /// figure to compare on a loaded machine.
    pub cpu_time_s: f64,
    pub full_cpu_time_s: f64,
    pub speedup_cpu: f64,
    pub errors: Errors,
}

struct Load {
    name: &'static str,
    material: &'static str,
    eps: f64,
    dt: f64,
}

const LOADS: [Load; 4] = [
    Load {
        name: "ss304 eps 0.005 dT 1200 K",
        material: "ss304",
        eps: 0.005,
        dt: 1200.0,
    },
    Load {
        name: "ss304 eps 0.025 dT 1200 K",
        material: "ss304",
        eps: 0.025,
        dt: 1200.0,
    },
    Load {
        name: "teflon eps 0.005 dT 100 K",
        material: "teflon",
        eps: 0.005,
        dt: 100.0,
    },
    Load {
        name: "teflon eps 0.025 dT 100 K",
        material: "teflon",
        eps: 0.025,
        dt: 100.0,
    },
];
const SIZES: [usize; 4] = [1_000, 10_000, 100_000, 1_000_000];
const FIXED: [usize; 6] = [0, 16, 64, 256, 1024, 4096];
const TOLERANCES: [f64; 4] = [0.03, 0.01, 0.003, 0.001];
/// The auto choice marked on the plots (the `hotpress couple` default).
const DEFAULT_TOLERANCE: f64 = 0.01;

fn options(scheme: Scheme, case: &CaseSpec, tol: f64) -> DriverOptions {
    DriverOptions {
        scheme,
        interface_tolerance: (1e-3 * tol).clamp(1e-10, 1e-6),
        max_iterations: 200,
        steps: 1,
        heat_floor_w: case.heat_floor_w(),
    }
}

fn worst(e: &Errors) -> f64 {
    e.stress_rel.max(e.heat_flow_rel)
}

/// The points not dominated in (time, error).
fn pareto(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = points.to_vec();
    p.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut front = Vec::new();
    let mut best = f64::INFINITY;
    for q in p {
        if q.1 < best {
            best = q.1;
            front.push(q);
        }
    }
    front
}

pub fn run(out: &Path) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut points: Vec<Point> = Vec::new();
    let mut failures: Vec<String> = Vec::new();
    for load in &LOADS {
        for &n in &SIZES {
            let spec = ChainSpec::new(Material::preset(load.material)?, n, 3.175e-3);
            let mut case = CaseSpec::new(spec, load.eps, 293.0, 293.0 + load.dt);
            // `hotpress couple`'s default rod (docs/multiscale.md: 100 cells
            // give 2000 cells' stress and heat-flow errors to 4 digits)
            case.rod_cells_max = 100;
            let full = setup::run_full(&case)?;
            let mut push = |kind: &str, tol: Option<f64>, scheme: Scheme, zones: Zones| -> Result<()> {
                let tol_if = tol.unwrap_or(DEFAULT_TOLERANCE);
                let c = match setup::run_coupled(&case, ComponentBackend::InProcess, zones, options(scheme, &case, tol_if)) {
                    Ok(c) => c,
                    // a scheme that fails is a result of the comparison, not an abort
                    Err(e) if scheme != Scheme::Newton => {
                        eprintln!("{} N={n} {kind} {zones:?} {}: failed: {e:#}", load.name, scheme.name());
                        failures.push(format!("{} N={n} {}: {e:#}", load.name, scheme.name()));
                        return Ok(());
                    }
                    Err(e) => return Err(e.context(format!("{} N={n} {kind} {zones:?} {}", load.name, scheme.name()))),
                };
                let e = setup::errors(&case, &c, &full);
                eprintln!(
                    "{} N={n} {kind} {:?} {}: {:.3e} s, error {:.2e}",
                    load.name,
                    zones,
                    scheme.name(),
                    c.wall_time_s,
                    worst(&e)
                );
                points.push(Point {
                    load: load.name.into(),
                    n,
                    kind: kind.into(),
                    tolerance: tol,
                    scheme: scheme.name().into(),
                    left_particles: c.result.left_particles,
                    right_particles: c.result.right_particles,
                    interface_iterations: c.result.interface_iterations,
                    wall_time_s: c.wall_time_s,
                    full_wall_time_s: full.wall_time_s,
                    speedup: full.wall_time_s / c.wall_time_s,
                    cpu_time_s: c.cpu_time_s,
                    full_cpu_time_s: full.cpu_time_s,
                    speedup_cpu: full.cpu_time_s / c.cpu_time_s,
                    errors: e,
                });
                Ok(())
            };
            for &z in &FIXED {
                let z = z.min(n / 4);
                push("fixed", None, Scheme::Newton, Zones::Fixed(z, z))?;
            }
            for &t in &TOLERANCES {
                push("auto", Some(t), Scheme::Newton, Zones::Auto { tolerance: t, start: 16 })?;
            }
            for s in [Scheme::IqnIls, Scheme::GaussSeidelAitken] {
                push(
                    "auto",
                    Some(DEFAULT_TOLERANCE),
                    s,
                    Zones::Auto {
                        tolerance: DEFAULT_TOLERANCE,
                        start: 16,
                    },
                )?;
            }
        }
    }
    write_outputs(out, &points, &failures)
}

fn write_outputs(out: &Path, points: &[Point], failures: &[String]) -> Result<()> {
    let mut csv = String::from("load,n,kind,tolerance,scheme,left_particles,right_particles,interface_iterations,wall_time_s,full_wall_time_s,speedup,cpu_time_s,full_cpu_time_s,speedup_cpu,stress_rel,heat_flow_rel,displacement_max_rel,temperature_max_rel\n");
    for p in points {
        let e = &p.errors;
        writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{:.6e},{:.6e},{:.3},{:.6e},{:.6e},{:.3},{:.4e},{:.4e},{:.4e},{:.4e}",
            p.load,
            p.n,
            p.kind,
            p.tolerance.map_or(String::new(), |t| t.to_string()),
            p.scheme,
            p.left_particles,
            p.right_particles,
            p.interface_iterations,
            p.wall_time_s,
            p.full_wall_time_s,
            p.speedup,
            p.cpu_time_s,
            p.full_cpu_time_s,
            p.speedup_cpu,
            e.stress_rel,
            e.heat_flow_rel,
            e.displacement_max_rel,
            e.temperature_max_rel
        )?;
    }
    atomic_write::write(&out.join("tradeoff.csv"), csv.as_bytes())?;
    atomic_write::write(&out.join("tradeoff.json"), serde_json::to_string_pretty(points)?.as_bytes())?;

    let mut md = String::from("# Speed/accuracy trade of the multiscale chain\n\nWritten by `hotpress report tradeoff --out docs/tradeoff` (components in-process, rod of at most 100 cells as `hotpress couple`; wall and thread CPU times on the machine of the run, all in the same run: on a loaded machine compare the CPU columns). Error = max(stress_rel, heat_flow_rel) against the full chain; displacement error = max |u - u_full| / stroke over the particle centres.\n\n");
    md.push_str("## Auto zones (Newton, tolerance 0.01: the `hotpress couple` default)\n\n| load | N | zones (L,R) | iterations | coupled (s) | full (s) | speedup | coupled CPU (s) | full CPU (s) | speedup (CPU) | stress err | heat err | displ. err |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for p in points
        .iter()
        .filter(|p| p.kind == "auto" && p.tolerance == Some(DEFAULT_TOLERANCE) && p.scheme == "newton")
    {
        let e = &p.errors;
        writeln!(
            md,
            "| {} | {} | {},{} | {} | {:.4} | {:.4} | {:.1} | {:.4} | {:.4} | {:.1} | {:.2e} | {:.2e} | {:.2e} |",
            p.load,
            p.n,
            p.left_particles,
            p.right_particles,
            p.interface_iterations,
            p.wall_time_s,
            p.full_wall_time_s,
            p.speedup,
            p.cpu_time_s,
            p.full_cpu_time_s,
            p.speedup_cpu,
            e.stress_rel,
            e.heat_flow_rel,
            e.displacement_max_rel
        )?;
    }
    md.push_str("\n## Interface schemes (auto, tolerance 0.01)\n\n| load | N | newton it. / s | iqn-ils it. / s | gauss-seidel-aitken it. / s |\n|---|---|---|---|---|\n");
    for load in LOADS.iter().map(|l| l.name) {
        for n in SIZES {
            let f = |s: &str| {
                points
                    .iter()
                    .find(|p| p.load == load && p.n == n && p.kind == "auto" && p.tolerance == Some(DEFAULT_TOLERANCE) && p.scheme == s)
                    .map_or("-".to_string(), |p| format!("{} / {:.4}", p.interface_iterations, p.wall_time_s))
            };
            writeln!(
                md,
                "| {load} | {n} | {} | {} | {} |",
                f("newton"),
                f("iqn-ils"),
                f("gauss-seidel-aitken")
            )?;
        }
    }
    if !failures.is_empty() {
        md.push_str("\nSchemes that failed (\"-\" above):\n\n");
        for f in failures {
            writeln!(md, "- {f}")?;
        }
    }
    md.push_str("\n## Every point\n\n| load | N | kind | tol | scheme | zones | it. | coupled (s) | speedup | stress err | heat err | displ. err | temp. err |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for p in points {
        let e = &p.errors;
        writeln!(
            md,
            "| {} | {} | {} | {} | {} | {},{} | {} | {:.4} | {:.1} | {:.2e} | {:.2e} | {:.2e} | {:.2e} |",
            p.load,
            p.n,
            p.kind,
            p.tolerance.map_or("-".into(), |t| t.to_string()),
            p.scheme,
            p.left_particles,
            p.right_particles,
            p.interface_iterations,
            p.wall_time_s,
            p.speedup,
            e.stress_rel,
            e.heat_flow_rel,
            e.displacement_max_rel,
            e.temperature_max_rel
        )?;
    }
    atomic_write::write(&out.join("tradeoff.md"), md.as_bytes())?;

    for (k, load) in LOADS.iter().enumerate() {
        let mut series = Vec::new();
        for n in SIZES {
            let pts: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| p.load == load.name && p.n == n && p.scheme == "newton")
                .map(|p| (p.wall_time_s, worst(&p.errors).max(1e-9)))
                .collect();
            if pts.is_empty() {
                continue;
            }
            series.push(Series::markers(format!("N = {n:.0e} (coupled points)"), pts.clone()));
            series.push(Series::line(format!("N = {n:.0e} Pareto front"), pareto(&pts)));
            if let Some(f) = points.iter().find(|p| p.load == load.name && p.n == n) {
                series.push(Series::markers(format!("N = {n:.0e} full chain"), vec![(f.full_wall_time_s, 1e-9)]));
            }
        }
        let auto: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.load == load.name && p.kind == "auto" && p.tolerance == Some(DEFAULT_TOLERANCE) && p.scheme == "newton")
            .map(|p| (p.wall_time_s, worst(&p.errors).max(1e-9)))
            .collect();
        series.push(Series::markers("auto choice (tolerance 0.01)", auto));
        let title = format!("error vs wall time: {} (full chain at error 1e-9)", load.name);
        plot::chart(
            &out.join(format!("error_vs_time_{k}.png")),
            &Chart {
                title: &title,
                x_label: "wall time (s)",
                y_label: "max(stress, heat flow) relative error",
                x_scale: Scale::Log,
                y_scale: Scale::Log,
            },
            &series,
        )?;
    }
    Ok(())
}
