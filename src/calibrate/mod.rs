//! Calibration of the bonded-particle material: the micro-parameters (the bonds' E, tensile
//! strength t and stiffness ratio ks/kn) that give target macro properties (Young's modulus E, the
//! direct-tension strength σ_t and the unconfined compressive strength UCS) on a generated prism
//! of a given resolution, found by an argmin solver over uniaxial runs.
//!
//! # Method
//! ```text
//! x = ln(E_micro, t, ks/kn)                  the micro-parameters, in logarithms
//! r(x) = ln(E/E*, σ_t/σ_t*, UCS/UCS*)       the macro misfits (* the targets)
//!        E and UCS from a compression test (E over the deforming length, the driven end
//!        layers excluded), σ_t from a direct-tension test, on one packing
//! x_{k+1} = x_k − J_k⁻¹ r(x_k)              Broyden's method, each step at most ln 2 per parameter
//! J_{k+1} = J_k + (Δr − J_k Δx) Δxᵀ / ΔxᵀΔx  J_0 = I
//! stop    max_i |exp(r_i) − 1| ≤ tolerance   (default 2 %)
//! ```
//! Why ks/kn and not the cohesion c for the UCS: with γ_int = 1.3 and Table 1's c/t = 10 the
//! bonds of a compressed prism break in tension, never in shear, so the UCS does not depend on
//! c (on a prism of 7 diameters across, UCS 25.13 MPa with c = 45 and with c = 200 MPa, for
//! φ = 18° and 35° alike); the shear stiffness ks/kn sets UCS/σ_t (ks/kn 0.1, 0.3, 0.6, 1.0:
//! 4.8, 7.0, 15.0, 15.4 on that prism; docs/results.md, "Materials"). That holds only while c
//! is well above t: a strong rock whose t rises to 17 MPa with c held at 45 MPa (c/t 2.6) fails
//! in shear and caps the ratio near 8, so `cohesion_over_tensile` ties c to t (the granite
//! prism at c = 10·t: UCS/σ_t 7.6, 14.1, 18.3 at ks/kn 0.3, 0.68, 1.0; docs/bodies.md). J_0 = I
//! is the model's own first-order scaling (E ∝ E_micro, σ_t ∝ t, UCS/σ_t rising with ks/kn);
//! the cross-terms are learnt by the Broyden updates. A larger ks/kn stiffens the contacts: with the `p_wave` time-step rule the step
//! may then exceed the critical one, so the runs here take the `critical` rule when `[time]`
//! says so (a shear box of the material must use the same `[time]`). Every evaluation (both
//! runs, their summaries and loading curves) is handed back to the caller, which keeps them
//! ([`Evaluation`]).
//!
//! The prism is generated like the shear boxes' packings (the same generator, radius spread and
//! porosity), with `diameters_across` mean particle diameters across its width, so that a
//! material calibrated for a shear box of n diameters across T is measured at the box's own
//! resolution. The test protocol is the uniaxial one of `sims/uniaxial_*.toml` (no gravity,
//! Cundall damping 0.4, dt = 0.5·min R/√(E/ρ), ε̇ = 0.5 /s).

use anyhow::{Context, Result, bail};
use argmin::core::{
    CostFunction, Error, Executor, IterState, KV, Problem, Solver, State, TerminationReason,
    TerminationStatus,
};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::dem::Material;
use crate::dem::experiment::uniaxial::{Loading, UniaxialSpec};
use crate::dem::packing::GenerateSpec;
use crate::sim::uniaxial::{UniaxialSummary, run_config};
use crate::sim::{ExperimentConfig, Log, PackingConfig, SimConfig, load_packing};

/// Macro properties of a prism [Pa].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MacroProperties {
    /// Young's modulus of the deforming part of the prism: the slope of the compression curve
    /// over 10–50 % of its peak, times L_free/L0 (the driven end layers move rigidly; see
    /// [`crate::dem::experiment::uniaxial::UniaxialSetup::free_length_m`]) [Pa].
    pub youngs_modulus_pa: f64,
    /// Direct-tension strength, the peak of the tension test [Pa].
    pub tensile_strength_pa: f64,
    /// Unconfined compressive strength, the peak of the compression test [Pa].
    pub ucs_pa: f64,
}

impl MacroProperties {
    fn to_vec(self) -> Vector3<f64> {
        Vector3::new(
            self.youngs_modulus_pa,
            self.tensile_strength_pa,
            self.ucs_pa,
        )
    }

