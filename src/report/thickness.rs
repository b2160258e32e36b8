//! Reports of the thickness inversion, rendered into strings (the CLI writes them):
//! - [`thickness_csv`]: `reports/thickness.csv`, one row per system (interval, band, paper's
//!   range, independent estimates, discrepancy flag), lengths in metres;
//! - [`estimates_csv`]: `reports/thickness_estimates.csv`, one row per (system, independent
//!   estimate), with whether it overlaps our 95 % band;
//! - [`table3_csv`]: `reports/table3_reproduction.csv`, the paper's Table 3 beside ours, in metres
//!   like every length of the reports (the paper prints km; `paper_printed` keeps its text);
//! - [`thickness_bands_svg`]: `reports/thickness_bands.svg`, per system our 95 % and 68 % band
//!   and median, our interval, the paper's range and the independent estimates, grouped by
//!   body, on a log thickness axis.

use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::Serialize;

use super::svg::{
    Entry, Figure, Key, ellipsize, fmt_tick, legend, log_ticks, text_width_px, tick_budget, wrap,
};
use crate::inversion::{Body, Outcome, System, SystemResult};

/// `x` rounded to `step` (a power of ten, e.g. 0.1), without binary residue such as 6205.200000000001.
fn round_to(x: f64, step: f64) -> f64 {
    let k = (1.0 / step).round();
    (x * k).round() / k
}

/// One row of `reports/thickness.csv`. Lengths \[m\], angles \[deg\], differences \[%\].
#[derive(Debug, Clone, Serialize)]
pub struct ThicknessRow {
    /// System id.
    pub id: String,
    /// Body.
    pub body: String,
    /// Name.
    pub name: String,
    /// `riedel_spacing` or `segment_length`.
    pub measured: String,
    /// `paper` (published constants) or the fit file used.
    pub law: String,
    /// Interval rule: `box` or `mean_angle`.
    pub interval_rule: String,
    /// Interval mode, lower bound \[m\].
    pub interval_lo_m: Option<f64>,
    /// Interval mode, upper bound \[m\].
    pub interval_hi_m: Option<f64>,
    /// The paper's range as printed.
    pub paper_printed: String,
    /// The paper's lower bound \[m\].
    pub paper_lo_m: Option<f64>,
    /// The paper's upper bound \[m\].
    pub paper_hi_m: Option<f64>,
    /// (ours − paper)/paper for the lower bound \[%\].
    pub lo_diff_pct: Option<f64>,
    /// (ours − paper)/paper for the upper bound \[%\].
    pub hi_diff_pct: Option<f64>,
    /// Whether interval mode reproduces the printed range (empty when the paper prints none).
    pub reproduced: Option<bool>,
    /// Which bound differs, with both numbers; empty when reproduced.
    pub discrepancy: String,
    /// Band 2.5 % quantile \[m\].
    pub band_p2_5_m: Option<f64>,
    /// Band 16 % quantile \[m\].
    pub band_p16_m: Option<f64>,
    /// Band median \[m\].
    pub band_p50_m: Option<f64>,
    /// Band 84 % quantile \[m\].
    pub band_p84_m: Option<f64>,
    /// Band 97.5 % quantile \[m\].
    pub band_p97_5_m: Option<f64>,
    /// Monte-Carlo samples.
    pub n_samples: Option<usize>,
    /// Draws rejected and redrawn (ω outside (0°, 90°), S ≤ 0 or f(ω) ≤ 0).
    pub n_rejected: Option<u64>,
    /// Master seed of band mode.
    pub seed: Option<u64>,
    /// Independent estimates the paper compares with.
    pub n_estimates: usize,
    /// Of those, how many overlap our 95 % band (empty when not inverted).
    pub n_estimates_overlapping_band95: Option<usize>,
    /// Section of the paper.
    pub section: String,
    /// Warnings about the law on this system (ω outside the fit's data, a fit at the edge),
    /// separated by `; `; empty when none.
    pub warnings: String,
    /// Why the law was not used on this system ([`crate::inversion::Outcome::NotInverted`]),
    /// its numbers then empty; empty when it was inverted.
    pub not_inverted: String,
}

impl ThicknessRow {
    /// The row for one result: [`ThicknessRow::not_inverted`]'s catalogue fields with our
    /// numbers filled in.
    pub fn new(r: &SystemResult) -> Self {
        let s = &r.system;
        let q = r.band.quantiles;
        let m = |x: f64| Some(round_to(x, 0.1));
        let overlapping = s
            .estimates
            .iter()
            .filter(|e| e.hi_m >= q.p2_5 && e.lo_m <= q.p97_5)
            .count();
        let rep = r.reproduction.as_ref();
        ThicknessRow {
            interval_lo_m: m(r.interval.lo_m),
            interval_hi_m: m(r.interval.hi_m),
            lo_diff_pct: rep.map(|x| round_to(100.0 * x.lo.rel_diff, 0.01)),
            hi_diff_pct: rep.map(|x| round_to(100.0 * x.hi.rel_diff, 0.01)),
            reproduced: rep.map(|x| x.reproduced()),
            discrepancy: rep.map(|x| x.discrepancy()).unwrap_or_default(),
            band_p2_5_m: m(q.p2_5),
            band_p16_m: m(q.p16),
            band_p50_m: m(q.p50),
            band_p84_m: m(q.p84),
            band_p97_5_m: m(q.p97_5),
            n_samples: Some(r.band.n_samples),
            n_rejected: Some(r.band.n_rejected),
            seed: Some(r.options.seed),
            n_estimates_overlapping_band95: Some(overlapping),
            warnings: r.warnings.join("; "),
            ..ThicknessRow::not_inverted(s, &r.law, "")
        }
    }

