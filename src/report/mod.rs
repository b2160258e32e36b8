//! CSV tables and SVG figures (plotters, rendered into strings).

pub mod thickness;
