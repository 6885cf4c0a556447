//! The trust region's inexact step (src/linear/conjugate_gradient.rs, used
//! by src/bed/trust_region.rs on large 3D beds): the block-Jacobi CG kernel
//! against a dense solve, its refusals, and whole relaxations of 3D beds
//! with CG forced on (block-Jacobi and incomplete-Cholesky preconditioned)
//! against the direct Cholesky.

use hotpress::bed::trust_region::CgPreconditioner;
use hotpress::bed::{boundary::BoundaryCondition, wall_names, Bed, BedSetup};
use hotpress::linear::block_pattern::BlockMatrix;
use hotpress::linear::{BlockCg, CgOptions, CgOutcome};
use hotpress::packing::ballistic_deposition::{deposit, DepositionSpec};
use hotpress::packing::lattice::{lattice, LatticeKind};
use hotpress::packing::rng::Pcg32;
use hotpress::packing::{Packing, SizeDistribution};
use hotpress::system::Laws;
use hotpress::Material;
use nalgebra::{DMatrix, DVector};

/// A symmetric 3-block matrix on a random graph: each edge adds the
/// stiffness of a spring k n n^T (a contact's normal block) to the four
/// blocks, plus `shift` on the diagonal. Returns it with its dense copy.
fn spring_matrix(nb: usize, edges: usize, shift: f64, seed: u64) -> (BlockMatrix<3>, DMatrix<f64>) {
    let (m, d, _) = springs(nb, edges, shift, seed);
    (m, d)
}

/// `spring_matrix` and its pairs.
fn springs(nb: usize, edges: usize, shift: f64, seed: u64) -> (BlockMatrix<3>, DMatrix<f64>, Vec<(usize, usize)>) {
    let mut rng = Pcg32::new(seed);
    let mut pairs = Vec::new();
    while pairs.len() < edges {
        let (a, b) = ((rng.uniform() * nb as f64) as usize, (rng.uniform() * nb as f64) as usize);
        if a != b && !pairs.contains(&(a.min(b), a.max(b))) {
            pairs.push((a.min(b), a.max(b)));
        }
    }
    let mut m = BlockMatrix::<3>::default();
    m.set_pattern(nb, pairs.iter().copied());
    let mut d = DMatrix::zeros(3 * nb, 3 * nb);
    for &(a, b) in &pairs {
        let n = DVector::from_fn(3, |_, _| rng.uniform() - 0.5).normalize();
        let k = 1.0 + 99.0 * rng.uniform();
        let blk = &n * n.transpose() * k;
        let vals: Vec<f64> = (0..9).map(|i| blk[(i / 3, i % 3)]).collect();
        let neg: Vec<f64> = vals.iter().map(|v| -v).collect();
        for (i, j, v) in [(a, a, &vals), (b, b, &vals), (a, b, &neg), (b, a, &neg)] {
            m.add_block(i, j, 3, v);
            for r in 0..3 {
                for c in 0..3 {
                    d[(3 * i + r, 3 * j + c)] += v[r * 3 + c];
                }
            }
        }
    }
    for r in 0..3 * nb {
        m.add(r, r, shift);
        d[(r, r)] += shift;
    }
    (m, d, pairs)
}

#[test]
fn conjugate_gradients_match_a_dense_solve() {
    // springs on 120 nodes and 300 edges, damping 1e-3 of the mean stiffness:
    // condition ~1e5, well within CG's reach at 500 iterations
    let (m, d) = spring_matrix(120, 300, 0.05, 3);
    let mut rng = Pcg32::new(4);
    let b: Vec<f64> = (0..m.dim()).map(|_| rng.uniform() - 0.5).collect();
    let exact = d.clone().cholesky().expect("SPD").solve(&DVector::from_column_slice(&b));
    let mut x = vec![0.0; m.dim()];
    let opts = CgOptions {
        rel_tolerance: 1e-12,
        max_iterations: 2000,
    };
    let out = BlockCg::<3>::new().solve(&m, &b, &mut x, &opts);
    assert!(matches!(out, CgOutcome::Converged { .. }), "{out:?}");
    // |x - x*| <= cond * 1e-12 |x*|, cond(M^-1 A) well below 1e3 here
    let err = (DVector::from_column_slice(&x) - &exact).norm() / exact.norm();
    assert!(err < 1e-8, "relative error {err:e} after {out:?}");
    // CG stops on its recursive residual (1e-12 |b|); the true one drifts
    // from it by round-off, ~eps cond(A) |b| ~ 2e-11 |b| at cond ~1e5
    let mut ax = vec![0.0; m.dim()];
    m.mul_vec_symmetric(&x, &mut ax);
    let r: f64 = ax.iter().zip(&b).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
    let bn: f64 = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!(r <= 3e-11 * bn, "residual {r:e} of {bn:e}");
}

