//! The Hertz energy of a bed at fixed temperatures (radii fixed by them),
//! its gradient and its Hessian, on the relative geometry of geometry.rs:
//!
//! - pair:  U = 8/15 E* sqrt(R*) g^(5/2)          (physics.md section 1, from eq. 2.4)
//! - wall:  U = 8/15 E/(1 - nu^2) sqrt(R) delta^(5/2)  (the sphere-on-flat law of section 2)
//!
//! The gradient is minus the contact forces (dU/dg = F) and the Hessian is
//! minus the mechanical blocks of the assembly's Jacobian (`contact::pair`'s
//! k_uu, with its geometric term F/|d| (I - n n^T)), so the minimiser and
//! Newton see the same mechanics. Unknowns: D displacement components per
//! particle (rows i D .. i D + D - 1), increments from the geometry's base.
//!
//! Energy changes are summed per contact from the exact change of each
//! overlap (`Geometry::moved_pair` is free of cancellation), so that a trust
//! region can compare actual and predicted decrease down to round-off of
//! the decrease itself, not of the total energy.

use crate::assembly::{pair_state, wall_state};
use crate::contact;
use crate::geometry::{Geometry, Increment};
use crate::linear::LinearSystem;
use crate::system::{ParticleSystem, Vector, WallLoad};

/// What one evaluation learned about the state.
#[derive(Debug, Clone, Copy, Default)]
pub struct EnergyScales {
    /// Largest contact force (N).
    pub max_force: f64,
    /// Largest normal contact stiffness dF/dg (N/m).
    pub max_stiffness: f64,
    /// Largest overlap over the smaller radius of its contact.
    pub max_overlap_rel: f64,
    /// Contacts with a positive overlap.
    pub contacts: usize,
}

/// Coefficient c of U = c g^(5/2) for a pair (8/15 E* sqrt(R*)).
#[inline]
fn pair_coefficient(e_star: f64, r_m: f64, r_n: f64) -> f64 {
    8.0 / 15.0 * e_star * (r_m * r_n / (r_m + r_n)).sqrt()
}

/// c (g1^(5/2) - g0^(5/2)) without cancellation when g1 is close to g0.
#[inline]
fn energy_change_of(c: f64, g0: f64, g1: f64) -> f64 {
    match (g0 > 0.0, g1 > 0.0) {
        (false, false) => 0.0,
        (false, true) => c * g1 * g1 * g1.sqrt(),
        (true, false) => -c * g0 * g0 * g0.sqrt(),
        (true, true) => c * g0 * g0 * g0.sqrt() * (2.5 * ((g1 - g0) / g0).ln_1p()).exp_m1(),
    }
}

/// Gradient of U (`grad`, D per particle) at the base and, if given, its
/// Hessian added into `hess` (reset here to D x particles rows).
pub fn gradient_hessian<const D: usize, M: LinearSystem>(
    sys: &ParticleSystem<D>,
    geom: &Geometry<D>,
    temps: &[f64],
    loads: &[WallLoad],
    grad: &mut [f64],
    mut hess: Option<&mut M>,
) -> EnergyScales {
    grad.fill(0.0);
    if let Some(h) = hess.as_deref_mut() {
        h.reset(sys.n_particles() * D);
    }
    let mut s = EnergyScales::default();
    let mut blk = [0.0; 9];
    for k in 0..sys.pairs.len() {
        let t = contact::pair(&pair_state(sys, geom, k, None, temps));
        if t.overlap <= 0.0 {
            continue;
        }
        let (m, n) = (sys.pairs[k].m, sys.pairs[k].n);
        let r_small = (sys.particles[m].radius_ref).min(sys.particles[n].radius_ref);
        s.max_force = s.max_force.max(t.force);
        s.max_stiffness = s.max_stiffness.max(-t.k_uu.trace());
        s.max_overlap_rel = s.max_overlap_rel.max(t.overlap / r_small);
        s.contacts += 1;
        for c in 0..D {
            // the force on n is +F normal: dU/du_n = -F normal
            grad[n * D + c] -= t.force * t.normal[c];
            grad[m * D + c] += t.force * t.normal[c];
        }
        if let Some(h) = hess.as_deref_mut() {
            // H_nn = H_mm = -k_uu, H_nm = H_mn = +k_uu
            for r in 0..D {
                for c in 0..D {
                    blk[r * D + c] = -t.k_uu[(r, c)];
                }
            }
            h.add_block(n, n, D, &blk[..D * D]);
            h.add_block(m, m, D, &blk[..D * D]);
            for v in blk[..D * D].iter_mut() {
                *v = -*v;
            }
            h.add_block(n, m, D, &blk[..D * D]);
            h.add_block(m, n, D, &blk[..D * D]);
        }
    }
    for w in 0..sys.walls.len() {
        for c in 0..sys.walls[w].candidates.len() {
            let st = wall_state(sys, geom, w, c, None, temps, loads);
            let t = contact::wall(&st);
            if t.overlap <= 0.0 {
                continue;
            }
            let i = sys.walls[w].candidates[c];
            s.max_force = s.max_force.max(t.force);
            s.max_stiffness = s.max_stiffness.max(-t.k_uu.trace());
            s.max_overlap_rel = s.max_overlap_rel.max(t.overlap / sys.particles[i].radius_ref);
            s.contacts += 1;
            for r in 0..D {
                grad[i * D + r] -= t.force * st.normal[r];
            }
            if let Some(h) = hess.as_deref_mut() {
                for r in 0..D {
                    for cc in 0..D {
                        blk[r * D + cc] = -t.k_uu[(r, cc)];
                    }
                }
                h.add_block(i, i, D, &blk[..D * D]);
            }
        }
    }
    s
}

