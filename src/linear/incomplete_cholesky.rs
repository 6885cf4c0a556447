//! Block incomplete Cholesky, IC(0): a preconditioner for conjugate
//! gradients on a symmetric block matrix that needs no more memory than the
//! matrix (the bed's damped Hessian). L has the lower block pattern of A and
//! nothing else (no fill): L L^T equals A on that pattern and differs from
//! it only where a full factor would have filled. On a tree numbered from
//! the leaves (each particle with at most one later neighbour: a chain in
//! order) nothing fills and L L^T = A exactly.
//!
//! The factorisation is row by row (left-looking): for block row i and each
//! j < i in its pattern,
//!   L_ij = (A_ij - sum_k L_ik L_jk^T) L_jj^-T   (k < j in both rows),
//!   L_ii L_ii^T = A_ii - sum_j L_ij L_ij^T.
//! It can break down (a pivot block not positive definite) on a positive
//! definite A that is not an M-matrix, which the Hessian of a contact
//! network is not (its transverse terms have either sign). Then it starts
//! again on A + alpha diag(A) with alpha = 1e-3, 4e-3, 1.6e-2, ...
//! (Manteuffel's shift): the factor preconditions a nearby matrix, and CG on
//! A stays exact. Particles in the order given (the bed's cell-sorted
//! order), no reordering.

use super::block_pattern::BlockMatrix;
use super::small_block;

/// Shifts tried after a breakdown at alpha = 0 (relative to the diagonal).
const FIRST_SHIFT: f64 = 1e-3;
const SHIFT_GROWTH: f64 = 4.0;
const MAX_SHIFTS: usize = 8;

/// The factor of the last `factor`, and its work space.
#[derive(Debug, Clone, Default)]
pub struct BlockIncompleteCholesky<const B: usize> {
    nb: usize,
    /// Block row i's strictly lower blocks: columns `cols[row_ptr[i]..row_ptr[i + 1]]` (ascending).
    row_ptr: Vec<usize>,
    cols: Vec<usize>,
    /// L_ij row-major, one B x B block per entry of `cols`.
    l: Vec<f64>,
    /// The lower Cholesky factor of each pivot block, row-major.
    diag: Vec<f64>,
    /// alpha of the last successful factorisation (0 when none was needed).
    pub shift: f64,
    /// Factorisations that broke down and were restarted with a larger shift, over the factor's life.
    pub restarts: usize,
}

impl<const B: usize> BlockIncompleteCholesky<B> {
    pub fn new() -> Self {
        Self::default()
    }

    /// Stored entries of L (scalars), for memory accounting.
    pub fn nnz(&self) -> usize {
        self.l.len() + self.diag.len()
    }

    /// Factorises A (symmetric, both triangles stored, extras merged).
    /// False when even the largest shift breaks down.
    pub fn factor(&mut self, a: &BlockMatrix<B>) -> bool {
        self.set_pattern(a);
        let mut alpha = 0.0;
        for attempt in 0..=MAX_SHIFTS {
            if self.factor_shifted(a, alpha) {
                self.shift = alpha;
                return true;
            }
            self.restarts += 1;
            alpha = FIRST_SHIFT * SHIFT_GROWTH.powi(attempt as i32);
        }
        false
    }

    fn set_pattern(&mut self, a: &BlockMatrix<B>) {
        self.nb = a.n / B;
        self.row_ptr.clear();
        self.cols.clear();
        self.row_ptr.push(0);
        // the pattern is symmetric: row i's blocks left of the diagonal are column i's above it
        for i in 0..self.nb {
            let rows = &a.block_rows[a.block_col_ptr[i]..a.block_col_ptr[i + 1]];
            self.cols.extend(rows.iter().copied().take_while(|&j| j < i));
            self.row_ptr.push(self.cols.len());
        }
        self.l.resize(self.cols.len() * B * B, 0.0);
        self.diag.resize(self.nb * B * B, 0.0);
    }

