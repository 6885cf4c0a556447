//! `hotpress bed` (not built yet).

#[derive(clap::Args)]
pub struct BedArgs {}

pub fn run(_args: BedArgs) -> anyhow::Result<()> {
    anyhow::bail!("hotpress bed is not implemented yet")
}
