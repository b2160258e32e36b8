//! The twist angle ω and the spacing S of en-echelon fractures, measured on a crack field.
//!
//! Pure functions on `&[CrackEvent]` (see `docs/dem.md`, "Measuring ω and S", for the algorithm
//! and the reasons behind every default).
//!
//! # Geometry of the shear box
//! ```text
//! fault (notch) plane  x = 0, trace along y          z up, top surface z = top_z_m
//! x < 0 moves +y, x > 0 moves −y                     (dextral seen from above)
//! strike direction     (sin ω, cos ω) in (x, y)      ω signed, positive clockwise from +y
//! ```
//! For a dextral box, tension cracks (σ₁ at 45° in simple shear) and synthetic Riedels lie at
//! positive ω; a sinistral box gives negative ω. Strikes are axes: ω ∈ (−90°, 90°].
//!
//! # Methods
//! [`measure`] dispatches on [`MeasureOptions::method`]:
//! - [`MeasureMethod::Spectral`] (default): a periodogram over (ω, S) of the selected cracks
//!   (module [`spectral`]), robust to a uniform background; the fractures are then read off the
//!   peak's phase. See [`spectral`] for the statistic and its significance.
//! - [`MeasureMethod::Dbscan`]: the steps below.
//! - [`MeasureMethod::Segments`]: straight runs of cracks well above the background, taken
//!   strongest first (module [`segments`]); its kept fractures are the longer set.
//!
//! [`track`] follows the fractures of a series of measurements (increasing offsets) and
//! measures both the set of all fractures and the longer ones at each.
//!
//! # Steps of the DBSCAN method
//! ```text
//! 1. select     z ≥ top_z − slab,  |x| ≤ band,  step ≤ max_step   (finite x, y only),
//!               ≥ end_margin from the end walls and ≥ side_margin from the side walls
//!               (when the layer's extent is known)
//! 2. cluster    DBSCAN in (x, y), eps = link_m, min_points        (cell list, O(n))
//! 3. fit        per cluster: centroid, 2×2 covariance, principal axis (closed form)
//!               ω, length = extent along the axis, width = sd across, elongation = sd along / sd across
//! 4. keep       n_cracks ≥ min_cracks, length ≥ min_length, elongation ≥ min_elongation
//! 5. ω          mean ± sd (n − 1) over the kept fractures; counts of each sense
//! 6. S          the "longer" fractures of the dominant sense (length ≥ longer_fraction·longest),
//!               sorted by y at x = 0; successive differences: mean ± sd; S/T = S/thickness
//! ```

pub mod dbscan;
pub mod segments;
pub mod spectral;
pub mod track;

use serde::{Deserialize, Serialize};

use super::cracks::{CrackEvent, CrackKind};
use super::error::{DemError, non_negative, positive};
pub use spectral::SpectralPeak;

/// Default top-slab depth as a fraction of the layer thickness T [-].
pub const DEFAULT_SLAB_FRACTION: f64 = 0.25;
/// Default half-width of the band around the fault as a fraction of T [-].
pub const DEFAULT_BAND_FRACTION: f64 = 1.5;
/// Default link distance in median crack sizes ½(Ra + Rb) [-] (≈ mean radii).
pub const DEFAULT_LINK_FACTOR: f64 = 2.0;
/// Default minimum fracture length as a fraction of T [-].
pub const DEFAULT_MIN_LENGTH_FRACTION: f64 = 0.5;
/// Default margin kept clear of the driven end walls (y = ±L/2) as a fraction of T [-].
pub const DEFAULT_END_MARGIN_FRACTION: f64 = 1.0;
/// Default margin kept clear of the driven side walls (x = ±W/2) as a fraction of T [-].
pub const DEFAULT_SIDE_MARGIN_FRACTION: f64 = 0.5;
/// Quantile of the cracks along a fracture's axis from which its trace length is read
/// ([`Fracture::trace_length_m`]): the central 60 % [-].
pub const TRACE_QUANTILE: f64 = 0.2;
/// Below this |ω| a fracture is taken as parallel to the fault: its crossing of x = 0 is not
/// defined and it takes no part in the spacing [deg].
pub const MIN_CROSSING_DEG: f64 = 5.0;

/// How [`measure`] finds the fractures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MeasureMethod {
    /// Periodogram over strike and spacing, fractures read off its peak (robust to background).
    #[default]
    Spectral,
    /// DBSCAN clusters in (x, y) with a PCA line each (fails when the background percolates).
    Dbscan,
    /// Continuous runs of cracks along straight strips, strongest first ([`segments`]): no
    /// period assumed, for irregular sets.
    Segments,
}

/// The horizontal extent of the box whose cracks are measured: its driven walls are the
/// faces x = x_min, x_max (side walls) and y = y_min, y_max (end walls).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxExtent {
    /// Smallest x of the box [m].
    pub x_min_m: f64,
    /// Largest x of the box [m].
    pub x_max_m: f64,
    /// Smallest y of the box (an end wall) [m].
    pub y_min_m: f64,
    /// Largest y of the box (the other end wall) [m].
    pub y_max_m: f64,
}

/// The layer whose surface is measured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Layer {
    /// Height of the layer's top surface [m].
    pub top_z_m: f64,
    /// Thickness T of the brittle layer [m].
    pub thickness_m: f64,
    /// The box's horizontal extent, whose walls the measurement keeps clear of
    /// ([`MeasureOptions::end_margin_m`], [`MeasureOptions::side_margin_m`]); `None`: no wall
    /// is known and no margin applies (synthetic fields).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extent: Option<BoxExtent>,
}

impl Layer {
    /// Check both fields; the error names the field and its value.
    pub fn validate(&self) -> Result<(), DemError> {
        if !self.top_z_m.is_finite() {
            return Err(DemError::invalid(
                "layer.top_z_m",
                self.top_z_m,
                "must be finite",
            ));
        }
        positive("layer.thickness_m", self.thickness_m)?;
        if let Some(e) = &self.extent
            && !(e.x_min_m.is_finite()
                && e.x_max_m.is_finite()
                && e.y_min_m.is_finite()
                && e.y_max_m.is_finite()
                && e.x_max_m > e.x_min_m
                && e.y_max_m > e.y_min_m)
        {
            return Err(DemError::invalid(
                "layer.extent",
                format!(
                    "x [{}, {}] y [{}, {}]",
                    e.x_min_m, e.x_max_m, e.y_min_m, e.y_max_m
                ),
                "must be finite and increasing",
            ));
        }
        Ok(())
    }

