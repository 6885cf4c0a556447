//! A random bed (chapter 6) as a LIGGGHTS case: the scene, the deck, LIGGGHTS's
//! final state read from its dumps, and the comparison with hotpress's.
//!
//! Choices (docs/peers.md):
//! - 2D beds are spheres with centres in the plane z = 0 of a 3D LIGGGHTS box,
//!   with `fix setforce NULL NULL 0` (frictionless spheres get no torque, so
//!   this is `dimension 2` + `fix enforce2d` without LIGGGHTS's 2D mass and
//!   periodic-z rules); the Hertz law is the sphere law in both codes.
//! - box walls are rectangular mesh walls of a rigid type; walls held at a
//!   temperature conduct (wall conductivity per mode), insulated walls are a
//!   rigid type of negligible conductivity (1e-9 k).
//! - the top wall moves at the constant speed v = g_mean omega_c / 5 (g_mean
//!   the mean pair overlap of hotpress's end state, omega_c = sqrt(k/m)); for the
//!   chain this is exactly its five wave crossings. Then damping to
//!   max |f_i| / <F> < tol, then heat to max |q_i| / Q < tol; then the same
//!   again with the second conduction mode (the mechanics is the same).
//! - static states of a random bed reached by dynamics and by quasi-static
//!   relaxation + Newton differ (physics.md sec 5): the comparison is of
//!   totals and statistics, plus checks of each code's laws on its own state.

use super::deck::{Constraint, Deck, DeckMaterial, DeckParticle, DeckStages, DeckWall, SecondThermal};
use super::dump::Frame;
use super::law::{self, Conduction};
use crate::analysis::distribution::force_distribution;
use crate::analysis::summarize;
use crate::assembly::{ContactKind, ContactRecord};
use crate::bed::{rattlers, Bed};
use crate::error::{Error, Result};
use crate::scene::Scene;
use serde::Serialize;

/// Wall order of a bed deck and of hotpress's box walls (low then high per axis).
fn names(d: usize) -> Vec<String> {
    crate::bed::wall_names(d)
}

/// The two bed cases of issue 9.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BedCase {
    pub dimension: usize,
    pub count: usize,
    /// Box width(s) (m): one in 2D, two in 3D.
    pub width_m: [f64; 2],
    /// Radii: monodisperse `r_min == r_max`, else uniform in [r_min, r_max].
    pub r_min_m: f64,
    pub r_max_m: f64,
    pub strain: f64,
    pub t_hot_k: f64,
    /// The deposit's seed (1 for the cases of issue 9).
    pub seed: u64,
}

impl BedCase {
    /// The 2077-particle SS304 bed of chapter 6: R 4 mm, 0.4 m wide, ballistic
    /// deposit (seed 1), top wall hot (boundary condition 1), alpha = 0.
    pub fn bed2077(strain: f64) -> Self {
        BedCase {
            dimension: 2,
            count: 2077,
            width_m: [0.4, 0.0],
            r_min_m: 4e-3,
            r_max_m: 4e-3,
            strain,
            t_hot_k: 493.0,
            seed: 1,
        }
    }

    /// A 3D bed of 2000 SS304 spheres, R uniform in 3-5 mm, 0.1 m x 0.1 m base.
    pub fn bed3d(strain: f64) -> Self {
        BedCase {
            dimension: 3,
            count: 2000,
            width_m: [0.1, 0.1],
            r_min_m: 3e-3,
            r_max_m: 5e-3,
            strain,
            t_hot_k: 493.0,
            seed: 1,
        }
    }

