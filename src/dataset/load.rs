//! Loading and validating the tidy CSV.
//!
//! The strict reader ([`crate::table`]) reads the file as text (a ragged row, a duplicated
//! column, a header without data are errors); each cell is then parsed and validated here, so
//! that an error names the file, the line, the column and the value.

use std::collections::HashMap;

use super::{Context, DatasetError, EchelonSet, Material, Method, Mode, Record};

/// Columns of the schema, in output order.
pub const COLUMNS: &[&str] = &[
    "id",
    "source",
    "material",
    "method",
    "mode",
    "mode_angle_deg",
    "thickness",
    "spacing",
    "length_unit",
    "s_over_t",
    "omega_deg",
    "omega_sd_deg",
    "s_over_t_sd",
    "note",
    "diameters_across_t",
    "box_length_over_t",
    "body",
    "body_material",
    "pi_t",
    "pi_c",
    "body_thickness_m",
    "realizations",
];

const REQUIRED: &[&str] = &["source", "material", "method", "mode", "omega_deg"];

/// Parse a tidy dataset CSV (`bytes`), naming `origin` (its file name) in every error.
pub fn parse_csv(bytes: &[u8], origin: &str) -> Result<EchelonSet, DatasetError> {
    let text_rows = read_text_frame(bytes, origin)?;
    let (names, rows) = text_rows;
    if rows.is_empty() {
        return Err(DatasetError::Empty {
            origin: origin.into(),
        });
    }
    for n in &names {
        if !COLUMNS.contains(&n.as_str()) {
            return Err(DatasetError::UnknownColumn {
                origin: origin.into(),
                column: n.clone(),
                known: format!(
                    "{}{}",
                    COLUMNS.join(", "),
                    crate::table::did_you_mean(crate::table::nearest(n, COLUMNS.iter().copied()))
                ),
            });
        }
    }
    let idx: HashMap<&str, usize> = names
        .iter()
        .enumerate()
        .map(|(i, n)| (n.as_str(), i))
        .collect();
    for r in REQUIRED {
        if !idx.contains_key(r) {
            return Err(DatasetError::MissingColumn {
                origin: origin.into(),
                column: (*r).into(),
                why: format!(
                    "required{}",
                    crate::table::did_you_mean(crate::table::nearest(
                        r,
                        names.iter().map(String::as_str)
                    ))
                ),
            });
        }
    }
    let has_ratio = idx.contains_key("s_over_t");
    let has_geom = idx.contains_key("spacing") && idx.contains_key("thickness");
    if !has_ratio && !has_geom {
        let column = if idx.contains_key("spacing") {
            "thickness"
        } else {
            "s_over_t"
        };
        return Err(DatasetError::MissingColumn {
            origin: origin.into(),
            column: column.into(),
            why: "each row needs `s_over_t` or both `spacing` and `thickness`".into(),
        });
    }
    let mut records = Vec::with_capacity(rows.len());
    for (line, row) in rows.iter() {
        let cell = |c: &str| {
            idx.get(c)
                .and_then(|&i| row[i].as_deref())
                .map(str::trim)
                .filter(|s| !s.is_empty())
        };
        let ctx = Ctx {
            origin,
            line: *line,
        };
        records.push(parse_row(&ctx, &cell)?);
    }
    Ok(EchelonSet {
        records,
        origins: vec![origin.to_string()],
    })
}

/// Read a CSV into (header names, rows of optional text cells) with the strict reader
/// ([`crate::table`]): a ragged row, a duplicated or unnamed column is an error.
#[allow(clippy::type_complexity)]
fn read_text_frame(
    bytes: &[u8],
    origin: &str,
) -> Result<(Vec<String>, Vec<(usize, Vec<Option<String>>)>), DatasetError> {
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(DatasetError::Empty {
            origin: origin.into(),
        });
    }
    let t = crate::table::read_maybe_empty(bytes, origin, false)?;
    let rows = t
        .rows
        .into_iter()
        .map(|r| (r.line as usize, r.fields.into_iter().map(Some).collect()))
        .collect();
    Ok((t.headers, rows))
}

struct Ctx<'a> {
    origin: &'a str,
    line: usize,
}

