//! `riedel calibrate SPEC.toml --out DIR`: find the micro-parameters (bond E, tensile strength,
//! ks/kn) that give target macro properties (E, σ_t in direct tension, UCS) within the
//! tolerance on a generated prism ([`crate::calibrate`]).
//!
//! Writes into `--out`, as one output set: `material.toml` (a `[material]` table a sim config
//! takes as it is, with what it hit in its comments; `material_not_converged.toml` instead when
//! the tolerance was not reached, and the command then exits 1), `calibration.json` (the
//! outcome), `calibration.csv` (one row per evaluation) and `runs/NN_compression/`,
//! `runs/NN_tension/` (each run's `summary.json` and `stress_strain.csv`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;

use super::{Global, with_threads};
use crate::calibrate::{Calibration, CalibrationSpec, Evaluation, calibrate};
use crate::io::{OutputSet, write_atomic, write_string_atomic};

/// Arguments of `riedel calibrate`.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// The calibration file: `[target]` (youngs_modulus_pa, tensile_strength_pa, ucs_pa),
    /// `[prism]` (diameters_across, and optionally box_m, radius_spread, porosity, seed),
    /// optionally `[start]` (a `[material]` table), `tolerance`, `max_evaluations`.
    pub spec: PathBuf,
    /// Output folder [default: sims/out/calibrate/<spec name>].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Only measure the start material's macro properties on the prism (one evaluation, no
    /// material written): to see how far the targets are, or how a material drifts with the
    /// resolution.
    #[arg(long)]
    pub measure_only: bool,
}

/// One row of `calibration.csv`.
#[derive(serde::Serialize)]
struct Row {
    evaluation: usize,
    young_modulus_micro_pa: f64,
    tensile_strength_micro_pa: f64,
    ks_over_kn: f64,
    youngs_modulus_pa: f64,
    tensile_strength_pa: f64,
    ucs_pa: f64,
    youngs_modulus_rel_error: f64,
    tensile_strength_rel_error: f64,
    ucs_rel_error: f64,
}

fn row(e: &Evaluation) -> Row {
    Row {
        evaluation: e.index,
        young_modulus_micro_pa: e.material.young_modulus_pa,
        tensile_strength_micro_pa: e.material.tensile_strength_pa,
        ks_over_kn: e.material.ks_over_kn,
        youngs_modulus_pa: e.measured.youngs_modulus_pa,
        tensile_strength_pa: e.measured.tensile_strength_pa,
        ucs_pa: e.measured.ucs_pa,
        youngs_modulus_rel_error: e.rel_error[0],
        tensile_strength_rel_error: e.rel_error[1],
        ucs_rel_error: e.rel_error[2],
    }
}

/// The evaluation's two runs into `out/runs/`.
fn keep_runs(out: &Path, e: &Evaluation) -> Result<()> {
    for (kind, summary, curve) in [
        ("compression", &e.compression, &e.compression_curve),
        ("tension", &e.tension, &e.tension_curve),
    ] {
        let dir = out.join("runs").join(format!("{:02}_{kind}", e.index));
        write_string_atomic(
            &dir.join("summary.json"),
            &(serde_json::to_string_pretty(summary)? + "\n"),
        )?;
        write_atomic(
            &dir.join("stress_strain.csv"),
            &crate::sim::csv_table_bytes(curve.iter())?,
        )?;
    }
    Ok(())
}

