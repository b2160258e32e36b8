//! `riedel sim CONFIG.toml [--out DIR] [--threads N]`: run a DEM experiment described by a TOML
//! file and write `summary.json`, `cracks.csv`, the experiment's own tables (`stress_strain.csv`
//! for a uniaxial test, `progress.csv`, `topview.svg` for a shear box) and optional VTK snapshots.
//!
//! The config (every key but `packing` and `experiment` has a default; unknown keys are errors).
//! A uniaxial test:
//!
//! ```toml
//! [material]            # the paper's Table 1 (see riedel::dem::Material)
//! young_modulus_pa = 15e9
//! [packing]             # exactly one of `file` (relative to the config) or `generate`
//! file = "packings/uniax_packing.csv"
//! # generate = { box_m = [0.05, 0.05, 0.1], mean_radius_m = 0.0022, radius_spread = 0.3, porosity = 0.42, seed = 1 }
//! [time]
//! dt_rule = "p_wave"    # p_wave: dt_factor·min(R)/√(E/ρ); critical: dt_factor·√(m/k); fixed: dt_s
//! dt_factor = 0.5
//! damping = 0.4
//! [experiment]
//! kind = "uniaxial"
//! loading = "compression"   # or "tension"
//! strain_rate_per_s = 0.5
//! [output]
//! record_every = 10     # rows of stress_strain.csv [steps]
//! vtk_every = 0         # VTK snapshots [steps], 0 = none
//! ```
//!
//! A shear box (see `sims/table2/*.toml` and [`crate::dem::experiment::shear_box`]):
//!
//! ```toml
//! [packing.shear_box]   # generated in the paper's proportions, or `file = …` centred on x = 0
//! thickness_k = 1.0     # T = k·T_ref, T_ref = 0.083·L, L = length_m (default 1204.8 m)
//! diameters_across_t = 10
//! [time]
//! gravity_m_s2 = [0.0, 0.0, -10.0]
//! [experiment]
//! kind = "shear_box"
//! mode = "transtension"     # pss | transtension | transpression
//! theta_deg = 20.0
//! offset_m = 1.0
//! ```
//!
//! Generated packings are cached in `sims/cache/` under the hash of their settings.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use serde::{Deserialize, Serialize};

use super::Global;
use crate::dem::experiment::shear_box::{BoxPackingSpec, ShearBoxSpec};
use crate::dem::experiment::uniaxial::UniaxialSpec;
use crate::dem::measure::MeasureOptions;
use crate::dem::packing::{self, GenerateReport, GenerateSpec, Packing};
use crate::dem::{CrackEvent, DemError, Material, Particles, Sim, SimParams, setup, vtk};
use crate::io::{OutputSet, write_now, write_string_atomic};

pub mod checkpoint;
pub mod cracks_file;
pub mod shear_box;
pub mod uniaxial;

/// Arguments of `riedel sim`.
#[derive(Debug, Args)]
pub struct SimArgs {
    /// The experiment's TOML file.
    pub config: PathBuf,
    /// Output directory (default: sims/out/<config name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Add a shear-box run's (ω, S/T) point to a dataset file (replacing the row of the same
    /// id): `--add-to-dataset=FILE`, or alone for datasets/dem_generated.csv, the file `riedel fit` and `riedel
    /// report` read. Without this flag no dataset is written.
    #[arg(long, value_name = "FILE", num_args = 0..=1, require_equals = true, default_missing_value = GENERATED_DATASET)]
    pub add_to_dataset: Option<PathBuf>,
    /// Old spelling of `--add-to-dataset FILE` (kept for one release).
    #[arg(long, hide = true, conflicts_with = "add_to_dataset")]
    pub dataset: Option<PathBuf>,
    /// Old flag: no dataset is written unless --add-to-dataset is given (kept for one release;
    /// does nothing).
    #[arg(long, hide = true)]
    pub no_dataset: bool,
    /// Continue a shear-box run from the checkpoint in its output folder (`checkpoint.bin`,
    /// written every --checkpoint-every-s and on Ctrl-C); it ends as the uninterrupted run would.
    #[arg(long)]
    pub resume: bool,
    /// Seconds of wall time between checkpoints of a shear-box run (0: none on time).
    #[arg(long, default_value_t = checkpoint::DEFAULT_EVERY_S)]
    pub checkpoint_every_s: f64,
    /// Also write a checkpoint every N steps.
    #[arg(long)]
    pub checkpoint_every_steps: Option<u64>,
}

