//! The chain FMU `hotpress_chain`: the adapter between the variable table of
//! design.md and `hotpress::chain::Chain`. Physics stays in the library; this
//! file maps values to a `ChainSpec`/`ChainLoad`, retries a failed step with
//! smaller increments, and linearises the equilibrium for directional
//! derivatives (implicit function theorem on the solver's own Jacobian).

use crate::logging::Logger;
use crate::model::{Model, ModelError, ModelInfo, Snapshot};
use crate::state_bytes::{Reader, Writer};
use crate::variables::{Causality as C, Start as S, Values, VarType as T, Variability as V, Variable, Versions};
use hotpress::chain::sensitivity::Linearisation;
use hotpress::chain::{Chain, ChainLoad, ChainSpec};
use hotpress::geometry::Geometry;
use hotpress::load_path::PathOptions;
use hotpress::material::{Material, PRESETS};
use hotpress::newton::State;
use hotpress::system::{Vector, WallLoad};

/// Default particle radius: the 1/8 inch balls of `hotpress chain`.
pub const DEFAULT_RADIUS_M: f64 = 3.175e-3;

pub const VR_TIME: u32 = 0;
pub const VR_N: u32 = 1;
pub const VR_MATERIAL: u32 = 2;
pub const VR_RADIUS: u32 = 3;
pub const VR_H_WALL: u32 = 4;
pub const VR_T_REF: u32 = 5;
pub const VR_LEFT_DISPLACEMENT: u32 = 6;
pub const VR_RIGHT_DISPLACEMENT: u32 = 7;
pub const VR_LEFT_TEMPERATURE: u32 = 8;
pub const VR_RIGHT_TEMPERATURE: u32 = 9;
pub const VR_LEFT_FORCE: u32 = 10;
pub const VR_RIGHT_FORCE: u32 = 11;
pub const VR_LEFT_HEAT_FLOW: u32 = 12;
pub const VR_RIGHT_HEAT_FLOW: u32 = 13;
pub const VR_STRESS: u32 = 14;
pub const VR_CONVERGED: u32 = 15;
pub const VR_NEWTON_ITERATIONS: u32 = 16;
/// Probes: particle round(f (N-1)) for f = 0, 1/4, 1/2, 3/4, 1; three values each.
pub const VR_PROBES: u32 = 20;
pub const PROBE_FRACTIONS: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];
pub const VR_POSITIONS: u32 = 40;
pub const VR_TEMPERATURES: u32 = 41;
pub const VR_CONTACT_FORCES: u32 = 42;
pub const VR_H_WALL_LEFT: u32 = 43;
pub const VR_H_WALL_RIGHT: u32 = 44;

/// The inputs in the order of `Load4`.
pub const INPUTS: [u32; 4] = [
    VR_LEFT_DISPLACEMENT,
    VR_RIGHT_DISPLACEMENT,
    VR_LEFT_TEMPERATURE,
    VR_RIGHT_TEMPERATURE,
];

const DISP_MAX: f64 = 1.0e3;
const T_MAX: f64 = 1.0e5;

const fn output(name: &'static str, vr: u32, unit: &'static str, d: &'static str) -> Variable {
    Variable::new(name, vr, T::Real, C::Output, V::Continuous)
        .unit(unit)
        .describe(d)
        .depends(&INPUTS)
}

const fn probe(name: &'static str, vr: u32, unit: &'static str, d: &'static str) -> Variable {
    output(name, vr, unit, d)
}

