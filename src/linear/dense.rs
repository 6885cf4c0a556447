//! A dense LU system: the reference for tests and for very small systems.

use super::LinearSystem;
use nalgebra::{DMatrix, DVector, LU};

#[derive(Debug, Clone, Default)]
pub struct DenseSystem {
    pub matrix: DMatrix<f64>,
    lu: Option<LU<f64, nalgebra::Dyn, nalgebra::Dyn>>,
}

impl LinearSystem for DenseSystem {
    fn reset(&mut self, n: usize) {
        self.matrix = DMatrix::zeros(n, n);
        self.lu = None;
    }
    fn add(&mut self, row: usize, col: usize, value: f64) {
        self.matrix[(row, col)] += value;
    }
    fn diagonal(&self, row: usize) -> f64 {
        self.matrix[(row, row)]
    }
    fn factorize(&mut self) -> Result<(), usize> {
        let lu = self.matrix.clone().lu();
        let u = lu.u();
        for i in 0..u.nrows() {
            if u[(i, i)] == 0.0 || !u[(i, i)].is_finite() {
                return Err(i);
            }
        }
        self.lu = Some(lu);
        Ok(())
    }
    fn solve(&self, b: &mut [f64]) {
        let lu = self.lu.as_ref().expect("factorize before solve");
        let x = lu.solve(&DVector::from_column_slice(b)).expect("factorised");
        b.copy_from_slice(x.as_slice());
    }
}
