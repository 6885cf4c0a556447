//! `hotpress sim` (not built yet).

#[derive(clap::Args)]
pub struct SimArgs {}

pub fn run(_args: SimArgs) -> anyhow::Result<()> {
    anyhow::bail!("hotpress sim is not implemented yet")
}
