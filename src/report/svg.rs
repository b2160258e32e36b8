//! What plotters' SVG backend leaves to the figures: curves at sub-pixel precision, sub- and
//! superscripts, label placement without collisions, and the text boxes a test checks.
//!
//! * **Sub-pixel curves.** plotters maps every coordinate to an integer pixel, so a smooth curve
//!   on a 900 px canvas is a staircase when the SVG is zoomed or printed. The curves and bands of
//!   a figure are drawn by an [`Overlay`] instead: its polylines carry two decimals of a pixel
//!   and are clipped to the plotting area. [`mark`] draws a placeholder where the overlay goes in
//!   the drawing order (above the grid, below the points); [`finish`] puts it there. Axes, ticks
//!   and markers stay on plotters' integer grid, where they are crisp.
//! * **Markup.** In any text, `_{…}` is a subscript and `^{…}` a superscript (`K_{III}/K_{I}`,
//!   `θ_{D}`); [`finish`] turns them into `<tspan>`s.
//! * **Text boxes.** [`text_boxes`] reads back every `<text>` of an SVG with a box estimated from
//!   DejaVu Sans advance widths ([`text_width_px`], a little generous); [`Placer`] uses the same
//!   estimate to put labels where they collide with nothing (and nearer their own point than
//!   any other); [`ellipsize`] and [`wrap`] fit a label to a width without cutting a bracket.
//! * **Markers.** [`Shape`] and [`draw_marker`]: one shape per series; filled is a used point,
//!   hollow an unstable or unused one, in every figure. A legend keys them with
//!   [`Key::Marker`] and colours with [`Key::Swatch`] (a bar, never a marker).
//! * **Ticks.** [`fmt_tick`] (8, not 8.0), [`tick_budget`] (as many labels as fit) and
//!   [`log_ticks`] (a log axis labelled at two ticks at least, on any range).
//! * **Checks.** What a referee looks for, each a function over an SVG string that lists the
//!   problems (empty when there are none), so that the tests, `tests/cli.rs` and the report can
//!   run them on every figure written: [`text_problems`] (overlaps, off the canvas),
//!   [`tick_problems`] (a label twice, labels touching, "8.0, 7.0"), [`label_problems`] (a
//!   label cut without "…" and its brackets closed, a unit in parentheses: every figure writes
//!   "ω [°]"), [`panel_letter_problems`] ((a), (b), … once each), and [`figure_problems`], all
//!   but the panel letters.

use std::fmt::Write as _;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The colour of the placeholder rectangle [`mark`] draws; no figure uses it otherwise.
const MARKER_FILL: &str = "fill=\"#010203\"";
const MARKER: RGBColor = RGBColor(1, 2, 3);

/// A chart's mapping from data to pixels, in floating point.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    x: (f64, f64),
    y: (f64, f64),
    px_x: (f64, f64),
    px_y: (f64, f64),
}

impl Frame {
    /// The frame of a 2-D chart over f64 ranges: the pixel ends are read from plotters' own
    /// mapping of the range's corners, so overlay and markers agree to within plotters' rounding.
    pub fn of<DB: DrawingBackend>(
        chart: &ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    ) -> Self {
        let xr = chart.x_range();
        let yr = chart.y_range();
        let a = chart.backend_coord(&(xr.start, yr.start));
        let b = chart.backend_coord(&(xr.end, yr.end));
        Self {
            x: (xr.start, xr.end),
            y: (yr.start, yr.end),
            px_x: (a.0 as f64, b.0 as f64),
            px_y: (a.1 as f64, b.1 as f64),
        }
    }

    /// Pixel position of a data point [px].
    pub fn px(&self, (x, y): (f64, f64)) -> (f64, f64) {
        let t = (x - self.x.0) / (self.x.1 - self.x.0);
        let u = (y - self.y.0) / (self.y.1 - self.y.0);
        (
            self.px_x.0 + t * (self.px_x.1 - self.px_x.0),
            self.px_y.0 + u * (self.px_y.1 - self.px_y.0),
        )
    }

    /// The plotting area in pixels: (left, top, right, bottom).
    pub fn area(&self) -> Rect {
        Rect {
            x0: self.px_x.0.min(self.px_x.1),
            y0: self.px_y.0.min(self.px_y.1),
            x1: self.px_x.0.max(self.px_x.1),
            y1: self.px_y.0.max(self.px_y.1),
        }
    }
}

fn colour(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// Curves and filled bands drawn at sub-pixel precision over a chart (see the module docs).
#[derive(Debug, Clone)]
pub struct Overlay {
    frame: Frame,
    body: String,
}

impl Overlay {
    /// An empty overlay over `frame`.
    pub fn new(frame: Frame) -> Self {
        Self {
            frame,
            body: String::new(),
        }
    }

    fn points(&self, pts: &[(f64, f64)]) -> String {
        let mut s = String::new();
        for &p in pts {
            let (x, y) = self.frame.px(p);
            let _ = write!(s, "{x:.2},{y:.2} ");
        }
        s.pop();
        s
    }

    /// A polyline through data points; a non-finite point breaks it. `width` and `dash`
    /// (on, off) in px.
    pub fn line(&mut self, pts: &[(f64, f64)], c: RGBColor, width: f64, dash: Option<(f64, f64)>) {
        let dash = dash
            .map(|(a, b)| format!(" stroke-dasharray=\"{a} {b}\""))
            .unwrap_or_default();
        for run in pts.split(|p| !(p.0.is_finite() && p.1.is_finite())) {
            if run.len() < 2 {
                continue;
            }
            let _ = writeln!(
                self.body,
                "<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"{width}\"{dash} \
                 stroke-linejoin=\"round\" points=\"{}\"/>",
                colour(c),
                self.points(run)
            );
        }
    }

    /// A filled polygon through data points (closed), with `opacity` in [0, 1].
    pub fn fill(&mut self, pts: &[(f64, f64)], c: RGBColor, opacity: f64) {
        if pts.len() < 3 || pts.iter().any(|p| !(p.0.is_finite() && p.1.is_finite())) {
            return;
        }
        let _ = writeln!(
            self.body,
            "<polygon fill=\"{}\" fill-opacity=\"{opacity}\" stroke=\"none\" points=\"{}\"/>",
            colour(c),
            self.points(pts)
        );
    }

    fn svg(&self, id: usize) -> String {
        let a = self.frame.area();
        format!(
            "<defs><clipPath id=\"riedel-clip-{id}\"><rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" \
             height=\"{:.2}\"/></clipPath></defs>\n<g clip-path=\"url(#riedel-clip-{id})\">\n{}</g>\n",
            a.x0,
            a.y0,
            a.x1 - a.x0,
            a.y1 - a.y0,
            self.body
        )
    }
}

/// Draw ±sd bars about a data point: lines with 6 px end caps and no mark at the mean
/// (plotters' `ErrorBar` draws a circle there, which shows inside hollow markers). `sd_x` and
/// `sd_y` in data units; a bar is left out where its sd is `None`; the lower end of the y bar
/// is held at `y_floor`.
pub fn error_bars<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    (x, y): (f64, f64),
    sd_x: Option<f64>,
    sd_y: Option<f64>,
    y_floor: f64,
    style: ShapeStyle,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    if let Some(sd) = sd_y {
        let (lo, hi) = ((y - sd).max(y_floor), y + sd);
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x, lo), (x, hi)],
            style,
        )))?;
        chart
            .draw_series([lo, hi].map(|v| {
                EmptyElement::at((x, v)) + PathElement::new(vec![(-3, 0), (3, 0)], style)
            }))?;
    }
    if let Some(sd) = sd_x {
        let (lo, hi) = (x - sd, x + sd);
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(lo, y), (hi, y)],
            style,
        )))?;
        chart
            .draw_series([lo, hi].map(|v| {
                EmptyElement::at((v, y)) + PathElement::new(vec![(0, -3), (0, 3)], style)
            }))?;
    }
    Ok(())
}

