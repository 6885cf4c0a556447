//! Small plotting helpers over plotters for the reports: line/scatter charts
//! with linear or log axes, written as PNG. I/O lives here and in `report/`,
//! never in the physics.

use anyhow::{Context, Result};
use plotters::prelude::*;
use std::path::Path;

/// One curve of a chart.
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Draw markers instead of a line (measured or discrete data).
    pub markers: bool,
}

impl Series {
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            markers: false,
        }
    }
    pub fn markers(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            markers: true,
        }
    }
}

/// Axis scaling.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log,
}

pub struct Chart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x_scale: Scale,
    pub y_scale: Scale,
}

fn bounds(series: &[Series], pick: impl Fn(&(f64, f64)) -> f64, scale: Scale) -> (f64, f64) {
    let vals = series
        .iter()
        .flat_map(|s| s.points.iter().map(&pick))
        .filter(|v| v.is_finite() && (scale == Scale::Linear || *v > 0.0));
    let (mut lo, mut hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if scale == Scale::Log {
        return (lo / 1.2, hi * 1.2);
    }
    if hi - lo < 1e-300 {
        let d = if lo.abs() > 0.0 { lo.abs() * 0.1 } else { 1.0 };
        lo -= d;
        hi += d;
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Writes a chart of `series` to `path` (PNG, 900 x 600).
pub fn chart(path: &Path, c: &Chart, series: &[Series]) -> Result<()> {
    crate::atomic_write::with_temp_path(path, |tmp| chart_at(tmp, path, c, series))
}

/// Draws the chart into `tmp` (`path` only names it in errors).
fn chart_at(tmp: &Path, path: &Path, c: &Chart, series: &[Series]) -> Result<()> {
    let root = BitMapBackend::new(tmp, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let (x0, x1) = bounds(series, |p| p.0, c.x_scale);
    let (y0, y1) = bounds(series, |p| p.1, c.y_scale);
    let mut b = ChartBuilder::on(&root);
    b.caption(c.title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80);
    macro_rules! draw {
        ($ctx:expr) => {{
            let mut ctx = $ctx;
            ctx.configure_mesh()
                .x_desc(c.x_label)
                .y_desc(c.y_label)
                .label_style(("sans-serif", 15))
                .draw()?;
            for (i, s) in series.iter().enumerate() {
                let color = Palette99::pick(i).to_rgba();
                let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
                if s.markers {
                    ctx.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))?
                        .label(s.label.clone())
                        .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
                } else {
                    ctx.draw_series(LineSeries::new(pts, color.stroke_width(2)))?
                        .label(s.label.clone())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
                }
            }
            ctx.configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()?;
        }};
    }
    match (c.x_scale, c.y_scale) {
        (Scale::Linear, Scale::Linear) => draw!(b.build_cartesian_2d(x0..x1, y0..y1)?),
        (Scale::Log, Scale::Linear) => draw!(b.build_cartesian_2d((x0..x1).log_scale(), y0..y1)?),
        (Scale::Linear, Scale::Log) => draw!(b.build_cartesian_2d(x0..x1, (y0..y1).log_scale())?),
        (Scale::Log, Scale::Log) => draw!(b.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?),
    }
    root.present().with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
