//! Shear-box runs against the paper: `table2_dem_vs_paper.csv` and the points of Figure 7.

use serde::{Deserialize, Serialize};

use super::fig7::Fig7Point;
use crate::dataset::{EchelonSet, Mode};

/// What one shear-box run measured, as the tables need it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DemRun {
    /// Run id (the config's stem, e.g. `TT_20`, the paper's Table 2 id).
    pub id: String,
    /// Packing seed of a single run; none for a mean over realizations.
    pub seed: Option<u64>,
    /// Runs (realizations: packings) this row stands for [-].
    pub realizations: usize,
    /// Of them, those whose measurement passed its stability check [-].
    pub stable_realizations: usize,
    /// Loading mode.
    pub mode: Mode,
    /// Tilt θ_D or θ_C [deg].
    pub theta_deg: f64,
    /// Thickness factor k = T/T_ref, when the box was generated in the paper's proportions [-].
    pub thickness_k: Option<f64>,
    /// Layer thickness T [m].
    pub thickness_m: f64,
    /// Mean particle diameters across T [-].
    pub diameters_across_t: f64,
    /// Box length along the fault over T [-] (absent in records written before it was kept).
    #[serde(default)]
    pub box_length_over_t: Option<f64>,
    /// The body the run stands for, when it stands for one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<BodyPoint>,
    /// Particles [-].
    pub particles: usize,
    /// Offset at which ω and S were measured, over T [-].
    pub offset_over_t: f64,
    /// ω mean [deg] (its magnitude: the paper's ω is unsigned).
    pub omega_deg: Option<f64>,
    /// ω sd [deg].
    pub omega_sd_deg: Option<f64>,
    /// S/T mean [-].
    pub s_over_t: Option<f64>,
    /// S/T sd [-].
    pub s_over_t_sd: Option<f64>,
    /// Fractures kept [-].
    pub n_fractures: usize,
    /// Whether the measurement passed its stability check (for a mean over realizations: at
    /// least half of them, and one, did).
    pub stable: bool,
    /// Wall time of the stepping [s] (summed over realizations).
    pub wall_s: f64,
    /// The longer fractures (those that keep growing while the short ones between them arrest)
    /// at maturity, when the run's tracking found a mature longer set (for a mean over
    /// realizations: over those that did).
    pub longer: Option<LongerSet>,
}

/// The body a run stands for, in a table row: its name and material, its Π.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodyPoint {
    /// The body.
    pub name: String,
    /// The body material's id.
    pub material: String,
    /// The thickness it stands for [m].
    pub thickness_m: f64,
    /// Π_t = ρgT/σ_t [1].
    pub pi_t: f64,
    /// Π_c = ρgT/UCS of the body's material [1].
    pub pi_c: f64,
    /// Π_c of the box [1].
    pub model_pi_c: f64,
}

/// ω and S/T of the longer set of fractures at maturity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LongerSet {
    /// ω [deg] (magnitude).
    pub omega_deg: f64,
    /// sd of ω [deg] (over the fractures of one run, or between realizations).
    pub omega_sd_deg: Option<f64>,
    /// S/T [-].
    pub s_over_t: f64,
    /// sd of S/T [-].
    pub s_over_t_sd: Option<f64>,
    /// Longer fractures [-] (a mean over realizations: rounded mean).
    pub n_fractures: usize,
    /// Offset at which the set was measured, over T [-].
    pub offset_over_t: f64,
    /// Realizations with a mature longer set [-].
    pub realizations: usize,
    /// Fraction of the measured band's T/10 cells with no crack where the set was taken [-]
    /// (saturation test, `dem::measure::track`); for a mean, the smallest over its
    /// realizations. `None` (absent in older run records): measured before the saturation
    /// test, of one realization at least; only a new simulation of the run can check it.
    #[serde(default)]
    pub intact_fraction: Option<f64>,
}

/// Fewest longer fractures a realization's set must hold to count as a set [-]: two fractures
/// give one spacing, which is a pair, not an en-echelon set, and no scatter of S/T to judge it
/// by. A realization with fewer is counted as one without a mature longer set in a mean over
/// realizations, and a one-realization dataset point needs as many.
pub const MIN_SET_FRACTURES: usize = 3;

