//! Hertz normal contact of two elastic spheres (eqs. 2.4-2.6, 2.12).

/// Normal force F = 4/3 E* sqrt(R*) g^(3/2) (eq. 2.4) and its partial
/// derivatives dF/dg = 2 E* sqrt(R* g) and dF/dR* = F / (2 R*).
/// Zero for g <= 0 (an open contact carries nothing).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzForce {
    pub force: f64,
    pub d_overlap: f64,
    pub d_radius: f64,
}

#[inline]
pub fn force(e_star: f64, r_star: f64, overlap: f64) -> HertzForce {
    if overlap <= 0.0 {
        return HertzForce {
            force: 0.0,
            d_overlap: 0.0,
            d_radius: 0.0,
        };
    }
    let s = (r_star * overlap).sqrt();
    let f = 4.0 / 3.0 * e_star * s * overlap;
    HertzForce {
        force: f,
        d_overlap: 2.0 * e_star * s,
        d_radius: f / (2.0 * r_star),
    }
}

/// Elastic energy U = 8/15 E* sqrt(R*) g^(5/2), dU/dg = F.
#[inline]
pub fn energy(e_star: f64, r_star: f64, overlap: f64) -> f64 {
    if overlap <= 0.0 {
        return 0.0;
    }
    8.0 / 15.0 * e_star * r_star.sqrt() * overlap.powf(2.5)
}

/// Contact radius a = sqrt(g R*) (eq. 2.12).
#[inline]
pub fn contact_radius(r_star: f64, overlap: f64) -> f64 {
    if overlap <= 0.0 {
        0.0
    } else {
        (overlap * r_star).sqrt()
    }
}

/// Reduced radius R* = (1/R_m + 1/R_n)^-1 (eq. 2.5) and dR*/dR_m = (R*/R_m)^2.
#[inline]
pub fn reduced_radius(r_m: f64, r_n: f64) -> (f64, f64, f64) {
    let rs = r_m * r_n / (r_m + r_n);
    (rs, (rs / r_m) * (rs / r_m), (rs / r_n) * (rs / r_n))
}

/// Overlap at which a pair carries force `f` (the inverse of eq. 2.4).
pub fn overlap_for_force(e_star: f64, r_star: f64, f: f64) -> f64 {
    if f <= 0.0 {
        return 0.0;
    }
    (3.0 * f / (4.0 * e_star * r_star.sqrt())).powf(2.0 / 3.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn derivatives_match_finite_differences() {
        let (e, r, g) = (1e11, 2e-3, 1e-6);
        let h = force(e, r, g);
        let dg = 1e-12;
        let fd_g = (force(e, r, g + dg).force - force(e, r, g - dg).force) / (2.0 * dg);
        let dr = 1e-9;
        let fd_r = (force(e, r + dr, g).force - force(e, r - dr, g).force) / (2.0 * dr);
        // central differences: truncation ~ (dg/g)^2 = 1e-12, round-off ~ 1e-16 F/dg ~ 1e-10
        assert_relative_eq!(h.d_overlap, fd_g, max_relative = 1e-8);
        assert_relative_eq!(h.d_radius, fd_r, max_relative = 1e-8);
        let fd_u = (energy(e, r, g + dg) - energy(e, r, g - dg)) / (2.0 * dg);
        assert_relative_eq!(h.force, fd_u, max_relative = 1e-8);
    }

    #[test]
    fn open_contact_is_zero_and_inverse_round_trips() {
        assert_eq!(force(1e9, 1e-3, -1e-9).force, 0.0);
        assert_eq!(contact_radius(1e-3, 0.0), 0.0);
        let f = force(1e11, 1e-3, 3e-7).force;
        assert_relative_eq!(overlap_for_force(1e11, 1e-3, f), 3e-7, max_relative = 1e-14);
    }
}
