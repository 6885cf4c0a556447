//! A square lattice compressed uniaxially is N independent chains: its
//! columns must carry exactly the chain's force and heat.

use approx::assert_relative_eq;
use hotpress::bed::{wall_names, Bed, BedSetup};
use hotpress::chain::{self, ChainSpec};
use hotpress::laws::ExpansionLaw;
use hotpress::load_path::PathOptions;
use hotpress::packing::lattice::{lattice, LatticeKind};
use hotpress::system::{Laws, WallLoad, WallThermal};
use hotpress::Material;

fn setup(nx: usize, ny: usize, r: f64, expansion: ExpansionLaw) -> BedSetup<2> {
    let packing = lattice::<2>(LatticeKind::Square, [nx, ny], r).unwrap();
    let h = WallThermal::Temperature { h_w: 1e7 };
    BedSetup {
        packing,
        materials: vec![Material::ss304()],
        wall_names: wall_names(2),
        wall_thermal: vec![WallThermal::Insulated, WallThermal::Insulated, h, h],
        laws: Laws {
            expansion,
            ..Laws::default()
        },
    }
}

#[test]
fn square_lattice_columns_equal_the_chain() {
    let (nx, ny, r, eps) = (6, 9, 4e-3, 0.01);
    for (expansion, t_top) in [
        (ExpansionLaw::None, 293.0),
        (ExpansionLaw::None, 493.0),
        (ExpansionLaw::Linear, 493.0),
    ] {
        let mut bed = Bed::new(setup(nx, ny, r, expansion)).unwrap();
        bed.remove_rattlers = false;
        let hgt = 2.0 * r * ny as f64;
        let mut to = bed.loads.clone();
        to[3] = WallLoad {
            displacement_m: eps * hgt,
            temperature_k: t_top,
        };
        bed.advance(&to, 4, 8).unwrap();
        let mut spec = ChainSpec::new(Material::ss304(), ny, r);
        spec.expansion = expansion;
        let ch = chain::solve(
            spec,
            eps,
            293.0,
            t_top,
            &PathOptions {
                steps: 4,
                ..Default::default()
            },
        )
        .unwrap();
        let recs = bed.contacts();
        let top: Vec<_> = recs
            .iter()
            .filter(|c| matches!(c.kind, hotpress::assembly::ContactKind::Wall { wall: 3, .. }) && c.force_n > 0.0)
            .collect();
        assert_eq!(top.len(), nx);
        for c in &top {
            // both solved to a scaled residual of 1e-10; forces agree to ~1e-9
            assert_relative_eq!(c.force_n, ch.wall_force_n, max_relative = 1e-8);
            assert_relative_eq!(-c.heat_w, ch.heat_flow_w, max_relative = 1e-7, epsilon = 1e-12);
        }
        // lateral contacts: without expansion the columns do not push sideways; with
        // expansion the rows swell against the fixed side walls, but horizontal
        // forces are orthogonal to the columns, which stay chains (checked above)
        let side: f64 = recs
            .iter()
            .filter(|c| matches!(c.kind, hotpress::assembly::ContactKind::Wall { wall: 0 | 1, .. }))
            .map(|c| c.force_n)
            .sum();
        if expansion == ExpansionLaw::None {
            assert!(side <= 1e-9 * ch.wall_force_n, "side force {side}");
        } else {
            assert!(side > 0.0);
        }
    }
}