#[test]
fn conjugate_gradients_refuse_an_indefinite_matrix_and_stop_at_their_cap() {
    // a spring network has rigid-body zero modes; shifted by -0.5 it is
    // indefinite, which CG must report (at a diagonal block or at a
    // direction of negative curvature) instead of returning a step
    let (m, d) = spring_matrix(60, 200, 0.0, 7);
    let lo = d.symmetric_eigen().eigenvalues.min();
    assert!(lo.abs() < 1e-9, "zero modes expected, smallest eigenvalue {lo:e}");
    let mut m_neg = m.clone();
    for r in 0..m_neg.dim() {
        m_neg.add(r, r, -0.5);
    }
    let mut rng = Pcg32::new(1);
    let b: Vec<f64> = (0..m.dim()).map(|_| rng.uniform() - 0.5).collect();
    let mut x = vec![0.0; m.dim()];
    let tight = CgOptions {
        rel_tolerance: 1e-14,
        max_iterations: 1000,
    };
    let out = BlockCg::<3>::new().solve(&m_neg, &b, &mut x, &tight);
    assert!(matches!(out, CgOutcome::NotPositiveDefinite { .. }), "{out:?}");
    // a cap of 3 iterations cannot reach 1e-14 on a 180-unknown system
    let (m_pos, _) = spring_matrix(60, 200, 0.05, 7);
    let capped = CgOptions {
        rel_tolerance: 1e-14,
        max_iterations: 3,
    };
    let out = BlockCg::<3>::new().solve(&m_pos, &b, &mut x, &capped);
    assert_eq!(out, CgOutcome::NotConverged { iterations: 3 });
}

fn bed3(packing: Packing<3>) -> Bed<3> {
    Bed::new(BedSetup {
        packing,
        materials: vec![Material::ss304()],
        wall_names: wall_names(3),
        wall_thermal: BoundaryCondition::TopHot.thermal(3, 1e7),
        laws: Laws::default(),
    })
    .unwrap()
}

/// The Hertz energy of a bed's state and the extreme eigenvalues of its
/// Hessian (dense: for small beds).
fn energy_and_spectrum(b: &Bed<3>) -> (f64, f64, f64) {
    use hotpress::bed::energy::{energy, gradient_hessian};
    let n = 3 * b.n_particles();
    let still = vec![hotpress::system::Vector::<3>::zeros(); b.n_particles()];
    let e = energy(&b.system, &b.state.geometry, &b.state.temperatures_k, &b.loads, &still);
    let mut g = vec![0.0; n];
    let mut h = hotpress::linear::DenseSystem::default();
    gradient_hessian::<3, _>(
        &b.system,
        &b.state.geometry,
        &b.state.temperatures_k,
        &b.loads,
        &mut g,
        Some(&mut h),
    );
    let sym = (&h.matrix + h.matrix.transpose()) * 0.5;
    let ev = sym.symmetric_eigen().eigenvalues;
    (e, ev.min(), ev.max())
}

#[test]
fn fcc_lattice_relaxes_with_cg_steps_to_the_direct_state_or_below_it() {
    // a compressed fcc lattice, relaxed by the direct trust region and with
    // CG steps forced on. The symmetric start keeps the direct (and the
    // block-Jacobi) steps on the lattice's symmetric states, and the one
    // they end in is a saddle: its Hessian has a negative eigenvalue
    // (-6e-4 of the largest). IC(0) is not symmetric under the lattice's
    // symmetries (it follows the particle order), so its steps leave that
    // manifold and end in a minimum of lower energy.
    let p = lattice::<3>(LatticeKind::Fcc, [3, 3, 3], 4e-3).unwrap();
    let size: Vec<f64> = p.box_size.iter().copied().collect();
    let to = BoundaryCondition::TopHot.loads(&size, 0.01, 293.0, 293.0);
    let relax = |iterative: bool, preconditioner: CgPreconditioner| {
        let mut b = bed3(p.clone());
        b.remove_rattlers = false;
        if iterative {
            b.trust_region.iterative_from_unknowns = [0, 0];
        }
        b.trust_region.preconditioner = preconditioner;
        let t = b.advance(&to, 1, 0).unwrap()[0].trust_region.expect("trust region");
        assert!(t.converged && t.jammed, "{preconditioner:?}: {t:?}");
        assert_eq!(t.iterative_steps > 0, iterative, "{t:?}");
        if iterative {
            // the lattice is small enough for CG to converge at every damping
            assert_eq!(t.factorizations, 0, "{preconditioner:?}: {t:?}");
        }
        b
    };
    let direct = relax(false, CgPreconditioner::BlockJacobi);
    let jacobi = relax(true, CgPreconditioner::BlockJacobi);
    let ic = relax(true, CgPreconditioner::IncompleteCholesky);
    // block Jacobi's steps keep the symmetry: the direct state, both at a
    // force residual of 1e-10 of the largest contact force and then
    // polished by the same Newton, so equal to ~1e-10 R
    let r = 4e-3;
    let dx = direct
        .positions()
        .iter()
        .zip(jacobi.positions())
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    assert!(dx < 1e-8 * r, "block Jacobi: largest position difference {dx:e} m");
    let (e_direct, lo_direct, hi_direct) = energy_and_spectrum(&direct);
    let (e_ic, lo_ic, hi_ic) = energy_and_spectrum(&ic);
    assert!(
        lo_direct < -1e-5 * hi_direct,
        "the symmetric state is a saddle: {lo_direct:e} of {hi_direct:e}"
    );
    // a minimum: the Hessian positive semi-definite to round-off of its largest eigenvalue
    assert!(
        lo_ic >= -1e-9 * hi_ic,
        "IC's state is a minimum: smallest eigenvalue {lo_ic:e} of {hi_ic:e}"
    );
    assert!(e_ic < e_direct, "IC's minimum {e_ic:e} J lies below the saddle's {e_direct:e} J");
}

