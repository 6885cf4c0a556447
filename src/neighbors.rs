//! Contact detection in O(N): a cell list. Space is cut into cubic cells of
//! edge >= the largest possible contact distance (2 R_max + margin); a pair
//! can only touch if its particles sit in the same or adjacent cells. The
//! particles are sorted by cell once (counting sort), and each particle
//! scans the 3^D cells around it as 3^(D-1) runs of that order (the three
//! cells along the first axis are adjacent in it), in parallel over blocks
//! of particles (rayon) for large beds. The result is deterministic: pairs
//! m < n, sorted.

use crate::system::Vector;
use rayon::prelude::*;

/// Below this many particles the serial loop is faster than rayon's fork/join.
const PARALLEL_MIN: usize = 20_000;

/// The contact of candidate pair (m, k) if it overlaps: the centre line
/// d = x_k - x_m, its length and the overlap r_m + r_k - |d| (> 0). None
/// for a pair apart or touching, and for coincident centres (no normal).
/// The relaxations' hot loops share it (FIRE, the overlap projection).
#[inline]
pub fn overlap_of<const D: usize>(positions: &[Vector<D>], radii: &[f64], m: usize, k: usize) -> Option<(Vector<D>, f64, f64)> {
    let d = positions[k] - positions[m];
    let reach = radii[m] + radii[k];
    let l2 = d.norm_squared();
    if l2 >= reach * reach || l2 == 0.0 {
        return None;
    }
    let len = l2.sqrt();
    Some((d, len, reach - len))
}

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
    let coords: Vec<[usize; D]> = positions.iter().map(coord).collect();
    let mut start = vec![0usize; n_cells + 1];
    for k in &coords {
        start[flat(k) + 1] += 1;
    }
    for i in 0..n_cells {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut order = vec![0usize; n];
    for (i, k) in coords.iter().enumerate() {
        let c = flat(k);
        order[fill[c]] = i;
        fill[c] += 1;
    }
    // the stencil: offsets -1, 0, +1 in every axis but the first; along
    // the first (the fastest in `flat`) the three cells are one run of
    // `order`
    let stencil: Vec<[isize; D]> = (0..3usize.pow(D as u32 - 1))
        .map(|off| {
            let mut o = [0isize; D];
            let mut rem = off;
            for c in o.iter_mut().skip(1) {
                *c = (rem % 3) as isize - 1;
                rem /= 3;
            }
            o
        })
        .collect();
    // appends the pairs (m, nn > m) of particles m in `range` to `out`, each
    // particle's sorted; one vector per block of particles rather than one
    // per particle
    let pairs_of = |range: std::ops::Range<usize>, out: &mut Vec<(usize, usize)>| {
        for m in range {
            let k = coords[m];
            let xm = positions[m];
            let first = out.len();
            'rows: for o in &stencil {
                let mut q = k;
                for c in 1..D {
                    let v = k[c] as isize + o[c];
                    if v < 0 || v >= dims[c] as isize {
                        continue 'rows;
                    }
                    q[c] = v as usize;
                }
                q[0] = k[0].saturating_sub(1);
                let lo = start[flat(&q)];
                q[0] = (k[0] + 1).min(dims[0] - 1);
                let hi = start[flat(&q) + 1];
                for &nn in &order[lo..hi] {
                    if nn <= m {
                        continue;
                    }
                    let reach = radii[m] + radii[nn] + margin;
                    if (positions[nn] - xm).norm_squared() < reach * reach {
                        out.push((m, nn));
                    }
                }
            }
            out[first..].sort_unstable();
        }
    };
    if n >= PARALLEL_MIN {
        const BLOCK: usize = 4096;
        let blocks: Vec<Vec<(usize, usize)>> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .map(|b| {
                let mut out = Vec::with_capacity(4 * BLOCK);
                pairs_of(b * BLOCK..((b + 1) * BLOCK).min(n), &mut out);
                out
            })
            .collect();
        blocks.concat()
    } else {
        let mut out = Vec::with_capacity(4 * n);
        pairs_of(0..n, &mut out);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::packing::rng::Pcg32;

    /// Every pair (m < k) within reach, by checking them all.
    fn brute_force<const D: usize>(pos: &[Vector<D>], radii: &[f64], margin: f64) -> Vec<(usize, usize)> {
        let n = pos.len();
        (0..n)
            .flat_map(|m| (m + 1..n).map(move |k| (m, k)))
            .filter(|&(m, k)| (pos[k] - pos[m]).norm() < radii[m] + radii[k] + margin)
            .collect()
    }

    #[test]
    fn cell_list_equals_brute_force() {
        let mut rng = Pcg32::new(3);
        for &n in &[2usize, 50, 700] {
            let pos: Vec<Vector<3>> = (0..n)
                .map(|_| Vector::<3>::new(rng.uniform(), rng.uniform(), 0.3 * rng.uniform()))
                .collect();
            let radii: Vec<f64> = (0..n).map(|_| 0.02 + 0.03 * rng.uniform()).collect();
            assert_eq!(candidate_pairs(&pos, &radii, 0.01), brute_force(&pos, &radii, 0.01));
        }
    }

    #[test]
    fn cell_list_equals_brute_force_in_2d_and_one_cell_wide() {
        let mut rng = Pcg32::new(5);
        // a bed, and a column one cell wide (the runs clipped at both ends)
        for (n, w) in [(900usize, 1.0), (200, 0.05)] {
            let pos: Vec<Vector<2>> = (0..n).map(|_| Vector::<2>::new(w * rng.uniform(), rng.uniform())).collect();
            let radii: Vec<f64> = (0..n).map(|_| 0.005 + 0.015 * rng.uniform()).collect();
            let want = brute_force(&pos, &radii, 0.002);
            assert!(!want.is_empty());
            assert_eq!(candidate_pairs(&pos, &radii, 0.002), want);
        }
    }
}

