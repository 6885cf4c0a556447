//! The 1D chain of chapter 3: N identical spheres in a line between a left
//! wall at x = 0 and a right wall at x = L0 (1 - eps), simple cubic, so the
//! chain stands for a column of cross-section A_cell = (2 R_ref)^2.

pub mod predictor;
pub mod sensitivity;
mod solution;

pub use solution::{ChainContact, ChainParticle, ChainSolution};

use crate::error::{check_range, Error, Result};
use crate::geometry::Geometry;
use crate::laws::{ConductanceModel, ExpansionLaw};
use crate::linear::{BlockTridiagonal, LinearSystem};
use crate::load_path::{self, PathOptions, PathReport};
use crate::material::Material;
use crate::newton::{State, Workspace};
use crate::system::{Laws, Pair, Particle, ParticleSystem, Vector, Wall, WallLoad, WallThermal};

/// What defines a chain (everything but the load).
#[derive(Debug, Clone, PartialEq)]
pub struct ChainSpec {
    pub material: Material,
    pub n_particles: usize,
    /// Reference radius R_ref (m).
    pub radius_m: f64,
    /// Wall surface conductance h_w of the left and right walls (W/m2K); 0 insulates.
    pub h_wall_left: f64,
    pub h_wall_right: f64,
    pub conductance: ConductanceModel,
    pub expansion: ExpansionLaw,
    pub t_ref_k: f64,
}

impl ChainSpec {
    /// The defaults of design.md: h_w 1e7, Batchelor & O'Brien, linear expansion, T_ref 293 K.
    pub fn new(material: Material, n_particles: usize, radius_m: f64) -> Self {
        ChainSpec {
            material,
            n_particles,
            radius_m,
            h_wall_left: 1e7,
            h_wall_right: 1e7,
            conductance: ConductanceModel::default(),
            expansion: ExpansionLaw::default(),
            t_ref_k: 293.0,
        }
    }

    pub fn validate(&self) -> Result<()> {
        self.material.validate()?;
        if self.n_particles == 0 || self.n_particles > 100_000_000 {
            return Err(Error::invalid("particles", self.n_particles, "1 to 1e8"));
        }
        check_range("radius", self.radius_m, 0.0, false, 10.0, true)?;
        for (f, h) in [("h_wall (left)", self.h_wall_left), ("h_wall (right)", self.h_wall_right)] {
            if !(h == f64::INFINITY || (0.0..=1e12).contains(&h)) {
                return Err(Error::invalid(f, h, "0 to 1e12 W/m2K, or inf"));
            }
        }
        check_range("t_ref", self.t_ref_k, 0.0, false, 1e4, true)?;
        Ok(())
    }

    /// Reference length L0 = 2 N R_ref.
    pub fn length_ref(&self) -> f64 {
        2.0 * self.n_particles as f64 * self.radius_m
    }

    /// Cross-section of the column the chain stands for, (2 R_ref)^2.
    pub fn cell_area(&self) -> f64 {
        4.0 * self.radius_m * self.radius_m
    }
}

/// The load on a chain: wall motions into the bed and wall temperatures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainLoad {
    pub left_displacement_m: f64,
    pub right_displacement_m: f64,
    pub t_left_k: f64,
    pub t_right_k: f64,
}

impl ChainLoad {
    /// Compaction eps by the right wall, left wall fixed at x = 0 (design.md).
    pub fn strain(spec: &ChainSpec, eps: f64, t_left_k: f64, t_right_k: f64) -> Result<Self> {
        check_range("strain", eps, -1e6, true, 1.0, false)?;
        let load = ChainLoad {
            left_displacement_m: 0.0,
            right_displacement_m: eps * spec.length_ref(),
            t_left_k,
            t_right_k,
        };
        load.validate()?;
        Ok(load)
    }

    pub fn validate(&self) -> Result<()> {
        check_range("t_left", self.t_left_k, 0.0, false, 1e5, true)?;
        check_range("t_right", self.t_right_k, 0.0, false, 1e5, true)?;
        check_range("left.displacement", self.left_displacement_m, -1e9, true, 1e9, true)?;
        check_range("right.displacement", self.right_displacement_m, -1e9, true, 1e9, true)?;
        Ok(())
    }

