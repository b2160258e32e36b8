//! A shear-box run (`kind = "shear_box"`): `summary.json` (with ω, S and S/T), `progress.csv`,
//! `measure_series.csv`, `cracks.csv`, `topview.svg`, and the run's point added to a dataset;
//! a run measured again from its files.

use std::ops::ControlFlow;
use std::path::Path;

use anyhow::{Context, Result};
use serde::Serialize;

use super::checkpoint::{self, Checkpoint, Interrupted};
use super::log::{LogProgress, hms, step_bar};
use super::{
    LoadedPacking, RunClock, RunRequest, RunStats, SimConfig, build_sim, csv_bytes, csv_table_bytes,
};
use crate::dataset::{self, Material, Method, Record};
use crate::dem::experiment::shear_box::{
    self, LoopState, Progress, RunMeasurement, RunView, Series, ShearBoxResult, ShearBoxSetup,
    ShearBoxSpec,
};
use crate::dem::measure::track::LongerSetSummary;
use crate::dem::{CrackEvent, Sim};
use crate::io::{write_atomic, write_string_atomic};
use crate::report::topview::{Overlay, TopView, topview_overlay_svg, topview_svg};

/// `summary.json` of a shear-box run.
#[derive(Debug, Clone, Serialize)]
pub struct ShearBoxSummary {
    /// Size and cost of the run.
    #[serde(flatten)]
    pub stats: RunStats,
    /// The drive as configured.
    pub spec: ShearBoxSpec,
    /// The box as set up.
    pub setup: ShearBoxSetup,
    /// How the run ended.
    pub result: ShearBoxResult,
    /// ω, S and S/T of the first-generation surface fractures.
    pub measurement: RunMeasurement,
    /// The longer fractures followed through `measure_series.csv`'s offsets: the mature set's
    /// ω, S, S/T and where it was taken, the P-shear link; `None` when no offset had two
    /// longer fractures.
    pub longer_set: Option<LongerSetSummary>,
    /// SHA-256 of the config text, first 16 hex digits.
    pub config_sha256: String,
    /// Why the point was not added to the dataset, if it was not.
    pub dataset_note: Option<String>,
    /// The body the box stands for (its Π and the box's gravity), when it stands for one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub body: Option<super::body::BodySummary>,
}

/// Run a shear-box config: the summary, the progress rows, the crack events and the final state.
pub fn run_config(
    cfg: &SimConfig,
    spec: &ShearBoxSpec,
    config_name: &str,
    pk: LoadedPacking,
    mut observer: impl FnMut(&Sim, f64) -> ControlFlow<()>,
) -> Result<(ShearBoxSummary, Vec<Progress>, Vec<CrackEvent>, Sim)> {
    run_config_from(cfg, spec, config_name, pk, None, |v| {
        observer(v.sim, v.offset_m)
    })
}

/// [`run_config`] continuing from `resume` when given (a checkpoint of this run: the set-up is
/// made again from the config and the checkpoint's state put in place), with an observer that
/// sees the whole [`RunView`] (enough to write a checkpoint).
pub fn run_config_from(
    cfg: &SimConfig,
    spec: &ShearBoxSpec,
    config_name: &str,
    pk: LoadedPacking,
    resume: Option<Checkpoint>,
    mut observer: impl FnMut(&RunView) -> ControlFlow<()>,
) -> Result<(ShearBoxSummary, Vec<Progress>, Vec<CrackEvent>, Sim)> {
    let porosity = pk.packing.porosity();
    let mut sim = build_sim(cfg, pk.packing)?;
    let setup = shear_box::prepare(&mut sim, spec)?;
    let (mut cracks, mut progress, mut state, wall_before) = match resume {
        Some(c) => {
            sim.restore(c.sim)?;
            (c.cracks, c.progress, c.state, c.wall_s)
        }
        None => (Vec::new(), Vec::new(), LoopState::default(), 0.0),
    };
    let clock = RunClock::start();
    let result = shear_box::run_from(
        &mut sim,
        &setup,
        spec,
        &mut cracks,
        &mut progress,
        &mut state,
        &mut observer,
    )?;
    let mut stats = clock.stats(&sim, config_name, pk.origin, pk.generated, porosity);
    if wall_before > 0.0 {
        stats.wall_s += wall_before;
        stats.ns_per_bond_step = stats.wall_s * 1e9 / sim.bond_steps.max(1) as f64;
    }
    let measurement = shear_box::measure_run(
        &cracks,
        shear_box::layer_of(&setup),
        result.drive_start_s,
        spec.speed_m_s,
        spec.measure_offset_m().min(result.offset_m),
        &cfg.measure,
    )?;
    Ok((
        ShearBoxSummary {
            stats,
            spec: *spec,
            setup,
            result,
            measurement,
            longer_set: None,
            config_sha256: String::new(),
            dataset_note: None,
            body: cfg.body_summary()?,
        },
        progress,
        cracks,
        sim,
    ))
}

