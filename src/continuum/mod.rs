//! The 1D thermoelastic continuum rod of chapters 4-5, solved numerically:
//! M cells of equal length, nodal temperatures, properties evaluated per
//! cell from its stress and mid-cell temperature, steady heat and static
//! equilibrium solved together by Newton (see `solver.rs`). Each end takes a
//! displacement or a force, and a temperature or a heat flow: the boundary
//! options of the multiscale coupling.
//!
//! Conventions (those of the chain and its FMU): x from the left end, u along
//! x; end displacements are motions *into* the rod (compressive positive),
//! end forces compressive positive, end heat flows from the rod into the
//! outside; `heat_flow_w` is positive from the right end towards the left.
//! For a chain of N spheres of radius R_ref the rod has L0 = 2 N R_ref and
//! cross-section A = (2 R_ref)^2 ([`RodSpec::for_chain`]).

pub mod bench;
pub mod closed_form;
pub mod comparison;
pub mod constitutive;
mod solver;

use crate::chain::ChainSpec;
use crate::effective::{ExpansionModel, Packing, PackingDefinition};
use crate::error::{check_range, Error, Result};
use crate::laws::ConductanceModel;
use crate::material::Material;
use crate::validity::Warning;
use constitutive::LawConstants;
use serde::Serialize;

/// What defines a rod (everything but the boundary conditions).
#[derive(Debug, Clone, PartialEq)]
pub struct RodSpec {
    pub material: Material,
    /// Reference length L0 (m).
    pub length_m: f64,
    /// Cross-section A (m^2).
    pub area_m2: f64,
    /// Number of cells M.
    pub cells: usize,
    pub t_ref_k: f64,
    pub packing: Packing,
    pub conductance: ConductanceModel,
    pub expansion: ExpansionModel,
}

impl RodSpec {
    /// The rod that stands for a chain: L0 = 2 N R_ref, A = (2 R_ref)^2, same
    /// material, T_ref and thermal contact model.
    pub fn for_chain(chain: &ChainSpec, cells: usize, expansion: ExpansionModel) -> Self {
        RodSpec {
            material: chain.material.clone(),
            length_m: chain.length_ref(),
            area_m2: chain.cell_area(),
            cells,
            t_ref_k: chain.t_ref_k,
            packing: Packing::default(),
            conductance: chain.conductance,
            expansion,
        }
    }

    pub fn validate(&self) -> Result<()> {
        self.material.validate()?;
        check_range("length", self.length_m, 0.0, false, 1e6, true)?;
        check_range("area", self.area_m2, 0.0, false, 1e6, true)?;
        if self.cells == 0 || self.cells > 100_000_000 {
            return Err(Error::invalid("cells", self.cells, "1 to 1e8"));
        }
        check_range("t_ref", self.t_ref_k, 0.0, false, 1e4, true)?;
        self.packing.validate()?;
        self.expansion.validate()?;
        Ok(())
    }
}

/// The mechanical condition at one end.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mechanical {
    /// Motion of the end into the rod (m).
    Displacement(f64),
    /// Compressive force on the end (N, >= 0: a granular rod carries no tension).
    Force(f64),
}

/// The thermal condition at one end.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Thermal {
    /// Temperature of the end (K).
    Temperature(f64),
    /// Heat flow out of the rod through the end (W).
    HeatFlow(f64),
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EndCondition {
    pub mechanical: Mechanical,
    pub thermal: Thermal,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RodBoundary {
    pub left: EndCondition,
    pub right: EndCondition,
}

impl RodBoundary {
    /// The chain's load: left end fixed, right end moved in by eps L0, both temperatures given.
    pub fn strain(spec: &RodSpec, eps: f64, t_left_k: f64, t_right_k: f64) -> Self {
        RodBoundary {
            left: EndCondition {
                mechanical: Mechanical::Displacement(0.0),
                thermal: Thermal::Temperature(t_left_k),
            },
            right: EndCondition {
                mechanical: Mechanical::Displacement(eps * spec.length_m),
                thermal: Thermal::Temperature(t_right_k),
            },
        }
    }

    pub fn validate(&self) -> Result<()> {
        for (side, e) in [("left", &self.left), ("right", &self.right)] {
            match e.mechanical {
                Mechanical::Displacement(d) => {
                    check_range(&format!("{side}.displacement"), d, -1e9, true, 1e9, true)?;
                }
                Mechanical::Force(f) => {
                    check_range(
                        &format!("{side}.force (compressive; a granular rod carries no tension)"),
                        f,
                        0.0,
                        true,
                        1e15,
                        true,
                    )?;
                }
            }
            match e.thermal {
                Thermal::Temperature(t) => {
                    check_range(&format!("{side}.temperature"), t, 0.0, false, 1e5, true)?;
                }
                Thermal::HeatFlow(q) => {
                    check_range(&format!("{side}.heat_flow"), q, -1e12, true, 1e12, true)?;
                }
            }
        }
        if matches!(
            (self.left.mechanical, self.right.mechanical),
            (Mechanical::Force(_), Mechanical::Force(_))
        ) {
            return Err(Error::invalid(
                "boundary.mechanical",
                "force at both ends",
                "a displacement at one end at least (forces alone leave the rod's position free)",
            ));
        }
        if matches!(
            (self.left.thermal, self.right.thermal),
            (Thermal::HeatFlow(_), Thermal::HeatFlow(_))
        ) {
            return Err(Error::invalid(
                "boundary.thermal",
                "heat flow at both ends",
                "a temperature at one end at least (heat flows alone leave the temperature level free)",
            ));
        }
        Ok(())
    }
}

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RodOptions {
    /// Convergence on the scaled residual (heat rows over G Delta T, the
    /// compatibility row over the total strain) and the relative Newton step.
    pub tolerance: f64,
    pub max_iterations: usize,
}

impl Default for RodOptions {
    fn default() -> Self {
        RodOptions {
            tolerance: 1e-12,
            max_iterations: 60,
        }
    }
}

/// State at one end.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RodEnd {
    /// Compressive force (N).
    pub force_n: f64,
    /// Heat out of the rod through this end (W).
    pub heat_flow_w: f64,
    /// Motion into the rod (m).
    pub displacement_m: f64,
    pub temperature_k: f64,
}

