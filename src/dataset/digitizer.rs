//! Points digitised from published figures with WebPlotDigitizer.
//!
//! WebPlotDigitizer's CSV export holds x, y pairs, several series side by side: a first row of
//! series names (each spanning two columns), an optional row `X,Y,X,Y,…`, then ragged data rows.
//! A single-series export may have no header at all. A small TOML sidecar says which series is
//! which material and source and what the axes are:
//!
//! ```toml
//! csv = "fig8b_points.csv"          # the export, relative to this file
//! [axes]
//! x = "omega_deg"                   # or "omega_rad"
//! y = "s_over_t"
//! [[series]]
//! name = "Tchalenko 1970"           # the series name in the export's first row
//! source = "tchalenko1970"
//! material = "clay"
//! mode = "pss"                      # optional, default pss
//! mode_angle_deg = 0.0              # optional, default 0
//! method = "digitised"              # optional: digitised (default) or synthetic
//! note = "Fig. 8-b of Donzé et al." # optional
//! ```

use serde::Deserialize;

use super::{DatasetError, EchelonSet, Material, Method, Mode, Record};

/// Axis quantity of the x column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum XAxis {
    /// Twist angle in degrees.
    OmegaDeg,
    /// Twist angle in radians.
    OmegaRad,
}

/// Axis quantity of the y column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum YAxis {
    /// Spacing over thickness.
    SOverT,
}

/// The axes of the digitised figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DigitizerAxes {
    /// What x is.
    pub x: XAxis,
    /// What y is.
    pub y: YAxis,
}

/// One series of the export.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DigitizerSeries {
    /// Series name in the export's header (may be omitted for a headerless single-series export).
    #[serde(default)]
    pub name: Option<String>,
    /// Citation key.
    pub source: String,
    /// Material (`clay`, `sand`, `walnut`, `gypsum`, …).
    pub material: String,
    /// Loading mode, default `pss`.
    #[serde(default)]
    pub mode: Option<String>,
    /// Divergence/convergence angle [deg], default 0.
    #[serde(default)]
    pub mode_angle_deg: Option<f64>,
    /// `digitised` (default) or `synthetic`.
    #[serde(default)]
    pub method: Option<String>,
    /// Free text.
    #[serde(default)]
    pub note: Option<String>,
}

/// The sidecar TOML describing a WebPlotDigitizer export.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DigitizerSidecar {
    /// Path of the export, relative to the sidecar.
    pub csv: String,
    /// Axes of the figure.
    pub axes: DigitizerAxes,
    /// The series, by name.
    pub series: Vec<DigitizerSeries>,
}

impl DigitizerSidecar {
    /// Parse a sidecar from TOML text; `origin` names the file in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, DatasetError> {
        let s: Self = toml::from_str(text).map_err(|e| DatasetError::Sidecar {
            origin: origin.into(),
            message: e.to_string(),
        })?;
        if s.series.is_empty() {
            return Err(DatasetError::Sidecar {
                origin: origin.into(),
                message: "no [[series]] given".into(),
            });
        }
        Ok(s)
    }
}

