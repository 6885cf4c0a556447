//! Side by side with LIGGGHTS 3.8 (issue 9): a deck writer from a hotpress
//! case, a reader for its dumps, the run driver, and the comparison of the
//! static states and of the time each code takes to reach them.
//!
//! Physics that differs is in `law`; the method is in docs/peers.md.

pub mod bed_case;
pub mod bed_report;
pub mod chain_case;
pub mod deck;
pub mod dump;
pub mod law;
pub mod run;

use crate::bench::{self, BenchRow};
use crate::chain::{self, ChainSolution, ChainSpec};
use crate::laws::ExpansionLaw;
use crate::load_path::PathOptions;
use crate::Material;
use anyhow::{bail, Context, Result};
use chain_case::{ChainRunOptions, CompareRow, LiggghtsChainState};
use law::Conduction;
use run::LiggghtsRun;
use serde::Serialize;
use std::path::Path;

/// The cases of issue 9.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
pub enum PeerCase {
    /// 10 SS304 spheres, R 3.175 mm, eps 0.02, 293 -> 593 K (physics.md sec 3).
    Chain10,
    /// The same with 1000 spheres.
    Chain1000,
    /// The 2077-particle 2D bed of chapter 6, top wall at 493 K, alpha = 0.
    Bed2077,
    /// A 3D bed of 2000 spheres (R 3-5 mm), top wall at 493 K, alpha = 0.
    Bed3d,
}

impl PeerCase {
    pub fn is_bed(self) -> bool {
        matches!(self, PeerCase::Bed2077 | PeerCase::Bed3d)
    }

    pub fn name(self) -> &'static str {
        match self {
            PeerCase::Chain10 => "chain10",
            PeerCase::Chain1000 => "chain1000",
            PeerCase::Bed2077 => "bed2077",
            PeerCase::Bed3d => "bed3d",
        }
    }
}

/// The chain cases' load: eps 0.02, left wall 293 K, right wall 593 K.
pub const CHAIN_STRAIN: f64 = 0.02;
pub const CHAIN_T_LEFT: f64 = 293.0;
pub const CHAIN_T_RIGHT: f64 = 593.0;

/// The chain spec of a case, with or without thermal expansion.
pub fn chain_spec(n: usize, expansion: ExpansionLaw, h_wall: f64) -> ChainSpec {
    let mut s = ChainSpec::new(Material::ss304(), n, 3.175e-3);
    s.expansion = expansion;
    s.h_wall_left = h_wall;
    s.h_wall_right = h_wall;
    s
}

/// hotpress on the same chain: the solution and its timing (median of `repeats`).
pub fn hotpress_chain(spec: &ChainSpec, repeats: usize) -> Result<(bench::Timing, ChainSolution)> {
    let opts = PathOptions::default();
    let (t, sol) = bench::time(repeats, || {
        chain::solve(spec.clone(), CHAIN_STRAIN, CHAIN_T_LEFT, CHAIN_T_RIGHT, &opts)
    });
    Ok((t, sol.context("hotpress chain solve")?))
}

/// One LIGGGHTS run of a case and its comparison with hotpress.
#[derive(Debug, Clone, Serialize)]
pub struct ModeReport {
    pub conduction: Conduction,
    /// h_w hotpress used for this comparison.
    pub hotpress_h_wall: f64,
    pub hotpress_median_s: f64,
    pub hotpress_min_s: f64,
    pub hotpress_max_s: f64,
    pub hotpress_cpu_s: f64,
    pub hotpress_newton_iterations: usize,
    pub hotpress_load_steps: usize,
    pub liggghts: LiggghtsRun,
    pub timestep_s: f64,
    /// (mechanical, thermal) stopping tolerances.
    pub tolerances: (f64, f64),
    pub rows: Vec<CompareRow>,
    pub state: LiggghtsChainState,
}

impl ModeReport {
    /// LIGGGHTS loop time to the static state over hotpress's median.
    pub fn ratio(&self) -> f64 {
        self.liggghts.stages_s() / self.hotpress_median_s
    }

    /// LIGGGHTS process CPU time over hotpress's median CPU time (start-up included
    /// for LIGGGHTS: about 0.05 s): the fair figure on a shared machine.
    /// None when hotpress's CPU time is below the clock's resolution (a few ms).
    pub fn cpu_ratio(&self) -> Option<f64> {
        (self.hotpress_cpu_s >= 5e-3).then(|| self.liggghts.process_cpu_s / self.hotpress_cpu_s)
    }
}

