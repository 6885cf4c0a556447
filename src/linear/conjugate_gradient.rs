//! Preconditioned conjugate gradients on a symmetric block matrix: the
//! inexact step of the bed's trust region where a direct factorisation
//! costs too much (3D beds: the Cholesky's flops grow as N^2, one
//! matrix-vector product as N; docs/performance.md).
//!
//! `solve` preconditions by block Jacobi: the inverse of each B x B
//! diagonal block (one particle's own stiffness plus the damping), applied
//! through its small Cholesky factor; `solve_with` takes any preconditioner
//! (the trust region's default, IC(0): `incomplete_cholesky.rs`). The solve stops when |r| <= rel_tolerance |b| (2-norm),
//! after `max_iterations`, or at a direction of non-positive curvature,
//! which proves the matrix is not positive definite (the trust region then
//! raises its damping, as for a failed Cholesky). The matrix must be
//! symmetric with both triangles stored. Allocation: the work
//! vectors are kept in the solver between solves.

use super::block_pattern::BlockMatrix;
use super::small_block;
use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CgOptions {
    /// Stop when |r| <= this times |b|.
    pub rel_tolerance: f64,
    pub max_iterations: usize,
}

/// How a solve ended; `iterations` = matrix-vector products.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CgOutcome {
    Converged {
        iterations: usize,
    },
    /// Stopped at `max_iterations` with |r| > rel_tolerance |b|.
    NotConverged {
        iterations: usize,
    },
    /// p^T A p <= 0 met, or a diagonal block not positive definite: A is not SPD.
    NotPositiveDefinite {
        iterations: usize,
    },
}

impl CgOutcome {
    pub fn iterations(&self) -> usize {
        match *self {
            CgOutcome::Converged { iterations }
            | CgOutcome::NotConverged { iterations }
            | CgOutcome::NotPositiveDefinite { iterations } => iterations,
        }
    }
}

/// CG on a block matrix: its work vectors, and the block-Jacobi factors
/// of the last `solve` (`solve_with` takes another preconditioner).
#[derive(Debug, Clone, Default)]
pub struct BlockCg<const B: usize> {
    /// Lower Cholesky factor of each diagonal block, row-major B x B.
    diag_l: Vec<f64>,
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
}

impl<const B: usize> BlockCg<B> {
    pub fn new() -> Self {
        Self::default()
    }

    /// Solves A x = b approximately from x = 0 (A symmetric, both triangles stored).
    pub fn solve(&mut self, a: &BlockMatrix<B>, b: &[f64], x: &mut [f64], opts: &CgOptions) -> CgOutcome {
        if !self.factor_diagonal(a) {
            x.fill(0.0);
            return CgOutcome::NotPositiveDefinite { iterations: 0 };
        }
        let diag_l = std::mem::take(&mut self.diag_l);
        let out = self.solve_with(a, b, x, opts, |r, z| block_jacobi::<B>(&diag_l, r, z));
        self.diag_l = diag_l;
        out
    }

    /// The same with the preconditioner `precondition(r, z)`: z = M^-1 r,
    /// M symmetric positive definite (the trust region passes the Cholesky
    /// factor of an earlier iteration's matrix: `TrustRegionOptions::lagged`).
    pub fn solve_with(
        &mut self,
        a: &BlockMatrix<B>,
        b: &[f64],
        x: &mut [f64],
        opts: &CgOptions,
        mut precondition: impl FnMut(&[f64], &mut [f64]),
    ) -> CgOutcome {
        let n = a.dim();
        assert_eq!(b.len(), n, "right-hand side length");
        assert_eq!(x.len(), n, "solution length");
        x.fill(0.0);
        for v in [&mut self.r, &mut self.z, &mut self.p, &mut self.q] {
            v.resize(n, 0.0);
        }
        self.r.copy_from_slice(b);
        let b_norm = dot(b, b).sqrt();
        if b_norm == 0.0 {
            return CgOutcome::Converged { iterations: 0 };
        }
        let stop = opts.rel_tolerance * b_norm;
        precondition(&self.r, &mut self.z);
        self.p.copy_from_slice(&self.z);
        let mut rz = dot(&self.r, &self.z);
        for it in 1..=opts.max_iterations {
            a.mul_vec_symmetric(&self.p, &mut self.q);
            let pq = dot(&self.p, &self.q);
            if pq <= 0.0 || !pq.is_finite() {
                return CgOutcome::NotPositiveDefinite { iterations: it };
            }
            let alpha = rz / pq;
            for (xk, pk) in x.iter_mut().zip(&self.p) {
                *xk += alpha * pk;
            }
            for (rk, qk) in self.r.iter_mut().zip(&self.q) {
                *rk -= alpha * qk;
            }
            if dot(&self.r, &self.r).sqrt() <= stop {
                return CgOutcome::Converged { iterations: it };
            }
            precondition(&self.r, &mut self.z);
            let rz_new = dot(&self.r, &self.z);
            let beta = rz_new / rz;
            rz = rz_new;
            for (pk, zk) in self.p.iter_mut().zip(&self.z) {
                *pk = zk + beta * *pk;
            }
        }
        CgOutcome::NotConverged {
            iterations: opts.max_iterations,
        }
    }

    /// Cholesky factors of the diagonal blocks; false if one is not positive definite.
    fn factor_diagonal(&mut self, a: &BlockMatrix<B>) -> bool {
        let nb = a.dim() / B;
        self.diag_l.resize(nb * B * B, 0.0);
        let mut blk = [[0.0f64; B]; B];
        for i in 0..nb {
            a.diagonal_block(i, &mut blk);
            if !small_block::cholesky(&blk, &mut self.diag_l[i * B * B..(i + 1) * B * B]) {
                return false;
            }
        }
        true
    }
}

/// z = M^-1 r for the block-Jacobi preconditioner: each diagonal block's
/// Cholesky factor `diag_l` (row-major B x B), forward then backward substitution.
fn block_jacobi<const B: usize>(diag_l: &[f64], r_all: &[f64], z_all: &mut [f64]) {
    for (i, l) in diag_l.chunks_exact(B * B).enumerate() {
        let z = &mut z_all[i * B..(i + 1) * B];
        z.copy_from_slice(&r_all[i * B..(i + 1) * B]);
        small_block::solve_lower::<B>(l, z);
        small_block::solve_upper::<B>(l, z);
    }
}

#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
