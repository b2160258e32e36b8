//! The least-squares problem of Equation 8 as argmin sees it: weighted residuals over the free
//! (and possibly bound-transformed) parameters, with the analytic Jacobian.

use argmin::core::{Error, Jacobian, Operator};
use nalgebra::{DMatrix, DVector};

use crate::law::ArctanLaw;

/// Which parameters are free, their fixed values, and optional box bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parametrisation {
    /// Free flags for (a, b, c, d).
    pub free: [bool; 4],
    /// Values of the parameters (fixed ones keep these; free ones start from them).
    pub base: [f64; 4],
    /// Optional (lo, hi) bounds per parameter, enforced by a smooth transform
    /// p = lo + (hi − lo)·(1 + tanh q)/2.
    pub bounds: [Option<(f64, f64)>; 4],
}

impl Parametrisation {
    /// Indices of the free parameters.
    pub fn free_indices(&self) -> Vec<usize> {
        (0..4).filter(|&k| self.free[k]).collect()
    }

    /// Internal vector q of the starting point.
    pub fn to_internal(&self, p: [f64; 4]) -> DVector<f64> {
        let idx = self.free_indices();
        DVector::from_iterator(
            idx.len(),
            idx.iter().map(|&k| match self.bounds[k] {
                None => p[k],
                Some((lo, hi)) => {
                    let u = (2.0 * (p[k] - lo) / (hi - lo) - 1.0).clamp(-1.0 + 1e-9, 1.0 - 1e-9);
                    u.atanh()
                }
            }),
        )
    }

    /// Full parameters from q, and dp/dq for each free parameter.
    pub fn to_params(&self, q: &DVector<f64>) -> ([f64; 4], Vec<f64>) {
        let mut p = self.base;
        let mut dp = Vec::with_capacity(q.len());
        for (j, k) in self.free_indices().into_iter().enumerate() {
            match self.bounds[k] {
                None => {
                    p[k] = q[j];
                    dp.push(1.0);
                }
                Some((lo, hi)) => {
                    let t = q[j].tanh();
                    p[k] = lo + (hi - lo) * 0.5 * (1.0 + t);
                    dp.push((hi - lo) * 0.5 * (1.0 - t * t));
                }
            }
        }
        (p, dp)
    }
}

/// Residuals r_i = √w_i·(f(ω_i) − y_i).
#[derive(Debug, Clone)]
pub struct LawProblem<'a> {
    /// Twist angles [rad].
    pub omega: &'a [f64],
    /// Observed S/T [1].
    pub y: &'a [f64],
    /// √weights, or empty for unit weights.
    pub sqrt_w: &'a [f64],
    /// Free parameters and bounds.
    pub param: Parametrisation,
}

impl LawProblem<'_> {
    #[inline]
    fn w(&self, i: usize) -> f64 {
        if self.sqrt_w.is_empty() {
            1.0
        } else {
            self.sqrt_w[i]
        }
    }

    /// Residual vector at full parameters `p`.
    pub fn residuals(&self, p: [f64; 4]) -> DVector<f64> {
        let law = ArctanLaw::from_array(p);
        DVector::from_iterator(
            self.omega.len(),
            (0..self.omega.len()).map(|i| self.w(i) * (law.eval(self.omega[i]) - self.y[i])),
        )
    }

    /// Jacobian of the residuals with respect to the free full parameters (no transform), n × k.
    pub fn jacobian_params(&self, p: [f64; 4]) -> DMatrix<f64> {
        let law = ArctanLaw::from_array(p);
        let idx = self.param.free_indices();
        let mut j = DMatrix::zeros(self.omega.len(), idx.len());
        for i in 0..self.omega.len() {
            let g = law.jacobian(self.omega[i]);
            for (c, &k) in idx.iter().enumerate() {
                j[(i, c)] = self.w(i) * g[k];
            }
        }
        j
    }
}

fn check_finite(p: &[f64; 4]) -> Result<(), Error> {
    if p.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(argmin::core::ArgminError::InvalidParameter {
            text: format!("parameters became non-finite: {p:?}"),
        }
        .into())
    }
}

impl Operator for LawProblem<'_> {
    type Param = DVector<f64>;
    type Output = DVector<f64>;

    fn apply(&self, q: &Self::Param) -> Result<Self::Output, Error> {
        let (p, _) = self.param.to_params(q);
        check_finite(&p)?;
        Ok(self.residuals(p))
    }
}

impl Jacobian for LawProblem<'_> {
    type Param = DVector<f64>;
    type Jacobian = DMatrix<f64>;

    fn jacobian(&self, q: &Self::Param) -> Result<Self::Jacobian, Error> {
        let (p, dp) = self.param.to_params(q);
        check_finite(&p)?;
        let mut j = self.jacobian_params(p);
        for (c, d) in dp.iter().enumerate() {
            j.column_mut(c).scale_mut(*d);
        }
        Ok(j)
    }
}
