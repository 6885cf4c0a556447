//! The chain's load-step predictors.
//!
//! [`Affine`] spreads the wall increments affinely along the chain and shifts
//! the temperatures by the linear interpolation of the wall temperature
//! increments: exact for the isothermal identical chain, a few 1e-3 off in
//! the heat balance of a heated one (the wall contacts' resistance is not
//! half a pair's, and hot particles are larger).
//!
//! [`Series`] uses what makes a chain a chain: at equilibrium every contact
//! carries the same force F and, in steady state, the same heat flow q. Given
//! temperatures, Hertz (eq. 2.4) gives each contact's overlap for a trial F,
//! and the overlaps must add up to the compression the walls impose; the
//! contact radii (eq. 2.12) then give the conductances (eqs. 2.11, 2.18) and
//! the series of resistances the temperatures. Repeated until the
//! temperatures settle (round-off, or 4 passes), this leaves Newton a scaled
//! residual of ~1e-12 instead of ~4e-3, which saves it two iterations
//! (docs/performance.md). Its overlaps and temperature steps are written
//! into the state contact by contact (`advance`), not formed as
//! differences of the predicted displacements and temperatures, so a chain
//! of 1e6 particles starts as close as one of 10. Newton still solves the
//! full equations: the predictor only starts it.

use crate::laws::{hertz, wall};
use crate::load_path::Predictor;
use crate::newton::State;
use crate::system::{ParticleSystem, Vector, WallLoad, WallThermal};

pub struct Affine;

impl Predictor<1> for Affine {
    fn predict(
        &self,
        sys: &ParticleSystem<1>,
        state: &State<1>,
        from: &[WallLoad],
        to: &[WallLoad],
        temps_given: bool,
        du: &mut [Vector<1>],
        temps: &mut [f64],
    ) {
        let l0 = -sys.walls[1].offset_ref;
        // left wall moves +x by its displacement, right wall -x.
        let dl = to[0].displacement_m - from[0].displacement_m;
        let dr = -(to[1].displacement_m - from[1].displacement_m);
        let (tl, tr) = (
            to[0].temperature_k - from[0].temperature_k,
            to[1].temperature_k - from[1].temperature_k,
        );
        let first = from[0].temperature_k == sys.laws.t_ref_k && state.temperatures_k.iter().all(|&t| t == sys.laws.t_ref_k);
        for (i, p) in sys.particles.iter().enumerate() {
            let xi = p.position_ref[0] / l0;
            du[i][0] = dl + (dr - dl) * xi;
            if temps_given {
                continue;
            }
            temps[i] = if first {
                // from the reference state: the conduction profile between the walls
                to[0].temperature_k + (to[1].temperature_k - to[0].temperature_k) * xi
            } else {
                state.temperatures_k[i] + tl + (tr - tl) * xi
            };
        }
    }
}

/// Uniform force and heat flow through the series of contacts (module docs);
/// falls back to [`Affine`] where the chain is not compressed.
pub struct Series;

impl Predictor<1> for Series {
    fn predict(
        &self,
        sys: &ParticleSystem<1>,
        state: &State<1>,
        from: &[WallLoad],
        to: &[WallLoad],
        temps_given: bool,
        du: &mut [Vector<1>],
        temps: &mut [f64],
    ) {
        let Some((phi, _)) = passes(sys, state, from, to, temps_given, du, temps) else {
            return;
        };
        positions(sys, state, to, temps, phi, du);
        if du.iter().any(|u| !u[0].is_finite()) || temps.iter().any(|t| !t.is_finite()) {
            Affine.predict(sys, state, from, to, temps_given, du, temps);
        }
    }

