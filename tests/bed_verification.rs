//! Verification of the bed solver: analytic Jacobian against finite
//! differences in 2D and 3D, global force and heat balance on a jammed random
//! bed, rattlers, invariance under relabelling, reproducibility with a seed.

use hotpress::assembly::{self, ContactKind};
use hotpress::bed::{boundary::BoundaryCondition, wall_names, Bed, BedSetup};
use hotpress::geometry::Increment;
use hotpress::linear::DenseSystem;
use hotpress::packing::ballistic_deposition::{deposit, DepositionSpec};
use hotpress::packing::lattice::{lattice, LatticeKind};
use hotpress::packing::rng::Pcg32;
use hotpress::packing::{Packing, SizeDistribution};
use hotpress::system::{Laws, Vector, WallLoad, WallThermal};
use hotpress::Material;

fn setup<const D: usize>(packing: Packing<D>, thermal: Vec<WallThermal>) -> BedSetup<D> {
    BedSetup {
        packing,
        materials: vec![Material::ss304(), Material::teflon()],
        wall_names: wall_names(D),
        wall_thermal: thermal,
        laws: Laws::default(),
    }
}

fn fd_check<const D: usize>(mut packing: Packing<D>) {
    let mut rng = Pcg32::new(11);
    for m in packing.materials.iter_mut() {
        *m = rng.below(2);
    }
    let n = packing.len();
    let h = WallThermal::Temperature { h_w: 3e4 };
    let mut bed = Bed::new(setup(packing, vec![h; 2 * D])).unwrap();
    let r = bed.system.particles[0].radius_ref;
    // compress every axis by ~0.2% and shake: many contacts closed, some open
    let mut loads: Vec<WallLoad> = (0..2 * D)
        .map(|w| WallLoad {
            displacement_m: 2e-3 * r * (1 + w) as f64,
            temperature_k: 293.0 + 40.0 * w as f64,
        })
        .collect();
    loads[0].displacement_m = 0.0;
    let du: Vec<Vector<D>> = (0..n)
        .map(|_| Vector::<D>::from_fn(|_, _| 2e-3 * r * (rng.uniform() - 0.5)))
        .collect();
    let temps: Vec<f64> = (0..n).map(|_| 293.0 + 200.0 * rng.uniform()).collect();
    // the base keeps temperature differences too: move the temperatures by increments
    let dtheta: Vec<f64> = temps.iter().zip(&bed.state.temperatures_k).map(|(t, t0)| t - t0).collect();
    bed.state.commit(&bed.system, &du, &dtheta, &loads);
    let temps = bed.state.temperatures_k.clone();
    let sys = &bed.system;
    let geom = &bed.state.geometry;
    let b = D + 1;
    let nu = n * b;
    let free = vec![true; nu];
    let zero = vec![Vector::<D>::zeros(); n];
    let mut res = vec![0.0; nu];
    let mut jac = DenseSystem::default();
    let zt = vec![0.0; n];
    assembly::assemble(
        sys,
        geom,
        Some(Increment { du: &zero, dtheta: &zt }),
        &temps,
        &loads,
        &free,
        &mut res,
        Some(&mut jac),
    );
    let closed = assembly::contacts(sys, geom, &temps, &loads)
        .iter()
        .filter(|c| c.force_n > 0.0)
        .count();
    assert!(closed > n, "too few closed contacts ({closed}) for a meaningful check");
    let (hu, ht) = (1e-9 * r, 1e-4);
    let (mut rp, mut rm) = (vec![0.0; nu], vec![0.0; nu]);
    let mut worst = 0.0f64;
    for col in 0..nu {
        let (i, c) = (col / b, col % b);
        let (mut dp, mut dm) = (zero.clone(), zero.clone());
        let (mut tp, mut tm) = (zt.clone(), zt.clone());
        let step = if c < D {
            dp[i][c] += hu;
            dm[i][c] -= hu;
            hu
        } else {
            tp[i] += ht;
            tm[i] -= ht;
            ht
        };
        assembly::assemble::<D, DenseSystem>(
            sys,
            geom,
            Some(Increment { du: &dp, dtheta: &tp }),
            &temps,
            &loads,
            &free,
            &mut rp,
            None,
        );
        assembly::assemble::<D, DenseSystem>(
            sys,
            geom,
            Some(Increment { du: &dm, dtheta: &tm }),
            &temps,
            &loads,
            &free,
            &mut rm,
            None,
        );
        for row in 0..nu {
            let fd = (rp[row] - rm[row]) / (2.0 * step);
            let an = jac.matrix[(row, col)];
            // scale: the largest analytic entry of this row's type and column's type
            let scale = (0..nu)
                .filter(|&k| (k % b < D) == (col % b < D))
                .map(|k| jac.matrix[(row, k)].abs())
                .fold(0.0, f64::max)
                .max(1e-300);
            worst = worst.max((fd - an).abs() / scale);
        }
    }
    // central differences: truncation (h/g)^2 ~ 1e-8 for the smallest overlaps kept
    // here, round-off ~ 1e-16 F / h ~ 1e-9 of the stiffness; contacts that close
    // within +-h would break it, and are absent at this shake (1e-3 R vs h = 1e-9 R)
    assert!(worst < 1e-5, "worst relative Jacobian error {worst:e} in {D}D");
}

#[test]
fn jacobian_matches_finite_differences_in_2d_and_3d() {
    fd_check::<2>(lattice::<2>(LatticeKind::Hexagonal, [5, 5], 4e-3).unwrap());
    fd_check::<3>(lattice::<3>(LatticeKind::Fcc, [1, 1, 2], 4e-3).unwrap());
}

