//! Benchmark entry for `hotpress bench`: whole load paths of beds, timed,
//! with the process's peak resident memory (VmHWM, Linux) after each case.
//! Not a test: nothing here asserts on time.

use super::boundary::BoundaryCondition;
use super::{wall_names, Bed, BedSetup, IncrementReport};
pub use crate::bench::BenchRow;
use crate::material::Material;
use crate::packing::ballistic_deposition::{deposit, DepositionSpec};
use crate::packing::SizeDistribution;
use crate::system::Laws;

/// Peak resident set size of this process (Linux /proc), bytes.
pub fn peak_memory() -> Option<u64> {
    crate::bench::memory::peak_rss_bytes()
}

/// One load path: deposit `n` particles (D = 2 or 3), compress the top wall
/// to `eps` in `steps` increments with it heated to 493 K (boundary condition 1).
/// Returns (seconds for the load path, deposition excluded; note).
pub fn load_path<const D: usize>(n: usize, sizes: SizeDistribution, width: f64, eps: f64, steps: usize, t_hot: f64) -> (f64, String) {
    let (t, _, note) = load_path_timed::<D>(n, sizes, width, eps, steps, t_hot);
    (t, note)
}

/// [`load_path`] with the CPU time of the calling thread too: (wall s, CPU s, note).
pub fn load_path_timed<const D: usize>(
    n: usize,
    sizes: SizeDistribution,
    width: f64,
    eps: f64,
    steps: usize,
    t_hot: f64,
) -> (f64, f64, String) {
    let path = PathSpec {
        n,
        sizes,
        width,
        eps,
        steps,
        t_hot,
    };
    load_path_with::<D>(&path, &|_| {}, &mut |_, _, _| {})
}

/// The bench's bed on a packing: SS304, the top wall held at a temperature
/// and the bottom (`BoundaryCondition::TopHot`, h_w 1e7), the sides
/// insulated; with the box size the wall loads are made from.
pub fn bench_bed<const D: usize>(packing: crate::packing::Packing<D>) -> crate::error::Result<(Bed<D>, Vec<f64>)> {
    let size: Vec<f64> = packing.box_size.iter().copied().collect();
    let bed = Bed::<D>::new(BedSetup {
        packing,
        materials: vec![Material::ss304()],
        wall_names: wall_names(D),
        wall_thermal: BoundaryCondition::TopHot.thermal(D, 1e7),
        laws: Laws::default(),
    })?;
    Ok((bed, size))
}

/// The bench's load path: `n` particles of `sizes` deposited on a floor
/// `width` wide, the top wall moved to `eps` in `steps` increments while
/// it heats to `t_hot`.
#[derive(Debug, Clone)]
pub struct PathSpec {
    pub n: usize,
    pub sizes: SizeDistribution,
    pub width: f64,
    pub eps: f64,
    pub steps: usize,
    pub t_hot: f64,
}

