//! The ghost-particle wall law (section 2.3): a sphere on a rigid flat wall
//! whose surface exchanges heat with the wall body through h_w (eqs. 2.16-2.19).

use super::hertz;

/// Force on the particle from the wall, F_w = 4/3 (E/(1-nu^2)) sqrt(R) delta^(3/2),
/// from the ghost construction (g = 2 delta, R* = R/2, E* = E'/2); see physics.md
/// on the misprinted eq. 2.20. `plane_modulus` is E/(1-nu^2).
#[inline]
pub fn force(plane_modulus: f64, radius: f64, delta: f64) -> hertz::HertzForce {
    hertz::force(plane_modulus, radius, delta)
}

/// Contact radius a_w = sqrt(R delta) (eq. 2.16).
#[inline]
pub fn contact_radius(radius: f64, delta: f64) -> f64 {
    hertz::contact_radius(radius, delta)
}

/// Series conductance from the particle centre to the wall body (eq. 2.19):
/// H = 1 / (1/(c 4 a k) + 1/(h_w pi a^2)), and dH/da.
/// h_w = infinity gives the pure conduction term; h_w = 0 insulates.
#[inline]
pub fn conductance(c: f64, k: f64, h_w: f64, a: f64) -> (f64, f64) {
    if a <= 0.0 || h_w <= 0.0 {
        return (0.0, 0.0);
    }
    let p = c * 4.0 * k * a; // conduction into the wall surface
    let dp = c * 4.0 * k;
    if h_w.is_infinite() {
        return (p, dp);
    }
    let s = h_w * std::f64::consts::PI * a * a; // surface to wall body (2.18)
    let ds = 2.0 * h_w * std::f64::consts::PI * a;
    let h = p * s / (p + s);
    let dh = (dp * s * s + ds * p * p) / ((p + s) * (p + s));
    (h, dh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn series_limits_and_derivative() {
        let (c, k, a) = (1.0, 15.0, 1e-4);
        let (h_inf, _) = conductance(c, k, f64::INFINITY, a);
        assert_relative_eq!(h_inf, 4.0 * k * a, max_relative = 1e-15);
        let (h_big, _) = conductance(c, k, 1e12, a);
        // 1/(h pi a^2) = 3e-5 against 1/(4ka) = 167: relative 2e-7
        assert_relative_eq!(h_big, h_inf, max_relative = 1e-6);
        assert_eq!(conductance(c, k, 0.0, a).0, 0.0);
        let (h, dh) = conductance(c, k, 1e5, a);
        let da = 1e-10;
        let fd = (conductance(c, k, 1e5, a + da).0 - conductance(c, k, 1e5, a - da).0) / (2.0 * da);
        assert!(h > 0.0);
        assert_relative_eq!(dh, fd, max_relative = 1e-7);
    }

    #[test]
    fn ghost_construction_matches_pair_law() {
        // A wall is the mirror particle: overlap 2 delta, R* = R/2, E* = E'/2.
        let (ep, r, d) = (2e11, 3e-3, 1e-6);
        let w = force(ep, r, d).force;
        let g = hertz::force(ep / 2.0, r / 2.0, 2.0 * d).force;
        assert_relative_eq!(w, g, max_relative = 1e-14);
        assert_relative_eq!(contact_radius(r, d), hertz::contact_radius(r / 2.0, 2.0 * d), max_relative = 1e-15);
    }
}
