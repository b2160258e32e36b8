//! `reports/fig8_fit.svg`: the data by material, the published Equation 8, the refit and its
//! 95 % bootstrap bands (the paper's Figure 8-b, redrawn).

use plotters::prelude::*;

use super::PlotError;
use crate::dataset::{EchelonSet, Material, Method, Mode};
use crate::fit::FitResult;
use crate::law::ArctanLaw;

const FIG: &str = "fig8_fit.svg";

fn mode_colour(m: Mode) -> RGBColor {
    match m {
        Mode::Pss => RGBColor(0, 0, 0),
        Mode::Transtension => RGBColor(0, 90, 200),
        Mode::Transpression => RGBColor(200, 100, 0),
    }
}

/// Render the figure as an SVG string. `title` goes on top; the fit may lack a bootstrap (no band).
pub fn fig8_svg(set: &EchelonSet, fit: &FitResult, title: &str) -> Result<String, PlotError> {
    let mut buf = String::new();
    draw(&mut buf, set, fit, title).map_err(|e| PlotError::new(FIG, e))?;
    Ok(buf)
}

fn draw<'a>(
    buf: &'a mut String,
    set: &EchelonSet,
    fit: &FitResult,
    title: &str,
) -> Result<(), Box<dyn std::error::Error + 'a>> {
    let root = SVGBackend::with_string(buf, (900, 620)).into_drawing_area();
    root.fill(&WHITE)?;
    // The axes hold every point (a DEM point above S/T = 4 was drawn off the plot).
    let top = set.records.iter().map(|r| r.s_over_t).fold(0.0, f64::max);
    let right = set
        .records
        .iter()
        .map(|r| r.omega.to_degrees())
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
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(0f64..x_max, 0f64..y_max)?;
    chart
        .configure_mesh()
        .x_desc("twist angle ω (°)")
        .y_desc("S/T, spacing over thickness (1)")
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 13))
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.1}"))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;

    let red = RGBColor(200, 20, 20);
    if let Some(b) = &fit.bootstrap {
        let band: Vec<_> = b
            .band
            .iter()
            .filter(|p| p.omega_deg <= x_max && p.lo.is_finite())
            .collect();
        let clip = |v: f64| v.clamp(-0.5, y_max + 0.5);
        let mut pred: Vec<(f64, f64)> = band
            .iter()
            .map(|p| (p.omega_deg, clip(p.pred_hi)))
            .collect();
        pred.extend(band.iter().rev().map(|p| (p.omega_deg, clip(p.pred_lo))));
        chart
            .draw_series(std::iter::once(Polygon::new(
                pred,
                RGBColor(250, 200, 200).mix(0.35).filled(),
            )))?
            .label("95 % prediction band (bootstrap + residuals)")
            .legend(|(x, y)| {
                Rectangle::new(
                    [(x, y - 5), (x + 20, y + 5)],
                    RGBColor(250, 200, 200).mix(0.5).filled(),
                )
            });
        let mut curve: Vec<(f64, f64)> = band.iter().map(|p| (p.omega_deg, clip(p.hi))).collect();
        curve.extend(band.iter().rev().map(|p| (p.omega_deg, clip(p.lo))));
        chart
            .draw_series(std::iter::once(Polygon::new(curve, red.mix(0.3).filled())))?
            .label(format!(
                "95 % curve band ({} replicates, {} failed)",
                b.replicates, b.failed
            ))
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 20, y + 5)], red.mix(0.4).filled())
            });
    }
    let line = |law: ArctanLaw| {
        (0..=600)
            .map(move |i| i as f64 * x_max / 600.0)
            .map(move |d| (d, law.eval(d.to_radians())))
    };
    chart
        .draw_series(DashedLineSeries::new(
            line(ArctanLaw::PUBLISHED),
            8,
            5,
            BLACK.stroke_width(2),
        ))?
        .label("Equation 8, published (1.2, 2.5, 1, π/2)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    let p = fit.params;
    chart
        .draw_series(LineSeries::new(line(p), red.stroke_width(2)))?
        .label(format!(
            "refit a={:.3} b={:.3} c={:.3} d={:.3}",
            p.a, p.b, p.c, p.d
        ))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2)));

    let mut materials: Vec<Material> = set.records.iter().map(|r| r.material).collect();
    materials.sort();
    materials.dedup();
    const S: i32 = 5;
    macro_rules! points {
        ($m:expr, |$c:ident| $shape:expr) => {{
            let pts: Vec<_> = set.records.iter().filter(|r| r.material == $m).collect();
            chart
                .draw_series(pts.iter().map(|r| {
                    let $c = mode_colour(r.mode);
                    EmptyElement::at((r.omega.to_degrees(), r.s_over_t)) + $shape
                }))?
                .label(format!("{} ({} points)", $m, pts.len()))
                .legend(|(x, y)| {
                    let $c = BLACK;
                    EmptyElement::at((x + 10, y)) + $shape
                });
        }};
    }
    for m in materials {
        match m {
            Material::Dem => {
                // the paper's DEM (Table 2) filled, ours (simulated) hollow
                for (sim, label) in [(false, "dem, paper"), (true, "dem, riedel (simulated)")] {
                    let pts: Vec<_> = set
                        .records
                        .iter()
                        .filter(|r| r.material == m && (r.method == Method::Simulated) == sim)
                        .collect();
                    if pts.is_empty() {
                        continue;
                    }
                    chart
                        .draw_series(pts.iter().map(|r| {
                            let c = mode_colour(r.mode);
                            let style = if sim { c.stroke_width(2) } else { c.filled() };
                            EmptyElement::at((r.omega.to_degrees(), r.s_over_t))
                                + Circle::new((0, 0), S, style)
                        }))?
                        .label(format!("{label} ({} points)", pts.len()))
                        .legend(move |(x, y)| {
                            let style = if sim {
                                BLACK.stroke_width(2)
                            } else {
                                BLACK.filled()
                            };
                            EmptyElement::at((x + 10, y)) + Circle::new((0, 0), S, style)
                        });
                }
            }
            Material::Clay => points!(m, |c| TriangleMarker::new((0, 0), S + 1, c.filled())),
            Material::Sand => points!(m, |c| Cross::new((0, 0), S, c.stroke_width(2))),
            Material::Walnut => points!(m, |c| Circle::new((0, 0), S, c.stroke_width(2))),
            Material::Gypsum => points!(m, |c| Rectangle::new([(-S, -S), (S, S)], c.filled())),
            Material::Plexiglas => {
                points!(m, |c| Rectangle::new([(-S, -S), (S, S)], c.stroke_width(2)))
            }
            Material::Other => {
                points!(m, |c| TriangleMarker::new((0, 0), S + 1, c.stroke_width(2)))
            }
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()?;
    root.draw(&Text::new(
        "marker colour: black pss, blue transtension, orange transpression",
        (90, 42),
        ("sans-serif", 13).into_font().color(&RGBColor(80, 80, 80)),
    ))?;
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::{FitOptions, fit_set};

    /// The y axis reaches past the highest point: a point at S/T = 4.6 gets the ticks up to 5.
    #[test]
    fn the_axes_hold_every_point() {
        let mut set = crate::dataset::table2();
        let fit = fit_set(&set, &FitOptions::default()).unwrap();
        let ticks = |svg: &str| -> Vec<f64> {
            let doc = svg.replace('\n', "");
            doc.split("<text")
                .filter_map(|t| t.split('>').nth(1))
                .filter_map(|t| t.trim_end_matches("</text").trim().parse::<f64>().ok())
                .collect()
        };
        let before = ticks(&fig8_svg(&set, &fit, "t").unwrap());
        assert!(!before.contains(&4.5), "{before:?}");
        let mut high = set.records[0].clone();
        high.s_over_t = 4.6;
        set.records.push(high);
        let after = ticks(&fig8_svg(&set, &fit, "t").unwrap());
        assert!(after.contains(&4.5) && after.contains(&5.0), "{after:?}");
    }
}
