//! Reader of Yade's crack files (`cracks_<Key>.txt`, written by JCFpm's `recordCracks`).
//!
//! ```text
//! iter time p0 p1 p2 type size norm0 norm1 norm2 nrg onJnt      header (a leading `#` is allowed)
//! 1520 0.0213 0.41 -1.2 3.9 1 0.051 0.7 0.7 0.1 3.2e-4 0        one row per broken bond
//! ```
//! Columns are found by header name, in any order; extra columns (`onJnt`, …) are ignored.
//! `type` 1 = tensile, 2 = shear (Yade's docstring says otherwise; the file is right, see
//! [`CrackKind::yade_code`]). `p` is the contact point [m], `size` = ½(R1 + R2) [m], `norm` the
//! bond axis [-], `nrg` the elastic energy at break [J]. The file does not name the particles:
//! [`CrackEvent::i`] and [`CrackEvent::j`] are set to `u32::MAX`.

use super::cracks::{CrackEvent, CrackKind};

/// The particle index stored in `i` and `j` of events read from a Yade file (not in the file).
pub const UNKNOWN_PARTICLE: u32 = u32::MAX;

/// Columns that must be present, in the order the reader uses them.
const REQUIRED: [&str; 11] = [
    "iter", "time", "p0", "p1", "p2", "type", "size", "norm0", "norm1", "norm2", "nrg",
];

/// A malformed Yade crack file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum YadeError {
    /// No header line (the file is empty or holds only blank lines).
    #[error("{file}: no header line (expected `{}`)", REQUIRED.join(" "))]
    NoHeader {
        /// The crack file.
        file: String,
    },
    /// The header lacks a required column.
    #[error("{file} line {line}: header has no column `{column}`")]
    MissingColumn {
        /// The crack file.
        file: String,
        /// 1-based line number of the header.
        line: usize,
        /// The missing column.
        column: &'static str,
    },
    /// A row has fewer fields than the header needs.
    #[error("{file} line {line}: {got} fields, column `{column}` needs at least {needed}")]
    ShortRow {
        /// The crack file.
        file: String,
        /// 1-based line number.
        line: usize,
        /// Fields found.
        got: usize,
        /// Fields needed to reach the column.
        needed: usize,
        /// The first column not reached.
        column: &'static str,
    },
    /// A field is not a (finite) number, or not an integer where one is needed.
    #[error("{file} line {line}: column `{column}` = `{value}` is not {expected}")]
    BadValue {
        /// The crack file.
        file: String,
        /// 1-based line number.
        line: usize,
        /// The column.
        column: &'static str,
        /// The field as written.
        value: String,
        /// What it should be ("a finite number", "a non-negative integer").
        expected: &'static str,
    },
    /// A `type` code other than 1 (tensile) or 2 (shear).
    #[error(
        "{file} line {line}: column `type` = `{value}` is not a crack type (1 tensile, 2 shear)"
    )]
    BadType {
        /// The crack file.
        file: String,
        /// 1-based line number.
        line: usize,
        /// The field as written.
        value: String,
    },
}

