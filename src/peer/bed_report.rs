//! A bed case run end to end: hotpress on the scene for each conduction mode,
//! one LIGGGHTS run (mechanics once, then heat for each mode), the comparison
//! rows and the time each code took to the static state.

use super::bed_case::{self, BedCase, BedRunOptions, BedState, LawCheck, ReadContext};
use super::chain_case::CompareRow;
use super::dump;
use super::law::Conduction;
use super::run::{self, LiggghtsRun, StageTime};
use crate::bed::Bed;
use crate::bench;
use anyhow::{bail, Context, Result};
use serde::Serialize;
use std::path::Path;

/// hotpress's solve of a bed scene: the load path from the deposit (deposition not timed).
#[derive(Debug, Clone, Serialize)]
pub struct HotpressBedRun {
    pub h_wall: f64,
    pub median_s: f64,
    pub min_s: f64,
    pub max_s: f64,
    pub cpu_s: f64,
    pub increments: usize,
    pub newton_iterations: usize,
    pub fire_iterations: usize,
    pub jammed: bool,
}

/// Solves the case's scene with hotpress `repeats` times; returns the start and end beds.
pub fn hotpress_bed<const D: usize>(case: &BedCase, h_w: f64, repeats: usize) -> Result<(HotpressBedRun, Bed<D>, Bed<D>)> {
    let scene = case.scene(h_w)?;
    let start = scene.bed::<D>()?;
    let box_size = scene.packing::<D>()?.box_size;
    let path = scene.load_path::<D>(&box_size);
    let (t, out) = bench::time(repeats, || -> Result<(Bed<D>, usize, usize, usize)> {
        let mut bed = start.clone();
        let (mut inc, mut newton, mut fire) = (0, 0, 0);
        for (k, (to, n)) in path.iter().enumerate() {
            let r = bed.advance(to, *n, 8).with_context(|| format!("hotpress load step {}", k + 1))?;
            inc += r.len();
            newton += r.iter().map(|x| x.newton_iterations).sum::<usize>();
            fire += r.iter().map(|x| x.fire.iterations).sum::<usize>();
        }
        Ok((bed, inc, newton, fire))
    });
    let (bed, increments, newton_iterations, fire_iterations) = out?;
    Ok((
        HotpressBedRun {
            h_wall: h_w,
            median_s: t.median_s,
            min_s: t.min_s,
            max_s: t.max_s,
            cpu_s: t.cpu_median_s,
            increments,
            newton_iterations,
            fire_iterations,
            jammed: bed.jammed,
        },
        start,
        bed,
    ))
}

/// One conduction mode of a bed case.
#[derive(Debug, Clone, Serialize)]
pub struct BedModeReport {
    pub conduction: Conduction,
    pub hotpress: HotpressBedRun,
    /// LIGGGHTS timesteps and loop time of this mode's thermal stage.
    pub liggghts_thermal: StageTime,
    pub liggghts_thermal_residual: Option<f64>,
    pub rows: Vec<CompareRow>,
    pub law_check: LawCheck,
    pub hotpress_state: BedState,
    pub liggghts_state: BedState,
}

impl BedModeReport {
    /// LIGGGHTS loop time to this mode's static state (motion + damping + this
    /// mode's heat) over hotpress's median.
    pub fn ratio(&self, lg: &LiggghtsRun) -> f64 {
        self.liggghts_loop_s(lg) / self.hotpress.median_s
    }

    /// LIGGGHTS loop time of this mode's stages (s).
    pub fn liggghts_loop_s(&self, lg: &LiggghtsRun) -> f64 {
        lg.moving.loop_s + lg.mechanical.loop_s + self.liggghts_thermal.loop_s
    }