    /// The layer without a known box: no wall margins.
    pub fn new(top_z_m: f64, thickness_m: f64) -> Self {
        Layer {
            top_z_m,
            thickness_m,
            extent: None,
        }
    }

    /// The same layer in the box `extent`.
    pub fn with_extent(self, extent: BoxExtent) -> Self {
        Layer {
            extent: Some(extent),
            ..self
        }
    }
}

/// Settings of [`measure`]: the `[measure]` table of a config. Every field has a default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MeasureOptions {
    /// `"spectral"`, `"dbscan"` or `"segments"`. Default spectral.
    pub method: MeasureMethod,
    /// Depth of the top slab below the surface: cracks with z ≥ top_z − slab are used [m].
    /// Default `None` = 0.25·T.
    pub slab_m: Option<f64>,
    /// Half-width of the band around the fault: cracks with |x| ≤ band are used [m]
    /// (`inf` keeps the whole box). Default `None` = 1.5·T.
    pub band_m: Option<f64>,
    /// Only cracks that broke at or before this step [-]. Default `None` = all.
    pub max_step: Option<u64>,
    /// DBSCAN link distance eps [m]. Default `None` = 2 × the median crack size ½(Ra + Rb) of
    /// the selected cracks (≈ 2 mean radii, one particle diameter).
    pub link_m: Option<f64>,
    /// DBSCAN core threshold: neighbours within eps, the crack itself included [-]. Default 4.
    pub min_points: usize,
    /// A fracture holds at least this many cracks [-] (≥ 2). Default 10.
    pub min_cracks: usize,
    /// A fracture is at least this long (extent along its axis) [m]. Default `None` = 0.5·T.
    pub min_length_m: Option<f64>,
    /// A fracture's sd along its axis over its sd across it [-]: blobs are not fractures
    /// (a disc gives 1, a uniform segment of length l and width w gives l/(√12·w)). Default 3.
    pub min_elongation: f64,
    /// The "longer" fractures are those of length ≥ this fraction of the longest one of the
    /// same sense [-], in [0, 1]. Default 0.5. Used by the DBSCAN method's spacing and, with
    /// both methods, by the tracked longer set ([`track`]); the spectral method's
    /// first-generation spacing takes one fracture per period instead (see `docs/dem.md`).
    pub longer_fraction: f64,
    /// Cracks closer than this to a driven end wall (y = ±L/2 of [`Layer::extent`]) are never
    /// used [m]: the drive breaks bonds there and makes oblique damage that looks like a
    /// fracture. Default `None` = 1·T. No effect without an extent.
    pub end_margin_m: Option<f64>,
    /// Cracks closer than this to a driven side wall (x = ±W/2 of [`Layer::extent`]) are never
    /// used [m], whatever the band. Default `None` = 0.5·T. No effect without an extent.
    pub side_margin_m: Option<f64>,
    /// Tracking: a fracture at one offset continues a track of the previous offsets when they
    /// share at least this fraction of the smaller one's cracks [-], in (0, 1]. Default 0.3.
    pub track_min_overlap: f64,
    /// Tracking: a fracture is arrested at an offset when its length grew by less than this
    /// over the last `arrest_offsets` offsets [m]. Default `None` = 0.2·T.
    pub arrest_growth_m: Option<f64>,
    /// Tracking: the window of the arrest test, in offsets of the series [-] (≥ 1). Default 4.
    pub arrest_offsets: usize,
    /// Tracking: the longer set is mature at the start of the last run of at least this many
    /// successive offsets over which it keeps the same fractures (track ids) [-] (≥ 1).
    /// Default 3.
    pub maturity_offsets: usize,
    /// Tracking: the cumulative field is saturated at an offset when fewer than this fraction
    /// of the measured region's cells (squares of [`track::SATURATION_CELL_FRACTION`]·T) hold
    /// no measured crack [-], in [0, 1) (0: never). From the first saturated offset on no
    /// longer set is taken: the band is cracked all over and its pattern is no fracture set.
    /// Default 0.05.
    pub saturation_intact_fraction: f64,
    /// Spectral: step of the strike grid over ±[5°, 85°] [deg]. Default 0.5.
    pub omega_step_deg: f64,
    /// Spectral: smallest spacing scanned [m]. Default `None` = 0.3·T.
    pub s_min_m: Option<f64>,
    /// Spectral: largest spacing scanned [m], never above half the selected cracks' y-extent
    /// (two periods must fit). Default `None` = that half extent.
    pub s_max_m: Option<f64>,
    /// Spectral: bin across strike for the fractures' positions [m]; a fracture's strip is
    /// ±2 bins wide and its extent is read in bins of 4 along strike. Default `None` = the
    /// median crack size ½(Ra + Rb) of the selected cracks.
    pub bin_m: Option<f64>,
    /// Spectral: the peak is significant, and fractures are extracted, when its false-alarm
    /// probability is at most this [-], in (0, 1]. Default 0.01.
    pub max_false_alarm: f64,
    /// Spectral: a multiple k·S of the maximum's spacing S (k = 2…8) is taken as the
    /// fundamental when its power is at least this fraction of the maximum's [-], in (0, 1].
    /// Default 0.5.
    pub harmonic_ratio: f64,
    /// Segments: width of the strips scanned [m]. Default `None` = 3 median crack sizes
    /// (≈ 1.5 particle diameters).
    pub segment_width_m: Option<f64>,
    /// Segments: largest gap between successive cracks along a fracture [m]. Default `None` =
    /// 4 median crack sizes (≈ 2 diameters).
    pub segment_gap_m: Option<f64>,
    /// Segments: shortest run of cracks taken as a fracture [m]; those shorter than
    /// `min_length_m` are found (and tracked) but not kept. Default `None` = 0.3·T.
    pub segment_min_run_m: Option<f64>,
    /// Segments: contrast κ of a fracture over the background [-], in (0, 1): along a
    /// fracture's strip, bins of one crack size are occupied with a frequency at least
    /// p + κ·(1 − p), p the background's chance of occupying one. Default 0.5.
    pub segment_contrast: f64,
}

