//! The scene FMU `hotpress_bed`: the adapter between a variable table made
//! from a scene (`hotpress::scene`, carried in the FMU's resources/) and the
//! bed solver (`hotpress::bed::Bed`). Every wall of the scene's box gets
//! `<wall>.displacement` and `<wall>.temperature` (inputs), `<wall>.force`,
//! `<wall>.heat_flow` and `<wall>.stress` (outputs) and `<wall>.h_wall` (its
//! surface conductance, a parameter; 0 insulates). Physics stays in the
//! library: a step is `Bed::advance` to the inputs' values, exactly as
//! `hotpress bed` advances to a load step, and the outputs are
//! `hotpress::analysis::summarize` of the result (the `hotpress bed` JSON).
//!
//! The table depends on the scene, so it is built when a scene is first
//! described (by the packer) or instantiated, and kept for the life of the
//! process in a cache keyed by the scene's content (tables are immutable;
//! instances stay independent). States: in memory a `Bed` clone (exact).
//! Serialised: the list of `advance` calls since initialisation; reading it
//! rebuilds the bed from the scene and replays them (the solver is
//! deterministic, so the restored bed is the same to the bit), which costs
//! the history's solve time. Directional derivatives: central differences of
//! full solves.

use crate::logging::Logger;
use crate::model::{Model, ModelError, ModelInfo, Snapshot};
use crate::state_bytes::{fnv1a, Reader, Writer};
use crate::variables::{Causality as C, Start as S, Value, Values, VarType as T, Variability as V, Variable};
use hotpress::analysis::summarize;
use hotpress::bed::{wall_names, Bed, IncrementReport};
use hotpress::scene::{ParticlesEntry, Scene, ThermalKind, WallEntry};
use hotpress::system::WallLoad;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The scene's file name inside resources/.
pub const SCENE_FILE: &str = "scene.toml";
pub const MODEL_NAME: &str = "hotpress_bed";

pub const VR_TIME: u32 = 0;
pub const VR_N: u32 = 1;
pub const VR_INCREMENTS: u32 = 2;
pub const VR_CONVERGED: u32 = 15;
pub const VR_NEWTON_ITERATIONS: u32 = 16;
pub const VR_JAMMED: u32 = 17;
pub const VR_RATTLERS: u32 = 18;
pub const VR_PACKING_FRACTION: u32 = 19;
pub const VR_COORDINATION: u32 = 20;
pub const VR_MEAN_TEMPERATURE: u32 = 21;
pub const VR_HEAT_BALANCE: u32 = 22;
/// Wall w has value references WALL_BASE + WALL_STRIDE w + the offsets below.
pub const WALL_BASE: u32 = 100;
pub const WALL_STRIDE: u32 = 10;
pub const DISPLACEMENT: u32 = 0;
pub const TEMPERATURE: u32 = 1;
pub const FORCE: u32 = 2;
pub const HEAT_FLOW: u32 = 3;
pub const STRESS: u32 = 4;
pub const H_WALL: u32 = 5;
/// FMI 3 arrays [n_particles]: coordinate c at ARRAY_BASE + c, then temperature and radius.
pub const ARRAY_BASE: u32 = 200;
pub const VR_TEMPERATURES: u32 = 203;
pub const VR_RADII: u32 = 204;

/// The value reference of `offset` of wall `w`.
pub const fn wall_vr(w: usize, offset: u32) -> u32 {
    WALL_BASE + WALL_STRIDE * w as u32 + offset
}

/// Cuts per increment `Bed::advance` may take, as `hotpress bed` does.
const MAX_CUTS: usize = 8;
/// Initial increments tried in turn (times the `increments` parameter) before a step is discarded.
const ATTEMPTS: [usize; 2] = [1, 8];
const DISP_MAX: f64 = 1.0e3;
const T_MAX: f64 = 1.0e5;
const H_MAX: f64 = 1.0e12;

/// What a scene model needs beyond its table.
pub struct SceneContext {
    pub scene: Scene,
    pub dimension: usize,
    pub n_particles: usize,
    pub walls: Vec<String>,
    /// The scene's h_w of each wall (0 for insulated walls): the start of `<wall>.h_wall`.
    pub h_wall: Vec<f64>,
}

