//! Top view of a shear box's crack field (the paper's Figures 5 and 6, redrawn): the cracks of
//! the top slab seen from above, mode I and mode II in two colours, the fault trace, the
//! fracture lines fitted by [`crate::dem::measure`] and the measured ω, S and S/T.
//!
//! x is horizontal, y vertical, at equal scale (one pixel is the same length in x and y).
//! Every crack is one SVG circle: 10⁵ cracks give a file of about 10 MB.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::PlotError;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::svg::{Entry, Key, finish, fmt_tick, legend, tick_budget, tick_label_px, wrap};
use crate::dem::cracks::{CrackEvent, CrackKind};
use crate::dem::measure::track::OffsetSets;
use crate::dem::measure::{Measurement, Region};

const FIG: &str = "topview.svg";

/// Colour of mode I (tensile) cracks (red, as in the paper's Figure 4).
pub const TENSILE_RGB: (u8, u8, u8) = (210, 30, 30);
/// Colour of mode II (shear) cracks (blue).
pub const SHEAR_RGB: (u8, u8, u8) = (30, 70, 210);
/// Colour of the fitted fracture segments (green), also their SVG `stroke` (`#148C3C`).
pub const FRACTURE_RGB: (u8, u8, u8) = (20, 140, 60);
/// Colour of the fitted fractures the spacing does not use (teal, drawn 2 px dashed against the
/// spacing's 4 px solid green), their SVG `stroke` (`#0096A0`).
pub const UNUSED_RGB: (u8, u8, u8) = (0, 150, 160);
/// Colour of the longer fractures of a tracked set (purple), their SVG `stroke` (`#8C14B4`).
pub const LONGER_RGB: (u8, u8, u8) = (140, 20, 180);
/// Colour of the zones no measurement uses (outside the band, the walls' margins), drawn at
/// 25 % opacity over the cracks.
pub const EXCLUDED_RGB: (u8, u8, u8) = (120, 120, 120);

const MAX_PLOT_W: f64 = 720.0;
const MAX_PLOT_H: f64 = 900.0;
const MARGIN: u32 = 15;
const LEFT: u32 = 70;
const BOTTOM: u32 = 50;
const PANEL_W: u32 = 390;

/// What the top view shows: the box, the slab and the notch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopView {
    /// Box extent, smallest x [m].
    pub x_min_m: f64,
    /// Box extent, largest x [m].
    pub x_max_m: f64,
    /// Box extent, smallest y [m].
    pub y_min_m: f64,
    /// Box extent, largest y [m].
    pub y_max_m: f64,
    /// Height of the layer's top surface [m].
    pub top_z_m: f64,
    /// Depth of the top slab drawn in colour: cracks with z ≥ top_z − slab [m].
    pub slab_m: f64,
    /// Layer thickness T [m]: the scale bar is T long.
    pub thickness_m: f64,
    /// The notch (fault trace x = 0) runs from this y [m] …
    pub notch_y_min_m: f64,
    /// … to this y [m].
    pub notch_y_max_m: f64,
    /// Draw the cracks below the slab as faint grey dots.
    pub show_deep: bool,
    /// The measured region: everything of the box outside it is shaded as excluded.
    pub measured: Option<Region>,
    /// Whether the measurement passed its stability rule (None: not checked). An unstable one
    /// is marked on the figure.
    pub stable: Option<bool>,
}

