//! Restarted GMRES with right preconditioning (Saad and Schultz 1986;
//! Saad, "Iterative methods for sparse linear systems", alg. 9.5): for the
//! coupled Newton's nonsymmetric step (`coupled_krylov.rs`). Modified
//! Gram-Schmidt Arnoldi, Givens rotations; the residual it reports is the
//! true one, recomputed at each restart.

use super::conjugate_gradient::dot;

#[derive(Debug, Clone, Copy)]
pub struct GmresOptions {
    /// Krylov vectors kept before a restart (memory: restart + 1 vectors of n).
    pub restart: usize,
    pub max_iterations: usize,
    /// Converged at |b - A x| <= rel_tolerance |b|.
    pub rel_tolerance: f64,
}

impl Default for GmresOptions {
    fn default() -> Self {
        GmresOptions {
            restart: 20,
            max_iterations: 200,
            rel_tolerance: 1e-12,
        }
    }
}

#[derive(Debug, Clone, Copy, Default)]
pub struct GmresOutcome {
    pub iterations: usize,
    pub converged: bool,
    /// |b - A x| / |b| at the end.
    pub rel_residual: f64,
}

/// Solves A x = b from x = 0; `a(v, out)` is out = A v, `m_inv(v, out)`
/// out = M^-1 v for a preconditioner M ~ A (applied on the right, so the
/// residual minimised is A's own).
pub fn gmres(
    a: &dyn Fn(&[f64], &mut [f64]),
    m_inv: &dyn Fn(&[f64], &mut [f64]),
    b: &[f64],
    x: &mut [f64],
    opts: &GmresOptions,
) -> GmresOutcome {
    let n = b.len();
    let m = opts.restart.max(1);
    x.iter_mut().for_each(|v| *v = 0.0);
    let norm = |v: &[f64]| dot(v, v).sqrt();
    let b_norm = norm(b);
    let mut out = GmresOutcome {
        converged: b_norm == 0.0,
        ..Default::default()
    };
    if out.converged {
        return out;
    }
    let mut r = b.to_vec();
    let mut v: Vec<Vec<f64>> = vec![vec![0.0; n]; m + 1];
    let mut h = vec![vec![0.0; m]; m + 1];
    let (mut cs, mut sn, mut g) = (vec![0.0; m], vec![0.0; m], vec![0.0; m + 1]);
    let (mut z, mut w) = (vec![0.0; n], vec![0.0; n]);
    loop {
        let beta = norm(&r);
        out.rel_residual = beta / b_norm;
        if out.rel_residual <= opts.rel_tolerance {
            out.converged = true;
            return out;
        }
        if out.iterations >= opts.max_iterations || !beta.is_finite() {
            return out;
        }
        for (vi, ri) in v[0].iter_mut().zip(&r) {
            *vi = ri / beta;
        }
        g.iter_mut().for_each(|x| *x = 0.0);
        g[0] = beta;
        let mut k = 0;
        while k < m && out.iterations < opts.max_iterations {
            m_inv(&v[k], &mut z);
            a(&z, &mut w);
            for i in 0..=k {
                h[i][k] = dot(&w, &v[i]);
                for (wj, vj) in w.iter_mut().zip(&v[i]) {
                    *wj -= h[i][k] * vj;
                }
            }
            h[k + 1][k] = norm(&w);
            if h[k + 1][k] > 0.0 {
                let s = 1.0 / h[k + 1][k];
                for (vj, wj) in v[k + 1].iter_mut().zip(&w) {
                    *vj = wj * s;
                }
            }
            for i in 0..k {
                let t = cs[i] * h[i][k] + sn[i] * h[i + 1][k];
                h[i + 1][k] = -sn[i] * h[i][k] + cs[i] * h[i + 1][k];
                h[i][k] = t;
            }
            let d = h[k][k].hypot(h[k + 1][k]);
            (cs[k], sn[k]) = if d > 0.0 { (h[k][k] / d, h[k + 1][k] / d) } else { (1.0, 0.0) };
            h[k][k] = d;
            h[k + 1][k] = 0.0;
            g[k + 1] = -sn[k] * g[k];
            g[k] *= cs[k];
            out.iterations += 1;
            k += 1;
            // a lucky breakdown (the space is invariant) or converged in the estimate
            if h[k][k - 1] == 0.0 && g[k].abs() <= opts.rel_tolerance * b_norm || g[k].abs() <= 0.5 * opts.rel_tolerance * b_norm {
                break;
            }
        }
        // y = H^-1 g (upper triangular k x k), x += M^-1 (V y)
        let mut y = vec![0.0; k];
        for i in (0..k).rev() {
            let s: f64 = (i + 1..k).map(|j| h[i][j] * y[j]).sum();
            y[i] = if h[i][i] != 0.0 { (g[i] - s) / h[i][i] } else { 0.0 };
        }
        w.iter_mut().for_each(|x| *x = 0.0);
        for (i, yi) in y.iter().enumerate() {
            for (wj, vj) in w.iter_mut().zip(&v[i]) {
                *wj += yi * vj;
            }
        }
        m_inv(&w, &mut z);
        for (xi, zi) in x.iter_mut().zip(&z) {
            *xi += zi;
        }
        // the true residual for the restart and the test
        a(x, &mut w);
        for ((ri, bi), wi) in r.iter_mut().zip(b).zip(&w) {
            *ri = bi - wi;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A nonsymmetric, diagonally dominant tridiagonal system: GMRES with a
    /// Jacobi preconditioner reaches the direct solution, across restarts.
    #[test]
    fn solves_a_nonsymmetric_system_across_restarts() {
        let n = 60;
        let (lo, di, up) = (-1.3, 4.0, -0.6);
        let a = |x: &[f64], y: &mut [f64]| {
            for i in 0..n {
                let mut s = di * x[i];
                if i > 0 {
                    s += lo * x[i - 1];
                }
                if i + 1 < n {
                    s += up * x[i + 1];
                }
                y[i] = s;
            }
        };
        let jacobi = |x: &[f64], y: &mut [f64]| {
            for (yi, xi) in y.iter_mut().zip(x) {
                *yi = xi / di;
            }
        };
        let x_true: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin() + 1.0).collect();
        let mut b = vec![0.0; n];
        a(&x_true, &mut b);
        let mut x = vec![0.0; n];
        let opts = GmresOptions {
            restart: 5,
            max_iterations: 500,
            rel_tolerance: 1e-12,
        };
        let out = gmres(&a, &jacobi, &b, &mut x, &opts);
        assert!(out.converged && out.rel_residual <= 1e-12, "{out:?}");
        assert!(out.iterations > 5, "restarted: {out:?}");
        // the error is bounded by the condition number (< 3 here) times the residual
        for (p, q) in x.iter().zip(&x_true) {
            assert!((p - q).abs() <= 1e-10, "{p} vs {q}");
        }
        // an exact preconditioner: one iteration
        let m = |x: &[f64], y: &mut [f64]| {
            // the tridiagonal solve (Thomas)
            let (mut c, mut d) = (vec![0.0; n], vec![0.0; n]);
            for i in 0..n {
                let den = di - if i > 0 { lo * c[i - 1] } else { 0.0 };
                c[i] = up / den;
                d[i] = (x[i] - if i > 0 { lo * d[i - 1] } else { 0.0 }) / den;
            }
            for i in (0..n).rev() {
                y[i] = d[i] - if i + 1 < n { c[i] * y[i + 1] } else { 0.0 };
            }
        };
        let out = gmres(&a, &m, &b, &mut x, &opts);
        assert!(out.converged && out.iterations == 1, "{out:?}");
    }
}
