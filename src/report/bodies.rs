//! Does Equation 8 hold on each body? (issue 24, item 5). The DEM points of the bodies' boxes
//! (the longer set at maturity, the mean over realizations; `datasets/dem_bodies.csv`) against
//! the law's prediction at their own ω, and a figure of S/T and ω against Π_t = ρgT/σ_t.
//!
//! # The test
//! ```text
//! law        the main job's refit (its 95 % prediction band: curve + residual noise, on the
//!            bootstrap's ω grid, interpolated linearly), and the published law beside it
//! a point    ω̄ and (S/T)‾ over its realizations, sd the scatter between them (with one
//!            realization: the sd over the fractures of that run, and the row says so)
//! outside    the interval (S/T)‾ ± sd does not meet the band at ω̄
//! uninformative  the interval covers the whole band: it would be inside whatever the band
//!            (Enceladus 11 km: three realizations, S/T 2.39 ± 1.15 against a band 2.34–3.44)
//! ```
//! A point outside the band beyond its scatter says the law, as fitted to the paper's points,
//! does not describe the body's box at that Π_t; one inside says nothing against it.

use serde::Serialize;

use crate::dataset::Record;
use crate::fit::FitResult;
use crate::law::ArctanLaw;

/// Π_t of the paper's box: ρ g T / σ_t with ρ = 2500 kg/m³, g = 10 m/s², the Table 1
/// material's direct-tension strength on the standard packing (3.43 MPa, `reports/dem_material/`)
/// and T = 66–200 m (its thickness series; T_ref = 100 m) [1].
pub fn paper_pi_t(thickness_m: f64) -> f64 {
    2500.0 * 10.0 * thickness_m / 3.43e6
}

/// One row of `law_test.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LawTestRow {
    /// The configuration (`<body>_T<km>km`).
    pub id: String,
    /// The body.
    pub body: String,
    /// Its material.
    pub material: String,
    /// Π_t = ρgT/σ_t of the body at the thickness the box stands for [1].
    pub pi_t: f64,
    /// Π_c = ρgT/UCS of the body [1].
    pub pi_c: f64,
    /// Realizations the point is the mean of [-] (from the row's note; 0 when not stated).
    pub realizations: usize,
    /// ω of the longer set [deg].
    pub omega_deg: f64,
    /// Its sd [deg] (empty: none).
    pub omega_sd_deg: Option<f64>,
    /// S/T of the longer set [1].
    pub s_over_t: f64,
    /// Its sd [1] (empty: none).
    pub s_over_t_sd: Option<f64>,
    /// The refit's S/T at ω (empty: no refit passed the rule) [1].
    pub refit_s_over_t: Option<f64>,
    /// 2.5 % of the refit's prediction band at ω [1].
    pub band_lo: Option<f64>,
    /// 97.5 % of the refit's prediction band at ω [1].
    pub band_hi: Option<f64>,
    /// The published law's S/T at ω [1].
    pub published_s_over_t: f64,
    /// `inside`, `outside` (beyond the point's scatter), `uninformative` (its ±sd covers the
    /// whole band) or `no band`.
    pub verdict: String,
}

/// The runs a row's mean is over: its `realizations` column, else (rows written before the
/// column) the count in its note.
fn realizations(r: &Record) -> usize {
    r.context
        .realizations
        .unwrap_or_else(|| realizations_of(&r.note))
}

/// Realizations in a sweep row's note ("… 4 realizations (seeds 1,2,3,4) …"); 0 when absent.
fn realizations_of(note: &str) -> usize {
    note.split(" realizations")
        .next()
        .and_then(|h| h.rsplit(|c: char| !c.is_ascii_digit()).next())
        .and_then(|d| d.parse().ok())
        .unwrap_or(0)
}

/// Per body, its DEM points as the curve of [`crate::inversion::self_consistent`]: the rows
/// that carry a body and the body thickness they stand for (`body_thickness_m`).
pub fn body_curves(
    points: &[Record],
) -> std::collections::BTreeMap<String, Vec<crate::inversion::self_consistent::CurvePoint>> {
    let mut out = std::collections::BTreeMap::<String, Vec<_>>::new();
    for r in points {
        let (Some(body), Some(t)) = (&r.context.body, r.context.body_thickness_m) else {
            continue;
        };
        out.entry(body.clone())
            .or_default()
            .push(crate::inversion::self_consistent::CurvePoint {
                thickness_m: t,
                s_over_t: r.s_over_t,
                s_over_t_sd: r.s_over_t_sd.unwrap_or(0.0),
                omega_deg: r.omega.to_degrees(),
                omega_sd_deg: r.omega_sd.map_or(0.0, f64::to_degrees),
                realizations: realizations(r),
            });
    }
    out
}

