//! A sparse square matrix with a block pattern of B x B blocks, stored
//! directly in faer's compressed-column layout: the assembly side shared by
//! the sparse LU (`sparse_lu.rs`) and the sparse Cholesky
//! (`sparse_cholesky.rs`) of beds.
//!
//! Block (i, j) exists when i == j or particles i and j are a candidate
//! pair. Every candidate pair is in the pattern whether its contact is open
//! or closed, so the pattern, and with it a solver's symbolic factorisation
//! (ordering and elimination structure), stays the same across iterations
//! until the candidate list is rebuilt. `add` is a binary search in the
//! block column (a handful of entries) and no allocation.
//!
//! An entry outside the pattern is not a bug here (the solvers allow any
//! square system): it is kept aside and merged before the factorisation,
//! which then rebuilds the pattern (and the solver its symbolic analysis).

use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use std::collections::HashMap;

/// Rows from which `mul_vec_symmetric` goes parallel (below, rayon's
/// fork/join costs more than the product: ~1e5 multiply-adds).
const PARALLEL_ROWS: usize = 20_000;

#[derive(Debug, Clone)]
pub struct BlockMatrix<const B: usize> {
    /// Scalar dimension.
    pub(super) n: usize,
    /// Block pattern, column by column: block rows (sorted) of block column j
    /// are `block_rows[block_col_ptr[j]..block_col_ptr[j + 1]]`.
    pub(super) block_col_ptr: Vec<usize>,
    pub(super) block_rows: Vec<usize>,
    symbolic: Option<SymbolicSparseColMat<usize>>,
    pub(super) values: Vec<f64>,
    /// Scalar entries outside the pattern, merged at the next factorisation.
    extra: HashMap<(usize, usize), f64>,
}

impl<const B: usize> Default for BlockMatrix<B> {
    fn default() -> Self {
        BlockMatrix {
            n: 0,
            block_col_ptr: vec![0],
            block_rows: Vec::new(),
            symbolic: None,
            values: Vec::new(),
            extra: HashMap::new(),
        }
    }
}

impl<const B: usize> BlockMatrix<B> {
    /// Sets the block pattern: the diagonal blocks of `n_blocks` particles
    /// and both off-diagonal blocks of every pair. Returns whether the
    /// pattern changed (false: the one already set, values kept).
    pub fn set_pattern(&mut self, n_blocks: usize, pairs: impl IntoIterator<Item = (usize, usize)>) -> bool {
        let mut cols: Vec<Vec<usize>> = (0..n_blocks).map(|j| vec![j]).collect();
        for (m, n) in pairs {
            cols[n].push(m);
            cols[m].push(n);
        }
        self.set_block_columns(cols)
    }

    fn set_block_columns(&mut self, mut cols: Vec<Vec<usize>>) -> bool {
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
            return false;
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
        true
    }

    /// Zeroes every value for dimension `n` (an empty pattern of n / B
    /// blocks if the dimension changed). Returns whether the pattern changed.
    pub fn reset(&mut self, n: usize) -> bool {
        assert!(n.is_multiple_of(B), "dimension {n} is not a multiple of the block size {B}");
        let changed = if n != self.n || self.symbolic.is_none() {
            self.set_pattern(n / B, std::iter::empty())
        } else {
            false
        };
        self.values.fill(0.0);
        self.extra.clear();
        changed
    }

    /// Scalar dimension.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Stored entries (structural nonzeros of the matrix, not of the factors).
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    /// The scalar pattern (set by `set_pattern` or `reset`).
    pub fn symbolic(&self) -> &SymbolicSparseColMat<usize> {
        self.symbolic.as_ref().expect("reset before factorize")
    }

    /// The matrix as faer sees it.
    pub fn as_ref(&self) -> SparseColMatRef<'_, usize, f64> {
        SparseColMatRef::new(self.symbolic().as_ref(), &self.values)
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

    /// Merges the entries met outside the pattern into it. Returns whether
    /// the pattern changed (there were such entries).
    pub fn merge_extra(&mut self) -> bool {
        if self.extra.is_empty() {
            return false;
        }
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
        true
    }

    /// J[row, col] += value.
    #[inline]
    pub fn add(&mut self, row: usize, col: usize, value: f64) {
        match self.slot(row, col) {
            Some(s) => self.values[s] += value,
            None => *self.extra.entry((row, col)).or_insert(0.0) += value,
        }
    }

