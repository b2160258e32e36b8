//! The figures of a run (size, time step, cost) and the clock that takes them.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::dem::Sim;
use crate::dem::packing::GenerateReport;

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
    /// Spheres found far outside the others (fallen out through the base, or flung off:
    /// [`crate::dem::grid::far_out`]) and held still from then on ([`Sim::held`]) [-]. They
    /// touch nothing and carry no load. 0 in a sound run; absent in runs before 2026-12-23.
    #[serde(default)]
    pub spheres_far_out: Option<usize>,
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
            spheres_far_out: Some(sim.held().len()),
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