    /// The row of a system the law was not used on: its catalogue fields and the paper's
    /// range, no numbers of ours, and the reason.
    pub fn not_inverted(s: &System, law: &str, reason: &str) -> Self {
        ThicknessRow {
            id: s.id.clone(),
            body: s.body.as_str().to_string(),
            name: s.name.clone(),
            measured: s.measured.as_str().to_string(),
            law: law.to_string(),
            interval_rule: s.interval_rule.as_str().to_string(),
            interval_lo_m: None,
            interval_hi_m: None,
            paper_printed: s
                .paper
                .as_ref()
                .map(|p| p.printed.clone())
                .unwrap_or_default(),
            paper_lo_m: s.paper.as_ref().map(|p| p.lo_m),
            paper_hi_m: s.paper.as_ref().map(|p| p.hi_m),
            lo_diff_pct: None,
            hi_diff_pct: None,
            reproduced: None,
            discrepancy: String::new(),
            band_p2_5_m: None,
            band_p16_m: None,
            band_p50_m: None,
            band_p84_m: None,
            band_p97_5_m: None,
            n_samples: None,
            n_rejected: None,
            seed: None,
            n_estimates: s.estimates.len(),
            n_estimates_overlapping_band95: None,
            section: s.section.clone(),
            warnings: String::new(),
            not_inverted: reason.to_string(),
        }
    }

    /// The row of one outcome ([`ThicknessRow::new`] or [`ThicknessRow::not_inverted`]).
    pub fn of(o: &Outcome) -> Self {
        match o {
            Outcome::Inverted(r) => ThicknessRow::new(r),
            Outcome::NotInverted {
                system,
                law,
                reason,
            } => ThicknessRow::not_inverted(system, law, reason),
        }
    }
}

fn to_csv<T: Serialize>(rows: &[T], header: &[&str]) -> Result<String> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(!rows.is_empty())
        .from_writer(vec![]);
    if rows.is_empty() {
        w.write_record(header)?;
    }
    for r in rows {
        w.serialize(r)?;
    }
    let bytes = w.into_inner().context("cannot finish the CSV")?;
    String::from_utf8(crate::numbers::tidy_csv(&bytes)).context("CSV is not UTF-8")
}

const THICKNESS_HEADER: [&str; 28] = [
    "id",
    "body",
    "name",
    "measured",
    "law",
    "interval_rule",
    "interval_lo_m",
    "interval_hi_m",
    "paper_printed",
    "paper_lo_m",
    "paper_hi_m",
    "lo_diff_pct",
    "hi_diff_pct",
    "reproduced",
    "discrepancy",
    "band_p2_5_m",
    "band_p16_m",
    "band_p50_m",
    "band_p84_m",
    "band_p97_5_m",
    "n_samples",
    "n_rejected",
    "seed",
    "n_estimates",
    "n_estimates_overlapping_band95",
    "section",
    "warnings",
    "not_inverted",
];

/// `reports/thickness.csv` as text (columns of [`ThicknessRow`]).
pub fn thickness_csv(results: &[SystemResult]) -> Result<String> {
    let rows: Vec<ThicknessRow> = results.iter().map(ThicknessRow::new).collect();
    to_csv(&rows, &THICKNESS_HEADER)
}

/// `thickness.csv` of a law used only where its data are ([`crate::inversion::invert_within_data`]):
/// one row per system in catalogue order, a system not inverted with its reason in
/// `not_inverted` and no numbers.
pub fn outcomes_csv(outcomes: &[Outcome]) -> Result<String> {
    let rows: Vec<ThicknessRow> = outcomes.iter().map(ThicknessRow::of).collect();
    to_csv(&rows, &THICKNESS_HEADER)
}

/// One row of `reports/thickness_estimates.csv`: an independent estimate of one system.
#[derive(Debug, Clone, Serialize)]
pub struct EstimateRow {
    /// System id (as in thickness.csv).
    pub system_id: String,
    /// What was estimated (e.g. `seismogenic_depth`, `elastic_thickness`).
    pub quantity: String,
    /// Lower end \[m\].
    pub lo_m: f64,
    /// Upper end \[m\].
    pub hi_m: f64,
    /// Who estimated it.
    pub source: String,
    /// Whether [lo, hi] overlaps our 95 % band.
    pub overlaps_band95: bool,
}

/// `reports/thickness_estimates.csv` as text: one row per (system, independent estimate).
pub fn estimates_csv(results: &[SystemResult]) -> Result<String> {
    let rows: Vec<EstimateRow> = results
        .iter()
        .flat_map(|r| {
            let q = r.band.quantiles;
            r.system.estimates.iter().map(move |e| EstimateRow {
                system_id: r.system.id.clone(),
                quantity: e.quantity.clone(),
                lo_m: e.lo_m,
                hi_m: e.hi_m,
                source: e.source.clone(),
                overlaps_band95: e.hi_m >= q.p2_5 && e.lo_m <= q.p97_5,
            })
        })
        .collect();
    to_csv(
        &rows,
        &[
            "system_id",
            "quantity",
            "lo_m",
            "hi_m",
            "source",
            "overlaps_band95",
        ],
    )
}

