//! `riedel sim CONFIG.toml [--out DIR] [--threads N]`: run a DEM experiment described by a TOML
//! file and write `summary.json`, `stress_strain.csv`, `cracks.csv` and optional VTK snapshots.
//!
//! The config (every key but `packing` and `experiment` has a default; unknown keys are errors):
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

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use serde::{Deserialize, Serialize};

use super::Global;
use crate::dem::experiment::uniaxial::{
    self, Loading, Sample, UniaxialResult, UniaxialSetup, UniaxialSpec,
};
use crate::dem::packing::{self, GenerateReport, GenerateSpec, Packing};
use crate::dem::{CrackEvent, DemError, Material, Particles, Sim, SimParams, setup, vtk};
use crate::io::{write_atomic, write_string_atomic};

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
}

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
}

/// `[packing]`: exactly one of `file` or `generate`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PackingConfig {
    /// A packing CSV `x_m,y_m,z_m,radius_m`, relative to the config's directory.
    pub file: Option<PathBuf>,
    /// The generator's settings.
    pub generate: Option<GenerateSpec>,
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

/// Experiment kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExperimentKind {
    /// Uniaxial compression or direct tension of a prism along z.
    Uniaxial,
}

/// `[experiment]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    /// The experiment.
    pub kind: ExperimentKind,
    /// Compression or tension.
    pub loading: Loading,
    /// ε̇ [1/s]. Default 0.5.
    #[serde(default = "d_rate")]
    pub strain_rate_per_s: f64,
    /// End-group thickness in mean radii [-]. Default 2.
    #[serde(default = "d_thick")]
    pub group_thickness_radii: f64,
    /// Post-peak stop fraction [-]. Default 0.5.
    #[serde(default = "d_stop")]
    pub stop_fraction: f64,
    /// Step limit [-]. Default 2 000 000.
    #[serde(default = "d_max")]
    pub max_steps: u64,
}

fn d_rate() -> f64 {
    0.5
}
fn d_thick() -> f64 {
    2.0
}
fn d_stop() -> f64 {
    0.5
}
fn d_max() -> u64 {
    2_000_000
}

