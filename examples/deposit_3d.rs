//! Times the ballistic deposition of a 3D cube (the chapter 6 report's
//! floor for N spheres of 4 mm): `cargo run --release --example deposit_3d -- N`.

use hotpress::bench::thread_cpu_s;
use hotpress::packing::ballistic_deposition::{deposit, DepositionSpec};
use hotpress::packing::SizeDistribution;
use hotpress::report::chapter6::cube_side;

fn main() {
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).expect("usage: deposit_3d N");
    let side = cube_side(n);
    let c0 = thread_cpu_s();
    let p = deposit::<3>(&DepositionSpec {
        count: n,
        width_m: vec![side, side],
        sizes: SizeDistribution::Monodisperse { radius_m: 4e-3 },
        material_fractions: vec![],
        seed: 1,
    })
    .expect("deposit");
    let mean_z = p.positions.iter().map(|x| x[2]).sum::<f64>() / n as f64;
    // the packing fraction below half the height (away from the rough top)
    let half = 0.5 * p.positions.iter().map(|x| x[2]).fold(0.0, f64::max);
    let below = p.positions.iter().filter(|x| x[2] < half).count() as f64;
    println!(
        "mean z {mean_z:.5} m, phi below {half:.4} m: {:.4}",
        below * 4.0 / 3.0 * std::f64::consts::PI * 4e-3f64.powi(3) / (side * side * half)
    );
    // a checksum: the same deposit gives the same sum to the last bit
    let sum: f64 = p.positions.iter().map(|x| x[0] + x[1] + x[2]).sum();
    println!("sum of the coordinates {sum:.17e}");
    let top = p.positions.iter().map(|x| x[2]).fold(0.0, f64::max);
    println!(
        "{n} spheres on a floor of {side:.4} m: {:.2} s CPU, top centre at {top:.4} m",
        thread_cpu_s() - c0
    );
}
