//! `hotpress cosim` (not built yet).

#[derive(clap::Args)]
pub struct CosimArgs {}

pub fn run(_args: CosimArgs) -> anyhow::Result<()> {
    anyhow::bail!("hotpress cosim is not implemented yet")
}
