//! Dense kernels on one B x B block (row-major): its lower Cholesky factor
//! and the two triangular solves with it. Shared by the block-Jacobi
//! preconditioner (`conjugate_gradient.rs`) and the block IC(0)
//! (`incomplete_cholesky.rs`), whose pivots are such blocks.

/// l = the lower Cholesky factor of the symmetric block `a` (its lower
/// triangle is read). False if `a` is not positive definite.
pub(super) fn cholesky<const B: usize>(a: &[[f64; B]; B], l: &mut [f64]) -> bool {
    l.fill(0.0);
    for r in 0..B {
        for c in 0..=r {
            let mut s = a[r][c];
            for k in 0..c {
                s -= l[r * B + k] * l[c * B + k];
            }
            if r == c {
                if s <= 0.0 || !s.is_finite() {
                    return false;
                }
                l[r * B + r] = s.sqrt();
            } else {
                l[r * B + c] = s / l[c * B + c];
            }
        }
    }
    true
}

/// x = L^-1 x (forward substitution).
#[inline]
pub(super) fn solve_lower<const B: usize>(l: &[f64], x: &mut [f64]) {
    for a in 0..B {
        let mut s = x[a];
        for k in 0..a {
            s -= l[a * B + k] * x[k];
        }
        x[a] = s / l[a * B + a];
    }
}

/// x = L^-T x (backward substitution).
#[inline]
pub(super) fn solve_upper<const B: usize>(l: &[f64], x: &mut [f64]) {
    for a in (0..B).rev() {
        let mut s = x[a];
        for k in a + 1..B {
            s -= l[k * B + a] * x[k];
        }
        x[a] = s / l[a * B + a];
    }
}
