//! The 2D bed over the rod on the chapter 6 bed (issue 7): 2077 ss304 discs,
//! R = 4 mm, 0.4 m wide, ballistic deposit (seed 1). The frictionless
//! deposit is floppy until it jams (~17% compaction, docs/beds.md) and the
//! rod is stiff from its first contact, so the comparison starts at the
//! jamming point: the deposit is compacted (isothermal, the chapter 6 strain
//! list) until jammed, its discs shrunk by half the largest overlap to make
//! a touching reference packing, and from there the full bed and the band
//! of the top 8 layers (the discs whose centres lie in the top 8 pitches,
//! on a driven support layer of the discs within one pitch below) over the
//! rod are both compressed by 2.5% of the height with the top wall at
//! 493 K. The rod (approximate alpha~, 5.26) has phi Z and cross-section
//! fitted to a sample of the bottom 8 layers (`bed_calibration.rs`).
//!
//! Run with --ignored (~2.5 min wall each on the loaded 2-core machine); it
//! prints the calibration, the errors, the layer-mean displacements of both
//! runs and the CPU times. CI runs the same protocol on 300 discs.
//!
//! Known failure (2026-12-17, docs/multiscale.md "The 2D band over the
//! rod"): the band converges (5 interface iterations, 4.9x less CPU than
//! the full bed) but its top force is 5.4x the full bed's and its heat flow
//! 1.96x (errors 4.4 and 0.96): the deposit is graded in height (the full bed's strain is ~0.9%
//! in the bottom 8 layers, ~2.2% in the middle, ~5% at the top), so the
//! sample of the bottom layers makes the rod too stiff, and a rigidly
//! driven layer forbids its neighbours the non-affine relaxation of a
//! marginally jammed packing (on the small deposit, whose strain is
//! uniform, the sample is 2.6x stiffer than the same discs in the full bed).

use hotpress::analysis::summarize;
use hotpress::bed::boundary::BoundaryCondition;
use hotpress::bed::{wall_names, Bed, BedSetup};
use hotpress::chain::ChainSpec;
use hotpress::continuum::RodSpec;
use hotpress::effective::{AlphaForm, ExpansionModel, Packing as Medium, PackingDefinition};
use hotpress::multiscale::bed_band::{layer_temperature_error, BedColumn, BedColumnFactory};
use hotpress::multiscale::bed_calibration::calibrate;
use hotpress::multiscale::setup::thread_cpu_s;
use hotpress::packing::ballistic_deposition::{deposit, DepositionSpec};
use hotpress::packing::{Packing, SizeDistribution};
use hotpress::system::{Laws, Vector};
use hotpress::Material;
use hotpress_coupler::multiscale::driver::{Driver, DriverOptions, Zones};
use hotpress_coupler::multiscale::{Scheme, WallLoads};

/// The comparison's figures: relative errors of the coupled run against the
/// full bed, and the CPU times (s).
#[derive(Debug)]
#[allow(dead_code)] // read through Debug
struct Outcome {
    force: f64,
    heat: f64,
    /// max layer |T_coupled - T_full| / (T_top - T_bottom)
    temperature: f64,
    full_cpu: f64,
    coupled_cpu: f64,
    calibration_cpu: f64,
    iterations: usize,
}

