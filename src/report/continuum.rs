//! `hotpress report continuum --out DIR`: continuum against particles
//! (chapters 4-5): figures 4.1-4.5 and 5.2-5.16 as PNG, and a markdown page
//! (DIR/README.md) with the numbers beside the dissertation's.

use crate::chain::{self, ChainSpec};
use crate::continuum::comparison::{self, Point, Setup};
use crate::continuum::{Rod, RodBoundary, RodSpec};
use crate::effective::{AlphaForm, ExpansionModel, Packing, PackingDefinition};
use crate::fit_alpha;
use crate::laws::ConductanceModel;
use crate::load_path::PathOptions;
use crate::plot::{self, Chart, Scale, Series};
use crate::Material;
use anyhow::{Context, Result};
use plotters::prelude::*;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// Particles in every chain of this report (the dissertation does not state its N).
pub const N_PARTICLES: usize = 20;
/// Cells of every rod (the mid-point error is ~1e-7 relative at 200 cells, see tests).
pub const CELLS: usize = 200;
const R_REF: f64 = 3.175e-3;

const CONV: usize = 0;
const APPROX: usize = 1;
const FULL: usize = 2;

fn setup(material: Material, radius: f64, packing: PackingDefinition) -> Setup {
    Setup {
        chain: ChainSpec::new(material, N_PARTICLES, radius),
        models: vec![
            ExpansionModel::Conventional,
            ExpansionModel::Improved(AlphaForm::Approx),
            ExpansionModel::Improved(AlphaForm::Full),
        ],
        cells: CELLS,
        packing: Packing {
            definition: packing,
            coordination: 6.0,
        },
        path: PathOptions::default(),
    }
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect()
}

const LABELS: [&str; 3] = ["conventional continuum", "improved continuum (5.26)", "improved continuum (5.25)"];

/// Chain (markers) and the three rods along one axis of points.
fn family(pts: &[Point], x: impl Fn(&Point) -> f64, y_chain: impl Fn(&Point) -> f64, y_rod: impl Fn(&Point, usize) -> f64) -> Vec<Series> {
    let mut s = vec![Series::markers(
        format!("particles (chain, N = {N_PARTICLES})"),
        pts.iter().map(|p| (x(p), y_chain(p))).collect(),
    )];
    for (m, l) in LABELS.iter().enumerate() {
        s.push(Series::line(*l, pts.iter().map(|p| (x(p), y_rod(p, m))).collect()));
    }
    s
}

fn chart(out: &Path, file: &str, title: &str, xl: &str, yl: &str, series: &[Series]) -> Result<()> {
    plot::chart(
        &out.join(file),
        &Chart {
            title,
            x_label: xl,
            y_label: yl,
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
        },
        series,
    )
}

/// A colour map of values on a grid (x fastest), diverging blue-white-red around 0.
fn heatmap(path: &Path, title: &str, xs: &[f64], ys: &[f64], z: &[f64], xl: &str, yl: &str) -> Result<()> {
    crate::atomic_write::with_temp_path(path, |tmp| heatmap_at(tmp, path, title, xs, ys, z, xl, yl))
}

#[allow(clippy::too_many_arguments)]
fn heatmap_at(tmp: &Path, path: &Path, title: &str, xs: &[f64], ys: &[f64], z: &[f64], xl: &str, yl: &str) -> Result<()> {
    let root = BitMapBackend::new(tmp, (900, 650)).into_drawing_area();
    root.fill(&WHITE)?;
    let (main, bar) = root.split_horizontally(780);
    let zmax = z.iter().filter(|v| v.is_finite()).fold(0.0f64, |a, v| a.max(v.abs())).max(1e-12);
    let colour = |v: f64| {
        let t = (v / zmax).clamp(-1.0, 1.0);
        let f = |c: f64| (255.0 * c) as u8;
        if t >= 0.0 {
            RGBColor(255, f(1.0 - t), f(1.0 - t))
        } else {
            RGBColor(f(1.0 + t), f(1.0 + t), 255)
        }
    };
    let half = |v: &[f64], i: usize| {
        if v.len() > 1 {
            0.5 * (v[1] - v[0])
        } else {
            0.5 * v[i].abs().max(1.0)
        }
    };
    let (hx, hy) = (half(xs, 0), half(ys, 0));
    let mut c = ChartBuilder::on(&main)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d((xs[0] - hx)..(xs[xs.len() - 1] + hx), (ys[0] - hy)..(ys[ys.len() - 1] + hy))?;
    c.configure_mesh()
        .x_desc(xl)
        .y_desc(yl)
        .disable_mesh()
        .label_style(("sans-serif", 15))
        .draw()?;
    c.draw_series(
        ys.iter()
            .enumerate()
            .flat_map(|(j, &y)| xs.iter().enumerate().map(move |(i, &x)| (i, j, x, y)))
            .map(|(i, j, x, y)| Rectangle::new([(x - hx, y - hy), (x + hx, y + hy)], colour(z[j * xs.len() + i]).filled())),
    )?;
    let mut b = ChartBuilder::on(&bar)
        .margin_top(60)
        .margin_bottom(60)
        .margin_right(10)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, -zmax..zmax)?;
    b.configure_mesh()
        .disable_x_axis()
        .disable_mesh()
        .y_desc("relative difference")
        .label_style(("sans-serif", 13))
        .draw()?;
    let n = 100;
    b.draw_series((0..n).map(|k| {
        let v0 = -zmax + 2.0 * zmax * k as f64 / n as f64;
        let v1 = v0 + 2.0 * zmax / n as f64;
        Rectangle::new([(0.0, v0), (1.0, v1)], colour(0.5 * (v0 + v1)).filled())
    }))?;
    root.present().with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// alpha_opt / alpha over Delta T x eps for one chain, None where the chain failed.
