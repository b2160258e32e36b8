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
/// Folder of user-digitised laboratory points (one `*.toml` sidecar per export).
pub const DIGITISED_DIR: &str = "datasets/digitised";

/// The default dataset list under `root`: Table 2 (built in, named `table2`), the DEM-generated
/// points when present, and every digitiser sidecar in `datasets/digitised/`.
pub fn default_datasets(root: &Path) -> Result<Vec<PathBuf>> {
    let mut v = vec![PathBuf::from(TABLE2_NAME)];
    let g = root.join(GENERATED);
    if g.exists() {
        v.push(g);
    }
    let d = root.join(DIGITISED_DIR);
    if d.is_dir() {
        let mut tomls: Vec<PathBuf> = fs::read_dir(&d)
            .with_context(|| format!("cannot list {}", d.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        tomls.sort();
        v.extend(tomls);
    }
    Ok(v)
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

/// Load and concatenate several dataset files.
pub fn load_all(paths: &[PathBuf]) -> Result<EchelonSet> {
    let mut set = EchelonSet::default();
    for p in paths {
        set.extend(load_one(p)?);
    }
    Ok(set)
}