type CacheKey = (u64, PathBuf);
static SCENES: Mutex<Vec<(CacheKey, &'static ModelInfo)>> = Mutex::new(Vec::new());

fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

/// The model description of the scene in `path` (TOML; a CSV packing it
/// names is read relative to its folder). Built once per scene content and
/// folder, then shared.
pub fn info_for_scene_file(path: &Path) -> Result<&'static ModelInfo, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("reading scene {}: {e}", path.display()))?;
    let scene = Scene::from_toml(&text, &path.display().to_string()).map_err(|e| e.to_string())?;
    let mut bytes = text.into_bytes();
    if let ParticlesEntry::Csv { path: csv, .. } = &scene.particles {
        let p = scene.base_dir.join(csv);
        bytes.extend(std::fs::read(&p).map_err(|e| format!("reading the scene's packing {}: {e}", p.display()))?);
    }
    let key = (fnv1a(&bytes), scene.base_dir.clone());
    let mut cache = SCENES.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, info)) = cache.iter().find(|(k, _)| *k == key) {
        return Ok(info);
    }
    let info = describe(scene, key.0)?;
    cache.push((key, info));
    Ok(info)
}

/// The number of particles of a scene (building its bed checks the packing and the walls).
fn particles_of(scene: &Scene) -> Result<usize, String> {
    match scene.dimension {
        2 => scene.bed::<2>().map(|b| b.n_particles()),
        _ => scene.bed::<3>().map(|b| b.n_particles()),
    }
    .map_err(|e| e.to_string())
}

