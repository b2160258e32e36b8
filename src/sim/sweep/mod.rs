//! A sweep: configs × packing seeds (realizations) as a list of runs with stable ids, each in
//! its own folder `OUT/<id>`; which of them are done, running, failed or stale; running (or
//! measuring again) the list; and the tables of the results ([`tables`]). The CLI's `riedel
//! sweep` parses, prints and submits array jobs (Slurm); the runs are the library's.
//!
//! A run whose folder already holds a `summary.json` with the run's config hash is not simulated
//! again (it is measured again, which takes seconds) unless forced. A simulating run holds
//! `running.json` in its folder (host, pid, a heartbeat every [`guard::HEARTBEAT_S`] s); a run
//! that failed leaves `failed.txt` ([`guard`]).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use super::shear_box::ShearBoxSummary;
use super::{ExperimentConfig, Log, Outcome, RunRequest, SimConfig, checkpoint, load_config};
use crate::dataset::{Material, Method, Record};
use crate::report::dem::{DemRun, LongerSet, MIN_SET_FRACTURES};

pub mod guard;
pub mod tables;

pub use guard::{
    FAILED_FILE, HEARTBEAT_LOST_S, HEARTBEAT_S, RUNNING_FILE, RunGuard, RunningMarker, hostname,
    marker_is_dead,
};

/// Parse a seed list: comma-separated seeds or inclusive ranges (`1-4`, `1,3,7`, `1-3,10`).
pub fn parse_seeds(text: &str) -> Result<Vec<u64>, String> {
    let mut out = Vec::new();
    for part in text.split(',').map(str::trim) {
        let num = |t: &str| {
            t.trim().parse::<u64>().map_err(|_| {
                format!("`{t}` in --seeds `{text}` is not a seed (a whole number >= 0)")
            })
        };
        if let Some((a, b)) = part.split_once('-') {
            let (a, b) = (num(a)?, num(b)?);
            if b < a {
                return Err(format!("range `{part}` in --seeds `{text}` runs backwards"));
            }
            if b - a >= 10_000 {
                return Err(format!(
                    "range `{part}` in --seeds `{text}` has more than 10 000 seeds"
                ));
            }
            out.extend(a..=b);
        } else {
            out.push(num(part)?);
        }
    }
    let mut seen = std::collections::BTreeSet::new();
    if let Some(d) = out.iter().find(|s| !seen.insert(**s)) {
        return Err(format!("seed {d} appears twice in --seeds `{text}`"));
    }
    Ok(out)
}

/// One run of a sweep: a config on one packing.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedRun {
    /// The config file.
    pub config: PathBuf,
    /// The config's stem (the paper's Table 2 id for `sims/table2/*.toml`).
    pub stem: String,
    /// The packing seed replacing the config's, for a realization of `--seeds`.
    pub seed: Option<u64>,
    /// `stem` or `stem/seed<N>`: stable across sweeps, the run's folder under OUT_ROOT.
    pub id: String,
    /// The run's folder.
    pub out: PathBuf,
}

/// What is on disk for a run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RunState {
    /// No finished run in its folder.
    Pending,
    /// Simulating now, in another process (who and since when).
    Running(String),
    /// A finished run of this config and seed (`summary.json` with its hash).
    Done,
    /// Its last simulation failed or was stopped (why): it will be rerun.
    Failed(String),
    /// A finished run of another config text or seed (stored hash given): it will be rerun.
    Stale(String),
}

impl RunState {
    /// The state as `--list` prints it.
    pub fn label(&self) -> String {
        match self {
            RunState::Pending => "pending".into(),
            RunState::Running(who) => format!("running ({who})"),
            RunState::Done => "done".into(),
            RunState::Failed(why) => format!("failed ({why})"),
            RunState::Stale(h) => format!("stale (hash {h})"),
        }
    }
}

/// Expand configs × seeds into runs (config order, then seed order).
pub fn plan(
    configs: &[PathBuf],
    seeds: Option<&[u64]>,
    out_root: &Path,
) -> Result<Vec<PlannedRun>> {
    let mut runs = Vec::new();
    for c in configs {
        let stem = c
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .with_context(|| format!("{} has no file name", c.display()))?;
        match seeds {
            None => runs.push(PlannedRun {
                config: c.clone(),
                stem: stem.clone(),
                seed: None,
                id: stem.clone(),
                out: out_root.join(&stem),
            }),
            Some(list) => {
                for &s in list {
                    let id = format!("{stem}/seed{s}");
                    runs.push(PlannedRun {
                        config: c.clone(),
                        stem: stem.clone(),
                        seed: Some(s),
                        out: out_root.join(&stem).join(format!("seed{s}")),
                        id,
                    });
                }
            }
        }
    }
    let mut ids = std::collections::BTreeSet::new();
    if let Some(d) = runs.iter().find(|r| !ids.insert(r.id.clone())) {
        bail!(
            "two configs give the same run id `{}` (configs with the same file name?)",
            d.id
        );
    }
    Ok(runs)
}