/// Where simulated points go by default.
pub const GENERATED_DATASET: &str = "datasets/dem_generated.csv";

/// A whole `riedel sim` config file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimConfig {
    /// Material, Table 1 defaults.
    #[serde(default)]
    pub material: Material,
    /// Where the spheres come from.
    pub packing: PackingConfig,
    /// Time step, damping, gravity.
    #[serde(default)]
    pub time: TimeConfig,
    /// The experiment.
    pub experiment: ExperimentConfig,
    /// Output intervals.
    #[serde(default)]
    pub output: OutputConfig,
    /// Settings of the ω and S measurement (shear box only).
    #[serde(default)]
    pub measure: MeasureOptions,
}

/// `[packing]`: exactly one of `file`, `generate` or `shear_box`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PackingConfig {
    /// A packing CSV `x_m,y_m,z_m,radius_m`, relative to the config's directory.
    pub file: Option<PathBuf>,
    /// The generator's settings (a box spanning [0, L] on each axis).
    pub generate: Option<GenerateSpec>,
    /// A generated shear box in the paper's proportions, centred on the fault (x = 0, y = 0).
    pub shear_box: Option<BoxPackingSpec>,
}

/// How dt is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DtRule {
    /// dt = dt_factor·min(R)/√(E/ρ) (the Yade protocol's rule).
    PWave,
    /// dt = dt_factor·(critical step √(m/k)).
    Critical,
    /// dt = dt_s.
    Fixed,
}

/// `[time]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TimeConfig {
    /// Rule for dt. Default `p_wave`.
    pub dt_rule: DtRule,
    /// Factor of the rule [-]. Default 0.5.
    pub dt_factor: f64,
    /// dt for the `fixed` rule [s].
    pub dt_s: Option<f64>,
    /// Cundall damping λ [-]. Default 0.4.
    pub damping: f64,
    /// Gravity [m/s²]. Default (0, 0, 0).
    pub gravity_m_s2: [f64; 3],
    /// Verlet skin in mean radii [-]. Default 0.3.
    pub skin_radii: f64,
    /// Largest dt as a fraction of the critical step [-]. Default 1.
    pub max_dt_fraction: f64,
}

impl Default for TimeConfig {
    fn default() -> Self {
        TimeConfig {
            dt_rule: DtRule::PWave,
            dt_factor: 0.5,
            dt_s: None,
            damping: 0.4,
            gravity_m_s2: [0.0; 3],
            skin_radii: 0.3,
            max_dt_fraction: 1.0,
        }
    }
}

/// `[experiment]`: the experiment, chosen by its `kind` key; the other keys are the driver's own
/// settings ([`UniaxialSpec`], [`ShearBoxSpec`]), unknown keys are errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ExperimentConfig {
    /// Uniaxial compression or direct tension of a prism along z.
    Uniaxial(UniaxialSpec),
    /// The paper's shear box (Section 2.2).
    ShearBox(ShearBoxSpec),
}

impl ExperimentConfig {
    /// Check the driver's settings.
    pub fn validate(&self) -> Result<(), DemError> {
        match self {
            ExperimentConfig::Uniaxial(u) => u.validate(),
            ExperimentConfig::ShearBox(s) => s.validate(),
        }
    }
}

