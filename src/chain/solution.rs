//! The results of a solved chain, in the shape of design.md's `hotpress chain` JSON.

use super::Chain;
use crate::assembly::{self, ContactKind};
use crate::load_path::{PathReport, SolvePath};
use crate::system::WallThermal;
use crate::validity::{self, Warning};
use serde::Serialize;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChainParticle {
    pub x_m: f64,
    pub displacement_m: f64,
    pub temperature_k: f64,
    pub radius_m: f64,
}

/// One contact, left wall first, right wall last.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChainContact {
    /// g for a pair, the particle-wall overlap delta at a wall (m).
    pub overlap_m: f64,
    pub force_n: f64,
    pub contact_radius_m: f64,
    /// Heat through the contact towards the left wall (W), the sign of `heat_flow_w`.
    pub heat_flow_w: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChainSolution {
    pub n_particles: usize,
    pub strain: f64,
    /// Right-wall force over (2 R_ref)^2 (Pa).
    pub stress_pa: f64,
    /// Steady heat flow through the chain, from the right wall towards the left (W).
    pub heat_flow_w: f64,
    /// Force on the right wall (N, compressive positive).
    pub wall_force_n: f64,
    pub left_force_n: f64,
    pub right_force_n: f64,
    /// Heat from the bed into each wall (W).
    pub left_heat_flow_w: f64,
    pub right_heat_flow_w: f64,
    pub converged: bool,
    pub newton_iterations: usize,
    pub load_steps: usize,
    pub step_cuts: usize,
    pub path: Option<SolvePath>,
    pub force_residual: f64,
    pub heat_residual: f64,
    pub warnings: Vec<Warning>,
    pub particles: Vec<ChainParticle>,
    pub contacts: Vec<ChainContact>,
}

impl ChainSolution {
    pub(super) fn new(chain: &Chain, report: Option<PathReport>) -> Self {
        let sys = chain.system();
        let st = chain.state();
        let load = chain.load();
        let loads = load.walls();
        let records = assembly::contacts(sys, &st.geometry, &st.temperatures_k, &loads);
        let n = sys.n_particles();
        let (mut left, mut right) = (None, None);
        let mut pairs = Vec::with_capacity(n.saturating_sub(1));
        for r in &records {
            let c = ChainContact {
                overlap_m: r.overlap_m,
                force_n: r.force_n,
                contact_radius_m: r.contact_radius_m,
                heat_flow_w: 0.0,
            };
            match r.kind {
                // pair heat is m -> n, left to right
                ContactKind::Pair { .. } => pairs.push(ChainContact {
                    heat_flow_w: -r.heat_w,
                    ..c
                }),
                // into the left wall is towards the left
                ContactKind::Wall { wall: 0, .. } => {
                    left = Some(ChainContact {
                        heat_flow_w: r.heat_w,
                        ..c
                    })
                }
                ContactKind::Wall { .. } => {
                    right = Some(ChainContact {
                        heat_flow_w: -r.heat_w,
                        ..c
                    })
                }
            }
        }
        let (left, right) = (left.expect("left wall contact"), right.expect("right wall contact"));
        let area = chain.spec().cell_area();
        let particles = (0..n)
            .map(|i| ChainParticle {
                x_m: st.geometry.position(sys, i)[0],
                displacement_m: st.geometry.displacement[i][0],
                temperature_k: st.temperatures_k[i],
                radius_m: sys.particles[i].radius_ref + sys.radius_change(i, st.temperatures_k[i]).0,
            })
            .collect();
        let mut warnings = validity::check(sys, &records, &st.temperatures_k);
        // Open everywhere between walls held at different temperatures: no
        // contact conducts, so no steady temperature field is selected (any
        // field that keeps the chain open is one); the path's guess is returned.
        let held = |w: usize| matches!(sys.walls[w].thermal, WallThermal::Temperature { h_w } if h_w > 0.0);
        if records.iter().all(|r| r.force_n == 0.0) && held(0) && held(1) && load.t_left_k != load.t_right_k {
            warnings.push(Warning {
                kind: "open-chain".into(),
                message: format!(
                    "no contact carries load, so none conducts between the walls at {} K and {} K: the steady temperatures are undetermined; the ones returned are the load path's guess, one of the fields that keep the chain open",
                    load.t_left_k, load.t_right_k
                ),
            });
        }
        ChainSolution {
            n_particles: n,
            strain: (load.left_displacement_m + load.right_displacement_m) / chain.spec().length_ref(),
            stress_pa: right.force_n / area,
            heat_flow_w: right.heat_flow_w,
            wall_force_n: right.force_n,
            left_force_n: left.force_n,
            right_force_n: right.force_n,
            left_heat_flow_w: left.heat_flow_w,
            right_heat_flow_w: -right.heat_flow_w,
            converged: report.is_some() || records.iter().all(|r| r.force_n == 0.0),
            newton_iterations: report.map_or(0, |r| r.newton_iterations),
            load_steps: report.map_or(0, |r| r.steps),
            step_cuts: report.map_or(0, |r| r.cuts),
            path: report.map(|r| r.path),
            force_residual: report.map_or(0.0, |r| r.force_residual),
            heat_residual: report.map_or(0.0, |r| r.heat_residual),
            warnings,
            particles,
            contacts: std::iter::once(left).chain(pairs).chain(std::iter::once(right)).collect(),
        }
    }
}