/// What is drawn over the cracks.
#[derive(Debug, Clone, Copy)]
pub enum Overlay<'a> {
    /// Nothing but the cracks.
    None,
    /// A measurement's kept fractures (the longer ones thicker) and its ω, S, S/T.
    Measurement(&'a Measurement),
    /// The tracked sets at one offset: every fracture thin, the longer ones thick in
    /// [`LONGER_RGB`], arrested ones dashed; both sets' ω, S, S/T. The thickness T [m].
    Tracked(&'a OffsetSets, f64),
}

impl TopView {
    /// The view of a box `[x_min, x_max] × [y_min, y_max]` whose notch runs along its whole length,
    /// with the measurement's slab and thickness.
    pub fn of_box(
        x_m: (f64, f64),
        y_m: (f64, f64),
        top_z_m: f64,
        slab_m: f64,
        thickness_m: f64,
    ) -> Self {
        TopView {
            x_min_m: x_m.0,
            x_max_m: x_m.1,
            y_min_m: y_m.0,
            y_max_m: y_m.1,
            top_z_m,
            slab_m,
            thickness_m,
            notch_y_min_m: y_m.0,
            notch_y_max_m: y_m.1,
            show_deep: false,
            measured: None,
            stable: None,
        }
    }

    /// The same view, marked stable or not.
    pub fn with_stability(self, stable: bool) -> Self {
        TopView {
            stable: Some(stable),
            ..self
        }
    }

    /// The same view with the zones outside `region` shaded.
    pub fn with_measured(self, region: Region) -> Self {
        TopView {
            measured: Some(region),
            ..self
        }
    }

    fn check(&self) -> Result<(), String> {
        let ok = |a: f64, b: f64| a.is_finite() && b.is_finite() && b > a;
        if !ok(self.x_min_m, self.x_max_m) {
            return Err(format!(
                "view x range [{}, {}] m must be finite and increasing",
                self.x_min_m, self.x_max_m
            ));
        }
        if !ok(self.y_min_m, self.y_max_m) {
            return Err(format!(
                "view y range [{}, {}] m must be finite and increasing",
                self.y_min_m, self.y_max_m
            ));
        }
        for (f, v) in [
            ("top_z_m", self.top_z_m),
            ("slab_m", self.slab_m),
            ("thickness_m", self.thickness_m),
            ("notch_y_min_m", self.notch_y_min_m),
            ("notch_y_max_m", self.notch_y_max_m),
        ] {
            if !v.is_finite() {
                return Err(format!("view {f} = {v} must be finite"));
            }
        }
        if self.thickness_m <= 0.0 {
            return Err(format!(
                "view thickness_m = {} must be > 0",
                self.thickness_m
            ));
        }
        Ok(())
    }
}

/// Render the top view as an SVG string. `measurement` adds the fitted fracture segments (the
/// kept fractures, the longer ones thicker) and the ω, S, S/T text.
pub fn topview_svg(
    cracks: &[CrackEvent],
    view: &TopView,
    measurement: Option<&Measurement>,
    title: &str,
) -> Result<String, PlotError> {
    let overlay = match measurement {
        Some(m) => Overlay::Measurement(m),
        None => Overlay::None,
    };
    topview_overlay_svg(cracks, view, overlay, title)
}

/// Render the top view with any [`Overlay`].
pub fn topview_overlay_svg(
    cracks: &[CrackEvent],
    view: &TopView,
    overlay: Overlay,
    title: &str,
) -> Result<String, PlotError> {
    view.check().map_err(|m| PlotError::new(FIG, m))?;
    let mut buf = String::new();
    draw(&mut buf, cracks, view, overlay, title).map_err(|e| PlotError::new(FIG, e))?;
    // sub- and superscripts (10^{-4}); no overlay
    Ok(finish(&buf, &[]))
}

fn rgb(c: (u8, u8, u8)) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// Decimals that give `x` 4 significant digits (lengths from laboratory to crustal scale).
fn decimals(x: f64) -> usize {
    if x == 0.0 || !x.is_finite() {
        return 0;
    }
    (3 - x.abs().log10().floor() as i32).max(0) as usize
}

/// `x` with 4 significant digits.
fn sig(x: f64) -> String {
    let d = decimals(x);
    format!("{x:.d$}")
}

/// "mean ± sd", both with the mean's decimals; the mean alone without an sd; "n/a" without a
/// mean.
fn pm(mean: Option<f64>, sd: Option<f64>) -> String {
    let d = mean.map_or(0, decimals);
    pm_fixed(mean, sd, d)
}

/// "mean ± sd" with `d` decimals, as [`pm`].
fn pm_fixed(mean: Option<f64>, sd: Option<f64>, d: usize) -> String {
    match (mean, sd) {
        (None, _) => "n/a".to_string(),
        (Some(m), None) => format!("{m:.d$}"),
        (Some(m), Some(s)) => format!("{m:.d$} ± {s:.d$}"),
    }
}

fn opt_sig(v: Option<f64>) -> String {
    v.map_or("n/a".to_string(), sig)
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("n/a".to_string(), |x| format!("{x:.digits$}"))
}

/// The false-alarm probability as the panel writes it: 6.6 × 10^{-4} (markup), or three decimals
/// from 0.01 up.
fn probability(p: f64) -> String {
    if !(p.is_finite() && p > 0.0) || p >= 0.01 {
        return format!("{p:.3}");
    }
    let e = p.log10().floor() as i32;
    let m = p / 10f64.powi(e);
    // 9.96e-4 rounds to 10.0 × 10^-4: carry it
    let (m, e) = if (m * 10.0).round() >= 100.0 {
        (1.0, e + 1)
    } else {
        (m, e)
    };
    format!("{m:.1} × 10^{{{e}}}")
}

/// Font sizes (plotters') of the panel and its row height [px].
const PANEL_FONT: u32 = 13;
const PANEL_ROW: i32 = 22;
/// Width the panel's text may take [px].
const PANEL_TEXT_W: f64 = PANEL_W as f64 - 20.0;

/// One line of the panel's text.
struct Row {
    text: String,
    /// Bold red (a warning).
    red: bool,
    /// Grey (a detail).
    grey: bool,
    /// Indent [px].
    indent: i32,
}

/// Indent of a continued or subordinate line [px].
const INDENT: i32 = 18;

/// The panel's text rows as they are pushed: each wrapped to the panel's width at word
/// boundaries (continuation lines indented); a text starting with spaces is indented (SVG would
/// drop the spaces).
struct Rows(Vec<Row>);

impl Rows {
    fn push(&mut self, text: String, red: bool, grey: bool) {
        let fs = PANEL_FONT as f64 / 1.24;
        let indent = if text.starts_with(' ') { INDENT } else { 0 };
        let text = text.trim_start().to_string();
        if text.is_empty() {
            self.0.push(Row {
                text,
                red,
                grey,
                indent,
            });
            return;
        }
        let size = if red { 14.0 / 1.24 } else { fs };
        for (i, l) in wrap(&text, PANEL_TEXT_W - (indent + INDENT) as f64, size)
            .into_iter()
            .enumerate()
        {
            self.0.push(Row {
                text: l,
                red,
                grey,
                indent: indent + if i == 0 { 0 } else { INDENT },
            });
        }
    }

    /// A plain (black) row.
    fn text(&mut self, text: String) {
        self.push(text, false, false);
    }
}

/// The panel's text rows: the stability warning, the slab, then what the overlay measured.
fn panel_rows(view: &TopView, overlay: &Overlay, z_cut: f64) -> Vec<Row> {
    let mut rows = Rows(Vec::new());
    let tracked = matches!(overlay, Overlay::Tracked(..));
    if view.stable == Some(false) {
        rows.push(
            if tracked {
                "UNSTABLE: the first generation of this run failed its stability rule".into()
            } else {
                "UNSTABLE measurement: not a dataset point".into()
            },
            true,
            false,
        );
    }
    rows.push(
        format!(
            "top slab: z ≥ {} m ({} m deep)",
            sig(z_cut),
            sig(view.slab_m)
        ),
        false,
        true,
    );
    rows.text(String::new());
    match overlay {
        Overlay::None => {}
        Overlay::Measurement(m) => measurement_rows(&mut rows, m),
        Overlay::Tracked(sets, _) => tracked_rows(&mut rows, sets),
    }
    rows.0
}

/// A measurement's ω, S, S/T and how they were found (DBSCAN's clusters or the spectral peak).
fn measurement_rows(rows: &mut Rows, m: &Measurement) {
    let t = m.thickness_m;
    let count = format!(
        "{} fractures: {} +, {} −",
        m.n_fractures, m.n_positive, m.n_negative
    );
    rows.text(match m.omega_mean_deg {
        Some(_) => format!(
            "ω = {}° ({count})",
            pm_fixed(m.omega_mean_deg, m.omega_sd_deg, 1)
        ),
        None => format!("ω: none ({count})"),
    });
    rows.text(match m.spacing_mean_m {
        Some(_) => format!(
            "S = {} m ({} spacings)",
            pm(m.spacing_mean_m, m.spacing_sd_m),
            m.n_spacings
        ),
        None => "S: no spacing (fewer than two fractures)".to_string(),
    });
    rows.text(match m.s_over_t_mean {
        Some(_) => format!(
            "S/T = {} (T = {} m)",
            pm_fixed(m.s_over_t_mean, m.s_over_t_sd, 2),
            sig(t)
        ),
        None => format!("S/T: none (T = {} m)", sig(t)),
    });
    match &m.spectral {
        None => rows.text(format!(
            "{} cracks used, {} clusters, link {} m",
            m.n_cracks_used,
            m.n_clusters,
            opt_sig(m.link_m)
        )),
        Some(p) => {
            rows.text(format!("{} cracks used (spectral method)", m.n_cracks_used));
            rows.text(format!(
                "spectral peak: ω = {:.1}°, S = {} m{}",
                p.omega_deg,
                sig(p.spacing_m),
                if !p.significant {
                    " (not significant)"
                } else if p.on_edge {
                    " (on the scan's edge)"
                } else {
                    ""
                }
            ));
            rows.text(format!(
                "p = {}: the false-alarm probability of the peak (noise alone this strong)",
                probability(p.false_alarm)
            ));
        }
    }
}

/// Both tracked sets' ω, S, S/T, the arrested and between counts, the P-shear links and the
/// intact fraction.
fn tracked_rows(rows: &mut Rows, sets: &OffsetSets) {
    for (name, st) in [("longer", &sets.longer), ("all", &sets.all)] {
        rows.text(match st.omega_mean_deg {
            Some(_) => format!(
                "{name}: {} fractures, ω = {}°",
                st.n,
                pm_fixed(st.omega_mean_deg, st.omega_sd_deg, 1)
            ),
            None => format!("{name}: {} fractures, ω: none", st.n),
        });
        rows.text(format!(
            "   S = {} m, S/T = {}",
            pm(st.spacing_mean_m, st.spacing_sd_m),
            pm_fixed(st.s_over_t_mean, st.s_over_t_sd, 2)
        ));
    }
    rows.text(format!("arrested: {} fractures", sets.n_arrested));
    rows.text(format!(
        "between two successive longer ones: {} fractures on average",
        opt(sets.between_mean, 1)
    ));
    rows.text(format!("P-shear links: {}", sets.n_p_links));
    if let Some(f) = sets.intact_fraction {
        rows.text(format!(
            "intact: {:.1} % of the band's T/10 cells{}",
            100.0 * f,
            if sets.saturated { " (SATURATED)" } else { "" }
        ));
    }
}

/// The plot's chart: x and y in metres at equal scale.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The sizes of the figure at equal scale [px], and the box's extent [m].
struct Geometry {
    /// Box extent in x [m].
    dx: f64,
    /// Box extent in y [m].
    dy: f64,
    /// Width of the plotting area [px].
    plot_w: u32,
    /// Height of the plotting area [px].
    plot_h: u32,
    /// The chart (plot, axis labels, margins) left of the panel [px].
    chart_w: u32,
    /// The whole figure [px].
    width: u32,
}

impl Geometry {
    fn of(view: &TopView) -> Self {
        let dx = view.x_max_m - view.x_min_m;
        let dy = view.y_max_m - view.y_min_m;
        let scale = (MAX_PLOT_W / dx).min(MAX_PLOT_H / dy);
        let plot_w = (scale * dx).round().max(1.0) as u32;
        let plot_h = (scale * dy).round().max(1.0) as u32;
        let chart_w = plot_w + LEFT + 2 * MARGIN;
        Geometry {
            dx,
            dy,
            plot_w,
            plot_h,
            chart_w,
            width: chart_w + PANEL_W,
        }
    }
}

/// Whether a crack lies in the view's box.
fn inside(view: &TopView, c: &CrackEvent) -> bool {
    c.x_m >= view.x_min_m && c.x_m <= view.x_max_m && c.y_m >= view.y_min_m && c.y_m <= view.y_max_m
}

fn draw<'a>(
    buf: &'a mut String,
    cracks: &[CrackEvent],
    view: &TopView,
    overlay: Overlay,
    title: &str,
) -> Result<(), Box<dyn std::error::Error + 'a>> {
    let g = Geometry::of(view);
    let z_cut = view.top_z_m - view.slab_m;
    let entries = legend_entries(cracks, view, &overlay, z_cut);
    let rows = panel_rows(view, &overlay, z_cut);

    // The title, wrapped; the height holds the plot and the panel, whichever is taller.
    let title_lines = wrap(title, g.width as f64 - 20.0, 20.0 / 1.24);
    let title_h = 14 + 24 * title_lines.len().max(1) as u32;
    let panel_h = 14 + 21 * entries.len() as u32 + 30 + PANEL_ROW as u32 * (rows.len() as u32 + 1);
    let height = (g.plot_h + BOTTOM + 2 * MARGIN + title_h)
        .max(title_h + panel_h + 10)
        .max(420);
    let whole = SVGBackend::with_string(buf, (g.width, height)).into_drawing_area();
    whole.fill(&WHITE)?;
    let (head, root) = whole.split_vertically(title_h);
    draw_title(&head, &title_lines, g.width)?;
    let (left, panel) = root.split_horizontally(g.chart_w);
    let mut chart = draw_axes(&left, view, &g)?;

    draw_cracks(&mut chart, cracks, view, z_cut)?;
    draw_excluded(&mut chart, view)?;
    // The fault trace (notch), dashed.
    chart.draw_series(DashedLineSeries::new(
        [(0.0, view.notch_y_min_m), (0.0, view.notch_y_max_m)],
        10,
        6,
        RGBColor(60, 60, 60).stroke_width(2),
    ))?;
    match overlay {
        Overlay::None => {}
        Overlay::Measurement(m) => draw_fitted(&mut chart, m)?,
        Overlay::Tracked(sets, _) => draw_tracked(&mut chart, sets)?,
    }
    draw_shear_sense(&mut chart, view, &g)?;
    let px_per_m = {
        let (a, _) = chart.backend_coord(&(view.x_min_m, 0.0));
        let (b, _) = chart.backend_coord(&(view.x_max_m, 0.0));
        (b - a) as f64 / g.dx
    };
    draw_panel(&panel, &entries, rows, view, px_per_m)?;
    whole.present()?;
    Ok(())
}

