//! The self-consistent thickness of a catalogued system from its body's own DEM points
//! (issue 24, item 5): the T at which the DEM box that stands for the body at T (at T's own
//! Π_t = ρgT/σ_t) gives the spacing observed.
//!
//! # Definition
//! ```text
//! curve      the body's DEM points (T_i, (S/T)_i ± sd_i, ω_i), T_i the body thickness each box
//!            stands for [m]; (S/T)(T) and ω(T) linear in T between them, nothing outside
//! S_DEM(T)   = T · (S/T)(T)        the spacing the DEM predicts on the body at thickness T [m]
//! interval   { T in [T_1, T_n] : S_lo ≤ S_DEM(T) ≤ S_hi }   (the observed spacing range)
//! envelope   the same with (S/T)(T) ± sd(T): the interval widened by the realization scatter
//! ω check    the DEM's ω ± its realization sd over the interval (the envelope when the
//!            interval is empty) against the observed ω range: the points are pure strike-slip
//!            boxes, so a system whose ω they do not reproduce is not described by them,
//!            whatever its S
//! ```
//! Evaluated on a grid of 2001 thicknesses over [T_1, T_n]; an end of the interval on T_1 or
//! T_n is flagged (the interval may reach beyond the points). No law is involved: where the
//! points allow it this is the body's own answer, to be set beside the law's inversion.

use serde::Serialize;

use super::catalogue::System;

/// Thicknesses of the grid over the curve's range [-].
const GRID: usize = 2001;

/// One DEM point of a body's curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CurvePoint {
    /// The body thickness the box stands for [m].
    pub thickness_m: f64,
    /// S/T of the longer set, the mean over realizations [1].
    pub s_over_t: f64,
    /// Its sd between realizations (0 when not given) [1].
    pub s_over_t_sd: f64,
    /// ω of the longer set [deg].
    pub omega_deg: f64,
    /// Its sd between realizations (0 when not given) [deg].
    pub omega_sd_deg: f64,
    /// Realizations the point is the mean of [-].
    pub realizations: usize,
}

/// The self-consistent thickness of one system (`self_consistent.csv`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SelfConsistent {
    /// The system.
    pub id: String,
    /// Its body.
    pub body: String,
    /// Observed spacing range [m].
    pub spacing_lo_m: f64,
    /// Observed spacing range [m].
    pub spacing_hi_m: f64,
    /// Observed ω range [deg].
    pub omega_lo_deg: f64,
    /// Observed ω range [deg].
    pub omega_hi_deg: f64,
    /// The DEM points used [-].
    pub dem_points: usize,
    /// The fewest realizations among them [-].
    pub min_realizations: usize,
    /// The thinnest body thickness of the points [m].
    pub dem_t_lo_m: f64,
    /// The thickest [m].
    pub dem_t_hi_m: f64,
    /// The interval's lower end (empty: no T gives the observed S) [m].
    pub t_lo_m: Option<f64>,
    /// Its upper end [m].
    pub t_hi_m: Option<f64>,
    /// The envelope's lower end (±1 sd of S/T) [m].
    pub t_lo_1sd_m: Option<f64>,
    /// Its upper end [m].
    pub t_hi_1sd_m: Option<f64>,
    /// The envelope's lower end lies on the thinnest point (it may reach below).
    pub lo_at_edge: bool,
    /// The envelope's upper end lies on the thickest point (it may reach above).
    pub hi_at_edge: bool,
    /// The DEM's ω over the interval (the envelope when it is empty) [deg].
    pub dem_omega_lo_deg: Option<f64>,
    /// The DEM's ω, upper end [deg].
    pub dem_omega_hi_deg: Option<f64>,
    /// The DEM's ω − sd, lowest over the same thicknesses [deg].
    pub dem_omega_lo_1sd_deg: Option<f64>,
    /// The DEM's ω + sd, highest [deg].
    pub dem_omega_hi_1sd_deg: Option<f64>,
    /// The DEM's ω ± sd range meets the observed one.
    pub omega_agrees: bool,
    /// In words: `S and ω reproduced`, `S reproduced, ω not`, `S only within 1 sd…`, `no T`.
    pub verdict: String,
}

