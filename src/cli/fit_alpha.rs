//! `hotpress fit-alpha` (not built yet).

#[derive(clap::Args)]
pub struct FitAlphaArgs {}

pub fn run(_args: FitAlphaArgs) -> anyhow::Result<()> {
    anyhow::bail!("hotpress fit-alpha is not implemented yet")
}