/// One row of `reports/table3_reproduction.csv`. Lengths \[m\] (Table 3 prints km).
#[derive(Debug, Clone, Serialize)]
pub struct Table3Row {
    /// Fault.
    pub fault: String,
    /// Average segment length L \[m\].
    pub segment_length_mean_m: f64,
    /// Its standard deviation \[m\].
    pub segment_length_sd_m: f64,
    /// Mean angle \[deg\].
    pub omega_mean_deg: f64,
    /// The paper's predicted thickness as printed \[m\].
    pub paper_printed: String,
    /// Ours, (L − sd)/f(ω̄) \[m\].
    pub ours_lo_m: f64,
    /// Ours, (L + sd)/f(ω̄) \[m\].
    pub ours_hi_m: f64,
    /// Lower bound difference \[%\].
    pub lo_diff_pct: Option<f64>,
    /// Upper bound difference \[%\].
    pub hi_diff_pct: Option<f64>,
    /// Whether ours reproduces the printed range.
    pub reproduced: Option<bool>,
    /// Seismogenic depth, lower end \[m\].
    pub seismogenic_depth_lo_m: Option<f64>,
    /// Seismogenic depth, upper end \[m\].
    pub seismogenic_depth_hi_m: Option<f64>,
    /// Source of the seismogenic depth.
    pub seismogenic_depth_source: String,
    /// Our band, 2.5 % \[m\].
    pub band_p2_5_m: f64,
    /// Our band, median \[m\].
    pub band_p50_m: f64,
    /// Our band, 97.5 % \[m\].
    pub band_p97_5_m: f64,
    /// The law used (`paper`, or the label of the fit).
    pub law: String,
    /// Warnings about the law on this system ("; "-separated).
    pub warnings: String,
}

/// `reports/table3_reproduction.csv` as text: the systems whose `section` cites Table 3.
pub fn table3_csv(results: &[SystemResult]) -> Result<String> {
    let m = |x: f64| round_to(x, 0.1);
    let rows: Vec<Table3Row> = results
        .iter()
        .filter(|r| r.system.section.contains("Table 3"))
        .map(|r| {
            let s = &r.system;
            let seis = s
                .estimates
                .iter()
                .find(|e| e.quantity == "seismogenic_depth");
            let rep = r.reproduction.as_ref();
            Table3Row {
                fault: s.name.clone(),
                segment_length_mean_m: m(s.spacing.centre()),
                segment_length_sd_m: m(s.spacing.centre() - s.spacing.ends().0),
                omega_mean_deg: round_to(s.omega.centre().to_degrees(), 1e-6),
                paper_printed: s
                    .paper
                    .as_ref()
                    .map(|p| p.printed.clone())
                    .unwrap_or_default(),
                ours_lo_m: m(r.interval.lo_m),
                ours_hi_m: m(r.interval.hi_m),
                lo_diff_pct: rep.map(|x| round_to(100.0 * x.lo.rel_diff, 0.01)),
                hi_diff_pct: rep.map(|x| round_to(100.0 * x.hi.rel_diff, 0.01)),
                reproduced: rep.map(|x| x.reproduced()),
                seismogenic_depth_lo_m: seis.map(|e| m(e.lo_m)),
                seismogenic_depth_hi_m: seis.map(|e| m(e.hi_m)),
                seismogenic_depth_source: seis.map(|e| e.source.clone()).unwrap_or_default(),
                band_p2_5_m: m(r.band.quantiles.p2_5),
                band_p50_m: m(r.band.quantiles.p50),
                band_p97_5_m: m(r.band.quantiles.p97_5),
                law: r.law.clone(),
                warnings: r.warnings.join("; "),
            }
        })
        .collect();
    to_csv(
        &rows,
        &[
            "fault",
            "segment_length_mean_m",
            "segment_length_sd_m",
            "omega_mean_deg",
            "paper_printed",
            "ours_lo_m",
            "ours_hi_m",
            "lo_diff_pct",
            "hi_diff_pct",
            "reproduced",
            "seismogenic_depth_lo_m",
            "seismogenic_depth_hi_m",
            "seismogenic_depth_source",
            "band_p2_5_m",
            "band_p50_m",
            "band_p97_5_m",
            "law",
            "warnings",
        ],
    )
}

/// Vertical layout of the figure: body headers and one slot per system, top to bottom.
struct Layout {
    /// (body, y of its header)
    headers: Vec<(Body, f64)>,
    /// y of each result's slot, in `results` order.
    rows: Vec<f64>,
    /// Total height in slot units.
    height: f64,
}

fn layout(results: &[SystemResult]) -> Layout {
    let mut bodies: Vec<Body> = Vec::new();
    for r in results {
        if !bodies.contains(&r.system.body) {
            bodies.push(r.system.body);
        }
    }
    let mut rows = vec![0.0; results.len()];
    let mut headers = Vec::new();
    let mut y = 0.0;
    for b in bodies {
        y += 0.9;
        headers.push((b, y));
        for (i, r) in results.iter().enumerate() {
            if r.system.body == b {
                y += 1.0;
                rows[i] = y;
            }
        }
        y += 0.2;
    }
    Layout {
        headers,
        rows,
        height: y + 0.3,
    }
}

/// The 1-2-5 step at or above (`up`) or at or below `v` > 0.
fn nice(v: f64, up: bool) -> f64 {
    let e = 10f64.powf(v.log10().floor());
    let steps = [1.0, 2.0, 5.0, 10.0];
    if up {
        steps
            .iter()
            .map(|k| k * e)
            .find(|x| *x >= v * (1.0 - 1e-12))
            .unwrap_or(10.0 * e)
    } else {
        steps
            .iter()
            .rev()
            .map(|k| k * e)
            .find(|x| *x <= v * (1.0 + 1e-12))
            .unwrap_or(e)
    }
}

/// "Beavan et al. (2012)" → "Beavan 2012", "Nazareth and Hauksson (2004)" → "Nazareth &
/// Hauksson 2004"; other sources cut to 24 characters' width (with "…", brackets closed).
fn short_source(s: &str) -> String {
    if s.contains("; ") {
        return s
            .split("; ")
            .map(short_source)
            .collect::<Vec<_>>()
            .join("; ");
    }
    let s = s.trim();
    if let (Some(i), true) = (s.rfind(" ("), s.ends_with(')')) {
        let year = &s[i + 2..s.len() - 1];
        let who = s[..i].replace(" et al.", "").replace(" and ", " & ");
        if year.len() == 4 && year.chars().all(|c| c.is_ascii_digit()) {
            return format!("{who} {year}");
        }
    }
    ellipsize(
        s,
        text_width_px("abcdefghijklmnopqrstuvwx", 11.0 / 1.24),
        11.0 / 1.24,
    )
}

