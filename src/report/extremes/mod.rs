//! `hotpress report extremes`: the model pushed to its edges (issue 8), one
//! family per file: the chain, the bed (2D and 3D), the continuum rod, the
//! coupled chain (multiscale) and the FMU path (the chain and rod FMUs
//! through the coupler's importer). Every cell either converges and passes
//! the balance checks, converges with a validity warning, or is refused with
//! an error that names the cause. No cell may panic or hang: every solve has
//! iteration and step-cutting limits, and a cell that panics is recorded as
//! `Panicked` (a bug) instead of taking the report down.

pub mod bed;
pub mod chain;
pub mod coupled;
pub mod fmu;
pub mod rod;

use crate::laws::ExpansionLaw;
use anyhow::Result;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

pub use chain::{imbalance, run_cell};

/// Balances must hold to this, relative to the largest force and heat flow
/// of the state: Newton's scaled tolerance is 1e-10, and sums of a few
/// contacts of either sign lose a few digits more.
pub const BALANCE_TOLERANCE: f64 = 1e-8;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    Chain,
    Bed,
    Rod,
    Coupled,
    Fmu,
}

impl Family {
    pub fn title(self) -> &'static str {
        match self {
            Family::Chain => "chain (src/chain)",
            Family::Bed => "bed (src/bed, 2D and 3D)",
            Family::Rod => "continuum rod (src/continuum)",
            Family::Coupled => "coupled chain (src/multiscale, in-process components)",
            Family::Fmu => "FMU path (target/fmu FMUs through the coupler's importer)",
        }
    }
}

/// One cell of the matrix.
#[derive(Debug, Clone, Serialize)]
pub struct Cell {
    pub family: Family,
    /// What is solved, beyond the columns (packing, materials, load-path stage).
    pub case: String,
    pub material: String,
    pub n: usize,
    pub radius_m: f64,
    pub eps: f64,
    pub dt_k: f64,
    pub h_w: f64,
    pub expansion: ExpansionLaw,
    pub outcome: Outcome,
    pub iterations: usize,
    pub time_s: f64,
    pub worst_residual: f64,
    /// Warning or error text.
    pub message: String,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Outcome {
    /// Converged, balances hold, no warning.
    Converged,
    /// Converged, balances hold, with a validity warning.
    Flagged,
    /// Refused with an error naming the cause.
    Refused,
    /// Converged but a balance check failed or an output is not finite: a bug.
    Unbalanced,
    /// The solve panicked: a bug.
    Panicked,
    /// Not run: a prerequisite is missing (the FMUs are not packed).
    Skipped,
}

impl Cell {
    #[allow(clippy::too_many_arguments)]
    pub fn new(family: Family, case: impl Into<String>, material: &str, n: usize, radius_m: f64, eps: f64, dt_k: f64, h_w: f64) -> Self {
        Cell {
            family,
            case: case.into(),
            material: material.into(),
            n,
            radius_m,
            eps,
            dt_k,
            h_w,
            expansion: ExpansionLaw::Linear,
            outcome: Outcome::Refused,
            iterations: 0,
            time_s: 0.0,
            worst_residual: f64::NAN,
            message: String::new(),
        }
    }

    /// Classifies a converged state from its worst relative imbalance
    /// (infinite when an output is not finite) and its validity warnings.
    pub fn classify(&mut self, imbalance: f64, warnings: &[String]) {
        self.outcome = if imbalance.is_nan() || imbalance > BALANCE_TOLERANCE {
            self.message = format!("imbalance {imbalance:.3e}");
            if !warnings.is_empty() {
                self.message = format!("{}; {}", self.message, warnings.join("; "));
            }
            Outcome::Unbalanced
        } else if !warnings.is_empty() {
            self.message = warnings.join("; ");
            Outcome::Flagged
        } else {
            Outcome::Converged
        };
    }

    pub fn refuse(&mut self, e: impl std::fmt::Display) {
        self.outcome = Outcome::Refused;
        self.message = e.to_string();
    }
    /// `refuse`, naming the physical cause when the cell is the cooling case
    /// of docs/extremes/ambiguous.md: one wall |dT| below T_ref through
    /// conducting walls and a stroke below the mean shrinkage of a closed
    /// chain's linear profile, alpha |dT| / 2 (`alpha` of `material`), where
    /// no steady state has loaded contacts. The solver's message names the
    /// step, residuals and particle; this names why.
    pub fn refuse_cooled(&mut self, e: impl std::fmt::Display, alpha: f64) {
        self.refuse(e);
        let shrink = alpha * -self.dt_k / 2.0;
        // the chain names this cause itself (Error::NoSteadyState); the FMU
        // and coupled paths may carry only the solver's residuals
        let named = self.message.contains("no steady state with loaded contacts");
        if !named && self.dt_k < 0.0 && self.h_w > 0.0 && self.eps > 0.0 && self.eps < shrink {
            self.message = format!(
                "{} [cause: the cooled particles shrink by about alpha (-dT) / 2 = {shrink:.2e} > eps = {:e}: \
                 no steady state with loaded contacts (ambiguous.md)]",
                self.message, self.eps
            );
        }
    }
}

/// Runs `f` on `cell`, timing it; a panic becomes `Outcome::Panicked` with its message.
pub fn guarded(mut cell: Cell, f: impl FnOnce(&mut Cell)) -> Cell {
    let t0 = Instant::now();
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut c = cell.clone();
        f(&mut c);
        c
    }));
    match r {
        Ok(c) => cell = c,
        Err(p) => {
            cell.outcome = Outcome::Panicked;
            cell.message = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "panic".into());
        }
    }
    cell.time_s = t0.elapsed().as_secs_f64();
    cell
}

