//! Reports of the thickness inversion, rendered into strings (the CLI writes them):
//! - [`thickness_csv`]: `reports/thickness.csv`, one row per system (interval, band, paper's
//!   range, independent estimates, discrepancy flag), lengths in metres;
//! - [`table3_csv`]: `reports/table3_reproduction.csv`, the paper's Table 3 beside ours, in km
//!   as the table prints them;
//! - [`thickness_bands_svg`]: `reports/thickness_bands.svg`, per system our 95 % and 68 % band
//!   and median, our interval, the paper's range and the independent estimates, grouped by
//!   body, on a log thickness axis.

use anyhow::{Context, Result};
use plotters::coord::combinators::IntoLogRange;
use plotters::prelude::*;
use serde::Serialize;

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
    /// The estimates in words: `source: lo-hi m (quantity)`, separated by `; `.
    pub independent_estimates: String,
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
        let est: Vec<String> = s
            .estimates
            .iter()
            .map(|e| format!("{}: {}-{} m ({})", e.source, e.lo_m, e.hi_m, e.quantity))
            .collect();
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
            independent_estimates: est.join("; "),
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
    String::from_utf8(bytes).context("CSV is not UTF-8")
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
    "independent_estimates",
    "section",
    "warnings",
];

/// `reports/thickness.csv` as text (columns of [`ThicknessRow`]).
pub fn thickness_csv(results: &[SystemResult]) -> Result<String> {
    let rows: Vec<ThicknessRow> = results.iter().map(ThicknessRow::new).collect();
    to_csv(&rows, &THICKNESS_HEADER)
}

/// One row of `reports/table3_reproduction.csv`. Lengths \[km\] as Table 3 prints them.
#[derive(Debug, Clone, Serialize)]
pub struct Table3Row {
    /// Fault.
    pub fault: String,
    /// Average segment length L \[km\].
    pub segment_length_mean_km: f64,
    /// Its standard deviation \[km\].
    pub segment_length_sd_km: f64,
    /// Mean angle \[deg\].
    pub omega_mean_deg: f64,
    /// The paper's predicted thickness as printed \[km\].
    pub paper_printed: String,
    /// Ours, (L − sd)/f(ω̄) \[km\].
    pub ours_lo_km: f64,
    /// Ours, (L + sd)/f(ω̄) \[km\].
    pub ours_hi_km: f64,
    /// Lower bound difference \[%\].
    pub lo_diff_pct: Option<f64>,
    /// Upper bound difference \[%\].
    pub hi_diff_pct: Option<f64>,
    /// Whether ours reproduces the printed range.
    pub reproduced: Option<bool>,
    /// Seismogenic depth, lower end \[km\].
    pub seismogenic_depth_lo_km: Option<f64>,
    /// Seismogenic depth, upper end \[km\].
    pub seismogenic_depth_hi_km: Option<f64>,
    /// Source of the seismogenic depth.
    pub seismogenic_depth_source: String,
    /// Our band, 2.5 % \[km\].
    pub band_p2_5_km: f64,
    /// Our band, median \[km\].
    pub band_p50_km: f64,
    /// Our band, 97.5 % \[km\].
    pub band_p97_5_km: f64,
    /// The law used (`paper`, or the label of the fit).
    pub law: String,
    /// Warnings about the law on this system ("; "-separated).
    pub warnings: String,
}