    /// The reference load: walls at rest, both at T_ref.
    pub fn reference(spec: &ChainSpec) -> Self {
        ChainLoad {
            left_displacement_m: 0.0,
            right_displacement_m: 0.0,
            t_left_k: spec.t_ref_k,
            t_right_k: spec.t_ref_k,
        }
    }

    fn walls(&self) -> [WallLoad; 2] {
        [
            WallLoad {
                displacement_m: self.left_displacement_m,
                temperature_k: self.t_left_k,
            },
            WallLoad {
                displacement_m: self.right_displacement_m,
                temperature_k: self.t_right_k,
            },
        ]
    }
}

/// A chain with its current solved state; `solve` moves it to a new load,
/// warm-started from the current one (what an FMU's doStep does).
#[derive(Debug, Clone)]
pub struct Chain {
    spec: ChainSpec,
    system: ParticleSystem<1>,
    state: State<1>,
    load: ChainLoad,
    last: Option<PathReport>,
    jac: BlockTridiagonal<2>,
    ws: Workspace<1>,
}

impl Chain {
    /// Builds the chain at its reference (touching, T_ref) state.
    pub fn new(spec: ChainSpec) -> Result<Self> {
        spec.validate()?;
        let n = spec.n_particles;
        let r = spec.radius_m;
        let laws = Laws {
            conductance: spec.conductance,
            expansion: spec.expansion,
            t_ref_k: spec.t_ref_k,
        };
        let particles = (0..n)
            .map(|i| Particle {
                position_ref: Vector::<1>::new((2 * i + 1) as f64 * r),
                radius_ref: r,
                material: 0,
            })
            .collect();
        let thermal = |h: f64| {
            if h > 0.0 {
                WallThermal::Temperature { h_w: h }
            } else {
                WallThermal::Insulated
            }
        };
        let walls = vec![
            Wall {
                name: "left".into(),
                normal: Vector::<1>::new(1.0),
                offset_ref: 0.0,
                thermal: thermal(spec.h_wall_left),
                candidates: vec![0],
            },
            Wall {
                name: "right".into(),
                normal: Vector::<1>::new(-1.0),
                offset_ref: -spec.length_ref(),
                thermal: thermal(spec.h_wall_right),
                candidates: vec![n - 1],
            },
        ];
        let mut system = ParticleSystem::new(vec![spec.material.clone()], particles, walls, laws);
        system.pairs.reserve(n.saturating_sub(1));
        if n > 1 {
            // one material: every pair has the first pair's constants
            system.add_pair(0, 1);
            let first = system.pairs[0];
            system.pairs.extend((2..n).map(|i| Pair { m: i - 1, n: i, ..first }));
        }
        let state = State {
            geometry: Geometry::reference(&system),
            temperatures_k: vec![spec.t_ref_k; n],
        };
        let load = ChainLoad::reference(&spec);
        Ok(Chain {
            spec,
            system,
            state,
            load,
            last: None,
            jac: BlockTridiagonal::new(),
            ws: Default::default(),
        })
    }

    pub fn spec(&self) -> &ChainSpec {
        &self.spec
    }

    pub fn system(&self) -> &ParticleSystem<1> {
        &self.system
    }

    pub fn state(&self) -> &State<1> {
        &self.state
    }

    pub fn load(&self) -> ChainLoad {
        self.load
    }

    /// Replaces the state and load (an FMU's SetFMUstate). The caller keeps them consistent.
    pub fn set_state(&mut self, state: State<1>, load: ChainLoad) -> Result<()> {
        if state.temperatures_k.len() != self.spec.n_particles || state.geometry.pair_gap.len() != self.system.pairs.len() {
            return Err(Error::invalid("state", "wrong size", "a state of this chain"));
        }
        self.state = state;
        self.load = load;
        Ok(())
    }

    /// The Jacobian of the last Newton iteration, factorised. Not of the
    /// current state when the guess needed no iteration (Newton then checks
    /// the residual alone): sensitivities assemble their own
    /// ([`sensitivity::LoadSensitivity`]).
    pub fn jacobian(&self) -> &BlockTridiagonal<2> {
        &self.jac
    }

