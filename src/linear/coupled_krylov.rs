//! The coupled Newton's step of a bed (blocks of B = D + 1 unknowns per
//! particle: D displacements and the temperature) without a factorisation
//! of the coupled system: GMRES (`gmres.rs`) right-preconditioned by one
//! block Gauss-Seidel sweep over (mechanics, heat). faer's LU of the coupled
//! blocks (COLAMD, partial pivoting) is bounded by the structure of A^T A
//! and was the peak memory of every jammed heated bed: 142 MB of factor at
//! 2D 1e4, 263 MB for 3D 2000 (docs/performance.md, "The jammed beds'
//! memory"). The preconditioner's parts are a Cholesky of the mechanical
//! block (the Hessian of the Hertz energy, negated as the Newton assembles
//! it; on the block AMD ordering of `sparse_cholesky.rs`) and a scalar LU of
//! the heat block, both on the same pairs. The coupling blocks (thermal
//! expansion in the forces, overlaps in the conductances) enter only
//! through products with the stored Jacobian.
//!
//! The LU of the coupled system stays as the fallback: when the mechanical
//! block is not positive definite, or GMRES does not converge.
//!
//! With `incomplete_mechanics` the mechanical block is preconditioned by its
//! block IC(0) (`incomplete_cholesky.rs`) in place of the Cholesky: no
//! factor beyond the matrix's own pattern, for the beds where the
//! trust region's steps are by CG too (the memory of large 3D beds). GMRES
//! then needs more iterations, so it keeps more vectors and is allowed more
//! (`ic_gmres`); where it still does not converge, the step is tried again
//! with the mechanical block's Cholesky (made then, for that matrix) before
//! the coupled LU.

use super::gmres::{gmres, GmresOptions};
use super::{BlockIncompleteCholesky, LinearSystem, SparseCholesky, SparseLu};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// How the coupled steps were solved (for tests and benchmarks).
#[derive(Debug, Default)]
pub struct KrylovCounts {
    /// Steps solved by GMRES, and its iterations over them.
    pub solves: AtomicUsize,
    pub iterations: AtomicUsize,
    /// Factorisations of the coupled system (the mechanical block not
    /// positive definite, or GMRES unconverged).
    pub lu_factorisations: AtomicUsize,
    /// Cholesky factorisations of the mechanical block after GMRES with its
    /// IC(0) did not converge (`incomplete_mechanics`).
    pub mech_factorisations: AtomicUsize,
}

pub struct CoupledKrylov<const B: usize, const D: usize> {
    /// The Jacobian as assembled, and its LU when it is the fallback.
    full: SparseLu<B>,
    mech: SparseCholesky<D>,
    /// The mechanical block's IC(0), when `incomplete_mechanics`.
    mech_ic: BlockIncompleteCholesky<D>,
    heat: SparseLu<1>,
    /// Unknowns the Newton solves for (`set_free`); the others' rows are identity.
    free: Vec<bool>,
    /// The mechanical block is `sign` times the positive definite one.
    sign: f64,
    /// Row scaling 1 / |J_ii|: forces (N) and heat flows (W) weigh alike in GMRES's norm.
    scale: Vec<f64>,
    /// The last `factorize` fell back to the LU of `full`.
    direct: bool,
    /// The LU made during a `solve` when GMRES did not converge.
    fallback: Fallback<SparseLu<B>>,
    /// The mechanical block's Cholesky made during a `solve` when GMRES with
    /// its IC(0) did not converge: the step GMRES tries next, before the LU.
    mech_fallback: Fallback<SparseCholesky<D>>,
    /// The blocks' patterns are those of `full`.
    blocks_current: bool,
    pub gmres: GmresOptions,
    /// Precondition the mechanics by IC(0) instead of the Cholesky.
    pub incomplete_mechanics: bool,
    /// GMRES's options with the incomplete preconditioner.
    pub ic_gmres: GmresOptions,
    pub counts: KrylovCounts,
}

