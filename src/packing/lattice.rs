//! Regular lattices of touching, identical spheres filling a box exactly:
//! the verification cases (a square lattice compressed along one axis is a
//! set of independent chains).

use super::Packing;
use crate::error::{Error, Result};
use crate::system::Vector;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LatticeKind {
    /// 2D, spacing 2R along x and y.
    Square,
    /// 2D triangular (hexagonal close-packed) rows, offset by R, rows sqrt(3) R apart.
    Hexagonal,
    /// 3D, spacing 2R along x, y, z.
    SimpleCubic,
    /// 3D face-centred cubic, cube edge 2 sqrt(2) R, 4 spheres per cell.
    Fcc,
}

impl LatticeKind {
    pub fn dimension(self) -> usize {
        match self {
            LatticeKind::Square | LatticeKind::Hexagonal => 2,
            LatticeKind::SimpleCubic | LatticeKind::Fcc => 3,
        }
    }
}

/// `counts[c]` spheres (or cells for fcc) along each axis, radius `r`.
/// Every sphere touches its lattice neighbours and the outer ones touch the box.
pub fn lattice<const D: usize>(kind: LatticeKind, counts: [usize; D], r: f64) -> Result<Packing<D>> {
    if kind.dimension() != D {
        return Err(Error::invalid(
            "lattice",
            format!("{kind:?} in {D}D"),
            "square/hexagonal in 2D, simple-cubic/fcc in 3D",
        ));
    }
    if counts.contains(&0) || counts.iter().product::<usize>() > 50_000_000 {
        return Err(Error::invalid("lattice counts", format!("{counts:?}"), "each >= 1, product <= 5e7"));
    }
    if !(r > 0.0 && r.is_finite()) {
        return Err(Error::invalid("radius_m", r, "finite, > 0"));
    }
    let mut positions = Vec::new();
    let mut box_size = Vector::<D>::zeros();
    match kind {
        LatticeKind::Square | LatticeKind::SimpleCubic => {
            let total: usize = counts.iter().product();
            for idx in 0..total {
                let mut rem = idx;
                let mut x = Vector::<D>::zeros();
                for c in 0..D {
                    x[c] = (2 * (rem % counts[c]) + 1) as f64 * r;
                    rem /= counts[c];
                }
                positions.push(x);
            }
            for c in 0..D {
                box_size[c] = 2.0 * r * counts[c] as f64;
            }
        }
        LatticeKind::Hexagonal => {
            // rows along x; odd rows shifted by R and one sphere shorter so the box is filled
            let h = 3f64.sqrt() * r;
            for j in 0..counts[1] {
                let shift = if j % 2 == 1 { r } else { 0.0 };
                let n_row = if j % 2 == 1 {
                    counts[0].saturating_sub(1).max(1)
                } else {
                    counts[0]
                };
                for i in 0..n_row {
                    let mut x = Vector::<D>::zeros();
                    x[0] = r + shift + 2.0 * r * i as f64;
                    x[1] = r + h * j as f64;
                    positions.push(x);
                }
            }
            box_size[0] = 2.0 * r * counts[0] as f64;
            box_size[1] = 2.0 * r + h * (counts[1] - 1) as f64;
        }
        LatticeKind::Fcc => {
            // cube edge a = 2 sqrt(2) R; sites at corners and face centres inside [R, L - R]
            let a = 2.0 * 2f64.sqrt() * r;
            let basis = [[0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.5, 0.0, 0.5], [0.0, 0.5, 0.5]];
            let lim: Vec<f64> = (0..D).map(|c| a * counts[c] as f64).collect();
            for k in 0..=counts[2] {
                for j in 0..=counts[1] {
                    for i in 0..=counts[0] {
                        for b in &basis {
                            let mut x = Vector::<D>::zeros();
                            let cell = [i, j, k];
                            let mut inside = true;
                            for c in 0..D {
                                x[c] = r + a * (cell[c] as f64 + b[c]);
                                if x[c] > lim[c] + r * (1.0 + 1e-12) {
                                    inside = false;
                                }
                            }
                            if inside {
                                positions.push(x);
                            }
                        }
                    }
                }
            }
            for c in 0..D {
                box_size[c] = lim[c] + 2.0 * r;
            }
        }
    }
    let n = positions.len();
    Ok(Packing {
        positions,
        radii: vec![r; n],
        materials: vec![0; n],
        box_size,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattices_touch_without_overlap_and_have_their_packing_fractions() {
        let sq = lattice::<2>(LatticeKind::Square, [10, 7], 1e-3).unwrap();
        assert_eq!(sq.len(), 70);
        // pi r^2 / (2r)^2 = pi/4 exactly
        assert!((sq.packing_fraction() - std::f64::consts::PI / 4.0).abs() < 1e-12);
        sq.validate().unwrap();
        let sc = lattice::<3>(LatticeKind::SimpleCubic, [4, 5, 6], 1e-3).unwrap();
        assert!((sc.packing_fraction() - std::f64::consts::PI / 6.0).abs() < 1e-12);
        sc.validate().unwrap();
        let hx = lattice::<2>(LatticeKind::Hexagonal, [8, 6], 1e-3).unwrap();
        hx.validate().unwrap();
        let fcc = lattice::<3>(LatticeKind::Fcc, [3, 3, 3], 1e-3).unwrap();
        fcc.validate().unwrap();
        // every interior fcc sphere has 12 touching neighbours
        let pairs = crate::neighbors::candidate_pairs(&fcc.positions, &fcc.radii, 1e-9);
        let mut deg = vec![0; fcc.len()];
        for (m, n) in pairs {
            deg[m] += 1;
            deg[n] += 1;
        }
        assert_eq!(*deg.iter().max().unwrap(), 12);
        assert!(lattice::<2>(LatticeKind::Fcc, [2, 2], 1e-3).is_err());
    }
}
