//! Uniaxial compression and direct tension of a prism along z (the Yade protocol of
//! `sims/packings/README`-style runs).
//!
//! ```text
//! bottom group: centre z < min z + k·R̄,  top group: centre z > max z − k·R̄   (k = 2)
//! only their z velocity is prescribed: ±v, v = ε̇·L0/2 (the ends approach in compression)
//! L0 = max(z + R) − min(z − R);  A = x-extent × y-extent of the sphere surfaces
//! σ  = (ΣFz(top) − ΣFz(bottom))/(2A)   [Pa], compression positive
//! ε  = 2·v·t/L0                        [-], shortening (compression) or elongation (tension)
//! E  = least-squares slope of |σ| against ε over 10–50 % of the peak, before the peak  [Pa]
//! stop when |σ| < ½·peak after the peak (and after the first crack)
//! ```

use std::ops::ControlFlow;

use serde::{Deserialize, Serialize};

use crate::dem::cracks::CrackEvent;
use crate::dem::error::{DemError, positive};
use crate::dem::particles::GroupMotion;
use crate::dem::step::Sim;

/// Direction of loading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Loading {
    /// The ends approach.
    Compression,
    /// The ends separate.
    Tension,
}

/// Settings of a uniaxial test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UniaxialSpec {
    /// Compression or tension.
    pub loading: Loading,
    /// Strain rate ε̇ [1/s]. Default 0.5.
    #[serde(default = "d_rate")]
    pub strain_rate_per_s: f64,
    /// Thickness of each driven end group, in mean radii [-]. Default 2.
    #[serde(default = "d_thick")]
    pub group_thickness_radii: f64,
    /// Stop when |σ| falls below this fraction of the peak after the peak [-]. Default 0.5.
    #[serde(default = "d_stop")]
    pub stop_fraction: f64,
    /// Give up after this many steps [-]. Default 2 000 000.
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

impl UniaxialSpec {
    /// Defaults for `loading`.
    pub fn new(loading: Loading) -> Self {
        UniaxialSpec {
            loading,
            strain_rate_per_s: d_rate(),
            group_thickness_radii: d_thick(),
            stop_fraction: d_stop(),
            max_steps: d_max(),
        }
    }

    /// Check every field.
    pub fn validate(&self) -> Result<(), DemError> {
        positive("experiment.strain_rate_per_s", self.strain_rate_per_s)?;
        positive(
            "experiment.group_thickness_radii",
            self.group_thickness_radii,
        )?;
        if !(self.stop_fraction > 0.0 && self.stop_fraction < 1.0) {
            return Err(DemError::invalid(
                "experiment.stop_fraction",
                self.stop_fraction,
                "must be in (0, 1)",
            ));
        }
        if self.max_steps == 0 {
            return Err(DemError::invalid("experiment.max_steps", 0, "must be >= 1"));
        }
        Ok(())
    }
}

/// Geometry of the prepared test.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UniaxialSetup {
    /// Initial length L0 [m].
    pub length_m: f64,
    /// L0 less the two driven end layers (each `group_thickness_radii` mean radii of centres),
    /// the part that deforms [m]. The end layers move rigidly, so the modulus of the material
    /// is E·L_free/L0 ([`UniaxialSetup::free_length_modulus`]): on prisms of 5 to 20 diameters
    /// across, E from ε = 2vt/L0 falls by 15 % while this one stays within ±1 %
    /// (docs/results.md, "Materials").
    pub free_length_m: f64,
    /// Cross-section A [m²].
    pub area_m2: f64,
    /// Speed of each end v [m/s].
    pub end_speed_m_s: f64,
    /// Particles in the bottom group [-].
    pub n_bottom: usize,
    /// Particles in the top group [-].
    pub n_top: usize,
    #[serde(skip)]
    bottom: Vec<u32>,
    #[serde(skip)]
    top: Vec<u32>,
}

impl UniaxialSetup {
    /// The modulus of the deforming part [Pa] from the modulus `e_pa` measured over L0 [Pa].
    pub fn free_length_modulus(&self, e_pa: f64) -> f64 {
        e_pa * self.free_length_m / self.length_m
    }
}

/// One sample of the loading curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// Step [-].
    pub step: u64,
    /// Time [s].
    pub time_s: f64,
    /// Strain ε [-].
    pub strain: f64,
    /// Stress σ, compression positive [Pa].
    pub stress_pa: f64,
    /// Tensile cracks so far [-].
    pub cracks_tensile: u64,
    /// Shear cracks so far [-].
    pub cracks_shear: u64,
}

/// Why the run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// |σ| fell below the stop fraction of the peak.
    PostPeak,
    /// `max_steps` reached.
    MaxSteps,
    /// The observer asked to stop.
    Observer,
}

