//! The temperature rows of a bed's Newton as a scalar system. A solve whose
//! mechanics are all fixed (the heat at fixed contacts, `Bed::settle`)
//! assembles identity rows for every displacement; on the blocks of D + 1
//! unknowns of `BedLu` those rows still carry the blocks' structural zeros,
//! so faer's LU ordered and filled the whole coupled pattern: 109 MB of
//! factor at 1e4 jammed discs, the peak of the path (heaptrack, 2D 1e4,
//! docs/performance.md). Here the temperature of particle i is row i of an
//! n x n system on the same pairs, and the displacement rows are dropped
//! (identity: their steps are their zero residuals).

use super::LinearSystem;

/// Wraps a scalar system of one unknown per particle; rows `i * (D + 1) + D`
/// of the bed's numbering are its row `i`, the other rows must be fixed.
#[derive(Debug)]
pub struct HeatOnly<'a, M: LinearSystem, const D: usize> {
    pub inner: &'a mut M,
}

impl<M: LinearSystem, const D: usize> HeatOnly<'_, M, D> {
    /// The scalar row of a bed row, `None` for a displacement row.
    #[inline]
    fn row(r: usize) -> Option<usize> {
        (r % (D + 1) == D).then_some(r / (D + 1))
    }
}

impl<M: LinearSystem, const D: usize> LinearSystem for HeatOnly<'_, M, D> {
    fn reset(&mut self, n: usize) {
        self.inner.reset(n / (D + 1));
    }

    #[inline]
    fn add(&mut self, row: usize, col: usize, value: f64) {
        match (Self::row(row), Self::row(col)) {
            (Some(r), Some(c)) => self.inner.add(r, c, value),
            // a fixed displacement's identity row
            (None, None) if row == col => {}
            _ => debug_assert!(
                value == 0.0,
                "a displacement is free in a heat-only solve (row {row}, column {col})"
            ),
        }
    }

    fn diagonal(&self, row: usize) -> f64 {
        Self::row(row).map_or(1.0, |r| self.inner.diagonal(r))
    }

    fn factorize(&mut self) -> Result<(), usize> {
        self.inner.factorize().map_err(|r| r * (D + 1) + D)
    }

    /// Displacement rows are identity rows: their entries of `b` stay.
    fn solve(&self, b: &mut [f64]) {
        let mut t: Vec<f64> = b.iter().skip(D).step_by(D + 1).copied().collect();
        self.inner.solve(&mut t);
        for (x, v) in b.iter_mut().skip(D).step_by(D + 1).zip(t) {
            *x = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::DenseSystem;

    /// The heat rows of a 2D system whose displacement rows are identity:
    /// the scalar solve gives the full solve's answer.
    #[test]
    fn matches_the_full_system_with_identity_displacement_rows() {
        const D: usize = 2;
        let n = 4;
        let b = D + 1;
        // a conduction-like scalar matrix (diagonally dominant, unsymmetric)
        let a = [
            [4.0, -1.0, 0.0, -0.5],
            [-1.2, 3.0, -1.0, 0.0],
            [0.0, -0.8, 2.5, -1.0],
            [-0.5, 0.0, -1.1, 3.0],
        ];
        let mut full = DenseSystem::default();
        full.reset(n * b);
        let mut small = DenseSystem::default();
        {
            let mut h = HeatOnly::<_, D> { inner: &mut small };
            h.reset(n * b);
            for (i, row) in a.iter().enumerate() {
                for c in 0..D {
                    full.add(i * b + c, i * b + c, 1.0);
                    h.add(i * b + c, i * b + c, 1.0);
                }
                for (j, &v) in row.iter().enumerate() {
                    if v != 0.0 {
                        full.add(i * b + D, j * b + D, v);
                        h.add(i * b + D, j * b + D, v);
                    }
                }
            }
            assert_eq!(h.diagonal(D), 4.0);
            assert_eq!(h.diagonal(0), 1.0);
        }
        full.factorize().unwrap();
        let rhs: Vec<f64> = (0..n * b).map(|k| if k % b == D { 1.0 + k as f64 } else { 0.0 }).collect();
        let mut x_full = rhs.clone();
        full.solve(&mut x_full);
        let mut h = HeatOnly::<_, D> { inner: &mut small };
        h.factorize().unwrap();
        let mut x = rhs.clone();
        h.solve(&mut x);
        for (p, q) in x.iter().zip(&x_full) {
            // one dense LU against another of the same scalar matrix: round-off of a 4 x 4 solve
            assert!((p - q).abs() <= 1e-13 * q.abs().max(1.0), "{p} vs {q}");
        }
    }
}
