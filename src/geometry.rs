//! Contact geometry kept relative to a moving base, so that overlaps stay
//! exact in long chains and large beds.
//!
//! An overlap g = R_m + R_n - |x_n - x_m| is a small difference of large
//! numbers when positions are absolute: in a chain of 1e6 particles it would
//! lose six digits. Instead each pair keeps its own centre-to-centre vector
//! and reference gap, and each wall contact its own overlap, at a base state;
//! Newton moves particles by increments from that base, and every accepted
//! step is folded into the base ("commit"). The increments shrink as Newton
//! converges, so the committed geometry carries full relative precision
//! whatever the size of the bed.
//!
//! Temperature differences across contacts get the same treatment: in a
//! long chain neighbours differ by 1e-4 K at 600 K, so the base keeps T_m - T_n
//! per pair and T - T_wall per wall contact, updated by increments.

use crate::system::{ParticleSystem, Vector, WallLoad};

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Geometry<const D: usize> {
    /// Per pair: x_n - x_m at the base.
    pub pair_vector: Vec<Vector<D>>,
    /// Per pair: |x_n - x_m| at the base.
    pub pair_length: Vec<f64>,
    /// Per pair: R_ref,m + R_ref,n - |x_n - x_m| at the base (radius changes excluded).
    pub pair_gap: Vec<f64>,
    /// Per wall, per candidate: R_ref - (normal . x - plane) at the base.
    pub wall_gap: Vec<Vec<f64>>,
    /// Per wall: the displacement the base was computed for.
    pub wall_displacement: Vec<f64>,
    /// Total displacement of every particle from its reference position (for output only).
    pub displacement: Vec<Vector<D>>,
    /// Per pair: T_m - T_n at the base.
    pub pair_dt: Vec<f64>,
    /// Per wall, per candidate: T_particle - T_wall at the base.
    pub wall_dt: Vec<Vec<f64>>,
    /// Per wall: the wall temperature the base was computed for.
    pub wall_temperature: Vec<f64>,
}

/// Increments from the base: displacements and temperatures of every particle.
#[derive(Clone, Copy)]
pub struct Increment<'a, const D: usize> {
    pub du: &'a [Vector<D>],
    pub dtheta: &'a [f64],
}

/// A reference gap within round-off of zero (|gap| < 1e-12 of the size)
/// is a touching contact: exactly zero, so that the touching state carries
/// no force instead of round-off forces that no Newton step can balance.
fn snap(gap: f64, size: f64) -> f64 {
    if gap.abs() < 1e-12 * size {
        0.0
    } else {
        gap
    }
}

impl<const D: usize> Geometry<D> {
    /// The reference geometry (no displacement, walls at their reference planes).
    pub fn reference(sys: &ParticleSystem<D>) -> Self {
        let mut g = Geometry {
            pair_vector: Vec::with_capacity(sys.pairs.len()),
            pair_length: Vec::with_capacity(sys.pairs.len()),
            pair_gap: Vec::with_capacity(sys.pairs.len()),
            wall_gap: Vec::with_capacity(sys.walls.len()),
            wall_displacement: vec![0.0; sys.walls.len()],
            displacement: vec![Vector::<D>::zeros(); sys.particles.len()],
            pair_dt: vec![0.0; sys.pairs.len()],
            wall_dt: sys.walls.iter().map(|w| vec![0.0; w.candidates.len()]).collect(),
            wall_temperature: vec![sys.laws.t_ref_k; sys.walls.len()],
        };
        for p in &sys.pairs {
            let (a, b) = (&sys.particles[p.m], &sys.particles[p.n]);
            let d = b.position_ref - a.position_ref;
            let len = d.norm();
            g.pair_vector.push(d);
            g.pair_length.push(len);
            g.pair_gap
                .push(snap(a.radius_ref + b.radius_ref - len, a.radius_ref + b.radius_ref));
        }
        for w in &sys.walls {
            g.wall_gap.push(
                w.candidates
                    .iter()
                    .map(|&i| {
                        let p = &sys.particles[i];
                        snap(p.radius_ref - (w.normal.dot(&p.position_ref) - w.offset_ref), p.radius_ref)
                    })
                    .collect(),
            );
        }
        g
    }

    /// Pair k after moving m by du_m and n by du_n from the base: the new
    /// centre-to-centre vector, its length, and the new reference gap.
    /// |d + e| - |d| is evaluated as (2 d.e + e.e) / (|d + e| + |d|), free of cancellation.
    #[inline]
    pub fn moved_pair(&self, k: usize, du_m: &Vector<D>, du_n: &Vector<D>) -> (Vector<D>, f64, f64) {
        let d = self.pair_vector[k];
        let e = du_n - du_m;
        let nd = d + e;
        let len = nd.norm();
        let dl = if len + self.pair_length[k] > 0.0 {
            (2.0 * d.dot(&e) + e.dot(&e)) / (len + self.pair_length[k])
        } else {
            0.0
        };
        (nd, len, self.pair_gap[k] - dl)
    }

    /// The base temperature difference of pair k moved by the increments.
    #[inline]
    pub fn pair_dt(&self, sys: &ParticleSystem<D>, k: usize, dtheta: Option<&[f64]>) -> f64 {
        let p = &sys.pairs[k];
        match dtheta {
            Some(t) => self.pair_dt[k] + (t[p.m] - t[p.n]),
            None => self.pair_dt[k],
        }
    }

    /// Folds increments (per particle) and the walls' new loads into the base.
    pub fn commit(&mut self, sys: &ParticleSystem<D>, inc: Increment<D>, loads: &[WallLoad]) {
        let (du, dt) = (inc.du, inc.dtheta);
        for (k, p) in sys.pairs.iter().enumerate() {
            let (nd, len, gap) = self.moved_pair(k, &du[p.m], &du[p.n]);
            self.pair_vector[k] = nd;
            self.pair_length[k] = len;
            self.pair_gap[k] = gap;
            self.pair_dt[k] += dt[p.m] - dt[p.n];
        }
        for (w, wall) in sys.walls.iter().enumerate() {
            let dw = loads[w].displacement_m - self.wall_displacement[w];
            let dtw = loads[w].temperature_k - self.wall_temperature[w];
            for (c, &i) in wall.candidates.iter().enumerate() {
                self.wall_gap[w][c] += dw - wall.normal.dot(&du[i]);
                self.wall_dt[w][c] += dt[i] - dtw;
            }
            self.wall_displacement[w] = loads[w].displacement_m;
            self.wall_temperature[w] = loads[w].temperature_k;
        }
        for (u, d) in self.displacement.iter_mut().zip(du) {
            *u += d;
        }
    }

    /// Current centre of particle i (absolute; for output, not for overlaps).
    pub fn position(&self, sys: &ParticleSystem<D>, i: usize) -> Vector<D> {
        sys.particles[i].position_ref + self.displacement[i]
    }
}
