//! Thickness of the brittle layer, T = S / f(ω), for catalogued and user faults.
//!
//! # Formula
//! ```text
//! T = S / f(ω)        f(ω) = a·atan((b·ω − c)·π) + d   (Equation 8, crate::law)
//!
//!   S   spacing of the en-echelon fractures, or segment length of a developed fault \[m\]
//!   ω   twist angle (or mean azimuth change between segments) \[rad\]
//!   T   thickness of the fractured brittle layer \[m\]
//! ```
//! Two modes:
//! - [`interval`] — the paper's arithmetic (extremes over the end points, or Table 3's
//!   `(L ± sd)/f(ω̄)`), checked against the printed ranges with a stated tolerance;
//! - [`band`] — Monte Carlo over S, ω and the law's bootstrap ensemble, giving the 2.5, 16, 50,
//!   84 and 97.5 % quantiles of T; seeded, parallel and thread-count independent.
//!
//! The [`catalogue`] module reads the systems (`datasets/catalogue.csv`, documented in
//! `docs/catalogue.md`). [`invert_catalogue`] runs both modes on every system.
//!
//! Where f(ω) ≤ 0 or ω is outside (0°, 90°) interval mode returns an error naming the system,
//! and band mode rejects and counts the draw: never a negative or infinite thickness.
//!
//! ```
//! use riedel::inversion::{invert_catalogue, BandOptions, Catalogue, LawSource};
//! let cat = Catalogue::paper();
//! let opts = BandOptions::new(2_000, 7).unwrap();
//! let res = invert_catalogue(&cat, &LawSource::Published, &opts).unwrap();
//! let hector = res.iter().find(|r| r.system.id == "hector_mine").unwrap();
//! assert!((hector.interval.lo_m - 6767.5).abs() < 1.0); // the paper prints 6.77 km
//! assert!(hector.reproduction.as_ref().unwrap().reproduced());
//! ```

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::fit::FitResult;
use crate::law::{ArctanLaw, LawError};

pub mod band;
pub mod catalogue;
pub mod interval;
pub mod self_consistent;

pub use band::{Band, BandOptions, QUANTILE_LEVELS, Quantiles};
pub use catalogue::{Body, Catalogue, Dist, IndependentEstimate, IntervalRule, Measured, System};
pub use interval::{Interval, REPRODUCTION_REL_TOL, Reproduction};

/// Errors of the inversion and of catalogue loading.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum InversionError {
    /// The CSV itself is malformed (a row with the wrong number of fields, a column named
    /// twice, not UTF-8), as the strict reader ([`crate::table`]) names it.
    #[error(transparent)]
    Table(#[from] crate::table::TableError),
    /// A required column is absent from the header.
    #[error("{origin}: missing column `{column}`{hint}")]
    MissingColumn {
        /// The file (or name) being read.
        origin: String,
        /// The column.
        column: String,
        /// ` (did you mean `x`?)` naming the nearest header, or empty.
        hint: String,
    },
    /// The header names a column the schema does not have (a typo is not ignored).
    #[error("{origin}: unknown column `{column}`{hint}; the schema is in docs/catalogue.md")]
    UnknownColumn {
        /// The file (or name) being read.
        origin: String,
        /// The column.
        column: String,
        /// ` (did you mean `x`?)` naming the nearest known column, or empty.
        hint: String,
    },
    /// A cell holds a value that fails validation.
    #[error("{origin}, row {row} (line {line}), column `{column}`, value `{value}`: {reason}")]
    BadValue {
        /// The file (or name) being read.
        origin: String,
        /// Data row, 1-based (the header is not counted).
        row: u64,
        /// Line in the file (1 is the header).
        line: u64,
        /// The column.
        column: String,
        /// The cell as written.
        value: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The catalogue has a header but no system.
    #[error("{origin}: no system in the catalogue")]
    Empty {
        /// The file (or name) being read.
        origin: String,
    },
    /// The law cannot be inverted for this system (ω outside (0°, 90°) or f(ω) ≤ 0).
    #[error("system `{system}`: {cause}")]
    Law {
        /// System id.
        system: String,
        /// The law's error (in the message, so not also a `source`: printed once).
        cause: LawError,
    },
    /// Band mode could not draw a physical sample.
    #[error(
        "system `{system}`: {tries} consecutive draws were rejected (S ≤ 0, ω outside (0°, 90°) or f(ω) ≤ 0); the inputs lie outside the law's domain"
    )]
    TooManyRejections {
        /// System id.
        system: String,
        /// Consecutive rejected draws.
        tries: u32,
    },
    /// A fit's bootstrap holds no converged replicate.
    #[error("fit `{label}` has a bootstrap but no converged replicate to draw from")]
    NoReplicates {
        /// The fit's label (its file name).
        label: String,
    },
    /// A fit fails the reliability rule ([`crate::fit::Reliability`]): no table is drawn from it.
    #[error(
        "fit `{label}` fails the reliability rule ({reason}): it drives no table or curve; refit with `riedel fit --free auto`, or pass --allow-unreliable-law to invert with it anyway"
    )]
    Unreliable {
        /// The fit's label.
        label: String,
        /// Why, in one line.
        reason: String,
    },
    /// A law has a non-finite parameter.
    #[error("fit `{label}`: law parameters are not finite ({law:?})")]
    NonFiniteLaw {
        /// The fit's label.
        label: String,
        /// The parameters.
        law: ArctanLaw,
    },
    /// Band mode asked for zero samples.
    #[error("the number of Monte-Carlo samples must be at least 1")]
    ZeroSamples,
    /// Band mode asked for more samples than its ceiling.
    #[error("{n} Monte-Carlo samples per system exceed the ceiling of {max}")]
    TooManySamples {
        /// Asked for.
        n: usize,
        /// The ceiling ([`band::MAX_SAMPLES`]).
        max: usize,
    },
}

