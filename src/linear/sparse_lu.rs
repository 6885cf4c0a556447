//! Sparse LU (faer 0.24, COLAMD ordering and partial pivoting) for beds.
//!
//! The matrix is stored directly in faer's compressed-column layout, with a
//! block pattern of B x B blocks (B = D + 1 unknowns per particle): block
//! (i, j) exists when i == j or particles i and j are a candidate pair.
//! Every candidate pair is in the pattern whether its contact is open or
//! closed, so the pattern, and with it the symbolic factorisation (ordering
//! and elimination structure), stays the same across Newton iterations and
//! load steps until the candidate list is rebuilt. `add` is a binary search
//! in the block column (a handful of entries) and no allocation.
//!
//! An entry outside the pattern is not a bug here (the trait allows any
//! square system): it is kept aside and merged at `factorize`, which then
//! rebuilds the pattern and redoes the symbolic analysis.

use super::LinearSystem;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization};
use faer::perm::PermRef;
use faer::prelude::{Reborrow, Solve};
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering};
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::linalg::{amd, SupernodalThreshold};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, Par, Side};
use std::collections::HashMap;
use std::sync::Arc;

#[derive(Debug, Clone)]
pub struct SparseLu<const B: usize> {
    /// Scalar dimension.
    n: usize,
    /// Block pattern, column by column: block rows (sorted) of block column j
    /// are `block_rows[block_col_ptr[j]..block_col_ptr[j + 1]]`.
    block_col_ptr: Vec<usize>,
    block_rows: Vec<usize>,
    symbolic: Option<SymbolicSparseColMat<usize>>,
    values: Vec<f64>,
    /// Scalar entries outside the pattern, merged at the next factorisation.
    extra: HashMap<(usize, usize), f64>,
    symbolic_lu: Option<SymbolicLu<usize>>,
    lu: Option<Lu<usize, f64>>,
    /// Cholesky (L L^T) instead of LU, for symmetric positive definite
    /// matrices (the damped Hessian of a trust region); a non-positive
    /// pivot is reported by `factorize` as an error at its row. Ordered by
    /// AMD on the block graph (the scalar AMD cost as much as a numeric
    /// factorisation of the 2077 bed and ran at every rebuild), factorised
    /// supernodal (faer's heuristic chose simplicial there, 2-3x slower),
    /// into a factor kept between factorisations.
    pub symmetric: bool,
    symbolic_llt: Option<Arc<SymbolicCholesky<usize>>>,
    l_values: Vec<f64>,
    llt_ok: bool,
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
            n: 0,
            block_col_ptr: vec![0],
            block_rows: Vec::new(),
            symbolic: None,
            values: Vec::new(),
            extra: HashMap::new(),
            symbolic_lu: None,
            lu: None,
            symmetric: false,
            symbolic_llt: None,
            l_values: Vec::new(),
            llt_ok: false,
            symbolic_count: 0,
            numeric_count: 0,
        }
    }

    /// Sets the block pattern: the diagonal blocks of `n_blocks` particles
    /// and both off-diagonal blocks of every pair. Keeps the symbolic
    /// factorisation if the pattern is the one already set.
    pub fn set_pattern(&mut self, n_blocks: usize, pairs: impl IntoIterator<Item = (usize, usize)>) {
        let mut cols: Vec<Vec<usize>> = (0..n_blocks).map(|j| vec![j]).collect();
        for (m, n) in pairs {
            cols[n].push(m);
            cols[m].push(n);
        }
        self.set_block_columns(cols);
    }

    fn set_block_columns(&mut self, mut cols: Vec<Vec<usize>>) {
        let mut ptr = Vec::with_capacity(cols.len() + 1);
        let mut rows = Vec::new();
        ptr.push(0);
        for c in cols.iter_mut() {
            c.sort_unstable();
            c.dedup();
            rows.extend_from_slice(c);
            ptr.push(rows.len());
        }
        let same = self.n == cols.len() * B && ptr == self.block_col_ptr && rows == self.block_rows && self.symbolic.is_some();
        if same {
            return;
        }
        self.n = cols.len() * B;
        self.block_col_ptr = ptr;
        self.block_rows = rows;
        // scalar CSC: every scalar column of block column j holds deg_j * B rows
        let mut col_ptr = Vec::with_capacity(self.n + 1);
        let mut row_idx = Vec::with_capacity(self.block_rows.len() * B * B);
        col_ptr.push(0usize);
        for j in 0..cols.len() {
            let blk = &self.block_rows[self.block_col_ptr[j]..self.block_col_ptr[j + 1]];
            for _cj in 0..B {
                for &bi in blk {
                    for ri in 0..B {
                        row_idx.push(bi * B + ri);
                    }
                }
                col_ptr.push(row_idx.len());
            }
        }
        self.values = vec![0.0; row_idx.len()];
        self.symbolic = Some(SymbolicSparseColMat::new_checked(self.n, self.n, col_ptr, None, row_idx));
        self.symbolic_lu = None;
        self.lu = None;
        self.symbolic_llt = None;
        self.llt_ok = false;
    }

    /// A solver for symmetric positive definite matrices (see `symmetric`).
    pub fn cholesky() -> Self {
        SparseLu {
            symmetric: true,
            ..Self::new()
        }
    }

    /// AMD on the block pattern, expanded to the scalar unknowns (the B
    /// unknowns of a block stay together, in order).
    fn block_ordering(&self) -> Result<(Vec<usize>, Vec<usize>), usize> {
        let nb = self.block_col_ptr.len() - 1;
        let pattern = SymbolicSparseColMat::new_checked(nb, nb, self.block_col_ptr.clone(), None, self.block_rows.clone());
        let (mut fwd, mut inv) = (vec![0usize; nb], vec![0usize; nb]);
        let mut mem = MemBuffer::new(amd::order_scratch::<usize>(nb, self.block_rows.len()));
        amd::order(&mut fwd, &mut inv, pattern.rb(), Default::default(), MemStack::new(&mut mem)).map_err(|_| 0usize)?;
        let fwd: Vec<usize> = fwd.iter().flat_map(|&b| (0..B).map(move |r| b * B + r)).collect();
        let mut inv = vec![0usize; fwd.len()];
        for (k, &f) in fwd.iter().enumerate() {
            inv[f] = k;
        }
        Ok((fwd, inv))
    }

    fn factorize_llt(&mut self) -> Result<(), usize> {
        self.llt_ok = false;
        if self.symbolic_llt.is_none() {
            let (fwd, inv) = self.block_ordering()?;
            let sym = self.symbolic.as_ref().expect("reset before factorize");
            let perm = PermRef::new_checked(&fwd, &inv, self.n);
            let params = CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
                ..Default::default()
            };
            let s = factorize_symbolic_cholesky(sym.rb(), Side::Lower, SymmetricOrdering::Custom(perm), params).map_err(|_| 0usize)?;
            self.l_values.resize(s.len_val(), 0.0);
            self.symbolic_llt = Some(Arc::new(s));
            self.symbolic_count += 1;
        }
        let sym = self.symbolic.as_ref().expect("reset before factorize");
        let s = self.symbolic_llt.as_ref().expect("symbolic factorisation");
        let mat = SparseColMatRef::new(sym.rb(), &self.values);
        let mut mem = MemBuffer::new(s.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()));
        let r = s.factorize_numeric_llt(
            &mut self.l_values,
            mat,
            Side::Lower,
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        );
        match r {
            Ok(_) => {
                self.numeric_count += 1;
                self.llt_ok = true;
                Ok(())
            }
            Err(LltError::NonPositivePivot { index }) => Err(index),
        }
    }

    /// Stored entries (structural nonzeros of the matrix, not of the factors).
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    #[inline]
    fn slot(&self, row: usize, col: usize) -> Option<usize> {
        let (bi, ri) = (row / B, row % B);
        let (bj, cj) = (col / B, col % B);
        if bj + 1 >= self.block_col_ptr.len() {
            return None;
        }
        let (s, e) = (self.block_col_ptr[bj], self.block_col_ptr[bj + 1]);
        let k = self.block_rows[s..e].binary_search(&bi).ok()?;
        let deg = e - s;
        Some(s * B * B + cj * deg * B + k * B + ri)
    }

    /// Merges the entries met outside the pattern into it.
    fn merge_extra(&mut self) {
        let nb = self.n / B;
        let mut cols: Vec<Vec<usize>> = (0..nb)
            .map(|j| self.block_rows[self.block_col_ptr[j]..self.block_col_ptr[j + 1]].to_vec())
            .collect();
        for &(r, c) in self.extra.keys() {
            cols[c / B].push(r / B);
        }
        // keep the current values through the rebuild
        let old = (
            self.block_col_ptr.clone(),
            self.block_rows.clone(),
            std::mem::take(&mut self.values),
        );
        self.symbolic = None;
        self.set_block_columns(cols);
        for j in 0..nb {
            let (s, e) = (old.0[j], old.0[j + 1]);
            let deg = e - s;
            for cj in 0..B {
                for (k, &bi) in old.1[s..e].iter().enumerate() {
                    for ri in 0..B {
                        let v = old.2[s * B * B + cj * deg * B + k * B + ri];
                        let slot = self.slot(bi * B + ri, j * B + cj).expect("merged pattern holds the old one");
                        self.values[slot] = v;
                    }
                }
            }
        }
        for ((r, c), v) in std::mem::take(&mut self.extra) {
            let slot = self.slot(r, c).expect("merged pattern holds the extra entries");
            self.values[slot] += v;
        }
    }
}

