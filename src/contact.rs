//! One contact's contribution to the residual and its analytic derivatives,
//! generic over the dimension D: a particle pair (eqs. 2.4-2.12) or a
//! particle on a wall (ghost construction, eqs. 2.16-2.19).
//!
//! Sign conventions: `force` is the repulsive normal force (>= 0); for a
//! pair, `normal` points from m to n and `heat` is the flow m -> n; for a wall,
//! `normal` is the wall's (into the bed) and `heat` the flow particle -> wall.

use crate::laws::{hertz, wall};
use crate::system::{Vector, WallThermal};
use nalgebra::SMatrix;

/// Smallest contact radius, relative to R*, used in d a / d g = R*/(2a):
/// the derivative is unbounded at a touching contact and would otherwise
/// put an infinity in the Jacobian (physics.md section 1).
const A_FLOOR_REL: f64 = 1e-7;

/// Inputs of one pair at a trial state.
pub struct PairState<const D: usize> {
    /// Centre-to-centre vector x_n - x_m and its length.
    pub vector: Vector<D>,
    pub length: f64,
    /// R_ref,m + R_ref,n - length.
    pub gap: f64,
    pub radius_ref: [f64; 2],
    /// Radius change and dR/dT of m and n.
    pub radius_change: [(f64, f64); 2],
    /// T_m - T_n, kept exact by the base (see geometry.rs).
    pub temperature_difference: f64,
    pub e_star: f64,
    pub k_star: f64,
    /// Conductance model factor c.
    pub c: f64,
}

/// A pair's force, heat and their derivatives.
#[derive(Debug, Clone, Copy)]
pub struct PairTerms<const D: usize> {
    pub overlap: f64,
    pub normal: Vector<D>,
    pub force: f64,
    pub contact_radius: f64,
    pub heat: f64,
    /// d(force * normal)/d u_n (= -d/d u_m).
    pub k_uu: SMatrix<f64, D, D>,
    /// d(force)/d T_m, d(force)/d T_n.
    pub df_dt: [f64; 2],
    /// d(heat)/d u_n (= -d/d u_m).
    pub dq_du: Vector<D>,
    /// d(heat)/d T_m, d(heat)/d T_n.
    pub dq_dt: [f64; 2],
}

#[inline(always)]
pub fn pair<const D: usize>(s: &PairState<D>) -> PairTerms<D> {
    let [(dr_m, drt_m), (dr_n, drt_n)] = s.radius_change;
    let overlap = s.gap + dr_m + dr_n;
    let normal = if s.length > 0.0 {
        s.vector / s.length
    } else {
        Vector::<D>::zeros()
    };
    if overlap <= 0.0 || s.length <= 0.0 {
        return PairTerms {
            overlap,
            normal,
            force: 0.0,
            contact_radius: 0.0,
            heat: 0.0,
            k_uu: SMatrix::zeros(),
            df_dt: [0.0; 2],
            dq_du: Vector::<D>::zeros(),
            dq_dt: [0.0; 2],
        };
    }
    let (r_m, r_n) = (s.radius_ref[0] + dr_m, s.radius_ref[1] + dr_n);
    let (r_star, drs_m, drs_n) = hertz::reduced_radius(r_m, r_n);
    let h = hertz::force(s.e_star, r_star, overlap);
    // dF/dT_i = F_g dR_i/dT + F_R* dR*/dR_i dR_i/dT
    let df_dt = [
        (h.d_overlap + h.d_radius * drs_m) * drt_m,
        (h.d_overlap + h.d_radius * drs_n) * drt_n,
    ];
    let nn = normal * normal.transpose();
    let k_uu = nn * (-h.d_overlap) + (SMatrix::<f64, D, D>::identity() - nn) * (h.force / s.length);

    let a = hertz::contact_radius(r_star, overlap);
    let ck = s.c * 2.0 * s.k_star;
    let cond = ck * a;
    let dt = s.temperature_difference;
    let a_safe = a.max(A_FLOOR_REL * r_star);
    let da_dg = r_star / (2.0 * a_safe);
    let da_dr = a / (2.0 * r_star);
    let dh_dt = [ck * (da_dg + da_dr * drs_m) * drt_m, ck * (da_dg + da_dr * drs_n) * drt_n];
    PairTerms {
        overlap,
        normal,
        force: h.force,
        contact_radius: a,
        heat: cond * dt,
        k_uu,
        df_dt,
        // g falls as u_n moves along the normal
        dq_du: normal * (-dt * ck * da_dg),
        dq_dt: [cond + dt * dh_dt[0], -cond + dt * dh_dt[1]],
    }
}

/// Inputs of one particle-wall contact at a trial state.
pub struct WallState<const D: usize> {
    pub normal: Vector<D>,
    /// R_ref - (normal . x - plane).
    pub gap: f64,
    pub radius_ref: f64,
    pub radius_change: (f64, f64),
    /// T - T_wall.
    pub temperature_difference: f64,
    /// E/(1 - nu^2) of the particle.
    pub plane_modulus: f64,
    pub conductivity: f64,
    pub thermal: WallThermal,
    pub c: f64,
}

#[derive(Debug, Clone, Copy)]
pub struct WallTerms<const D: usize> {
    pub overlap: f64,
    pub force: f64,
    pub contact_radius: f64,
    /// Heat particle -> wall.
    pub heat: f64,
    /// d(force * normal)/d u.
    pub k_uu: SMatrix<f64, D, D>,
    pub df_dt: f64,
    pub dq_du: Vector<D>,
    pub dq_dt: f64,
    /// Conductance (W/K): d(heat)/d(T - T_wall) at fixed radius, which is
    /// all a wall's temperature changes (the load sensitivity of chain/sensitivity.rs).
    pub conductance: f64,
}

#[inline]
pub fn wall<const D: usize>(s: &WallState<D>) -> WallTerms<D> {
    let (dr, drt) = s.radius_change;
    let overlap = s.gap + dr;
    if overlap <= 0.0 {
        return WallTerms {
            overlap,
            force: 0.0,
            contact_radius: 0.0,
            heat: 0.0,
            k_uu: SMatrix::zeros(),
            df_dt: 0.0,
            dq_du: Vector::<D>::zeros(),
            dq_dt: 0.0,
            conductance: 0.0,
        };
    }
    let r = s.radius_ref + dr;
    let h = wall::force(s.plane_modulus, r, overlap);
    let a = wall::contact_radius(r, overlap);
    let (cond, dcond_da) = wall::conductance(s.c, s.conductivity, s.thermal.h_w(), a);
    let dt = s.temperature_difference;
    let a_safe = a.max(A_FLOOR_REL * r);
    let da_dg = r / (2.0 * a_safe);
    let da_dr = a / (2.0 * r);
    WallTerms {
        overlap,
        force: h.force,
        contact_radius: a,
        heat: cond * dt,
        k_uu: s.normal * s.normal.transpose() * (-h.d_overlap),
        df_dt: (h.d_overlap + h.d_radius) * drt,
        dq_du: s.normal * (-dt * dcond_da * da_dg),
        dq_dt: cond + dt * dcond_da * (da_dg + da_dr) * drt,
        conductance: cond,
    }
}