impl DemRun {
    /// The run's longer set when it is a set: [`MIN_SET_FRACTURES`] fractures or more.
    pub fn longer_set(&self) -> Option<LongerSet> {
        self.longer.filter(|l| l.n_fractures >= MIN_SET_FRACTURES)
    }
}

fn longer_mean(sets: &[LongerSet]) -> Option<LongerSet> {
    let n = sets.len();
    match n {
        0 => None,
        1 => Some(sets[0]),
        _ => {
            let ms = |f: &dyn Fn(&LongerSet) -> f64| {
                let m = sets.iter().map(f).sum::<f64>() / n as f64;
                let v = sets.iter().map(|x| (f(x) - m).powi(2)).sum::<f64>() / (n - 1) as f64;
                (m, v.sqrt())
            };
            let (w, wsd) = ms(&|x| x.omega_deg);
            let (st, stsd) = ms(&|x| x.s_over_t);
            Some(LongerSet {
                omega_deg: w,
                omega_sd_deg: Some(wsd),
                s_over_t: st,
                s_over_t_sd: Some(stsd),
                n_fractures: (sets.iter().map(|x| x.n_fractures as f64).sum::<f64>() / n as f64)
                    .round() as usize,
                offset_over_t: ms(&|x| x.offset_over_t).0,
                realizations: sets.iter().map(|x| x.realizations).sum(),
                intact_fraction: sets
                    .iter()
                    .map(|x| x.intact_fraction)
                    .collect::<Option<Vec<f64>>>()
                    .map(|v| v.into_iter().fold(f64::INFINITY, f64::min)),
            })
        }
    }
}

/// One row per config id: the mean over its realizations (runs of the same id on other
/// packings), in first-seen order. ω and S/T are averaged over the stable realizations that
/// measured both (over all that measured both when none is stable); their sd is the sd between
/// those realizations (n − 1) when there are at least two, else the one run's own sd over its
/// fractures. The longer set is the mean over the realizations whose set holds at least
/// [`MIN_SET_FRACTURES`] fractures. A config with one run is returned unchanged.
pub fn aggregate_realizations(runs: &[DemRun]) -> Vec<DemRun> {
    let mut ids: Vec<&str> = Vec::new();
    for r in runs {
        if !ids.contains(&r.id.as_str()) {
            ids.push(&r.id);
        }
    }
    ids.iter()
        .map(|id| {
            let group: Vec<&DemRun> = runs.iter().filter(|r| r.id == *id).collect();
            if group.len() == 1 {
                return group[0].clone();
            }
            let measured = |r: &&&DemRun| r.omega_deg.is_some() && r.s_over_t.is_some();
            let stable: Vec<&DemRun> = group
                .iter()
                .filter(|r| r.stable)
                .filter(measured)
                .copied()
                .collect();
            let used: Vec<&DemRun> = if stable.is_empty() {
                group.iter().filter(measured).copied().collect()
            } else {
                stable
            };
            let n_stable = group.iter().filter(|r| r.stable).count();
            let stats = |f: &dyn Fn(&DemRun) -> Option<f64>,
                         sd: &dyn Fn(&DemRun) -> Option<f64>| {
                let v: Vec<f64> = used.iter().filter_map(|r| f(r)).collect();
                match v.len() {
                    0 => (None, None),
                    1 => (Some(v[0]), sd(used[0])),
                    n => {
                        let m = v.iter().sum::<f64>() / n as f64;
                        let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1) as f64;
                        (Some(m), Some(var.sqrt()))
                    }
                }
            };
            let (omega_deg, omega_sd_deg) = stats(&|r| r.omega_deg, &|r| r.omega_sd_deg);
            let (s_over_t, s_over_t_sd) = stats(&|r| r.s_over_t, &|r| r.s_over_t_sd);
            let first = group[0];
            let n = group.len();
            DemRun {
                id: first.id.clone(),
                seed: None,
                realizations: n,
                stable_realizations: n_stable,
                mode: first.mode,
                theta_deg: first.theta_deg,
                thickness_k: first.thickness_k,
                thickness_m: first.thickness_m,
                diameters_across_t: group.iter().map(|r| r.diameters_across_t).sum::<f64>()
                    / n as f64,
                box_length_over_t: first.box_length_over_t,
                body: first.body.clone(),
                particles: (group.iter().map(|r| r.particles as f64).sum::<f64>() / n as f64)
                    .round() as usize,
                offset_over_t: first.offset_over_t,
                omega_deg,
                omega_sd_deg,
                s_over_t,
                s_over_t_sd,
                n_fractures: (used.iter().map(|r| r.n_fractures as f64).sum::<f64>()
                    / used.len().max(1) as f64)
                    .round() as usize,
                stable: n_stable >= 1 && 2 * n_stable >= n,
                wall_s: group.iter().map(|r| r.wall_s).sum(),
                longer: longer_mean(
                    &group
                        .iter()
                        .filter_map(|r| r.longer_set())
                        .collect::<Vec<_>>(),
                ),
            }
        })
        .collect()
}