impl Default for MeasureOptions {
    fn default() -> Self {
        MeasureOptions {
            slab_m: None,
            band_m: None,
            max_step: None,
            link_m: None,
            min_points: 4,
            min_cracks: 10,
            min_length_m: None,
            min_elongation: 3.0,
            longer_fraction: 0.5,
            end_margin_m: None,
            side_margin_m: None,
            track_min_overlap: 0.3,
            arrest_growth_m: None,
            arrest_offsets: 4,
            maturity_offsets: 3,
            saturation_intact_fraction: track::DEFAULT_SATURATION_INTACT_FRACTION,
            method: MeasureMethod::Spectral,
            omega_step_deg: 0.5,
            s_min_m: None,
            s_max_m: None,
            bin_m: None,
            max_false_alarm: 0.01,
            harmonic_ratio: 0.5,
            segment_width_m: None,
            segment_gap_m: None,
            segment_min_run_m: None,
            segment_contrast: segments::DEFAULT_CONTRAST,
        }
    }
}

impl MeasureOptions {
    /// Check every field; the error names the field (as in the `[measure]` table) and its value.
    pub fn validate(&self) -> Result<(), DemError> {
        if let Some(v) = self.slab_m {
            positive("measure.slab_m", v)?;
        }
        if let Some(v) = self.band_m
            && (v.is_nan() || v <= 0.0)
        {
            return Err(DemError::invalid(
                "measure.band_m",
                v,
                "must be > 0 (inf allowed)",
            ));
        }
        if let Some(v) = self.link_m {
            positive("measure.link_m", v)?;
        }
        if let Some(v) = self.min_length_m {
            non_negative("measure.min_length_m", v)?;
        }
        if self.min_points < 1 {
            return Err(DemError::invalid(
                "measure.min_points",
                self.min_points,
                "must be >= 1",
            ));
        }
        if self.min_cracks < 2 {
            return Err(DemError::invalid(
                "measure.min_cracks",
                self.min_cracks,
                "must be >= 2",
            ));
        }
        non_negative("measure.min_elongation", self.min_elongation)?;
        if !(self.longer_fraction.is_finite() && (0.0..=1.0).contains(&self.longer_fraction)) {
            return Err(DemError::invalid(
                "measure.longer_fraction",
                self.longer_fraction,
                "must be in [0, 1]",
            ));
        }
        if !(self.omega_step_deg.is_finite()
            && self.omega_step_deg > 0.0
            && self.omega_step_deg <= 10.0)
        {
            return Err(DemError::invalid(
                "measure.omega_step_deg",
                self.omega_step_deg,
                "must be in (0, 10]",
            ));
        }
        if let Some(v) = self.s_min_m {
            positive("measure.s_min_m", v)?;
        }
        if let Some(v) = self.s_max_m {
            positive("measure.s_max_m", v)?;
            if let Some(lo) = self.s_min_m
                && v <= lo
            {
                return Err(DemError::invalid(
                    "measure.s_max_m",
                    v,
                    format!("must be > measure.s_min_m = {lo}"),
                ));
            }
        }
        if let Some(v) = self.bin_m {
            positive("measure.bin_m", v)?;
        }
        for (name, v) in [
            ("measure.segment_width_m", self.segment_width_m),
            ("measure.segment_gap_m", self.segment_gap_m),
            ("measure.segment_min_run_m", self.segment_min_run_m),
        ] {
            if let Some(v) = v {
                positive(name, v)?;
            }
        }
        if !(self.segment_contrast > 0.0 && self.segment_contrast < 1.0) {
            return Err(DemError::invalid(
                "measure.segment_contrast",
                self.segment_contrast,
                "must be in (0, 1)",
            ));
        }
        if let Some(v) = self.end_margin_m {
            non_negative("measure.end_margin_m", v)?;
        }
        if let Some(v) = self.side_margin_m {
            non_negative("measure.side_margin_m", v)?;
        }
        if let Some(v) = self.arrest_growth_m {
            non_negative("measure.arrest_growth_m", v)?;
        }
        if !(self.track_min_overlap.is_finite()
            && self.track_min_overlap > 0.0
            && self.track_min_overlap <= 1.0)
        {
            return Err(DemError::invalid(
                "measure.track_min_overlap",
                self.track_min_overlap,
                "must be in (0, 1]",
            ));
        }
        if !(self.saturation_intact_fraction.is_finite()
            && (0.0..1.0).contains(&self.saturation_intact_fraction))
        {
            return Err(DemError::invalid(
                "measure.saturation_intact_fraction",
                self.saturation_intact_fraction,
                "must be in [0, 1)",
            ));
        }
        for (name, v) in [
            ("measure.arrest_offsets", self.arrest_offsets),
            ("measure.maturity_offsets", self.maturity_offsets),
        ] {
            if v < 1 {
                return Err(DemError::invalid(name, v, "must be >= 1"));
            }
        }
        for (name, v) in [
            ("measure.max_false_alarm", self.max_false_alarm),
            ("measure.harmonic_ratio", self.harmonic_ratio),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 1.0) {
                return Err(DemError::invalid(name, v, "must be in (0, 1]"));
            }
        }
        Ok(())
    }

    /// The slab depth for `layer` [m].
    pub fn slab_for(&self, layer: &Layer) -> f64 {
        self.slab_m
            .unwrap_or(DEFAULT_SLAB_FRACTION * layer.thickness_m)
    }

    /// The band half-width for `layer` [m].
    pub fn band_for(&self, layer: &Layer) -> f64 {
        self.band_m
            .unwrap_or(DEFAULT_BAND_FRACTION * layer.thickness_m)
    }

    /// The end-wall margin for `layer` [m].
    pub fn end_margin_for(&self, layer: &Layer) -> f64 {
        self.end_margin_m
            .unwrap_or(DEFAULT_END_MARGIN_FRACTION * layer.thickness_m)
    }

    /// The side-wall margin for `layer` [m].
    pub fn side_margin_for(&self, layer: &Layer) -> f64 {
        self.side_margin_m
            .unwrap_or(DEFAULT_SIDE_MARGIN_FRACTION * layer.thickness_m)
    }

    /// The arrest threshold of the tracking for `layer` [m].
    pub fn arrest_growth_for(&self, layer: &Layer) -> f64 {
        self.arrest_growth_m
            .unwrap_or(track::DEFAULT_ARREST_GROWTH_FRACTION * layer.thickness_m)
    }

    /// The region whose cracks are measured, in (x, y): the band around the fault, cut by the
    /// wall margins when the layer's extent is known.
    pub fn region_for(&self, layer: &Layer) -> Region {
        let band = self.band_for(layer);
        let (mut x, mut y) = ((-band, band), (f64::NEG_INFINITY, f64::INFINITY));
        if let Some(e) = &layer.extent {
            let (side, end) = (self.side_margin_for(layer), self.end_margin_for(layer));
            x = (x.0.max(e.x_min_m + side), x.1.min(e.x_max_m - side));
            y = (e.y_min_m + end, e.y_max_m - end);
        }
        Region {
            x_min_m: x.0,
            x_max_m: x.1,
            y_min_m: y.0,
            y_max_m: y.1,
        }
    }

    /// The minimum fracture length for `layer` [m].
    pub fn min_length_for(&self, layer: &Layer) -> f64 {
        self.min_length_m
            .unwrap_or(DEFAULT_MIN_LENGTH_FRACTION * layer.thickness_m)
    }
}

