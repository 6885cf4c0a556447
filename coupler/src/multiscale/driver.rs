//! The coupled column over its load path: zones built by a [`ZoneFactory`],
//! the load ramped in steps (or any path of wall loads), at every step the
//! interface iterated to its tolerance from the step's saved states
//! (rollback: each iterate restarts the components from there), and with
//! `--zones auto` the zones adapted at every step against the user's
//! tolerance: grown (the step solved again with the larger zones) while the
//! indicator's error estimate exceeds it, shrunk when a layout with smaller
//! zones meets it too (tried when the estimate is below a quarter of it).

use super::component::{InterfaceComponent, Port};
use super::indicator::{self, ZoneDiscrepancy};
pub use super::interface::WallLoads;
use super::interface::{Interface, InterfaceProblem};
use super::schemes::{self, Scheme, SchemeOptions};
use super::{MultiscaleError, Result};
use serde::Serialize;

/// What a component stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ZoneKind {
    /// Particles next to the left wall; their right wall is the interface.
    Left,
    /// Particles next to the right wall; their left wall is the interface.
    Right,
    /// Every particle, wall to wall (zones covering the column).
    Full,
}

/// Builds the components of a layout.
pub trait ZoneFactory {
    fn total_particles(&self) -> usize;
    /// Reference length of the column per particle (m).
    fn pitch_m(&self) -> f64;
    fn t_ref_k(&self) -> f64;
    /// A particle zone of n particles.
    fn zone(&mut self, kind: ZoneKind, n: usize) -> Result<Box<dyn InterfaceComponent>>;
    /// The continuum standing for n particles.
    fn rod(&mut self, n: usize) -> Result<Box<dyn InterfaceComponent>>;
    /// A rod over the whole column for the interfaces' first guess only (it
    /// never enters an answer); one that gives a `profile` makes the guess
    /// good. Default: `rod`.
    fn guess_rod(&mut self, n: usize) -> Result<Box<dyn InterfaceComponent>> {
        self.rod(n)
    }
    /// The rod the indicator lays over a zone's span (a measurement that
    /// decides zone sizes, never part of an answer). Default: `rod`.
    fn indicator_rod(&mut self, n: usize) -> Result<Box<dyn InterfaceComponent>> {
        self.rod(n)
    }
    /// The column's free thermal expansion at these wall temperatures (m,
    /// an estimate): with the wall stroke, the displacement scale of the
    /// interfaces. Walls that do not move (eps = 0) still compress a heated
    /// column by its expansion. Default 0.
    fn expansion_m(&self, _loads: &WallLoads) -> f64 {
        0.0
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Zones {
    Fixed(usize, usize),
    /// Zones grown from `start` particles (each side, x4 per growth) until the estimate <= tolerance.
    Auto {
        tolerance: f64,
        start: usize,
    },
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriverOptions {
    pub scheme: Scheme,
    /// Interface tolerance on the scaled unknowns.
    pub interface_tolerance: f64,
    pub max_iterations: usize,
    pub steps: usize,
    /// Heat flows below this are compared absolutely by the indicator (W).
    pub heat_floor_w: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepRecord {
    pub step: usize,
    pub left_particles: usize,
    pub right_particles: usize,
    pub interface_iterations: usize,
    pub residual: f64,
    /// The interface stopped at its unknowns' round-off floor, `residual`
    /// above the tolerance (a load at round-off: schemes.rs).
    pub roundoff_floor: bool,
    pub estimate: f64,
    /// What the zone adaptation did at this step.
    pub layout: LayoutEvent,
}

/// The zone adaptation at one step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LayoutEvent {
    Kept,
    /// The estimate exceeded the tolerance: the step was solved again with larger zones.
    Grown,
    /// The estimate was far within the tolerance: smaller zones met it too and were kept.
    Shrunk,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoupledResult {
    pub left_particles: usize,
    pub right_particles: usize,
    pub continuum_particles: usize,
    /// Force on the right wall (N, compressive positive) and on the left.
    pub right_force_n: f64,
    pub left_force_n: f64,
    /// Heat flow through the column from the right wall towards the left (W).
    pub heat_flow_w: f64,
    /// Interface iterations of the accepted solves, summed over the steps.
    pub interface_iterations: usize,
    /// All interface iterations spent, including layouts the indicator rejected.
    pub total_iterations: usize,
    pub evaluations: usize,
    pub estimate: f64,
    pub discrepancies: Vec<ZoneDiscrepancy>,
    pub steps: Vec<StepRecord>,
    /// (reference x from the left wall, displacement along x, temperature) of
    /// the zones' particle centres and the rod's nodes, left to right.
    pub field: Vec<[f64; 3]>,
    /// The components' validity warnings at the answer, "component: kind: message".
    pub warnings: Vec<String>,
    /// (reference x from the left wall, displacement along x, temperature)
    /// of each interface at the answer, left to right (none for the full
    /// chain or a slack column).
    pub interfaces: Vec<[f64; 3]>,
}

pub struct Driver<'a, F: ZoneFactory> {
    pub factory: &'a mut F,
    pub options: DriverOptions,
}

enum Layout {
    Full(Box<dyn InterfaceComponent>),
    Coupled(InterfaceProblem),
}

impl<'a, F: ZoneFactory> Driver<'a, F> {
    pub fn new(factory: &'a mut F, options: DriverOptions) -> Result<Self> {
        if options.steps == 0 || options.steps > 100_000 {
            return Err(MultiscaleError::Invalid {
                field: "steps",
                value: options.steps.to_string(),
                allowed: "1 to 100000",
            });
        }
        if !(options.interface_tolerance > 0.0 && options.interface_tolerance < 1.0) {
            return Err(MultiscaleError::Invalid {
                field: "interface tolerance",
                value: options.interface_tolerance.to_string(),
                allowed: "between 0 and 1 (exclusive)",
            });
        }
        Ok(Driver { factory, options })
    }

    fn layout(&mut self, nl: usize, nr: usize, loads: &WallLoads) -> Result<Layout> {
        let n = self.factory.total_particles();
        if nl + nr >= n {
            let mut full = self.factory.zone(ZoneKind::Full, n)?;
            full.save()?;
            return Ok(Layout::Full(full));
        }
        let m = n - nl - nr;
        let pitch = self.factory.pitch_m();
        // what compresses the column: the walls' stroke and its blocked expansion
        let stroke = ((loads.left_displacement_m + loads.right_displacement_m).abs() + self.factory.expansion_m(loads))
            .max(1e-12 * pitch * n as f64);
        let dt = (loads.t_right_k - loads.t_left_k).abs().max(1.0);
        let iface = |k: usize, x: f64| Interface {
            x_ref_m: x,
            // a change of s moves the zone's strain (and its temperature drop) by ~1/(N) of the total,
            // so the scaled tolerance is a relative tolerance on the zone's force and heat flow
            displacement_scale_m: stroke * k as f64 / n as f64,
            temperature_scale_k: dt * k as f64 / n as f64,
        };
        let mut interfaces = Vec::new();
        let left = if nl > 0 {
            interfaces.push(iface(nl, nl as f64 * pitch));
            Some(self.factory.zone(ZoneKind::Left, nl)?)
        } else {
            None
        };
        let right = if nr > 0 {
            interfaces.push(iface(nr, (n - nr) as f64 * pitch));
            Some(self.factory.zone(ZoneKind::Right, nr)?)
        } else {
            None
        };
        let rod = self.factory.rod(m)?;
        let mut p = InterfaceProblem {
            left,
            rod,
            right,
            interfaces,
            walls: *loads,
            evaluations: 0,
        };
        p.save()?;
        Ok(Layout::Coupled(p))
    }

    /// Solves the column under `loads` (ramped from the reference state in `options.steps` steps).
    pub fn run(&mut self, loads: WallLoads, zones: Zones) -> Result<CoupledResult> {
        let t_ref = self.factory.t_ref_k();
        let s = self.options.steps;
        let path: Vec<WallLoads> = (1..=s)
            .map(|k| {
                let f = k as f64 / s as f64;
                WallLoads {
                    left_displacement_m: f * loads.left_displacement_m,
                    right_displacement_m: f * loads.right_displacement_m,
                    t_left_k: t_ref + f * (loads.t_left_k - t_ref),
                    t_right_k: t_ref + f * (loads.t_right_k - t_ref),
                }
            })
            .collect();
        self.run_path(&path, zones)
    }

    /// Solves the column along a load path (the wall loads at the end of each
    /// step, from the reference state). With `Zones::Auto` the layout adapts
    /// at every step: when the indicator's estimate E exceeds the tolerance the
    /// step is solved again with larger zones; when E < tolerance / 4 a layout
    /// with zones a quarter the size (not below `start`) is tried on the same
    /// step and kept if its own E is within the tolerance. The 1D static
    /// problem is path-independent (no friction, no plasticity), so a layout
    /// built at step k is solved from the reference state straight to step
    /// k's loads; the components' saved states are then the step's.
    pub fn run_path(&mut self, path: &[WallLoads], zones: Zones) -> Result<CoupledResult> {
        let n = self.factory.total_particles();
        if path.is_empty() || path.len() > 100_000 {
            return Err(MultiscaleError::Invalid {
                field: "load path",
                value: format!("{} steps", path.len()),
                allowed: "1 to 100000 steps",
            });
        }
        let (mut nl, mut nr, auto, start) = match zones {
            Zones::Fixed(l, r) => (l, r, None, 0),
            Zones::Auto { tolerance, start } => {
                if !(tolerance > 0.0 && tolerance.is_finite()) {
                    return Err(MultiscaleError::Invalid {
                        field: "tolerance",
                        value: tolerance.to_string(),
                        allowed: "> 0",
                    });
                }
                let s = start.clamp(1, (n / 4).max(1));
                (s, s, Some(tolerance), s)
            }
        };
        if nl + nr >= n {
            (nl, nr) = (n, 0);
        }
        let mut layout = self.layout(nl, nr, &path[0])?;
        let mut history: Vec<Vec<f64>> = Vec::new();
        let mut records = Vec::with_capacity(path.len());
        let (mut spent, mut iterations) = (0, 0);
        let mut last = StepOutcome::default();
        for (k, loads) in path.iter().enumerate() {
            let step = k + 1;
            let mut event = LayoutEvent::Kept;
            let mut out;
            let mut tries = 0;
            loop {
                out = match self.solve_step(&mut layout, nl, nr, loads, &history, step) {
                    Ok(o) => o,
                    // a component could not follow its own path from the last
                    // step's state (e.g. a chain cooled back: contacts
                    // unloading from the hot state); the problem is
                    // path-independent, so solve it again from the reference
                    // state with fresh components
                    Err(_) if step > 1 => {
                        layout = self.layout(nl, nr, loads)?;
                        history.clear();
                        self.solve_step(&mut layout, nl, nr, loads, &history, step)?
                    }
                    Err(e) => return Err(e),
                };
                spent += out.iterations;
                let Some(tol) = auto else { break };
                if out.estimate <= tol || nl + nr >= n {
                    break;
                }
                // grow, and solve this step again with the larger zones
                tries += 1;
                if tries > 16 {
                    return Err(MultiscaleError::Invalid {
                        field: "zones",
                        value: format!("{nl},{nr} after {tries} growths at step {step}"),
                        allowed: "a layout whose estimate meets the tolerance",
                    });
                }
                (nl, nr) = grown(n, nl, nr, &out.discrepancies, tol);
                layout = self.layout(nl, nr, loads)?;
                history.clear();
                event = LayoutEvent::Grown;
            }
            save(&mut layout)?;
            iterations += out.iterations;
            if let Some(x) = out.x.take() {
                history.push(x);
            }
            // try a smaller layout where this one is far more accurate than asked
            if let (Some(tol), LayoutEvent::Kept) = (auto, event) {
                if out.estimate < 0.25 * tol {
                    if let Some((sl, sr)) = shrunk(n, nl, nr, start) {
                        let mut candidate = self.layout(sl, sr, loads)?;
                        let c = self.solve_step(&mut candidate, sl, sr, loads, &[], step)?;
                        spent += c.iterations;
                        if c.estimate <= tol {
                            save(&mut candidate)?;
                            (layout, nl, nr) = (candidate, sl, sr);
                            history = c.x.iter().cloned().collect();
                            iterations += c.iterations;
                            out = c;
                            event = LayoutEvent::Shrunk;
                        }
                    }
                }
            }
            let (l, r) = if nl + nr >= n { (n, 0) } else { (nl, nr) };
            records.push(StepRecord {
                step,
                left_particles: l,
                right_particles: r,
                interface_iterations: out.iterations,
                residual: out.residual,
                roundoff_floor: out.roundoff_floor,
                estimate: out.estimate,
                layout: event,
            });
            last = out;
        }
        self.finish(layout, nl, nr, iterations, spent, last, records)
    }

    /// One step with a given layout: the interface iterated to its tolerance
    /// from the layout's saved states, and the indicator measured there.
    fn solve_step(
        &mut self,
        layout: &mut Layout,
        nl: usize,
        nr: usize,
        loads: &WallLoads,
        history: &[Vec<f64>],
        step: usize,
    ) -> Result<StepOutcome> {
        let n = self.factory.total_particles();
        let length = n as f64 * self.factory.pitch_m();
        match layout {
            Layout::Full(c) => {
                c.restore()?;
                set_walls(c.as_mut(), loads)?;
                c.step()?;
                Ok(StepOutcome::default())
            }
            Layout::Coupled(p) => {
                p.walls = *loads;
                // guess: the rod over the column at the first step, extrapolated from the last two steps after
                let mut x = match history.len() {
                    0 | 1 => match predictor(self.factory, p, length)? {
                        Guess::At(x) => x,
                        // no contact anywhere: nothing for the interfaces to balance
                        Guess::Slack(field) => {
                            return Ok(StepOutcome {
                                x: Some(p.linear_guess(length)),
                                slack: Some(field),
                                ..StepOutcome::default()
                            })
                        }
                    },
                    h => history[h - 1].iter().zip(&history[h - 2]).map(|(a, b)| 2.0 * a - b).collect(),
                };
                let m = n - nl - nr;
                let nz = if nl > 0 && nr > 0 { nl.min(nr) } else { nl.max(nr) };
                let o = SchemeOptions {
                    scheme: self.options.scheme,
                    tolerance: self.options.interface_tolerance,
                    max_iterations: self.options.max_iterations,
                    omega_start: nz as f64 / (nz + m) as f64,
                };
                let rep = schemes::solve(p, &mut x, &o, step)?;
                let d = discrepancies(self.factory, p, &x, self.options.heat_floor_w)?;
                Ok(StepOutcome {
                    iterations: rep.iterations,
                    residual: rep.residual,
                    roundoff_floor: rep.at_roundoff_floor,
                    estimate: indicator::estimate(m, n, &d),
                    discrepancies: d,
                    x: Some(x),
                    slack: None,
                })
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn finish(
        &mut self,
        mut layout: Layout,
        nl: usize,
        nr: usize,
        iterations: usize,
        spent: usize,
        last: StepOutcome,
        records: Vec<StepRecord>,
    ) -> Result<CoupledResult> {
        let n = self.factory.total_particles();
        let (left_force_n, right_force_n, heat_flow_w, field, evaluations) = match &mut layout {
            // a slack column: no force, and no heat without a contact to carry it
            Layout::Coupled(p) if last.slack.is_some() => (0.0, 0.0, 0.0, last.slack.clone().unwrap_or_default(), p.evaluations),
            Layout::Full(c) => {
                let field = offset_profile(c.as_mut(), 0.0)?;
                (
                    c.get(Port::LeftForce)?,
                    c.get(Port::RightForce)?,
                    -c.get(Port::RightHeatFlow)?,
                    field,
                    records.len(),
                )
            }
            Layout::Coupled(p) => {
                let pitch = self.factory.pitch_m();
                let mut field = Vec::new();
                if let Some(z) = p.left.as_mut() {
                    field.extend(offset_profile(z.as_mut(), 0.0)?);
                }
                field.extend(offset_profile(p.rod.as_mut(), nl as f64 * pitch)?);
                if let Some(z) = p.right.as_mut() {
                    field.extend(offset_profile(z.as_mut(), (n - nr) as f64 * pitch)?);
                }
                let lf = match p.left.as_mut() {
                    Some(z) => z.get(Port::LeftForce)?,
                    None => p.rod.get(Port::LeftForce)?,
                };
                let (rf, rq) = match p.right.as_mut() {
                    Some(z) => (z.get(Port::RightForce)?, z.get(Port::RightHeatFlow)?),
                    None => (p.rod.get(Port::RightForce)?, p.rod.get(Port::RightHeatFlow)?),
                };
                (lf, rf, -rq, field, p.evaluations)
            }
        };
        let mut interfaces = Vec::new();
        if let (Layout::Coupled(p), None) = (&mut layout, &last.slack) {
            let pitch = self.factory.pitch_m();
            if let Some(z) = p.left.as_mut() {
                interfaces.push([nl as f64 * pitch, -z.get(Port::RightDisplacement)?, z.get(Port::RightTemperature)?]);
            }
            if let Some(z) = p.right.as_mut() {
                interfaces.push([
                    (n - nr) as f64 * pitch,
                    z.get(Port::LeftDisplacement)?,
                    z.get(Port::LeftTemperature)?,
                ]);
            }
        }
        let mut warnings = Vec::new();
        let mut collect = |c: &mut dyn InterfaceComponent| -> Result<()> {
            let name = c.name().to_string();
            warnings.extend(c.warnings()?.into_iter().map(|w| format!("{name}: {w}")));
            Ok(())
        };
        match &mut layout {
            Layout::Full(c) => collect(c.as_mut())?,
            Layout::Coupled(_) if last.slack.is_some() => {}
            Layout::Coupled(p) => {
                if let Some(z) = p.left.as_mut() {
                    collect(z.as_mut())?;
                }
                collect(p.rod.as_mut())?;
                if let Some(z) = p.right.as_mut() {
                    collect(z.as_mut())?;
                }
            }
        }
        let (l, r) = if nl + nr >= n { (n, 0) } else { (nl, nr) };
        Ok(CoupledResult {
            left_particles: l,
            right_particles: r,
            continuum_particles: n - l - r,
            right_force_n,
            left_force_n,
            heat_flow_w,
            interface_iterations: iterations,
            total_iterations: spent,
            evaluations,
            estimate: last.estimate,
            discrepancies: last.discrepancies,
            steps: records,
            field,
            warnings,
            interfaces,
        })
    }
}

/// A solved step of one layout.
#[derive(Default)]
struct StepOutcome {
    iterations: usize,
    residual: f64,
    roundoff_floor: bool,
    estimate: f64,
    discrepancies: Vec<ZoneDiscrepancy>,
    /// The interface values (None for the full chain).
    x: Option<Vec<f64>>,
    /// The column is slack (the rod over it touches no wall): its answer is
    /// zero force and heat flow, with this field (the rod's).
    slack: Option<Vec<[f64; 3]>>,
}

fn save(layout: &mut Layout) -> Result<()> {
    match layout {
        Layout::Full(c) => c.save(),
        Layout::Coupled(p) => p.save(),
    }
}

/// Larger zones for an estimate over the tolerance. E = (M / N) d <= tol
/// needs a rod share M / N <= tol / d: the zone(s) whose discrepancy is
/// within half of the worst jump to that many particles (at least x4);
/// zones that would cover the column become the full chain (n, 0).
fn grown(n: usize, nl: usize, nr: usize, d: &[ZoneDiscrepancy], tol: f64) -> (usize, usize) {
    let worst = d.iter().map(|z| z.worst()).fold(0.0, f64::max);
    let needed = (n as f64 * (1.0 - tol / worst.max(f64::MIN_POSITIVE))).max(0.0).ceil() as usize;
    let growing = d.iter().filter(|z| z.worst() >= 0.5 * worst).count().max(1);
    let grow = |k: usize, z: Option<&ZoneDiscrepancy>| match z {
        Some(z) if z.worst() >= 0.5 * worst => (4 * k).max(needed / growing).max(1),
        _ => k,
    };
    let (dl, dr) = (
        d.iter().find(|z| z.particles == nl && nl > 0),
        d.iter().rev().find(|z| z.particles == nr && nr > 0),
    );
    let (gl, gr) = (grow(nl, dl), grow(nr, dr));
    if gl + gr >= n {
        (n, 0)
    } else {
        (gl, gr)
    }
}

/// The next smaller layout to try: each zone a quarter (not below `start`);
/// from the full chain, an eighth of the column per side. None when nothing shrinks.
fn shrunk(n: usize, nl: usize, nr: usize, start: usize) -> Option<(usize, usize)> {
    let (sl, sr) = if nl + nr >= n {
        let s = (n / 8).max(start);
        (s, s)
    } else {
        let q = |k: usize| if k > start { (k / 4).max(start) } else { k };
        (q(nl), q(nr))
    };
    ((sl, sr) != (nl, nr) && sl + sr < n).then_some((sl, sr))
}

/// What the rod over the whole column says about a step.
enum Guess {
    /// The interface values to start from.
    At(Vec<f64>),
    /// The column carries no force: with the rod's field.
    Slack(Vec<[f64; 3]>),
}

/// The first guess at the interfaces: the rod over the whole column (one
/// cheap solve), interpolated at the interfaces; linear between the walls
/// when the rod gives no profile or fails. When that rod carries no force
/// at either wall the column is slack: in 1D the force is the same at every
/// contact, so one open contact unloads all of them, and with no path for
/// heat the heat flow is zero too. The rod's free length is the chain's
/// (exactly so at uniform temperature; within the rod's expansion error,
/// ~1e-3 of the thermal strain, when heated), so only a column within that
/// of touching can be judged differently from the full chain.
fn predictor<F: ZoneFactory>(f: &mut F, p: &InterfaceProblem, length: f64) -> Result<Guess> {
    let linear = p.linear_guess(length);
    let mut rod = f.guess_rod(f.total_particles())?;
    set_walls(rod.as_mut(), &p.walls)?;
    if rod.step().is_err() {
        return Ok(Guess::At(linear));
    }
    if rod.get(Port::LeftForce)? == 0.0 && rod.get(Port::RightForce)? == 0.0 {
        return Ok(Guess::Slack(rod.profile()?.unwrap_or_default()));
    }
    let Some(prof) = rod.profile()? else {
        return Ok(Guess::At(linear));
    };
    if prof.len() < 2 {
        return Ok(Guess::At(linear));
    }
    let mut x = Vec::with_capacity(linear.len());
    for i in &p.interfaces {
        let k = prof.partition_point(|q| q[0] < i.x_ref_m).clamp(1, prof.len() - 1);
        let (a, b) = (prof[k - 1], prof[k]);
        let w = if b[0] > a[0] {
            ((i.x_ref_m - a[0]) / (b[0] - a[0])).clamp(0.0, 1.0)
        } else {
            0.0
        };
        x.push(a[1] + w * (b[1] - a[1]));
        x.push(a[2] + w * (b[2] - a[2]));
    }
    Ok(Guess::At(x))
}

fn set_walls(c: &mut dyn InterfaceComponent, w: &WallLoads) -> Result<()> {
    c.set(Port::LeftDisplacement, w.left_displacement_m)?;
    c.set(Port::LeftTemperature, w.t_left_k)?;
    c.set(Port::RightDisplacement, w.right_displacement_m)?;
    c.set(Port::RightTemperature, w.t_right_k)
}

fn offset_profile(c: &mut dyn InterfaceComponent, x0: f64) -> Result<Vec<[f64; 3]>> {
    Ok(c.profile()?
        .unwrap_or_default()
        .into_iter()
        .map(|[x, u, t]| [x + x0, u, t])
        .collect())
}

/// The indicator's measurement: a rod over each zone's span, held where the zone is held.
fn discrepancies<F: ZoneFactory>(f: &mut F, p: &mut InterfaceProblem, x: &[f64], heat_floor: f64) -> Result<Vec<ZoneDiscrepancy>> {
    let w = p.walls;
    let mut out = Vec::new();
    let mut i = 0;
    for (present, left) in [(p.left.is_some(), true), (p.right.is_some(), false)] {
        if !present {
            continue;
        }
        let (u, t) = (x[i], x[i + 1]);
        i += 2;
        let (zf, zq) = {
            let z = if left { p.left.as_mut() } else { p.right.as_mut() }.expect("zone");
            let (pf, pq) = if left {
                (Port::RightForce, Port::RightHeatFlow)
            } else {
                (Port::LeftForce, Port::LeftHeatFlow)
            };
            (z.get(pf)?, z.get(pq)?)
        };
        let nz = zone_particles(p, left, f)?;
        let mut rod = f.indicator_rod(nz)?;
        let loads = if left {
            WallLoads {
                left_displacement_m: w.left_displacement_m,
                t_left_k: w.t_left_k,
                right_displacement_m: -u,
                t_right_k: t,
            }
        } else {
            WallLoads {
                left_displacement_m: u,
                t_left_k: t,
                right_displacement_m: w.right_displacement_m,
                t_right_k: w.t_right_k,
            }
        };
        set_walls(rod.as_mut(), &loads)?;
        rod.step()?;
        let (rf, rq) = if left {
            (rod.get(Port::RightForce)?, rod.get(Port::RightHeatFlow)?)
        } else {
            (rod.get(Port::LeftForce)?, rod.get(Port::LeftHeatFlow)?)
        };
        out.push(ZoneDiscrepancy {
            particles: nz,
            force_rel: indicator::rel(rf, zf, f64::MIN_POSITIVE),
            heat_rel: indicator::rel(rq, zq, heat_floor),
        });
    }
    Ok(out)
}

fn zone_particles<F: ZoneFactory>(p: &InterfaceProblem, left: bool, f: &F) -> Result<usize> {
    let pitch = f.pitch_m();
    let n = f.total_particles();
    let k = if left { 0 } else { p.interfaces.len() - 1 };
    let x = p.interfaces[k].x_ref_m / pitch;
    Ok(if left { x.round() as usize } else { n - x.round() as usize })
}