    /// One binary search per block instead of one per entry (the bed's
    /// assembly adds whole blocks; 8% of the 2077 bed's time went to the
    /// per-entry lookups).
    pub fn add_block(&mut self, bi: usize, bj: usize, b: usize, values: &[f64]) {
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

    /// y = A x for a symmetric A (both triangles stored, as the bed's
    /// Hessian is): row j of A is its column j, so each y[j] is a dot product
    /// over one stored column, computed by one thread in a fixed order
    /// (rayon over columns above `PARALLEL_ROWS`: the same bits for any
    /// thread count). Entries outside the pattern must have been merged
    /// (`merge_extra`).
    pub fn mul_vec_symmetric(&self, x: &[f64], y: &mut [f64]) {
        use rayon::prelude::*;
        debug_assert!(self.extra.is_empty(), "merge_extra before mul_vec_symmetric");
        // scalar column j = bj B + cj holds, contiguously, the deg x B entries
        // of its block rows in ascending order: one index per block, not per entry
        let nb = self.n / B;
        let column = |bj: usize, out: &mut [f64]| {
            let (s, e) = (self.block_col_ptr[bj], self.block_col_ptr[bj + 1]);
            let deg = e - s;
            for (cj, o) in out.iter_mut().enumerate() {
                let vals = &self.values[s * B * B + cj * deg * B..s * B * B + (cj + 1) * deg * B];
                let mut acc = 0.0;
                for (k, &bi) in self.block_rows[s..e].iter().enumerate() {
                    let xb = &x[bi * B..bi * B + B];
                    for ri in 0..B {
                        acc += vals[k * B + ri] * xb[ri];
                    }
                }
                *o = acc;
            }
        };
        if self.n >= PARALLEL_ROWS {
            y[..self.n].par_chunks_mut(B).enumerate().for_each(|(bj, out)| column(bj, out));
        } else {
            for (bj, out) in y[..self.n].chunks_mut(B).enumerate().take(nb) {
                column(bj, out);
            }
        }
    }

    /// y = A x for any A (column by column, serial). Entries outside the
    /// pattern must have been merged (`merge_extra`).
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        debug_assert!(self.extra.is_empty(), "merge_extra before mul_vec");
        y[..self.n].iter_mut().for_each(|v| *v = 0.0);
        for bj in 0..self.n / B {
            let (s, e) = (self.block_col_ptr[bj], self.block_col_ptr[bj + 1]);
            let deg = e - s;
            for cj in 0..B {
                let xj = x[bj * B + cj];
                if xj == 0.0 {
                    continue;
                }
                let vals = &self.values[s * B * B + cj * deg * B..s * B * B + (cj + 1) * deg * B];
                for (k, &bi) in self.block_rows[s..e].iter().enumerate() {
                    for ri in 0..B {
                        y[bi * B + ri] += vals[k * B + ri] * xj;
                    }
                }
            }
        }
    }

    /// Every stored block: (block row, block column, `v[row][col]`).
    pub fn for_each_block(&self, mut f: impl FnMut(usize, usize, &[[f64; B]; B])) {
        let mut v = [[0.0; B]; B];
        for bj in 0..self.n / B {
            let (s, e) = (self.block_col_ptr[bj], self.block_col_ptr[bj + 1]);
            let deg = e - s;
            for (k, &bi) in self.block_rows[s..e].iter().enumerate() {
                for (cj, col) in (0..B).map(|cj| (cj, s * B * B + cj * deg * B + k * B)) {
                    for (ri, row) in v.iter_mut().enumerate() {
                        row[cj] = self.values[col + ri];
                    }
                }
                f(bi, bj, &v);
            }
        }
    }

    /// The diagonal block of particle `i` (its B x B entries, `out[row][col]`).
    pub fn diagonal_block(&self, i: usize, out: &mut [[f64; B]; B]) {
        let (s, e) = (self.block_col_ptr[i], self.block_col_ptr[i + 1]);
        let deg = e - s;
        let k = self.block_rows[s..e]
            .binary_search(&i)
            .expect("the diagonal block is in every pattern");
        for c in 0..B {
            let base = s * B * B + c * deg * B + k * B;
            for (r, row) in out.iter_mut().enumerate() {
                row[c] = self.values[base + r];
            }
        }
    }

    /// J[row, row] as assembled.
    pub fn diagonal(&self, row: usize) -> f64 {
        let extra = self.extra.get(&(row, row)).copied().unwrap_or(0.0);
        self.slot(row, row).map_or(0.0, |s| self.values[s]) + extra
    }
}
