//! Interval mode: the paper's arithmetic, and the check that it reproduces the printed ranges.
//!
//! # Formula
//! ```text
//! T = S / f(ω)                       f: Equation 8 (crate::law), ω in rad, S and T in m
//! box:        [min, max] of S/f(ω) over S ∈ {S_lo, S_hi}, ω ∈ {ω_lo, ω_hi}
//! mean_angle: [S_lo / f(ω̄), S_hi / f(ω̄)]       (Table 3: S_lo,hi = L ∓ sd, ω̄ the mean angle)
//! ```
//! f is monotone in ω (an arctan), so the corners give the exact extremes over the whole box.
//!
//! # Reproduction tolerance
//! A computed bound reproduces a printed one when
//! `|ours − printed| ≤ max(½ · resolution, REPRODUCTION_REL_TOL · printed)`, where the resolution
//! is one unit of the last printed digit (10 m for `6.77 km`). Half a unit is the paper's printed
//! precision. The 1 % floor absorbs the paper's own rounding of intermediate values, for figures
//! printed with few digits and for the two bounds whose printed digits are off beyond rounding:
//! Greendale East 6205 m printed as 6250 m (0.72 %, a likely transposition of digits) and
//! Superstition Hills 8.975 km printed as 8.96 km (0.17 %). The bounds that are not reproduced
//! are off by 4 % or more (Johnson and Homestead Valleys' upper bound 14.01 vs 14.6 km), so the
//! verdicts do not hinge on the exact value of the tolerance.

use serde::{Deserialize, Serialize};

use super::InversionError;
use super::catalogue::{IntervalRule, PaperRange, System};
use crate::law::{ArctanLaw, LawError};

/// Relative tolerance on a printed bound, on top of its printed precision; see the module docs.
pub const REPRODUCTION_REL_TOL: f64 = 0.01;

/// A thickness interval \[m\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Lower bound \[m\].
    pub lo_m: f64,
    /// Upper bound \[m\].
    pub hi_m: f64,
}

/// Extremes of T = S/f(ω) over the corners of `[s_lo, s_hi] × [omega_lo, omega_hi]`
/// (S in any length unit, T in the same unit; ω in rad).
///
/// Errors when an end angle is outside (0, π/2) or the law gives f(ω) ≤ 0 there.
pub fn thickness_interval(
    law: &ArctanLaw,
    (s_lo, s_hi): (f64, f64),
    (omega_lo, omega_hi): (f64, f64),
) -> Result<(f64, f64), LawError> {
    let r_lo = law.ratio_checked(omega_lo)?;
    let r_hi = law.ratio_checked(omega_hi)?;
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in [s_lo, s_hi] {
        for r in [r_lo, r_hi] {
            let t = s / r;
            lo = lo.min(t);
            hi = hi.max(t);
        }
    }
    Ok((lo, hi))
}

/// Interval mode for one catalogue system, following its [`IntervalRule`].
pub fn interval(system: &System, law: &ArctanLaw) -> Result<Interval, InversionError> {
    let s = system.spacing.ends();
    let w = match system.interval_rule {
        IntervalRule::Box => system.omega.ends(),
        IntervalRule::MeanAngle => (system.omega.centre(), system.omega.centre()),
    };
    let (lo_m, hi_m) = thickness_interval(law, s, w).map_err(|cause| InversionError::Law {
        system: system.id.clone(),
        cause,
    })?;
    Ok(Interval { lo_m, hi_m })
}

/// How one computed bound compares with the printed one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoundCheck {
    /// Our value \[m\].
    pub ours_m: f64,
    /// The paper's printed value \[m\].
    pub paper_m: f64,
    /// (ours − paper)/paper \[1\].
    pub rel_diff: f64,
    /// Within the tolerance of the module docs.
    pub reproduced: bool,
}

impl BoundCheck {
    fn new(ours_m: f64, paper_m: f64, resolution_m: f64) -> Self {
        let tol = (0.5 * resolution_m).max(REPRODUCTION_REL_TOL * paper_m.abs());
        // A hair of slack so that an exact half-unit tie (e.g. 2.15 vs 2.1) is not decided by
        // the last bit of a binary fraction.
        let reproduced = (ours_m - paper_m).abs() <= tol * (1.0 + 1e-9);
        BoundCheck {
            ours_m,
            paper_m,
            rel_diff: (ours_m - paper_m) / paper_m,
            reproduced,
        }
    }
}

/// Our interval against the paper's printed range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reproduction {
    /// Lower bound.
    pub lo: BoundCheck,
    /// Upper bound.
    pub hi: BoundCheck,
}

impl Reproduction {
    /// Compare `ours` with `paper`.
    pub fn new(ours: &Interval, paper: &PaperRange) -> Self {
        Reproduction {
            lo: BoundCheck::new(ours.lo_m, paper.lo_m, paper.lo_resolution_m),
            hi: BoundCheck::new(ours.hi_m, paper.hi_m, paper.hi_resolution_m),
        }
    }

    /// Both bounds reproduced.
    pub fn reproduced(&self) -> bool {
        self.lo.reproduced && self.hi.reproduced
    }

    /// Empty when reproduced, else which bound differs, with both numbers
    /// (e.g. `upper bound: ours 14009 m, paper 14600 m (−4.0 %)`).
    pub fn discrepancy(&self) -> String {
        let mut parts = Vec::new();
        for (name, b) in [("lower", &self.lo), ("upper", &self.hi)] {
            if !b.reproduced {
                parts.push(format!(
                    "{name} bound: ours {:.0} m, paper {:.0} m ({:+.1} %)",
                    b.ours_m,
                    b.paper_m,
                    100.0 * b.rel_diff
                ));
            }
        }
        parts.join("; ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_of_a_box() {
        let law = ArctanLaw::PUBLISHED;
        let (lo, hi) = thickness_interval(
            &law,
            (5330.0, 5330.0),
            (15f64.to_radians(), 18f64.to_radians()),
        )
        .unwrap();
        assert!(
            (lo - 6205.15).abs() < 0.01 && (hi - 9202.50).abs() < 0.01,
            "{lo} {hi}"
        );
        assert!(thickness_interval(&law, (1.0, 2.0), (0.0, 0.1)).is_err());
        let shifted = ArctanLaw { d: 0.0, ..law };
        assert!(matches!(
            thickness_interval(&shifted, (1.0, 2.0), (0.1, 0.2)),
            Err(LawError::NonPositiveRatio { .. })
        ));
    }

    #[test]
    fn tolerance_combines_precision_and_relative_floor() {
        // Printed precision: 2.176 km printed as 2.2 km (resolution 100 m) is reproduced,
        // although it is 1.1 % off.
        assert!(BoundCheck::new(2176.0, 2200.0, 100.0).reproduced);
        // Relative floor: 6205 m vs 6250 m (0.72 %).
        assert!(BoundCheck::new(6205.0, 6250.0, 1.0).reproduced);
        // 4 % off is not.
        assert!(!BoundCheck::new(14009.0, 14600.0, 100.0).reproduced);
    }
}