impl<const B: usize, const D: usize> Default for CoupledKrylov<B, D> {
    fn default() -> Self {
        assert_eq!(B, D + 1, "blocks of D displacements and a temperature");
        CoupledKrylov {
            full: SparseLu::new(),
            mech: SparseCholesky::new(),
            mech_ic: BlockIncompleteCholesky::new(),
            heat: SparseLu::new(),
            free: Vec::new(),
            sign: -1.0,
            scale: Vec::new(),
            direct: false,
            fallback: Fallback::default(),
            mech_fallback: Fallback::default(),
            blocks_current: false,
            // the Newton's tolerance is 1e-10 of the scaled residual; a step
            // to 1e-12 keeps its convergence quadratic to there
            gmres: GmresOptions {
                restart: 20,
                max_iterations: 100,
                rel_tolerance: 1e-12,
            },
            incomplete_mechanics: false,
            ic_gmres: GmresOptions {
                restart: 40,
                max_iterations: 400,
                rel_tolerance: 1e-12,
            },
            counts: KrylovCounts::default(),
        }
    }
}

impl<const B: usize, const D: usize> Clone for CoupledKrylov<B, D> {
    fn clone(&self) -> Self {
        let load = |a: &AtomicUsize| AtomicUsize::new(a.load(Ordering::Relaxed));
        CoupledKrylov {
            full: self.full.clone(),
            mech: self.mech.clone(),
            mech_ic: self.mech_ic.clone(),
            heat: self.heat.clone(),
            free: self.free.clone(),
            sign: self.sign,
            scale: self.scale.clone(),
            direct: self.direct,
            fallback: Fallback::default(),
            mech_fallback: Fallback::default(),
            blocks_current: self.blocks_current,
            gmres: self.gmres,
            incomplete_mechanics: self.incomplete_mechanics,
            ic_gmres: self.ic_gmres,
            counts: KrylovCounts {
                solves: load(&self.counts.solves),
                iterations: load(&self.counts.iterations),
                lu_factorisations: load(&self.counts.lu_factorisations),
                mech_factorisations: load(&self.counts.mech_factorisations),
            },
        }
    }
}

impl<const B: usize, const D: usize> std::fmt::Debug for CoupledKrylov<B, D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CoupledKrylov")
            .field("dim", &self.full.matrix().dim())
            .field("direct", &self.direct)
            .field("counts", &self.counts)
            .finish()
    }
}

impl<const B: usize, const D: usize> CoupledKrylov<B, D> {
    pub fn new() -> Self {
        Self::default()
    }

    /// The block pattern (see `SparseLu::set_pattern`).
    pub fn set_pattern(&mut self, n_blocks: usize, pairs: impl IntoIterator<Item = (usize, usize)>) {
        let pairs: Vec<(usize, usize)> = pairs.into_iter().collect();
        self.full.set_pattern(n_blocks, pairs.iter().copied());
        self.mech.set_pattern(n_blocks, pairs.iter().copied());
        self.heat.set_pattern(n_blocks, pairs.iter().copied());
        self.blocks_current = true;
    }

    /// The unknowns of the next solve (`free[row]`); fixed rows are
    /// identity in the assembled Jacobian and in both blocks.
    pub fn set_free(&mut self, free: &[bool]) {
        self.free.clear();
        self.free.extend_from_slice(free);
    }

    pub fn nnz(&self) -> usize {
        self.full.nnz()
    }

    /// Frees the numeric factors (the blocks', the LU's, the fallbacks'),
    /// keeping the patterns and symbolic factorisations: the next
    /// `factorize` makes them again (`SparseCholesky::release_factor`).
    pub fn release_factors(&mut self) {
        self.full.release_factor();
        self.mech.release_factor();
        self.heat.release_factor();
        self.fallback.clear();
        self.mech_fallback.clear();
    }