    /// Relative misfits against `target`: (this / target − 1) for E, σ_t, UCS [1].
    pub fn rel_error(&self, target: &MacroProperties) -> [f64; 3] {
        let (a, b) = (self.to_vec(), target.to_vec());
        [a[0] / b[0] - 1.0, a[1] / b[1] - 1.0, a[2] / b[2] - 1.0]
    }

    fn validate(&self, what: &str) -> Result<()> {
        for (name, v) in [
            ("youngs_modulus_pa", self.youngs_modulus_pa),
            ("tensile_strength_pa", self.tensile_strength_pa),
            ("ucs_pa", self.ucs_pa),
        ] {
            if !(v.is_finite() && v > 0.0) {
                bail!("{what}.{name} = {v} must be a stress > 0 [Pa]");
            }
        }
        Ok(())
    }
}

/// The generated prism the macro properties are measured on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Prism {
    /// Edge lengths (x, y, z); z is the loading axis [m]. Default 0.05 × 0.05 × 0.1 (the Yade
    /// reference prism's).
    #[serde(default = "d_box")]
    pub box_m: [f64; 3],
    /// Mean particle diameters across the prism's width (its x edge) [-].
    pub diameters_across: f64,
    /// Relative half-width of the uniform radius distribution [-]. Default 0.3 (the shear
    /// boxes').
    #[serde(default = "d_spread")]
    pub radius_spread: f64,
    /// Target porosity [-]. Default 0.42 (the shear boxes').
    #[serde(default = "d_porosity")]
    pub porosity: f64,
    /// Packing seed [-]. Default 1.
    #[serde(default = "d_seed")]
    pub seed: u64,
}

fn d_box() -> [f64; 3] {
    [0.05, 0.05, 0.1]
}
fn d_spread() -> f64 {
    0.3
}
fn d_porosity() -> f64 {
    0.42
}
fn d_seed() -> u64 {
    1
}
fn d_tolerance() -> f64 {
    0.02
}
fn d_max_evaluations() -> u64 {
    12
}

impl Prism {
    /// The generator's settings.
    pub fn generate_spec(&self) -> GenerateSpec {
        GenerateSpec {
            box_m: self.box_m,
            mean_radius_m: self.box_m[0] / (2.0 * self.diameters_across),
            radius_spread: self.radius_spread,
            porosity: self.porosity,
            seed: self.seed,
        }
    }
}

/// A calibration: the targets, the prism, the starting micro-parameters, the tolerance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSpec {
    /// The macro properties to hit.
    pub target: MacroProperties,
    /// The prism they are measured on.
    pub prism: Prism,
    /// The starting micro-parameters (and the ones held: ρ, ks/kn, friction, γ_int). Default
    /// the paper's Table 1.
    #[serde(default)]
    pub start: Material,
    /// Largest relative misfit accepted on each property [1]. Default 0.02.
    #[serde(default = "d_tolerance")]
    pub tolerance: f64,
    /// Most evaluations (each a compression and a tension run) [-]. Default 12.
    #[serde(default = "d_max_evaluations")]
    pub max_evaluations: u64,
    /// The time step and damping of the runs (a `[time]` table; gravity must stay 0). Default
    /// the uniaxial protocol's: dt = 0.5·min R/√(E/ρ), damping 0.4.
    #[serde(default)]
    pub time: crate::sim::TimeConfig,
    /// Whether the UCS is a target. Default true. With false, ks/kn is held at the start's and
    /// only E and σ_t are solved for; the UCS is measured and reported beside its target but
    /// not driven — for materials whose UCS/σ_t the model cannot reach with the cohesion given
    /// (with c held at 45 MPa and t ≈ 17 MPa, ≈ 8 at most at 10 diameters across; tie c to t
    /// with `cohesion_over_tensile` first; docs/bodies.md).
    #[serde(default = "d_true")]
    pub fit_ucs: bool,
    /// When set, the bond cohesion follows the bond tensile strength, c = this · t, at every
    /// evaluation [1]; otherwise c stays at the start's (Table 1's 45 MPa by default). The
    /// paper's Table 1 has c/t = 10. A strong rock calibrated with c held at 45 MPa while t
    /// rises to 17–19 MPa has c/t ≈ 2.5: its bonds then fail in shear under compression and
    /// cap the UCS (on the granite prism, ks/kn 0.3: UCS 86.6 MPa at c = 45 MPa, 99.3 MPa at
    /// c = 10·t; docs/bodies.md).
    #[serde(default)]
    pub cohesion_over_tensile: Option<f64>,
}

