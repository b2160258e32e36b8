//! Equation 8 of Donzé et al.: the arctan law linking the spacing-to-thickness ratio S/T of
//! en-echelon fractures to their twist angle ω.
//!
//! # Formula
//! ```text
//! S/T = f(ω) = a · atan((b·ω − c)·π) + d
//!
//!   ω        twist angle between the fractures and the parent fault [rad]
//!   S/T      spacing over thickness of the brittle layer [1]
//!   a, d     amplitude and offset [1]; b [1/rad]; c [1]
//!   published: a = 1.2, b = 5/2, c = 1, d = π/2 (the paper's numbers come out only with ω in radians)
//! ```
//! Asymptotes: `d ± a·π/2` (−0.314 and 3.456 for the published constants).
//! Inverse: `ω = (tan((S/T − d)/a)/π + c)/b`, defined for `d − a·π/2 < S/T < d + a·π/2`.

use std::f64::consts::{FRAC_PI_2, PI};

use serde::{Deserialize, Serialize};

/// Errors of the law's evaluation and inversion.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum LawError {
    /// The angle is not finite or lies outside the open interval (0, π/2).
    #[error("twist angle {omega_deg}° is outside (0°, 90°)")]
    AngleOutOfRange {
        /// The offending angle [deg].
        omega_deg: f64,
    },
    /// S/T lies outside the open range of the law, so no angle maps to it.
    #[error("S/T = {s_over_t} is outside the range of the law ({lo:.4}, {hi:.4})")]
    RatioOutOfRange {
        /// The offending ratio [1].
        s_over_t: f64,
        /// Lower asymptote d − |a|·π/2 [1].
        lo: f64,
        /// Upper asymptote d + |a|·π/2 [1].
        hi: f64,
    },
    /// The law predicts S/T ≤ 0 at this angle, so no positive thickness follows from it.
    #[error("the law gives S/T = {s_over_t:.4} ≤ 0 at ω = {omega_deg}°: no positive thickness")]
    NonPositiveRatio {
        /// The angle [deg].
        omega_deg: f64,
        /// The predicted ratio [1].
        s_over_t: f64,
    },
    /// Degenerate parameters (a = 0 or b = 0, or non-finite) make the law non-invertible.
    #[error("the law with a = {a}, b = {b} is not invertible")]
    Degenerate {
        /// Amplitude [1].
        a: f64,
        /// Slope [1/rad].
        b: f64,
    },
}

/// The four parameters of Equation 8. See the [module docs](self) for the formula and units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ArctanLaw {
    /// Amplitude [1].
    pub a: f64,
    /// Slope of the arctan argument [1/rad].
    pub b: f64,
    /// Offset of the arctan argument [1].
    pub c: f64,
    /// Vertical offset [1].
    pub d: f64,
}

/// Names of the parameters, in the order of [`ArctanLaw::to_array`].
pub const PARAM_NAMES: [&str; 4] = ["a", "b", "c", "d"];

impl Default for ArctanLaw {
    fn default() -> Self {
        Self::PUBLISHED
    }
}

impl ArctanLaw {
    /// The published constants of Equation 8: a = 1.2, b = 5/2, c = 1, d = π/2.
    pub const PUBLISHED: ArctanLaw = ArctanLaw {
        a: 1.2,
        b: 2.5,
        c: 1.0,
        d: FRAC_PI_2,
    };

    /// Parameters as `[a, b, c, d]`.
    pub fn to_array(&self) -> [f64; 4] {
        [self.a, self.b, self.c, self.d]
    }

    /// Parameters from `[a, b, c, d]`.
    pub fn from_array(p: [f64; 4]) -> Self {
        Self {
            a: p[0],
            b: p[1],
            c: p[2],
            d: p[3],
        }
    }

    /// True when all four parameters are finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }

    /// S/T at twist angle `omega` [rad]. No domain check: see [`ArctanLaw::ratio_checked`].
    #[inline]
    pub fn eval(&self, omega: f64) -> f64 {
        self.a * ((self.b * omega - self.c) * PI).atan() + self.d
    }

    /// Partial derivatives of S/T with respect to (a, b, c, d) at `omega` [rad].
    #[inline]
    pub fn jacobian(&self, omega: f64) -> [f64; 4] {
        let u = (self.b * omega - self.c) * PI;
        let g = 1.0 / (1.0 + u * u);
        [u.atan(), self.a * PI * omega * g, -self.a * PI * g, 1.0]
    }

    /// dS/T / dω at `omega` [1/rad].
    #[inline]
    pub fn slope(&self, omega: f64) -> f64 {
        let u = (self.b * omega - self.c) * PI;
        self.a * self.b * PI / (1.0 + u * u)
    }