/// The law used to invert: the published constants or a fit (with or without its bootstrap).
#[derive(Debug, Clone, PartialEq)]
pub enum LawSource {
    /// Equation 8 as published: a = 1.2, b = 5/2, c = 1, d = π/2.
    Published,
    /// A fit of Equation 8.
    Fit {
        /// Name for reports (the fit file's name).
        label: String,
        /// Best-fit parameters (interval mode; band mode too when `ensemble` is empty).
        point: ArctanLaw,
        /// Converged bootstrap replicates; band mode draws one per sample.
        ensemble: Vec<ArctanLaw>,
        /// ω range of the fit's data \[deg\] ([`FitResult::omega_range_deg`]); inverting outside
        /// it warns. `None` when unknown (a fit JSON from before the field existed).
        omega_range_deg: Option<[f64; 2]>,
        /// Whether the best fit is at the edge ([`FitResult::at_edge`]): inverting with it warns.
        at_edge: bool,
        /// Whether the solver converged ([`FitResult::converged`]): inverting with a fit that
        /// did not warns.
        converged: bool,
    },
}

static PUBLISHED_ONE: [ArctanLaw; 1] = [ArctanLaw::PUBLISHED];

/// The ω range of the published law's data that are published as values \[deg\]: the
/// paper's Table 2 (its DEM runs, 24–43°). The laboratory points of its Figure 8-b entered
/// the fit too, but their values are not published, so nothing below 24° can be checked.
pub fn published_data_omega_deg() -> [f64; 2] {
    static RANGE: std::sync::OnceLock<[f64; 2]> = std::sync::OnceLock::new();
    *RANGE.get_or_init(|| {
        crate::fit::omega_range_deg(&crate::dataset::table2().omegas())
            .expect("Table 2 is not empty")
    })
}

/// Largest twist angle \[deg\] below which an input given in degrees looks like radians: 1.6
/// (π/2 rad ≈ 1.571, the largest twist angle there is, lies below it).
pub const RADIANS_SUSPECT_DEG: f64 = 1.6;

/// A warning when every twist angle of an input given in degrees (`lo_deg..=hi_deg`) lies
/// below [`RADIANS_SUSPECT_DEG`]: it looks like radians. `what` names the input (a flag or a
/// column).
pub fn radians_warning(lo_deg: f64, hi_deg: f64, what: &str) -> Option<String> {
    (hi_deg < RADIANS_SUSPECT_DEG).then(|| {
        let v = if lo_deg == hi_deg {
            format!("{lo_deg}°")
        } else {
            format!("{lo_deg}–{hi_deg}°")
        };
        format!(
            "ω = {v} ({what}) looks like radians: every value is below {RADIANS_SUSPECT_DEG}°; in degrees it would be {:.1}–{:.1}°",
            lo_deg.to_degrees(),
            hi_deg.to_degrees()
        )
    })
}

fn outside(lo: f64, hi: f64, range: [f64; 2]) -> bool {
    // A tolerance of 10⁻⁹° keeps a range read back from JSON from warning on its own ends.
    lo < range[0] - 1e-9 || hi > range[1] + 1e-9
}

fn omega_text(lo: f64, hi: f64) -> String {
    if lo == hi {
        format!("ω = {lo:.4}°")
    } else {
        format!("ω = {lo:.4}–{hi:.4}°")
    }
}