fn d_true() -> bool {
    true
}

impl CalibrationSpec {
    /// The misfits the calibration must bring within the tolerance: E, σ_t, and the UCS when
    /// it is a target (`fit_ucs`) [1].
    pub fn worst_misfit(&self, m: &MacroProperties) -> f64 {
        let r = m.rel_error(&self.target);
        let n = if self.fit_ucs { 3 } else { 2 };
        r[..n].iter().fold(0.0f64, |a, v| a.max(v.abs()))
    }

    /// Parse a calibration TOML (`[target]`, `[prism]`, optional `[start]`, `tolerance`,
    /// `max_evaluations`), checked.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let s: CalibrationSpec = toml::from_str(text).context("invalid calibration file")?;
        s.validate()?;
        Ok(s)
    }

    /// Check every field.
    pub fn validate(&self) -> Result<()> {
        self.target.validate("target")?;
        self.start.validate()?;
        let p = &self.prism;
        if !(p.diameters_across.is_finite() && p.diameters_across >= 2.0) {
            bail!(
                "prism.diameters_across = {} must be ≥ 2",
                p.diameters_across
            );
        }
        p.generate_spec().validate()?;
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            bail!("tolerance = {} must be in (0, 1)", self.tolerance);
        }
        if self.time.gravity_m_s2 != [0.0; 3] {
            bail!("time.gravity_m_s2 must be 0: the prism is tested without gravity");
        }
        if let Some(r) = self.cohesion_over_tensile
            && !(r.is_finite() && r > 0.0)
        {
            bail!("cohesion_over_tensile = {r} must be a positive number");
        }
        if self.max_evaluations == 0 || self.max_evaluations > 100 {
            bail!(
                "max_evaluations = {} must be in 1..=100",
                self.max_evaluations
            );
        }
        Ok(())
    }
}

/// One evaluation of the micro-parameters: both runs and what they gave.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    /// 0-based index, in the order evaluated.
    pub index: usize,
    /// The micro-parameters evaluated.
    pub material: Material,
    /// What the two runs gave.
    pub measured: MacroProperties,
    /// (measured / target − 1) for E, σ_t, UCS [1].
    pub rel_error: [f64; 3],
    /// The compression run.
    pub compression: UniaxialSummary,
    /// The tension run.
    pub tension: UniaxialSummary,
    /// The compression run's loading curve (step, strain, stress …).
    #[serde(skip)]
    pub compression_curve: Vec<crate::dem::experiment::uniaxial::Sample>,
    /// The tension run's loading curve.
    #[serde(skip)]
    pub tension_curve: Vec<crate::dem::experiment::uniaxial::Sample>,
}

/// The outcome of [`calibrate`].
#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    /// The spec it ran.
    pub spec: CalibrationSpec,
    /// Whether every property is within the tolerance.
    pub converged: bool,
    /// The best micro-parameters found (the last evaluation's when converged).
    pub material: Material,
    /// What they gave.
    pub measured: MacroProperties,
    /// Their relative misfits [1].
    pub rel_error: [f64; 3],
    /// Evaluations made [-].
    pub evaluations: usize,
    /// Spheres in the prism [-].
    pub particles: usize,
    /// Bonds at set-up [-].
    pub bonds: usize,
    /// The solver's termination, in words.
    pub termination: String,
}

/// The micro-parameters the solver moves: E_micro, t, ks/kn, taken from and put into a material.
fn params_of(m: &Material) -> Vector3<f64> {
    Vector3::new(
        m.young_modulus_pa.ln(),
        m.tensile_strength_pa.ln(),
        m.ks_over_kn.ln(),
    )
}

/// The material at micro-parameters `x` (logs), the rest from `base`; with `c_over_t` the
/// cohesion is c_over_t · t [Pa].
fn material_of(x: &Vector3<f64>, base: &Material, c_over_t: Option<f64>) -> Material {
    let tensile_strength_pa = x[1].exp();
    Material {
        young_modulus_pa: x[0].exp(),
        tensile_strength_pa,
        ks_over_kn: x[2].exp(),
        cohesion_pa: c_over_t.map_or(base.cohesion_pa, |r| r * tensile_strength_pa),
        ..*base
    }
}