    /// The open range of S/T the law can take, `(d − |a|π/2, d + |a|π/2)` [1].
    pub fn range(&self) -> (f64, f64) {
        let h = self.a.abs() * FRAC_PI_2;
        (self.d - h, self.d + h)
    }

    /// S/T at `omega` [rad], checking that ω ∈ (0, π/2) and that the ratio is positive, as a
    /// thickness inversion T = S / f(ω) needs.
    pub fn ratio_checked(&self, omega: f64) -> Result<f64, LawError> {
        check_angle(omega)?;
        let r = self.eval(omega);
        if r.is_nan() || r <= 0.0 || !r.is_finite() {
            return Err(LawError::NonPositiveRatio {
                omega_deg: omega.to_degrees(),
                s_over_t: r,
            });
        }
        Ok(r)
    }

    /// The twist angle [rad] at which the law gives `s_over_t`; errors outside the law's range.
    pub fn inverse(&self, s_over_t: f64) -> Result<f64, LawError> {
        if self.a == 0.0 || self.b == 0.0 || !self.is_finite() {
            return Err(LawError::Degenerate {
                a: self.a,
                b: self.b,
            });
        }
        let (lo, hi) = self.range();
        if !(s_over_t > lo && s_over_t < hi) {
            return Err(LawError::RatioOutOfRange { s_over_t, lo, hi });
        }
        Ok((((s_over_t - self.d) / self.a).tan() / PI + self.c) / self.b)
    }
}

/// Check that `omega` [rad] is finite and inside the open interval (0, π/2).
pub fn check_angle(omega: f64) -> Result<(), LawError> {
    if omega.is_finite() && omega > 0.0 && omega < FRAC_PI_2 {
        Ok(())
    } else {
        Err(LawError::AngleOutOfRange {
            omega_deg: omega.to_degrees(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const L: ArctanLaw = ArctanLaw::PUBLISHED;

    #[test]
    fn reference_points() {
        // Values computed by hand from the formula with ω in radians (MODEL-NOTES).
        assert!((L.eval(0.0) - 0.0556).abs() < 5e-5, "{}", L.eval(0.0));
        assert!((L.eval(22.918f64.to_radians()) - FRAC_PI_2).abs() < 1e-4);
        assert!(
            (L.eval(38f64.to_radians()) - 2.915).abs() < 5e-4,
            "{}",
            L.eval(38f64.to_radians())
        );
        let (lo, hi) = L.range();
        assert!((lo + 0.3142).abs() < 1e-4 && (hi - 3.4558).abs() < 1e-4);
    }

    #[test]
    fn inverse_round_trips() {
        for deg in [1.0, 10.0, 15.0, 22.9, 38.0, 60.0, 89.0] {
            let w = f64::to_radians(deg);
            let back = L.inverse(L.eval(w)).unwrap();
            assert!((back - w).abs() < 1e-10, "{deg}: {back}");
        }
        assert!(matches!(
            L.inverse(3.5),
            Err(LawError::RatioOutOfRange { .. })
        ));
        assert!(matches!(
            L.inverse(-0.4),
            Err(LawError::RatioOutOfRange { .. })
        ));
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let law = ArctanLaw {
            a: 0.8,
            b: 3.1,
            c: 1.3,
            d: 1.4,
        };
        for w in [0.1, 0.4, 0.7, 1.2] {
            let j = law.jacobian(w);
            let p = law.to_array();
            for k in 0..4 {
                let h = 1e-6;
                let mut hi = p;
                hi[k] += h;
                let mut lo = p;
                lo[k] -= h;
                let fd = (ArctanLaw::from_array(hi).eval(w) - ArctanLaw::from_array(lo).eval(w))
                    / (2.0 * h);
                assert!(
                    (fd - j[k]).abs() < 1e-6,
                    "param {k} at {w}: {fd} vs {}",
                    j[k]
                );
            }
            let fd = (law.eval(w + 1e-6) - law.eval(w - 1e-6)) / 2e-6;
            assert!((fd - law.slope(w)).abs() < 1e-6);
        }
    }

    #[test]
    fn checked_ratio_rejects_bad_angles() {
        assert!(matches!(
            L.ratio_checked(0.0),
            Err(LawError::AngleOutOfRange { .. })
        ));
        assert!(matches!(
            L.ratio_checked(95f64.to_radians()),
            Err(LawError::AngleOutOfRange { .. })
        ));
        assert!(matches!(
            L.ratio_checked(f64::NAN),
            Err(LawError::AngleOutOfRange { .. })
        ));
        let shifted = ArctanLaw { d: 0.0, ..L };
        assert!(matches!(
            shifted.ratio_checked(0.1),
            Err(LawError::NonPositiveRatio { .. })
        ));
        assert!(L.ratio_checked(0.3).unwrap() > 0.0);
    }
}