/// The `source` of the dataset rows of `riedel sim` runs.
pub const DEM_SOURCE: &str = "riedel_dem";

/// The dataset row of a run, or why there is none (a measurement without ω or S, or one that
/// moved by more than the tolerance across the stability check).
pub fn dataset_record(sum: &ShearBoxSummary, id: &str) -> Result<Record, String> {
    let m = &sum.measurement;
    let (Some(omega), Some(spacing)) = (m.measurement.omega_mean_deg, m.measurement.spacing_mean_m)
    else {
        return Err(format!(
            "no ω or S measured ({} fractures kept)",
            m.measurement.n_fractures
        ));
    };
    if !m.stable {
        return Err(format!(
            "unstable measurement: ω moved by {} and S by {} across the stability check (tolerance {})",
            fmt_rel(m.stability.omega_rel_spread),
            fmt_rel(m.stability.spacing_rel_spread),
            shear_box::STABILITY_TOLERANCE
        ));
    }
    let t = sum.setup.thickness_m;
    Ok(Record {
        id: id.to_string(),
        source: DEM_SOURCE.into(),
        material: Material::Dem,
        method: Method::Simulated,
        mode: sum.spec.mode,
        mode_angle: sum.spec.theta_deg.to_radians(),
        thickness: Some(t),
        spacing: Some(spacing),
        length_unit: Some("m".into()),
        s_over_t: spacing / t,
        omega: omega.abs().to_radians(),
        omega_sd: m.measurement.omega_sd_deg.map(f64::to_radians),
        s_over_t_sd: m.measurement.s_over_t_sd,
        note: format!(
            "config {} sha256 {}; {:.1} diameters across T; {} particles; measured at offset {:.3} T; {} fractures ({} +, {} −), {} spacings",
            sum.stats.config,
            sum.config_sha256,
            sum.setup.diameters_across_t,
            sum.stats.particles,
            m.at_offset_over_t,
            m.measurement.n_fractures,
            m.measurement.n_positive,
            m.measurement.n_negative,
            m.measurement.n_spacings
        ),
        context: run_context(sum),
    })
}

/// The dataset context of a run: its resolution, its box length over T, the body it stands for.
pub fn run_context(sum: &ShearBoxSummary) -> crate::dataset::Context {
    let t = sum.setup.thickness_m;
    crate::dataset::Context {
        diameters_across_t: Some(sum.setup.diameters_across_t),
        box_length_over_t: Some(sum.setup.length_m / t),
        body: sum.body.as_ref().map(|b| b.name.clone()),
        body_material: sum.body.as_ref().map(|b| b.material.clone()),
        pi_t: sum.body.as_ref().map(|b| b.pi_t),
        pi_c: sum.body.as_ref().map(|b| b.pi_c),
        body_thickness_m: sum.body.as_ref().map(|b| b.thickness_m),
        realizations: Some(1),
    }
}

fn fmt_rel(v: Option<f64>) -> String {
    v.map(|x| format!("{:.0} %", 100.0 * x))
        .unwrap_or_else(|| "n/a".into())
}

/// Replace the row of `rec.id` from the same source in the dataset file `path` (created when
/// absent) by `rec`; written atomically.
pub fn upsert_dataset(path: &Path, rec: Record) -> Result<()> {
    let (id, source) = (rec.id.clone(), rec.source.clone());
    set_dataset_row(path, &id, &source, Some(rec)).map(|_| ())
}

/// Remove the row of run `id` from source `source` in the dataset at `path` (a run measured
/// again without a usable point must not leave its earlier point behind); returns whether one
/// was there. A missing file is left missing.
pub fn remove_dataset_row(path: &Path, id: &str, source: &str) -> Result<bool> {
    if !crate::io::staged(path).exists() {
        return Ok(false);
    }
    set_dataset_row(path, id, source, None)
}

