//! `hotpress report chapter6 --out DIR`: the 2D beds of chapter 6 and the
//! 3D cube the dissertation names as future work. Writes figures, the
//! cases' data (cases.json) and a README.md: the cases, beta and the heat
//! exponent along the stroke, and the dissertation's statements beside
//! what we measure.
//!
//! Protocol (docs/beds.md): ballistic deposition with rolling, then the top
//! wall moves down in increments (4% steps to 8%, 1% steps to 12%, then
//! 0.5% steps), each relaxed by the trust-region minimisation of the Hertz
//! energy and solved by Newton to 1e-10. A frictionless deposit is floppy
//! until it jams (~15-16% for the primary bed), so the statistics are taken
//! past jamming: beta grows steeply with the distance from jamming, so two
//! cases are compared at the same top-wall stress (and, for the
//! dissertation's own comparisons, also at the same strain). The hot wall's
//! temperature ramps with the stroke and is held from 8% on; heat flows from
//! the first jammed increment (an unjammed one conducts nothing).

mod cases;
mod figures;
mod outcome;
mod statements;
mod tables;

use anyhow::{Context, Result};
use outcome::Outcome;
use std::path::Path;

/// What the report runs.
#[derive(Debug, Clone)]
pub struct Options {
    /// Only the primary pair (athermal, 493 K), one seed, no cube.
    pub quick: bool,
    /// Packings (deposition seeds 1..=seeds) of the primary pair: the
    /// scatter between packings is the uncertainty that decides whether
    /// two single-packing cases differ.
    pub seeds: u64,
    /// Spheres in the 3D cube (0: no cube).
    pub cube: usize,
    /// Do not run: read DIR/cases.json of an earlier run and write the
    /// tables and figures again.
    pub reanalyse: bool,
    /// Run only the cases whose names start with one of these (empty: all).
    pub only: Vec<String>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            quick: false,
            seeds: 3,
            cube: 2000,
            reanalyse: false,
            only: Vec::new(),
        }
    }
}

pub(crate) const T_REF: f64 = 293.0;
/// Compaction past the detected jamming at which a case stops.
pub(crate) const PAST_JAMMING: f64 = 0.025;

pub fn run(out: &Path, o: &Options) -> Result<()> {
    std::fs::create_dir_all(out)?;
    let data = out.join("cases.json");
    let all: Vec<Outcome> = if o.reanalyse {
        let text = std::fs::read_to_string(&data).with_context(|| format!("--reanalyse: reading {}", data.display()))?;
        serde_json::from_str(&text).with_context(|| format!("--reanalyse: {} is not this report's data", data.display()))?
    } else {
        let mut all = Vec::new();
        for c in cases::list(o) {
            all.push(cases::run(&c, out)?);
            // write as we go: a long report leaves partial results
            crate::atomic_write::write(&data, serde_json::to_string(&all)?.as_bytes())?;
            crate::atomic_write::write(&out.join("README.md"), tables::readme(&all, o, false).as_bytes())?;
        }
        all
    };
    figures::draw(out, &all)?;
    crate::atomic_write::write(&out.join("README.md"), tables::readme(&all, o, true).as_bytes())?;
    Ok(())
}
