//! The catalogue files and the inversion's outputs, shared by `invert`, `report` and `traces
//! --invert`: reading a catalogue with its estimates, writing the inversion's tables and figure,
//! and the summary table and JSON printed on stdout.

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::inversion::catalogue::{PAPER_CATALOGUE_CSV, PAPER_ESTIMATES_CSV};
use crate::inversion::{Catalogue, Outcome, SystemResult};
use crate::io::write_string_atomic;
use crate::report::thickness::{
    estimates_csv, outcomes_csv, table3_csv, thickness_bands_svg_noting, thickness_csv,
};

/// Load a catalogue and its independent estimates. `None` for the catalogue means the paper's
/// (with the paper's estimates unless `estimates` names another file).
pub fn load_catalogue(catalogue: Option<&Path>, estimates: Option<&Path>) -> Result<Catalogue> {
    let read =
        |p: &Path| fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()));
    let cat = match catalogue {
        Some(p) => Catalogue::parse(&read(p)?, &p.display().to_string())?,
        None => Catalogue::parse(PAPER_CATALOGUE_CSV, "datasets/catalogue.csv (built in)")?,
    };
    Ok(match (catalogue, estimates) {
        (_, Some(e)) => cat.with_estimates(&read(e)?, &e.display().to_string())?,
        (None, None) => cat.with_estimates(
            PAPER_ESTIMATES_CSV,
            "datasets/independent_estimates.csv (built in)",
        )?,
        (Some(_), None) => cat,
    })
}

/// The files [`write_invert_outputs`] writes, relative to the output directory.
pub const OUTPUT_FILES: [&str; 4] = [
    "thickness.csv",
    "thickness_estimates.csv",
    "table3_reproduction.csv",
    "thickness_bands.svg",
];

/// Write [`OUTPUT_FILES`] into `out_dir`
/// (created if missing; each file written atomically). Returns the paths written.
pub fn write_invert_outputs(results: &[SystemResult], out_dir: &Path) -> Result<Vec<PathBuf>> {
    write_invert_outputs_noting(results, &[], out_dir)
}

/// [`write_invert_outputs`] with `notes` printed under the figure's legend.
fn write_invert_outputs_noting(
    results: &[SystemResult],
    notes: &[String],
    out_dir: &Path,
) -> Result<Vec<PathBuf>> {
    let bands = thickness_bands_svg_noting(results, notes)?;
    for w in &bands.warnings {
        eprintln!("warning: {w}");
    }
    let texts = [
        thickness_csv(results)?,
        estimates_csv(results)?,
        table3_csv(results)?,
        bands.svg,
    ];
    let mut paths = Vec::new();
    for (name, text) in OUTPUT_FILES.iter().zip(texts) {
        let p = out_dir.join(name);
        write_string_atomic(&p, &text)?;
        paths.push(p);
    }
    Ok(paths)
}

/// The outputs of a law used only where its data are ([`crate::inversion::invert_within_data`]):
/// `thickness.csv` with a row per system (those not inverted with their reason), and, when at
/// least one system was inverted, the other [`OUTPUT_FILES`] of those; when none was, the
/// others are removed if an earlier run left them (a figure with no system is no figure).
/// Returns the paths written.
pub fn write_outcome_outputs(outcomes: &[Outcome], out_dir: &Path) -> Result<Vec<PathBuf>> {
    let results: Vec<SystemResult> = outcomes
        .iter()
        .filter_map(|o| o.result().cloned())
        .collect();
    let mut paths = Vec::new();
    if results.is_empty() {
        for name in &OUTPUT_FILES[1..] {
            let p = out_dir.join(name);
            if p.exists() {
                fs::remove_file(&p).with_context(|| format!("cannot remove {}", p.display()))?;
            }
        }
    } else {
        let skipped: Vec<String> = outcomes
            .iter()
            .filter(|o| o.result().is_none())
            .map(|o| format!("{} ({})", o.system().name, o.system().body.as_str()))
            .collect();
        let notes: Vec<String> = (!skipped.is_empty())
            .then(|| {
                format!(
                    "Not drawn: {} not inverted with this law (their ω lies outside its data, or it cannot invert them; thickness.csv says why for each): {}",
                    skipped.len(),
                    skipped.join(", ")
                )
            })
            .into_iter()
            .collect();
        paths = write_invert_outputs_noting(&results, &notes, out_dir)?;
    }
    let p = out_dir.join(OUTPUT_FILES[0]);
    write_string_atomic(&p, &outcomes_csv(outcomes)?)?;
    if paths.is_empty() {
        paths.push(p);
    }
    Ok(paths)
}