pub static VARIABLES: [Variable; 37] = [
    Variable::new("time", VR_TIME, T::Real, C::Independent, V::Continuous)
        .unit("s")
        .describe("Simulation time")
        .only(Versions::Fmi3Only),
    Variable::new("n_particles", VR_N, T::Count, C::Structural, V::Fixed)
        .start(S::Int(10))
        .range(Some(1.0), Some(1.0e6))
        .describe("Number of spheres in the chain (sizes the particle arrays in FMI 3)"),
    Variable::new("material", VR_MATERIAL, T::String, C::Parameter, V::Fixed)
        .start(S::Str("ss304"))
        .describe("Particle material preset: ss304, aluminium or teflon (table 3.1)"),
    Variable::new("radius", VR_RADIUS, T::Real, C::Parameter, V::Fixed)
        .start(S::Real(DEFAULT_RADIUS_M))
        .unit("m")
        .range(Some(1.0e-9), Some(10.0))
        .describe("Reference particle radius R_ref"),
    Variable::new("h_wall", VR_H_WALL, T::Real, C::Parameter, V::Fixed)
        .start(S::Real(1.0e7))
        .unit("W/(m2.K)")
        .range(Some(0.0), Some(1.0e12))
        .describe("Surface conductance of both walls (0 insulates), unless left.h_wall / right.h_wall say otherwise"),
    Variable::new("T_ref", VR_T_REF, T::Real, C::Parameter, V::Fixed)
        .start(S::Real(293.0))
        .unit("K")
        .range(Some(1.0e-3), Some(1.0e4))
        .describe("Reference temperature at which the radius is R_ref"),
    Variable::new("left.displacement", VR_LEFT_DISPLACEMENT, T::Real, C::Input, V::Continuous)
        .start(S::Real(0.0))
        .unit("m")
        .range(Some(-DISP_MAX), Some(DISP_MAX))
        .describe("Motion of the left wall into the bed"),
    Variable::new("right.displacement", VR_RIGHT_DISPLACEMENT, T::Real, C::Input, V::Continuous)
        .start(S::Real(0.0))
        .unit("m")
        .range(Some(-DISP_MAX), Some(DISP_MAX))
        .describe("Motion of the right wall into the bed"),
    Variable::new("left.temperature", VR_LEFT_TEMPERATURE, T::Real, C::Input, V::Continuous)
        .start(S::Real(293.0))
        .unit("K")
        .range(Some(1.0e-3), Some(T_MAX))
        .describe("Temperature of the left wall"),
    Variable::new("right.temperature", VR_RIGHT_TEMPERATURE, T::Real, C::Input, V::Continuous)
        .start(S::Real(293.0))
        .unit("K")
        .range(Some(1.0e-3), Some(T_MAX))
        .describe("Temperature of the right wall"),
    output(
        "left.force",
        VR_LEFT_FORCE,
        "N",
        "Contact force on the left wall, compressive positive",
    ),
    output(
        "right.force",
        VR_RIGHT_FORCE,
        "N",
        "Contact force on the right wall, compressive positive",
    ),
    output(
        "left.heat_flow",
        VR_LEFT_HEAT_FLOW,
        "W",
        "Heat flow from the bed into the left wall",
    ),
    output(
        "right.heat_flow",
        VR_RIGHT_HEAT_FLOW,
        "W",
        "Heat flow from the bed into the right wall",
    ),
    output("stress", VR_STRESS, "Pa", "Right-wall force over the cell area (2 R_ref)^2"),
    Variable::new("converged", VR_CONVERGED, T::Boolean, C::Output, V::Discrete)
        .describe("The last step's equilibrium converged")
        .depends(&INPUTS),
    Variable::new("newton_iterations", VR_NEWTON_ITERATIONS, T::Integer, C::Output, V::Discrete)
        .describe("Newton iterations of the last step (all increments)")
        .depends(&INPUTS),
    probe("probe_0.temperature", VR_PROBES, "K", "Temperature of the first particle"),
    probe("probe_0.displacement", VR_PROBES + 1, "m", "Displacement of the first particle"),
    probe(
        "probe_0.force",
        VR_PROBES + 2,
        "N",
        "Force of the contact right of the first particle",
    ),
    probe("probe_25.temperature", VR_PROBES + 3, "K", "Temperature of particle round(N/4)"),
    probe("probe_25.displacement", VR_PROBES + 4, "m", "Displacement of particle round(N/4)"),
    probe(
        "probe_25.force",
        VR_PROBES + 5,
        "N",
        "Force of the contact right of particle round(N/4)",
    ),
    probe("probe_50.temperature", VR_PROBES + 6, "K", "Temperature of the middle particle"),
    probe("probe_50.displacement", VR_PROBES + 7, "m", "Displacement of the middle particle"),
    probe(
        "probe_50.force",
        VR_PROBES + 8,
        "N",
        "Force of the contact right of the middle particle",
    ),
    probe("probe_75.temperature", VR_PROBES + 9, "K", "Temperature of particle round(3N/4)"),
    probe("probe_75.displacement", VR_PROBES + 10, "m", "Displacement of particle round(3N/4)"),
    probe(
        "probe_75.force",
        VR_PROBES + 11,
        "N",
        "Force of the contact right of particle round(3N/4)",
    ),
    probe("probe_100.temperature", VR_PROBES + 12, "K", "Temperature of the last particle"),
    probe("probe_100.displacement", VR_PROBES + 13, "m", "Displacement of the last particle"),
    probe(
        "probe_100.force",
        VR_PROBES + 14,
        "N",
        "Force on the right wall (contact right of the last particle)",
    ),
    Variable::new("particle.position", VR_POSITIONS, T::Real, C::Local, V::Continuous)
        .unit("m")
        .describe("Centre of every particle, left to right")
        .array(VR_N),
    Variable::new("particle.temperature", VR_TEMPERATURES, T::Real, C::Local, V::Continuous)
        .unit("K")
        .describe("Temperature of every particle, left to right")
        .array(VR_N),
    Variable::new("contact.force", VR_CONTACT_FORCES, T::Real, C::Local, V::Continuous)
        .unit("N")
        .describe("Force of the contact right of every particle (the last is the right wall)")
        .array(VR_N),
    Variable::new("left.h_wall", VR_H_WALL_LEFT, T::Real, C::Parameter, V::Fixed)
        .start(S::Real(-1.0))
        .unit("W/(m2.K)")
        .range(Some(-1.0), Some(1.0e12))
        .describe("Surface conductance of the left wall (0 insulates); negative (the start): h_wall"),
    Variable::new("right.h_wall", VR_H_WALL_RIGHT, T::Real, C::Parameter, V::Fixed)
        .start(S::Real(-1.0))
        .unit("W/(m2.K)")
        .range(Some(-1.0), Some(1.0e12))
        .describe("Surface conductance of the right wall (0 insulates); negative (the start): h_wall"),
];

