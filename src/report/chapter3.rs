//! `hotpress report chapter3` (not built yet).

use std::path::Path;

pub fn run(_out: &Path) -> anyhow::Result<()> {
    anyhow::bail!("report chapter3 is not implemented yet")
}
