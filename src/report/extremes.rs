//! `hotpress report extremes` (not built yet).

use std::path::Path;

pub fn run(_out: &Path) -> anyhow::Result<()> {
    anyhow::bail!("report extremes is not implemented yet")
}