/// Linear interpolation of `get` over the curve (sorted by thickness) at `t`; `None` outside.
fn at(curve: &[CurvePoint], t: f64, get: impl Fn(&CurvePoint) -> f64) -> Option<f64> {
    curve.windows(2).find_map(|w| {
        let (a, b) = (&w[0], &w[1]);
        (a.thickness_m <= t && t <= b.thickness_m).then(|| {
            let f = if b.thickness_m > a.thickness_m {
                (t - a.thickness_m) / (b.thickness_m - a.thickness_m)
            } else {
                0.0
            };
            get(a) + f * (get(b) - get(a))
        })
    })
}

/// The self-consistent thickness of `system` from `curve` (its body's DEM points, any order);
/// `None` without points. With points at one thickness only, the row says so and gives no T
/// (a curve in T needs two).
pub fn self_consistent(curve: &[CurvePoint], system: &System) -> Option<SelfConsistent> {
    let mut c: Vec<CurvePoint> = curve.to_vec();
    c.sort_by(|a, b| a.thickness_m.total_cmp(&b.thickness_m));
    let (t0, t1) = (c.first()?.thickness_m, c.last()?.thickness_m);
    let (s_lo, s_hi) = system.spacing.ends();
    let (w_lo, w_hi) = system.omega.ends();
    let (w_lo, w_hi) = (w_lo.to_degrees(), w_hi.to_degrees());
    let row = |verdict: String| SelfConsistent {
        id: system.id.clone(),
        body: system.body.as_str().to_string(),
        spacing_lo_m: s_lo,
        spacing_hi_m: s_hi,
        omega_lo_deg: w_lo,
        omega_hi_deg: w_hi,
        dem_points: c.len(),
        min_realizations: c.iter().map(|p| p.realizations).min().unwrap_or(0),
        dem_t_lo_m: t0,
        dem_t_hi_m: t1,
        t_lo_m: None,
        t_hi_m: None,
        t_lo_1sd_m: None,
        t_hi_1sd_m: None,
        lo_at_edge: false,
        hi_at_edge: false,
        dem_omega_lo_deg: None,
        dem_omega_hi_deg: None,
        dem_omega_lo_1sd_deg: None,
        dem_omega_hi_1sd_deg: None,
        omega_agrees: false,
        verdict,
    };
    if t1 <= t0 {
        return Some(row(format!(
            "DEM points at one thickness only ({:.0} m): no curve in T to solve on",
            t0
        )));
    }
    let grid: Vec<f64> = (0..GRID)
        .map(|k| t0 + (t1 - t0) * k as f64 / (GRID - 1) as f64)
        .collect();
    let hits = |k: f64| -> Vec<f64> {
        grid.iter()
            .copied()
            .filter(|&t| {
                let st =
                    at(&c, t, |p| p.s_over_t).unwrap() + k * at(&c, t, |p| p.s_over_t_sd).unwrap();
                (s_lo..=s_hi).contains(&(t * st))
            })
            .collect()
    };
    let mid = hits(0.0);
    let env: Vec<f64> = [hits(-1.0), mid.clone(), hits(1.0)].concat();
    let range = |v: &[f64]| -> (Option<f64>, Option<f64>) {
        (
            v.iter().copied().reduce(f64::min),
            v.iter().copied().reduce(f64::max),
        )
    };
    let (t_lo, t_hi) = range(&mid);
    let (e_lo, e_hi) = range(&env);
    let ts = if mid.is_empty() { &env } else { &mid };
    let omega = |k: f64| -> Vec<f64> {
        ts.iter()
            .map(|&t| {
                at(&c, t, |p| p.omega_deg).unwrap() + k * at(&c, t, |p| p.omega_sd_deg).unwrap()
            })
            .collect()
    };
    let (dw_lo, dw_hi) = range(&omega(0.0));
    let (sd_lo, sd_hi) = (range(&omega(-1.0)).0, range(&omega(1.0)).1);
    let omega_agrees = matches!((sd_lo, sd_hi), (Some(a), Some(b)) if a <= w_hi && b >= w_lo);
    let verdict = match (t_lo.is_some(), e_lo.is_some(), omega_agrees) {
        (true, _, true) => "S and ω reproduced",
        (true, _, false) => "S reproduced, ω not",
        (false, true, true) => "S only within 1 sd of the points, ω reproduced",
        (false, true, false) => "S only within 1 sd of the points, ω not",
        (false, false, _) => "no T in the points' range gives the observed S",
    };
    Some(SelfConsistent {
        t_lo_m: t_lo,
        t_hi_m: t_hi,
        t_lo_1sd_m: e_lo,
        t_hi_1sd_m: e_hi,
        lo_at_edge: e_lo == Some(t0),
        hi_at_edge: e_hi == Some(t1),
        dem_omega_lo_deg: dw_lo,
        dem_omega_hi_deg: dw_hi,
        dem_omega_lo_1sd_deg: sd_lo,
        dem_omega_hi_1sd_deg: sd_hi,
        omega_agrees,
        ..row(verdict.to_string())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inversion::Catalogue;

    fn point(t: f64, st: f64, sd: f64, w: f64) -> CurvePoint {
        CurvePoint {
            thickness_m: t,
            s_over_t: st,
            s_over_t_sd: sd,
            omega_deg: w,
            omega_sd_deg: 0.0,
            realizations: 4,
        }
    }

    /// Europa's row of the paper's catalogue (S 2.76–4.6 km, ω 21–25°).
    fn europa() -> System {
        Catalogue::paper()
            .systems
            .into_iter()
            .find(|s| s.id == "europa")
            .unwrap()
    }

    #[test]
    fn a_constant_ratio_gives_s_over_that_ratio() {
        // S/T = 2 at every T in 1–4 km: T = S/2 = 1.38–2.30 km, inside the points' range.
        let c = [point(1000.0, 2.0, 0.0, 23.0), point(4000.0, 2.0, 0.0, 23.0)];
        let r = self_consistent(&c, &europa()).unwrap();
        let step = 3000.0 / (GRID - 1) as f64;
        assert!((r.t_lo_m.unwrap() - 1380.0).abs() <= step, "{r:?}");
        assert!((r.t_hi_m.unwrap() - 2300.0).abs() <= step, "{r:?}");
        assert!(!r.lo_at_edge && !r.hi_at_edge && r.omega_agrees);
        assert_eq!(r.verdict, "S and ω reproduced");
        // with a sd of 0.5 the envelope is S/2.5 … S/1.5
        let c = [point(1000.0, 2.0, 0.5, 23.0), point(4000.0, 2.0, 0.5, 23.0)];
        let r = self_consistent(&c, &europa()).unwrap();
        assert!((r.t_lo_1sd_m.unwrap() - 2760.0 / 2.5).abs() <= step);
        assert!((r.t_hi_1sd_m.unwrap() - 4600.0 / 1.5).abs() <= step);
    }

    #[test]
    fn no_thickness_and_a_wrong_omega_are_said_so() {
        // S/T = 10: S_DEM ≥ 10 km over 1–2 km, never 2.76–4.6 km.
        let c = [
            point(1000.0, 10.0, 0.0, 35.0),
            point(2000.0, 10.0, 0.0, 35.0),
        ];
        let r = self_consistent(&c, &europa()).unwrap();
        assert_eq!((r.t_lo_m, r.t_lo_1sd_m), (None, None));
        assert_eq!(r.verdict, "no T in the points' range gives the observed S");
        // S reproduced but the DEM's ω (35°) is not the observed 21–25°
        let c = [point(1000.0, 2.0, 0.0, 35.0), point(4000.0, 2.0, 0.0, 36.0)];
        let r = self_consistent(&c, &europa()).unwrap();
        assert!(!r.omega_agrees);
        assert_eq!(r.verdict, "S reproduced, ω not");
        // … unless its realization sd reaches the observed range (35 − 11 = 24° ≤ 25°)
        let wide: Vec<CurvePoint> = c
            .iter()
            .map(|p| CurvePoint {
                omega_sd_deg: 11.0,
                ..*p
            })
            .collect();
        let r = self_consistent(&wide, &europa()).unwrap();
        assert!(r.omega_agrees, "{r:?}");
        assert_eq!(r.verdict, "S and ω reproduced");
        let one = self_consistent(&c[..1], &europa()).unwrap();
        assert!(
            one.verdict.contains("one thickness only"),
            "{}",
            one.verdict
        );
        assert_eq!(
            (one.t_lo_m, one.t_lo_1sd_m, one.omega_agrees),
            (None, None, false)
        );
        assert!(self_consistent(&[], &europa()).is_none());
    }

    #[test]
    fn an_interval_on_the_points_edge_is_flagged() {
        // S/T = 2 over 1.5–2 km: S_DEM 3–4 km, all inside 2.76–4.6 km: both ends on the edge.
        let c = [point(1500.0, 2.0, 0.0, 23.0), point(2000.0, 2.0, 0.0, 23.0)];
        let r = self_consistent(&c, &europa()).unwrap();
        assert!(r.lo_at_edge && r.hi_at_edge, "{r:?}");
    }
}