/// The state of a planned run, from its folder: `running.json` (held by a live process:
/// running; by one that is gone: failed), `failed.txt`, then `summary.json`.
pub fn run_state(r: &PlannedRun) -> Result<RunState> {
    let m = r.out.join(RUNNING_FILE);
    if let Ok(text) = std::fs::read_to_string(&m) {
        let marker: RunningMarker = serde_json::from_str(&text)
            .with_context(|| format!("{} is not a run marker (JSON)", m.display()))?;
        let age = std::fs::metadata(&m)
            .and_then(|md| md.modified())
            .ok()
            .and_then(|t| t.elapsed().ok())
            .map_or(0.0, |d| d.as_secs_f64());
        let alive = Path::new(&format!("/proc/{}", marker.pid)).exists();
        let who = format!(
            "host {} pid {}{}",
            marker.host,
            marker.pid,
            marker
                .slurm
                .as_ref()
                .map_or(String::new(), |j| format!(" slurm {j}"))
        );
        return Ok(if marker_is_dead(&marker, age, &hostname(), alive) {
            RunState::Failed(format!("stopped: {who} is gone, heartbeat {age:.0} s ago"))
        } else {
            RunState::Running(who)
        });
    }
    let f = r.out.join(FAILED_FILE);
    if let Ok(text) = std::fs::read_to_string(&f) {
        let first = text.lines().next().unwrap_or("").trim();
        return Ok(RunState::Failed(first.replace(',', ";")));
    }
    let p = r.out.join("summary.json");
    if !p.exists() {
        return Ok(RunState::Pending);
    }
    let text =
        std::fs::read_to_string(&p).with_context(|| format!("cannot read {}", p.display()))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a run summary (JSON)", p.display()))?;
    let stored = v
        .get("config_sha256")
        .and_then(|h| h.as_str())
        .unwrap_or("")
        .to_string();
    let want = super::shear_box::run_sha256(&r.config, r.seed)?;
    Ok(if stored == want {
        RunState::Done
    } else {
        RunState::Stale(stored)
    })
}

/// The table row of a shear-box summary.
pub fn dem_run(run: &PlannedRun, cfg: &SimConfig, s: &ShearBoxSummary) -> DemRun {
    let m = &s.measurement.measurement;
    DemRun {
        id: run.stem.clone(),
        seed: run.seed.or_else(|| cfg.packing.shear_box.map(|b| b.seed)),
        realizations: 1,
        stable_realizations: usize::from(s.measurement.stable),
        mode: s.spec.mode,
        theta_deg: s.spec.theta_deg,
        thickness_k: cfg.packing.shear_box.map(|b| b.thickness_k),
        thickness_m: s.setup.thickness_m,
        diameters_across_t: s.setup.diameters_across_t,
        box_length_over_t: Some(s.setup.length_m / s.setup.thickness_m),
        body: s.body.as_ref().map(|b| crate::report::dem::BodyPoint {
            name: b.name.clone(),
            material: b.material.clone(),
            thickness_m: b.thickness_m,
            pi_t: b.pi_t,
            pi_c: b.pi_c,
            model_pi_c: b.model_pi_c,
        }),
        particles: s.stats.particles,
        offset_over_t: s.measurement.at_offset_over_t,
        omega_deg: m.omega_mean_deg.map(f64::abs),
        omega_sd_deg: m.omega_sd_deg,
        s_over_t: m.s_over_t_mean,
        s_over_t_sd: m.s_over_t_sd,
        n_fractures: m.n_fractures,
        stable: s.measurement.stable,
        wall_s: s.stats.wall_s,
        longer: s.longer_set.as_ref().filter(|l| l.mature).and_then(|l| {
            Some(LongerSet {
                omega_deg: l.longer.omega_mean_deg?.abs(),
                omega_sd_deg: l.longer.omega_sd_deg,
                s_over_t: l.longer.s_over_t_mean?,
                s_over_t_sd: l.longer.s_over_t_sd,
                n_fractures: l.longer.n,
                offset_over_t: l.at_offset_over_t,
                realizations: 1,
                intact_fraction: l.intact_fraction,
            })
        }),
    }
}

