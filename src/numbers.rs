//! How numbers are written into the CSV tables people read.
//!
//! Rule (docs/guarantees.md, "Numbers in tables"): every non-integer number of a report table
//! (`reports/**/*.csv`, a run's `measure_series.csv`, `fracture_tracks.csv`,
//! `stress_strain.csv`, `traces` tables) is rounded to [`TABLE_DIGITS`] significant digits and
//! written as the shortest decimal that reads back as that rounded value (`24.000000000000004`
//! is written `24`, `0.8102596708379797` is written `0.8102597`). Integers (counts, seeds)
//! are written as they are. Files riedel reads back as inputs keep more: the datasets 12
//! significant digits; crack tables, packings and a run's `progress.csv` (its offsets are read
//! back when the run is measured again) every bit.

/// Significant digits of the numbers in report tables.
pub const TABLE_DIGITS: usize = 7;

/// `x` rounded to `digits` significant digits (the nearest f64 to the decimal); non-finite
/// values and zero unchanged.
pub fn round_sig(x: f64, digits: usize) -> f64 {
    if x == 0.0 || !x.is_finite() || digits == 0 {
        return x;
    }
    // Through the decimal text: exact to the last digit, unlike scaling by a power of ten.
    format!("{:.*e}", digits - 1, x).parse().unwrap_or(x)
}

/// A cell of a table: `x` rounded to [`TABLE_DIGITS`], empty when not finite.
pub fn cell(x: f64) -> String {
    if x.is_finite() {
        format!("{}", round_sig(x, TABLE_DIGITS))
    } else {
        String::new()
    }
}

fn tidy_field(f: &str) -> Option<String> {
    if !f.contains(['.', 'e', 'E']) || f.starts_with('+') {
        return None;
    }
    let v: f64 = f.parse().ok()?;
    v.is_finite()
        .then(|| format!("{}", round_sig(v, TABLE_DIGITS)))
}

/// Rewrite a CSV text with every non-integer numeric field rounded by [`cell`]; other fields
/// (text, integers, empty cells) and the quoting the csv crate needs are kept.
pub fn tidy_csv(text: &[u8]) -> Vec<u8> {
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(text);
    let mut w = csv::Writer::from_writer(Vec::new());
    for rec in r.records() {
        let Ok(rec) = rec else {
            // Not a CSV the writer made: leave it alone.
            return text.to_vec();
        };
        let row: Vec<String> = rec
            .iter()
            .map(|f| tidy_field(f).unwrap_or_else(|| f.to_string()))
            .collect();
        if w.write_record(&row).is_err() {
            return text.to_vec();
        }
    }
    w.into_inner().unwrap_or_else(|_| text.to_vec())
}

/// [`tidy_csv`] on a string.
pub fn tidy_csv_string(text: &str) -> String {
    String::from_utf8(tidy_csv(text.as_bytes())).unwrap_or_else(|_| text.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_keeps_meaning_and_drops_noise() {
        assert_eq!(cell(24.000000000000004), "24");
        assert_eq!(cell(0.8102596708379797), "0.8102597");
        assert_eq!(cell(6205.150738), "6205.151");
        assert_eq!(cell(-1.5e-9), "-0.0000000015");
        assert_eq!(cell(f64::NAN), "");
        assert_eq!(round_sig(0.0, 7), 0.0);
        // Round trip: a rounded value rounds to itself.
        for x in [1.0 / 3.0, 2.0f64.sqrt() * 1e5, 123456789.0, 9.9999999e-3] {
            let r = round_sig(x, 7);
            assert_eq!(round_sig(r, 7), r);
            assert!((r - x).abs() <= x.abs() * 5e-7, "{x} → {r}");
        }
    }

    #[test]
    fn tidy_csv_touches_only_non_integer_numbers() {
        let t =
            "id,n,x,note\nPSS_Tref,49024,32.83351573795179,\"S/T 2.5, ω 30.0\"\nb,1,1e-3,1.5.2\n";
        assert_eq!(
            tidy_csv_string(t),
            "id,n,x,note\nPSS_Tref,49024,32.83352,\"S/T 2.5, ω 30.0\"\nb,1,0.001,1.5.2\n"
        );
    }

    /// Run records (`run_<id>.json`) are read and written again by every `sweep
    /// --measure-only`: serde_json must parse floats exactly (its `float_roundtrip` feature), or
    /// the records drift by an ulp at each pass (seen: 1.9090640635828657 → …655).
    #[test]
    fn json_floats_round_trip_exactly() {
        for text in [
            "1.9090640635828657",
            "0.014001499879433332",
            "36.492632632397395",
        ] {
            let v: f64 = serde_json::from_str(text).unwrap();
            assert_eq!(serde_json::to_string(&v).unwrap(), text);
        }
    }
}