/// Draw the placeholder of the next overlay onto `chart` (an empty rectangle at the origin of
/// the data range); [`finish`] replaces the n-th placeholder by the n-th overlay.
pub fn mark<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let p = (chart.x_range().start, chart.y_range().start);
    chart
        .plotting_area()
        .draw(&Rectangle::new([p, p], MARKER.filled()))
}

/// Put the overlays in place of their placeholders (in order) and turn `_{…}` / `^{…}` in
/// text into sub- and superscripts.
pub fn finish(svg: &str, overlays: &[Overlay]) -> String {
    let mut out = String::with_capacity(svg.len() + 4096);
    let mut next = overlays.iter().enumerate();
    let mut in_text = false;
    for line in svg.lines() {
        if line.starts_with("<rect") && line.contains(MARKER_FILL) {
            if let Some((i, o)) = next.next() {
                out.push_str(&o.svg(i));
            }
            continue;
        }
        if in_text && !line.starts_with('<') {
            out.push_str(&markup(line));
        } else {
            out.push_str(line);
        }
        out.push('\n');
        if line.starts_with("<text") {
            in_text = true;
        } else if line.starts_with("</text") {
            in_text = false;
        }
    }
    out
}

/// `_{…}` → subscript and `^{…}` → superscript tspans; other text unchanged.
pub fn markup(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(i) = rest.find(['_', '^']) {
        let (head, tail) = rest.split_at(i);
        let kind = if tail.starts_with('_') {
            "sub"
        } else {
            "super"
        };
        match tail[1..]
            .strip_prefix('{')
            .and_then(|t| t.find('}').map(|j| (t, j)))
        {
            Some((t, j)) => {
                out.push_str(head);
                let _ = write!(
                    out,
                    "<tspan baseline-shift=\"{kind}\" font-size=\"70%\">{}</tspan>",
                    &t[..j]
                );
                rest = &t[j + 1..];
            }
            None => {
                out.push_str(head);
                out.push_str(&tail[..1]);
                rest = &tail[1..];
            }
        }
    }
    out.push_str(rest);
    out
}

/// The characters a reader sees, each with whether it is a sub- or superscript (markup
/// braces and markers removed).
fn glyphs(text: &str) -> Vec<(char, bool)> {
    let mut out = Vec::new();
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if (c == '_' || c == '^') && chars.peek() == Some(&'{') {
            chars.next();
            out.extend(chars.by_ref().take_while(|d| *d != '}').map(|d| (d, true)));
        } else {
            out.push((c, false));
        }
    }
    out
}

/// The text a reader sees: markup braces and markers removed.
pub fn plain(text: &str) -> String {
    glyphs(text).into_iter().map(|(c, _)| c).collect()
}

/// Advance width of one character in em of DejaVu Sans (plotters' `sans-serif` here), rounded
/// up: 0.64 for digits (0.636), 0.74 for capitals (0.61–0.99, mean 0.70), 0.6 for lower case
/// (0.28–0.98, mean 0.56), 0.32 for a space.
fn advance_em(c: char) -> f64 {
    match c {
        ' ' => 0.32,
        '0'..='9' => 0.64,
        'A'..='Z' => 0.74,
        '.' | ',' | ':' | ';' | '\'' | '|' | '!' | 'i' | 'l' | 'j' => 0.32,
        'a'..='z' => 0.6,
        '(' | ')' | '[' | ']' | '/' | '-' | '°' => 0.4,
        _ => 0.7,
    }
}

/// Estimated width of `text` (markup allowed) at a font size of `size` px [px]; sub- and
/// superscripts at 70 %.
pub fn text_width_px(text: &str, size: f64) -> f64 {
    glyphs(text)
        .into_iter()
        .map(|(c, scripted)| advance_em(c) * if scripted { 0.7 } else { 1.0 })
        .sum::<f64>()
        * size
}

/// An axis-aligned rectangle in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left [px].
    pub x0: f64,
    /// Top [px].
    pub y0: f64,
    /// Right [px].
    pub x1: f64,
    /// Bottom [px].
    pub y1: f64,
}

impl Rect {
    /// Whether the two overlap by more than `tol` px in both directions.
    pub fn overlaps(&self, o: &Rect, tol: f64) -> bool {
        self.x0 + tol < o.x1 && o.x0 + tol < self.x1 && self.y0 + tol < o.y1 && o.y0 + tol < self.y1
    }

    /// Whether `self` lies inside `o`, give or take `tol` px.
    pub fn inside(&self, o: &Rect, tol: f64) -> bool {
        self.x0 >= o.x0 - tol
            && self.y0 >= o.y0 - tol
            && self.x1 <= o.x1 + tol
            && self.y1 <= o.y1 + tol
    }
}

/// One `<text>` of an SVG and its estimated box.
#[derive(Debug, Clone)]
pub struct TextBox {
    /// The text as a reader sees it.
    pub text: String,
    /// Its box [px].
    pub rect: Rect,
}

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let i = tag.find(&key)? + key.len();
    let j = tag[i..].find('"')?;
    Some(&tag[i..i + j])
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

fn strip_tags(s: &str) -> String {
    let mut out = String::new();
    let mut depth = 0;
    for c in s.chars() {
        match c {
            '<' => depth += 1,
            '>' => depth -= 1,
            _ if depth == 0 => out.push(c),
            _ => {}
        }
    }
    out
}

/// The canvas of an SVG from its `width`/`height` attributes [px].
pub fn canvas(svg: &str) -> Option<Rect> {
    let i = svg.find("<svg")?;
    let tag = &svg[i..i + svg[i..].find('>')?];
    Some(Rect {
        x0: 0.0,
        y0: 0.0,
        x1: attr(tag, "width")?.parse().ok()?,
        y1: attr(tag, "height")?.parse().ok()?,
    })
}

/// Every `<text>` element of an SVG written by plotters (and by [`finish`]) with its box:
/// width from [`text_width_px`], height one font size, placed by `text-anchor`, `dy` and a
/// `rotate(90|270, x, y)` transform. Empty texts are skipped.
pub fn text_boxes(svg: &str) -> Vec<TextBox> {
    raw_texts(svg)
        .into_iter()
        .map(|t| TextBox {
            text: t.text,
            rect: t.rect,
        })
        .collect()
}

/// A `<text>` with what the checks need besides its box.
struct RawText {
    text: String,
    rect: Rect,
    anchor: String,
    rotated: bool,
}