/// The problem the solver sees: micro-parameters (logs) → macro misfits (logs), by two runs.
struct Uniaxial<'a> {
    spec: &'a CalibrationSpec,
    packing: &'a crate::sim::LoadedPacking,
    log: &'a dyn Log,
    on_eval: &'a mut dyn FnMut(&Evaluation) -> Result<()>,
    evaluations: Vec<(Material, MacroProperties)>,
}

impl Uniaxial<'_> {
    fn run(
        &self,
        material: Material,
        loading: Loading,
    ) -> Result<(
        UniaxialSummary,
        Vec<crate::dem::experiment::uniaxial::Sample>,
    )> {
        let spec = UniaxialSpec::new(loading);
        let cfg = SimConfig {
            material,
            packing: PackingConfig {
                generate: Some(self.spec.prism.generate_spec()),
                ..Default::default()
            },
            time: self.spec.time,
            experiment: ExperimentConfig::Uniaxial(spec),
            output: Default::default(),
            measure: Default::default(),
            body: None,
        };
        cfg.validate()?;
        let name = format!("calibration ({loading:?})");
        let (summary, samples, _, _) =
            run_config(&cfg, &spec, &name, self.packing.clone(), |_, _| {
                std::ops::ControlFlow::Continue(())
            })?;
        if let Some(why) = summary.result.incomplete(spec.max_steps) {
            bail!("{name}: incomplete uniaxial test: {why}");
        }
        Ok((summary, samples))
    }

    fn evaluate(&mut self, x: &Vector3<f64>) -> Result<Vector3<f64>> {
        let material = material_of(x, &self.spec.start, self.spec.cohesion_over_tensile);
        material.validate()?;
        let (compression, compression_curve) = self.run(material, Loading::Compression)?;
        let (tension, tension_curve) = self.run(material, Loading::Tension)?;
        let measured = MacroProperties {
            youngs_modulus_pa: compression
                .setup
                .free_length_modulus(compression.result.young_modulus_pa),
            tensile_strength_pa: tension.result.peak_stress_pa,
            ucs_pa: compression.result.peak_stress_pa,
        };
        let rel_error = measured.rel_error(&self.spec.target);
        let e = Evaluation {
            index: self.evaluations.len(),
            material,
            measured,
            rel_error,
            compression,
            tension,
            compression_curve,
            tension_curve,
        };
        self.log.info(&format!(
            "calibration {}: E_micro {:.4} GPa, t {:.4} MPa, ks/kn {:.4} → E {:.4} GPa ({:+.2} %), σ_t {:.4} MPa ({:+.2} %), UCS {:.3} MPa ({:+.2} %)",
            e.index,
            material.young_modulus_pa / 1e9,
            material.tensile_strength_pa / 1e6,
            material.ks_over_kn,
            measured.youngs_modulus_pa / 1e9,
            100.0 * rel_error[0],
            measured.tensile_strength_pa / 1e6,
            100.0 * rel_error[1],
            measured.ucs_pa / 1e6,
            100.0 * rel_error[2],
        ));
        (self.on_eval)(&e)?;
        self.evaluations.push((material, measured));
        let t = self.spec.target.to_vec();
        let m = measured.to_vec();
        // Without a UCS target its misfit is 0 to the solver: with J_0 = I the Broyden updates
        // then never couple ks/kn to the others, and its step stays exactly 0.
        Ok(Vector3::new(
            (m[0] / t[0]).ln(),
            (m[1] / t[1]).ln(),
            if self.spec.fit_ucs {
                (m[2] / t[2]).ln()
            } else {
                0.0
            },
        ))
    }
}

/// argmin's view of the problem: the cost is ½‖r‖², the residual vector the solver's own.
struct Residuals<'a, 'b>(std::cell::RefCell<&'b mut Uniaxial<'a>>);

impl Residuals<'_, '_> {
    fn residual(&self, x: &Vector3<f64>) -> Result<Vector3<f64>, Error> {
        self.0.borrow_mut().evaluate(x).map_err(Error::from)
    }
}

impl CostFunction for Residuals<'_, '_> {
    type Param = Vector3<f64>;
    type Output = f64;
    fn cost(&self, x: &Self::Param) -> Result<f64, Error> {
        Ok(0.5 * self.residual(x)?.norm_squared())
    }
}

/// The state of [`LogBroyden`]: parameters (logs), no gradient, Jacobian estimate, cost ½‖r‖².
pub type BroydenState = IterState<Vector3<f64>, (), Matrix3<f64>, (), (), f64>;

