//! `reports/fig8_fit.svg`: the data by series, the published Equation 8, the refit and its
//! 95 % bootstrap bands (the paper's Figure 8-b, redrawn).
//!
//! * **Points**: one marker shape per series (material and source, the source named in the
//!   legend: "clay, Tchalenko 1970 (6 points)"), the colour the loading mode, told in a legend
//!   block of its own with colour swatches (not markers). The paper's Table 2 is a cross and
//!   riedel's DEM (its longer set) a triangle, as in `fig8a_dem.svg`; every point is filled
//!   (hollow means "unstable, not used" in every figure, and the points here are used).
//! * **The refit** is drawn only when the caller passes one and its solver converged; the ω
//!   ranges outside the fit's data (`FitResult::omega_range_deg`) are shaded ("no data: the
//!   refit extrapolates") and its bands stop at the data's edge and wherever the replicates'
//!   curves stop being finite, so a band never ends in a cliff of its own.
//! * **Notes**: the caller's lines (why a refit is not drawn, …) and the figure's own, under the
//!   legend.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::PlotError;
use super::svg::{
    Entry, Frame, Key, Overlay, Shape, draw_marker, ellipsize, error_bars, finish, fmt_tick,
    legend, mark, wrap,
};
use crate::dataset::{EchelonSet, Material, Method, Mode, Record};
use crate::fit::{BandPoint, FitResult};
use crate::law::ArctanLaw;

const FIG: &str = "fig8_fit.svg";
const WIDTH: u32 = 900;
const TITLE_H: u32 = 58;
const PLOT_H: u32 = 520;
/// Legend font (plotters size) and row height [px].
const LEGEND_SIZE: u32 = 13;
const ROW_H: i32 = 21;
const HEADER_H: i32 = 20;
const NOTE_H: i32 = 16;
/// Left edge of the legend and the notes, and their width [px].
const LEGEND_X: i32 = 75;
const LEGEND_W: f64 = 810.0;

fn mode_colour(m: Mode) -> RGBColor {
    match m {
        Mode::Pss => RGBColor(40, 40, 40),
        Mode::Transtension => RGBColor(0, 90, 200),
        Mode::Transpression => RGBColor(200, 100, 0),
    }
}

fn mode_name(m: Mode) -> &'static str {
    match m {
        Mode::Pss => "pure strike-slip",
        Mode::Transtension => "transtension",
        Mode::Transpression => "transpression",
    }
}

/// The grey of the legend's marker samples: a shape, not a colour.
const SAMPLE: RGBColor = RGBColor(90, 90, 90);
const RED: RGBColor = RGBColor(200, 20, 20);
/// The refit outside its data: the same red, paler.
const PALE_RED: RGBColor = RGBColor(235, 150, 150);
const PINK: RGBColor = RGBColor(250, 200, 200);
const NO_DATA: RGBColor = RGBColor(150, 150, 150);
const NO_DATA_OPACITY: f64 = 0.2;

/// A citation key in words: `tchalenko1970` → "Tchalenko 1970", `zuza2017_fig3` → "Zuza 2017
/// fig3"; the paper's Table 2 and riedel's DEM by name.
pub fn source_name(key: &str) -> String {
    match key {
        "donze2021_table2" => return "Table 2 (the paper)".into(),
        "riedel_dem" => return "riedel DEM, longer set".into(),
        "riedel_dem_quick" => return "riedel DEM, quick runs".into(),
        _ => {}
    }
    if let Some(body) = key.strip_prefix("riedel_dem_body_") {
        return format!("riedel DEM, {}'s boxes", capitalised(body));
    }
    let k = key.trim();
    let alpha: String = k.chars().take_while(|c| c.is_alphabetic()).collect();
    let rest = &k[alpha.len()..];
    let year: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
    if alpha.is_empty() || year.len() != 4 {
        return k.replace('_', " ");
    }
    let mut name: String = alpha
        .chars()
        .next()
        .map(|c| c.to_uppercase().collect::<String>())
        .unwrap_or_default();
    name.push_str(&alpha[alpha.chars().next().map_or(0, char::len_utf8)..]);
    let tail = rest[year.len()..].trim_start_matches('_').replace('_', " ");
    if tail.is_empty() {
        format!("{name} {year}")
    } else {
        format!("{name} {year} {tail}")
    }
}

/// `europa` → `Europa`.
pub fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().chain(c).collect())
        .unwrap_or_default()
}