/// The protocol of the module comment on a deposit of `count` discs in a box
/// `width` wide. `recalibrate`: after the coupled run, calibrate the rod
/// again at the strain the rod took there and run the coupled case again
/// (the outcome is the second run's, its CPU time the two runs' and both
/// calibrations').
/// `lateral_free`: the support's and the lid's discs free sideways.
fn compare(count: usize, width: f64, band: usize, recalibrate: bool, lateral_free: bool) -> Outcome {
    let r = 4e-3;
    let m = Material::ss304();
    let p = deposit::<2>(&DepositionSpec {
        count,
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
    // the protocol's compaction to jamming with the affine predictor and
    // the trust region alone, as measured in docs/multiscale.md (the
    // extrapolated predictor and the overlap projection reach other jammed
    // states: a floppy bed's path is chaotic; with the projection this
    // deposit jams at 16% with overlaps of 0.066 R, not at 12% with 0.02 R)
    bed.predictor = hotpress::bed::predictor::Predictor::Affine;
    bed.projection = None;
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
    // (w is the worst pair overlap over the smaller radius: shrinking both
    // radii by w/2 of themselves closes it exactly, a wall's overlap needs
    // all of its own; the first attempt's 2 w opened every contact by at
    // least 3 w R)
    let (w, _) = jammed.worst_overlap();
    let mut wall = 0.0f64;
    for (x, &rad) in jammed.positions.iter().zip(&jammed.radii) {
        for c in 0..2 {
            wall = wall.max((rad - x[c]) / rad).max((x[c] + rad - jammed.box_size[c]) / rad);
        }
    }
    let shrink = (0.5 * w).max(wall);
    for x in jammed.radii.iter_mut() {
        *x *= 1.0 - shrink;
    }
    jammed.validate().unwrap();
    let layers = (hj / (2.0 * r)).round() as usize;
    let chain = ChainSpec::new(m.clone(), layers, r);
    // the approximate alpha~ (5.26): with the full form (5.25) the rod's
    // stress is the simple cubic pair law and does not depend on phi Z
    let mut rod = RodSpec::for_chain(&chain, layers, ExpansionModel::Improved(AlphaForm::Approx));
    // the first attempt's effective medium, the calibration's start
    let phi3 = 2.0 / 3.0 * s.packing_fraction;
    rod.packing = Medium {
        definition: PackingDefinition::Reference,
        coordination: phi3 * s.coordination / (std::f64::consts::PI / 6.0),
    };
    let mut col = BedColumn {
        packing: jammed,
        materials: vec![m],
        laws: Laws::default(),
        h_wall: 1e7,
        rod,
        area_m2: width * 2.0 * r,
        pitch_m: 2.0 * r,
        rod_cells_max: 200,
        remove_rattlers: true,
        support_lateral_free: lateral_free,
        warm_start: true,
    };
    let strain = 0.025;
    let c0 = thread_cpu_s();
    let cal = calibrate(&col, band, strain, 10.0).unwrap();
    let mut calibration_cpu = thread_cpu_s() - c0;
    let show = |cal: &hotpress::multiscale::bed_calibration::Calibration, at: f64, cpu: f64| {
        eprintln!(
            "calibration at strain {at:.4} on the bottom {band} layers ({} discs + {} lid), {cpu:.2} s CPU: Z {:.4}, area {:.4e} m^2; sample F {:.5e} N Q {:.5e} W, rod {:.5e} N {:.5e} W",
            cal.discs.0, cal.discs.1, cal.coordination, cal.area_m2, cal.sample.0, cal.sample.1, cal.rod.0, cal.rod.1
        )
    };
    show(&cal, strain, calibration_cpu);
    // the fit reproduces the sample (Newton on the logs to 1e-9)
    assert!((cal.rod.0 / cal.sample.0 - 1.0).abs() <= 1e-8 && (cal.rod.1 / cal.sample.1 - 1.0).abs() <= 1e-8);
    col.rod.packing.coordination = cal.coordination;
    col.area_m2 = cal.area_m2;
    let loads = WallLoads {
        left_displacement_m: 0.0,
        right_displacement_m: strain * hj,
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
    eprintln!(
        "{count} discs jammed at {e_jam} (worst overlap {w:.3e} R): Z {:.3}, area fraction {:.3}, {layers} layers; full: force {:.6e} N, heat {:.6e} W, {full_cpu:.2} s CPU",
        s.coordination, s.packing_fraction, full.right_force_n, full.heat_flow_w
    );
    let (coupled, mut coupled_cpu) = run(Zones::Fixed(0, band));
    let mut coupled = coupled.unwrap();
    if recalibrate {
        let ef = (coupled.right_force_n - full.right_force_n).abs() / full.right_force_n;
        let eq = (coupled.heat_flow_w - full.heat_flow_w).abs() / full.heat_flow_w.abs();
        let at = -coupled.interfaces[0][1] / col.rod_length_m(band);
        eprintln!("first pass: force {ef:.2e}, heat {eq:.2e}; the rod's strain {at:.4}");
        let c0 = thread_cpu_s();
        let cal = calibrate(&col, band, at, 10.0).unwrap();
        let cpu = thread_cpu_s() - c0;
        calibration_cpu += cpu;
        show(&cal, at, cpu);
        col.rod.packing.coordination = cal.coordination;
        col.area_m2 = cal.area_m2;
        let run = |zones| {
            let mut f = BedColumnFactory { column: &col };
            let c0 = thread_cpu_s();
            let out = Driver::new(&mut f, o).unwrap().run(loads, zones);
            (out, thread_cpu_s() - c0)
        };
        let (again, cpu) = run(Zones::Fixed(0, band));
        coupled = again.unwrap();
        coupled_cpu += cpu;
    }
    // the same case with every band solve from the step's saved state (no warm start)
    let mut cold_col = col.clone();
    cold_col.warm_start = false;
    let c0 = thread_cpu_s();
    let cold = Driver::new(&mut BedColumnFactory { column: &cold_col }, o)
        .unwrap()
        .run(loads, Zones::Fixed(0, band))
        .unwrap();
    let cold_cpu = thread_cpu_s() - c0;
    eprintln!(
        "without warm starts: force {:.6e} N, heat {:.6e} W ({:.2e} and {:.2e} from the warm-started run), {} interface iterations, {cold_cpu:.2} s CPU",
        cold.right_force_n,
        cold.heat_flow_w,
        (cold.right_force_n - coupled.right_force_n).abs() / coupled.right_force_n,
        (cold.heat_flow_w - coupled.heat_flow_w).abs() / coupled.heat_flow_w.abs(),
        cold.interface_iterations
    );
    // balance: the rod's bottom force is the band's top force (frictionless
    // sides: the same vertical force at every cut), to the interface
    // iteration's tolerance (1e-6 of the zone's scales; 1e-4 allows the
    // column-to-zone ratio N/n ~ 5 and the test on the step)
    let balance = (coupled.left_force_n - coupled.right_force_n).abs() / coupled.right_force_n;
    assert!(
        balance <= 1e-4,
        "rod bottom {:e} N vs band top {:e} N",
        coupled.left_force_n,
        coupled.right_force_n
    );
    // where the stroke goes: mean displacement of every 4th layer (from the bottom), full and coupled
    let mean_u = |f: &[[f64; 3]], k: usize| {
        let (lo, hi) = (k as f64 * 2.0 * r, (k + 1) as f64 * 2.0 * r);
        let v: Vec<f64> = f.iter().filter(|p| p[0] >= lo && p[0] < hi).map(|p| p[1]).collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    let prof: Vec<String> = (0..layers)
        .step_by(4)
        .map(|k| format!("{k}: {:.3e}/{:.3e}", mean_u(&full.field, k), mean_u(&coupled.field, k)))
        .collect();
    eprintln!(
        "layer mean displacement (m), full/coupled: {}; interfaces {:?}",
        prof.join(", "),
        coupled.interfaces
    );
    let force = (coupled.right_force_n - full.right_force_n).abs() / full.right_force_n;
    let heat = (coupled.heat_flow_w - full.heat_flow_w).abs() / full.heat_flow_w.abs();
    let temperature = layer_temperature_error(&full.field, &coupled.field, 2.0 * r, layers, col.cut_m(band)) / 200.0;
    eprintln!(
        "band {band} of {layers} layers: force {:.6e} ({force:.2e}), heat {:.6e} ({heat:.2e}), T profile {temperature:.2e} of dT; {} interface iterations; {coupled_cpu:.2} s CPU, speedup {:.2} ({:.2} with the calibration)",
        coupled.right_force_n,
        coupled.heat_flow_w,
        coupled.interface_iterations,
        full_cpu / coupled_cpu,
        full_cpu / (coupled_cpu + calibration_cpu)
    );
    Outcome {
        force,
        heat,
        temperature,
        full_cpu,
        coupled_cpu,
        calibration_cpu,
        iterations: coupled.interface_iterations,
    }
}

#[test]
#[ignore = "known failure (force error 4.4, heat 0.96 against the full bed: see the module comment); full size, ~1 min CPU; run with --ignored"]
fn band_over_rod_on_the_chapter6_bed() {
    let o = compare(2077, 0.4, 8, true, false);
    eprintln!("{o:?}");
    // the target
    assert!(o.force <= 1e-2 && o.heat <= 1e-2 && o.temperature <= 1e-2, "{o:?}");
}

#[test]
#[ignore = "known failure (see the module comment); full size, ~1 min CPU; run with --ignored"]
fn band_over_rod_on_the_chapter6_bed_support_free_sideways() {
    let o = compare(2077, 0.4, 8, true, true);
    eprintln!("{o:?}");
    // the target
    assert!(o.force <= 1e-2 && o.heat <= 1e-2 && o.temperature <= 1e-2, "{o:?}");
}

/// In CI: on a small deposit the band over the calibrated rod converges,
/// the calibration reproduces its sample and the column balances (asserted
/// in `compare`); the errors against the full bed are printed, not
/// asserted: they miss the 1% (module comment).
#[test]
fn band_over_rod_on_a_small_deposit() {
    let o = compare(300, 0.12, 6, false, false);
    eprintln!("{o:?}");
    assert!(o.iterations <= 20, "{o:?}");
}
