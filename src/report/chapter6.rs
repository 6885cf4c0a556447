//! `hotpress report chapter6` (not built yet).

use std::path::Path;

pub fn run(_out: &Path) -> anyhow::Result<()> {
    anyhow::bail!("report chapter6 is not implemented yet")
}