/// Turn a WebPlotDigitizer export (`bytes`, named `origin`) into records, as described by `sidecar`
/// (named `sidecar_origin`). Every point is validated like a tidy-CSV row.
pub fn parse_digitizer(
    bytes: &[u8],
    origin: &str,
    sidecar: &DigitizerSidecar,
    sidecar_origin: &str,
) -> Result<EchelonSet, DatasetError> {
    let side_err = |m: String| DatasetError::Sidecar {
        origin: sidecar_origin.into(),
        message: m,
    };
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(bytes);
    let mut rows: Vec<Vec<String>> = Vec::new();
    for (i, r) in rdr.records().enumerate() {
        let r = r.map_err(|e| DatasetError::Csv {
            origin: origin.into(),
            message: format!("line {}: {e}", i + 1),
        })?;
        rows.push(r.iter().map(|c| c.trim().to_string()).collect());
    }
    let is_num = |s: &str| s.parse::<f64>().is_ok();
    let mut first_data = 0;
    let mut names: Vec<Option<String>> = Vec::new();
    if let Some(h) = rows.first() {
        if !h.iter().filter(|c| !c.is_empty()).all(|c| is_num(c)) {
            // Header row of series names, each spanning two columns.
            names = (0..h.len().div_ceil(2))
                .map(|k| h.get(2 * k).cloned().filter(|s| !s.is_empty()))
                .collect();
            first_data = 1;
            if let Some(h2) = rows.get(1) {
                if h2.iter().any(|c| c.eq_ignore_ascii_case("x")) {
                    first_data = 2;
                }
            }
        }
    }
    if rows.len() <= first_data {
        return Err(DatasetError::Empty {
            origin: origin.into(),
        });
    }
    let n_pairs = rows[first_data..]
        .iter()
        .map(|r| r.len().div_ceil(2))
        .max()
        .unwrap_or(0);
    let mut records = Vec::new();
    for (k, spec) in sidecar.series.iter().enumerate() {
        let col = match &spec.name {
            Some(n) if !names.is_empty() => names
                .iter()
                .position(|m| m.as_deref() == Some(n.as_str()))
                .ok_or_else(|| {
                    let found: Vec<_> = names.iter().flatten().cloned().collect();
                    side_err(format!(
                        "series `{n}` is not in {origin}; it has {}",
                        found.join(", ")
                    ))
                })?,
            _ if names.is_empty() && sidecar.series.len() == 1 => 0,
            None => {
                return Err(side_err(format!(
                    "series {} has no `name` but the export has several series",
                    k + 1
                )));
            }
            Some(n) => {
                return Err(side_err(format!(
                    "series `{n}` named but {origin} has no header row"
                )));
            }
        };
        if col >= n_pairs {
            return Err(side_err(format!(
                "series {} has no data columns in {origin}",
                k + 1
            )));
        }
        let label = spec
            .name
            .clone()
            .unwrap_or_else(|| format!("series {}", k + 1));
        let material = Material::parse(&spec.material).ok_or_else(|| {
            side_err(format!(
                "series `{label}`: material `{}` is not one of {}",
                spec.material,
                Material::NAMES.join(", ")
            ))
        })?;
        let mode = match &spec.mode {
            None => Mode::Pss,
            Some(m) => Mode::parse(m).ok_or_else(|| {
                side_err(format!(
                    "series `{label}`: mode `{m}` is not one of {}",
                    Mode::NAMES.join(", ")
                ))
            })?,
        };
        let method = match spec.method.as_deref() {
            None => Method::Digitised,
            Some(m) => match Method::parse(m) {
                Some(x @ (Method::Digitised | Method::Synthetic)) => x,
                _ => {
                    return Err(side_err(format!(
                        "series `{label}`: method `{m}` must be digitised or synthetic"
                    )));
                }
            },
        };
        let theta = spec.mode_angle_deg.unwrap_or(0.0);
        if !(0.0..90.0).contains(&theta) || (mode == Mode::Pss && theta != 0.0) {
            return Err(side_err(format!(
                "series `{label}`: mode_angle_deg = {theta} must be in [0, 90), 0 for pss"
            )));
        }
        for (i, row) in rows.iter().enumerate().skip(first_data) {
            let (xs, ys) = (
                row.get(2 * col).map(String::as_str).unwrap_or(""),
                row.get(2 * col + 1).map(String::as_str).unwrap_or(""),
            );
            if xs.is_empty() && ys.is_empty() {
                continue;
            }
            let bad = |column: &str, value: &str, reason: &str| DatasetError::BadValue {
                origin: origin.into(),
                line: i + 1,
                column: format!("{column} of series `{label}`"),
                value: value.into(),
                reason: reason.into(),
            };
            let num = |column: &str, v: &str| -> Result<f64, DatasetError> {
                let x: f64 = v.parse().map_err(|_| bad(column, v, "is not a number"))?;
                if !x.is_finite() {
                    return Err(bad(column, v, "is not finite"));
                }
                Ok(x)
            };
            let x = num("x", xs)?;
            let y = num("y", ys)?;
            let omega = match sidecar.axes.x {
                XAxis::OmegaDeg => x.to_radians(),
                XAxis::OmegaRad => x,
            };
            if !(omega > 0.0 && omega < std::f64::consts::FRAC_PI_2) {
                return Err(bad("x", xs, "must be a twist angle in (0°, 90°)"));
            }
            if y <= 0.0 {
                return Err(bad("y", ys, "must be S/T > 0"));
            }
            records.push(Record {
                id: format!("{label}#{}", i + 1 - first_data),
                source: spec.source.clone(),
                material,
                method,
                mode,
                mode_angle: theta.to_radians(),
                thickness: None,
                spacing: None,
                length_unit: None,
                s_over_t: y,
                omega,
                omega_sd: None,
                s_over_t_sd: None,
                note: spec.note.clone().unwrap_or_default(),
            });
        }
    }
    if records.is_empty() {
        return Err(DatasetError::Empty {
            origin: origin.into(),
        });
    }
    Ok(EchelonSet {
        records,
        origins: vec![origin.to_string()],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    // A SYNTHETIC fixture made up for this test: not data from any publication.
    const EXPORT: &str = "Synthetic clay,,Synthetic sand,\nX,Y,X,Y\n20,1.2,30,2.5\n35,2.9,,\n";
    const SIDE: &str = r#"
csv = "export.csv"
[axes]
x = "omega_deg"
y = "s_over_t"
[[series]]
name = "Synthetic sand"
source = "synthetic_fixture"
material = "sand"
method = "synthetic"
[[series]]
name = "Synthetic clay"
source = "synthetic_fixture"
material = "clay"
method = "synthetic"
note = "made up for a unit test"
"#;

    #[test]
    fn reads_several_series_side_by_side() {
        let side = DigitizerSidecar::from_toml(SIDE, "s.toml").unwrap();
        let set = parse_digitizer(EXPORT.as_bytes(), "export.csv", &side, "s.toml").unwrap();
        assert_eq!(set.len(), 3);
        assert_eq!(set.records[0].material, Material::Sand);
        assert!((set.records[0].omega - 30f64.to_radians()).abs() < 1e-15);
        assert_eq!(
            set.records
                .iter()
                .filter(|r| r.material == Material::Clay)
                .count(),
            2
        );
        assert!(set.records.iter().all(|r| r.method == Method::Synthetic));
    }

    #[test]
    fn headerless_single_series_in_radians() {
        let side = DigitizerSidecar::from_toml(
            "csv='a.csv'\n[axes]\nx='omega_rad'\ny='s_over_t'\n[[series]]\nsource='s'\nmaterial='gypsum'\n",
            "s.toml",
        )
        .unwrap();
        let set = parse_digitizer(b"0.5,2.0\n0.6,2.2\n", "a.csv", &side, "s.toml").unwrap();
        assert_eq!(set.len(), 2);
        assert_eq!(set.records[1].omega, 0.6);
        assert_eq!(set.records[0].method, Method::Digitised);
    }

    #[test]
    fn bad_points_and_sidecars_are_named() {
        let side = DigitizerSidecar::from_toml(SIDE, "s.toml").unwrap();
        let e = parse_digitizer(
            b"Synthetic clay,,Synthetic sand,\n20,1.2,95,2\n",
            "export.csv",
            &side,
            "s.toml",
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "export.csv line 2, column `x of series `Synthetic sand``: value `95` must be a twist angle in (0°, 90°)"
        );
        let e = parse_digitizer(b"Other,,\n20,1.2\n", "export.csv", &side, "s.toml").unwrap_err();
        assert!(
            e.to_string()
                .contains("series `Synthetic sand` is not in export.csv"),
            "{e}"
        );
        let e = DigitizerSidecar::from_toml(
            "csv='a'\n[axes]\nx='degrees'\ny='s_over_t'\n[[series]]\nsource='s'\nmaterial='clay'\n",
            "s.toml",
        )
        .unwrap_err();
        assert!(e.to_string().starts_with("s.toml:"), "{e}");
    }
}