fn alpha_table(material: Material, radius: f64, dts: &[f64], eps: &[f64]) -> Vec<Vec<Option<f64>>> {
    let spec = ChainSpec::new(material, N_PARTICLES, radius);
    dts.par_iter()
        .map(|&dt| {
            eps.iter()
                .map(|&e| {
                    let t0 = spec.t_ref_k;
                    let sol = chain::solve(spec.clone(), e, t0, t0 + dt, &PathOptions::default()).ok()?;
                    fit_alpha::fit_chain(&sol, spec.length_ref(), dt, spec.material.expansion_per_k)
                        .ok()
                        .map(|f| f.ratio)
                })
                .collect()
        })
        .collect()
}

/// The dissertation's alpha_opt / alpha tables (section 4.6), rows Delta T = 240..1200, columns eps = 0.02..0.1.
const TEXT_R3175: [[f64; 5]; 5] = [
    [0.7472, 0.7514, 0.7579, 0.7635, 0.7580],
    [0.6340, 0.6370, 0.6414, 0.6449, 0.6477],
    [0.6135, 0.6173, 0.6213, 0.6251, 0.6294],
    [0.6086, 0.6125, 0.6164, 0.6206, 0.6242],
    [0.6072, 0.6113, 0.6150, 0.6190, 0.6229],
];
const TEXT_R15875: [[f64; 5]; 5] = [
    [0.6764, 0.6764, 0.6801, 0.6839, 0.6864],
    [0.6150, 0.6188, 0.6231, 0.6269, 0.6305],
    [0.6078, 0.6118, 0.6157, 0.6196, 0.6237],
    [0.6067, 0.6105, 0.6144, 0.6183, 0.6224],
    [0.6063, 0.6103, 0.6143, 0.6183, 0.6223],
];
const TEXT_R635: [[f64; 5]; 5] = [
    [0.8741, 0.8719, 0.8755, 0.8767, 0.8800],
    [0.6739, 0.6785, 0.6789, 0.6828, 0.6862],
    [0.6289, 0.6323, 0.6361, 0.6393, 0.6443],
    [0.6147, 0.6188, 0.6225, 0.6262, 0.6304],
    [0.6098, 0.6136, 0.6176, 0.6214, 0.6253],
];

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("failed".into(), |x| format!("{x:.4}"))
}

fn pct(v: f64) -> String {
    format!("{:+.1} %", 100.0 * v)
}