fn set_dataset_row(path: &Path, id: &str, source: &str, rec: Option<Record>) -> Result<bool> {
    let name = path.display().to_string();
    // Within an output set, the version this command already wrote.
    let current = crate::io::staged(path);
    let mut records = if current.exists() {
        let bytes = std::fs::read(&current)?;
        dataset::parse_csv(&bytes, &name)?.records
    } else {
        Vec::new()
    };
    let before = records.len();
    records.retain(|r| !(r.id == id && r.source == source));
    let removed = records.len() < before;
    if rec.is_none() && !removed {
        return Ok(false);
    }
    records.extend(rec);
    records.sort_by(|a, b| a.id.cmp(&b.id));
    write_string_atomic(path, &dataset::records_to_csv(&records))?;
    Ok(removed)
}

/// The top view of the cracks up to the measured offset, with the fitted fractures.
pub fn topview(sum: &ShearBoxSummary, cracks: &[CrackEvent], title: &str) -> Result<String> {
    let s = &sum.setup;
    let m = &sum.measurement;
    let early = shear_box::cracks_until(
        cracks,
        sum.result.drive_start_s,
        sum.spec.speed_m_s,
        m.at_offset_m,
    );
    let view = TopView::of_box(
        (s.lower_m[0], s.upper_m[0]),
        (s.lower_m[1], s.upper_m[1]),
        s.top_z_m,
        m.measurement.slab_m,
        s.thickness_m,
    )
    .with_measured(m.measurement.region)
    .with_stability(m.stable);
    Ok(topview_svg(&early, &view, Some(&m.measurement), title)?)
}

/// What [`write_series`] writes: a measured series of a run and where to draw it.
pub struct SeriesOutput<'a> {
    /// The series.
    pub series: &'a Series,
    /// The run's cracks.
    pub cracks: &'a [CrackEvent],
    /// When the drive started [s].
    pub drive_start_s: f64,
    /// The drive's speed [m/s].
    pub speed_m_s: f64,
    /// The layer's thickness T [m].
    pub thickness_m: f64,
    /// The offset index of the longer set's top view and its view (`None`: no top view, and a
    /// stale one is removed).
    pub view: Option<(usize, TopView)>,
    /// The start of the top view's title.
    pub prefix: &'a str,
}

/// The series' outputs in `out`: `measure_series.csv`, `fracture_tracks.csv`,
/// `longer_set.json` and `topview_longer.svg` at the offset of `o.view` (removed when stale
/// and there is none).
pub fn write_series(out: &Path, o: &SeriesOutput) -> Result<()> {
    let series = o.series;
    write_atomic(
        &out.join("measure_series.csv"),
        &csv_table_bytes(series.rows.iter())?,
    )?;
    write_atomic(
        &out.join("fracture_tracks.csv"),
        &csv_table_bytes(series.tracking.rows().iter())?,
    )?;
    let summary = series.tracking.summary(o.thickness_m);
    write_string_atomic(
        &out.join("longer_set.json"),
        &(serde_json::to_string_pretty(&summary)? + "\n"),
    )?;
    let longer_svg = out.join("topview_longer.svg");
    if let Some((k, view)) = &o.view {
        let sets = &series.tracking.offsets[*k];
        let state = match series.tracking.mature_index {
            Some(m) if m == *k => "the mature longer set",
            _ if summary
                .as_ref()
                .is_some_and(|l| l.at_offset_m == sets.offset_m) =>
            {
                "the longer set, not mature"
            }
            _ => "the tracked sets",
        };
        let title = format!(
            "{}{state} at offset {:.2} % of T",
            o.prefix,
            100.0 * sets.offset_over_t
        );
        let early = shear_box::cracks_until(o.cracks, o.drive_start_s, o.speed_m_s, sets.offset_m);
        write_string_atomic(
            &longer_svg,
            &topview_overlay_svg(&early, view, Overlay::Tracked(sets, o.thickness_m), &title)?,
        )?;
    } else if longer_svg.exists() {
        std::fs::remove_file(&longer_svg)
            .with_context(|| format!("cannot remove the stale {}", longer_svg.display()))?;
    }
    Ok(())
}