/// Colours of the figure's elements.
const BAND: RGBColor = RGBColor(31, 119, 180);
const INTERVAL: RGBColor = RGBColor(20, 20, 20);
const PAPER: RGBColor = RGBColor(230, 120, 20);
const ESTIMATE: RGBColor = RGBColor(44, 160, 44);
const FLAG: RGBColor = RGBColor(200, 30, 30);
const WARN: RGBColor = RGBColor(150, 60, 170);

/// The widest thickness axis the figure draws [decades]: a wider range is bounded to this many
/// decades about the systems' medians, and what lies beyond is cut at the axis's edge (marked,
/// and named in a warning).
pub const MAX_DECADES: f64 = 6.0;

/// The thickness axis [km]: its ends and the systems with a value beyond them (cut).
struct Axis {
    lo: f64,
    hi: f64,
    warnings: Vec<String>,
}

/// Every value a system draws [km], finite or not.
fn values_km(r: &SystemResult) -> Vec<f64> {
    let q = r.band.quantiles;
    let mut v = vec![
        q.p2_5,
        q.p16,
        q.p50,
        q.p84,
        q.p97_5,
        r.interval.lo_m,
        r.interval.hi_m,
    ];
    if let Some(p) = &r.system.paper {
        v.extend([p.lo_m, p.hi_m]);
    }
    v.extend(r.system.estimates.iter().flat_map(|e| [e.lo_m, e.hi_m]));
    v.into_iter().map(|x| x / 1000.0).collect()
}

fn axis(results: &[SystemResult]) -> Axis {
    let ok = |v: &f64| v.is_finite() && *v > 0.0;
    let all: Vec<f64> = results.iter().flat_map(values_km).filter(ok).collect();
    let mut warnings = Vec::new();
    let bad: Vec<&str> = results
        .iter()
        .filter(|r| values_km(r).iter().any(|v| !ok(v)))
        .map(|r| r.system.id.as_str())
        .collect();
    if !bad.is_empty() {
        warnings.push(format!(
            "thickness_bands.svg: values that are not finite and positive are not drawn ({})",
            bad.join(", ")
        ));
    }
    let (lo, hi) = all
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    if !lo.is_finite() {
        return Axis {
            lo: 1.0,
            hi: 10.0,
            warnings,
        };
    }
    // The axis ends at the 1-2-5 steps just outside the data (not whole decades: an axis to
    // 1000 km for data up to 140 km left a third of the figure empty).
    let (mut a, mut b) = (nice(lo / 1.15, false), nice(hi * 1.15, true));
    if (b / a).log10() > MAX_DECADES {
        // about the medians (where the bands are), MAX_DECADES wide
        let med: Vec<f64> = results
            .iter()
            .map(|r| r.band.quantiles.p50 / 1000.0)
            .filter(ok)
            .collect();
        let (m0, m1) = med
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(x, y), v| {
                (x.min(*v), y.max(*v))
            });
        let centre = if m0.is_finite() {
            (m0 * m1).sqrt()
        } else {
            (lo * hi).sqrt()
        };
        let half = 10f64.powf(MAX_DECADES / 2.0);
        a = nice(centre / half, true);
        b = nice(centre * half, false);
        let cut: Vec<&str> = results
            .iter()
            .filter(|r| {
                values_km(r)
                    .iter()
                    .filter(|v| ok(v))
                    .any(|v| *v < a || *v > b)
            })
            .map(|r| r.system.id.as_str())
            .collect();
        warnings.push(format!(
            "thickness_bands.svg: the values span {:.0} decades ({lo:.3e}–{hi:.3e} km); the axis is \
             bounded to {} – {} km and what lies beyond is cut at its edge (arrowheads): {}",
            hi.log10() - lo.log10(),
            fmt_tick(a),
            fmt_tick(b),
            cut.join(", ")
        ));
    }
    Axis {
        lo: a,
        hi: b,
        warnings,
    }
}

/// The figure's width and its columns [px].
const WIDTH: u32 = 1100;
/// Width of the label column left of the plot [px].
const LEFT: u32 = 340;
const RIGHT_MARGIN: u32 = 30;
/// Width a system's name and its sources may take [px].
const NAME_W: f64 = 332.0 - 26.0 - 8.0;
/// Font of the systems' names and the tick labels [px].
const LABEL_FONT: f64 = 13.0 / 1.24;
/// Height of one system's slot [px].
const ROW_PX: f64 = 34.0;

