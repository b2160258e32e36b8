//! The resolution ladder (issue 23): ω and S/T of a configuration against d/T (one over the
//! mean particle diameters across T), a linear trend over its realizations, and the
//! extrapolation to d/T → 0 with a bootstrap interval — or the plain statement that the points
//! do not define it.
//!
//! # Method
//! ```text
//! points      one per run (realization): x = d/T = 1/(diameters across T), y = ω or S/T of its
//!             first generation (runs that pass the stability rule) or of its mature longer set
//! trend       y = y₀ + b·x, least squares over the runs
//! y₀          the value at d/T → 0; its 95 % interval: percentiles of 2000 bootstrap
//!             replicates that resample the runs within each rung (seeded, per-replicate
//!             streams: the same for any number of threads)
//! defined     ≥ 3 rungs, each with ≥ 2 runs, and the line describes the rung means:
//!             χ²/dof = Σ_r (ȳ_r − y(x_r))² / (s²/n_r) / (rungs − 2) ≤ 2, s² the pooled
//!             within-rung variance
//! ```
//! A rung mean off the line by more than its scatter allows (a curved trend, a rung that jumps)
//! makes the extrapolation undefined: a straight line through such points reaches d/T = 0
//! somewhere, but nothing says it means anything.

use rand::Rng as _;
use serde::Serialize;

use super::dem::{DemRun, table2_id};

/// The largest χ²/dof of a trend that defines an extrapolation [1].
pub const MAX_REDUCED_CHI2: f64 = 2.0;
/// Bootstrap replicates of the intercept [-].
pub const REPLICATES: usize = 2000;

/// Which set a trend is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Set {
    /// The first generation (at the measurement offset).
    FirstGeneration,
    /// The longer set at maturity.
    Longer,
}

/// Which quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// ω [deg].
    OmegaDeg,
    /// S/T [1].
    SOverT,
}

/// One trend: a configuration, a set, a quantity (a row of `ladder_trends.csv`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trend {
    /// The configuration (Table 2 id).
    pub config: String,
    /// The set.
    pub set: Set,
    /// The quantity.
    pub quantity: Quantity,
    /// Rungs (resolutions) with at least one run [-].
    pub n_rungs: usize,
    /// Runs used [-].
    pub n_runs: usize,
    /// The diameters across T of the rungs, `;`-separated.
    pub rungs: String,
    /// Slope dy/d(d/T) [unit of y].
    pub slope: f64,
    /// y at d/T → 0 [unit of y].
    pub intercept: f64,
    /// 2.5 % bootstrap quantile of the intercept.
    pub intercept_lo: f64,
    /// 97.5 % bootstrap quantile of the intercept.
    pub intercept_hi: f64,
    /// χ²/dof of the rung means against the line (NaN with fewer than 3 rungs) [1].
    pub reduced_chi2: f64,
    /// Whether these points define the extrapolation (see the module docs).
    pub defined: bool,
    /// Why not, in words (empty when defined).
    pub why_not: String,
}

/// The (x = d/T, y) points of one configuration, set and quantity, one per run.
pub fn points(runs: &[DemRun], config: &str, set: Set, q: Quantity) -> Vec<(f64, f64)> {
    runs.iter()
        .filter(|r| table2_id(&r.id) == config && r.diameters_across_t > 0.0)
        .filter_map(|r| {
            let x = 1.0 / r.diameters_across_t;
            let y = match (set, q) {
                (Set::FirstGeneration, _) if !r.stable => None,
                (Set::FirstGeneration, Quantity::OmegaDeg) => r.omega_deg,
                (Set::FirstGeneration, Quantity::SOverT) => r.s_over_t,
                (Set::Longer, Quantity::OmegaDeg) => r.longer_set().map(|l| l.omega_deg),
                (Set::Longer, Quantity::SOverT) => r.longer_set().map(|l| l.s_over_t),
            }?;
            Some((x, y))
        })
        .collect()
}

