//! The linear system of a bed's Newton: blocks of D + 1 unknowns per
//! particle (displacement and temperature), solved by GMRES on the blocks
//! of mechanics and heat (`CoupledKrylov`, with faer's sparse LU of the
//! coupled system as its fallback), chosen by dimension (a dense LU for
//! other dimensions).

use crate::linear::{CoupledKrylov, LinearSystem};

/// The Newton's system of a bed: blocks of D + 1 unknowns.
#[derive(Debug, Clone)]
pub enum BedLu {
    D2(CoupledKrylov<3, 2>),
    D3(CoupledKrylov<4, 3>),
    Other(crate::linear::DenseSystem),
}

impl BedLu {
    pub fn for_dimension(d: usize) -> Self {
        match d {
            2 => BedLu::D2(CoupledKrylov::new()),
            3 => BedLu::D3(CoupledKrylov::new()),
            _ => BedLu::Other(Default::default()),
        }
    }
    /// Frees the numeric factors (`CoupledKrylov::release_factors`).
    pub(super) fn release_factors(&mut self) {
        match self {
            BedLu::D2(s) => s.release_factors(),
            BedLu::D3(s) => s.release_factors(),
            BedLu::Other(_) => {}
        }
    }
    pub(super) fn set_pattern(&mut self, n: usize, pairs: &[(usize, usize)]) {
        match self {
            BedLu::D2(s) => s.set_pattern(n, pairs.iter().copied()),
            BedLu::D3(s) => s.set_pattern(n, pairs.iter().copied()),
            BedLu::Other(_) => {}
        }
    }
    /// The unknowns of the next solve (the others' rows are identity).
    pub(super) fn set_free(&mut self, free: &[bool]) {
        match self {
            BedLu::D2(s) => s.set_free(free),
            BedLu::D3(s) => s.set_free(free),
            BedLu::Other(_) => {}
        }
    }
    /// Precondition the coupled step's mechanics by IC(0) (`CoupledKrylov::incomplete_mechanics`).
    pub(super) fn set_incomplete_mechanics(&mut self, on: bool) {
        match self {
            BedLu::D2(s) => s.incomplete_mechanics = on,
            BedLu::D3(s) => s.incomplete_mechanics = on,
            BedLu::Other(_) => {}
        }
    }
    /// (steps by GMRES, their iterations, factorisations of the coupled LU,
    /// Cholesky factorisations of the mechanical block after an IC(0)
    /// GMRES did not converge) so far.
    pub fn krylov_counts(&self) -> (usize, usize, usize, usize) {
        use std::sync::atomic::Ordering::Relaxed;
        let of = |c: &crate::linear::coupled_krylov::KrylovCounts| {
            (
                c.solves.load(Relaxed),
                c.iterations.load(Relaxed),
                c.lu_factorisations.load(Relaxed),
                c.mech_factorisations.load(Relaxed),
            )
        };
        match self {
            BedLu::D2(s) => of(&s.counts),
            BedLu::D3(s) => of(&s.counts),
            BedLu::Other(_) => (0, 0, 0, 0),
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
