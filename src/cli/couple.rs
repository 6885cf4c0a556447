//! `hotpress couple` (not built yet).

#[derive(clap::Args)]
pub struct CoupleArgs {}

pub fn run(_args: CoupleArgs) -> anyhow::Result<()> {
    anyhow::bail!("hotpress couple is not implemented yet")
}
