//! Sparse Cholesky (L L^T, faer 0.24) for symmetric positive definite
//! matrices on the block pattern of `block_pattern.rs`: the damped Hessian
//! (H + lambda I) of the bed's trust region, blocks of D unknowns per
//! particle. A non-positive pivot is reported by `factorize` as an error at
//! its row. Ordered by AMD on the block graph (the scalar AMD cost as much
//! as a numeric factorisation of the 2077 bed and ran at every rebuild),
//! factorised supernodal (faer's heuristic chose simplicial there, 2-3x
//! slower), into a factor kept between factorisations; the symbolic
//! analysis is redone only when the pattern changes. A factor of at least
//! `parallel_from_len` entries is factorised on rayon's pool (faer's
//! parallel supernodal Cholesky: the same factor bit for bit, 1.2-1.6x
//! faster on 2 cores at 1-3e4 unknowns, slower below ~3e6 entries).

use super::block_pattern::BlockMatrix;
use super::conjugate_gradient::{BlockCg, CgOptions, CgOutcome};
use super::LinearSystem;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization};
use faer::perm::PermRef;
use faer::prelude::Reborrow;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering};
use faer::sparse::linalg::{amd, SupernodalThreshold};
use faer::sparse::SymbolicSparseColMat;
use faer::{Conj, Par, Side};
use std::sync::Arc;

/// Factors with at least this many entries are factorised in parallel by
/// default. Measured on 3D contact-network Hessians (2 cores, 3x3 blocks,
/// ~10 blocks a row; `cargo run --release --example cholesky_parallel`,
/// sequential / parallel): 6.2e5 entries 0.008 / 0.016 s, 2.2e6 0.043 /
/// 0.045 s, 6.2e6 0.124 / 0.103 s, 9.8e6 0.241 / 0.191 s, 2.5e7 0.874 /
/// 0.615 s.
pub const PARALLEL_FROM_LEN: usize = 5_000_000;

#[derive(Debug, Clone)]
pub struct SparseCholesky<const B: usize> {
    matrix: BlockMatrix<B>,
    symbolic_llt: Option<Arc<SymbolicCholesky<usize>>>,
    l_values: Vec<f64>,
    scratch: Scratch,
    /// The factor is of the current values.
    llt_ok: bool,
    /// A factor of the current pattern exists (perhaps of earlier values:
    /// `solve_lagged`).
    factor_ok: bool,
    /// How many symbolic and numeric factorisations were done (for tests and benchmarks).
    pub symbolic_count: usize,
    pub numeric_count: usize,
    /// CPU seconds (this thread) in the ordering and symbolic analysis, and
    /// in the numeric factorisations (for benchmarks).
    pub symbolic_cpu_s: f64,
    pub numeric_cpu_s: f64,
    /// Factors with at least this many entries are factorised on rayon's
    /// pool when `parallel::enabled()` (default `PARALLEL_FROM_LEN`).
    pub parallel_from_len: usize,
    /// Numeric factorisations done in parallel.
    pub parallel_count: usize,
}

