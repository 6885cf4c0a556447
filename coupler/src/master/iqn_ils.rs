//! Interface quasi-Newton with an inverse Jacobian from a least-squares
//! fit (IQN-ILS, Degroote et al. 2009): the differences of residuals and
//! of outputs seen in this step's iterations give a secant model of the
//! inverse of (dG/dz - I).

pub struct IqnIls {
    /// Columns of residual differences (V) and output differences (W).
    v: Vec<Vec<f64>>,
    w: Vec<Vec<f64>>,
    previous: Option<(Vec<f64>, Vec<f64>)>, // (residual, output)
}

/// Relaxation of the first iteration, before any secant information.
const OMEGA_START: f64 = 0.5;

impl IqnIls {
    pub fn new() -> IqnIls {
        IqnIls {
            v: Vec::new(),
            w: Vec::new(),
            previous: None,
        }
    }

    /// Next guess from guess `z`, residual `r = g - z` and output `g = G(z)`.
    pub fn update(&mut self, z: &mut [f64], r: &[f64], g: &[f64]) {
        if let Some((r0, g0)) = &self.previous {
            self.v.push(r.iter().zip(r0).map(|(a, b)| a - b).collect());
            self.w.push(g.iter().zip(g0).map(|(a, b)| a - b).collect());
        }
        self.previous = Some((r.to_vec(), g.to_vec()));
        // More columns than unknowns are linearly dependent: keep the newest.
        while self.v.len() > r.len() {
            self.v.remove(0);
            self.w.remove(0);
        }
        if self.v.is_empty() {
            for (zi, ri) in z.iter_mut().zip(r) {
                *zi += OMEGA_START * ri;
            }
            return;
        }
        match least_squares(&self.v, r) {
            Some(c) => {
                // z_new = g + W c, with c minimising |V c + r|.
                for i in 0..z.len() {
                    z[i] = g[i] + self.w.iter().zip(&c).map(|(w, ck)| w[i] * ck).sum::<f64>();
                }
            }
            None => {
                // Degenerate secant data: restart from relaxation.
                self.v.clear();
                self.w.clear();
                for (zi, ri) in z.iter_mut().zip(r) {
                    *zi += OMEGA_START * ri;
                }
            }
        }
    }
}

impl Default for IqnIls {
    fn default() -> Self {
        IqnIls::new()
    }
}

/// argmin_c |V c + r| by modified Gram-Schmidt QR; `None` if V is
/// (numerically) rank deficient.
fn least_squares(v: &[Vec<f64>], r: &[f64]) -> Option<Vec<f64>> {
    let m = v.len();
    let mut q: Vec<Vec<f64>> = Vec::with_capacity(m);
    let mut rr = vec![vec![0.0; m]; m];
    for (j, col) in v.iter().enumerate() {
        let mut a = col.clone();
        let norm0 = a.iter().map(|x| x * x).sum::<f64>().sqrt();
        for (i, qi) in q.iter().enumerate() {
            let d: f64 = qi.iter().zip(&a).map(|(x, y)| x * y).sum();
            rr[i][j] = d;
            for (ak, qk) in a.iter_mut().zip(qi) {
                *ak -= d * qk;
            }
        }
        let n = a.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n <= 1e-12 * norm0.max(f64::MIN_POSITIVE) {
            return None;
        }
        rr[j][j] = n;
        q.push(a.iter().map(|x| x / n).collect());
    }
    // R c = -Q^T r
    let rhs: Vec<f64> = q.iter().map(|qi| -qi.iter().zip(r).map(|(x, y)| x * y).sum::<f64>()).collect();
    let mut c = vec![0.0; m];
    for i in (0..m).rev() {
        let s: f64 = (i + 1..m).map(|k| rr[i][k] * c[k]).sum();
        c[i] = (rhs[i] - s) / rr[i][i];
    }
    Some(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_linear_2d_fixed_point_in_n_plus_one_iterations() {
        // G(z) = A z + b with a non-symmetric A of spectral radius > 1:
        // plain iteration diverges, IQN-ILS is exact after the secant
        // space spans the interface (2 unknowns -> a few iterations).
        let g = |z: &[f64]| vec![1.2 * z[1] + 0.3, -0.8 * z[0] + 0.5 * z[1] + 1.0];
        let mut z = vec![0.0, 0.0];
        let mut s = IqnIls::new();
        let mut n = 0;
        loop {
            let gz = g(&z);
            let r: Vec<f64> = gz.iter().zip(&z).map(|(a, b)| a - b).collect();
            if r.iter().all(|x| x.abs() < 1e-12) {
                break;
            }
            s.update(&mut z, &r, &gz);
            n += 1;
            assert!(n < 8, "IQN-ILS must converge in a few iterations, at {n}");
        }
        let gz = g(&z);
        assert!((gz[0] - z[0]).abs() < 1e-12 && (gz[1] - z[1]).abs() < 1e-12);
    }
}