/// `[output]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// A row of `stress_strain.csv` every this many steps [steps]. Default 10.
    pub record_every: u64,
    /// A VTK snapshot every this many steps, 0 = only the final one if `vtk_final` [steps].
    pub vtk_every: u64,
    /// Write a final VTK snapshot. Default false.
    pub vtk_final: bool,
    /// `cracks.parquet` beside `cracks.csv`: `auto` (≥ 100 000 cracks, the default),
    /// `always` or `never`.
    pub cracks_parquet: cracks_file::CracksParquet,
}

impl Default for OutputConfig {
    fn default() -> Self {
        OutputConfig {
            record_every: 10,
            vtk_every: 0,
            vtk_final: false,
            cracks_parquet: cracks_file::CracksParquet::Auto,
        }
    }
}

impl SimConfig {
    /// Parse TOML text (unknown keys are errors) and validate it.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let cfg: SimConfig = toml::from_str(text).context("invalid config")?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Check everything that can be checked before any work.
    pub fn validate(&self) -> Result<(), DemError> {
        self.material.validate()?;
        let pk = &self.packing;
        let given = [
            pk.file.is_some(),
            pk.generate.is_some(),
            pk.shear_box.is_some(),
        ];
        match given.iter().filter(|g| **g).count() {
            1 => {}
            0 => {
                return Err(DemError::invalid(
                    "packing",
                    "empty",
                    "must give `file`, `generate` or `shear_box`",
                ));
            }
            _ => {
                return Err(DemError::invalid(
                    "packing",
                    "several sources",
                    "must give only one of `file`, `generate` or `shear_box`",
                ));
            }
        }
        if let Some(g) = &pk.generate {
            g.validate()?;
        }
        if let Some(b) = &pk.shear_box {
            b.generate_spec()?;
        }
        let t = &self.time;
        crate::dem::error::positive("time.dt_factor", t.dt_factor)?;
        crate::dem::error::positive("time.skin_radii", t.skin_radii)?;
        match (t.dt_rule, t.dt_s) {
            (DtRule::Fixed, None) => {
                return Err(DemError::invalid(
                    "time.dt_s",
                    "missing",
                    "is required by dt_rule = \"fixed\"",
                ));
            }
            (DtRule::Fixed, Some(dt)) => crate::dem::error::positive("time.dt_s", dt)?,
            (_, Some(dt)) => {
                return Err(DemError::invalid(
                    "time.dt_s",
                    dt,
                    "is only used with dt_rule = \"fixed\"",
                ));
            }
            _ => {}
        }
        let p = SimParams {
            dt_s: 1.0,
            damping: t.damping,
            gravity_m_s2: t.gravity_m_s2,
            max_dt_fraction: t.max_dt_fraction,
            ..SimParams::default()
        };
        p.validate()?;
        self.experiment.validate()?;
        self.measure.validate()?;
        if self.output.record_every == 0 {
            return Err(DemError::invalid("output.record_every", 0, "must be >= 1"));
        }
        Ok(())
    }
}

impl SimConfig {
    /// The same config on another generated packing: `seed` replaces the seed of
    /// `[packing.shear_box]` or `[packing.generate]` (a realization). A packing file has no seed
    /// to replace: that is an error.
    pub fn with_seed(&self, seed: u64) -> Result<SimConfig, DemError> {
        let mut c = self.clone();
        if let Some(b) = c.packing.shear_box.as_mut() {
            b.seed = seed;
        } else if let Some(g) = c.packing.generate.as_mut() {
            g.seed = seed;
        } else {
            return Err(DemError::invalid(
                "packing.file",
                "a packing file",
                "has no seed: realizations (--seeds) need a generated packing",
            ));
        }
        Ok(c)
    }
}

/// Read, parse and validate a config file.
pub fn load_config(path: &Path) -> Result<SimConfig> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read config {}", path.display()))?;
    SimConfig::from_toml_str(&text).with_context(|| format!("config {}", path.display()))
}

/// A packing with where it came from.
#[derive(Debug, Clone)]
pub struct LoadedPacking {
    /// The spheres.
    pub packing: Packing,
    /// Its origin, for the summary.
    pub origin: String,
    /// The generator's report, for generated packings.
    pub generated: Option<GenerateReport>,
}

