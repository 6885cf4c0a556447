//! The 2D bed over the rod on the chapter 6 bed (issue 7): 2077 ss304 discs,
//! R = 4 mm, 0.4 m wide, ballistic deposit (seed 1). The frictionless
//! deposit is floppy until it jams (~17% compaction, docs/beds.md) and the
//! rod is stiff from its first contact, so the comparison starts at the
//! jamming point: the deposit is compacted (isothermal, the chapter 6 strain
//! list) until jammed, its discs shrunk by the largest overlap (1e-6 R
//! scale) to make a touching reference packing, and from there the full bed
//! and the band of the top 8 layers (the discs whose centres lie in the top
//! 8 pitches, on a flat wall at the lowest of their bottoms) over the rod
//! (up to that wall) are both compressed by 2.5%
//! of the height with the top wall at 493 K. The rod has the band's
//! cross-section (width x 2R) and the effective medium of the jammed bed:
//! phi Z from the measured coordination and area fraction (the 3D volume
//! fraction of the monolayer slab, 2/3 of the area fraction).
//!
//! Run with --ignored (~2 min on the 2-core machine); it prints the errors
//! and both CPU times.
//!
//! Known failure (2026-12-17): the deposit jams at 17% (Z 5.01, area
//! fraction 0.878, 37 layers); the full bed from there to +2.5% at 493 K
//! takes 17.5-19.4 s CPU (top force 4.1486e4 N, heat flow 2.2626 W). The
//! band does not jam at the rod's interface position ("the bed did not jam
//! (carries no load) at these wall positions"): its lowest discs rested on
//! discs below the cut and now face a flat wall with gaps of up to R, so the
//! band is floppy again and needs its own compaction before it carries the
//! load. A random bed needs an interface that keeps the discs' support (an
//! overlap region of particles and continuum, or a wall shaped by the
//! discs below the cut), not a flat wall; see docs/multiscale.md.

use hotpress::analysis::summarize;
use hotpress::bed::boundary::BoundaryCondition;
use hotpress::bed::{wall_names, Bed, BedSetup};
use hotpress::chain::ChainSpec;
use hotpress::continuum::RodSpec;
use hotpress::effective::{AlphaForm, ExpansionModel, Packing as Medium, PackingDefinition};
use hotpress::multiscale::bed_band::{layer_temperature_error, BedColumn, BedColumnFactory};
use hotpress::multiscale::setup::thread_cpu_s;
use hotpress::packing::ballistic_deposition::{deposit, DepositionSpec};
use hotpress::packing::{Packing, SizeDistribution};
use hotpress::system::{Laws, Vector};
use hotpress::Material;
use hotpress_coupler::multiscale::driver::{Driver, DriverOptions, Zones};
use hotpress_coupler::multiscale::{Scheme, WallLoads};

#[test]
#[ignore = "known failure: the band cut from a jammed random bed does not jam on a flat wall; see the comment"]
fn band_over_rod_on_the_chapter6_bed() {
    let (r, width, band) = (4e-3, 0.4, 8);
    let m = Material::ss304();
    let p = deposit::<2>(&DepositionSpec {
        count: 2077,
        width_m: vec![width],
        sizes: SizeDistribution::Monodisperse { radius_m: r },
        material_fractions: vec![],
        seed: 1,
    })
    .unwrap();
    let h0 = p.box_size[1];
    let setup = BedSetup {
        packing: p.clone(),
        materials: vec![m.clone()],
        wall_names: wall_names(2),
        wall_thermal: BoundaryCondition::TopHot.thermal(2, 1e7),
        laws: Laws::default(),
    };
    let mut bed = Bed::<2>::new(setup).unwrap();
    let mut e_jam = None;
    let mut e = 0.04;
    while e < 0.3 {
        bed.advance(&BoundaryCondition::TopHot.loads(&[width, h0], e, 293.0, 293.0), 1, 8)
            .unwrap();
        if summarize(&bed).jammed {
            e_jam = Some(e);
            break;
        }
        e += if e < 0.14 { 0.04 } else { 0.005 };
    }
    let e_jam = e_jam.expect("the deposit jams");
    let s = summarize(&bed);
    let hj = h0 * (1.0 - e_jam);
    // touching reference: every disc shrunk by the largest overlap of the jammed state
    let pos = bed.positions();
    let mut jammed = Packing {
        positions: pos,
        radii: p.radii.clone(),
        materials: p.materials.clone(),
        box_size: Vector::<2>::new(width, hj),
    };
    let (w, _) = jammed.worst_overlap();
    for x in jammed.radii.iter_mut() {
        *x *= 1.0 - 2.0 * w;
    }
    jammed.validate().unwrap();
    let layers = (hj / (2.0 * r)).round() as usize;
    let chain = ChainSpec::new(m.clone(), layers, r);
    let mut rod = RodSpec::for_chain(&chain, layers, ExpansionModel::Improved(AlphaForm::Full));
    let phi3 = 2.0 / 3.0 * s.packing_fraction;
    rod.packing = Medium {
        definition: PackingDefinition::Reference,
        coordination: phi3 * s.coordination / (std::f64::consts::PI / 6.0),
    };
    let col = BedColumn {
        packing: jammed,
        materials: vec![m],
        laws: Laws::default(),
        h_wall: 1e7,
        rod,
        area_m2: width * 2.0 * r,
        pitch_m: 2.0 * r,
        rod_cells_max: 200,
        remove_rattlers: true,
    };
    let loads = WallLoads {
        left_displacement_m: 0.0,
        right_displacement_m: 0.025 * hj,
        t_left_k: 293.0,
        t_right_k: 493.0,
    };
    let o = DriverOptions {
        scheme: Scheme::Newton,
        interface_tolerance: 1e-6,
        max_iterations: 50,
        steps: 1,
        heat_floor_w: 1e-12,
    };
    let run = |zones| {
        let mut f = BedColumnFactory { column: &col };
        let c0 = thread_cpu_s();
        let out = Driver::new(&mut f, o).unwrap().run(loads, zones);
        (out, thread_cpu_s() - c0)
    };
    let (full, full_cpu) = run(Zones::Fixed(layers, 0));
    let full = full.unwrap();
    let (coupled, coupled_cpu) = run(Zones::Fixed(0, band));
    eprintln!(
        "jammed at {e_jam}: Z {:.3}, area fraction {:.3}, {layers} layers; full: force {:.6e} N, heat {:.6e} W, {full_cpu:.2} s CPU",
        s.coordination, s.packing_fraction, full.right_force_n, full.heat_flow_w
    );
    let coupled = coupled.unwrap();
    let ef = (coupled.right_force_n - full.right_force_n).abs() / full.right_force_n;
    let eq = (coupled.heat_flow_w - full.heat_flow_w).abs() / full.heat_flow_w.abs();
    let et = layer_temperature_error(&full.field, &coupled.field, 2.0 * r, layers, col.cut_m(band)) / 200.0;
    eprintln!(
        "band {band} of {layers} layers: force {:.6e} ({ef:.2e}), heat {:.6e} ({eq:.2e}), T profile {et:.2e} of dT; {} interface iterations; {coupled_cpu:.2} s CPU, speedup {:.2}",
        coupled.right_force_n,
        coupled.heat_flow_w,
        coupled.interface_iterations,
        full_cpu / coupled_cpu
    );
    // the target
    assert!(ef <= 1e-2 && eq <= 1e-2 && et <= 1e-2, "force {ef:.2e}, heat {eq:.2e}, T {et:.2e}");
}