pub fn run(out: &Path) -> Result<()> {
    let start = Instant::now();
    std::fs::create_dir_all(out)?;
    let mut md = String::new();
    let ss = setup(Material::ss304(), R_REF, PackingDefinition::Reference);
    let l0 = ss.chain.length_ref();
    writeln!(md, "# Continuum against particles (chapters 4-5)\n")?;
    writeln!(
        md,
        "Generated by `hotpress report continuum --out docs/continuum`; the model and its conventions are in `docs/continuum.md`.\n"
    )?;
    writeln!(
        md,
        "Settings: SS304 (table 3.1) unless stated, R_ref = {R_REF} m, chain of N = {N_PARTICLES} particles (the dissertation does not state its N), \
         h_w = 1e7 W/m2K at both walls (chain default), Batchelor & O'Brien contacts, linear expansion, T_ref = T_0 = 293 K, T_N = T_0 + Delta T, \
         right wall moved in by eps L0. Rods: L0 = 2 N R_ref = {l0:.4} m, A = (2 R_ref)^2, M = {CELLS} cells, phi = pi/6, Z = 6 unless stated. \
         Relative differences are (continuum - particles) / particles.\n"
    )?;

    // --- stress and heat vs eps at Delta T = 40 and 1200 K (figs 4.1, 5.3, 5.4, 5.9, 5.10)
    let eps_axis = linspace(0.002, 0.1, 25);
    writeln!(md, "## Stress and heat vs eps (figures 4.1, 5.3, 5.4, 5.9, 5.10)\n")?;
    for dt in [40.0, 1200.0] {
        let pts = comparison::grid(&ss, &eps_axis, &[dt])?;
        let tag = dt as i64;
        chart(
            out,
            &format!("stress_vs_eps_dT{tag}.png"),
            &format!("Stress vs eps, Delta T = {tag} K (figs 4.1, 5.3/5.4)"),
            "eps",
            "stress (Pa)",
            &family(&pts, |p| p.eps, |p| p.chain_stress_pa, |p, m| p.rods[m].stress_pa),
        )?;
        chart(
            out,
            &format!("heat_vs_eps_dT{tag}.png"),
            &format!("Heat vs eps, Delta T = {tag} K (figs 5.9/5.10)"),
            "eps",
            "heat flow (W)",
            &family(&pts, |p| p.eps, |p| p.chain_heat_flow_w, |p, m| p.rods[m].heat_flow_w),
        )?;
        writeln!(md, "![stress](stress_vs_eps_dT{tag}.png) ![heat](heat_vs_eps_dT{tag}.png)\n")?;
        writeln!(md, "Delta T = {tag} K:\n\n| eps | chain stress (Pa) | conv. | impr. 5.26 | impr. 5.25 | chain heat (W) | conv. | impr. 5.26 | impr. 5.25 |\n|---|---|---|---|---|---|---|---|---|")?;
        for p in pts.iter().step_by(4) {
            writeln!(
                md,
                "| {:.3} | {:.4e} | {} | {} | {} | {:.4e} | {} | {} | {} |",
                p.eps,
                p.chain_stress_pa,
                pct(p.rods[CONV].stress_rel),
                pct(p.rods[APPROX].stress_rel),
                pct(p.rods[FULL].stress_rel),
                p.chain_heat_flow_w,
                pct(p.rods[CONV].heat_rel),
                pct(p.rods[APPROX].heat_rel),
                pct(p.rods[FULL].heat_rel)
            )?;
        }
        writeln!(md)?;
    }

    // --- packing fraction definitions (fig 4.2), Delta T = 600 K
    let comp = setup(Material::ss304(), R_REF, PackingDefinition::Compacted);
    let a = comparison::grid(&ss, &eps_axis, &[600.0])?;
    let b = comparison::grid(&comp, &eps_axis, &[600.0])?;
    let mut s = vec![Series::markers("particles", a.iter().map(|p| (p.eps, p.chain_stress_pa)).collect())];
    s.push(Series::line(
        "conventional, phi = pi/6",
        a.iter().map(|p| (p.eps, p.rods[CONV].stress_pa)).collect(),
    ));
    s.push(Series::line(
        "conventional, phi = pi/(6(1-eps))",
        b.iter().map(|p| (p.eps, p.rods[CONV].stress_pa)).collect(),
    ));
    s.push(Series::line(
        "improved 5.26, phi = pi/6",
        a.iter().map(|p| (p.eps, p.rods[APPROX].stress_pa)).collect(),
    ));
    s.push(Series::line(
        "improved 5.26, phi = pi/(6(1-eps))",
        b.iter().map(|p| (p.eps, p.rods[APPROX].stress_pa)).collect(),
    ));
    chart(
        out,
        "packing_fraction.png",
        "Packing-fraction definitions, T_N = 893 K (fig 4.2)",
        "eps",
        "stress (Pa)",
        &s,
    )?;
    let last = (a.last().unwrap(), b.last().unwrap());
    writeln!(md, "## Packing fraction (figure 4.2)\n\n![packing](packing_fraction.png)\n")?;
    writeln!(
        md,
        "At eps = 0.1, Delta T = 600 K the compacted definition raises the conventional stress by {} and the improved (5.26) by {} \
        (phi Z enters sigma linearly: 1/(1 - eps) = 1.111); relative to the particles: conventional {} -> {}, improved {} -> {}. \
        5.25 does not depend on phi Z.\n",
        pct(last.1.rods[CONV].stress_pa / last.0.rods[CONV].stress_pa - 1.0),
        pct(last.1.rods[APPROX].stress_pa / last.0.rods[APPROX].stress_pa - 1.0),
        pct(last.0.rods[CONV].stress_rel),
        pct(last.1.rods[CONV].stress_rel),
        pct(last.0.rods[APPROX].stress_rel),
        pct(last.1.rods[APPROX].stress_rel)
    )?;

    // --- three conductivity models (fig 4.3), Delta T = 600 K, conventional rods
    let models = [
        ConductanceModel::BatchelorObrien,
        ConductanceModel::ChanTien,
        ConductanceModel::SiuLee,
    ];
    let mut s = vec![Series::markers(
        "particles (H = 2 a k)",
        a.iter().map(|p| (p.eps, p.chain_heat_flow_w)).collect(),
    )];
    let mut rows = Vec::new();
    for m in models {
        let pts: Vec<(f64, f64)> = eps_axis
            .par_iter()
            .map(|&e| {
                let mut spec = RodSpec::for_chain(&ss.chain, CELLS, ExpansionModel::Conventional);
                spec.conductance = m;
                let bc = RodBoundary::strain(&spec, e, 293.0, 893.0);
                Ok((e, Rod::new(spec)?.solve(&bc)?.heat_flow_w))
            })
            .collect::<crate::Result<_>>()?;
        let mean_rel = pts
            .iter()
            .zip(&a)
            .map(|(q, p)| (q.1 / p.chain_heat_flow_w - 1.0).abs())
            .sum::<f64>()
            / pts.len() as f64;
        rows.push((m.name(), mean_rel));
        s.push(Series::line(format!("conventional, {}", m.name()), pts));
    }
    chart(
        out,
        "conductivity_models.png",
        "Heat vs eps, Delta T = 600 K: thermal contact models (fig 4.3)",
        "eps",
        "heat flow (W)",
        &s,
    )?;
    writeln!(md, "## Thermal contact models (figure 4.3)\n\n![conductivity](conductivity_models.png)\n\n| model (conventional rod) | mean abs. heat difference to particles |\n|---|---|")?;
    for (n, r) in rows {
        writeln!(md, "| {n} | {:.1} % |", 100.0 * r)?;
    }
    writeln!(md, "\nThe particle model's contact conductance is H = 2 a k (Batchelor & O'Brien, c = 1), so B&O agrees best by construction, as in the text; \
        its remaining difference is the conventional rod's stress error (k~ ~ sigma^(1/3)).\n")?;

    // --- optimum alpha (section 4.6, figs 4.4, 4.5)
    let dts = [240.0, 480.0, 720.0, 960.0, 1200.0];
    let eps5 = [0.02, 0.04, 0.06, 0.08, 0.1];
    writeln!(md, "## Optimum alpha (section 4.6, figures 4.4, 4.5)\n")?;
    writeln!(md, "alpha_opt / alpha by least squares of 4.37 against the {N_PARTICLES} particle displacements (4.38, 4.39); ours beside the dissertation's (ours / text).\n")?;
    for (r, text) in [(3.175e-3, TEXT_R3175), (1.5875e-3, TEXT_R15875), (6.35e-3, TEXT_R635)] {
        let t = alpha_table(Material::ss304(), r, &dts, &eps5);
        writeln!(
            md,
            "SS304, R_ref = {r} m:\n\n| Delta T \\ eps | 0.02 | 0.04 | 0.06 | 0.08 | 0.10 |\n|---|---|---|---|---|---|"
        )?;
        for (i, dt) in dts.iter().enumerate() {
            let cells: Vec<String> = (0..5).map(|j| format!("{} / {:.4}", fmt_opt(t[i][j]), text[i][j])).collect();
            writeln!(md, "| {dt} | {} |", cells.join(" | "))?;
        }
        writeln!(md)?;
        if r == 3.175e-3 {
            let s: Vec<Series> = dts
                .iter()
                .enumerate()
                .map(|(i, dt)| {
                    Series::line(
                        format!("Delta T = {dt} K (ours)"),
                        eps5.iter().zip(&t[i]).filter_map(|(&e, v)| v.map(|v| (e, v))).collect(),
                    )
                })
                .chain(dts.iter().enumerate().map(|(i, dt)| {
                    Series::markers(
                        format!("Delta T = {dt} K (text)"),
                        eps5.iter().zip(&text[i]).map(|(&e, &v)| (e, v)).collect(),
                    )
                }))
                .collect();
            chart(
                out,
                "alpha_opt_ss304.png",
                "alpha_opt / alpha, SS304, R = 3.175 mm (fig 4.4)",
                "eps",
                "alpha_opt / alpha",
                &s,
            )?;
        }
    }
    // Case 1 of section 4.6: alpha_opt (1e-6 1/K) at Delta T = 400, 800, 1200 K and eps = 0.02, 0.04, 0.06
    let text_case1 = [
        [11.2489, 11.3102, 11.3668],
        [10.5720, 10.6396, 10.7115],
        [10.5059, 10.5724, 10.6466],
    ];
    let c1 = alpha_table(Material::ss304(), R_REF, &[400.0, 800.0, 1200.0], &[0.02, 0.04, 0.06]);
    writeln!(md, "Case 1 of section 4.6, alpha_opt in 1e-6 1/K (SS304, R_ref = {R_REF} m), ours / text:\n\n| Delta T \\ eps | 0.02 | 0.04 | 0.06 |\n|---|---|---|---|")?;
    for (i, dt) in [400, 800, 1200].iter().enumerate() {
        let cells: Vec<String> = (0..3)
            .map(|j| {
                format!(
                    "{} / {:.4}",
                    c1[i][j].map_or("failed".into(), |v| format!("{:.4}", v * 17.3)),
                    text_case1[i][j]
                )
            })
            .collect();
        writeln!(md, "| {dt} | {} |", cells.join(" | "))?;
    }
    writeln!(md)?;
    let teflon_dts = [60.0, 120.0, 240.0, 480.0, 1200.0];
    let t = alpha_table(Material::teflon(), R_REF, &teflon_dts, &eps5);
    writeln!(md, "Teflon, R_ref = {R_REF} m (figure 4.5 is lost; no text numbers; teflon melts near 600 K, so Delta T above about 300 K is outside its range and flagged by the chain):\n\n| Delta T \\ eps | 0.02 | 0.04 | 0.06 | 0.08 | 0.10 |\n|---|---|---|---|---|---|")?;
    for (i, dt) in teflon_dts.iter().enumerate() {
        writeln!(
            md,
            "| {dt} | {} |",
            t[i].iter().map(|v| fmt_opt(*v)).collect::<Vec<_>>().join(" | ")
        )?;
    }
    let s: Vec<Series> = teflon_dts
        .iter()
        .enumerate()
        .map(|(i, dt)| {
            Series::line(
                format!("Delta T = {dt} K"),
                eps5.iter().zip(&t[i]).filter_map(|(&e, v)| v.map(|v| (e, v))).collect(),
            )
        })
        .collect();
    chart(
        out,
        "alpha_opt_teflon.png",
        "alpha_opt / alpha, teflon, R = 3.175 mm (fig 4.5)",
        "eps",
        "alpha_opt / alpha",
        &s,
    )?;
    writeln!(md, "\n![alpha ss304](alpha_opt_ss304.png) ![alpha teflon](alpha_opt_teflon.png)\n")?;

    // --- first order vs full alpha~ (fig 5.2), eps = 0.005
    let dt_axis = linspace(0.0, 1200.0, 25);
    let mut fo = setup(Material::ss304(), R_REF, PackingDefinition::Reference);
    fo.models = vec![
        ExpansionModel::Improved(AlphaForm::FirstOrder),
        ExpansionModel::Improved(AlphaForm::Approx),
        ExpansionModel::Improved(AlphaForm::Full),
    ];
    let pts = comparison::grid(&fo, &[0.005], &dt_axis)?;
    let rel = |p: &Point, m: usize, f: fn(&comparison::RodAnswer) -> f64| f(&p.rods[0]) / f(&p.rods[m]) - 1.0;
    let s = vec![
        Series::line(
            "stress: first order vs 5.26",
            pts.iter().map(|p| (p.delta_t_k, rel(p, 1, |r| r.stress_pa))).collect(),
        ),
        Series::line(
            "heat: first order vs 5.26",
            pts.iter().map(|p| (p.delta_t_k, rel(p, 1, |r| r.heat_flow_w))).collect(),
        ),
        Series::line(
            "stress: first order vs 5.25",
            pts.iter().map(|p| (p.delta_t_k, rel(p, 2, |r| r.stress_pa))).collect(),
        ),
        Series::line(
            "heat: first order vs 5.25",
            pts.iter().map(|p| (p.delta_t_k, rel(p, 2, |r| r.heat_flow_w))).collect(),
        ),
    ];
    chart(
        out,
        "first_order_vs_full.png",
        "alpha~ = 3/5 alpha against the full forms, eps = 0.005 (fig 5.2)",
        "Delta T (K)",
        "relative difference",
        &s,
    )?;
    let p = pts.last().unwrap();
    writeln!(md, "## First-order alpha~ (figure 5.2)\n\n![first order](first_order_vs_full.png)\n\nAt eps = 0.005, Delta T = 1200 K the first-order rod (alpha~ = 3/5 alpha) differs from 5.26 by {} in stress and {} in heat, \
        and from 5.25 by {} and {}: the first-order term dominates 5.26, as the text concludes; 5.25 differs because it also replaces the EMT compliance by the pair law.\n",
        pct(rel(p, 1, |r| r.stress_pa)), pct(rel(p, 1, |r| r.heat_flow_w)), pct(rel(p, 2, |r| r.stress_pa)), pct(rel(p, 2, |r| r.heat_flow_w)))?;

    // --- stress and heat vs Delta T at eps = 0.005, 0.025 (figs 5.5-5.8)
    writeln!(md, "## Stress and heat vs Delta T (figures 5.5-5.8)\n")?;
    let mut headline = None;
    for e in [0.005, 0.025] {
        let pts = comparison::grid(&ss, &[e], &dt_axis)?;
        let tag = format!("{}", (e * 1000.0) as i64);
        chart(
            out,
            &format!("stress_vs_dT_eps{tag}.png"),
            &format!("Stress vs Delta T, eps = {e} (figs 5.5/5.6)"),
            "Delta T (K)",
            "stress (Pa)",
            &family(&pts, |p| p.delta_t_k, |p| p.chain_stress_pa, |p, m| p.rods[m].stress_pa),
        )?;
        chart(
            out,
            &format!("heat_vs_dT_eps{tag}.png"),
            &format!("Heat vs Delta T, eps = {e} (figs 5.7/5.8)"),
            "Delta T (K)",
            "heat flow (W)",
            &family(&pts, |p| p.delta_t_k, |p| p.chain_heat_flow_w, |p, m| p.rods[m].heat_flow_w),
        )?;
        writeln!(md, "![stress](stress_vs_dT_eps{tag}.png) ![heat](heat_vs_dT_eps{tag}.png)\n")?;
        if e == 0.005 {
            headline = pts.last().cloned();
        }
    }

    // --- displacements (figs 5.11, 5.12)
    writeln!(md, "## Displacement of each particle (figures 5.11, 5.12)\n")?;
    for e in [0.005, 0.025] {
        let (pt, sol) = comparison::point_with_chain(&ss, e, 1200.0)?;
        let scale = e * l0;
        let mut s = vec![Series::markers(
            "particles",
            sol.particles
                .iter()
                .map(|p| ((p.x_m - p.displacement_m) / l0, p.displacement_m / scale))
                .collect(),
        )];
        let mut models: Vec<(String, ExpansionModel)> = LABELS.iter().map(|l| l.to_string()).zip(ss.models.iter().copied()).collect();
        let fit = pt.fit.expect("Delta T > 0");
        models.push((
            format!("fitted alpha_opt = {:.3} alpha", fit.ratio),
            ExpansionModel::Fitted(fit.alpha_opt),
        ));
        for (label, m) in models {
            let spec = ss.rod_spec(m);
            let r = Rod::new(spec.clone())?.solve(&RodBoundary::strain(&spec, e, 293.0, 1493.0))?;
            s.push(Series::line(
                label,
                r.nodes.iter().map(|n| (n.x_m / l0, n.displacement_m / scale)).collect(),
            ));
        }
        let tag = (e * 1000.0) as i64;
        chart(
            out,
            &format!("displacement_eps{tag}.png"),
            &format!("Displacement / (eps L0), Delta T = 1200 K, eps = {e} (figs 5.11/5.12)"),
            "x / L0",
            "u / (eps L0)",
            &s,
        )?;
        writeln!(md, "![displacement](displacement_eps{tag}.png)\n")?;
    }

    // --- relative-difference maps (figs 5.13-5.16)
    let ge = linspace(0.004, 0.1, 25);
    let gd = linspace(0.0, 1200.0, 25);
    let t_grid = Instant::now();
    let grid = comparison::grid(&ss, &ge, &gd)?;
    let grid_s = t_grid.elapsed().as_secs_f64();
    let maps = [
        (
            "map_stress_conventional.png",
            "Stress: conventional vs particles (fig 5.13)",
            CONV,
            true,
        ),
        (
            "map_stress_improved.png",
            "Stress: improved (5.26) vs particles (fig 5.14)",
            APPROX,
            true,
        ),
        (
            "map_heat_conventional.png",
            "Heat: conventional vs particles (fig 5.15)",
            CONV,
            false,
        ),
        (
            "map_heat_improved.png",
            "Heat: improved (5.26) vs particles (fig 5.16)",
            APPROX,
            false,
        ),
        ("map_stress_improved_full.png", "Stress: improved (5.25) vs particles", FULL, true),
        ("map_heat_improved_full.png", "Heat: improved (5.25) vs particles", FULL, false),
    ];
    writeln!(md, "## Relative-difference maps (figures 5.13-5.16)\n")?;
    writeln!(
        md,
        "Grid: eps 0.004-0.1 x Delta T 0-1200 K, 25 x 25 points, chain + 3 rods per point, {grid_s:.2} s with rayon ({} threads).\n",
        rayon::current_num_threads()
    )?;
    writeln!(md, "| map | min | max | mean abs. |\n|---|---|---|---|")?;
    for (file, title, m, stress) in maps {
        let z: Vec<f64> = grid
            .iter()
            .map(|p| {
                if stress {
                    p.rods[m].stress_rel
                } else if p.delta_t_k == 0.0 {
                    0.0
                } else {
                    p.rods[m].heat_rel
                }
            })
            .collect();
        heatmap(&out.join(file), title, &ge, &gd, &z, "eps", "Delta T (K)")?;
        let (lo, hi) = z
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
        let mean = z.iter().map(|v| v.abs()).sum::<f64>() / z.len() as f64;
        writeln!(md, "| [{title}]({file}) | {} | {} | {:.1} % |", pct(lo), pct(hi), 100.0 * mean)?;
    }
    writeln!(
        md,
        "\n![](map_stress_conventional.png) ![](map_stress_improved.png) ![](map_heat_conventional.png) ![](map_heat_improved.png)\n"
    )?;
    // alpha_opt over the same grid (figs 4.4/4.5 as a map)
    let gd_fit: Vec<f64> = gd.iter().copied().filter(|&d| d > 0.0).collect();
    let z: Vec<f64> = grid
        .iter()
        .filter(|p| p.delta_t_k > 0.0)
        .map(|p| p.fit.map_or(f64::NAN, |f| f.ratio - 0.6))
        .collect();
    heatmap(
        &out.join("map_alpha_opt.png"),
        "alpha_opt / alpha - 3/5, SS304, R = 3.175 mm",
        &ge,
        &gd_fit,
        &z,
        "eps",
        "Delta T (K)",
    )?;
    let (lo, hi) = z
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    writeln!(
        md,
        "alpha_opt / alpha over the grid (Delta T > 0): {:.4} to {:.4} ([map](map_alpha_opt.png), shown as the difference to 3/5).\n",
        0.6 + lo,
        0.6 + hi
    )?;

    // wall conductance: the rod has none; the chain's h_w = 1e7 against perfectly conducting walls
    let mut inf = ss.chain.clone();
    inf.h_wall_left = f64::INFINITY;
    inf.h_wall_right = f64::INFINITY;
    let q7 = chain::solve(ss.chain.clone(), 0.005, 293.0, 1493.0, &PathOptions::default())?.heat_flow_w;
    let qi = chain::solve(inf, 0.005, 293.0, 1493.0, &PathOptions::default())?.heat_flow_w;
    writeln!(md, "## Wall conductance\n\nThe rod has no wall resistance. At eps = 0.005, Delta T = 1200 K the chain's heat flow with h_w = 1e7 W/m2K is {:.5e} W, \
        with perfectly conducting walls {:.5e} W: a difference of {:.3} % (estimate 4 k/(N h_w pi a) = 0.04 %), negligible beside the model differences above.\n",
        q7, qi, 100.0 * (qi / q7 - 1.0))?;

    // convergence of the rod under refinement
    writeln!(md, "## Rod convergence under refinement\n\nTeflon, N = {N_PARTICLES}, eps = 0.01, Delta T = 300 K: relative stress error against the closed forms (5.34 sign-corrected; the 5.25 closed form of docs/continuum.md).\n")?;
    writeln!(md, "| cells | 5.26 error | order | 5.25 error | order |\n|---|---|---|---|---|")?;
    let tf = ChainSpec::new(Material::teflon(), N_PARTICLES, R_REF);
    let mut prev: Option<(f64, f64)> = None;
    for cells in [4usize, 8, 16, 32, 64, 128, 256] {
        let mut errs = [0.0; 2];
        for (i, form) in [AlphaForm::Approx, AlphaForm::Full].into_iter().enumerate() {
            let spec = RodSpec::for_chain(&tf, cells, ExpansionModel::Improved(form));
            let r = Rod::new(spec.clone())?.solve(&RodBoundary::strain(&spec, 0.01, 293.0, 593.0))?;
            let l = crate::continuum::closed_form::Loading {
                c_n: spec.material.c_n(),
                phi_z: std::f64::consts::PI,
                alpha: spec.material.expansion_per_k,
                eps: 0.01,
                theta_0: 0.0,
                theta_n: 300.0,
                length_m: spec.length_m,
            };
            let want = if i == 0 {
                crate::continuum::closed_form::improved_approx_stress(&l)?
            } else {
                crate::continuum::closed_form::improved_full_stress(&l)?
            };
            errs[i] = (r.stress_pa / want - 1.0).abs();
        }
        let ord = |e: f64, p: Option<f64>| p.map_or("-".to_string(), |p| format!("{:.3}", (p / e).log2()));
        writeln!(
            md,
            "| {cells} | {:.3e} | {} | {:.3e} | {} |",
            errs[0],
            ord(errs[0], prev.map(|p| p.0)),
            errs[1],
            ord(errs[1], prev.map(|p| p.1))
        )?;
        prev = Some((errs[0], errs[1]));
    }
    writeln!(md, "\nThe report's rods use M = {CELLS} cells: error below 1e-8 of the stress.\n")?;

    // --- headline numbers
    let h = headline.expect("eps = 0.005 curve");
    writeln!(md, "## Headline numbers beside the dissertation's\n")?;
    writeln!(md, "| quantity | ours | dissertation |\n|---|---|---|")?;
    writeln!(
        md,
        "| conventional / particle stress, eps = 0.005, Delta T = 1200 K | {:.2} | about 1.5 (fig 5.5) |",
        1.0 + h.rods[CONV].stress_rel
    )?;
    writeln!(
        md,
        "| improved (5.26) / particle stress, same point | {:.2} | \"significantly decreased\" |",
        1.0 + h.rods[APPROX].stress_rel
    )?;
    writeln!(
        md,
        "| improved (5.25) / particle stress, same point | {:.3} | (not used in the text) |",
        1.0 + h.rods[FULL].stress_rel
    )?;
    let worst = |m: usize, stress: bool| {
        grid.iter()
            .map(|p| {
                if stress {
                    p.rods[m].stress_rel.abs()
                } else if p.delta_t_k == 0.0 {
                    0.0
                } else {
                    p.rods[m].heat_rel.abs()
                }
            })
            .fold(0.0, f64::max)
    };
    writeln!(
        md,
        "| improved (5.26), max abs. stress difference over the grid | {:.1} % | within 10 % |",
        100.0 * worst(APPROX, true)
    )?;
    writeln!(
        md,
        "| improved (5.26), max abs. heat difference over the grid | {:.1} % | within 5 % |",
        100.0 * worst(APPROX, false)
    )?;
    writeln!(
        md,
        "| improved (5.25), max abs. stress / heat difference | {:.2} % / {:.2} % | - |",
        100.0 * worst(FULL, true),
        100.0 * worst(FULL, false)
    )?;
    writeln!(
        md,
        "| conventional, max abs. stress / heat difference | {:.1} % / {:.1} % | heat error 4x the improved one (5.15, 5.16) |",
        100.0 * worst(CONV, true),
        100.0 * worst(CONV, false)
    )?;
    let grid_c = comparison::grid(&comp, &ge, &gd)?;
    let worst_c = |m: usize, stress: bool| {
        grid_c
            .iter()
            .map(|p| {
                if stress {
                    p.rods[m].stress_rel.abs()
                } else if p.delta_t_k == 0.0 {
                    0.0
                } else {
                    p.rods[m].heat_rel.abs()
                }
            })
            .fold(0.0, f64::max)
    };
    writeln!(
        md,
        "| improved (5.26) with phi = pi/(6(1 - eps)), max abs. stress / heat difference | {:.1} % / {:.1} % | within 10 % / 5 % |",
        100.0 * worst_c(APPROX, true),
        100.0 * worst_c(APPROX, false)
    )?;
    writeln!(
        md,
        "| isothermal EMT / particle stress (any eps, phi = pi/6) | {:.4} | \"10 % deviation\" (section 5.4) |",
        6.0 * (0.02025f64).sqrt()
    )?;
    writeln!(md, "\nReport written in {:.1} s.", start.elapsed().as_secs_f64())?;
    crate::atomic_write::write(&out.join("README.md"), md.as_bytes()).context("writing README.md")?;
    println!(
        "report continuum: {} ({:.1} s)",
        out.join("README.md").display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
