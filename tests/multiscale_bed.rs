//! The 2D bed over the rod (src/multiscale/bed_band.rs) on the square
//! lattice, where the answer is known: compressed by its top wall and heated
//! there, with insulated sides, the lattice is W independent chains, so the
//! band of the top rows over the rod of W chain columns must reproduce the
//! full 2D bed (solved by the bed solver) to the 1D multiscale chain's
//! accuracy: top-wall force, heat flow and the layer temperature profile.

use hotpress::chain::ChainSpec;
use hotpress::continuum::RodSpec;
use hotpress::effective::{AlphaForm, ExpansionModel};
use hotpress::multiscale::bed_band::{layer_temperature_error, BedColumn, BedColumnFactory};
use hotpress::packing::lattice::{lattice, LatticeKind};
use hotpress::system::Laws;
use hotpress::Material;
use hotpress_coupler::multiscale::driver::{Driver, DriverOptions, Zones};
use hotpress_coupler::multiscale::{Scheme, WallLoads};

fn column(nx: usize, ny: usize, r: f64) -> BedColumn {
    let m = Material::ss304();
    let chain = ChainSpec::new(m.clone(), ny, r);
    BedColumn {
        packing: lattice::<2>(LatticeKind::Square, [nx, ny], r).unwrap(),
        materials: vec![m],
        laws: Laws::default(),
        h_wall: 1e7,
        rod: RodSpec::for_chain(&chain, ny, ExpansionModel::Improved(AlphaForm::Full)),
        // W columns of the chain's (2R)^2 cell
        area_m2: nx as f64 * chain.cell_area(),
        pitch_m: 2.0 * r,
        rod_cells_max: 200,
        remove_rattlers: false,
        support_lateral_free: false,
        warm_start: true,
    }
}

#[test]
fn band_over_rod_matches_the_full_lattice_bed() {
    let (nx, ny, r, eps, t_top) = (4, 40, 4e-3, 0.01, 693.0);
    let col = column(nx, ny, r);
    let loads = WallLoads {
        left_displacement_m: 0.0,
        right_displacement_m: eps * 2.0 * r * ny as f64,
        t_left_k: 293.0,
        t_right_k: t_top,
    };
    let o = DriverOptions {
        scheme: Scheme::Newton,
        interface_tolerance: 1e-7,
        max_iterations: 50,
        steps: 1,
        heat_floor_w: 1e-12,
    };
    let run = |zones| {
        let mut f = BedColumnFactory { column: &col };
        Driver::new(&mut f, o).unwrap().run(loads, zones).unwrap()
    };
    let full = run(Zones::Fixed(ny, 0));
    assert_eq!(full.continuum_particles, 0);
    let t0 = std::time::Instant::now();
    let coupled = run(Zones::Fixed(0, 8));
    let t_coupled = t0.elapsed();
    assert_eq!(coupled.right_particles, 8);
    let ef = (coupled.right_force_n - full.right_force_n).abs() / full.right_force_n;
    let eq = (coupled.heat_flow_w - full.heat_flow_w).abs() / full.heat_flow_w.abs();
    let dt = (t_top - 293.0_f64).abs();
    let et = layer_temperature_error(&full.field, &coupled.field, 2.0 * r, ny, (ny - 8) as f64 * 2.0 * r) / dt;
    eprintln!(
        "band 8 of {ny} rows x {nx}: force {:.6e} vs {:.6e} ({ef:.2e}), heat {:.6e} vs {:.6e} ({eq:.2e}), T profile {et:.2e} of dT; coupled {:?}",
        coupled.right_force_n, full.right_force_n, coupled.heat_flow_w, full.heat_flow_w, t_coupled
    );
    // the improved rod's own error over 32 of 40 rows at 400 K above T_ref:
    // the 1D chain's coupled errors at this load are ~1e-4 (stress) and
    // ~1e-3 (heat); 5e-3 leaves room for the rod's 200 cells
    assert!(ef <= 5e-3 && eq <= 5e-3, "force {ef:.2e}, heat {eq:.2e}");
    assert!(et <= 5e-3, "temperature profile {et:.2e}");
    // the rod took the band's total force and heat flow at the interface
    assert!(coupled.interface_iterations >= 1);
}

