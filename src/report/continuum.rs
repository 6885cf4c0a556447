//! `hotpress report continuum` (not built yet).

use std::path::Path;

pub fn run(_out: &Path) -> anyhow::Result<()> {
    anyhow::bail!("report continuum is not implemented yet")
}