/// Least squares y = a + b·x; `None` with fewer than two distinct x.
fn line(p: &[(f64, f64)]) -> Option<(f64, f64)> {
    let n = p.len() as f64;
    let mx = p.iter().map(|q| q.0).sum::<f64>() / n;
    let my = p.iter().map(|q| q.1).sum::<f64>() / n;
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    if !(sxx > 0.0) {
        return None;
    }
    let b = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum::<f64>() / sxx;
    Some((my - b * mx, b))
}

/// Realizations of one rung differ in their measured d/T (each packing has its own mean
/// radius: 10.004 and 10.012 diameters across T for two packings of the 10 rung); runs within
/// this relative distance of a rung's first are of that rung [1]. The ladder's rungs are ≥ 40 %
/// apart.
pub const RUNG_TOLERANCE: f64 = 0.05;

/// The runs grouped by rung, in increasing x; a rung's x is the mean of its runs'.
fn rungs(p: &[(f64, f64)]) -> Vec<(f64, Vec<f64>)> {
    let mut groups: Vec<(f64, Vec<(f64, f64)>)> = Vec::new();
    let mut sorted = p.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (x, y) in sorted {
        match groups.last_mut() {
            Some((x0, g)) if (x - *x0).abs() <= RUNG_TOLERANCE * x0.abs() => g.push((x, y)),
            _ => groups.push((x, vec![(x, y)])),
        }
    }
    groups
        .into_iter()
        .map(|(_, g)| {
            let x = g.iter().map(|q| q.0).sum::<f64>() / g.len() as f64;
            (x, g.into_iter().map(|q| q.1).collect())
        })
        .collect()
}

/// The trend of one configuration, set and quantity, with its bootstrap (`seed`); `None` with
/// fewer than two rungs.
pub fn trend(runs: &[DemRun], config: &str, set: Set, q: Quantity, seed: u64) -> Option<Trend> {
    let p = points(runs, config, set, q);
    let groups = rungs(&p);
    if groups.len() < 2 {
        return None;
    }
    // every run at its rung's d/T (the mean of the rung's), as the bootstrap resamples them
    let at_rungs: Vec<(f64, f64)> = groups
        .iter()
        .flat_map(|(x, ys)| ys.iter().map(move |y| (*x, *y)))
        .collect();
    let (a, b) = line(&at_rungs)?;
    // lack of fit of the rung means, against the pooled within-rung variance
    let (mut ss, mut dof_w) = (0.0, 0usize);
    for (_, ys) in &groups {
        let m = ys.iter().sum::<f64>() / ys.len() as f64;
        ss += ys.iter().map(|y| (y - m).powi(2)).sum::<f64>();
        dof_w += ys.len() - 1;
    }
    let pooled = if dof_w > 0 {
        ss / dof_w as f64
    } else {
        f64::NAN
    };
    let chi2 = if groups.len() >= 3 && pooled > 0.0 {
        groups
            .iter()
            .map(|(x, ys)| {
                let m = ys.iter().sum::<f64>() / ys.len() as f64;
                (m - (a + b * x)).powi(2) / (pooled / ys.len() as f64)
            })
            .sum::<f64>()
            / (groups.len() - 2) as f64
    } else {
        f64::NAN
    };
    // bootstrap: resample the runs within each rung
    let mut reps: Vec<f64> = (0..REPLICATES)
        .filter_map(|k| {
            let mut r = crate::rng::stream(seed, k as u64);
            let mut s: Vec<(f64, f64)> = Vec::with_capacity(p.len());
            for (x, ys) in &groups {
                for _ in 0..ys.len() {
                    s.push((*x, ys[r.random_range(0..ys.len())]));
                }
            }
            line(&s).map(|(a, _)| a)
        })
        .collect();
    reps.sort_by(f64::total_cmp);
    let lo = crate::stats::quantile_sorted(&reps, 0.025);
    let hi = crate::stats::quantile_sorted(&reps, 0.975);
    let thin = groups.iter().filter(|(_, ys)| ys.len() < 2).count();
    let why_not = if groups.len() < 3 {
        format!(
            "{} rungs: a line through two points defines nothing",
            groups.len()
        )
    } else if thin > 0 {
        format!("{thin} rung(s) with a single run: no scatter to judge the line by")
    } else if !(chi2 <= MAX_REDUCED_CHI2) {
        format!(
            "the rung means leave the line by more than their scatter (χ²/dof = {chi2:.2} > {MAX_REDUCED_CHI2})"
        )
    } else {
        String::new()
    };
    Some(Trend {
        config: config.to_string(),
        set,
        quantity: q,
        n_rungs: groups.len(),
        n_runs: p.len(),
        rungs: groups
            .iter()
            .map(|(x, _)| format!("{}", (1.0 / x * 100.0).round() / 100.0))
            .collect::<Vec<_>>()
            .join(";"),
        slope: b,
        intercept: a,
        intercept_lo: lo,
        intercept_hi: hi,
        reduced_chi2: chi2,
        defined: why_not.is_empty(),
        why_not,
    })
}

