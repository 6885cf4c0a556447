//! The zone-size error indicator. The rod's error is not at the interfaces
//! (in 1D the stress is uniform and is passed exactly); it is in the rod's
//! constitutive law wherever the temperature is far from T_ref (thermal
//! expansion, the temperature dependence of the contacts). Each particle
//! zone measures it where it is largest, next to its wall: a rod laid over
//! the zone's own span, held at the zone's two ends, is compared with the
//! zone, giving d = max(|dF|/F, |dQ|/|Q|), the rod's relative error on that
//! span. The error of the coupled answer is then estimated as the part of
//! the column the rod stands for times the larger d:
//!     E = (M / N) max(d_left, d_right),
//! conservative when the rod's local error grows towards the walls (the
//! temperature extremes of a monotone profile). Zones grow until E <= tol.

use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ZoneDiscrepancy {
    pub particles: usize,
    /// Rod-over-zone vs zone: relative force and heat-flow differences.
    pub force_rel: f64,
    pub heat_rel: f64,
}

impl ZoneDiscrepancy {
    pub fn worst(&self) -> f64 {
        self.force_rel.max(self.heat_rel)
    }
}

/// Relative difference with a floor on the reference (a zero heat flow is compared absolutely).
pub fn rel(a: f64, b: f64, floor: f64) -> f64 {
    (a - b).abs() / b.abs().max(floor)
}

/// E = (M / N) max(d): the estimated relative error of the coupled answer.
pub fn estimate(rod_particles: usize, total: usize, zones: &[ZoneDiscrepancy]) -> f64 {
    let d = zones.iter().map(|z| z.worst()).fold(0.0, f64::max);
    rod_particles as f64 / total.max(1) as f64 * d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn estimate_scales_with_the_rod_share() {
        let z = [ZoneDiscrepancy {
            particles: 10,
            force_rel: 0.02,
            heat_rel: 0.01,
        }];
        assert!((estimate(50, 100, &z) - 0.01).abs() < 1e-15);
        assert_eq!(estimate(0, 100, &z), 0.0);
        assert!((rel(1.0, 0.0, 2.0) - 0.5).abs() < 1e-15);
    }
}