/// The `[material]` table of the result, with what it hit and how it was found in comments.
pub fn material_toml(c: &Calibration, spec_path: &Path) -> Result<String> {
    let t = &c.spec.target;
    let m = &c.measured;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Calibrated by `riedel calibrate {}` ({} evaluations, {}).",
        spec_path.display(),
        c.evaluations,
        c.termination
    );
    let _ = writeln!(
        s,
        "# Prism: {} × {} × {} m, {} diameters across its width, seed {}; {} spheres, {} bonds.",
        c.spec.prism.box_m[0],
        c.spec.prism.box_m[1],
        c.spec.prism.box_m[2],
        c.spec.prism.diameters_across,
        c.spec.prism.seed,
        c.particles,
        c.bonds
    );
    for (name, target, got, err) in [
        (
            "E",
            t.youngs_modulus_pa,
            m.youngs_modulus_pa,
            c.rel_error[0],
        ),
        (
            "sigma_t (direct tension)",
            t.tensile_strength_pa,
            m.tensile_strength_pa,
            c.rel_error[1],
        ),
        ("UCS", t.ucs_pa, m.ucs_pa, c.rel_error[2]),
    ] {
        let not_a_target = name == "UCS" && !c.spec.fit_ucs;
        let _ = writeln!(
            s,
            "# {name}: target {target:.6e} Pa, measured {got:.6e} Pa ({:+.2} %){}",
            100.0 * err,
            if not_a_target {
                " — not a target (fit_ucs = false: ks/kn held at the start's)"
            } else {
                ""
            }
        );
    }
    #[derive(serde::Serialize)]
    struct Wrap<'a> {
        material: &'a crate::dem::Material,
    }
    s += &toml::to_string(&Wrap {
        material: &c.material,
    })
    .context("cannot write the [material] table")?;
    Ok(s)
}

/// Run `riedel calibrate`.
pub fn run(a: CalibrateArgs, g: Global) -> Result<()> {
    let text = std::fs::read_to_string(&a.spec)
        .with_context(|| format!("cannot read {}", a.spec.display()))?;
    let mut spec = CalibrationSpec::from_toml_str(&text)
        .with_context(|| format!("calibration file {}", a.spec.display()))?;
    if a.measure_only {
        spec.max_evaluations = 1;
    }
    let stem = a
        .spec
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "calibration".into());
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("sims/out/calibrate").join(&stem));
    let set = OutputSet::begin("calibrate", &[&out])?;
    let mut rows = Vec::new();
    let result = with_threads(a.threads, || {
        calibrate(
            &spec,
            Some(Path::new(crate::sim::CACHE_DIR)),
            &g,
            &mut |e: &Evaluation| {
                rows.push(row(e));
                keep_runs(&out, e)
            },
        )
    })??;
    write_atomic(
        &out.join("calibration.csv"),
        &crate::sim::csv_table_bytes(rows.iter())?,
    )?;
    write_string_atomic(
        &out.join("calibration.json"),
        &(serde_json::to_string_pretty(&result)? + "\n"),
    )?;
    let name = if result.converged {
        "material.toml"
    } else {
        "material_not_converged.toml"
    };
    if !a.measure_only {
        write_string_atomic(&out.join(name), &material_toml(&result, &a.spec)?)?;
    }
    set.commit(serde_json::json!({ "spec": a.spec.display().to_string() }))?;
    let e = &result.rel_error;
    if a.measure_only {
        let m = &result.measured;
        crate::outln!(
            "{stem}: E {:.4} GPa, σ_t {:.4} MPa, UCS {:.3} MPa (measured, the start material; {} spheres) → {}",
            m.youngs_modulus_pa / 1e9,
            m.tensile_strength_pa / 1e6,
            m.ucs_pa / 1e6,
            result.particles,
            out.join("calibration.json").display()
        )?;
        return Ok(());
    }
    crate::outln!(
        "{}: E {:+.2} %, σ_t {:+.2} %, UCS {:+.2} %{} after {} evaluations ({}) → {}",
        stem,
        100.0 * e[0],
        100.0 * e[1],
        100.0 * e[2],
        if spec.fit_ucs { "" } else { " (not a target)" },
        result.evaluations,
        result.termination,
        out.join(name).display()
    )?;
    if !result.converged && !a.measure_only {
        bail!(
            "not within {:.1} % on every property after {} evaluations: the best is in {} (not a calibrated material)",
            100.0 * spec.tolerance,
            result.evaluations,
            out.join(name).display()
        );
    }
    Ok(())
}