/// One row of `table2_dem_vs_paper.csv`: our run beside the paper's of the same id.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComparisonRow {
    /// Run id.
    pub id: String,
    /// Loading mode.
    pub mode: Mode,
    /// Tilt [deg].
    pub theta_deg: f64,
    /// T/T_ref [-].
    pub thickness_k: Option<f64>,
    /// Resolution, diameters across T [-].
    pub diameters_across_t: f64,
    /// Particles [-].
    pub particles: usize,
    /// Offset of the measurement over T [-].
    pub offset_over_t: f64,
    /// Our ω [deg].
    pub omega_deg: Option<f64>,
    /// Our ω sd [deg].
    pub omega_sd_deg: Option<f64>,
    /// Our S/T [-].
    pub s_over_t: Option<f64>,
    /// Our S/T sd [-].
    pub s_over_t_sd: Option<f64>,
    /// Fractures we kept [-].
    pub n_fractures: usize,
    /// Our measurement passed its stability check (a mean: at least half of its realizations).
    pub stable: bool,
    /// Packing seed (empty for a mean over realizations).
    pub seed: Option<u64>,
    /// Realizations the row stands for [-].
    pub realizations: usize,
    /// Of them, stable [-].
    pub stable_realizations: usize,
    /// The longer set's ω at maturity [deg].
    pub longer_omega_deg: Option<f64>,
    /// Its sd [deg].
    pub longer_omega_sd_deg: Option<f64>,
    /// The longer set's S/T at maturity [-].
    pub longer_s_over_t: Option<f64>,
    /// Its sd [-].
    pub longer_s_over_t_sd: Option<f64>,
    /// Longer fractures [-].
    pub longer_n_fractures: Option<usize>,
    /// Offset of the longer set's measurement over T [-].
    pub longer_offset_over_t: Option<f64>,
    /// Realizations with a mature longer set [-].
    pub longer_realizations: usize,
    /// The smallest fraction of the band's T/10 cells with no crack where those sets were
    /// taken (the saturation test refuses a set below `measure.saturation_intact_fraction`)
    /// [-]; empty when a realization was measured before the test existed.
    pub longer_intact_fraction: Option<f64>,
    /// The paper's ω (Table 2) [deg].
    pub paper_omega_deg: Option<f64>,
    /// The paper's S/T (Table 2, S over T in T_ref units) [-].
    pub paper_s_over_t: Option<f64>,
    /// Ours − paper's ω [deg].
    pub d_omega_deg: Option<f64>,
    /// Our S/T over the paper's [-].
    pub s_over_t_ratio: Option<f64>,
    // No wall time here: it depends on the host and its load, and the tables must be the same
    // bytes wherever the runs ran (`riedel sweep --collect`); it stays in each summary.json.
}