/// The offsets of a run's `progress.csv` after the drive started [m], read by the one strict
/// reader ([`crate::table`]).
pub fn progress_offsets(out: &Path) -> Result<Vec<f64>> {
    let pp = out.join("progress.csv");
    let bytes = std::fs::read(&pp).with_context(|| format!("cannot read {}", pp.display()))?;
    let t = crate::table::read(&bytes, &pp.display().to_string(), false)?;
    let c = t
        .col("offset_m")
        .with_context(|| format!("{}: no column `offset_m`", pp.display()))?;
    let mut offsets = Vec::with_capacity(t.rows.len());
    for row in &t.rows {
        offsets.push(t.number(row, c)?);
    }
    Ok(offsets.into_iter().filter(|o| *o > 0.0).collect())
}

/// First 16 hex digits of the SHA-256 of the config file.
pub fn config_sha256(config: &Path) -> Result<String> {
    run_sha256(config, None)
}

/// First 16 hex digits of the SHA-256 of the config file, with the packing generator's version
/// and the packing seed that overrides the file's (a realization of a sweep, `riedel sweep
/// --seeds`) appended to the text: a run made on another packing has another hash.
pub fn run_sha256(config: &Path, seed: Option<u64>) -> Result<String> {
    use sha2::Digest;
    let mut text = std::fs::read(config)
        .with_context(|| format!("cannot read config {}", config.display()))?;
    text.extend_from_slice(
        format!(
            "\n# packing generator v{}\n",
            crate::dem::packing::GENERATOR_VERSION
        )
        .as_bytes(),
    );
    if let Some(s) = seed {
        text.extend_from_slice(format!("\n# riedel sweep: packing seed = {s}\n").as_bytes());
    }
    let h = sha2::Sha256::digest(&text);
    Ok(h.iter().take(8).map(|b| format!("{b:02x}")).collect())
}

/// After the measurement: `measure_series.csv` (the measurement at each progress offset),
/// `topview.svg`, the dataset row (into `req.dataset`), and `summary.json`, in `req.out`.
pub fn finish(
    req: &RunRequest,
    summary: &mut ShearBoxSummary,
    cracks: &[CrackEvent],
    progress_offsets_m: &[f64],
) -> Result<()> {
    let (stem, out) = (req.stem, req.out);
    let offsets: Vec<f64> = progress_offsets_m
        .iter()
        .copied()
        .filter(|o| *o > 0.0)
        .collect();
    let series = shear_box::measure_series(
        cracks,
        summary.measurement.layer,
        summary.result.drive_start_s,
        summary.spec.speed_m_s,
        &offsets,
        &req.cfg.measure,
    )?;
    let title = format!(
        "{stem}: cracks up to offset {:.2} % of T, top slab",
        100.0 * summary.measurement.at_offset_over_t
    );
    write_string_atomic(&out.join("topview.svg"), &topview(summary, cracks, &title)?)?;
    summary.longer_set = series.tracking.summary(summary.setup.thickness_m);
    let s = &summary.setup;
    let view = series.tracking.chosen_index().map(|k| {
        (
            k,
            TopView::of_box(
                (s.lower_m[0], s.upper_m[0]),
                (s.lower_m[1], s.upper_m[1]),
                s.top_z_m,
                series.measurements[k].slab_m,
                s.thickness_m,
            )
            .with_measured(series.measurements[k].region)
            .with_stability(summary.measurement.stable),
        )
    });
    write_series(
        out,
        &SeriesOutput {
            series: &series,
            cracks,
            drive_start_s: summary.result.drive_start_s,
            speed_m_s: summary.spec.speed_m_s,
            thickness_m: s.thickness_m,
            view,
            prefix: &format!("{stem}: "),
        },
    )?;
    summary.dataset_note = None;
    if let Some(path) = req.dataset {
        add_point(req, summary, path)?;
    }
    write_string_atomic(
        &out.join("summary.json"),
        &(serde_json::to_string_pretty(&summary)? + "\n"),
    )?;
    req.log
        .info(&format!("{stem}: {}", summary_line(&summary.measurement)));
    req.log.info(&format!(
        "{stem}: {}",
        longer_line(summary.longer_set.as_ref())
    ));
    Ok(())
}