/// Everything one case produced.
#[derive(Debug, Clone, Serialize)]
pub struct CaseReport {
    pub case: PeerCase,
    pub particles: usize,
    pub modes: Vec<ModeReport>,
    /// What thermal expansion changes, which LIGGGHTS cannot represent.
    pub expansion_rows: Vec<CompareRow>,
}

/// Options of a peer run.
#[derive(Debug, Clone, PartialEq)]
pub struct PeerOptions {
    pub modes: Vec<Conduction>,
    pub run: ChainRunOptions,
    pub hotpress_repeats: usize,
}

impl Default for PeerOptions {
    fn default() -> Self {
        PeerOptions {
            modes: vec![Conduction::Calibrated, Conduction::AsIs],
            run: ChainRunOptions::default(),
            hotpress_repeats: 5,
        }
    }
}

/// Runs a case: hotpress, then LIGGGHTS for each conduction mode, in `out/<case>/<mode>/`.
pub fn run_case(case: PeerCase, out: &Path, opts: &PeerOptions) -> Result<CaseReport> {
    let n = match case {
        PeerCase::Chain10 => 10,
        PeerCase::Chain1000 => 1000,
        PeerCase::Bed2077 | PeerCase::Bed3d => bail!("case {}: a bed, run it with peer::run_bed_case", case.name()),
    };
    let binary = run::ensure_installed()?;
    let mut modes = Vec::new();
    for &mode in &opts.modes {
        // the laws coincide only with a perfectly conducting wall surface (h_w -> inf)
        let h_w = match mode {
            Conduction::Calibrated => f64::INFINITY,
            Conduction::AsIs => 1e7,
        };
        let spec = chain_spec(n, ExpansionLaw::None, h_w);
        let (timing, sol) = hotpress_chain(&spec, opts.hotpress_repeats)?;
        let deck = chain_case::deck(&spec, CHAIN_STRAIN, CHAIN_T_LEFT, CHAIN_T_RIGHT, &sol, mode, &opts.run)?;
        let dir = out.join(case.name()).join(mode.label());
        deck.write(&dir).with_context(|| format!("writing the deck in {}", dir.display()))?;
        eprintln!(
            "{} {}: running liggghts in {} (dt {:.3e} s)",
            case.name(),
            mode.label(),
            dir.display(),
            deck.stages.timestep_s
        );
        let lg = run::run_deck(&binary, &dir)?;
        let atoms = dump::read_last(&dir.join("atoms.dump"))?;
        let pairs = dump::read_last(&dir.join("pairs.dump"))?;
        let walls = dump::read_last(&dir.join("walls.dump"))?;
        let state = chain_case::read_state(&atoms, &pairs, &walls)?;
        let rows = chain_case::compare(&spec, &sol, &state, mode, CHAIN_T_LEFT, CHAIN_T_RIGHT);
        modes.push(ModeReport {
            conduction: mode,
            hotpress_h_wall: h_w,
            hotpress_median_s: timing.median_s,
            hotpress_min_s: timing.min_s,
            hotpress_max_s: timing.max_s,
            hotpress_cpu_s: timing.cpu_median_s,
            hotpress_newton_iterations: sol.newton_iterations,
            hotpress_load_steps: sol.load_steps,
            liggghts: lg,
            timestep_s: deck.stages.timestep_s,
            tolerances: (deck.stages.mech_tolerance, deck.stages.thermal_tolerance),
            rows,
            state,
        });
    }
    let expansion_rows = expansion_rows(n)?;
    let report = CaseReport {
        case,
        particles: n,
        modes,
        expansion_rows,
    };
    let dir = out.join(case.name());
    crate::atomic_write::write(&dir.join("report.json"), serde_json::to_string_pretty(&report)?.as_bytes())?;
    crate::atomic_write::write(&dir.join("report.md"), markdown(&report).as_bytes())?;
    Ok(report)
}

/// Ledger rows of a bed case: hotpress's load path against LIGGGHTS's time to
/// the same static state (motion + damping + heat), one row per conduction mode.
pub fn bed_bench_rows(rep: &bed_report::BedCaseReport) -> Vec<BenchRow> {
    let l = &rep.liggghts;
    rep.modes
        .iter()
        .map(|m| BenchRow {
            case: format!("peer liggghts {} ({})", rep.case, m.conduction.label()),
            size: rep.particles,
            median_s: m.hotpress.median_s,
            min_s: m.hotpress.min_s,
            max_s: m.hotpress.max_s,
            cpu_median_s: m.hotpress.cpu_s,
            peak_memory_bytes: bench::memory::peak_rss_bytes(),
            iterations: m.hotpress.newton_iterations,
            baseline: format!(
                "LIGGGHTS 3.8 to the same static state: {:.1} s loop, {:.1} s CPU of the process ({} + {} + {} steps), same run; ratio in CPU time (wall-time ratio {:.1})",
                m.liggghts_loop_s(l),
                l.process_cpu_s,
                l.moving.steps,
                l.mechanical.steps,
                m.liggghts_thermal.steps,
                m.ratio(l)
            ),
            ratio: Some(m.cpu_ratio(l)),
            note: format!(
                "stroke {}, alpha = 0; {} FIRE iterations; equilibria differ (compare statistics: docs/peers.md)",
                rep.strain, m.hotpress.fire_iterations
            ),
        })
        .collect()
}