    /// Writes the guess contact by contact (overlaps from the common force,
    /// temperature steps from the common heat flow) rather than as
    /// increments: a chain of 1e6 particles then starts as close to
    /// equilibrium as one of 10 (`load_path::Predictor::advance`).
    fn advance(
        &self,
        sys: &ParticleSystem<1>,
        state: &mut State<1>,
        from: &[WallLoad],
        to: &[WallLoad],
        temps_given: bool,
        du: &mut [Vector<1>],
        temps: &mut [f64],
    ) {
        let compressed = match passes(sys, state, from, to, temps_given, du, temps) {
            Some((phi, heat)) => {
                if write_exact(sys, state, to, temps, phi, heat, du) {
                    return;
                }
                Affine.predict(sys, state, from, to, temps_given, du, temps);
                true
            }
            None => false,
        };
        for (t, s) in temps.iter_mut().zip(&state.temperatures_k) {
            *t -= s;
        }
        state.commit(sys, du, temps, to);
        if !compressed && temps_given {
            du.iter_mut().for_each(|u| u[0] = 0.0);
            let temps = std::mem::take(&mut state.temperatures_k);
            if loaded_contact(sys, state, to, &temps, du) {
                // a slack chain whose commit left a contact overlapping by
                // round-off (1e-19 m at touching): that contact would carry a
                // force of its own scale, which Newton's scaled residual cannot
                // resolve; the shares of the slack again, exactly
                slack_contacts(sys, state, to, &temps);
            }
            state.temperatures_k = temps;
        }
    }
}

/// The heat/mechanics passes: Some((phi, heat)) with the last pass's
/// temperatures in `temps` and w of pair k in `scratch[k + 1]` (force_scale),
/// `heat` whether the temperatures were predicted; None with the affine
/// guess in `scratch` and `temps` where the chain is not compressed.
fn passes(
    sys: &ParticleSystem<1>,
    state: &State<1>,
    from: &[WallLoad],
    to: &[WallLoad],
    temps_given: bool,
    scratch: &mut [Vector<1>],
    temps: &mut [f64],
) -> Option<(f64, bool)> {
    Affine.predict(sys, state, from, to, temps_given, scratch, temps);
    // Temperatures are predicted only on the coupled path, where both
    // walls are held at different temperatures (load_path::choose_path).
    let held = |w: usize| matches!(sys.walls[w].thermal, WallThermal::Temperature { h_w } if h_w > 0.0);
    let heat = !temps_given && held(0) && held(1);
    let Some(mut phi) = force_scale(sys, state, to, temps, scratch) else {
        // Not compressed: the affine guess, unless it leaves contacts
        // loaded at temperatures the path has fixed (cooling a hot chain
        // back to touching: the cold end keeps its overlaps while the hot
        // end shrinks away); then the slack shared along the chain, every
        // contact open or just touching. Not on the coupled path: there an
        // open chain's temperatures are undetermined (no contact conducts),
        // and the affine guess's would be reported as a steady state.
        Affine.predict(sys, state, from, to, temps_given, scratch, temps);
        if temps_given && loaded_contact(sys, state, to, temps, scratch) {
            slack_positions(sys, state, to, temps, scratch);
        }
        return None;
    };
    if heat {
        // Fixed point of the two: it contracts by the weak coupling of
        // radii to temperatures (alpha dT ~ 1e-3 per pass), so a few
        // passes reach round-off; stop there, the rest is Newton's.
        let mut last = f64::INFINITY;
        for _ in 0..MAX_PASSES {
            let change = series_temperatures(sys, to, temps, phi, scratch);
            phi = match force_scale(sys, state, to, temps, scratch) {
                Some(phi) => phi,
                None => {
                    Affine.predict(sys, state, from, to, temps_given, scratch, temps);
                    return None;
                }
            };
            // settled, or down to the round-off of the sums along a long chain
            if change <= 1e-13 || change > 0.5 * last {
                break;
            }
            last = change;
        }
    }
    Some((phi, heat))
}