    /// The hotpress scene: walls bottom (293 K) and top (t_hot, moving by
    /// `strain` of the height) held with surface conductance `h_w`, the
    /// sides insulated, no thermal expansion; the stroke in increments of
    /// at most 2 %, the top temperature ramped with it.
    pub fn scene_toml(&self, h_w: f64) -> String {
        let widths = if self.dimension == 2 {
            format!("[{:e}]", self.width_m[0])
        } else {
            format!("[{:e}, {:e}]", self.width_m[0], self.width_m[1])
        };
        let sizes = if self.r_min_m == self.r_max_m {
            format!("{{ kind = \"monodisperse\", radius_m = {:e} }}", self.r_min_m)
        } else {
            format!(
                "{{ kind = \"uniform\", min_radius_m = {:e}, max_radius_m = {:e} }}",
                self.r_min_m, self.r_max_m
            )
        };
        let h = if h_w.is_infinite() { "inf".to_string() } else { format!("{h_w:e}") };
        let increments = ((self.strain / 0.02).ceil() as usize).max(1);
        format!(
            "dimension = {}\nmaterials = [\"ss304\"]\n[laws]\nexpansion = \"none\"\n[particles]\nkind = \"deposition\"\ncount = {}\n\
             width_m = {widths}\nseed = {}\nsizes = {sizes}\n[walls.bottom]\nthermal = \"temperature\"\nh_w = {h}\n[walls.top]\n\
             thermal = \"temperature\"\nh_w = {h}\n[[load]]\nincrements = {increments}\ntop = {{ strain = {:e}, temperature_k = {:e} }}\n",
            self.dimension, self.count, self.seed, self.strain, self.t_hot_k
        )
    }

    pub fn scene(&self, h_w: f64) -> Result<Scene> {
        Scene::from_toml(&self.scene_toml(h_w), "peer bed scene")
    }
}

/// Tolerances and caps of a bed run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BedRunOptions {
    /// max |f_i| over hotpress's mean contact force.
    pub mech_tolerance: f64,
    /// max |q_i| over hotpress's heat through the bed.
    pub thermal_tolerance: f64,
    /// Cap on LIGGGHTS timesteps per stage.
    pub max_steps: u64,
    pub restitution: f64,
}

impl Default for BedRunOptions {
    fn default() -> Self {
        BedRunOptions {
            mech_tolerance: 1e-5,
            thermal_tolerance: 1e-5,
            max_steps: 1_000_000,
            restitution: 0.3,
        }
    }
}