/// The Table 2 id of a run id: the id itself, less a resolution suffix `_d<N>` (the configs of
/// `sims/resolution/`, e.g. `TT_20_d14` → `TT_20`).
pub fn table2_id(id: &str) -> &str {
    match id.rsplit_once("_d") {
        Some((base, n)) if !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()) => base,
        _ => id,
    }
}

/// Join runs with the paper's Table 2 by id (runs without a Table 2 row keep empty paper columns).
pub fn compare_with_table2(runs: &[DemRun], table2: &EchelonSet) -> Vec<ComparisonRow> {
    runs.iter()
        .map(|r| {
            let id = table2_id(&r.id);
            let p = table2.records.iter().find(|p| p.id == id);
            let pw = p.map(|p| p.omega.to_degrees());
            let ps = p.map(|p| p.s_over_t);
            ComparisonRow {
                id: r.id.clone(),
                seed: r.seed,
                realizations: r.realizations,
                stable_realizations: r.stable_realizations,
                mode: r.mode,
                theta_deg: r.theta_deg,
                thickness_k: r.thickness_k,
                diameters_across_t: r.diameters_across_t,
                particles: r.particles,
                offset_over_t: r.offset_over_t,
                omega_deg: r.omega_deg,
                omega_sd_deg: r.omega_sd_deg,
                s_over_t: r.s_over_t,
                s_over_t_sd: r.s_over_t_sd,
                n_fractures: r.n_fractures,
                stable: r.stable,
                longer_omega_deg: r.longer.map(|l| l.omega_deg),
                longer_omega_sd_deg: r.longer.and_then(|l| l.omega_sd_deg),
                longer_s_over_t: r.longer.map(|l| l.s_over_t),
                longer_s_over_t_sd: r.longer.and_then(|l| l.s_over_t_sd),
                longer_n_fractures: r.longer.map(|l| l.n_fractures),
                longer_offset_over_t: r.longer.map(|l| l.offset_over_t),
                longer_realizations: r.longer.map_or(0, |l| l.realizations),
                longer_intact_fraction: r.longer.and_then(|l| l.intact_fraction),
                paper_omega_deg: pw,
                paper_s_over_t: ps,
                d_omega_deg: r.omega_deg.zip(pw).map(|(a, b)| a - b),
                s_over_t_ratio: r.s_over_t.zip(ps).map(|(a, b)| a / b),
            }
        })
        .collect()
}

/// The source of riedel's points on Figure 7: the first generation of each run (the longer set
/// has no point there).
pub const DEM_FIRST_GENERATION: &str = "riedel DEM (first generation)";

/// Figure 7's points: the paper's transtension rows of Table 2 and our transtension runs with a
/// measured ω, for Poisson's ratio `nu` [-].
pub fn fig7_points(runs: &[DemRun], table2: &EchelonSet, nu: f64) -> Vec<Fig7Point> {
    let mut v: Vec<Fig7Point> = table2
        .records
        .iter()
        .filter(|p| p.mode == Mode::Transtension)
        .map(|p| {
            Fig7Point::new(
                &p.id,
                "Table 2 (paper)",
                p.mode_angle.to_degrees(),
                p.omega.to_degrees(),
                p.omega_sd.map(f64::to_degrees),
                nu,
            )
        })
        .collect();
    v.extend(
        runs.iter()
            .filter(|r| r.mode == Mode::Transtension)
            .filter_map(|r| {
                r.omega_deg.map(|w| {
                    Fig7Point::new(
                        &r.id,
                        DEM_FIRST_GENERATION,
                        r.theta_deg,
                        w,
                        r.omega_sd_deg,
                        nu,
                    )
                })
            }),
    );
    v
}