/// Linear interpolation of the refit's prediction band at `omega_deg`; `None` outside its
/// grid or without a bootstrap.
pub fn band_at(fit: &FitResult, omega_deg: f64) -> Option<(f64, f64, f64)> {
    let b = &fit.bootstrap.as_ref()?.band;
    let k = b
        .windows(2)
        .position(|w| w[0].omega_deg <= omega_deg && omega_deg <= w[1].omega_deg)?;
    let (p, q) = (&b[k], &b[k + 1]);
    let t = if q.omega_deg > p.omega_deg {
        (omega_deg - p.omega_deg) / (q.omega_deg - p.omega_deg)
    } else {
        0.0
    };
    let lerp = |a: f64, c: f64| a + t * (c - a);
    Some((
        lerp(p.fit, q.fit),
        lerp(p.pred_lo, q.pred_lo),
        lerp(p.pred_hi, q.pred_hi),
    ))
}

/// The law test of every body point in `points` (rows without a body are left out), against
/// `refit` (when one passed the rule) and the published law.
pub fn law_test(points: &[Record], refit: Option<&FitResult>) -> Vec<LawTestRow> {
    let published = ArctanLaw::PUBLISHED;
    let mut rows: Vec<LawTestRow> = points
        .iter()
        .filter_map(|r| {
            let c = &r.context;
            let body = c.body.clone()?;
            let omega_deg = r.omega.to_degrees();
            let band = refit.and_then(|f| band_at(f, omega_deg));
            let sd = r.s_over_t_sd.unwrap_or(0.0);
            let verdict = match band {
                None => "no band".to_string(),
                Some((_, lo, hi)) if r.s_over_t + sd < lo || r.s_over_t - sd > hi => {
                    "outside".to_string()
                }
                // its ±sd covers the whole band: inside whatever the law said, so no test
                Some((_, lo, hi)) if r.s_over_t - sd <= lo && r.s_over_t + sd >= hi => {
                    "uninformative".to_string()
                }
                Some(_) => "inside".to_string(),
            };
            Some(LawTestRow {
                id: r.id.clone(),
                body,
                material: c.body_material.clone().unwrap_or_default(),
                pi_t: c.pi_t.unwrap_or(f64::NAN),
                pi_c: c.pi_c.unwrap_or(f64::NAN),
                realizations: realizations(r),
                omega_deg,
                omega_sd_deg: r.omega_sd.map(f64::to_degrees),
                s_over_t: r.s_over_t,
                s_over_t_sd: r.s_over_t_sd,
                refit_s_over_t: band.map(|b| b.0),
                band_lo: band.map(|b| b.1),
                band_hi: band.map(|b| b.2),
                published_s_over_t: published.eval(r.omega),
                verdict,
            })
        })
        .collect();
    rows.sort_by(|a, b| a.pi_t.total_cmp(&b.pi_t));
    rows
}

/// Figure: (a) S/T and (b) ω of the bodies' points against Π_t (log axis), the refit's
/// prediction band at each point's ω as a grey bar, the paper's box's Π_t range shaded.
pub fn bodies_svg(rows: &[LawTestRow], title: &str) -> Result<String, super::PlotError> {
    let mut buf = String::new();
    draw(&mut buf, rows, title).map_err(|e| super::PlotError::new("bodies_pi.svg", e))?;
    Ok(buf)
}

const BODY_COLOURS: [(&str, plotters::style::RGBColor); 6] = [
    ("earth", plotters::style::RGBColor(0, 110, 200)),
    ("mars", plotters::style::RGBColor(200, 70, 20)),
    ("europa", plotters::style::RGBColor(0, 140, 70)),
    ("ganymede", plotters::style::RGBColor(120, 60, 170)),
    ("enceladus", plotters::style::RGBColor(20, 150, 170)),
    ("moon", plotters::style::RGBColor(90, 90, 90)),
];

