//! Newton on the interface, with the Jacobian of the step map G taken from
//! the FMUs' directional derivatives: dG_i/dz_j = d(output of connection i)
//! / d(input of connection j) when both belong to one component, else 0.
//!
//! Co-simulation FMUs report derivatives of their current outputs with
//! respect to their current inputs. For a quasi-static component (one whose
//! step solves an equilibrium at the inputs' end-of-step values, like the
//! chain FMU) that is exactly dG/dz and Newton converges quadratically; for
//! a dynamic one it is only the direct feed-through part, and Newton
//! degrades to a partly informed fixed-point iteration.

use super::Cosim;
use crate::error::Error;

/// dG/dz at the components' current (end-of-step) point.
pub fn jacobian(cosim: &mut Cosim) -> Result<Vec<Vec<f64>>, Error> {
    let conns = cosim.connections.clone();
    let n = conns.len();
    let mut jac = vec![vec![0.0; n]; n];
    for (j, cj) in conns.iter().enumerate() {
        let b = cj.to_component;
        let fmu = cosim.instances[b].fmu().clone();
        let known = fmu.md.variables[cj.to_variable].value_reference;
        let rows: Vec<usize> = (0..n).filter(|&i| conns[i].from_component == b).collect();
        if rows.is_empty() {
            continue;
        }
        let unknowns: Vec<u32> = rows
            .iter()
            .map(|&i| fmu.md.variables[conns[i].from_variable].value_reference)
            .collect();
        let col = cosim.instances[b].directional_derivative(&unknowns, &[known], &[1.0])?;
        for (&i, d) in rows.iter().zip(col) {
            jac[i][j] = d;
        }
    }
    Ok(jac)
}

/// Newton update: solve (I - J) dz = r, z += dz. `false` if singular.
pub fn update(z: &mut [f64], r: &[f64], jac: &[Vec<f64>]) -> bool {
    let n = z.len();
    let mut a: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let mut row: Vec<f64> = (0..n).map(|j| if i == j { 1.0 } else { 0.0 } - jac[i][j]).collect();
            row.push(r[i]);
            row
        })
        .collect();
    // Gaussian elimination with partial pivoting.
    for c in 0..n {
        let p = (c..n).max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs())).unwrap_or(c);
        if a[p][c].abs() < 1e-300 {
            return false;
        }
        a.swap(c, p);
        let (top, bottom) = a.split_at_mut(c + 1);
        let pivot = &top[c];
        for row in bottom {
            let f = row[c] / pivot[c];
            for (x, p) in row[c..].iter_mut().zip(&pivot[c..]) {
                *x -= f * p;
            }
        }
    }
    let mut dz = vec![0.0; n];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|k| a[i][k] * dz[k]).sum();
        dz[i] = (a[i][n] - s) / a[i][i];
    }
    for (zi, d) in z.iter_mut().zip(dz) {
        *zi += d;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_update_solves_a_linear_fixed_point() {
        // G(z) = J z + b: Newton from any z lands on the fixed point.
        let jac = vec![vec![0.0, 1.5], vec![-1.0, 0.0]];
        let b = [0.2, 1.0];
        let g = |z: &[f64]| [jac[0][1] * z[1] + b[0], jac[1][0] * z[0] + b[1]];
        let mut z = [3.0, -2.0];
        let gz = g(&z);
        let r = [gz[0] - z[0], gz[1] - z[1]];
        assert!(update(&mut z, &r, &jac));
        let gz = g(&z);
        assert!((gz[0] - z[0]).abs() < 1e-14 && (gz[1] - z[1]).abs() < 1e-14);
        // I - J singular: reported, not a NaN.
        let sing = vec![vec![1.0, 0.0], vec![0.0, 1.0]];
        assert!(!update(&mut z, &r, &sing));
    }
}