/// Default stroke of the bed cases: 18 % for the 2077 bed, the stroke of
/// examples/scenes/bed_2077_hot.toml (the bed jams only past ~16 %:
/// docs/beds.md), a little past jamming, and 27 % for the 3D bed, chosen
/// when its deposit jammed at 25 % (bench/peers/liggghts/bed3d_jamming_scan.toml);
/// the deposit since 2026-12-20 (every sphere at rest, 9429ca4) jams at
/// 20 %, so 27 % is ~7 % past (docs/peers.md): both end with a static
/// state with load to compare.
pub fn default_bed_strain(case: PeerCase) -> f64 {
    match case {
        PeerCase::Bed3d => 0.27,
        _ => 0.18,
    }
}

/// Runs a bed case in `out/<case>/` and writes report.{json,md} there.
pub fn run_bed_case(
    case: PeerCase,
    out: &Path,
    modes: &[Conduction],
    opts: &bed_case::BedRunOptions,
    repeats: usize,
    strain: Option<f64>,
    seed: Option<u64>,
) -> Result<bed_report::BedCaseReport> {
    let eps = strain.unwrap_or_else(|| default_bed_strain(case));
    if !(eps > 0.0 && eps < 0.5) {
        bail!("invalid strain: {eps} (allowed: 0 < strain < 0.5)");
    }
    let dir = out.join(case.name());
    let with_seed = |c: bed_case::BedCase| bed_case::BedCase {
        seed: seed.unwrap_or(c.seed),
        ..c
    };
    let rep = match case {
        PeerCase::Bed2077 => {
            bed_report::run_bed::<2>(case.name(), &with_seed(bed_case::BedCase::bed2077(eps)), &dir, modes, opts, repeats)?
        }
        PeerCase::Bed3d => bed_report::run_bed::<3>(case.name(), &with_seed(bed_case::BedCase::bed3d(eps)), &dir, modes, opts, repeats)?,
        _ => bail!("case {} is a chain: run it with peer::run_case", case.name()),
    };
    std::fs::write(dir.join("report.json"), serde_json::to_string_pretty(&rep)?)?;
    std::fs::write(dir.join("report.md"), bed_report::markdown(&rep))?;
    Ok(rep)
}

/// hotpress with and without thermal expansion (linear, SS304 alpha): the
/// difference is what a code without expansion of particles misses.
pub fn expansion_rows(n: usize) -> Result<Vec<CompareRow>> {
    let (_, none) = hotpress_chain(&chain_spec(n, ExpansionLaw::None, 1e7), 1)?;
    let (_, lin) = hotpress_chain(&chain_spec(n, ExpansionLaw::Linear, 1e7), 1)?;
    let r = |q: &str, a: f64, b: f64| CompareRow {
        quantity: q.into(),
        hotpress: b,
        liggghts: a,
        difference: (b - a) / a,
        note: "hotpress: linear expansion; liggghts column: alpha = 0 (all LIGGGHTS can do)".into(),
    };
    Ok(vec![
        r("right wall force (N)", none.right_force_n, lin.right_force_n),
        r("heat flow (W)", none.heat_flow_w, lin.heat_flow_w),
    ])
}