/// Lower-case letters and digits only, for loose comparisons of names.
fn squash(s: &str) -> String {
    s.chars()
        .filter(|c| c.is_alphanumeric())
        .flat_map(char::to_lowercase)
        .collect()
}

/// One series of points: a material from one source.
struct Series<'a> {
    material: Material,
    source: &'a str,
    records: Vec<&'a Record>,
    shape: Shape,
}

/// Marker shapes left for the laboratory series (the cross and the triangle are the DEM's).
const LAB_SHAPES: usize = Shape::ALL.len() - 2;

impl Series<'_> {
    /// 0 for the paper's Table 2, 1 for riedel's DEM, 2 for the others.
    fn rank(&self) -> u8 {
        match (self.material, self.records[0].method) {
            (Material::Dem, Method::Table) => 0,
            (Material::Dem, Method::Simulated) => 1,
            _ => 2,
        }
    }

    /// "clay, Tchalenko 1970 (6 points)": the material, the series' own name (a digitised
    /// series' name, the part of its ids before `#`) and its source in words.
    fn label(&self) -> String {
        let src = source_name(self.source);
        let own: Option<&str> = self
            .records
            .first()
            .and_then(|r| r.id.split_once('#').map(|(a, _)| a.trim()))
            .filter(|a| !a.is_empty())
            .filter(|a| {
                self.records
                    .iter()
                    .all(|r| r.id.split_once('#').is_some_and(|(b, _)| b.trim() == *a))
            });
        let n = self.records.len();
        let pts = if n == 1 { "point" } else { "points" };
        let m = self.material;
        match own {
            Some(a) if squash(a) != squash(m.as_str()) => {
                // the series' own name, and its source unless the name already says it
                let alpha: String = self
                    .source
                    .chars()
                    .take_while(|c| c.is_alphabetic())
                    .collect();
                if squash(a) == squash(&src)
                    || (!alpha.is_empty() && squash(a).contains(&squash(&alpha)))
                {
                    format!("{m}, {a} ({n} {pts})")
                } else {
                    format!("{m}, {a} ({src}; {n} {pts})")
                }
            }
            _ => format!("{m}, {src} ({n} {pts})"),
        }
    }
}

/// The series of `set` in order: the paper's Table 2 (a cross), riedel's DEM (a triangle),
/// then the others in order of appearance with the remaining shapes.
fn series(set: &EchelonSet) -> Vec<Series<'_>> {
    let mut out: Vec<Series> = Vec::new();
    for r in &set.records {
        match out
            .iter_mut()
            .find(|s| s.material == r.material && s.source == r.source)
        {
            Some(s) => s.records.push(r),
            None => out.push(Series {
                material: r.material,
                source: &r.source,
                records: vec![r],
                shape: Shape::Circle,
            }),
        }
    }
    out.sort_by_key(Series::rank);
    let mut free = Shape::ALL
        .iter()
        .copied()
        .filter(|s| !matches!(s, Shape::Cross | Shape::Triangle))
        .cycle();
    for s in &mut out {
        s.shape = match s.rank() {
            0 => Shape::Cross,
            1 => Shape::Triangle,
            _ => free.next().expect("cycle"),
        };
    }
    out
}

/// The band (`get` gives its lower and upper value at a grid point) cut to ω in [a, b] [deg]:
/// runs of consecutive finite grid points, each run's ends interpolated at a and b where the
/// grid crosses them (so the band meets the no-data shading), a run ending wherever the
/// replicates' curves stop being finite. (ω, lo, hi) per point.
fn band_runs(
    band: &[BandPoint],
    (a, b): (f64, f64),
    get: impl Fn(&BandPoint) -> (f64, f64),
) -> Vec<Vec<(f64, f64, f64)>> {
    let value = |p: &BandPoint| {
        let (l, h) = get(p);
        (l.is_finite() && h.is_finite()).then_some((p.omega_deg, l, h))
    };
    let lerp = |q: (f64, f64, f64), p: (f64, f64, f64), w: f64| {
        let t = (w - q.0) / (p.0 - q.0);
        (w, q.1 + t * (p.1 - q.1), q.2 + t * (p.2 - q.2))
    };
    let mut runs = Vec::new();
    let mut run: Vec<(f64, f64, f64)> = Vec::new();
    let mut flush = |run: &mut Vec<(f64, f64, f64)>| {
        if run.len() >= 2 {
            runs.push(std::mem::take(run));
        }
        run.clear();
    };
    let mut prev: Option<(f64, f64, f64)> = None;
    for p in band {
        let Some(v) = value(p) else {
            flush(&mut run);
            prev = None;
            continue;
        };
        if v.0 > b {
            if let (Some(q), Some(last)) = (prev, run.last())
                && last.0 < b
            {
                run.push(lerp(q, v, b));
            }
            break;
        }
        if v.0 >= a {
            if run.is_empty()
                && v.0 > a
                && let Some(q) = prev.filter(|q| q.0 < a)
            {
                run.push(lerp(q, v, a));
            }
            run.push(v);
        }
        prev = Some(v);
    }
    flush(&mut run);
    runs
}

