//! FIRE with a mass per particle (`FireTimeStep::ParticleMasses`, an
//! option) against one step for all (`StiffestParticle`, the default
//! before the trust region): the same equilibrium, and the soft particles
//! no longer wait for the stiff ones.
//!
//! The case has a closed answer: a square (2D) or simple cubic (3D) lattice
//! compressed uniaxially is independent chains (tests/bed_lattice.rs), here
//! with its columns alternately SS304 and teflon (E 193 GPa against
//! 0.5 GPa, a checkerboard of columns in 3D). Every column carries its own
//! chain's wall force, and with one step for all the teflon columns' modes
//! are sqrt(E ratio) ~ 20x slower than the steel's.

use hotpress::bed::fire::{relax, FireOptions, FireReport, FireTimeStep};
use hotpress::bed::{wall_names, Bed, BedSetup};
use hotpress::chain::{self, ChainSpec};
use hotpress::laws::{wall, ExpansionLaw};
use hotpress::load_path::PathOptions;
use hotpress::packing::lattice::{lattice, LatticeKind};
use hotpress::system::{Laws, Vector, WallLoad, WallThermal};
use hotpress::Material;

const R: f64 = 4e-3;
/// columns per horizontal axis, particles per column
const NX: usize = 4;
const NY: usize = 8;
const EPS: f64 = 0.01;

fn materials() -> Vec<Material> {
    vec![Material::ss304(), Material::teflon()]
}

/// The two-material lattice with the top wall moved by EPS of the height,
/// the particles where they were (FIRE's start; moved affinely they would
/// already be in equilibrium: a pair's overlap is twice a wall's, R* half,
/// E* half, and the forces equal).
fn compressed<const D: usize>() -> (Bed<D>, Vec<Vector<D>>, Vec<WallLoad>) {
    let (kind, mut counts) = if D == 2 {
        (LatticeKind::Square, [NX; D])
    } else {
        (LatticeKind::SimpleCubic, [NX; D])
    };
    counts[D - 1] = NY;
    let mut packing = lattice::<D>(kind, counts, R).unwrap();
    packing.materials = packing.positions.iter().map(column_material).collect();
    let bed = Bed::new(BedSetup {
        packing,
        materials: materials(),
        wall_names: wall_names(D),
        wall_thermal: vec![WallThermal::Insulated; 2 * D],
        laws: Laws {
            expansion: ExpansionLaw::None,
            ..Laws::default()
        },
    })
    .unwrap();
    let height = 2.0 * R * NY as f64;
    let mut loads = bed.loads.clone();
    loads[2 * D - 1].displacement_m = EPS * height;
    let start = bed.positions();
    (bed, start, loads)
}

/// The material of the column a particle is in: its horizontal lattice
/// indices' sum, odd or even (column c along an axis at (2c + 1) R).
fn column_material<const D: usize>(p: &Vector<D>) -> usize {
    (0..D - 1).map(|a| (p[a] / (2.0 * R)) as usize).sum::<usize>() % 2
}

fn relaxed<const D: usize>(rule: FireTimeStep) -> (FireReport, Vec<Vector<D>>, Bed<D>, Vec<WallLoad>) {
    let (bed, mut pos, loads) = compressed::<D>();
    let opts = FireOptions {
        time_step: rule,
        force_tolerance: 1e-9,
        ..FireOptions::before_trust_region()
    };
    let fixed = vec![false; pos.len()];
    let rep = relax(&bed.system, &mut pos, &bed.radii(), &loads, &fixed, &opts);
    (rep, pos, bed, loads)
}

#[test]
fn particle_masses_reach_the_chains_answer_in_fewer_iterations_2d() {
    check::<2>();
}

#[test]
fn particle_masses_reach_the_chains_answer_in_fewer_iterations_3d() {
    check::<3>();
}

fn check<const D: usize>() {
    let chain_force: Vec<f64> = materials()
        .into_iter()
        .map(|m| {
            let spec = ChainSpec::new(m, NY, R);
            let opts = PathOptions {
                steps: 1,
                ..Default::default()
            };
            chain::solve(spec, EPS, 293.0, 293.0, &opts).unwrap().wall_force_n
        })
        .collect();
    // the two laws differ ~400x in stiffness: the test means something only if the
    // columns' forces do too
    assert!(chain_force[0] > 50.0 * chain_force[1], "{chain_force:?}");
    let mut iterations = vec![];
    for rule in [FireTimeStep::StiffestParticle(1.2), FireTimeStep::ParticleMasses(1.2)] {
        let (rep, pos, bed, loads) = relaxed::<D>(rule);
        assert!(rep.converged && rep.jammed, "{D}D {rule:?}: {rep:?}");
        // the top wall's force on each column, from its top particle's overlap
        let top = &bed.system.walls[2 * D - 1];
        let plane = top.offset_ref + loads[2 * D - 1].displacement_m;
        let mut columns = 0;
        for (i, p) in pos.iter().enumerate() {
            // the top particle of its column (the lattice's top row moved least far)
            if pos
                .iter()
                .any(|q| (0..D - 1).all(|a| (q[a] - p[a]).abs() < 0.5 * R) && q[D - 1] > p[D - 1])
            {
                continue;
            }
            columns += 1;
            let c = column_material(&bed.positions()[i]);
            let m = &materials()[c];
            let delta = R - (top.normal.dot(&pos[i]) - plane);
            let f = wall::force(m.plane_modulus(), R, delta).force;
            // FIRE stops at a net force of 1e-9 of the mean contact force;
            // the chain is solved to 1e-10: the soft column's force (1/400
            // of the mean's scale) is then good to ~1e-6 of itself
            let want = chain_force[c];
            assert!(
                (f - want).abs() <= 1e-5 * want,
                "{D}D {rule:?}, particle {i}: {f} N against the chain's {want} N"
            );
        }
        assert_eq!(columns, NX.pow(D as u32 - 1));
        iterations.push(rep.iterations);
    }
    println!(
        "{D}D FIRE iterations: one step for all {}, per-particle masses {}",
        iterations[0], iterations[1]
    );
    // one step for all moves the teflon columns ~20x slower than their own
    // step would: the masses must save at least half (measured: see the
    // message on failure)
    assert!(
        2 * iterations[1] <= iterations[0],
        "{D}D iterations: one step for all {}, per-particle masses {}",
        iterations[0],
        iterations[1]
    );
}
