//! The interface problem of one load step: particle zones next to the
//! walls, the rod between them, the walls' loads. Unknowns: for every
//! interface present, its displacement along x (global, m) and temperature
//! (K). Two views of the same equations:
//!
//! - the Dirichlet-Neumann map H (Gauss-Seidel): each zone takes (u, T) of
//!   its interface and returns force and heat flow; the rod takes that force
//!   and heat flow at the end (Neumann) with the other end held (Dirichlet)
//!   and returns the end's new (u, T). Fixed point: H(x) = x.
//! - the Dirichlet-Dirichlet residual r(x): zones and rod both take (u, T)
//!   at every interface; r = zone fluxes minus rod fluxes (force balance,
//!   heat balance). Root: r(x) = 0 (Newton).
//!
//! Every evaluation starts each component from the step's saved state
//! (restore, set, step), so an evaluation is a pure function of x and a
//! failed or abandoned iterate never leaks into the next one.

use super::component::{InterfaceComponent, Port};
use super::{MultiscaleError, Result};

/// Loads on the two walls of the column (design.md conventions: motion into the bed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallLoads {
    pub left_displacement_m: f64,
    pub right_displacement_m: f64,
    pub t_left_k: f64,
    pub t_right_k: f64,
}

/// One interface: where it sits and the scales its unknowns and residuals are measured in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interface {
    /// Reference coordinate of the interface from the left wall (m).
    pub x_ref_m: f64,
    /// Displacement and temperature scales (the iteration converges on x / scale).
    pub displacement_scale_m: f64,
    pub temperature_scale_k: f64,
}

pub struct InterfaceProblem {
    pub left: Option<Box<dyn InterfaceComponent>>,
    pub rod: Box<dyn InterfaceComponent>,
    pub right: Option<Box<dyn InterfaceComponent>>,
    /// The interfaces present: left first (when a left zone exists), then right.
    pub interfaces: Vec<Interface>,
    pub walls: WallLoads,
    /// Component evaluations (zone or rod steps) spent so far.
    pub evaluations: usize,
}

fn finite(v: f64, what: &str) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(MultiscaleError::Component {
            component: what.into(),
            message: format!("returned a non-finite value ({v})"),
        })
    }
}

impl InterfaceProblem {
    pub fn n(&self) -> usize {
        2 * self.interfaces.len()
    }

    /// Saves every component's state: the step's start, what `restore` returns to.
    pub fn save(&mut self) -> Result<()> {
        for c in self.components() {
            c.save()?;
        }
        Ok(())
    }

    fn components(&mut self) -> Vec<&mut Box<dyn InterfaceComponent>> {
        let mut v = Vec::with_capacity(3);
        if let Some(l) = self.left.as_mut() {
            v.push(l);
        }
        v.push(&mut self.rod);
        if let Some(r) = self.right.as_mut() {
            v.push(r);
        }
        v
    }

    /// Indices into x of the left and right interface, if present.
    fn slots(&self) -> (Option<usize>, Option<usize>) {
        let l = self.left.as_ref().map(|_| 0);
        let r = self.right.as_ref().map(|_| if self.left.is_some() { 2 } else { 0 });
        (l, r)
    }

    /// Scale of every unknown.
    pub fn scales(&self) -> Vec<f64> {
        self.interfaces
            .iter()
            .flat_map(|i| [i.displacement_scale_m, i.temperature_scale_k])
            .collect()
    }

    /// The first guess: displacement and temperature linear between the walls.
    pub fn linear_guess(&self, length_m: f64) -> Vec<f64> {
        let w = self.walls;
        let (ul, ur) = (w.left_displacement_m, -w.right_displacement_m);
        self.interfaces
            .iter()
            .flat_map(|i| {
                let f = i.x_ref_m / length_m;
                [ul + f * (ur - ul), w.t_left_k + f * (w.t_right_k - w.t_left_k)]
            })
            .collect()
    }

