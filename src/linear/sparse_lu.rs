//! Sparse LU (faer 0.24, COLAMD ordering and partial pivoting) for beds:
//! the Newton of heat and mechanics, blocks of D + 1 unknowns per particle
//! on the block pattern of `block_pattern.rs`, the symbolic factorisation
//! reused while the pattern stays the same.

use super::block_pattern::BlockMatrix;
use super::LinearSystem;
use faer::prelude::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};

#[derive(Debug, Clone)]
pub struct SparseLu<const B: usize> {
    matrix: BlockMatrix<B>,
    symbolic_lu: Option<SymbolicLu<usize>>,
    lu: Option<Lu<usize, f64>>,
    /// How many symbolic and numeric factorisations were done (for tests and benchmarks).
    pub symbolic_count: usize,
    pub numeric_count: usize,
}

impl<const B: usize> Default for SparseLu<B> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const B: usize> SparseLu<B> {
    pub fn new() -> Self {
        SparseLu {
            matrix: BlockMatrix::default(),
            symbolic_lu: None,
            lu: None,
            symbolic_count: 0,
            numeric_count: 0,
        }
    }

    /// Sets the block pattern: the diagonal blocks of `n_blocks` particles
    /// and both off-diagonal blocks of every pair. Keeps the symbolic
    /// factorisation if the pattern is the one already set.
    pub fn set_pattern(&mut self, n_blocks: usize, pairs: impl IntoIterator<Item = (usize, usize)>) {
        if self.matrix.set_pattern(n_blocks, pairs) {
            self.forget_pattern();
        }
    }

    fn forget_pattern(&mut self) {
        self.symbolic_lu = None;
        self.lu = None;
    }

    /// Merges the entries met outside the pattern into it (as `factorize`
    /// does); returns whether the pattern changed.
    pub fn merge(&mut self) -> bool {
        let changed = self.matrix.merge_extra();
        if changed {
            self.forget_pattern();
        }
        changed
    }

    /// The matrix as last merged (`merge`).
    pub fn matrix(&self) -> &BlockMatrix<B> {
        &self.matrix
    }

    /// Frees the numeric factors, keeping the symbolic factorisation (as
    /// `SparseCholesky::release_factor`).
    pub fn release_factor(&mut self) {
        self.lu = None;
    }

    /// Stored entries (structural nonzeros of the matrix, not of the factors).
    pub fn nnz(&self) -> usize {
        self.matrix.nnz()
    }
}

impl<const B: usize> LinearSystem for SparseLu<B> {
    fn reset(&mut self, n: usize) {
        if self.matrix.reset(n) {
            self.forget_pattern();
        }
        self.lu = None;
    }

    #[inline]
    fn add(&mut self, row: usize, col: usize, value: f64) {
        self.matrix.add(row, col, value);
    }

    fn add_block(&mut self, bi: usize, bj: usize, b: usize, values: &[f64]) {
        self.matrix.add_block(bi, bj, b, values);
    }

    fn diagonal(&self, row: usize) -> f64 {
        self.matrix.diagonal(row)
    }

    fn factorize(&mut self) -> Result<(), usize> {
        if self.matrix.merge_extra() {
            self.forget_pattern();
        }
        if self.symbolic_lu.is_none() {
            let s = SymbolicLu::try_new(self.matrix.symbolic().as_ref()).map_err(|_| 0usize)?;
            self.symbolic_lu = Some(s);
            self.symbolic_count += 1;
        }
        let s = self.symbolic_lu.clone().expect("symbolic factorisation");
        match Lu::try_new_with_symbolic(s, self.matrix.as_ref()) {
            Ok(lu) => {
                self.numeric_count += 1;
                self.lu = Some(lu);
                Ok(())
            }
            Err(faer::sparse::linalg::LuError::SymbolicSingular { index }) => Err(index),
            Err(_) => Err(0),
        }
    }

    fn solve(&self, b: &mut [f64]) {
        let lu = self.lu.as_ref().expect("factorize before solve");
        let col = faer::ColMut::from_slice_mut(b);
        lu.solve_in_place(col);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::DenseSystem;

    fn rnd(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    }

    #[test]
    fn matches_dense_lu_and_reuses_the_symbolic_factorisation() {
        let nb = 12;
        let pairs: Vec<(usize, usize)> = vec![(0, 3), (1, 2), (2, 7), (3, 11), (4, 5), (5, 9), (6, 10), (8, 9), (0, 11)];
        let mut sp = SparseLu::<3>::new();
        sp.set_pattern(nb, pairs.iter().copied());
        let mut seed = 7u64;
        for round in 0..3 {
            let mut de = DenseSystem::default();
            sp.reset(3 * nb);
            de.reset(3 * nb);
            let mut put = |r: usize, c: usize, v: f64| {
                sp.add(r, c, v);
                de.add(r, c, v);
            };
            for i in 0..nb {
                for a in 0..3 {
                    for b in 0..3 {
                        put(3 * i + a, 3 * i + b, if a == b { 6.0 } else { 0.0 } + rnd(&mut seed));
                    }
                }
            }
            for &(m, n) in &pairs {
                for a in 0..3 {
                    for b in 0..3 {
                        put(3 * m + a, 3 * n + b, rnd(&mut seed));
                        put(3 * n + a, 3 * m + b, rnd(&mut seed));
                    }
                }
            }
            if round == 2 {
                // an entry outside the pattern: merged, pattern rebuilt
                put(1, 3 * 6 + 2, 0.3);
            }
            sp.factorize().unwrap();
            de.factorize().unwrap();
            let b: Vec<f64> = (0..3 * nb).map(|i| (i as f64 * 0.7).cos()).collect();
            let (mut x1, mut x2) = (b.clone(), b.clone());
            sp.solve(&mut x1);
            de.solve(&mut x2);
            for (a, b) in x1.iter().zip(&x2) {
                // diagonally dominant (condition ~ 10): both agree to round-off
                assert!((a - b).abs() < 1e-12, "{a} vs {b}");
            }
            if round == 1 {
                // released and made again from the kept symbolic: the same bits
                sp.release_factor();
                sp.factorize().unwrap();
                let mut x3 = b.clone();
                sp.solve(&mut x3);
                assert!(x1.iter().zip(&x3).all(|(a, b)| a.to_bits() == b.to_bits()));
            }
        }
        // rounds 0 and 1 share one symbolic analysis (and the refactorisation
        // after the release); round 2 changed the pattern
        assert_eq!(sp.symbolic_count, 2);
        assert_eq!(sp.numeric_count, 4);
    }

    #[test]
    fn structurally_singular_matrix_is_reported() {
        let mut sp = SparseLu::<2>::new();
        sp.set_pattern(2, std::iter::empty());
        sp.reset(4);
        sp.add(0, 0, 1.0);
        sp.add(1, 1, 1.0);
        sp.add(2, 2, 1.0);
        // row/column 3 has structural entries (block pattern) but the LU may still
        // see a zero pivot: faer reports structural singularity only; the zero
        // pivot shows as a non-finite solution, which Newton checks.
        match sp.factorize() {
            Err(_) => {}
            Ok(()) => {
                let mut b = vec![1.0; 4];
                sp.solve(&mut b);
                assert!(b.iter().any(|v| !v.is_finite()));
            }
        }
    }
}