/// Driven particles (src/bed/driven.rs) on the square lattice: the full
/// bed's bottom row moves as one rigid row (insulated sides, W identical
/// columns), so a bed whose bottom row is driven by that translation and
/// temperature is the same problem for the other rows, and must give the
/// same answer to the solver's tolerance; its interface (the driven row's
/// contacts) must balance the top wall in force and heat.
#[test]
fn a_driven_bottom_row_equals_the_bed_on_its_wall() {
    use hotpress::bed::{wall_names, Bed, BedSetup};
    use hotpress::system::{WallLoad, WallThermal};
    let (nx, ny, r, eps, t_top) = (3, 8, 4e-3, 0.01, 493.0);
    let m = Material::ss304();
    let p = lattice::<2>(LatticeKind::Square, [nx, ny], r).unwrap();
    let held = WallThermal::Temperature { h_w: 1e7 };
    let setup = BedSetup {
        packing: p.clone(),
        materials: vec![m],
        wall_names: wall_names(2),
        wall_thermal: vec![WallThermal::Insulated, WallThermal::Insulated, held, held],
        laws: Laws::default(),
    };
    let t_ref = 293.0;
    let mut loads = vec![
        WallLoad {
            displacement_m: 0.0,
            temperature_k: t_ref
        };
        4
    ];
    loads[3] = WallLoad {
        displacement_m: eps * p.box_size[1],
        temperature_k: t_top,
    };
    let mut full = Bed::<2>::new(setup.clone()).unwrap();
    full.remove_rattlers = false;
    full.advance(&loads, 4, 8).unwrap();
    let row0: Vec<usize> = (0..p.len()).filter(|&i| p.positions[i][1] < 2.0 * r).collect();
    assert_eq!(row0.len(), nx);
    let pos = full.positions();
    let u0 = row0.iter().map(|&i| pos[i][1] - p.positions[i][1]).sum::<f64>() / nx as f64;
    let t0 = row0.iter().map(|&i| full.state.temperatures_k[i]).sum::<f64>() / nx as f64;
    for &i in &row0 {
        // one rigid row to round-off (1e-12 of the row's motion and temperature rise)
        assert!((pos[i][1] - p.positions[i][1] - u0).abs() <= 1e-12 * u0.abs().max(1e-12 * r));
        assert!((full.state.temperatures_k[i] - t0).abs() <= 1e-12 * (t_top - t_ref));
        assert!(pos[i][0] == p.positions[i][0]);
    }
    // the driven bed: row 0 driven by the bottom wall's load, which moves with it
    let mut driven = Bed::<2>::new(setup).unwrap();
    driven.remove_rattlers = false;
    let flag: Vec<bool> = (0..p.len()).map(|i| row0.contains(&i)).collect();
    driven.drive(flag, 2).unwrap();
    let mut dl = loads.clone();
    dl[2] = WallLoad {
        displacement_m: u0,
        temperature_k: t0,
    };
    driven.advance(&dl, 4, 8).unwrap();
    let top = |b: &Bed<2>| {
        b.contacts()
            .iter()
            .filter(|c| matches!(c.kind, hotpress::assembly::ContactKind::Wall { wall: 3, .. }) && c.force_n > 0.0)
            .fold((0.0, 0.0), |(f, q), c| (f + c.force_n, q + c.heat_w))
    };
    let (ff, qf) = top(&full);
    let (fd, qd) = top(&driven);
    // Newton's tolerance is 1e-10 of the force and heat scales; 1e-8 allows
    // for the two beds' different relaxations (trust region, FIRE) before it
    assert!((fd - ff).abs() <= 1e-8 * ff, "top force {fd:e} vs {ff:e}");
    assert!((qd - qf).abs() <= 1e-8 * qf.abs(), "top heat {qd:e} vs {qf:e}");
    let pd = driven.positions();
    for i in 0..p.len() {
        assert!(
            (pd[i] - pos[i]).norm() <= 1e-8 * eps * p.box_size[1],
            "particle {i} moved differently"
        );
        assert!((driven.state.temperatures_k[i] - full.state.temperatures_k[i]).abs() <= 1e-8 * (t_top - t_ref));
    }
    // balance: what the driven row takes is what the top wall gives
    let (fi, qi) = driven.driven_totals();
    assert!((fi - fd).abs() <= 1e-8 * fd, "interface force {fi:e} vs top {fd:e}");
    assert!((qi + qd).abs() <= 1e-8 * qd.abs(), "interface heat {qi:e} vs top {qd:e}");
    eprintln!("driven row: top force {fd:.9e} N (full {ff:.9e}), heat {qd:.9e} W (full {qf:.9e}), interface {fi:.9e} N {qi:.9e} W");
}