/// The test's results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UniaxialResult {
    /// Young's modulus, slope over 10–50 % of the peak [Pa].
    pub young_modulus_pa: f64,
    /// Peak |σ| [Pa].
    pub peak_stress_pa: f64,
    /// Strain at the peak [-].
    pub strain_at_peak: f64,
    /// Step of the peak [-].
    pub step_at_peak: u64,
    /// Tensile cracks at the peak [-].
    pub cracks_tensile: u64,
    /// Shear cracks at the peak [-].
    pub cracks_shear: u64,
    /// Tensile cracks at the end [-].
    pub cracks_tensile_final: u64,
    /// Shear cracks at the end [-].
    pub cracks_shear_final: u64,
    /// Steps run [-].
    pub steps: u64,
    /// Why it stopped.
    pub stop: StopReason,
    /// Samples used for the modulus [-].
    pub n_fit_samples: usize,
}

impl UniaxialResult {
    /// Why this result is not a complete test, in one line, or `None` when it is: a modulus or
    /// peak that is not finite and > 0 (e.g. every bond broke before the elastic branch could
    /// be sampled), or a run stopped by `max_steps` (or the observer) before the post-peak drop,
    /// whose modulus and peak are those of an unfinished test.
    pub fn incomplete(&self, max_steps: u64) -> Option<String> {
        if !(self.peak_stress_pa.is_finite() && self.peak_stress_pa > 0.0) {
            return Some(format!(
                "the peak stress is {} Pa: no load was carried (every bond broken at once?)",
                self.peak_stress_pa
            ));
        }
        if !(self.young_modulus_pa.is_finite() && self.young_modulus_pa > 0.0) {
            return Some(format!(
                "Young's modulus is {} Pa ({} samples between 10 and 50 % of the peak, 2 needed): the elastic branch was not resolved (time step too large, or bonds broke within {} steps)",
                self.young_modulus_pa, self.n_fit_samples, self.step_at_peak
            ));
        }
        match self.stop {
            StopReason::PostPeak => None,
            StopReason::MaxSteps => Some(format!(
                "stopped at max_steps = {max_steps} before the stress fell past the peak: the modulus and peak are of an unfinished test; raise experiment.max_steps"
            )),
            StopReason::Observer => Some("stopped early by the caller".into()),
        }
    }
}

/// Assign the end groups (1 bottom, 2 top) and their z velocities.
pub fn prepare(sim: &mut Sim, spec: &UniaxialSpec) -> Result<UniaxialSetup, DemError> {
    spec.validate()?;
    let p = &mut sim.particles;
    let (_, r_mean, _) = p.radius_stats();
    let z_lo = p.pos.iter().map(|x| x[2]).fold(f64::INFINITY, f64::min);
    let z_hi = p.pos.iter().map(|x| x[2]).fold(f64::NEG_INFINITY, f64::max);
    let band = spec.group_thickness_radii * r_mean;
    let (lo, hi) = p.surface_bounds();
    let length_m = hi[2] - lo[2];
    let area_m2 = (hi[0] - lo[0]) * (hi[1] - lo[1]);
    let v = spec.strain_rate_per_s * length_m / 2.0;
    let (r_min, _, _) = p.radius_stats();
    super::check_drive(
        "experiment.strain_rate_per_s",
        spec.strain_rate_per_s,
        v,
        sim.params.dt_s,
        r_min,
    )?;
    let (mut bottom, mut top) = (Vec::new(), Vec::new());
    for k in 0..p.len() {
        let z = p.pos[k][2];
        if z < z_lo + band {
            p.group[k] = 1;
            bottom.push(k as u32);
        } else if z > z_hi - band {
            p.group[k] = 2;
            top.push(k as u32);
        } else {
            p.group[k] = 0;
        }
    }
    if bottom.is_empty() || top.is_empty() {
        return Err(DemError::invalid(
            "experiment.group_thickness_radii",
            spec.group_thickness_radii,
            "leaves an end group empty",
        ));
    }
    let sign = match spec.loading {
        Loading::Compression => 1.0,
        Loading::Tension => -1.0,
    };
    sim.groups = vec![
        GroupMotion::FREE,
        GroupMotion::z_only(sign * v),
        GroupMotion::z_only(-sign * v),
    ];
    Ok(UniaxialSetup {
        length_m,
        free_length_m: length_m - 2.0 * band,
        area_m2,
        end_speed_m_s: v,
        n_bottom: bottom.len(),
        n_top: top.len(),
        bottom,
        top,
    })
}

