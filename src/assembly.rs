//! Residual and Jacobian of the whole system (eqs. 2.1, 2.2): the sum of
//! contact and wall forces and heat flows on every free particle, written
//! once for any dimension and any [`LinearSystem`].
//!
//! Unknowns per particle i: displacement components at rows i(D+1)..i(D+1)+D-1
//! (increments from the geometry's base), temperature at row i(D+1)+D.
//! Residual rows: force on the particle (N) and net heat into it (W).

use crate::contact::{self, PairState, PairTerms, WallState, WallTerms};
use crate::geometry::{Geometry, Increment};
use crate::linear::LinearSystem;
use crate::system::{ParticleSystem, WallLoad};

/// What a residual evaluation learned about the scales of the state.
#[derive(Debug, Clone, Copy, Default)]
pub struct Scales {
    /// Largest contact force (N).
    pub max_force: f64,
    /// Largest contact heat flow (W).
    pub max_heat: f64,
    /// Largest normal contact stiffness dF/dg (N/m).
    pub max_stiffness: f64,
    /// Largest contact conductance (W/K).
    pub max_conductance: f64,
}

#[inline(always)]
pub fn pair_state<const D: usize>(
    sys: &ParticleSystem<D>,
    geom: &Geometry<D>,
    k: usize,
    inc: Option<Increment<D>>,
    temps: &[f64],
) -> PairState<D> {
    let p = &sys.pairs[k];
    let (vector, length, gap) = match inc {
        Some(i) => geom.moved_pair(k, &i.du[p.m], &i.du[p.n]),
        None => (geom.pair_vector[k], geom.pair_length[k], geom.pair_gap[k]),
    };
    let t = |i: usize| temps[i] + inc.map_or(0.0, |x| x.dtheta[i]);
    PairState {
        vector,
        length,
        gap,
        radius_ref: [sys.particles[p.m].radius_ref, sys.particles[p.n].radius_ref],
        radius_change: [sys.radius_change(p.m, t(p.m)), sys.radius_change(p.n, t(p.n))],
        temperature_difference: geom.pair_dt(sys, k, inc.map(|x| x.dtheta)),
        e_star: p.e_star,
        k_star: p.k_star,
        c: sys.laws.conductance.factor(),
    }
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn wall_state<const D: usize>(
    sys: &ParticleSystem<D>,
    geom: &Geometry<D>,
    w: usize,
    c: usize,
    inc: Option<Increment<D>>,
    temps: &[f64],
    loads: &[WallLoad],
) -> WallState<D> {
    let wall = &sys.walls[w];
    let i = wall.candidates[c];
    let mut gap = geom.wall_gap[w][c] + (loads[w].displacement_m - geom.wall_displacement[w]);
    let mut dt = geom.wall_dt[w][c] - (loads[w].temperature_k - geom.wall_temperature[w]);
    let mut t = temps[i];
    if let Some(inc) = inc {
        gap -= wall.normal.dot(&inc.du[i]);
        dt += inc.dtheta[i];
        t += inc.dtheta[i];
    }
    let mat = sys.material_of(i);
    WallState {
        normal: wall.normal,
        gap,
        radius_ref: sys.particles[i].radius_ref,
        radius_change: sys.radius_change(i, t),
        temperature_difference: dt,
        plane_modulus: mat.plane_modulus(),
        conductivity: mat.conductivity_w_per_mk,
        thermal: wall.thermal,
        c: sys.laws.conductance.factor(),
    }
}

/// Evaluates the residual (and, if `jac` is given, the Jacobian) at the base
/// (temperatures `temps`) moved by the increments `inc`. Rows of fixed unknowns (`free[row] == false`) get
/// a zero residual and an identity row; their columns are dropped, since
/// their increments are zero.
#[allow(clippy::too_many_arguments)]
pub fn assemble<const D: usize, M: LinearSystem>(
    sys: &ParticleSystem<D>,
    geom: &Geometry<D>,
    inc: Option<Increment<D>>,
    temps: &[f64],
    loads: &[WallLoad],
    free: &[bool],
    residual: &mut [f64],
    mut jac: Option<&mut M>,
) -> Scales {
    let b = D + 1;
    residual.fill(0.0);
    if let Some(j) = jac.as_deref_mut() {
        j.reset(sys.n_unknowns());
    }
    let mut scales = Scales::default();
    let all_free = free.iter().all(|&f| f);

    for k in 0..sys.pairs.len() {
        let t: PairTerms<D> = contact::pair(&pair_state(sys, geom, k, inc, temps));
        if t.overlap <= 0.0 {
            continue;
        }
        scales.max_force = scales.max_force.max(t.force);
        scales.max_heat = scales.max_heat.max(t.heat.abs());
        scales.max_stiffness = scales.max_stiffness.max(-t.k_uu.trace());
        scales.max_conductance = scales.max_conductance.max(t.dq_dt[0].abs());
        let (m, n) = (sys.pairs[k].m, sys.pairs[k].n);
        let (um, un, tm, tn) = (m * b, n * b, m * b + D, n * b + D);
        for c in 0..D {
            residual[un + c] += t.force * t.normal[c];
            residual[um + c] -= t.force * t.normal[c];
        }
        residual[tn] += t.heat;
        residual[tm] -= t.heat;
        if let Some(j) = jac.as_deref_mut() {
            // d(r_n)/d(x_n) and d(r_n)/d(x_m), row-major (D+1)^2 blocks; the
            // rows of m are their negatives (action and reaction).
            let mut nn = [0.0; 16];
            let mut nm = [0.0; 16];
            for r in 0..D {
                for c in 0..D {
                    nn[r * b + c] = t.k_uu[(r, c)];
                    nm[r * b + c] = -t.k_uu[(r, c)];
                }
                nn[r * b + D] = t.normal[r] * t.df_dt[1];
                nm[r * b + D] = t.normal[r] * t.df_dt[0];
                nn[D * b + r] = t.dq_du[r];
                nm[D * b + r] = -t.dq_du[r];
            }
            nn[D * b + D] = t.dq_dt[1];
            nm[D * b + D] = t.dq_dt[0];
            if all_free || (free[um] && free[tm] && free[un] && free[tn]) {
                j.add_pair(m, n, b, &nn[..b * b], &nm[..b * b]);
                continue;
            }
            // fixed unknowns: drop their rows and columns
            let mut mn = [0.0; 16];
            let mut mm = [0.0; 16];
            for x in 0..b * b {
                mn[x] = -nn[x];
                mm[x] = -nm[x];
            }
            let (fu_m, ft_m, fu_n, ft_n) = (free[um], free[tm], free[un], free[tn]);
            let fm = |x: usize| if x < D { fu_m } else { ft_m };
            let fnn = |x: usize| if x < D { fu_n } else { ft_n };
            for r in 0..b {
                for c in 0..b {
                    let x = r * b + c;
                    if !(fnn(r) && fnn(c)) {
                        nn[x] = 0.0;
                    }
                    if !(fnn(r) && fm(c)) {
                        nm[x] = 0.0;
                    }
                    if !(fm(r) && fnn(c)) {
                        mn[x] = 0.0;
                    }
                    if !(fm(r) && fm(c)) {
                        mm[x] = 0.0;
                    }
                }
            }
            j.add_block(n, n, b, &nn[..b * b]);
            j.add_block(n, m, b, &nm[..b * b]);
            j.add_block(m, n, b, &mn[..b * b]);
            j.add_block(m, m, b, &mm[..b * b]);
        }
    }

    for w in 0..sys.walls.len() {
        for c in 0..sys.walls[w].candidates.len() {
            let s = wall_state(sys, geom, w, c, inc, temps, loads);
            let t: WallTerms<D> = contact::wall(&s);
            if t.overlap <= 0.0 {
                continue;
            }
            scales.max_force = scales.max_force.max(t.force);
            scales.max_heat = scales.max_heat.max(t.heat.abs());
            scales.max_stiffness = scales.max_stiffness.max(-t.k_uu.trace());
            scales.max_conductance = scales.max_conductance.max(t.dq_dt.abs());
            let i = sys.walls[w].candidates[c];
            let (ui, ti) = (i * b, i * b + D);
            for r in 0..D {
                residual[ui + r] += t.force * s.normal[r];
            }
            residual[ti] -= t.heat;
            if let Some(j) = jac.as_deref_mut() {
                let mut put = |r: usize, c: usize, v: f64| {
                    if free[r] && free[c] {
                        j.add(r, c, v);
                    }
                };
                for r in 0..D {
                    for cc in 0..D {
                        put(ui + r, ui + cc, t.k_uu[(r, cc)]);
                    }
                    put(ui + r, ti, s.normal[r] * t.df_dt);
                    put(ti, ui + r, -t.dq_du[r]);
                }
                put(ti, ti, -t.dq_dt);
            }
        }
    }

    for (r, f) in free.iter().enumerate() {
        if !f {
            residual[r] = 0.0;
            if let Some(j) = jac.as_deref_mut() {
                j.add(r, r, 1.0);
            }
        }
    }
    scales
}

/// One contact of a solved state, for results and analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactRecord {
    pub kind: ContactKind,
    /// Overlap: g for a pair, delta for a wall (m). Negative when open.
    pub overlap_m: f64,
    pub force_n: f64,
    pub contact_radius_m: f64,
    /// Heat m -> n for a pair, particle -> wall for a wall (W).
    pub heat_w: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactKind {
    Pair { m: usize, n: usize },
    Wall { wall: usize, particle: usize },
}

/// Every candidate contact at the base geometry (open ones included, with zero force).
pub fn contacts<const D: usize>(sys: &ParticleSystem<D>, geom: &Geometry<D>, temps: &[f64], loads: &[WallLoad]) -> Vec<ContactRecord> {
    let mut out = Vec::with_capacity(sys.pairs.len() + 2);
    for k in 0..sys.pairs.len() {
        let t = contact::pair(&pair_state(sys, geom, k, None, temps));
        out.push(ContactRecord {
            kind: ContactKind::Pair {
                m: sys.pairs[k].m,
                n: sys.pairs[k].n,
            },
            overlap_m: t.overlap,
            force_n: t.force,
            contact_radius_m: t.contact_radius,
            heat_w: t.heat,
        });
    }
    for w in 0..sys.walls.len() {
        for c in 0..sys.walls[w].candidates.len() {
            let t = contact::wall(&wall_state(sys, geom, w, c, None, temps, loads));
            out.push(ContactRecord {
                kind: ContactKind::Wall {
                    wall: w,
                    particle: sys.walls[w].candidates[c],
                },
                overlap_m: t.overlap,
                force_n: t.force,
                contact_radius_m: t.contact_radius,
                heat_w: t.heat,
            });
        }
    }
    out
}