pub const INFO: ModelInfo = ModelInfo {
    name: "hotpress_chain",
    description: "1D chain of spheres pressed and heated between two walls (Hertz contacts, contact conductance, thermal expansion)",
    variables: &VARIABLES,
    create: |_| Box::new(ChainModel::default()),
    default_experiment: (0.0, 1.0, 0.01),
    context: None,
};

#[derive(Default)]
pub struct ChainModel {
    chain: Option<Chain>,
    /// The linearisation at the chain's current state, made on the first
    /// directional derivative there; every change of the state resets it.
    linearisation: Linearisation,
}

fn load(values: &Values) -> ChainLoad {
    ChainLoad {
        left_displacement_m: values.real(VR_LEFT_DISPLACEMENT),
        right_displacement_m: values.real(VR_RIGHT_DISPLACEMENT),
        t_left_k: values.real(VR_LEFT_TEMPERATURE),
        t_right_k: values.real(VR_RIGHT_TEMPERATURE),
    }
}

fn walls(l: &ChainLoad) -> [WallLoad; 2] {
    [
        WallLoad {
            displacement_m: l.left_displacement_m,
            temperature_k: l.t_left_k,
        },
        WallLoad {
            displacement_m: l.right_displacement_m,
            temperature_k: l.t_right_k,
        },
    ]
}

fn spec(values: &Values) -> Result<ChainSpec, String> {
    let material = Material::preset(values.string(VR_MATERIAL)).map_err(|e| e.to_string())?;
    let n = values.int(VR_N);
    if !(1..=1_000_000).contains(&n) {
        return Err(format!("invalid n_particles: {n} (allowed: 1 to 1e6)"));
    }
    let mut s = ChainSpec::new(material, n as usize, values.real(VR_RADIUS));
    // a wall's own conductance when set (>= 0), else the common h_wall
    let h = |vr: u32| Some(values.real(vr)).filter(|h| *h >= 0.0).unwrap_or(values.real(VR_H_WALL));
    s.h_wall_left = h(VR_H_WALL_LEFT);
    s.h_wall_right = h(VR_H_WALL_RIGHT);
    s.t_ref_k = values.real(VR_T_REF);
    s.validate().map_err(|e| e.to_string())?;
    Ok(s)
}

/// Increments tried in turn before a step is discarded.
const ATTEMPTS: [usize; 3] = [1, 8, 64];