/// [`load_path_timed`] with the bed's solver options set by `tune` before
/// the path (to compare step solvers and relaxations:
/// `examples/bed_step_solver.rs`); `progress` is called after
/// each load step with its number, its reports and the path's CPU so far
/// (long runs show where they are).
pub fn load_path_with<const D: usize>(
    path: &PathSpec,
    tune: &dyn Fn(&mut Bed<D>),
    progress: &mut dyn FnMut(usize, &[IncrementReport], f64),
) -> (f64, f64, String) {
    let PathSpec {
        n,
        ref sizes,
        width,
        eps,
        steps,
        t_hot,
    } = *path;
    let widths = vec![width; D - 1];
    // the deposition is timed apart: it is not part of the load path, but
    // it was what kept the 3D 1e4 bed from finishing (docs/performance.md)
    let c_dep = crate::bench::thread_cpu_s();
    let p = match deposit::<D>(&DepositionSpec {
        count: n,
        width_m: widths,
        sizes: sizes.clone(),
        material_fractions: vec![],
        seed: 1,
    }) {
        Ok(p) => p,
        Err(e) => return (f64::NAN, f64::NAN, format!("deposition failed: {e}")),
    };
    let deposition_cpu = crate::bench::thread_cpu_s() - c_dep;
    let bc = BoundaryCondition::TopHot;
    let (mut bed, size) = match bench_bed::<D>(p) {
        Ok(b) => b,
        Err(e) => return (f64::NAN, f64::NAN, format!("{e}")),
    };
    tune(&mut bed);
    let t0 = std::time::Instant::now();
    let c0 = crate::bench::thread_cpu_s();
    let mut newton = 0;
    let mut fire = 0;
    let (mut tr, mut fact) = (0usize, 0usize);
    let (mut cg_steps, mut cg_its, mut cg_fallbacks, mut cg_truncated) = (0usize, 0usize, 0usize, 0usize);
    let mut factor_len = 0usize;
    // overlap projections: sweeps, and how many ended unjammed of how many tried
    let (mut sweeps, mut projected, mut projections) = (0usize, 0usize, 0usize);
    for k in 1..=steps {
        let f = k as f64 / steps as f64;
        match bed.advance(&bc.loads(&size, eps * f, 293.0, 293.0 + (t_hot - 293.0) * f), 1, 8) {
            Ok(r) => {
                newton += r.iter().map(|x| x.newton_iterations).sum::<usize>();
                fire += r.iter().map(|x| x.fire.iterations).sum::<usize>();
                tr += r.iter().filter_map(|x| x.trust_region.map(|t| t.iterations)).sum::<usize>();
                fact += r.iter().filter_map(|x| x.trust_region.map(|t| t.factorizations)).sum::<usize>();
                for t in r.iter().filter_map(|x| x.trust_region) {
                    cg_steps += t.iterative_steps;
                    cg_its += t.cg_iterations;
                    cg_fallbacks += t.cg_fallbacks;
                    cg_truncated += t.truncated_steps;
                }
                for p in r.iter().filter_map(|x| x.projection) {
                    sweeps += p.sweeps;
                    projections += 1;
                    projected += p.converged as usize;
                }
                factor_len = factor_len.max(bed.mech_lu.factor_len());
                progress(k, &r, crate::bench::thread_cpu_s() - c0);
            }
            Err(e) => {
                return (
                    t0.elapsed().as_secs_f64(),
                    crate::bench::thread_cpu_s() - c0,
                    format!("failed at step {k}: {e}"),
                )
            }
        }
    }
    let t = t0.elapsed().as_secs_f64();
    let cpu = crate::bench::thread_cpu_s() - c0;
    let krylov = bed.jac.krylov_counts();
    (
        t,
        cpu,
        format!(
            "jammed {}, rattlers {}, {} Newton, {} projection sweeps ({} of {} increments projected unjammed), \
             {} trust-region and {} FIRE iterations, {} factorisations, \
             {} CG steps ({} CG iterations, {} fallbacks to the Cholesky{}); \
             Cholesky: {} symbolic ({:.2} s CPU), numeric {:.2} s CPU, nnz(H) {}, nnz(L) up to {}; \
             coupled Newton steps: {} by GMRES ({} iterations), {} LU factorisations{}; deposition {:.2} s CPU (not in the times)",
            bed.jammed,
            bed.rattler.iter().filter(|&&r| r).count(),
            newton,
            sweeps,
            projected,
            projections,
            tr,
            fire,
            fact,
            cg_steps,
            cg_its,
            cg_fallbacks,
            if cg_truncated > 0 {
                format!(", {cg_truncated} truncated")
            } else {
                String::new()
            },
            bed.mech_lu.symbolic_count,
            bed.mech_lu.symbolic_cpu_s,
            bed.mech_lu.numeric_cpu_s,
            bed.mech_lu.nnz(),
            factor_len,
            krylov.0,
            krylov.1,
            krylov.2,
            if krylov.3 > 0 {
                format!(", {} mechanical Cholesky after IC(0)", krylov.3)
            } else {
                String::new()
            },
            deposition_cpu
        ),
    )
}

