//! `riedel sim` for `kind = "shear_box"`: `summary.json`, `progress.csv`, `cracks.csv`.

use std::ops::ControlFlow;
use std::path::Path;

use anyhow::Result;
use serde::Serialize;

use super::{LoadedPacking, RunClock, RunStats, SimConfig, build_sim, csv_bytes, step_bar};
use crate::cli::Global;
use crate::dem::experiment::shear_box::{
    self, Progress, ShearBoxResult, ShearBoxSetup, ShearBoxSpec,
};
use crate::dem::{CrackEvent, Sim};
use crate::io::{write_atomic, write_string_atomic};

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
}

/// Run a shear-box config: the summary, the progress rows, the crack events and the final state.
pub fn run_config(
    cfg: &SimConfig,
    spec: &ShearBoxSpec,
    config_name: &str,
    pk: LoadedPacking,
    mut observer: impl FnMut(&Sim, f64) -> ControlFlow<()>,
) -> Result<(ShearBoxSummary, Vec<Progress>, Vec<CrackEvent>, Sim)> {
    let porosity = pk.packing.porosity();
    let mut sim = build_sim(cfg, pk.packing)?;
    let setup = shear_box::prepare(&mut sim, spec)?;
    let mut cracks = Vec::new();
    let mut progress = Vec::new();
    let clock = RunClock::start();
    let result = shear_box::run(
        &mut sim,
        &setup,
        spec,
        &mut cracks,
        &mut progress,
        &mut observer,
    )?;
    let stats = clock.stats(&sim, config_name, pk.origin, pk.generated, porosity);
    Ok((
        ShearBoxSummary {
            stats,
            spec: *spec,
            setup,
            result,
        },
        progress,
        cracks,
        sim,
    ))
}

/// Run and write the outputs into `out`.
pub fn run_and_write(
    cfg: &SimConfig,
    spec: &ShearBoxSpec,
    config: &Path,
    stem: &str,
    pk: LoadedPacking,
    out: &Path,
    g: &Global,
) -> Result<ShearBoxSummary> {
    let mut bar = None;
    let mut vtk_err: Option<anyhow::Error> = None;
    let (summary, progress, cracks, sim) = run_config(
        cfg,
        spec,
        &config.display().to_string(),
        pk,
        |sim, offset| {
            if sim.step == 1 {
                let dt = sim.params.dt_s;
                let total =
                    spec.settle_steps + (spec.offset_m / (2.0 * spec.speed_m_s * dt)).ceil() as u64;
                bar = step_bar(g, total);
            }
            if let Some(b) = &bar
                && sim.step % 50 == 0
            {
                b.set_position(sim.step);
                b.set_message(format!(
                    "offset {offset:.3} m  cracks {} tensile / {} shear",
                    sim.cracks_tensile, sim.cracks_shear
                ));
            }
            if let Err(e) = super::periodic_vtk(cfg, out, sim) {
                vtk_err = Some(e);
                return ControlFlow::Break(());
            }
            ControlFlow::Continue(())
        },
    )?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    if let Some(e) = vtk_err {
        return Err(e.context("writing a VTK snapshot"));
    }
    write_atomic(&out.join("progress.csv"), &csv_bytes(progress.iter())?)?;
    write_atomic(&out.join("cracks.csv"), &csv_bytes(cracks.iter())?)?;
    super::write_final_vtk(cfg, out, &sim, &cracks)?;
    write_string_atomic(
        &out.join("summary.json"),
        &(serde_json::to_string_pretty(&summary)? + "\n"),
    )?;
    let (s, r) = (&summary.stats, &summary.result);
    g.info(format!(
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
    Ok(summary)
}