/// The run's point into the dataset at `path`, or (when the measurement gives none) its
/// earlier point removed and the reason kept in the summary.
fn add_point(req: &RunRequest, summary: &mut ShearBoxSummary, path: &Path) -> Result<()> {
    let stem = req.stem;
    match dataset_record(summary, stem) {
        Ok(rec) => {
            upsert_dataset(path, rec)?;
            req.log
                .info(&format!("{stem}: point added to {}", path.display()));
        }
        Err(why) => {
            let stale = remove_dataset_row(path, stem, DEM_SOURCE)?;
            req.log.info(&format!(
                "{stem}: point NOT added to {}{}: {why}",
                path.display(),
                if stale {
                    " (its earlier point removed)"
                } else {
                    ""
                }
            ));
            summary.dataset_note = Some(why);
        }
    }
    Ok(())
}

/// One line: ω, S/T, counts, stability.
pub fn summary_line(m: &RunMeasurement) -> String {
    let x = &m.measurement;
    let f = |v: Option<f64>, d: usize| {
        v.map(|x| format!("{x:.d$}"))
            .unwrap_or_else(|| "n/a".into())
    };
    // Without a drive (a Yade file cut by iteration, or not cut) there is no offset to print.
    let at = if m.at_offset_over_t.is_finite() {
        format!("offset {:.3} T", m.at_offset_over_t)
    } else {
        "no offset (no drive given: the cracks of the cut)".to_string()
    };
    format!(
        "{at}: ω = {} ± {}°, S = {} ± {} m, S/T = {} ± {}; {} fractures ({} +, {} −), {} spacings, {} cracks used; stability spread ω {} S {} → {}",
        f(x.omega_mean_deg, 1),
        f(x.omega_sd_deg, 1),
        f(x.spacing_mean_m, 1),
        f(x.spacing_sd_m, 1),
        f(x.s_over_t_mean, 2),
        f(x.s_over_t_sd, 2),
        x.n_fractures,
        x.n_positive,
        x.n_negative,
        x.n_spacings,
        x.n_cracks_used,
        f(m.stability.omega_rel_spread, 2),
        f(m.stability.spacing_rel_spread, 2),
        if m.stable { "stable" } else { "UNSTABLE" }
    )
}

/// What `summary.json` keeps of a run, read back for a new measurement.
#[derive(Debug, Clone, serde::Deserialize)]
struct StoredRun {
    #[serde(flatten)]
    stats: RunStats,
    spec: ShearBoxSpec,
    setup: ShearBoxSetup,
    result: ShearBoxResult,
}

/// Measure the finished run in `req.out` again (its `summary.json`, `cracks.csv` and
/// `progress.csv`) with the config's `[measure]` options and offset, and rewrite its
/// measurement outputs (they replace their old versions in the run's set together).
pub fn remeasure(req: &RunRequest, spec: &ShearBoxSpec) -> Result<ShearBoxSummary> {
    let ds_dir = req.dataset.map(crate::io::parent_dir);
    let mut targets = vec![req.out];
    targets.extend(ds_dir);
    let set = crate::io::OutputSet::begin_update("sim", &targets)?;
    let summary = remeasure_in(req, spec)?;
    set.commit(serde_json::json!({
        "config": req.config.display().to_string(),
        "seed": req.seed,
        "measured_again": true,
    }))?;
    Ok(summary)
}

fn remeasure_in(req: &RunRequest, spec: &ShearBoxSpec) -> Result<ShearBoxSummary> {
    let out = req.out;
    let sp = out.join("summary.json");
    let text =
        std::fs::read_to_string(&sp).with_context(|| format!("cannot read {}", sp.display()))?;
    let stored: StoredRun = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a shear-box summary", sp.display()))?;
    let same = ShearBoxSpec {
        measure_at_offset_m: spec.measure_at_offset_m,
        ..stored.spec
    };
    anyhow::ensure!(
        same == *spec,
        "{} was made with another drive than {} sets (run it again): {:?} vs {:?}",
        sp.display(),
        req.config.display(),
        stored.spec,
        spec
    );
    let cracks = super::cracks_file::read(out)?;
    let offsets = progress_offsets(out)?;
    let measurement = shear_box::measure_run(
        &cracks,
        shear_box::layer_of(&stored.setup),
        stored.result.drive_start_s,
        spec.speed_m_s,
        spec.measure_offset_m().min(stored.result.offset_m),
        &req.cfg.measure,
    )?;
    let mut summary = ShearBoxSummary {
        stats: stored.stats,
        spec: *spec,
        setup: stored.setup,
        result: stored.result,
        measurement,
        longer_set: None,
        config_sha256: run_sha256(req.config, req.seed)?,
        dataset_note: None,
        body: req.cfg.body_summary()?,
    };
    finish(req, &mut summary, &cracks, &offsets)?;
    Ok(summary)
}

