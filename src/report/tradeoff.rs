//! `hotpress report tradeoff` (not built yet).

use std::path::Path;

pub fn run(_out: &Path) -> anyhow::Result<()> {
    anyhow::bail!("report tradeoff is not implemented yet")
}