/// The plot's chart: x is log10 of the thickness in km, y the slots (0 at the top, down to
/// −height).
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Finite and positive: a value the log axis can draw.
fn drawable(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

/// \[m\] → \[km\].
fn km(v: f64) -> f64 {
    v / 1000.0
}

/// The thickness axis as drawn: its ends [km].
#[derive(Clone, Copy)]
struct Scale {
    lo: f64,
    hi: f64,
}

impl Scale {
    /// Whether `v` [km] lies beyond the axis's ends (and is cut there).
    fn beyond(&self, v: f64) -> bool {
        v < self.lo * (1.0 - 1e-9) || v > self.hi * (1.0 + 1e-9)
    }

    /// The chart's x of `v` [km], held at the axis's ends.
    fn x(&self, v: f64) -> f64 {
        v.clamp(self.lo, self.hi).log10()
    }
}

/// The chart's caption: the law, and whether a system's fit is at the edge.
fn caption(results: &[SystemResult]) -> String {
    let Some(law) = results.first().map(|r| r.law.as_str()) else {
        return "Thickness T = S / f(ω): no system inverted".to_string();
    };
    let edge = results
        .iter()
        .any(|r| r.warnings.iter().any(|w| w.contains("at the edge")));
    format!(
        "Thickness T = S / f(ω), law: {law}{}",
        if edge {
            " — AT THE EDGE (a step): read the band"
        } else {
            ""
        }
    )
}

/// What the plot draws, for the legend.
struct Drawn {
    /// A range under 3 px wide (a diamond).
    single: bool,
    /// A paper's printed range.
    paper: bool,
    /// An independent estimate wider than 3 px.
    est_range: bool,
    /// A value beyond the axis (cut at its edge).
    cut: bool,
    /// A printed range interval mode does not reproduce (red `*`).
    flagged: bool,
    /// A warning about the law (purple `!`).
    warned: bool,
}

impl Drawn {
    /// What `results` draw on `scale`, at `px_per_decade` [px].
    fn of(results: &[SystemResult], scale: Scale, px_per_decade: f64) -> Self {
        let narrow = |a: f64, b: f64| ((b / a).log10().abs() * px_per_decade) < 3.0;
        let mut d = Drawn {
            single: false,
            paper: false,
            est_range: false,
            cut: false,
            flagged: results
                .iter()
                .any(|r| r.reproduction.as_ref().is_some_and(|x| !x.reproduced())),
            warned: results.iter().any(|r| !r.warnings.is_empty()),
        };
        for r in results {
            let iv = (km(r.interval.lo_m), km(r.interval.hi_m));
            d.single |= drawable(iv.0) && drawable(iv.1) && narrow(iv.0, iv.1);
            if let Some(p) = &r.system.paper {
                d.paper = true;
                d.single |= drawable(p.lo_m) && drawable(p.hi_m) && narrow(km(p.lo_m), km(p.hi_m));
            }
            for e in &r.system.estimates {
                if drawable(e.lo_m) && drawable(e.hi_m) {
                    if narrow(km(e.lo_m), km(e.hi_m)) {
                        d.single = true;
                    } else {
                        d.est_range = true;
                    }
                }
            }
            d.cut |= values_km(r)
                .into_iter()
                .filter(|v| drawable(*v))
                .any(|v| scale.beyond(v));
        }
        d
    }

    /// The legend's entries: the marks drawn.
    fn entries(&self, any: bool) -> Vec<Entry> {
        let line = |colour: RGBColor, width: u32, text: &str| {
            Entry::new(
                Key::Line {
                    colour,
                    width,
                    dashed: false,
                },
                text,
            )
        };
        let mut entries = Vec::new();
        if any {
            entries.push(line(
                BAND,
                7,
                "ours: 68 % band (thick), 95 % (thin), median (ring)",
            ));
            entries.push(line(INTERVAL, 3, "ours: interval (the paper's arithmetic)"));
        }
        if self.paper {
            entries.push(line(PAPER, 3, "the paper's printed range"));
        }
        if self.est_range {
            entries.push(line(
                ESTIMATE,
                3,
                "independent estimate (sources under each name)",
            ));
        }
        if self.single {
            entries.push(Entry::new(
                Key::Diamond(RGBColor(110, 110, 110)),
                "a single value (under 3 px wide), in its colour",
            ));
        }
        if self.cut {
            entries.push(Entry::new(
                Key::None,
                "▸ a range cut at the axis's edge (see the note)",
            ));
        }
        if self.flagged {
            entries.push(Entry::new(
                Key::None,
                "* (red) printed range not reproduced",
            ));
        }
        if self.warned {
            entries.push(Entry::new(
                Key::None,
                "! (purple) law warning (see thickness.csv)",
            ));
        }
        entries
    }
}

/// `reports/thickness_bands.svg` and its warnings: for each system, our 95 % band (thin blue),
/// 68 % band (thick blue) and median (ring), our interval (black), the paper's printed range
/// (orange) and the independent estimates (green), grouped by body, on a log axis of thickness
/// in km. A range under 3 px wide (a single value) is a diamond in its colour. A red `*` marks
/// a system whose printed range interval mode does not reproduce; a purple `!` a system with a
/// warning about the law (ω outside the fit's data, a fit at the edge). The legend lists what
/// is drawn. An axis wider than [`MAX_DECADES`] is bounded, the values beyond it cut at its
/// edge, and a warning says so (in the figure too).
pub fn thickness_bands_svg(results: &[SystemResult]) -> Result<Figure> {
    thickness_bands_svg_noting(results, &[])
}

/// [`thickness_bands_svg`] with `notes` printed under the legend (after the axis's warnings),
/// e.g. which systems the law was not used on; they are not returned as warnings.
pub fn thickness_bands_svg_noting(results: &[SystemResult], notes: &[String]) -> Result<Figure> {
    let lay = layout(results);
    let Axis {
        lo: x_lo,
        hi: x_hi,
        warnings,
    } = axis(results);
    let scale = Scale { lo: x_lo, hi: x_hi };
    let (l_lo, l_hi) = (x_lo.log10(), x_hi.log10());
    let plot_w = (WIDTH - LEFT - RIGHT_MARGIN) as f64;

    let px_per_decade = plot_w / (l_hi - l_lo);
    let entries = Drawn::of(results, scale, px_per_decade).entries(!results.is_empty());
    let notes: Vec<String> = warnings
        .iter()
        .chain(notes)
        .flat_map(|w| wrap(w, WIDTH as f64 - 80.0, 12.0 / 1.24))
        .collect();
    let legend_h = 12 + 21 * entries.len().div_ceil(2) as u32 + 16 * notes.len() as u32 + 8;

    let chart_h = (lay.height * ROW_PX + 114.0).round() as u32;
    let height = chart_h + legend_h;
    let mut svg = String::new();
    {
        let whole = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        whole.fill(&WHITE)?;
        let (root, legend_area) = whole.split_vertically(chart_h);
        // x is log10 of the thickness in km: plotters sees a linear axis, the ticks are ours.
        let mut chart = ChartBuilder::on(&root)
            .caption(caption(results), ("sans-serif", 17))
            .margin_top(10)
            .margin_right(RIGHT_MARGIN)
            .x_label_area_size(60)
            .y_label_area_size(LEFT)
            .build_cartesian_2d(l_lo..l_hi, -lay.height..0.0)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .disable_y_axis()
            .x_labels(0)
            .y_labels(0)
            .x_desc("thickness T [km] (log scale)")
            .axis_desc_style(("sans-serif", 14))
            .draw()?;
        draw_log_ticks(&root, &chart, scale, plot_w, lay.height)?;
        draw_body_headers(&root, &mut chart, &lay, scale)?;
        for (r, &y) in results.iter().zip(&lay.rows) {
            draw_system(&root, &mut chart, r, y, scale)?;
        }

        // Legend, below the axis, with the marks the plot draws; then the warnings.
        let used = legend(&legend_area, &entries, (40, 6), 520, 2, 13)?;
        let grey = ("sans-serif", 12).into_font().color(&RGBColor(120, 40, 40));
        for (i, n) in notes.iter().enumerate() {
            legend_area.draw(&Text::new(
                n.clone(),
                (40, used.y1 as i32 + 8 + 16 * i as i32),
                grey.clone(),
            ))?;
        }
        whole.present()?;
    }
    Ok(Figure { svg, warnings })
}

/// Gridlines and labelled ticks of the log axis, at most one label per 2.2 label widths, down
/// to the axis at the bottom of `height` slots.
fn draw_log_ticks<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart<'_, DB>,
    scale: Scale,
    plot_w: f64,
    height: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x_lo, x_hi) = (scale.lo, scale.hi);
    let l_lo = x_lo.log10();
    let widest = [x_lo, x_hi]
        .iter()
        .map(|v| text_width_px(&fmt_tick(*v), LABEL_FONT))
        .fold(0.0, f64::max);
    let ticks = log_ticks(
        x_lo,
        x_hi,
        tick_budget(plot_w, widest, 1.2 * widest).min(14),
    );
    let (_, y_top) = chart.backend_coord(&(l_lo, 0.0));
    let (_, y_axis) = chart.backend_coord(&(l_lo, -height));
    for g in &ticks.grid {
        let labelled = ticks.labelled.iter().any(|l| (l - g).abs() <= 1e-9 * g);
        let (px, _) = chart.backend_coord(&(g.log10(), 0.0));
        let c = if labelled {
            RGBColor(205, 205, 205)
        } else {
            RGBColor(238, 238, 238)
        };
        root.draw(&PathElement::new(vec![(px, y_top), (px, y_axis)], c))?;
    }
    for l in &ticks.labelled {
        let (px, _) = chart.backend_coord(&(l.log10(), 0.0));
        root.draw(&PathElement::new(
            vec![(px, y_axis), (px, y_axis + 5)],
            BLACK.stroke_width(1),
        ))?;
        root.draw(&Text::new(
            fmt_tick(*l),
            (px, y_axis + 8),
            ("sans-serif", 13)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Top)),
        ))?;
    }
    Ok(())
}

