//! `hotpress chain` (not built yet).

#[derive(clap::Args)]
pub struct ChainArgs {}

pub fn run(_args: ChainArgs) -> anyhow::Result<()> {
    anyhow::bail!("hotpress chain is not implemented yet")
}