/// The 20 real outputs in their order, from the wall contacts' (force,
/// heat) and, per probe particle i = round(f (N - 1)), its temperature and
/// displacement and the force of pair i (particles i and i + 1; the right
/// wall's at the last particle). Heat of a wall term runs from the
/// particle into the wall: the FMU's sign at both walls. The outputs and
/// their derivatives (`ChainModel::linearised`) fill it alike.
fn output_layout(
    n: usize,
    cell_area: f64,
    [(left_f, left_q), (right_f, right_q)]: [(f64, f64); 2],
    particle: impl Fn(usize) -> (f64, f64),
    pair_force: impl Fn(usize) -> f64,
) -> [(u32, f64); 20] {
    let mut out = [(0u32, 0.0f64); 20];
    out[..5].copy_from_slice(&[
        (VR_LEFT_FORCE, left_f),
        (VR_RIGHT_FORCE, right_f),
        (VR_LEFT_HEAT_FLOW, left_q),
        (VR_RIGHT_HEAT_FLOW, right_q),
        (VR_STRESS, right_f / cell_area),
    ]);
    for (k, f) in PROBE_FRACTIONS.iter().enumerate() {
        let i = (f * (n - 1) as f64).round() as usize;
        let vr = VR_PROBES + 3 * k as u32;
        let (t, u) = particle(i);
        out[5 + 3 * k] = (vr, t);
        out[6 + 3 * k] = (vr + 1, u);
        out[7 + 3 * k] = (vr + 2, if i + 1 < n { pair_force(i) } else { right_f });
    }
    out
}

/// The real outputs at the chain's state, by value reference: the two wall
/// contacts and the probes' contacts evaluated with the library's own
/// contact terms, the same numbers `Chain::solution` gives for them (tested
/// bit for bit) without evaluating every contact of the chain each step.
fn real_outputs(chain: &Chain) -> [(u32, f64); 20] {
    let (st, load) = (chain.state(), chain.load());
    let sys = chain.system();
    let loads = walls(&load);
    let wall = |w: usize| {
        let t = hotpress::contact::wall(&hotpress::assembly::wall_state(
            sys,
            &st.geometry,
            w,
            0,
            None,
            &st.temperatures_k,
            &loads,
        ));
        (t.force, t.heat)
    };
    output_layout(
        sys.n_particles(),
        chain.spec().cell_area(),
        [wall(0), wall(1)],
        |i| (st.temperatures_k[i], st.geometry.displacement[i][0]),
        |i| hotpress::contact::pair(&hotpress::assembly::pair_state(sys, &st.geometry, i, None, &st.temperatures_k)).force,
    )
}

/// Writes the step's outputs. The FMI 3 arrays are only emptied here: the
/// glue asks for them (`fill_arrays`) when a host reads one, so a step that
/// nobody reads the particle fields of does not pay for them.
fn write_outputs(chain: &Chain, values: &mut Values, log: &Logger, newton_iterations: usize) {
    for (vr, x) in real_outputs(chain) {
        values.put(vr, crate::variables::Value::Real(x));
    }
    // a step that returns has converged (or kept a converged state, or the exact reference state)
    values.put(VR_CONVERGED, crate::variables::Value::Bool(true));
    values.put(VR_NEWTON_ITERATIONS, crate::variables::Value::Int(newton_iterations as i64));
    for vr in [VR_POSITIONS, VR_TEMPERATURES, VR_CONTACT_FORCES] {
        if let Some(v) = values.reals_mut(vr) {
            v.clear();
        }
    }
    if log.enabled("logValidity") {
        for w in &chain.solution().warnings {
            log.validity(&format!("{}: {}", w.kind, w.message));
        }
    }
}

/// Moves the chain to `target`, retrying with smaller increments.
/// Returns the Newton iterations of the successful attempt (0 if the inputs did not change).
fn solve_with_retries(chain: &mut Chain, target: ChainLoad, log: &Logger, at: f64) -> Result<usize, ModelError> {
    solve_to(chain, target, log, at, hotpress::newton::NewtonOptions::default())
}

/// [`solve_with_retries`] with other Newton options.
fn solve_to(
    chain: &mut Chain,
    target: ChainLoad,
    log: &Logger,
    at: f64,
    newton: hotpress::newton::NewtonOptions,
) -> Result<usize, ModelError> {
    if target == chain.load() {
        // Already the equilibrium at these loads (a step with unchanged inputs,
        // or the reference state at the reference load, which the library's
        // load stepping cannot start from: every contact just touches).
        if log.enabled("logSolver") {
            log.solver(&format!("t = {at}: inputs unchanged, state kept"));
        }
        return Ok(0);
    }
    let mut last = String::new();
    for steps in ATTEMPTS {
        let opts = PathOptions {
            steps,
            newton,
            ..PathOptions::default()
        };
        match chain.solve(target, &opts) {
            Ok(rep) => {
                if log.enabled("logSolver") {
                    log.solver(&format!(
                        "t = {at}: {:?}, {} increment(s) ({} cut), {} Newton iterations, residuals {:.2e} (force) {:.2e} (heat)",
                        rep.path, rep.steps, rep.cuts, rep.newton_iterations, rep.force_residual, rep.heat_residual
                    ));
                }
                return Ok(rep.newton_iterations);
            }
            Err(e) => {
                last = e.to_string();
                log.solver(&format!("t = {at}: {steps} initial increment(s) failed: {last}"));
            }
        }
    }
    Err(ModelError::Discard(format!(
        "no equilibrium at t = {at} for wall displacements {:e} m (left), {:e} m (right) and temperatures {} K, {} K after {} attempts (down to {} increments): {last}",
        target.left_displacement_m,
        target.right_displacement_m,
        target.t_left_k,
        target.t_right_k,
        ATTEMPTS.len(),
        ATTEMPTS[ATTEMPTS.len() - 1]
    )))
}

