//! The linear-solver seam of Newton's method. The assembly adds entries to
//! any [`LinearSystem`]; chains use the O(N) block-tridiagonal kernel, beds a
//! sparse LU (Newton) and a sparse Cholesky or block-Jacobi conjugate
//! gradients (the trust region's damped Hessian) on a shared block pattern,
//! tests a dense LU.

pub mod block_pattern;
pub mod block_tridiagonal;
pub mod conjugate_gradient;
pub mod coupled_krylov;
pub mod dense;
pub mod gmres;
pub mod heat_only;
pub mod incomplete_cholesky;
mod small_block;
pub mod sparse_cholesky;
pub mod sparse_lu;

pub use block_tridiagonal::BlockTridiagonal;
pub use conjugate_gradient::{BlockCg, CgOptions, CgOutcome};
pub use coupled_krylov::CoupledKrylov;
pub use dense::DenseSystem;
pub use heat_only::HeatOnly;
pub use incomplete_cholesky::BlockIncompleteCholesky;
pub use sparse_cholesky::SparseCholesky;
pub use sparse_lu::SparseLu;

/// A square system J dx = b assembled entry by entry, factorised once and
/// solved for one or more right-hand sides (Newton steps, and the
/// sensitivities the FMU's directional derivatives need).
pub trait LinearSystem {
    /// Zeroes every value and sets the dimension (keeping allocations and,
    /// where the sparsity pattern is unchanged, the symbolic analysis).
    fn reset(&mut self, n: usize);
    /// J[row, col] += value. Entries outside the system's pattern are a bug of the caller.
    fn add(&mut self, row: usize, col: usize, value: f64);
    /// Adds a b x b block (row-major `values`) at block row `bi`, block
    /// column `bj` (scalar rows bi*b.., columns bj*b..). The assembly adds
    /// whole contact blocks through this; override it where scalar `add`
    /// would repeat the index arithmetic b^2 times.
    fn add_block(&mut self, bi: usize, bj: usize, b: usize, values: &[f64]) {
        for r in 0..b {
            for c in 0..b {
                let v = values[r * b + c];
                if v != 0.0 {
                    self.add(bi * b + r, bj * b + c, v);
                }
            }
        }
    }
    /// Adds a pair contact's four blocks: `nn` = d(r_n)/d(x_n) and
    /// `nm` = d(r_n)/d(x_m), row-major b x b; the rows of m are their
    /// negatives (action and reaction). Override where one call can place
    /// all four without the general block lookup.
    fn add_pair(&mut self, m: usize, n: usize, b: usize, nn: &[f64], nm: &[f64]) {
        let neg = |v: &[f64]| {
            let mut out = [0.0; 16];
            for (o, x) in out.iter_mut().zip(v) {
                *o = -x;
            }
            out
        };
        let (mn, mm) = (neg(nn), neg(nm));
        self.add_block(n, n, b, nn);
        self.add_block(n, m, b, nm);
        self.add_block(m, n, b, &mn[..b * b]);
        self.add_block(m, m, b, &mm[..b * b]);
    }
    /// J[row, row] as assembled (before factorisation).
    fn diagonal(&self, row: usize) -> f64;
    /// Factorises J. On a singular pivot returns the row where it was met.
    fn factorize(&mut self) -> Result<(), usize>;
    /// Overwrites b with J^-1 b, using the last factorisation.
    fn solve(&self, b: &mut [f64]);
}
