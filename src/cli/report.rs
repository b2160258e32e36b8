//! `riedel report`.

use anyhow::Result;
use clap::Args;

use super::Global;

/// Arguments of `riedel report`.
#[derive(Debug, Args)]
pub struct ReportArgs {}

/// Run `riedel report`.
pub fn run(_args: ReportArgs, _g: Global) -> Result<()> {
    anyhow::bail!("`riedel report` is not built yet")
}