fn colour(body: &str) -> plotters::style::RGBColor {
    BODY_COLOURS
        .iter()
        .find(|(b, _)| *b == body)
        .map(|(_, c)| *c)
        .unwrap_or(plotters::style::RGBColor(0, 0, 0))
}

fn draw<'a>(
    buf: &'a mut String,
    rows: &[LawTestRow],
    title: &str,
) -> Result<(), Box<dyn std::error::Error + 'a>> {
    use plotters::prelude::*;
    let root = SVGBackend::with_string(buf, (1000, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, body) = root.split_vertically(36);
    top.draw(&Text::new(
        title.to_string(),
        (12, 9),
        ("sans-serif", 16).into_font(),
    ))?;
    let (plots, legend) = body.split_vertically(420);
    let panels = plots.split_evenly((1, 2));
    let (paper_lo, paper_hi) = (paper_pi_t(66.0), paper_pi_t(200.0));
    let pis = rows
        .iter()
        .map(|r| r.pi_t)
        .filter(|v| v.is_finite() && *v > 0.0);
    let x_lo = pis.clone().fold(paper_lo, f64::min);
    let x_hi = pis.fold(paper_hi, f64::max);
    let (x_lo, x_hi) = (
        10f64.powf(x_lo.log10().floor()),
        10f64.powf(x_hi.log10().ceil()),
    );
    for (k, panel) in panels.iter().enumerate() {
        let is_st = k == 0;
        let y_hi = rows
            .iter()
            .map(|r| {
                if is_st {
                    (r.s_over_t + r.s_over_t_sd.unwrap_or(0.0)).max(r.band_hi.unwrap_or(0.0))
                } else {
                    r.omega_deg + r.omega_sd_deg.unwrap_or(0.0)
                }
            })
            .fold(if is_st { 4.0 } else { 50.0 }, f64::max);
        let y_hi = if is_st {
            y_hi.ceil()
        } else {
            (y_hi / 10.0).ceil() * 10.0
        };
        let mut chart = ChartBuilder::on(panel)
            .caption(
                if is_st {
                    "(a) longer set: S/T"
                } else {
                    "(b) longer set: ω [°]"
                },
                ("sans-serif", 14),
            )
            .margin(14)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d((x_lo..x_hi).log_scale(), 0f64..y_hi)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .bold_line_style(RGBColor(230, 230, 230))
            .light_line_style(TRANSPARENT)
            .x_desc("Π_t = ρgT/σ_t")
            .axis_desc_style(("sans-serif", 13))
            .label_style(("sans-serif", 12))
            .x_label_formatter(&|v| super::svg::fmt_tick(*v))
            .y_label_formatter(&|v| super::svg::fmt_tick(*v))
            .draw()?;
        chart.draw_series(std::iter::once(Rectangle::new(
            [(paper_lo, 0.0), (paper_hi, y_hi)],
            RGBColor(245, 225, 160).mix(0.5).filled(),
        )))?;
        for r in rows {
            let col = colour(&r.body);
            if is_st && let (Some(lo), Some(hi)) = (r.band_lo, r.band_hi) {
                let x = r.pi_t * 1.04;
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(x, lo), (x, hi)],
                    RGBColor(150, 150, 150).stroke_width(5),
                )))?;
            }
            let (y, sd) = if is_st {
                (r.s_over_t, r.s_over_t_sd)
            } else {
                (r.omega_deg, r.omega_sd_deg)
            };
            if let Some(sd) = sd {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(r.pi_t, y - sd), (r.pi_t, y + sd)],
                    col.stroke_width(1),
                )))?;
            }
            let style = if r.realizations >= 2 {
                col.filled()
            } else {
                col.stroke_width(2)
            };
            chart.draw_series(std::iter::once(Circle::new((r.pi_t, y), 5, style)))?;
        }
    }
    let f = ("sans-serif", 13).into_font();
    let mut x = 14;
    let mut seen: Vec<&str> = rows.iter().map(|r| r.body.as_str()).collect();
    seen.sort();
    seen.dedup();
    for b in seen {
        legend.draw(&Circle::new((x + 6, 14), 5, colour(b).filled()))?;
        legend.draw(&Text::new(b.to_string(), (x + 16, 7), f.clone()))?;
        x += 120;
    }
    for (k, line) in [
        "filled dots: the mean over realizations, bars ±1 sd between them; hollow: one run, bars ±1 sd over its fractures",
        "grey bars in (a): the refit's 95 % prediction band at the point's own ω (law_test.csv)",
        "shaded: Π_t of the paper's box (T = 66–200 m, ρ 2500 kg/m³, g 10 m/s², σ_t 3.43 MPa)",
    ]
    .iter()
    .enumerate()
    {
        legend.draw(&Text::new(
            line.to_string(),
            (14, 32 + 18 * k as i32),
            f.clone(),
        ))?;
    }
    root.present()?;
    Ok(())
}

