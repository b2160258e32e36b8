//! Refit of Equation 8 by nonlinear least squares (argmin), and its bootstrap.

mod result;

pub use result::{BandPoint, Bootstrap, FitResult, PerParam, Replicate, Resampling};

/// |b| beyond which a replicate is flagged "at the edge": the arctan has become a step [1/rad].
pub const EDGE_B: f64 = 1.0e3;