impl Ctx<'_> {
    fn bad(&self, column: &str, value: &str, reason: impl Into<String>) -> DatasetError {
        DatasetError::BadValue {
            origin: self.origin.into(),
            line: self.line,
            column: column.into(),
            value: value.into(),
            reason: reason.into(),
        }
    }

    fn number(&self, column: &str, raw: &str) -> Result<f64, DatasetError> {
        let v: f64 = raw
            .parse()
            .map_err(|_| self.bad(column, raw, "is not a number"))?;
        if !v.is_finite() {
            return Err(self.bad(column, raw, "is not finite"));
        }
        Ok(v)
    }

    fn positive(&self, column: &str, raw: &str) -> Result<f64, DatasetError> {
        let v = self.number(column, raw)?;
        if v <= 0.0 {
            return Err(self.bad(column, raw, "must be > 0"));
        }
        Ok(v)
    }
}

fn parse_row<'c>(
    ctx: &Ctx,
    cell: &dyn Fn(&str) -> Option<&'c str>,
) -> Result<Record, DatasetError> {
    let need = |c: &str| cell(c).ok_or_else(|| ctx.bad(c, "", "is empty but required"));
    let source = need("source")?.to_string();
    let m = need("material")?;
    let material = Material::parse(m).ok_or_else(|| {
        ctx.bad(
            "material",
            m,
            format!("is not one of {}", Material::NAMES.join(", ")),
        )
    })?;
    let m = need("method")?;
    let method = Method::parse(m).ok_or_else(|| {
        ctx.bad(
            "method",
            m,
            format!("is not one of {}", Method::NAMES.join(", ")),
        )
    })?;
    let m = need("mode")?;
    let mode = Mode::parse(m).ok_or_else(|| {
        ctx.bad(
            "mode",
            m,
            format!("is not one of {}", Mode::NAMES.join(", ")),
        )
    })?;
    let mode_angle_deg = match cell("mode_angle_deg") {
        Some(raw) => {
            let v = ctx.number("mode_angle_deg", raw)?;
            if !(0.0..90.0).contains(&v) {
                return Err(ctx.bad("mode_angle_deg", raw, "must be in [0, 90) degrees"));
            }
            if mode == Mode::Pss && v != 0.0 {
                return Err(ctx.bad("mode_angle_deg", raw, "must be 0 for mode `pss`"));
            }
            v
        }
        None if mode == Mode::Pss => 0.0,
        None => {
            return Err(ctx.bad(
                "mode_angle_deg",
                "",
                format!("is empty but required for mode `{mode}`"),
            ));
        }
    };
    let raw = need("omega_deg")?;
    let omega_deg = ctx.number("omega_deg", raw)?;
    if !(omega_deg > 0.0 && omega_deg < 90.0) {
        return Err(ctx.bad("omega_deg", raw, "must be in (0, 90) degrees"));
    }
    let omega_sd = cell("omega_sd_deg")
        .map(|r| ctx.positive("omega_sd_deg", r))
        .transpose()?;
    let s_over_t_sd = cell("s_over_t_sd")
        .map(|r| ctx.positive("s_over_t_sd", r))
        .transpose()?;
    let thickness = cell("thickness")
        .map(|r| ctx.positive("thickness", r))
        .transpose()?;
    let spacing = cell("spacing")
        .map(|r| ctx.positive("spacing", r))
        .transpose()?;
    let length_unit = cell("length_unit").map(str::to_string);
    let given = cell("s_over_t")
        .map(|r| ctx.positive("s_over_t", r))
        .transpose()?;
    let s_over_t = match (given, spacing, thickness) {
        (g, Some(s), Some(t)) => {
            if length_unit.is_none() {
                return Err(ctx.bad(
                    "length_unit",
                    "",
                    "is empty but `spacing` and `thickness` are given",
                ));
            }
            let r = s / t;
            if let Some(g) = g {
                if ((g - r) / r).abs() > 1e-3 {
                    return Err(ctx.bad(
                        "s_over_t",
                        &g.to_string(),
                        format!("disagrees with spacing / thickness = {r:.6}"),
                    ));
                }
            }
            r
        }
        (Some(g), None, None) => g,
        (_, Some(_), None) => {
            return Err(ctx.bad("thickness", "", "is empty but `spacing` is given"));
        }
        (_, None, Some(_)) => {
            return Err(ctx.bad("spacing", "", "is empty but `thickness` is given"));
        }
        (None, None, None) => {
            return Err(ctx.bad(
                "s_over_t",
                "",
                "is empty and no `spacing`/`thickness` is given",
            ));
        }
    };
    Ok(Record {
        id: cell("id").unwrap_or("").to_string(),
        source,
        material,
        method,
        mode,
        mode_angle: mode_angle_deg.to_radians(),
        thickness,
        spacing,
        length_unit,
        s_over_t,
        omega: omega_deg.to_radians(),
        omega_sd: omega_sd.map(f64::to_radians),
        s_over_t_sd,
        note: cell("note").unwrap_or("").to_string(),
        context: parse_context(ctx, cell)?,
    })
}

