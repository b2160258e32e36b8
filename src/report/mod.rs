//! CSV tables and SVG figures (plotters, rendered into strings). Nothing here touches paths.

pub mod bodies;
pub mod dem;
pub mod fig7;
pub mod fig8;
pub mod fig8a;
pub mod ladder;
pub mod resolution;
pub mod svg;
pub mod tables;
pub mod thickness;
pub mod topview;

/// An error while drawing a figure.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw {figure}: {message}")]
pub struct PlotError {
    /// Which figure.
    pub figure: &'static str,
    /// The backend's message.
    pub message: String,
}

impl PlotError {
    /// Wrap any displayable backend error.
    pub fn new(figure: &'static str, e: impl std::fmt::Display) -> Self {
        Self {
            figure,
            message: e.to_string(),
        }
    }
}
