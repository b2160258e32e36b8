//! `riedel thickness`.

use anyhow::Result;
use clap::Args;

use super::Global;

/// Arguments of `riedel thickness`.
#[derive(Debug, Args)]
pub struct ThicknessArgs {}

/// Run `riedel thickness`.
pub fn run(_args: ThicknessArgs, _g: Global) -> Result<()> {
    anyhow::bail!("`riedel thickness` is not built yet")
}