/// The packing of a config. A packing file is relative to `base`; a generated one is cached in
/// `cache` (when given) under the hash of its settings and of
/// [`packing::GENERATOR_VERSION`], so that a new generator never reuses an old packing.
pub fn load_packing(cfg: &SimConfig, base: &Path, cache: Option<&Path>) -> Result<LoadedPacking> {
    load_packing_with(cfg, base, cache, &packing::Schedule::default(), &mut |_| {})
}

/// [`load_packing`] with the generator's schedule (the cache is used only with the default
/// one), calling `progress` at the end of each stage of the generator when the packing is
/// generated (not when it is read from a file or from the cache).
pub fn load_packing_with(
    cfg: &SimConfig,
    base: &Path,
    cache: Option<&Path>,
    schedule: &packing::Schedule,
    progress: &mut dyn FnMut(&packing::StageProgress),
) -> Result<LoadedPacking> {
    let cache = cache.filter(|_| *schedule == packing::Schedule::default());
    use packing::GENERATOR_VERSION;
    let pk = &cfg.packing;
    if let Some(f) = &pk.file {
        let path = if f.is_absolute() {
            f.clone()
        } else {
            base.join(f)
        };
        return Ok(LoadedPacking {
            packing: packing::load_csv(&path)?,
            origin: path.display().to_string(),
            generated: None,
        });
    }
    let (key, what) = if let Some(g) = &pk.generate {
        (
            serde_json::to_string(g)?,
            format!("generated (seed {})", g.seed),
        )
    } else {
        let b = pk.shear_box.as_ref().expect("validated");
        (
            serde_json::to_string(b)?,
            format!(
                "generated shear box ({} diameters across T, seed {})",
                b.diameters_across_t, b.seed
            ),
        )
    };
    let mut make = || -> Result<(Packing, GenerateReport), DemError> {
        match (&pk.generate, &pk.shear_box) {
            (Some(g), _) => packing::generate_with(g, schedule, &mut *progress),
            (_, Some(b)) => b.generate_with(schedule, &mut *progress),
            _ => unreachable!("validated"),
        }
    };
    let Some(dir) = cache else {
        let (p, rep) = make()?;
        return Ok(LoadedPacking {
            packing: p,
            origin: what,
            generated: Some(rep),
        });
    };
    // A sim killed while writing the cache left `.packing_….csv.tmpPID`: this start removes it.
    crate::io::remove_stale_temporaries(dir);
    use sha2::Digest;
    let h = sha2::Sha256::digest(format!("v{GENERATOR_VERSION} {key}").as_bytes());
    let stem: String = h.iter().take(8).map(|b| format!("{b:02x}")).collect();
    let csv_path = dir.join(format!("packing_{stem}.csv"));
    let rep_path = dir.join(format!("packing_{stem}.json"));
    if csv_path.exists() && rep_path.exists() {
        let p = packing::load_csv(&csv_path)?;
        let rep: GenerateReport = serde_json::from_str(
            &std::fs::read_to_string(&rep_path)
                .with_context(|| format!("cannot read {}", rep_path.display()))?,
        )
        .with_context(|| format!("{} is not a generator report", rep_path.display()))?;
        return Ok(LoadedPacking {
            packing: p,
            origin: format!("{what}, cached in {}", csv_path.display()),
            generated: Some(rep),
        });
    }
    let (p, rep) = make()?;
    // The cache is content-addressed and outside any run's output set: written now.
    write_now(&csv_path, packing::to_csv(&p).as_bytes())?;
    write_now(&rep_path, serde_json::to_string_pretty(&rep)?.as_bytes())?;
    Ok(LoadedPacking {
        packing: p,
        origin: format!("{what}, cached in {}", csv_path.display()),
        generated: Some(rep),
    })
}