/// The optional DEM-context columns of a row.
fn parse_context<'c>(
    ctx: &Ctx,
    cell: &dyn Fn(&str) -> Option<&'c str>,
) -> Result<Context, DatasetError> {
    let pos = |c: &str| cell(c).map(|r| ctx.positive(c, r)).transpose();
    Ok(Context {
        diameters_across_t: pos("diameters_across_t")?,
        box_length_over_t: pos("box_length_over_t")?,
        body: cell("body").map(str::to_string),
        body_material: cell("body_material").map(str::to_string),
        pi_t: pos("pi_t")?,
        pi_c: pos("pi_c")?,
        body_thickness_m: pos("body_thickness_m")?,
        realizations: cell("realizations")
            .map(|r| {
                r.trim()
                    .parse::<usize>()
                    .ok()
                    .filter(|&n| n >= 1)
                    .ok_or_else(|| ctx.bad("realizations", r, "must be a whole number >= 1"))
            })
            .transpose()?,
    })
}

/// Write records as a tidy CSV (all schema columns, angles in degrees).
pub fn records_to_csv(records: &[Record]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(COLUMNS).expect("in-memory write");
    let f = |v: Option<f64>| v.map(|x| format!("{}", round_sig(x))).unwrap_or_default();
    for r in records {
        let has_geom = r.spacing.is_some() && r.thickness.is_some();
        w.write_record([
            r.id.clone(),
            r.source.clone(),
            r.material.to_string(),
            r.method.to_string(),
            r.mode.to_string(),
            f(Some(r.mode_angle.to_degrees())),
            f(r.thickness),
            f(r.spacing),
            r.length_unit.clone().unwrap_or_default(),
            if has_geom {
                String::new()
            } else {
                f(Some(r.s_over_t))
            },
            f(Some(r.omega.to_degrees())),
            f(r.omega_sd.map(f64::to_degrees)),
            f(r.s_over_t_sd),
            r.note.clone(),
            f(r.context.diameters_across_t),
            f(r.context.box_length_over_t),
            r.context.body.clone().unwrap_or_default(),
            r.context.body_material.clone().unwrap_or_default(),
            f(r.context.pi_t),
            f(r.context.pi_c),
            f(r.context.body_thickness_m),
            r.context
                .realizations
                .map(|n| n.to_string())
                .unwrap_or_default(),
        ])
        .expect("in-memory write");
    }
    String::from_utf8(w.into_inner().expect("in-memory flush")).expect("utf-8")
}