/// The checkpoint a run continues from, by `req.policy` (`None`: from step 0). A corrupt
/// checkpoint is refused whatever the policy; one of another run is refused with `--resume`
/// and set aside (the run starts again) in a sweep.
fn checkpoint_to_resume(req: &RunRequest, run_hash: &str) -> Result<Option<Checkpoint>> {
    let (stem, out) = (req.stem, req.out);
    let ck_path = out.join(checkpoint::FILE);
    let resume = match req.policy.resume {
        checkpoint::Resume::No => {
            if ck_path.exists() {
                req.log.info(&format!(
                    "{stem}: {} is there but not used (--resume continues it); starting from step 0",
                    ck_path.display()
                ));
            }
            None
        }
        checkpoint::Resume::Required => {
            if !ck_path.exists() {
                anyhow::bail!(
                    "--resume: no checkpoint in {} (a run writes {} every --checkpoint-every-s seconds and on Ctrl-C)",
                    out.display(),
                    checkpoint::FILE
                );
            }
            Some(checkpoint::read(&ck_path, run_hash)?)
        }
        checkpoint::Resume::IfPresent if ck_path.exists() => {
            match checkpoint::read(&ck_path, run_hash) {
                Ok(c) => Some(c),
                // A corrupt checkpoint is never silently replaced: refused, and kept.
                Err(e) if e.downcast_ref::<checkpoint::Corrupt>().is_some() => return Err(e),
                Err(e) => {
                    req.log.info(&format!(
                        "{stem}: checkpoint not used ({e:#}); starting from step 0"
                    ));
                    None
                }
            }
        }
        checkpoint::Resume::IfPresent => None,
    };
    if let Some(c) = &resume {
        req.log.info(&format!(
            "{stem}: continuing from {} at step {} (offset {:.4} m)",
            ck_path.display(),
            c.sim.step,
            c.state.offset_m
        ));
    }
    Ok(resume)
}

/// The observer of a shear-box run's steps: the progress bar and the batch log's lines, the
/// VTK snapshots, the checkpoints (on time, every N steps, on a stop request), and the last
/// step's state. It stops the run on a stop request or a write error, which it keeps.
struct Stepper<'a> {
    req: &'a RunRequest<'a>,
    spec: &'a ShearBoxSpec,
    run_hash: String,
    stop: checkpoint::StopRequest,
    bar: Option<Option<indicatif::ProgressBar>>,
    lines: LogProgress,
    first_step: Option<u64>,
    last_ck: std::time::Instant,
    started: std::time::Instant,
    wall_before: f64,
    /// A write that failed (a VTK snapshot, a checkpoint).
    io_err: Option<anyhow::Error>,
    /// The step a stop request stopped the run at.
    interrupted_at: Option<u64>,
    /// The state after the last step, for the checkpoint written before the measurement.
    final_state: Option<Checkpoint>,
}

impl<'a> Stepper<'a> {
    fn new(
        req: &'a RunRequest<'a>,
        spec: &'a ShearBoxSpec,
        run_hash: String,
        wall_before: f64,
    ) -> Self {
        Stepper {
            req,
            spec,
            run_hash,
            stop: checkpoint::stop_request(),
            bar: None,
            lines: LogProgress::new(req.log),
            first_step: None,
            last_ck: std::time::Instant::now(),
            started: std::time::Instant::now(),
            wall_before,
            io_err: None,
            interrupted_at: None,
            final_state: None,
        }
    }

    fn total_steps(&self, dt: f64) -> u64 {
        let s = self.spec;
        s.settle_steps + (s.offset_m / (2.0 * s.speed_m_s * dt)).ceil() as u64
    }

    fn checkpoint(&self, v: &RunView) -> Checkpoint {
        Checkpoint {
            format: checkpoint::FORMAT,
            riedel_version: env!("CARGO_PKG_VERSION").to_string(),
            run_sha256: self.run_hash.clone(),
            sim: v.sim.state(),
            state: *v.state,
            cracks: v.cracks.to_vec(),
            progress: v.progress.to_vec(),
            wall_s: self.wall_before + self.started.elapsed().as_secs_f64(),
        }
    }