    /// Left zone at interface (u, T): (force, heat flow out of the zone into the interface).
    pub fn left_zone(&mut self, u: f64, t: f64) -> Result<[f64; 2]> {
        let w = self.walls;
        let z = self.left.as_mut().expect("left zone");
        z.restore()?;
        z.set(Port::LeftDisplacement, w.left_displacement_m)?;
        z.set(Port::LeftTemperature, w.t_left_k)?;
        z.set(Port::RightDisplacement, -u)?;
        z.set(Port::RightTemperature, t)?;
        z.step()?;
        self.evaluations += 1;
        Ok([
            finite(z.get(Port::RightForce)?, "left zone")?,
            finite(z.get(Port::RightHeatFlow)?, "left zone")?,
        ])
    }

    /// Right zone at interface (u, T): (force, heat flow out of the zone into the interface).
    pub fn right_zone(&mut self, u: f64, t: f64) -> Result<[f64; 2]> {
        let w = self.walls;
        let z = self.right.as_mut().expect("right zone");
        z.restore()?;
        z.set(Port::LeftDisplacement, u)?;
        z.set(Port::LeftTemperature, t)?;
        z.set(Port::RightDisplacement, w.right_displacement_m)?;
        z.set(Port::RightTemperature, w.t_right_k)?;
        z.step()?;
        self.evaluations += 1;
        Ok([
            finite(z.get(Port::LeftForce)?, "right zone")?,
            finite(z.get(Port::LeftHeatFlow)?, "right zone")?,
        ])
    }

    /// Sets the rod's left end to Dirichlet from x (or the wall when no left zone).
    fn rod_left_dirichlet(&mut self, x: &[f64]) -> Result<()> {
        let (l, _) = self.slots();
        let (u, t) = match l {
            Some(i) => (x[i], x[i + 1]),
            None => (self.walls.left_displacement_m, self.walls.t_left_k),
        };
        self.rod.set(Port::LeftDisplacement, u)?;
        self.rod.set(Port::LeftTemperature, t)
    }

    fn rod_right_dirichlet(&mut self, x: &[f64]) -> Result<()> {
        let (_, r) = self.slots();
        let (d, t) = match r {
            Some(i) => (-x[i], x[i + 1]),
            None => (self.walls.right_displacement_m, self.walls.t_right_k),
        };
        self.rod.set(Port::RightDisplacement, d)?;
        self.rod.set(Port::RightTemperature, t)
    }

    /// The rod held at both ends: [left force, left heat out, right force, right heat out].
    pub fn rod_dirichlet(&mut self, x: &[f64]) -> Result<[f64; 4]> {
        self.rod.restore()?;
        self.rod_left_dirichlet(x)?;
        self.rod_right_dirichlet(x)?;
        self.rod.step()?;
        self.evaluations += 1;
        let mut o = [0.0; 4];
        for (k, p) in [Port::LeftForce, Port::LeftHeatFlow, Port::RightForce, Port::RightHeatFlow]
            .into_iter()
            .enumerate()
        {
            o[k] = finite(self.rod.get(p)?, "rod")?;
        }
        Ok(o)
    }

    /// Zone fluxes at x, in the order of the unknowns.
    pub fn zone_fluxes(&mut self, x: &[f64]) -> Result<Vec<f64>> {
        let (l, r) = self.slots();
        let mut f = vec![0.0; self.n()];
        if let Some(i) = l {
            let v = self.left_zone(x[i], x[i + 1])?;
            f[i..i + 2].copy_from_slice(&v);
        }
        if let Some(i) = r {
            let v = self.right_zone(x[i], x[i + 1])?;
            f[i..i + 2].copy_from_slice(&v);
        }
        Ok(f)
    }

