//! `riedel invert`.

use anyhow::Result;
use clap::Args;

use super::Global;

/// Arguments of `riedel invert`.
#[derive(Debug, Args)]
pub struct InvertArgs {}

/// Run `riedel invert`.
pub fn run(_args: InvertArgs, _g: Global) -> Result<()> {
    anyhow::bail!("`riedel invert` is not built yet")
}