/// Each body's name above its systems, and a rule under it.
fn draw_body_headers<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &mut Chart<'_, DB>,
    lay: &Layout,
    scale: Scale,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (l_lo, l_hi) = (scale.lo.log10(), scale.hi.log10());
    let header_font = ("sans-serif", 15).into_font().style(FontStyle::Bold);
    for (body, y) in &lay.headers {
        let (_, py) = chart.backend_coord(&(l_lo, -y));
        root.draw(&Text::new(
            body.display_name(),
            (12, py - 8),
            header_font.clone(),
        ))?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(l_lo, -y - 0.35), (l_hi, -y - 0.35)],
            RGBColor(190, 190, 190),
        )))?;
    }
    Ok(())
}

/// One system in its slot at `y`: its label column, then our band, our interval, the paper's
/// range and the independent estimates.
fn draw_system<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &mut Chart<'_, DB>,
    r: &SystemResult,
    y: f64,
    scale: Scale,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let s = &r.system;
    let (_, py) = chart.backend_coord(&(scale.lo.log10(), -y));
    draw_system_label(root, r, py)?;
    // Our band: 95 % thin, 68 % thick, median ring.
    let q = r.band.quantiles;
    let yb = -y + 0.28;
    draw_range(root, chart, scale, (km(q.p2_5), km(q.p97_5)), yb, BAND, 2)?;
    draw_range(root, chart, scale, (km(q.p16), km(q.p84)), yb, BAND, 7)?;
    if drawable(q.p50) && !scale.beyond(km(q.p50)) {
        chart.draw_series(std::iter::once(Circle::new(
            (scale.x(km(q.p50)), yb),
            4,
            WHITE.filled(),
        )))?;
        chart.draw_series(std::iter::once(Circle::new(
            (scale.x(km(q.p50)), yb),
            4,
            BAND.stroke_width(2),
        )))?;
    }
    // Our interval.
    let iv = (km(r.interval.lo_m), km(r.interval.hi_m));
    draw_range(root, chart, scale, iv, -y + 0.08, INTERVAL, 3)?;
    // The paper's range.
    if let Some(p) = &s.paper {
        draw_range(
            root,
            chart,
            scale,
            (km(p.lo_m), km(p.hi_m)),
            -y - 0.12,
            PAPER,
            3,
        )?;
    }
    // Independent estimates.
    for (j, e) in s.estimates.iter().enumerate() {
        let ye = -y - 0.3 - 0.09 * j as f64;
        draw_range(
            root,
            chart,
            scale,
            (km(e.lo_m), km(e.hi_m)),
            ye,
            ESTIMATE,
            3,
        )?;
    }
    Ok(())
}

