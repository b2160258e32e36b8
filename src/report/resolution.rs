//! `resolution.svg`: ω (panel a) and S/T (panel b) against the resolution (mean particle
//! diameters across T), for the first generation and the longer set, each a mean over
//! realizations with its sd.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::PlotError;
use super::dem::{DemRun, table2_id};
use super::svg::fmt_tick;

const FIG: &str = "resolution.svg";

/// Render the figure from per-config means (ids `X` and `X_d<N>` are the same configuration at
/// other resolutions).
pub fn resolution_svg(means: &[DemRun], title: &str) -> Result<String, PlotError> {
    let mut buf = String::new();
    draw(&mut buf, means, title).map_err(|e| PlotError::new(FIG, e))?;
    Ok(buf)
}

/// One plotted value: resolution, mean, sd, whether it is the longer set, whether it is stable
/// (the first generation: its stability rule, for a mean at least half of the realizations; the
/// longer set: found in at least half of them).
type Pt = (f64, f64, Option<f64>, bool, bool);

fn series(means: &[DemRun], base: &str, omega: bool) -> Vec<Pt> {
    let mut v: Vec<Pt> = Vec::new();
    for m in means.iter().filter(|m| table2_id(&m.id) == base) {
        let d = m.diameters_across_t;
        let first = if omega {
            m.omega_deg.map(|w| (w, m.omega_sd_deg))
        } else {
            m.s_over_t.map(|s| (s, m.s_over_t_sd))
        };
        if let Some((y, sd)) = first {
            v.push((d, y, sd, false, m.stable));
        }
        if let Some(l) = m.longer {
            let (y, sd) = if omega {
                (l.omega_deg, l.omega_sd_deg)
            } else {
                (l.s_over_t, l.s_over_t_sd)
            };
            v.push((d, y, sd, true, 2 * l.realizations >= m.realizations));
        }
    }
    v
}

/// One colour per configuration (in the order of their ids, repeating).
const PALETTE: [RGBColor; 4] = [
    RGBColor(0, 0, 0),
    RGBColor(0, 110, 200),
    RGBColor(200, 90, 0),
    RGBColor(0, 140, 70),
];

/// A panel's chart: the resolution across, ω [deg] or S/T up.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn draw<'a>(
    buf: &'a mut String,
    means: &[DemRun],
    title: &str,
) -> Result<(), Box<dyn std::error::Error + 'a>> {
    let root = SVGBackend::with_string(buf, (980, 460)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, body) = root.split_vertically(34);
    top.draw(&Text::new(
        title.to_string(),
        (12, 8),
        ("sans-serif", 16).into_font(),
    ))?;
    let (plots, legend) = body.split_horizontally(800);
    let panels = plots.split_evenly((1, 2));
    let mut bases: Vec<&str> = means.iter().map(|m| table2_id(&m.id)).collect();
    bases.dedup();
    bases.sort();
    bases.dedup();
    let d_max = means
        .iter()
        .map(|m| m.diameters_across_t)
        .fold(10.0f64, f64::max);
    for (k, panel) in panels.iter().enumerate() {
        draw_panel(panel, means, &bases, k == 0, d_max)?;
    }
    draw_legend(&legend, means, &bases)?;
    root.present()?;
    Ok(())
}

/// Panel (a), ω (`omega`), or (b), S/T: per configuration its first generation and its longer
/// set against the resolution, up to `d_max` diameters across T.
fn draw_panel<DB: DrawingBackend>(
    panel: &DrawingArea<DB, Shift>,
    means: &[DemRun],
    bases: &[&str],
    omega: bool,
    d_max: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let all: Vec<Pt> = bases.iter().flat_map(|b| series(means, b, omega)).collect();
    let y_hi = all
        .iter()
        .map(|p| p.1 + p.2.unwrap_or(0.0))
        .fold(if omega { 50.0 } else { 4.0 }, f64::max);
    let y_hi = if omega {
        (y_hi / 10.0).ceil() * 10.0
    } else {
        y_hi.ceil()
    };
    let mut chart = ChartBuilder::on(panel)
        .caption(
            if omega {
                "(a) twist angle ω"
            } else {
                "(b) spacing over thickness S/T"
            },
            ("sans-serif", 14),
        )
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(52)
        .build_cartesian_2d(5f64..(d_max + 5.0), 0f64..y_hi)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .x_desc("mean particle diameters across T")
        .y_desc(if omega {
            "twist angle ω [°]"
        } else {
            "S/T, spacing over thickness"
        })
        .axis_desc_style(("sans-serif", 14))
        .label_style(("sans-serif", 12))
        .x_label_formatter(&|v| fmt_tick(*v))
        .y_label_formatter(&|v| fmt_tick(*v))
        .draw()?;
    for (bi, b) in bases.iter().enumerate() {
        let c = PALETTE[bi % PALETTE.len()];
        for longer in [false, true] {
            let mut pts: Vec<Pt> = series(means, b, omega)
                .into_iter()
                .filter(|p| p.3 == longer)
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            // the longer set sits slightly right of the first generation
            let dx = if longer { 0.4 } else { -0.4 };
            let line: Vec<(f64, f64)> = pts.iter().map(|p| (p.0 + dx, p.1)).collect();
            let style = if longer {
                c.stroke_width(2)
            } else {
                c.mix(0.7).stroke_width(1)
            };
            chart.draw_series(LineSeries::new(line, style))?;
            for p in &pts {
                super::svg::error_bars(
                    &mut chart,
                    (p.0 + dx, p.1),
                    None,
                    p.2,
                    0.0,
                    c.stroke_width(1),
                )?;
                draw_point(&mut chart, (p.0 + dx, p.1), c, longer, p.4)?;
            }
        }
    }
    Ok(())
}