/// The legend: only the marks the plot draws.
fn legend_entries(
    cracks: &[CrackEvent],
    view: &TopView,
    overlay: &Overlay,
    z_cut: f64,
) -> Vec<Entry> {
    let in_slab = |kind: CrackKind| {
        cracks
            .iter()
            .filter(|c| inside(view, c))
            .filter(|c| c.z_m >= z_cut && c.kind == kind)
            .count()
    };
    let (n_t, n_s) = (in_slab(CrackKind::Tensile), in_slab(CrackKind::Shear));
    let n_deep = cracks
        .iter()
        .filter(|c| inside(view, c))
        .filter(|c| c.z_m < z_cut)
        .count();
    let mut entries = vec![
        Entry::new(
            Key::Dot {
                colour: rgb(TENSILE_RGB),
                filled: true,
                radius: 3,
            },
            format!("mode I, tensile ({n_t} cracks)"),
        ),
        Entry::new(
            Key::Dot {
                colour: rgb(SHEAR_RGB),
                filled: true,
                radius: 3,
            },
            format!("mode II, shear ({n_s} cracks)"),
        ),
    ];
    if view.show_deep {
        entries.push(Entry::new(
            Key::Dot {
                colour: RGBColor(170, 170, 170),
                filled: true,
                radius: 2,
            },
            format!("below the slab ({n_deep} cracks)"),
        ));
    }
    entries.push(Entry::new(
        Key::Line {
            colour: RGBColor(60, 60, 60),
            width: 2,
            dashed: true,
        },
        "fault trace (notch), x = 0",
    ));
    match overlay {
        Overlay::None => {}
        Overlay::Measurement(m) => entries.extend(fitted_entries(m)),
        Overlay::Tracked(sets, _) => entries.extend(tracked_entries(sets)),
    }
    if view.measured.is_some() {
        entries.push(Entry::new(
            Key::Band {
                colour: rgb(EXCLUDED_RGB),
                opacity: 0.25,
            },
            "not measured: margins, outside the band",
        ));
    }
    entries.push(Entry::new(
        Key::None,
        "arrows: motion of the two halves (dextral)",
    ));
    entries
}