    /// The two diagonal blocks from the assembled Jacobian; false if either
    /// cannot be factorised.
    fn factorize_blocks(&mut self) -> bool {
        let nb = self.full.matrix().dim() / B;
        if !self.blocks_current {
            // the pattern grew by entries outside it, or a new dimension: the blocks follow
            let mut pairs = Vec::new();
            self.full.matrix().for_each_block(|bi, bj, _| {
                if bi < bj {
                    pairs.push((bi, bj));
                }
            });
            self.mech.set_pattern(nb, pairs.iter().copied());
            self.heat.set_pattern(nb, pairs.iter().copied());
            self.blocks_current = true;
        }
        self.mech.reset(nb * D);
        self.heat.reset(nb);
        let (free, full) = (&self.free, self.full.matrix());
        let is_free = |r: usize| free.get(r).copied().unwrap_or(true);
        let mut diag = 0.0;
        for i in 0..nb {
            for c in 0..D {
                if is_free(i * B + c) {
                    diag += full.diagonal(i * B + c);
                }
            }
        }
        self.sign = if diag < 0.0 { -1.0 } else { 1.0 };
        let sign = self.sign;
        let (mech, heat) = (&mut self.mech, &mut self.heat);
        full.for_each_block(|bi, bj, v| {
            for (ri, row) in v.iter().take(D).enumerate() {
                for (cj, &x) in row.iter().take(D).enumerate() {
                    if is_free(bi * B + ri) && is_free(bj * B + cj) && x != 0.0 {
                        mech.add(bi * D + ri, bj * D + cj, sign * x);
                    }
                }
            }
            if is_free(bi * B + D) && is_free(bj * B + D) && v[D][D] != 0.0 {
                heat.add(bi, bj, v[D][D]);
            }
        });
        for i in 0..nb {
            for c in 0..D {
                if !is_free(i * B + c) {
                    mech.add(i * D + c, i * D + c, 1.0);
                }
            }
            if !is_free(i * B + D) {
                heat.add(i, i, 1.0);
            }
        }
        self.scale = (0..nb * B)
            .map(|r| {
                let d = full.diagonal(r).abs();
                if d > 0.0 && d.is_finite() {
                    1.0 / d
                } else {
                    1.0
                }
            })
            .collect();
        let mech_ok = if self.incomplete_mechanics {
            self.mech_ic.factor(self.mech.assembled())
        } else {
            self.mech.factorize().is_ok()
        };
        mech_ok && self.heat.factorize().is_ok()
    }

    /// out = P^-1 v: the mechanics from its block, then the heat from its
    /// block with the mechanics' coupling moved to the right-hand side.
    /// `mech`: the mechanical block's Cholesky to use, or None for the
    /// configured one (IC(0) when `incomplete_mechanics`).
    fn precondition(&self, v: &[f64], out: &mut [f64], mech: Option<&SparseCholesky<D>>) {
        let nb = v.len() / B;
        let mut u: Vec<f64> = (0..nb * D).map(|k| v[(k / D) * B + k % D]).collect();
        match mech {
            Some(m) => m.solve(&mut u),
            None if self.incomplete_mechanics => {
                let rhs = u.clone();
                self.mech_ic.apply(&rhs, &mut u);
            }
            None => self.mech.solve(&mut u),
        }
        for (k, uk) in u.iter().enumerate() {
            out[(k / D) * B + k % D] = self.sign * uk;
        }
        for i in 0..nb {
            out[i * B + D] = 0.0;
        }
        let mut coupling = vec![0.0; v.len()];
        self.full.matrix().mul_vec(out, &mut coupling);
        let mut t: Vec<f64> = (0..nb).map(|i| v[i * B + D] - coupling[i * B + D]).collect();
        self.heat.solve(&mut t);
        for (i, ti) in t.iter().enumerate() {
            out[i * B + D] = *ti;
        }
    }
}

impl<const B: usize, const D: usize> LinearSystem for CoupledKrylov<B, D> {
    fn reset(&mut self, n: usize) {
        if n != self.full.matrix().dim() {
            self.blocks_current = false;
        }
        self.full.reset(n);
        self.direct = false;
        self.fallback.clear();
        self.mech_fallback.clear();
    }

    #[inline]
    fn add(&mut self, row: usize, col: usize, value: f64) {
        self.full.add(row, col, value);
    }

    fn add_block(&mut self, bi: usize, bj: usize, b: usize, values: &[f64]) {
        self.full.add_block(bi, bj, b, values);
    }

    fn diagonal(&self, row: usize) -> f64 {
        self.full.diagonal(row)
    }

    fn factorize(&mut self) -> Result<(), usize> {
        if self.full.merge() {
            self.blocks_current = false;
        }
        self.fallback.clear();
        self.mech_fallback.clear();
        self.direct = !self.factorize_blocks();
        if self.direct {
            self.counts.lu_factorisations.fetch_add(1, Ordering::Relaxed);
            return self.full.factorize();
        }
        Ok(())
    }