/// One point's marker: the longer set a triangle, the first generation a dot; hollow when
/// unstable.
fn draw_point<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    at: (f64, f64),
    c: RGBColor,
    longer: bool,
    stable: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    match (longer, stable) {
        (true, true) => {
            chart.draw_series(std::iter::once(TriangleMarker::new(at, 6, c.filled())))?;
        }
        (true, false) => {
            // plotters fills every TriangleMarker: a hollow one is its outline
            let outline = vec![(0, -6), (5, 3), (-5, 3), (0, -6)];
            chart.draw_series(std::iter::once(
                EmptyElement::at(at) + PathElement::new(outline, c.stroke_width(2)),
            ))?;
        }
        (false, true) => {
            chart.draw_series(std::iter::once(Circle::new(at, 4, c.filled())))?;
        }
        (false, false) => {
            chart.draw_series(std::iter::once(
                EmptyElement::at(at)
                    + Circle::new((0, 0), 4, WHITE.filled())
                    + Circle::new((0, 0), 4, c.stroke_width(2)),
            ))?;
        }
    }
    Ok(())
}

/// The legend right of the panels: the configurations' colours, the two sets' samples, hollow
/// (when a mean is unstable) and what the bars are.
fn draw_legend<DB: DrawingBackend>(
    legend: &DrawingArea<DB, Shift>,
    means: &[DemRun],
    bases: &[&str],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let lf = ("sans-serif", 13).into_font();
    let mut y = 30;
    for (bi, b) in bases.iter().enumerate() {
        let c = PALETTE[bi % PALETTE.len()];
        legend.draw(&Rectangle::new([(6, y - 5), (22, y + 5)], c.filled()))?;
        legend.draw(&Text::new(b.to_string(), (28, y - 7), lf.clone()))?;
        y += 24;
    }
    y += 10;
    // The samples as the plot draws them: thin line and dot, thick line and triangle.
    legend.draw(&PathElement::new(
        vec![(2, y), (26, y)],
        BLACK.mix(0.7).stroke_width(1),
    ))?;
    legend.draw(&Circle::new((14, y), 4, BLACK.filled()))?;
    legend.draw(&Text::new("first generation", (32, y - 7), lf.clone()))?;
    y += 24;
    legend.draw(&PathElement::new(
        vec![(2, y), (26, y)],
        BLACK.stroke_width(2),
    ))?;
    legend.draw(&TriangleMarker::new((14, y), 6, BLACK.filled()))?;
    legend.draw(&Text::new("longer set", (32, y - 7), lf.clone()))?;
    y += 30;
    if means.iter().any(|m| !m.stable) {
        legend.draw(&Circle::new((14, y), 4, BLACK.stroke_width(2)))?;
        legend.draw(&Text::new("hollow: unstable", (32, y - 7), lf.clone()))?;
        y += 16;
        legend.draw(&Text::new("(not a dataset point)", (32, y - 7), lf.clone()))?;
        y += 24;
    }
    for line in [
        "bars: ±1 sd between",
        "realizations; of one run,",
        "sd over its fractures",
    ] {
        legend.draw(&Text::new(line, (6, y), lf.clone()))?;
        y += 16;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::Mode;
    use crate::report::dem::LongerSet;

    fn mean(id: &str, d: f64, w: f64, longer: Option<f64>) -> DemRun {
        DemRun {
            id: id.into(),
            seed: None,
            realizations: 2,
            stable_realizations: 2,
            mode: Mode::Pss,
            theta_deg: 0.0,
            thickness_k: Some(1.0),
            thickness_m: 100.0,
            diameters_across_t: d,
            box_length_over_t: None,
            body: None,
            particles: 1000,
            offset_over_t: 0.005,
            omega_deg: Some(w),
            omega_sd_deg: Some(1.0),
            s_over_t: Some(1.8),
            s_over_t_sd: Some(0.3),
            n_fractures: 6,
            stable: true,
            wall_s: 1.0,
            longer: longer.map(|st| LongerSet {
                omega_deg: w + 3.0,
                omega_sd_deg: Some(1.0),
                s_over_t: st,
                s_over_t_sd: Some(0.2),
                n_fractures: 3,
                offset_over_t: 0.012,
                realizations: 2,
                intact_fraction: Some(0.3),
            }),
        }
    }

    #[test]
    fn series_group_resolutions_of_one_configuration() {
        let means = [
            mean("PSS_Tref", 10.0, 34.0, Some(3.4)),
            mean("PSS_Tref_d14", 14.0, 32.0, None),
            mean("TT_20", 10.0, 29.0, Some(2.5)),
        ];
        let s = series(&means, "PSS_Tref", true);
        assert_eq!(s.len(), 3, "two first-generation points, one longer");
        assert_eq!(s.iter().filter(|p| p.3).count(), 1);
        assert_eq!(
            s.iter().filter(|p| !p.3).map(|p| p.0).collect::<Vec<_>>(),
            [10.0, 14.0]
        );
        let svg = resolution_svg(&means, "resolution").unwrap();
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let texts: Vec<String> = doc
            .descendants()
            .filter(|n| n.has_tag_name("text"))
            .map(|n| n.text().unwrap_or("").trim().to_string())
            .collect();
        for t in ["PSS_Tref", "TT_20", "longer set", "first generation"] {
            assert!(texts.iter().any(|x| x == t), "{t} missing");
        }
    }
}