/// A line sample of the legend.
fn line_entry(colour: RGBColor, width: u32, dashed: bool, text: String) -> Entry {
    Entry::new(
        Key::Line {
            colour,
            width,
            dashed,
        },
        text,
    )
}

/// The legend's entries of a measurement's fitted fractures (those drawn).
fn fitted_entries(m: &Measurement) -> Vec<Entry> {
    let n_used = m.kept().filter(|f| f.longer).count();
    let n_other = m.kept().count() - n_used;
    let mut entries = Vec::new();
    if n_used > 0 {
        entries.push(line_entry(
            rgb(FRACTURE_RGB),
            4,
            false,
            format!("fitted fracture the spacing uses ({n_used})"),
        ));
    }
    if n_other > 0 {
        entries.push(line_entry(
            rgb(UNUSED_RGB),
            2,
            true,
            format!("fitted fracture, not in the spacing ({n_other})"),
        ));
    }
    entries
}

/// The legend's entries of the tracked sets' fractures (those drawn).
fn tracked_entries(sets: &OffsetSets) -> Vec<Entry> {
    let n = |f: &dyn Fn(&crate::dem::measure::track::TrackedFracture) -> bool| {
        sets.fractures.iter().filter(|x| f(x)).count()
    };
    let (n_longer, n_arrested) = (n(&|x| x.longer), n(&|x| !x.longer && x.arrested));
    let n_other = sets.fractures.len() - n_longer - n_arrested;
    let (green, purple) = (rgb(FRACTURE_RGB), rgb(LONGER_RGB));
    let mut entries = Vec::new();
    if n_other > 0 {
        entries.push(line_entry(green, 2, false, format!("fracture ({n_other})")));
    }
    if n_arrested > 0 {
        entries.push(line_entry(
            green,
            2,
            true,
            format!("arrested fracture ({n_arrested})"),
        ));
    }
    if n_longer > 0 {
        entries.push(line_entry(
            purple,
            4,
            false,
            format!("longer fracture ({n_longer})"),
        ));
    }
    entries
}