fn raw_texts(svg: &str) -> Vec<RawText> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find("<text") {
        let after = &rest[i..];
        let Some(close) = after.find('>') else { break };
        let tag = &after[..close];
        let Some(end) = after.find("</text>") else {
            break;
        };
        let content = unescape(&strip_tags(&after[close + 1..end]));
        let content = content.trim().to_string();
        rest = &after[end..];
        if content.is_empty() {
            continue;
        }
        let num = |n: &str| attr(tag, n).and_then(|v| v.parse::<f64>().ok());
        let (x, y) = (num("x").unwrap_or(0.0), num("y").unwrap_or(0.0));
        let size = num("font-size").unwrap_or(16.0);
        let w = text_width_px(&content, size);
        let (l, r) = match attr(tag, "text-anchor") {
            Some("middle") => (-w / 2.0, w / 2.0),
            Some("end") => (-w, 0.0),
            _ => (0.0, w),
        };
        let (t, b) = match attr(tag, "dy") {
            Some("0.76em") => (0.0, size),
            Some("0.5ex") => (-0.5 * size, 0.5 * size),
            Some("-0.5ex") => (-size, 0.0),
            _ => (-0.76 * size, 0.24 * size),
        };
        let rot = attr(tag, "transform").and_then(|t| {
            t.strip_prefix("rotate(")
                .and_then(|t| t.split(',').next())
                .and_then(|a| a.trim().parse::<f64>().ok())
        });
        let rect = match rot {
            Some(a) if (a - 270.0).abs() < 1e-9 || (a + 90.0).abs() < 1e-9 => Rect {
                x0: x + t,
                x1: x + b,
                y0: y - r,
                y1: y - l,
            },
            Some(a) if (a - 90.0).abs() < 1e-9 => Rect {
                x0: x - b,
                x1: x - t,
                y0: y + l,
                y1: y + r,
            },
            _ => Rect {
                x0: x + l,
                x1: x + r,
                y0: y + t,
                y1: y + b,
            },
        };
        out.push(RawText {
            text: content,
            rect,
            anchor: attr(tag, "text-anchor").unwrap_or("start").to_string(),
            rotated: rot.is_some_and(|a| a.rem_euclid(360.0) != 0.0),
        });
    }
    out
}

/// What a figure test reports: pairs of texts that overlap and texts that leave the canvas.
pub fn text_problems(svg: &str) -> Vec<String> {
    let boxes = text_boxes(svg);
    let mut problems = Vec::new();
    let tol = 0.5;
    if let Some(c) = canvas(svg) {
        for b in &boxes {
            if !b.rect.inside(&c, tol) {
                problems.push(format!("`{}` leaves the canvas ({:?})", b.text, b.rect));
            }
        }
    }
    for (i, a) in boxes.iter().enumerate() {
        for b in &boxes[i + 1..] {
            if a.rect.overlaps(&b.rect, tol) {
                problems.push(format!(
                    "`{}` overlaps `{}` ({:?} / {:?})",
                    a.text, b.text, a.rect, b.rect
                ));
            }
        }
    }
    problems
}

/// Where a placed label goes: its anchor point [px] and which side of it the text extends to.
#[derive(Clone, Copy)]
pub struct Placement {
    /// Anchor x [px].
    pub x: i32,
    /// Anchor y [px].
    pub y: i32,
    /// Horizontal anchor of the text.
    pub h: HPos,
    /// Vertical anchor of the text.
    pub v: VPos,
    /// Whether a free place was found (otherwise the first candidate, which overlaps something
    /// and is not reserved).
    pub free: bool,
    /// Whether the label sits far from its point (from the second ring on): draw a leader line.
    pub far: bool,
}

/// Places point labels one after another where they overlap no label placed before, no
/// blocked rectangle, and stay inside the bounds; a label drawn without a leader line is
/// nearer its own point than any other point (it cannot be read as a neighbour's).
#[derive(Debug, Clone)]
pub struct Placer {
    bounds: Rect,
    taken: Vec<Rect>,
    points: Vec<(f64, f64)>,
}

/// Distance from a point to a rectangle [px] (0 inside).
fn distance(p: (f64, f64), r: &Rect) -> f64 {
    let dx = (r.x0 - p.0).max(p.0 - r.x1).max(0.0);
    let dy = (r.y0 - p.1).max(p.1 - r.y1).max(0.0);
    dx.hypot(dy)
}

impl Placer {
    /// A placer over `bounds` [px] (usually the plotting area).
    pub fn new(bounds: Rect) -> Self {
        Self {
            bounds,
            taken: Vec::new(),
            points: Vec::new(),
        }
    }

    /// Keep labels off `r` (a legend, a marker) [px].
    pub fn block(&mut self, r: Rect) {
        self.taken.push(r);
    }

    /// Keep labels off a plotted point: its marker, a square of half-side `half_px` around
    /// `at`, and its error bars, given by their pixel ends (`x_bar` = (x0, x1) of the
    /// horizontal bar, `y_bar` = (y0, y1) of the vertical one), each `bar_half_px` to either
    /// side of its line [px].
    pub fn block_point(
        &mut self,
        at: (f64, f64),
        half_px: f64,
        x_bar: Option<(f64, f64)>,
        y_bar: Option<(f64, f64)>,
        bar_half_px: f64,
    ) {
        let (x, y) = at;
        self.points.push(at);
        self.block(Rect {
            x0: x - half_px,
            y0: y - half_px,
            x1: x + half_px,
            y1: y + half_px,
        });
        if let Some((a, b)) = x_bar {
            self.block(Rect {
                x0: a.min(b),
                y0: y - bar_half_px,
                x1: a.max(b),
                y1: y + bar_half_px,
            });
        }
        if let Some((a, b)) = y_bar {
            self.block(Rect {
                x0: x - bar_half_px,
                y0: a.min(b),
                x1: x + bar_half_px,
                y1: a.max(b),
            });
        }
    }

    /// Place `text` in a font of plotters size `size` (the SVG font-size is `size`/1.24, as
    /// plotters writes it) near the point `at` [px], trying right, left, above, below and the
    /// diagonals at `gap` px, then the diagonals on rings 2.5, 4, 6, 8.5 and 12 times as far
    /// (where a leader line is drawn, [`Placement::far`]); blocks the box it takes.
    pub fn place(&mut self, at: (f64, f64), text: &str, size: f64, gap: f64) -> Placement {
        let fs = size / 1.24;
        let w = text_width_px(text, fs);
        let h = fs;
        let mut first = None;
        for (ring, k) in [1.0, 2.5, 4.0, 6.0, 8.5, 12.0].into_iter().enumerate() {
            let g = gap * k;
            let cands = [
                (at.0 + g, at.1, HPos::Left, VPos::Center),
                (at.0 - g, at.1, HPos::Right, VPos::Center),
                (at.0, at.1 - g, HPos::Center, VPos::Bottom),
                (at.0, at.1 + g, HPos::Center, VPos::Top),
                (at.0 + g, at.1 - g, HPos::Left, VPos::Bottom),
                (at.0 - g, at.1 - g, HPos::Right, VPos::Bottom),
                (at.0 + g, at.1 + g, HPos::Left, VPos::Top),
                (at.0 - g, at.1 + g, HPos::Right, VPos::Top),
            ];
            // From the second ring on, only the diagonals: a label straight along a point's
            // error bar reads as the bar's (its leader line hidden under the bar).
            for &(x, y, hp, vp) in &cands[if ring == 0 { 0 } else { 4 }..] {
                let x0 = match hp {
                    HPos::Left => x,
                    HPos::Right => x - w,
                    HPos::Center => x - w / 2.0,
                };
                let y0 = match vp {
                    VPos::Top => y,
                    VPos::Bottom => y - h,
                    VPos::Center => y - h / 2.0,
                };
                let r = Rect {
                    x0,
                    y0,
                    x1: x0 + w,
                    y1: y0 + h,
                };
                let p = Placement {
                    x: x.round() as i32,
                    y: y.round() as i32,
                    h: hp,
                    v: vp,
                    free: true,
                    far: ring >= 1,
                };
                first.get_or_insert((p, r));
                // Near its point (no leader line), a label must be nearer it than any other
                // point by 3 px, or it reads as the neighbour's.
                let own = distance(at, &r);
                let ambiguous = !p.far
                    && self.points.iter().any(|q| {
                        (q.0 - at.0).hypot(q.1 - at.1) > 0.5 && distance(*q, &r) < own + 3.0
                    });
                if !ambiguous
                    && r.inside(&self.bounds, 0.0)
                    // 1 px clear: the drawn label sits at its rounded anchor
                    && !self.taken.iter().any(|t| t.overlaps(&r, -1.0))
                {
                    self.taken.push(r);
                    return p;
                }
            }
        }
        // No free place: the first candidate, not reserved; the caller leaves the label out
        // (or draws it knowing it overlaps).
        let (mut p, _) = first.expect("candidates");
        p.free = false;
        p
    }
}