#[test]
fn floppy_3d_deposit_converges_with_cg_steps() {
    // a polydisperse 3D deposit squeezed 8% in one increment rearranges far
    // (the floppy phase CG is for); it must end converged like the direct
    let p = deposit::<3>(&DepositionSpec {
        count: 400,
        width_m: vec![0.05, 0.05],
        sizes: SizeDistribution::Uniform {
            min_radius_m: 3e-3,
            max_radius_m: 5e-3,
        },
        material_fractions: vec![],
        seed: 11,
    })
    .unwrap();
    let size: Vec<f64> = p.box_size.iter().copied().collect();
    let to = BoundaryCondition::TopHot.loads(&size, 0.08, 293.0, 293.0);
    let mut b = bed3(p);
    b.trust_region.iterative_from_unknowns = [0, 0];
    // the trust region alone: by default the overlap projection relaxes
    // an unjammed bed before it (projection.rs)
    b.projection = None;
    let reps = b.advance(&to, 2, 0).unwrap();
    let mut steps = 0;
    for rep in &reps {
        let t = rep.trust_region.expect("trust region");
        assert!(t.converged, "{t:?}");
        steps += t.iterative_steps;
    }
    assert!(steps > 0, "CG was not used: {reps:?}");
}

#[test]
fn an_earlier_factor_preconditions_the_next_damping_in_a_few_iterations() {
    // the trust region's lagged step: the Cholesky of H + 3 lambda I, the
    // damping one accepted step before, preconditions H + lambda I to a
    // condition number of at most 3, so CG converges by a factor of at least
    // (sqrt 3 - 1) / (sqrt 3 + 1) = 0.27 per iteration: 1e-10 in <= 18
    use hotpress::linear::{LinearSystem, SparseCholesky};
    let (nb, shift) = (80, 0.05);
    let (m, d, pairs) = springs(nb, 240, shift, 5);
    let mut rng = Pcg32::new(6);
    let b: Vec<f64> = (0..m.dim()).map(|_| rng.uniform() - 0.5).collect();
    let mut lu = SparseCholesky::<3>::new();
    lu.set_pattern(nb, pairs.iter().copied());
    let mut cg = BlockCg::<3>::new();
    let opts = CgOptions {
        rel_tolerance: 1e-10,
        max_iterations: 18,
    };
    let mut x = vec![0.0; m.dim()];
    // no factor yet: nothing to precondition with
    fill(&mut lu, &d, 2.0 * shift);
    assert!(lu.solve_lagged(&mut cg, &b, &mut x, &opts).is_none());
    lu.factorize().expect("SPD");
    // the same pattern, the damping a third of what was factorised
    lu.reset(m.dim());
    fill(&mut lu, &d, 0.0);
    let out = lu.solve_lagged(&mut cg, &b, &mut x, &opts).expect("a factor of this pattern");
    assert!(matches!(out, CgOutcome::Converged { .. }), "{out:?}");
    let exact = d.clone().cholesky().expect("SPD").solve(&DVector::from_column_slice(&b));
    let err = (DVector::from_column_slice(&x) - &exact).norm() / exact.norm();
    // 1e-10 of the residual times a condition number of ~1e3
    assert!(err < 1e-7, "relative error {err:e} after {out:?}");
    // a new pattern forgets the factor
    lu.set_pattern(nb, pairs.iter().copied().skip(1));
    assert!(lu.solve_lagged(&mut cg, &b, &mut x, &opts).is_none());
}

