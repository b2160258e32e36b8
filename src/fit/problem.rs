//! The least-squares problem of Equation 8 as the solver sees it: weighted residuals over the free
//! (and possibly bound-transformed) parameters, with the analytic Jacobian, reduced in one pass to
//! the normal equations on fixed-size types.
//!
//! ```text
//! r_i = √w_i·(f(ω_i; p) − y_i)        p = (a, b, c, d)
//! p_k = q_k                           unbounded free parameter
//! p_k = lo + (hi − lo)·(1 + tanh q_k)/2   bounded free parameter (dp/dq = (hi − lo)(1 − tanh² q_k)/2)
//! ```

use argmin::core::{CostFunction, Error};

use super::EDGE_B;
use super::lm::{Linearisation, Mat4, NormalEquations, Vec4};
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

    /// Internal vector q of a point `p` (fixed entries carry their value and never move).
    pub fn to_internal(&self, p: [f64; 4]) -> Vec4 {
        Vec4::from_fn(|k, _| match (self.free[k], self.bounds[k]) {
            (true, Some((lo, hi))) => {
                let u = (2.0 * (p[k] - lo) / (hi - lo) - 1.0).clamp(-1.0 + 1e-9, 1.0 - 1e-9);
                u.atanh()
            }
            _ => p[k],
        })
    }

    /// Full parameters from q, and dp/dq of each (0 for fixed parameters).
    #[inline]
    pub fn to_params(&self, q: &Vec4) -> ([f64; 4], [f64; 4]) {
        let mut p = self.base;
        let mut dp = [0.0; 4];
        for k in 0..4 {
            if !self.free[k] {
                continue;
            }
            match self.bounds[k] {
                None => {
                    p[k] = q[k];
                    dp[k] = 1.0;
                }
                Some((lo, hi)) => {
                    let t = q[k].tanh();
                    p[k] = lo + (hi - lo) * 0.5 * (1.0 + t);
                    dp[k] = (hi - lo) * 0.5 * (1.0 - t * t);
                }
            }
        }
        (p, dp)
    }
}

/// Residuals r_i = √w_i·(f(ω_i) − y_i).
#[derive(Debug, Clone, Copy)]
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

    /// Residual sum of squares at full parameters `p` [1].
    pub fn rss(&self, p: [f64; 4]) -> f64 {
        let law = ArctanLaw::from_array(p);
        (0..self.omega.len())
            .map(|i| (self.w(i) * (law.eval(self.omega[i]) - self.y[i])).powi(2))
            .sum()
    }

    /// ‖r‖², JᵀJ and Jᵀr at full parameters `p`, all four columns (no transform, no mask).
    #[inline]
    pub fn normal_equations(&self, p: [f64; 4]) -> Linearisation {
        let law = ArctanLaw::from_array(p);
        let mut jtj = Mat4::zeros();
        let mut jtr = Vec4::zeros();
        let mut cost = 0.0;
        for i in 0..self.omega.len() {
            let w = self.w(i);
            let om = self.omega[i];
            let u = (law.b * om - law.c) * std::f64::consts::PI;
            let at = u.atan();
            let g = w * law.a * std::f64::consts::PI / (1.0 + u * u);
            let r = w * (law.a * at + law.d - self.y[i]);
            let j = Vec4::new(w * at, g * om, -g, w);
            cost += r * r;
            jtr += j * r;
            // Upper triangle only; mirrored below.
            for c in 0..4 {
                for rr in 0..=c {
                    jtj[(rr, c)] += j[rr] * j[c];
                }
            }
        }
        for c in 0..4 {
            for rr in 0..c {
                jtj[(c, rr)] = jtj[(rr, c)];
            }
        }
        Linearisation { cost, jtj, jtr }
    }
}

fn non_finite(p: &[f64; 4]) -> Error {
    argmin::core::ArgminError::InvalidParameter {
        text: format!("parameters became non-finite: {p:?}"),
    }
    .into()
}

impl CostFunction for LawProblem<'_> {
    type Param = Vec4;
    type Output = f64;

    fn cost(&self, q: &Vec4) -> Result<f64, Error> {
        let (p, _) = self.param.to_params(q);
        if !p.iter().all(|v| v.is_finite()) {
            return Err(non_finite(&p));
        }
        Ok(self.rss(p))
    }
}

impl NormalEquations for LawProblem<'_> {
    fn linearise(&self, q: &Vec4) -> Result<Linearisation, Error> {
        let (p, dp) = self.param.to_params(q);
        if !p.iter().all(|v| v.is_finite()) {
            return Err(non_finite(&p));
        }
        let mut lin = self.normal_equations(p);
        // Chain rule through the transform; fixed parameters have dp = 0, which masks them.
        let d = Vec4::from(dp);
        lin.jtr.component_mul_assign(&d);
        lin.jtj = Mat4::from_fn(|r, c| lin.jtj[(r, c)] * d[r] * d[c]);
        Ok(lin)
    }

    fn free(&self) -> [bool; 4] {
        self.param.free
    }

    fn ran_off(&self, q: &Vec4) -> bool {
        let (p, _) = self.param.to_params(q);
        p[1].abs() > EDGE_B || p[2].abs() > EDGE_B
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_equations_match_explicit_products() {
        let omega = [0.2, 0.5, 0.7, 0.9, 1.1];
        let y = [0.3, 1.0, 2.0, 2.5, 2.9];
        let w = [1.0, 2.0, 0.5, 1.5, 1.0];
        let param = Parametrisation {
            free: [true, true, false, true],
            base: [1.1, 2.4, 0.9, 1.5],
            bounds: [None, Some((0.5, 6.0)), None, None],
        };
        let prob = LawProblem {
            omega: &omega,
            y: &y,
            sqrt_w: &w,
            param,
        };
        let q = param.to_internal(param.base);
        let lin = prob.linearise(&q).unwrap();
        let (p, dp) = param.to_params(&q);
        let law = ArctanLaw::from_array(p);
        let mut jtj = Mat4::zeros();
        let mut jtr = Vec4::zeros();
        let mut cost = 0.0;
        for i in 0..5 {
            let g = law.jacobian(omega[i]);
            let j = Vec4::from_fn(|k, _| w[i] * g[k] * dp[k]);
            let r = w[i] * (law.eval(omega[i]) - y[i]);
            cost += r * r;
            jtr += j * r;
            jtj += j * j.transpose();
        }
        assert!((lin.cost - cost).abs() < 1e-12);
        assert!((lin.jtr - jtr).norm() < 1e-12, "{} vs {}", lin.jtr, jtr);
        assert!((lin.jtj - jtj).norm() < 1e-12);
        // The fixed parameter c is masked out entirely.
        assert_eq!(lin.jtr[2], 0.0);
        assert!((0..4).all(|k| lin.jtj[(2, k)] == 0.0 && lin.jtj[(k, 2)] == 0.0));
        assert!((prob.cost(&q).unwrap() - cost).abs() < 1e-12);
    }
}
