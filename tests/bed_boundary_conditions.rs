//! The four boundary conditions of chapter 6 (physics.md section 6,
//! dissertation 6.6.3) as wall conditions and loads.

use hotpress::bed::boundary::BoundaryCondition;
use hotpress::system::WallThermal;

const SIZE: [f64; 2] = [0.4, 0.36];

fn held(t: &[WallThermal]) -> Vec<bool> {
    t.iter().map(|w| matches!(w, WallThermal::Temperature { .. })).collect()
}

#[test]
fn each_condition_heats_the_walls_it_names_and_holds_the_others_where_heat_must_flow() {
    // walls: left, right, bottom, top
    let cases = [
        (BoundaryCondition::TopHot, [false, false, true, true], [293.0, 293.0, 293.0, 493.0]),
        (BoundaryCondition::SidesHot, [true, true, true, true], [493.0, 493.0, 293.0, 293.0]),
        // BC3: with insulated sides the bed would be isothermal at 493 K
        (
            BoundaryCondition::TopBottomHot,
            [true, true, true, true],
            [293.0, 293.0, 493.0, 493.0],
        ),
        (
            BoundaryCondition::TopRightMoveHot,
            [true, true, true, true],
            [293.0, 493.0, 293.0, 493.0],
        ),
    ];
    for (bc, h, temps) in cases {
        assert_eq!(held(&bc.thermal(2, 1e7)), h, "{bc:?} thermal");
        let l = bc.loads(&SIZE, 0.08, 293.0, 493.0);
        let t: Vec<f64> = l.iter().map(|w| w.temperature_k).collect();
        assert_eq!(t, temps, "{bc:?} temperatures");
    }
}

#[test]
fn uniaxial_conditions_move_the_top_by_eps_and_biaxial_moves_two_walls_by_half() {
    for bc in [
        BoundaryCondition::TopHot,
        BoundaryCondition::SidesHot,
        BoundaryCondition::TopBottomHot,
    ] {
        let d: Vec<f64> = bc.loads(&SIZE, 0.08, 293.0, 493.0).iter().map(|w| w.displacement_m).collect();
        assert_eq!(d, vec![0.0, 0.0, 0.0, 0.08 * SIZE[1]], "{bc:?}");
    }
    // the dissertation's eps_x = eps_y = 0.04 at eps = 8%
    let d: Vec<f64> = BoundaryCondition::TopRightMoveHot
        .loads(&SIZE, 0.08, 293.0, 493.0)
        .iter()
        .map(|w| w.displacement_m)
        .collect();
    assert_eq!(d, vec![0.0, 0.04 * SIZE[0], 0.0, 0.04 * SIZE[1]]);
}
