//! `riedel sweep CONFIG... [--seeds 1-4]`: run several shear-box configs (e.g.
//! `sims/table2/*.toml`), each on one packing or, with `--seeds`, on several (realizations), then
//! write `table2_dem_vs_paper.csv` (one row per config: the mean over its realizations beside
//! the paper's Table 2), `realizations.csv` (one row per run) and Figure 7.
//!
//! A sweep is a list of runs with stable ids (`<config stem>` or `<config stem>/seed<N>`), each
//! in its own folder `OUT_ROOT/<id>`. A run whose folder already holds a `summary.json` with the
//! run's config hash is not simulated again (it is measured again, which takes seconds);
//! `--force` reruns it. `--measure-only` never simulates; `--list` prints the runs and their state.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;

use super::Global;
use super::sim::shear_box::ShearBoxSummary;
use super::sim::{self, ExperimentConfig, Outcome, SimConfig};
use crate::dataset::{EchelonSet, Material, Method, Record};
use crate::io::write_string_atomic;
use crate::report::dem::{
    DemRun, LongerSet, aggregate_realizations, compare_with_table2, fig7_points, table2_id,
};
use crate::report::fig7::{DEFAULT_POISSON, fig7_svg};
use crate::report::fig8a::{Fig8aPoint, Fig8aSet, fig8a_svg, table2_points};
use crate::report::resolution::resolution_svg;

/// Arguments of `riedel sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Shear-box config files, run in the order given.
    #[arg(required = true)]
    pub configs: Vec<PathBuf>,
    /// Each run writes into OUT_ROOT/<config stem> (with --seeds: OUT_ROOT/<config stem>/seed<N>).
    #[arg(long, default_value = "sims/out/table2")]
    pub out_root: PathBuf,
    /// Packing seeds: run every config once per seed (realizations), e.g. `1-4` or `1,3,7`.
    /// The seed replaces the one of the config's `[packing.shear_box]` (or `[packing.generate]`).
    #[arg(long, value_parser = parse_seed_list)]
    pub seeds: Option<SeedList>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Do not simulate: measure the runs already in OUT_ROOT again.
    #[arg(long)]
    pub measure_only: bool,
    /// Simulate every run again, even those whose folder holds a finished run of the same config.
    #[arg(long, conflicts_with = "measure_only")]
    pub force: bool,
    /// Print the runs (id, state, folder) and do nothing else.
    #[arg(long)]
    pub list: bool,
    /// Where the comparison tables, Figure 7 and its points go (top views: REPORTS/dem_standard/).
    #[arg(long, default_value = "reports")]
    pub reports: PathBuf,
    /// Dataset file the configs' points go to (one row per config: the mean over its stable
    /// realizations).
    #[arg(long, default_value = sim::GENERATED_DATASET)]
    pub dataset: PathBuf,
    /// Do not add the points to any dataset.
    #[arg(long)]
    pub no_dataset: bool,
    /// Poisson's ratio for Equation 7 and Pollard's curve [-] (the paper gives none).
    #[arg(long, default_value_t = DEFAULT_POISSON)]
    pub poisson: f64,
}

/// The seeds of `--seeds`, in the order given.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SeedList(pub Vec<u64>);

fn parse_seed_list(text: &str) -> Result<SeedList, String> {
    parse_seeds(text).map(SeedList)
}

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
    /// A finished run of this config and seed (`summary.json` with its hash).
    Done,
    /// A finished run of another config text or seed (stored hash given): it will be rerun.
    Stale(String),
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