/// Build the simulation of a config from its packing: dt from the rule, checked against the
/// critical step.
///
/// Refuses a packing whose spheres span more than [`crate::dem::grid::MAX_EXTENT_RADII`] radii
/// and one with no bond at set-up.
pub fn build_sim(cfg: &SimConfig, pk: Packing) -> Result<Sim, DemError> {
    crate::dem::grid::check_extent(&pk.pos, &pk.radius).map_err(|message| {
        DemError::PackingExtent {
            origin: "of the config".into(),
            message,
        }
    })?;
    let p = Particles::new(pk.pos, pk.radius, cfg.material.density_kg_m3)?;
    let t = &cfg.time;
    let dt_s = match t.dt_rule {
        DtRule::PWave => setup::p_wave_time_step(&p, &cfg.material, t.dt_factor),
        DtRule::Fixed => t.dt_s.expect("validated"),
        DtRule::Critical => {
            let bonds = setup::create_bonds(&p, &cfg.material);
            t.dt_factor * setup::critical_time_step(&p, &bonds, &cfg.material).0
        }
    };
    let (_, r_mean, _) = p.radius_stats();
    let params = SimParams {
        dt_s,
        damping: t.damping,
        gravity_m_s2: t.gravity_m_s2,
        skin_m: t.skin_radii * r_mean,
        max_dt_fraction: t.max_dt_fraction,
        ..SimParams::default()
    };
    let sim = Sim::new(cfg.material, params, p, vec![])?;
    if sim.n_bonds_initial == 0 {
        return Err(DemError::NoBond {
            particles: sim.particles.len(),
            range: cfg.material.interaction_range,
        });
    }
    Ok(sim)
}

/// Figures of any run: size, time step, cost. Flattened into each experiment's `summary.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunStats {
    /// The config file.
    pub config: String,
    /// The packing's origin.
    pub packing: String,
    /// Generator report, for generated packings.
    pub generated: Option<GenerateReport>,
    /// Particles [-].
    pub particles: usize,
    /// Porosity of the packing within its bounding box [-].
    pub porosity: f64,
    /// Bonds at set-up [-].
    pub bonds: usize,
    /// Bonds per particle 2·bonds/particles [-].
    pub coordination: f64,
    /// Time step [s].
    pub dt_s: f64,
    /// Critical time step √(m/k) [s].
    pub dt_critical_s: f64,
    /// Steps run [-].
    pub steps: u64,
    /// Wall time of the stepping [s].
    pub wall_s: f64,
    /// Process CPU time (user + system, all threads) of the stepping, from /proc [s]; null
    /// where unavailable. On a loaded machine, `cpu_s` at 1 thread is the honest cost.
    pub cpu_s: Option<f64>,
    /// Rayon threads [-].
    pub threads: usize,
    /// Stepping wall time per bond and step [ns].
    pub ns_per_bond_step: f64,
    /// CPU time per bond and step, all threads summed [ns].
    pub cpu_ns_per_bond_step: Option<f64>,
    /// Memory per particle, state and workspace [B].
    pub bytes_per_particle: f64,
    /// Memory per bond: bond, scratch, adjacency [B].
    pub bytes_per_bond: usize,
    /// Contact-list rebuilds [-].
    pub contact_rebuilds: u64,
    /// Wall time per stage [s]: contact-list rebuild, bond and contact laws (one parallel
    /// pass), pending contacts (serial), gather and integrate, breaks.
    pub stage_s: [f64; 5],
}

/// A clock for [`RunStats`]: wall and process CPU time from its start.
pub struct RunClock {
    wall: Instant,
    cpu: Option<f64>,
}

impl RunClock {
    /// Start now.
    pub fn start() -> Self {
        RunClock {
            wall: Instant::now(),
            cpu: process_cpu_s(),
        }
    }

