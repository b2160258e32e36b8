//! `reports/fig8_fit.svg`: the data by material, the published Equation 8, the refit and its
//! 95 % bootstrap bands (the paper's Figure 8-b, redrawn).

use plotters::prelude::*;

use super::PlotError;
use super::svg::{Entry, Frame, Key, Overlay, error_bars, finish, legend, mark};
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
    let overlay = draw(&mut buf, set, fit, title).map_err(|e| PlotError::new(FIG, e))?;
    Ok(finish(&buf, &[overlay]))
}

fn draw<'a>(
    buf: &'a mut String,
    set: &EchelonSet,
    fit: &FitResult,
    title: &str,
) -> Result<Overlay, Box<dyn std::error::Error + 'a>> {
    let root = SVGBackend::with_string(buf, (900, 720)).into_drawing_area();
    root.fill(&WHITE)?;
    // The axes hold every point and its error bar (a DEM point above S/T = 4 was drawn off the
    // plot).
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
    let (plot, below) = root.split_vertically(560);
    let mut chart = ChartBuilder::on(&plot)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(0f64..x_max, 0f64..y_max)?;
    chart
        .configure_mesh()
        .x_desc("twist angle ω (°)")
        .y_desc("S/T, spacing over thickness")
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 13))
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.1}"))
        .bold_line_style(RGBColor(225, 225, 225))
        .light_line_style(TRANSPARENT)
        .draw()?;
    let frame = Frame::of(&chart);
    mark(&mut chart)?;
    let mut overlay = Overlay::new(frame);
    let mut entries = Vec::new();

    let red = RGBColor(200, 20, 20);
    let pink = RGBColor(250, 200, 200);
    let mut below_zero = false;
    if let Some(b) = &fit.bootstrap {
        let band: Vec<_> = b
            .band
            .iter()
            .filter(|p| p.omega_deg <= x_max && p.lo.is_finite())
            .collect();
        below_zero = band.iter().any(|p| p.pred_lo < 0.0 || p.lo < 0.0);
        // Clipped to the plotting area by the overlay; far values held near it so the SVG
        // keeps reasonable numbers.
        let clip = |v: f64| v.clamp(-y_max, 2.0 * y_max);
        let mut pred: Vec<(f64, f64)> = band
            .iter()
            .map(|p| (p.omega_deg, clip(p.pred_hi)))
            .collect();
        pred.extend(band.iter().rev().map(|p| (p.omega_deg, clip(p.pred_lo))));
        overlay.fill(&pred, pink, 0.45);
        entries.push(Entry::new(
            Key::Band {
                colour: pink,
                opacity: 0.45,
            },
            "95 % prediction band (bootstrap + residuals)",
        ));
        let mut curve: Vec<(f64, f64)> = band.iter().map(|p| (p.omega_deg, clip(p.hi))).collect();
        curve.extend(band.iter().rev().map(|p| (p.omega_deg, clip(p.lo))));
        overlay.fill(&curve, red, 0.3);
        entries.push(Entry::new(
            Key::Band {
                colour: red,
                opacity: 0.3,
            },
            format!(
                "95 % curve band ({} replicates, {} failed)",
                b.replicates, b.failed
            ),
        ));
    }
    let line = |law: ArctanLaw| -> Vec<(f64, f64)> {
        (0..=900)
            .map(|i| i as f64 * x_max / 900.0)
            .map(|d| (d, law.eval(d.to_radians())))
            .collect()
    };
    overlay.line(&line(ArctanLaw::PUBLISHED), BLACK, 2.0, Some((6.0, 4.0)));
    entries.push(Entry::new(
        Key::Line {
            colour: BLACK,
            width: 2,
            dashed: true,
        },
        "Equation 8, published (a 1.2, b 2.5, c 1, d π/2)",
    ));
    let p = fit.params;
    overlay.line(&line(p), red, 2.0, None);
    entries.push(Entry::new(
        Key::Line {
            colour: red,
            width: 2,
            dashed: false,
        },
        format!(
            "refit: a {:.3}, b {:.3}, c {:.3}, d {:.3}",
            p.a, p.b, p.c, p.d
        ),
    ));

    // Error bars (±1 sd) where a point has one, under the markers.
    for r in &set.records {
        let (w, st) = (r.omega.to_degrees(), r.s_over_t);
        let c = mode_colour(r.mode).mix(0.6);
        error_bars(
            &mut chart,
            (w, st),
            r.omega_sd.map(f64::to_degrees),
            r.s_over_t_sd,
            f64::NEG_INFINITY,
            c.stroke_width(1),
        )?;
    }
    let any_sd = set
        .records
        .iter()
        .any(|r| r.s_over_t_sd.is_some() || r.omega_sd.is_some());

    let mut materials: Vec<Material> = set.records.iter().map(|r| r.material).collect();
    materials.sort();
    materials.dedup();
    const S: i32 = 5;
    macro_rules! points {
        ($m:expr, $key:expr, |$c:ident| $shape:expr) => {{
            let pts: Vec<_> = set.records.iter().filter(|r| r.material == $m).collect();
            chart.draw_series(pts.iter().map(|r| {
                let $c = mode_colour(r.mode);
                EmptyElement::at((r.omega.to_degrees(), r.s_over_t)) + $shape
            }))?;
            entries.push(Entry::new($key, format!("{} ({} points)", $m, pts.len())));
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
                    chart.draw_series(pts.iter().map(|r| {
                        let c = mode_colour(r.mode);
                        let style = if sim { c.stroke_width(2) } else { c.filled() };
                        EmptyElement::at((r.omega.to_degrees(), r.s_over_t))
                            + Circle::new((0, 0), S, style)
                    }))?;
                    entries.push(Entry::new(
                        Key::Dot {
                            colour: BLACK,
                            filled: !sim,
                            radius: S as u32,
                        },
                        format!("{label} ({} points)", pts.len()),
                    ));
                }
            }
            Material::Clay => points!(m, Key::Triangle(BLACK), |c| TriangleMarker::new(
                (0, 0),
                S + 1,
                c.filled()
            )),
            Material::Sand => points!(m, Key::Cross(BLACK), |c| Cross::new(
                (0, 0),
                S,
                c.stroke_width(2)
            )),
            Material::Walnut => points!(
                m,
                Key::Dot {
                    colour: BLACK,
                    filled: false,
                    radius: S as u32
                },
                |c| Circle::new((0, 0), S, c.stroke_width(2))
            ),
            Material::Gypsum => points!(
                m,
                Key::Band {
                    colour: BLACK,
                    opacity: 1.0
                },
                |c| Rectangle::new([(-S, -S), (S, S)], c.filled())
            ),
            Material::Plexiglas => points!(m, Key::None, |c| Rectangle::new(
                [(-S, -S), (S, S)],
                c.stroke_width(2)
            )),
            Material::Other => points!(m, Key::None, |c| TriangleMarker::new(
                (0, 0),
                S + 1,
                c.stroke_width(2)
            )),
        }
    }
    for (mode, name) in [
        (Mode::Pss, "colour: pure strike-slip"),
        (Mode::Transtension, "colour: transtension"),
        (Mode::Transpression, "colour: transpression"),
    ] {
        if set.records.iter().any(|r| r.mode == mode) {
            entries.push(Entry::new(
                Key::Dot {
                    colour: mode_colour(mode),
                    filled: true,
                    radius: S as u32,
                },
                name,
            ));
        }
    }
    if any_sd {
        entries.push(Entry::new(Key::None, "bars: ±1 sd where a point has one"));
    }
    if below_zero {
        entries.push(Entry::new(
            Key::None,
            "the bands reach below S/T = 0 and are cut at the axis",
        ));
    }
    legend(&below, &entries, (75, 10), 420, 2, 13)?;
    root.present()?;
    Ok(overlay)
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
