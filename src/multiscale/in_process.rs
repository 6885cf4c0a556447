//! In-process components: a chain zone over `chain::Chain` and the rod over
//! `continuum::Rod`, with the port conventions of the FMUs.

use crate::chain::sensitivity::Linearisation;
use crate::chain::{Chain, ChainLoad, ChainSolution, ChainSpec};
use crate::continuum::{EndCondition, Mechanical, Rod, RodBoundary, RodSolution, RodSpec, Thermal};
use crate::load_path::PathOptions;
use hotpress_coupler::multiscale::{InterfaceComponent, MultiscaleError, Port, Result};

fn err(name: &str, e: impl std::fmt::Display) -> MultiscaleError {
    MultiscaleError::Component {
        component: name.to_string(),
        message: e.to_string(),
    }
}

/// A chain of particles (a zone, or the full chain) with its wall inputs.
pub struct ChainComponent {
    name: String,
    chain: Chain,
    load: ChainLoad,
    saved: Option<Chain>,
    solution: Option<ChainSolution>,
    opts: PathOptions,
    /// Answer `derivatives` from the solved state's linearisation (else
    /// the scheme differences zone solves).
    use_derivatives: bool,
    linearisation: Linearisation,
}

impl ChainComponent {
    pub fn new(name: &str, spec: ChainSpec, opts: PathOptions) -> Result<Self> {
        let load = ChainLoad::reference(&spec);
        let chain = Chain::new(spec).map_err(|e| err(name, e))?;
        let solution = Some(chain.solution());
        Ok(ChainComponent {
            name: name.into(),
            chain,
            load,
            saved: None,
            solution,
            opts,
            use_derivatives: false,
            linearisation: Linearisation::default(),
        })
    }

    /// Uses (or not) the solved state's sensitivities for `derivatives`.
    pub fn with_derivatives(mut self, on: bool) -> Self {
        self.use_derivatives = on;
        self
    }

    pub fn solution(&self) -> Option<&ChainSolution> {
        self.solution.as_ref()
    }
}

/// The load column of an input port ([`ChainLoad`]'s order).
fn load_column(p: Port) -> Option<usize> {
    match p {
        Port::LeftDisplacement => Some(0),
        Port::RightDisplacement => Some(1),
        Port::LeftTemperature => Some(2),
        Port::RightTemperature => Some(3),
        _ => None,
    }
}

impl InterfaceComponent for ChainComponent {
    fn name(&self) -> &str {
        &self.name
    }

    fn set(&mut self, port: Port, v: f64) -> Result<()> {
        match port {
            Port::LeftDisplacement => self.load.left_displacement_m = v,
            Port::RightDisplacement => self.load.right_displacement_m = v,
            Port::LeftTemperature => self.load.t_left_k = v,
            Port::RightTemperature => self.load.t_right_k = v,
            p => return Err(err(&self.name, format!("{} is an output of a chain", p.fmi_name()))),
        }
        Ok(())
    }

    fn step(&mut self) -> Result<()> {
        self.solution = None;
        self.linearisation.reset();
        self.chain.solve(self.load, &self.opts).map_err(|e| err(&self.name, e))?;
        self.solution = Some(self.chain.solution());
        Ok(())
    }

    fn get(&mut self, port: Port) -> Result<f64> {
        let s = self.solution.as_ref().ok_or_else(|| err(&self.name, "no solved state"))?;
        Ok(match port {
            Port::LeftForce => s.left_force_n,
            Port::RightForce => s.right_force_n,
            Port::LeftHeatFlow => s.left_heat_flow_w,
            Port::RightHeatFlow => s.right_heat_flow_w,
            Port::LeftDisplacement => self.load.left_displacement_m,
            Port::RightDisplacement => self.load.right_displacement_m,
            Port::LeftTemperature => self.load.t_left_k,
            Port::RightTemperature => self.load.t_right_k,
        })
    }

    fn save(&mut self) -> Result<()> {
        self.saved = Some(self.chain.clone());
        Ok(())
    }

    fn restore(&mut self) -> Result<()> {
        let c = self
            .saved
            .as_ref()
            .ok_or_else(|| err(&self.name, "restore without a saved state"))?;
        self.chain.clone_from(c);
        self.solution = None;
        self.linearisation.reset();
        Ok(())
    }

    /// The column d outputs / d input of the solved state by the implicit
    /// function theorem (chain/sensitivity.rs): one factorisation per state,
    /// shared by its columns. None (the scheme differences) when switched
    /// off, before a solve, or where the Jacobian is singular.
    fn derivatives(&mut self, outputs: &[Port], input: Port) -> Result<Option<Vec<f64>>> {
        if !self.use_derivatives || self.solution.is_none() {
            return Ok(None);
        }
        let j = load_column(input).ok_or_else(|| err(&self.name, format!("{} is an output of a chain", input.fmi_name())))?;
        let chain = &self.chain;
        let Some(sens) = self.linearisation.of(chain) else {
            return Ok(None);
        };
        let mut dl = [0.0; 4];
        dl[j] = 1.0;
        let Some(d) = sens.along(chain, &dl) else { return Ok(None) };
        outputs
            .iter()
            .map(|&o| match o {
                // the solution's ports: force on each wall, heat from the bed into it
                Port::LeftForce => Ok(d.wall(chain, 0).force),
                Port::RightForce => Ok(d.wall(chain, 1).force),
                Port::LeftHeatFlow => Ok(d.wall(chain, 0).heat),
                Port::RightHeatFlow => Ok(d.wall(chain, 1).heat),
                p => Err(err(&self.name, format!("{} is an input of a chain", p.fmi_name()))),
            })
            .collect::<Result<Vec<f64>>>()
            .map(Some)
    }