    /// The figures of `sim` since the start.
    pub fn stats(
        &self,
        sim: &Sim,
        config: &str,
        origin: String,
        generated: Option<GenerateReport>,
        porosity: f64,
    ) -> RunStats {
        let wall_s = self.wall.elapsed().as_secs_f64();
        let cpu_s = self.cpu.zip(process_cpu_s()).map(|(a, b)| b - a);
        let n = sim.particles.len();
        let tm = sim.timers;
        RunStats {
            config: config.to_string(),
            packing: origin,
            generated,
            particles: n,
            porosity,
            bonds: sim.n_bonds_initial,
            coordination: 2.0 * sim.n_bonds_initial as f64 / n as f64,
            dt_s: sim.params.dt_s,
            dt_critical_s: sim.dt_critical_s,
            steps: sim.step,
            wall_s,
            cpu_s,
            cpu_ns_per_bond_step: cpu_s.map(|c| c * 1e9 / sim.bond_steps.max(1) as f64),
            threads: rayon::current_num_threads(),
            ns_per_bond_step: wall_s * 1e9 / sim.bond_steps.max(1) as f64,
            bytes_per_particle: sim.bytes_particles() as f64 / n as f64,
            bytes_per_bond: Sim::bytes_per_bond(),
            contact_rebuilds: sim.n_rebuilds,
            stage_s: [tm.rebuild, tm.laws, tm.pending, tm.integrate, tm.breaks]
                .map(|d| d.as_secs_f64()),
        }
    }
}

/// User + system CPU time of this process [s], from `/proc/self/stat` (Linux; clock ticks of
/// 10 ms assumed, the kernel's USER_HZ on every mainstream platform).
fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = f.get(11)?.parse().ok()?;
    let stime: f64 = f.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

/// Serialize rows into CSV bytes (header from the first row's fields).
pub fn csv_bytes<T: Serialize>(rows: impl Iterator<Item = T>) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))
}

/// [`csv_bytes`] for a table people read: numbers rounded as [`crate::numbers`] states.
/// (Crack tables, which riedel reads back, keep every bit: they use [`csv_bytes`].)
pub fn csv_table_bytes<T: Serialize>(rows: impl Iterator<Item = T>) -> Result<Vec<u8>> {
    Ok(crate::numbers::tidy_csv(&csv_bytes(rows)?))
}

/// A progress bar (or none when quiet) with step, `msg` and ETA over `total` steps.
pub fn step_bar(g: &Global, total: u64) -> Option<indicatif::ProgressBar> {
    if !g.progress() {
        return None;
    }
    let b = indicatif::ProgressBar::new(total);
    b.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} {bar:30} step {pos}/{len} {msg} [{per_sec}] eta {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    Some(b)
}

/// Write the VTK snapshots a config asks for at the end of a run.
pub fn write_final_vtk(
    cfg: &SimConfig,
    out: &Path,
    sim: &Sim,
    cracks: &[CrackEvent],
) -> Result<()> {
    if cfg.output.vtk_final || cfg.output.vtk_every > 0 {
        write_string_atomic(
            &out.join("vtk/particles_final.vtu"),
            &vtk::particles_vtu(&sim.particles),
        )?;
        write_string_atomic(&out.join("vtk/cracks.vtu"), &vtk::cracks_vtu(cracks))?;
    }
    Ok(())
}

/// A periodic VTK snapshot of the particles, when the config asks for one at this step.
pub fn periodic_vtk(cfg: &SimConfig, out: &Path, sim: &Sim) -> Result<()> {
    let every = cfg.output.vtk_every;
    if every > 0 && sim.step.is_multiple_of(every) {
        let p = out.join(format!("vtk/particles_{:08}.vtu", sim.step));
        write_string_atomic(&p, &vtk::particles_vtu(&sim.particles))?;
    }
    Ok(())
}