impl LawSource {
    /// From a fit result that passes the reliability rule: its best fit and the converged
    /// replicates of its bootstrap. Errors when the fit fails the rule
    /// ([`InversionError::Unreliable`]), when a parameter is not finite, or when a bootstrap
    /// has no converged replicate.
    pub fn from_fit(fit: &FitResult, label: impl Into<String>) -> Result<Self, InversionError> {
        let label = label.into();
        if let Some(reason) = fit.reliability().reason {
            return Err(InversionError::Unreliable { label, reason });
        }
        Self::from_fit_unchecked(fit, label)
    }

    /// [`Self::from_fit`] without the reliability rule (its warnings still say what fails):
    /// for a user who asks for it (`--allow-unreliable-law`).
    pub fn from_fit_unchecked(
        fit: &FitResult,
        label: impl Into<String>,
    ) -> Result<Self, InversionError> {
        let label = label.into();
        if !fit.params.is_finite() {
            return Err(InversionError::NonFiniteLaw {
                label,
                law: fit.params,
            });
        }
        let ensemble: Vec<ArctanLaw> = fit
            .ensemble()
            .into_iter()
            .filter(|l| l.is_finite())
            .collect();
        if fit.bootstrap.is_some() && ensemble.is_empty() {
            return Err(InversionError::NoReplicates { label });
        }
        Ok(LawSource::Fit {
            label,
            point: fit.params,
            ensemble,
            omega_range_deg: fit.omega_range_deg,
            at_edge: fit.at_edge,
            converged: fit.converged,
        })
    }

    /// Warnings about using this law on twist angles `omega_lo..=omega_hi` \[rad\]: the angles lie
    /// (partly) outside the ω range of the law's data (for the published law, Table 2's, see
    /// [`published_data_omega_deg`]), the fit did not converge, or it is at the edge (a step).
    pub fn warnings(&self, omega_lo: f64, omega_hi: f64) -> Vec<String> {
        let (lo, hi) = (omega_lo.to_degrees(), omega_hi.to_degrees());
        let LawSource::Fit {
            label,
            point,
            omega_range_deg,
            at_edge,
            converged,
            ..
        } = self
        else {
            let r = published_data_omega_deg();
            return if outside(lo, hi, r) {
                vec![format!(
                    "{} lies outside {:.0}–{:.0}°, the ω range of the published law's data that are published as values (the paper's Table 2); its Figure 8-b laboratory points entered the fit too but are not published, so the law's support there cannot be checked",
                    omega_text(lo, hi),
                    r[0],
                    r[1]
                )]
            } else {
                Vec::new()
            };
        };
        let mut w = Vec::new();
        if let Some(range) = *omega_range_deg
            && outside(lo, hi, range)
        {
            w.push(format!(
                "{} lies outside the ω range of the data of fit `{label}` ({:.4}–{:.4}°): the law is extrapolated there",
                omega_text(lo, hi),
                range[0],
                range[1]
            ));
        }
        if !*converged {
            w.push(format!(
                "fit `{label}` did not converge: its parameters are where the solver stopped, not a minimum; read the band, not the interval"
            ));
        }
        if *at_edge {
            w.push(format!(
                "fit `{label}` is at the edge (b = {:.4e}, c = {:.4e}): the law is a step, so T hardly depends on ω; read the band, not the interval",
                point.b, point.c
            ));
        }
        w
    }

    /// The single law of interval mode.
    pub fn point(&self) -> ArctanLaw {
        match self {
            LawSource::Published => ArctanLaw::PUBLISHED,
            LawSource::Fit { point, .. } => *point,
        }
    }

    /// The laws band mode draws from (one law when there is no ensemble).
    pub fn ensemble(&self) -> &[ArctanLaw] {
        match self {
            LawSource::Published => &PUBLISHED_ONE,
            LawSource::Fit {
                point, ensemble, ..
            } if ensemble.is_empty() => std::slice::from_ref(point),
            LawSource::Fit { ensemble, .. } => ensemble,
        }
    }

    /// Whether band mode varies the law (a bootstrap ensemble of more than one replicate).
    pub fn has_ensemble(&self) -> bool {
        self.ensemble().len() > 1
    }

    /// `paper`, or the fit's label.
    pub fn label(&self) -> &str {
        match self {
            LawSource::Published => "paper",
            LawSource::Fit { label, .. } => label,
        }
    }
}

/// Both modes for one system.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SystemResult {
    /// The system, as catalogued.
    pub system: System,
    /// `paper` or the fit's label.
    pub law: String,
    /// Interval mode \[m\].
    pub interval: Interval,
    /// Interval mode against the paper's printed range (when the catalogue gives one).
    pub reproduction: Option<Reproduction>,
    /// Band mode.
    pub band: Band,
    /// The options band mode ran with.
    pub options: BandOptions,
    /// Warnings about the law on this system's ω ([`LawSource::warnings`]); empty when none.
    #[serde(default)]
    pub warnings: Vec<String>,
}

