//! `hotpress report` (not built yet).

#[derive(clap::Args)]
pub struct ReportArgs {}

pub fn run(_args: ReportArgs) -> anyhow::Result<()> {
    anyhow::bail!("hotpress report is not implemented yet")
}