impl ChainModel {
    fn chain(&mut self) -> Result<&mut Chain, ModelError> {
        self.chain
            .as_mut()
            .ok_or_else(|| ModelError::Error("the chain is not initialised yet".into()))
    }

    /// Sensitivity of the real outputs to the input direction `du`, by the
    /// implicit function theorem on the solver's Jacobian at the converged
    /// state, factorised once per state and kept for every later call at it
    /// (a coupler asks for one column per call): the library's
    /// [`LoadSensitivity`], whose derivatives of the dR/du rows and of the
    /// outputs are closed form. Returns None where J is singular (unloaded
    /// contacts, insulated chain).
    fn linearised(chain: &Chain, sens: &mut Linearisation, du: &[f64; 4]) -> Option<[(u32, f64); 20]> {
        if du.iter().all(|s| *s == 0.0) {
            return Some(real_outputs(chain).map(|(vr, _)| (vr, 0.0)));
        }
        let d = sens.of(chain)?.along(chain, du)?;
        let wall = |w: usize| {
            let c = d.wall(chain, w);
            (c.force, c.heat)
        };
        Some(output_layout(
            chain.system().n_particles(),
            chain.spec().cell_area(),
            [wall(0), wall(1)],
            |i| (d.temperature(i), d.displacement(i)),
            |i| d.pair(chain, i).force,
        ))
    }

    /// Fallback where J is singular: central differences of full solves from
    /// the current state, one input at a time (each with a step suited to its
    /// unit), combined linearly along `du`.
    fn by_full_solves(chain: &Chain, du: &[f64; 4]) -> Result<[(u32, f64); 20], ModelError> {
        let l0 = chain.load();
        let mut out = real_outputs(chain).map(|(vr, _)| (vr, 0.0));
        for (j, &s) in du.iter().enumerate() {
            if s == 0.0 {
                continue;
            }
            // steps well above the Newton tolerance's noise, well below the scale of curvature
            let eps = if j < 2 {
                chain.spec().length_ref() * 1e-6
            } else {
                1e-4 * l0.t_left_k.max(l0.t_right_k)
            };
            let at = |h: f64| -> Result<[(u32, f64); 20], ModelError> {
                let mut c = chain.clone();
                let mut l = l0;
                match j {
                    0 => l.left_displacement_m += h,
                    1 => l.right_displacement_m += h,
                    2 => l.t_left_k += h,
                    _ => l.t_right_k += h,
                }
                // tighter than a step's 1e-10: the library may accept its series
                // predictor without a Newton iteration, whose ~1e-9 relative state
                // error would show over the small difference step
                let newton = hotpress::newton::NewtonOptions {
                    tolerance: 1e-13,
                    ..Default::default()
                };
                solve_to(&mut c, l, &Logger::silent(), 0.0, newton)
                    .map_err(|e| ModelError::Error(format!("directional derivative: {e}")))?;
                Ok(real_outputs(&c))
            };
            let (yp, ym) = (at(eps)?, at(-eps)?);
            for (o, (p, m)) in out.iter_mut().zip(yp.iter().zip(&ym)) {
                o.1 += s * (p.1 - m.1) / (2.0 * eps);
            }
        }
        Ok(out)
    }
}

impl Model for ChainModel {
    fn check(&self, vr: u32, values: &Values) -> Result<(), String> {
        match vr {
            VR_MATERIAL => Material::preset(values.string(VR_MATERIAL)).map(|_| ()).map_err(|_| {
                format!(
                    "invalid material '{}' (allowed: {})",
                    values.string(VR_MATERIAL),
                    PRESETS.join(", ")
                )
            }),
            VR_LEFT_TEMPERATURE | VR_RIGHT_TEMPERATURE => load(values).validate().map_err(|e| e.to_string()),
            _ => Ok(()),
        }
    }