/// Parse the text of a Yade crack file; `name` (the file name) goes into the error messages.
///
/// Blank lines and lines starting with `#` after the header are skipped. Events come in file
/// order, with `i = j =` [`UNKNOWN_PARTICLE`].
pub fn parse_yade_cracks(text: &str, name: &str) -> Result<Vec<CrackEvent>, YadeError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty());
    let (header_line, header) = lines.next().ok_or_else(|| YadeError::NoHeader {
        file: name.to_string(),
    })?;
    let names: Vec<&str> = header.trim_start_matches('#').split_whitespace().collect();
    let mut col = [0usize; REQUIRED.len()];
    for (k, req) in REQUIRED.iter().enumerate() {
        col[k] = names
            .iter()
            .position(|n| n == req)
            .ok_or_else(|| YadeError::MissingColumn {
                file: name.to_string(),
                line: header_line,
                column: req,
            })?;
    }
    let mut out = Vec::new();
    let mut fields: Vec<&str> = Vec::with_capacity(names.len());
    for (line, row) in lines {
        if row.starts_with('#') {
            continue;
        }
        fields.clear();
        fields.extend(row.split_whitespace());
        let get = |k: usize| -> Result<&str, YadeError> {
            fields
                .get(col[k])
                .copied()
                .ok_or_else(|| YadeError::ShortRow {
                    file: name.to_string(),
                    line,
                    got: fields.len(),
                    needed: col[k] + 1,
                    column: REQUIRED[k],
                })
        };
        let bad = |k: usize, v: &str, expected: &'static str| YadeError::BadValue {
            file: name.to_string(),
            line,
            column: REQUIRED[k],
            value: v.to_string(),
            expected,
        };
        let num = |k: usize| -> Result<f64, YadeError> {
            let v = get(k)?;
            match v.parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                _ => Err(bad(k, v, "a finite number")),
            }
        };
        let iter = {
            let v = get(0)?;
            v.parse::<u64>()
                .map_err(|_| bad(0, v, "a non-negative integer"))?
        };
        let time_s = num(1)?;
        let (x_m, y_m, z_m) = (num(2)?, num(3)?, num(4)?);
        let kind = {
            let v = get(5)?;
            match v.parse::<i64>() {
                Ok(1) => CrackKind::Tensile,
                Ok(2) => CrackKind::Shear,
                _ => {
                    return Err(YadeError::BadType {
                        file: name.to_string(),
                        line,
                        value: v.to_string(),
                    });
                }
            }
        };
        let size_m = num(6)?;
        let (nx, ny, nz) = (num(7)?, num(8)?, num(9)?);
        let energy_j = num(10)?;
        out.push(CrackEvent {
            step: iter,
            time_s,
            x_m,
            y_m,
            z_m,
            kind,
            size_m,
            nx,
            ny,
            nz,
            energy_j,
            i: UNKNOWN_PARTICLE,
            j: UNKNOWN_PARTICLE,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = "iter time p0 p1 p2 type size norm0 norm1 norm2 nrg onJnt
1520 0.0213 0.41 -1.2 3.9 1 0.051 0.6 0.8 0 3.2e-4 0
1521 0.0214 -0.5 2.25 3.5 2 0.049 0 1 0 1.5e-3 0

1600 0.0224 1e-1 0 0 1 5e-2 0 0 1 0 1
";

    #[test]
    fn reads_the_sample() {
        let v = parse_yade_cracks(SAMPLE, "cracks_a.txt").unwrap();
        assert_eq!(v.len(), 3);
        let a = v[0];
        assert_eq!(a.step, 1520);
        assert_eq!(a.time_s, 0.0213);
        assert_eq!((a.x_m, a.y_m, a.z_m), (0.41, -1.2, 3.9));
        assert_eq!(a.kind, CrackKind::Tensile);
        assert_eq!(a.size_m, 0.051);
        assert_eq!((a.nx, a.ny, a.nz), (0.6, 0.8, 0.0));
        assert_eq!(a.energy_j, 3.2e-4);
        assert_eq!((a.i, a.j), (u32::MAX, u32::MAX));
        assert_eq!(v[1].kind, CrackKind::Shear);
        assert_eq!(v[2].x_m, 0.1);
        // The kinds round-trip through the crate's own codes.
        assert_eq!(v[1].kind.yade_code(), 2);
    }

    #[test]
    fn hash_header_and_reordered_columns() {
        let text = "# nrg type extra p2 p1 p0 size time iter norm2 norm1 norm0
# a comment row
3.2e-4 2 xx 3.9 -1.2 0.41 0.051 0.0213 1520 0 0.8 0.6
";
        let v = parse_yade_cracks(text, "r.txt").unwrap();
        assert_eq!(v.len(), 1);
        let a = v[0];
        assert_eq!((a.x_m, a.y_m, a.z_m), (0.41, -1.2, 3.9));
        assert_eq!((a.nx, a.ny, a.nz), (0.6, 0.8, 0.0));
        assert_eq!(
            (a.step, a.kind, a.energy_j),
            (1520, CrackKind::Shear, 3.2e-4)
        );
    }

    #[test]
    fn bad_type_code_names_file_line_and_value() {
        let text = SAMPLE.replace("1521 0.0214 -0.5 2.25 3.5 2", "1521 0.0214 -0.5 2.25 3.5 0");
        let e = parse_yade_cracks(&text, "cracks_b.txt").unwrap_err();
        assert_eq!(
            e.to_string(),
            "cracks_b.txt line 3: column `type` = `0` is not a crack type (1 tensile, 2 shear)"
        );
    }

    #[test]
    fn non_numeric_value_names_the_column() {
        let text = SAMPLE.replace("0.41 -1.2", "0.41 abc");
        let e = parse_yade_cracks(&text, "c.txt").unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.txt line 2: column `p1` = `abc` is not a finite number"
        );
        let text = SAMPLE.replace("1600 ", "16.5 ");
        let e = parse_yade_cracks(&text, "c.txt").unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.txt line 5: column `iter` = `16.5` is not a non-negative integer"
        );
        let text = SAMPLE.replace("3.2e-4", "nan");
        assert!(matches!(
            parse_yade_cracks(&text, "c.txt"),
            Err(YadeError::BadValue {
                column: "nrg",
                line: 2,
                ..
            })
        ));
    }

    #[test]
    fn missing_column_and_short_row() {
        let text = SAMPLE.replace(" size ", " sz ");
        let e = parse_yade_cracks(&text, "d.txt").unwrap_err();
        assert_eq!(e.to_string(), "d.txt line 1: header has no column `size`");
        let text = SAMPLE.replace(" 1.5e-3 0\n", "\n");
        let e = parse_yade_cracks(&text, "d.txt").unwrap_err();
        assert_eq!(
            e.to_string(),
            "d.txt line 3: 10 fields, column `nrg` needs at least 11"
        );
        assert!(matches!(
            parse_yade_cracks("\n  \n", "e.txt"),
            Err(YadeError::NoHeader { .. })
        ));
    }

    #[test]
    fn header_only_gives_no_event() {
        assert!(
            parse_yade_cracks("iter time p0 p1 p2 type size norm0 norm1 norm2 nrg", "f")
                .unwrap()
                .is_empty()
        );
    }
}
