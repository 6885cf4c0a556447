//! Driven particles: a set of particles whose position is their reference
//! position plus a prescribed rigid translation and whose temperature is
//! prescribed, held out of the bed's unknowns like a wall's degrees of
//! freedom. Their contacts with free particles are ordinary pair contacts
//! (Hertz force, conduction 2 a k dT, eqs. 2.4 and 2.10); contacts between
//! two driven particles are left out (their overlap is fixed: they carry
//! nothing the free particles feel).
//!
//! The prescription rides one box wall's load, so that the load path's
//! interpolation, rollback and the heat path's choice need nothing new: the
//! translation is the wall's displacement along its normal (into the box)
//! and the temperature is the wall's. That wall is meant to be out of reach
//! of the particles (a dummy below the driven layer); its load is the
//! driven layer's.
//!
//! The multiscale band (src/multiscale/bed_band.rs) drives its support layer
//! (the discs just below the cut) with the rod's top end: the interface
//! force and heat flow are `interface_totals`.
//!
//! The trust-region relaxation has no notion of held particles, so a bed
//! with driven particles relaxes with FIRE (which holds them fixed).

use super::Bed;
use crate::assembly::{self, ContactKind, ContactRecord};
use crate::error::{Error, Result};
use crate::system::{ParticleSystem, Vector, WallLoad};

/// Which particles are driven, and by which wall's load.
#[derive(Debug, Clone, Default)]
pub struct Driven {
    /// One flag per particle (empty: none driven).
    pub flag: Vec<bool>,
    /// The wall whose load is the driven particles' (translation along its normal, temperature).
    pub wall: usize,
    /// Hold only the coordinate along the wall's normal (and the
    /// temperature): the others are free unknowns, so that a driven layer
    /// does not forbid its discs the sideways relaxation of a random bed.
    pub lateral_free: bool,
    /// The axis of the wall's normal.
    pub axis: usize,
}

impl Driven {
    pub fn is_empty(&self) -> bool {
        !self.flag.iter().any(|&f| f)
    }

    #[inline]
    pub fn is(&self, i: usize) -> bool {
        self.flag.get(i).copied().unwrap_or(false)
    }

    /// A flag per particle (all false when none are driven).
    pub fn mask(&self, n: usize) -> Vec<bool> {
        (0..n).map(|i| self.is(i)).collect()
    }

    /// Whether coordinate `c` of particle `i` is held (its temperature is, when driven).
    #[inline]
    pub fn holds(&self, i: usize, c: usize) -> bool {
        self.is(i) && (!self.lateral_free || c == self.axis)
    }

    /// Whether the pair is left out of the bed: both driven.
    #[inline]
    pub fn both(&self, m: usize, n: usize) -> bool {
        self.is(m) && self.is(n)
    }

    /// Overrides the predictor's increments of the driven particles with
    /// their exact translation increment (the wall's move along its normal).
    pub fn predict<const D: usize>(&self, sys: &ParticleSystem<D>, from: &[WallLoad], to: &[WallLoad], du: &mut [Vector<D>]) {
        if self.is_empty() {
            return;
        }
        let step = sys.walls[self.wall].normal * (to[self.wall].displacement_m - from[self.wall].displacement_m);
        for (i, u) in du.iter_mut().enumerate() {
            if self.is(i) {
                *u = step;
            }
        }
    }

    /// The temperatures with the driven particles' set to their wall's at `to`.
    pub fn temperatures(&self, temps: &[f64], to: &[WallLoad]) -> Vec<f64> {
        let mut t = temps.to_vec();
        if !self.is_empty() {
            for (i, x) in t.iter_mut().enumerate() {
                if self.is(i) {
                    *x = to[self.wall].temperature_k;
                }
            }
        }
        t
    }

    /// Driven particles count as fully supported for the rattler pruning
    /// (they are held, like walls).
    pub fn add_support(&self, wall_contacts: &mut [usize], dim: usize) {
        for (i, w) in wall_contacts.iter_mut().enumerate() {
            if self.is(i) {
                *w += dim + 1;
            }
        }
    }
}

/// (force, heat) through the driven particles' contacts with free ones:
/// the force's component along `normal` (the driving wall's, into the box)
/// pushing the driven particles back (compressive positive), and the heat
/// from the free particles into the driven ones (W).
pub fn interface_totals<const D: usize>(bed: &Bed<D>, records: &[ContactRecord], normal: &Vector<D>) -> (f64, f64) {
    let d = &bed.driven;
    let mut f = 0.0;
    let mut q = 0.0;
    for (k, r) in records.iter().enumerate() {
        let ContactKind::Pair { m, n } = r.kind else { continue };
        if d.is(m) == d.is(n) || r.force_n <= 0.0 {
            continue;
        }
        // the records list the pairs first, in the system's order
        let v = bed.state.geometry.pair_vector[k];
        let l = bed.state.geometry.pair_length[k];
        // unit vector from the driven particle to the free one
        let (e, heat_in) = if d.is(m) { (v / l, -r.heat_w) } else { (-v / l, r.heat_w) };
        f += r.force_n * e.dot(normal);
        q += heat_in;
    }
    (f, q)
}

impl<const D: usize> Bed<D> {
    /// Drives the flagged particles by wall `wall`'s load from now on (see
    /// the module comment); their temperatures are set to the wall's.
    pub fn drive(&mut self, flag: Vec<bool>, wall: usize) -> Result<()> {
        let n = self.n_particles();
        if flag.len() != n {
            return Err(Error::invalid(
                "driven particles",
                flag.len(),
                &format!("one flag per particle ({n})"),
            ));
        }
        if wall >= self.system.walls.len() {
            return Err(Error::invalid(
                "driving wall",
                wall,
                &format!("0 to {}", self.system.walls.len() - 1),
            ));
        }
        let axis = self.system.walls[wall].normal.iamax();
        self.driven = Driven {
            flag,
            wall,
            lateral_free: false,
            axis,
        };
        let t = self.driven.temperatures(&self.state.temperatures_k, &self.loads);
        self.set_temperatures(&t);
        let ex = self.rattler.clone();
        self.rebuild(Some(&ex));
        Ok(())
    }

    /// (force, heat) of the driven layer's contacts with the free particles
    /// along the driving wall's normal (`interface_totals`).
    pub fn driven_totals(&self) -> (f64, f64) {
        let normal = self.system.walls[self.driven.wall].normal;
        let records = assembly::contacts(&self.system, &self.state.geometry, &self.state.temperatures_k, &self.loads);
        interface_totals(self, &records, &normal)
    }
}
