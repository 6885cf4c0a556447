//! `hotpress report NAME --out DIR`: reproduce a chapter's figures and numbers.

use std::path::PathBuf;

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum ReportName {
    /// Chapter 3: the 1D chain (figures 3.3-3.10).
    Chapter3,
    /// Chapters 4-5: continuum against particles.
    Continuum,
    /// Chapter 6: 2D (and 3D) beds.
    Chapter6,
    /// Coupled vs full chain: speed against accuracy.
    Tradeoff,
    /// The extremes matrix.
    Extremes,
}

#[derive(clap::Args)]
pub struct ReportArgs {
    pub name: ReportName,
    /// Output folder (created).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(a: ReportArgs) -> anyhow::Result<()> {
    std::fs::create_dir_all(&a.out)?;
    use hotpress::report;
    match a.name {
        ReportName::Chapter3 => report::chapter3::run(&a.out),
        ReportName::Continuum => report::continuum::run(&a.out),
        ReportName::Chapter6 => report::chapter6::run(&a.out),
        ReportName::Tradeoff => report::tradeoff::run(&a.out),
        ReportName::Extremes => report::extremes::run(&a.out),
    }
}
