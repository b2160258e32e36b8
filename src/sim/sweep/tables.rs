//! The tables and figures of a sweep: `table2_dem_vs_paper.csv` (one row per config, the mean
//! over its realizations beside the paper's Table 2), `realizations.csv` (one row per run),
//! Figure 7, Figure 8-a, the resolution table and figure when a configuration was run at
//! several resolutions, each run's top views and record; and the configs' dataset rows.

use std::path::Path;

use anyhow::{Context, Result, bail};

use super::{RunRecord, Swept, config_record, record_path};
use crate::dataset::EchelonSet;
use crate::io::write_string_atomic;
use crate::report::dem::{
    DemRun, aggregate_realizations, compare_with_table2, fig7_points, table2_id,
};
use crate::report::fig7::fig7_svg;
use crate::report::fig8a::{Fig8aPoint, Fig8aSet, fig8a_svg, table2_points};
use crate::report::resolution::resolution_svg;
use crate::sim::{Log, csv_table_bytes};

/// Write `table2_dem_vs_paper.csv`, `fig7_points.csv` and `fig7_twist_vs_kratio.svg` into
/// `reports`.
pub fn write_tables(runs: &[DemRun], table2: &EchelonSet, nu: f64, reports: &Path) -> Result<()> {
    let rows = compare_with_table2(runs, table2);
    write_string_atomic(
        &reports.join("table2_dem_vs_paper.csv"),
        &String::from_utf8(csv_table_bytes(rows.iter())?)?,
    )?;
    let pts = fig7_points(runs, table2, nu);
    write_string_atomic(
        &reports.join("fig7_points.csv"),
        &String::from_utf8(csv_table_bytes(pts.iter())?)?,
    )?;
    write_string_atomic(
        &reports.join("fig7_twist_vs_kratio.svg"),
        &fig7_svg(&pts, nu)?,
    )?;
    Ok(())
}

/// Copy each run's `topview.svg` to `dir/topview_<id>.svg`, and its `topview_longer.svg` and
/// `measure_series.csv` (when there) to `dir/topview_longer_<id>.svg` and
/// `dir/measure_series_<id>.csv` (`/` in the id becomes `_`), and write its record
/// `dir/run_<id>.json` ([`RunRecord`]). A run taken from its record (no run folder) keeps the
/// copies already in `dir`.
pub fn copy_topviews(swept: &[Swept], dir: &Path) -> Result<()> {
    for s in swept {
        let name = s.plan.id.replace('/', "_");
        for (file, to, required) in [
            ("topview.svg", format!("topview_{name}.svg"), true),
            (
                "topview_longer.svg",
                format!("topview_longer_{name}.svg"),
                false,
            ),
            (
                "measure_series.csv",
                format!("measure_series_{name}.csv"),
                false,
            ),
        ] {
            let from_run = s.plan.out.join(file);
            let kept = dir.join(&to);
            let p = if from_run.exists() { from_run } else { kept };
            if p.exists() {
                let text = std::fs::read_to_string(&p)
                    .with_context(|| format!("cannot read {}", p.display()))?;
                write_string_atomic(&dir.join(&to), &text)?;
            } else if required {
                bail!(
                    "cannot read {}: no such file",
                    s.plan.out.join(file).display()
                );
            }
        }
        // The wall time is the host's, not the run's: not kept, so that a record is the same
        // bytes wherever the run was made (a Slurm array and a local sweep).
        let rec = RunRecord {
            run_sha256: super::super::shear_box::run_sha256(&s.plan.config, s.plan.seed)?,
            run: DemRun {
                wall_s: 0.0,
                ..s.run.clone()
            },
        };
        write_string_atomic(
            &record_path(dir, &s.plan.id),
            &(serde_json::to_string_pretty(&rec)? + "\n"),
        )?;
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
    g: &dyn Log,
) -> Result<Vec<DemRun>> {
    let runs: Vec<DemRun> = swept.iter().map(|s| s.run.clone()).collect();
    let means = aggregate_realizations(&runs);
    let table2 = crate::dataset::table2(); // built in: a sweep runs from any folder
    write_tables(&means, &table2, nu, reports)?;
    let mut pts = table2_points(&table2);
    pts.extend(means.iter().filter_map(|m| {
        Some(Fig8aPoint {
            id: m.id.clone(),
            set: Fig8aSet::FirstGeneration,
            mode: m.mode,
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
            mode: m.mode,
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
        &String::from_utf8(csv_table_bytes(pts.iter())?)?,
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
            &String::from_utf8(csv_table_bytes(compare_with_table2(&runs, &table2).iter())?)?,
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
        // the ladder: every run against d/T, the trends and their extrapolation (issue 23)
        let trends = crate::report::ladder::trends(&runs, 1);
        write_string_atomic(
            &reports.join("ladder_trends.csv"),
            &String::from_utf8(csv_table_bytes(trends.iter())?)?,
        )?;
        write_string_atomic(
            &reports.join("ladder.svg"),
            &crate::report::ladder::ladder_svg(
                &runs,
                &trends,
                "The resolution ladder: ω and S/T against d/T, every realization, the trend and its extrapolation to d/T → 0",
            )?,
        )?;
        let rows: Vec<DemRun> = by_res.into_iter().cloned().collect();
        write_string_atomic(
            &reports.join("resolution.csv"),
            &String::from_utf8(csv_table_bytes(compare_with_table2(&rows, &table2).iter())?)?,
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
                    super::super::shear_box::upsert_dataset(path, rec)?;
                    g.info(&format!("{}: point added to {}", m.id, path.display()));
                }
                Err(why) => {
                    let stale = super::super::shear_box::remove_dataset_row(
                        path,
                        &m.id,
                        super::super::shear_box::DEM_SOURCE,
                    )?;
                    g.info(&format!(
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