/// What the figure draws of the refit, worked out before drawing (the legend's height depends
/// on it).
struct Plan<'a> {
    fit: Option<&'a FitResult>,
    /// The fit's data range [deg], when known.
    data: Option<(f64, f64)>,
    /// Curve band and prediction band runs (ω, lo, hi).
    curve: Vec<Vec<(f64, f64, f64)>>,
    pred: Vec<Vec<(f64, f64, f64)>>,
    below_zero: bool,
    notes: Vec<String>,
    subtitle: String,
}

fn plan<'a>(fit: Option<&'a FitResult>, caller_notes: &[String], x_max: f64) -> Plan<'a> {
    let mut notes: Vec<String> = caller_notes.to_vec();
    let drawn = match fit {
        Some(f) if !f.converged => {
            let failed = f
                .bootstrap
                .as_ref()
                .map(|b| format!("; {} of {} replicates failed", b.failed, b.replicates))
                .unwrap_or_default();
            notes.push(format!(
                "refit not drawn: its solver did not converge ({}, {} iterations){failed}",
                f.termination, f.iterations
            ));
            None
        }
        other => other,
    };
    let mut p = Plan {
        fit: drawn,
        data: None,
        curve: Vec::new(),
        pred: Vec::new(),
        below_zero: false,
        notes,
        subtitle: String::new(),
    };
    let Some(f) = drawn else {
        return p;
    };
    p.data = f.omega_range_deg.map(|[a, b]| (a.min(b), a.max(b)));
    if p.data.is_none() {
        p.notes.push(
            "the fit does not record the ω range of its data (an older fit file): where it \
             extrapolates is not shaded"
                .into(),
        );
    }
    let range = p.data.unwrap_or((0.0, x_max));
    let range = (range.0.max(0.0), range.1.min(x_max));
    let mut sub = format!(
        "refit to {} point{}",
        f.n_points,
        if f.n_points == 1 { "" } else { "s" }
    );
    if let Some(b) = &f.bootstrap {
        p.curve = band_runs(&b.band, range, |q| (q.lo, q.hi));
        p.pred = band_runs(&b.band, range, |q| (q.pred_lo, q.pred_hi));
        p.below_zero = p.curve.iter().chain(&p.pred).flatten().any(|q| q.1 < 0.0);
        let converged = b.replicates - b.failed;
        if b.at_edge > 0 {
            sub.push_str(&format!(
                "; {} of {converged} converged replicates ran off to a step (the band mixes them in)",
                b.at_edge
            ));
        }
    }
    if f.at_edge {
        sub.push_str("; the refit itself is AT THE EDGE (a step)");
    }
    if !f.datasets.is_empty() {
        sub.push_str(&format!("; data: {}", f.datasets.join(", ")));
    }
    p.subtitle = sub;
    p
}

/// Render the figure as an SVG string: the points of `set`, Equation 8 as published and, when
/// `fit` is given and converged, the refit with its bands (a fit without a bootstrap has no
/// band; a fit that did not converge is not drawn, and a note says so). `title` goes on top,
/// `notes` (one line each, wrapped where long) under the legend.
pub fn fig8_svg(
    set: &EchelonSet,
    fit: Option<&FitResult>,
    title: &str,
    notes: &[String],
) -> Result<String, PlotError> {
    let mut buf = String::new();
    let overlay = draw(&mut buf, set, fit, title, notes).map_err(|e| PlotError::new(FIG, e))?;
    Ok(finish(&buf, &[overlay]))
}