impl<const B: usize> Default for SparseCholesky<B> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const B: usize> SparseCholesky<B> {
    pub fn new() -> Self {
        SparseCholesky {
            matrix: BlockMatrix::default(),
            symbolic_llt: None,
            l_values: Vec::new(),
            scratch: Scratch::default(),
            llt_ok: false,
            factor_ok: false,
            symbolic_count: 0,
            numeric_count: 0,
            symbolic_cpu_s: 0.0,
            numeric_cpu_s: 0.0,
            parallel_from_len: PARALLEL_FROM_LEN,
            parallel_count: 0,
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
        self.symbolic_llt = None;
        self.llt_ok = false;
        self.factor_ok = false;
    }

    /// Stored entries (structural nonzeros of the matrix, not of the factor).
    pub fn nnz(&self) -> usize {
        self.matrix.nnz()
    }

    /// The assembled matrix, entries met outside the pattern merged into it
    /// (for an iterative solve of the same system: `conjugate_gradient.rs`).
    pub fn assembled(&mut self) -> &BlockMatrix<B> {
        if self.matrix.merge_extra() {
            self.forget_pattern();
        }
        &self.matrix
    }

    /// Solves the current matrix by conjugate gradients preconditioned with
    /// the factor of the last successful factorisation, which may be of
    /// other values on the same pattern (an earlier trust-region iteration:
    /// another damping, stiffnesses a step away). `None` when there is no
    /// such factor (none yet, a failed one, or the pattern changed since).
    pub fn solve_lagged(&mut self, cg: &mut BlockCg<B>, b: &[f64], x: &mut [f64], opts: &CgOptions) -> Option<CgOutcome> {
        if self.matrix.merge_extra() {
            self.forget_pattern();
        }
        if !self.factor_ok {
            return None;
        }
        let s = self.symbolic_llt.as_ref().expect("symbolic factorisation");
        let llt = LltRef::new(s, &self.l_values);
        let mut mem = MemBuffer::new(s.solve_in_place_scratch::<f64>(1, Par::Seq));
        Some(cg.solve_with(&self.matrix, b, x, opts, |r, z| {
            z.copy_from_slice(r);
            llt.solve_in_place_with_conj(
                Conj::No,
                faer::ColMut::from_slice_mut(z).as_mat_mut(),
                Par::Seq,
                MemStack::new(&mut mem),
            );
        }))
    }

    /// Entries of the factor L (its fill; 0 before the first factorisation).
    pub fn factor_len(&self) -> usize {
        self.symbolic_llt.as_ref().map_or(0, |s| s.len_val())
    }

    /// AMD on the block pattern, expanded to the scalar unknowns (the B
    /// unknowns of a block stay together, in order).
    fn block_ordering(&self) -> Result<(Vec<usize>, Vec<usize>), usize> {
        let m = &self.matrix;
        let nb = m.block_col_ptr.len() - 1;
        let pattern = SymbolicSparseColMat::new_checked(nb, nb, m.block_col_ptr.clone(), None, m.block_rows.clone());
        let (mut fwd, mut inv) = (vec![0usize; nb], vec![0usize; nb]);
        let mut mem = MemBuffer::new(amd::order_scratch::<usize>(nb, m.block_rows.len()));
        amd::order(&mut fwd, &mut inv, pattern.rb(), Default::default(), MemStack::new(&mut mem)).map_err(|_| 0usize)?;
        let fwd: Vec<usize> = fwd.iter().flat_map(|&b| (0..B).map(move |r| b * B + r)).collect();
        let mut inv = vec![0usize; fwd.len()];
        for (k, &f) in fwd.iter().enumerate() {
            inv[f] = k;
        }
        Ok((fwd, inv))
    }
}

impl<const B: usize> SparseCholesky<B> {
    /// Frees the numeric factor and its workspace, keeping the ordering and
    /// the symbolic factorisation: a bed's solvers hold a factor each
    /// (the trust region's, the heat's, the coupled step's) and need one at
    /// a time, so each lets go of its own when done; the next
    /// `factorize` allocates it again (docs/performance.md, "Factors
    /// released after use").
    pub fn release_factor(&mut self) {
        self.l_values = Vec::new();
        self.scratch = Scratch::default();
        self.llt_ok = false;
        self.factor_ok = false;
    }
}

impl<const B: usize> LinearSystem for SparseCholesky<B> {
    fn reset(&mut self, n: usize) {
        if self.matrix.reset(n) {
            self.forget_pattern();
        }
        self.llt_ok = false;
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
        self.llt_ok = false;
        self.factor_ok = false;
        if self.symbolic_llt.is_none() {
            let c0 = crate::bench::thread_cpu_s();
            let (fwd, inv) = self.block_ordering()?;
            let perm = PermRef::new_checked(&fwd, &inv, self.matrix.dim());
            let params = CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
                ..Default::default()
            };
            let s = factorize_symbolic_cholesky(self.matrix.symbolic().rb(), Side::Lower, SymmetricOrdering::Custom(perm), params)
                .map_err(|_| 0usize)?;
            self.l_values.resize(s.len_val(), 0.0);
            self.symbolic_llt = Some(Arc::new(s));
            self.symbolic_count += 1;
            self.symbolic_cpu_s += crate::bench::thread_cpu_s() - c0;
        }
        let c0 = crate::bench::thread_cpu_s();
        let s = self.symbolic_llt.as_ref().expect("symbolic factorisation");
        // after `release_factor` (the symbolic kept)
        self.l_values.resize(s.len_val(), 0.0);
        let parallel = crate::parallel::enabled() && s.len_val() >= self.parallel_from_len;
        let par = if parallel { Par::rayon(0) } else { Par::Seq };
        let mem = self.scratch.get(s.factorize_numeric_llt_scratch::<f64>(par, Default::default()));
        // the pool's work counts as this factorisation's (the process's CPU:
        // the bed charges it to the solve, `parallel::charging_helpers`)
        let p0 = if parallel { crate::bench::process_cpu_s() } else { 0.0 };
        let r = s
            .factorize_numeric_llt(
                &mut self.l_values,
                self.matrix.as_ref(),
                Side::Lower,
                LltRegularization::default(),
                par,
                MemStack::new(mem),
                Default::default(),
            )
            .map(|_| ());
        self.parallel_count += parallel as usize;
        self.numeric_cpu_s += if parallel {
            crate::bench::process_cpu_s() - p0
        } else {
            crate::bench::thread_cpu_s() - c0
        };
        match r {
            Ok(_) => {
                self.numeric_count += 1;
                self.llt_ok = true;
                self.factor_ok = true;
                Ok(())
            }
            Err(LltError::NonPositivePivot { index }) => Err(index),
        }
    }

