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
use plotters::coord::combinators::IntoLogRange;
use plotters::prelude::*;
use serde::Serialize;

use super::svg::{Entry, Key, legend};
use crate::inversion::{Body, SystemResult};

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
    pub interval_lo_m: f64,
    /// Interval mode, upper bound \[m\].
    pub interval_hi_m: f64,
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
    pub band_p2_5_m: f64,
    /// Band 16 % quantile \[m\].
    pub band_p16_m: f64,
    /// Band median \[m\].
    pub band_p50_m: f64,
    /// Band 84 % quantile \[m\].
    pub band_p84_m: f64,
    /// Band 97.5 % quantile \[m\].
    pub band_p97_5_m: f64,
    /// Monte-Carlo samples.
    pub n_samples: usize,
    /// Draws rejected and redrawn (ω outside (0°, 90°), S ≤ 0 or f(ω) ≤ 0).
    pub n_rejected: u64,
    /// Master seed of band mode.
    pub seed: u64,
    /// Independent estimates the paper compares with.
    pub n_estimates: usize,
    /// Of those, how many overlap our 95 % band.
    pub n_estimates_overlapping_band95: usize,
    /// Section of the paper.
    pub section: String,
    /// Warnings about the law on this system (ω outside the fit's data, a fit at the edge),
    /// separated by `; `; empty when none.
    pub warnings: String,
}