    fn show_progress(&mut self, v: &RunView) {
        let sim = v.sim;
        if self.bar.is_none() {
            self.bar = Some(step_bar(self.req.log, self.total_steps(sim.params.dt_s)));
        }
        if let Some(Some(b)) = &self.bar
            && sim.step % 50 == 0
        {
            b.set_position(sim.step);
            b.set_message(format!(
                "offset {:.3} m  cracks {} tensile / {} shear",
                v.offset_m, sim.cracks_tensile, sim.cracks_shear
            ));
        }
        let first = *self.first_step.get_or_insert(sim.step);
        if self.lines.due() {
            let total = self.total_steps(sim.params.dt_s);
            let done = sim.step.saturating_sub(first) as f64;
            let left = total.saturating_sub(sim.step) as f64;
            let elapsed = self.lines.elapsed_s();
            let eta = if done > 0.0 {
                elapsed * left / done
            } else {
                f64::NAN
            };
            self.req.log.info(&format!(
                "{}: step {}/{total} ({:.0} %), offset {:.4} of {:.4} m, cracks {} tensile / {} shear, elapsed {}, eta {}",
                self.req.stem,
                sim.step,
                100.0 * sim.step as f64 / total.max(1) as f64,
                v.offset_m,
                self.spec.offset_m,
                sim.cracks_tensile,
                sim.cracks_shear,
                hms(elapsed),
                hms(eta)
            ));
        }
    }

    fn observe(&mut self, v: &RunView) -> ControlFlow<()> {
        self.show_progress(v);
        let (cfg, out, policy) = (self.req.cfg, self.req.out, self.req.policy);
        if let Err(e) = super::periodic_vtk(cfg, out, v.sim) {
            self.io_err = Some(e.context("writing a VTK snapshot"));
            return ControlFlow::Break(());
        }
        let stop = self.stop.asked();
        let due = policy.every_steps.is_some_and(|n| v.sim.step % n == 0)
            || (policy.every_s > 0.0 && self.last_ck.elapsed().as_secs_f64() >= policy.every_s);
        if stop || due {
            if let Err(e) = checkpoint::write(out, &self.checkpoint(v)) {
                self.io_err = Some(e.context("writing a checkpoint"));
                return ControlFlow::Break(());
            }
            self.last_ck = std::time::Instant::now();
        }
        if stop {
            self.interrupted_at = Some(v.sim.step);
            return ControlFlow::Break(());
        }
        if v.state.offset_m >= self.spec.offset_m {
            self.final_state = Some(self.checkpoint(v));
        }
        ControlFlow::Continue(())
    }
}