/// The title's lines, centred.
fn draw_title<DB: DrawingBackend>(
    head: &DrawingArea<DB, Shift>,
    lines: &[String],
    width: u32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    for (i, l) in lines.iter().enumerate() {
        head.draw(&Text::new(
            l.clone(),
            (width as i32 / 2, 8 + 24 * i as i32),
            ("sans-serif", 20)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Top)),
        ))?;
    }
    Ok(())
}

/// The chart over the box and its axes.
fn draw_axes<'a, DB: DrawingBackend>(
    left: &'a DrawingArea<DB, Shift>,
    view: &TopView,
    g: &Geometry,
) -> Result<Chart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    let mut chart = ChartBuilder::on(left)
        .margin(MARGIN)
        .x_label_area_size(BOTTOM)
        .y_label_area_size(LEFT)
        .build_cartesian_2d(view.x_min_m..view.x_max_m, view.y_min_m..view.y_max_m)?;
    // As many x labels as fit side by side with a label's height between them (a box 24 T
    // long is 150 px wide here); y labels a row apart.
    let label_px = 12.0 / 1.24;
    let widest = tick_label_px(view.x_min_m, view.x_max_m, label_px);
    let n_x = tick_budget(g.plot_w as f64, widest, label_px).min(10);
    let n_y = tick_budget(g.plot_h as f64, label_px, label_px).min(10);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(n_x)
        .y_labels(n_y)
        .x_desc("x, across the fault [m]")
        .y_desc("y, along the fault [m]")
        .axis_desc_style(("sans-serif", 15))
        .label_style(("sans-serif", 12))
        .x_label_formatter(&|v| fmt_tick(*v))
        .y_label_formatter(&|v| fmt_tick(*v))
        .draw()?;
    Ok(chart)
}