impl ThicknessRow {
    /// The row for one result.
    pub fn new(r: &SystemResult) -> Self {
        let s = &r.system;
        let q = r.band.quantiles;
        let m = |x: f64| round_to(x, 0.1);
        let overlapping = s
            .estimates
            .iter()
            .filter(|e| e.hi_m >= q.p2_5 && e.lo_m <= q.p97_5)
            .count();
        let rep = r.reproduction.as_ref();
        ThicknessRow {
            id: s.id.clone(),
            body: s.body.as_str().to_string(),
            name: s.name.clone(),
            measured: s.measured.as_str().to_string(),
            law: r.law.clone(),
            interval_rule: s.interval_rule.as_str().to_string(),
            interval_lo_m: m(r.interval.lo_m),
            interval_hi_m: m(r.interval.hi_m),
            paper_printed: s
                .paper
                .as_ref()
                .map(|p| p.printed.clone())
                .unwrap_or_default(),
            paper_lo_m: s.paper.as_ref().map(|p| p.lo_m),
            paper_hi_m: s.paper.as_ref().map(|p| p.hi_m),
            lo_diff_pct: rep.map(|x| round_to(100.0 * x.lo.rel_diff, 0.01)),
            hi_diff_pct: rep.map(|x| round_to(100.0 * x.hi.rel_diff, 0.01)),
            reproduced: rep.map(|x| x.reproduced()),
            discrepancy: rep.map(|x| x.discrepancy()).unwrap_or_default(),
            band_p2_5_m: m(q.p2_5),
            band_p16_m: m(q.p16),
            band_p50_m: m(q.p50),
            band_p84_m: m(q.p84),
            band_p97_5_m: m(q.p97_5),
            n_samples: r.band.n_samples,
            n_rejected: r.band.n_rejected,
            seed: r.options.seed,
            n_estimates: s.estimates.len(),
            n_estimates_overlapping_band95: overlapping,
            section: s.section.clone(),
            warnings: r.warnings.join("; "),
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

const THICKNESS_HEADER: [&str; 27] = [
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
];

/// `reports/thickness.csv` as text (columns of [`ThicknessRow`]).
pub fn thickness_csv(results: &[SystemResult]) -> Result<String> {
    let rows: Vec<ThicknessRow> = results.iter().map(ThicknessRow::new).collect();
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
/// Hauksson 2004"; other sources cut to 24 characters.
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
    s.chars().take(24).collect()
}

/// Colours of the figure's elements.
const BAND: RGBColor = RGBColor(31, 119, 180);
const INTERVAL: RGBColor = RGBColor(20, 20, 20);
const PAPER: RGBColor = RGBColor(230, 120, 20);
const ESTIMATE: RGBColor = RGBColor(44, 160, 44);
const FLAG: RGBColor = RGBColor(200, 30, 30);
const WARN: RGBColor = RGBColor(150, 60, 170);

/// `reports/thickness_bands.svg` as text: for each system, our 95 % band (thin blue), 68 % band
/// (thick blue) and median (dot), our interval (black), the paper's printed range (orange) and the
/// independent estimates (green; a diamond for a single value), grouped by body, on a log axis of
/// thickness in km. A red `*` marks a system whose printed range interval mode does not reproduce;
/// a purple `!` a system with a warning about the law (ω outside the fit's data, a fit at the edge).
pub fn thickness_bands_svg(results: &[SystemResult]) -> Result<String> {
    let caption = |results: &[SystemResult]| {
        let law = results.first().map(|r| r.law.as_str()).unwrap_or("paper");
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
    };
    let lay = layout(results);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for r in results {
        let q = r.band.quantiles;
        let mut vals = vec![q.p2_5, q.p97_5, r.interval.lo_m, r.interval.hi_m];
        if let Some(p) = &r.system.paper {
            vals.extend([p.lo_m, p.hi_m]);
        }
        vals.extend(r.system.estimates.iter().flat_map(|e| [e.lo_m, e.hi_m]));
        for v in vals.into_iter().filter(|v| v.is_finite() && *v > 0.0) {
            lo = lo.min(v / 1000.0);
            hi = hi.max(v / 1000.0);
        }
    }
    if !lo.is_finite() {
        (lo, hi) = (1.0, 10.0);
    }
    // The axis ends at the 1-2-5 steps just outside the data (not whole decades: an axis to
    // 1000 km for data up to 140 km left a third of the figure empty).
    let (x_lo, x_hi) = (nice(lo / 1.15, false), nice(hi * 1.15, true));

    let width = 1100u32;
    let row_px = 34.0;
    let height = (lay.height * row_px + 210.0).round() as u32;
    let mut svg = String::new();
    {
        let whole = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        whole.fill(&WHITE)?;
        let (root, legend_area) = whole.split_vertically(height - 96);
        let mut chart = ChartBuilder::on(&root)
            .caption(caption(results), ("sans-serif", 17))
            .margin_top(10)
            .margin_right(30)
            .x_label_area_size(60)
            .y_label_area_size(340)
            .build_cartesian_2d((x_lo..x_hi).log_scale(), -lay.height..0.0)?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .disable_y_axis()
            .y_labels(0)
            .x_desc("thickness T [km] (log scale)")
            .x_label_formatter(&|v| {
                if *v >= 1.0 {
                    format!("{v:.0}")
                } else {
                    format!("{v}")
                }
            })
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;

        let label_font = ("sans-serif", 13).into_font();
        let header_font = ("sans-serif", 15).into_font().style(FontStyle::Bold);
        for (body, y) in &lay.headers {
            let (_, py) = chart.backend_coord(&(x_lo, -y));
            root.draw(&Text::new(
                body.display_name(),
                (12, py - 8),
                header_font.clone(),
            ))?;
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(x_lo, -y - 0.35), (x_hi, -y - 0.35)],
                RGBColor(190, 190, 190),
            )))?;
        }
        // A range drawn as a line; one narrower than 3 px (a single value) gets a tick across it
        // so that it stays visible.
        macro_rules! range {
            ($lo:expr, $hi:expr, $y:expr, $c:expr, $w:expr) => {{
                let a = chart.backend_coord(&($lo, $y));
                let b = chart.backend_coord(&($hi, $y));
                root.draw(&PathElement::new(vec![a, b], $c.stroke_width($w)))?;
                if (b.0 - a.0).abs() < 3 {
                    let m = (a.0 + b.0) / 2;
                    root.draw(&PathElement::new(
                        vec![(m, a.1 - 5), (m, a.1 + 5)],
                        $c.stroke_width(2),
                    ))?;
                }
            }};
        }
        let small_grey = ("sans-serif", 11).into_font().color(&RGBColor(90, 90, 90));
        for (r, &y) in results.iter().zip(&lay.rows) {
            let km = |v: f64| v / 1000.0;
            let s = &r.system;
            let flagged = r.reproduction.as_ref().is_some_and(|x| !x.reproduced());
            let (_, py) = chart.backend_coord(&(x_lo, -y));
            let label: String = s.name.chars().take(44).collect();
            let sources: Vec<String> = s
                .estimates
                .iter()
                .map(|e| short_source(&e.source))
                .collect();
            let ly = if sources.is_empty() { py - 7 } else { py - 13 };
            root.draw(&Text::new(label, (26, ly), label_font.clone()))?;
            if !sources.is_empty() {
                // The estimates' sources, in the order of their green bars (top to bottom).
                // Whole sources only, as many as fit in the label column (52 characters).
                let mut text = String::from("estimates:");
                for (k, src) in sources.iter().enumerate() {
                    let sep = if k == 0 { " " } else { "; " };
                    if k > 0 && text.chars().count() + sep.len() + src.chars().count() > 50 {
                        text.push_str(" …");
                        break;
                    }
                    text.push_str(sep);
                    text.push_str(src);
                }
                root.draw(&Text::new(text, (26, py + 3), small_grey.clone()))?;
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
            // Our band: 95 % thin, 68 % thick, median dot.
            let q = r.band.quantiles;
            let yb = -y + 0.28;
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(km(q.p2_5), yb), (km(q.p97_5), yb)],
                BAND.stroke_width(2),
            )))?;
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(km(q.p16), yb), (km(q.p84), yb)],
                BAND.stroke_width(7),
            )))?;
            chart.draw_series(std::iter::once(Circle::new(
                (km(q.p50), yb),
                4,
                WHITE.filled(),
            )))?;
            chart.draw_series(std::iter::once(Circle::new(
                (km(q.p50), yb),
                4,
                BAND.stroke_width(2),
            )))?;
            // Our interval.
            let yi = -y + 0.08;
            range!(km(r.interval.lo_m), km(r.interval.hi_m), yi, INTERVAL, 3);
            // The paper's range.
            if let Some(p) = &s.paper {
                let yp = -y - 0.12;
                range!(km(p.lo_m), km(p.hi_m), yp, PAPER, 3);
            }
            // Independent estimates.
            for (j, e) in s.estimates.iter().enumerate() {
                let ye = -y - 0.3 - 0.09 * j as f64;
                if e.hi_m > e.lo_m {
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![(km(e.lo_m), ye), (km(e.hi_m), ye)],
                        ESTIMATE.stroke_width(3),
                    )))?;
                } else {
                    let (px, pye) = chart.backend_coord(&(km(e.lo_m), ye));
                    root.draw(&Polygon::new(
                        vec![(px, pye - 5), (px + 5, pye), (px, pye + 5), (px - 5, pye)],
                        ESTIMATE.filled(),
                    ))?;
                }
            }
        }

        // Legend, below the axis, with the marks the plot draws.
        let entries = [
            Entry::new(
                Key::Line {
                    colour: BAND,
                    width: 7,
                    dashed: false,
                },
                "ours: 68 % band (thick), 95 % (thin), median (ring)",
            ),
            Entry::new(
                Key::Line {
                    colour: INTERVAL,
                    width: 3,
                    dashed: false,
                },
                "ours: interval (the paper's arithmetic)",
            ),
            Entry::new(
                Key::Line {
                    colour: PAPER,
                    width: 3,
                    dashed: false,
                },
                "the paper's printed range",
            ),
            Entry::new(
                Key::Line {
                    colour: ESTIMATE,
                    width: 3,
                    dashed: false,
                },
                "independent estimate, a range (sources under each name)",
            ),
            Entry::new(
                Key::Diamond(ESTIMATE),
                "independent estimate, a single value",
            ),
            Entry::new(
                Key::None,
                "a range of one value is drawn with a tick across it",
            ),
            Entry::new(Key::None, "* (red) printed range not reproduced"),
            Entry::new(Key::None, "! (purple) law warning (see thickness.csv)"),
        ];
        legend(&legend_area, &entries, (40, 6), 520, 2, 13)?;
        whole.present()?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_results_give_headers_and_a_valid_figure() {
        let csv = thickness_csv(&[]).unwrap();
        assert_eq!(csv.trim_end(), THICKNESS_HEADER.join(","));
        assert_eq!(table3_csv(&[]).unwrap().lines().count(), 1);
        let svg = thickness_bands_svg(&[]).unwrap();
        assert!(roxmltree::Document::parse(&svg).is_ok());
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

    #[test]
    fn the_figure_is_readable_and_a_single_value_range_is_visible() {
        let cat = crate::inversion::Catalogue::paper();
        let law = crate::inversion::LawSource::Published;
        let opts = crate::inversion::BandOptions::new(2000, 1).unwrap();
        let results = crate::inversion::invert_catalogue(&cat, &law, &opts).unwrap();
        let svg = thickness_bands_svg(&results).unwrap();
        let problems = super::super::svg::text_problems(&svg);
        assert!(problems.is_empty(), "{problems:?}");
        // Ganymede's and Enceladus's estimates include single values: a diamond in the legend.
        assert!(svg.contains("independent estimate, a single value"));
        assert!(svg.contains("Beavan 2012"));
    }

    #[test]
    fn rounding_leaves_no_binary_residue() {
        assert_eq!(round_to(6205.153428, 0.1).to_string(), "6205.2");
        assert_eq!(round_to(13.3700004, 0.001).to_string(), "13.37");
    }
}