    /// LIGGGHTS CPU time for this mode's stages (the process's CPU time, start-up
    /// included, shared out by loop time between the modes) over hotpress's CPU
    /// time: the fair figure on a loaded machine, where wall clocks measure the load.
    pub fn cpu_ratio(&self, lg: &LiggghtsRun) -> f64 {
        let all = lg.moving.loop_s + lg.mechanical.loop_s + lg.thermal.loop_s + lg.thermal2.loop_s;
        lg.process_cpu_s * self.liggghts_loop_s(lg) / all.max(1e-300) / self.hotpress.cpu_s.max(1e-300)
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct BedCaseReport {
    pub case: String,
    pub dimension: usize,
    pub particles: usize,
    pub strain: f64,
    /// The deposit's seed.
    pub seed: u64,
    pub timestep_s: f64,
    pub tolerances: (f64, f64),
    pub liggghts: LiggghtsRun,
    pub modes: Vec<BedModeReport>,
}

fn h_wall(mode: Conduction) -> f64 {
    // the laws coincide only with a perfectly conducting wall surface (h_w -> inf)
    match mode {
        Conduction::Calibrated => f64::INFINITY,
        Conduction::AsIs => 1e7,
    }
}

/// Runs a bed case in `dir`: hotpress per mode, then one LIGGGHTS run.
pub fn run_bed<const D: usize>(
    name: &str,
    case: &BedCase,
    dir: &Path,
    modes: &[Conduction],
    opts: &BedRunOptions,
    repeats: usize,
) -> Result<BedCaseReport> {
    if modes.is_empty() {
        bail!("no conduction mode to run");
    }
    let binary = run::ensure_installed()?;
    let mut hp = Vec::new();
    for &m in modes {
        eprintln!("{name} {}: hotpress load path ({repeats} run(s))", m.label());
        hp.push(hotpress_bed::<D>(case, h_wall(m), repeats)?);
    }
    let (_, start, end0) = &hp[0];
    let deck = bed_case::deck::<D>(case, start, end0, modes, opts)?;
    deck.write(dir).with_context(|| format!("writing the deck in {}", dir.display()))?;
    eprintln!(
        "{name}: running liggghts in {} (dt {:.3e} s, {} motion steps)",
        dir.display(),
        deck.stages.timestep_s,
        deck.stages.move_steps
    );
    let lg = run::run_deck(&binary, dir)?;
    let axis = D - 1;
    let (b, t) = (2 * axis, 2 * axis + 1);
    let mut reports = Vec::new();
    for (i, &m) in modes.iter().enumerate() {
        let (run_h, _, end) = &hp[i];
        let suffix = if i == 0 {
            String::new()
        } else {
            format!("_{}", m.label().replace('-', "_"))
        };
        let rd = |what: &str| dump::read_last(&dir.join(format!("{what}{suffix}.dump")));
        let (atoms, pairs, walls) = (rd("atoms")?, rd("pairs")?, rd("walls")?);
        let mat = &end.system.materials[0];
        let cx = ReadContext {
            dimension: D,
            n_walls: 2 * D,
            youngs_pa: mat.youngs_modulus_pa,
            poisson: mat.poisson_ratio,
            conductivity: m.conductivities(mat.conductivity_w_per_mk).0,
            bottom_m: end.wall_coordinate(b, &end.loads[b]),
            top_m: end.wall_coordinate(t, &end.loads[t]),
        };
        let (lstate, check) = bed_case::read_state(&atoms, &pairs, &walls, &cx)?;
        let hstate = bed_case::hotpress_state(end);
        let span = (case.t_hot_k - end.system.laws.t_ref_k).abs();
        let r_mean = end.radii().iter().sum::<f64>() / end.n_particles() as f64;
        let rows = compare(D, &hstate, &lstate, &check, span, r_mean, m);
        let (th, res) = if i == 0 {
            (lg.thermal.clone(), lg.thermal_residual)
        } else {
            (lg.thermal2.clone(), lg.thermal2_residual)
        };
        reports.push(BedModeReport {
            conduction: m,
            hotpress: run_h.clone(),
            liggghts_thermal: th,
            liggghts_thermal_residual: res,
            rows,
            law_check: check,
            hotpress_state: hstate,
            liggghts_state: lstate,
        });
    }
    Ok(BedCaseReport {
        case: name.into(),
        dimension: D,
        particles: start.n_particles(),
        strain: case.strain,
        seed: case.seed,
        timestep_s: deck.stages.timestep_s,
        tolerances: (deck.stages.mech_tolerance, deck.stages.thermal_tolerance),
        liggghts: lg,
        modes: reports,
    })
}

fn rel(a: f64, b: f64) -> f64 {
    (b - a).abs() / a.abs().max(1e-300)
}

/// The comparison rows of one mode (walls in hotpress order: low/high per axis).
pub fn compare(d: usize, h: &BedState, l: &BedState, check: &LawCheck, span: f64, r_mean: f64, mode: Conduction) -> Vec<CompareRow> {
    let mut rows = Vec::new();
    let mut push = |q: String, a: f64, b: f64, diff: f64, note: &str| {
        rows.push(CompareRow {
            quantity: q,
            hotpress: a,
            liggghts: b,
            difference: diff,
            note: note.into(),
        })
    };
    let names = crate::bed::wall_names(d);
    for (w, name) in names.iter().enumerate() {
        push(
            format!("{name} wall force (N)"),
            h.wall_force_n[w],
            l.wall_force_n[w],
            rel(h.wall_force_n[w], l.wall_force_n[w]),
            "relative",
        );
    }
    let (b, t) = (2 * (d - 1), 2 * (d - 1) + 1);
    push(
        "heat in at the top wall (W)".into(),
        -h.wall_heat_w[t],
        -l.wall_heat_w[t],
        rel(h.wall_heat_w[t], l.wall_heat_w[t]),
        "relative",
    );
    push(
        "heat out at the bottom wall (W)".into(),
        h.wall_heat_w[b],
        l.wall_heat_w[b],
        rel(h.wall_heat_w[b], l.wall_heat_w[b]),
        "relative",
    );
    push(
        "load-bearing pair contacts".into(),
        h.contacts as f64,
        l.contacts as f64,
        rel(h.contacts as f64, l.contacts as f64),
        "relative",
    );
    push(
        "rattlers".into(),
        h.rattlers as f64,
        l.rattlers as f64,
        rel(h.rattlers.max(1) as f64, l.rattlers as f64),
        "fewer than D + 1 load-bearing contacts, pruned (same rule for both)",
    );
    push(
        "coordination number".into(),
        h.coordination,
        l.coordination,
        rel(h.coordination, l.coordination),
        "pairs and walls per non-rattler",
    );
    push(
        "mean contact force (N)".into(),
        h.mean_force_n,
        l.mean_force_n,
        rel(h.mean_force_n, l.mean_force_n),
        "relative",
    );
    let se = (h.beta_se.powi(2) + l.beta_se.powi(2)).sqrt();
    push(
        "beta of P(f), f >= 1 (ML)".into(),
        h.beta,
        l.beta,
        (l.beta - h.beta).abs() / se.max(1e-300),
        &format!("difference in combined standard errors ({:.3} / {:.3})", h.beta_se, l.beta_se),
    );
    push(
        "mean temperature of non-rattlers (K)".into(),
        h.mean_temperature_k,
        l.mean_temperature_k,
        (h.mean_temperature_k - l.mean_temperature_k).abs() / span,
        "|dT| / (T_top - T_bottom)",
    );
    let worst = h
        .slab_temperature_k
        .iter()
        .zip(&l.slab_temperature_k)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    push(
        "temperature profile, worst of 10 slabs (K)".into(),
        h.slab_temperature_k.get(5).copied().unwrap_or(f64::NAN),
        l.slab_temperature_k.get(5).copied().unwrap_or(f64::NAN),
        worst / span,
        "max |dT| / span over horizontal slabs (values: 6th slab from the bottom)",
    );
    let disp = h
        .positions
        .iter()
        .zip(&l.positions)
        .map(|(p, q)| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt())
        .sum::<f64>()
        / h.positions.len().max(1) as f64;
    push(
        "mean distance between the codes' particle positions (m)".into(),
        0.0,
        disp,
        disp / r_mean,
        "/ mean radius: how far the two equilibria are apart",
    );
    push(
        "LIGGGHTS contacts vs elastic Hertz (eq 2.4), median".into(),
        f64::NAN,
        f64::NAN,
        check.hertz_median,
        &format!(
            "relative, on LIGGGHTS's own geometry; worst {:.1e} over {} contacts above 1e-3 <F>",
            check.hertz_worst, check.contacts_checked
        ),
    );
    push(
        format!("LIGGGHTS contacts vs the derived conduction law ({}), median", mode.label()),
        f64::NAN,
        f64::NAN,
        check.conduction_median,
        &format!("relative, Q / (dT hc) - 1 per contact; worst {:.1e}", check.conduction_worst),
    );
    rows
}

/// The report in Markdown.
pub fn markdown(r: &BedCaseReport) -> String {
    use std::fmt::Write as _;
    let mut s = format!(
        "# {} ({}D, {} particles, deposit seed {}, stroke {}) vs LIGGGHTS 3.8\n\n",
        r.case, r.dimension, r.particles, r.seed, r.strain
    );
    let l = &r.liggghts;
    for m in &r.modes {
        let _ = writeln!(
            s,
            "## conduction {} (hotpress h_w = {:e})\n\n| quantity | hotpress | LIGGGHTS | difference | note |\n|---|---|---|---|---|",
            m.conduction.label(),
            m.hotpress.h_wall
        );
        for row in &m.rows {
            let _ = writeln!(
                s,
                "| {} | {:.6e} | {:.6e} | {:.2e} | {} |",
                row.quantity, row.hotpress, row.liggghts, row.difference, row.note
            );
        }
        let _ = writeln!(
            s,
            "\n| stage | LIGGGHTS timesteps | LIGGGHTS loop time (s) |\n|---|---|---|\n| wall motion | {} | {:.2} |\n\
             | mechanical equilibrium (residual {:?}) | {} | {:.2} |\n| thermal steady state (residual {:?}) | {} | {:.2} |",
            l.moving.steps,
            l.moving.loop_s,
            l.mech_residual,
            l.mechanical.steps,
            l.mechanical.loop_s,
            m.liggghts_thermal_residual,
            m.liggghts_thermal.steps,
            m.liggghts_thermal.loop_s
        );
        let hp = &m.hotpress;
        let _ = writeln!(
            s,
            "\nhotpress: {} increments, {} FIRE + {} Newton iterations, median {:.3} s wall (min {:.3}, max {:.3}), {:.3} s CPU, jammed {}.  \n\
             LIGGGHTS: dt {:.3e} s; process (all modes) {:.1} s wall, {:.1} s CPU.  \nRatio LIGGGHTS / hotpress: **{:.1}x** in CPU time, {:.1}x in wall time (loop time over median).\n",
            hp.increments,
            hp.fire_iterations,
            hp.newton_iterations,
            hp.median_s,
            hp.min_s,
            hp.max_s,
            hp.cpu_s,
            hp.jammed,
            r.timestep_s,
            l.process_s,
            l.process_cpu_s,
            m.cpu_ratio(l),
            m.ratio(l)
        );
    }
    s
}