/// A one-realization run of 100 m thickness for tests: ω and S/T as given, no longer set.
#[cfg(test)]
pub(crate) fn sample_run(
    id: &str,
    mode: Mode,
    theta: f64,
    w: Option<f64>,
    st: Option<f64>,
) -> DemRun {
    DemRun {
        id: id.into(),
        seed: Some(1),
        realizations: 1,
        stable_realizations: 1,
        mode,
        theta_deg: theta,
        thickness_k: Some(1.0),
        thickness_m: 100.0,
        diameters_across_t: 10.0,
        box_length_over_t: None,
        body: None,
        particles: 1000,
        offset_over_t: 0.005,
        omega_deg: w,
        omega_sd_deg: None,
        s_over_t: st,
        s_over_t_sd: None,
        n_fractures: 4,
        stable: true,
        wall_s: 1.0,
        longer: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::parse_csv;

    use super::sample_run as run;

    #[test]
    fn runs_are_joined_with_table2_by_id() {
        let t2 = parse_csv(
            include_bytes!("../../datasets/dem_donze2021_table2.csv"),
            "table2",
        )
        .unwrap();
        let rows = compare_with_table2(
            &[
                run("PSS_Tref", Mode::Pss, 0.0, Some(40.0), Some(2.4)),
                run("mine", Mode::Pss, 0.0, None, None),
            ],
            &t2,
        );
        // PSS_Tref: ω 38°, S = 3.2 T_ref, T = 1 T_ref
        assert_eq!(rows[0].paper_omega_deg.map(|w| w.round()), Some(38.0));
        assert!((rows[0].paper_s_over_t.unwrap() - 3.2).abs() < 1e-12);
        assert!((rows[0].d_omega_deg.unwrap() - 2.0).abs() < 1e-9);
        assert!((rows[0].s_over_t_ratio.unwrap() - 0.75).abs() < 1e-12);
        assert_eq!(rows[1].paper_omega_deg, None);
        assert_eq!(rows[1].d_omega_deg, None);
        let pts = fig7_points(
            &[run("TT_20", Mode::Transtension, 20.0, Some(30.0), None)],
            &t2,
            0.25,
        );
        // three transtension rows of Table 2 and ours
        assert_eq!(pts.len(), 4);
        assert_eq!(
            pts.iter()
                .filter(|p| p.source == DEM_FIRST_GENERATION)
                .count(),
            1
        );
    }

    #[test]
    fn resolution_ids_join_their_table2_run() {
        assert_eq!(table2_id("TT_20_d14"), "TT_20");
        assert_eq!(table2_id("PSS_Tref_d20"), "PSS_Tref");
        assert_eq!(table2_id("PSS_0.66Tref"), "PSS_0.66Tref");
        assert_eq!(table2_id("x_dev"), "x_dev");
        assert_eq!(table2_id("x_d"), "x_d");
    }

    #[test]
    fn longer_sets_average_between_realizations() {
        let l = |w: f64, st: f64| LongerSet {
            omega_deg: w,
            omega_sd_deg: Some(1.0),
            s_over_t: st,
            s_over_t_sd: Some(0.1),
            n_fractures: 3,
            offset_over_t: 0.012,
            realizations: 1,
            intact_fraction: Some(0.3),
        };
        let mut a = run("PSS_Tref", Mode::Pss, 0.0, Some(30.0), Some(2.0));
        let mut b = a.clone();
        let c = a.clone();
        a.longer = Some(l(38.0, 3.0));
        b.longer = Some(LongerSet {
            intact_fraction: Some(0.2),
            ..l(40.0, 4.0)
        });
        let m = aggregate_realizations(&[a.clone(), b.clone(), c.clone()]);
        let lm = m[0].longer.unwrap();
        assert_eq!(
            lm.realizations, 2,
            "the run without a mature set is left out"
        );
        assert!((lm.omega_deg - 39.0).abs() < 1e-12);
        assert!((lm.omega_sd_deg.unwrap() - 2f64.sqrt()).abs() < 1e-12);
        assert!((lm.s_over_t - 3.5).abs() < 1e-12);
        // the mean's intact fraction is its realizations' smallest ...
        assert_eq!(lm.intact_fraction, Some(0.2));
        // ... and unknown when one of them was measured before the saturation test
        b.longer = Some(LongerSet {
            intact_fraction: None,
            ..l(40.0, 4.0)
        });
        let m = aggregate_realizations(&[a, b, c]);
        assert_eq!(m[0].longer.unwrap().intact_fraction, None);
    }

    #[test]
    fn a_pair_of_fractures_is_not_a_set_in_the_mean() {
        // Mars 130 km of stop 33: two runs with 3 fractures near 24°, two pairs near 50–60°
        let l = |n: usize, w: f64, st: f64| LongerSet {
            omega_deg: w,
            omega_sd_deg: Some(1.0),
            s_over_t: st,
            s_over_t_sd: Some(0.1),
            n_fractures: n,
            offset_over_t: 0.01,
            realizations: 1,
            intact_fraction: Some(0.3),
        };
        let base = run("mars_T130km", Mode::Pss, 0.0, Some(30.0), Some(2.0));
        let runs: Vec<DemRun> = [
            (3, 24.0, 3.2),
            (2, 59.0, 8.0),
            (2, 46.0, 5.5),
            (3, 23.0, 3.0),
        ]
        .into_iter()
        .map(|(n, w, st)| DemRun {
            longer: Some(l(n, w, st)),
            ..base.clone()
        })
        .collect();
        let lm = aggregate_realizations(&runs)[0].longer.unwrap();
        assert_eq!(lm.realizations, 2);
        assert!((lm.omega_deg - 23.5).abs() < 1e-12, "{}", lm.omega_deg);
        assert!((lm.s_over_t - 3.1).abs() < 1e-12);
        // with pairs only, no realization has a set
        let pairs: Vec<DemRun> = runs.iter().skip(1).take(2).cloned().collect();
        assert_eq!(aggregate_realizations(&pairs)[0].longer, None);
    }

    #[test]
    fn a_run_record_written_before_the_saturation_test_reads_back() {
        let old = r#"{"omega_deg":35.0,"omega_sd_deg":1.0,"s_over_t":2.5,"s_over_t_sd":0.2,
            "n_fractures":3,"offset_over_t":0.012,"realizations":1}"#;
        let l: LongerSet = serde_json::from_str(old).unwrap();
        assert_eq!(l.intact_fraction, None);
        assert_eq!(l.omega_deg, 35.0);
    }

    #[test]
    fn realizations_average_the_stable_runs() {
        let mut a = run("PSS_Tref", Mode::Pss, 0.0, Some(30.0), Some(2.0));
        let mut b = run("PSS_Tref", Mode::Pss, 0.0, Some(34.0), Some(3.0));
        let mut c = run("PSS_Tref", Mode::Pss, 0.0, Some(80.0), Some(9.0));
        c.stable = false;
        c.stable_realizations = 0;
        (a.seed, b.seed, c.seed) = (Some(1), Some(2), Some(3));
        a.omega_sd_deg = Some(0.5);
        let other = run("TT_20", Mode::Transtension, 20.0, Some(25.0), Some(2.1));
        let m = aggregate_realizations(&[a.clone(), other.clone(), b, c]);
        assert_eq!(m.len(), 2);
        assert_eq!(m[1], other, "a config with one run is unchanged");
        let p = &m[0];
        assert_eq!(
            (p.realizations, p.stable_realizations, p.seed),
            (3, 2, None)
        );
        assert!(p.stable, "2 of 3 stable");
        // the unstable 80° run is left out: mean of 30 and 34, sd √8
        assert!((p.omega_deg.unwrap() - 32.0).abs() < 1e-12);
        assert!((p.omega_sd_deg.unwrap() - 8f64.sqrt()).abs() < 1e-12);
        assert!((p.s_over_t.unwrap() - 2.5).abs() < 1e-12);
        assert!((p.s_over_t_sd.unwrap() - 0.5f64.sqrt()).abs() < 1e-12);
        // one stable of three: the point is the stable run's, with its own sd, and unstable
        let mut d = a.clone();
        d.stable = false;
        d.stable_realizations = 0;
        let mut e = d.clone();
        e.omega_deg = Some(50.0);
        let m = aggregate_realizations(&[a, d, e]);
        assert_eq!(m[0].omega_deg, Some(30.0));
        assert_eq!(m[0].omega_sd_deg, Some(0.5));
        assert!(!m[0].stable);
    }
}
