//! The `hotpress` command line. Each subcommand lives in `src/cli/<name>.rs`
//! with its own clap `Args` and a `run` function; this file only dispatches.

use clap::{Parser, Subcommand};

mod cli;

#[derive(Parser)]
#[command(
    name = "hotpress",
    version,
    about = "Granular beds pressed and heated at once: particles, continuum, FMI"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve a 1D chain of spheres between two walls (chapter 3).
    Chain(cli::chain::ChainArgs),
    /// Solve the 1D thermoelastic continuum rod (chapters 4-5).
    Continuum(cli::continuum::ContinuumArgs),
    /// Fit the optimum thermal expansion of the continuum to the chain (section 4.6).
    FitAlpha(cli::fit_alpha::FitAlphaArgs),
    /// Solve a 2D or 3D bed from a scene file (chapter 6).
    Bed(cli::bed::BedArgs),
    /// Build FMUs (the chain and rod FMUs, or one for a scene).
    Fmu(cli::fmu::FmuArgs),
    /// Simulate any co-simulation FMU (FMI 2.0 or 3.0), like `fmpy simulate`.
    Sim(cli::sim::SimArgs),
    /// Run a system of FMUs described in a TOML file.
    Cosim(cli::cosim::CosimArgs),
    /// Particles near the walls, continuum elsewhere, coupled through FMI.
    Couple(cli::couple::CoupleArgs),
    /// Reproduce the dissertation's figures and tables.
    Report(cli::report::ReportArgs),
    /// Run the benchmarks and print one table.
    Bench(cli::bench::BenchArgs),
    /// The same case in a peer DEM code (LIGGGHTS), side by side with hotpress.
    Peer(cli::peer::PeerArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Chain(a) => cli::chain::run(a),
        Command::Continuum(a) => cli::continuum::run(a),
        Command::FitAlpha(a) => cli::fit_alpha::run(a),
        Command::Bed(a) => cli::bed::run(a),
        Command::Fmu(a) => cli::fmu::run(a),
        Command::Sim(a) => cli::sim::run(a),
        Command::Cosim(a) => cli::cosim::run(a),
        Command::Couple(a) => cli::couple::run(a),
        Command::Report(a) => cli::report::run(a),
        Command::Bench(a) => cli::bench::run(a),
        Command::Peer(a) => cli::peer::run(a),
    };
    if let Err(e) = result {
        // One clear line on stderr, non-zero exit (design.md).
        let chain: Vec<String> = e.chain().map(|c| c.to_string()).collect();
        eprintln!("error: {}", chain.join(": "));
        std::process::exit(1);
    }
}
