//! Determinism with 1 and 2 threads (issue 8): everything that uses rayon
//! gives bit-identical results in a pool of one thread and in a pool of two
//! (pools built explicitly here, so the machine's core count does not
//! matter). rayon is used by the neighbour search above 20 000 particles
//! (`neighbors::candidate_pairs`), by the continuum's comparison grid
//! (`continuum::comparison::grid`, one chain and rods per point), and faer's
//! sparse LU of the bed may split its work over the current pool. Each
//! parallel map keeps its input order (`collect` on an indexed iterator),
//! and no reduction is split across threads, so the results must be equal
//! bit for bit, not within a tolerance.

use hotpress::bed::{boundary::BoundaryCondition, wall_names, Bed, BedSetup};
use hotpress::chain::ChainSpec;
use hotpress::continuum::comparison::{self, Setup};
use hotpress::effective::{AlphaForm, ExpansionModel, Packing as EmtPacking, PackingDefinition};
use hotpress::load_path::PathOptions;
use hotpress::neighbors::candidate_pairs;
use hotpress::packing::ballistic_deposition::{deposit, DepositionSpec};
use hotpress::packing::rng::Pcg32;
use hotpress::packing::SizeDistribution;
use hotpress::system::{Laws, Vector};
use hotpress::Material;

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(f)
}

#[test]
fn neighbour_search_is_the_same_on_one_and_two_threads() {
    // 30 000 particles: above the 20 000 where the search goes parallel
    let mut rng = Pcg32::new(5);
    let n = 30_000;
    let positions: Vec<Vector<2>> = (0..n).map(|_| Vector::<2>::new(rng.uniform(), rng.uniform())).collect();
    let radii: Vec<f64> = (0..n).map(|_| 2e-3 + 2e-3 * rng.uniform()).collect();
    let one = in_pool(1, || candidate_pairs(&positions, &radii, 1e-4));
    let two = in_pool(2, || candidate_pairs(&positions, &radii, 1e-4));
    assert!(one.len() > n, "a meaningful search: {} pairs", one.len());
    assert_eq!(one, two);
}

fn bed_run() -> (Vec<u64>, Vec<u64>, Vec<u64>) {
    let p = deposit::<2>(&DepositionSpec {
        count: 150,
        width_m: vec![0.07],
        sizes: SizeDistribution::Uniform {
            min_radius_m: 3e-3,
            max_radius_m: 5e-3,
        },
        material_fractions: vec![],
        seed: 3,
    })
    .unwrap();
    let size = [p.box_size[0], p.box_size[1]];
    let bc = BoundaryCondition::TopHot;
    let mut bed = Bed::new(BedSetup {
        packing: p,
        materials: vec![Material::ss304()],
        wall_names: wall_names(2),
        wall_thermal: bc.thermal(2, 1e7),
        laws: Laws::default(),
    })
    .unwrap();
    for k in 1..=4 {
        let f = k as f64 / 4.0;
        bed.advance(&bc.loads(&size, 0.12 * f, 293.0, 293.0 + 200.0 * f), 1, 8).unwrap();
    }
    let s = hotpress::analysis::summarize(&bed);
    (
        bed.positions()
            .iter()
            .flat_map(|x| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>())
            .collect(),
        bed.state.temperatures_k.iter().map(|t| t.to_bits()).collect(),
        s.walls.iter().flat_map(|w| [w.force_n.to_bits(), w.heat_w.to_bits()]).collect(),
    )
}

#[test]
fn a_bed_is_the_same_on_one_and_two_threads() {
    let one = in_pool(1, bed_run);
    let two = in_pool(2, bed_run);
    assert_eq!(one.0, two.0, "positions");
    assert_eq!(one.1, two.1, "temperatures");
    assert_eq!(one.2, two.2, "wall forces and heat flows");
}

#[test]
fn the_continuum_comparison_grid_is_the_same_on_one_and_two_threads() {
    let setup = Setup {
        chain: ChainSpec::new(Material::ss304(), 20, 3.175e-3),
        models: vec![ExpansionModel::Conventional, ExpansionModel::Improved(AlphaForm::Full)],
        cells: 40,
        packing: EmtPacking {
            definition: PackingDefinition::Reference,
            coordination: 6.0,
        },
        path: PathOptions::default(),
    };
    let run = || {
        let g = comparison::grid(&setup, &[0.005, 0.02, 0.05], &[0.0, 600.0, 1200.0]).unwrap();
        format!("{g:?}")
    };
    let one = in_pool(1, run);
    let two = in_pool(2, run);
    // Debug prints every f64 exactly (shortest round-trip form): equal strings are equal bits
    assert_eq!(one, two);
}