/// The plot's chart: ω [deg] across, S/T up.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The ends of the axes (ω [deg], S/T [-]): they hold every point and its error bar (a DEM
/// point above S/T = 4 was drawn off the plot).
fn axes_max(set: &EchelonSet) -> (f64, f64) {
    let top = set
        .records
        .iter()
        .map(|r| r.s_over_t + r.s_over_t_sd.unwrap_or(0.0))
        .fold(0.0, f64::max);
    let right = set
        .records
        .iter()
        .map(|r| (r.omega + r.omega_sd.unwrap_or(0.0)).to_degrees())
        .fold(0.0, f64::max);
    let x_max = if right + 3.0 > 60.0 {
        ((right + 3.0) / 10.0).ceil() * 10.0
    } else {
        60.0
    };
    let y_max = if top + 0.25 > 4.0 {
        ((top + 0.25) * 2.0).ceil() / 2.0
    } else {
        4.0
    };
    (x_max, y_max)
}

/// The legend's blocks: curves, then the points' shapes, then the colours, then the notes.
struct LegendBlocks {
    curves: Vec<Entry>,
    points: Vec<Entry>,
    modes: Vec<Entry>,
    /// Whether a point has an error bar.
    any_sd: bool,
    /// The notes, wrapped.
    notes: Vec<String>,
}

impl LegendBlocks {
    fn new(set: &EchelonSet, series: &[Series], plan: &Plan, x_max: f64) -> Self {
        let points: Vec<Entry> = series
            .iter()
            .map(|s| {
                Entry::new(
                    Key::Marker {
                        shape: s.shape,
                        colour: SAMPLE,
                        filled: true,
                    },
                    s.label(),
                )
            })
            .collect();
        let modes: Vec<Entry> = [Mode::Pss, Mode::Transtension, Mode::Transpression]
            .into_iter()
            .filter(|m| set.records.iter().any(|r| r.mode == *m))
            .map(|m| Entry::new(Key::Swatch(mode_colour(m)), mode_name(m)))
            .collect();
        let any_sd = set
            .records
            .iter()
            .any(|r| r.s_over_t_sd.is_some() || r.omega_sd.is_some());
        let mut notes: Vec<String> = Vec::new();
        if plan.below_zero {
            notes.push("The bands reach below S/T = 0 and are cut at the axis.".into());
        }
        for n in &plan.notes {
            notes.extend(wrap(n, LEGEND_W, LEGEND_SIZE as f64 / 1.24));
        }
        LegendBlocks {
            curves: curve_entries(plan, x_max),
            points,
            modes,
            any_sd,
            notes,
        }
    }

    /// Height of the legend and the notes [px].
    fn height(&self) -> i32 {
        let rows = |n: usize, cols: usize| n.div_ceil(cols) as i32;
        rows(self.curves.len(), 2) * ROW_H
            + if self.points.is_empty() {
                0
            } else {
                HEADER_H + rows(self.points.len(), 2) * ROW_H
            }
            + if self.modes.is_empty() {
                0
            } else {
                HEADER_H + ROW_H
            }
            + self.notes.len() as i32 * NOTE_H
            + 40
    }
}

/// The legend's curves: Equation 8 and, when drawn, the refit, its bands and the no-data
/// shading.
fn curve_entries(plan: &Plan, x_max: f64) -> Vec<Entry> {
    let mut curves = Vec::new();
    curves.push(Entry::new(
        Key::Line {
            colour: BLACK,
            width: 2,
            dashed: true,
        },
        "Equation 8, published (a 1.2, b 2.5, c 1, d π/2)",
    ));
    let Some(f) = plan.fit else {
        return curves;
    };
    let p = f.params;
    curves.push(Entry::new(
        Key::Line {
            colour: RED,
            width: 2,
            dashed: false,
        },
        format!(
            "refit: a {:.3}, b {:.3}, c {:.3}, d {:.3}",
            p.a, p.b, p.c, p.d
        ),
    ));
    if let Some(b) = &f.bootstrap {
        if !plan.curve.is_empty() {
            curves.push(Entry::new(
                Key::Band {
                    colour: RED,
                    opacity: 0.3,
                },
                format!(
                    "95 % curve band ({} replicates, {} failed)",
                    b.replicates, b.failed
                ),
            ));
        }
        if !plan.pred.is_empty() {
            curves.push(Entry::new(
                Key::Band {
                    colour: PINK,
                    opacity: 0.45,
                },
                "95 % prediction band (bootstrap + residuals)",
            ));
        }
    }
    if let Some((a, b)) = plan.data {
        let mut sides = Vec::new();
        if a > 0.0 {
            sides.push(format!("ω < {}°", fmt_deg(a)));
        }
        if b < x_max {
            sides.push(format!("ω > {}°", fmt_deg(b)));
        }
        if !sides.is_empty() {
            curves.push(Entry::new(
                Key::Band {
                    colour: NO_DATA,
                    opacity: NO_DATA_OPACITY,
                },
                format!("no data ({}): the refit extrapolates", sides.join(", ")),
            ));
        }
    }
    curves
}

