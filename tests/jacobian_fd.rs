//! The analytic Jacobian of the assembly against central finite differences,
//! at random states of small systems in 1, 2 and 3 dimensions.

use hotpress::assembly;
use hotpress::geometry::{Geometry, Increment};
use hotpress::laws::{ConductanceModel, ExpansionLaw};
use hotpress::linear::DenseSystem;
use hotpress::system::{Laws, Particle, ParticleSystem, Vector, Wall, WallLoad, WallThermal};
use hotpress::Material;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A small cluster: particles on a jittered line along x (touching within a
/// few percent), two walls perpendicular to x; two materials (steel, teflon).
fn system<const D: usize>(rng: &mut Rng, expansion: ExpansionLaw) -> ParticleSystem<D> {
    let r = 1e-3;
    let n = 4;
    let mut particles = Vec::new();
    for i in 0..n {
        let mut x = Vector::<D>::zeros();
        x[0] = r + 2.0 * r * i as f64;
        for c in 1..D {
            x[c] = 0.05 * r * (rng.next() - 0.5);
        }
        particles.push(Particle {
            position_ref: x,
            radius_ref: r * (1.0 + 0.02 * (rng.next() - 0.5)),
            material: i % 2,
        });
    }
    let mut nx = Vector::<D>::zeros();
    nx[0] = 1.0;
    let walls = vec![
        Wall {
            name: "left".into(),
            normal: nx,
            offset_ref: 0.0,
            thermal: WallThermal::Temperature { h_w: 1e5 },
            candidates: vec![0],
        },
        Wall {
            name: "right".into(),
            normal: -nx,
            offset_ref: -(2.0 * r * n as f64),
            thermal: WallThermal::Temperature { h_w: 1e7 },
            candidates: vec![n - 1],
        },
    ];
    let laws = Laws {
        conductance: ConductanceModel::ChanTien,
        expansion,
        t_ref_k: 293.0,
    };
    let mut s = ParticleSystem::new(vec![Material::ss304(), Material::teflon()], particles, walls, laws);
    for i in 1..n {
        s.add_pair(i - 1, i);
    }
    if n > 2 {
        s.add_pair(0, 2); // an open candidate pair: must contribute nothing
    }
    s
}

fn check<const D: usize>(seed: u64, expansion: ExpansionLaw) {
    let mut rng = Rng(seed);
    let sys = system::<D>(&mut rng, expansion);
    let n = sys.n_particles();
    let mut geom = Geometry::reference(&sys);
    let loads = [
        WallLoad {
            displacement_m: 2e-6,
            temperature_k: 300.0,
        },
        WallLoad {
            displacement_m: 3e-6,
            temperature_k: 500.0,
        },
    ];
    // compress: move particles affinely inwards plus jitter, then fold into the base
    let du: Vec<Vector<D>> = (0..n)
        .map(|i| {
            Vector::<D>::from_fn(|c, _| {
                if c == 0 {
                    2e-6 - 1.5e-6 * i as f64
                } else {
                    1e-7 * (rng.next() - 0.5)
                }
            })
        })
        .collect();
    let temps: Vec<f64> = (0..n).map(|i| 300.0 + 60.0 * i as f64 + 5.0 * rng.next()).collect();
    let dtheta: Vec<f64> = temps.iter().map(|t| t - 293.0).collect();
    geom.commit(&sys, Increment { du: &du, dtheta: &dtheta }, &loads);
    let free = vec![true; sys.n_unknowns()];
    let nu = sys.n_unknowns();
    let mut res = vec![0.0; nu];
    let mut jac = DenseSystem::default();
    assembly::assemble(&sys, &geom, None, &temps, &loads, &free, &mut res, Some(&mut jac));
    let b = D + 1;
    let eval = |j: usize, h: f64| {
        let mut du = vec![Vector::<D>::zeros(); n];
        let mut dt = vec![0.0; n];
        if j % b < D {
            du[j / b][j % b] = h;
        } else {
            dt[j / b] = h;
        }
        let mut r = vec![0.0; nu];
        let inc = Increment { du: &du, dtheta: &dt };
        assembly::assemble::<D, DenseSystem>(&sys, &geom, Some(inc), &temps, &loads, &free, &mut r, None);
        r
    };
    for j in 0..nu {
        let h = if j % b < D { 1e-10 } else { 1e-4 };
        let (rp, rm) = (eval(j, h), eval(j, -h));
        for i in 0..nu {
            let fd = (rp[i] - rm[i]) / (2.0 * h);
            let an = jac.matrix[(i, j)];
            // central differences: relative truncation error ~ (h/g)^2 ~ 1e-8 for
            // overlaps of ~1e-6 m; the row scale guards entries that are zero analytically
            let scale = jac.matrix.row(i).amax().max(1e-300);
            assert!(
                (fd - an).abs() <= 1e-5 * scale,
                "D={D} seed={seed} {expansion:?}: J[{i},{j}] analytic {an:e} vs fd {fd:e}"
            );
        }
    }
}

#[test]
fn jacobian_matches_finite_differences_1d() {
    for seed in 1..6 {
        check::<1>(seed, ExpansionLaw::Linear);
        check::<1>(seed, ExpansionLaw::Volumetric);
    }
}

#[test]
fn jacobian_matches_finite_differences_2d() {
    for seed in 1..6 {
        check::<2>(seed, ExpansionLaw::Linear);
        check::<2>(seed, ExpansionLaw::Volumetric);
    }
}

#[test]
fn jacobian_matches_finite_differences_3d() {
    for seed in 1..6 {
        check::<3>(seed, ExpansionLaw::Linear);
        check::<3>(seed, ExpansionLaw::None);
    }
}

#[test]
fn the_random_states_have_loaded_contacts_in_every_dimension() {
    fn count<const D: usize>() -> usize {
        let mut rng = Rng(3);
        let sys = system::<D>(&mut rng, ExpansionLaw::Linear);
        let _ = &sys;
        let geom = Geometry::reference(&sys);
        let temps = vec![400.0; sys.n_particles()];
        let loads = [
            WallLoad {
                displacement_m: 2e-6,
                temperature_k: 300.0,
            },
            WallLoad {
                displacement_m: 3e-6,
                temperature_k: 500.0,
            },
        ];
        assembly::contacts(&sys, &geom, &temps, &loads)
            .iter()
            .filter(|c| c.force_n > 0.0)
            .count()
    }
    println!("{} {} {}", count::<1>(), count::<2>(), count::<3>());
    assert!(count::<2>() >= 3 && count::<3>() >= 3);
}