/// The summary table `riedel invert` prints, in km. With the published law `match` says
/// whether the interval reproduces the paper's printed range; with a refit the column is
/// `vs paper` and gives the interval's ends relative to the printed ones (information: the
/// printed ranges judge only the published law). A range of one value prints as one value.
pub fn summary_table(results: &[SystemResult]) -> String {
    let km = |v: f64| v / 1000.0;
    let range = |lo: f64, hi: f64| {
        let (a, b) = (format!("{:.2}", km(lo)), format!("{:.2}", km(hi)));
        if a == b { a } else { format!("{a}–{b}") }
    };
    let published = results.first().is_none_or(|r| r.law == "paper");
    let mut s = format!(
        "{:<28} {:>17} {:>17} {:>15} {:>17} {:>9}\n",
        "system",
        "interval [km]",
        "paper [km]",
        if published { "match" } else { "vs paper [%]" },
        "95 % band [km]",
        "rejected"
    );
    for r in results {
        let paper = r.system.paper.as_ref();
        let paper_txt = paper
            .map(|p| range(p.lo_m, p.hi_m))
            .unwrap_or_else(|| "–".into());
        let cmp = match (paper, &r.reproduction) {
            (_, Some(x)) if published && x.reproduced() => "yes".to_string(),
            (_, Some(_)) if published => "NO".to_string(),
            (Some(p), _) if !published => {
                let pct = |v: f64, w: f64| 100.0 * (v - w) / w;
                format!(
                    "{:+.0}/{:+.0}",
                    pct(r.interval.lo_m, p.lo_m),
                    pct(r.interval.hi_m, p.hi_m)
                )
            }
            _ => "–".to_string(),
        };
        s.push_str(&format!(
            "{:<28} {:>17} {:>17} {:>15} {:>17} {:>9}\n",
            r.system.id,
            range(r.interval.lo_m, r.interval.hi_m),
            paper_txt,
            cmp,
            range(r.band.quantiles.p2_5, r.band.quantiles.p97_5),
            r.band.n_rejected
        ));
    }
    s
}

/// One system's result as `riedel invert --json` prints it (lengths in m).
pub fn result_json(r: &SystemResult) -> serde_json::Value {
    let q = &r.band.quantiles;
    serde_json::json!({
        "id": r.system.id,
        "interval_lo_m": r.interval.lo_m,
        "interval_hi_m": r.interval.hi_m,
        "paper_lo_m": r.system.paper.as_ref().map(|p| p.lo_m),
        "paper_hi_m": r.system.paper.as_ref().map(|p| p.hi_m),
        "reproduced": r.reproduction.as_ref().map(|x| x.reproduced()),
        "band_p2_5_m": q.p2_5,
        "band_p50_m": q.p50,
        "band_p97_5_m": q.p97_5,
        "band_rejected": r.band.n_rejected,
        "warnings": r.warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inversion::{BandOptions, LawSource, invert_system};

    /// A law that inverts none of its systems leaves thickness.csv with a row and a reason for
    /// each and no figure or side tables, removing those an earlier run left; one that inverts
    /// some writes all four, the skipped ones named under the figure.
    #[test]
    fn outcome_outputs_keep_every_system_and_drop_an_empty_figure() {
        let cat = Catalogue::paper();
        let skip = |i: usize| Outcome::NotInverted {
            system: cat.systems[i].clone(),
            law: "bodies/x/body_law.json".into(),
            reason: "because".into(),
        };
        let dir = tempfile::tempdir().unwrap();
        for name in OUTPUT_FILES {
            fs::write(dir.path().join(name), "stale").unwrap();
        }
        let written = write_outcome_outputs(&[skip(0), skip(1)], dir.path()).unwrap();
        assert_eq!(written, [dir.path().join("thickness.csv")]);
        for name in &OUTPUT_FILES[1..] {
            assert!(!dir.path().join(name).exists(), "{name} left behind");
        }
        let text = fs::read_to_string(dir.path().join("thickness.csv")).unwrap();
        assert_eq!(text.lines().count(), 3, "{text}");
        assert!(
            text.lines().skip(1).all(|l| l.ends_with(",because")),
            "{text}"
        );

        let opts = BandOptions::new(200, 1).unwrap();
        let one = invert_system(&cat.systems[2], 2, &LawSource::Published, &opts).unwrap();
        let mixed = [Outcome::Inverted(Box::new(one)), skip(0)];
        assert_eq!(write_outcome_outputs(&mixed, dir.path()).unwrap().len(), 4);
        let svg = fs::read_to_string(dir.path().join("thickness_bands.svg")).unwrap();
        assert!(
            svg.contains("Not drawn: 1 not inverted"),
            "no note in the figure"
        );
        assert!(svg.contains(&cat.systems[0].name));
    }
}