/// Broyden's method for the root of the macro misfits, in logarithms (see the module docs).
#[derive(Debug, Clone)]
pub struct LogBroyden {
    tolerance: f64,
    max_step: f64,
    j: Matrix3<f64>,
    r: Option<Vector3<f64>>,
}

impl LogBroyden {
    /// Stop when every |exp(r_i) − 1| ≤ `tolerance`; steps of at most `max_step` per parameter.
    pub fn new(tolerance: f64, max_step: f64) -> Self {
        LogBroyden {
            tolerance,
            max_step,
            j: Matrix3::identity(),
            r: None,
        }
    }

    fn within(&self, r: &Vector3<f64>) -> bool {
        r.iter().all(|v| (v.exp() - 1.0).abs() <= self.tolerance)
    }
}

impl<'a, 'b> Solver<Residuals<'a, 'b>, BroydenState> for LogBroyden {
    fn name(&self) -> &str {
        "Broyden (log misfits)"
    }

    fn init(
        &mut self,
        problem: &mut Problem<Residuals<'a, 'b>>,
        state: BroydenState,
    ) -> Result<(BroydenState, Option<KV>), Error> {
        let x = *state
            .get_param()
            .ok_or_else(|| argmin::core::ArgminError::NotInitialized {
                text: "LogBroyden needs a start: .param(x0)".into(),
            })?;
        let r = problem.problem("residual", |p| p.residual(&x))?;
        self.r = Some(r);
        Ok((state.cost(0.5 * r.norm_squared()).jacobian(self.j), None))
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<Residuals<'a, 'b>>,
        mut state: BroydenState,
    ) -> Result<(BroydenState, Option<KV>), Error> {
        let x = state
            .take_param()
            .ok_or_else(|| argmin::core::ArgminError::PotentialBug {
                text: "LogBroyden: no parameter in the state".into(),
            })?;
        let r = self
            .r
            .ok_or_else(|| argmin::core::ArgminError::PotentialBug {
                text: "LogBroyden: next_iter before init".into(),
            })?;
        let step = match self.j.try_inverse() {
            Some(inv) => -(inv * r),
            None => -r,
        };
        let m = self.max_step;
        let dx = step.map(|v| v.clamp(-m, m));
        let x1 = x + dx;
        let r1 = problem.problem("residual", |p| p.residual(&x1))?;
        let dr = r1 - r;
        let n2 = dx.norm_squared();
        if n2 > 0.0 {
            self.j += (dr - self.j * dx) * dx.transpose() / n2;
        }
        self.r = Some(r1);
        Ok((
            state
                .param(x1)
                .cost(0.5 * r1.norm_squared())
                .jacobian(self.j),
            None,
        ))
    }

    fn terminate(&mut self, _state: &BroydenState) -> TerminationStatus {
        match &self.r {
            Some(r) if self.within(r) => {
                TerminationStatus::Terminated(TerminationReason::SolverConverged)
            }
            _ => TerminationStatus::NotTerminated,
        }
    }
}