/// One run of a sweep: its table row and its folder.
#[derive(Debug, Clone)]
pub struct Swept {
    /// The run.
    pub plan: PlannedRun,
    /// The table row.
    pub run: DemRun,
    /// The run's own (ω, S/T) point, when its measurement is complete and stable.
    pub record: Result<Record, String>,
}

/// A run's table row as the sweep's reports keep it (`run_<id>.json` beside its series and top
/// views): a later `--measure-only` whose run folder is gone (another machine, another session)
/// takes the row from here when the run's hash still matches.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunRecord {
    /// The run's hash (config text, generator version, seed).
    pub run_sha256: String,
    /// The row (its `wall_s` is 0: host-dependent, not kept).
    pub run: DemRun,
}

/// `run_<id>.json` of a run in a reports folder (`/` of the id as `_`).
pub fn record_path(dir: &Path, id: &str) -> PathBuf {
    dir.join(format!("run_{}.json", id.replace('/', "_")))
}

/// What [`sweep`] does with its runs.
#[derive(Clone, Copy)]
pub struct SweepRequest<'a> {
    /// The runs, in order.
    pub runs: &'a [PlannedRun],
    /// Never simulate: measure the finished runs again (or take their stored records).
    pub measure_only: bool,
    /// Simulate again a run that is done.
    pub force: bool,
    /// Checkpoints (a run resumes from its own when present).
    pub policy: &'a checkpoint::Policy,
    /// Where the runs' records (`run_<id>.json`) are kept, for runs whose folder is gone.
    pub stored: Option<&'a Path>,
    /// The packing cache folder.
    pub cache: Option<&'a Path>,
    /// Where messages go.
    pub log: &'a dyn Log,
}

/// Run (or measure again) every planned run of `req` in the current thread pool. A run
/// already done is only measured again, unless `force`; with `measure_only` nothing is
/// simulated, and a run with no finished result is taken from its record in `stored`
/// (`run_<id>.json`, same run hash) or left out (named in the log).
pub fn sweep(req: &SweepRequest) -> Result<Vec<Swept>> {
    let (runs, g) = (req.runs, req.log);
    let mut swept = Vec::new();
    for (k, r) in runs.iter().enumerate() {
        let cfg = load_config(&r.config)?;
        let cfg = match r.seed {
            Some(s) => cfg
                .with_seed(s)
                .with_context(|| format!("config {}", r.config.display()))?,
            None => cfg,
        };
        let ExperimentConfig::ShearBox(spec) = cfg.experiment else {
            bail!(
                "{} is not a shear-box config (kind = \"shear_box\")",
                r.config.display()
            );
        };
        let state = run_state(r)?;
        if let RunState::Running(who) = &state {
            g.info(&format!(
                "[{}/{}] {}: running elsewhere ({who}), left out",
                k + 1,
                runs.len(),
                r.id
            ));
            continue;
        }
        if req.measure_only && state == RunState::Pending {
            if let Some(rec) = stored_record(req.stored, r)? {
                g.info(&format!(
                    "[{}/{}] {}: no run folder; its stored record is used",
                    k + 1,
                    runs.len(),
                    r.id
                ));
                let mut run = rec.run;
                // a record made before the column: the box's L/T is the config's
                if run.box_length_over_t.is_none()
                    && let Some(b) = &cfg.packing.shear_box
                {
                    run.box_length_over_t = Some(1.0 / (b.t_ref_over_length * b.thickness_k));
                }
                swept.push(Swept {
                    run,
                    record: Err("taken from the run's stored record".into()),
                    plan: r.clone(),
                });
                continue;
            }
            g.info(&format!(
                "[{}/{}] {}: no finished run in {} (left out)",
                k + 1,
                runs.len(),
                r.id,
                r.out.display()
            ));
            continue;
        }
        let simulate = !req.measure_only && (req.force || state != RunState::Done);
        g.info(&format!(
            "[{}/{}] {} ({}): {}",
            k + 1,
            runs.len(),
            r.id,
            r.config.display(),
            if simulate {
                "simulate"
            } else {
                "measure again"
            }
        ));
        let name = r.id.replace('/', " ");
        let run_req = RunRequest {
            config: &r.config,
            cfg: &cfg,
            seed: r.seed,
            stem: &name,
            out: &r.out,
            dataset: None,
            // A run killed or interrupted earlier continues from its checkpoint.
            policy: &checkpoint::Policy {
                resume: checkpoint::Resume::IfPresent,
                ..*req.policy
            },
            cache: req.cache,
            log: g,
        };
        let summary = if simulate {
            simulate_guarded(&run_req, r)?
        } else {
            super::shear_box::remeasure(&run_req, &spec)?
        };
        swept.push(Swept {
            run: dem_run(r, &cfg, &summary),
            record: super::shear_box::dataset_record(&summary, &r.stem),
            plan: r.clone(),
        });
    }
    Ok(swept)
}

