//! Continuum against particles (sections 4.4-4.6, 5.4): the same column as
//! a chain and as rods, at one load or over an (eps, Delta T) grid in parallel.
//! The left wall is at T_0 = T_ref, the right at T_0 + Delta T (the
//! dissertation's loading), the right wall moves in by eps L0.

use super::{Rod, RodBoundary, RodSpec};
use crate::chain::{self, ChainSolution, ChainSpec};
use crate::effective::{ExpansionModel, Packing};
use crate::error::Result;
use crate::fit_alpha::{self, AlphaFit};
use crate::load_path::PathOptions;
use rayon::prelude::*;
use serde::Serialize;

/// One rod's answer at a point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RodAnswer {
    pub model: String,
    pub stress_pa: f64,
    pub heat_flow_w: f64,
    /// (rod - chain) / chain.
    pub stress_rel: f64,
    pub heat_rel: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Point {
    pub eps: f64,
    pub delta_t_k: f64,
    pub chain_stress_pa: f64,
    pub chain_heat_flow_w: f64,
    pub rods: Vec<RodAnswer>,
    /// alpha_opt of section 4.6 (None when Delta T = 0).
    pub fit: Option<AlphaFit>,
}

/// What to compare.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    pub chain: ChainSpec,
    pub models: Vec<ExpansionModel>,
    pub cells: usize,
    pub packing: Packing,
    pub path: PathOptions,
}

impl Setup {
    pub fn rod_spec(&self, model: ExpansionModel) -> RodSpec {
        let mut s = RodSpec::for_chain(&self.chain, self.cells, model);
        s.packing = self.packing;
        s
    }
}

fn rel(a: f64, b: f64) -> f64 {
    if b != 0.0 {
        (a - b) / b
    } else if a == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}

/// The chain and every rod at one load; also returns the chain solution.
pub fn point_with_chain(setup: &Setup, eps: f64, delta_t: f64) -> Result<(Point, ChainSolution)> {
    let t0 = setup.chain.t_ref_k;
    let sol = chain::solve(setup.chain.clone(), eps, t0, t0 + delta_t, &setup.path)?;
    let mut rods = Vec::with_capacity(setup.models.len());
    for &m in &setup.models {
        let spec = setup.rod_spec(m);
        let bc = RodBoundary::strain(&spec, eps, t0, t0 + delta_t);
        let r = Rod::new(spec)?.solve(&bc)?;
        rods.push(RodAnswer {
            model: r.model.clone(),
            stress_pa: r.stress_pa,
            heat_flow_w: r.heat_flow_w,
            stress_rel: rel(r.stress_pa, sol.stress_pa),
            heat_rel: rel(r.heat_flow_w, sol.heat_flow_w),
        });
    }
    let fit = if delta_t != 0.0 {
        Some(fit_alpha::fit_chain(
            &sol,
            setup.chain.length_ref(),
            delta_t,
            setup.chain.material.expansion_per_k,
        )?)
    } else {
        None
    };
    Ok((
        Point {
            eps,
            delta_t_k: delta_t,
            chain_stress_pa: sol.stress_pa,
            chain_heat_flow_w: sol.heat_flow_w,
            rods,
            fit,
        },
        sol,
    ))
}

pub fn point(setup: &Setup, eps: f64, delta_t: f64) -> Result<Point> {
    Ok(point_with_chain(setup, eps, delta_t)?.0)
}

/// Every (eps, Delta T) pair, eps varying fastest, in parallel over points (rayon).
pub fn grid(setup: &Setup, eps: &[f64], delta_t: &[f64]) -> Result<Vec<Point>> {
    let pairs: Vec<(f64, f64)> = delta_t.iter().flat_map(|&d| eps.iter().map(move |&e| (e, d))).collect();
    pairs.par_iter().map(|&(e, d)| point(setup, e, d)).collect()
}