fn describe(scene: Scene, hash: u64) -> Result<&'static ModelInfo, String> {
    let d = scene.dimension;
    let n = particles_of(&scene)?;
    let walls = wall_names(d);
    let mut h_wall = Vec::with_capacity(walls.len());
    for w in &walls {
        h_wall.push(match scene.walls.get(w) {
            Some(WallEntry {
                thermal: ThermalKind::Temperature,
                h_w,
            }) if *h_w > H_MAX => {
                return Err(format!(
                    "walls.{w}.h_w = {h_w:e}: a scene FMU takes finite wall conductances up to {H_MAX:e} W/m2K"
                ))
            }
            Some(WallEntry {
                thermal: ThermalKind::Temperature,
                h_w,
            }) => *h_w,
            _ => 0.0,
        });
    }
    let t_ref = scene.laws.t_ref_k;
    let inputs: Vec<u32> = (0..walls.len())
        .flat_map(|w| [wall_vr(w, DISPLACEMENT), wall_vr(w, TEMPERATURE)])
        .collect();
    let inputs: &'static [u32] = Box::leak(inputs.into_boxed_slice());
    let mut vars = vec![
        Variable::new("time", VR_TIME, T::Real, C::Independent, V::Continuous)
            .unit("s")
            .describe("Simulation time")
            .only(crate::variables::Versions::Fmi3Only),
        Variable::new("n_particles", VR_N, T::Count, C::Structural, V::Fixed)
            .start(S::Int(n as i64))
            .range(Some(n as f64), Some(n as f64))
            .describe("Number of particles of the scene (fixed by it; sizes the particle arrays in FMI 3)"),
        Variable::new("increments", VR_INCREMENTS, T::Integer, C::Parameter, V::Tunable)
            .start(S::Int(1))
            .range(Some(1.0), Some(1.0e5))
            .describe("Load increments per step (as a scene's load step has; each may be halved up to 8 times)"),
    ];
    let output = |name: String, vr: u32, unit: &'static str, d: String| {
        Variable::new(leak(name), vr, T::Real, C::Output, V::Continuous)
            .unit(unit)
            .describe(leak(d))
            .depends(inputs)
    };
    for (w, name) in walls.iter().enumerate() {
        let thermal = if h_wall[w] > 0.0 {
            "held at its temperature".to_string()
        } else {
            "insulated in the scene".to_string()
        };
        vars.push(
            Variable::new(
                leak(format!("{name}.displacement")),
                wall_vr(w, DISPLACEMENT),
                T::Real,
                C::Input,
                V::Continuous,
            )
            .start(S::Real(0.0))
            .unit("m")
            .range(Some(-DISP_MAX), Some(DISP_MAX))
            .describe(leak(format!("Motion of the {name} wall into the bed"))),
        );
        vars.push(
            Variable::new(
                leak(format!("{name}.temperature")),
                wall_vr(w, TEMPERATURE),
                T::Real,
                C::Input,
                V::Continuous,
            )
            .start(S::Real(t_ref))
            .unit("K")
            .range(Some(1.0e-3), Some(T_MAX))
            .describe(leak(format!(
                "Temperature of the {name} wall ({thermal}; no effect while {name}.h_wall = 0)"
            ))),
        );
        vars.push(output(
            format!("{name}.force"),
            wall_vr(w, FORCE),
            "N",
            format!("Sum of the contact forces on the {name} wall, compressive positive"),
        ));
        vars.push(output(
            format!("{name}.heat_flow"),
            wall_vr(w, HEAT_FLOW),
            "W",
            format!("Heat flow from the bed into the {name} wall"),
        ));
        vars.push(output(
            format!("{name}.stress"),
            wall_vr(w, STRESS),
            "Pa",
            format!(
                "{name}.force over the wall's area ({})",
                if d == 2 {
                    "in 2D its length times one mean particle diameter"
                } else {
                    "its face area"
                }
            ),
        ));
        vars.push(
            Variable::new(leak(format!("{name}.h_wall")), wall_vr(w, H_WALL), T::Real, C::Parameter, V::Fixed)
                .start(S::Real(h_wall[w]))
                .unit("W/(m2.K)")
                .range(Some(0.0), Some(H_MAX))
                .describe(leak(format!(
                    "Surface conductance of the {name} wall (0 insulates; start: the scene's)"
                ))),
        );
    }
    let scalar = |name: &'static str, vr: u32, ty: T, d: &'static str| {
        Variable::new(name, vr, ty, C::Output, if ty == T::Real { V::Continuous } else { V::Discrete })
            .describe(d)
            .depends(inputs)
    };
    vars.push(scalar(
        "converged",
        VR_CONVERGED,
        T::Boolean,
        "Every increment of the last step converged (heat included)",
    ));
    vars.push(scalar(
        "newton_iterations",
        VR_NEWTON_ITERATIONS,
        T::Integer,
        "Newton iterations of the last step (all increments; 0 if the inputs did not change)",
    ));
    vars.push(scalar(
        "jammed",
        VR_JAMMED,
        T::Boolean,
        "The bed carries load (FIRE found a jammed state)",
    ));
    vars.push(scalar(
        "rattlers",
        VR_RATTLERS,
        T::Integer,
        "Particles without a stable contact set, taken out of the mechanics",
    ));
    vars.push(scalar(
        "packing_fraction",
        VR_PACKING_FRACTION,
        T::Real,
        "Solid fraction of the current box with the current radii",
    ));
    vars.push(scalar(
        "coordination",
        VR_COORDINATION,
        T::Real,
        "Mean load-bearing contacts per non-rattler particle",
    ));
    vars.push(scalar("mean_temperature", VR_MEAN_TEMPERATURE, T::Real, "Mean particle temperature").unit("K"));
    vars.push(
        scalar(
            "heat_balance",
            VR_HEAT_BALANCE,
            T::Real,
            "Sum of the wall heat flows: zero at steady state",
        )
        .unit("W"),
    );
    let axes = ["x", "y", "z"];
    for (c, axis) in axes.iter().enumerate().take(d) {
        vars.push(
            Variable::new(
                leak(format!("particle.{axis}")),
                ARRAY_BASE + c as u32,
                T::Real,
                C::Local,
                V::Continuous,
            )
            .unit("m")
            .describe(leak(format!("{axis} coordinate of every particle centre")))
            .array(VR_N),
        );
    }
    vars.push(
        Variable::new("particle.temperature", VR_TEMPERATURES, T::Real, C::Local, V::Continuous)
            .unit("K")
            .describe("Temperature of every particle")
            .array(VR_N),
    );
    vars.push(
        Variable::new("particle.radius", VR_RADII, T::Real, C::Local, V::Continuous)
            .unit("m")
            .describe("Radius of every particle at its temperature")
            .array(VR_N),
    );
    let description = leak(format!(
        "{d}D bed of {n} particles pressed and heated between the walls {} (scene content {hash:016x})",
        walls.join(", ")
    ));
    let info = ModelInfo {
        name: MODEL_NAME,
        description,
        variables: Box::leak(vars.into_boxed_slice()),
        create: create_model,
        default_experiment: (0.0, 1.0, 0.1),
        context: Some(Box::new(SceneContext {
            scene,
            dimension: d,
            n_particles: n,
            walls,
            h_wall,
        })),
    };
    Ok(Box::leak(Box::new(info)))
}