impl<const B: usize> LinearSystem for SparseLu<B> {
    fn reset(&mut self, n: usize) {
        assert!(n.is_multiple_of(B), "dimension {n} is not a multiple of the block size {B}");
        if n != self.n || self.symbolic.is_none() {
            self.set_pattern(n / B, std::iter::empty());
        }
        self.values.fill(0.0);
        self.extra.clear();
        self.lu = None;
        self.llt_ok = false;
    }

    #[inline]
    fn add(&mut self, row: usize, col: usize, value: f64) {
        match self.slot(row, col) {
            Some(s) => self.values[s] += value,
            None => *self.extra.entry((row, col)).or_insert(0.0) += value,
        }
    }

    /// One binary search per block instead of one per entry (the bed's
    /// assembly adds whole blocks; 8% of the 2077 bed's time went to the
    /// per-entry lookups).
    fn add_block(&mut self, bi: usize, bj: usize, b: usize, values: &[f64]) {
        let found = (b == B && bj + 1 < self.block_col_ptr.len())
            .then(|| {
                let (s, e) = (self.block_col_ptr[bj], self.block_col_ptr[bj + 1]);
                self.block_rows[s..e].binary_search(&bi).ok().map(|k| (s, e - s, k))
            })
            .flatten();
        let Some((s, deg, k)) = found else {
            for r in 0..b {
                for c in 0..b {
                    let v = values[r * b + c];
                    if v != 0.0 {
                        self.add(bi * b + r, bj * b + c, v);
                    }
                }
            }
            return;
        };
        for c in 0..B {
            let base = s * B * B + c * deg * B + k * B;
            for r in 0..B {
                self.values[base + r] += values[r * B + c];
            }
        }
    }