/// Every trend of the configurations seen at two resolutions or more, in config order.
pub fn trends(runs: &[DemRun], seed: u64) -> Vec<Trend> {
    let mut configs: Vec<&str> = runs.iter().map(|r| table2_id(&r.id)).collect();
    configs.sort();
    configs.dedup();
    let mut out = Vec::new();
    for c in configs {
        for set in [Set::FirstGeneration, Set::Longer] {
            for q in [Quantity::OmegaDeg, Quantity::SOverT] {
                out.extend(trend(runs, c, set, q, seed));
            }
        }
    }
    out
}

/// `ladder.svg`: four panels — the first generation's ω (a) and S/T (b), the longer set's ω (c)
/// and S/T (d) — against d/T, one colour per configuration: every run (small dots), the rung
/// means with ±1 sd, the trend over the runs and, where the points define it, the
/// extrapolation to d/T = 0 with its 95 % bootstrap interval (a bar at d/T = 0); an undefined
/// trend is drawn dashed without a bar.
pub fn ladder_svg(
    runs: &[DemRun],
    trends: &[Trend],
    title: &str,
) -> Result<String, super::PlotError> {
    let mut buf = String::new();
    draw(&mut buf, runs, trends, title).map_err(|e| super::PlotError::new("ladder.svg", e))?;
    Ok(buf)
}

/// The rungs that were run but give no point of a set (a result: no set forms there), one line
/// per configuration and set.
fn empty_rungs(runs: &[DemRun], configs: &[&str]) -> Vec<String> {
    let mut out = Vec::new();
    for c in configs {
        let all: Vec<(f64, f64)> = runs
            .iter()
            .filter(|r| table2_id(&r.id) == *c && r.diameters_across_t > 0.0)
            .map(|r| (1.0 / r.diameters_across_t, 0.0))
            .collect();
        for (set, what) in [
            (Set::FirstGeneration, "no stable first generation"),
            (Set::Longer, "no mature longer set of 3 fractures or more"),
        ] {
            let have: Vec<f64> = rungs(&points(runs, c, set, Quantity::SOverT))
                .into_iter()
                .map(|g| g.0)
                .collect();
            for (x, g) in rungs(&all) {
                if !have.iter().any(|h| (h - x).abs() <= RUNG_TOLERANCE * x) {
                    let n = g.len();
                    out.push(format!(
                        "{c} at {:.0} diameters across T: {what} in {}",
                        1.0 / x,
                        if n == 1 {
                            "its one run".to_string()
                        } else {
                            format!("any of its {n} runs")
                        }
                    ));
                }
            }
        }
    }
    out
}

