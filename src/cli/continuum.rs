//! `hotpress continuum` (not built yet).

#[derive(clap::Args)]
pub struct ContinuumArgs {}

pub fn run(_args: ContinuumArgs) -> anyhow::Result<()> {
    anyhow::bail!("hotpress continuum is not implemented yet")
}