    fn factor_shifted(&mut self, a: &BlockMatrix<B>, alpha: f64) -> bool {
        let bb = B * B;
        for i in 0..self.nb {
            let (s, e) = (a.block_col_ptr[i], a.block_col_ptr[i + 1]);
            let deg = e - s;
            // block (k-th stored row j, column i) of A is A_ji; A_ij is its transpose
            let a_block = |k: usize| {
                let mut m = [[0.0; B]; B];
                for (cj, col) in (0..B).map(|cj| (cj, s * bb + cj * deg * B + k * B)) {
                    for (ri, row) in m.iter_mut().enumerate() {
                        row[cj] = a.values[col + ri];
                    }
                }
                m
            };
            let (p0, p1) = (self.row_ptr[i], self.row_ptr[i + 1]);
            for p in p0..p1 {
                let j = self.cols[p];
                let aji = a_block(p - p0);
                let mut sum = [[0.0; B]; B];
                for r in 0..B {
                    for c in 0..B {
                        sum[r][c] = aji[c][r];
                    }
                }
                // sum -= L_ik L_jk^T over the k < j in both rows (sorted merge)
                let (q0, q1) = (self.row_ptr[j], self.row_ptr[j + 1]);
                let (mut pi, mut qj) = (p0, q0);
                while pi < p && qj < q1 {
                    let (ki, kj) = (self.cols[pi], self.cols[qj]);
                    if ki == kj {
                        let (lik, ljk) = (&self.l[pi * bb..(pi + 1) * bb], &self.l[qj * bb..(qj + 1) * bb]);
                        for r in 0..B {
                            for c in 0..B {
                                let mut acc = 0.0;
                                for t in 0..B {
                                    acc += lik[r * B + t] * ljk[c * B + t];
                                }
                                sum[r][c] -= acc;
                            }
                        }
                        pi += 1;
                        qj += 1;
                    } else if ki < kj {
                        pi += 1;
                    } else {
                        qj += 1;
                    }
                }
                // L_ij = sum L_jj^-T: each row x of L_ij solves L_jj x^T = row^T
                let ljj = &self.diag[j * bb..(j + 1) * bb];
                let lij = &mut self.l[p * bb..(p + 1) * bb];
                for (r, row) in sum.iter().enumerate() {
                    let x = &mut lij[r * B..(r + 1) * B];
                    x.copy_from_slice(row);
                    small_block::solve_lower::<B>(ljj, x);
                }
            }
            // the pivot block: A_ii (+ alpha diag) - sum_j L_ij L_ij^T
            let k_diag = p1 - p0;
            let mut d = a_block(k_diag);
            for (r, row) in d.iter_mut().enumerate() {
                row[r] *= 1.0 + alpha;
            }
            for p in p0..p1 {
                let lij = &self.l[p * bb..(p + 1) * bb];
                for r in 0..B {
                    for c in 0..=r {
                        let mut acc = 0.0;
                        for t in 0..B {
                            acc += lij[r * B + t] * lij[c * B + t];
                        }
                        d[r][c] -= acc;
                    }
                }
            }
            if !small_block::cholesky(&d, &mut self.diag[i * bb..(i + 1) * bb]) {
                return false;
            }
        }
        true
    }