/// Run `riedel sim`.
pub fn run(args: SimArgs, g: Global) -> Result<()> {
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = crate::cli::clamp_threads(args.threads)? {
            b = b.num_threads(n);
        }
        b.build().context("cannot start the thread pool")?
    };
    let dataset = args
        .add_to_dataset
        .as_deref()
        .or(args.dataset.as_deref())
        .filter(|_| !args.no_dataset);
    let policy = checkpoint::Policy {
        every_s: args.checkpoint_every_s,
        every_steps: args.checkpoint_every_steps,
        resume: if args.resume {
            checkpoint::Resume::Required
        } else {
            checkpoint::Resume::No
        },
    };
    policy.validate()?;
    pool.install(|| run_file(&args.config, args.out.as_deref(), dataset, &policy, &g).map(|_| ()))
}

/// What one config file produced.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// A uniaxial test.
    Uniaxial(uniaxial::UniaxialSummary),
    /// A shear box.
    ShearBox(Box<shear_box::ShearBoxSummary>),
}

/// Run one config file in the current thread pool; outputs go to `out` (default
/// sims/out/<config stem>); a shear box's point is added to `dataset` when given.
pub fn run_file(
    config: &Path,
    out: Option<&Path>,
    dataset: Option<&Path>,
    policy: &checkpoint::Policy,
    g: &Global,
) -> Result<Outcome> {
    let cfg = load_config(config)?;
    let stem = config
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "sim".into());
    let out = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("sims/out").join(&stem));
    run_loaded(config, &cfg, None, &stem, &out, dataset, policy, g)
}

/// Run a loaded config (`cfg`, read from `config`, with its packing seed replaced by `seed`
/// when given: see [`SimConfig::with_seed`]) into `out`, naming the run `stem` in messages;
/// a shear box checkpoints and resumes by `policy`.
#[allow(clippy::too_many_arguments)]
pub fn run_loaded(
    config: &Path,
    cfg: &SimConfig,
    seed: Option<u64>,
    stem: &str,
    out: &Path,
    dataset: Option<&Path>,
    policy: &checkpoint::Policy,
    g: &Global,
) -> Result<Outcome> {
    let base = config.parent().map(Path::to_path_buf).unwrap_or_default();
    // The run's files (and the dataset row) appear together at the end or not at all; the
    // folders are created and checked writable before the packing is made.
    let ds_dir = dataset.map(crate::io::parent_dir);
    let mut targets = vec![out];
    targets.extend(ds_dir);
    let set = OutputSet::begin("sim", &targets)?;
    // A packing being generated says where it is, one line per stage of the generator.
    let t0 = Instant::now();
    let pk = load_packing_with(
        cfg,
        &base,
        Some(Path::new(CACHE_DIR)),
        &packing::Schedule::default(),
        &mut |p: &packing::StageProgress| {
            g.info(format!(
                "{stem}: packing stage {} of {}: radii ×{:.4}, {} sweeps, largest overlap {:.2e} R ({:.1} s)",
                p.stage,
                p.n_stages,
                p.factor,
                p.sweeps,
                p.max_overlap_rel,
                t0.elapsed().as_secs_f64()
            ))
        },
    )?;
    g.info(format!(
        "{}: {} spheres from {}",
        stem,
        pk.packing.radius.len(),
        pk.origin
    ));
    let outcome = match cfg.experiment {
        ExperimentConfig::Uniaxial(spec) => Outcome::Uniaxial(uniaxial::run_and_write(
            cfg, &spec, config, stem, pk, out, g,
        )?),
        ExperimentConfig::ShearBox(spec) => Outcome::ShearBox(Box::new(shear_box::run_and_write(
            cfg, &spec, config, seed, stem, pk, out, dataset, policy, g,
        )?)),
    };
    set.commit(serde_json::json!({
        "config": config.display().to_string(),
        "seed": seed,
    }))?;
    // The run is complete and in place: its checkpoint is no longer needed.
    let ck = out.join(checkpoint::FILE);
    if ck.exists() {
        std::fs::remove_file(&ck).with_context(|| format!("cannot remove {}", ck.display()))?;
    }
    Ok(outcome)
}

/// Where generated packings are cached (relative to the working directory).
pub const CACHE_DIR: &str = "sims/cache";