    /// Moves the chain to `load` from its current state. On failure the
    /// state and `load()` are left at the last converged fraction of the move
    /// (the error says which); callers that need the start back keep a clone.
    pub fn solve(&mut self, load: ChainLoad, opts: &PathOptions) -> Result<PathReport> {
        let mut jac = std::mem::take(&mut self.jac);
        let r = self.solve_with(load, opts, &mut jac);
        self.jac = jac;
        r
    }

    /// [`Chain::solve`] with another linear solver (the benchmark's general sparse LU).
    pub fn solve_with<M: LinearSystem>(&mut self, load: ChainLoad, opts: &PathOptions, jac: &mut M) -> Result<PathReport> {
        self.solve_guessed(load, opts, jac, &predictor::Series)
    }

    /// [`Chain::solve_with`] from another first guess: the benchmark starts
    /// Newton from [`predictor::Affine`] so that the linear solvers are
    /// compared over real iterations (the series guess leaves none).
    pub fn solve_guessed<M: LinearSystem>(
        &mut self,
        load: ChainLoad,
        opts: &PathOptions,
        jac: &mut M,
        guess: &dyn crate::load_path::Predictor<1>,
    ) -> Result<PathReport> {
        load.validate()?;
        let from = self.load.walls();
        let to = load.walls();
        let r = load_path::solve(&self.system, &mut self.state, &from, &to, opts, guess, jac, &mut self.ws);
        match r {
            Ok(rep) => {
                self.load = load;
                self.last = Some(rep);
                Ok(rep)
            }
            Err(e) => {
                if let Error::NoConvergence { reached, .. } = e {
                    let a = self.load;
                    let f = |x: f64, y: f64| x + reached * (y - x);
                    self.load = ChainLoad {
                        left_displacement_m: f(a.left_displacement_m, load.left_displacement_m),
                        right_displacement_m: f(a.right_displacement_m, load.right_displacement_m),
                        t_left_k: f(a.t_left_k, load.t_left_k),
                        t_right_k: f(a.t_right_k, load.t_right_k),
                    };
                }
                self.last = None;
                Err(match self.cooled_away(&load) {
                    Some(diagnosis) => Error::NoSteadyState {
                        diagnosis,
                        solver: Box::new(e),
                    },
                    None => e,
                })
            }
        }
    }

    /// Why a failed solve may have no loaded answer: with both walls held,
    /// a closed chain's steady temperatures are (nearly) linear from wall to
    /// wall; if at those the particles' diameters sum to less than the
    /// walls' distance, the chain pulls away from a wall, an open contact
    /// conducts nothing, and no steady state with loaded contacts exists
    /// (docs/extremes/ambiguous.md, "Cooling one wall below T_ref").
    fn cooled_away(&self, load: &ChainLoad) -> Option<String> {
        let sys = &self.system;
        let held = |w: usize| matches!(sys.walls[w].thermal, WallThermal::Temperature { h_w } if h_w > 0.0);
        if !(held(0) && held(1)) || load.t_left_k == load.t_right_k {
            return None;
        }
        let n = sys.n_particles();
        let length: f64 = (0..n)
            .map(|i| {
                let t = load.t_left_k + (load.t_right_k - load.t_left_k) * (i as f64 + 0.5) / n as f64;
                2.0 * (sys.particles[i].radius_ref + sys.radius_change(i, t).0)
            })
            .sum();
        let gap = self.spec.length_ref() + load.right_displacement_m - load.left_displacement_m;
        (length < gap).then(|| {
            format!(
                "at the linear temperature profile a closed chain would have ({} K to {} K) the particles' diameters sum to {length:.6e} m, less than the walls' distance {gap:.6e} m: the cooled chain pulls away from the walls, an open contact conducts nothing, so no steady state with loaded contacts exists (the stroke is below the thermal contraction)",
                load.t_left_k, load.t_right_k
            )
        })
    }

    /// Results of the current state.
    pub fn solution(&self) -> ChainSolution {
        ChainSolution::new(self, self.last)
    }
}

/// Solves one chain from its reference state: the `hotpress chain` job.
pub fn solve(spec: ChainSpec, eps: f64, t_left_k: f64, t_right_k: f64, opts: &PathOptions) -> Result<ChainSolution> {
    let load = ChainLoad::strain(&spec, eps, t_left_k, t_right_k)?;
    let mut chain = Chain::new(spec)?;
    chain.solve(load, opts)?;
    Ok(chain.solution())
}
