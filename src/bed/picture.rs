//! Pictures of a 2D bed (or the x-z section of a 3D one): particles drawn
//! as circles coloured by temperature, and the force chains (line width ~
//! contact force) or heat chains (line width ~ |contact heat flow|) between
//! centres. PNG through plotters.

use super::Bed;
use crate::assembly::ContactKind;
use anyhow::Result;
use plotters::prelude::*;
use std::path::Path;

#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Chains {
    Force,
    Heat,
}

fn colour(t: f64) -> RGBColor {
    // blue -> white -> red
    let t = t.clamp(0.0, 1.0);
    if t < 0.5 {
        let u = t / 0.5;
        RGBColor((60.0 + 195.0 * u) as u8, (90.0 + 165.0 * u) as u8, 255)
    } else {
        let u = (t - 0.5) / 0.5;
        RGBColor(255, (255.0 - 190.0 * u) as u8, (255.0 - 210.0 * u) as u8)
    }
}

/// Draws the bed to `path` (PNG, `px` pixels on the long side).
pub fn draw<const D: usize>(bed: &Bed<D>, path: &Path, chains: Chains, title: &str, px: u32) -> Result<()> {
    let pos = bed.positions();
    let radii = bed.radii();
    let v = D - 1; // vertical axis
    let xw = bed.wall_coordinate(1, &bed.loads[1]) - bed.wall_coordinate(0, &bed.loads[0]);
    let x0 = bed.wall_coordinate(0, &bed.loads[0]);
    let y0 = bed.wall_coordinate(2 * v, &bed.loads[2 * v]);
    let yh = bed.wall_coordinate(2 * v + 1, &bed.loads[2 * v + 1]) - y0;
    let scale = px as f64 / xw.max(yh);
    let (w, h) = ((xw * scale) as u32 + 20, (yh * scale) as u32 + 50);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE)?;
    root.draw(&Text::new(title.to_string(), (10, 8), ("sans-serif", 18).into_font()))?;
    let to_px = |x: f64, y: f64| -> (i32, i32) { (10 + ((x - x0) * scale) as i32, 40 + ((yh - (y - y0)) * scale) as i32) };
    let temps = &bed.state.temperatures_k;
    let (tmin, tmax) = temps
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| (a.min(t), b.max(t)));
    let span = if tmax - tmin > 1e-9 { tmax - tmin } else { 1.0 };
    // 3D: only the slab around the mid-plane of axis 1
    let in_slab = |i: usize| {
        D != 3
            || (pos[i][1]
                - bed.wall_coordinate(2, &bed.loads[2])
                - 0.5 * (bed.wall_coordinate(3, &bed.loads[3]) - bed.wall_coordinate(2, &bed.loads[2])))
            .abs()
                < 2.0 * radii[i]
    };
    for i in 0..bed.n_particles() {
        if !in_slab(i) {
            continue;
        }
        let c = if bed.rattler[i] && bed.jammed {
            RGBColor(200, 200, 200)
        } else {
            colour((temps[i] - tmin) / span)
        };
        let p = to_px(pos[i][0], pos[i][v]);
        root.draw(&Circle::new(p, ((radii[i] * scale) as i32).max(1), c.filled()))?;
        root.draw(&Circle::new(
            p,
            ((radii[i] * scale) as i32).max(1),
            RGBColor(150, 150, 150).stroke_width(1),
        ))?;
    }
    let recs = bed.contacts();
    let val = |r: &crate::assembly::ContactRecord| match chains {
        Chains::Force => r.force_n,
        Chains::Heat => r.heat_w.abs(),
    };
    let vmax = recs.iter().filter(|r| r.force_n > 0.0).map(val).fold(0.0, f64::max);
    if vmax > 0.0 {
        let max_w = 0.35 * radii.iter().copied().fold(f64::INFINITY, f64::min) * scale;
        for r in &recs {
            if r.force_n <= 0.0 {
                continue;
            }
            if let ContactKind::Pair { m, n } = r.kind {
                if !(in_slab(m) && in_slab(n)) {
                    continue;
                }
                let wdt = (val(r) / vmax * max_w).round() as u32;
                if wdt == 0 {
                    continue;
                }
                let col = if chains == Chains::Force { BLACK } else { RGBColor(120, 0, 0) };
                root.draw(&PathElement::new(
                    vec![to_px(pos[m][0], pos[m][v]), to_px(pos[n][0], pos[n][v])],
                    col.stroke_width(wdt),
                ))?;
            }
        }
    }
    let label = format!(
        "T: {tmin:.1} K (blue) to {tmax:.1} K (red); grey: rattlers; line width ~ {}",
        if chains == Chains::Force { "force" } else { "|heat flow|" }
    );
    root.draw(&Text::new(label, (10, 26), ("sans-serif", 13).into_font()))?;
    root.present()?;
    Ok(())
}
