//! `riedel sim`.

use anyhow::Result;
use clap::Args;

use super::Global;

/// Arguments of `riedel sim`.
#[derive(Debug, Args)]
pub struct SimArgs {}

/// Run `riedel sim`.
pub fn run(_args: SimArgs, _g: Global) -> Result<()> {
    anyhow::bail!("`riedel sim` is not built yet")
}
