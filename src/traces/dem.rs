//! The fitted fractures of a shear-box run as a map (`riedel measure --geojson`), so that
//! `riedel traces` can measure them as it measures a field map and close the loop.
//!
//! Coordinates are the box's frame in metres: x across the fault, y along it, the fault trace
//! x = 0 (azimuth 0, "grid north" = +y). The box is dextral and the DEM's ω (strike to +y,
//! clockwise from above) is the map's azimuth, so
//!
//! ```text
//! riedel traces fractures.geojson --crs-units m --sense dextral --spacing-at crossing
//! ```
//!
//! gives back the run's ω (the mean over the kept fractures) and, on `fractures_longer.geojson`,
//! its S (successive crossings of x = 0 by the longer fractures of the dominant sense), the PDZ
//! being the fault-trace feature (`"kind": "pdz"`) each file carries.

use serde_json::{Value, json};

use crate::dem::measure::Fracture;

/// Which fractures to write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    /// Every kept fracture (ω's statistics).
    Kept,
    /// The longer fractures of the dominant sense (S's statistics).
    Longer,
}

/// A GeoJSON FeatureCollection of the fitted fractures of a run (their segments, x0,y0 → x1,y1)
/// with their properties, and the fault trace x = 0 as the PDZ, drawn over the fractures' y extent
/// plus `pad_m` [m] at each end (the layer thickness T is a good choice).
pub fn fractures_geojson(fractures: &[Fracture], which: Which, pad_m: f64) -> String {
    let chosen: Vec<_> = fractures
        .iter()
        .filter(|f| match which {
            Which::Kept => f.kept,
            Which::Longer => f.longer,
        })
        .collect();
    let mut features: Vec<Value> = chosen
        .iter()
        .map(|f| {
            json!({"type": "Feature",
                "properties": {"kind": "fracture", "cluster": f.cluster, "omega_deg": f.omega_deg,
                    "length_m": f.length_m, "n_cracks": f.n_cracks, "longer": f.longer,
                    "y_at_fault_m": f.y_at_fault_m},
                "geometry": {"type": "LineString",
                    "coordinates": [[f.x0_m, f.y0_m], [f.x1_m, f.y1_m]]}})
        })
        .collect();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for f in &chosen {
        lo = lo.min(f.y0_m.min(f.y1_m));
        hi = hi.max(f.y0_m.max(f.y1_m));
    }
    if lo.is_finite() {
        let pad = 0.1 * (hi - lo) + pad_m;
        features.push(json!({"type": "Feature",
            "properties": {"kind": "pdz", "note": "the fault trace x = 0 of the shear box"},
            "geometry": {"type": "LineString", "coordinates": [[0.0, lo - pad], [0.0, hi + pad]]}}));
    }
    let fc = json!({"type": "FeatureCollection",
        "riedel_units": "shear-box frame, metres: x across the fault, y along it (dextral box)",
        "features": features});
    serde_json::to_string_pretty(&fc).expect("json") + "\n"
}