    fn diagonal(&self, row: usize) -> f64 {
        let extra = self.extra.get(&(row, row)).copied().unwrap_or(0.0);
        self.slot(row, row).map_or(0.0, |s| self.values[s]) + extra
    }

    fn factorize(&mut self) -> Result<(), usize> {
        if !self.extra.is_empty() {
            self.merge_extra();
        }
        if self.symmetric {
            return self.factorize_llt();
        }
        let sym = self.symbolic.as_ref().expect("reset before factorize");
        if self.symbolic_lu.is_none() {
            let s = SymbolicLu::try_new(sym.rb()).map_err(|_| 0usize)?;
            self.symbolic_lu = Some(s);
            self.symbolic_count += 1;
        }
        let mat = SparseColMatRef::new(sym.rb(), &self.values);
        let s = self.symbolic_lu.clone().expect("symbolic factorisation");
        match Lu::try_new_with_symbolic(s, mat) {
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
        if self.symmetric {
            assert!(self.llt_ok, "factorize before solve");
            let s = self.symbolic_llt.as_ref().expect("symbolic factorisation");
            let mut mem = MemBuffer::new(s.solve_in_place_scratch::<f64>(1, Par::Seq));
            LltRef::new(s, &self.l_values).solve_in_place_with_conj(
                Conj::No,
                faer::ColMut::from_slice_mut(b).as_mat_mut(),
                Par::Seq,
                MemStack::new(&mut mem),
            );
            return;
        }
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
        }
        // rounds 0 and 1 share one symbolic analysis; round 2 changed the pattern
        assert_eq!(sp.symbolic_count, 2);
        assert_eq!(sp.numeric_count, 3);
    }

    #[test]
    fn cholesky_matches_dense_lu_and_reports_an_indefinite_matrix() {
        // symmetric, diagonally dominant: positive definite
        let nb = 10;
        let pairs: Vec<(usize, usize)> = vec![(0, 3), (1, 2), (2, 7), (3, 9), (4, 5), (5, 8), (6, 9)];
        let mut ch = SparseLu::<2>::cholesky();
        ch.set_pattern(nb, pairs.iter().copied());
        let mut de = DenseSystem::default();
        ch.reset(2 * nb);
        de.reset(2 * nb);
        let mut seed = 11u64;
        let mut put = |r: usize, c: usize, v: f64| {
            ch.add(r, c, v);
            de.add(r, c, v);
        };
        for i in 0..nb {
            put(2 * i, 2 * i, 8.0);
            put(2 * i + 1, 2 * i + 1, 8.0);
            let v = rnd(&mut seed);
            put(2 * i, 2 * i + 1, v);
            put(2 * i + 1, 2 * i, v);
        }
        for &(m, n) in &pairs {
            for a in 0..2 {
                for b in 0..2 {
                    let v = rnd(&mut seed);
                    put(2 * m + a, 2 * n + b, v);
                    put(2 * n + b, 2 * m + a, v);
                }
            }
        }
        ch.factorize().unwrap();
        de.factorize().unwrap();
        let b: Vec<f64> = (0..2 * nb).map(|i| (i as f64 * 0.3).sin()).collect();
        let (mut x1, mut x2) = (b.clone(), b.clone());
        ch.solve(&mut x1);
        de.solve(&mut x2);
        for (a, b) in x1.iter().zip(&x2) {
            // well conditioned (diagonal 8, off-diagonal sums < 4): round-off
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
        // a negative diagonal entry makes it indefinite: an error, not a wrong answer
        ch.add(5, 5, -20.0);
        assert!(ch.factorize().is_err());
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
