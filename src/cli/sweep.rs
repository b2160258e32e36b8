//! `riedel sweep CONFIG...`: run several shear-box configs in turn (e.g. `sims/table2/*.toml`),
//! then write `table2_dem_vs_paper.csv` (ours beside the paper's Table 2, by id) and Figure 7.
//!
//! `--measure-only` skips the simulations and measures the runs already in `--out-root` again
//! (after a change of the `[measure]` options).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;

use super::Global;
use super::sim::shear_box::ShearBoxSummary;
use super::sim::{self, ExperimentConfig, Outcome, SimConfig};
use crate::dataset::{EchelonSet, Record};
use crate::io::write_string_atomic;
use crate::report::dem::{DemRun, compare_with_table2, fig7_points};
use crate::report::fig7::{DEFAULT_POISSON, fig7_svg};

/// Arguments of `riedel sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Shear-box config files, run in the order given.
    #[arg(required = true)]
    pub configs: Vec<PathBuf>,
    /// Each run writes into OUT_ROOT/<config stem>.
    #[arg(long, default_value = "sims/out/table2")]
    pub out_root: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Do not simulate: measure the runs already in OUT_ROOT again.
    #[arg(long)]
    pub measure_only: bool,
    /// Where the comparison table, Figure 7 and its points go (top views: REPORTS/dem_standard/).
    #[arg(long, default_value = "reports")]
    pub reports: PathBuf,
    /// Dataset file the runs' points go to.
    #[arg(long, default_value = sim::GENERATED_DATASET)]
    pub dataset: PathBuf,
    /// Do not add the points to any dataset.
    #[arg(long)]
    pub no_dataset: bool,
    /// Poisson's ratio for Equation 7 and Pollard's curve [-] (the paper gives none).
    #[arg(long, default_value_t = DEFAULT_POISSON)]
    pub poisson: f64,
}

/// The table row of a shear-box summary.
pub fn dem_run(id: &str, cfg: &SimConfig, s: &ShearBoxSummary) -> DemRun {
    let m = &s.measurement.measurement;
    DemRun {
        id: id.to_string(),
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
    }
}

/// One config of a sweep: its table row and its dataset record (or why there is none).
#[derive(Debug, Clone)]
pub struct Swept {
    /// The table row.
    pub run: DemRun,
    /// The run's (ω, S/T) point, when its measurement is complete and stable.
    pub record: Result<Record, String>,
    /// The run's output directory.
    pub out: PathBuf,
}

/// Run (or measure again) every config; returns the table rows and points.
pub fn sweep(
    configs: &[PathBuf],
    out_root: &Path,
    measure_only: bool,
    dataset: Option<&Path>,
    g: &Global,
) -> Result<Vec<Swept>> {
    let mut runs = Vec::new();
    for (k, c) in configs.iter().enumerate() {
        let stem = c
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .with_context(|| format!("{} has no file name", c.display()))?;
        let out = out_root.join(&stem);
        g.info(format!("[{}/{}] {}", k + 1, configs.len(), c.display()));
        let cfg = sim::load_config(c)?;
        let ExperimentConfig::ShearBox(spec) = cfg.experiment else {
            bail!(
                "{} is not a shear-box config (kind = \"shear_box\")",
                c.display()
            );
        };
        let summary = if measure_only {
            sim::shear_box::remeasure(&cfg, &spec, c, &stem, &out, dataset, g)?
        } else {
            match sim::run_file(c, Some(&out), dataset, g)? {
                Outcome::ShearBox(s) => *s,
                Outcome::Uniaxial(_) => unreachable!("checked above"),
            }
        };
        runs.push(Swept {
            run: dem_run(&stem, &cfg, &summary),
            record: sim::shear_box::dataset_record(&summary, &stem),
            out,
        });
    }
    Ok(runs)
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
/// `dir/measure_series_<id>.csv`.
pub fn copy_topviews(swept: &[Swept], dir: &Path) -> Result<()> {
    for s in swept {
        let p = s.out.join("topview.svg");
        let svg =
            std::fs::read_to_string(&p).with_context(|| format!("cannot read {}", p.display()))?;
        write_string_atomic(&dir.join(format!("topview_{}.svg", s.run.id)), &svg)?;
        for (name, to) in [
            (
                "topview_longer.svg",
                format!("topview_longer_{}.svg", s.run.id),
            ),
            (
                "measure_series.csv",
                format!("measure_series_{}.csv", s.run.id),
            ),
        ] {
            let p = s.out.join(name);
            if p.exists() {
                let text = std::fs::read_to_string(&p)
                    .with_context(|| format!("cannot read {}", p.display()))?;
                write_string_atomic(&dir.join(to), &text)?;
            }
        }
    }
    Ok(())
}

/// Run `riedel sweep`.
pub fn run(a: SweepArgs, g: Global) -> Result<()> {
    anyhow::ensure!(
        a.poisson.is_finite() && a.poisson > -1.0 && a.poisson < 0.5,
        "--poisson = {} must be in (-1, 0.5)",
        a.poisson
    );
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = a.threads {
            anyhow::ensure!(n >= 1, "--threads = 0 must be >= 1");
            b = b.num_threads(n);
        }
        b.build().context("cannot start the thread pool")?
    };
    let dataset = (!a.no_dataset).then_some(a.dataset.as_path());
    let swept = pool.install(|| sweep(&a.configs, &a.out_root, a.measure_only, dataset, &g))?;
    copy_topviews(&swept, &a.reports.join("dem_standard"))?;
    let runs: Vec<DemRun> = swept.into_iter().map(|s| s.run).collect();
    let table2 = super::data::load_one(Path::new(super::data::TABLE2))?;
    write_tables(&runs, &table2, a.poisson, &a.reports)?;
    g.info(format!(
        "{} runs → {}/table2_dem_vs_paper.csv, fig7_twist_vs_kratio.svg",
        runs.len(),
        a.reports.display()
    ));
    Ok(())
}