fn draw<'a>(
    buf: &'a mut String,
    runs: &[DemRun],
    trends: &[Trend],
    title: &str,
) -> Result<(), Box<dyn std::error::Error + 'a>> {
    use plotters::prelude::*;
    let n_empty = empty_rungs(runs, &{
        let mut c: Vec<&str> = trends.iter().map(|t| t.config.as_str()).collect();
        c.dedup();
        c
    })
    .len() as u32;
    let root = SVGBackend::with_string(buf, (1000, 820 + 18 * n_empty)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, body) = root.split_vertically(36);
    top.draw(&Text::new(
        title.to_string(),
        (12, 9),
        ("sans-serif", 16).into_font(),
    ))?;
    let (plots, legend) = body.split_vertically(700);
    let panels = plots.split_evenly((2, 2));
    let mut configs: Vec<&str> = trends.iter().map(|t| t.config.as_str()).collect();
    configs.dedup();
    let palette = [
        RGBColor(0, 0, 0),
        RGBColor(0, 110, 200),
        RGBColor(200, 90, 0),
        RGBColor(0, 140, 70),
    ];
    let x_hi = runs
        .iter()
        .filter(|r| r.diameters_across_t > 0.0)
        .map(|r| 1.0 / r.diameters_across_t)
        .fold(0.1f64, f64::max)
        * 1.08;
    let specs = [
        (
            Set::FirstGeneration,
            Quantity::OmegaDeg,
            "(a) first generation: ω [°]",
        ),
        (
            Set::FirstGeneration,
            Quantity::SOverT,
            "(b) first generation: S/T",
        ),
        (Set::Longer, Quantity::OmegaDeg, "(c) longer set: ω [°]"),
        (Set::Longer, Quantity::SOverT, "(d) longer set: S/T"),
    ];
    for (panel, (set, q, caption)) in panels.iter().zip(specs) {
        let all: Vec<(f64, f64)> = configs
            .iter()
            .flat_map(|c| points(runs, c, set, q))
            .collect();
        let tr: Vec<&Trend> = trends
            .iter()
            .filter(|t| t.set == set && t.quantity == q)
            .collect();
        let y_hi = all
            .iter()
            .map(|p| p.1)
            .chain(tr.iter().filter(|t| t.defined).map(|t| t.intercept_hi))
            .fold(0.0f64, f64::max);
        let y_hi = match q {
            Quantity::OmegaDeg => ((y_hi + 5.0) / 10.0).ceil().max(1.0) * 10.0,
            Quantity::SOverT => (y_hi + 0.5).ceil().max(1.0),
        };
        let mut chart = ChartBuilder::on(panel)
            .caption(caption, ("sans-serif", 14))
            .margin(14)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0f64..x_hi, 0f64..y_hi)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .bold_line_style(RGBColor(230, 230, 230))
            .light_line_style(TRANSPARENT)
            .x_desc("d/T (one over the mean diameters across T)")
            .axis_desc_style(("sans-serif", 13))
            .label_style(("sans-serif", 12))
            .x_label_formatter(&|v| super::svg::fmt_tick(*v))
            .y_label_formatter(&|v| super::svg::fmt_tick(*v))
            .draw()?;
        for (ci, c) in configs.iter().enumerate() {
            let col = palette[ci % palette.len()];
            let p = points(runs, c, set, q);
            chart.draw_series(
                p.iter()
                    .map(|&(x, y)| Circle::new((x, y), 2, col.mix(0.45).filled())),
            )?;
            for (x, ys) in rungs(&p) {
                let m = ys.iter().sum::<f64>() / ys.len() as f64;
                let sd = (ys.len() > 1).then(|| {
                    (ys.iter().map(|y| (y - m).powi(2)).sum::<f64>() / (ys.len() - 1) as f64).sqrt()
                });
                super::svg::error_bars(&mut chart, (x, m), None, sd, 0.0, col.stroke_width(1))?;
                chart.draw_series(std::iter::once(Circle::new((x, m), 5, col.filled())))?;
            }
            if let Some(t) = tr.iter().find(|t| t.config == *c) {
                let line = vec![(0.0, t.intercept), (x_hi, t.intercept + t.slope * x_hi)];
                if t.defined {
                    chart.draw_series(LineSeries::new(line, col.stroke_width(2)))?;
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![(0.0, t.intercept_lo), (0.0, t.intercept_hi)],
                        col.stroke_width(4),
                    )))?;
                } else {
                    let n = 24;
                    let seg: Vec<(f64, f64)> = (0..=n)
                        .map(|i| i as f64 * x_hi / n as f64)
                        .map(|x| (x, t.intercept + t.slope * x))
                        .collect();
                    for (k, w) in seg.windows(2).enumerate() {
                        if k % 2 == 0 {
                            chart.draw_series(std::iter::once(PathElement::new(
                                w.to_vec(),
                                col.mix(0.6).stroke_width(1),
                            )))?;
                        }
                    }
                }
            }
        }
    }
    draw_legend(&legend, runs, &configs, &palette)?;
    root.present()?;
    Ok(())
}