/// The groups a body law is tried for: every body alone, then every material that boxes of two
/// bodies or more stand for, pooled under the material's id (the icy moons' boxes are one ice
/// at nearby Π_t: issue 24's twin experiment found Ganymede 2.3 km and Europa 2.5 km, the same
/// box within 0.16 % of Π_t, as far apart seed by seed as the realizations). In name order.
pub fn law_groups(rows: &[LawTestRow]) -> Vec<(String, Vec<String>)> {
    let mut bodies: Vec<&str> = rows.iter().map(|r| r.body.as_str()).collect();
    bodies.sort_unstable();
    bodies.dedup();
    let mut groups: Vec<(String, Vec<String>)> = bodies
        .iter()
        .map(|b| (b.to_string(), vec![b.to_string()]))
        .collect();
    let mut materials: Vec<&str> = rows.iter().map(|r| r.material.as_str()).collect();
    materials.sort_unstable();
    materials.dedup();
    for m in materials {
        let mut of: Vec<String> = rows
            .iter()
            .filter(|r| r.material == m)
            .map(|r| r.body.clone())
            .collect();
        of.sort_unstable();
        of.dedup();
        if of.len() >= 2 && !m.is_empty() && !bodies.contains(&m) {
            groups.push((m.to_string(), of));
        }
    }
    groups
}

/// The bodies of `catalogued` (the catalogue's systems' bodies, any order, repeats allowed) that
/// have no DEM point in `rows`, in name order: `body_laws.csv` says so for each rather than leave
/// them out in silence.
pub fn bodies_without_points(catalogued: &[&str], rows: &[LawTestRow]) -> Vec<String> {
    let mut v: Vec<String> = catalogued
        .iter()
        .filter(|b| !rows.iter().any(|r| r.body == **b))
        .map(|b| b.to_string())
        .collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// A law the report fitted on DEM points of one body, or of a material several bodies share,
/// and what it did on their systems ([`crate::inversion::invert_within_data`]).
#[derive(Debug, Clone)]
pub struct AppliedLaw {
    /// The body or material (`bodies/<name>/`).
    pub name: String,
    /// The bodies whose points it was fitted on.
    pub members: Vec<String>,
    /// Its file (`bodies/<name>/body_law.json`); `None`: no law (then `reason` says why).
    pub label: Option<String>,
    /// Why it was fitted, or not.
    pub reason: String,
    /// Its systems' outcomes (empty without a law).
    pub outcomes: Vec<crate::inversion::Outcome>,
}

impl AppliedLaw {
    /// A material's law (pooled over several bodies), not one body's.
    pub fn is_pooled(&self) -> bool {
        self.members.len() != 1 || self.members[0] != self.name
    }
}

/// One row of `reports/bodies/systems.csv`: every line of evidence the report has on the
/// thickness of one catalogued system whose body has DEM points. Lengths \[m\], angles \[deg\].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SystemEvidence {
    /// System id.
    pub id: String,
    /// Its body.
    pub body: String,
    /// Observed ω range \[deg\].
    pub omega_lo_deg: f64,
    /// Observed ω range \[deg\].
    pub omega_hi_deg: f64,
    /// The paper's printed thickness.
    pub paper_printed: String,
    /// Interval mode with the published law \[m\].
    pub published_lo_m: Option<f64>,
    /// Interval mode with the published law \[m\].
    pub published_hi_m: Option<f64>,
    /// Interval mode with the main refit (empty: no refit, or it cannot invert it) \[m\].
    pub refit_lo_m: Option<f64>,
    /// Interval mode with the main refit \[m\].
    pub refit_hi_m: Option<f64>,
    /// The main refit's 95 % band, lower end \[m\].
    pub refit_band_p2_5_m: Option<f64>,
    /// The main refit's 95 % band, upper end \[m\].
    pub refit_band_p97_5_m: Option<f64>,
    /// The body's DEM points \[-\].
    pub dem_points: usize,
    /// Of those, outside the refit's band beyond their scatter \[-\].
    pub dem_points_outside: usize,
    /// The lowest ω̄ of the body's points \[deg\].
    pub dem_omega_lo_deg: f64,
    /// The highest ω̄ of the body's points \[deg\].
    pub dem_omega_hi_deg: f64,
    /// The body's own law (`bodies/<body>/body_law.json`), or `none`.
    pub body_law: String,
    /// Interval mode with it \[m\].
    pub body_law_lo_m: Option<f64>,
    /// Interval mode with it \[m\].
    pub body_law_hi_m: Option<f64>,
    /// Why there is no body law, or why it was not used on this system; empty when it was.
    pub body_law_note: String,
    /// The law of the body's material pooled over bodies (`bodies/<material>/body_law.json`),
    /// or `none`.
    pub material_law: String,
    /// Interval mode with it \[m\].
    pub material_law_lo_m: Option<f64>,
    /// Interval mode with it \[m\].
    pub material_law_hi_m: Option<f64>,
    /// Why there is none, or why it was not used on this system; empty when it was.
    pub material_law_note: String,
    /// Self-consistent thickness, the interval \[m\] (`self_consistent.csv`).
    pub self_consistent_lo_m: Option<f64>,
    /// Self-consistent thickness, upper end \[m\].
    pub self_consistent_hi_m: Option<f64>,
    /// Its verdict in words.
    pub self_consistent_verdict: String,
}