    fn initialize(&mut self, values: &mut Values, log: &Logger) -> Result<(), ModelError> {
        let spec = spec(values).map_err(ModelError::Error)?;
        let mut chain = Chain::new(spec).map_err(|e| ModelError::Error(e.to_string()))?;
        let target = load(values);
        target.validate().map_err(|e| ModelError::Error(e.to_string()))?;
        let its = solve_with_retries(&mut chain, target, log, 0.0).map_err(|e| ModelError::Error(format!("initial equilibrium: {e}")))?;
        write_outputs(&chain, values, log, its);
        self.chain = Some(chain);
        self.linearisation.reset();
        Ok(())
    }

    fn do_step(&mut self, values: &mut Values, t: f64, h: f64, log: &Logger) -> Result<(), ModelError> {
        let target = load(values);
        target.validate().map_err(|e| ModelError::Error(e.to_string()))?;
        // the state changes (or may have, on failure): its linearisation goes
        self.linearisation.reset();
        let chain = self.chain()?;
        let its = solve_with_retries(chain, target, log, t + h)?;
        write_outputs(chain, values, log, its);
        Ok(())
    }

    fn snapshot(&self) -> Snapshot {
        Box::new(self.chain.clone())
    }

    fn restore(&mut self, s: &Snapshot) -> Result<(), ModelError> {
        match s.downcast_ref::<Option<Chain>>() {
            Some(c) => {
                self.chain = c.clone();
                self.linearisation.reset();
                Ok(())
            }
            None => Err(ModelError::Error("the FMU state is not a chain state".into())),
        }
    }

    fn write_snapshot(&self, s: &Snapshot, w: &mut Writer) {
        let Some(Some(c)) = s.downcast_ref::<Option<Chain>>() else {
            w.bool(false);
            return;
        };
        w.bool(true);
        let l = c.load();
        for x in [l.left_displacement_m, l.right_displacement_m, l.t_left_k, l.t_right_k] {
            w.f64(x);
        }
        let g = &c.state().geometry;
        w.f64s(&g.pair_vector.iter().map(|v| v[0]).collect::<Vec<_>>());
        w.f64s(&g.pair_length);
        w.f64s(&g.pair_gap);
        w.u64(g.wall_gap.len() as u64);
        for wg in &g.wall_gap {
            w.f64s(wg);
        }
        w.f64s(&g.wall_displacement);
        w.f64s(&g.displacement.iter().map(|v| v[0]).collect::<Vec<_>>());
        w.f64s(&g.pair_dt);
        w.u64(g.wall_dt.len() as u64);
        for wd in &g.wall_dt {
            w.f64s(wd);
        }
        w.f64s(&g.wall_temperature);
        w.f64s(&c.state().temperatures_k);
    }

    fn read_snapshot(&self, r: &mut Reader, values: &Values) -> Result<Snapshot, String> {
        if !r.bool()? {
            return Ok(Box::new(None::<Chain>));
        }
        let l = ChainLoad {
            left_displacement_m: r.f64()?,
            right_displacement_m: r.f64()?,
            t_left_k: r.f64()?,
            t_right_k: r.f64()?,
        };
        let pair_vector = r.f64s()?.into_iter().map(Vector::<1>::new).collect();
        let pair_length = r.f64s()?;
        let pair_gap = r.f64s()?;
        let nw = r.len(8)?;
        let wall_gap = (0..nw).map(|_| r.f64s()).collect::<Result<Vec<_>, _>>()?;
        let wall_displacement = r.f64s()?;
        let displacement: Vec<Vector<1>> = r.f64s()?.into_iter().map(Vector::<1>::new).collect();
        let pair_dt = r.f64s()?;
        let nwd = r.len(8)?;
        let wall_dt = (0..nwd).map(|_| r.f64s()).collect::<Result<Vec<_>, _>>()?;
        let wall_temperature = r.f64s()?;
        let temperatures_k = r.f64s()?;
        let spec = spec(values)?;
        let n = spec.n_particles;
        if pair_length.len() + 1 != n.max(1)
            || displacement.len() != n
            || nw != 2
            || wall_displacement.len() != 2
            || wall_gap.iter().any(|w| w.len() != 1)
            || pair_dt.len() != pair_length.len()
            || nwd != 2
            || wall_dt.iter().any(|w| w.len() != 1)
            || wall_temperature.len() != 2
            || temperatures_k.len() != n
        {
            return Err(format!("FMU state sizes do not match a chain of {n} particles"));
        }
        let geometry = Geometry {
            pair_vector,
            pair_length,
            pair_gap,
            wall_gap,
            wall_displacement,
            displacement,
            pair_dt,
            wall_dt,
            wall_temperature,
        };
        let mut chain = Chain::new(spec).map_err(|e| e.to_string())?;
        chain.set_state(State { geometry, temperatures_k }, l).map_err(|e| e.to_string())?;
        Ok(Box::new(Some(chain)))
    }

