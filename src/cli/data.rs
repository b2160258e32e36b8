//! Reading dataset files for the subcommands: tidy CSVs and WebPlotDigitizer sidecars.

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::dataset::{
    DigitizerSidecar, EchelonSet, TABLE2_NAME, parse_csv, parse_digitizer, table2,
};

/// The shipped DEM table (the paper's Table 2) as a file of the repository; the same table is
/// built into the binary as `table2` ([`crate::dataset::TABLE2_CSV`]).
pub const TABLE2: &str = "datasets/dem_donze2021_table2.csv";
/// Points the embedded DEM adds, when present.
pub const GENERATED: &str = "datasets/dem_generated.csv";
/// The bodies' DEM points (`scripts/bodies.sh`; issue 24), tested against the refit by the
/// report, never fitted by default.
pub const BODIES: &str = "datasets/dem_bodies.csv";
/// Folder of user-digitised laboratory points (one `*.toml` sidecar per export).
pub const DIGITISED_DIR: &str = "datasets/digitised";
/// Laboratory points shipped from their sources (values printed in the cited papers), when
/// present.
pub const LABORATORY: &str = "datasets/laboratory.csv";

/// The default dataset list of a refit under `root`: Table 2 (built in, named `table2`) and the
/// shipped laboratory points when present. Nothing else joins a default fit: the embedded
/// DEM's points (`datasets/dem_generated.csv`) and digitised series (`datasets/digitised/`)
/// are fitted only when named with `--data` (the DEM's because its resolution ladder does not
/// converge, docs/results.md; a user's digitisation because a file dropped in a folder must not
/// change every later fit silently). The callers print the list.
pub fn default_datasets(root: &Path) -> Result<Vec<PathBuf>> {
    let mut v = vec![PathBuf::from(TABLE2_NAME)];
    let lab = root.join(LABORATORY);
    if lab.exists() {
        v.push(lab);
    }
    Ok(v)
}

/// The digitiser sidecars in `root/datasets/digitised/`, sorted (listed, not fitted, by
/// default).
pub fn digitised_sidecars(root: &Path) -> Result<Vec<PathBuf>> {
    let d = root.join(DIGITISED_DIR);
    if !d.is_dir() {
        return Ok(Vec::new());
    }
    let mut tomls: Vec<PathBuf> = fs::read_dir(&d)
        .with_context(|| format!("cannot list {}", d.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    tomls.sort();
    Ok(tomls)
}

/// Load one dataset file: `table2` is the paper's Table 2 built into the binary (a file of that
/// name is read as `./table2`), a `.toml` is a WebPlotDigitizer sidecar naming its CSV, anything
/// else a tidy CSV.
pub fn load_one(path: &Path) -> Result<EchelonSet> {
    if path.as_os_str() == TABLE2_NAME {
        return Ok(table2());
    }
    let name = path.display().to_string();
    if path.extension().is_some_and(|x| x == "toml") {
        let text = fs::read_to_string(path).with_context(|| format!("cannot read {name}"))?;
        let side = DigitizerSidecar::from_toml(&text, &name)?;
        let csv_path = path.parent().unwrap_or(Path::new(".")).join(&side.csv);
        let csv_name = csv_path.display().to_string();
        let bytes = fs::read(&csv_path)
            .with_context(|| format!("cannot read {csv_name} (named by {name})"))?;
        Ok(parse_digitizer(&bytes, &csv_name, &side, &name)?)
    } else {
        let bytes = fs::read(path).with_context(|| format!("cannot read {name}"))?;
        Ok(parse_csv(&bytes, &name)?)
    }
}

/// Load and concatenate several dataset files; each origin reads `NAME (N points)`, so that a
/// fit's `datasets` and every table built on it say what it rests on.
pub fn load_all(paths: &[PathBuf]) -> Result<EchelonSet> {
    let mut set = EchelonSet::default();
    for p in paths {
        let mut one = load_one(p)?;
        let n = one.len();
        one.origins = one
            .origins
            .iter()
            .map(|o| format!("{o} ({n} points)"))
            .collect();
        set.extend(one);
    }
    Ok(set)
}