/// The state of a planned run, from its folder's `summary.json`.
pub fn run_state(r: &PlannedRun) -> Result<RunState> {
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
    let want = sim::shear_box::run_sha256(&r.config, r.seed)?;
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

/// Run (or measure again) every planned run in the current thread pool. A run already done is
/// only measured again, unless `force`; with `measure_only` nothing is simulated and runs with
/// no finished result are left out (named on stderr).
pub fn sweep(
    runs: &[PlannedRun],
    measure_only: bool,
    force: bool,
    g: &Global,
) -> Result<Vec<Swept>> {
    let mut swept = Vec::new();
    for (k, r) in runs.iter().enumerate() {
        let cfg = sim::load_config(&r.config)?;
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
        if measure_only && state == RunState::Pending {
            g.info(format!(
                "[{}/{}] {}: no finished run in {} (left out)",
                k + 1,
                runs.len(),
                r.id,
                r.out.display()
            ));
            continue;
        }
        let simulate = !measure_only && (force || state != RunState::Done);
        g.info(format!(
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
        let summary = if simulate {
            match sim::run_loaded(&r.config, &cfg, r.seed, &name, &r.out, None, g)? {
                Outcome::ShearBox(s) => *s,
                Outcome::Uniaxial(_) => unreachable!("checked above"),
            }
        } else {
            sim::shear_box::remeasure(&cfg, &spec, &r.config, r.seed, &name, &r.out, None, g)?
        };
        swept.push(Swept {
            run: dem_run(r, &cfg, &summary),
            record: sim::shear_box::dataset_record(&summary, &r.stem),
            plan: r.clone(),
        });
    }
    Ok(swept)
}

/// The dataset row of a config from its realizations' mean, or why there is none. The point is
/// the **longer set at maturity** (Table 2's S is "the spacing S between the longer ones"),
/// averaged over the realizations whose tracking found a mature longer set; it is kept when at
/// least half of the realizations did. The first generation stays in the tables only.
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
    let seeds = seeds
        .iter()
        .map(|s| s.map_or("-".into(), |s| s.to_string()))
        .collect::<Vec<_>>()
        .join(",");
    Ok(Record {
        id: mean.id.clone(),
        source: sim::shear_box::DEM_SOURCE.into(),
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
    })
}

/// Write `table2_dem_vs_paper.csv`, `fig7_points.csv` and `fig7_twist_vs_kratio.svg` into
/// `reports`.
pub fn write_tables(runs: &[DemRun], table2: &EchelonSet, nu: f64, reports: &Path) -> Result<()> {
    let rows = compare_with_table2(runs, table2);
    write_string_atomic(
        &reports.join("table2_dem_vs_paper.csv"),
        &String::from_utf8(sim::csv_bytes(rows.iter())?)?,
    )?;
    let pts = fig7_points(runs, table2, nu);
    write_string_atomic(
        &reports.join("fig7_points.csv"),
        &String::from_utf8(sim::csv_bytes(pts.iter())?)?,
    )?;
    write_string_atomic(
        &reports.join("fig7_twist_vs_kratio.svg"),
        &fig7_svg(&pts, nu)?,
    )?;
    Ok(())
}

/// Copy each run's `topview.svg` to `dir/topview_<id>.svg`, and its `topview_longer.svg` and
/// `measure_series.csv` (when there) to `dir/topview_longer_<id>.svg` and
/// `dir/measure_series_<id>.csv` (`/` in the id becomes `_`).
pub fn copy_topviews(swept: &[Swept], dir: &Path) -> Result<()> {
    for s in swept {
        let p = s.plan.out.join("topview.svg");
        let svg =
            std::fs::read_to_string(&p).with_context(|| format!("cannot read {}", p.display()))?;
        let name = s.plan.id.replace('/', "_");
        write_string_atomic(&dir.join(format!("topview_{name}.svg")), &svg)?;
        for (file, to) in [
            ("topview_longer.svg", format!("topview_longer_{name}.svg")),
            ("measure_series.csv", format!("measure_series_{name}.csv")),
        ] {
            let p = s.plan.out.join(file);
            if p.exists() {
                let text = std::fs::read_to_string(&p)
                    .with_context(|| format!("cannot read {}", p.display()))?;
                write_string_atomic(&dir.join(to), &text)?;
            }
        }
    }
    Ok(())
}

/// Write the sweep's tables (`realizations.csv` when any config has several runs) into
/// `reports`, and the configs' points into `dataset` when given; returns the configs' rows.
pub fn write_sweep_outputs(
    swept: &[Swept],
    nu: f64,
    reports: &Path,
    dataset: Option<&Path>,
    g: &Global,
) -> Result<Vec<DemRun>> {
    let runs: Vec<DemRun> = swept.iter().map(|s| s.run.clone()).collect();
    let means = aggregate_realizations(&runs);
    let table2 = super::data::load_one(Path::new(super::data::TABLE2))?;
    write_tables(&means, &table2, nu, reports)?;
    let mut pts = table2_points(&table2);
    pts.extend(means.iter().filter_map(|m| {
        Some(Fig8aPoint {
            id: m.id.clone(),
            set: Fig8aSet::FirstGeneration,
            omega_deg: m.omega_deg?,
            omega_sd_deg: m.omega_sd_deg,
            s_over_t: m.s_over_t?,
            s_over_t_sd: m.s_over_t_sd,
            realizations: m.realizations,
            stable: m.stable,
        })
    }));
    pts.extend(means.iter().filter_map(|m| {
        let l = m.longer?;
        Some(Fig8aPoint {
            id: m.id.clone(),
            set: Fig8aSet::LongerSet,
            omega_deg: l.omega_deg,
            omega_sd_deg: l.omega_sd_deg,
            s_over_t: l.s_over_t,
            s_over_t_sd: l.s_over_t_sd,
            realizations: l.realizations,
            stable: 2 * l.realizations >= m.realizations,
        })
    }));
    write_string_atomic(
        &reports.join("fig8a_points.csv"),
        &String::from_utf8(sim::csv_bytes(pts.iter())?)?,
    )?;
    let n_real = means.iter().map(|m| m.realizations).max().unwrap_or(0);
    write_string_atomic(
        &reports.join("fig8a_dem.svg"),
        &fig8a_svg(
            &pts,
            &format!(
                "Figure 8-a: S/T against ω, Table 2 and this DEM (up to {n_real} realizations per configuration)"
            ),
        )?,
    )?;
    if means.len() < runs.len() {
        write_string_atomic(
            &reports.join("realizations.csv"),
            &String::from_utf8(sim::csv_bytes(compare_with_table2(&runs, &table2).iter())?)?,
        )?;
    }
    // Configurations seen at several resolutions: resolution.csv and resolution.svg.
    let mut by_res: Vec<&DemRun> = means.iter().collect();
    by_res.sort_by(|a, b| {
        table2_id(&a.id)
            .cmp(table2_id(&b.id))
            .then(a.diameters_across_t.total_cmp(&b.diameters_across_t))
    });
    let several = by_res.windows(2).any(|w| {
        table2_id(&w[0].id) == table2_id(&w[1].id)
            && w[0].diameters_across_t != w[1].diameters_across_t
    });
    if several {
        let rows: Vec<DemRun> = by_res.into_iter().cloned().collect();
        write_string_atomic(
            &reports.join("resolution.csv"),
            &String::from_utf8(sim::csv_bytes(compare_with_table2(&rows, &table2).iter())?)?,
        )?;
        write_string_atomic(
            &reports.join("resolution.svg"),
            &resolution_svg(
                &rows,
                "ω and S/T against resolution (mean over realizations, ±1 sd)",
            )?,
        )?;
    }
    if let Some(path) = dataset {
        for m in &means {
            let seeds: Vec<Option<u64>> = runs
                .iter()
                .filter(|r| r.id == m.id)
                .map(|r| r.seed)
                .collect();
            match config_record(m, &seeds) {
                Ok(rec) => {
                    sim::shear_box::upsert_dataset(path, rec)?;
                    g.info(format!("{}: point added to {}", m.id, path.display()));
                }
                Err(why) => {
                    let stale = sim::shear_box::remove_dataset_row(
                        path,
                        &m.id,
                        sim::shear_box::DEM_SOURCE,
                    )?;
                    g.info(format!(
                        "{}: point NOT added to {}{}: {why}",
                        m.id,
                        path.display(),
                        if stale {
                            " (its earlier point removed)"
                        } else {
                            ""
                        }
                    ));
                }
            }
        }
    }
    Ok(means)
}

/// Run `riedel sweep`.
pub fn run(a: SweepArgs, g: Global) -> Result<()> {
    anyhow::ensure!(
        a.poisson.is_finite() && a.poisson > -1.0 && a.poisson < 0.5,
        "--poisson = {} must be in (-1, 0.5)",
        a.poisson
    );
    let runs = plan(
        &a.configs,
        a.seeds.as_ref().map(|s| s.0.as_slice()),
        &a.out_root,
    )?;
    if a.list {
        println!("id,state,folder");
        for r in &runs {
            let st = match run_state(r)? {
                RunState::Pending => "pending".to_string(),
                RunState::Done => "done".to_string(),
                RunState::Stale(h) => format!("stale (hash {h})"),
            };
            println!("{},{},{}", r.id, st, r.out.display());
        }
        return Ok(());
    }
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = a.threads {
            anyhow::ensure!(n >= 1, "--threads = 0 must be >= 1");
            b = b.num_threads(n);
        }
        b.build().context("cannot start the thread pool")?
    };
    let dataset = (!a.no_dataset).then_some(a.dataset.as_path());
    let swept = pool.install(|| sweep(&runs, a.measure_only, a.force, &g))?;
    copy_topviews(&swept, &a.reports.join("dem_standard"))?;
    let means = write_sweep_outputs(&swept, a.poisson, &a.reports, dataset, &g)?;
    g.info(format!(
        "{} runs of {} configs → {}/table2_dem_vs_paper.csv, fig7_twist_vs_kratio.svg",
        swept.len(),
        means.len(),
        a.reports.display()
    ));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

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
