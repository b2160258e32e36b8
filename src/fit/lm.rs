//! Levenberg–Marquardt as an argmin [`Solver`], on fixed-size nalgebra types.
//!
//! The problem gives, in one pass over the data, the residual sum of squares, the Gauss–Newton
//! matrix JᵀJ and the gradient half Jᵀr ([`NormalEquations`], the least-squares sibling of argmin's
//! `Jacobian` trait). The iterate is an [`SVector<f64, 4>`]; parameters that are not free are
//! masked (their row and column of the damped matrix are the identity and their step is zero), so
//! nothing is reallocated and an iteration allocates nothing on the heap.
//!
//! # Step, damping and stopping rule
//! ```text
//! cost        F(q) = ‖r(q)‖²                                   (the residual sum of squares)
//! step h      (JᵀJ + λ·D²) h = −Jᵀr                            Cholesky of a 4×4, free block only
//! D²          D²_jj = max over iterations of (JᵀJ)_jj         (MINPACK's column-norm scaling, mode 1)
//! predicted   pred = F − ‖r + J h‖² = hᵀJᵀJ h + 2λ·hᵀD²h  (> 0)
//! actual      act  = F(q) − F(q + h)
//! gain        ρ = act / pred
//! accept      ρ > 10⁻⁴:  q ← q + h,  λ ← λ·max(1/3, 1 − (2ρ − 1)³),  ν ← 2
//! reject      otherwise: λ ← λ·ν,  ν ← 2ν,  and solve again (same iteration)
//! λ₀          10⁻³ (relative to D², i.e. Marquardt's scaled damping)
//! ```
//! The λ update is Nielsen's (1999; Madsen, Nielsen & Tingleff 2004, §3.2), the smooth form of
//! the trust-region radius update of Moré (1978) that MINPACK's `lmder` uses; D² is the same
//! scaling as MINPACK's. The stopping tests are MINPACK's (Moré, Garbow & Hillstrom 1980, §2),
//! relative and scale-free:
//! ```text
//! ftol   act ≤ ftol·F  and  pred ≤ ftol·F  (an accepted step, ρ ≤ 2)   relative reduction of F
//! xtol   ‖D h‖ ≤ xtol·(‖D q‖ + xtol)                                       relative step
//! gtol   max_j |(Jᵀr)_j| / (‖J_j‖·‖r‖) ≤ gtol                               cosine of r with J's columns
//! F = 0  exact fit
//! ```
//! Any of them terminates with `SolverConverged`. When λ grows past 10³⁰ without an acceptable
//! step the cost cannot be reduced at machine precision: this is also reported as converged
//! (MINPACK's info 6–7: "tolerances too small, no further reduction possible"). A problem may
//! also stop the run early ([`NormalEquations::ran_off`]: the arctan of Equation 8 has become a
//! step), terminating with `SolverExit(`[`RAN_OFF`]`)`.

use argmin::core::{
    Error, IterState, KV, Problem, Solver, State, TerminationReason, TerminationStatus,
};
use nalgebra::{Cholesky, SMatrix, SVector};

/// Parameter (and gradient) vector of the solver.
pub type Vec4 = SVector<f64, 4>;
/// Gauss–Newton matrix JᵀJ.
pub type Mat4 = SMatrix<f64, 4, 4>;

/// The argmin state of this solver: parameters, gradient Jᵀr, no Jacobian stored, JᵀJ as the
/// "Hessian", no residual vector, cost F = ‖r‖².
pub type LmState = IterState<Vec4, Vec4, (), Mat4, (), f64>;

/// Why a run stopped early because the problem ran off (see [`NormalEquations::ran_off`]).
pub const RAN_OFF: &str = "ran off to the edge";

/// The residual sum of squares and the normal equations at a point, in one pass over the data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linearisation {
    /// F = ‖r‖² [1].
    pub cost: f64,
    /// JᵀJ (zero rows and columns for fixed parameters).
    pub jtj: Mat4,
    /// Jᵀr (zero for fixed parameters).
    pub jtr: Vec4,
}

