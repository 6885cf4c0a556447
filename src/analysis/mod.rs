//! Analysis of a solved bed: the contact network, coordination number,
//! packing fraction, wall forces, stresses and heat flows, and the force and
//! heat distributions. Pure functions of the state; no I/O.

pub mod distribution;

use crate::assembly::ContactKind;
use crate::bed::Bed;
use distribution::{force_distribution, heat_distribution, ForceDistribution, HeatDistribution};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WallSummary {
    pub name: String,
    /// Sum of contact forces on the wall (N, compressive positive).
    pub force_n: f64,
    /// Force over the wall's area: in 2D the wall length times one mean
    /// particle diameter (the slab the discs stand for), in 3D the face area (Pa).
    pub stress_pa: f64,
    /// Heat from the bed into the wall (W).
    pub heat_w: f64,
    pub contacts: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BedSummary {
    pub particles: usize,
    pub rattlers: usize,
    pub jammed: bool,
    /// Load-bearing particle-particle contacts.
    pub contacts: usize,
    /// Mean load-bearing contacts (pairs and walls) per non-rattler particle.
    pub coordination: f64,
    /// Solid fraction of the current box with the current radii.
    pub packing_fraction: f64,
    pub walls: Vec<WallSummary>,
    /// Sum of wall heat flows (W): zero at steady state (global heat balance).
    pub heat_balance_w: f64,
    /// |vector sum of wall forces| / sum of magnitudes (global force balance).
    pub force_balance_rel: f64,
    pub force_distribution: ForceDistribution,
    pub heat_distribution: HeatDistribution,
    pub mean_temperature_k: f64,
}

pub fn summarize<const D: usize>(bed: &Bed<D>) -> BedSummary {
    let sys = &bed.system;
    let recs = bed.contacts();
    let n = bed.n_particles();
    let radii = bed.radii();
    // current box
    let mut extent = vec![0.0; D];
    for (c, e) in extent.iter_mut().enumerate() {
        *e = bed.wall_coordinate(2 * c + 1, &bed.loads[2 * c + 1]) - bed.wall_coordinate(2 * c, &bed.loads[2 * c]);
    }
    let solid: f64 = radii
        .iter()
        .map(|r| match D {
            2 => std::f64::consts::PI * r * r,
            3 => 4.0 / 3.0 * std::f64::consts::PI * r.powi(3),
            _ => 2.0 * r,
        })
        .sum();
    let packing_fraction = solid / extent.iter().product::<f64>();
    let mean_d = 2.0 * radii.iter().sum::<f64>() / n as f64;
    let mut walls: Vec<(WallSummary, f64)> = sys
        .walls
        .iter()
        .map(|wall| {
            let c = wall.normal.iamax();
            let area: f64 = (0..D).filter(|&k| k != c).map(|k| extent[k]).product::<f64>() * if D == 2 { mean_d } else { 1.0 };
            WallSummary {
                name: wall.name.clone(),
                force_n: 0.0,
                stress_pa: 0.0,
                heat_w: 0.0,
                contacts: 0,
            }
            .with_area(area)
        })
        .collect();
    let mut forces = Vec::new();
    let mut heats = Vec::new();
    let mut deg = vec![0usize; n];
    let mut fsum = crate::system::Vector::<D>::zeros();
    let mut fabs = 0.0;
    for r in &recs {
        if r.force_n <= 0.0 {
            continue;
        }
        match r.kind {
            ContactKind::Pair { m, n } => {
                forces.push(r.force_n);
                heats.push(r.heat_w);
                deg[m] += 1;
                deg[n] += 1;
            }
            ContactKind::Wall { wall, particle } => {
                walls[wall].0.force_n += r.force_n;
                walls[wall].0.heat_w += r.heat_w;
                walls[wall].0.contacts += 1;
                deg[particle] += 1;
                // force on the wall is -normal * F
                fsum -= sys.walls[wall].normal * r.force_n;
                fabs += r.force_n;
            }
        }
    }
    let non_rattlers: Vec<usize> = (0..n).filter(|&i| !bed.rattler[i]).collect();
    let coordination = if non_rattlers.is_empty() {
        0.0
    } else {
        non_rattlers.iter().map(|&i| deg[i]).sum::<usize>() as f64 / non_rattlers.len() as f64
    };
    let walls: Vec<WallSummary> = walls
        .into_iter()
        .map(|(mut w, area)| {
            w.stress_pa = w.force_n / area;
            w
        })
        .collect();
    let heat_balance_w = walls.iter().map(|w| w.heat_w).sum();
    BedSummary {
        particles: n,
        rattlers: bed.rattler.iter().filter(|&&r| r).count(),
        jammed: bed.jammed,
        contacts: forces.len(),
        coordination,
        packing_fraction,
        walls,
        heat_balance_w,
        force_balance_rel: if fabs > 0.0 { fsum.norm() / fabs } else { 0.0 },
        force_distribution: force_distribution(&forces, 0.1),
        heat_distribution: heat_distribution(&heats, 5),
        mean_temperature_k: bed.state.temperatures_k.iter().sum::<f64>() / n as f64,
    }
}

impl WallSummary {
    fn with_area(self, a: f64) -> (WallSummary, f64) {
        (self, a)
    }
}