/// Relative difference, absolute below `floor`.
pub fn rel_diff(a: f64, b: f64, floor: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(floor)
}

/// The size of a matrix: the reduced one runs in CI (seconds), the full one in the report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Size {
    Reduced,
    Full,
}

/// Every family's matrix (the FMU family is skipped when `fmu_dir` has no FMUs).
pub fn all(size: Size, fmu_dir: &Path) -> Vec<(Family, Vec<Cell>, f64)> {
    let mut out = Vec::new();
    let mut time = |family: Family, f: &dyn Fn() -> Vec<Cell>| {
        let t0 = Instant::now();
        let cells = f();
        out.push((family, cells, t0.elapsed().as_secs_f64()));
    };
    time(Family::Chain, &|| chain::matrix(size));
    time(Family::Bed, &|| bed::matrix(size));
    time(Family::Rod, &|| rod::matrix(size));
    time(Family::Coupled, &|| coupled::matrix(size));
    time(Family::Fmu, &|| fmu::matrix(size, fmu_dir));
    out
}

fn count(cells: &[Cell], o: Outcome) -> usize {
    cells.iter().filter(|c| c.outcome == o).count()
}

fn summary_line(cells: &[Cell]) -> String {
    format!(
        "{} cells: {} converged, {} flagged, {} refused, {} unbalanced, {} panicked, {} skipped",
        cells.len(),
        count(cells, Outcome::Converged),
        count(cells, Outcome::Flagged),
        count(cells, Outcome::Refused),
        count(cells, Outcome::Unbalanced),
        count(cells, Outcome::Panicked),
        count(cells, Outcome::Skipped)
    )
}

/// The markdown table of one family.
pub fn table(cells: &[Cell]) -> String {
    let mut md = String::from(
        "| case | material | N | R (m) | eps | dT (K) | h_w | expansion | outcome | Newton it. | time (s) | worst scaled residual | message |\n\
         |---|---|---:|---:|---:|---:|---:|---|---|---:|---:|---:|---|\n",
    );
    for c in cells {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:e} | {:e} | {} | {:e} | {:?} | {:?} | {} | {:.2e} | {:.1e} | {} |",
            c.case,
            c.material,
            c.n,
            c.radius_m,
            c.eps,
            c.dt_k,
            c.h_w,
            c.expansion,
            c.outcome,
            c.iterations,
            c.time_s,
            c.worst_residual,
            c.message.replace('|', "/").replace('\n', " ")
        );
    }
    md
}

/// Writes docs/extremes/README.md (summary, timings) and one page per family
/// (`chain.md`, `bed.md`, ...) plus `cells.json`, every file atomically.
pub fn run(out: &Path) -> Result<()> {
    let fmu_dir = Path::new("target/fmu");
    let t0 = Instant::now();
    let families = all(Size::Full, fmu_dir);
    let total_s = t0.elapsed().as_secs_f64();
    let threads = rayon::current_num_threads();
    let mut md = String::from(include_str!("intro.md"));
    writeln!(
        md,
        "\n## Summary (generated)\n\nFull matrix, {total_s:.1} s wall time on this machine ({threads} rayon threads; wall time, not CPU: the machine may be shared).\n\n| family | page | cells | converged | flagged | refused | unbalanced | panicked | skipped | wall time (s) |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"
    )?;
    for (f, cells, t) in &families {
        let page = format!("{f:?}").to_lowercase();
        writeln!(
            md,
            "| {} | [{page}.md]({page}.md) | {} | {} | {} | {} | {} | {} | {} | {t:.2} |",
            f.title(),
            cells.len(),
            count(cells, Outcome::Converged),
            count(cells, Outcome::Flagged),
            count(cells, Outcome::Refused),
            count(cells, Outcome::Unbalanced),
            count(cells, Outcome::Panicked),
            count(cells, Outcome::Skipped),
        )?;
        let mut page_md = format!(
            "# The extremes matrix: {}\n\nGenerated by `hotpress report extremes --out docs/extremes`; see [README.md](README.md) for what the outcomes mean and what hotpress returns where the physics is ambiguous.\n\n{}.\n\n",
            f.title(),
            summary_line(cells)
        );
        page_md.push_str(&table(cells));
        crate::atomic_write::write(&out.join(format!("{page}.md")), page_md.as_bytes())?;
    }
    md.push_str(include_str!("ambiguous.md"));
    let all_cells: Vec<&Cell> = families.iter().flat_map(|(_, c, _)| c).collect();
    crate::atomic_write::write(&out.join("cells.json"), serde_json::to_string_pretty(&all_cells)?.as_bytes())?;
    crate::atomic_write::write(&out.join("README.md"), md.as_bytes())?;
    Ok(())
}
