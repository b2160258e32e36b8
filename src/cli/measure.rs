//! `riedel measure`: measure ω and S again on a finished shear-box run (its `cracks.csv` and
//! `summary.json`), with other options or at another offset, or on a crack file from Yade.
//!
//! ```text
//! riedel measure sims/out/table2/PSS_Tref --at-offset-m 0.5 --link-m 12
//! riedel measure --yade cracks_box.txt --top-z-m 100 --thickness-m 100 --out sims/out/yade_box
//! ```
//! Writes `measure.json` (the measurement, its stability check) and `topview.svg` into the run's
//! `measure/` subfolder (so that the run's own `topview.svg` and series stay as the run wrote
//! them), or into `--out`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;

use super::Global;
use crate::dem::CrackEvent;
use crate::dem::experiment::shear_box;
use crate::dem::measure::{BoxExtent, Layer, MeasureMethod, MeasureOptions};
use crate::io::write_string_atomic;
use crate::report::topview::{TopView, topview_svg};

/// Arguments of `riedel measure`.
#[derive(Debug, Args)]
pub struct MeasureArgs {
    /// A shear-box run's output directory (with summary.json and cracks.csv).
    pub run: Option<PathBuf>,
    /// A Yade crack file (`cracks_*.txt`) instead of a run directory.
    #[arg(long, conflicts_with = "run")]
    pub yade: Option<PathBuf>,
    /// Top surface of the layer, for --yade [m].
    #[arg(long)]
    pub top_z_m: Option<f64>,
    /// Layer thickness T, for --yade [m].
    #[arg(long)]
    pub thickness_m: Option<f64>,
    /// --yade: measure the cracks of Yade iterations up to N (the file's `iter` column).
    #[arg(long, requires = "yade", conflicts_with = "drive_start_iter")]
    pub until_iter: Option<u64>,
    /// --yade: iteration at which the drive started; with --speed-m-s and --at-offset-m, the
    /// cracks up to that offset are measured.
    #[arg(long, requires_all = ["yade", "speed_m_s", "at_offset_m"])]
    pub drive_start_iter: Option<u64>,
    /// --yade: boundary speed of each half v [m/s] (the offset is 2·v·t).
    #[arg(long, requires = "drive_start_iter")]
    pub speed_m_s: Option<f64>,
    /// --yade: Yade's time step [s] (default: the file's time/iter, which must agree on every
    /// row).
    #[arg(long, requires = "drive_start_iter")]
    pub dt_s: Option<f64>,
    /// --yade: the axis the fault runs along in the file's frame (riedel's is y, with the
    /// fault plane x = 0); x rotates the cracks by +90° about z into riedel's frame.
    #[arg(long, value_enum, default_value_t = FaultAxis::Y)]
    pub fault_axis: FaultAxis,
    /// --yade: x of a point of the fault plane in the file's frame [m] (subtracted first).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub origin_x_m: f64,
    /// --yade: y of a point of the fault plane in the file's frame [m].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub origin_y_m: f64,
    /// --yade: the box in riedel's frame, `XMIN,XMAX,YMIN,YMAX` [m] (default: the cracks'
    /// extent); the wall margins are taken from it.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub box_m: Option<Vec<f64>>,
    /// Measure the cracks formed up to this offset [m] (run directories; default: the run's own).
    #[arg(long)]
    pub at_offset_m: Option<f64>,
    /// A TOML file holding a `[measure]` table (default: the options in the run's summary).
    #[arg(long)]
    pub options: Option<PathBuf>,
    /// The method (overrides the options): `spectral`, `dbscan` or `segments`.
    #[arg(long, value_parser = parse_method)]
    pub method: Option<MeasureMethod>,
    /// DBSCAN link distance [m] (overrides the options).
    #[arg(long)]
    pub link_m: Option<f64>,
    /// DBSCAN core threshold [-] (overrides the options).
    #[arg(long)]
    pub min_points: Option<usize>,
    /// Top-slab depth [m] (overrides the options).
    #[arg(long)]
    pub slab_m: Option<f64>,
    /// Output directory (default: RUN/measure/, or the Yade file's directory).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the fitted fractures as maps for `riedel traces` (box frame, metres):
    /// `fractures.geojson` (kept) and `fractures_longer.geojson` (those S is measured on).
    #[arg(long)]
    pub geojson: bool,
    /// Run directories: also measure at every offset of the run's progress.csv and follow the
    /// fractures through them (writes measure_series.csv, fracture_tracks.csv,
    /// longer_set.json and topview_longer.svg).
    #[arg(long)]
    pub series: bool,
    /// Print the measurement as JSON on stdout (what measure.json holds) instead of one line.
    #[arg(long)]
    pub json: bool,
    /// With --series: draw topview_longer.svg at the series offset nearest this one [m]
    /// (default: where the longer set is taken).
    #[arg(long, requires = "series")]
    pub tracked_at_offset_m: Option<f64>,
}

