//! Newton on the rod: unknowns are the nodal temperatures T_0..T_M and the
//! compliance strain s = c0 sigma^(2/3) (see `constitutive.rs`).
//!
//! Static equilibrium without body force makes the stress the same in every
//! cell (4.1), so the M cell equilibria sigma_e = sigma_(e+1) are satisfied by
//! one stress unknown, and the mechanical equation left is compatibility:
//!     sum_e h (a(theta_e) - b(theta_e) s) = u_M - u_0 = -(d_left + d_right)
//! (two displacements) or s = c0 (F/A)^(2/3) (a force at one end). Heat: at
//! every inner node Q_(j-1) - Q_j = 0 with Q_e = G (T_e - T_(e+1)),
//! G = k~(sigma) A / h (4.2, 4.34-4.36); an end takes T = T_given or the
//! heat flow out of it. theta_e = (T_e + T_(e+1))/2 - T_ref (mid-point rule,
//! second order). The Newton matrix is tridiagonal in T with one border row
//! and column for s, solved by two Thomas sweeps and a Schur complement: O(M).
//! Nodal displacements follow from the cell strains, u_(j+1) = u_j + h e_j.

use super::constitutive::{CellLaw, LawConstants};
use super::{Mechanical, RodBoundary, RodEnd, RodNode, RodOptions, RodSolution, RodSpec, Thermal};
use crate::effective::{self, positive};
use crate::error::{Error, Result};
use crate::validity::{Warning, MAX_CONTACT_RATIO};

pub(super) struct Solved {
    s: f64,
    contact: bool,
    converged: bool,
    pub iterations: usize,
    heat_right_to_left: f64,
    pub nodes: Vec<RodNode>,
}

/// Conductance G of one cell and dG/ds at compliance strain s (G ~ sigma^(1/3) ~ s^(1/2)).
fn conductance(spec: &RodSpec, k: &LawConstants, s: f64) -> Result<(f64, f64)> {
    let sigma = k.stress(s);
    let kt = effective::conductivity(spec.conductance, spec.material.conductivity_w_per_mk, k.c_n, sigma)?;
    let g = kt * spec.area_m2 * spec.cells as f64 / spec.length_m;
    Ok((g, if s > 0.0 { g / (2.0 * s) } else { 0.0 }))
}

fn laws(k: &LawConstants, t: &[f64], t_ref: f64, out: &mut Vec<CellLaw>) -> Result<()> {
    out.clear();
    for w in t.windows(2) {
        out.push(k.at(0.5 * (w[0] + w[1]) - t_ref)?);
    }
    Ok(())
}

/// Solves the tridiagonal system (sub l, diag d, super u) for rhs in place; d is overwritten.
fn thomas(l: &[f64], d: &mut [f64], u: &[f64], rhs: &mut [f64]) -> Result<()> {
    let n = d.len();
    for i in 1..n {
        if d[i - 1] == 0.0 || !d[i - 1].is_finite() {
            return Err(Error::Singular {
                particle: i - 1,
                reason: "rod heat equations (zero pivot)".into(),
            });
        }
        let m = l[i] / d[i - 1];
        d[i] -= m * u[i - 1];
        rhs[i] -= m * rhs[i - 1];
    }
    if d[n - 1] == 0.0 || !d[n - 1].is_finite() {
        return Err(Error::Singular {
            particle: n - 1,
            reason: "rod heat equations (zero pivot)".into(),
        });
    }
    rhs[n - 1] /= d[n - 1];
    for i in (0..n - 1).rev() {
        rhs[i] = (rhs[i] - u[i] * rhs[i + 1]) / d[i];
    }
    Ok(())
}

/// One linearisation of the rod at (T, s), rows scaled: heat rows over G (in
/// kelvin) as a tridiagonal (lo, di, up) with their s-column ct and residual
/// rt = -r; the compatibility or force row as (row over T, dss over s) with
/// residual rs and its scale.
pub(super) struct Linearised {
    pub lo: Vec<f64>,
    pub di: Vec<f64>,
    pub up: Vec<f64>,
    pub rt: Vec<f64>,
    pub ct: Vec<f64>,
    pub row: Vec<f64>,
    pub rs: f64,
    pub dss: f64,
    pub rs_scale: f64,
    /// What round-off alone leaves in the compatibility row (m): see `assemble`.
    pub rs_floor: f64,
}