/// σ from the forces on the end groups [Pa], compression positive.
pub fn stress(sim: &Sim, setup: &UniaxialSetup) -> f64 {
    let f = &sim.particles.force;
    let top: f64 = setup.top.iter().map(|&k| f[k as usize][2]).sum();
    let bot: f64 = setup.bottom.iter().map(|&k| f[k as usize][2]).sum();
    (top - bot) / (2.0 * setup.area_m2)
}

/// Step until the post-peak stop, collecting crack events and every step's sample. `observer`
/// sees the simulation and the sample after each step (progress, snapshots) and may stop it.
pub fn run(
    sim: &mut Sim,
    setup: &UniaxialSetup,
    spec: &UniaxialSpec,
    cracks: &mut Vec<CrackEvent>,
    samples: &mut Vec<Sample>,
    mut observer: impl FnMut(&Sim, &Sample) -> ControlFlow<()>,
) -> Result<UniaxialResult, DemError> {
    let mut peak = 0.0f64;
    let mut peak_idx = 0usize;
    let start = samples.len();
    let mut stop = StopReason::MaxSteps;
    for _ in 0..spec.max_steps {
        sim.step(cracks)?;
        let s = Sample {
            step: sim.step,
            time_s: sim.time_s,
            strain: 2.0 * setup.end_speed_m_s * sim.time_s / setup.length_m,
            stress_pa: stress(sim, setup),
            cracks_tensile: sim.cracks_tensile,
            cracks_shear: sim.cracks_shear,
        };
        samples.push(s);
        if s.stress_pa.abs() > peak {
            peak = s.stress_pa.abs();
            peak_idx = samples.len() - 1;
        }
        if observer(sim, &s).is_break() {
            stop = StopReason::Observer;
            break;
        }
        let cracked = s.cracks_tensile + s.cracks_shear > 0;
        if cracked && samples.len() - 1 > peak_idx && s.stress_pa.abs() < spec.stop_fraction * peak
        {
            stop = StopReason::PostPeak;
            break;
        }
    }
    let run = &samples[start..];
    let pk = samples[peak_idx];
    let (young, n_fit) = modulus(&run[..=peak_idx - start], peak);
    let last = run.last().copied().unwrap_or(pk);
    Ok(UniaxialResult {
        young_modulus_pa: young,
        peak_stress_pa: peak,
        strain_at_peak: pk.strain,
        step_at_peak: pk.step,
        cracks_tensile: pk.cracks_tensile,
        cracks_shear: pk.cracks_shear,
        cracks_tensile_final: last.cracks_tensile,
        cracks_shear_final: last.cracks_shear,
        steps: run.len() as u64,
        stop,
        n_fit_samples: n_fit,
    })
}

#[cfg(test)]
mod incomplete_tests {
    use super::*;

    fn done() -> UniaxialResult {
        UniaxialResult {
            young_modulus_pa: 5e9,
            peak_stress_pa: 2e7,
            strain_at_peak: 1e-3,
            step_at_peak: 500,
            cracks_tensile: 1,
            cracks_shear: 0,
            cracks_tensile_final: 9,
            cracks_shear_final: 1,
            steps: 900,
            stop: StopReason::PostPeak,
            n_fit_samples: 40,
        }
    }

    /// Issue 12: E = NaN and a run stopped by max_steps were printed as results, exit 0.
    #[test]
    fn nan_modulus_zero_peak_and_max_steps_are_incomplete() {
        assert_eq!(done().incomplete(1000), None);
        let nan = UniaxialResult {
            young_modulus_pa: f64::NAN,
            n_fit_samples: 0,
            ..done()
        };
        assert!(
            nan.incomplete(1000)
                .unwrap()
                .starts_with("Young's modulus is NaN Pa")
        );
        let flat = UniaxialResult {
            peak_stress_pa: 0.0,
            ..done()
        };
        assert!(
            flat.incomplete(1000)
                .unwrap()
                .starts_with("the peak stress is 0 Pa")
        );
        let cut = UniaxialResult {
            stop: StopReason::MaxSteps,
            ..done()
        };
        assert!(
            cut.incomplete(1000)
                .unwrap()
                .starts_with("stopped at max_steps = 1000")
        );
    }
}

/// Least-squares slope of |σ| against ε over the samples with 10 % ≤ |σ|/peak ≤ 50 %
/// (before the peak): (slope [Pa], samples used). NaN when fewer than 2 samples qualify.
pub fn modulus(before_peak: &[Sample], peak: f64) -> (f64, usize) {
    let pts: Vec<(f64, f64)> = before_peak
        .iter()
        .filter(|s| (0.1 * peak..=0.5 * peak).contains(&s.stress_pa.abs()))
        .map(|s| (s.strain, s.stress_pa.abs()))
        .collect();
    let n = pts.len();
    if n < 2 {
        return (f64::NAN, n);
    }
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n as f64;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n as f64;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    (sxy / sxx, n)
}
