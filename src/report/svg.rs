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
//!   estimate to put labels where they collide with nothing.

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
        out.push(TextBox {
            text: content,
            rect,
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
    /// Whether the label sits far from its point (from the third ring on): draw a leader line.
    pub far: bool,
}

/// Places point labels one after another where they overlap no label placed before, no
/// blocked rectangle, and stay inside the bounds.
#[derive(Debug, Clone)]
pub struct Placer {
    bounds: Rect,
    taken: Vec<Rect>,
}

impl Placer {
    /// A placer over `bounds` [px] (usually the plotting area).
    pub fn new(bounds: Rect) -> Self {
        Self {
            bounds,
            taken: Vec::new(),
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
    /// diagonals at `gap` px, then on rings 2.5, 4, 6, 8.5 and 12 times as far; blocks the box it
    /// takes.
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
            for (x, y, hp, vp) in cands {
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
                    far: ring >= 2,
                };
                first.get_or_insert((p, r));
                if r.inside(&self.bounds, 0.0) && !self.taken.iter().any(|t| t.overlaps(&r, 0.0)) {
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
}