/// Writes the state at force scale phi into `state`, contact by contact:
/// on the heat path first the temperatures from the common heat flow
/// through the resistances at phi (one more half pass: the radii in w are
/// those of the temperatures before it, within the passes' last change),
/// then every overlap phi^2 / (E w) as the base gap, and the displacements
/// (output only) as their running sum. `scratch[k + 1]` holds w of pair k.
/// Returns false, with `state` untouched, if the guess is not finite or has
/// an overlap past the centres.
fn write_exact(
    sys: &ParticleSystem<1>,
    state: &mut State<1>,
    to: &[WallLoad],
    temps: &mut [f64],
    phi: f64,
    heat: bool,
    scratch: &[Vector<1>],
) -> bool {
    let n = sys.n_particles();
    debug_assert!(sys.walls[0].candidates[0] == 0 && sys.walls[1].candidates[0] == n - 1);
    let c = sys.laws.conductance.factor();
    let pair_resistance = |k: usize| 1.0 / (c * 2.0 * sys.pairs[k].k_star * phi * scratch[k + 1][0]);
    let wall_resistance = |w: usize, temps: &[f64]| {
        let (i, r, e) = wall_contact(sys, w, temps);
        1.0 / wall::conductance(
            c,
            sys.material_of(i).conductivity_w_per_mk,
            sys.walls[w].thermal.h_w(),
            phi * (r / e).cbrt(),
        )
        .0
    };
    if !(phi.is_finite() && phi > 0.0) {
        return false;
    }
    let (mut q, mut r_left, mut r_right) = (0.0, 0.0, 0.0);
    if heat {
        (r_left, r_right) = (wall_resistance(0, temps), wall_resistance(1, temps));
        let total = r_left + r_right + (0..sys.pairs.len()).map(pair_resistance).sum::<f64>();
        q = (to[1].temperature_k - to[0].temperature_k) / total;
        if !(q.is_finite() && total.is_finite()) {
            return false;
        }
        let mut t = to[0].temperature_k + q * r_left;
        temps[0] = t;
        for k in 0..sys.pairs.len() {
            t += q * pair_resistance(k);
            temps[k + 1] = t;
        }
    }
    let dr = |i: usize| sys.radius_change(i, temps[i]).0;
    let wall_overlap = |w: usize| {
        let (i, r, e) = wall_contact(sys, w, temps);
        (i, phi * phi / (e * (r / e).cbrt()), r)
    };
    // A common force with an overlap past the centres (walls driven through
    // each other) solves the equations but no geometry: not a guess. Newton
    // from the affine guess then reports that no equilibrium exists.
    let radius = |i: usize| sys.particles[i].radius_ref + dr(i);
    let crossed = (0..2).any(|w| {
        let (_, overlap, r) = wall_overlap(w);
        overlap >= r
    }) || sys
        .pairs
        .iter()
        .enumerate()
        .any(|(k, p)| phi * phi / (p.e_star * scratch[k + 1][0]) >= radius(p.m) + radius(p.n));
    if crossed {
        return false;
    }
    let g = &mut state.geometry;
    let old = &state.temperatures_k;
    // the displacement of each particle, as positions() forms it, for output
    let (i0, ov0, _) = wall_overlap(0);
    let mut u = g.wall_gap[0][0] + (to[0].displacement_m - g.wall_displacement[0]) + dr(i0) - ov0;
    g.wall_gap[0][0] = ov0 - dr(i0);
    g.displacement[i0][0] += u;
    for (k, p) in sys.pairs.iter().enumerate() {
        let overlap = phi * phi / (p.e_star * scratch[k + 1][0]);
        let (dr_m, dr_n) = (dr(p.m), dr(p.n));
        u += g.pair_gap[k] + dr_m + dr_n - overlap;
        let gap = overlap - dr_m - dr_n;
        let length = sys.particles[p.m].radius_ref + sys.particles[p.n].radius_ref - gap;
        g.pair_gap[k] = gap;
        g.pair_length[k] = length;
        g.pair_vector[k][0] = length;
        g.displacement[p.n][0] += u;
        g.pair_dt[k] = if heat {
            // T_m - T_n of the heat flow q through the pair's resistance
            -q * pair_resistance(k)
        } else {
            g.pair_dt[k] + (temps[p.m] - old[p.m]) - (temps[p.n] - old[p.n])
        };
    }
    let (i1, ov1, _) = wall_overlap(1);
    g.wall_gap[1][0] = ov1 - dr(i1);
    for (w, i) in [(0, i0), (1, i1)] {
        g.wall_dt[w][0] = if heat {
            // T_particle - T_wall: heat q enters at the left wall and leaves at the right
            if w == 0 {
                q * r_left
            } else {
                -q * r_right
            }
        } else {
            g.wall_dt[w][0] + (temps[i] - old[i]) - (to[w].temperature_k - g.wall_temperature[w])
        };
        g.wall_displacement[w] = to[w].displacement_m;
        g.wall_temperature[w] = to[w].temperature_k;
    }
    state.temperatures_k.copy_from_slice(temps);
    true
}