/// Calibrate: generate the prism (cached in `cache`), then evaluate micro-parameters until the
/// macro properties are within the tolerance or `max_evaluations` runs are spent; `on_eval`
/// sees (and may keep) every evaluation. Returns the best evaluation's parameters.
pub fn calibrate(
    spec: &CalibrationSpec,
    cache: Option<&std::path::Path>,
    log: &dyn Log,
    on_eval: &mut dyn FnMut(&Evaluation) -> Result<()>,
) -> Result<Calibration> {
    spec.validate()?;
    let cfg = SimConfig {
        material: spec.start,
        packing: PackingConfig {
            generate: Some(spec.prism.generate_spec()),
            ..Default::default()
        },
        time: spec.time,
        experiment: ExperimentConfig::Uniaxial(UniaxialSpec::new(Loading::Compression)),
        output: Default::default(),
        measure: Default::default(),
        body: None,
    };
    let packing = load_packing(&cfg, std::path::Path::new("."), cache)?;
    let particles = packing.packing.radius.len();
    let bonds = crate::sim::build_sim(&cfg, packing.packing.clone())?.n_bonds_initial;
    log.info(&format!(
        "calibration prism: {particles} spheres ({} diameters across its {} m width), {bonds} bonds; {}",
        spec.prism.diameters_across, spec.prism.box_m[0], packing.origin
    ));
    let mut problem = Uniaxial {
        spec,
        packing: &packing,
        log,
        on_eval,
        evaluations: Vec::new(),
    };
    let x0 = params_of(&spec.start);
    let outcome = {
        let res = Residuals(std::cell::RefCell::new(&mut problem));
        let solver = LogBroyden::new(spec.tolerance, std::f64::consts::LN_2);
        Executor::new(res, solver)
            .configure(|s| {
                s.param(x0)
                    .max_iters(spec.max_evaluations.saturating_sub(1))
            })
            .ctrlc(false)
            .timer(false)
            .run()
    };
    let termination = match &outcome {
        Ok(r) => match r.state().get_termination_status() {
            TerminationStatus::Terminated(TerminationReason::SolverConverged) => {
                "within the tolerance".to_string()
            }
            TerminationStatus::Terminated(TerminationReason::MaxItersReached) => {
                format!("{} evaluations spent", spec.max_evaluations)
            }
            s => format!("{s:?}"),
        },
        Err(e) => return Err(anyhow::anyhow!("{e:#}").context("calibration stopped")),
    };
    let worst = |m: &MacroProperties| spec.worst_misfit(m);
    let (material, measured) = *problem
        .evaluations
        .iter()
        .min_by(|a, b| worst(&a.1).total_cmp(&worst(&b.1)))
        .context("no evaluation was made")?;
    let rel_error = measured.rel_error(&spec.target);
    Ok(Calibration {
        spec: *spec,
        converged: worst(&measured) <= spec.tolerance,
        material,
        measured,
        rel_error,
        evaluations: problem.evaluations.len(),
        particles,
        bonds,
        termination,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_round_trip_through_logs() {
        let m = Material::default();
        let back = material_of(&params_of(&m), &m, None);
        assert!((back.young_modulus_pa / m.young_modulus_pa - 1.0).abs() < 1e-12);
        assert!((back.ks_over_kn / m.ks_over_kn - 1.0).abs() < 1e-12);
        assert_eq!(back.cohesion_pa, m.cohesion_pa);
    }

    #[test]
    fn cohesion_follows_the_tensile_strength_when_tied() {
        let m = Material::default();
        let mut x = params_of(&m);
        x[1] += 2f64.ln(); // t doubled
        let held = material_of(&x, &m, None);
        assert_eq!(held.cohesion_pa, m.cohesion_pa);
        let tied = material_of(&x, &m, Some(10.0));
        assert!((tied.tensile_strength_pa / (2.0 * m.tensile_strength_pa) - 1.0).abs() < 1e-12);
        assert!((tied.cohesion_pa / (10.0 * tied.tensile_strength_pa) - 1.0).abs() < 1e-12);
        let ok = "[target]\nyoungs_modulus_pa = 1e10\ntensile_strength_pa = 3e6\nucs_pa = 2e7\n[prism]\ndiameters_across = 5\n";
        for bad in ["-1.0", "0.0", "nan"] {
            let text = format!("cohesion_over_tensile = {bad}\n{ok}");
            let e = CalibrationSpec::from_toml_str(&text)
                .unwrap_err()
                .to_string();
            assert!(e.contains("cohesion_over_tensile"), "{e}");
        }
        let s =
            CalibrationSpec::from_toml_str(&format!("cohesion_over_tensile = 10\n{ok}")).unwrap();
        assert_eq!(s.cohesion_over_tensile, Some(10.0));
    }

    #[test]
    fn specs_are_checked() {
        let ok = "[target]\nyoungs_modulus_pa = 1e10\ntensile_strength_pa = 3e6\nucs_pa = 2e7\n[prism]\ndiameters_across = 5\n";
        let s = CalibrationSpec::from_toml_str(ok).unwrap();
        assert_eq!(s.prism.box_m, [0.05, 0.05, 0.1]);
        assert_eq!(s.tolerance, 0.02);
        let bad = ok.replace("ucs_pa = 2e7", "ucs_pa = -2e7");
        let e = CalibrationSpec::from_toml_str(&bad)
            .unwrap_err()
            .to_string();
        assert!(e.contains("target.ucs_pa = -20000000"), "{e}");
        let bad = ok.replace("diameters_across = 5", "diameters_across = 1");
        assert!(CalibrationSpec::from_toml_str(&bad).is_err());
        let typo = ok.replace("[prism]", "[prism]\nseeed = 3");
        assert!(CalibrationSpec::from_toml_str(&typo).is_err());
    }
}