fn poly_bed(seed: u64) -> (Bed<2>, [f64; 2]) {
    let p = deposit::<2>(&DepositionSpec {
        count: 200,
        width_m: vec![0.08],
        sizes: SizeDistribution::Uniform {
            min_radius_m: 3e-3,
            max_radius_m: 5e-3,
        },
        material_fractions: vec![],
        seed,
    })
    .unwrap();
    let size = [p.box_size[0], p.box_size[1]];
    let bc = BoundaryCondition::TopHot;
    let s = BedSetup {
        packing: p,
        materials: vec![Material::ss304()],
        wall_names: wall_names(2),
        wall_thermal: bc.thermal(2, 1e7),
        laws: Laws::default(),
    };
    (Bed::new(s).unwrap(), size)
}

fn compact(bed: &mut Bed<2>, size: [f64; 2], eps: f64, t_hot: f64, steps: usize) {
    let bc = BoundaryCondition::TopHot;
    for k in 1..=steps {
        let f = k as f64 / steps as f64;
        bed.advance(&bc.loads(&size, eps * f, 293.0, 293.0 + (t_hot - 293.0) * f), 1, 8)
            .unwrap();
    }
}

#[test]
fn jammed_random_bed_balances_force_and_heat_and_prunes_rattlers() {
    let (mut bed, size) = poly_bed(3);
    compact(&mut bed, size, 0.13, 493.0, 13);
    assert!(bed.jammed, "the polydisperse bed jams by 13% compaction");
    let s = hotpress::analysis::summarize(&bed);
    // the walls are the only external loads: their forces must cancel as a vector
    // to Newton's tolerance (1e-10 of the largest contact force)
    assert!(s.force_balance_rel < 1e-8, "force balance {}", s.force_balance_rel);
    let heat_in: f64 = s.walls.iter().map(|w| w.heat_w.abs()).sum::<f64>() / 2.0;
    assert!(heat_in > 0.0);
    assert!(
        s.heat_balance_w.abs() < 1e-8 * heat_in,
        "heat balance {} of {}",
        s.heat_balance_w,
        heat_in
    );
    // non-rattlers have at least D + 1 = 3 load-bearing contacts; rattlers none
    let recs = bed.contacts();
    let mut deg = vec![0usize; bed.n_particles()];
    for r in recs.iter().filter(|r| r.force_n > 0.0) {
        match r.kind {
            ContactKind::Pair { m, n } => {
                deg[m] += 1;
                deg[n] += 1;
            }
            ContactKind::Wall { particle, .. } => deg[particle] += 1,
        }
    }
    let (tmin, tmax) = (293.0 - 1e-9, 493.0 + 1e-9);
    for (i, &d) in deg.iter().enumerate() {
        if bed.rattler[i] {
            assert_eq!(d, 0, "rattler {i} carries load");
        } else {
            assert!(d >= 3, "particle {i} has {d} contacts");
        }
        // steady conduction: no particle outside the wall temperatures (maximum principle)
        assert!((tmin..=tmax).contains(&bed.state.temperatures_k[i]));
    }
}

#[test]
fn same_seed_same_bed_other_seed_other_bed() {
    let run = |seed| {
        let (mut bed, size) = poly_bed(seed);
        compact(&mut bed, size, 0.11, 293.0, 11);
        let s = hotpress::analysis::summarize(&bed);
        (s.walls[3].force_n, s.contacts, bed.positions())
    };
    let (a, b, c) = (run(3), run(3), run(4));
    // bit for bit: the generator, deposition and solver are deterministic
    assert_eq!(a.0.to_bits(), b.0.to_bits());
    assert_eq!(a.2, b.2);
    assert_ne!(a.2, c.2);
}

#[test]
fn relabelling_particles_changes_nothing() {
    // a square lattice, compressed and heated (expansion
    // couples heat and mechanics): a unique equilibrium, so any numbering
    // must give the same forces and temperatures
    // (one material: mixing teflon in makes the square lattice buckle sideways
    // under its much larger expansion, a different test)
    let p = lattice::<2>(LatticeKind::Square, [6, 7], 4e-3).unwrap();
    let n = p.len();
    let mut perm: Vec<usize> = (0..n).collect();
    Pcg32::new(2).shuffle(&mut perm);
    let q = p.permuted(&perm);
    let h = WallThermal::Temperature { h_w: 1e7 };
    let th = vec![WallThermal::Insulated, WallThermal::Insulated, h, h];
    let solve = |pk: Packing<2>| {
        let size = pk.box_size;
        let mut bed = Bed::new(setup(pk, th.clone())).unwrap();
        bed.remove_rattlers = false;
        let mut to = bed.loads.clone();
        to[3] = WallLoad {
            displacement_m: 0.004 * size[1],
            temperature_k: 393.0,
        };
        bed.advance(&to, 2, 8).unwrap();
        let s = hotpress::analysis::summarize(&bed);
        (
            s.walls.iter().map(|w| (w.force_n, w.heat_w)).collect::<Vec<_>>(),
            bed.state.temperatures_k.clone(),
        )
    };
    let (wa, ta) = solve(p);
    let (wb, tb) = solve(q);
    for (a, b) in wa.iter().zip(&wb) {
        // both converged to 1e-10 of the largest force and heat flow
        assert!((a.0 - b.0).abs() <= 1e-8 * a.0.abs().max(1.0), "{a:?} vs {b:?}");
        assert!((a.1 - b.1).abs() <= 1e-8 * a.1.abs().max(1e-6), "{a:?} vs {b:?}");
    }
    for k in 0..n {
        assert!((tb[k] - ta[perm[k]]).abs() < 1e-7, "particle {k}");
    }
}
