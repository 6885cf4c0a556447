//! Contact detection in O(N): a cell list. Space is cut into cubic cells of
//! edge >= the largest possible contact distance (2 R_max + margin); a pair
//! can only touch if its particles sit in the same or adjacent cells. The
//! particles are sorted by cell once (counting sort), and each particle
//! scans the 3^D cells around it, in parallel over particles (rayon) for
//! large beds. The result is deterministic: pairs m < n, sorted.

use crate::system::Vector;
use rayon::prelude::*;

/// Below this many particles the serial loop is faster than rayon's fork/join.
const PARALLEL_MIN: usize = 20_000;

/// Every pair (m < n) with |x_m - x_n| < r_m + r_n + margin, sorted.
pub fn candidate_pairs<const D: usize>(positions: &[Vector<D>], radii: &[f64], margin: f64) -> Vec<(usize, usize)> {
    let n = positions.len();
    if n < 2 {
        return Vec::new();
    }
    let r_max = radii.iter().copied().fold(0.0, f64::max);
    let cell = (2.0 * r_max + margin).max(f64::MIN_POSITIVE);
    let mut lo = Vector::<D>::repeat(f64::INFINITY);
    let mut hi = Vector::<D>::repeat(f64::NEG_INFINITY);
    for x in positions {
        for c in 0..D {
            lo[c] = lo[c].min(x[c]);
            hi[c] = hi[c].max(x[c]);
        }
    }
    // dims capped so the grid never exceeds ~4 N cells (sparse beds)
    let mut dims = [1usize; D];
    for c in 0..D {
        dims[c] = (((hi[c] - lo[c]) / cell).floor() as usize + 1).max(1);
    }
    let mut cell_size = Vector::<D>::repeat(cell);
    while dims.iter().product::<usize>() > 4 * n + 64 {
        for c in 0..D {
            cell_size[c] *= 1.5;
            dims[c] = (((hi[c] - lo[c]) / cell_size[c]).floor() as usize + 1).max(1);
        }
    }
    let coord = |x: &Vector<D>| -> [usize; D] {
        let mut k = [0usize; D];
        for c in 0..D {
            k[c] = (((x[c] - lo[c]) / cell_size[c]) as usize).min(dims[c] - 1);
        }
        k
    };
    let flat = |k: &[usize; D]| -> usize {
        let mut f = 0;
        for c in (0..D).rev() {
            f = f * dims[c] + k[c];
        }
        f
    };
    let n_cells: usize = dims.iter().product();
    let cells: Vec<usize> = positions.iter().map(|x| flat(&coord(x))).collect();
    let mut start = vec![0usize; n_cells + 1];
    for &c in &cells {
        start[c + 1] += 1;
    }
    for i in 0..n_cells {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut order = vec![0usize; n];
    for (i, &c) in cells.iter().enumerate() {
        order[fill[c]] = i;
        fill[c] += 1;
    }
    let neighbours_of = |m: usize| -> Vec<(usize, usize)> {
        let k = coord(&positions[m]);
        let mut out = Vec::new();
        let n_off = 3usize.pow(D as u32);
        for off in 0..n_off {
            let mut q = [0usize; D];
            let mut rem = off;
            let mut ok = true;
            for c in 0..D {
                let d = (rem % 3) as isize - 1;
                rem /= 3;
                let v = k[c] as isize + d;
                if v < 0 || v >= dims[c] as isize {
                    ok = false;
                    break;
                }
                q[c] = v as usize;
            }
            if !ok {
                continue;
            }
            let f = flat(&q);
            for &nn in &order[start[f]..start[f + 1]] {
                if nn <= m {
                    continue;
                }
                let reach = radii[m] + radii[nn] + margin;
                if (positions[nn] - positions[m]).norm_squared() < reach * reach {
                    out.push((m, nn));
                }
            }
        }
        out.sort_unstable();
        out
    };
    if n >= PARALLEL_MIN {
        (0..n).into_par_iter().flat_map_iter(neighbours_of).collect()
    } else {
        (0..n).flat_map(neighbours_of).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::packing::rng::Pcg32;

    #[test]
    fn cell_list_equals_brute_force() {
        let mut rng = Pcg32::new(3);
        for &n in &[2usize, 50, 700] {
            let pos: Vec<Vector<3>> = (0..n)
                .map(|_| Vector::<3>::new(rng.uniform(), rng.uniform(), 0.3 * rng.uniform()))
                .collect();
            let radii: Vec<f64> = (0..n).map(|_| 0.02 + 0.03 * rng.uniform()).collect();
            let got = candidate_pairs(&pos, &radii, 0.01);
            let mut want = Vec::new();
            for m in 0..n {
                for k in m + 1..n {
                    if (pos[k] - pos[m]).norm() < radii[m] + radii[k] + 0.01 {
                        want.push((m, k));
                    }
                }
            }
            assert_eq!(got, want);
        }
    }
}

/// Candidate pairs kept for particles that move (a Verlet list): built with
/// a margin, and rebuilt once a particle has moved half of it since the
/// last build, so that no pair can come into contact unlisted.
#[derive(Debug, Clone)]
pub struct MovingPairs<const D: usize> {
    pub pairs: Vec<(usize, usize)>,
    pub margin: f64,
    anchor: Vec<Vector<D>>,
}

impl<const D: usize> MovingPairs<D> {
    pub fn new(positions: &[Vector<D>], radii: &[f64], margin: f64) -> Self {
        MovingPairs {
            pairs: candidate_pairs(positions, radii, margin),
            margin,
            anchor: positions.to_vec(),
        }
    }

    /// Rebuilds the pairs if a particle has moved half the margin; returns
    /// whether it did.
    pub fn refresh(&mut self, positions: &[Vector<D>], radii: &[f64]) -> bool {
        let limit = 0.25 * self.margin * self.margin;
        if !positions.iter().zip(&self.anchor).any(|(x, a)| (x - a).norm_squared() > limit) {
            return false;
        }
        self.pairs = candidate_pairs(positions, radii, self.margin);
        self.anchor.copy_from_slice(positions);
        true
    }
}