/// The rectangle of (x, y) whose cracks enter a measurement (bounds inclusive; an empty
/// rectangle, min > max, selects nothing) [m].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Region {
    /// Smallest x used [m].
    pub x_min_m: f64,
    /// Largest x used [m].
    pub x_max_m: f64,
    /// Smallest y used [m] (−inf without a known extent).
    pub y_min_m: f64,
    /// Largest y used [m] (+inf without a known extent).
    pub y_max_m: f64,
}

impl Region {
    /// Whether (x, y) lies in the region.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.x_min_m && x <= self.x_max_m && y >= self.y_min_m && y <= self.y_max_m
    }
}

/// One fitted fracture (a DBSCAN cluster, or the cracks of one period of the spectral peak,
/// with its principal axis).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fracture {
    /// Cluster id in the DBSCAN labelling, or the index of the period in u (spectral) [-].
    pub cluster: u32,
    /// Number of cracks in the cluster [-].
    pub n_cracks: usize,
    /// Of which tensile (mode I) [-].
    pub n_tensile: usize,
    /// Centroid x [m].
    pub centroid_x_m: f64,
    /// Centroid y [m].
    pub centroid_y_m: f64,
    /// Strike angle to +y, positive clockwise from above, in (−90, 90] [deg].
    pub omega_deg: f64,
    /// Extent along the principal axis (max − min of the projections) [m].
    pub length_m: f64,
    /// Trace length from the central part of the cracks along the axis: the distance between
    /// the [`TRACE_QUANTILE`] and 1 − [`TRACE_QUANTILE`] quantiles of the projections over
    /// 1 − 2·[`TRACE_QUANTILE`], the length of a uniform segment with that central spread [m].
    /// Unlike the extent it hardly moves when a few background cracks join a fracture's ends:
    /// the tracking uses it.
    pub trace_length_m: f64,
    /// Standard deviation across the principal axis [m].
    pub width_m: f64,
    /// sd along the axis over sd across it [-] (`f64::MAX` when the cracks are collinear).
    pub elongation: f64,
    /// y where the fracture's line crosses the fault trace x = 0 [m]; `None` when
    /// |ω| < [`MIN_CROSSING_DEG`].
    pub y_at_fault_m: Option<f64>,
    /// One end of the fitted segment (smallest projection), x [m].
    pub x0_m: f64,
    /// One end of the fitted segment, y [m].
    pub y0_m: f64,
    /// The other end of the fitted segment (largest projection), x [m].
    pub x1_m: f64,
    /// The other end of the fitted segment, y [m].
    pub y1_m: f64,
    /// Passed the min_cracks / min_length / min_elongation criteria (spectral: min_cracks,
    /// min_length, an excess over the neighbouring strips ≥ 5 √(their count + 1) and a segment
    /// within 0.25·T of the fault).
    pub kept: bool,
    /// Among the "longer" fractures of the dominant sense used for the spacing.
    pub longer: bool,
}

/// Everything [`measure`] found. Values that cannot be computed are `None`, never NaN.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measurement {
    /// Method used.
    pub method: MeasureMethod,
    /// Layer thickness T used for S/T and the defaults [m].
    pub thickness_m: f64,
    /// Top-slab depth used [m].
    pub slab_m: f64,
    /// Band half-width used [m].
    pub band_m: f64,
    /// Link distance used [m]; `None` when no crack was selected and none was given, and
    /// always with the spectral method.
    pub link_m: Option<f64>,
    /// Minimum fracture length used [m].
    pub min_length_m: f64,
    /// Cracks given [-].
    pub n_cracks_in: usize,
    /// Cracks selected (slab, band, step) and clustered [-].
    pub n_cracks_used: usize,
    /// Mean number of neighbours within the link distance (itself included) that the used cracks
    /// would have if they were spread uniformly over their bounding box [-]: n·π·eps²/area + 1.
    /// An upper bound on what the background alone gives (the fractures' cracks count as
    /// background here): when it nears `min_points` the background makes core points and
    /// DBSCAN percolates (raise `min_points` or lower the link). `None` without a link or area.
    pub uniform_neighbours: Option<f64>,
    /// DBSCAN clusters, or spectral candidate fractures (periods with a populated run) [-].
    pub n_clusters: usize,
    /// Selected cracks in no (kept, for spectral) fracture [-].
    pub n_noise: usize,
    /// Fractures kept [-].
    pub n_fractures: usize,
    /// Kept fractures with ω > 0 (dextral sense in this box) [-].
    pub n_positive: usize,
    /// Kept fractures with ω < 0 [-].
    pub n_negative: usize,
    /// Signed mean ω over the kept fractures [deg]; `None` without a fracture.
    pub omega_mean_deg: Option<f64>,
    /// Sample standard deviation (n − 1) of ω [deg]; `None` with fewer than 2 fractures.
    pub omega_sd_deg: Option<f64>,
    /// Longer fractures of the dominant sense, those that define the spacing [-].
    pub n_longer: usize,
    /// Mean spacing along y between successive longer fractures [m]; `None` with < 2.
    /// Spectral: successive kept fractures, each difference divided by the periods it spans.
    pub spacing_mean_m: Option<f64>,
    /// Sample standard deviation of the spacings [m]; `None` with fewer than 2 spacings.
    pub spacing_sd_m: Option<f64>,
    /// Number of spacings (successive differences) [-].
    pub n_spacings: usize,
    /// Mean S/T [-].
    pub s_over_t_mean: Option<f64>,
    /// Standard deviation of S/T [-].
    pub s_over_t_sd: Option<f64>,
    /// Every cluster with at least 2 cracks (spectral: every candidate), fitted, kept or not,
    /// in cluster order.
    pub fractures: Vec<Fracture>,
    /// Spectral: the periodogram's peak (`None` with DBSCAN or too few cracks). ω and S above
    /// are always the fractures' statistics; this is the field-wide estimate.
    pub spectral: Option<SpectralPeak>,
    /// The region (x, y) whose cracks were used: the band cut by the wall margins [m].
    pub region: Region,
    /// Every fracture found, kept ones only, in the order of their position across strike:
    /// the input of the tracking ([`track`]). DBSCAN: the kept clusters (as `fractures`).
    /// Spectral: the fractures of the grid's maximum before the harmonic rule, i.e. on the
    /// finest comb of the peak, so that short fractures between the longer ones are found
    /// even when the harmonic rule takes the longer ones' spacing as the fundamental (a comb
    /// position without a fracture has no excess and is not kept).
    pub all_fractures: Vec<Fracture>,
    /// The cracks of each of `all_fractures`: indices into the `cracks` given to [`measure`]
    /// (not serialized).
    #[serde(skip)]
    pub all_members: Vec<Vec<usize>>,
}

