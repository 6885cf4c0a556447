//! Benchmark entry for `hotpress bench`: whole load paths of beds, timed,
//! with the process's peak resident memory (VmHWM, Linux) after each case.
//! Not a test: nothing here asserts on time.

use super::boundary::BoundaryCondition;
use super::{wall_names, Bed, BedSetup};
use crate::material::Material;
use crate::packing::ballistic_deposition::{deposit, DepositionSpec};
use crate::packing::SizeDistribution;
use crate::system::Laws;
use serde::Serialize;

#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    pub case: String,
    pub size: usize,
    pub median_s: f64,
    pub min_s: f64,
    pub max_s: f64,
    /// Peak resident memory of the process so far (bytes), if measurable.
    pub peak_memory_bytes: Option<u64>,
    pub iterations: usize,
    pub note: String,
}

/// Peak resident set size of this process (Linux /proc), bytes.
pub fn peak_memory() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// One load path: deposit `n` particles (D = 2 or 3), compress the top wall
/// to `eps` in `steps` increments with it heated to 493 K (boundary condition 1).
/// Returns (seconds for the load path, deposition excluded; note).
pub fn load_path<const D: usize>(n: usize, sizes: SizeDistribution, width: f64, eps: f64, steps: usize, t_hot: f64) -> (f64, String) {
    let widths = vec![width; D - 1];
    let p = match deposit::<D>(&DepositionSpec {
        count: n,
        width_m: widths,
        sizes,
        material_fractions: vec![],
        seed: 1,
    }) {
        Ok(p) => p,
        Err(e) => return (f64::NAN, format!("deposition failed: {e}")),
    };
    let size: Vec<f64> = p.box_size.iter().copied().collect();
    let bc = BoundaryCondition::TopHot;
    let mut bed = match Bed::<D>::new(BedSetup {
        packing: p,
        materials: vec![Material::ss304()],
        wall_names: wall_names(D),
        wall_thermal: bc.thermal(D, 1e7),
        laws: Laws::default(),
    }) {
        Ok(b) => b,
        Err(e) => return (f64::NAN, format!("{e}")),
    };
    let t0 = std::time::Instant::now();
    let mut newton = 0;
    let mut fire = 0;
    for k in 1..=steps {
        let f = k as f64 / steps as f64;
        match bed.advance(&bc.loads(&size, eps * f, 293.0, 293.0 + (t_hot - 293.0) * f), 1, 8) {
            Ok(r) => {
                newton += r.iter().map(|x| x.newton_iterations).sum::<usize>();
                fire += r.iter().map(|x| x.fire.iterations).sum::<usize>();
            }
            Err(e) => return (t0.elapsed().as_secs_f64(), format!("failed at step {k}: {e}")),
        }
    }
    let t = t0.elapsed().as_secs_f64();
    (
        t,
        format!(
            "jammed {}, rattlers {}, {} Newton and {} FIRE iterations",
            bed.jammed,
            bed.rattler.iter().filter(|&&r| r).count(),
            newton,
            fire
        ),
    )
}

/// The bed benchmark rows: 2D polydisperse (R uniform 3-5 mm) beds of the
/// given sizes in a square-ish box, compacted 12% with the top wall at 493 K;
/// 3D sizes the same in a cube-ish box. `repeats` runs per case.
pub fn rows(sizes_2d: &[usize], sizes_3d: &[usize], repeats: usize) -> Vec<BenchRow> {
    let mut out = Vec::new();
    let poly = SizeDistribution::Uniform {
        min_radius_m: 3e-3,
        max_radius_m: 5e-3,
    };
    let mut bench = |case: &str, n: usize, f: &dyn Fn() -> (f64, String)| {
        let mut ts = Vec::new();
        let mut note = String::new();
        for _ in 0..repeats.max(1) {
            let (t, n) = f();
            ts.push(t);
            note = n;
        }
        ts.sort_by(|a, b| a.total_cmp(b));
        out.push(BenchRow {
            case: case.into(),
            size: n,
            median_s: ts[ts.len() / 2],
            min_s: ts[0],
            max_s: ts[ts.len() - 1],
            peak_memory_bytes: peak_memory(),
            iterations: ts.len(),
            note,
        });
    };
    for &n in sizes_2d {
        // area fraction ~0.73 over a square box: width ~ sqrt(n pi r^2 / 0.73)
        let w = (n as f64 * std::f64::consts::PI * 16e-6 / 0.73).sqrt();
        bench("bed2d_poly_load_path", n, &|| load_path::<2>(n, poly.clone(), w, 0.12, 12, 493.0));
    }
    for &n in sizes_3d {
        let w = (n as f64 * 4.0 / 3.0 * std::f64::consts::PI * 64e-9 / 0.55).cbrt();
        bench("bed3d_poly_load_path", n, &|| load_path::<3>(n, poly.clone(), w, 0.12, 12, 493.0));
    }
    out
}
