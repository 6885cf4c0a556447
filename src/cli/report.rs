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
    /// chapter6 only: the primary pair alone (athermal, 493 K), one seed, no 3D cube.
    #[arg(long)]
    pub quick: bool,
    /// chapter6 only: packings (deposition seeds) of the primary pair, 1-20.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=20))]
    pub seeds: u64,
    /// chapter6 only: spheres in the 3D cube, 0 (no cube) or 100-100000.
    #[arg(long, default_value_t = 2000)]
    pub cube: usize,
    /// chapter6 only: packings (deposition seeds) of the 3D cube pair, 1-20.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=20))]
    pub cube_seeds: u64,
    /// chapter6 only: do not run; write the page and figures again from OUT/cases.json.
    #[arg(long)]
    pub reanalyse: bool,
    /// chapter6 only: run only the cases whose names start with one of these (comma-separated); they replace their earlier results in OUT/cases.json and the other cases are kept.
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
}

pub fn run(a: ReportArgs) -> anyhow::Result<()> {
    std::fs::create_dir_all(&a.out)?;
    use hotpress::report;
    match a.name {
        ReportName::Chapter3 => report::chapter3::run(&a.out),
        ReportName::Continuum => report::continuum::run(&a.out),
        ReportName::Chapter6 => {
            if a.cube != 0 && !(100..=100_000).contains(&a.cube) {
                anyhow::bail!("--cube: {} spheres is outside the allowed range, 0 (no cube) or 100-100000", a.cube);
            }
            let o = report::chapter6::Options {
                quick: a.quick,
                seeds: a.seeds,
                cube: a.cube,
                cube_seeds: a.cube_seeds,
                reanalyse: a.reanalyse,
                only: a.only.clone(),
            };
            report::chapter6::run(&a.out, &o)
        }
        ReportName::Tradeoff => report::tradeoff::run(&a.out),
        ReportName::Extremes => report::extremes::run(&a.out),
    }
}