    /// z = (L L^T)^-1 r: forward substitution by rows, then backward by
    /// the same rows (each solved block scattered into the rows it meets).
    pub fn apply(&self, r: &[f64], z: &mut [f64]) {
        let bb = B * B;
        for i in 0..self.nb {
            let mut t = [0.0; B];
            t.copy_from_slice(&r[i * B..(i + 1) * B]);
            for p in self.row_ptr[i]..self.row_ptr[i + 1] {
                let (j, lij) = (self.cols[p], &self.l[p * bb..(p + 1) * bb]);
                for a in 0..B {
                    for c in 0..B {
                        t[a] -= lij[a * B + c] * z[j * B + c];
                    }
                }
            }
            let zi = &mut z[i * B..(i + 1) * B];
            zi.copy_from_slice(&t);
            small_block::solve_lower::<B>(&self.diag[i * bb..(i + 1) * bb], zi);
        }
        for i in (0..self.nb).rev() {
            small_block::solve_upper::<B>(&self.diag[i * bb..(i + 1) * bb], &mut z[i * B..(i + 1) * B]);
            let mut zi = [0.0; B];
            zi.copy_from_slice(&z[i * B..(i + 1) * B]);
            for p in self.row_ptr[i]..self.row_ptr[i + 1] {
                let (j, lij) = (self.cols[p], &self.l[p * bb..(p + 1) * bb]);
                for c in 0..B {
                    let mut acc = 0.0;
                    for a in 0..B {
                        acc += lij[a * B + c] * zi[a];
                    }
                    z[j * B + c] -= acc;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::conjugate_gradient::{BlockCg, CgOptions, CgOutcome};

    /// A symmetric positive definite block matrix on the graph `pairs`:
    /// each pair a 2 x 2 spring block k (n n^T) + t (I - n n^T) with a
    /// direction from the pair's indices, plus `ground` on the diagonal.
    fn spring_matrix(n: usize, pairs: &[(usize, usize)], t: f64, ground: f64) -> BlockMatrix<2> {
        let mut a = BlockMatrix::<2>::default();
        a.set_pattern(n, pairs.iter().copied());
        a.reset(2 * n);
        for &(m, q) in pairs {
            let ang = 0.37 * (m + 3 * q) as f64;
            let (c, s) = (ang.cos(), ang.sin());
            let k = 1.0 + 0.5 * ((m * 7 + q) % 5) as f64;
            let blk = [k * c * c + t * s * s, (k - t) * c * s, (k - t) * c * s, k * s * s + t * c * c];
            let neg: Vec<f64> = blk.iter().map(|v| -v).collect();
            a.add_block(m, m, 2, &blk);
            a.add_block(q, q, 2, &blk);
            a.add_block(m, q, 2, &neg);
            a.add_block(q, m, 2, &neg);
        }
        for r in 0..2 * n {
            a.add(r, r, ground);
        }
        a
    }

    fn mul(a: &BlockMatrix<2>, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; x.len()];
        a.mul_vec_symmetric(x, &mut y);
        y
    }

    #[test]
    fn is_the_exact_cholesky_on_a_tree() {
        // a tree numbered from its leaves (each node one later neighbour):
        // elimination fills nothing, so IC(0) drops nothing and L L^T z = r
        // is solved to round-off (1e-12 of |z| ~ 1 is ~1e4 ulps)
        let pairs = [(0, 3), (1, 3), (2, 3), (3, 6), (4, 5), (5, 6)];
        let a = spring_matrix(7, &pairs, 0.3, 1e-2);
        let mut ic = BlockIncompleteCholesky::<2>::new();
        assert!(ic.factor(&a));
        assert_eq!(ic.shift, 0.0);
        let z_true: Vec<f64> = (0..14).map(|i| (i as f64 * 0.7).sin() + 0.2).collect();
        let r = mul(&a, &z_true);
        let mut z = vec![0.0; 14];
        ic.apply(&r, &mut z);
        for (a, b) in z.iter().zip(&z_true) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn preconditions_a_lattice_better_than_block_jacobi() {
        // a 20 x 20 triangular lattice (cycles everywhere: IC drops fill), weakly
        // grounded so that it is ill-conditioned as a jammed bed's Hessian is
        let w = 20;
        let mut pairs = Vec::new();
        for y in 0..w {
            for x in 0..w {
                let i = y * w + x;
                if x + 1 < w {
                    pairs.push((i, i + 1));
                }
                if y + 1 < w {
                    pairs.push((i, i + w));
                    if x + 1 < w {
                        pairs.push((i, i + w + 1));
                    }
                }
            }
        }
        let n = w * w;
        let mut a = spring_matrix(n, &pairs, 0.1, 1e-4);
        a.merge_extra();
        let b: Vec<f64> = (0..2 * n).map(|i| ((i * 13 % 7) as f64) - 3.0).collect();
        let opts = CgOptions {
            rel_tolerance: 1e-8,
            max_iterations: 2000,
        };
        let mut cg = BlockCg::<2>::new();
        let mut x_jacobi = vec![0.0; 2 * n];
        let jacobi = cg.solve(&a, &b, &mut x_jacobi, &opts);
        let mut ic = BlockIncompleteCholesky::<2>::new();
        assert!(ic.factor(&a));
        let mut x_ic = vec![0.0; 2 * n];
        let with_ic = cg.solve_with(&a, &b, &mut x_ic, &opts, |r, z| ic.apply(r, z));
        let (CgOutcome::Converged { iterations: it_j }, CgOutcome::Converged { iterations: it_ic }) = (jacobi, with_ic) else {
            panic!("both converge: {jacobi:?} {with_ic:?}");
        };
        // IC(0) on a 2D grid roughly halves the iterations of Jacobi or better;
        // asking for 1.5x fewer leaves room for the lattice's anisotropy
        assert!(2 * it_ic * 3 <= 2 * it_j * 2, "IC {it_ic} against block Jacobi {it_j} iterations");
        // and the answer is A's, whatever preconditioned it
        let r = mul(&a, &x_ic);
        let res: f64 = r.iter().zip(&b).map(|(p, q)| (p - q) * (p - q)).sum::<f64>().sqrt();
        let bn: f64 = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!(res <= 1e-8 * bn * 1.0001, "residual {res} against |b| {bn}");
    }

    #[test]
    fn shifts_where_the_incomplete_factor_breaks_down() {
        // Kershaw's matrix (SPD, eigenvalues 3 -/+ 2 sqrt 2) on a 4-cycle,
        // one isotropic 2 x 2 block per entry: its IC(0) meets a pivot of -5
        // at the last row, so the factor must come from a shifted start, be
        // positive definite, and CG with it must still solve A
        let k = [
            [3.0, -2.0, 0.0, 2.0],
            [-2.0, 3.0, -2.0, 0.0],
            [0.0, -2.0, 3.0, -2.0],
            [2.0, 0.0, -2.0, 3.0],
        ];
        let mut a = BlockMatrix::<2>::default();
        a.set_pattern(4, [(0, 1), (1, 2), (2, 3), (0, 3)]);
        a.reset(8);
        for (i, row) in k.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                if v != 0.0 {
                    a.add(2 * i, 2 * j, v);
                    a.add(2 * i + 1, 2 * j + 1, v);
                }
            }
        }
        let mut ic = BlockIncompleteCholesky::<2>::new();
        assert!(ic.factor(&a));
        assert!(ic.restarts >= 1 && ic.shift > 0.0, "restarts {}, shift {}", ic.restarts, ic.shift);
        for seed in 0..5 {
            let r: Vec<f64> = (0..8).map(|i| ((i + seed) as f64 * 1.3).cos()).collect();
            let mut z = vec![0.0; 8];
            ic.apply(&r, &mut z);
            let rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
            assert!(rz > 0.0, "the preconditioner is positive definite: r^T z = {rz}");
        }
        let b: Vec<f64> = (0..8).map(|i| i as f64 - 3.5).collect();
        let mut x = vec![0.0; 8];
        let opts = CgOptions {
            rel_tolerance: 1e-12,
            max_iterations: 50,
        };
        let out = BlockCg::<2>::new().solve_with(&a, &b, &mut x, &opts, |r, z| ic.apply(r, z));
        assert!(matches!(out, CgOutcome::Converged { .. }), "{out:?}");
        let ax = mul(&a, &x);
        for (p, q) in ax.iter().zip(&b) {
            // 1e-12 of |b| ~ 7 in the 2-norm bounds each entry
            assert!((p - q).abs() <= 1e-11, "{p} vs {q}");
        }
    }
}