/// The sample a legend entry draws: the same mark the plot uses.
#[derive(Debug, Clone, Copy)]
pub enum Key {
    /// A line of `width` px, dashed or solid.
    Line {
        /// Colour.
        colour: RGBColor,
        /// Width [px].
        width: u32,
        /// Dashed (6 px on, 4 px off) as the overlay draws it.
        dashed: bool,
    },
    /// A circle of `radius` px, filled or open.
    Dot {
        /// Colour.
        colour: RGBColor,
        /// Filled or a 2 px ring.
        filled: bool,
        /// Radius [px].
        radius: u32,
    },
    /// A triangle (filled).
    Triangle(RGBColor),
    /// A cross.
    Cross(RGBColor),
    /// A diamond (filled).
    Diamond(RGBColor),
    /// A filled box with `opacity` (a band).
    Band {
        /// Colour.
        colour: RGBColor,
        /// Opacity in [0, 1].
        opacity: f64,
    },
    /// A data marker as [`draw_marker`] draws it (radius 5 px).
    Marker {
        /// Shape.
        shape: Shape,
        /// Colour.
        colour: RGBColor,
        /// Filled (a used point) or hollow (unstable, not used).
        filled: bool,
    },
    /// A colour swatch (a flat bar, not a marker): what a colour means.
    Swatch(RGBColor),
    /// No sample (a note).
    None,
}

/// One legend row: a sample and its text (markup allowed).
#[derive(Debug, Clone)]
pub struct Entry {
    /// The sample.
    pub key: Key,
    /// The text.
    pub text: String,
}

impl Entry {
    /// An entry.
    pub fn new(key: Key, text: impl Into<String>) -> Self {
        Self {
            key,
            text: text.into(),
        }
    }
}

/// Width of a legend sample [px].
const SAMPLE_W: i32 = 26;

/// Draw a legend in `cols` columns of `col_w` px from (x, y) [px] on the root area, one row every
/// `1.6·size` px; returns the box it takes. The samples are drawn as the plot draws its marks.
pub fn legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    (x, y): (i32, i32),
    col_w: i32,
    cols: usize,
    size: u32,
) -> Result<Rect, DrawingAreaErrorKind<DB::ErrorType>> {
    let row_h = (size as f64 * 1.6).round() as i32;
    let font = ("sans-serif", size).into_font().color(&BLACK);
    let cols = cols.max(1);
    let mut right = x as f64;
    for (i, e) in entries.iter().enumerate() {
        let cx = x + (i % cols) as i32 * col_w;
        let cy = y + (i / cols) as i32 * row_h + row_h / 2;
        let mid = cx + SAMPLE_W / 2;
        match e.key {
            Key::Line {
                colour,
                width,
                dashed,
            } => {
                let st = colour.stroke_width(width);
                if dashed {
                    for k in 0..3 {
                        let a = cx + k * 10;
                        root.draw(&PathElement::new(vec![(a, cy), (a + 6, cy)], st))?;
                    }
                } else {
                    root.draw(&PathElement::new(vec![(cx, cy), (cx + SAMPLE_W, cy)], st))?;
                }
            }
            Key::Dot {
                colour,
                filled,
                radius,
            } => {
                let st = if filled {
                    colour.filled()
                } else {
                    colour.stroke_width(2)
                };
                root.draw(&Circle::new((mid, cy), radius, st))?;
            }
            Key::Triangle(c) => {
                root.draw(&TriangleMarker::new((mid, cy), 6, c.filled()))?;
            }
            Key::Cross(c) => {
                root.draw(&Cross::new((mid, cy), 5, c.stroke_width(2)))?;
            }
            Key::Diamond(c) => {
                root.draw(&Polygon::new(
                    vec![(mid, cy - 6), (mid + 6, cy), (mid, cy + 6), (mid - 6, cy)],
                    c.filled(),
                ))?;
            }
            Key::Band { colour, opacity } => {
                root.draw(&Rectangle::new(
                    [(cx, cy - 6), (cx + SAMPLE_W, cy + 6)],
                    colour.mix(opacity).filled(),
                ))?;
            }
            Key::Marker {
                shape,
                colour,
                filled,
            } => draw_marker(root, (mid, cy), shape, 5.0, colour, filled)?,
            Key::Swatch(c) => {
                root.draw(&Rectangle::new(
                    [(cx + 3, cy - 4), (cx + SAMPLE_W - 3, cy + 4)],
                    c.filled(),
                ))?;
            }
            Key::None => {}
        }
        let tx = if matches!(e.key, Key::None) {
            cx
        } else {
            cx + SAMPLE_W + 8
        };
        root.draw(&Text::new(
            e.text.clone(),
            (tx, cy),
            font.clone().pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
        right = right.max(tx as f64 + text_width_px(&e.text, size as f64 / 1.24));
    }
    let rows = entries.len().div_ceil(cols) as i32;
    Ok(Rect {
        x0: x as f64,
        y0: y as f64,
        x1: right,
        y1: (y + rows * row_h) as f64,
    })
}

/// Draw `text` at a [`Placement`] on the root area.
pub fn draw_placed<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    p: Placement,
    font: TextStyle,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.draw(&Text::new(
        text.to_string(),
        (p.x, p.y),
        font.pos(Pos::new(p.h, p.v)),
    ))
}

/// A figure and what its caller should hear about it (an axis bounded, values not drawn).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The SVG.
    pub svg: String,
    /// Warnings, one sentence each (also drawn on the figure).
    pub warnings: Vec<String>,
}

// ---------------------------------------------------------------------------------------------
// Markers

/// The shape of a data marker. Every figure draws a used point filled and a point that is
/// unstable or not used hollow (an outline on white): hollow means the same thing everywhere.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// A disc.
    Circle,
    /// A square.
    Square,
    /// A triangle, point up.
    Triangle,
    /// A triangle, point down.
    TriangleDown,
    /// A diamond (a square on its corner).
    Diamond,
    /// A diagonal cross (×).
    Cross,
    /// An upright cross (+).
    Plus,
    /// A five-pointed star.
    Star,
    /// A pentagon.
    Pentagon,
    /// A hexagon.
    Hexagon,
    /// A triangle, point left.
    TriangleLeft,
    /// A triangle, point right.
    TriangleRight,
}

impl Shape {
    /// The shapes in the order figures hand them to series.
    pub const ALL: [Shape; 12] = [
        Shape::Circle,
        Shape::Square,
        Shape::Diamond,
        Shape::TriangleDown,
        Shape::Star,
        Shape::Plus,
        Shape::Pentagon,
        Shape::Hexagon,
        Shape::TriangleLeft,
        Shape::TriangleRight,
        Shape::Triangle,
        Shape::Cross,
    ];

