//! The linear system of a bed's Newton: faer's sparse LU on blocks of
//! D + 1 unknowns per particle (displacement and temperature), chosen by
//! dimension (a dense LU for other dimensions).

use crate::linear::{LinearSystem, SparseLu};

/// The sparse LU of a bed: blocks of D + 1 unknowns.
#[derive(Debug, Clone)]
pub enum BedLu {
    D2(SparseLu<3>),
    D3(SparseLu<4>),
    Other(crate::linear::DenseSystem),
}

impl BedLu {
    pub fn for_dimension(d: usize) -> Self {
        match d {
            2 => BedLu::D2(SparseLu::new()),
            3 => BedLu::D3(SparseLu::new()),
            _ => BedLu::Other(Default::default()),
        }
    }
    pub(super) fn set_pattern(&mut self, n: usize, pairs: &[(usize, usize)]) {
        match self {
            BedLu::D2(s) => s.set_pattern(n, pairs.iter().copied()),
            BedLu::D3(s) => s.set_pattern(n, pairs.iter().copied()),
            BedLu::Other(_) => {}
        }
    }
    /// (symbolic, numeric) factorisations so far.
    pub fn counts(&self) -> (usize, usize) {
        match self {
            BedLu::D2(s) => (s.symbolic_count, s.numeric_count),
            BedLu::D3(s) => (s.symbolic_count, s.numeric_count),
            BedLu::Other(_) => (0, 0),
        }
    }
    pub fn nnz(&self) -> usize {
        match self {
            BedLu::D2(s) => s.nnz(),
            BedLu::D3(s) => s.nnz(),
            BedLu::Other(d) => d.matrix.len(),
        }
    }
}

impl LinearSystem for BedLu {
    fn reset(&mut self, n: usize) {
        match self {
            BedLu::D2(s) => s.reset(n),
            BedLu::D3(s) => s.reset(n),
            BedLu::Other(s) => s.reset(n),
        }
    }
    #[inline]
    fn add(&mut self, r: usize, c: usize, v: f64) {
        match self {
            BedLu::D2(s) => s.add(r, c, v),
            BedLu::D3(s) => s.add(r, c, v),
            BedLu::Other(s) => s.add(r, c, v),
        }
    }
    fn diagonal(&self, r: usize) -> f64 {
        match self {
            BedLu::D2(s) => s.diagonal(r),
            BedLu::D3(s) => s.diagonal(r),
            BedLu::Other(s) => s.diagonal(r),
        }
    }
    fn factorize(&mut self) -> std::result::Result<(), usize> {
        match self {
            BedLu::D2(s) => s.factorize(),
            BedLu::D3(s) => s.factorize(),
            BedLu::Other(s) => s.factorize(),
        }
    }
    fn solve(&self, b: &mut [f64]) {
        match self {
            BedLu::D2(s) => s.solve(b),
            BedLu::D3(s) => s.solve(b),
            BedLu::Other(s) => s.solve(b),
        }
    }
}