/// The legend under the panels: one entry per configuration, what the marks mean, and the rungs
/// that give no set.
fn draw_legend<'a, DB: plotters::prelude::DrawingBackend + 'a>(
    legend: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    runs: &[DemRun],
    configs: &[&str],
    palette: &[plotters::style::RGBColor],
) -> Result<(), Box<dyn std::error::Error + 'a>> {
    use plotters::prelude::*;
    let f = ("sans-serif", 13).into_font();
    let mut x = 14;
    for (ci, c) in configs.iter().enumerate() {
        let col = palette[ci % palette.len()];
        legend.draw(&Circle::new((x + 6, 14), 5, col.filled()))?;
        legend.draw(&Text::new(c.to_string(), (x + 16, 7), f.clone()))?;
        x += 150;
    }
    let mut lines: Vec<String> = [
        "small dots: the runs (realizations); large dots: their mean at each resolution, bars ±1 sd",
        "solid line: the trend over the runs, bar at d/T = 0 its extrapolation's 95 % bootstrap interval",
        "dashed: a trend these points do not define (fewer than 3 rungs of 2 runs, or χ²/dof > 2; ladder_trends.csv)",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    lines.extend(empty_rungs(runs, configs));
    for (k, line) in lines.iter().enumerate() {
        legend.draw(&Text::new(
            line.clone(),
            (14, 32 + 18 * k as i32),
            f.clone(),
        ))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::Mode;
    use crate::report::dem::LongerSet;

    fn run(id: &str, d: f64, st: f64, seed: u64) -> DemRun {
        DemRun {
            id: id.into(),
            seed: Some(seed),
            realizations: 1,
            stable_realizations: 1,
            mode: Mode::Pss,
            theta_deg: 0.0,
            thickness_k: Some(1.0),
            thickness_m: 100.0,
            diameters_across_t: d,
            box_length_over_t: None,
            body: None,
            particles: 1000,
            offset_over_t: 0.005,
            omega_deg: Some(35.0),
            omega_sd_deg: None,
            s_over_t: Some(st),
            s_over_t_sd: None,
            n_fractures: 5,
            stable: true,
            wall_s: 0.0,
            longer: Some(LongerSet {
                omega_deg: 35.0,
                omega_sd_deg: None,
                s_over_t: st,
                s_over_t_sd: None,
                n_fractures: 4,
                offset_over_t: 0.01,
                realizations: 1,
                intact_fraction: None,
            }),
        }
    }

    /// S/T = 1 + 10·(d/T) with a small alternating scatter, four realizations a rung whose d/T
    /// differ by up to 1 % (grouped into one rung each): the intercept comes back as 1 within
    /// its interval, the trend is defined; a rung pushed off the line makes it undefined.
    #[test]
    fn a_linear_ladder_extrapolates_and_a_kinked_one_does_not() {
        let mut runs = Vec::new();
        for (k, d) in [5.0, 7.0, 10.0, 14.0, 20.0].iter().enumerate() {
            for s in 0..4u64 {
                let e = if s % 2 == 0 { 0.02 } else { -0.02 } * (1.0 + k as f64 * 0.1);
                let id = if *d == 10.0 {
                    "PSS_Tref".to_string()
                } else {
                    format!("PSS_Tref_d{d}")
                };
                // each packing has its own mean radius: its d/T is a little off the rung's
                let d_real = d * (1.0 + 0.003 * s as f64);
                runs.push(run(&id, d_real, 1.0 + 10.0 / d + e, s));
            }
        }
        let t = trend(&runs, "PSS_Tref", Set::Longer, Quantity::SOverT, 1).unwrap();
        assert_eq!((t.n_rungs, t.n_runs), (5, 20));
        assert!(t.defined, "{t:?}");
        assert!((t.slope - 10.0).abs() < 0.2, "{t:?}");
        assert!(t.intercept_lo < 1.0 && 1.0 < t.intercept_hi, "{t:?}");
        for r in runs
            .iter_mut()
            .filter(|r| (r.diameters_across_t - 14.0).abs() < 0.5)
        {
            r.longer.as_mut().unwrap().s_over_t += 0.5;
        }
        let t = trend(&runs, "PSS_Tref", Set::Longer, Quantity::SOverT, 1).unwrap();
        assert!(!t.defined && t.why_not.contains("χ²/dof"), "{t:?}");
        // two rungs define nothing
        let two: Vec<DemRun> = runs
            .into_iter()
            .filter(|r| r.diameters_across_t < 7.5)
            .collect();
        let t = trend(&two, "PSS_Tref", Set::Longer, Quantity::SOverT, 1).unwrap();
        assert!(!t.defined && t.why_not.contains("2 rungs"), "{t:?}");
    }

    /// A run whose longer set is a pair (2 fractures) gives no longer-set point, as in the
    /// realization means (`report::dem::MIN_SET_FRACTURES`).
    #[test]
    fn a_pair_gives_no_longer_point() {
        let mut runs: Vec<DemRun> = (0..4u64).map(|s| run("PSS_Tref_d5", 5.0, 2.0, s)).collect();
        runs[1].longer.as_mut().unwrap().n_fractures = 2;
        let p = points(&runs, "PSS_Tref", Set::Longer, Quantity::SOverT);
        assert_eq!(p.len(), 3);
        // the first generation does not depend on it
        assert_eq!(
            points(&runs, "PSS_Tref", Set::FirstGeneration, Quantity::SOverT).len(),
            4
        );
    }

    /// The figure passes the referee checks with two configurations on five rungs (one rung
    /// without a set, named under the legend) and with one configuration on two rungs.
    #[test]
    fn the_figure_passes_the_checks_at_several_sizes() {
        let mut runs: Vec<DemRun> = Vec::new();
        for d in [5.0, 7.0, 10.0, 14.0, 20.0] {
            for s in 0..3u64 {
                for id in ["PSS_Tref", "TT_20"] {
                    let mut r = run(id, d * (1.0 + 0.002 * s as f64), 1.0 + 10.0 / d, s);
                    if d == 5.0 && id == "PSS_Tref" {
                        r.stable = false;
                        r.longer = None;
                    }
                    runs.push(r);
                }
            }
        }
        let two: Vec<DemRun> = runs
            .iter()
            .filter(|r| r.id == "TT_20" && r.diameters_across_t > 9.0)
            .filter(|r| r.diameters_across_t < 15.0)
            .cloned()
            .collect();
        for rs in [runs, two] {
            let t = trends(&rs, 1);
            let svg = ladder_svg(&rs, &t, "The resolution ladder").unwrap();
            let p = crate::report::svg::figure_problems(&svg);
            assert!(p.is_empty(), "{p:?}");
        }
    }

    #[test]
    fn the_bootstrap_is_reproducible_by_seed() {
        let runs: Vec<DemRun> = [5.0, 10.0, 20.0]
            .iter()
            .flat_map(|d| (0..3).map(move |s| run("TT_20", *d, 2.0 + 0.1 * s as f64, s)))
            .collect();
        let a = trend(&runs, "TT_20", Set::FirstGeneration, Quantity::SOverT, 7).unwrap();
        let b = trend(&runs, "TT_20", Set::FirstGeneration, Quantity::SOverT, 7).unwrap();
        assert_eq!(a, b);
    }
}