/// `reports/bodies/systems.csv`: for each catalogued system whose body has DEM points (in
/// catalogue order), the paper's printed thickness, the published law's and the main refit's
/// intervals, the body's points against the refit's band, the body law's and the pooled
/// material law's intervals (or why not), and the self-consistent thickness, side by side.
/// `published` and `refit` are inversions of the same catalogue (matched by id).
pub fn systems_evidence(
    catalogue: &crate::inversion::Catalogue,
    published: &[crate::inversion::SystemResult],
    refit: Option<&[crate::inversion::SystemResult]>,
    rows: &[LawTestRow],
    laws: &[AppliedLaw],
    self_consistent: &[crate::inversion::self_consistent::SelfConsistent],
) -> Vec<SystemEvidence> {
    let m = |x: f64| (x * 10.0).round() / 10.0;
    fn find<'a>(
        rs: &'a [crate::inversion::SystemResult],
        id: &str,
    ) -> Option<&'a crate::inversion::SystemResult> {
        rs.iter().find(|r| r.system.id == id)
    }
    let law_of =
        |s: &crate::inversion::System, pooled: bool| -> (String, Option<[f64; 2]>, String) {
            let body = s.body.as_str();
            let Some(l) = laws
                .iter()
                .find(|l| l.is_pooled() == pooled && l.members.iter().any(|b| b == body))
            else {
                let why = if pooled {
                    "no other body's boxes share this material"
                } else {
                    "no body law"
                };
                return ("none".into(), None, why.into());
            };
            let Some(label) = &l.label else {
                return ("none".into(), None, l.reason.clone());
            };
            match l.outcomes.iter().find(|o| o.system().id == s.id) {
                Some(crate::inversion::Outcome::Inverted(r)) => (
                    label.clone(),
                    Some([m(r.interval.lo_m), m(r.interval.hi_m)]),
                    String::new(),
                ),
                Some(crate::inversion::Outcome::NotInverted { reason, .. }) => {
                    (label.clone(), None, reason.clone())
                }
                None => (label.clone(), None, "not among the law's systems".into()),
            }
        };
    catalogue
        .systems
        .iter()
        .filter_map(|s| {
            let body = s.body.as_str();
            let pts: Vec<&LawTestRow> = rows.iter().filter(|r| r.body == body).collect();
            if pts.is_empty() {
                return None;
            }
            let (lo, hi) = s.omega.ends();
            let p = find(published, &s.id);
            let r = refit.and_then(|rs| find(rs, &s.id));
            let (body_law, bl, body_law_note) = law_of(s, false);
            let (material_law, ml, material_law_note) = law_of(s, true);
            let sc = self_consistent.iter().find(|c| c.id == s.id);
            let om = |f: fn(f64, f64) -> f64, init| pts.iter().map(|x| x.omega_deg).fold(init, f);
            Some(SystemEvidence {
                id: s.id.clone(),
                body: body.to_string(),
                omega_lo_deg: lo.to_degrees(),
                omega_hi_deg: hi.to_degrees(),
                paper_printed: s
                    .paper
                    .as_ref()
                    .map(|p| p.printed.clone())
                    .unwrap_or_default(),
                published_lo_m: p.as_ref().map(|x| m(x.interval.lo_m)),
                published_hi_m: p.as_ref().map(|x| m(x.interval.hi_m)),
                refit_lo_m: r.as_ref().map(|x| m(x.interval.lo_m)),
                refit_hi_m: r.as_ref().map(|x| m(x.interval.hi_m)),
                refit_band_p2_5_m: r.as_ref().map(|x| m(x.band.quantiles.p2_5)),
                refit_band_p97_5_m: r.as_ref().map(|x| m(x.band.quantiles.p97_5)),
                dem_points: pts.len(),
                dem_points_outside: pts.iter().filter(|x| x.verdict == "outside").count(),
                dem_omega_lo_deg: om(f64::min, f64::INFINITY),
                dem_omega_hi_deg: om(f64::max, f64::NEG_INFINITY),
                body_law,
                body_law_lo_m: bl.map(|v| v[0]),
                body_law_hi_m: bl.map(|v| v[1]),
                body_law_note,
                material_law,
                material_law_lo_m: ml.map(|v| v[0]),
                material_law_hi_m: ml.map(|v| v[1]),
                material_law_note,
                self_consistent_lo_m: sc.and_then(|c| c.t_lo_m),
                self_consistent_hi_m: sc.and_then(|c| c.t_hi_m),
                self_consistent_verdict: sc.map(|c| c.verdict.clone()).unwrap_or_default(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::{Context, Material, Method, Mode};
    use crate::fit::{BandPoint, Bootstrap};

    fn point(body: &str, pi_t: f64, omega_deg: f64, st: f64, sd: f64) -> Record {
        Record {
            id: format!("{body}_x"),
            source: "riedel".into(),
            material: Material::Dem,
            method: Method::Simulated,
            mode: Mode::Pss,
            mode_angle: 0.0,
            thickness: Some(100.0),
            spacing: Some(100.0 * st),
            length_unit: Some("m".into()),
            s_over_t: st,
            omega: omega_deg.to_radians(),
            omega_sd: Some(2f64.to_radians()),
            s_over_t_sd: Some(sd),
            note: "longer set at maturity; 4 realizations (seeds 1,2,3,4), 4 with".into(),
            context: Context {
                body: Some(body.into()),
                body_material: Some("ice_ih".into()),
                pi_t: Some(pi_t),
                pi_c: Some(pi_t / 8.0),
                ..Default::default()
            },
        }
    }

    /// A band S/T ∈ [2, 3] at every ω: a point at 2.5 is inside, one at 4 ± 0.5 outside, one at
    /// 3.4 ± 0.5 inside by its scatter, one at 2.6 ± 0.7 covers the band (uninformative); a row
    /// without a body is left out.
    #[test]
    fn points_are_judged_against_the_band_at_their_own_omega() {
        let fit: FitResult = serde_json::from_str(
            &std::fs::read_to_string(
                std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fits/default.json"),
            )
            .unwrap(),
        )
        .unwrap();
        let mut fit = fit;
        fit.bootstrap = Some(Bootstrap {
            band: [10.0, 50.0]
                .iter()
                .map(|&w| BandPoint {
                    omega_deg: w,
                    fit: 2.5,
                    lo: 2.4,
                    median: 2.5,
                    hi: 2.6,
                    pred_lo: 2.0,
                    pred_hi: 3.0,
                })
                .collect(),
            ..fit.bootstrap.clone().unwrap()
        });
        let mut no_body = point("x", 1.0, 30.0, 2.5, 0.1);
        no_body.context.body = None;
        let rows = law_test(
            &[
                point("europa", 2.0, 30.0, 2.5, 0.1),
                point("earth", 20.0, 35.0, 4.0, 0.5),
                point("mars", 60.0, 35.0, 3.4, 0.5),
                point("mars", 90.0, 35.0, 2.6, 0.7),
                no_body,
            ],
            Some(&fit),
        );
        let v: Vec<(&str, &str)> = rows
            .iter()
            .map(|r| (r.body.as_str(), r.verdict.as_str()))
            .collect();
        assert_eq!(
            v,
            [
                ("europa", "inside"),
                ("earth", "outside"),
                ("mars", "inside"),
                ("mars", "uninformative")
            ]
        );
        assert_eq!(rows[0].realizations, 4);
        assert_eq!(rows[0].band_lo, Some(2.0));
        let p = ArctanLaw::PUBLISHED.eval(35f64.to_radians());
        assert!((rows[1].published_s_over_t - p).abs() < 1e-12);
        // without a refit nothing is judged
        let rows = law_test(&[point("europa", 2.0, 30.0, 2.5, 0.1)], None);
        assert_eq!(rows[0].verdict, "no band");
        let svg = bodies_svg(&rows, "t").unwrap();
        assert!(svg.contains("europa"));
    }

    /// The figure passes the referee checks with one point, and with the five bodies spread
    /// over three decades of Π_t.
    #[test]
    fn the_figure_passes_the_checks_at_several_sizes() {
        let one = law_test(&[point("europa", 2.0, 30.0, 2.5, 0.1)], None);
        let many = law_test(
            &[
                point("enceladus", 0.8, 28.0, 2.2, 0.3),
                point("europa", 2.0, 30.0, 2.5, 0.1),
                point("ganymede", 2.5, 33.0, 2.7, 0.4),
                point("earth", 20.0, 35.0, 4.0, 0.5),
                point("mars", 86.0, 38.0, 3.4, 0.5),
            ],
            None,
        );
        for rows in [one, many] {
            let svg = bodies_svg(&rows, "The bodies' DEM points").unwrap();
            let p = crate::report::svg::figure_problems(&svg);
            assert!(p.is_empty(), "{p:?}");
        }
    }

    #[test]
    fn bodies_sharing_a_material_are_also_pooled() {
        let row = |body: &str, material: &str| LawTestRow {
            id: format!("{body}_T1km"),
            body: body.into(),
            material: material.into(),
            pi_t: 1.0,
            pi_c: 0.1,
            realizations: 4,
            omega_deg: 35.0,
            omega_sd_deg: Some(3.0),
            s_over_t: 2.0,
            s_over_t_sd: Some(0.3),
            refit_s_over_t: Some(2.8),
            band_lo: Some(2.2),
            band_hi: Some(3.4),
            published_s_over_t: 2.8,
            verdict: "inside".into(),
        };
        let rows = [
            row("europa", "ice_ih"),
            row("earth", "granite"),
            row("ganymede", "ice_ih"),
            row("europa", "ice_ih"),
            row("mars", "mars_basalt"),
        ];
        let g = law_groups(&rows);
        let names: Vec<&str> = g.iter().map(|(n, _)| n.as_str()).collect();
        // every body alone (sorted), then the one material two bodies share
        assert_eq!(names, ["earth", "europa", "ganymede", "mars", "ice_ih"]);
        assert_eq!(g[4].1, ["europa", "ganymede"]);
        assert_eq!(g[1].1, ["europa"]);
        // one body per material: nothing pooled
        assert_eq!(law_groups(&rows[..2]).len(), 2);
        // a catalogued body with no point is named once; one with points is not
        let catalogued = ["mars", "enceladus", "earth", "enceladus"];
        assert_eq!(bodies_without_points(&catalogued, &rows), ["enceladus"]);
        assert_eq!(
            bodies_without_points(&catalogued, &rows[..2]),
            ["enceladus", "mars"]
        );
    }

    #[test]
    fn the_paper_box_sits_near_one() {
        assert!((paper_pi_t(100.0) - 0.7289).abs() < 1e-3);
    }
}