/// Floor width of the bench's polydisperse beds (R 3-5 mm, mean 4 mm): a
/// square-ish 2D box at area fraction ~0.73, a cube-ish 3D box at ~0.55.
pub fn poly_box_width(d: usize, n: usize) -> f64 {
    use std::f64::consts::PI;
    if d == 2 {
        (n as f64 * PI * 16e-6 / 0.73).sqrt()
    } else {
        (n as f64 * 4.0 / 3.0 * PI * 64e-9 / 0.55).cbrt()
    }
}

/// The bench's polydisperse deposit of `n` particles (R uniform 3-5 mm,
/// seed 1) in its box (`poly_box_width`), as the examples that study FIRE
/// on fixed increments start from.
pub fn poly_deposit<const D: usize>(n: usize) -> crate::error::Result<crate::packing::Packing<D>> {
    deposit::<D>(&DepositionSpec {
        count: n,
        width_m: vec![poly_box_width(D, n); D - 1],
        sizes: SizeDistribution::Uniform {
            min_radius_m: 3e-3,
            max_radius_m: 5e-3,
        },
        material_fractions: vec![],
        seed: 1,
    })
}

/// The bed benchmark rows: the chapter 6 primary bed (2077 SS304 discs,
/// R = 4 mm, 0.4 m box) along its thermo-mechanical path (8% in 8
/// increments with the top wall ramping to 493 K, and on to 18% in 18,
/// through jamming at ~17%); then 2D polydisperse (R uniform 3-5 mm) beds of
/// the given sizes in a square-ish box, compacted 12% with the top wall at
/// 493 K; 3D sizes the same in a cube-ish box. `repeats` runs per case; CPU
/// time is that of the calling thread (faer and the cell list may use rayon
/// threads beyond it: wall time shows that).
pub fn rows(sizes_2d: &[usize], sizes_3d: &[usize], repeats: usize) -> Vec<BenchRow> {
    let mut out = Vec::new();
    let poly = SizeDistribution::Uniform {
        min_radius_m: 3e-3,
        max_radius_m: 5e-3,
    };
    let mut bench = |case: &str, n: usize, f: &dyn Fn() -> (f64, f64, String)| {
        crate::bench::memory::reset_peak();
        let (mut wall, mut cpu) = (Vec::new(), Vec::new());
        let mut note = String::new();
        for _ in 0..repeats.max(1) {
            let (w, c, m) = f();
            wall.push(w);
            cpu.push(c);
            note = m;
        }
        wall.sort_by(|a, b| a.total_cmp(b));
        cpu.sort_by(|a, b| a.total_cmp(b));
        out.push(BenchRow {
            case: case.into(),
            size: n,
            median_s: wall[wall.len() / 2],
            min_s: wall[0],
            max_s: wall[wall.len() - 1],
            cpu_median_s: cpu[cpu.len() / 2],
            peak_memory_bytes: peak_memory(),
            iterations: wall.len(),
            baseline: String::new(),
            ratio: None,
            note,
        });
    };
    let mono = SizeDistribution::Monodisperse { radius_m: 4e-3 };
    bench("bed2077_primary_8pct_493K", 2077, &|| {
        load_path_timed::<2>(2077, mono.clone(), 0.4, 0.08, 8, 493.0)
    });
    bench("bed2077_primary_18pct_493K", 2077, &|| {
        load_path_timed::<2>(2077, mono.clone(), 0.4, 0.18, 18, 493.0)
    });
    for &n in sizes_2d {
        let w = poly_box_width(2, n);
        bench("bed2d_poly_load_path", n, &|| {
            load_path_timed::<2>(n, poly.clone(), w, 0.12, 12, 493.0)
        });
    }
    for &n in sizes_3d {
        let w = poly_box_width(3, n);
        bench("bed3d_poly_load_path", n, &|| {
            load_path_timed::<3>(n, poly.clone(), w, 0.12, 12, 493.0)
        });
    }
    out
}