    fn warnings(&mut self) -> Result<Vec<String>> {
        Ok(self.solution.iter().flat_map(|s| described(&s.warnings)).collect())
    }

    fn profile(&mut self) -> Result<Option<Vec<[f64; 3]>>> {
        let r = self.chain.spec().radius_m;
        Ok(self.solution.as_ref().map(|s| {
            s.particles
                .iter()
                .enumerate()
                .map(|(i, p)| [(2 * i + 1) as f64 * r, p.displacement_m, p.temperature_k])
                .collect()
        }))
    }
}

/// The continuum rod; each end is Dirichlet or Neumann by the last port set.
pub struct RodComponent {
    name: String,
    rod: Rod,
    bc: RodBoundary,
    saved: Option<Rod>,
    solution: Option<RodSolution>,
}

impl RodComponent {
    pub fn new(name: &str, spec: RodSpec) -> Result<Self> {
        let t = spec.t_ref_k;
        let end = EndCondition {
            mechanical: Mechanical::Displacement(0.0),
            thermal: Thermal::Temperature(t),
        };
        let rod = Rod::new(spec).map_err(|e| err(name, e))?;
        Ok(RodComponent {
            name: name.into(),
            rod,
            bc: RodBoundary { left: end, right: end },
            saved: None,
            solution: None,
        })
    }
}

impl InterfaceComponent for RodComponent {
    fn name(&self) -> &str {
        &self.name
    }

    fn set(&mut self, port: Port, v: f64) -> Result<()> {
        let b = &mut self.bc;
        match port {
            Port::LeftDisplacement => b.left.mechanical = Mechanical::Displacement(v),
            Port::LeftForce => b.left.mechanical = Mechanical::Force(v),
            Port::LeftTemperature => b.left.thermal = Thermal::Temperature(v),
            Port::LeftHeatFlow => b.left.thermal = Thermal::HeatFlow(v),
            Port::RightDisplacement => b.right.mechanical = Mechanical::Displacement(v),
            Port::RightForce => b.right.mechanical = Mechanical::Force(v),
            Port::RightTemperature => b.right.thermal = Thermal::Temperature(v),
            Port::RightHeatFlow => b.right.thermal = Thermal::HeatFlow(v),
        }
        Ok(())
    }

    fn step(&mut self) -> Result<()> {
        self.solution = None;
        let s = self.rod.solve(&self.bc).map_err(|e| err(&self.name, e))?;
        if !s.converged {
            return Err(err(&self.name, "the rod's Newton did not converge"));
        }
        self.solution = Some(s);
        Ok(())
    }

    fn get(&mut self, port: Port) -> Result<f64> {
        let s = self.solution.as_ref().ok_or_else(|| err(&self.name, "no solved state"))?;
        let (l, r) = (s.left, s.right);
        Ok(match port {
            Port::LeftForce => l.force_n,
            Port::LeftHeatFlow => l.heat_flow_w,
            Port::LeftDisplacement => l.displacement_m,
            Port::LeftTemperature => l.temperature_k,
            Port::RightForce => r.force_n,
            Port::RightHeatFlow => r.heat_flow_w,
            Port::RightDisplacement => r.displacement_m,
            Port::RightTemperature => r.temperature_k,
        })
    }

    fn save(&mut self) -> Result<()> {
        self.saved = Some(self.rod.clone());
        Ok(())
    }

    fn restore(&mut self) -> Result<()> {
        let c = self
            .saved
            .as_ref()
            .ok_or_else(|| err(&self.name, "restore without a saved state"))?;
        self.rod.clone_from(c);
        self.solution = None;
        Ok(())
    }

    fn warnings(&mut self) -> Result<Vec<String>> {
        Ok(self.solution.iter().flat_map(|s| described(&s.warnings)).collect())
    }

    fn profile(&mut self) -> Result<Option<Vec<[f64; 3]>>> {
        Ok(self
            .solution
            .as_ref()
            .map(|s| s.nodes.iter().map(|n| [n.x_m, n.displacement_m, n.temperature_k]).collect()))
    }

    /// The end heat flow is G_cell (T_0 - T_1), G_cell = cells x the rod's
    /// conductance (continuum/solver.rs), of absolute nodal temperatures.
    fn heat_flow_roundoff_gain(&self) -> Option<f64> {
        Some(self.rod.spec().cells as f64)
    }
}

/// Validity warnings as the coupled result carries them: "kind: message".
fn described(warnings: &[crate::validity::Warning]) -> impl Iterator<Item = String> + '_ {
    warnings.iter().map(|w| format!("{}: {}", w.kind, w.message))
}
