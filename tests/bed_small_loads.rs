//! Beds under loads so small that round-off decides: a simple cubic lattice
//! at a strain of 1e-6 is independent chains and must carry the chain's
//! force and heat; the 3D scene FMU test bed (lattice_3d.toml) heated and
//! pressed 5e-5 m converges.

use approx::assert_relative_eq;
use hotpress::assembly::ContactKind;
use hotpress::bed::{wall_names, Bed, BedSetup};
use hotpress::chain::{self, ChainSpec};
use hotpress::laws::ExpansionLaw;
use hotpress::load_path::PathOptions;
use hotpress::packing::lattice::{lattice, LatticeKind};
use hotpress::scene::Scene;
use hotpress::system::{Laws, WallLoad, WallThermal};
use hotpress::Material;

#[test]
fn simple_cubic_lattice_at_strain_1e_6_equals_the_chain() {
    let (r, eps) = (4e-3, 1e-6);
    for (expansion, t_top) in [
        (ExpansionLaw::None, 293.0),
        (ExpansionLaw::None, 1493.0),
        (ExpansionLaw::Linear, 1493.0),
    ] {
        let h = WallThermal::Temperature { h_w: 1e7 };
        let ins = WallThermal::Insulated;
        let mut bed = Bed::new(BedSetup {
            packing: lattice::<3>(LatticeKind::SimpleCubic, [2, 2, 2], r).unwrap(),
            materials: vec![Material::ss304()],
            wall_names: wall_names(3),
            wall_thermal: vec![ins, ins, ins, ins, h, h],
            laws: Laws {
                expansion,
                ..Laws::default()
            },
        })
        .unwrap();
        bed.remove_rattlers = false;
        let mut to = bed.loads.clone();
        to[5] = WallLoad {
            displacement_m: eps * 4.0 * r,
            temperature_k: t_top,
        };
        // overlaps of ~1e-6 R: gaps recomputed from absolute positions left
        // the 2D square lattice at this strain at a force residual of 6e-10
        bed.advance(&to, 2, 8).unwrap_or_else(|e| panic!("{expansion:?} {t_top}: {e}"));
        let mut spec = ChainSpec::new(Material::ss304(), 2, r);
        spec.expansion = expansion;
        let ch = chain::solve(
            spec,
            eps,
            293.0,
            t_top,
            &PathOptions {
                steps: 2,
                ..Default::default()
            },
        )
        .unwrap();
        let recs = bed.contacts();
        let top: Vec<_> = recs
            .iter()
            .filter(|c| matches!(c.kind, ContactKind::Wall { wall: 5, .. }) && c.force_n > 0.0)
            .collect();
        assert_eq!(top.len(), 4, "{expansion:?} {t_top}");
        for c in &top {
            // both solved to a scaled residual of 1e-10: forces agree to ~1e-9
            assert_relative_eq!(c.force_n, ch.wall_force_n, max_relative = 1e-8);
            assert_relative_eq!(-c.heat_w, ch.heat_flow_w, max_relative = 1e-7, epsilon = 1e-12);
        }
    }
}

#[test]
fn the_3d_scene_lattice_heated_and_pressed_5e_5_m_converges() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fmu/tests/scenes/lattice_3d.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("displacement_m = 1e-5", "displacement_m = 5e-5");
    assert!(text.contains("displacement_m = 5e-5"), "the scene's stroke moved");
    let scene = Scene::from_toml(&text, "lattice_3d.toml").unwrap();
    let (bed, res) = hotpress::bed::run::run::<3>(&scene, |_, _| {}).unwrap();
    assert!(res.converged, "{:?}", res.error);
    let last = res.steps.last().unwrap();
    for inc in &last.increments {
        assert!(inc.jammed);
        // Newton's tolerance, the residuals it reports
        assert!(inc.force_residual <= 1e-10 && inc.heat_residual <= 1e-10, "{inc:?}");
    }
    let s = &last.summary;
    let top = s.walls.iter().find(|w| w.name == "top").unwrap();
    let bottom = s.walls.iter().find(|w| w.name == "bottom").unwrap();
    // loaded, and heat from the 393 K top to the 293 K bottom
    assert!(top.force_n > 0.0 && top.heat_w < 0.0 && bottom.heat_w > 0.0, "{top:?} {bottom:?}");
    // force and heat balance (the summary's, relative)
    assert!(s.force_balance_rel <= 1e-8, "{}", s.force_balance_rel);
    assert!(s.heat_balance_w.abs() <= 1e-8 * top.heat_w.abs(), "{}", s.heat_balance_w);
    assert!(bed.state.temperatures_k.iter().all(|&t| (293.0 - 1e-9..=393.0 + 1e-9).contains(&t)));
}