/// Hertz stiffness dF/d(overlap) = 3/2 F / overlap of a loaded contact.
fn stiffness(c: &ContactRecord) -> f64 {
    if c.force_n > 0.0 && c.overlap_m > 0.0 {
        1.5 * c.force_n / c.overlap_m
    } else {
        0.0
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// LIGGGHTS's conductances on hotpress's contacts (W/K) per record, for a mode.
fn liggghts_conductance<const D: usize>(bed: &Bed<D>, c: &ContactRecord, kp: f64, kw: f64, radii: &[f64]) -> f64 {
    match c.kind {
        ContactKind::Pair { m, n } => law::pair_conductance(kp, kp, radii[m], radii[n], radii[m] + radii[n] - c.overlap_m),
        ContactKind::Wall { wall, particle } => match bed.system.walls[wall].thermal {
            crate::system::WallThermal::Temperature { .. } => law::wall_conductance(kp, kw, radii[particle], c.overlap_m),
            _ => 0.0,
        },
    }
}

/// Relative spread of the starting positions (see `deck`).
pub const START_SPREAD: f64 = 1e-9;

/// Negligible conductivity of an insulated wall type, relative to the particles'.
pub const INSULATED_FACTOR: f64 = 1e-9;

/// The deck of a bed: the particles where hotpress starts (the deposit), the
/// box walls, the top wall's stroke; `bed` is hotpress's solved end state,
/// used only for the time step, damping, wall speed, capacities and scales.
/// `modes[0]` runs first; a second mode runs as `SecondThermal`.
pub fn deck<const D: usize>(case: &BedCase, start: &Bed<D>, bed: &Bed<D>, modes: &[Conduction], opts: &BedRunOptions) -> Result<Deck> {
    if modes.is_empty() || modes.len() > 2 {
        return Err(Error::invalid("conduction modes", modes.len(), "1 or 2"));
    }
    let mat = &bed.system.materials[0];
    let rho = super::chain_case::density_kg_per_m3(&mat.name);
    let radii0 = start.radii();
    let mass = |r: f64| rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let n = bed.n_particles();
    let recs = bed.contacts();
    let pair_recs: Vec<&ContactRecord> = recs
        .iter()
        .filter(|c| matches!(c.kind, ContactKind::Pair { .. }) && c.force_n > 0.0)
        .collect();
    if pair_recs.is_empty() {
        return Err(Error::invalid(
            "strain",
            case.strain,
            "a stroke at which hotpress's bed is jammed (it carries no load here: no scales for damping and stopping)",
        ));
    }
    // highest frequency by Gershgorin: omega_max^2 <= max_i 2 sum_c k_c / m_i
    let mut ksum = vec![0.0; n];
    for c in &recs {
        let k = stiffness(c);
        match c.kind {
            ContactKind::Pair { m, n } => {
                ksum[m] += k;
                ksum[n] += k;
            }
            ContactKind::Wall { particle, .. } => ksum[particle] += k,
        }
    }
    let omega_max = (0..n).map(|i| (2.0 * ksum[i] / mass(radii0[i])).sqrt()).fold(0.0, f64::max);
    let dt = 2.0 * std::f64::consts::PI / omega_max / 20.0;
    let m_mean = radii0.iter().map(|&r| mass(r)).sum::<f64>() / n as f64;
    let k_med = median(pair_recs.iter().map(|c| stiffness(c)).collect());
    let omega_c = (k_med / m_mean).sqrt();
    let axis = D - 1;
    let (top, bottom) = (2 * axis + 1, 2 * axis);
    let height = bed.wall_coordinate(top, &bed.loads[top]) - bed.wall_coordinate(bottom, &bed.loads[bottom]);
    let r_mean = radii0.iter().sum::<f64>() / n as f64;
    let rows = height / (2.0 * r_mean);
    // lowest mode of a column of `rows` particles, critically damped (the chain's choice)
    let omega_1 = 2.0 * omega_c * (std::f64::consts::PI / (2.0 * (rows + 1.0))).sin();
    let gamma = 2.0 * m_mean * omega_1;
    let g_mean = pair_recs.iter().map(|c| c.overlap_m).sum::<f64>() / pair_recs.len() as f64;
    let speed = g_mean * omega_c / 5.0;
    let travel = bed.loads[top].displacement_m;
    // A barely jammed bed has tiny overlaps and so a tiny quasi-static speed:
    // bed3d's asked for 1.5e10 steps. Cap the motion at max_steps (the wall
    // then moves faster than quasi-static, and the title says so); the
    // damping stage that follows brings the bed to rest either way.
    let quasi_static_steps = ((travel / speed) / dt).ceil().max(100.0);
    let move_steps = quasi_static_steps.min(opts.max_steps.max(100) as f64) as u64;
    let speed_note = if (move_steps as f64) < quasi_static_steps {
        format!(
            "; wall at {:.3e} m/s, {:.1}x the quasi-static speed (motion capped at {move_steps} steps)",
            travel / (move_steps as f64 * dt),
            quasi_static_steps / move_steps as f64
        )
    } else {
        String::new()
    };
    let check_every = ((0.5 / omega_1) / dt).ceil().clamp(50.0, 5000.0) as u64;
    let summary = summarize(bed);
    let f_scale = summary.force_distribution.mean_force_n;
    let q_scale = summary.walls[top].heat_w.abs().max(1e-300);
    let k = mat.conductivity_w_per_mk;
    // scaled heat capacity per mode: m c = 4 dt max_i sum(H_i) (4x inside explicit stability)
    let capacity = |mode: Conduction| -> (f64, f64, f64) {
        let (kp, kw) = mode.conductivities(k);
        let mut hsum = vec![0.0; n];
        for c in &recs {
            let h = liggghts_conductance(bed, c, kp, kw, &radii0);
            match c.kind {
                ContactKind::Pair { m, n } => {
                    hsum[m] += h;
                    hsum[n] += h;
                }
                ContactKind::Wall { particle, .. } => hsum[particle] += h,
            }
        }
        let c = (0..n).map(|i| 4.0 * dt * hsum[i] / mass(radii0[i])).fold(0.0, f64::max);
        (kp, kw, c)
    };
    let (kp, kw, c0) = capacity(modes[0]);
    let e_wall = mat.youngs_modulus_pa * law::RIGID_FACTOR;
    let dm = |e: f64, kk: f64, c: f64| DeckMaterial {
        youngs_modulus_pa: e,
        poisson_ratio: mat.poisson_ratio,
        conductivity_w_per_mk: kk,
        heat_capacity_j_per_kgk: c,
    };
    // types: 1 particles, 2 conducting walls, 3 insulated walls
    let materials = vec![
        dm(mat.youngs_modulus_pa, kp, c0),
        dm(e_wall, kw, c0),
        dm(e_wall, k * INSULATED_FACTOR, c0),
    ];
    let p0 = start.positions();
    // The deposit's contacts touch to round-off. LIGGGHTS's lens area of a pair at
    // r ~ R_i + R_j can then come out as -1e-30 and its square root NaN, which
    // spreads to every temperature; the positions are spread about the box
    // centre by 1e-9 so no pair starts in contact (wall overlaps of 1e-10 m).
    let centre: Vec<f64> = (0..D)
        .map(|a| 0.5 * (start.wall_coordinate(2 * a, &start.loads[2 * a]) + start.wall_coordinate(2 * a + 1, &start.loads[2 * a + 1])))
        .collect();
    let particles = (0..n)
        .map(|i| {
            let mut x = [0.0; 3];
            for a in 0..D {
                x[a] = centre[a] + (p0[i][a] - centre[a]) * (1.0 + START_SPREAD);
            }
            DeckParticle {
                position_m: x,
                radius_m: radii0[i],
                density_kg_per_m3: rho,
                material: 0,
            }
        })
        .collect();
    // box extents of the start (the walls at their reference positions)
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for a in 0..D {
        lo[a] = start.wall_coordinate(2 * a, &start.loads[2 * a]);
        hi[a] = start.wall_coordinate(2 * a + 1, &start.loads[2 * a + 1]);
    }
    let r_max = radii0.iter().copied().fold(0.0, f64::max);
    if D == 2 {
        lo[2] = -1.5 * r_max;
        hi[2] = 1.5 * r_max;
    }
    let wall_names = names(D);
    let mut walls = Vec::new();
    for a in 0..D {
        for high in [false, true] {
            let w = 2 * a + high as usize;
            let mut centre = [0.0; 3];
            for b in 0..3 {
                centre[b] = 0.5 * (lo[b] + hi[b]);
            }
            centre[a] = if high { hi[a] } else { lo[a] };
            let (b1, b2) = ((a + 1) % 3, (a + 2) % 3);
            // a margin of one radius past the box so corners are covered
            let size = [hi[b1] - lo[b1] + 2.0 * r_max, hi[b2] - lo[b2] + 2.0 * r_max];
            let held = matches!(bed.system.walls[w].thermal, crate::system::WallThermal::Temperature { .. });
            let mut travel = [0.0; 3];
            let load = bed.loads[w];
            travel[a] = if high { -load.displacement_m } else { load.displacement_m };
            walls.push(DeckWall {
                name: wall_names[w].clone(),
                axis: a,
                centre_m: centre,
                size_m: size,
                temperature_k: load.temperature_k,
                material: if held { 1 } else { 2 },
                travel_m: travel,
            });
        }
    }
    let max_checks = |every: u64| (opts.max_steps / every).max(1);
    let second_thermal = modes.get(1).map(|&m| {
        let (kp, kw, c) = capacity(m);
        SecondThermal {
            label: m.label().replace('-', "_"),
            conductivity_capacity: vec![(kp, c), (kw, c), (k * INSULATED_FACTOR, c)],
            // hotpress's heat of the other mode is not known here: the first mode's scale,
            // times the ratio of the LIGGGHTS conductances of the two modes
            heat_scale_w: q_scale * c / c0,
            max_checks: max_checks(check_every),
        }
    });
    let mut box_lo = [0.0; 3];
    let mut box_hi = [0.0; 3];
    for a in 0..3 {
        // the walls reach one radius past the box: the LIGGGHTS domain must hold them
        let pad = 3.0 * r_max;
        box_lo[a] = lo[a] - pad;
        box_hi[a] = hi[a] + pad;
    }
    Ok(Deck {
        title: format!(
            "{}D bed of {n} {} spheres, stroke {} of the height, top wall {} K, conduction {}{speed_note}",
            D,
            mat.name,
            case.strain,
            case.t_hot_k,
            modes.iter().map(|m| m.label()).collect::<Vec<_>>().join(" then ")
        ),
        box_lo_m: box_lo,
        box_hi_m: box_hi,
        materials,
        particles,
        walls,
        initial_temperature_k: bed.system.laws.t_ref_k,
        constraint: if D == 2 { Constraint::Plane } else { Constraint::None },
        stages: DeckStages {
            timestep_s: dt,
            restitution: opts.restitution,
            viscous_gamma: gamma,
            move_steps,
            check_every,
            mech_max_checks: max_checks(check_every),
            thermal_max_checks: max_checks(check_every),
            mech_tolerance: opts.mech_tolerance,
            force_scale_n: f_scale,
            thermal_tolerance: opts.thermal_tolerance,
            heat_scale_w: q_scale,
        },
        second_thermal,
    })
}

/// One code's static state of a bed, reduced to what can be compared between
/// different equilibria: totals, statistics, and the law checks.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct BedState {
    /// Per wall (deck / hotpress order): force on the wall (N) and heat from the bed into it (W).
    pub wall_force_n: Vec<f64>,
    pub wall_heat_w: Vec<f64>,
    /// Load-bearing pair contacts, rattlers (fewer than D + 1 contacts, pruned).
    pub contacts: usize,
    pub rattlers: usize,
    /// Mean load-bearing contacts (pairs and walls) per non-rattler.
    pub coordination: f64,
    pub mean_force_n: f64,
    /// beta of P(f) above the mean (maximum likelihood) and its standard error.
    pub beta: f64,
    pub beta_se: f64,
    pub mean_temperature_k: f64,
    /// Mean temperature of the non-rattlers in 10 horizontal slabs, bottom to top (K).
    pub slab_temperature_k: Vec<f64>,
    /// Particle positions (for the mean displacement between the codes).
    #[serde(skip)]
    pub positions: Vec<[f64; 3]>,
}

/// Mean temperature per horizontal slab (10 slabs between the bottom and top walls).
fn slabs(heights: &[f64], temps: &[f64], keep: &[bool], bottom: f64, top: f64) -> Vec<f64> {
    let mut sum = [0.0; 10];
    let mut cnt = [0usize; 10];
    for i in 0..heights.len() {
        if !keep[i] {
            continue;
        }
        let s = (((heights[i] - bottom) / (top - bottom) * 10.0).floor().max(0.0) as usize).min(9);
        sum[s] += temps[i];
        cnt[s] += 1;
    }
    (0..10)
        .map(|s| if cnt[s] > 0 { sum[s] / cnt[s] as f64 } else { f64::NAN })
        .collect()
}

/// Counts, coordination and beta from load-bearing pairs and wall contacts per particle.
fn network(n: usize, d: usize, pairs: &[(usize, usize)], forces: &[f64], walls_on: &[usize]) -> (Vec<bool>, usize, f64, f64, f64, f64) {
    let rattler = rattlers::find(n, d, pairs, walls_on);
    let mut deg = walls_on.to_vec();
    for &(m, k) in pairs {
        deg[m] += 1;
        deg[k] += 1;
    }
    let keep: Vec<usize> = (0..n).filter(|&i| !rattler[i]).collect();
    let z = if keep.is_empty() {
        0.0
    } else {
        keep.iter().map(|&i| deg[i]).sum::<usize>() as f64 / keep.len() as f64
    };
    let fd = force_distribution(forces, 0.1);
    let nr = rattler.iter().filter(|&&r| r).count();
    (rattler, nr, z, fd.mean_force_n, fd.beta_mle.value, fd.beta_mle.std_error)
}

/// hotpress's state of a solved bed.
pub fn hotpress_state<const D: usize>(bed: &Bed<D>) -> BedState {
    let s = summarize(bed);
    let n = bed.n_particles();
    let mut pairs = Vec::new();
    let mut forces = Vec::new();
    let mut walls_on = vec![0usize; n];
    for c in bed.contacts() {
        if c.force_n <= 0.0 {
            continue;
        }
        match c.kind {
            ContactKind::Pair { m, n } => {
                pairs.push((m, n));
                forces.push(c.force_n);
            }
            ContactKind::Wall { particle, .. } => walls_on[particle] += 1,
        }
    }
    let (rattler, nr, z, fm, beta, se) = network(n, D, &pairs, &forces, &walls_on);
    let pos = bed.positions();
    let axis = D - 1;
    let h: Vec<f64> = pos.iter().map(|p| p[axis]).collect();
    let keep: Vec<bool> = rattler.iter().map(|r| !r).collect();
    let (b, t) = (2 * axis, 2 * axis + 1);
    let temps = &bed.state.temperatures_k;
    BedState {
        wall_force_n: s.walls.iter().map(|w| w.force_n).collect(),
        wall_heat_w: s.walls.iter().map(|w| w.heat_w).collect(),
        contacts: pairs.len(),
        rattlers: nr,
        coordination: z,
        mean_force_n: fm,
        beta,
        beta_se: se,
        mean_temperature_k: mean_of(temps, &keep),
        slab_temperature_k: slabs(
            &h,
            temps,
            &keep,
            bed.wall_coordinate(b, &bed.loads[b]),
            bed.wall_coordinate(t, &bed.loads[t]),
        ),
        positions: pos
            .iter()
            .map(|p| {
                let mut x = [0.0; 3];
                for a in 0..D {
                    x[a] = p[a];
                }
                x
            })
            .collect(),
    }
}

fn mean_of(v: &[f64], keep: &[bool]) -> f64 {
    let (s, c) = v
        .iter()
        .zip(keep)
        .filter(|(_, &k)| k)
        .fold((0.0, 0usize), |(s, c), (x, _)| (s + x, c + 1));
    if c == 0 {
        f64::NAN
    } else {
        s / c as f64
    }
}

/// Worst and median relative deviation of LIGGGHTS's own contacts from the
/// laws (the elastic Hertz force, and the derived conduction law), over the
/// contacts that carry more than 1e-3 of the mean force / heat.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct LawCheck {
    pub hertz_median: f64,
    pub hertz_worst: f64,
    pub conduction_median: f64,
    pub conduction_worst: f64,
    pub contacts_checked: usize,
}