impl Linearised {
    pub(super) fn new(n: usize) -> Self {
        let z = || vec![0.0; n];
        Linearised {
            lo: z(),
            di: z(),
            up: z(),
            rt: z(),
            ct: z(),
            row: z(),
            rs: 0.0,
            dss: 0.0,
            rs_scale: 1.0,
            rs_floor: 0.0,
        }
    }
}

/// What the residual needs besides the unknowns.
pub(super) struct Problem<'a> {
    pub spec: &'a RodSpec,
    pub k: &'a LawConstants,
    pub bc: &'a RodBoundary,
    pub h: f64,
    pub shortening: f64,
    pub s_target: Option<f64>,
}

/// A sum with Neumaier's compensation (Kahan's, robust to terms larger than
/// the running sum): the error is ~2 ulps of the total plus O(n eps^2) of
/// the terms' magnitudes, where a plain sum's grows with the count.
struct Neumaier {
    sum: f64,
    carry: f64,
}

impl Neumaier {
    fn new(first: f64) -> Self {
        Neumaier { sum: first, carry: 0.0 }
    }

    fn add(&mut self, x: f64) {
        let t = self.sum + x;
        self.carry += if self.sum.abs() >= x.abs() {
            (self.sum - t) + x
        } else {
            (x - t) + self.sum
        };
        self.sum = t;
    }

    fn total(&self) -> f64 {
        self.sum + self.carry
    }
}

/// Residual and analytic Jacobian at (t, s); `cl` are the cell laws at t.
pub(super) fn assemble(p: &Problem, t: &[f64], s: f64, cl: &[CellLaw], lin: &mut Linearised) -> Result<()> {
    let (spec, bc, h) = (p.spec, p.bc, p.h);
    let (t_n, m) = (t.len(), t.len() - 1);
    let Linearised {
        lo,
        di,
        up,
        rt,
        ct,
        row,
        rs,
        dss,
        rs_scale,
        rs_floor,
    } = lin;
    let (g, dg) = conductance(spec, p.k, s)?;
    // rows in T, each divided by G so that they are in kelvin
    for j in 0..t_n {
        lo[j] = 0.0;
        up[j] = 0.0;
        let (r, c);
        if j == 0 {
            match bc.left.thermal {
                Thermal::Temperature(tv) => {
                    r = t[0] - tv;
                    di[0] = 1.0;
                    c = 0.0;
                }
                Thermal::HeatFlow(qo) => {
                    // heat out through the left end is -Q_0; the row is (Q_0 + q)/G
                    r = t[0] - t[1] + qo / g;
                    di[0] = 1.0;
                    up[0] = -1.0;
                    c = -qo * dg / (g * g);
                }
            }
        } else if j == m {
            match bc.right.thermal {
                Thermal::Temperature(tv) => {
                    r = t[m] - tv;
                    di[m] = 1.0;
                    c = 0.0;
                }
                Thermal::HeatFlow(qo) => {
                    r = t[m - 1] - t[m] - qo / g;
                    lo[m] = 1.0;
                    di[m] = -1.0;
                    c = qo * dg / (g * g);
                }
            }
        } else {
            // (Q_(j-1) - Q_j)/G: G is the same in every cell (k~ depends on sigma only)
            r = t[j - 1] - 2.0 * t[j] + t[j + 1];
            lo[j] = 1.0;
            di[j] = -2.0;
            up[j] = 1.0;
            c = 0.0;
        }
        rt[j] = -r;
        ct[j] = c;
    }
    // the compatibility (or force) row
    *rs_scale = 1.0;
    row.iter_mut().for_each(|x| *x = 0.0);
    // a few ulps of each term (4: the sum and the mid-point's subtraction)
    let ulps = 4.0 * f64::EPSILON;
    if let Some(st) = p.s_target {
        *rs = s - st;
        *dss = 1.0;
        *rs_scale = st.max(1e-300);
        *rs_floor = ulps * st.abs();
    } else {
        // compensated (Neumaier) sum: the row adds one term per cell, and a
        // plain sum of a 2000-cell rod's (0.04 m each, 80 m in all at eps =
        // 0.1) drifted by 5e-12 m, 40x the floor below, so Newton cycled
        // there without converging; compensated, its error is a few ulps of
        // the total whatever the cells
        let mut sum = Neumaier::new(p.shortening);
        let mut sb = 0.0;
        let mut amax = 0.0f64;
        // the thermal strain a(theta) is a function of theta = T_mid - T_ref,
        // whose round-off is that of the absolute temperature (ulp(293 K) =
        // 5.7e-14 K): at a microkelvin of load it is 1e-7 of theta, far above
        // the 1e-12 tolerance, and the row cannot get below it
        let mut floor = ulps * p.shortening.abs();
        for (e, c) in cl.iter().enumerate() {
            sum.add(h * (c.a - c.b * s));
            sb += h * c.b;
            amax = amax.max(c.a.abs());
            let d = 0.5 * h * (c.da - c.db * s);
            row[e] += d;
            row[e + 1] += d;
            let t_mid = 0.5 * (t[e] + t[e + 1]);
            floor += h * ((c.da - c.db * s).abs() * ulps * t_mid.abs() + ulps * (c.a.abs() + (c.b * s).abs()));
        }
        *rs = sum.total();
        *dss = -sb;
        *rs_scale = rs_scale.min(spec.length_m * (s.abs() + amax) + p.shortening.abs()).max(1e-300);
        *rs_floor = floor;
    }
    Ok(())
}

