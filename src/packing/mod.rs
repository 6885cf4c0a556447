//! Packings: where the particles of a bed start. Seeded random packings by
//! ballistic deposition (2D and 3D) and regular lattices for verification.
//! A packing lives in the box [0, L_0] x ... x [0, L_{D-1}]; gravity during
//! deposition points along -e_{D-1} (y in 2D, z in 3D).

pub mod ballistic_deposition;
pub mod lattice;
pub mod rng;

use crate::error::{Error, Result};
use crate::system::Vector;
use rng::Pcg32;
use serde::{Deserialize, Serialize};

/// Particle centres, reference radii and material indices in a box.
#[derive(Debug, Clone, PartialEq)]
pub struct Packing<const D: usize> {
    pub positions: Vec<Vector<D>>,
    pub radii: Vec<f64>,
    pub materials: Vec<usize>,
    /// Box extent: the box is [0, box_size[c]] along each axis c.
    pub box_size: Vector<D>,
}

impl<const D: usize> Packing<D> {
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Area (2D: discs of the spheres' central sections) or volume (3D) fraction of the box.
    pub fn packing_fraction(&self) -> f64 {
        let box_measure: f64 = self.box_size.iter().product();
        let solid: f64 = self
            .radii
            .iter()
            .map(|r| match D {
                2 => std::f64::consts::PI * r * r,
                3 => 4.0 / 3.0 * std::f64::consts::PI * r * r * r,
                _ => 2.0 * r,
            })
            .sum();
        solid / box_measure
    }

    /// Largest overlap between two particles or a particle and the box, relative
    /// to the smaller radius, and where (O(N) with a cell list).
    pub fn worst_overlap(&self) -> (f64, String) {
        let mut worst = (0.0, String::new());
        let pairs = crate::neighbors::candidate_pairs(&self.positions, &self.radii, 0.0);
        for (m, n) in pairs {
            let g = self.radii[m] + self.radii[n] - (self.positions[n] - self.positions[m]).norm();
            let rel = g / self.radii[m].min(self.radii[n]);
            if rel > worst.0 {
                worst = (rel, format!("particles {m} and {n}"));
            }
        }
        for (i, (x, &r)) in self.positions.iter().zip(&self.radii).enumerate() {
            for c in 0..D {
                for (d, side) in [(r - x[c], "low"), (x[c] + r - self.box_size[c], "high")] {
                    if d / r > worst.0 {
                        worst = (d / r, format!("particle {i} and the {side} wall of axis {c}"));
                    }
                }
            }
        }
        worst
    }

    /// Rejects overlaps beyond round-off (1e-9 of a radius) and empty packings.
    pub fn validate(&self) -> Result<()> {
        if self.is_empty() {
            return Err(Error::invalid("particles", 0, "at least one particle"));
        }
        for (i, x) in self.positions.iter().enumerate() {
            if x.iter().any(|v| !v.is_finite()) || !(self.radii[i] > 0.0 && self.radii[i].is_finite()) {
                return Err(Error::invalid(
                    &format!("particle {i}"),
                    format!("{:?} r {}", x.as_slice(), self.radii[i]),
                    "finite position, radius > 0",
                ));
            }
            for c in 0..D {
                if x[c] < 0.0 || x[c] > self.box_size[c] {
                    return Err(Error::invalid(
                        &format!("particle {i} position[{c}]"),
                        x[c],
                        &format!("inside the box [0, {}]", self.box_size[c]),
                    ));
                }
            }
        }
        let (w, what) = self.worst_overlap();
        if w > OVERLAP_TOLERANCE {
            return Err(Error::invalid(
                &format!("initial overlap between {what}"),
                format!("{w:.3e} of a radius"),
                "<= 1e-9 of a radius (touching, not overlapping)",
            ));
        }
        Ok(())
    }

    /// The same packing with particles renumbered: new index k holds old `perm[k]`.
    pub fn permuted(&self, perm: &[usize]) -> Self {
        Packing {
            positions: perm.iter().map(|&i| self.positions[i]).collect(),
            radii: perm.iter().map(|&i| self.radii[i]).collect(),
            materials: perm.iter().map(|&i| self.materials[i]).collect(),
            box_size: self.box_size,
        }
    }
}

/// Overlap (relative to the smaller radius) above which a packing is rejected.
pub const OVERLAP_TOLERANCE: f64 = 1e-9;

/// Particle sizes of a random packing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SizeDistribution {
    /// Every particle of radius `radius_m`.
    Monodisperse { radius_m: f64 },
    /// `small_count` particles of `small_radius_m`, the rest of `large_radius_m`, in random order.
    Bidisperse {
        small_radius_m: f64,
        small_count: usize,
        large_radius_m: f64,
    },
    /// Radii drawn from a discrete distribution: `radii_m[i]` with probability `weights[i]` (normalised).
    Discrete { radii_m: Vec<f64>, weights: Vec<f64> },
    /// Radii uniform in [min_radius_m, max_radius_m].
    Uniform { min_radius_m: f64, max_radius_m: f64 },
}