/// Interval and band mode on one system; `index` is its stream (its position in the catalogue).
pub fn invert_system(
    system: &System,
    index: u32,
    law: &LawSource,
    opts: &BandOptions,
) -> Result<SystemResult, InversionError> {
    let iv = interval::interval(system, &law.point())?;
    let reproduction = system.paper.as_ref().map(|p| Reproduction::new(&iv, p));
    let band = band::band(&system.spacing, &system.omega, law, opts, index, &system.id)?;
    Ok(SystemResult {
        system: system.clone(),
        law: law.label().to_string(),
        interval: iv,
        reproduction,
        band,
        options: *opts,
        warnings: {
            let (lo, hi) = system.omega.ends();
            radians_warning(
                lo.to_degrees(),
                hi.to_degrees(),
                "the catalogue's omega_*_deg",
            )
            .into_iter()
            .chain(law.warnings(lo, hi))
            .collect()
        },
    })
}

/// Interval and band mode on every system, in catalogue order, in parallel: one result per
/// system, so that a law that cannot invert some systems (a refit that goes negative at small ω)
/// still inverts the others.
pub fn invert_each(
    catalogue: &Catalogue,
    law: &LawSource,
    opts: &BandOptions,
) -> Vec<Result<SystemResult, InversionError>> {
    catalogue
        .systems
        .par_iter()
        .enumerate()
        .map(|(i, s)| invert_system(s, i as u32, law, opts))
        .collect()
}

/// What became of one system under a law used only where its data are ([`invert_within_data`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Both modes ran.
    Inverted(Box<SystemResult>),
    /// The law was not used on it: `reason` says why (its ω lies outside the law's data, or the
    /// law cannot invert it there).
    NotInverted {
        /// The system, as catalogued.
        system: System,
        /// `paper` or the fit's label.
        law: String,
        /// Why, in a sentence.
        reason: String,
    },
}

impl Outcome {
    /// The system, inverted or not.
    pub fn system(&self) -> &System {
        match self {
            Outcome::Inverted(r) => &r.system,
            Outcome::NotInverted { system, .. } => system,
        }
    }

    /// The result, when the system was inverted.
    pub fn result(&self) -> Option<&SystemResult> {
        match self {
            Outcome::Inverted(r) => Some(r),
            Outcome::NotInverted { .. } => None,
        }
    }
}

/// Interval and band mode, in catalogue order and in parallel, on each system whose ω range
/// meets the ω range of the law's data ([`FitResult::omega_range_deg`]); a system lying wholly
/// outside it, or one the law cannot invert, comes back [`Outcome::NotInverted`] with the
/// reason. This is the rule for a law fitted where the data cover a narrow ω range only (a
/// body's DEM points, issue 24): beyond it the law is the main refit's shape moved by one
/// parameter, and its thickness there is not an estimate. A system that lies partly outside is
/// inverted, with the warning of [`LawSource::warnings`]. A law without a known data range (the
/// published law, an old fit file) inverts every system as [`invert_each`] does. Each system's
/// random stream is its catalogue position, as in [`invert_each`], so an inverted system gets
/// the same numbers under either function.
pub fn invert_within_data(
    catalogue: &Catalogue,
    law: &LawSource,
    opts: &BandOptions,
) -> Vec<Outcome> {
    let range = match law {
        LawSource::Fit {
            omega_range_deg, ..
        } => *omega_range_deg,
        LawSource::Published => None,
    };
    catalogue
        .systems
        .par_iter()
        .enumerate()
        .map(|(i, s)| {
            let not = |reason: String| Outcome::NotInverted {
                system: s.clone(),
                law: law.label().to_string(),
                reason,
            };
            let (lo, hi) = s.omega.ends();
            let (lo, hi) = (lo.to_degrees(), hi.to_degrees());
            if let Some(r) = range
                && (hi < r[0] - 1e-9 || lo > r[1] + 1e-9)
            {
                return not(format!(
                    "{} lies wholly outside the ω range of the data of fit `{}` ({:.4}–{:.4}°): the law is not used there",
                    omega_text(lo, hi),
                    law.label(),
                    r[0],
                    r[1]
                ));
            }
            match invert_system(s, i as u32, law, opts) {
                Ok(x) => Outcome::Inverted(Box::new(x)),
                Err(e) => not(format!("the law cannot invert it: {e}")),
            }
        })
        .collect()
}

/// Interval and band mode on every system of the catalogue, in catalogue order, in parallel.
/// Fails on the first system (in catalogue order) that cannot be inverted.
pub fn invert_catalogue(
    catalogue: &Catalogue,
    law: &LawSource,
    opts: &BandOptions,
) -> Result<Vec<SystemResult>, InversionError> {
    invert_each(catalogue, law, opts).into_iter().collect()
}
