//! The report's charts (the chain pictures are drawn where the bed is, in
//! cases.rs).

use super::outcome::{common_stress, Outcome};
use super::T_REF;
use crate::plot::{chart, Chart, Scale, Series};
use anyhow::Result;
use std::path::Path;

fn chart_of(out: &Path, file: &str, title: &str, x: (&str, Scale), y: (&str, Scale), s: &[Series]) -> Result<()> {
    if s.iter().all(|s| s.points.is_empty()) {
        return Ok(());
    }
    chart(
        &out.join(file),
        &Chart {
            title,
            x_label: x.0,
            y_label: y.0,
            x_scale: x.1,
            y_scale: y.1,
        },
        s,
    )
}

pub fn draw(out: &Path, all: &[Outcome]) -> Result<()> {
    let ok = |c: &&Outcome| c.error.is_none();
    let primary: Vec<&Outcome> = all.iter().filter(ok).filter(|c| c.name.starts_with("primary")).collect();
    let seed1: Vec<&Outcome> = all
        .iter()
        .filter(ok)
        .filter(|c| c.seed == 1 && (c.name.starts_with("primary") || c.name.starts_with("cube")))
        .collect();
    let bins = |c: &Outcome, heat: bool| -> Vec<(f64, f64)> {
        c.last().map_or(Vec::new(), |s| {
            let b = if heat {
                &s.s.heat_distribution.bins
            } else {
                &s.s.force_distribution.bins
            };
            b.iter().filter(|b| b.count > 0).map(|b| (b.x, b.density)).collect()
        })
    };
    let mut pf: Vec<Series> = primary
        .iter()
        .filter(|c| c.name == "primary_athermal" || c.name == "primary_493K")
        .map(|c| {
            Series::markers(
                format!("{} (beta {:.2})", c.name, c.beta().map_or(0.0, |f| f.value)),
                bins(c, false),
            )
        })
        .collect();
    if !pf.is_empty() {
        let f: Vec<(f64, f64)> = (10..40)
            .map(|i| i as f64 * 0.1)
            .map(|f| (f, 1.3413 * (-1.3413 * (f - 1.0)).exp() * 0.35))
            .collect();
        pf.push(Series::line("exp(-1.3413 f) (dissertation), arbitrary scale", f));
    }
    chart_of(
        out,
        "pf_primary.png",
        "P(f), f = F/<F>, final states",
        ("f", Scale::Linear),
        ("P(f)", Scale::Log),
        &pf,
    )?;

    let by_stress: Vec<Series> = primary
        .iter()
        .chain(seed1.iter().filter(|c| c.name.starts_with("cube")))
        .map(|c| Series::line(c.name.clone(), c.path().iter().map(|p| (p.stress_pa / 1e6, p.beta.value)).collect()))
        .collect();
    chart_of(
        out,
        "beta_vs_stress.png",
        "beta vs top-wall stress (jammed states)",
        ("top-wall stress (MPa)", Scale::Log),
        ("beta (MLE)", Scale::Linear),
        &by_stress,
    )?;
    let by_eps: Vec<Series> = seed1
        .iter()
        .map(|c| {
            Series::line(
                c.name.clone(),
                c.path().iter().map(|p| (100.0 * p.past_jamming, p.beta.value)).collect(),
            )
        })
        .collect();
    chart_of(
        out,
        "beta_vs_compaction.png",
        "beta vs compaction past jamming",
        ("eps - eps_J (%)", Scale::Linear),
        ("beta (MLE)", Scale::Linear),
        &by_eps,
    )?;

    let temps: Vec<&Outcome> = seed1.iter().copied().filter(|c| c.dim == 2).collect();
    let mut bt = vec![Series::markers(
        "final state (equal strain)",
        temps.iter().filter_map(|c| Some((c.t_hot, c.beta()?.value))).collect(),
    )];
    if let Some(p) = common_stress(&temps) {
        bt.push(Series::markers(
            format!("at the common stress {:.1} MPa", p / 1e6),
            temps.iter().filter_map(|c| Some((c.t_hot, c.beta_at(p)?.value))).collect(),
        ));
    }
    chart_of(
        out,
        "beta_vs_temperature.png",
        "beta vs top-wall temperature (seed 1)",
        ("top-wall temperature (K)", Scale::Linear),
        ("beta (MLE)", Scale::Linear),
        &bt,
    )?;

    if let Some(h) = all.iter().filter(ok).find(|c| c.name == "primary_493K") {
        let j = h.jam.unwrap_or(0.0);
        let s: Vec<Series> = h
            .steps
            .iter()
            .filter(|s| s.s.jammed && !s.s.heat_distribution.bins.is_empty())
            .map(|s| {
                Series::line(
                    format!("eps - eps_J = {:.1}%", 100.0 * (s.eps - j)),
                    s.s.heat_distribution
                        .bins
                        .iter()
                        .filter(|b| b.count > 0)
                        .map(|b| (b.x, b.density))
                        .collect(),
                )
            })
            .collect();
        chart_of(
            out,
            "heat_distribution_vs_compaction.png",
            "q/<q> along the stroke, primary 493 K",
            ("q/<q>", Scale::Log),
            ("P", Scale::Log),
            &s,
        )?;
    }
    let variants: Vec<Series> = all
        .iter()
        .filter(ok)
        .filter(|c| c.seed == 1 && c.dim == 2 && c.t_hot > T_REF && c.name != "primary_333K" && c.name != "primary_413K")
        .map(|c| Series::markers(c.name.clone(), bins(c, true)))
        .collect();
    chart_of(
        out,
        "heat_distributions.png",
        "q/<q>, final states of the heated cases",
        ("q/<q>", Scale::Log),
        ("P", Scale::Log),
        &variants,
    )
}