/// One node: x_m is its reference (Lagrangian) coordinate; displacement along x.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RodNode {
    pub x_m: f64,
    pub displacement_m: f64,
    pub temperature_k: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RodSolution {
    pub model: String,
    pub cells: usize,
    /// Compressive stress, uniform along the rod (Pa).
    pub stress_pa: f64,
    /// Heat through the rod from the right end towards the left (W).
    pub heat_flow_w: f64,
    /// Compaction ratio (shortening / L0).
    pub strain: f64,
    /// False when the rod would be in tension: the bed has lost contact, sigma = 0 and no heat flows.
    pub contact: bool,
    pub converged: bool,
    pub newton_iterations: usize,
    /// Effective conductivity k~ (W/mK) and EMT modulus lambda~ + 2 mu~ (Pa) at the solved stress.
    pub conductivity_w_per_mk: f64,
    pub p_wave_modulus_pa: f64,
    /// phi Z used (4.11 or 4.13).
    pub phi_z: f64,
    pub warnings: Vec<Warning>,
    pub left: RodEnd,
    pub right: RodEnd,
    pub nodes: Vec<RodNode>,
}

/// What a rod carries from one solve to the next: nodal temperatures and the
/// compliance strain s = c0 sigma^(2/3) (None before the first solve).
#[derive(Debug, Clone, PartialEq)]
pub struct RodState {
    pub temperatures_k: Vec<f64>,
    pub compliance: Option<f64>,
}

/// A rod with its last solved state; `solve` starts from it (what an FMU's doStep does).
#[derive(Debug, Clone)]
pub struct Rod {
    spec: RodSpec,
    temperatures: Vec<f64>,
    compliance: Option<f64>,
    opts: RodOptions,
}

impl Rod {
    pub fn new(spec: RodSpec) -> Result<Self> {
        spec.validate()?;
        let t = spec.t_ref_k;
        let n = spec.cells + 1;
        Ok(Rod {
            spec,
            temperatures: vec![t; n],
            compliance: None,
            opts: RodOptions::default(),
        })
    }

    pub fn with_options(mut self, opts: RodOptions) -> Self {
        self.opts = opts;
        self
    }

    pub fn spec(&self) -> &RodSpec {
        &self.spec
    }

    /// The state `solve` starts from (an FMU's GetFMUstate).
    pub fn state(&self) -> RodState {
        RodState {
            temperatures_k: self.temperatures.clone(),
            compliance: self.compliance,
        }
    }

    /// Replaces the state (an FMU's SetFMUstate); it must come from a rod with as many cells.
    pub fn set_state(&mut self, state: RodState) -> Result<()> {
        if state.temperatures_k.len() != self.spec.cells + 1 {
            return Err(Error::invalid(
                "state",
                format!("{} nodes", state.temperatures_k.len()),
                &format!("{} nodes (cells + 1)", self.spec.cells + 1),
            ));
        }
        self.temperatures = state.temperatures_k;
        self.compliance = state.compliance;
        Ok(())
    }

    /// Solves the rod under `bc`, warm-started from the last solution.
    pub fn solve(&mut self, bc: &RodBoundary) -> Result<RodSolution> {
        bc.validate()?;
        let spec = &self.spec;
        let l0 = spec.length_m;
        // Packing fraction 4.13 needs the compaction ratio: known for two
        // displacements, otherwise found by fixed point (phi depends weakly on eps).
        let known_eps = match (bc.left.mechanical, bc.right.mechanical) {
            (Mechanical::Displacement(a), Mechanical::Displacement(b)) => Some((a + b) / l0),
            _ => None,
        };
        let mut eps = known_eps.unwrap_or(0.0);
        let mut total_iters = 0;
        for _ in 0..100 {
            let phi_z = spec.packing.phi_z(eps)?;
            let k = LawConstants::new(spec.expansion, &spec.material, phi_z);
            let mut t = self.temperatures.clone();
            let mut s = self.compliance;
            let out = solver::solve(spec, &k, bc, &mut t, &mut s, &self.opts)?;
            total_iters += out.iterations;
            let new_eps = -(out.nodes.last().map_or(0.0, |n| n.displacement_m) - out.nodes[0].displacement_m) / l0;
            let done = known_eps.is_some()
                || spec.packing.definition == PackingDefinition::Reference
                || (new_eps - eps).abs() <= 1e-14 * new_eps.abs().max(1e-6);
            if done {
                self.temperatures = t;
                self.compliance = s;
                return Ok(out.into_solution(spec, &k, phi_z, total_iters));
            }
            eps = new_eps;
        }
        Err(Error::invalid(
            "packing",
            "compacted (4.13)",
            "a compaction ratio the fixed point on phi converges for",
        ))
    }
}

/// Solves one rod from its reference state: the `hotpress continuum` job.
pub fn solve(spec: RodSpec, bc: &RodBoundary) -> Result<RodSolution> {
    Rod::new(spec)?.solve(bc)
}