/// The stored record of a run whose folder holds no finished run, when its hash matches.
fn stored_record(stored: Option<&Path>, r: &PlannedRun) -> Result<Option<RunRecord>> {
    let hash = super::shear_box::run_sha256(&r.config, r.seed)?;
    let rec = stored
        .map(|d| record_path(d, &r.id))
        .filter(|p| p.exists())
        .map(|p| -> Result<RunRecord> {
            let text = std::fs::read_to_string(&p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            serde_json::from_str(&text)
                .with_context(|| format!("{} is not a run record", p.display()))
        })
        .transpose()?;
    Ok(rec.filter(|x| x.run_sha256 == hash))
}

/// Simulate one run of a sweep under its [`RunGuard`]: a failure is noted in its folder.
fn simulate_guarded(req: &RunRequest, r: &PlannedRun) -> Result<ShearBoxSummary> {
    let guard = RunGuard::start(&r.out)?;
    match super::run(req) {
        Ok(Outcome::ShearBox(s)) => {
            guard.done()?;
            Ok(*s)
        }
        Ok(Outcome::Uniaxial(_)) => unreachable!("a sweep runs shear boxes only (checked)"),
        Err(e) => {
            guard.failed(&format!("{e:#}"))?;
            Err(e.context(format!(
                "run {} failed (noted in {})",
                r.id,
                r.out.join(FAILED_FILE).display()
            )))
        }
    }
}

/// The dataset row of a config from its realizations' mean, or why there is none. The point is
/// the **longer set at maturity** (Table 2's S is "the spacing S between the longer ones"),
/// averaged over the realizations whose tracking found a mature longer set; it is kept when at
/// least half of the realizations did, and when it has a scatter: [`MIN_SET_FRACTURES`] in a
/// single run, or two realizations (each with as many: [`crate::report::dem::aggregate_realizations`]). The first generation stays in the tables only.
pub fn config_record(mean: &DemRun, seeds: &[Option<u64>]) -> Result<Record, String> {
    let Some(l) = mean.longer else {
        return Err(format!(
            "no mature longer set in {} realization(s)",
            mean.realizations
        ));
    };
    if 2 * l.realizations < mean.realizations {
        return Err(format!(
            "a mature longer set in only {} of {} realizations (at least half are needed)",
            l.realizations, mean.realizations
        ));
    }
    if l.s_over_t_sd.is_none() || (l.realizations < 2 && l.n_fractures < MIN_SET_FRACTURES) {
        return Err(format!(
            "its longer set has {} fracture(s) in {} realization(s): no scatter to judge it by (a point needs {MIN_SET_FRACTURES} fractures in one run, or two realizations)",
            l.n_fractures, l.realizations
        ));
    }
    let seeds = seeds
        .iter()
        .map(|s| s.map_or("-".into(), |s| s.to_string()))
        .collect::<Vec<_>>()
        .join(",");
    Ok(Record {
        id: mean.id.clone(),
        source: super::shear_box::DEM_SOURCE.into(),
        material: Material::Dem,
        method: Method::Simulated,
        mode: mean.mode,
        mode_angle: mean.theta_deg.to_radians(),
        thickness: Some(mean.thickness_m),
        spacing: Some(l.s_over_t * mean.thickness_m),
        length_unit: Some("m".into()),
        s_over_t: l.s_over_t,
        omega: l.omega_deg.to_radians(),
        omega_sd: l.omega_sd_deg.map(f64::to_radians),
        s_over_t_sd: l.s_over_t_sd,
        note: format!(
            "longer set at maturity; {} realizations (seeds {seeds}), {} with a mature longer set; mean over those, sd {}; {:.1} diameters across T; {} particles; mean maturity offset {:.4} T",
            mean.realizations,
            l.realizations,
            if l.realizations >= 2 {
                "between realizations"
            } else {
                "over the fractures of the one run"
            },
            mean.diameters_across_t,
            mean.particles,
            l.offset_over_t
        ),
        context: crate::dataset::Context {
            diameters_across_t: Some(mean.diameters_across_t),
            box_length_over_t: mean.box_length_over_t,
            body: mean.body.as_ref().map(|b| b.name.clone()),
            body_material: mean.body.as_ref().map(|b| b.material.clone()),
            pi_t: mean.body.as_ref().map(|b| b.pi_t),
            pi_c: mean.body.as_ref().map(|b| b.pi_c),
            body_thickness_m: mean.body.as_ref().map(|b| b.thickness_m),
            realizations: Some(l.realizations),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_needs_a_scatter_to_be_judged_by() {
        use crate::dataset::Mode;
        use crate::report::dem::sample_run;
        let set = |n: usize, sd: Option<f64>, realizations: usize| LongerSet {
            omega_deg: 62.0,
            omega_sd_deg: Some(1.0),
            s_over_t: 0.68,
            s_over_t_sd: sd,
            n_fractures: n,
            offset_over_t: 0.01,
            realizations,
            intact_fraction: Some(0.5),
        };
        let mut m = sample_run("mars_T90km", Mode::Pss, 0.0, Some(60.0), Some(0.7));
        // one run, two fractures: one spacing, no sd (the Mars 90 km row of stop 31)
        m.longer = Some(set(2, None, 1));
        let e = config_record(&m, &[Some(1)]).unwrap_err();
        assert!(e.contains("2 fracture(s) in 1 realization(s)"), "{e}");
        // an sd over two fractures' single spacing cannot exist; one given is still too few
        m.longer = Some(set(2, Some(0.1), 1));
        assert!(config_record(&m, &[Some(1)]).is_err());
        m.longer = Some(set(3, Some(0.1), 1));
        let r = config_record(&m, &[Some(1)]).unwrap();
        assert!((r.s_over_t - 0.68).abs() < 1e-12);
        // two realizations of two fractures each: the sd is between them
        m.realizations = 2;
        m.longer = Some(set(2, Some(0.1), 2));
        assert!(config_record(&m, &[Some(1), Some(2)]).is_ok());
        m.longer = Some(set(2, None, 2));
        assert!(config_record(&m, &[Some(1), Some(2)]).is_err());
    }

    #[test]
    fn seed_lists_expand_and_bad_ones_are_named() {
        assert_eq!(parse_seeds("1-4").unwrap(), vec![1, 2, 3, 4]);
        assert_eq!(parse_seeds("1, 3,7").unwrap(), vec![1, 3, 7]);
        assert_eq!(parse_seeds("5,1-2").unwrap(), vec![5, 1, 2]);
        let e = parse_seeds("1-x").unwrap_err();
        assert!(e.contains("`x`"), "{e}");
        let e = parse_seeds("4-1").unwrap_err();
        assert!(e.contains("backwards"), "{e}");
        let e = parse_seeds("1-3,2").unwrap_err();
        assert!(e.contains("seed 2 appears twice"), "{e}");
    }

    #[test]
    fn plan_gives_stable_ids_and_folders() {
        let cfgs = [
            PathBuf::from("sims/table2/PSS_Tref.toml"),
            PathBuf::from("a/TT_20.toml"),
        ];
        let p = plan(&cfgs, Some(&[2, 5]), Path::new("out")).unwrap();
        let ids: Vec<_> = p.iter().map(|r| r.id.as_str()).collect();
        assert_eq!(
            ids,
            [
                "PSS_Tref/seed2",
                "PSS_Tref/seed5",
                "TT_20/seed2",
                "TT_20/seed5"
            ]
        );
        assert_eq!(p[1].out, Path::new("out/PSS_Tref/seed5"));
        assert_eq!(p[1].seed, Some(5));
        let p = plan(&cfgs, None, Path::new("out")).unwrap();
        assert_eq!(p[0].out, Path::new("out/PSS_Tref"));
        assert_eq!(p[0].seed, None);
        let dup = [PathBuf::from("a/X.toml"), PathBuf::from("b/X.toml")];
        assert!(plan(&dup, None, Path::new("o")).is_err());
    }
}