impl ExperimentConfig {
    /// The uniaxial driver's settings.
    pub fn uniaxial(&self) -> UniaxialSpec {
        UniaxialSpec {
            loading: self.loading,
            strain_rate_per_s: self.strain_rate_per_s,
            group_thickness_radii: self.group_thickness_radii,
            stop_fraction: self.stop_fraction,
            max_steps: self.max_steps,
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
}

impl Default for OutputConfig {
    fn default() -> Self {
        OutputConfig {
            record_every: 10,
            vtk_every: 0,
            vtk_final: false,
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
        match (&self.packing.file, &self.packing.generate) {
            (Some(_), None) => {}
            (None, Some(g)) => g.validate()?,
            (Some(_), Some(_)) => {
                return Err(DemError::invalid(
                    "packing",
                    "file and generate",
                    "must give only one of `file` or `generate`",
                ));
            }
            (None, None) => {
                return Err(DemError::invalid(
                    "packing",
                    "empty",
                    "must give `file` or `generate`",
                ));
            }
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
        self.experiment.uniaxial().validate()?;
        if self.output.record_every == 0 {
            return Err(DemError::invalid("output.record_every", 0, "must be >= 1"));
        }
        Ok(())
    }
}

/// Read, parse and validate a config file.
pub fn load_config(path: &Path) -> Result<SimConfig> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read config {}", path.display()))?;
    SimConfig::from_toml_str(&text).with_context(|| format!("config {}", path.display()))
}

/// The packing of a config: (spheres, where from, generator report).
pub fn load_packing(
    cfg: &SimConfig,
    base: &Path,
) -> Result<(Packing, String, Option<GenerateReport>)> {
    if let Some(f) = &cfg.packing.file {
        let path = if f.is_absolute() {
            f.clone()
        } else {
            base.join(f)
        };
        Ok((packing::load_csv(&path)?, path.display().to_string(), None))
    } else {
        let spec = cfg.packing.generate.as_ref().expect("validated");
        let (pk, rep) = packing::generate(spec)?;
        Ok((pk, format!("generated (seed {})", spec.seed), Some(rep)))
    }
}

/// Build the simulation of a config from its packing: dt from the rule, checked against the
/// critical step.
pub fn build_sim(cfg: &SimConfig, pk: Packing) -> Result<Sim, DemError> {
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
    Sim::new(cfg.material, params, p, vec![])
}

/// `summary.json`.
#[derive(Debug, Serialize)]
pub struct SimSummary {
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
    /// Wall time per stage [s]: rebuild, bonds, contacts, integrate, breaks.
    pub stage_s: [f64; 5],
    /// The experiment's geometry.
    pub setup: UniaxialSetup,
    /// Its results.
    #[serde(flatten)]
    pub result: UniaxialResult,
}

/// Run a config: returns the summary, the samples and the crack events; `observer` sees every step.
pub fn run_config(
    cfg: &SimConfig,
    config_name: &str,
    pk: (Packing, String, Option<GenerateReport>),
    mut observer: impl FnMut(&Sim, &Sample) -> ControlFlow<()>,
) -> Result<(SimSummary, Vec<Sample>, Vec<CrackEvent>, Sim)> {
    let (pk, origin, generated) = pk;
    let porosity = pk.porosity();
    let mut sim = build_sim(cfg, pk)?;
    let spec = cfg.experiment.uniaxial();
    let setup = uniaxial::prepare(&mut sim, &spec)?;
    let mut cracks = Vec::new();
    let mut samples = Vec::new();
    let t0 = Instant::now();
    let c0 = process_cpu_s();
    let result = uniaxial::run(
        &mut sim,
        &setup,
        &spec,
        &mut cracks,
        &mut samples,
        &mut observer,
    )?;
    let wall_s = t0.elapsed().as_secs_f64();
    let cpu_s = c0.zip(process_cpu_s()).map(|(a, b)| b - a);
    let n = sim.particles.len();
    let tm = sim.timers;
    let summary = SimSummary {
        config: config_name.to_string(),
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
        stage_s: [tm.rebuild, tm.bonds, tm.contacts, tm.integrate, tm.breaks]
            .map(|d| d.as_secs_f64()),
        setup,
        result,
    };
    Ok((summary, samples, cracks, sim))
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

fn csv_bytes<T: Serialize>(rows: impl Iterator<Item = T>) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))
}

/// Run `riedel sim`.
pub fn run(args: SimArgs, g: Global) -> Result<()> {
    let cfg = load_config(&args.config)?;
    let stem = args
        .config
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "sim".into());
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("sims/out").join(&stem));
    let base = args
        .config
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = args.threads {
            anyhow::ensure!(n >= 1, "--threads = 0 must be >= 1");
            b = b.num_threads(n);
        }
        b.build().context("cannot start the thread pool")?
    };
    let pk = load_packing(&cfg, &base)?;
    g.info(format!(
        "{}: {} spheres from {}",
        stem,
        pk.0.radius.len(),
        pk.1
    ));
    let bar = if g.progress() {
        let b = indicatif::ProgressBar::new(cfg.experiment.max_steps);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} step {pos} {msg} [{per_sec}] eta ≤ {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };
    let vtk_every = cfg.output.vtk_every;
    let mut vtk_err: Option<anyhow::Error> = None;
    let out_dir = out.clone();
    let (summary, samples, cracks, sim) = pool.install(|| {
        run_config(&cfg, &args.config.display().to_string(), pk, |sim, s| {
            if let Some(b) = &bar
                && s.step % 100 == 0
            {
                b.set_position(s.step);
                b.set_message(format!(
                    "ε = {:.3e}  σ = {:.2} MPa  cracks {} tensile / {} shear",
                    s.strain,
                    s.stress_pa / 1e6,
                    s.cracks_tensile,
                    s.cracks_shear
                ));
            }
            if vtk_every > 0 && s.step % vtk_every == 0 {
                let p = out_dir.join(format!("vtk/particles_{:08}.vtu", s.step));
                if let Err(e) = write_string_atomic(&p, &vtk::particles_vtu(&sim.particles)) {
                    vtk_err = Some(e);
                    return ControlFlow::Break(());
                }
            }
            ControlFlow::Continue(())
        })
    })?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    if let Some(e) = vtk_err {
        return Err(e.context("writing a VTK snapshot"));
    }
    let every = cfg.output.record_every;
    let peak_step = summary.result.step_at_peak;
    let rows = samples
        .iter()
        .filter(|s| s.step % every == 0 || s.step == peak_step || s.step == summary.steps);
    write_atomic(&out.join("stress_strain.csv"), &csv_bytes(rows)?)?;
    write_atomic(&out.join("cracks.csv"), &csv_bytes(cracks.iter())?)?;
    if cfg.output.vtk_final || vtk_every > 0 {
        write_string_atomic(
            &out.join("vtk/particles_final.vtu"),
            &vtk::particles_vtu(&sim.particles),
        )?;
        write_string_atomic(&out.join("vtk/cracks.vtu"), &vtk::cracks_vtu(&cracks))?;
    }
    write_string_atomic(
        &out.join("summary.json"),
        &(serde_json::to_string_pretty(&summary)? + "\n"),
    )?;
    let r = &summary.result;
    g.info(format!(
        "{stem}: {} particles, {} bonds, {} steps in {:.1} s ({:.1} ns per bond-step wall, {:.1} CPU, {} threads)\n  E = {:.2} GPa, peak {:.2} MPa at ε = {:.3e}, cracks at peak {} tensile / {} shear → {}",
        summary.particles,
        summary.bonds,
        summary.steps,
        summary.wall_s,
        summary.ns_per_bond_step,
        summary.cpu_ns_per_bond_step.unwrap_or(f64::NAN),
        summary.threads,
        r.young_modulus_pa / 1e9,
        r.peak_stress_pa / 1e6,
        r.strain_at_peak,
        r.cracks_tensile,
        r.cracks_shear,
        out.display()
    ));
    Ok(())
}