    fn directional_derivative(
        &mut self,
        values: &Values,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        let _ = values;
        let chain = self
            .chain
            .as_ref()
            .ok_or_else(|| ModelError::Error("the chain is not initialised yet".into()))?;
        let mut du = [0.0f64; 4];
        for (k, s) in knowns.iter().zip(seed) {
            match INPUTS.iter().position(|i| i == k) {
                Some(j) => du[j] += s,
                None => {
                    return Err(ModelError::Error(format!(
                        "value reference {k} is not an input (knowns must be inputs {INPUTS:?})"
                    )))
                }
            }
        }
        let sens = match Self::linearised(chain, &mut self.linearisation, &du) {
            Some(s) => s,
            None => Self::by_full_solves(chain, &du)?,
        };
        for (o, u) in out.iter_mut().zip(unknowns) {
            match sens.iter().find(|(vr, _)| vr == u) {
                Some((_, d)) => *o = *d,
                None => return Err(ModelError::Error(format!("value reference {u} is not a real output"))),
            }
        }
        Ok(())
    }

    fn array_len(&self, var: &Variable, values: &Values) -> usize {
        var.dimension.map_or(1, |d| values.int(d).max(0) as usize)
    }

    fn fill_arrays(&self, values: &mut Values) {
        let Some(chain) = &self.chain else { return };
        let sol = chain.solution();
        if let Some(v) = values.reals_mut(VR_POSITIONS) {
            v.clear();
            v.extend(sol.particles.iter().map(|p| p.x_m));
        }
        if let Some(v) = values.reals_mut(VR_TEMPERATURES) {
            v.clear();
            v.extend(sol.particles.iter().map(|p| p.temperature_k));
        }
        if let Some(v) = values.reals_mut(VR_CONTACT_FORCES) {
            v.clear();
            v.extend(sol.contacts[1..].iter().map(|c| c.force_n));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn initialised(strain: f64, t_left: f64, t_right: f64) -> (ChainModel, Values) {
        let mut v = Values::new(&VARIABLES);
        let l0 = 2.0 * 10.0 * DEFAULT_RADIUS_M;
        v.put(VR_RIGHT_DISPLACEMENT, crate::variables::Value::Real(strain * l0));
        v.put(VR_LEFT_TEMPERATURE, crate::variables::Value::Real(t_left));
        v.put(VR_RIGHT_TEMPERATURE, crate::variables::Value::Real(t_right));
        let mut m = ChainModel::default();
        m.initialize(&mut v, &Logger::silent()).unwrap();
        (m, v)
    }

    #[test]
    fn outputs_are_the_library_solution_bit_for_bit() {
        let (_m, v) = initialised(0.01, 300.0, 400.0);
        let spec = ChainSpec::new(Material::ss304(), 10, DEFAULT_RADIUS_M);
        let sol = hotpress::chain::solve(spec, 0.01, 300.0, 400.0, &PathOptions::default()).unwrap();
        // same code path, same operations: identical to the last bit
        assert_eq!(v.real(VR_STRESS), sol.stress_pa);
        assert_eq!(v.real(VR_RIGHT_FORCE), sol.wall_force_n);
        assert_eq!(v.real(VR_RIGHT_HEAT_FLOW), -sol.heat_flow_w);
    }

    #[test]
    fn outputs_are_the_library_solution_fields_bit_for_bit() {
        for (n, strain, tl, tr) in [
            (10, 0.01, 300.0, 400.0),
            (1, 0.004, 293.0, 500.0),
            (2, 0.02, 450.0, 293.0),
            (7, 0.0, 293.0, 293.0),
        ] {
            let mut v = Values::new(&VARIABLES);
            v.put(VR_N, crate::variables::Value::Int(n));
            v.put(
                VR_RIGHT_DISPLACEMENT,
                crate::variables::Value::Real(strain * 2.0 * n as f64 * DEFAULT_RADIUS_M),
            );
            v.put(VR_LEFT_TEMPERATURE, crate::variables::Value::Real(tl));
            v.put(VR_RIGHT_TEMPERATURE, crate::variables::Value::Real(tr));
            let mut m = ChainModel::default();
            m.initialize(&mut v, &Logger::silent()).unwrap();
            let sol = m.chain.as_ref().unwrap().solution();
            let mut want = vec![
                sol.left_force_n,
                sol.right_force_n,
                sol.left_heat_flow_w,
                sol.right_heat_flow_w,
                sol.stress_pa,
            ];
            let nn = sol.particles.len();
            for f in PROBE_FRACTIONS {
                let i = (f * (nn - 1) as f64).round() as usize;
                want.extend([
                    sol.particles[i].temperature_k,
                    sol.particles[i].displacement_m,
                    sol.contacts[i + 1].force_n,
                ]);
            }
            let got: Vec<f64> = real_outputs(m.chain.as_ref().unwrap()).iter().map(|x| x.1).collect();
            assert_eq!(got, want, "N = {n}");
            // the arrays, filled on demand, are the solution's too
            m.fill_arrays(&mut v);
            let x: Vec<f64> = sol.particles.iter().map(|p| p.x_m).collect();
            assert_eq!(v.reals_mut(VR_POSITIONS).unwrap().clone(), x);
            assert_eq!(v.reals_mut(VR_CONTACT_FORCES).unwrap().len(), nn);
        }
    }

    #[test]
    fn per_wall_conductances_override_h_wall_and_match_the_library() {
        let run = |h: f64, left: f64, right: f64| {
            let mut v = Values::new(&VARIABLES);
            v.put(VR_RIGHT_DISPLACEMENT, crate::variables::Value::Real(0.01 * 20.0 * DEFAULT_RADIUS_M));
            v.put(VR_RIGHT_TEMPERATURE, crate::variables::Value::Real(400.0));
            v.put(VR_H_WALL, crate::variables::Value::Real(h));
            v.put(VR_H_WALL_LEFT, crate::variables::Value::Real(left));
            v.put(VR_H_WALL_RIGHT, crate::variables::Value::Real(right));
            let mut m = ChainModel::default();
            m.initialize(&mut v, &Logger::silent()).unwrap();
            -v.real(VR_RIGHT_HEAT_FLOW)
        };
        let lib = |hl: f64, hr: f64| {
            let mut spec = ChainSpec::new(Material::ss304(), 10, DEFAULT_RADIUS_M);
            spec.h_wall_left = hl;
            spec.h_wall_right = hr;
            let sol = hotpress::chain::solve(spec, 0.01, 293.0, 400.0, &PathOptions::default()).unwrap();
            sol.heat_flow_w
        };
        // unset (negative): both walls take h_wall, as before the per-wall parameters
        assert_eq!(run(1e5, -1.0, -1.0), lib(1e5, 1e5));
        assert_eq!(run(1e5, -1.0, 1e12), lib(1e5, 1e12));
        assert_eq!(run(1e5, 3e6, -0.5), lib(3e6, 1e5));
        // an insulated right wall: no steady heat flow
        assert_eq!(run(1e7, -1.0, 0.0), lib(1e7, 0.0));
        assert!(run(1e7, -1.0, 0.0).abs() < 1e-12);
        assert!(lib(1e5, 1e12) > lib(1e5, 1e5));
    }

    #[test]
    fn linearised_sensitivities_match_central_differences_of_full_solves() {
        let (m, _v) = initialised(0.01, 300.0, 400.0);
        let chain = m.chain.as_ref().unwrap();
        for du in [
            [0.0, 1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [0.3, -0.2, 0.5, 0.7],
        ] {
            let a = ChainModel::linearised(chain, &mut Linearisation::default(), &du).expect("regular Jacobian");
            let b = ChainModel::by_full_solves(chain, &du).unwrap();
            for ((vr, x), (_, y)) in a.iter().zip(&b) {
                // FD of full solves (to a 1e-13 residual): truncation ~ (step /
                // overlap)^2 ~ 1e-6 plus Newton noise over the step; 1e-5 relative
                // covers both
                let scale = x.abs().max(y.abs()).max(1e-30);
                assert!((x - y).abs() <= 1e-5 * scale + 1e-12, "vr {vr} dir {du:?}: IFT {x} vs FD {y}");
            }
        }
    }
}