pub(super) fn solve(
    spec: &RodSpec,
    k: &LawConstants,
    bc: &RodBoundary,
    t: &mut Vec<f64>,
    s_state: &mut Option<f64>,
    opts: &RodOptions,
) -> Result<Solved> {
    let m = spec.cells;
    let n = m + 1;
    let h = spec.length_m / m as f64;
    let t_ref = spec.t_ref_k;
    let area = spec.area_m2;
    t.resize(n, t_ref);
    let force = match (bc.left.mechanical, bc.right.mechanical) {
        (Mechanical::Force(f), _) | (_, Mechanical::Force(f)) => Some(f),
        _ => None,
    };
    let shortening = match (bc.left.mechanical, bc.right.mechanical) {
        (Mechanical::Displacement(a), Mechanical::Displacement(b)) => a + b,
        _ => 0.0,
    };
    // Initial temperatures: linear between given end temperatures, or uniform at the one given,
    // unless a previous state is there to start from.
    let (tl, tr) = match (bc.left.thermal, bc.right.thermal) {
        (Thermal::Temperature(a), Thermal::Temperature(b)) => (a, b),
        (Thermal::Temperature(a), _) => (a, a),
        (_, Thermal::Temperature(b)) => (b, b),
        _ => unreachable!("validated"),
    };
    // a previous state without contact (s = 0) holds placeholder temperatures
    // (linear between its old ends), not a solution: start as a fresh rod does,
    // or the compatibility guess at those temperatures can miss the thermal
    // expansion that closes the contact at the new ones
    let warm = matches!(*s_state, Some(s) if s > 0.0);
    if !warm {
        for (j, tj) in t.iter_mut().enumerate() {
            *tj = tl + (tr - tl) * j as f64 / m as f64;
        }
    }
    let mut cl = Vec::with_capacity(m);
    laws(k, t, t_ref, &mut cl)?;
    // compatibility row: sum h (a - b s) + shortening
    let s_from_compat = |cl: &[CellLaw]| {
        let (sa, sb) = cl.iter().fold((0.0, 0.0), |(x, y), c| (x + c.a, y + c.b));
        (sa * h + shortening) / (sb * h)
    };
    let s_target = force.map(|f| k.compliance(f / area));
    let mut s = s_target.unwrap_or_else(|| match *s_state {
        Some(s) if s > 0.0 => s,
        _ => s_from_compat(&cl),
    });
    let mut contact = s > 0.0;
    // Newton
    let mut lin = Linearised::new(n);
    let mut iterations = 0;
    let mut last_res = (f64::NAN, f64::NAN);
    let mut last_rs_abs = f64::INFINITY;
    let mut converged = false;
    let t_scale = (tl - tr).abs().max(1e-3 * tl.abs().max(tr.abs())).max(1.0);
    while contact {
        let pb = Problem {
            spec,
            k,
            bc,
            h,
            shortening,
            s_target,
        };
        assemble(&pb, t, s, &cl, &mut lin)?;
        let Linearised {
            lo,
            di,
            up,
            rt,
            ct,
            row,
            rs,
            dss,
            rs_scale,
            rs_floor,
        } = &mut lin;
        let (rs, dss, rs_scale, rs_floor) = (*rs, *dss, *rs_scale, *rs_floor);
        let t_res = rt.iter().map(|r| r.abs() / t_scale).fold(0.0, f64::max);
        let res = t_res.max(rs.abs() / rs_scale);
        last_res = (rs.abs() / rs_scale, t_res);
        // bordered solve: [A c; row d] [dT; ds] = [rt; -rs]
        let mut d1 = di.clone();
        thomas(lo, &mut d1, up, rt)?;
        let mut d2 = di.clone();
        thomas(lo, &mut d2, up, ct)?;
        let schur = dss - row.iter().zip(ct.iter()).map(|(a, b)| a * b).sum::<f64>();
        if schur == 0.0 || !schur.is_finite() {
            return Err(Error::Singular {
                particle: 0,
                reason: "rod compatibility equation (zero Schur complement)".into(),
            });
        }
        let ds = (-rs - row.iter().zip(rt.iter()).map(|(a, b)| a * b).sum::<f64>()) / schur;
        let mut t_step = 0.0f64;
        for j in 0..n {
            let dt = rt[j] - ct[j] * ds;
            t[j] += dt;
            t_step = t_step.max(dt.abs() / t_scale);
        }
        let step = t_step.max(ds.abs() / s.abs().max(1e-300));
        // at the round-off floor: the row is within what round-off leaves
        // and Newton has stopped contracting it (4x, as the interface
        // iteration's floor test), the heat converged; s is then as exact
        // as the temperatures allow (its error ~ rs_floor / sum h b)
        let at_floor = rs.abs() <= rs_floor && rs.abs() > 0.25 * last_rs_abs && t_res <= opts.tolerance && t_step <= 1e3 * opts.tolerance;
        last_rs_abs = rs.abs();
        // keep s > 0: sigma ~ s^(3/2) and G ~ s^(1/2) are defined only there
        s = if s + ds > 0.0 { s + ds } else { 0.1 * s };
        iterations += 1;
        laws(k, t, t_ref, &mut cl)?;
        if (res <= opts.tolerance && step <= 1e3 * opts.tolerance) || at_floor {
            converged = true;
            break;
        }
        if iterations >= opts.max_iterations {
            break;
        }
        if s_target.is_none() && s_from_compat(&cl) <= 0.0 && s < 1e-30 {
            contact = false;
        }
    }
    if !contact {
        // Tension: the bed loses contact, carries no stress and no heat. The
        // temperatures have no equation; they are left linear between the
        // given ones (a placeholder, flagged) and a nonzero heat flow is refused.
        for (side, e) in [("left", bc.left), ("right", bc.right)] {
            if let Thermal::HeatFlow(qv) = e.thermal {
                if qv != 0.0 {
                    return Err(Error::invalid(
                        &format!("{side}.heat_flow"),
                        qv,
                        "0 when the rod has lost contact (in tension it carries no heat)",
                    ));
                }
            }
        }
        for (j, tj) in t.iter_mut().enumerate() {
            *tj = tl + (tr - tl) * j as f64 / m as f64;
        }
        laws(k, t, t_ref, &mut cl)?;
        s = 0.0;
        converged = true;
    }
    if let Some(j) = t.iter().position(|&x| !positive(x)) {
        // only a prescribed heat flow can drive a node below 0 K
        return Err(Error::invalid(
            "heat_flow",
            format!("{:?} / {:?} (node {j} at {} K)", bc.left.thermal, bc.right.thermal, t[j]),
            "a heat flow that keeps every temperature above 0 K",
        ));
    }
    if !converged {
        // one stress: "force" is the compatibility (or force) row, "heat" the worst heat row
        return Err(Error::NoConvergence {
            step: 1,
            fraction: 1.0,
            reached: 0.0,
            iterations,
            force_residual: last_res.0,
            heat_residual: last_res.1,
            tolerance: opts.tolerance,
            worst_particle: 0,
        });
    }
    *s_state = Some(s);
    let (g, _) = conductance(spec, k, s)?;
    // nodal displacements from the cell strains
    let mut u = vec![0.0; n];
    for (e, c) in cl.iter().enumerate() {
        u[e + 1] = u[e] + h * (c.a - c.b * s);
    }
    let offset = match (bc.left.mechanical, bc.right.mechanical) {
        (Mechanical::Displacement(d), _) => d,
        (_, Mechanical::Displacement(d)) => -d - u[m],
        _ => unreachable!("validated"),
    };
    let nodes = (0..n)
        .map(|j| RodNode {
            x_m: h * j as f64,
            displacement_m: u[j] + offset,
            temperature_k: t[j],
        })
        .collect();
    let q_lr = if contact { g * (t[0] - t[1]) } else { 0.0 };
    Ok(Solved {
        s,
        contact,
        converged,
        iterations,
        heat_right_to_left: -q_lr,
        nodes,
    })
}