    /// The outline of the shape about (0, 0) for a half-size of `r` px (`None` for the circle).
    fn outline(self, r: f64) -> Option<Vec<(f64, f64)>> {
        let poly = |n: usize, rot: f64, radii: &[f64]| -> Vec<(f64, f64)> {
            (0..n)
                .map(|k| {
                    let a = rot + k as f64 * std::f64::consts::TAU / n as f64;
                    let rr = radii[k % radii.len()];
                    (rr * a.sin(), -rr * a.cos())
                })
                .collect()
        };
        let arms = |w: f64| {
            // an upright cross of arm half-width w
            vec![
                (-w, -r),
                (w, -r),
                (w, -w),
                (r, -w),
                (r, w),
                (w, w),
                (w, r),
                (-w, r),
                (-w, w),
                (-r, w),
                (-r, -w),
                (-w, -w),
            ]
        };
        let rot45 = |pts: Vec<(f64, f64)>| {
            let c = std::f64::consts::FRAC_1_SQRT_2;
            pts.into_iter()
                .map(|(x, y)| (c * (x - y), c * (x + y)))
                .collect()
        };
        match self {
            Shape::Circle => None,
            Shape::Square => Some(vec![
                (-0.85 * r, -0.85 * r),
                (0.85 * r, -0.85 * r),
                (0.85 * r, 0.85 * r),
                (-0.85 * r, 0.85 * r),
            ]),
            Shape::Triangle => Some(
                poly(3, 0.0, &[1.2 * r])
                    .into_iter()
                    .map(|(x, y)| (x, y + 0.2 * r))
                    .collect(),
            ),
            Shape::TriangleDown => Some(
                poly(3, std::f64::consts::PI, &[1.2 * r])
                    .into_iter()
                    .map(|(x, y)| (x, y - 0.2 * r))
                    .collect(),
            ),
            Shape::Diamond => Some(vec![
                (0.0, -1.2 * r),
                (1.2 * r, 0.0),
                (0.0, 1.2 * r),
                (-1.2 * r, 0.0),
            ]),
            Shape::Plus => Some(arms(0.3 * r)),
            Shape::Cross => Some(rot45(arms(0.3 * r))),
            Shape::Star => Some(poly(10, 0.0, &[1.3 * r, 0.55 * r])),
            Shape::Pentagon => Some(poly(5, 0.0, &[1.1 * r])),
            Shape::Hexagon => Some(poly(6, 0.0, &[1.05 * r])),
            Shape::TriangleLeft => Some(
                poly(3, -std::f64::consts::FRAC_PI_2, &[1.2 * r])
                    .into_iter()
                    .map(|(x, y)| (x + 0.2 * r, y))
                    .collect(),
            ),
            Shape::TriangleRight => Some(
                poly(3, std::f64::consts::FRAC_PI_2, &[1.2 * r])
                    .into_iter()
                    .map(|(x, y)| (x - 0.2 * r, y))
                    .collect(),
            ),
        }
    }
}