/// The axis a Yade box's fault runs along.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FaultAxis {
    /// Along y, plane x = 0 (riedel's frame).
    Y,
    /// Along x.
    X,
}

/// Move the cracks of a file into riedel's frame: shift by the origin, then (fault along x)
/// rotate by +90° about z, (x, y) → (−y, x), which keeps the sense of shear.
pub fn to_riedel_frame(cracks: &mut [CrackEvent], axis: FaultAxis, origin: [f64; 2]) {
    for c in cracks {
        let (x, y) = (c.x_m - origin[0], c.y_m - origin[1]);
        match axis {
            FaultAxis::Y => (c.x_m, c.y_m) = (x, y),
            FaultAxis::X => {
                (c.x_m, c.y_m) = (-y, x);
                (c.nx, c.ny) = (-c.ny, c.nx);
            }
        }
    }
}

/// The time step of a Yade crack file: time/iter, which must agree on every row (a run at a
/// constant dt) to a relative 10⁻⁹ [s].
pub fn yade_dt_s(cracks: &[CrackEvent], file: &str) -> Result<f64> {
    let mut dt: Option<f64> = None;
    for c in cracks.iter().filter(|c| c.step > 0) {
        let d = c.time_s / c.step as f64;
        match dt {
            None => dt = Some(d),
            Some(d0) if ((d - d0) / d0).abs() > 1e-9 => bail!(
                "{file}: time/iter is {d0:e} s on one row and {d:e} s at iter {} (the time step changed): give --dt-s",
                c.step
            ),
            _ => {}
        }
    }
    dt.with_context(|| {
        format!("{file}: no row with iter > 0 to take the time step from: give --dt-s")
    })
}

/// `--method`: the `[measure]` table's spelling of a method.
fn parse_method(s: &str) -> std::result::Result<MeasureMethod, String> {
    match s {
        "spectral" => Ok(MeasureMethod::Spectral),
        "dbscan" => Ok(MeasureMethod::Dbscan),
        "segments" => Ok(MeasureMethod::Segments),
        _ => Err(format!(
            "unknown method `{s}`: expected spectral, dbscan or segments"
        )),
    }
}

/// The `[measure]` table's spelling of `m`.
fn method_name(m: MeasureMethod) -> &'static str {
    match m {
        MeasureMethod::Spectral => "spectral",
        MeasureMethod::Dbscan => "dbscan",
        MeasureMethod::Segments => "segments",
    }
}

fn options(a: &MeasureArgs, from_run: Option<MeasureOptions>) -> Result<MeasureOptions> {
    #[derive(serde::Deserialize)]
    struct File {
        #[serde(default)]
        measure: MeasureOptions,
    }
    let mut o = match &a.options {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            // a whole sim config, or a file with only a [measure] table
            let v: toml::Table =
                toml::from_str(&text).with_context(|| format!("{} is not TOML", p.display()))?;
            let m = v
                .get("measure")
                .cloned()
                .unwrap_or(toml::Value::Table(Default::default()));
            let f: File = toml::Value::Table(toml::Table::from_iter([("measure".to_string(), m)]))
                .try_into()
                .with_context(|| format!("{}: [measure]", p.display()))?;
            f.measure
        }
        None => from_run.unwrap_or_default(),
    };
    if let Some(m) = a.method {
        o.method = m;
    }
    if let Some(l) = a.link_m {
        o.link_m = Some(l);
    }
    if let Some(n) = a.min_points {
        o.min_points = n;
    }
    if let Some(s) = a.slab_m {
        o.slab_m = Some(s);
    }
    o.validate()?;
    if o.method != MeasureMethod::Dbscan {
        for (given, flag) in [
            (a.link_m.is_some(), "--link-m"),
            (a.min_points.is_some(), "--min-points"),
        ] {
            if given {
                eprintln!(
                    "riedel: warning: {flag} is a DBSCAN setting; the method here is `{}`, which ignores it (give --method dbscan to use it)",
                    method_name(o.method)
                );
            }
        }
    }
    Ok(o)
}