/// Round to 12 significant digits so degrees ↔ radians round trips print cleanly.
fn round_sig(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let p = 11 - x.abs().log10().floor() as i32;
    let m = 10f64.powi(p);
    (x * m).round() / m
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = "id,source,material,method,mode,mode_angle_deg,thickness,spacing,length_unit,s_over_t,omega_deg,note\n";

    fn err(body: &str) -> String {
        parse_csv(format!("{HEAD}{body}").as_bytes(), "x.csv")
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn parses_geometry_and_ratio_rows() {
        let set = parse_csv(
            format!("{HEAD}a,src,dem,table,pss,,1,3.2,T_ref,,38,\nb,src,clay,digitised,transtension,10,,,,1.5,24,n\n")
                .as_bytes(),
            "x.csv",
        )
        .unwrap();
        assert_eq!(set.len(), 2);
        assert!((set.records[0].s_over_t - 3.2).abs() < 1e-15);
        assert!((set.records[0].omega - 38f64.to_radians()).abs() < 1e-15);
        assert_eq!(set.records[1].material, Material::Clay);
        assert!((set.records[1].mode_angle - 10f64.to_radians()).abs() < 1e-15);
        let back = parse_csv(records_to_csv(&set.records).as_bytes(), "y.csv").unwrap();
        for (a, b) in set.records.iter().zip(&back.records) {
            assert!((a.omega - b.omega).abs() < 1e-12 && (a.s_over_t - b.s_over_t).abs() < 1e-12);
            assert_eq!(
                (a.material, a.mode, &a.source),
                (b.material, b.mode, &b.source)
            );
        }
    }

    #[test]
    fn rejects_bad_cells_naming_line_column_value() {
        let e = err("a,src,dem,table,pss,,1,3.2,T_ref,,95,\n");
        assert_eq!(
            e,
            "x.csv line 2, column `omega_deg`: value `95` must be in (0, 90) degrees"
        );
        let e =
            err("a,src,dem,table,pss,,1,3.2,T_ref,,38,\nb,src,dem,table,pss,,1,3.2,T_ref,,0,\n");
        assert!(
            e.starts_with("x.csv line 3, column `omega_deg`: value `0`"),
            "{e}"
        );
        assert!(
            err("a,src,dem,table,pss,,1,3.2,T_ref,,NaN,\n").contains("value `NaN` is not finite")
        );
        assert!(
            err("a,src,dem,table,pss,,1,3.2,T_ref,,3x8,\n").contains("value `3x8` is not a number")
        );
        assert!(
            err("a,src,dem,table,pss,,1,-3.2,T_ref,,38,\n")
                .contains("column `spacing`: value `-3.2` must be > 0")
        );
        assert!(
            err("a,src,dem,table,pss,,0,3.2,T_ref,,38,\n")
                .contains("column `thickness`: value `0` must be > 0")
        );
        assert!(
            err("a,src,dem,table,pss,,,,,-1,38,\n")
                .contains("column `s_over_t`: value `-1` must be > 0")
        );
        assert!(
            err("a,src,basalt,table,pss,,1,3,m,,38,\n")
                .contains("column `material`: value `basalt` is not one of dem, clay")
        );
        assert!(
            err("a,src,dem,guess,pss,,1,3,m,,38,\n")
                .contains("column `method`: value `guess` is not one of")
        );
        assert!(
            err("a,src,dem,table,shear,,1,3,m,,38,\n").contains("column `mode`: value `shear`")
        );
        assert!(err("a,src,dem,table,transtension,,1,3,m,,38,\n").contains("`mode_angle_deg`"));
        assert!(err("a,src,dem,table,pss,,1,3,,,38,\n").contains("column `length_unit`"));
        assert!(
            err("a,src,dem,table,pss,,1,3,m,2,38,\n")
                .contains("disagrees with spacing / thickness")
        );
    }

    /// Issue 12: a dataset cut mid-row (ω 43 read as 4) or with fields missing was fitted.
    #[test]
    fn rejects_rows_cut_short_and_duplicated_columns() {
        let e = err("a,src,dem,table,pss,,1,3.2,T_ref,,38,\nb,src,dem,table,pss,,1,3.2,T_ref,,4");
        assert_eq!(e, "x.csv line 3: 11 fields, but the header has 12");
        let e = err("a,src,dem,table,pss,,1,3.2,T_ref\n");
        assert_eq!(e, "x.csv line 2: 9 fields, but the header has 12");
        let e = parse_csv(
            b"source,material,method,mode,omega_deg,s_over_t,omega_deg\ns,dem,table,pss,30,1,31\n",
            "d.csv",
        )
        .unwrap_err()
        .to_string();
        assert_eq!(
            e,
            "d.csv line 1, column `omega_deg`: column named twice in the header"
        );
    }

    #[test]
    fn rejects_missing_columns_and_empty_files() {
        let e = parse_csv(
            b"source,material,method,mode,s_over_t\ns,dem,table,pss,1\n",
            "m.csv",
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.csv: missing column `omega_deg` (required)"
        );
        let e = parse_csv(
            b"source,material,method,mode,omega_deg\ns,dem,table,pss,30\n",
            "m.csv",
        )
        .unwrap_err();
        assert!(e.to_string().contains("missing column `s_over_t`"), "{e}");
        assert_eq!(
            parse_csv(b"", "e.csv").unwrap_err(),
            DatasetError::Empty {
                origin: "e.csv".into()
            }
        );
        assert_eq!(
            parse_csv(HEAD.as_bytes(), "e.csv").unwrap_err(),
            DatasetError::Empty {
                origin: "e.csv".into()
            }
        );
        let e = parse_csv(
            b"source,material,method,mode,omega_deg,s_over_t,colour\ns,dem,table,pss,30,1,red\n",
            "u.csv",
        )
        .unwrap_err();
        assert!(e.to_string().contains("unknown column `colour`"), "{e}");
    }
}