/// U(base + du) - U(base), summed per contact from the exact overlap changes.
pub fn energy_change<const D: usize>(
    sys: &ParticleSystem<D>,
    geom: &Geometry<D>,
    temps: &[f64],
    loads: &[WallLoad],
    du: &[Vector<D>],
) -> f64 {
    let mut de = 0.0;
    for (k, p) in sys.pairs.iter().enumerate() {
        let (dr_m, _) = sys.radius_change(p.m, temps[p.m]);
        let (dr_n, _) = sys.radius_change(p.n, temps[p.n]);
        let g0 = geom.pair_gap[k] + dr_m + dr_n;
        let (_, _, gap1) = geom.moved_pair(k, &du[p.m], &du[p.n]);
        let g1 = gap1 + dr_m + dr_n;
        if g0 <= 0.0 && g1 <= 0.0 {
            continue;
        }
        let c = pair_coefficient(p.e_star, sys.particles[p.m].radius_ref + dr_m, sys.particles[p.n].radius_ref + dr_n);
        // g1 - g0 is the exact overlap change: take it from the gaps
        let g1 = g0 + (gap1 - geom.pair_gap[k]);
        de += energy_change_of(c, g0, g1);
    }
    for (w, wall) in sys.walls.iter().enumerate() {
        let shift = loads[w].displacement_m - geom.wall_displacement[w];
        for (c, &i) in wall.candidates.iter().enumerate() {
            let (dr, _) = sys.radius_change(i, temps[i]);
            let g0 = geom.wall_gap[w][c] + shift + dr;
            let dg = -wall.normal.dot(&du[i]);
            if g0 <= 0.0 && g0 + dg <= 0.0 {
                continue;
            }
            let r = sys.particles[i].radius_ref + dr;
            let coef = 8.0 / 15.0 * sys.material_of(i).plane_modulus() * r.sqrt();
            de += energy_change_of(coef, g0, g0 + dg);
        }
    }
    de
}

/// The total energy at the base moved by `du` (for tests and reports; use
/// [`energy_change`] to compare two nearby states).
pub fn energy<const D: usize>(sys: &ParticleSystem<D>, geom: &Geometry<D>, temps: &[f64], loads: &[WallLoad], du: &[Vector<D>]) -> f64 {
    let zeros = vec![0.0; sys.n_particles()];
    let inc = Increment { du, dtheta: &zeros };
    let mut u = 0.0;
    for k in 0..sys.pairs.len() {
        let t = contact::pair(&pair_state(sys, geom, k, Some(inc), temps));
        if t.overlap > 0.0 {
            u += 0.4 * t.force * t.overlap;
        }
    }
    for w in 0..sys.walls.len() {
        for c in 0..sys.walls[w].candidates.len() {
            let t = contact::wall(&wall_state(sys, geom, w, c, Some(inc), temps, loads));
            if t.overlap > 0.0 {
                u += 0.4 * t.force * t.overlap;
            }
        }
    }
    u
}