fn num(v: &serde_json::Value, path: &[&str], file: &Path) -> Result<f64> {
    let mut x = v;
    for p in path {
        x = x
            .get(p)
            .with_context(|| format!("{}: no field {}", file.display(), path.join(".")))?;
    }
    x.as_f64()
        .with_context(|| format!("{}: {} is not a number", file.display(), path.join(".")))
}

/// Run `riedel measure`: the files it writes replace their old versions together (an update
/// of the folder's `measure` set: files it does not write again stay).
pub fn run(a: MeasureArgs, g: Global) -> Result<()> {
    let out = match (&a.out, &a.run, &a.yade) {
        (Some(o), _, _) => o.clone(),
        (None, Some(r), _) => r.join("measure"),
        (None, None, Some(y)) => crate::io::parent_dir(y).to_path_buf(),
        _ => bail!("give a run directory or --yade FILE"),
    };
    let set = crate::io::OutputSet::begin_update("measure", &[&out])?;
    run_in(a, g)?;
    set.commit(serde_json::Value::Null)?;
    Ok(())
}

/// What a measurement produced: the cracks drawn, the layer, the measurement, the box drawn
/// (lower and upper corners in x and y) and the output folder.
type Measured = (
    Vec<CrackEvent>,
    Layer,
    crate::dem::experiment::shear_box::RunMeasurement,
    ([f64; 2], [f64; 2]),
    PathBuf,
);

fn run_in(a: MeasureArgs, g: Global) -> Result<()> {
    let m = match &a.yade {
        Some(y) => measure_yade(&a, y, g)?,
        None => measure_run_dir(&a, g)?,
    };
    write_measurement(&a, m)
}

/// Measure a Yade crack file: moved into riedel's frame, cut by iteration or offset.
fn measure_yade(a: &MeasureArgs, y: &Path, g: Global) -> Result<Measured> {
    let (Some(top), Some(t)) = (a.top_z_m, a.thickness_m) else {
        bail!("--yade needs --top-z-m and --thickness-m");
    };
    let name = y.display().to_string();
    let text = std::fs::read_to_string(y).with_context(|| format!("cannot read {name}"))?;
    let mut cracks = crate::dem::yade::parse_yade_cracks(&text, &name)?;
    if cracks.is_empty() {
        bail!("{name}: the crack file holds no crack: nothing to measure");
    }
    to_riedel_frame(&mut cracks, a.fault_axis, [a.origin_x_m, a.origin_y_m]);
    let n_file = cracks.len();
    // Which cracks: up to an iteration, up to an offset, or all.
    let (drive_start, speed, at) = match (a.until_iter, a.drive_start_iter) {
        (Some(n), _) => {
            cracks.retain(|c| c.step <= n);
            g.info(format!(
                "{name}: {} of {n_file} cracks at iterations up to {n}",
                cracks.len()
            ));
            (f64::MIN, 1.0, f64::INFINITY)
        }
        (None, Some(i0)) => {
            let v = a.speed_m_s.expect("required by clap");
            let at = a.at_offset_m.expect("required by clap");
            if !(v.is_finite() && v > 0.0) {
                bail!("--speed-m-s = {v} must be a speed > 0 [m/s]");
            }
            if !(at.is_finite() && at > 0.0) {
                bail!("--at-offset-m = {at} must be an offset > 0 [m]");
            }
            let dt = match a.dt_s {
                Some(d) if d.is_finite() && d > 0.0 => d,
                Some(d) => bail!("--dt-s = {d} must be a time step > 0 [s]"),
                None => yade_dt_s(&cracks, &name)?,
            };
            let t0 = i0 as f64 * dt;
            let n = shear_box::cracks_until(&cracks, t0, v, at).len();
            g.info(format!(
                "{name}: {n} of {n_file} cracks up to offset {at} m (drive from iteration {i0}, dt {dt:e} s, v {v} m/s)"
            ));
            (t0, v, at)
        }
        (None, None) => {
            g.info(format!(
                "{name}: all {n_file} cracks used (no --until-iter or --drive-start-iter)"
            ));
            (f64::MIN, 1.0, f64::INFINITY)
        }
    };
    if cracks.is_empty() {
        bail!("{name}: no crack up to the cut-off: nothing to measure");
    }
    let (lo, hi) = match &a.box_m {
        Some(b) => {
            if !(b.len() == 4 && b.iter().all(|v| v.is_finite()) && b[0] < b[1] && b[2] < b[3]) {
                bail!(
                    "--box-m = {}: must be XMIN,XMAX,YMIN,YMAX with XMIN < XMAX and YMIN < YMAX [m]",
                    b.iter()
                        .map(|v| v.to_string())
                        .collect::<Vec<_>>()
                        .join(",")
                );
            }
            ([b[0], b[2]], [b[1], b[3]])
        }
        // The file does not give the box: its walls are taken at the cracks' extent.
        None => extent(&cracks),
    };
    let layer = Layer::new(top, t).with_extent(BoxExtent {
        x_min_m: lo[0],
        x_max_m: hi[0],
        y_min_m: lo[1],
        y_max_m: hi[1],
    });
    let opts = options(&a, None)?;
    // Without an offset every crack kept is used (f64::MIN, not −∞: −∞ + ∞ is NaN and kept
    // no crack).
    let m = shear_box::measure_run(&cracks, layer, drive_start, speed, at, &opts)?;
    let cracks = shear_box::cracks_until(&cracks, drive_start, speed, at);
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| crate::io::parent_dir(y).to_path_buf());
    Ok((cracks, layer, m, (lo, hi), out))
}