/// `reports/table3_reproduction.csv` as text: the systems whose `section` cites Table 3.
pub fn table3_csv(results: &[SystemResult]) -> Result<String> {
    let km = |x: f64| round_to(x / 1000.0, 0.001);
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
                segment_length_mean_km: km(s.spacing.centre()),
                segment_length_sd_km: km(s.spacing.centre() - s.spacing.ends().0),
                omega_mean_deg: round_to(s.omega.centre().to_degrees(), 1e-6),
                paper_printed: s
                    .paper
                    .as_ref()
                    .map(|p| p.printed.clone())
                    .unwrap_or_default(),
                ours_lo_km: km(r.interval.lo_m),
                ours_hi_km: km(r.interval.hi_m),
                lo_diff_pct: rep.map(|x| round_to(100.0 * x.lo.rel_diff, 0.01)),
                hi_diff_pct: rep.map(|x| round_to(100.0 * x.hi.rel_diff, 0.01)),
                reproduced: rep.map(|x| x.reproduced()),
                seismogenic_depth_lo_km: seis.map(|e| km(e.lo_m)),
                seismogenic_depth_hi_km: seis.map(|e| km(e.hi_m)),
                seismogenic_depth_source: seis.map(|e| e.source.clone()).unwrap_or_default(),
                band_p2_5_km: km(r.band.quantiles.p2_5),
                band_p50_km: km(r.band.quantiles.p50),
                band_p97_5_km: km(r.band.quantiles.p97_5),
                law: r.law.clone(),
                warnings: r.warnings.join("; "),
            }
        })
        .collect();
    to_csv(
        &rows,
        &[
            "fault",
            "segment_length_mean_km",
            "segment_length_sd_km",
            "omega_mean_deg",
            "paper_printed",
            "ours_lo_km",
            "ours_hi_km",
            "lo_diff_pct",
            "hi_diff_pct",
            "reproduced",
            "seismogenic_depth_lo_km",
            "seismogenic_depth_hi_km",
            "seismogenic_depth_source",
            "band_p2_5_km",
            "band_p50_km",
            "band_p97_5_km",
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
    let (x_lo, x_hi) = (
        10f64.powf((lo / 1.3).log10().floor()),
        10f64.powf((hi * 1.3).log10().ceil()),
    );

    let width = 1100u32;
    let row_px = 34.0;
    let height = (lay.height * row_px + 170.0).round() as u32;
    let mut svg = String::new();
    {
        let whole = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        whole.fill(&WHITE)?;
        let (root, legend) = whole.split_vertically(height - 56);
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
        for (r, &y) in results.iter().zip(&lay.rows) {
            let km = |v: f64| v / 1000.0;
            let s = &r.system;
            let flagged = r.reproduction.as_ref().is_some_and(|x| !x.reproduced());
            let (_, py) = chart.backend_coord(&(x_lo, -y));
            let label: String = s.name.chars().take(46).collect();
            root.draw(&Text::new(label, (26, py - 7), label_font.clone()))?;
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
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(km(r.interval.lo_m), yi), (km(r.interval.hi_m), yi)],
                INTERVAL.stroke_width(3),
            )))?;
            // The paper's range.
            if let Some(p) = &s.paper {
                let yp = -y - 0.12;
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(km(p.lo_m), yp), (km(p.hi_m), yp)],
                    PAPER.stroke_width(3),
                )))?;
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

        // Legend, below the axis.
        let mut ly = 14;
        let mut lx = 40;
        let entries: [(&str, RGBColor, u32); 6] = [
            (
                "ours: 95 % band (thin), 68 % (thick), median (dot)",
                BAND,
                5,
            ),
            ("ours: interval (paper's arithmetic)", INTERVAL, 3),
            ("paper's printed range", PAPER, 3),
            ("independent estimates", ESTIMATE, 3),
            ("* printed range not reproduced", FLAG, 0),
            ("! law warning (see thickness.csv)", WARN, 0),
        ];
        for (k, (text, colour, w)) in entries.into_iter().enumerate() {
            if k == 2 {
                ly += 22;
                lx = 40;
            }
            if w > 0 {
                legend.draw(&PathElement::new(
                    vec![(lx, ly), (lx + 24, ly)],
                    colour.stroke_width(w),
                ))?;
            }
            legend.draw(&Text::new(
                text,
                (lx + 30, ly - 7),
                ("sans-serif", 12).into_font().color(&colour),
            ))?;
            lx += 30 + 7 * text.chars().count() as i32 + 24;
        }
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
    fn rounding_leaves_no_binary_residue() {
        assert_eq!(round_to(6205.153428, 0.1).to_string(), "6205.2");
        assert_eq!(round_to(13.3700004, 0.001).to_string(), "13.37");
    }
}
