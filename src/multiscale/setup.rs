//! A coupled case: the chain's spec and load, the component factories
//! (in-process or FMI), the coupled run, the full chain beside it and the
//! errors between them.

use super::fmi;
use super::in_process::{ChainComponent, RodComponent};
use crate::chain::{self, ChainLoad, ChainSolution, ChainSpec};
use crate::continuum::RodSpec;
use crate::effective::{AlphaForm, ExpansionModel};
use crate::load_path::PathOptions;
use hotpress_coupler::multiscale::driver::{Driver, DriverOptions, ZoneKind, Zones};
use hotpress_coupler::multiscale::{CoupledResult, InterfaceComponent, MultiscaleError, Port, Result, WallLoads, ZoneFactory};
use hotpress_coupler::Fmu;
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

/// Where the particle zones run.
#[derive(Clone)]
pub enum ComponentBackend {
    InProcess,
    /// Chain zones as instances of the chain FMU; the rod as an instance of
    /// the rod FMU when given (every scheme), else in-process.
    Fmi {
        chain: Arc<Fmu>,
        rod: Option<Arc<Fmu>>,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct CaseSpec {
    pub chain: ChainSpec,
    pub eps: f64,
    pub t_left_k: f64,
    pub t_right_k: f64,
    /// Cells of the rod at most (it has one per particle it stands for, up to this).
    pub rod_cells_max: usize,
    pub expansion: ExpansionModel,
    pub path: PathOptions,
    /// Newton takes the zones' sensitivities from the zones' own
    /// linearisation (true, the default: the chain FMU's directional
    /// derivatives through FMI, `chain::sensitivity` in process; one
    /// factorisation per iterate) or by differences of zone solves (false).
    /// The derivatives are as fast at the README's 16-particle zones and
    /// 20-35% faster at 200 and 2000, with the same iterations and answers
    /// to 1e-13 (docs/multiscale.md, "Schemes").
    pub zone_derivatives: bool,
}

impl CaseSpec {
    pub fn new(chain: ChainSpec, eps: f64, t_left_k: f64, t_right_k: f64) -> Self {
        CaseSpec {
            chain,
            eps,
            t_left_k,
            t_right_k,
            rod_cells_max: 2000,
            expansion: ExpansionModel::Improved(AlphaForm::Full),
            path: PathOptions::default(),
            zone_derivatives: true,
        }
    }

    pub fn loads(&self) -> crate::Result<WallLoads> {
        self.loads_at(self.eps, self.t_left_k, self.t_right_k)
    }

    /// The wall loads of another point of a load path (strain, wall temperatures).
    pub fn loads_at(&self, eps: f64, t_left_k: f64, t_right_k: f64) -> crate::Result<WallLoads> {
        let l = ChainLoad::strain(&self.chain, eps, t_left_k, t_right_k)?;
        Ok(WallLoads {
            left_displacement_m: l.left_displacement_m,
            right_displacement_m: l.right_displacement_m,
            t_left_k: l.t_left_k,
            t_right_k: l.t_right_k,
        })
    }

    /// Heat flow of 1 K across the column at the load's contact size: the indicator's floor.
    pub fn heat_floor_w(&self) -> f64 {
        let m = &self.chain.material;
        let a = self.chain.radius_m * self.eps.abs().max(1e-6).sqrt();
        2.0 * a * m.conductivity_w_per_mk / self.chain.n_particles as f64
    }
}

pub struct Factory<'a> {
    pub case: &'a CaseSpec,
    pub backend: ComponentBackend,
    pub built: usize,
    /// Time spent building components (FMI: instantiate, parameters, initialise), s.
    pub setup_s: f64,
}

/// The rod FMU's `model` for an expansion model (None: the FMU has no such model).
fn rod_model_name(e: ExpansionModel) -> Option<&'static str> {
    match e {
        ExpansionModel::Improved(AlphaForm::Full) => Some("improved-full"),
        ExpansionModel::Improved(AlphaForm::Approx) => Some("improved"),
        ExpansionModel::Improved(AlphaForm::FirstOrder) => Some("first-order"),
        ExpansionModel::Conventional => Some("conventional"),
        ExpansionModel::Fitted(_) => None,
    }
}