/// Measure a finished run (its folder) again, and with `--series` at every offset.
fn measure_run_dir(a: &MeasureArgs, g: Global) -> Result<Measured> {
    let Some(dir) = &a.run else {
        bail!("give a run directory or --yade FILE");
    };
    let sp = dir.join("summary.json");
    let sum: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&sp).with_context(|| format!("cannot read {}", sp.display()))?,
    )
    .with_context(|| format!("{} is not JSON", sp.display()))?;
    let corner = |name: &str| -> Result<[f64; 2]> {
        let c = |k: usize| {
            sum["setup"][name][k]
                .as_f64()
                .with_context(|| format!("{}: setup.{name}[{k}] is not a number", sp.display()))
        };
        Ok([c(0)?, c(1)?])
    };
    let (lo, hi) = (corner("lower_m")?, corner("upper_m")?);
    let layer = Layer::new(
        num(&sum, &["setup", "top_z_m"], &sp)?,
        num(&sum, &["setup", "thickness_m"], &sp)?,
    )
    .with_extent(BoxExtent {
        x_min_m: lo[0],
        x_max_m: hi[0],
        y_min_m: lo[1],
        y_max_m: hi[1],
    });
    let start = num(&sum, &["result", "drive_start_s"], &sp)?;
    let speed = num(&sum, &["spec", "speed_m_s"], &sp)?;
    let reached = num(&sum, &["result", "offset_m"], &sp)?;
    let at = match a.at_offset_m {
        Some(o) => {
            // An offset outside the run measures nothing real: before the drive (≤ 0) no
            // crack of the experiment exists, past its end the field is the last one.
            if !(o.is_finite() && o > 0.0 && o <= reached * (1.0 + 1e-9)) {
                bail!(
                    "--at-offset-m = {o}: outside the run {} (offsets from 0 m, excluded, to {reached} m, the offset it reached)",
                    dir.display()
                );
            }
            o
        }
        None => num(&sum, &["measurement", "at_offset_m"], &sp)?,
    };
    let cracks = crate::sim::cracks_file::read(dir)?;
    let corner3 = |name: &str| -> Result<[f64; 3]> {
        let c = |k: usize| {
            sum["setup"][name][k]
                .as_f64()
                .with_context(|| format!("{}: setup.{name}[{k}] is not a number", sp.display()))
        };
        Ok([c(0)?, c(1)?, c(2)?])
    };
    let diameter = 2.0 * num(&sum, &["setup", "mean_radius_m"], &sp)?;
    crate::sim::cracks_file::check_in_box(
        dir,
        &cracks,
        corner3("lower_m")?,
        corner3("upper_m")?,
        2.0 * diameter,
    )?;
    if cracks.is_empty() {
        bail!(
            "{}: the run's crack table holds no crack (a header without rows): nothing to measure",
            dir.display()
        );
    }
    let opts = options(&a, None)?;
    let m = shear_box::measure_run(&cracks, layer, start, speed, at, &opts)?;
    if a.series {
        let out = a.out.clone().unwrap_or(dir.join("measure"));
        let offsets = crate::sim::shear_box::progress_offsets(dir)?;
        let series = shear_box::measure_series(&cracks, layer, start, speed, &offsets, &opts)?;
        let view = |k: usize| {
            TopView::of_box(
                (lo[0], hi[0]),
                (lo[1], hi[1]),
                layer.top_z_m,
                series.measurements[k].slab_m,
                layer.thickness_m,
            )
            .with_measured(series.measurements[k].region)
            .with_stability(m.stable)
        };
        let k = match a.tracked_at_offset_m {
            Some(o) => series
                .rows
                .iter()
                .enumerate()
                .min_by(|x, y| {
                    (x.1.offset_m - o)
                        .abs()
                        .total_cmp(&(y.1.offset_m - o).abs())
                })
                .map(|x| x.0),
            None => series.tracking.chosen_index(),
        };
        crate::sim::shear_box::write_series(
            &out,
            &crate::sim::shear_box::SeriesOutput {
                series: &series,
                cracks: &cracks,
                drive_start_s: start,
                speed_m_s: speed,
                thickness_m: layer.thickness_m,
                view: k.map(|k| (k, view(k))),
                prefix: "",
            },
        )?;
        g.info(crate::sim::shear_box::longer_line(
            series.tracking.summary(layer.thickness_m).as_ref(),
        ));
    }
    let early = shear_box::cracks_until(&cracks, start, speed, at);
    Ok((
        early,
        layer,
        m,
        (lo, hi),
        a.out.clone().unwrap_or(dir.join("measure")),
    ))
}