/// Candidate pairs kept for particles that move (a Verlet list): built with
/// a margin, and rebuilt once a particle has moved half of it since the
/// last build, so that no pair can come into contact unlisted. With
/// planes (walls: unit normal n into the bed, offset c, a particle clear
/// of the plane when n.x - c >= r), the particles within the margin of
/// each are kept the same way, so that a wall's contacts cost what they
/// touch rather than a pass over the bed.
#[derive(Debug, Clone)]
pub struct MovingPairs<const D: usize> {
    pub pairs: Vec<(usize, usize)>,
    pub margin: f64,
    /// Per plane, the particles within the margin of it, ascending.
    pub near_planes: Vec<Vec<usize>>,
    planes: Vec<(Vector<D>, f64)>,
    anchor: Vec<Vector<D>>,
}

impl<const D: usize> MovingPairs<D> {
    pub fn new(positions: &[Vector<D>], radii: &[f64], margin: f64) -> Self {
        Self::with_planes(positions, radii, margin, Vec::new())
    }

    pub fn with_planes(positions: &[Vector<D>], radii: &[f64], margin: f64, planes: Vec<(Vector<D>, f64)>) -> Self {
        let mut list = MovingPairs {
            pairs: candidate_pairs(positions, radii, margin),
            margin,
            near_planes: Vec::new(),
            planes,
            anchor: positions.to_vec(),
        };
        list.near_planes = list.near(positions, radii);
        list
    }

    fn near(&self, positions: &[Vector<D>], radii: &[f64]) -> Vec<Vec<usize>> {
        self.planes
            .iter()
            .map(|(normal, offset)| {
                (0..positions.len())
                    .filter(|&i| normal.dot(&positions[i]) - offset < radii[i] + self.margin)
                    .collect()
            })
            .collect()
    }

    /// Rebuilds the pairs (and the particles near the planes) if a particle
    /// has moved half the margin; returns whether it did.
    pub fn refresh(&mut self, positions: &[Vector<D>], radii: &[f64]) -> bool {
        let limit = 0.25 * self.margin * self.margin;
        if !positions.iter().zip(&self.anchor).any(|(x, a)| (x - a).norm_squared() > limit) {
            return false;
        }
        self.pairs = candidate_pairs(positions, radii, self.margin);
        self.near_planes = self.near(positions, radii);
        self.anchor.copy_from_slice(positions);
        true
    }
}
