//! Block-tridiagonal LU (the block Thomas algorithm): O(N) time and memory
//! for chains, where particle i couples only to i-1 and i+1. Blocks are B x B
//! (B = D + 1 unknowns per particle). The factorisation is done in place:
//! the diagonal blocks become the inverses of the Schur complements and the
//! lower blocks the multipliers, so memory is three blocks per particle.

use super::LinearSystem;
use nalgebra::SMatrix;

#[derive(Debug, Clone, Default)]
pub struct BlockTridiagonal<const B: usize> {
    lower: Vec<SMatrix<f64, B, B>>,
    diag: Vec<SMatrix<f64, B, B>>,
    upper: Vec<SMatrix<f64, B, B>>,
}

impl<const B: usize> BlockTridiagonal<B> {
    pub fn new() -> Self {
        BlockTridiagonal {
            lower: Vec::new(),
            diag: Vec::new(),
            upper: Vec::new(),
        }
    }

    pub fn blocks(&self) -> usize {
        self.diag.len()
    }
}

impl<const B: usize> LinearSystem for BlockTridiagonal<B> {
    fn reset(&mut self, n: usize) {
        assert!(n.is_multiple_of(B), "dimension {n} is not a multiple of the block size {B}");
        let nb = n / B;
        for v in [&mut self.lower, &mut self.diag, &mut self.upper] {
            v.clear();
            v.resize(nb, SMatrix::zeros());
        }
    }

    #[inline]
    fn add(&mut self, row: usize, col: usize, value: f64) {
        let (bi, ri) = (row / B, row % B);
        let (bj, cj) = (col / B, col % B);
        if bi == bj {
            self.diag[bi][(ri, cj)] += value;
        } else if bj + 1 == bi {
            self.lower[bi][(ri, cj)] += value;
        } else if bi + 1 == bj {
            self.upper[bi][(ri, cj)] += value;
        } else {
            panic!("entry ({row}, {col}) outside the block-tridiagonal pattern");
        }
    }

    #[inline]
    fn add_block(&mut self, bi: usize, bj: usize, b: usize, values: &[f64]) {
        debug_assert_eq!(b, B);
        let blk = if bi == bj {
            &mut self.diag[bi]
        } else if bj + 1 == bi {
            &mut self.lower[bi]
        } else if bi + 1 == bj {
            &mut self.upper[bi]
        } else {
            panic!("block ({bi}, {bj}) outside the block-tridiagonal pattern");
        };
        for r in 0..B {
            for c in 0..B {
                blk[(r, c)] += values[r * B + c];
            }
        }
    }

    #[inline]
    fn add_pair(&mut self, m: usize, n: usize, b: usize, nn: &[f64], nm: &[f64]) {
        debug_assert_eq!(b, B);
        let nn = SMatrix::<f64, B, B>::from_row_slice(nn);
        let nm = SMatrix::<f64, B, B>::from_row_slice(nm);
        self.diag[n] += nn;
        self.diag[m] -= nm;
        if m + 1 == n {
            self.lower[n] += nm;
            self.upper[m] -= nn;
        } else if n + 1 == m {
            self.upper[n] += nm;
            self.lower[m] -= nn;
        } else {
            panic!("pair ({m}, {n}) outside the block-tridiagonal pattern");
        }
    }

    fn diagonal(&self, row: usize) -> f64 {
        self.diag[row / B][(row % B, row % B)]
    }

    fn factorize(&mut self) -> Result<(), usize> {
        for i in 0..self.diag.len() {
            if i > 0 {
                // L'_i = L_i D'_{i-1}^-1 ; D'_i = D_i - L'_i U_{i-1}
                let l = self.lower[i] * self.diag[i - 1];
                self.diag[i] -= l * self.upper[i - 1];
                self.lower[i] = l;
            }
            let inv = self.diag[i].try_inverse().filter(|m| m.iter().all(|v| v.is_finite()));
            match inv {
                Some(m) => self.diag[i] = m,
                None => return Err(i * B),
            }
        }
        Ok(())
    }

    fn solve(&self, b: &mut [f64]) {
        let nb = self.diag.len();
        let get = |b: &[f64], i: usize| nalgebra::SVector::<f64, B>::from_column_slice(&b[i * B..(i + 1) * B]);
        // forward: y_i = b_i - L'_i y_{i-1}
        for i in 1..nb {
            let y = get(b, i) - self.lower[i] * get(b, i - 1);
            b[i * B..(i + 1) * B].copy_from_slice(y.as_slice());
        }
        // backward: x_i = D'_i^-1 (y_i - U_i x_{i+1})
        for i in (0..nb).rev() {
            let mut y = get(b, i);
            if i + 1 < nb {
                y -= self.upper[i] * get(b, i + 1);
            }
            let x = self.diag[i] * y;
            b[i * B..(i + 1) * B].copy_from_slice(x.as_slice());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::DenseSystem;

    #[test]
    fn matches_dense_lu_on_a_random_block_tridiagonal_matrix() {
        let nb = 7;
        let n = 2 * nb;
        let mut bt = BlockTridiagonal::<2>::new();
        let mut de = DenseSystem::default();
        bt.reset(n);
        de.reset(n);
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for r in 0..n {
            for c in 0..n {
                if (r / 2).abs_diff(c / 2) <= 1 {
                    let v = if r == c { 4.0 + rnd() } else { rnd() };
                    bt.add(r, c, v);
                    de.add(r, c, v);
                }
            }
        }
        let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let (mut x1, mut x2) = (b.clone(), b.clone());
        bt.factorize().unwrap();
        de.factorize().unwrap();
        bt.solve(&mut x1);
        de.solve(&mut x2);
        for (a, b) in x1.iter().zip(&x2) {
            // diagonally dominant, condition ~ 10: both solvers agree to round-off
            assert!((a - b).abs() < 1e-13, "{a} vs {b}");
        }
    }

    #[test]
    fn singular_block_is_reported() {
        let mut bt = BlockTridiagonal::<2>::new();
        bt.reset(4);
        bt.add(0, 0, 1.0);
        bt.add(2, 2, 1.0);
        bt.add(3, 3, 1.0);
        assert_eq!(bt.factorize(), Err(0));
    }
}