impl SizeDistribution {
    pub fn validate(&self) -> Result<()> {
        let pos = |f: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(Error::invalid(f, v, "finite, > 0 m"))
            }
        };
        match self {
            SizeDistribution::Monodisperse { radius_m } => pos("radius_m", *radius_m),
            SizeDistribution::Bidisperse {
                small_radius_m,
                large_radius_m,
                ..
            } => {
                pos("small_radius_m", *small_radius_m)?;
                pos("large_radius_m", *large_radius_m)
            }
            SizeDistribution::Discrete { radii_m, weights } => {
                if radii_m.is_empty() || radii_m.len() != weights.len() {
                    return Err(Error::invalid("weights", weights.len(), "one weight per radius, at least one"));
                }
                for r in radii_m {
                    pos("radii_m", *r)?;
                }
                if weights.iter().any(|w| !(*w >= 0.0 && w.is_finite())) || weights.iter().sum::<f64>() <= 0.0 {
                    return Err(Error::invalid("weights", format!("{weights:?}"), "finite, >= 0, not all zero"));
                }
                Ok(())
            }
            SizeDistribution::Uniform {
                min_radius_m,
                max_radius_m,
            } => {
                pos("min_radius_m", *min_radius_m)?;
                pos("max_radius_m", *max_radius_m)?;
                if max_radius_m < min_radius_m {
                    return Err(Error::invalid("max_radius_m", max_radius_m, "at least min_radius_m"));
                }
                Ok(())
            }
        }
    }

    /// `n` radii in deposition order.
    pub fn draw(&self, n: usize, rng: &mut Pcg32) -> Vec<f64> {
        match self {
            SizeDistribution::Monodisperse { radius_m } => vec![*radius_m; n],
            SizeDistribution::Bidisperse {
                small_radius_m,
                small_count,
                large_radius_m,
            } => {
                let mut v: Vec<f64> = (0..n)
                    .map(|i| if i < *small_count { *small_radius_m } else { *large_radius_m })
                    .collect();
                rng.shuffle(&mut v);
                v
            }
            SizeDistribution::Discrete { radii_m, weights } => {
                let total: f64 = weights.iter().sum();
                (0..n)
                    .map(|_| {
                        let mut u = rng.uniform() * total;
                        for (r, w) in radii_m.iter().zip(weights) {
                            if u < *w {
                                return *r;
                            }
                            u -= w;
                        }
                        *radii_m.last().expect("validated non-empty")
                    })
                    .collect()
            }
            SizeDistribution::Uniform {
                min_radius_m,
                max_radius_m,
            } => (0..n)
                .map(|_| min_radius_m + (max_radius_m - min_radius_m) * rng.uniform())
                .collect(),
        }
    }

    pub fn max_radius(&self) -> f64 {
        match self {
            SizeDistribution::Monodisperse { radius_m } => *radius_m,
            SizeDistribution::Bidisperse {
                small_radius_m,
                large_radius_m,
                ..
            } => small_radius_m.max(*large_radius_m),
            SizeDistribution::Discrete { radii_m, .. } => radii_m.iter().copied().fold(0.0, f64::max),
            SizeDistribution::Uniform { max_radius_m, .. } => *max_radius_m,
        }
    }
}

/// Assigns materials by fraction: exactly round(f_i n) particles of material i
/// (the remainder to the last), in random order.
pub fn assign_materials(n: usize, fractions: &[f64], rng: &mut Pcg32) -> Vec<usize> {
    if fractions.len() <= 1 {
        return vec![0; n];
    }
    let total: f64 = fractions.iter().sum();
    let mut v = Vec::with_capacity(n);
    for (i, f) in fractions.iter().enumerate() {
        let count = if i + 1 == fractions.len() {
            n - v.len()
        } else {
            ((f / total) * n as f64).round() as usize
        };
        v.extend(std::iter::repeat_n(i, count.min(n - v.len())));
    }
    rng.shuffle(&mut v);
    v
}