/// The cracks in the box: those below the slab faint grey (when shown), then the slab's by
/// mode.
fn draw_cracks<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    cracks: &[CrackEvent],
    view: &TopView,
    z_cut: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    if view.show_deep {
        let grey = RGBColor(170, 170, 170).mix(0.35);
        chart.draw_series(
            cracks
                .iter()
                .filter(|c| inside(view, c))
                .filter(|c| c.z_m < z_cut)
                .map(|c| Circle::new((c.x_m, c.y_m), 1, grey.filled())),
        )?;
    }
    for (kind, colour) in [
        (CrackKind::Tensile, rgb(TENSILE_RGB)),
        (CrackKind::Shear, rgb(SHEAR_RGB)),
    ] {
        chart.draw_series(
            cracks
                .iter()
                .filter(|c| inside(view, c))
                .filter(|c| c.z_m >= z_cut && c.kind == kind)
                .map(|c| Circle::new((c.x_m, c.y_m), 2, colour.mix(0.8).filled())),
        )?;
    }
    Ok(())
}

/// The zones no measurement uses, shaded over the cracks.
fn draw_excluded<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    view: &TopView,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let Some(r) = view.measured else {
        return Ok(());
    };
    let (x0, x1) = (view.x_min_m, view.x_max_m);
    let (y0, y1) = (view.y_min_m, view.y_max_m);
    let (rx0, rx1) = (r.x_min_m.clamp(x0, x1), r.x_max_m.clamp(x0, x1));
    let (ry0, ry1) = (r.y_min_m.clamp(y0, y1), r.y_max_m.clamp(y0, y1));
    let shade = rgb(EXCLUDED_RGB).mix(0.25).filled();
    let rects = [
        [(x0, y0), (rx0, y1)],
        [(rx1, y0), (x1, y1)],
        [(rx0, y0), (rx1, ry0)],
        [(rx0, ry1), (rx1, y1)],
    ];
    chart.draw_series(
        rects
            .into_iter()
            .filter(|[a, b]| b.0 > a.0 && b.1 > a.1)
            .map(|c| Rectangle::new(c, shade)),
    )?;
    Ok(())
}

