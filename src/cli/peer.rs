//! `hotpress peer liggghts`: the same case in LIGGGHTS 3.8 and in hotpress, measured in one run.

use anyhow::Result;
use clap::{Args, Subcommand};
use hotpress::peer::bed_case::BedRunOptions;
use hotpress::peer::chain_case::ChainRunOptions;
use hotpress::peer::{self, law::Conduction, PeerCase, PeerOptions};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct PeerArgs {
    #[command(subcommand)]
    pub peer: Peer,
}

#[derive(Subcommand, Debug)]
pub enum Peer {
    /// LIGGGHTS 3.8 (Debian package `liggghts`, installed with apt-get if missing).
    Liggghts(LiggghtsArgs),
}

#[derive(Args, Debug)]
pub struct LiggghtsArgs {
    #[arg(long, value_enum)]
    pub case: PeerCase,
    /// Directory for decks, dumps, logs and report.{json,md}.
    #[arg(long)]
    pub out: PathBuf,
    /// Conduction modes to run: calibrated (laws coincide), as-is, or both.
    #[arg(long, value_enum, default_value_t = Modes::Both)]
    pub modes: Modes,
    /// Cap on LIGGGHTS timesteps per stage (default 2e7 for chains, 1e6 for beds).
    #[arg(long)]
    pub max_steps: Option<u64>,
    /// Stop the mechanical stage at max |f_i| / F_scale below this (F_scale: the wall
    /// force of a chain, the mean contact force of a bed; default 1e-6 chains, 1e-5 beds).
    #[arg(long)]
    pub mech_tolerance: Option<f64>,
    /// Stop the thermal stage at max |q_i| / Q below this (Q: heat through; default 1e-5).
    #[arg(long)]
    pub thermal_tolerance: Option<f64>,
    /// hotpress repeats for its median (default 5).
    #[arg(long)]
    pub repeats: Option<usize>,
    /// Stroke of the top wall of a bed, a fraction of the bed height (default 0.18 bed2077, 0.27 bed3d: a little past where each jams).
    #[arg(long)]
    pub strain: Option<f64>,
    /// Seed of a bed's deposit (default 1, the deposit of issue 9's cases):
    /// the spread of the comparison over deposits (docs/peers.md).
    #[arg(long)]
    pub seed: Option<u64>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Modes {
    Calibrated,
    AsIs,
    Both,
}

pub fn run(args: PeerArgs) -> Result<()> {
    let Peer::Liggghts(a) = args.peer;
    let bed = a.case.is_bed();
    let mech_tolerance = a.mech_tolerance.unwrap_or(if bed { 1e-5 } else { 1e-6 });
    let thermal_tolerance = a.thermal_tolerance.unwrap_or(1e-5);
    let max_steps = a.max_steps.unwrap_or(if bed { 1_000_000 } else { 20_000_000 });
    let repeats = a.repeats.unwrap_or(if bed { hotpress::peer::BED_HOTPRESS_REPEATS } else { 5 });
    for (name, v) in [("mech-tolerance", mech_tolerance), ("thermal-tolerance", thermal_tolerance)] {
        if !(v > 0.0 && v < 1.0) {
            anyhow::bail!("invalid {name}: {v} (allowed: 0 < tolerance < 1)");
        }
    }
    if max_steps == 0 || repeats == 0 {
        anyhow::bail!("invalid max-steps/repeats: must be at least 1");
    }
    if a.seed.is_some() && !bed {
        anyhow::bail!(
            "invalid seed for {}: the chain cases are not deposited (--seed is for bed cases)",
            a.case.name()
        );
    }
    if a.strain.is_some() && !bed {
        anyhow::bail!(
            "invalid strain for {}: the chain cases have eps = 0.02 (--strain is for bed cases)",
            a.case.name()
        );
    }
    let modes = match a.modes {
        Modes::Calibrated => vec![Conduction::Calibrated],
        Modes::AsIs => vec![Conduction::AsIs],
        Modes::Both => vec![Conduction::Calibrated, Conduction::AsIs],
    };
    if bed {
        let opts = BedRunOptions {
            mech_tolerance,
            thermal_tolerance,
            max_steps,
            ..BedRunOptions::default()
        };
        let rep = peer::run_bed_case(a.case, &a.out, &modes, &opts, repeats, a.strain, a.seed)?;
        print!("{}", peer::bed_report::markdown(&rep));
        return Ok(());
    }
    let defaults = PeerOptions::default();
    let opts = PeerOptions {
        modes,
        run: ChainRunOptions {
            max_steps,
            mech_tolerance,
            thermal_tolerance,
            ..defaults.run
        },
        hotpress_repeats: repeats,
    };
    let rep = peer::run_case(a.case, &a.out, &opts)?;
    print!("{}", peer::markdown(&rep));
    Ok(())
}