impl ZoneFactory for Factory<'_> {
    fn total_particles(&self) -> usize {
        self.case.chain.n_particles
    }

    fn pitch_m(&self) -> f64 {
        2.0 * self.case.chain.radius_m
    }

    fn t_ref_k(&self) -> f64 {
        self.case.chain.t_ref_k
    }

    /// alpha L times the larger wall's distance from T_ref, halved (the mean
    /// of a linear profile from T_ref): the order of the blocked expansion.
    fn expansion_m(&self, loads: &WallLoads) -> f64 {
        let c = &self.case.chain;
        let dt = (loads.t_left_k - c.t_ref_k).abs().max((loads.t_right_k - c.t_ref_k).abs());
        0.5 * c.material.expansion_per_k * c.length_ref() * dt
    }

    fn zone(&mut self, kind: ZoneKind, n: usize) -> Result<Box<dyn InterfaceComponent>> {
        let t = Instant::now();
        let z = self.build_zone(kind, n);
        self.setup_s += t.elapsed().as_secs_f64();
        z
    }

    fn rod(&mut self, n: usize) -> Result<Box<dyn InterfaceComponent>> {
        let t = Instant::now();
        let r = self.build_rod(n);
        self.setup_s += t.elapsed().as_secs_f64();
        r
    }

    /// The first guess comes from the in-process rod, which has a profile
    /// (the rod FMU exposes its ends and five probes only); it is the same
    /// model, and the guess never enters the answer.
    /// In-process as the guess (the same model as the rod FMU): through FMI
    /// it was two more instances per layout, ~0.2 ms of a 2.5 ms run.
    fn indicator_rod(&mut self, n: usize) -> Result<Box<dyn InterfaceComponent>> {
        self.in_process_rod(&format!("indicator rod ({n} particles)"), n)
    }

    fn guess_rod(&mut self, n: usize) -> Result<Box<dyn InterfaceComponent>> {
        self.in_process_rod(&format!("guess rod ({n} particles)"), n)
    }
}

impl Factory<'_> {
    fn in_process_rod(&self, name: &str, n: usize) -> Result<Box<dyn InterfaceComponent>> {
        let mut c = self.case.chain.clone();
        c.n_particles = n;
        let spec = RodSpec::for_chain(&c, n.min(self.case.rod_cells_max).max(1), self.case.expansion);
        Ok(Box::new(RodComponent::new(name, spec)?))
    }

    fn build_zone(&mut self, kind: ZoneKind, n: usize) -> Result<Box<dyn InterfaceComponent>> {
        self.built += 1;
        let mut spec = self.case.chain.clone();
        spec.n_particles = n;
        // the interface wall is the contact plane: perfect conduction (see mod.rs)
        match kind {
            ZoneKind::Left => spec.h_wall_right = f64::INFINITY,
            ZoneKind::Right => spec.h_wall_left = f64::INFINITY,
            ZoneKind::Full => {}
        }
        let name = format!("{kind:?} zone ({n} particles)").to_lowercase();
        Ok(match &self.backend {
            ComponentBackend::InProcess => {
                Box::new(ChainComponent::new(&name, spec, self.case.path)?.with_derivatives(self.case.zone_derivatives))
            }
            ComponentBackend::Fmi { chain: fmu, .. } => {
                let p = fmi::ChainParameters {
                    n_particles: n,
                    material: &spec.material.name,
                    radius_m: spec.radius_m,
                    h_wall_left: spec.h_wall_left,
                    h_wall_right: spec.h_wall_right,
                    t_ref_k: spec.t_ref_k,
                };
                Box::new(fmi::chain(fmu, &name, &p)?.with_derivatives(self.case.zone_derivatives))
            }
        })
    }

    /// The rod: an instance of the rod FMU when the backend has one, else in-process.
    fn build_rod(&mut self, n: usize) -> Result<Box<dyn InterfaceComponent>> {
        let cells = n.min(self.case.rod_cells_max).max(1);
        let name = format!("rod ({n} particles)");
        if let ComponentBackend::Fmi { rod: Some(fmu), .. } = &self.backend {
            let c = &self.case.chain;
            let model = rod_model_name(self.case.expansion).ok_or_else(|| MultiscaleError::Invalid {
                field: "expansion model",
                value: format!("{:?}", self.case.expansion),
                allowed: "conventional or an improved form through the rod FMU",
            })?;
            let p = fmi::RodParameters {
                n_particles: n,
                cells,
                material: &c.material.name,
                radius_m: c.radius_m,
                t_ref_k: c.t_ref_k,
                model,
            };
            return Ok(Box::new(fmi::rod(fmu, &name, &p)?));
        }
        let mut c = self.case.chain.clone();
        c.n_particles = n;
        let spec = RodSpec::for_chain(&c, cells, self.case.expansion);
        Ok(Box::new(RodComponent::new(&name, spec)?))
    }
}