// At a common force F, with phi = (3F/4)^(1/3), a contact of modulus E and
// radius rho (E*, R* for a pair; E/(1-nu^2), R for a wall, eqs. 2.16-2.17)
// has overlap phi^2 / (E w) and contact radius phi w, w = (rho/E)^(1/3).

/// x^(1/3) by Newton from a nearby root (the neighbouring contact's):
/// libm's cbrt costs ~150 instructions, two Newton steps ~20, and the
/// result is checked against x so a poor guess falls back to cbrt.
fn cbrt_near(x: f64, guess: f64) -> f64 {
    let mut w = guess;
    for _ in 0..2 {
        w = (2.0 * w + x / (w * w)) / 3.0;
    }
    if ((w * w * w - x) / x).abs() < 1e-14 {
        w
    } else {
        x.cbrt()
    }
}

fn wall_contact(sys: &ParticleSystem<1>, w: usize, temps: &[f64]) -> (usize, f64, f64) {
    let i = sys.walls[w].candidates[0];
    let r = sys.particles[i].radius_ref + sys.radius_change(i, temps[i]).0;
    (i, r, sys.material_of(i).plane_modulus())
}

/// The compression the walls impose, shared as one force: phi, or None if the
/// chain is not compressed. Leaves w of pair k in `scratch[k + 1]`.
fn force_scale(sys: &ParticleSystem<1>, state: &State<1>, to: &[WallLoad], temps: &[f64], scratch: &mut [Vector<1>]) -> Option<f64> {
    let g = &state.geometry;
    // sum of all overlaps = gaps + wall moves + both radius changes of every
    // particle; `size` sums the terms' magnitudes for its round-off
    let (mut interference, mut size, mut compliance) = (0.0, 0.0, 0.0);
    for (w, load) in to.iter().enumerate() {
        let (_, r, e) = wall_contact(sys, w, temps);
        interference += g.wall_gap[w][0] + (load.displacement_m - g.wall_displacement[w]);
        size += g.wall_gap[w][0].abs() + load.displacement_m.abs() + g.wall_displacement[w].abs();
        compliance += 1.0 / (e * (r / e).cbrt());
    }
    // pairs run along the chain (k, k + 1): each radius is computed once
    let dr = |i: usize| sys.radius_change(i, temps[i]).0;
    let dr0 = dr(0);
    interference += 2.0 * dr0;
    size += 2.0 * dr0.abs();
    let mut r_m = sys.particles[0].radius_ref + dr0;
    let mut w = 0.0;
    for (k, p) in sys.pairs.iter().enumerate() {
        let dr_n = dr(p.n);
        let r_n = sys.particles[p.n].radius_ref + dr_n;
        let x = hertz::reduced_radius(r_m, r_n).0 / p.e_star;
        w = if k == 0 { x.cbrt() } else { cbrt_near(x, w) };
        scratch[k + 1][0] = w;
        interference += g.pair_gap[k] + 2.0 * dr_n;
        size += g.pair_gap[k].abs() + 2.0 * dr_n.abs();
        compliance += 1.0 / (p.e_star * w);
        r_m = r_n;
    }
    // An interference within 64 ulps of its terms' sizes is round-off: the
    // chain is touching, and its force, (interference / compliance)^(3/2),
    // would be below the round-off of any force Newton can balance (1e-18 N
    // at 1e-18 m).
    let touching = interference <= 64.0 * f64::EPSILON * size;
    (!touching && compliance.is_finite()).then(|| (interference / compliance).sqrt())
}

