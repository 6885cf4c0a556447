//! `hotpress peer liggghts`: the same case in LIGGGHTS 3.8 and in hotpress, measured in one run.

use anyhow::Result;
use clap::{Args, Subcommand};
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
    /// Cap on LIGGGHTS timesteps per stage.
    #[arg(long, default_value_t = 20_000_000)]
    pub max_steps: u64,
    /// Stop the mechanical stage at max |f_i| / F_wall below this.
    #[arg(long, default_value_t = 1e-6)]
    pub mech_tolerance: f64,
    /// Stop the thermal stage at max |q_i| / Q_wall below this.
    #[arg(long, default_value_t = 1e-5)]
    pub thermal_tolerance: f64,
    /// hotpress repeats for its median.
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Modes {
    Calibrated,
    AsIs,
    Both,
}

pub fn run(args: PeerArgs) -> Result<()> {
    let Peer::Liggghts(a) = args.peer;
    for (name, v) in [("mech-tolerance", a.mech_tolerance), ("thermal-tolerance", a.thermal_tolerance)] {
        if !(v > 0.0 && v < 1.0) {
            anyhow::bail!("invalid {name}: {v} (allowed: 0 < tolerance < 1)");
        }
    }
    if a.max_steps == 0 || a.repeats == 0 {
        anyhow::bail!("invalid max-steps/repeats: must be at least 1");
    }
    let modes = match a.modes {
        Modes::Calibrated => vec![Conduction::Calibrated],
        Modes::AsIs => vec![Conduction::AsIs],
        Modes::Both => vec![Conduction::Calibrated, Conduction::AsIs],
    };
    let defaults = PeerOptions::default();
    let opts = PeerOptions {
        modes,
        run: ChainRunOptions {
            max_steps: a.max_steps,
            mech_tolerance: a.mech_tolerance,
            thermal_tolerance: a.thermal_tolerance,
            ..defaults.run
        },
        hotpress_repeats: a.repeats,
    };
    let rep = peer::run_case(a.case, &a.out, &opts)?;
    print!("{}", peer::markdown(&rep));
    Ok(())
}