/// Fitted fractures: the ones the spacing uses thick and green, the others thin, teal and
/// dashed (told apart by width, dash and colour).
fn draw_fitted<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    m: &Measurement,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (green, teal) = (rgb(FRACTURE_RGB), rgb(UNUSED_RGB));
    for f in m.kept() {
        let pts = [(f.x0_m, f.y0_m), (f.x1_m, f.y1_m)];
        if f.longer {
            chart.draw_series(std::iter::once(PathElement::new(
                pts.to_vec(),
                green.stroke_width(4),
            )))?;
        } else {
            chart.draw_series(DashedLineSeries::new(pts, 6, 4, teal.stroke_width(2)))?;
        }
    }
    Ok(())
}

/// Tracked sets: every fracture thin green (arrested ones dashed), the longer thick purple.
fn draw_tracked<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    sets: &OffsetSets,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (green, purple) = (rgb(FRACTURE_RGB), rgb(LONGER_RGB));
    for x in &sets.fractures {
        let f = &x.fracture;
        let pts = [(f.x0_m, f.y0_m), (f.x1_m, f.y1_m)];
        if x.longer {
            chart.draw_series(std::iter::once(PathElement::new(
                pts.to_vec(),
                purple.stroke_width(4),
            )))?;
        } else if x.arrested {
            chart.draw_series(DashedLineSeries::new(pts, 6, 4, green.stroke_width(2)))?;
        } else {
            chart.draw_series(std::iter::once(PathElement::new(
                pts.to_vec(),
                green.stroke_width(2),
            )))?;
        }
    }
    Ok(())
}

/// Shear sense: a half-arrow on each side of the fault, near the box's ends (dextral: the
/// half x < 0 moves towards +y).
fn draw_shear_sense<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    view: &TopView,
    g: &Geometry,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    for (x, up) in [
        (view.x_min_m + 0.12 * g.dx, true),
        (view.x_max_m - 0.12 * g.dx, false),
    ] {
        // 40 px long about y_max − 0.1·Δy, tip up (towards +y) on the left half, down on the
        // right.
        let (tip, tail, head) = if up { (-20, 20, 9) } else { (20, -20, -9) };
        let st = BLACK.stroke_width(2);
        chart.draw_series(std::iter::once(
            EmptyElement::at((x, view.y_max_m - 0.1 * g.dy))
                + PathElement::new(vec![(0, tail), (0, tip)], st)
                + Polygon::new(
                    vec![(0, tip - head / 3), (-5, tip + head), (5, tip + head)],
                    BLACK.filled(),
                ),
        ))?;
    }
    Ok(())
}