/// Run `req` (a shear box driven by `spec` on the packing `pk`) and write its outputs into
/// `req.out`; add the point to `req.dataset` when given. Checkpoints follow `req.policy`
/// ([`super::checkpoint`]); Ctrl-C writes one and returns [`Interrupted`].
pub fn run_and_write(
    req: &RunRequest,
    spec: &ShearBoxSpec,
    pk: LoadedPacking,
) -> Result<ShearBoxSummary> {
    req.policy.validate()?;
    let (cfg, config, stem, out) = (req.cfg, req.config, req.stem, req.out);
    let run_hash = run_sha256(config, req.seed)?;
    let ck_path = out.join(checkpoint::FILE);
    let resume = checkpoint_to_resume(req, &run_hash)?;
    let wall_before = resume.as_ref().map_or(0.0, |c| c.wall_s);
    let mut stepper = Stepper::new(req, spec, run_hash, wall_before);
    let (mut summary, progress, cracks, sim) =
        run_config_from(cfg, spec, &config.display().to_string(), pk, resume, |v| {
            stepper.observe(v)
        })?;
    if let Some(Some(b)) = &stepper.bar {
        b.finish_and_clear();
    }
    if let Some(e) = stepper.io_err.take() {
        return Err(e);
    }
    if let Some(step) = stepper.interrupted_at {
        return Err(Interrupted {
            step,
            path: ck_path,
            config: config.display().to_string(),
            out: out.display().to_string(),
            signal: stepper.stop.signal(),
        }
        .into());
    }
    // Stepping is done; the measurement and the writing that follow take seconds to minutes.
    // A Ctrl-C or SIGTERM then still stops the run (130/143): the last step's checkpoint is on
    // disk first, so `--resume` (or the same sweep) measures without stepping again.
    if let Some(c) = &stepper.final_state {
        checkpoint::write(out, c).context("writing the checkpoint of the last step")?;
    }
    let _watch = checkpoint::StopWatch::start(
        stepper.stop,
        ck_path,
        config.display().to_string(),
        out.display().to_string(),
        summary.result.steps,
    );
    req.log.info(&format!(
        "{stem}: stepped to the end (step {}); measuring",
        summary.result.steps
    ));
    summary.config_sha256 = run_sha256(config, req.seed)?;
    write_stepped(req, &progress, &cracks, &sim)?;
    let offsets: Vec<f64> = progress.iter().map(|p| p.offset_m).collect();
    finish(req, &mut summary, &cracks, &offsets)?;
    let (s, r) = (&summary.stats, &summary.result);
    req.log.info(&format!(
        "{stem}: {} particles, {} bonds ({} cut by the notch), {} steps in {:.1} s ({:.1} ns per bond-step wall, {} threads)\n  offset {:.3} m = {:.2} % of T, cracks {} tensile / {} shear → {}",
        s.particles,
        s.bonds,
        summary.setup.notch_bonds_cut,
        s.steps,
        s.wall_s,
        s.ns_per_bond_step,
        s.threads,
        r.offset_m,
        100.0 * r.offset_m / summary.setup.thickness_m,
        r.cracks_tensile,
        r.cracks_shear,
        out.display()
    ));
    if let Some(n) = s.spheres_far_out.filter(|n| *n > 0) {
        req.log.warn(&format!(
            "{stem}: {n} sphere(s) found far outside the packing (fallen out through the base or flung off) and held still from then on (summary.json spheres_far_out); they touched nothing"
        ));
    }
    Ok(summary)
}

/// What the stepping produced, written before the measurement: `progress.csv` (every bit: a
/// run measured again reads its offsets back from it), the crack table(s), the final VTK.
fn write_stepped(
    req: &RunRequest,
    progress: &[Progress],
    cracks: &[CrackEvent],
    sim: &Sim,
) -> Result<()> {
    let (cfg, out) = (req.cfg, req.out);
    write_atomic(&out.join("progress.csv"), &csv_bytes(progress.iter())?)?;
    if super::cracks_file::write(out, cracks, cfg.output.cracks_parquet)? {
        req.log.info(&format!(
            "{}: {} cracks also in cracks.parquet",
            req.stem,
            cracks.len()
        ));
    }
    super::write_final_vtk(cfg, out, sim, cracks)
}

/// One line on the longer set: where it was taken, its ω, S/T, the P-shear link.
pub fn longer_line(l: Option<&LongerSetSummary>) -> String {
    let Some(l) = l else {
        return "longer set: no offset with two longer fractures before the field saturates".into();
    };
    let f = |v: Option<f64>, d: usize| {
        v.map(|x| format!("{x:.d$}"))
            .unwrap_or_else(|| "n/a".into())
    };
    format!(
        "longer set {} at offset {:.3} T: {} fractures, ω = {} ± {}°, S/T = {} ± {} (all: {}, S/T = {}); {}; P-shears link Riedels {}{}",
        if l.mature { "mature" } else { "NOT mature" },
        l.at_offset_over_t,
        l.longer.n,
        f(l.longer.omega_mean_deg, 1),
        f(l.longer.omega_sd_deg, 1),
        f(l.longer.s_over_t_mean, 2),
        f(l.longer.s_over_t_sd, 2),
        l.all.n,
        f(l.all.s_over_t_mean, 2),
        match (l.between_mean, l.between_arrested_fraction) {
            (None, _) => "no gap between longer fractures".to_string(),
            (Some(_), None) => "no fracture between successive longer ones".to_string(),
            (Some(b), Some(a)) => format!(
                "{b:.1} between successive longer ({:.0} % of them arrested)",
                100.0 * a
            ),
        },
        match l.p_link_offset_over_t {
            Some(o) => format!("from offset {o:.3} T"),
            None => format!(
                "nowhere in the series (a link at {} isolated offsets)",
                l.n_p_link_offsets
            ),
        },
        match l.saturated_from_offset_over_t {
            Some(o) => format!(
                "; the field is saturated from offset {o:.3} T (no offset from it on is used)"
            ),
            None => String::new(),
        }
    )
}