/// A system's label column at the pixel row `py`: its name, the sources of its estimates, a red
/// `*` when its printed range does not reproduce and a purple `!` when its law has a warning.
fn draw_system_label<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    r: &SystemResult,
    py: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let s = &r.system;
    let flagged = r.reproduction.as_ref().is_some_and(|x| !x.reproduced());
    let label = ellipsize(&s.name, NAME_W, LABEL_FONT);
    let sources: Vec<String> = s
        .estimates
        .iter()
        .map(|e| short_source(&e.source))
        .collect();
    let ly = if sources.is_empty() { py - 7 } else { py - 13 };
    root.draw(&Text::new(label, (26, ly), ("sans-serif", 13).into_font()))?;
    if !sources.is_empty() {
        // The estimates' sources, in the order of their green bars (top to bottom).
        // Whole sources only, as many as fit in the label column.
        let mut text = String::from("estimates:");
        for (k, src) in sources.iter().enumerate() {
            let sep = if k == 0 { " " } else { "; " };
            let next = format!("{text}{sep}{src}");
            if k > 0 && text_width_px(&format!("{next} …"), 11.0 / 1.24) > NAME_W {
                text.push_str(" …");
                break;
            }
            text = next;
        }
        root.draw(&Text::new(
            ellipsize(&text, NAME_W, 11.0 / 1.24),
            (26, py + 3),
            ("sans-serif", 11).into_font().color(&RGBColor(90, 90, 90)),
        ))?;
    }
    if flagged {
        root.draw(&Text::new(
            "*",
            (332, py - 9),
            ("sans-serif", 18).into_font().color(&FLAG),
        ))?;
    }
    if !r.warnings.is_empty() {
        root.draw(&Text::new(
            "!",
            (14, py - 9),
            ("sans-serif", 18)
                .into_font()
                .style(FontStyle::Bold)
                .color(&WARN),
        ))?;
    }
    Ok(())
}