/// A least-squares problem as Levenberg–Marquardt needs it.
pub trait NormalEquations {
    /// F, JᵀJ and Jᵀr at `q`; an error when the residuals are not finite.
    fn linearise(&self, q: &Vec4) -> Result<Linearisation, Error>;
    /// Free-parameter mask: masked entries never move.
    fn free(&self) -> [bool; 4];
    /// Whether the solution has run off to where the model degenerates; the run stops there.
    fn ran_off(&self, _q: &Vec4) -> bool {
        false
    }
}

/// Levenberg–Marquardt settings and its damping state (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevenbergMarquardt {
    ftol: f64,
    xtol: f64,
    gtol: f64,
    lambda0: f64,
    // Damping state.
    lambda: f64,
    nu: f64,
    d2: Vec4,
    lin: Option<Linearisation>,
    converged: bool,
    ran_off: bool,
}

impl Default for LevenbergMarquardt {
    fn default() -> Self {
        Self {
            ftol: 1e-10,
            xtol: 1e-10,
            gtol: 1e-10,
            lambda0: 1e-3,
            lambda: 1e-3,
            nu: 2.0,
            d2: Vec4::zeros(),
            lin: None,
            converged: false,
            ran_off: false,
        }
    }
}

/// λ past which no acceptable step exists at machine precision.
const LAMBDA_MAX: f64 = 1e30;
/// Minimum gain ratio of an accepted step.
const RHO_ACCEPT: f64 = 1e-4;

impl LevenbergMarquardt {
    /// Default tolerances: ftol = xtol = gtol = 10⁻¹⁰, λ₀ = 10⁻³.
    pub fn new() -> Self {
        Self::default()
    }

    /// Set ftol, xtol and gtol (each in (0, 1)).
    pub fn with_tolerances(mut self, ftol: f64, xtol: f64, gtol: f64) -> Result<Self, Error> {
        for (name, v) in [("ftol", ftol), ("xtol", xtol), ("gtol", gtol)] {
            if !(v > 0.0 && v < 1.0) {
                return Err(argmin::core::ArgminError::InvalidParameter {
                    text: format!(
                        "LevenbergMarquardt: {name} must be in (0, 1), got {v}; use e.g. 1e-10"
                    ),
                }
                .into());
            }
        }
        self.ftol = ftol;
        self.xtol = xtol;
        self.gtol = gtol;
        Ok(self)
    }

    fn gtol_met(&self, lin: &Linearisation, free: &[bool; 4]) -> bool {
        let rnorm = lin.cost.sqrt();
        if rnorm == 0.0 {
            return true;
        }
        (0..4).filter(|&j| free[j]).all(|j| {
            let cn = lin.jtj[(j, j)].sqrt();
            cn == 0.0 || (lin.jtr[j] / (cn * rnorm)).abs() <= self.gtol
        })
    }
}

/// Solve (A + λ·diag(d2)) h = −g on the free block; `None` when the matrix is not positive definite.
#[inline]
fn damped_step(lin: &Linearisation, d2: &Vec4, lambda: f64, free: &[bool; 4]) -> Option<Vec4> {
    let mut m = lin.jtj;
    let mut rhs = -lin.jtr;
    for j in 0..4 {
        if free[j] {
            m[(j, j)] += lambda * d2[j];
        } else {
            for k in 0..4 {
                m[(j, k)] = 0.0;
                m[(k, j)] = 0.0;
            }
            m[(j, j)] = 1.0;
            rhs[j] = 0.0;
        }
    }
    let h = Cholesky::new(m)?.solve(&rhs);
    h.iter().all(|v| v.is_finite()).then_some(h)
}

impl<O: NormalEquations> Solver<O, LmState> for LevenbergMarquardt {
    fn name(&self) -> &str {
        "Levenberg-Marquardt"
    }