fn frame_err(file: &str, message: String) -> Error {
    Error::Parse {
        file: file.into(),
        message,
    }
}

/// What `read_state` needs besides the dumps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReadContext {
    pub dimension: usize,
    pub n_walls: usize,
    /// The particles' Young's modulus, Poisson ratio and LIGGGHTS conductivity (law checks).
    pub youngs_pa: f64,
    pub poisson: f64,
    pub conductivity: f64,
    /// Bottom and top wall coordinates at the end (for the temperature slabs).
    pub bottom_m: f64,
    pub top_m: f64,
}

/// LIGGGHTS's state from its dumps: atoms (id x y z radius T), pairs and walls local dumps.
pub fn read_state(atoms: &Frame, pairs: &Frame, walls: &Frame, cx: &ReadContext) -> Result<(BedState, LawCheck)> {
    let (d, n_walls, youngs, poisson, kp) = (cx.dimension, cx.n_walls, cx.youngs_pa, cx.poisson, cx.conductivity);
    let atoms = atoms.sorted_by_first();
    let ids = atoms.column("id")?;
    let n = ids.len();
    for (i, &id) in ids.iter().enumerate() {
        if id as usize != i + 1 {
            return Err(frame_err("atoms.dump", format!("atom ids are not 1..{n} (found {id} at row {i})")));
        }
    }
    let col = |c: &str| atoms.column(c);
    let (x, y, z, r, t) = (col("x")?, col("y")?, col("z")?, col("radius")?, col("f_Temp[0]")?);
    let pos: Vec<[f64; 3]> = (0..n).map(|i| [x[i], y[i], z[i]]).collect();
    let mut lp = Vec::new();
    let mut forces = Vec::new();
    let mut hertz = Vec::new();
    let mut cond = Vec::new();
    let estar = youngs / (2.0 * (1.0 - poisson * poisson));
    let mut qmean = 0.0;
    let mut raw = Vec::new();
    for row in &pairs.rows {
        if row.len() < 8 {
            return Err(frame_err("pairs.dump", "fewer than 8 columns".into()));
        }
        let (a, b) = (row[0] as usize, row[1] as usize);
        if a == 0 || b == 0 || a > n || b > n {
            return Err(frame_err("pairs.dump", format!("contact {a}-{b}: atom ids 1..{n}")));
        }
        let f = (row[3] * row[3] + row[4] * row[4] + row[5] * row[5]).sqrt();
        if f <= 0.0 {
            continue;
        }
        lp.push((a - 1, b - 1));
        forces.push(f);
        qmean += row[7].abs();
        raw.push((a - 1, b - 1, f, row[7]));
    }
    qmean /= raw.len().max(1) as f64;
    let fmean = forces.iter().sum::<f64>() / forces.len().max(1) as f64;
    for &(i, j, f, q) in &raw {
        let dvec = [pos[j][0] - pos[i][0], pos[j][1] - pos[i][1], pos[j][2] - pos[i][2]];
        let dist = (dvec[0] * dvec[0] + dvec[1] * dvec[1] + dvec[2] * dvec[2]).sqrt();
        let g = r[i] + r[j] - dist;
        let rs = r[i] * r[j] / (r[i] + r[j]);
        if f > 1e-3 * fmean && g > 0.0 {
            let fh = 4.0 / 3.0 * estar * rs.sqrt() * g.powf(1.5);
            hertz.push((f / fh - 1.0).abs());
        }
        // heat into atom i from j: hc (T_j - T_i)
        let dtm = t[j] - t[i];
        if q.abs() > 1e-3 * qmean && dtm.abs() > 0.0 {
            let hc = law::pair_conductance(kp, kp, r[i], r[j], dist);
            cond.push((q / dtm / hc - 1.0).abs());
        }
    }
    let mut wall_force = vec![0.0; n_walls];
    let mut wall_heat = vec![0.0; n_walls];
    let mut walls_on = vec![0usize; n];
    for row in &walls.rows {
        let w = row[0] as usize;
        let a = row[2] as usize;
        if w >= n_walls || a == 0 || a > n {
            return Err(frame_err(
                "walls.dump",
                format!("wall {w}, atom {a}: walls 0..{n_walls}, atoms 1..{n}"),
            ));
        }
        let f = (row[3] * row[3] + row[4] * row[4] + row[5] * row[5]).sqrt();
        if f > 0.0 {
            wall_force[w] += f;
            walls_on[a - 1] += 1;
        }
        // column 8 is the heat into the atom: from the bed into the wall is minus that
        wall_heat[w] -= row[7];
    }
    let (rattler, nr, zc, fm, beta, se) = network(n, d, &lp, &forces, &walls_on);
    let keep: Vec<bool> = rattler.iter().map(|r| !r).collect();
    let axis = d - 1;
    let h: Vec<f64> = pos.iter().map(|p| p[axis]).collect();
    let med = |v: &Vec<f64>| median(v.clone());
    let worst = |v: &Vec<f64>| v.iter().copied().fold(0.0, f64::max);
    let check = LawCheck {
        hertz_median: med(&hertz),
        hertz_worst: worst(&hertz),
        conduction_median: med(&cond),
        conduction_worst: worst(&cond),
        contacts_checked: hertz.len(),
    };
    let state = BedState {
        wall_force_n: wall_force,
        wall_heat_w: wall_heat,
        contacts: lp.len(),
        rattlers: nr,
        coordination: zc,
        mean_force_n: fm,
        beta,
        beta_se: se,
        mean_temperature_k: mean_of(&t, &keep),
        slab_temperature_k: slabs(&h, &t, &keep, cx.bottom_m, cx.top_m),
        positions: pos,
    };
    Ok((state, check))
}
