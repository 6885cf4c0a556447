//! Interface schemes for one load step. All converge on the same measure:
//! the largest change of an interface unknown over its scale (for the
//! Dirichlet-Neumann map |H(x) - x| / s, for Newton the step |dx| / s).
//!
//! - Gauss-Seidel Dirichlet-Neumann with Aitken's dynamic relaxation
//!   (Irons-Tuck / Kuettler-Wall), first relaxation `omega_start`: the zones
//!   are short and stiff, the rod long and compliant, so the plain map has a
//!   slope near -(rod length / zone length) and must be relaxed.
//! - IQN-ILS (Degroote et al. 2009): a least-squares secant model of the
//!   inverse of (dH/dx - I) from this step's iterations.
//! - Newton on the Dirichlet-Dirichlet balance residual, with the zones'
//!   sensitivities from their directional derivatives (FMI) or differences,
//!   the rod's by differences, held across iterations that contract fast.

use super::interface::InterfaceProblem;
use super::{MultiscaleError, Result};
use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    GaussSeidelAitken,
    IqnIls,
    Newton,
}

impl Scheme {
    pub fn name(self) -> &'static str {
        match self {
            Scheme::GaussSeidelAitken => "gauss-seidel-aitken",
            Scheme::IqnIls => "iqn-ils",
            Scheme::Newton => "newton",
        }
    }

    pub fn parse(s: &str) -> Result<Scheme> {
        match s {
            "gauss-seidel-aitken" | "gauss-seidel" | "aitken" => Ok(Scheme::GaussSeidelAitken),
            "iqn-ils" => Ok(Scheme::IqnIls),
            "newton" => Ok(Scheme::Newton),
            other => Err(MultiscaleError::Invalid {
                field: "scheme",
                value: other.into(),
                allowed: "newton, iqn-ils, gauss-seidel-aitken",
            }),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SchemeOptions {
    pub scheme: Scheme,
    /// On the largest scaled change of an interface unknown.
    pub tolerance: f64,
    pub max_iterations: usize,
    /// First relaxation of the Dirichlet-Neumann schemes.
    pub omega_start: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SchemeReport {
    pub iterations: usize,
    /// The last scaled step (above the tolerance only at the floor).
    pub residual: f64,
    /// Stopped at the unknowns' round-off floor, above the tolerance
    /// (`roundoff_floor`): the load itself is at round-off.
    pub at_roundoff_floor: bool,
}

fn scaled_max(d: &[f64], s: &[f64]) -> f64 {
    d.iter().zip(s).map(|(a, b)| (a / b).abs()).fold(0.0, f64::max)
}

/// Solves the step's interface problem from x (overwritten with the answer).
/// On return the components hold the solve at the answer.
pub fn solve(p: &mut InterfaceProblem, x: &mut [f64], o: &SchemeOptions, step: usize) -> Result<SchemeReport> {
    if x.is_empty() {
        p.rod_dirichlet(x)?;
        return Ok(SchemeReport {
            iterations: 0,
            residual: 0.0,
            at_roundoff_floor: false,
        });
    }
    let s = p.scales();
    let fail = |iterations, residual| MultiscaleError::NoConvergence {
        scheme: o.scheme.name(),
        step,
        iterations,
        residual,
        tolerance: o.tolerance,
    };
    let mut last = f64::INFINITY;
    match o.scheme {
        Scheme::GaussSeidelAitken | Scheme::IqnIls => {
            let mut omega = o.omega_start;
            let mut prev_r: Option<Vec<f64>> = None;
            let mut prev_g: Option<Vec<f64>> = None;
            let (mut v, mut w): (Vec<Vec<f64>>, Vec<Vec<f64>>) = (Vec::new(), Vec::new());
            let mut good: Option<Vec<f64>> = None;
            for it in 1..=o.max_iterations {
                let g = match p.dn_map(x) {
                    Ok((g, _)) => g,
                    // a component failed at this iterate (e.g. a contact lost):
                    // back off half-way to the last iterate that evaluated
                    Err(e) => match &good {
                        Some(gx) => {
                            for (xi, gi) in x.iter_mut().zip(gx) {
                                *xi = 0.5 * (*xi + gi);
                            }
                            continue;
                        }
                        None => return Err(e),
                    },
                };
                good = Some(x.to_vec());
                // scaled residual and output
                let r: Vec<f64> = g.iter().zip(x.iter()).zip(&s).map(|((a, b), c)| (a - b) / c).collect();
                let gs: Vec<f64> = g.iter().zip(&s).map(|(a, c)| a / c).collect();
                last = r.iter().map(|a| a.abs()).fold(0.0, f64::max);
                if !last.is_finite() {
                    return Err(MultiscaleError::NotFinite {
                        scheme: o.scheme.name(),
                        step,
                    });
                }
                if last <= o.tolerance {
                    // the components hold the solves at x; x is the answer
                    finish(p, x)?;
                    return Ok(SchemeReport {
                        iterations: it,
                        residual: last,
                        at_roundoff_floor: false,
                    });
                }
                let mut z: Vec<f64> = x.iter().zip(&s).map(|(a, c)| a / c).collect();
                match o.scheme {
                    Scheme::GaussSeidelAitken => {
                        if let Some(pr) = &prev_r {
                            let dr: Vec<f64> = r.iter().zip(pr).map(|(a, b)| a - b).collect();
                            let den: f64 = dr.iter().map(|a| a * a).sum();
                            if den > 0.0 {
                                let num: f64 = pr.iter().zip(&dr).map(|(a, b)| a * b).sum();
                                omega = -omega * num / den;
                            }
                        }
                        for (zi, ri) in z.iter_mut().zip(&r) {
                            *zi += omega * ri;
                        }
                    }
                    _ => {
                        if let (Some(pr), Some(pg)) = (&prev_r, &prev_g) {
                            v.push(r.iter().zip(pr).map(|(a, b)| a - b).collect());
                            w.push(gs.iter().zip(pg).map(|(a, b)| a - b).collect());
                            while v.len() > r.len() {
                                v.remove(0);
                                w.remove(0);
                            }
                        }
                        match (!v.is_empty()).then(|| least_squares(&v, &r)).flatten() {
                            Some(c) => {
                                for i in 0..z.len() {
                                    z[i] = gs[i] + w.iter().zip(&c).map(|(wk, ck)| wk[i] * ck).sum::<f64>();
                                }
                            }
                            None => {
                                for (zi, ri) in z.iter_mut().zip(&r) {
                                    *zi += omega * ri;
                                }
                            }
                        }
                    }
                }
                prev_r = Some(r);
                prev_g = Some(gs);
                for (xi, (zi, c)) in x.iter_mut().zip(z.iter().zip(&s)) {
                    *xi = zi * c;
                }
            }
            Err(fail(o.max_iterations, last))
        }
        Scheme::Newton => {
            let n = x.len();
            let mut good: Option<Vec<f64>> = None;
            // The rod's part of the Jacobian (differences: n rod solves, the
            // dearest part of an iteration) is held across iterations while
            // they contract at least 4x per iteration, and made again when
            // they do not or an iterate fails; the zones' part (their
            // derivatives) is new at every iteration. A step that contracts
            // 4x bounds the error left after it by a third of the step, so the
            // convergence test on the step stays a test on the error.
            let mut rod_j: Option<Vec<Vec<f64>>> = None;
            let mut last_step = f64::INFINITY;
            // the previous step, in the unknowns' scales, if a fresh Jacobian made it (the cycle test)
            let mut prev_dz: Option<Vec<f64>> = None;
            // the rod's heat flows' round-off amplification (its cell count)
            let rod_gain = p.rod.heat_flow_roundoff_gain().unwrap_or(0.0);
            for it in 1..=o.max_iterations {
                let eval = p.zone_fluxes(x).and_then(|z| p.residual_parts(&z, x).map(|r| (z, r)));
                let (zone, r) = match eval {
                    Ok(v) => v,
                    // back off half-way to the last iterate that evaluated
                    Err(e) => match &good {
                        Some(gx) => {
                            for (xi, gi) in x.iter_mut().zip(gx) {
                                *xi = 0.5 * (*xi + gi);
                            }
                            rod_j = None;
                            continue;
                        }
                        None => return Err(e),
                    },
                };
                good = Some(x.to_vec());
                let jz = p.zone_jacobian(x, &zone)?;
                let fresh = rod_j.is_none();
                if fresh {
                    let mut jr = vec![vec![0.0; n]; n];
                    for k in 0..n {
                        let h = 1e-6 * s[k];
                        let mut xp = x.to_vec();
                        xp[k] += h;
                        // r(x + h e_k) with the zone part held: only the rod moves
                        let rp = p.residual_parts(&zone, &xp)?;
                        for (i, row) in jr.iter_mut().enumerate() {
                            row[k] = (rp[i] - r[i]) / h;
                        }
                    }
                    rod_j = Some(jr);
                }
                // J = d zone / dx (block diagonal) - d rod / dx (differences)
                let mut j = rod_j.clone().expect("made above");
                for (b, m) in jz.iter().enumerate() {
                    let i = 2 * b;
                    j[i][i] += m[0];
                    j[i][i + 1] += m[1];
                    j[i + 1][i] += m[2];
                    j[i + 1][i + 1] += m[3];
                }
                let floor = roundoff_floor(&j, &jz, rod_j.as_deref().expect("made above"), x, rod_gain);
                // columns in the unknowns' scales, rows equilibrated (forces and
                // heat flows differ by many orders of magnitude)
                let mut rhs: Vec<f64> = r.iter().map(|a| -a).collect();
                for (i, row) in j.iter_mut().enumerate() {
                    for (k, v) in row.iter_mut().enumerate() {
                        *v *= s[k];
                    }
                    let m = row.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    if m > 0.0 {
                        row.iter_mut().for_each(|v| *v /= m);
                        rhs[i] /= m;
                    }
                }
                let dz = gauss(j, rhs).ok_or_else(|| fail(it, last))?;
                let dx: Vec<f64> = dz.iter().zip(&s).map(|(a, b)| a * b).collect();
                for (xi, d) in x.iter_mut().zip(&dx) {
                    *xi += d;
                }
                last = scaled_max(&dx, &s);
                if !last.is_finite() {
                    return Err(MultiscaleError::NotFinite {
                        scheme: o.scheme.name(),
                        step,
                    });
                }
                let contracted = last <= 0.25 * last_step;
                // a fresh Jacobian's step that does not contract, within the
                // round-off floor of every unknown: the balance is at the
                // components' round-off and no iteration can improve it
                let at_floor = fresh
                    && !contracted
                    && dx
                        .iter()
                        .zip(&s)
                        .zip(&floor)
                        .all(|((d, c), f)| d.abs() <= (o.tolerance * c).max(*f));
                // Two fresh Jacobians' steps in a row, the second undoing the
                // first (to a quarter of itself), both near the tolerance:
                // the iterate cycles between two points, which smooth fluxes
                // and exact slopes cannot make; the balance is at the
                // components' round-off, to the cycle's width. It ends at the
                // cycle's midpoint. A cycle wider than 2x the tolerance and
                // than the floor is refused: it can be Newton jumping a
                // contact that opens and closes. (The round-off cycles met so
                // far, aluminium, N = 1e5, eps = 0, 1e-6 K, rods of 100 to
                // 2000 cells, are inside the floor since it counts the rod's
                // cells: `roundoff_floor`; docs/multiscale.md, "Schemes".)
                let cycling = fresh
                    && !contracted
                    && last <= CYCLE_NEAR_TOLERANCE * o.tolerance
                    && prev_dz.as_ref().is_some_and(|p| {
                        let back = dz.iter().zip(p).fold(0.0f64, |m, (a, b)| m.max((a + b).abs()));
                        back <= 0.25 * last
                    });
                if cycling {
                    for (xi, d) in x.iter_mut().zip(&dx) {
                        *xi -= 0.5 * d;
                    }
                }
                if (last <= o.tolerance && (fresh || contracted)) || at_floor || cycling {
                    finish(p, x)?;
                    return Ok(SchemeReport {
                        iterations: it,
                        residual: last,
                        at_roundoff_floor: last > o.tolerance,
                    });
                }
                prev_dz = fresh.then(|| dz.clone());
                if !contracted {
                    rod_j = None;
                }
                last_step = last;
            }
            Err(fail(o.max_iterations, last))
        }
    }
}

/// How far above the tolerance a cycling iterate may stop (the cycle test
/// in the Newton scheme): near it, where only round-off is left; a cycle
/// wider than this is reported as a failure.
const CYCLE_NEAR_TOLERANCE: f64 = 2.0;

/// Round-off floor of each interface unknown (same units as x): how far
/// from the balance an iterate can be that round-off alone keeps Newton
/// from seeing. Unknowns come in (u, T) pairs, force row first; `j` is the
/// whole Jacobian, `jz` the zones' 2x2 blocks (dF/du, dF/dT, dQ/du, dQ/dT)
/// and `rod_j` the rod's part (d residual / dx with the zones held, so
/// minus the rod's force and plus its heat flow), unscaled.
///
/// Temperature: 64 ulps of itself (the components' fluxes sum round-off
/// over every particle and node), plus the rod's heat flow round-off as a
/// temperature: the rod gives its end heat flow as G_cell (T_0 - T_1) of
/// absolute nodal temperatures, G_cell = `rod_gain` (its cells) x its
/// whole conductance G (|dQ_rod/dT_end|, from `rod_j`), so the heat flow
/// is a staircase in the end temperature, steps of G_cell ulp(T) every
/// cells ulps; 2 ulps of T_1 (its rounding and that of the last Newton
/// correction; the staircase measured 1.4 G_cell ulp peak to peak), over
/// the heat row's slope |dr_Q/dT|. At 293 K: G_cell / |dr_Q/dT| ~ 31 for a
/// 100-cell rod, ~620 for a 2000-cell one (aluminium, N = 1e5, eps = 0,
/// 1e-6 K; its 2-cycle at round-off is 16 and 325 ulps of T wide).
///
/// Displacement: the displacement whose force balances the force the
/// temperatures' floors can make, each component's on its own: the sum of
/// |dF/dT| of the zone and of the rod at every temperature of the force
/// row, times that temperature's floor, over |dr_F/du|. Not the net dr_F/dT
/// of J, in which the zone's and the rod's thermal forces cancel (to 1/60
/// at eps = 0): their round-off does not, a zone's force follows a change
/// of its end temperature of a few hundred ulps only coarsely (measured:
/// flat below 1e-12 K, a tenth of its derivative to 1e-10 K), and the
/// rod's force moves with the other interface's temperature, which a
/// single interface's dr_F/dT leaves out.
///
/// Below the floor only where the load itself is at round-off (1e-6 K of
/// blocked expansion at eps = 0): at ordinary loads the floor is ulps of
/// the temperatures against a tolerance times scales of whole kelvins, and
/// never reached. Nothing here widens with the step or the tolerance, so a
/// cycle of a contact opening and closing (steps of the load's size) is
/// not inside it.
fn roundoff_floor(j: &[Vec<f64>], jz: &[[f64; 4]], rod_j: &[Vec<f64>], x: &[f64], rod_gain: f64) -> Vec<f64> {
    let ulp = |v: f64| f64::EPSILON * v.abs();
    let n = x.len();
    let mut floor = vec![0.0; n];
    for i in (0..n).step_by(2) {
        let t = ulp(x[i + 1]);
        let heat_slope = j[i + 1][i + 1].abs();
        let rod_heat = 2.0 * rod_gain * rod_j[i + 1][i + 1].abs() * t;
        floor[i + 1] = 64.0 * t + if heat_slope > 0.0 { rod_heat / heat_slope } else { 0.0 };
    }
    for i in (0..n).step_by(2) {
        if j[i][i] == 0.0 {
            continue;
        }
        let zone_force = jz[i / 2][1].abs() * floor[i + 1];
        let rod_force: f64 = (1..n).step_by(2).map(|k| rod_j[i][k].abs() * floor[k]).sum();
        floor[i] = (zone_force + rod_force) / j[i][i].abs();
    }
    floor
}

/// Leaves every component solved at x (the state the next step starts from).
fn finish(p: &mut InterfaceProblem, x: &[f64]) -> Result<()> {
    p.zone_fluxes(x)?;
    p.rod_dirichlet(x)?;
    Ok(())
}

/// min |V c + r| by the normal equations (V has at most as many columns as rows).
fn least_squares(v: &[Vec<f64>], r: &[f64]) -> Option<Vec<f64>> {
    let m = v.len();
    let a: Vec<Vec<f64>> = (0..m).map(|i| (0..m).map(|k| dot(&v[i], &v[k])).collect()).collect();
    let b: Vec<f64> = (0..m).map(|i| -dot(&v[i], r)).collect();
    gauss(a, b)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Dense Gaussian elimination with partial pivoting (n <= 4 here).
pub(crate) fn gauss(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    let scale = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    for c in 0..n {
        let p = (c..n).max_by(|&i, &k| a[i][c].abs().total_cmp(&a[k][c].abs()))?;
        let pivot = a[p][c].abs();
        if pivot.is_nan() || pivot <= 1e-14 * scale {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for i in c + 1..n {
            let f = a[i][c] / a[c][c];
            let (top, bottom) = a.split_at_mut(i);
            for (x, y) in bottom[0][c..n].iter_mut().zip(&top[c][c..n]) {
                *x -= f * y;
            }
            b[i] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        x[i] = (b[i] - (i + 1..n).map(|k| a[i][k] * x[k]).sum::<f64>()) / a[i][i];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_solves_a_pivoting_case() {
        let x = gauss(vec![vec![0.0, 2.0], vec![3.0, 1.0]], vec![4.0, 5.0]).unwrap();
        assert!((x[0] - 1.0).abs() < 1e-15 && (x[1] - 2.0).abs() < 1e-15);
        assert!(gauss(vec![vec![1.0, 2.0], vec![2.0, 4.0]], vec![1.0, 2.0]).is_none());
    }

    /// One interface whose zone's and rod's thermal forces nearly cancel in
    /// J (2.0 - 1.9): u's floor takes both, and T's the rod's cells.
    #[test]
    fn the_floor_counts_the_rods_cells_and_each_thermal_force() {
        let jz = [[-1.0, 2.0, 0.0, -3.0]];
        let rod_j = vec![vec![-1.0, -1.9], vec![0.0, -1.0]];
        let j = vec![vec![-2.0, 0.1], vec![0.0, -4.0]];
        let x = [0.0, 256.0];
        let t = 256.0 * f64::EPSILON;
        let f = roundoff_floor(&j, &jz, &rod_j, &x, 0.0);
        assert_eq!(f[1], 64.0 * t);
        assert!((f[0] - (2.0 + 1.9) * 64.0 * t / 2.0).abs() <= 1e-15 * f[0]);
        // 100 cells: 2 ulps of G_cell = 100 |dQ_rod/dT| over |dr_Q/dT| = 4
        let f = roundoff_floor(&j, &jz, &rod_j, &x, 100.0);
        assert!((f[1] - 114.0 * t).abs() <= 1e-15 * f[1]);
        assert!((f[0] - 3.9 * 114.0 * t / 2.0).abs() <= 1e-15 * f[0]);
    }
}
