//! `hotpress bench` (not built yet).

#[derive(clap::Args)]
pub struct BenchArgs {}

pub fn run(_args: BenchArgs) -> anyhow::Result<()> {
    anyhow::bail!("hotpress bench is not implemented yet")
}