/// The subtitle on at most two lines (the second cut with "…").
fn subtitle_lines(subtitle: &str) -> Vec<String> {
    let sub_w = WIDTH as f64 - 30.0;
    let mut sub_lines = wrap(subtitle, sub_w, 12.0 / 1.24);
    if sub_lines.len() > 2 {
        let rest = sub_lines[1..].join(" ");
        sub_lines.truncate(1);
        sub_lines.push(ellipsize(&rest, sub_w, 12.0 / 1.24));
    }
    sub_lines
}

fn draw<'a>(
    buf: &'a mut String,
    set: &EchelonSet,
    fit: Option<&FitResult>,
    title: &str,
    notes: &[String],
) -> Result<Overlay, Box<dyn std::error::Error + 'a>> {
    let (x_max, y_max) = axes_max(set);
    let mut plan = plan(fit, notes, x_max);
    let series = series(set);
    let n_lab = series.iter().filter(|s| s.rank() == 2).count();
    if n_lab > LAB_SHAPES {
        plan.notes.push(format!(
            "{n_lab} laboratory series and {LAB_SHAPES} marker shapes for them: the shapes repeat \
             (every point and its source are in fit_points.csv)"
        ));
    }
    let blocks = LegendBlocks::new(set, &series, &plan, x_max);
    let sub_lines = subtitle_lines(&plan.subtitle);
    let title_h = TITLE_H + 16 * sub_lines.len().saturating_sub(1) as u32;
    let height = title_h + PLOT_H + blocks.height() as u32;

    let root = SVGBackend::with_string(buf, (WIDTH, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let (head, rest) = root.split_vertically(title_h);
    let (plot, below) = rest.split_vertically(PLOT_H);
    draw_head(&head, title, &sub_lines)?;
    let mut chart = ChartBuilder::on(&plot)
        .margin(15)
        .margin_top(5)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(0f64..x_max, 0f64..y_max)?;
    chart
        .configure_mesh()
        .x_desc("twist angle ω [°]")
        .y_desc("S/T, spacing over thickness")
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 13))
        .x_label_formatter(&|v| fmt_tick(*v))
        .y_label_formatter(&|v| fmt_tick(*v))
        .bold_line_style(RGBColor(225, 225, 225))
        .light_line_style(TRANSPARENT)
        .draw()?;
    let frame = Frame::of(&chart);
    mark(&mut chart)?;
    let mut overlay = Overlay::new(frame);
    draw_curves(&mut overlay, &plan, x_max, y_max);
    draw_points(&root, &mut chart, set, &series)?;
    draw_legend(&below, &blocks)?;
    root.present()?;
    Ok(overlay)
}

/// The title and the subtitle's lines, centred.
fn draw_head<DB: DrawingBackend>(
    head: &DrawingArea<DB, Shift>,
    title: &str,
    sub_lines: &[String],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    head.draw(&Text::new(
        ellipsize(title, WIDTH as f64 - 30.0, 20.0 / 1.24),
        (WIDTH as i32 / 2, 10),
        ("sans-serif", 20)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Top)),
    ))?;
    for (i, line) in sub_lines.iter().enumerate() {
        head.draw(&Text::new(
            line.clone(),
            (WIDTH as i32 / 2, 36 + 16 * i as i32),
            ("sans-serif", 12)
                .into_font()
                .color(&RGBColor(80, 80, 80))
                .pos(Pos::new(HPos::Center, VPos::Top)),
        ))?;
    }
    Ok(())
}