/// The overlap of every contact for displacement increments `du` from the
/// committed state, in chain order: left wall, pairs, right wall.
fn overlaps(sys: &ParticleSystem<1>, state: &State<1>, to: &[WallLoad], temps: &[f64], du: &[Vector<1>]) -> Vec<f64> {
    let g = &state.geometry;
    let dr = |i: usize| sys.radius_change(i, temps[i]).0;
    let (i0, i1) = (sys.walls[0].candidates[0], sys.walls[1].candidates[0]);
    let mut out = Vec::with_capacity(sys.pairs.len() + 2);
    out.push(g.wall_gap[0][0] + (to[0].displacement_m - g.wall_displacement[0]) + dr(i0) - du[i0][0]);
    for (k, p) in sys.pairs.iter().enumerate() {
        out.push(g.pair_gap[k] + dr(p.m) + dr(p.n) - (du[p.n][0] - du[p.m][0]));
    }
    out.push(g.wall_gap[1][0] + (to[1].displacement_m - g.wall_displacement[1]) + dr(i1) + du[i1][0]);
    out
}

/// Does any contact overlap at increments `du`?
fn loaded_contact(sys: &ParticleSystem<1>, state: &State<1>, to: &[WallLoad], temps: &[f64], du: &[Vector<1>]) -> bool {
    overlaps(sys, state, to, temps, du).iter().any(|&o| o > 0.0)
}

/// The opening of each contact (chain order, as `overlaps`) of a chain that
/// is not compressed: the slack, minus the sum of the overlaps (>= 0 up to
/// round-off, taken as 0 below it), shared in proportion to the contact's
/// length (a wall contact its particle's radius, a pair both radii), as the
/// affine guess shares a wall's move from the reference state.
fn slack_shares(sys: &ParticleSystem<1>, state: &State<1>, to: &[WallLoad], temps: &[f64], du: &[Vector<1>]) -> Vec<f64> {
    let slack = -overlaps(sys, state, to, temps, du).iter().sum::<f64>();
    let slack = if slack > 0.0 { slack } else { 0.0 };
    let r = |i: usize| sys.particles[i].radius_ref + sys.radius_change(i, temps[i]).0;
    let (i0, i1) = (sys.walls[0].candidates[0], sys.walls[1].candidates[0]);
    let mut lengths = vec![r(i0)];
    lengths.extend(sys.pairs.iter().map(|p| r(p.m) + r(p.n)));
    lengths.push(r(i1));
    let total: f64 = lengths.iter().sum();
    lengths.iter().map(|l| slack * l / total).collect()
}

/// Displacement increments that open every contact by its share of the slack.
fn slack_positions(sys: &ParticleSystem<1>, state: &State<1>, to: &[WallLoad], temps: &[f64], du: &mut [Vector<1>]) {
    let open = slack_shares(sys, state, to, temps, du);
    let g = &state.geometry;
    let dr = |i: usize| sys.radius_change(i, temps[i]).0;
    let i0 = sys.walls[0].candidates[0];
    du[i0][0] = g.wall_gap[0][0] + (to[0].displacement_m - g.wall_displacement[0]) + dr(i0) + open[0];
    for (k, p) in sys.pairs.iter().enumerate() {
        du[p.n][0] = du[p.m][0] + g.pair_gap[k] + dr(p.m) + dr(p.n) + open[k + 1];
    }
}

/// The shares of the slack written into the committed base contact by
/// contact (as `write_exact` writes the overlaps of a compressed chain),
/// so a touching contact has overlap exactly 0, not round-off.
fn slack_contacts(sys: &ParticleSystem<1>, state: &mut State<1>, to: &[WallLoad], temps: &[f64]) {
    let zero = vec![Vector::<1>::zeros(); sys.n_particles()];
    let open = slack_shares(sys, state, to, temps, &zero);
    let dr = |i: usize| sys.radius_change(i, temps[i]).0;
    let (i0, i1) = (sys.walls[0].candidates[0], sys.walls[1].candidates[0]);
    let g = &mut state.geometry;
    g.wall_gap[0][0] = -open[0] - dr(i0);
    g.wall_gap[1][0] = -open[open.len() - 1] - dr(i1);
    for (k, p) in sys.pairs.iter().enumerate() {
        let gap = -open[k + 1] - dr(p.m) - dr(p.n);
        let length = sys.particles[p.m].radius_ref + sys.particles[p.n].radius_ref - gap;
        g.pair_gap[k] = gap;
        g.pair_length[k] = length;
        g.pair_vector[k][0] = length;
    }
}