/// Adds the dense matrix `d` to `lu`'s values, plus `shift` on the diagonal.
fn fill(lu: &mut hotpress::linear::SparseCholesky<3>, d: &DMatrix<f64>, shift: f64) {
    use hotpress::linear::LinearSystem;
    for r in 0..d.nrows() {
        for c in 0..d.ncols() {
            if d[(r, c)] != 0.0 {
                lu.add(r, c, d[(r, c)]);
            }
        }
        lu.add(r, r, shift);
    }
}

#[test]
fn lagged_factor_steps_reach_the_same_jammed_state_with_fewer_factorisations() {
    // a polydisperse 3D deposit pressed past jamming, then one more loaded
    // increment (FIRE first, then the trust region with CG first forced
    // on), run from the same state with and without the lagged step: the
    // same minimum, the lagged run factorising less
    let p = deposit::<3>(&DepositionSpec {
        count: 300,
        width_m: vec![0.04, 0.04],
        sizes: SizeDistribution::Uniform {
            min_radius_m: 3e-3,
            max_radius_m: 5e-3,
        },
        material_fractions: vec![],
        seed: 3,
    })
    .unwrap();
    let size: Vec<f64> = p.box_size.iter().copied().collect();
    let mut jammed = bed3(p);
    jammed.trust_region.iterative_from_unknowns = [0, 0];
    jammed
        .advance(&BoundaryCondition::TopHot.loads(&size, 0.25, 293.0, 293.0), 1, 0)
        .unwrap();
    assert!(jammed.jammed);
    // block Jacobi capped at 10 iterations, so that it falls back to the
    // Cholesky as it does on large beds at low damping (this bed's CG
    // converges within its default 100)
    jammed.trust_region.cg.max_iterations = 10;
    let to = BoundaryCondition::TopHot.loads(&size, 0.255, 293.0, 293.0);
    let run = |lagged: bool| {
        let mut b = jammed.clone();
        b.trust_region.lagged = lagged.then_some(CgOptions {
            rel_tolerance: 1e-3,
            max_iterations: 50,
        });
        let reps = b.advance(&to, 1, 0).unwrap();
        let t = reps
            .iter()
            .filter_map(|r| r.trust_region.as_ref())
            .fold(Default::default(), |a: hotpress::bed::trust_region::TrustRegionReport, r| a.then(r));
        (b, t)
    };
    let (plain, tp) = run(false);
    let (lagged, tl) = run(true);
    assert!(plain.jammed && lagged.jammed);
    assert_eq!(tp.lagged_steps, 0);
    assert!(tl.lagged_steps > 0, "{tl:?}");
    assert!(tl.factorizations < tp.factorizations, "{tl:?}\n{tp:?}");
    // the load-bearing particles: a rattler carries no load, so nothing
    // fixes where in its cage it ends (on this deposit one of the two
    // rattlers ended 7e-8 R apart, the load-bearing ones within 3e-11 R)
    assert_eq!(plain.rattler, lagged.rattler);
    let dx = plain
        .positions()
        .iter()
        .zip(lagged.positions())
        .zip(&plain.rattler)
        .filter(|(_, &r)| !r)
        .map(|((a, b), _)| (a - b).norm())
        .fold(0.0, f64::max);
    assert!(dx < 1e-8 * 3e-3, "largest position difference {dx:e} m");
}

#[test]
fn truncated_cg_steps_relax_a_bed_without_a_factorisation() {
    // CG capped at 5 iterations cannot reach 1e-2 on a compressed fcc
    // lattice's damped Hessian near the rigid end: with truncated steps the
    // trust region takes those iterates (each lowers the quadratic model)
    // and must still converge, jammed, with no Cholesky at all
    let p = lattice::<3>(LatticeKind::Fcc, [3, 3, 3], 4e-3).unwrap();
    let size: Vec<f64> = p.box_size.iter().copied().collect();
    let to = BoundaryCondition::TopHot.loads(&size, 0.01, 293.0, 293.0);
    let mut b = bed3(p);
    b.remove_rattlers = false;
    b.trust_region.iterative_from_unknowns = [0, 0];
    b.trust_region.truncated_cg = true;
    b.trust_region.cg.max_iterations = 5;
    let t = b.advance(&to, 1, 0).unwrap()[0].trust_region.expect("trust region");
    assert!(t.converged && t.jammed, "{t:?}");
    assert!(t.truncated_steps > 0, "no step was truncated: {t:?}");
    assert_eq!((t.factorizations, t.cg_fallbacks), (0, 0), "{t:?}");
    assert!(t.force_residual <= 1e-10, "{t:?}");
}
