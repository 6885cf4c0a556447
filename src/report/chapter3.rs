//! `hotpress report chapter3`: figures 3.3-3.10 of the dissertation (not built yet).

use crate::chain::ChainSolution;
use crate::plot::{self, Chart, Scale, Series};
use std::path::Path;

pub fn run(_out: &Path) -> anyhow::Result<()> {
    anyhow::bail!("report chapter3 is not implemented yet")
}

/// Figures of one solved chain: displacement, temperature, contact radius and force per contact.
pub fn plot_solution(sol: &ChainSolution, dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)?;
    let l = sol.particles.last().map(|p| p.x_m + p.radius_m).unwrap_or(1.0);
    let idx = |i: usize| i as f64;
    let lin = |t, x, y| Chart { title: t, x_label: x, y_label: y, x_scale: Scale::Linear, y_scale: Scale::Linear };
    plot::chart(
        &dir.join("displacement.png"),
        &lin("Particle displacement", "x / L", "u (m)"),
        &[Series::markers("u", sol.particles.iter().map(|p| (p.x_m / l, p.displacement_m)).collect())],
    )?;
    plot::chart(
        &dir.join("temperature.png"),
        &lin("Particle temperature", "x / L", "T (K)"),
        &[Series::markers("T", sol.particles.iter().map(|p| (p.x_m / l, p.temperature_k)).collect())],
    )?;
    plot::chart(
        &dir.join("contact_radius.png"),
        &lin("Contact radius (left wall first)", "contact", "a (m)"),
        &[Series::markers("a", sol.contacts.iter().enumerate().map(|(i, c)| (idx(i), c.contact_radius_m)).collect())],
    )?;
    plot::chart(
        &dir.join("contact_force.png"),
        &lin("Contact force (left wall first)", "contact", "F (N)"),
        &[Series::markers("F", sol.contacts.iter().enumerate().map(|(i, c)| (idx(i), c.force_n)).collect())],
    )?;
    Ok(())
}
