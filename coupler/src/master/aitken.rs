//! Aitken's dynamic relaxation for the interface fixed point z = G(z)
//! (Irons-Tuck / Küttler-Wall form): the relaxation factor adapts from the
//! change of the residual between two iterations.

pub struct Aitken {
    omega: f64,
    previous_residual: Option<Vec<f64>>,
}

/// The first step's relaxation: cautious, since nothing is known yet.
const OMEGA_START: f64 = 0.5;
/// Bounds that keep a near-zero residual change from exploding the step.
const OMEGA_MAX: f64 = 2.0;

impl Aitken {
    pub fn new() -> Aitken {
        Aitken {
            omega: OMEGA_START,
            previous_residual: None,
        }
    }

    /// Next guess from guess `z` and residual `r = G(z) - z`.
    pub fn update(&mut self, z: &mut [f64], r: &[f64]) {
        if let Some(prev) = &self.previous_residual {
            let dr: Vec<f64> = r.iter().zip(prev).map(|(a, b)| a - b).collect();
            let den: f64 = dr.iter().map(|x| x * x).sum();
            if den > 0.0 {
                let num: f64 = prev.iter().zip(&dr).map(|(a, b)| a * b).sum();
                self.omega = (-self.omega * num / den).clamp(-OMEGA_MAX, OMEGA_MAX);
            }
        }
        for (zi, ri) in z.iter_mut().zip(r) {
            *zi += self.omega * ri;
        }
        self.previous_residual = Some(r.to_vec());
    }
}

impl Default for Aitken {
    fn default() -> Self {
        Aitken::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_linear_contraction_faster_than_plain_iteration() {
        // G(z) = 0.9 (1 - z) + ... a scalar map with slope -0.9: plain
        // iteration needs ~200 steps for 1e-10, Aitken a handful.
        let g = |z: f64| 0.9 * (1.0 - z);
        let fixed = 0.9 / 1.9;
        let mut z = [0.0];
        let mut a = Aitken::new();
        let mut n = 0;
        loop {
            let r = [g(z[0]) - z[0]];
            if r[0].abs() < 1e-12 {
                break;
            }
            a.update(&mut z, &r);
            n += 1;
            assert!(n < 10, "Aitken must converge in a few iterations");
        }
        assert!((z[0] - fixed).abs() < 1e-11);
    }
}