    /// The balance residual r(x) = zone flux - rod flux (force), zone heat + rod heat (heat), unscaled.
    pub fn residual_parts(&mut self, zone: &[f64], x: &[f64]) -> Result<Vec<f64>> {
        let rod = self.rod_dirichlet(x)?;
        let (l, r) = self.slots();
        let mut res = vec![0.0; self.n()];
        if let Some(i) = l {
            res[i] = zone[i] - rod[0];
            res[i + 1] = zone[i + 1] + rod[1];
        }
        if let Some(i) = r {
            res[i] = zone[i] - rod[2];
            res[i + 1] = zone[i + 1] + rod[3];
        }
        Ok(res)
    }

    /// The Dirichlet-Neumann Gauss-Seidel map H(x); also returns the zone fluxes at x.
    pub fn dn_map(&mut self, x: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
        let (l, r) = self.slots();
        let zone = self.zone_fluxes(x)?;
        let mut out = x.to_vec();
        if let Some(i) = l {
            self.rod.restore()?;
            self.rod.set(Port::LeftForce, zone[i].max(0.0))?;
            self.rod.set(Port::LeftHeatFlow, -zone[i + 1])?;
            self.rod_right_dirichlet(x)?;
            self.rod.step()?;
            self.evaluations += 1;
            out[i] = finite(self.rod.get(Port::LeftDisplacement)?, "rod")?;
            out[i + 1] = finite(self.rod.get(Port::LeftTemperature)?, "rod")?;
        }
        if let Some(i) = r {
            self.rod.restore()?;
            self.rod_left_dirichlet(&out)?;
            self.rod.set(Port::RightForce, zone[i].max(0.0))?;
            self.rod.set(Port::RightHeatFlow, -zone[i + 1])?;
            self.rod.step()?;
            self.evaluations += 1;
            out[i] = -finite(self.rod.get(Port::RightDisplacement)?, "rod")?;
            out[i + 1] = finite(self.rod.get(Port::RightTemperature)?, "rod")?;
        }
        Ok((out, zone))
    }

    /// d(zone flux)/d(interface unknowns), 2x2 per zone (row-major: dF/du, dF/dT, dQ/du, dQ/dT),
    /// from the components' derivatives when they provide them, else by differences.
    pub fn zone_jacobian(&mut self, x: &[f64], zone: &[f64]) -> Result<Vec<[f64; 4]>> {
        let (l, r) = self.slots();
        let scales = self.scales();
        let mut out = Vec::new();
        for (slot, left_side) in [(l, true), (r, false)] {
            let Some(i) = slot else { continue };
            // ports of the interface end of this zone and the sign of its displacement input
            let (pd, pt, pf, pq, sign) = if left_side {
                (
                    Port::RightDisplacement,
                    Port::RightTemperature,
                    Port::RightForce,
                    Port::RightHeatFlow,
                    -1.0,
                )
            } else {
                (
                    Port::LeftDisplacement,
                    Port::LeftTemperature,
                    Port::LeftForce,
                    Port::LeftHeatFlow,
                    1.0,
                )
            };
            // the zone's current state is the solve at x (the last evaluation)
            let c = if left_side { self.left.as_mut() } else { self.right.as_mut() }.expect("zone");
            // one column per input (an FMU gives both outputs in one call)
            if let (Some(du), Some(dt)) = (c.derivatives(&[pf, pq], pd)?, c.derivatives(&[pf, pq], pt)?) {
                out.push([du[0] * sign, dt[0], du[1] * sign, dt[1]]);
                continue;
            }
            let mut j = [0.0; 4];
            for k in 0..2 {
                let h = 1e-6 * scales[i + k];
                let mut xp = [x[i], x[i + 1]];
                xp[k] += h;
                let v = if left_side {
                    self.left_zone(xp[0], xp[1])?
                } else {
                    self.right_zone(xp[0], xp[1])?
                };
                j[k] = (v[0] - zone[i]) / h;
                j[2 + k] = (v[1] - zone[i + 1]) / h;
            }
            out.push(j);
        }
        Ok(out)
    }
}