/// `measure.json`, `topview.svg` (and the GeoJSON maps) into the output folder, the result on
/// stdout.
fn write_measurement(a: &MeasureArgs, m: Measured) -> Result<()> {
    let (cracks, layer, meas, view, out) = m;
    write_string_atomic(
        &out.join("measure.json"),
        &(serde_json::to_string_pretty(&meas)? + "\n"),
    )?;
    let v = TopView::of_box(
        (view.0[0], view.1[0]),
        (view.0[1], view.1[1]),
        layer.top_z_m,
        meas.measurement.slab_m,
        layer.thickness_m,
    )
    .with_measured(meas.measurement.region)
    .with_stability(meas.stable);
    let title = if meas.at_offset_over_t.is_finite() {
        format!(
            "cracks up to offset {:.2} % of T, top slab",
            100.0 * meas.at_offset_over_t
        )
    } else {
        "cracks of the cut (no drive given), top slab".to_string()
    };
    write_string_atomic(
        &out.join("topview.svg"),
        &topview_svg(&cracks, &v, Some(&meas.measurement), &title)?,
    )?;
    if a.geojson {
        use crate::traces::dem::{Which, fractures_geojson};
        for (name, which) in [
            ("fractures.geojson", Which::Kept),
            ("fractures_longer.geojson", Which::Longer),
        ] {
            write_string_atomic(
                &out.join(name),
                &fractures_geojson(&meas.measurement.fractures, which, layer.thickness_m),
            )?;
        }
    }
    // The result on stdout (even with --quiet), as `fit` and `invert` print theirs.
    if a.json {
        crate::outln!("{}", serde_json::to_string_pretty(&meas)?)?;
    } else {
        crate::outln!("{}", crate::sim::shear_box::summary_line(&meas))?;
    }
    Ok(())
}

fn extent(cracks: &[CrackEvent]) -> ([f64; 2], [f64; 2]) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for c in cracks {
        lo[0] = lo[0].min(c.x_m);
        lo[1] = lo[1].min(c.y_m);
        hi[0] = hi[0].max(c.x_m);
        hi[1] = hi[1].max(c.y_m);
    }
    if !(lo[0] < hi[0] && lo[1] < hi[1]) {
        return ([-1.0, -1.0], [1.0, 1.0]);
    }
    (lo, hi)
}