impl Measurement {
    /// The kept fractures.
    pub fn kept(&self) -> impl Iterator<Item = &Fracture> {
        self.fractures.iter().filter(|f| f.kept)
    }
}

/// Whether a crack is in the measured region (top slab, band, clear of the walls by their
/// margins, step limit, finite x and y).
pub fn selected(c: &CrackEvent, layer: &Layer, opts: &MeasureOptions) -> bool {
    selector(layer, opts)(c)
}

/// [`selected`] with the region computed once.
fn selector(layer: &Layer, opts: &MeasureOptions) -> impl Fn(&CrackEvent) -> bool {
    let region = opts.region_for(layer);
    let z_cut = layer.top_z_m - opts.slab_for(layer);
    let max_step = opts.max_step;
    move |c: &CrackEvent| {
        c.x_m.is_finite()
            && c.y_m.is_finite()
            && c.z_m >= z_cut
            && region.contains(c.x_m, c.y_m)
            && max_step.is_none_or(|s| c.step <= s)
    }
}

/// Measure ω and S on `cracks` (see the module doc for the steps).
///
/// Errors only on invalid options or layer; an empty or sparse field gives `None` values.
pub fn measure(
    cracks: &[CrackEvent],
    layer: &Layer,
    opts: &MeasureOptions,
) -> Result<Measurement, DemError> {
    layer.validate()?;
    opts.validate()?;
    let keep = selector(layer, opts);
    let used_idx: Vec<usize> = (0..cracks.len()).filter(|&k| keep(&cracks[k])).collect();
    let used: Vec<&CrackEvent> = used_idx.iter().map(|&k| &cracks[k]).collect();
    let points: Vec<[f64; 2]> = used.iter().map(|c| [c.x_m, c.y_m]).collect();
    let min_length = opts.min_length_for(layer);
    let Found {
        link_m,
        n_clusters,
        n_noise,
        mut fractures,
        spectral,
        all,
    } = match opts.method {
        MeasureMethod::Dbscan => dbscan_fractures(&used, &points, opts, min_length),
        MeasureMethod::Segments => {
            let r = segments::run(
                &used,
                &points,
                &opts.region_for(layer),
                opts,
                layer.thickness_m,
                min_length,
            );
            Found {
                link_m: None,
                n_clusters: r.fractures.len(),
                n_noise: used.len() - r.n_in_fractures,
                fractures: r.fractures,
                spectral: None,
                all: r.all,
            }
        }
        MeasureMethod::Spectral => {
            let r = spectral::run(&used, layer, opts);
            Found {
                link_m: None,
                n_clusters: r.n_candidates,
                n_noise: used.len() - r.n_in_fractures,
                fractures: r.fractures,
                spectral: r.peak,
                all: r.all,
            }
        }
    };
    // members: indices into `used` → indices into `cracks`
    let (all_fractures, all_members): (Vec<Fracture>, Vec<Vec<usize>>) = all
        .into_iter()
        .map(|(f, m)| (f, m.into_iter().map(|k| used_idx[k]).collect()))
        .unzip();

    let omegas: Vec<f64> = fractures
        .iter()
        .filter(|f| f.kept)
        .map(|f| f.omega_deg)
        .collect();
    let n_positive = omegas.iter().filter(|&&w| w > 0.0).count();
    let n_negative = omegas.iter().filter(|&&w| w < 0.0).count();
    let (omega_mean_deg, omega_sd_deg) = mean_sd(&omegas);

    // The dominant sense: the majority, a tie broken by the sign of the mean.
    let sense = match n_positive.cmp(&n_negative) {
        std::cmp::Ordering::Greater => 1.0,
        std::cmp::Ordering::Less => -1.0,
        std::cmp::Ordering::Equal => {
            omega_mean_deg.map_or(1.0, |m| if m < 0.0 { -1.0 } else { 1.0 })
        }
    };
    let spectral_method = opts.method == MeasureMethod::Spectral;
    // Spectral and segments keep only the longer set already: every kept fracture counts.
    let longer_fraction = match opts.method {
        MeasureMethod::Dbscan => opts.longer_fraction,
        MeasureMethod::Spectral | MeasureMethod::Segments => 0.0,
    };
    mark_longer(&mut fractures, sense, longer_fraction);
    let (n_longer, spacings) = spacings(&fractures, spectral_method);
    let (spacing_mean_m, spacing_sd_m) = mean_sd(&spacings);
    let t = layer.thickness_m;
    Ok(Measurement {
        method: opts.method,
        thickness_m: t,
        slab_m: opts.slab_for(layer),
        band_m: opts.band_for(layer),
        link_m,
        min_length_m: min_length,
        n_cracks_in: cracks.len(),
        n_cracks_used: used.len(),
        uniform_neighbours: link_m.and_then(|eps| uniform_neighbours(&points, eps)),
        n_clusters,
        n_noise,
        n_fractures: omegas.len(),
        n_positive,
        n_negative,
        omega_mean_deg,
        omega_sd_deg,
        n_longer,
        spacing_mean_m,
        spacing_sd_m,
        n_spacings: spacings.len(),
        s_over_t_mean: spacing_mean_m.map(|s| s / t),
        s_over_t_sd: spacing_sd_m.map(|s| s / t),
        fractures,
        spectral,
        region: opts.region_for(layer),
        all_fractures,
        all_members,
    })
}