fn context(info: &'static ModelInfo) -> &'static SceneContext {
    info.context
        .as_ref()
        .and_then(|c| c.downcast_ref::<SceneContext>())
        .expect("a scene model carries its scene")
}

fn create_model(info: &'static ModelInfo) -> Box<dyn Model> {
    let ctx = context(info);
    match ctx.dimension {
        2 => Box::new(BedModel::<2>::new(ctx)),
        _ => Box::new(BedModel::<3>::new(ctx)),
    }
}

/// One `Bed::advance` call that succeeded: the wall loads and the increments.
type Advance = (Vec<WallLoad>, usize);

/// A bed and the advances that brought it from its reference state.
#[derive(Clone)]
struct Solved<const D: usize> {
    bed: Bed<D>,
    history: Vec<Advance>,
}

pub struct BedModel<const D: usize> {
    ctx: &'static SceneContext,
    solved: Option<Solved<D>>,
}

impl<const D: usize> BedModel<D> {
    fn new(ctx: &'static SceneContext) -> Self {
        BedModel { ctx, solved: None }
    }

    fn loads(&self, values: &Values) -> Vec<WallLoad> {
        (0..self.ctx.walls.len())
            .map(|w| WallLoad {
                displacement_m: values.real(wall_vr(w, DISPLACEMENT)),
                temperature_k: values.real(wall_vr(w, TEMPERATURE)),
            })
            .collect()
    }

    /// The scene with the walls' conductances of the parameters.
    fn scene(&self, values: &Values) -> Scene {
        let mut s = self.ctx.scene.clone();
        for (w, name) in self.ctx.walls.iter().enumerate() {
            let h = values.real(wall_vr(w, H_WALL));
            let entry = if h > 0.0 {
                WallEntry {
                    thermal: ThermalKind::Temperature,
                    h_w: h,
                }
            } else {
                WallEntry {
                    thermal: ThermalKind::Insulated,
                    h_w: 1e7,
                }
            };
            s.walls.insert(name.clone(), entry);
        }
        s
    }

    fn reference(&self, values: &Values) -> Result<Bed<D>, String> {
        self.scene(values).bed::<D>().map_err(|e| e.to_string())
    }

    /// Walls that would cross (or meet) at `loads`: a load no bed can take.
    fn check_box(bed: &Bed<D>, loads: &[WallLoad]) -> Result<(), ModelError> {
        for c in 0..D {
            let (lo, hi) = (2 * c, 2 * c + 1);
            let extent = bed.wall_coordinate(hi, &loads[hi]) - bed.wall_coordinate(lo, &loads[lo]);
            if extent.is_nan() || extent <= 0.0 {
                let names = &bed.system.walls;
                return Err(ModelError::Error(format!(
                    "walls {} and {} would cross: {}.displacement = {:e} m and {}.displacement = {:e} m leave a box extent of {extent:e} m",
                    names[lo].name, names[hi].name, names[lo].name, loads[lo].displacement_m, names[hi].name, loads[hi].displacement_m
                )));
            }
        }
        Ok(())
    }

    /// Moves the bed to `target`; on failure retries from the same start with
    /// more increments; on failure again the bed is unchanged (Discard).
    fn advance(
        s: &mut Solved<D>,
        target: &[WallLoad],
        increments: usize,
        log: &Logger,
        at: f64,
    ) -> Result<Vec<IncrementReport>, ModelError> {
        Self::check_box(&s.bed, target)?;
        let mut last = String::new();
        for k in ATTEMPTS {
            let inc = increments.saturating_mul(k);
            let mut trial = s.bed.clone();
            match trial.advance(target, inc, MAX_CUTS) {
                Ok(reports) => {
                    s.bed = trial;
                    s.history.push((target.to_vec(), inc));
                    if log.enabled("logSolver") {
                        let its: usize = reports.iter().map(|r| r.newton_iterations).sum();
                        let fire: usize = reports.iter().map(|r| r.fire.iterations).sum();
                        let r = reports.last();
                        log.solver(&format!(
                            "t = {at}: {} increment(s) (from {inc}), {its} Newton and {fire} FIRE iterations, jammed {}, {} rattlers, residuals {:.2e} (force) {:.2e} (heat)",
                            reports.len(),
                            s.bed.jammed,
                            r.map_or(0, |r| r.rattlers),
                            r.map_or(0.0, |r| r.force_residual),
                            r.map_or(0.0, |r| r.heat_residual)
                        ));
                    }
                    return Ok(reports);
                }
                Err(e) => {
                    last = e.to_string();
                    log.solver(&format!("t = {at}: {inc} increment(s) failed: {last}"));
                }
            }
        }
        let loads: Vec<String> = target
            .iter()
            .zip(&s.bed.system.walls)
            .map(|(l, w)| format!("{} {:e} m {} K", w.name, l.displacement_m, l.temperature_k))
            .collect();
        Err(ModelError::Discard(format!(
            "no bed equilibrium at t = {at} for the wall loads [{}] from {increments} and {} increments: {last}",
            loads.join(", "),
            increments.saturating_mul(ATTEMPTS[ATTEMPTS.len() - 1])
        )))
    }

    fn write_outputs(bed: &Bed<D>, reports: &[IncrementReport], values: &mut Values) {
        let s = summarize(bed);
        for (w, ws) in s.walls.iter().enumerate() {
            values.put(wall_vr(w, FORCE), Value::Real(ws.force_n));
            values.put(wall_vr(w, HEAT_FLOW), Value::Real(ws.heat_w));
            values.put(wall_vr(w, STRESS), Value::Real(ws.stress_pa));
        }
        values.put(VR_PACKING_FRACTION, Value::Real(s.packing_fraction));
        values.put(VR_COORDINATION, Value::Real(s.coordination));
        values.put(VR_MEAN_TEMPERATURE, Value::Real(s.mean_temperature_k));
        values.put(VR_HEAT_BALANCE, Value::Real(s.heat_balance_w));
        values.put(VR_JAMMED, Value::Bool(s.jammed));
        values.put(VR_RATTLERS, Value::Int(s.rattlers as i64));
        values.put(VR_CONVERGED, Value::Bool(reports.iter().all(|r| r.heat_converged)));
        values.put(
            VR_NEWTON_ITERATIONS,
            Value::Int(reports.iter().map(|r| r.newton_iterations as i64).sum()),
        );
        let pos = bed.positions();
        for c in 0..D {
            if let Some(v) = values.reals_mut(ARRAY_BASE + c as u32) {
                v.clear();
                v.extend(pos.iter().map(|x| x[c]));
            }
        }
        if let Some(v) = values.reals_mut(VR_TEMPERATURES) {
            v.clear();
            v.extend_from_slice(&bed.state.temperatures_k);
        }
        if let Some(v) = values.reals_mut(VR_RADII) {
            *v = bed.radii();
        }
    }

    fn solved(&self) -> Result<&Solved<D>, ModelError> {
        self.solved
            .as_ref()
            .ok_or_else(|| ModelError::Error("the bed is not initialised yet".into()))
    }

    /// Moves a copy of the bed to `target` and returns it (no retries, silent).
    fn probe(s: &Solved<D>, target: &[WallLoad], values: &Values) -> Result<Values, ModelError> {
        let mut c = s.clone();
        let reports = Self::advance(&mut c, target, 1, &Logger::silent(), 0.0)
            .map_err(|e| ModelError::Error(format!("directional derivative: {e}")))?;
        let mut v = values.clone();
        Self::write_outputs(&c.bed, &reports, &mut v);
        Ok(v)
    }
}

fn increments(values: &Values) -> usize {
    values.int(VR_INCREMENTS).clamp(1, 100_000) as usize
}

impl<const D: usize> Model for BedModel<D> {
    fn initialize(&mut self, values: &mut Values, log: &Logger) -> Result<(), ModelError> {
        let bed = self.reference(values).map_err(ModelError::Error)?;
        let mut s = Solved { bed, history: Vec::new() };
        let target = self.loads(values);
        let reports = if target != s.bed.loads {
            Self::advance(&mut s, &target, increments(values), log, 0.0)
                .map_err(|e| ModelError::Error(format!("initial equilibrium: {e}")))?
        } else {
            Vec::new()
        };
        Self::write_outputs(&s.bed, &reports, values);
        self.solved = Some(s);
        Ok(())
    }

    fn do_step(&mut self, values: &mut Values, t: f64, h: f64, log: &Logger) -> Result<(), ModelError> {
        let target = self.loads(values);
        let inc = increments(values);
        let s = self
            .solved
            .as_mut()
            .ok_or_else(|| ModelError::Error("the bed is not initialised yet".into()))?;
        if target == s.bed.loads {
            log.solver(&format!("t = {}: inputs unchanged, state kept", t + h));
            values.put(VR_NEWTON_ITERATIONS, Value::Int(0));
            return Ok(());
        }
        let reports = Self::advance(s, &target, inc, log, t + h)?;
        Self::write_outputs(&s.bed, &reports, values);
        Ok(())
    }

    fn snapshot(&self) -> Snapshot {
        Box::new(self.solved.clone())
    }

    fn restore(&mut self, s: &Snapshot) -> Result<(), ModelError> {
        match s.downcast_ref::<Option<Solved<D>>>() {
            Some(b) => {
                self.solved = b.clone();
                Ok(())
            }
            None => Err(ModelError::Error("the FMU state is not a bed state".into())),
        }
    }

    fn write_snapshot(&self, s: &Snapshot, w: &mut Writer) {
        let Some(Some(s)) = s.downcast_ref::<Option<Solved<D>>>() else {
            w.bool(false);
            return;
        };
        w.bool(true);
        w.u64(s.history.len() as u64);
        for (loads, inc) in &s.history {
            w.u64(*inc as u64);
            w.f64s(&loads.iter().flat_map(|l| [l.displacement_m, l.temperature_k]).collect::<Vec<_>>());
        }
    }

    fn read_snapshot(&self, r: &mut Reader, values: &Values) -> Result<Snapshot, String> {
        if !r.bool()? {
            return Ok(Box::new(None::<Solved<D>>));
        }
        let n = r.len(16)?;
        let walls = self.ctx.walls.len();
        let mut s = Solved {
            bed: self.reference(values)?,
            history: Vec::with_capacity(n),
        };
        for k in 0..n {
            let inc = r.u64()? as usize;
            let x = r.f64s()?;
            if x.len() != 2 * walls || inc == 0 || inc > 100_000 * ATTEMPTS[ATTEMPTS.len() - 1] {
                return Err(format!("FMU state: advance {k} does not fit a bed with {walls} walls"));
            }
            let loads: Vec<WallLoad> = x
                .chunks(2)
                .map(|p| WallLoad {
                    displacement_m: p[0],
                    temperature_k: p[1],
                })
                .collect();
            s.bed
                .advance(&loads, inc, MAX_CUTS)
                .map_err(|e| format!("FMU state: replaying advance {k} failed: {e}"))?;
            s.history.push((loads, inc));
        }
        Ok(Box::new(Some(s)))
    }

    fn directional_derivative(
        &mut self,
        values: &Values,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        let s = self.solved()?;
        let l0 = s.bed.loads.clone();
        let r_min = s.bed.radii().iter().copied().fold(f64::INFINITY, f64::min);
        out.iter_mut().for_each(|o| *o = 0.0);
        for (k, &sd) in knowns.iter().zip(seed) {
            if sd == 0.0 {
                continue;
            }
            let w = ((k - WALL_BASE) / WALL_STRIDE) as usize;
            let temperature = (k - WALL_BASE) % WALL_STRIDE == TEMPERATURE;
            // steps well above the Newton tolerance's noise, well below the scale of curvature
            let h = if temperature {
                1e-4 * l0.iter().map(|l| l.temperature_k).fold(0.0, f64::max)
            } else {
                1e-6 * r_min
            };
            let at = |x: f64| {
                let mut l = l0.clone();
                if temperature {
                    l[w].temperature_k += x;
                } else {
                    l[w].displacement_m += x;
                }
                Self::probe(s, &l, values)
            };
            let (p, m) = (at(h)?, at(-h)?);
            for (o, u) in out.iter_mut().zip(unknowns) {
                *o += sd * (p.real(*u) - m.real(*u)) / (2.0 * h);
            }
        }
        Ok(())
    }

    fn array_len(&self, var: &Variable, values: &Values) -> usize {
        var.dimension.map_or(1, |d| values.int(d).max(0) as usize)
    }
}