    fn solve(&self, b: &mut [f64]) {
        assert!(self.llt_ok, "factorize before solve");
        let s = self.symbolic_llt.as_ref().expect("symbolic factorisation");
        let mut mem = MemBuffer::new(s.solve_in_place_scratch::<f64>(1, Par::Seq));
        LltRef::new(s, &self.l_values).solve_in_place_with_conj(
            Conj::No,
            faer::ColMut::from_slice_mut(b).as_mat_mut(),
            Par::Seq,
            MemStack::new(&mut mem),
        );
    }
}

/// The numeric factorisation's workspace, kept between factorisations (a
/// fresh one per factorisation was ~2 MB of new pages per trust-region
/// iteration on a 5000-disc bed: 1.8 million page faults over the path).
/// A clone starts empty.
#[derive(Default)]
struct Scratch {
    buf: Option<MemBuffer>,
    req: Option<StackReq>,
}

impl Scratch {
    /// A buffer of at least `req`, grown (never shrunk) when asked for more.
    fn get(&mut self, req: StackReq) -> &mut MemBuffer {
        let fits = self.req.is_some_and(|have| have.or(req) == have);
        if !fits || self.buf.is_none() {
            let want = self.req.map_or(req, |have| have.or(req));
            self.buf = Some(MemBuffer::new(want));
            self.req = Some(want);
        }
        self.buf.as_mut().expect("allocated above")
    }
}

impl Clone for Scratch {
    fn clone(&self) -> Self {
        Scratch::default()
    }
}

impl std::fmt::Debug for Scratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Scratch({:?} bytes)", self.req.map(|r| r.size_bytes()))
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

    /// The parallel factorisation (threshold 0, a pool of two threads) gives
    /// the sequential one's solution bit for bit: faer splits the
    /// elimination tree's independent subtrees, not any one sum.
    #[test]
    fn a_parallel_factorisation_is_the_sequential_one_bit_for_bit() {
        let nb = 400;
        let mut seed = 3u64;
        let pairs: Vec<(usize, usize)> = (0..nb)
            .flat_map(|i| [(i, (i + 1) % nb), (i, (i + 20) % nb), (i, (i * 7 + 3) % nb)])
            .filter(|(a, b)| a != b)
            .collect();
        let values: Vec<f64> = (0..pairs.len() * 9).map(|_| rnd(&mut seed)).collect();
        let solve = |parallel_from_len: usize| -> (Vec<f64>, usize) {
            let mut ch = SparseCholesky::<3>::new();
            ch.parallel_from_len = parallel_from_len;
            ch.set_pattern(nb, pairs.iter().copied());
            ch.reset(3 * nb);
            for (k, &(m, n)) in pairs.iter().enumerate() {
                let b: [f64; 9] = std::array::from_fn(|i| values[9 * k + i]);
                let t: [f64; 9] = std::array::from_fn(|i| b[(i % 3) * 3 + i / 3]);
                ch.add_block(m, n, 3, &b);
                ch.add_block(n, m, 3, &t);
            }
            for i in 0..3 * nb {
                ch.add(i, i, 20.0);
            }
            ch.factorize().expect("diagonally dominant");
            let mut x: Vec<f64> = (0..3 * nb).map(|i| (i as f64).sin()).collect();
            ch.solve(&mut x);
            (x, ch.parallel_count)
        };
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let (seq, n_seq) = pool.install(|| solve(usize::MAX));
        let (par, n_par) = pool.install(|| solve(0));
        assert_eq!((n_seq, n_par), (0, 1), "the threshold decides");
        assert!(seq.iter().zip(&par).all(|(a, b)| a.to_bits() == b.to_bits()));
        // off for the process: sequential whatever the threshold
        let guard = crate::parallel::Restore::set(false);
        let (off, n_off) = pool.install(|| solve(0));
        drop(guard);
        assert_eq!(n_off, 0);
        assert!(seq.iter().zip(&off).all(|(a, b)| a.to_bits() == b.to_bits()));
    }

    #[test]
    fn cholesky_matches_dense_lu_and_reports_an_indefinite_matrix() {
        // symmetric, diagonally dominant: positive definite
        let nb = 10;
        let pairs: Vec<(usize, usize)> = vec![(0, 3), (1, 2), (2, 7), (3, 9), (4, 5), (5, 8), (6, 9)];
        let mut ch = SparseCholesky::<2>::new();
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
        // the factor released and made again from the kept symbolic: the same bits
        ch.release_factor();
        assert_eq!(ch.factor_len(), ch.symbolic_llt.as_ref().unwrap().len_val());
        ch.factorize().unwrap();
        let mut x3 = b.clone();
        ch.solve(&mut x3);
        assert!(x1.iter().zip(&x3).all(|(a, b)| a.to_bits() == b.to_bits()));
        assert_eq!((ch.symbolic_count, ch.numeric_count), (1, 2));
        // a negative diagonal entry makes it indefinite: an error, not a wrong answer
        ch.add(5, 5, -20.0);
        assert!(ch.factorize().is_err());
    }
}