/// What a method found in the selected cracks, before the statistics over the fractures.
struct Found {
    /// Link distance used [m] (DBSCAN).
    link_m: Option<f64>,
    /// DBSCAN clusters, or spectral candidate fractures [-].
    n_clusters: usize,
    /// Selected cracks in no (kept, for spectral) fracture [-].
    n_noise: usize,
    /// Every fitted fracture, kept or not.
    fractures: Vec<Fracture>,
    /// The periodogram's peak (spectral).
    spectral: Option<SpectralPeak>,
    /// The kept fractures for the tracking, with their cracks (indices into the selection).
    all: Vec<(Fracture, Vec<usize>)>,
}

/// Steps 2–4 of the DBSCAN method on the selected cracks `used` at `points` (x, y) [m]:
/// cluster, fit a line to each cluster, keep those of at least `min_length` [m] (and the
/// options' crack count and elongation).
fn dbscan_fractures(
    used: &[&CrackEvent],
    points: &[[f64; 2]],
    opts: &MeasureOptions,
    min_length: f64,
) -> Found {
    let link_m = opts.link_m.or_else(|| {
        median(
            used.iter()
                .map(|c| c.size_m)
                .filter(|s| s.is_finite() && *s > 0.0),
        )
        .map(|m| DEFAULT_LINK_FACTOR * m)
    });
    let clusters = match link_m {
        Some(eps) if !points.is_empty() => dbscan::dbscan(points, eps, opts.min_points),
        _ => dbscan::Clusters {
            labels: vec![None; points.len()],
            n_clusters: 0,
        },
    };
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); clusters.n_clusters];
    for (i, l) in clusters.labels.iter().enumerate() {
        if let Some(l) = l {
            members[*l as usize].push(i);
        }
    }
    let fitted: Vec<(Fracture, &Vec<usize>)> = members
        .iter()
        .enumerate()
        .filter_map(|(id, m)| fit_line(id as u32, m, points, used).map(|f| (f, m)))
        .map(|(mut f, m)| {
            f.kept = f.n_cracks >= opts.min_cracks
                && f.length_m >= min_length
                && f.elongation >= opts.min_elongation;
            (f, m)
        })
        .collect();
    let all: Vec<(Fracture, Vec<usize>)> = fitted
        .iter()
        .filter(|(f, _)| f.kept)
        .map(|(f, m)| (*f, m.to_vec()))
        .collect();
    let fractures = fitted.into_iter().map(|(f, _)| f).collect();
    let n_noise = clusters.labels.iter().filter(|l| l.is_none()).count();
    Found {
        link_m,
        n_clusters: clusters.n_clusters,
        n_noise,
        fractures,
        spectral: None,
        all,
    }
}

/// Mark the fractures of the spacing (`Fracture::longer`): kept, of the dominant `sense` (±1),
/// crossing the fault and at least `longer_fraction` of the longest such one (DBSCAN's
/// option; 0 with the other methods).
///
/// Spectral: one fracture per period of the peak, so arrested short fractures between the
/// long ones are not among them and every kept fracture of the sense counts; its cluster id
/// is its period index, and a spacing is Δy over the periods it spans (a missing fracture
/// does not double it). Segments: the kept fractures are the ones of at least `min_length_m`.
/// DBSCAN and segments: the longer ones, successive differences.
fn mark_longer(fractures: &mut [Fracture], sense: f64, longer_fraction: f64) {
    let same_sense = |f: &Fracture| f.kept && f.omega_deg * sense > 0.0 && f.y_at_fault_m.is_some();
    let longest = fractures
        .iter()
        .filter(|f| same_sense(f))
        .map(|f| f.length_m)
        .fold(0.0, f64::max);
    for f in fractures.iter_mut() {
        f.longer = same_sense(f) && f.length_m >= longer_fraction * longest;
    }
}

/// The number of longer fractures and the spacings [m] between successive ones along y at the
/// fault (spectral: each over the periods it spans, see [`mark_longer`]).
fn spacings(fractures: &[Fracture], spectral: bool) -> (usize, Vec<f64>) {
    let mut ys: Vec<(f64, u32)> = fractures
        .iter()
        .filter(|f| f.longer)
        .filter_map(|f| f.y_at_fault_m.map(|y| (y, f.cluster)))
        .collect();
    ys.sort_by(|a, b| a.0.total_cmp(&b.0));
    let spacings = ys
        .windows(2)
        .map(|w| {
            let periods = if spectral {
                w[1].1.abs_diff(w[0].1).max(1) as f64
            } else {
                1.0
            };
            (w[1].0 - w[0].0) / periods
        })
        .collect();
    (ys.len(), spacings)
}