/// Draw a marker of `shape`, half-size `r` px, centred on the pixel `at` of `area` (a root or
/// a legend area), filled or hollow (a 2 px outline on white).
pub fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    shape: Shape,
    r: f64,
    colour: RGBColor,
    filled: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    match shape.outline(r) {
        None => {
            let rr = r.round().max(1.0) as u32;
            if filled {
                area.draw(&Circle::new(at, rr, colour.filled()))
            } else {
                area.draw(&Circle::new(at, rr, WHITE.filled()))?;
                area.draw(&Circle::new(at, rr, colour.stroke_width(2)))
            }
        }
        Some(pts) => {
            let px: Vec<(i32, i32)> = pts
                .iter()
                .map(|(x, y)| (at.0 + x.round() as i32, at.1 + y.round() as i32))
                .collect();
            if filled {
                area.draw(&Polygon::new(px, colour.filled()))
            } else {
                area.draw(&Polygon::new(px.clone(), WHITE.filled()))?;
                let mut closed = px;
                closed.push(closed[0]);
                area.draw(&PathElement::new(closed, colour.stroke_width(2)))
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Labels that fit

/// The closing brackets of the brackets `text` leaves open, innermost first.
fn closers(text: &str) -> String {
    let mut open = Vec::new();
    for c in text.chars() {
        match c {
            '(' => open.push(')'),
            '[' => open.push(']'),
            ')' | ']' => {
                open.pop();
            }
            _ => {}
        }
    }
    open.into_iter().rev().collect()
}

/// `text` cut to `max_px` at a font of `font_px` (the SVG font size) [px]: whole words, then
/// "…", then the brackets the cut left open, closed ("Johnson and Homestead Valleys (incl.
/// Landers…)"). Unchanged when it fits.
pub fn ellipsize(text: &str, max_px: f64, font_px: f64) -> String {
    if text_width_px(text, font_px) <= max_px {
        return text.to_string();
    }
    let fits = |head: &str| {
        let head = head.trim_end_matches([' ', ',', ';', ':']);
        let s = format!("{head}…{}", closers(head));
        (text_width_px(&s, font_px) <= max_px).then_some(s)
    };
    // whole words first
    let mut best = None;
    for (i, c) in text.char_indices() {
        if c == ' ' {
            match fits(&text[..i]) {
                Some(s) => best = Some(s),
                None => break,
            }
        }
    }
    if let Some(s) = best {
        return s;
    }
    // a first word too long: characters of the plain text
    let p = plain(text);
    let mut out = String::from("…");
    for (i, _) in p.char_indices().skip(1) {
        match fits(&p[..i]) {
            Some(s) => out = s,
            None => break,
        }
    }
    out
}

/// `text` wrapped into lines of at most `max_px` at a font of `font_px` [px], broken at spaces
/// outside brackets (a bracket opened on a line closes on it); a piece longer than a line is
/// cut by [`ellipsize`].
pub fn wrap(text: &str, max_px: f64, font_px: f64) -> Vec<String> {
    // pieces: runs of text between spaces at bracket depth 0
    let mut pieces: Vec<String> = Vec::new();
    let mut cur = String::new();
    let mut depth = 0i32;
    for c in text.chars() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' => depth = (depth - 1).max(0),
            _ => {}
        }
        if c == ' ' && depth == 0 {
            if !cur.is_empty() {
                pieces.push(std::mem::take(&mut cur));
            }
        } else {
            cur.push(c);
        }
    }
    if !cur.is_empty() {
        pieces.push(cur);
    }
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for p in pieces {
        let joined = if line.is_empty() {
            p.clone()
        } else {
            format!("{line} {p}")
        };
        if text_width_px(&joined, font_px) <= max_px {
            line = joined;
        } else {
            if !line.is_empty() {
                lines.push(std::mem::take(&mut line));
            }
            line = ellipsize(&p, max_px, font_px);
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

// ---------------------------------------------------------------------------------------------
// Ticks

/// A tick label: the shortest decimal that shows `v` (no trailing zeros: 8, not 8.0; 0.5;
/// 1000), "0" for zero and for −0.
pub fn fmt_tick(v: f64) -> String {
    if !v.is_finite() {
        return String::new();
    }
    let mut s = format!("{v:.10}");
    if s.contains('.') {
        s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    if s == "-0" { "0".to_string() } else { s }
}

/// How many tick labels an axis of `axis_px` holds when its widest label is `label_px` wide,
/// with at least a label's height of space (`gap_px`) between neighbours [px]; at least 2.
/// plotters puts at most this many labels on a linear axis (`x_labels(n)`).
pub fn tick_budget(axis_px: f64, label_px: f64, gap_px: f64) -> usize {
    ((axis_px / (label_px + gap_px)).floor() as usize).max(2)
}

/// A generous width of the widest tick label plotters can write on a linear axis over
/// [`lo`, `hi`] at a font of `font_px` [px]: a sign, the integer digits of the larger end and
/// the decimals of a tenth of the range (the labels are round numbers, not the ends).
pub fn tick_label_px(lo: f64, hi: f64, font_px: f64) -> f64 {
    let step = ((hi - lo).abs() / 10.0).max(f64::MIN_POSITIVE);
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let m = lo.abs().max(hi.abs());
    text_width_px(&format!("-{m:.decimals$}"), font_px)
}

/// Ticks of a log axis: the values labelled and the values given a gridline (the labelled ones
/// among them).
#[derive(Debug, Clone, PartialEq)]
pub struct LogTicks {
    /// Labelled ticks, increasing.
    pub labelled: Vec<f64>,
    /// Gridlines, increasing (labelled ones included).
    pub grid: Vec<f64>,
}

/// Ticks of a log axis over [`lo`, `hi`] (0 < lo < hi, finite) with at most `max_labels`
/// labels (at least 2): the densest of 1–9, 1-2-5, 1-3 and 1 per decade (or every 2nd, 3rd, …
/// decade) that fits; a range too short for two of those is labelled at linear 1-2-5 steps.
/// Always at least two labels. Gridlines at 1–9 per decade over at most four decades, at the
/// decades over at most 60, else at the labels only.
pub fn log_ticks(lo: f64, hi: f64, max_labels: usize) -> LogTicks {
    let max_labels = max_labels.max(2);
    let (lo, hi) = (lo.min(hi), hi.max(lo));
    // v to 12 significant digits, without binary residue (1.9999999999999998 → 2)
    let tidy = |v: f64| {
        let p = 11 - v.abs().log10().floor() as i32;
        if p >= 0 {
            let k = 10f64.powi(p);
            (v * k).round() / k
        } else {
            let k = 10f64.powi(-p);
            (v / k).round() * k
        }
    };
    let within = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let per_decade = |mults: &[f64], every: i32| -> Vec<f64> {
        let mut v = Vec::new();
        let mut k = k0.div_euclid(every) * every;
        while k <= k1 {
            for m in mults {
                let x = tidy(m * 10f64.powi(k));
                if within(x) {
                    v.push(x);
                }
            }
            k += every;
        }
        v
    };
    let decades = (hi / lo).log10();
    let mut labelled = Vec::new();
    let sets: [&[f64]; 4] = [
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0],
        &[1.0, 2.0, 5.0],
        &[1.0, 3.0],
        &[1.0],
    ];
    for mults in sets {
        let v = per_decade(mults, 1);
        if v.len() <= max_labels {
            labelled = v;
            break;
        }
    }
    if labelled.is_empty() && decades >= 1.0 {
        let mut every = 2;
        loop {
            let v = per_decade(&[1.0], every);
            if v.len() <= max_labels {
                labelled = v;
                break;
            }
            every += 1;
        }
    }
    if labelled.len() < 2 {
        // a short range: linear steps of 1, 2, 2.5, 4 or 5 × 10^k, the finest that fits (or
        // the coarsest that gives two)
        let e = 10f64.powf((hi - lo).log10().floor());
        let at = |s: f64| -> Vec<f64> {
            let first = (lo / s - 1e-9).ceil() as i64;
            let last = (hi / s + 1e-9).floor() as i64;
            (first..=last).map(|i| tidy(i as f64 * s)).collect()
        };
        let finest = |steps: &[f64]| {
            let mut best: Option<Vec<f64>> = None;
            for s in steps {
                let v = at(s * e);
                if v.len() > max_labels {
                    break;
                }
                best = Some(v);
            }
            best.filter(|b| b.len() >= 2)
        };
        let nice = [10.0, 5.0, 2.0, 1.0, 0.5, 0.2, 0.1];
        let more = [10.0, 5.0, 4.0, 2.5, 2.0, 1.0, 0.5, 0.4, 0.25, 0.2, 0.1];
        let best = finest(&nice)
            .or_else(|| finest(&more))
            .or_else(|| more.iter().map(|s| at(s * e)).find(|v| v.len() >= 2));
        labelled = best.unwrap_or_default();
    }
    let mut grid = if decades <= 4.0 {
        per_decade(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 1)
    } else if decades <= 60.0 {
        per_decade(&[1.0], 1)
    } else {
        Vec::new()
    };
    grid.extend(labelled.iter().copied());
    grid.sort_by(f64::total_cmp);
    grid.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs());
    LogTicks { labelled, grid }
}

// ---------------------------------------------------------------------------------------------
// Checks a referee would make

/// One axis's tick labels (numbers lined up under a horizontal axis or beside a vertical one),
/// in order of increasing value.
#[derive(Debug, Clone)]
pub struct TickAxis {
    /// Under a horizontal axis (x) or beside a vertical one (y).
    pub horizontal: bool,
    /// Each label's value and its box.
    pub labels: Vec<(f64, TextBox)>,
}

fn number(text: &str) -> Option<f64> {
    let t = text.trim().replace('−', "-");
    if t.is_empty()
        || !t
            .chars()
            .all(|c| c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E'))
        || !t.chars().any(|c| c.is_ascii_digit())
    {
        return None;
    }
    t.parse().ok()
}

/// The tick labels of an SVG, axis by axis: numeric texts centred on one line (`text-anchor`
/// middle, the same y) or right-aligned on one column (`end`, the same x), split into axes
/// where the values stop increasing (panels side by side).
pub fn tick_axes(svg: &str) -> Vec<TickAxis> {
    let raw = raw_texts(svg);
    let mut out = Vec::new();
    for horizontal in [true, false] {
        let mut groups: Vec<(f64, Vec<(f64, TextBox)>)> = Vec::new();
        for t in raw.iter().filter(|t| !t.rotated) {
            let Some(v) = number(&t.text) else { continue };
            let key = match (horizontal, t.anchor.as_str()) {
                (true, "middle") => t.rect.y0,
                (false, "end") => t.rect.x1,
                _ => continue,
            };
            let b = TextBox {
                text: t.text.clone(),
                rect: t.rect,
            };
            match groups.iter_mut().find(|g| (g.0 - key).abs() < 0.5) {
                Some(g) => g.1.push((v, b)),
                None => groups.push((key, vec![(v, b)])),
            }
        }
        for (_, mut g) in groups {
            if g.len() < 2 {
                continue;
            }
            if horizontal {
                g.sort_by(|a, b| a.1.rect.x0.total_cmp(&b.1.rect.x0));
            } else {
                g.sort_by(|a, b| b.1.rect.y0.total_cmp(&a.1.rect.y0));
            }
            let mut axis: Vec<(f64, TextBox)> = Vec::new();
            for l in g {
                if axis.last().is_some_and(|p| l.0 < p.0) {
                    out.push(TickAxis {
                        horizontal,
                        labels: std::mem::take(&mut axis),
                    });
                }
                axis.push(l);
            }
            out.push(TickAxis {
                horizontal,
                labels: axis,
            });
        }
    }
    out.retain(|a| a.labels.len() >= 2);
    out
}

/// Least space between two neighbouring tick labels [px].
pub const TICK_GAP_PX: f64 = 2.0;

/// What is wrong with the tick labels: one value labelled twice on an axis, two neighbours
/// closer than [`TICK_GAP_PX`] (touching or overlapping), an axis whose labels all end in
/// zero decimals ("8.0, 7.0").
pub fn tick_problems(svg: &str) -> Vec<String> {
    let mut p = Vec::new();
    for a in tick_axes(svg) {
        let name = if a.horizontal { "x" } else { "y" };
        for w in a.labels.windows(2) {
            let (l, r) = (&w[0].1, &w[1].1);
            if w[0].0 == w[1].0 || l.text == r.text {
                p.push(format!("{name} tick label `{}` is drawn twice", l.text));
            }
            let gap = if a.horizontal {
                r.rect.x0 - l.rect.x1
            } else {
                l.rect.y0 - r.rect.y1
            };
            if gap < TICK_GAP_PX {
                p.push(format!(
                    "{name} tick labels `{}` and `{}` touch ({gap:.1} px apart)",
                    l.text, r.text
                ));
            }
        }
        let zero_decimals = |t: &str| {
            t.split_once('.')
                .is_some_and(|(_, d)| !d.is_empty() && d.chars().all(|c| c == '0'))
        };
        if a.labels.iter().all(|l| zero_decimals(&l.1.text)) {
            p.push(format!(
                "{name} tick labels `{}`, `{}`, … all end in zero decimals: drop them",
                a.labels[0].1.text, a.labels[1].1.text
            ));
        }
    }
    p
}

/// Units a figure writes in brackets ("ω [°]", "x [m]"), never in parentheses.
const UNITS: [&str; 12] = [
    "°", "deg", "rad", "m", "km", "mm", "cm", "s", "%", "Pa", "MPa", "m/s",
];

/// What is wrong with the texts themselves: a bracket left open or closed without opening (a
/// label cut short: a cut label ends in "…" and closes its brackets; see [`ellipsize`]), a unit
/// in parentheses ("ω (°)": every figure writes "ω [°]").
pub fn label_problems(svg: &str) -> Vec<String> {
    let mut p = Vec::new();
    for b in text_boxes(svg) {
        let mut open = Vec::new();
        let mut bad = false;
        for c in b.text.chars() {
            match c {
                '(' => open.push(')'),
                '[' => open.push(']'),
                ')' | ']' => bad |= open.pop() != Some(c),
                _ => {}
            }
        }
        if bad || !open.is_empty() {
            p.push(format!(
                "`{}` has unbalanced brackets (a cut label ends in … and closes its brackets)",
                b.text
            ));
        }
        for u in UNITS {
            if b.text.contains(&format!("({u})")) {
                p.push(format!(
                    "`{}` gives its unit in parentheses: write [{u}], as every figure does",
                    b.text
                ));
            }
        }
    }
    p
}

/// What is wrong with the panel letters of a figure of `n` panels: each of (a), (b), … must
/// start exactly one text, and no letter past the n-th may appear.
pub fn panel_letter_problems(svg: &str, n: usize) -> Vec<String> {
    let texts = text_boxes(svg);
    let mut p = Vec::new();
    for k in 0..=n {
        let letter = format!("({})", (b'a' + k as u8) as char);
        let count = texts.iter().filter(|t| t.text.starts_with(&letter)).count();
        if k < n && count != 1 {
            p.push(format!("panel letter {letter} starts {count} texts, not 1"));
        }
        if k == n && count > 0 {
            p.push(format!("panel letter {letter} on a figure of {n} panels"));
        }
    }
    p
}

/// Every check of this module on one figure: [`text_problems`] (overlaps, off the canvas),
/// [`tick_problems`] and [`label_problems`]. Empty for a figure a referee passes.
pub fn figure_problems(svg: &str) -> Vec<String> {
    let mut p = text_problems(svg);
    p.extend(tick_problems(svg));
    p.extend(label_problems(svg));
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markup_makes_sub_and_superscripts_and_leaves_the_rest() {
        assert_eq!(
            markup("K_{III}/K_{I} at θ_{D}"),
            "K<tspan baseline-shift=\"sub\" font-size=\"70%\">III</tspan>/K<tspan \
             baseline-shift=\"sub\" font-size=\"70%\">I</tspan> at θ<tspan \
             baseline-shift=\"sub\" font-size=\"70%\">D</tspan>"
        );
        assert_eq!(
            markup("10^{6}"),
            "10<tspan baseline-shift=\"super\" font-size=\"70%\">6</tspan>"
        );
        assert_eq!(markup("s_over_t_sd"), "s_over_t_sd");
        assert_eq!(plain("K_{III}/K_{I}"), "KIII/KI");
        // sub- and superscripts count at 70 % of their width
        let w = text_width_px("K_{I}", 10.0);
        assert!((w - (0.74 + 0.7 * 0.74) * 10.0).abs() < 1e-12, "{w}");
    }

    #[test]
    fn text_boxes_follow_anchor_and_rotation() {
        let svg = "<svg width=\"100\" height=\"50\" viewBox=\"0 0 100 50\">\n\
            <text x=\"50\" y=\"10\" dy=\"0.76em\" text-anchor=\"middle\" font-size=\"10\">\nab\n</text>\n\
            <text x=\"20\" y=\"35\" dy=\"0.5ex\" text-anchor=\"end\" font-size=\"10\" transform=\"rotate(270, 20, 35)\">\nab\n</text>\n\
            </svg>";
        let b = text_boxes(svg);
        assert_eq!(b.len(), 2);
        let w = text_width_px("ab", 10.0);
        assert!((w - 12.0).abs() < 1e-12);
        assert_eq!(
            b[0].rect,
            Rect {
                x0: 44.0,
                x1: 56.0,
                y0: 10.0,
                y1: 20.0
            }
        );
        // Rotated by −90° about (20, 35) it reads upwards and ends at the anchor (text-anchor
        // end), so it spans y 35..47, and x 15..25 about its centre line.
        assert_eq!(
            b[1].rect,
            Rect {
                x0: 15.0,
                x1: 25.0,
                y0: 35.0,
                y1: 47.0
            }
        );
        assert!(text_problems(svg).is_empty());
        let clash = svg.replace("x=\"20\" y=\"35\"", "x=\"50\" y=\"10\"");
        assert!(!text_problems(&clash).is_empty());
    }

    #[test]
    fn the_placer_never_puts_two_labels_on_each_other() {
        let mut p = Placer::new(Rect {
            x0: 0.0,
            y0: 0.0,
            x1: 400.0,
            y1: 300.0,
        });
        let mut rects = Vec::new();
        for i in 0..6 {
            let at = (200.0 + i as f64, 150.0);
            let q = p.place(at, "TT_20", 12.0, 6.0);
            assert!(q.free, "label {i} found no place");
            rects.push(*p.taken.last().unwrap());
        }
        for (i, a) in rects.iter().enumerate() {
            for b in &rects[i + 1..] {
                assert!(!a.overlaps(b, 0.0));
            }
        }
    }

    #[test]
    fn overlay_lines_are_sub_pixel_and_break_at_gaps() {
        let f = Frame {
            x: (0.0, 3.0),
            y: (0.0, 1.0),
            px_x: (0.0, 100.0),
            px_y: (50.0, 0.0),
        };
        let mut o = Overlay::new(f);
        o.line(
            &[
                (0.0, 0.0),
                (1.0, 0.5),
                (f64::NAN, 0.0),
                (2.0, 1.0),
                (3.0, 1.0),
            ],
            RGBColor(0, 0, 0),
            1.5,
            None,
        );
        // Two runs of two points either side of the NaN.
        assert_eq!(o.body.matches("<polyline").count(), 2, "{}", o.body);
        assert!(o.body.contains("33.33,25.00"), "{}", o.body);
        let svg = "<svg width=\"9\" height=\"9\">\n<rect x=\"0\" y=\"0\" width=\"0\" height=\"0\" \
                   opacity=\"1\" fill=\"#010203\" stroke=\"none\"/>\n</svg>\n";
        let done = finish(svg, &[o]);
        assert!(!done.contains("#010203"));
        assert!(done.contains("clip-path=\"url(#riedel-clip-0)\""));
    }

    #[test]
    fn ellipsize_cuts_at_words_and_closes_brackets() {
        let name = "Johnson and Homestead Valleys (incl. Landers, Emerson and Camp Rock faults)";
        let want = "Johnson and Homestead Valleys (incl. Landers…)";
        let cut = ellipsize(name, text_width_px(want, 10.5) + 1.0, 10.5);
        assert_eq!(cut, want);
        assert_eq!(ellipsize("short", 250.0, 10.5), "short");
        // one word too long: its characters
        let w = ellipsize("Supercalifragilistic", 60.0, 10.5);
        assert!(w.ends_with('…') && text_width_px(&w, 10.5) <= 60.0, "{w}");
        assert!(label_problems(&format!(
            "<svg width=\"900\" height=\"50\"><text x=\"1\" y=\"20\" font-size=\"10\">{cut}</text></svg>"
        ))
        .is_empty());
    }

    #[test]
    fn wrap_breaks_outside_brackets() {
        let lines = wrap(
            "bars: ±1 sd between realizations (one run: sd over its fractures) in every panel",
            200.0,
            10.5,
        );
        assert!(lines.len() >= 2, "{lines:?}");
        for l in &lines {
            assert!(text_width_px(l, 10.5) <= 200.0, "{l}");
            assert_eq!(l.matches('(').count(), l.matches(')').count(), "{l}");
        }
        assert_eq!(
            lines.join(" ").replace('…', "").split(' ').next(),
            Some("bars:")
        );
    }

    #[test]
    fn tick_labels_drop_zero_decimals() {
        assert_eq!(fmt_tick(8.0), "8");
        assert_eq!(fmt_tick(0.30000000000000004), "0.3");
        assert_eq!(fmt_tick(-0.0), "0");
        assert_eq!(fmt_tick(-150.0), "-150");
        assert_eq!(fmt_tick(0.005), "0.005");
        assert_eq!(fmt_tick(2000.0), "2000");
        assert_eq!(tick_budget(150.0, 25.0, 10.0), 4);
        assert_eq!(tick_budget(10.0, 25.0, 10.0), 2);
        // the labels of a box's ends at ±201.538 m are round: "-200", not "-201.538"
        assert_eq!(
            tick_label_px(-201.538, 201.538, 10.0),
            text_width_px("-202", 10.0)
        );
        assert_eq!(
            tick_label_px(-0.15, 0.15, 10.0),
            text_width_px("-0.15", 10.0)
        );
    }

    #[test]
    fn a_log_axis_labels_at_least_two_ticks_on_any_range() {
        let mut ranges = vec![
            (1.0, 11.0),
            (11.0, 14.0),
            (2.0, 20.0),
            (1.0, 200.0),
            (0.005, 2000.0),
        ];
        // every range from 1.01× to 10^6× at many starts
        for i in 0..60 {
            let lo = 10f64.powf(-3.0 + i as f64 * 0.137);
            for f in [1.01, 1.3, 2.0, 7.0, 11.0, 40.0, 300.0, 1e4, 1e6] {
                ranges.push((lo, lo * f));
            }
        }
        for (lo, hi) in ranges {
            for max in [2, 5, 10, 14] {
                let t = log_ticks(lo, hi, max);
                let l = &t.labelled;
                assert!(l.len() >= 2, "{lo}–{hi}, ≤ {max}: {l:?}");
                assert!(l.len() <= max.max(3), "{lo}–{hi}, ≤ {max}: {l:?}");
                assert!(l.windows(2).all(|w| w[0] < w[1]), "{l:?}");
                assert!(
                    l.iter()
                        .all(|v| *v >= lo * (1.0 - 1e-9) && *v <= hi * (1.0 + 1e-9))
                );
                let text: Vec<String> = l.iter().map(|v| fmt_tick(*v)).collect();
                let mut d = text.clone();
                d.dedup();
                assert_eq!(d, text, "{lo}–{hi}: a label twice");
                assert!(t.grid.len() <= 60, "{lo}–{hi}: {} gridlines", t.grid.len());
            }
        }
        // the two-system catalogue: labels inside the decade, one "10"
        let t = log_ticks(2.0, 20.0, 12);
        assert_eq!(
            t.labelled,
            [2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 20.0]
        );
        let t = log_ticks(1.0, 200.0, 8);
        assert_eq!(t.labelled, [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0]);
        assert_eq!(log_ticks(11.0, 14.0, 4).labelled, [11.0, 12.0, 13.0, 14.0]);
        assert_eq!(
            log_ticks(11.0, 14.0, 8).labelled,
            [11.0, 11.5, 12.0, 12.5, 13.0, 13.5, 14.0]
        );
    }

    #[test]
    fn a_label_is_not_put_nearer_another_point_than_its_own() {
        let mut p = Placer::new(Rect {
            x0: 0.0,
            y0: 0.0,
            x1: 400.0,
            y1: 300.0,
        });
        // two points 20 px apart on a line: the right one's label may not go left of it (it
        // would sit between them), nor the left one's right
        p.block_point((100.0, 150.0), 5.0, None, None, 0.0);
        p.block_point((120.0, 150.0), 5.0, None, None, 0.0);
        let a = p.place((100.0, 150.0), "2T", 12.0, 7.0);
        let b = p.place((120.0, 150.0), "T", 12.0, 7.0);
        assert!(a.free && b.free);
        let between = |q: &Placement, h: HPos| {
            matches!(
                (q.h, h),
                (HPos::Left, HPos::Left) | (HPos::Right, HPos::Right)
            ) && matches!(q.v, VPos::Center)
        };
        assert!(!between(&a, HPos::Left), "left point labelled on its right");
        assert!(
            !between(&b, HPos::Right),
            "right point labelled on its left"
        );
        // without the rule the first candidate (right of the point) would have been taken
        let mut lone = Placer::new(p.bounds);
        assert!(between(
            &lone.place((100.0, 150.0), "2T", 12.0, 7.0),
            HPos::Left
        ));
    }

    #[test]
    fn every_marker_shape_is_drawn_filled_and_hollow() {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (400, 40)).into_drawing_area();
            for (i, s) in Shape::ALL.iter().enumerate() {
                for filled in [true, false] {
                    let at = (15 + 30 * i as i32, if filled { 10 } else { 30 });
                    draw_marker(&root, at, *s, 5.0, RGBColor(0, 0, 0), filled).unwrap();
                }
            }
            root.present().unwrap();
        }
        // hollow ones: a white fill under a black outline
        assert_eq!(
            svg.matches("fill=\"#FFFFFF\"").count(),
            Shape::ALL.len(),
            "{svg}"
        );
    }

    #[test]
    fn tick_axes_split_panels_and_skip_other_numbers() {
        let svg = "<svg width=\"900\" height=\"100\">\n\
            <text x=\"100\" y=\"50\" dy=\"0.76em\" text-anchor=\"middle\" font-size=\"10\">\n10\n</text>\n\
            <text x=\"200\" y=\"50\" dy=\"0.76em\" text-anchor=\"middle\" font-size=\"10\">\n20\n</text>\n\
            <text x=\"400\" y=\"50\" dy=\"0.76em\" text-anchor=\"middle\" font-size=\"10\">\n10\n</text>\n\
            <text x=\"500\" y=\"50\" dy=\"0.76em\" text-anchor=\"middle\" font-size=\"10\">\n20\n</text>\n\
            <text x=\"600\" y=\"20\" font-size=\"10\">\n1.5\n</text>\n</svg>\n";
        let axes = tick_axes(svg);
        assert_eq!(axes.len(), 2, "{axes:?}");
        assert!(axes.iter().all(|a| a.horizontal && a.labels.len() == 2));
        assert!(tick_problems(svg).is_empty());
    }
}
