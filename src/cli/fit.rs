//! `riedel fit`.

use anyhow::Result;
use clap::Args;

use super::Global;

/// Arguments of `riedel fit`.
#[derive(Debug, Args)]
pub struct FitArgs {}

/// Run `riedel fit`.
pub fn run(_args: FitArgs, _g: Global) -> Result<()> {
    anyhow::bail!("`riedel fit` is not built yet")
}