/// CPU time of this thread (s), to the nanosecond: a coupled run takes a
/// few ms, below getrusage's tick (`bench::thread_cpu_s`), so the coupled
/// and full runs are both timed with this clock.
pub fn thread_cpu_s() -> f64 {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes into the struct we own.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    if rc != 0 {
        return f64::NAN;
    }
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// The coupled answer with its wall time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Coupled {
    pub result: CoupledResult,
    pub stress_pa: f64,
    pub heat_flow_w: f64,
    /// The coupled run: building the components and the solve (every FMI call included).
    pub wall_time_s: f64,
    /// CPU time of the same (this thread; the FMUs run on it).
    pub cpu_time_s: f64,
    /// Of wall_time_s, building the components (FMI: instantiate, set parameters, initialise).
    pub setup_s: f64,
}

pub fn run_coupled(case: &CaseSpec, backend: ComponentBackend, zones: Zones, options: DriverOptions) -> anyhow::Result<Coupled> {
    run_coupled_path(case, backend, None, zones, options)
}

/// The coupled run along a load path (wall loads at the end of each step;
/// None: the case's load ramped in `options.steps` steps).
pub fn run_coupled_path(
    case: &CaseSpec,
    backend: ComponentBackend,
    path: Option<&[WallLoads]>,
    zones: Zones,
    options: DriverOptions,
) -> anyhow::Result<Coupled> {
    let start = Instant::now();
    let cpu = thread_cpu_s();
    let loads = case.loads()?;
    let mut f = Factory {
        case,
        backend,
        built: 0,
        setup_s: 0.0,
    };
    let mut d = Driver::new(&mut f, options)?;
    let result = match path {
        Some(p) => d.run_path(p, zones)?,
        None => d.run(loads, zones)?,
    };
    let area = case.chain.cell_area();
    Ok(Coupled {
        stress_pa: result.right_force_n / area,
        heat_flow_w: result.heat_flow_w,
        result,
        wall_time_s: start.elapsed().as_secs_f64(),
        cpu_time_s: thread_cpu_s() - cpu,
        setup_s: f.setup_s,
    })
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Full {
    pub stress_pa: f64,
    pub heat_flow_w: f64,
    pub wall_time_s: f64,
    pub cpu_time_s: f64,
    #[serde(skip)]
    pub solution: ChainSolution,
}

/// The full particle chain at the case's load (in-process, the reference).
pub fn run_full(case: &CaseSpec) -> anyhow::Result<Full> {
    let start = Instant::now();
    let cpu = thread_cpu_s();
    let s = chain::solve(case.chain.clone(), case.eps, case.t_left_k, case.t_right_k, &case.path)?;
    Ok(Full {
        stress_pa: s.stress_pa,
        heat_flow_w: s.heat_flow_w,
        wall_time_s: start.elapsed().as_secs_f64(),
        cpu_time_s: thread_cpu_s() - cpu,
        solution: s,
    })
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Errors {
    pub stress_rel: f64,
    pub heat_flow_rel: f64,
    /// max over particle centres of |u_coupled - u_full| / wall stroke
    /// (NaN, null in JSON, when the components expose no profile: FMUs).
    pub displacement_max_rel: f64,
    /// max over particle centres of |T_coupled - T_full| / |T_right - T_left| (absolute K when equal; NaN as above).
    pub temperature_max_rel: f64,
    /// The coupled field was made again in-process at the run's interface
    /// values (an FMI run: its FMUs expose no field), after the timing.
    pub field_reconstructed: bool,
}

/// The coupled field of a run whose components gave none (FMUs): in-process
/// zones and rod, each solved from the reference state at the run's wall
/// loads and interface values (the same library code as the FMUs'; the
/// in-process zone's interface wall conducts perfectly where the FMU's has
/// the real wall's h_w, a 1e-2 / N difference in the column's resistance,
/// mod.rs). None when the run had no interfaces (full chain, slack column).
pub fn field_in_process(case: &CaseSpec, r: &CoupledResult) -> anyhow::Result<Option<Vec<[f64; 3]>>> {
    let n = case.chain.n_particles;
    let (nl, nr) = (r.left_particles, r.right_particles);
    let whole = nl + nr >= n;
    if r.interfaces.is_empty() && !whole {
        return Ok(None);
    }
    let w = case.loads()?;
    let pitch = 2.0 * case.chain.radius_m;
    let mut f = Factory {
        case,
        backend: ComponentBackend::InProcess,
        built: 0,
        setup_s: 0.0,
    };
    let mut it = r.interfaces.iter();
    let left = if nl > 0 { it.next().copied() } else { None };
    let right = if nr > 0 { it.next().copied() } else { None };
    let mut field = Vec::new();
    let mut solve = |c: &mut dyn InterfaceComponent, l: (f64, f64), rt: (f64, f64), x0: f64| -> anyhow::Result<()> {
        c.set(Port::LeftDisplacement, l.0)?;
        c.set(Port::LeftTemperature, l.1)?;
        c.set(Port::RightDisplacement, rt.0)?;
        c.set(Port::RightTemperature, rt.1)?;
        c.step()?;
        field.extend(c.profile()?.unwrap_or_default().into_iter().map(|[x, u, t]| [x + x0, u, t]));
        Ok(())
    };
    let wall_l = (w.left_displacement_m, w.t_left_k);
    let wall_r = (w.right_displacement_m, w.t_right_k);
    if whole {
        // zones of every particle: one zone, the whole chain between the walls
        solve(f.zone(ZoneKind::Full, n)?.as_mut(), wall_l, wall_r, 0.0)?;
        return Ok(Some(field));
    }
    // the rod's ends: the interfaces (right end: motion into the rod is -u), or the walls
    let rod_l = left.map_or(wall_l, |i| (i[1], i[2]));
    let rod_r = right.map_or(wall_r, |i| (-i[1], i[2]));
    if let Some(i) = left {
        solve(f.zone(ZoneKind::Left, nl)?.as_mut(), wall_l, (-i[1], i[2]), 0.0)?;
    }
    solve(f.rod(n - nl - nr)?.as_mut(), rod_l, rod_r, nl as f64 * pitch)?;
    if let Some(i) = right {
        solve(f.zone(ZoneKind::Right, nr)?.as_mut(), (i[1], i[2]), wall_r, (n - nr) as f64 * pitch)?;
    }
    Ok(Some(field))
}

fn rel(a: f64, b: f64) -> f64 {
    if b != 0.0 {
        (a - b).abs() / b.abs()
    } else {
        a.abs()
    }
}

/// Errors of the coupled answer against the full chain; the coupled field is
/// interpolated linearly (in reference x) at every particle centre.
pub fn errors(case: &CaseSpec, c: &Coupled, full: &Full) -> Errors {
    let r = case.chain.radius_m;
    // the wall stroke; with walls that do not move, the blocked thermal expansion
    let stroke = match (case.eps * case.chain.length_ref()).abs() {
        s if s > 0.0 => s,
        _ => {
            let w = case.loads().ok();
            let f = Factory {
                case,
                backend: ComponentBackend::InProcess,
                built: 0,
                setup_s: 0.0,
            };
            w.map_or(0.0, |w| f.expansion_m(&w)).max(f64::MIN_POSITIVE)
        }
    };
    let dt = (case.t_right_k - case.t_left_k).abs();
    let dt = if dt > 0.0 { dt } else { 1.0 };
    let n = case.chain.n_particles;
    // the field must span the column (an FMI run has none: made again in-process)
    let spans = |f: &[[f64; 3]]| f.len() >= 2 && f[f.len() - 1][0] - f[0][0] >= 0.5 * n as f64 * 2.0 * r;
    let mut field = c.result.field.clone();
    field.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let mut field_reconstructed = false;
    if !spans(&field) {
        if let Ok(Some(mut f)) = field_in_process(case, &c.result) {
            f.sort_by(|a, b| a[0].total_cmp(&b[0]));
            field = f;
            field_reconstructed = true;
        }
    }
    let (mut du, mut dtm) = (f64::NAN, f64::NAN);
    let spans = spans(&field);
    if spans {
        (du, dtm) = (0.0, 0.0);
        let mut k = 0;
        for (i, p) in full.solution.particles.iter().enumerate() {
            let x = (2 * i + 1) as f64 * r;
            if x < field[0][0] || x > field[field.len() - 1][0] {
                continue;
            }
            while k + 2 < field.len() && field[k + 1][0] < x {
                k += 1;
            }
            let (a, b) = (field[k], field[k + 1]);
            let w = if b[0] > a[0] {
                ((x - a[0]) / (b[0] - a[0])).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let u = a[1] + w * (b[1] - a[1]);
            let t = a[2] + w * (b[2] - a[2]);
            du = du.max((u - p.displacement_m).abs() / stroke);
            dtm = dtm.max((t - p.temperature_k).abs() / dt);
        }
    }
    if full.stress_pa == 0.0 {
        // a slack column: its particles may sit anywhere in their gaps, the
        // displacement field is not determined
        du = f64::NAN;
    }
    Errors {
        stress_rel: rel(c.stress_pa, full.stress_pa),
        heat_flow_rel: rel(c.heat_flow_w, full.heat_flow_w),
        displacement_max_rel: du,
        temperature_max_rel: dtm,
        field_reconstructed,
    }
}