/// Onto the overlay: the no-data shading, the refit's bands, Equation 8 and the refit (pale
/// where it extrapolates).
fn draw_curves(overlay: &mut Overlay, plan: &Plan, x_max: f64, y_max: f64) {
    // No data: shaded first, under everything else.
    if let (Some(_), Some((a, b))) = (plan.fit, plan.data) {
        for (l, r) in [(0.0, a.min(x_max)), (b.max(0.0), x_max)] {
            if r > l {
                overlay.fill(
                    &[(l, 0.0), (r, 0.0), (r, y_max), (l, y_max)],
                    NO_DATA,
                    NO_DATA_OPACITY,
                );
            }
        }
    }
    // Clipped to the plotting area by the overlay; far values held near it so the SVG keeps
    // reasonable numbers.
    let clip = |v: f64| v.clamp(-y_max, 2.0 * y_max);
    let polygon = |run: &[(f64, f64, f64)]| -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = run.iter().map(|q| (q.0, clip(q.2))).collect();
        v.extend(run.iter().rev().map(|q| (q.0, clip(q.1))));
        v
    };
    for run in &plan.pred {
        overlay.fill(&polygon(run), PINK, 0.45);
    }
    for run in &plan.curve {
        overlay.fill(&polygon(run), RED, 0.3);
    }
    let line = |law: ArctanLaw, from: f64, to: f64| -> Vec<(f64, f64)> {
        (0..=900)
            .map(|i| from + i as f64 * (to - from) / 900.0)
            .map(|d| (d, law.eval(d.to_radians())))
            .collect()
    };
    overlay.line(
        &line(ArctanLaw::PUBLISHED, 0.0, x_max),
        BLACK,
        2.0,
        Some((6.0, 4.0)),
    );
    if let Some(f) = plan.fit {
        let (a, b) = plan.data.unwrap_or((0.0, x_max));
        let (a, b) = (a.clamp(0.0, x_max), b.clamp(0.0, x_max));
        if a > 0.0 {
            overlay.line(&line(f.params, 0.0, a), PALE_RED, 2.0, None);
        }
        if b < x_max {
            overlay.line(&line(f.params, b, x_max), PALE_RED, 2.0, None);
        }
        if b > a {
            overlay.line(&line(f.params, a, b), RED, 2.0, None);
        }
    }
}

/// The points: error bars (±1 sd) where a point has one, under the markers.
fn draw_points<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &mut Chart<'_, DB>,
    set: &EchelonSet,
    series: &[Series],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    for r in &set.records {
        let (w, st) = (r.omega.to_degrees(), r.s_over_t);
        let c = mode_colour(r.mode).mix(0.6);
        error_bars(
            chart,
            (w, st),
            r.omega_sd.map(f64::to_degrees),
            r.s_over_t_sd,
            f64::NEG_INFINITY,
            c.stroke_width(1),
        )?;
    }
    for s in series {
        for r in &s.records {
            let at = chart.backend_coord(&(r.omega.to_degrees(), r.s_over_t));
            draw_marker(root, at, s.shape, 5.0, mode_colour(r.mode), true)?;
        }
    }
    Ok(())
}

/// The legend blocks, then the notes.
fn draw_legend<DB: DrawingBackend>(
    below: &DrawingArea<DB, Shift>,
    blocks: &LegendBlocks,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let font = ("sans-serif", LEGEND_SIZE).into_font();
    let header = ("sans-serif", LEGEND_SIZE)
        .into_font()
        .style(FontStyle::Bold);
    let mut y = 8;
    let used = legend(below, &blocks.curves, (LEGEND_X, y), 420, 2, LEGEND_SIZE)?;
    y = used.y1 as i32 + 6;
    if !blocks.points.is_empty() {
        below.draw(&Text::new(
            if blocks.any_sd {
                "points: marker by series (bars ±1 sd where a point has one)"
            } else {
                "points: marker by series"
            },
            (LEGEND_X, y + 4),
            header.clone(),
        ))?;
        y += HEADER_H;
        let used = legend(below, &blocks.points, (LEGEND_X, y), 420, 2, LEGEND_SIZE)?;
        y = used.y1 as i32 + 6;
    }
    if !blocks.modes.is_empty() {
        below.draw(&Text::new(
            "marker colour: loading mode",
            (LEGEND_X, y + 4),
            header,
        ))?;
        y += HEADER_H;
        let used = legend(below, &blocks.modes, (LEGEND_X, y), 270, 3, LEGEND_SIZE)?;
        y = used.y1 as i32 + 6;
    }
    let grey = font.color(&RGBColor(70, 70, 70));
    for n in &blocks.notes {
        below.draw(&Text::new(n.clone(), (LEGEND_X, y), grey.clone()))?;
        y += NOTE_H;
    }
    Ok(())
}