    fn solve(&self, b: &mut [f64]) {
        if self.direct {
            self.full.solve(b);
            return;
        }
        let s = &self.scale;
        let a = |v: &[f64], out: &mut [f64]| {
            self.full.matrix().mul_vec(v, out);
            for (o, si) in out.iter_mut().zip(s) {
                *o *= si;
            }
        };
        let rhs: Vec<f64> = b.iter().zip(s).map(|(bi, si)| bi * si).collect();
        let mut x = vec![0.0; b.len()];
        let run = |mech: Option<&SparseCholesky<D>>, opts: &GmresOptions, x: &mut [f64]| {
            let m = |v: &[f64], out: &mut [f64]| {
                let w: Vec<f64> = v.iter().zip(s).map(|(vi, si)| vi / si).collect();
                self.precondition(&w, out, mech);
            };
            let out = gmres(&a, &m, &rhs, x, opts);
            self.counts.solves.fetch_add(1, Ordering::Relaxed);
            self.counts.iterations.fetch_add(out.iterations, Ordering::Relaxed);
            out
        };
        let opts = if self.incomplete_mechanics { &self.ic_gmres } else { &self.gmres };
        let mut out = run(None, opts, &mut x);
        if !out.converged && self.incomplete_mechanics {
            // IC(0) was not enough: the mechanical block's Cholesky next (a
            // factor of the D-block Hessian, far smaller than the coupled LU's)
            log::debug!("coupled step: GMRES with IC(0) {out:?}; with the mechanical Cholesky");
            self.mech_fallback.with(&self.mech, &self.counts.mech_factorisations, |chol| {
                if let Some(m) = chol {
                    out = run(Some(m), &self.gmres, &mut x);
                }
            });
        }
        if out.converged {
            b.copy_from_slice(&x);
            return;
        }
        log::debug!("coupled step: GMRES {out:?}; the coupled LU instead");
        self.fallback.with(&self.full, &self.counts.lu_factorisations, |lu| match lu {
            Some(lu) => lu.solve(b),
            None => b.iter_mut().for_each(|v| *v = f64::NAN),
        });
    }
}

/// A factorisation made inside `solve` (which borrows the system shared)
/// the first time a step needs it, kept for the other steps on the same
/// matrix: `Some(None)` records that it failed, so it is not tried again.
struct Fallback<T>(Mutex<Option<Option<T>>>);

impl<T> Default for Fallback<T> {
    fn default() -> Self {
        Fallback(Mutex::new(None))
    }
}

impl<T: LinearSystem + Clone> Fallback<T> {
    /// Forgets it (a new matrix).
    fn clear(&mut self) {
        *self.0.get_mut().unwrap_or_else(|p| p.into_inner()) = None;
    }

