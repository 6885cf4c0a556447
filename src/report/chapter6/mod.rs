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
// the protocol, for the examples that trace one case (examples/cube_protocol.rs)
pub use cases::{cube_side, next_strain, wall_temperature};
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
    /// Packings (deposition seeds 1..=cube_seeds) of the cube pair: the 3D
    /// question is answered seed by seed, as the 2D one.
    pub cube_seeds: u64,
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
            cube_seeds: 3,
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
    let read = || -> Result<Vec<Outcome>> {
        let text = std::fs::read_to_string(&data).with_context(|| format!("reading {}", data.display()))?;
        serde_json::from_str(&text).with_context(|| format!("{} is not this report's data", data.display()))
    };
    let all: Vec<Outcome> = if o.reanalyse {
        read().context("--reanalyse")?
    } else {
        // `--only` replaces its cases in an earlier run's data and keeps the
        // others, so that one case can be run again (the cube at another
        // size) and the page still shows every case
        let earlier = if !o.only.is_empty() && data.exists() {
            read().context("--only")?
        } else {
            Vec::new()
        };
        let list = cases::list(o);
        let done = run_cases(
            &list,
            |finished| {
                // write as we go: a long report leaves partial results
                let all = merge(&earlier, finished);
                crate::atomic_write::write(&data, serde_json::to_string(&all)?.as_bytes())?;
                crate::atomic_write::write(&out.join("README.md"), tables::readme(&all, o, false).as_bytes())?;
                Ok(())
            },
            out,
        )?;
        merge(&earlier, &done)
    };
    figures::draw(out, &all)?;
    crate::atomic_write::write(&out.join("README.md"), tables::readme(&all, o, true).as_bytes())?;
    Ok(())
}

/// The earlier run's cases with those run now put in their place (the
/// cases new to it appended, in the list's order).
fn merge(earlier: &[Outcome], now: &[Outcome]) -> Vec<Outcome> {
    let mut all: Vec<Outcome> = earlier
        .iter()
        .map(|e| now.iter().find(|n| n.name == e.name).unwrap_or(e).clone())
        .collect();
    all.extend(now.iter().filter(|n| !earlier.iter().any(|e| e.name == n.name)).cloned());
    all
}

/// Runs the cases on as many threads as rayon has (each case on its own
/// thread, so that its CPU time is its own), calling `progress` with the
/// finished ones, in the list's order, after each.
fn run_cases(list: &[cases::Case], progress: impl Fn(&[Outcome]) -> Result<()> + Sync, out: &Path) -> Result<Vec<Outcome>> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Mutex;
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Outcome>>> = Mutex::new(vec![None; list.len()]);
    let failure: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    let threads = rayon::current_num_threads().clamp(1, list.len().max(1));
    // cases side by side take the cores: no kernels on the pool too, whose
    // CPU would be charged to whichever case waits for it (parallel.rs)
    let _serial = (threads > 1).then(|| crate::parallel::Restore::set(false));
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                if k >= list.len() || failure.lock().unwrap().is_some() {
                    return;
                }
                eprintln!("chapter6: [{}/{}] {} ...", k + 1, list.len(), list[k].name);
                let r = cases::run(&list[k], out).and_then(|outcome| {
                    eprintln!(
                        "chapter6: [{}/{}] {} done: {}, {:.1} s CPU",
                        k + 1,
                        list.len(),
                        outcome.name,
                        outcome
                            .jam
                            .map_or("not jammed".to_string(), |j| format!("jammed at {:.1}%", 100.0 * j)),
                        outcome.cpu_s
                    );
                    // held while `progress` writes, so two cases never write at once
                    let mut res = results.lock().unwrap();
                    res[k] = Some(outcome);
                    let finished: Vec<Outcome> = res.iter().flatten().cloned().collect();
                    progress(&finished)
                });
                if let Err(e) = r {
                    failure.lock().unwrap().get_or_insert(e.context(format!("case {}", list[k].name)));
                    return;
                }
            });
        }
    });
    if let Some(e) = failure.into_inner().unwrap() {
        return Err(e);
    }
    Ok(results.into_inner().unwrap().into_iter().flatten().collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn named(name: &str, cpu_s: f64) -> Outcome {
        Outcome {
            name: name.into(),
            dim: 2,
            t_hot: T_REF,
            seed: 1,
            particles: 10,
            phi0: 0.7,
            steps: Vec::new(),
            jam: None,
            cpu_s,
            wall_s: 0.0,
            max_residual: (0.0, 0.0),
            error: None,
        }
    }

    #[test]
    fn only_replaces_its_cases_and_keeps_the_others_in_place() {
        let earlier = [named("a", 1.0), named("cube3d_athermal", 1.0), named("c", 1.0)];
        let now = [named("cube3d_athermal", 2.0), named("cube3d_493K", 2.0)];
        let all = merge(&earlier, &now);
        let names: Vec<&str> = all.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names, ["a", "cube3d_athermal", "c", "cube3d_493K"]);
        // the case run now is the one kept, not the earlier run's
        assert_eq!(all[1].cpu_s, 2.0);
        assert_eq!(all[0].cpu_s, 1.0);
        assert_eq!(merge(&[], &now).len(), 2);
    }
}