/// An angle for the legend: one decimal, none when whole.
fn fmt_deg(v: f64) -> String {
    fmt_tick((v * 10.0).round() / 10.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::{BootstrapOptions, FitOptions, bootstrap, fit_set};
    use crate::report::svg::{figure_problems, text_boxes};

    fn texts(svg: &str) -> Vec<String> {
        text_boxes(svg).into_iter().map(|t| t.text).collect()
    }

    fn fit_with_band(set: &EchelonSet) -> FitResult {
        let o = FitOptions::default();
        let mut fit = fit_set(set, &o).unwrap();
        let b = BootstrapOptions {
            replicates: 60,
            ..Default::default()
        };
        fit.bootstrap = Some(bootstrap(set, &o, &fit, &b, &|| {}).unwrap());
        fit
    }

    /// The y axis reaches past the highest point: a point at S/T = 4.6 gets the ticks up to 5.
    #[test]
    fn the_axes_hold_every_point() {
        let mut set = crate::dataset::table2();
        let fit = fit_set(&set, &FitOptions::default()).unwrap();
        let ticks = |svg: &str| -> Vec<f64> {
            texts(svg)
                .iter()
                .filter_map(|t| t.parse::<f64>().ok())
                .collect()
        };
        let before = ticks(&fig8_svg(&set, Some(&fit), "t", &[]).unwrap());
        assert!(!before.contains(&4.5), "{before:?}");
        let mut high = set.records[0].clone();
        high.s_over_t = 4.6;
        set.records.push(high);
        let after = ticks(&fig8_svg(&set, Some(&fit), "t", &[]).unwrap());
        assert!(after.contains(&4.5) && after.contains(&5.0), "{after:?}");
    }

    #[test]
    fn without_a_fit_no_refit_curve_or_band_is_drawn_and_the_notes_are() {
        let set = crate::dataset::table2();
        let note =
            "refit not drawn: the all-free fit did not converge; 1188 of 2000 replicates failed";
        let svg = fig8_svg(&set, None, "points only", &[note.to_string()]).unwrap();
        let t = texts(&svg);
        assert!(!t.iter().any(|x| x.starts_with("refit:")), "{t:?}");
        assert!(!t.iter().any(|x| x.contains("band")), "{t:?}");
        assert!(!t.iter().any(|x| x.contains("no data")), "{t:?}");
        assert!(t.iter().any(|x| x == note), "{t:?}");
        // no red anywhere
        assert!(!svg.contains("#C81414"), "a refit colour is drawn");
        assert!(
            figure_problems(&svg).is_empty(),
            "{:?}",
            figure_problems(&svg)
        );
    }

    #[test]
    fn a_fit_that_did_not_converge_is_not_drawn_and_says_why() {
        let set = crate::dataset::table2();
        let mut fit = fit_with_band(&set);
        fit.converged = false;
        fit.termination = "maximum iterations".into();
        let svg = fig8_svg(&set, Some(&fit), "t", &[]).unwrap();
        let t = texts(&svg);
        assert!(!t.iter().any(|x| x.starts_with("refit:")), "{t:?}");
        assert!(!svg.contains("#C81414"));
        assert!(
            t.iter()
                .any(|x| x.starts_with("refit not drawn: its solver did not converge")),
            "{t:?}"
        );
    }

    #[test]
    fn the_no_data_range_is_shaded_and_the_band_stops_at_it() {
        let set = crate::dataset::table2();
        let fit = fit_with_band(&set);
        let [a, b] = fit.omega_range_deg.unwrap();
        assert_eq!((a, b), (24.0, 43.0));
        let svg = fig8_svg(&set, Some(&fit), "t", &[]).unwrap();
        let t = texts(&svg);
        assert!(
            t.iter()
                .any(|x| x == "no data (ω < 24°, ω > 43°): the refit extrapolates"),
            "{t:?}"
        );
        // two grey shades (left and right of the data)
        assert_eq!(
            svg.matches("fill=\"#969696\" fill-opacity=\"0.2\"").count(),
            2
        );
        // every band polygon lies inside the data's ω range: no cliff at the grid's own end
        let doc = roxmltree::Document::parse(&svg).unwrap();
        // the plotting area (the overlay's clip rectangle) maps ω 0..60
        let clip = doc
            .descendants()
            .find(|n| n.has_tag_name("clipPath"))
            .and_then(|n| n.first_element_child())
            .unwrap();
        let num = |k: &str| clip.attribute(k).unwrap().parse::<f64>().unwrap();
        let (x0, w) = (num("x"), num("width"));
        let frame_x = |deg: f64| x0 + deg / 60.0 * w;
        let (pa, pb) = (frame_x(a), frame_x(b));
        let mut bands = 0;
        for n in doc.descendants().filter(|n| n.has_tag_name("polygon")) {
            let fill = n.attribute("fill").unwrap_or("");
            if fill != "#C81414" && fill != "#FAC8C8" {
                continue;
            }
            bands += 1;
            for xy in n.attribute("points").unwrap().split(' ') {
                let x: f64 = xy.split(',').next().unwrap().parse().unwrap();
                assert!(
                    x >= pa - 1.5 && x <= pb + 1.5,
                    "band at x {x} outside {pa}–{pb}"
                );
            }
        }
        assert!(bands >= 2, "{bands} band polygons");
        assert!(
            figure_problems(&svg).is_empty(),
            "{:?}",
            figure_problems(&svg)
        );
    }

    #[test]
    fn band_runs_cut_at_the_data_and_where_the_curves_stop_being_finite() {
        let p = |w: f64, lo: f64| BandPoint {
            omega_deg: w,
            fit: 1.0,
            lo,
            median: 1.0,
            hi: 2.0,
            pred_lo: lo,
            pred_hi: 2.0,
        };
        let band = [
            p(10.0, 0.0),
            p(20.0, 1.0),
            p(30.0, f64::NEG_INFINITY),
            p(40.0, 1.0),
            p(50.0, 1.0),
            p(60.0, 1.0),
        ];
        let runs = band_runs(&band, (15.0, 55.0), |q| (q.lo, q.hi));
        // [15 (interpolated), 20] stops before the infinite point; [40, 50, 55 (interpolated)]
        assert_eq!(runs.len(), 2, "{runs:?}");
        assert_eq!(runs[0], vec![(15.0, 0.5, 2.0), (20.0, 1.0, 2.0)]);
        assert_eq!(
            runs[1],
            vec![(40.0, 1.0, 2.0), (50.0, 1.0, 2.0), (55.0, 1.0, 2.0)]
        );
    }

    #[test]
    fn series_carry_their_source_and_one_marker_each() {
        let mut set = crate::dataset::table2();
        let mut clay = set.records[0].clone();
        clay.material = Material::Clay;
        clay.method = Method::Digitised;
        clay.source = "tchalenko1970".into();
        for k in 1..=6 {
            let mut r = clay.clone();
            r.id = format!("Tchalenko 1970#{k}");
            r.omega = (20.0 + k as f64).to_radians();
            set.records.push(r);
        }
        let mut sim = set.records[0].clone();
        sim.source = "riedel_dem".into();
        sim.method = Method::Simulated;
        set.records.push(sim);
        let s = series(&set);
        let labels: Vec<String> = s.iter().map(|x| x.label()).collect();
        assert_eq!(
            labels,
            [
                "dem, Table 2 (the paper) (10 points)",
                "dem, riedel DEM, longer set (1 point)",
                "clay, Tchalenko 1970 (6 points)"
            ]
        );
        let shapes: Vec<Shape> = s.iter().map(|x| x.shape).collect();
        assert_eq!(shapes, [Shape::Cross, Shape::Triangle, Shape::Circle]);
        assert_eq!(source_name("zuza2017_fig3"), "Zuza 2017 fig3");
        assert_eq!(source_name("field notes"), "field notes");
        let svg = fig8_svg(&set, None, "t", &[]).unwrap();
        let t = texts(&svg);
        // colours by mode in a block of swatches: no mode entry reuses a data marker
        assert!(t.iter().any(|x| x == "pure strike-slip"), "{t:?}");
        assert!(
            t.iter().any(|x| x == "marker colour: loading mode"),
            "{t:?}"
        );
        assert!(
            figure_problems(&svg).is_empty(),
            "{:?}",
            figure_problems(&svg)
        );
    }

    #[test]
    fn the_subtitle_says_what_was_fitted_and_how_many_replicates_ran_to_a_step() {
        let set = crate::dataset::table2();
        let mut fit = fit_with_band(&set);
        let b = fit.bootstrap.as_mut().unwrap();
        b.at_edge = 20;
        let conv = b.replicates - b.failed;
        let svg = fig8_svg(&set, Some(&fit), "Equation 8 refit", &[]).unwrap();
        let t = texts(&svg);
        assert!(
            t.iter().any(|x| x.starts_with("refit to 10 points; 20 of ")
                && x.contains(&format!(
                    "20 of {conv} converged replicates ran off to a step"
                ))),
            "{t:?}"
        );
    }
}
