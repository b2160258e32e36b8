//! The tidy dataset of en-echelon measurements: one row per (ω, S/T) point with its source,
//! material, method and loading mode.
//!
//! # Schema (CSV columns; names carry their unit)
//! | column | type | required | meaning |
//! |---|---|---|---|
//! | `id` | text | no | label of the point (e.g. the paper's test ID) |
//! | `source` | text | yes | citation key (e.g. `donze2021_table2`) |
//! | `material` | enum | yes | `dem`, `clay`, `sand`, `walnut`, `gypsum`, `plexiglas`, `other` |
//! | `method` | enum | yes | `table`, `digitised`, `simulated`, `synthetic` |
//! | `mode` | enum | yes | `pss`, `transtension`, `transpression` |
//! | `mode_angle_deg` | number | no | divergence/convergence angle θ [deg], in [0, 90); empty means 0, allowed only for `pss` |
//! | `thickness` | number | with `spacing` | layer thickness T, in `length_unit` |
//! | `spacing` | number | with `thickness` | fracture spacing S, in `length_unit` |
//! | `length_unit` | text | with `spacing` | unit of `thickness` and `spacing` (`m`, `km`, `mm`, `T_ref`, …) |
//! | `s_over_t` | number | unless `spacing`/`thickness` | S/T [1] |
//! | `omega_deg` | number | yes | twist angle ω [deg], in (0, 90) |
//! | `omega_sd_deg` | number | no | standard deviation of ω [deg], > 0 |
//! | `s_over_t_sd` | number | no | standard deviation of S/T [1], > 0 |
//! | `note` | text | no | free text |
//!
//! Each row needs either `s_over_t` or both `spacing` and `thickness` (with `length_unit`); when
//! both are present they must agree to 0.1 %.

mod digitizer;
mod load;

pub use digitizer::{DigitizerAxes, DigitizerSeries, DigitizerSidecar, parse_digitizer};
pub use load::{parse_csv, records_to_csv};

/// The paper's Table 2 (`datasets/dem_donze2021_table2.csv`), built into the binary so that a fit
/// works from any directory.
pub const TABLE2_CSV: &str = include_str!("../../datasets/dem_donze2021_table2.csv");

/// Name that selects the built-in [`TABLE2_CSV`] wherever a dataset file is expected
/// (`riedel fit --data table2`).
pub const TABLE2_NAME: &str = "table2";

/// Origin of the built-in Table 2 in a fit's `datasets` list.
pub const TABLE2_ORIGIN: &str = "table2, built in: datasets/dem_donze2021_table2.csv";

/// The paper's Table 2 as an [`EchelonSet`] with origin [`TABLE2_ORIGIN`].
pub fn table2() -> EchelonSet {
    parse_csv(TABLE2_CSV.as_bytes(), TABLE2_ORIGIN).expect("the built-in Table 2 parses")
}

use serde::{Deserialize, Serialize};

/// Material of the experiment that produced a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum Material {
    /// Discrete element model.
    Dem,
    /// Wet clay.
    Clay,
    /// Dry sand.
    Sand,
    /// Crushed walnut shells.
    Walnut,
    /// Gypsum.
    Gypsum,
    /// Plexiglas (PMMA).
    Plexiglas,
    /// Anything else (say what in `note`).
    Other,
}

/// How a point was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Read from a published table.
    Table,
    /// Digitised from a published figure.
    Digitised,
    /// Produced by this toolkit's DEM.
    Simulated,
    /// Made up for a test; never part of a scientific fit.
    Synthetic,
}

pub use crate::mode::Mode;

macro_rules! text_enum {
    ($t:ty { $($v:ident = $s:literal),* $(,)? }) => {
        impl $t {
            /// Every allowed spelling, in schema order.
            pub const NAMES: &'static [&'static str] = &[$($s),*];
            /// The CSV spelling.
            pub fn as_str(&self) -> &'static str {
                match self { $(Self::$v => $s),* }
            }
            /// Parse the CSV spelling (case-insensitive).
            pub fn parse(s: &str) -> Option<Self> {
                let l = s.trim().to_ascii_lowercase();
                match l.as_str() { $($s => Some(Self::$v),)* _ => None }
            }
        }
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }
    };
}
text_enum!(Material { Dem = "dem", Clay = "clay", Sand = "sand", Walnut = "walnut", Gypsum = "gypsum", Plexiglas = "plexiglas", Other = "other" });
text_enum!(Method { Table = "table", Digitised = "digitised", Simulated = "simulated", Synthetic = "synthetic" });