impl Solved {
    pub(super) fn into_solution(self, spec: &RodSpec, k: &LawConstants, phi_z: f64, iterations: usize) -> RodSolution {
        let sigma = k.stress(self.s);
        let f = sigma * spec.area_m2;
        let (first, last) = (self.nodes[0], *self.nodes.last().expect("nodes"));
        let mut warnings = Vec::new();
        if !self.contact {
            warnings.push(Warning {
                kind: "no-contact".into(),
                message: "the rod would be in tension: the bed has lost contact (sigma = 0, no heat flow; temperatures are a placeholder)"
                    .into(),
            });
        }
        let ratio = effective::contact_ratio(k.c_n, sigma);
        if ratio > MAX_CONTACT_RATIO {
            warnings.push(Warning {
                kind: "contact-radius".into(),
                message: format!(
                    "a/R_ref = (6 sigma/C_n)^(1/3) = {ratio:.3} exceeds {MAX_CONTACT_RATIO}: Hertz and the conductance law assume a << R"
                ),
            });
        }
        let tmax = self.nodes.iter().map(|n| n.temperature_k).fold(f64::NEG_INFINITY, f64::max);
        if tmax > spec.material.max_temperature_k {
            warnings.push(Warning {
                kind: "temperature".into(),
                message: format!(
                    "rod at {tmax:.1} K is outside the range of {} (up to {} K)",
                    spec.material.name, spec.material.max_temperature_k
                ),
            });
        }
        RodSolution {
            model: spec.expansion.name(),
            cells: spec.cells,
            stress_pa: sigma,
            heat_flow_w: self.heat_right_to_left,
            strain: -(last.displacement_m - first.displacement_m) / spec.length_m,
            contact: self.contact,
            converged: self.converged,
            newton_iterations: iterations,
            conductivity_w_per_mk: effective::conductivity(spec.conductance, spec.material.conductivity_w_per_mk, k.c_n, sigma)
                .unwrap_or(0.0),
            p_wave_modulus_pa: effective::p_wave_modulus(k.c_n, phi_z, sigma).unwrap_or(0.0),
            phi_z,
            warnings,
            left: RodEnd {
                force_n: f,
                heat_flow_w: self.heat_right_to_left,
                displacement_m: first.displacement_m,
                temperature_k: first.temperature_k,
            },
            right: RodEnd {
                force_n: f,
                heat_flow_w: -self.heat_right_to_left,
                displacement_m: -last.displacement_m,
                temperature_k: last.temperature_k,
            },
            nodes: self.nodes,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chain::ChainSpec;
    use crate::continuum::{EndCondition, Mechanical, Thermal};
    use crate::effective::{AlphaForm, ExpansionModel};
    use crate::Material;
    use std::f64::consts::PI;

    /// The scaled residual as one vector: heat rows then the s row.
    fn residual(p: &Problem, t: &[f64], s: f64) -> Vec<f64> {
        let mut cl = Vec::new();
        laws(p.k, t, p.spec.t_ref_k, &mut cl).unwrap();
        let mut lin = Linearised::new(t.len());
        assemble(p, t, s, &cl, &mut lin).unwrap();
        lin.rt.iter().map(|r| -r).chain(std::iter::once(lin.rs)).collect()
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let m = Material::teflon();
        for model in [
            ExpansionModel::Conventional,
            ExpansionModel::Improved(AlphaForm::Approx),
            ExpansionModel::Improved(AlphaForm::Full),
        ] {
            for force in [None, Some(50.0)] {
                let spec = RodSpec::for_chain(&ChainSpec::new(m.clone(), 5, 3.175e-3), 6, model);
                let k = LawConstants::new(model, &m, PI);
                let bc = RodBoundary {
                    left: EndCondition {
                        mechanical: Mechanical::Displacement(1e-4),
                        thermal: Thermal::HeatFlow(-0.02),
                    },
                    right: EndCondition {
                        mechanical: force.map_or(Mechanical::Displacement(2e-4), Mechanical::Force),
                        thermal: Thermal::Temperature(500.0),
                    },
                };
                let p = Problem {
                    spec: &spec,
                    k: &k,
                    bc: &bc,
                    h: spec.length_m / 6.0,
                    shortening: if force.is_some() { 0.0 } else { 3e-4 },
                    s_target: force.map(|f| k.compliance(f / spec.area_m2)),
                };
                // an arbitrary, non-solution state
                let t: Vec<f64> = (0..7).map(|j| 300.0 + 31.0 * j as f64 + 7.0 * ((j * j) % 3) as f64).collect();
                let s = 2.5e-3;
                let mut cl = Vec::new();
                laws(&k, &t, spec.t_ref_k, &mut cl).unwrap();
                let mut lin = Linearised::new(7);
                assemble(&p, &t, s, &cl, &mut lin).unwrap();
                // dense analytic Jacobian: rows 0..6 heat, row 7 the s row; columns T_0..T_6, s
                let mut jac = [[0.0; 8]; 8];
                for i in 0..7 {
                    if i > 0 {
                        jac[i][i - 1] = lin.lo[i];
                    }
                    jac[i][i] = lin.di[i];
                    if i < 6 {
                        jac[i][i + 1] = lin.up[i];
                    }
                    jac[i][7] = lin.ct[i];
                    jac[7][i] = lin.row[i];
                }
                jac[7][7] = lin.dss;
                for col in 0..8 {
                    let hstep = if col < 7 { 1e-3 } else { 1e-7 * s };
                    let (mut tp, mut tm, mut sp, mut sm) = (t.clone(), t.clone(), s, s);
                    if col < 7 {
                        tp[col] += hstep;
                        tm[col] -= hstep;
                    } else {
                        sp += hstep;
                        sm -= hstep;
                    }
                    let (rp, rm) = (residual(&p, &tp, sp), residual(&p, &tm, sm));
                    for (row, jr) in jac.iter().enumerate() {
                        let fd = (rp[row] - rm[row]) / (2.0 * hstep);
                        let scale = jr.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1e-30);
                        // central differences: truncation ~ h^2 f''' and round-off ~ 1e-16 |r| / h;
                        // 1e-6 of the row's largest entry bounds both here
                        assert!(
                            (fd - jr[col]).abs() <= 1e-6 * scale,
                            "{model:?} {force:?}: J[{row}][{col}] = {} vs fd {fd}",
                            jr[col]
                        );
                    }
                }
            }
        }
    }

    /// A microkelvin of load: the indicator rod of the extremes matrix's
    /// cell `zones 20,20`, ss304, eps = 0, Delta T = 1e-6 K (its end moved
    /// by 4.9e-13 m, 3.0e-7 K hotter, the full alpha~). The only strain is
    /// ~1e-11 and the compatibility row carries the round-off of the
    /// absolute temperatures (~1e-7 of it), far above the 1e-12 tolerance:
    /// Newton stalled at 1.5e-9 for 60 iterations. It now stops at the
    /// row's round-off floor, and s is the small-load limit: s per unit load
    /// is the same as at 1000 times the load (where the row converges to
    /// 1e-12) to the floor's ~1e-7.
    #[test]
    fn a_microkelvin_load_converges_at_the_round_off_floor() {
        let m = Material::ss304();
        let model = ExpansionModel::Improved(AlphaForm::Full);
        let spec = RodSpec::for_chain(&ChainSpec::new(m.clone(), 20, 3.175e-3), 20, model);
        let k = LawConstants::new(model, &m, PI);
        let s_per_load = |f: f64| {
            let bc = RodBoundary {
                left: EndCondition {
                    mechanical: Mechanical::Displacement(0.0),
                    thermal: Thermal::Temperature(293.0),
                },
                right: EndCondition {
                    mechanical: Mechanical::Displacement(4.888167375278541e-13 * f),
                    thermal: Thermal::Temperature(293.0 + 3.022379e-7 * f),
                },
            };
            let (mut t, mut s) = (Vec::new(), None);
            let r = solve(&spec, &k, &bc, &mut t, &mut s, &RodOptions::default()).unwrap();
            assert!(r.converged && r.iterations < 30, "load x{f}: {} iterations", r.iterations);
            r.s / f
        };
        let (micro, milli) = (s_per_load(1.0), s_per_load(1e3));
        println!("s per unit load {micro:e} and {milli:e}: {:.2e}", micro / milli - 1.0);
        // the load's nonlinearity is O(alpha Delta T) ~ 1e-8 at the larger
        // load; round-off at the smaller is below the floor's ~3e-7 of s
        assert!((micro / milli - 1.0).abs() <= 1e-5, "{micro:e} vs {milli:e}");
    }
}