    fn init(
        &mut self,
        problem: &mut Problem<O>,
        state: LmState,
    ) -> Result<(LmState, Option<KV>), Error> {
        let q = *state
            .get_param()
            .ok_or_else(|| argmin::core::ArgminError::NotInitialized {
                text: "LevenbergMarquardt needs a start: configure the state with .param(q0)"
                    .into(),
            })?;
        let lin = problem.problem("linearise_count", |p| p.linearise(&q))?;
        self.lambda = self.lambda0;
        self.nu = 2.0;
        self.d2 = lin.jtj.diagonal().map(|v| if v > 0.0 { v } else { 1.0 });
        self.lin = Some(lin);
        self.converged = false;
        self.ran_off = false;
        let free = problem
            .problem
            .as_ref()
            .map(|p| p.free())
            .unwrap_or([true; 4]);
        self.converged = self.gtol_met(&lin, &free);
        Ok((
            state.cost(lin.cost).gradient(lin.jtr).hessian(lin.jtj),
            None,
        ))
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<O>,
        mut state: LmState,
    ) -> Result<(LmState, Option<KV>), Error> {
        let q = state
            .take_param()
            .ok_or_else(|| argmin::core::ArgminError::PotentialBug {
                text: "LevenbergMarquardt: no parameter in the state".into(),
            })?;
        let lin = self
            .lin
            .ok_or_else(|| argmin::core::ArgminError::PotentialBug {
                text: "LevenbergMarquardt: next_iter before init".into(),
            })?;
        let free = problem
            .problem
            .as_ref()
            .map(|p| p.free())
            .unwrap_or([true; 4]);
        // MINPACK's scaling: the running maximum of the column norms.
        for j in 0..4 {
            self.d2[j] = self.d2[j].max(lin.jtj[(j, j)]);
        }
        loop {
            if self.lambda > LAMBDA_MAX {
                // No step reduces F at machine precision.
                self.converged = true;
                return Ok((state.param(q), None));
            }
            let Some(h) = damped_step(&lin, &self.d2, self.lambda, &free) else {
                self.lambda *= self.nu;
                self.nu *= 2.0;
                continue;
            };
            let pred = (h.dot(&(lin.jtj * h))
                + 2.0 * self.lambda * h.dot(&self.d2.component_mul(&h)))
            .max(0.0);
            let qn = q + h;
            let trial = problem.problem("linearise_count", |p| p.linearise(&qn));
            let trial = match trial {
                Ok(t) if t.cost.is_finite() => t,
                _ => {
                    self.lambda *= self.nu;
                    self.nu *= 2.0;
                    continue;
                }
            };
            let act = lin.cost - trial.cost;
            let rho = if pred > 0.0 { act / pred } else { -1.0 };
            if rho > RHO_ACCEPT {
                self.lambda *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
                self.nu = 2.0;
                let dh = self.d2.map(f64::sqrt).component_mul(&h).norm();
                let dq = self.d2.map(f64::sqrt).component_mul(&qn).norm();
                let ftol_met =
                    act <= self.ftol * lin.cost && pred <= self.ftol * lin.cost && rho <= 2.0;
                let xtol_met = dh <= self.xtol * (dq + self.xtol);
                self.converged =
                    trial.cost == 0.0 || ftol_met || xtol_met || self.gtol_met(&trial, &free);
                self.ran_off = problem.problem.as_ref().is_some_and(|p| p.ran_off(&qn));
                self.lin = Some(trial);
                return Ok((
                    state
                        .param(qn)
                        .cost(trial.cost)
                        .gradient(trial.jtr)
                        .hessian(trial.jtj),
                    None,
                ));
            }
            // Rejected: the same point, more damping. A rejected step that is already below the
            // relative step tolerance means q is a minimum at this precision.
            let dh = self.d2.map(f64::sqrt).component_mul(&h).norm();
            let dq = self.d2.map(f64::sqrt).component_mul(&q).norm();
            if dh <= self.xtol * (dq + self.xtol) && act.abs() <= self.ftol * lin.cost {
                self.converged = true;
                return Ok((state.param(q), None));
            }
            self.lambda *= self.nu;
            self.nu *= 2.0;
        }
    }

    fn terminate(&mut self, _state: &LmState) -> TerminationStatus {
        if self.ran_off {
            TerminationStatus::Terminated(TerminationReason::SolverExit(RAN_OFF.into()))
        } else if self.converged {
            TerminationStatus::Terminated(TerminationReason::SolverConverged)
        } else {
            TerminationStatus::NotTerminated
        }
    }
}
