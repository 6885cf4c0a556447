//! LIGGGHTS 3.8's contact laws, as its source and documentation state them,
//! beside ours (physics.md sec 1-2), and the calibration that makes them coincide.
//!
//! Normal force (pair_style gran model hertz): F = k_n delta - gamma_n v_n with
//! k_n = 4/3 Y* sqrt(R* delta), Y* and R* as our eqs 2.5/2.6: the elastic part is
//! exactly our eq 2.4; the damping term vanishes at rest. A wall is a body of
//! infinite radius (R* = R) and of its own material type (Y* combines both), so a
//! rigid wall is a wall type with a very large Young's modulus.
//!
//! Conduction (fix heat/gran/conduction, contact_area overlap):
//!   pair   hc = 4 k_i k_j / (k_i + k_j) sqrt(A),  A = pi a_geo^2, a_geo the radius of
//!          the circle where the two undeformed spheres intersect (lens geometry)
//!   wall   hc = 4 k_p k_w / (k_p + k_w) sqrt(A_w), A_w = pi (R^2 - (R - delta)^2)
//! Ours: pair H = 2 a k*, a = sqrt(g R*) (2.10, 2.12); wall 4 a_w k in series with
//! h_w pi a_w^2 (2.19). For equal spheres a_geo^2 = R g - g^2/4 ~ 2 a^2, so
//! hc / H -> sqrt(2 pi) as g/R -> 0; for a wall with k_w -> inf hc -> 4 k_p sqrt(2 pi R delta),
//! again sqrt(2 pi) times ours. Dividing every particle conductivity by sqrt(2 pi) and
//! making the wall conductivity very large makes the laws coincide to O(g/R).

/// sqrt(2 pi): LIGGGHTS's conductance over ours for small overlaps (pairs of equal
/// spheres, and walls with a perfectly conducting body).
pub const CONDUCTANCE_RATIO: f64 = 2.5066282746310002;

/// Factor on a conductivity that stands in for "infinite" in LIGGGHTS (it has no
/// infinite values; the harmonic mean saturates at 2 k_p within 1e-6).
pub const RIGID_FACTOR: f64 = 1e6;

/// Area of the circle where two spheres of radii r1, r2 at centre distance d
/// intersect (LIGGGHTS's contact area, "overlap" mode); 0 when apart.
pub fn lens_area(r1: f64, r2: f64, d: f64) -> f64 {
    if d >= r1 + r2 {
        return 0.0;
    }
    let p = (d - r1 - r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2);
    (-std::f64::consts::PI / 4.0 * p / (d * d)).max(0.0)
}

/// LIGGGHTS particle-particle conductance (W/K).
pub fn pair_conductance(k1: f64, k2: f64, r1: f64, r2: f64, d: f64) -> f64 {
    if k1 <= 0.0 || k2 <= 0.0 {
        return 0.0;
    }
    4.0 * k1 * k2 / (k1 + k2) * lens_area(r1, r2, d).sqrt()
}

/// LIGGGHTS particle-wall conductance (W/K) for overlap delta = R - distance to the plane.
pub fn wall_conductance(k_particle: f64, k_wall: f64, radius: f64, delta: f64) -> f64 {
    if k_particle <= 0.0 || k_wall <= 0.0 || delta <= 0.0 {
        return 0.0;
    }
    let r = radius - delta;
    let area = std::f64::consts::PI * (radius * radius - r * r);
    4.0 * k_particle * k_wall / (k_particle + k_wall) * area.sqrt()
}

/// Our pair conductance H = 2 a k* (2.10), a = sqrt(g R*) (2.12), k* harmonic mean.
pub fn hotpress_pair_conductance(k1: f64, k2: f64, r1: f64, r2: f64, d: f64) -> f64 {
    let g = r1 + r2 - d;
    if g <= 0.0 {
        return 0.0;
    }
    let rstar = 1.0 / (1.0 / r1 + 1.0 / r2);
    2.0 * (g * rstar).sqrt() * 2.0 * k1 * k2 / (k1 + k2)
}

/// Our wall conductance (2.19): 4 a_w k in series with h_w pi a_w^2, a_w = sqrt(R delta).
pub fn hotpress_wall_conductance(k: f64, h_w: f64, radius: f64, delta: f64) -> f64 {
    if delta <= 0.0 || h_w <= 0.0 {
        return 0.0;
    }
    let a = (radius * delta).sqrt();
    let c = 4.0 * a * k;
    if h_w.is_infinite() {
        return c;
    }
    1.0 / (1.0 / c + 1.0 / (h_w * std::f64::consts::PI * a * a))
}

/// How the LIGGGHTS conductivities are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Conduction {
    /// As a user would: the particles' k, walls of the particles' material.
    AsIs,
    /// k / sqrt(2 pi) for particles, perfectly conducting walls: laws coincide.
    Calibrated,
}

impl Conduction {
    /// (particle conductivity, wall conductivity) for a material of conductivity k.
    pub fn conductivities(self, k: f64) -> (f64, f64) {
        match self {
            Conduction::AsIs => (k, k),
            Conduction::Calibrated => (k / CONDUCTANCE_RATIO, k * RIGID_FACTOR),
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Conduction::AsIs => "as-is",
            Conduction::Calibrated => "calibrated",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lens_area_of_equal_spheres_is_pi_times_rg_minus_g2_over_4() {
        let (r, g) = (3e-3, 1e-5);
        let want = std::f64::consts::PI * (r * g - g * g / 4.0);
        assert!((lens_area(r, r, 2.0 * r - g) / want - 1.0).abs() < 1e-9);
        assert_eq!(lens_area(r, r, 2.0 * r + 1e-9), 0.0);
    }

    #[test]
    fn ratio_tends_to_sqrt_2pi_for_small_overlaps() {
        let (r, k) = (3e-3, 15.0);
        for g in [1e-9, 1e-7] {
            let d = 2.0 * r - g;
            let q = pair_conductance(k, k, r, r, d) / hotpress_pair_conductance(k, k, r, r, d);
            // the lens area is R g (1 - g/4R): relative deviation g/8R
            assert!((q / CONDUCTANCE_RATIO - 1.0).abs() < g / r, "g {g}: {q}");
            let w = wall_conductance(k, k * RIGID_FACTOR, r, g / 2.0) / hotpress_wall_conductance(k, f64::INFINITY, r, g / 2.0);
            assert!((w / CONDUCTANCE_RATIO - 1.0).abs() < g / r + 2e-6, "wall g {g}: {w}");
        }
    }

    #[test]
    fn calibrated_laws_coincide() {
        let (r, k, g) = (3.175e-3, 15.0, 1e-7);
        let (kp, kw) = Conduction::Calibrated.conductivities(k);
        let d = 2.0 * r - g;
        assert!((pair_conductance(kp, kp, r, r, d) / hotpress_pair_conductance(k, k, r, r, d) - 1.0).abs() < 1e-4);
        assert!((wall_conductance(kp, kw, r, g) / hotpress_wall_conductance(k, f64::INFINITY, r, g) - 1.0).abs() < 1e-4);
    }
}
