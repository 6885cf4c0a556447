//! The discrete system: particles, candidate contact pairs and walls, in D
//! dimensions (1 for chains, 2 for beds with centres in a plane, 3 for beds).
//! Built once from a scene; the solver never changes it.

use crate::laws::{ConductanceModel, ExpansionLaw};
use crate::material::{pair_conductivity, pair_modulus, Material};
use nalgebra::SVector;

pub type Vector<const D: usize> = SVector<f64, D>;

/// Per-particle constants the laws need.
#[derive(Debug, Clone)]
pub struct Particle<const D: usize> {
    /// Reference position of the centre (m) at the touching, T_ref state.
    pub position_ref: Vector<D>,
    /// Reference radius R_ref (m) at T_ref.
    pub radius_ref: f64,
    /// Index into [`ParticleSystem::materials`].
    pub material: usize,
}

/// A candidate contact pair m < n with its constant pair properties.
#[derive(Debug, Clone, Copy)]
pub struct Pair {
    pub m: usize,
    pub n: usize,
    /// E* (eq. 2.6).
    pub e_star: f64,
    /// k* harmonic mean (physics.md on eq. 2.11).
    pub k_star: f64,
}

/// How a wall exchanges heat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WallThermal {
    /// Held at a temperature (given by the load), surface conductance h_w (W/m2K, eq. 2.18).
    Temperature { h_w: f64 },
    /// No heat crosses it.
    Insulated,
}

impl WallThermal {
    pub fn h_w(self) -> f64 {
        match self {
            WallThermal::Temperature { h_w } => h_w,
            WallThermal::Insulated => 0.0,
        }
    }
}

/// A rigid plane wall `normal . x = offset_ref + displacement`, with the unit
/// normal pointing into the bed (a positive displacement moves it into the bed).
#[derive(Debug, Clone)]
pub struct Wall<const D: usize> {
    pub name: String,
    pub normal: Vector<D>,
    pub offset_ref: f64,
    pub thermal: WallThermal,
    /// Particles that may touch this wall.
    pub candidates: Vec<usize>,
}

/// The prescribed state of one wall at a load point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallLoad {
    /// Motion along the wall's normal, into the bed (m).
    pub displacement_m: f64,
    /// Temperature of the wall body (K); ignored for an insulated wall.
    pub temperature_k: f64,
}

/// Laws chosen for a scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Laws {
    pub conductance: ConductanceModel,
    pub expansion: ExpansionLaw,
    /// Reference temperature T_ref (K) at which radii are R_ref.
    pub t_ref_k: f64,
}

impl Default for Laws {
    fn default() -> Self {
        Laws {
            conductance: ConductanceModel::default(),
            expansion: ExpansionLaw::default(),
            t_ref_k: 293.0,
        }
    }
}

/// Everything the residual needs that does not change during a solve.
#[derive(Debug, Clone)]
pub struct ParticleSystem<const D: usize> {
    pub materials: Vec<Material>,
    pub particles: Vec<Particle<D>>,
    pub pairs: Vec<Pair>,
    pub walls: Vec<Wall<D>>,
    pub laws: Laws,
}

impl<const D: usize> ParticleSystem<D> {
    /// Number of unknowns per particle: D displacement components and a temperature.
    pub const BLOCK: usize = D + 1;

    pub fn new(materials: Vec<Material>, particles: Vec<Particle<D>>, walls: Vec<Wall<D>>, laws: Laws) -> Self {
        ParticleSystem {
            materials,
            particles,
            pairs: Vec::new(),
            walls,
            laws,
        }
    }

    /// Adds a candidate pair, computing its constant properties.
    pub fn add_pair(&mut self, m: usize, n: usize) {
        let (a, b) = (
            &self.materials[self.particles[m].material],
            &self.materials[self.particles[n].material],
        );
        self.pairs.push(Pair {
            m,
            n,
            e_star: pair_modulus(a, b),
            k_star: pair_conductivity(a, b),
        });
    }

    pub fn n_particles(&self) -> usize {
        self.particles.len()
    }

    pub fn n_unknowns(&self) -> usize {
        self.particles.len() * (D + 1)
    }

    pub fn material_of(&self, i: usize) -> &Material {
        &self.materials[self.particles[i].material]
    }

    /// Whether any particle's radius depends on its temperature.
    pub fn expansion_couples(&self) -> bool {
        self.materials.iter().any(|m| self.laws.expansion.couples(m.expansion_per_k))
    }

    /// Radius change R - R_ref and dR/dT of particle i at temperature t (K).
    #[inline(always)]
    pub fn radius_change(&self, i: usize, t_k: f64) -> (f64, f64) {
        let p = &self.particles[i];
        let alpha = self.materials[p.material].expansion_per_k;
        self.laws.expansion.radius_change(p.radius_ref, alpha, t_k - self.laws.t_ref_k)
    }
}
