//! Sequential against parallel numeric Cholesky factorisations of 3D
//! contact-network Hessians (3x3 blocks, a jittered cubic lattice of s^3
//! particles with ~10 neighbours each, stiffness along each centre line):
//! the measurements behind `sparse_cholesky::PARALLEL_FROM_LEN`, and a
//! check that both give the same factor bit for bit.
//!
//!     cargo run --release --example cholesky_parallel -- [s ...]   (default 10 13 16 18 22)

use hotpress::linear::{LinearSystem, SparseCholesky};
use hotpress::packing::rng::Pcg32;

/// Particles of a jittered s x s x s lattice and their neighbour pairs.
fn network(s: usize) -> (Vec<[f64; 3]>, Vec<(usize, usize)>) {
    let mut rng = Pcg32::new(7);
    let mut x = Vec::with_capacity(s * s * s);
    for i in 0..s {
        for j in 0..s {
            for k in 0..s {
                x.push([
                    i as f64 + 0.3 * rng.uniform(),
                    j as f64 + 0.3 * rng.uniform(),
                    k as f64 + 0.3 * rng.uniform(),
                ]);
            }
        }
    }
    let id = |i: usize, j: usize, k: usize| (i * s + j) * s + k;
    let mut pairs = Vec::new();
    for i in 0..s {
        for j in 0..s {
            for k in 0..s {
                for (di, dj, dk) in [
                    (1i64, 0i64, 0i64),
                    (0, 1, 0),
                    (0, 0, 1),
                    (1, 1, 0),
                    (1, 0, 1),
                    (0, 1, 1),
                    (1, -1, 0),
                ] {
                    let (a, b, c) = (i as i64 + di, j as i64 + dj, k as i64 + dk);
                    let inside = |v: i64| (0..s as i64).contains(&v);
                    if inside(a) && inside(b) && inside(c) && (di + dj + dk == 1 || rng.uniform() < 0.5) {
                        pairs.push((id(i, j, k), id(a as usize, b as usize, c as usize)));
                    }
                }
            }
        }
    }
    (x, pairs)
}

/// Factorises the network's damped Hessian; (median wall time of 3, the solution of H x = 1).
fn run(x: &[[f64; 3]], pairs: &[(usize, usize)], parallel_from_len: usize) -> (f64, Vec<f64>, usize) {
    let n = x.len();
    let mut ch = SparseCholesky::<3>::new();
    ch.parallel_from_len = parallel_from_len;
    ch.set_pattern(n, pairs.iter().copied());
    let mut times = Vec::new();
    for _ in 0..3 {
        ch.reset(3 * n);
        for &(m, q) in pairs {
            let d: Vec<f64> = (0..3).map(|t| x[q][t] - x[m][t]).collect();
            let l = d.iter().map(|v| v * v).sum::<f64>().sqrt();
            let mut b = [0.0; 9];
            for r in 0..3 {
                for c in 0..3 {
                    b[r * 3 + c] = d[r] * d[c] / (l * l) + if r == c { 0.01 } else { 0.0 };
                }
            }
            let nb = b.map(|v| -v);
            ch.add_block(m, m, 3, &b);
            ch.add_block(q, q, 3, &b);
            ch.add_block(m, q, 3, &nb);
            ch.add_block(q, m, 3, &nb);
        }
        for i in 0..3 * n {
            ch.add(i, i, 1e-3);
        }
        let t = std::time::Instant::now();
        ch.factorize().expect("positive definite");
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let mut b = vec![1.0; 3 * n];
    ch.solve(&mut b);
    (times[1], b, ch.factor_len())
}

fn main() {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("s: particles per edge"))
        .collect();
    let sizes = if sizes.is_empty() { vec![10, 13, 16, 18, 22] } else { sizes };
    println!("rayon threads: {}", rayon::current_num_threads());
    println!("| particles | unknowns | factor entries | sequential (s) | parallel (s) | same factor |");
    println!("|---:|---:|---:|---:|---:|---|");
    for s in sizes {
        let (x, pairs) = network(s);
        let (seq, a, len) = run(&x, &pairs, usize::MAX);
        let (par, b, _) = run(&x, &pairs, 0);
        let same = a.iter().zip(&b).all(|(p, q)| p.to_bits() == q.to_bits());
        println!("| {} | {} | {len} | {seq:.3} | {par:.3} | {same} |", x.len(), 3 * x.len());
    }
}
