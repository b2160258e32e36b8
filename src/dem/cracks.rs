//! Crack events: one per broken bond, returned by the laws and collected by the caller.

use serde::{Deserialize, Serialize};

/// Failure mode of a broken bond.
///
/// Serialized as `tensile` / `shear` (Yade's crack files use 1 / 2, and its docstring says the
/// opposite: the codes are defined here, in code, once).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CrackKind {
    /// Mode I: the tension exceeded t·A_int.
    Tensile,
    /// Mode II: the shear force exceeded Fn·tanφ_b + c·A_int.
    Shear,
}

impl CrackKind {
    /// Yade's code in its `cracks_*.txt` files: 1 tensile, 2 shear.
    pub fn yade_code(self) -> u8 {
        match self {
            CrackKind::Tensile => 1,
            CrackKind::Shear => 2,
        }
    }
}

/// One broken bond. Flat fields so that it is also the row of `cracks.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CrackEvent {
    /// Step at which the bond broke [-].
    pub step: u64,
    /// Simulated time of the break [s].
    pub time_s: f64,
    /// Contact point x (Yade's convention x_i + (Ri − ½·pen)·n) [m].
    pub x_m: f64,
    /// Contact point y [m].
    pub y_m: f64,
    /// Contact point z [m].
    pub z_m: f64,
    /// Failure mode.
    pub kind: CrackKind,
    /// Crack size ½(Ra + Rb) [m].
    pub size_m: f64,
    /// Bond axis, unit normal from i to j, x component [-].
    pub nx: f64,
    /// Bond axis y component [-].
    pub ny: f64,
    /// Bond axis z component [-].
    pub nz: f64,
    /// Elastic energy stored in the bond at break ½(Fn²/kn + Fs²/ks) [J].
    pub energy_j: f64,
    /// First particle of the bond, as its index in the input packing (the row of the packing
    /// file); the bond axis points from i to j.
    pub i: u32,
    /// Second particle of the bond (input index).
    pub j: u32,
}

/// Count tensile and shear events: (tensile, shear).
pub fn count(events: &[CrackEvent]) -> (usize, usize) {
    let t = events
        .iter()
        .filter(|e| e.kind == CrackKind::Tensile)
        .count();
    (t, events.len() - t)
}