/// A range (lo, hi) [km] at the slot height `y`, drawn as a line of width `w`; one under 3 px
/// wide (a single value) is a diamond of its colour; an end beyond the axis is cut at its edge
/// with an arrowhead. Nothing when an end is not drawable.
fn draw_range<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart<'_, DB>,
    scale: Scale,
    (lo, hi): (f64, f64),
    y: f64,
    c: RGBColor,
    w: u32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    if !(drawable(lo) && drawable(hi)) {
        return Ok(());
    }
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    let a = chart.backend_coord(&(scale.x(lo), y));
    let b = chart.backend_coord(&(scale.x(hi), y));
    if (b.0 - a.0).abs() < 3 && !scale.beyond(lo) && !scale.beyond(hi) {
        let m = (a.0 + b.0) / 2;
        root.draw(&Polygon::new(
            vec![(m, a.1 - 5), (m + 5, a.1), (m, a.1 + 5), (m - 5, a.1)],
            c.filled(),
        ))?;
    } else {
        root.draw(&PathElement::new(vec![a, b], c.stroke_width(w)))?;
    }
    for (v, at, dir) in [(lo, a, -1), (hi, b, 1)] {
        if scale.beyond(v) {
            root.draw(&Polygon::new(
                vec![(at.0 + 7 * dir, at.1), (at.0, at.1 - 5), (at.0, at.1 + 5)],
                c.filled(),
            ))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_results_give_headers_and_a_valid_figure() {
        let csv = thickness_csv(&[]).unwrap();
        assert_eq!(csv.trim_end(), THICKNESS_HEADER.join(","));
        assert_eq!(table3_csv(&[]).unwrap().lines().count(), 1);
        let fig = thickness_bands_svg(&[]).unwrap();
        assert!(roxmltree::Document::parse(&fig.svg).is_ok());
    }

    #[test]
    fn axis_ends_and_source_labels() {
        assert_eq!(nice(140.0 * 1.15, true), 200.0);
        assert_eq!(nice(1.45 / 1.15, false), 1.0);
        assert_eq!(nice(0.37, false), 0.2);
        assert_eq!(nice(5.0, true), 5.0);
        assert_eq!(short_source("Beavan et al. (2012)"), "Beavan 2012");
        assert_eq!(
            short_source("Nazareth and Hauksson (2004)"),
            "Nazareth & Hauksson 2004"
        );
        assert_eq!(short_source("Kalousova (2017)"), "Kalousova 2017");
        assert_eq!(short_source("field notes"), "field notes");
        assert_eq!(
            short_source("Nazareth and Hauksson (2004); Magistrale et al. (1989)"),
            "Nazareth & Hauksson 2004; Magistrale 1989"
        );
    }

    fn paper_results() -> Vec<SystemResult> {
        let cat = crate::inversion::Catalogue::paper();
        let law = crate::inversion::LawSource::Published;
        let opts = crate::inversion::BandOptions::new(2000, 1).unwrap();
        crate::inversion::invert_catalogue(&cat, &law, &opts).unwrap()
    }

    fn texts(svg: &str) -> Vec<String> {
        super::super::svg::text_boxes(svg)
            .into_iter()
            .map(|t| t.text)
            .collect()
    }

    /// The x axis's labels (the one horizontal tick axis).
    fn x_labels(svg: &str) -> Vec<f64> {
        let axes: Vec<_> = super::super::svg::tick_axes(svg)
            .into_iter()
            .filter(|a| a.horizontal)
            .collect();
        assert_eq!(axes.len(), 1, "{axes:?}");
        axes[0].labels.iter().map(|l| l.0).collect()
    }

    #[test]
    fn the_figure_passes_the_checks_with_one_two_and_thirty_systems() {
        let paper = paper_results();
        let mut thirty = Vec::new();
        for k in 0..30 {
            let mut r = paper[k % paper.len()].clone();
            r.system.id = format!("{}_{k}", r.system.id);
            thirty.push(r);
        }
        for (what, results) in [
            ("one", paper[..1].to_vec()),
            ("two", paper[..2].to_vec()),
            ("thirteen", paper.clone()),
            ("thirty", thirty),
        ] {
            let fig = thickness_bands_svg(&results).unwrap();
            let p = super::super::svg::figure_problems(&fig.svg);
            assert!(p.is_empty(), "{what}: {p:?}");
            assert!(fig.warnings.is_empty(), "{what}: {:?}", fig.warnings);
            assert!(x_labels(&fig.svg).len() >= 2, "{what}");
        }
    }

    #[test]
    fn a_two_system_log_axis_is_labelled_between_its_decades_without_a_mesh_of_gridlines() {
        let paper = paper_results();
        let fig = thickness_bands_svg(&paper[..2]).unwrap();
        let labels = x_labels(&fig.svg);
        // Greendale West and East, 2.4–14 km: labels in the decade, not just 10 (twice)
        assert!(labels.len() >= 3, "{labels:?}");
        assert!(labels.iter().any(|v| *v > 1.0 && *v < 10.0), "{labels:?}");
        // gridlines at most 1–9 per decade: no 0.1 km mesh
        let grid = fig.svg.matches("stroke=\"#EEEEEE\"").count()
            + fig.svg.matches("stroke=\"#CDCDCD\"").count();
        assert!(grid <= 20, "{grid} gridlines");
    }

    #[test]
    fn a_long_name_is_cut_with_an_ellipsis_and_its_brackets_closed() {
        let mut paper = paper_results();
        // the whole name when it fits (it was cut at 44 characters, its ")" lost)
        let t = texts(&thickness_bands_svg(&paper).unwrap().svg);
        assert!(
            t.iter()
                .any(|x| x == "Johnson and Homestead Valleys (incl. Landers)"),
            "{t:?}"
        );
        let j = paper
            .iter()
            .position(|r| r.system.id == "johnson_homestead_valleys")
            .unwrap();
        paper[j].system.name =
            "Johnson and Homestead Valleys (incl. Landers, Emerson and Camp Rock faults)".into();
        let t = texts(&thickness_bands_svg(&paper).unwrap().svg);
        let johnson = t
            .iter()
            .find(|x| x.starts_with("Johnson and Homestead Valleys"))
            .unwrap();
        assert!(johnson.ends_with("…)"), "{johnson}");
        // Ganymede's and Enceladus's estimates include single values: a diamond in the legend.
        assert!(
            t.iter()
                .any(|x| x == "a single value (under 3 px wide), in its colour")
        );
        assert!(t.iter().any(|x| x.contains("Beavan 2012")));
        assert!(
            t.iter()
                .any(|x| x == "* (red) printed range not reproduced")
        );
    }

    #[test]
    fn the_legend_lists_only_what_is_drawn() {
        let paper = paper_results();
        // Greendale East: reproduced, two estimate ranges, no single value; without a law
        // warning
        let mut one = paper[..1].to_vec();
        assert_eq!(one[0].system.id, "greendale_east");
        one[0].warnings.clear();
        let t = texts(&thickness_bands_svg(&one).unwrap().svg);
        assert!(
            t.iter().any(|x| x.starts_with("independent estimate")),
            "{t:?}"
        );
        for absent in ["a single value", "* (red)", "! (purple)", "▸"] {
            assert!(!t.iter().any(|x| x.starts_with(absent)), "{absent}: {t:?}");
        }
        // with one, the `!` and its entry
        let mut warned = one.clone();
        warned[0].warnings.push("ω outside the law's data".into());
        let t = texts(&thickness_bands_svg(&warned).unwrap().svg);
        assert!(t.iter().any(|x| x == "!"), "{t:?}");
        assert!(t.iter().any(|x| x.starts_with("! (purple)")), "{t:?}");
        // without the paper's range and the estimates, neither is in the legend
        let mut bare = one[0].clone();
        bare.system.paper = None;
        bare.reproduction = None;
        bare.system.estimates.clear();
        let t = texts(&thickness_bands_svg(&[bare]).unwrap().svg);
        assert!(!t.iter().any(|x| x.contains("printed range")), "{t:?}");
        assert!(
            !t.iter().any(|x| x.starts_with("independent estimate")),
            "{t:?}"
        );
        assert!(t.iter().any(|x| x.starts_with("ours: interval")), "{t:?}");
    }

    #[test]
    fn a_range_of_500_decades_is_bounded_with_a_warning() {
        let paper = paper_results();
        let mut rs = paper[..2].to_vec();
        rs[1].band.quantiles.p2_5 = 1e-247;
        rs[1].band.quantiles.p97_5 = 1e253;
        rs[1].interval.hi_m = f64::INFINITY;
        let fig = thickness_bands_svg(&rs).unwrap();
        assert_eq!(fig.warnings.len(), 2, "{:?}", fig.warnings);
        assert!(fig.warnings[0].contains("not finite"), "{:?}", fig.warnings);
        assert!(
            fig.warnings[1].contains("500 decades") && fig.warnings[1].contains(&rs[1].system.id),
            "{:?}",
            fig.warnings
        );
        let labels = x_labels(&fig.svg);
        let decades = (labels.last().unwrap() / labels[0]).log10();
        assert!(
            decades <= MAX_DECADES + 1e-9 && labels.len() >= 2,
            "{labels:?}"
        );
        let p = super::super::svg::figure_problems(&fig.svg);
        assert!(p.is_empty(), "{p:?}");
        let t = texts(&fig.svg);
        assert!(t.iter().any(|x| x.starts_with("▸ a range cut")), "{t:?}");
    }

    #[test]
    fn rounding_leaves_no_binary_residue() {
        assert_eq!(round_to(6205.153428, 0.1).to_string(), "6205.2");
        assert_eq!(round_to(13.3700004, 0.001).to_string(), "13.37");
    }
}