/// Heat-and-mechanics passes at most: the first solve from the touching
/// state needs 3-4 to reach round-off, a warm step 1-2.
const MAX_PASSES: usize = 4;

/// Temperatures from the series of contact resistances at force scale phi.
/// Returns the largest change of a temperature relative to the largest temperature.
fn series_temperatures(sys: &ParticleSystem<1>, to: &[WallLoad], temps: &mut [f64], phi: f64, scratch: &mut [Vector<1>]) -> f64 {
    let c = sys.laws.conductance.factor();
    let wall_resistance = |w: usize, temps: &[f64]| {
        let (i, r, e) = wall_contact(sys, w, temps);
        let a = phi * (r / e).cbrt();
        1.0 / wall::conductance(c, sys.material_of(i).conductivity_w_per_mk, sys.walls[w].thermal.h_w(), a).0
    };
    let (r_left, r_right) = (wall_resistance(0, temps), wall_resistance(1, temps));
    let mut total = r_left + r_right;
    for (k, p) in sys.pairs.iter().enumerate() {
        // scratch holds w; replace it by the pair's resistance 1/(c 2 k* a)
        let r = 1.0 / (c * 2.0 * p.k_star * phi * scratch[k + 1][0]);
        scratch[k + 1][0] = r;
        total += r;
    }
    let q = (to[1].temperature_k - to[0].temperature_k) / total;
    let (mut change, mut level) = (0.0f64, 0.0f64);
    let mut t = to[0].temperature_k + q * r_left;
    for (i, old) in temps.iter_mut().enumerate() {
        if i > 0 {
            t += q * scratch[i][0];
        }
        change = change.max((t - *old).abs());
        level = level.max(t.abs());
        *old = t;
    }
    change / level
}