/// The tables of a case report in Markdown.
pub fn markdown(r: &CaseReport) -> String {
    use std::fmt::Write as _;
    let mut s = format!("# {} ({} particles) vs LIGGGHTS 3.8\n\n", r.case.name(), r.particles);
    for m in &r.modes {
        let _ = writeln!(
            s,
            "## conduction {} (hotpress h_w = {:e})\n",
            m.conduction.label(),
            m.hotpress_h_wall
        );
        let _ = writeln!(s, "| quantity | hotpress | LIGGGHTS | difference | note |\n|---|---|---|---|---|");
        for row in &m.rows {
            let _ = writeln!(
                s,
                "| {} | {:.6e} | {:.6e} | {:.2e} | {} |",
                row.quantity, row.hotpress, row.liggghts, row.difference, row.note
            );
        }
        let l = &m.liggghts;
        let _ = writeln!(s, "\n| stage | LIGGGHTS timesteps | LIGGGHTS loop time (s) |\n|---|---|---|");
        for (name, st, tol) in [
            ("wall motion", &l.moving, None),
            ("mechanical equilibrium", &l.mechanical, Some(m.tolerances.0)),
            ("thermal steady state", &l.thermal, Some(m.tolerances.1)),
        ] {
            let extra = tol.and_then(|t| st.extrapolated_steps_to(t)).map_or(String::new(), |e| {
                format!(
                    " (cap reached: {e:.3e} more steps, {:.0} s more, extrapolated from its residual decay)",
                    e * st.per_step_s()
                )
            });
            let _ = writeln!(s, "| {name} | {}{extra} | {:.4} |", st.steps, st.loop_s);
        }
        let _ = writeln!(
            s,
            "\nLIGGGHTS: dt {:.3e} s, residuals at stop: force {:?}, heat {:?}; loop {:.4} s, process {:.4} s wall, {:.4} s CPU.  \nhotpress: {} Newton iterations, {} load steps, median {:.3e} s wall (min {:.3e}, max {:.3e}), {:.3e} s CPU.  \nRatio LIGGGHTS / hotpress: **{:.0}x** wall (loop time over median), {} CPU.\n",
            m.timestep_s,
            l.mech_residual,
            l.thermal_residual,
            l.stages_s(),
            l.process_s,
            l.process_cpu_s,
            m.hotpress_newton_iterations,
            m.hotpress_load_steps,
            m.hotpress_median_s,
            m.hotpress_min_s,
            m.hotpress_max_s,
            m.hotpress_cpu_s,
            m.ratio(),
            m.cpu_ratio().map_or("n/a (hotpress below the CPU clock's resolution)".to_string(), |r| format!("**{r:.0}x**"))
        );
    }
    let _ = writeln!(s, "## thermal expansion (LIGGGHTS cannot expand particles)\n\n| quantity | alpha = 0 | linear expansion | change |\n|---|---|---|---|");
    for row in &r.expansion_rows {
        let _ = writeln!(
            s,
            "| {} | {:.6e} | {:.6e} | {:+.3} |",
            row.quantity, row.liggghts, row.hotpress, row.difference
        );
    }
    s
}

/// hotpress's runs of a bed case for its median time. A bed's path takes
/// ~0.6 s since the FIRE and projection kernels of 2026-12-25, and one run
/// of it on the shared VM took 0.63-0.98 s for the same 3828 FIRE
/// iterations; five runs cost seconds beside LIGGGHTS's minute and their
/// median held at 0.603 s with one of them at 0.884 s (docs/peers.md).
pub const BED_HOTPRESS_REPEATS: usize = 5;

/// Rows for the performance ledger (`hotpress bench`): one per mode of each
/// case, hotpress's timing with LIGGGHTS's time to the same static state as
/// the baseline. Runs LIGGGHTS (installing it if missing): minutes for chain1000.
pub fn bench_rows(cases: &[PeerCase], out: &Path, opts: &PeerOptions) -> Result<Vec<BenchRow>> {
    let mut rows = Vec::new();
    for &c in cases {
        if c.is_bed() {
            let rep = run_bed_case(
                c,
                out,
                &opts.modes,
                &bed_case::BedRunOptions::default(),
                BED_HOTPRESS_REPEATS,
                None,
                None,
            )?;
            rows.extend(bed_bench_rows(&rep));
            continue;
        }
        let rep = run_case(c, out, opts)?;
        for m in &rep.modes {
            rows.push(BenchRow {
                case: format!("peer liggghts {} ({})", c.name(), m.conduction.label()),
                size: rep.particles,
                median_s: m.hotpress_median_s,
                min_s: m.hotpress_min_s,
                max_s: m.hotpress_max_s,
                cpu_median_s: m.hotpress_cpu_s,
                peak_memory_bytes: None,
                iterations: m.hotpress_newton_iterations,
                baseline: format!(
                    "LIGGGHTS 3.8 to the same static state: {:.3} s loop, {:.3} s CPU ({} + {} + {} steps), same run",
                    m.liggghts.stages_s(),
                    m.liggghts.process_cpu_s,
                    m.liggghts.moving.steps,
                    m.liggghts.mechanical.steps,
                    m.liggghts.thermal.steps
                ),
                ratio: Some(m.ratio()),
                note: format!(
                    "alpha = 0; worst relative difference of the static state {:.1e}",
                    m.rows.iter().map(|r| r.difference).fold(0.0, f64::max)
                ),
            });
        }
    }
    Ok(rows)
}