/// The smallest and largest x and y of `points` [m] (±∞ when there are none).
pub(crate) fn bounding_box(points: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points {
        for a in 0..2 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    (lo, hi)
}

/// [`Measurement::uniform_neighbours`] of `points` at the link distance `eps` [m]; `None`
/// when their bounding box has no area.
fn uniform_neighbours(points: &[[f64; 2]], eps: f64) -> Option<f64> {
    let (lo, hi) = bounding_box(points);
    let area = (hi[0] - lo[0]) * (hi[1] - lo[1]);
    (area > 0.0).then(|| points.len() as f64 * std::f64::consts::PI * eps * eps / area + 1.0)
}

/// PCA line of one cluster; `None` for fewer than 2 cracks.
pub(crate) fn fit_line(
    id: u32,
    idx: &[usize],
    points: &[[f64; 2]],
    cracks: &[&CrackEvent],
) -> Option<Fracture> {
    let n = idx.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let (mut cx, mut cy) = (0.0, 0.0);
    for &i in idx {
        cx += points[i][0];
        cy += points[i][1];
    }
    cx /= nf;
    cy /= nf;
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for &i in idx {
        let dx = points[i][0] - cx;
        let dy = points[i][1] - cy;
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    sxx /= nf;
    syy /= nf;
    sxy /= nf;
    // Principal axis of [[sxx, sxy], [sxy, syy]] at angle θ from +x.
    let theta = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let (ux, uy) = (theta.cos(), theta.sin());
    let half_tr = 0.5 * (sxx + syy);
    let disc = (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt();
    let sd_along = (half_tr + disc).max(0.0).sqrt();
    let width = (half_tr - disc).max(0.0).sqrt();
    let elongation = if width > 0.0 {
        sd_along / width
    } else {
        f64::MAX
    };
    let mut along: Vec<f64> = idx
        .iter()
        .map(|&i| (points[i][0] - cx) * ux + (points[i][1] - cy) * uy)
        .collect();
    along.sort_by(f64::total_cmp);
    let (lo, hi) = (along[0], along[n - 1]);
    let q = |p: f64| along[((p * (n - 1) as f64).round() as usize).min(n - 1)];
    let trace_length_m =
        (q(1.0 - TRACE_QUANTILE) - q(TRACE_QUANTILE)) / (1.0 - 2.0 * TRACE_QUANTILE);
    let omega = fold_axis(ux.atan2(uy));
    let y_at_fault_m =
        (omega.abs() >= MIN_CROSSING_DEG.to_radians()).then(|| cy - cx * omega.cos() / omega.sin());
    Some(Fracture {
        cluster: id,
        n_cracks: n,
        n_tensile: idx
            .iter()
            .filter(|&&i| cracks[i].kind == CrackKind::Tensile)
            .count(),
        centroid_x_m: cx,
        centroid_y_m: cy,
        omega_deg: omega.to_degrees(),
        length_m: hi - lo,
        trace_length_m,
        width_m: width,
        elongation,
        y_at_fault_m,
        x0_m: cx + lo * ux,
        y0_m: cy + lo * uy,
        x1_m: cx + hi * ux,
        y1_m: cy + hi * uy,
        kept: false,
        longer: false,
    })
}

/// An axis angle folded into (−π/2, π/2] [rad].
fn fold_axis(a: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    let mut a = a;
    while a > FRAC_PI_2 {
        a -= PI;
    }
    while a <= -FRAC_PI_2 {
        a += PI;
    }
    a
}

/// Mean (≥ 1 value) and sample standard deviation (≥ 2 values).
pub(crate) fn mean_sd(v: &[f64]) -> (Option<f64>, Option<f64>) {
    if v.is_empty() {
        return (None, None);
    }
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let sd =
        (v.len() >= 2).then(|| (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    (Some(m), sd)
}

/// Median of finite values; `None` when empty.
pub(crate) fn median(it: impl Iterator<Item = f64>) -> Option<f64> {
    let mut v: Vec<f64> = it.collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// One setting of [`measure_stability`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StabilityRow {
    /// Link distance over the base link distance [-] (1 with the spectral method).
    pub link_factor: f64,
    /// Slab depth over the base slab depth [-] (1 with DBSCAN).
    pub slab_factor: f64,
    /// Band half-width over the base band half-width [-] (1 with DBSCAN).
    pub band_factor: f64,
    /// The measurement at that setting.
    pub measurement: Measurement,
}

/// How much ω and S move when the method's parameters change.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stability {
    /// One row per setting: DBSCAN, one per factor in the order given; spectral, the base
    /// setting first, then slab × each factor ≠ 1, then band × each factor ≠ 1.
    pub rows: Vec<StabilityRow>,
    /// (max − min)/|mean| of ω over the settings [-]; `None` when a setting has no ω.
    pub omega_rel_spread: Option<f64>,
    /// (max − min)/|mean| of S over the settings [-]; `None` when a setting has no S.
    pub spacing_rel_spread: Option<f64>,
    /// max − min of the number of kept fractures over the settings [-].
    pub n_fractures_range: usize,
}

impl Stability {
    /// Both spreads are defined and ≤ `rel_tol` (e.g. 0.1 for 10 %).
    pub fn is_stable(&self, rel_tol: f64) -> bool {
        matches!(
            (self.omega_rel_spread, self.spacing_rel_spread),
            (Some(a), Some(b)) if a <= rel_tol && b <= rel_tol
        )
    }
}

/// Factors of the stability check [-]. DBSCAN: the link distance relative to the base link (with
/// the default link, MODEL-NOTES' 1.5, 2 and 2.5 mean radii). Spectral: the slab depth and,
/// separately, the band half-width relative to theirs.
pub const DEFAULT_LINK_FACTORS: [f64; 3] = [0.75, 1.0, 1.25];

/// Re-measure at several settings of the method's own parameters and report the spread of ω and
/// S.
///
/// - DBSCAN: the link distance set to each of `factors` × the base link distance (`base.link_m`,
///   or its default of 2 median crack sizes of the selected cracks).
/// - Spectral: the base options, then the slab depth × each factor ≠ 1 (band fixed), then the
///   band half-width × each factor ≠ 1 (slab fixed): 5 settings for [`DEFAULT_LINK_FACTORS`].
///   Both change which cracks are used (the background's share, the fractures' extent), which
///   is what the periodogram depends on; its grids are fine enough not to matter.
pub fn measure_stability(
    cracks: &[CrackEvent],
    layer: &Layer,
    base: &MeasureOptions,
    factors: &[f64],
) -> Result<Stability, DemError> {
    layer.validate()?;
    base.validate()?;
    if factors.is_empty() {
        return Err(DemError::invalid(
            "factors",
            "[]",
            "must hold at least one factor",
        ));
    }
    for &f in factors {
        positive("factors", f)?;
    }
    // (link, slab, band) factors
    let settings: Vec<(f64, f64, f64)> = match base.method {
        MeasureMethod::Dbscan => factors.iter().map(|&f| (f, 1.0, 1.0)).collect(),
        MeasureMethod::Spectral | MeasureMethod::Segments => {
            let others = factors.iter().copied().filter(|&f| f != 1.0);
            std::iter::once((1.0, 1.0, 1.0))
                .chain(others.clone().map(|f| (1.0, f, 1.0)))
                .chain(others.map(|f| (1.0, 1.0, f)))
                .collect()
        }
    };
    let size = median(
        cracks
            .iter()
            .filter(|c| selected(c, layer, base))
            .map(|c| c.size_m)
            .filter(|s| s.is_finite() && *s > 0.0),
    );
    let base_link = base.link_m.or(size.map(|s| DEFAULT_LINK_FACTOR * s));
    let rows = settings
        .iter()
        .map(|&(fl, fs, fb)| {
            let opts = match base.method {
                MeasureMethod::Dbscan => MeasureOptions {
                    link_m: base_link.map(|l| fl * l),
                    ..*base
                },
                MeasureMethod::Segments => MeasureOptions {
                    slab_m: Some(fs * base.slab_for(layer)),
                    band_m: Some(fb * base.band_for(layer)),
                    // the scales follow the base selection, not each setting's median size
                    segment_width_m: base
                        .segment_width_m
                        .or(size.map(|s| segments::DEFAULT_WIDTH_SIZES * s)),
                    segment_gap_m: base
                        .segment_gap_m
                        .or(size.map(|s| segments::DEFAULT_GAP_SIZES * s)),
                    ..*base
                },
                MeasureMethod::Spectral => MeasureOptions {
                    slab_m: Some(fs * base.slab_for(layer)),
                    band_m: Some(fb * base.band_for(layer)),
                    // the bin follows the base selection, not each setting's median size
                    bin_m: base.bin_m.or(size),
                    ..*base
                },
            };
            // Without a selected crack no link can be derived (`None`): the measurement is
            // empty anyway.
            measure(cracks, layer, &opts).map(|measurement| StabilityRow {
                link_factor: fl,
                slab_factor: fs,
                band_factor: fb,
                measurement,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let spread = |get: &dyn Fn(&Measurement) -> Option<f64>| -> Option<f64> {
        let v: Option<Vec<f64>> = rows.iter().map(|r| get(&r.measurement)).collect();
        let v = v?;
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        (mean != 0.0).then(|| (hi - lo) / mean.abs())
    };
    let omega_rel_spread = spread(&|m| m.omega_mean_deg);
    let spacing_rel_spread = spread(&|m| m.spacing_mean_m);
    let nf = rows.iter().map(|r| r.measurement.n_fractures);
    let n_fractures_range = nf.clone().max().unwrap_or(0) - nf.min().unwrap_or(0);
    Ok(Stability {
        rows,
        omega_rel_spread,
        spacing_rel_spread,
        n_fractures_range,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` positions 1 m apart along `dir`, two cracks at each, ±0.05 m across.
    fn line(dir: [f64; 2], n: usize, offset_x: f64) -> Vec<CrackEvent> {
        (0..2 * n)
            .map(|k| {
                let s = (k / 2) as f64 - n as f64 / 2.0;
                let d = if k % 2 == 0 { 0.05 } else { -0.05 };
                CrackEvent {
                    step: 0,
                    time_s: 0.0,
                    x_m: offset_x + s * dir[0] + d * dir[1],
                    y_m: s * dir[1] - d * dir[0],
                    z_m: 0.0,
                    kind: CrackKind::Tensile,
                    size_m: 1.2,
                    nx: 1.0,
                    ny: 0.0,
                    nz: 0.0,
                    energy_j: 0.0,
                    i: 0,
                    j: 1,
                }
            })
            .collect()
    }

    fn one(dir: [f64; 2], offset_x: f64) -> Fracture {
        let layer = Layer::new(0.0, 10.0);
        let opts = MeasureOptions {
            band_m: Some(f64::INFINITY),
            method: MeasureMethod::Dbscan,
            ..Default::default()
        };
        let m = measure(&line(dir, 40, offset_x), &layer, &opts).unwrap();
        assert_eq!(m.n_fractures, 1, "{m:#?}");
        m.fractures[0]
    }

    #[test]
    fn sign_convention_clockwise_from_plus_y() {
        let r = std::f64::consts::FRAC_1_SQRT_2;
        assert!((one([r, r], 0.0).omega_deg - 45.0).abs() < 1e-9);
        assert!((one([-r, -r], 0.0).omega_deg - 45.0).abs() < 1e-9);
        assert!((one([r, -r], 0.0).omega_deg + 45.0).abs() < 1e-9);
        assert!((one([1.0, 0.0], 0.0).omega_deg - 90.0).abs() < 1e-9);
        let f = one([0.0, 1.0], 0.0);
        assert!(f.omega_deg.abs() < 1e-9);
        assert_eq!(f.y_at_fault_m, None);
    }

    #[test]
    fn crossing_of_the_fault_and_segment_ends() {
        // A 45° line through (3, 0) crosses x = 0 at y = −3.
        let r = std::f64::consts::FRAC_1_SQRT_2;
        let f = one([r, r], 3.0);
        assert!((f.y_at_fault_m.unwrap() + 3.0).abs() < 1e-9, "{f:?}");
        assert!((f.length_m - 39.0).abs() < 0.01, "{f:?}");
        assert!((f.width_m - 0.05).abs() < 1e-3, "{f:?}");
        let len = ((f.x1_m - f.x0_m).powi(2) + (f.y1_m - f.y0_m).powi(2)).sqrt();
        assert!((len - f.length_m).abs() < 1e-9);
    }

    #[test]
    fn fold_axis_range() {
        use std::f64::consts::{FRAC_PI_2, PI};
        assert_eq!(fold_axis(FRAC_PI_2), FRAC_PI_2);
        assert!((fold_axis(-FRAC_PI_2) - FRAC_PI_2).abs() < 1e-12);
        assert!((fold_axis(PI) - 0.0).abs() < 1e-12);
        assert!((fold_axis(0.75 * PI) + 0.25 * PI).abs() < 1e-12);
    }

    #[test]
    fn median_and_mean_sd() {
        assert_eq!(median([3.0, 1.0, 2.0].into_iter()), Some(2.0));
        assert_eq!(median([4.0, 1.0].into_iter()), Some(2.5));
        assert_eq!(median(std::iter::empty()), None);
        assert_eq!(mean_sd(&[]), (None, None));
        assert_eq!(mean_sd(&[2.0]), (Some(2.0), None));
        let (m, s) = mean_sd(&[1.0, 3.0]);
        assert_eq!(m, Some(2.0));
        assert!((s.unwrap() - 2f64.sqrt()).abs() < 1e-12);
    }
}
