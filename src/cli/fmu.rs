//! `hotpress fmu` (not built yet).

#[derive(clap::Args)]
pub struct FmuArgs {}

pub fn run(_args: FmuArgs) -> anyhow::Result<()> {
    anyhow::bail!("hotpress fmu is not implemented yet")
}