/// One validated measurement. Angles in radians.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Label of the point (may be empty).
    pub id: String,
    /// Citation key.
    pub source: String,
    /// Material.
    pub material: Material,
    /// How it was obtained.
    pub method: Method,
    /// Loading mode.
    pub mode: Mode,
    /// Divergence/convergence angle θ [rad].
    pub mode_angle: f64,
    /// Thickness T in `length_unit`, when given.
    pub thickness: Option<f64>,
    /// Spacing S in `length_unit`, when given.
    pub spacing: Option<f64>,
    /// Unit of `thickness` and `spacing`.
    pub length_unit: Option<String>,
    /// S/T [1] (given, or spacing / thickness).
    pub s_over_t: f64,
    /// Twist angle ω [rad].
    pub omega: f64,
    /// Standard deviation of ω [rad].
    pub omega_sd: Option<f64>,
    /// Standard deviation of S/T [1].
    pub s_over_t_sd: Option<f64>,
    /// Free text.
    pub note: String,
    /// Where a simulated point stands (resolution, box, body); all empty for a measured one.
    #[serde(default)]
    pub context: Context,
}

/// What a simulated point carries with it (`MODEL-NOTES`: "a DEM number carries its d/T and
/// its box with it"): the columns `diameters_across_t`, `box_length_over_t`, `body`,
/// `body_material`, `pi_t`, `pi_c` of the tidy schema, each optional.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Context {
    /// Mean particle diameters across the layer's thickness T [-].
    pub diameters_across_t: Option<f64>,
    /// Length of the box along the fault over T [-].
    pub box_length_over_t: Option<f64>,
    /// The planetary body the run stands for (its `[body]`), when it stands for one.
    pub body: Option<String>,
    /// The body material it stands for (an id of `datasets/materials.csv`).
    pub body_material: Option<String>,
    /// Π_t = ρ·g·T/σ_t of the run (the body's, which the box matches) [1].
    pub pi_t: Option<f64>,
    /// Π_c = ρ·g·T/UCS of the body's material [1] (the model's own is in the run's summary).
    pub pi_c: Option<f64>,
    /// The thickness of the body's layer the run stands for (its `[body]` thickness) [m].
    pub body_thickness_m: Option<f64>,
    /// The runs (realizations) the row's mean and sd are over [-]; `None` for a row that is
    /// not a DEM mean (or was written before the column).
    pub realizations: Option<usize>,
}

/// A set of records with the names of the files (or origins) they came from.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EchelonSet {
    /// The records, in file order.
    pub records: Vec<Record>,
    /// Origins (file names) in load order.
    pub origins: Vec<String>,
}

impl EchelonSet {
    /// Append another set.
    pub fn extend(&mut self, other: EchelonSet) {
        self.records.extend(other.records);
        self.origins.extend(other.origins);
    }

    /// Number of records.
    pub fn len(&self) -> usize {
        self.records.len()
    }

    /// Whether there are no records.
    pub fn is_empty(&self) -> bool {
        self.records.is_empty()
    }

    /// ω [rad] of every record.
    pub fn omegas(&self) -> Vec<f64> {
        self.records.iter().map(|r| r.omega).collect()
    }

    /// S/T [1] of every record.
    pub fn ratios(&self) -> Vec<f64> {
        self.records.iter().map(|r| r.s_over_t).collect()
    }
}

/// Errors of the dataset layer; each names the origin (file), the line, the column and the value.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum DatasetError {
    /// The file has no data rows.
    #[error("{origin}: the file has no data rows")]
    Empty {
        /// File name.
        origin: String,
    },
    /// A required column is absent.
    #[error("{origin}: missing column `{column}` ({why})")]
    MissingColumn {
        /// File name.
        origin: String,
        /// Column name.
        column: String,
        /// What needs it.
        why: String,
    },
    /// The header names a column the schema does not have.
    #[error("{origin}: unknown column `{column}`; the schema has {known}")]
    UnknownColumn {
        /// File name.
        origin: String,
        /// Column name.
        column: String,
        /// The schema's columns.
        known: String,
    },
    /// A cell holds an invalid value.
    #[error("{origin} line {line}, column `{column}`: value `{value}` {reason}")]
    BadValue {
        /// File name.
        origin: String,
        /// 1-based line in the file (the header is line 1).
        line: usize,
        /// Column name.
        column: String,
        /// The raw cell.
        value: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The CSV breaks the strict reader's rules (ragged row, duplicated column, not UTF-8).
    #[error(transparent)]
    Table(#[from] crate::table::TableError),
    /// The CSV itself could not be read.
    #[error("{origin}: cannot read CSV: {message}")]
    Csv {
        /// File name.
        origin: String,
        /// The reader's message.
        message: String,
    },
    /// The digitiser sidecar is invalid.
    #[error("{origin}: {message}")]
    Sidecar {
        /// File name.
        origin: String,
        /// What is wrong.
        message: String,
    },
}
