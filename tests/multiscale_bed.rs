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