/// Legend, the scale bar (T long at the plot's `px_per_m`) and the measurement in the right
/// panel.
fn draw_panel<DB: DrawingBackend>(
    panel: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    rows: Vec<Row>,
    view: &TopView,
    px_per_m: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let font = ("sans-serif", PANEL_FONT).into_font();
    let used = legend(panel, entries, (8, 14), PANEL_W as i32, 1, 13)?;
    let mut y = used.y1 as i32 + 4 + PANEL_ROW;
    // Scale bar of length T, at the plot's scale.
    let bar = (view.thickness_m * px_per_m).round().max(1.0) as i32;
    panel.draw(&PathElement::new(
        vec![(8, y), (8 + bar, y)],
        BLACK.stroke_width(4),
    ))?;
    panel.draw(&Text::new(
        format!("T = {} m", sig(view.thickness_m)),
        (16 + bar, y - 8),
        font.clone(),
    ))?;
    for Row {
        text,
        red,
        grey,
        indent,
    } in rows
    {
        y += PANEL_ROW;
        if text.is_empty() {
            y -= PANEL_ROW / 2;
            continue;
        }
        let style = if red {
            ("sans-serif", 14)
                .into_font()
                .style(FontStyle::Bold)
                .color(&RGBColor(200, 20, 20))
        } else if grey {
            font.clone().color(&RGBColor(70, 70, 70))
        } else {
            font.clone().color(&BLACK)
        };
        panel.draw(&Text::new(text, (8 + indent, y - 7), style))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::measure::{Layer, MeasureOptions, measure};

    fn field() -> Vec<CrackEvent> {
        // Three parallel 45° segments 30 m apart along y, plus deep cracks.
        let mut v = Vec::new();
        for seg in 0..3 {
            for k in 0..80 {
                let s = k as f64 * 0.25 - 10.0;
                let d = if k % 2 == 0 { 0.1 } else { -0.1 };
                let r = std::f64::consts::FRAC_1_SQRT_2;
                let kind = if k % 5 == 0 {
                    CrackKind::Shear
                } else {
                    CrackKind::Tensile
                };
                v.push(ev(
                    s * r + d * r,
                    seg as f64 * 30.0 + s * r - d * r,
                    10.0,
                    kind,
                ));
            }
        }
        for k in 0..50 {
            v.push(ev(0.0, k as f64, 2.0, CrackKind::Shear));
        }
        v
    }

    fn ev(x: f64, y: f64, z: f64, kind: CrackKind) -> CrackEvent {
        CrackEvent {
            step: 1,
            time_s: 0.0,
            x_m: x,
            y_m: y,
            z_m: z,
            kind,
            size_m: 0.3,
            nx: 1.0,
            ny: 0.0,
            nz: 0.0,
            energy_j: 0.0,
            i: 0,
            j: 1,
        }
    }

    #[test]
    fn svg_is_xml_with_segments_and_legend() {
        let cracks = field();
        let layer = Layer::new(10.0, 10.0);
        // DBSCAN: 2.5 periods are too few for the spectral method (S_max = half the y-extent).
        let opts = MeasureOptions {
            method: crate::dem::measure::MeasureMethod::Dbscan,
            ..Default::default()
        };
        let m = measure(&cracks, &layer, &opts).unwrap();
        assert_eq!(m.n_fractures, 3, "{m:#?}");
        let mut view = TopView::of_box((-20.0, 20.0), (-15.0, 75.0), 10.0, m.slab_m, 10.0);
        view.show_deep = true;
        let svg = topview_svg(&cracks, &view, Some(&m), "PSS, T = 10 m").unwrap();
        let doc = roxmltree::Document::parse(&svg).expect("valid XML");
        let stroke = format!(
            "#{:02X}{:02X}{:02X}",
            FRACTURE_RGB.0, FRACTURE_RGB.1, FRACTURE_RGB.2
        );
        let segments = doc
            .descendants()
            .filter(|n| {
                n.has_tag_name("polyline") && n.attribute("stroke") == Some(stroke.as_str())
            })
            .count();
        // The three fractures (all in the spacing) and the legend's one sample: the legend has
        // no entry for the teal dashed fractures, none being drawn.
        assert_eq!(segments, 4);
        let text: String = doc
            .descendants()
            .filter(|n| n.has_tag_name("text"))
            .filter_map(|n| n.text())
            .collect::<Vec<_>>()
            .join("\n");
        assert!(
            text.contains("fitted fracture the spacing uses (3)"),
            "{text}"
        );
        assert!(!text.contains("not in the spacing"), "{text}");
        assert!(text.contains("mode I, tensile (192 cracks)"), "{text}");
        assert!(text.contains("mode II, shear (48 cracks)"), "{text}");
        assert!(text.contains("below the slab (50 cracks)"), "{text}");
        assert!(
            text.contains("ω = 45.0 ± 0.0° (3 fractures: 3 +, 0 −)"),
            "{text}"
        );
        assert!(text.contains("S = 30.00 ± 0.00 m (2 spacings)"), "{text}");
        assert!(text.contains("S/T = 3.00"), "{text}");
        assert!(text.contains("T = 10.00 m"), "{text}");
        // Equal aspect: the SVG is taller than wide in the plot (90 m in y, 40 m in x).
        let root = doc.root_element();
        let h: f64 = root.attribute("height").unwrap().parse().unwrap();
        assert!(h > 900.0);
    }

    #[test]
    fn significant_digits() {
        assert_eq!(sig(300.035), "300.0");
        assert_eq!(sig(0.0831), "0.08310");
        assert_eq!(sig(12345.6), "12346");
        assert_eq!(sig(0.0), "0");
    }

    #[test]
    fn without_measurement_and_bad_view() {
        let view = TopView::of_box((-1.0, 1.0), (0.0, 4.0), 0.0, 0.25, 1.0);
        let svg = topview_svg(&[], &view, None, "empty").unwrap();
        assert!(roxmltree::Document::parse(&svg).is_ok());
        assert!(svg.contains("mode I, tensile (0 cracks)"));
        assert!(!svg.contains("ω ="));
        let bad = TopView::of_box((1.0, -1.0), (0.0, 4.0), 0.0, 0.25, 1.0);
        let e = topview_svg(&[], &bad, None, "bad").unwrap_err();
        assert!(e.to_string().contains("view x range [1, -1] m"), "{e}");
    }
}