/// Displacement increments that give every contact the overlap of force scale phi.
fn positions(sys: &ParticleSystem<1>, state: &State<1>, to: &[WallLoad], temps: &[f64], phi: f64, du: &mut [Vector<1>]) {
    let g = &state.geometry;
    let dr = |i: usize| sys.radius_change(i, temps[i]).0;
    let (i0, r, e) = wall_contact(sys, 0, temps);
    let overlap = phi * phi / (e * (r / e).cbrt());
    du[i0][0] = g.wall_gap[0][0] + (to[0].displacement_m - g.wall_displacement[0]) + dr(i0) - overlap;
    for (k, p) in sys.pairs.iter().enumerate() {
        // du[k + 1] holds w of pair k (force_scale)
        let overlap = phi * phi / (p.e_star * du[k + 1][0]);
        du[p.n][0] = du[p.m][0] + g.pair_gap[k] + dr(p.m) + dr(p.n) - overlap;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assembly;
    use crate::chain::{Chain, ChainLoad, ChainSpec};
    use crate::linear::BlockTridiagonal;
    use crate::material::Material;

    /// Scaled force and heat residuals of the predicted state (Newton's measure).
    fn predicted_residual(p: &dyn Predictor<1>, spec: ChainSpec, eps: f64, t_left: f64, t_right: f64) -> (f64, f64) {
        let chain = Chain::new(spec.clone()).unwrap();
        let load = ChainLoad::strain(&spec, eps, t_left, t_right).unwrap();
        let (sys, mut state) = (chain.system.clone(), chain.state.clone());
        let (from, to) = (ChainLoad::reference(&spec).walls(), load.walls());
        let n = sys.n_particles();
        let (mut du, mut temps) = (vec![Vector::<1>::zeros(); n], vec![0.0; n]);
        p.advance(&sys, &mut state, &from, &to, false, &mut du, &mut temps);
        let mut res = vec![0.0; sys.n_unknowns()];
        let free = vec![true; sys.n_unknowns()];
        let s =
            assembly::assemble::<1, BlockTridiagonal<2>>(&sys, &state.geometry, None, &state.temperatures_k, &to, &free, &mut res, None);
        let rf = res.iter().step_by(2).fold(0.0f64, |a, r| a.max(r.abs())) / s.max_force;
        let rq = res.iter().skip(1).step_by(2).fold(0.0f64, |a, r| a.max(r.abs())) / s.max_heat;
        (rf, rq)
    }

    #[test]
    fn series_prediction_leaves_newton_little_to_do() {
        // Heated chains of several sizes and materials: the affine guess is
        // off by ~1e-3 in the heat balance; the series guess must be two
        // orders of magnitude closer. 1e-5 leaves room for the coupling of
        // temperatures and radii the passes leave (1.7e-7 measured after two
        // passes at N = 10, 293 -> 593 K).
        for (m, n, t_right) in [
            (Material::ss304(), 1, 593.0),
            (Material::ss304(), 10, 593.0),
            (Material::ss304(), 1000, 1493.0),
            (Material::teflon(), 50, 393.0),
            (Material::aluminium(), 200, 793.0),
        ] {
            let spec = ChainSpec::new(m, n, 3.175e-3);
            let (af, aq) = predicted_residual(&Affine, spec.clone(), 0.02, 293.0, t_right);
            let (sf, sq) = predicted_residual(&Series, spec, 0.02, 293.0, t_right);
            assert!(sf < 1e-5 && sq < 1e-5, "N = {n}: series residuals {sf:.2e} {sq:.2e}");
            // (one particle between identical walls: the affine guess is exact already)
            let affine_exact = af.max(aq) < 1e-12;
            assert!(
                affine_exact || sf.max(sq) < 1e-2 * af.max(aq),
                "N = {n}: series {sf:.2e}/{sq:.2e} vs affine {af:.2e}/{aq:.2e}"
            );
        }
    }

    #[test]
    fn a_long_chain_starts_as_close_as_a_short_one() {
        // Formed from the predicted displacements and temperatures, the
        // guess of a 3e5 chain was off by 5.7e-7 in force and 2.4e-7 in heat
        // (round-off of displacements 1e5 overlaps long and of temperatures
        // 1e4 steps high), against 1.4e-14 at N = 10, and it cost Newton an
        // iteration. Contact by contact both are at round-off (1.5e-15
        // measured): 1e-12 and ten times the short chain's allow for the
        // passes' last change but not for any growth with N.
        let short = predicted_residual(&Series, ChainSpec::new(Material::ss304(), 10, 3.175e-3), 0.02, 293.0, 593.0);
        let long = predicted_residual(&Series, ChainSpec::new(Material::ss304(), 300_000, 3.175e-3), 0.02, 293.0, 593.0);
        let (s, l) = (short.0.max(short.1), long.0.max(long.1));
        assert!(l < 1e-12 && l <= 10.0 * s.max(1e-14), "N = 3e5: {l:.2e}, N = 10: {s:.2e}");
    }

    #[test]
    fn the_written_guess_is_one_state() {
        // Overlaps and temperature steps are written per contact, the
        // displacements and temperatures as running sums: they must describe
        // the same state, to round-off of the sums (1e-12 of the chain's
        // length and of its temperature level: 1e3 terms of ~1e-16 each).
        let spec = ChainSpec::new(Material::aluminium(), 1000, 3.175e-3);
        let chain = Chain::new(spec.clone()).unwrap();
        let (sys, mut state) = (chain.system.clone(), chain.state.clone());
        let (from, to) = (
            ChainLoad::reference(&spec).walls(),
            ChainLoad::strain(&spec, 0.02, 293.0, 793.0).unwrap().walls(),
        );
        let n = sys.n_particles();
        let (mut du, mut temps) = (vec![Vector::<1>::zeros(); n], vec![0.0; n]);
        Series.advance(&sys, &mut state, &from, &to, false, &mut du, &mut temps);
        let g = &state.geometry;
        let (length, t_level) = (spec.length_ref(), 793.0);
        for (k, p) in sys.pairs.iter().enumerate() {
            let (xm, xn) = (g.position(&sys, p.m)[0], g.position(&sys, p.n)[0]);
            let gap = sys.particles[p.m].radius_ref + sys.particles[p.n].radius_ref - (xn - xm);
            assert!(
                (gap - g.pair_gap[k]).abs() <= 1e-12 * length,
                "pair {k}: gap {gap:e} vs {:e}",
                g.pair_gap[k]
            );
            let dt = state.temperatures_k[p.m] - state.temperatures_k[p.n];
            assert!(
                (dt - g.pair_dt[k]).abs() <= 1e-12 * t_level,
                "pair {k}: dT {dt:e} vs {:e}",
                g.pair_dt[k]
            );
        }
        let right = sys.walls[1].candidates[0];
        assert!((state.temperatures_k[right] - 793.0 - g.wall_dt[1][0]).abs() <= 1e-12 * t_level);
        assert!((state.temperatures_k[0] - 293.0 - g.wall_dt[0][0]).abs() <= 1e-12 * t_level);
    }

    #[test]
    fn walls_driven_through_each_other_have_no_equilibrium() {
        // One force shared by every contact solves the equations at any
        // compression, even with overlaps past the centres; that is no
        // geometry, and the solve must say that no equilibrium exists (the
        // FMU then discards the step) rather than return it.
        let spec = ChainSpec::new(Material::ss304(), 10, 3.175e-3);
        let mut chain = Chain::new(spec.clone()).unwrap();
        let load = ChainLoad {
            left_displacement_m: 0.0,
            right_displacement_m: 1.5 * spec.length_ref(),
            t_left_k: 293.0,
            t_right_k: 293.0,
        };
        assert!(chain.solve(load, &crate::load_path::PathOptions::default()).is_err());
    }

    #[test]
    fn walls_pulled_apart_fall_back_to_the_affine_guess() {
        let spec = ChainSpec::new(Material::ss304(), 10, 3.175e-3);
        let chain = Chain::new(spec.clone()).unwrap();
        let (from, to) = (
            ChainLoad::reference(&spec).walls(),
            ChainLoad::strain(&spec, -0.01, 293.0, 593.0).unwrap().walls(),
        );
        let n = spec.n_particles;
        let mut a = (vec![Vector::<1>::zeros(); n], vec![0.0; n]);
        let mut s = a.clone();
        Affine.predict(&chain.system, &chain.state, &from, &to, false, &mut a.0, &mut a.1);
        Series.predict(&chain.system, &chain.state, &from, &to, false, &mut s.0, &mut s.1);
        assert_eq!(a, s);
    }

    #[test]
    fn insulated_walls_keep_the_temperatures_the_path_fixes() {
        // Both walls insulated: the path holds T_ref, whatever the wall
        // temperatures say; a guess built on the hot walls' profile would
        // expand the particles into each other (this failed to converge).
        for (m, eps) in [(Material::ss304(), 0.0), (Material::teflon(), 0.0), (Material::teflon(), -0.01)] {
            let mut spec = ChainSpec::new(m, 10, 3.175e-3);
            spec.h_wall_left = 0.0;
            spec.h_wall_right = 0.0;
            let load = ChainLoad::strain(&spec, eps, 293.0, 1493.0).unwrap();
            let mut chain = Chain::new(spec).unwrap();
            let r = chain.solve(load, &crate::load_path::PathOptions::default()).unwrap();
            let sol = chain.solution();
            assert_eq!(r.newton_iterations, 0, "the touching state needs no iteration");
            assert_eq!(sol.wall_force_n, 0.0);
            assert!(sol.particles.iter().all(|p| p.temperature_k == 293.0));
        }
    }
}