    /// `f` of the factorisation of a copy of `of`, made (and counted) on
    /// first use; None if it failed.
    fn with<R>(&self, of: &T, count: &AtomicUsize, f: impl FnOnce(Option<&T>) -> R) -> R {
        let mut slot = self.0.lock().unwrap_or_else(|p| p.into_inner());
        let made = slot.get_or_insert_with(|| {
            count.fetch_add(1, Ordering::Relaxed);
            let mut m = of.clone();
            m.factorize().is_ok().then_some(m)
        });
        f(made.as_ref())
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

    /// A chain of 2D particles with a negated SPD mechanical block, a
    /// conduction-like heat block, weak coupling both ways and one fixed
    /// particle: the step equals a dense LU's; with a mechanical block that
    /// is not definite it falls back to the LU, with the same answer.
    #[test]
    fn the_coupled_step_matches_a_dense_solve_and_falls_back_when_indefinite() {
        const D: usize = 2;
        const B: usize = 3;
        let nb = 12;
        let pairs: Vec<(usize, usize)> = (0..nb - 1).map(|i| (i, i + 1)).chain([(0, 5), (3, 9)]).collect();
        // starved: GMRES with IC(0) allowed one iteration, so that the step
        // must come from the next tier (the mechanical block's Cholesky)
        let cases = [
            (false, false, false),
            (true, false, false),
            (false, true, false),
            (true, true, false),
            (false, true, true),
        ];
        for (indefinite, incomplete, starved) in cases {
            let mut seed = 7u64;
            let mut k = CoupledKrylov::<B, D>::new();
            k.incomplete_mechanics = incomplete;
            if starved {
                k.ic_gmres.max_iterations = 1;
            }
            k.set_pattern(nb, pairs.iter().copied());
            let mut dense = DenseSystem::default();
            let n = nb * B;
            k.reset(n);
            dense.reset(n);
            let fixed = 4; // particle 4: all its unknowns fixed
            let free: Vec<bool> = (0..n).map(|r| r / B != fixed).collect();
            k.set_free(&free);
            let add = |r: usize, c: usize, v: f64, k: &mut CoupledKrylov<B, D>, d: &mut DenseSystem| {
                if free[r] && free[c] {
                    k.add(r, c, v);
                    d.add(r, c, v);
                }
            };
            for &(m, p) in &pairs {
                // spring-like mechanics (J = -K), conductance, coupling
                let kk = 1e6 * (1.0 + 0.3 * rnd(&mut seed));
                let g = 2.0 * (1.0 + 0.3 * rnd(&mut seed));
                for c in 0..D {
                    let s = if c == 0 { kk } else { 0.4 * kk };
                    for (a, bb, v) in [(m, m, -s), (p, p, -s), (m, p, s), (p, m, s)] {
                        add(a * B + c, bb * B + c, v, &mut k, &mut dense);
                    }
                    // thermal expansion in the forces; overlaps in the heat flows
                    add(m * B + c, p * B + D, 50.0 * rnd(&mut seed), &mut k, &mut dense);
                    add(p * B + D, m * B + c, 1e3 * rnd(&mut seed), &mut k, &mut dense);
                }
                for (a, bb, v) in [(m, m, -g), (p, p, -g), (m, p, g * 1.05), (p, m, g * 0.95)] {
                    add(a * B + D, bb * B + D, v, &mut k, &mut dense);
                }
            }
            for i in 0..nb {
                for c in 0..B {
                    let r = i * B + c;
                    if !free[r] {
                        k.add(r, r, 1.0);
                        dense.add(r, r, 1.0);
                    } else if c < D {
                        // a wall's spring on every particle (no rigid mode)
                        let w = if indefinite && i == 7 { 3e6 } else { -2e5 };
                        k.add(r, r, w);
                        dense.add(r, r, w);
                    } else {
                        k.add(r, r, -0.5);
                        dense.add(r, r, -0.5);
                    }
                }
            }
            k.factorize().unwrap();
            dense.factorize().unwrap();
            let rhs: Vec<f64> = (0..n)
                .map(|r| {
                    if free[r] {
                        rnd(&mut seed) * if r % B == D { 1.0 } else { 1e3 }
                    } else {
                        0.0
                    }
                })
                .collect();
            let (mut x, mut y) = (rhs.clone(), rhs.clone());
            k.solve(&mut x);
            dense.solve(&mut y);
            for (r, (p, q)) in x.iter().zip(&y).enumerate() {
                // GMRES to 1e-12 of the scaled residual on a system of
                // condition ~1e3: the steps agree to ~1e-9 of their size
                let size = y.iter().skip(r % B).step_by(B).fold(0.0f64, |m, v| m.max(v.abs()));
                assert!(
                    (p - q).abs() <= 1e-8 * size,
                    "row {r} (indefinite {indefinite}, IC {incomplete}): {p} vs {q}"
                );
            }
            let lu = k.counts.lu_factorisations.load(Ordering::Relaxed);
            let mech = k.counts.mech_factorisations.load(Ordering::Relaxed);
            if starved {
                assert_eq!(
                    (mech, lu),
                    (1, 0),
                    "the mechanical Cholesky's GMRES, not the LU, after IC(0) stalled"
                );
            } else if incomplete {
                // a shifted IC(0) exists for the indefinite block too, and GMRES
                // needs no definiteness: the LU is only for a GMRES that stalls
                if !indefinite {
                    assert_eq!((mech, lu), (0, 0), "factorised with IC(0) mechanics");
                }
            } else if indefinite {
                assert_eq!(lu, 1, "an indefinite mechanical block falls back to the LU");
            } else {
                assert_eq!(lu, 0, "factorised the coupled system");
                assert!(k.counts.iterations.load(Ordering::Relaxed) >= 1);
            }
        }
    }
}
