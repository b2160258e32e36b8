//! The surface fractures followed through the offset: identity by shared cracks, the longer
//! set, its maturity, and where fault-parallel P-shears first link two Riedels.
//!
//! The paper's S is "the spacing S between the longer ones": after the hierarchical selection
//! (Section 2.3.1) "only some of them continue to grow". The first generation measured at one
//! offset is not that set; this module measures both sets at every offset of a series.
//!
//! # Rule
//! ```text
//! input     one Measurement per offset o_0 < o_1 < … (cracks formed up to o_k), its
//!           `all_fractures` with their cracks (indices into one crack array)
//! identity  fracture f at o_k continues track t when |cracks(f) ∩ cracks(t)| ≥
//!           track_min_overlap · min(|cracks(f)|, |cracks(t)|), t's cracks being those of its
//!           last fracture; pairs taken greedily by shared count (ties: lower track id, then
//!           lower fracture index); a fracture without a track starts one
//! sense     the dominant sense at o_k: the majority of the all set (tie: sign of the mean ω)
//! all       every kept fracture: ω = mean ± sd over them; S = successive differences of
//!           y at x = 0 of those of the dominant sense
//! length    a fracture's trace length: its cracks' central 60 % along its axis / 0.6 (robust
//!           to the few background cracks that join its ends, unlike the extent); the rules
//!           read the median of its track's lengths at the offsets k − 1, k, k + 1
//! longer    the dominant sense's fractures with length ≥ longer_fraction · the longest of them
//!           (default 0.5); ω and S as above over them
//! arrested  a fracture of the all set not in the longer set whose length grew by less than
//!           arrest_growth (0.2·T) over the last arrest_offsets (4) offsets
//! saturated the cumulative field at o_k leaves fewer than saturation_intact_fraction (5 %)
//!           of the measured region's cells (squares of SATURATION_CELL_FRACTION·T = T/10)
//!           without a measured crack: the band is cracked all over, there is no intact
//!           ground between fractures, and whatever pattern is found there (the fabric of the
//!           last holes) is no fracture set. Cracks never heal, so the field stays saturated:
//!           the series is cut at the first saturated offset, and no longer set, maturity or
//!           summary is taken from it or after it
//! maturity  the start of the last run of ≥ maturity_offsets (3) successive offsets before
//!           saturation whose longer sets (≥ 2 fractures) hold the same tracks: the set has
//!           stopped changing; the summary's longer set is taken there (not mature: at the
//!           last offset before saturation with ≥ 2 longer ones)
//! between   per gap between successive longer fractures: the all-set fractures of the sense
//!           inside it. A real selection ("every other fracture arrests") gives ≈ 1 per gap,
//!           most of them arrested; the harmonic rule choosing 2S on a set of similar
//!           fractures gives a longer set equal to the all set (0 per gap) and S_longer = S_all
//! P-link    successive longer fractures A, B are linked when a straight strip within 30° of
//!           the fault (≤ 10° towards the Riedels' strike, and ≥ 20° off it) joins a point of A
//!           to a point of B
//!           and holds more cracks than the background by 5 √(background + 1), at least half
//!           the Riedels' own cracks per metre, the excess spread along its whole length (see
//!           [`p_link`]); the series flags the first offset from which a link is found at
//!           2 successive offsets
//! ```

use serde::Serialize;

use super::{Fracture, Layer, MeasureOptions, Measurement, mean_sd};
use crate::dem::cracks::CrackEvent;

/// Default arrest threshold: growth over the arrest window below this fraction of T [-].
pub const DEFAULT_ARREST_GROWTH_FRACTION: f64 = 0.2;
/// Side of the cells of the saturation test over T [-]: a tenth of T, the scale of the intact
/// ground between the fractures of an array (their spacing is 1–3 T).
pub const SATURATION_CELL_FRACTION: f64 = 0.1;
/// Default of `measure.saturation_intact_fraction`: the field is saturated when fewer than 5 %
/// of the cells hold no crack [-].
pub const DEFAULT_SATURATION_INTACT_FRACTION: f64 = 0.05;
/// Offsets (centred, odd) over which a track's trace lengths are smoothed by their median
/// before the longer and arrest rules read them: a length that jumps at one offset (a few
/// background cracks joining a fracture's strip) does not move a fracture in or out [-].
pub const LENGTH_WINDOW: usize = 3;
/// A P-shear strip makes at most this angle with the fault trace (the y axis) on the side
/// opposite to the Riedels (P-shears are antithetic to R in angle) [deg].
pub const P_MAX_ANGLE_DEG: f64 = 30.0;
/// … and at most this angle on the Riedels' side [deg] …
pub const P_MAX_SYNTHETIC_ANGLE_DEG: f64 = 10.0;
/// … and never closer than this to the Riedels' own strike (A's ω), so that a strip never runs
/// along a Riedel (at ω = 16° the strips stop at −4°) [deg].
pub const P_MIN_OFF_STRIKE_DEG: f64 = 20.0;
/// Step of the P-shear strip angles [deg].
pub const P_ANGLE_STEP_DEG: f64 = 2.0;
/// Half-width of a P-shear strip in u-bins (as a fracture's strip) [-].
pub const P_STRIP_BINS: f64 = 2.0;
/// A link is flagged from the first offset where it is found at this many successive
/// offsets (cracks never heal: a real link is seen again) [-].
pub const P_PERSIST_OFFSETS: usize = 2;
/// A linking strip's excess per metre is at least this fraction of the two Riedels' own
/// cracks per metre of trace [-]: a link is a through-going fracture like them, not a sparse
/// chain of early damage along the fault.
pub const P_MIN_DENSITY_RATIO: f64 = 0.5;
/// A linking strip is read in pieces of this many u-bins along it [-].
pub const P_PIECE_BINS: f64 = 4.0;
/// Of a linking strip's pieces, at least this fraction hold more cracks than the background
/// by √(background + 1) [-]: the excess runs along the whole strip, not in one spot (a strip
/// crossing a fracture between A and B, or grazing one's tip).
pub const P_MIN_FILLED_FRACTION: f64 = 0.8;
/// Excess of a linking strip over the background, in √(background + 1) [-].
pub const P_EXCESS_SIGMAS: f64 = 5.0;

/// One offset of a series: the measurement of the cracks formed up to it.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// Offset [m].
    pub offset_m: f64,
    /// The cracks formed up to the offset: indices into the series' crack array.
    pub crack_idx: Vec<usize>,
    /// The measurement on those cracks, its `all_members` indexing the series' crack array.
    pub measurement: Measurement,
}

/// ω and S of one set of fractures at one offset. `None` where it cannot be computed.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct SetStats {
    /// Fractures in the set [-].
    pub n: usize,
    /// Mean ω [deg].
    pub omega_mean_deg: Option<f64>,
    /// Sample sd of ω [deg].
    pub omega_sd_deg: Option<f64>,
    /// Mean spacing along y between successive fractures of the dominant sense [m].
    pub spacing_mean_m: Option<f64>,
    /// Sample sd of the spacings [m].
    pub spacing_sd_m: Option<f64>,
    /// Spacings [-].
    pub n_spacings: usize,
    /// Mean S/T [-].
    pub s_over_t_mean: Option<f64>,
    /// sd of S/T [-].
    pub s_over_t_sd: Option<f64>,
}

impl SetStats {
    /// ω over `set`, S over the fractures of `sense` (±1) in it with a crossing of x = 0.
    pub fn of(set: &[&Fracture], sense: f64, thickness_m: f64) -> SetStats {
        let omegas: Vec<f64> = set.iter().map(|f| f.omega_deg).collect();
        let (omega_mean_deg, omega_sd_deg) = mean_sd(&omegas);
        let spacings = spacings(set, sense);
        let (spacing_mean_m, spacing_sd_m) = mean_sd(&spacings);
        SetStats {
            n: set.len(),
            omega_mean_deg,
            omega_sd_deg,
            spacing_mean_m,
            spacing_sd_m,
            n_spacings: spacings.len(),
            s_over_t_mean: spacing_mean_m.map(|s| s / thickness_m),
            s_over_t_sd: spacing_sd_m.map(|s| s / thickness_m),
        }
    }
}

/// Successive differences of y at x = 0 of the fractures of `sense` in `set`, sorted by it.
fn spacings(set: &[&Fracture], sense: f64) -> Vec<f64> {
    let ys = crossings(set, sense);
    ys.windows(2).map(|w| w[1] - w[0]).collect()
}

/// Sorted y at x = 0 of the fractures of `sense` in `set`.
fn crossings(set: &[&Fracture], sense: f64) -> Vec<f64> {
    let mut ys: Vec<f64> = set
        .iter()
        .filter(|f| f.omega_deg * sense > 0.0)
        .filter_map(|f| f.y_at_fault_m)
        .collect();
    ys.sort_by(f64::total_cmp);
    ys
}

/// One fracture of the all set at one offset, with its track.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrackedFracture {
    /// Track id, in order of first appearance (then of position across strike) [-].
    pub track: u32,
    /// The fracture as measured at this offset.
    pub fracture: Fracture,
    /// The length the rule uses: the median of the track's trace lengths over
    /// [`LENGTH_WINDOW`] offsets centred here [m].
    pub length_m: f64,
    /// Of the dominant sense at this offset.
    pub dominant_sense: bool,
    /// In the longer set at this offset.
    pub longer: bool,
    /// Length gained over the last `arrest_offsets` offsets [m]; `None` when the track did not
    /// exist then.
    pub growth_m: Option<f64>,
    /// Not longer, of the dominant sense, and grew by less than the arrest threshold.
    pub arrested: bool,
}

/// Both sets at one offset.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OffsetSets {
    /// Offset [m].
    pub offset_m: f64,
    /// Offset over T [-].
    pub offset_over_t: f64,
    /// Dominant sense of the all set (+1, −1; 0 without fractures) [-].
    pub sense: f64,
    /// Every kept fracture.
    pub all: SetStats,
    /// The longer fractures.
    pub longer: SetStats,
    /// Arrested fractures of the all set [-].
    pub n_arrested: usize,
    /// Mean count of all-set fractures of the sense between successive longer ones [-].
    pub between_mean: Option<f64>,
    /// Of those between, the fraction arrested [-].
    pub between_arrested_fraction: Option<f64>,
    /// Track ids of the longer set, sorted.
    pub longer_tracks: Vec<u32>,
    /// Successive longer fractures linked by a fault-parallel strip of cracks (a P-shear) [-].
    pub n_p_links: usize,
    /// Fraction of the measured region's cells (side [`SATURATION_CELL_FRACTION`]·T) that hold
    /// no measured crack up to this offset [-]; `None` for a region without cells.
    pub intact_fraction: Option<f64>,
    /// The field is saturated here ([`Tracking::saturated_index`] ≤ this offset): no longer set
    /// is taken here.
    pub saturated: bool,
    /// The fractures, in the order of `Measurement::all_fractures`.
    pub fractures: Vec<TrackedFracture>,
}

/// The series followed through the offset.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tracking {
    /// One entry per snapshot, in order.
    pub offsets: Vec<OffsetSets>,
    /// Tracks started [-].
    pub n_tracks: usize,
    /// Index of the offset at which the longer set became mature: the start of the last run
    /// of at least `maturity_offsets` successive offsets with the same longer set (≥ 2
    /// fractures); `None` if there is none.
    pub mature_index: Option<usize>,
    /// Index of the last offset of that run.
    pub mature_until_index: Option<usize>,
    /// Index of the first offset from which P-shears link two longer fractures at
    /// [`P_PERSIST_OFFSETS`] successive offsets.
    pub p_link_index: Option<usize>,
    /// Offsets at which any link was found (persistent or not) [-].
    pub n_p_link_offsets: usize,
    /// Index of the first offset at which the field is saturated (module doc, "saturated");
    /// `None` if it never is. Maturity and the summary use only the offsets before it.
    pub saturated_index: Option<usize>,
}

/// What `summary.json` keeps of the tracking: the longer set where it is taken, and when it
/// matured and the P-shears linked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LongerSetSummary {
    /// Whether the longer set reached maturity within the series.
    pub mature: bool,
    /// The mature set stays the same up to this offset [m] (`None` when not mature).
    pub mature_until_offset_m: Option<f64>,
    /// That offset over T [-].
    pub mature_until_offset_over_t: Option<f64>,
    /// Offset at which the set is taken [m]: its maturity, else the last offset with ≥ 2
    /// longer fractures.
    pub at_offset_m: f64,
    /// That offset over T [-].
    pub at_offset_over_t: f64,
    /// The longer set there.
    pub longer: SetStats,
    /// The all set there.
    pub all: SetStats,
    /// Mean count of all-set fractures between successive longer ones there [-].
    pub between_mean: Option<f64>,
    /// Of those, the fraction arrested [-].
    pub between_arrested_fraction: Option<f64>,
    /// First offset from which P-shears link two longer fractures at [`P_PERSIST_OFFSETS`]
    /// successive offsets [m]; `None` if none did.
    pub p_link_offset_m: Option<f64>,
    /// Offsets of the series at which any link was found, persistent or not [-].
    pub n_p_link_offsets: usize,
    /// That offset over T [-].
    pub p_link_offset_over_t: Option<f64>,
    /// Fraction of the measured region's cells without a crack where the set is taken [-].
    pub intact_fraction: Option<f64>,
    /// First offset at which the field is saturated [m]; `None` if it never is within the
    /// series. No offset from it on is used.
    pub saturated_from_offset_m: Option<f64>,
    /// That offset over T [-].
    pub saturated_from_offset_over_t: Option<f64>,
    /// Tracks over the series [-].
    pub n_tracks: usize,
    /// Offsets in the series [-].
    pub n_offsets: usize,
}

impl Tracking {
    /// The offset at which the summary's longer set is taken: maturity, else the last before
    /// saturation with ≥ 2 longer fractures.
    pub fn chosen_index(&self) -> Option<usize> {
        let usable = self.saturated_index.unwrap_or(self.offsets.len());
        self.mature_index
            .or_else(|| self.offsets[..usable].iter().rposition(|o| o.longer.n >= 2))
    }

    /// The summary; `None` when no offset before saturation has two longer fractures.
    pub fn summary(&self, thickness_m: f64) -> Option<LongerSetSummary> {
        let k = self.chosen_index()?;
        let o = &self.offsets[k];
        let p = self.p_link_index.map(|i| self.offsets[i].offset_m);
        Some(LongerSetSummary {
            mature: self.mature_index.is_some(),
            mature_until_offset_m: self.mature_until_index.map(|i| self.offsets[i].offset_m),
            mature_until_offset_over_t: self
                .mature_until_index
                .map(|i| self.offsets[i].offset_over_t),
            at_offset_m: o.offset_m,
            at_offset_over_t: o.offset_over_t,
            longer: o.longer,
            all: o.all,
            between_mean: o.between_mean,
            between_arrested_fraction: o.between_arrested_fraction,
            p_link_offset_m: p,
            p_link_offset_over_t: p.map(|x| x / thickness_m),
            n_p_link_offsets: self.n_p_link_offsets,
            intact_fraction: o.intact_fraction,
            saturated_from_offset_m: self.saturated_index.map(|i| self.offsets[i].offset_m),
            saturated_from_offset_over_t: self
                .saturated_index
                .map(|i| self.offsets[i].offset_over_t),
            n_tracks: self.n_tracks,
            n_offsets: self.offsets.len(),
        })
    }
}

/// One row of `fracture_tracks.csv`: one fracture of the all set at one offset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrackRow {
    /// Track id [-].
    pub track: u32,
    /// Offset [m].
    pub offset_m: f64,
    /// Offset over T [-].
    pub offset_over_t: f64,
    /// Cracks of the fracture [-].
    pub n_cracks: usize,
    /// Strike [deg].
    pub omega_deg: f64,
    /// The rule's length: the median of the track's trace lengths
    /// ([`Fracture::trace_length_m`]) over [`LENGTH_WINDOW`] offsets centred here [m].
    pub length_m: f64,
    /// The trace length measured at this offset alone [m].
    pub trace_length_m: f64,
    /// Length gained over the arrest window [m].
    pub growth_m: Option<f64>,
    /// y at x = 0 [m].
    pub y_at_fault_m: Option<f64>,
    /// Centroid x [m].
    pub centroid_x_m: f64,
    /// Centroid y [m].
    pub centroid_y_m: f64,
    /// In the longer set.
    pub longer: bool,
    /// Arrested.
    pub arrested: bool,
}

impl Tracking {
    /// Every tracked fracture at every offset, by offset then track.
    pub fn rows(&self) -> Vec<TrackRow> {
        let mut out = Vec::new();
        for o in &self.offsets {
            let mut v: Vec<&TrackedFracture> = o.fractures.iter().collect();
            v.sort_by_key(|x| x.track);
            out.extend(v.into_iter().map(|x| TrackRow {
                track: x.track,
                offset_m: o.offset_m,
                offset_over_t: o.offset_over_t,
                n_cracks: x.fracture.n_cracks,
                omega_deg: x.fracture.omega_deg,
                length_m: x.length_m,
                trace_length_m: x.fracture.trace_length_m,
                growth_m: x.growth_m,
                y_at_fault_m: x.fracture.y_at_fault_m,
                centroid_x_m: x.fracture.centroid_x_m,
                centroid_y_m: x.fracture.centroid_y_m,
                longer: x.longer,
                arrested: x.arrested,
            }));
        }
        out
    }
}

/// Size of the intersection of two sorted index lists.
fn shared(a: &[usize], b: &[usize]) -> usize {
    let (mut i, mut j, mut n) = (0, 0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                n += 1;
                i += 1;
                j += 1;
            }
        }
    }
    n
}

/// Follow the fractures of `snaps` (increasing offsets) through the series; `cracks` is the
/// array their indices refer to. See the module doc for the rule.
pub fn track(
    cracks: &[CrackEvent],
    snaps: &[Snapshot],
    layer: &Layer,
    opts: &MeasureOptions,
) -> Tracking {
    let t = layer.thickness_m;
    let arrest = opts.arrest_growth_for(layer);
    // per track: its last fracture's cracks (sorted), and its length at each offset
    let mut last: Vec<Vec<usize>> = Vec::new();
    let mut lengths: Vec<Vec<Option<f64>>> = Vec::new();
    let mut track_ids: Vec<Vec<usize>> = Vec::with_capacity(snaps.len());
    for (k, snap) in snaps.iter().enumerate() {
        let m = &snap.measurement;
        let members: Vec<Vec<usize>> = m
            .all_members
            .iter()
            .map(|v| {
                let mut v = v.clone();
                v.sort_unstable();
                v
            })
            .collect();
        // candidate pairs (shared, track, fracture)
        let mut pairs: Vec<(usize, usize, usize)> = Vec::new();
        for (ti, tm) in last.iter().enumerate() {
            for (fi, fm) in members.iter().enumerate() {
                let n = shared(tm, fm);
                let small = tm.len().min(fm.len());
                if n > 0 && n as f64 >= opts.track_min_overlap * small as f64 {
                    pairs.push((n, ti, fi));
                }
            }
        }
        pairs.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut of_fracture: Vec<Option<usize>> = vec![None; members.len()];
        let mut taken = vec![false; last.len()];
        for &(_, ti, fi) in &pairs {
            if !taken[ti] && of_fracture[fi].is_none() {
                taken[ti] = true;
                of_fracture[fi] = Some(ti);
            }
        }
        for l in lengths.iter_mut() {
            l.push(None);
        }
        let ids: Vec<usize> = of_fracture
            .iter()
            .map(|o| {
                o.unwrap_or_else(|| {
                    last.push(Vec::new());
                    lengths.push(vec![None; k + 1]);
                    last.len() - 1
                })
            })
            .collect();
        for (fi, &ti) in ids.iter().enumerate() {
            last[ti] = members[fi].clone();
            lengths[ti][k] = Some(m.all_fractures[fi].trace_length_m);
        }
        track_ids.push(ids);
    }
    // The rule's length: the median of the track's trace lengths at the offsets around
    // (LENGTH_WINDOW centred, those where it was seen).
    let half = LENGTH_WINDOW / 2;
    let smooth: Vec<Vec<Option<f64>>> = lengths
        .iter()
        .map(|l| {
            (0..l.len())
                .map(|k| {
                    l[k]?;
                    let lo = k.saturating_sub(half);
                    let hi = (k + half).min(l.len() - 1);
                    super::median(l[lo..=hi].iter().flatten().copied())
                })
                .collect()
        })
        .collect();
    let intact = intact_fractions(cracks, snaps, layer, opts);
    let saturated_index = intact
        .iter()
        .position(|f| f.is_some_and(|f| f < opts.saturation_intact_fraction));
    let ctx = SeriesContext {
        cracks,
        lengths: &smooth,
        arrest_m: arrest,
        layer,
        opts,
        thickness_m: t,
    };
    let mut offsets: Vec<OffsetSets> = snaps
        .iter()
        .zip(&track_ids)
        .enumerate()
        .map(|(k, (snap, ids))| sets_at(&ctx, snap, ids, k))
        .collect();
    for (k, o) in offsets.iter_mut().enumerate() {
        o.intact_fraction = intact[k];
        o.saturated = saturated_index.is_some_and(|s| k >= s);
    }
    let n = offsets.len();
    // Runs of successive offsets before saturation with the same longer set (≥ 2 fractures):
    // the last one of at least maturity_offsets is the mature set.
    let usable = saturated_index.unwrap_or(n);
    let mut runs: Vec<(usize, usize)> = Vec::new();
    let mut k = 0;
    while k < usable {
        let mut e = k;
        while e + 1 < usable && offsets[e + 1].longer_tracks == offsets[k].longer_tracks {
            e += 1;
        }
        if offsets[k].longer.n >= 2 && e + 1 - k >= opts.maturity_offsets {
            runs.push((k, e));
        }
        k = e + 1;
    }
    let mature_run = runs.last().copied();
    let mature_index = mature_run.map(|r| r.0);
    // cracks never heal: a link that is real is seen again at the next offsets
    let p_link_index = (0..n).find(|&k| {
        k + P_PERSIST_OFFSETS <= n
            && offsets[k..k + P_PERSIST_OFFSETS]
                .iter()
                .all(|o| o.n_p_links > 0)
    });
    let n_p_link_offsets = offsets.iter().filter(|o| o.n_p_links > 0).count();
    Tracking {
        offsets,
        n_tracks: last.len(),
        mature_index,
        mature_until_index: mature_run.map(|r| r.1),
        p_link_index,
        n_p_link_offsets,
        saturated_index,
    }
}

/// Per snapshot, the fraction of the measured region's cells (squares of
/// [`SATURATION_CELL_FRACTION`]·T, whole cells only) that hold none of the measured cracks
/// (slab, region) formed up to its offset. An unbounded side of the region is bounded by the
/// measured cracks of the last snapshot. `None` where the region holds no whole cell.
pub fn intact_fractions(
    cracks: &[CrackEvent],
    snaps: &[Snapshot],
    layer: &Layer,
    opts: &MeasureOptions,
) -> Vec<Option<f64>> {
    let keep = super::selector(layer, opts);
    let r = opts.region_for(layer);
    let cell = SATURATION_CELL_FRACTION * layer.thickness_m;
    let last: Vec<&CrackEvent> = snaps
        .last()
        .map(|s| {
            s.crack_idx
                .iter()
                .map(|&i| &cracks[i])
                .filter(|c| keep(c))
                .collect()
        })
        .unwrap_or_default();
    let bound = |lo: f64, hi: f64, v: &dyn Fn(&CrackEvent) -> f64| {
        let lo = if lo.is_finite() {
            lo
        } else {
            last.iter().map(|c| v(c)).fold(f64::INFINITY, f64::min)
        };
        let hi = if hi.is_finite() {
            hi
        } else {
            last.iter().map(|c| v(c)).fold(f64::NEG_INFINITY, f64::max)
        };
        (lo, hi)
    };
    let (x0, x1) = bound(r.x_min_m, r.x_max_m, &|c| c.x_m);
    let (y0, y1) = bound(r.y_min_m, r.y_max_m, &|c| c.y_m);
    let count = |lo: f64, hi: f64| {
        if hi > lo {
            ((hi - lo) / cell).floor() as usize
        } else {
            0
        }
    };
    let (nx, ny) = (count(x0, x1), count(y0, y1));
    if nx == 0 || ny == 0 {
        return vec![None; snaps.len()];
    }
    // whole cells, centred in the region
    let (ox, oy) = (
        0.5 * (x0 + x1 - nx as f64 * cell),
        0.5 * (y0 + y1 - ny as f64 * cell),
    );
    snaps
        .iter()
        .map(|s| {
            let mut hit = vec![false; nx * ny];
            for c in s.crack_idx.iter().map(|&i| &cracks[i]).filter(|c| keep(c)) {
                let (fx, fy) = ((c.x_m - ox) / cell, (c.y_m - oy) / cell);
                if fx >= 0.0 && fy >= 0.0 && (fx as usize) < nx && (fy as usize) < ny {
                    hit[fy as usize * nx + fx as usize] = true;
                }
            }
            let n_hit = hit.iter().filter(|&&h| h).count();
            Some(1.0 - n_hit as f64 / (nx * ny) as f64)
        })
        .collect()
}

/// What [`sets_at`] needs of the whole series: the same at every snapshot.
#[derive(Clone, Copy)]
struct SeriesContext<'a> {
    /// The array the snapshots' crack indices refer to.
    cracks: &'a [CrackEvent],
    /// Per track, its length at each offset (the rule's length, smoothed over
    /// [`LENGTH_WINDOW`] offsets; `None` where the track was not seen) [m].
    lengths: &'a [Vec<Option<f64>>],
    /// A fracture that grew less than this over the last `arrest_offsets` offsets is arrested
    /// [m].
    arrest_m: f64,
    /// The measured layer.
    layer: &'a Layer,
    /// The measurement's options.
    opts: &'a MeasureOptions,
    /// Layer thickness T [m].
    thickness_m: f64,
}

/// Both sets at snapshot `k` of the series `ctx`, whose fractures belong to tracks `ids`.
fn sets_at(ctx: &SeriesContext, snap: &Snapshot, ids: &[usize], k: usize) -> OffsetSets {
    let SeriesContext {
        cracks,
        lengths,
        arrest_m: arrest,
        layer,
        opts,
        thickness_m: t,
    } = *ctx;
    let fr = &snap.measurement.all_fractures;
    let n_pos = fr.iter().filter(|f| f.omega_deg > 0.0).count();
    let n_neg = fr.iter().filter(|f| f.omega_deg < 0.0).count();
    let sense = match n_pos.cmp(&n_neg) {
        std::cmp::Ordering::Greater => 1.0,
        std::cmp::Ordering::Less => -1.0,
        std::cmp::Ordering::Equal if fr.is_empty() => 0.0,
        std::cmp::Ordering::Equal => {
            let m: f64 = fr.iter().map(|f| f.omega_deg).sum();
            if m < 0.0 { -1.0 } else { 1.0 }
        }
    };
    let dominant = |f: &Fracture| f.omega_deg * sense > 0.0 && f.y_at_fault_m.is_some();
    let len = |ti: usize| lengths[ti][k].unwrap_or(0.0);
    let longest = fr
        .iter()
        .zip(ids)
        .filter(|(f, _)| dominant(f))
        .map(|(_, &ti)| len(ti))
        .fold(0.0, f64::max);
    let tracked: Vec<TrackedFracture> = fr
        .iter()
        .zip(ids)
        .map(|(f, &ti)| {
            let longer = dominant(f) && len(ti) >= opts.longer_fraction * longest;
            let growth_m = k
                .checked_sub(opts.arrest_offsets)
                .and_then(|k0| lengths[ti][..=k0].iter().rev().flatten().next().copied())
                .map(|l0| len(ti) - l0);
            TrackedFracture {
                track: ti as u32,
                length_m: len(ti),
                fracture: Fracture { longer, ..*f },
                dominant_sense: dominant(f),
                longer,
                growth_m,
                arrested: !longer && dominant(f) && growth_m.is_some_and(|g| g < arrest),
            }
        })
        .collect();
    let all: Vec<&Fracture> = fr.iter().collect();
    let longer: Vec<&Fracture> = tracked
        .iter()
        .filter(|x| x.longer)
        .map(|x| &x.fracture)
        .collect();
    let mut longer_tracks: Vec<u32> = tracked
        .iter()
        .filter(|x| x.longer)
        .map(|x| x.track)
        .collect();
    longer_tracks.sort_unstable();
    // between successive longer crossings
    let ly = crossings(&longer, sense);
    let (mut n_between, mut n_between_arrested) = (0usize, 0usize);
    for x in tracked.iter().filter(|x| x.dominant_sense && !x.longer) {
        let y = x.fracture.y_at_fault_m.unwrap_or(f64::NAN);
        if ly.len() >= 2 && y > ly[0] && y < ly[ly.len() - 1] {
            n_between += 1;
            n_between_arrested += usize::from(x.arrested);
        }
    }
    let gaps = ly.len().saturating_sub(1);
    let n_p_links = if longer.len() >= 2 {
        let mut lf: Vec<(usize, &TrackedFracture)> = tracked
            .iter()
            .enumerate()
            .filter(|(_, x)| x.longer && x.fracture.y_at_fault_m.is_some())
            .collect();
        lf.sort_by(|a, b| {
            a.1.fracture
                .y_at_fault_m
                .unwrap()
                .total_cmp(&b.1.fracture.y_at_fault_m.unwrap())
        });
        lf.windows(2)
            .filter(|w| {
                p_link(
                    cracks,
                    &snap.crack_idx,
                    &snap.measurement,
                    w[0].0,
                    w[1].0,
                    layer,
                    opts,
                )
            })
            .count()
    } else {
        0
    };
    let (all, longer) = (
        SetStats::of(&all, sense, t),
        SetStats::of(&longer, sense, t),
    );
    OffsetSets {
        offset_m: snap.offset_m,
        offset_over_t: snap.offset_m / t,
        sense,
        all,
        longer,
        n_arrested: tracked.iter().filter(|x| x.arrested).count(),
        between_mean: (gaps > 0).then(|| n_between as f64 / gaps as f64),
        between_arrested_fraction: (n_between > 0)
            .then(|| n_between_arrested as f64 / n_between as f64),
        longer_tracks,
        n_p_links,
        intact_fraction: None,
        saturated: false,
        fractures: tracked,
    }
}

/// Whether fault-parallel cracks link fractures `a` and `b` (indices into the measurement's
/// `all_fractures`) at this snapshot.
///
/// ```text
/// strip     from a point p on A's segment (every bin along it) at angle θ to +y, θ·sense in
///           [−P_MAX_ANGLE_DEG, min(P_MAX_SYNTHETIC_ANGLE_DEG, |ω_A| − P_MIN_OFF_STRIKE_DEG)]
///           in steps of P_ANGLE_STEP_DEG, to
///           where it meets B's line, which must be on B's segment (± 1 bin); half-width
///           P_STRIP_BINS bins
/// cracks    the measured cracks (slab, region) formed up to the offset, not in A or B
/// reference the density of those cracks in the box spanned by A and B times the strip's area
/// linked    excess = count − reference ≥ P_EXCESS_SIGMAS·√(reference + 1), excess per metre
///           ≥ P_MIN_DENSITY_RATIO × A's and B's cracks per metre of trace (less the
///           background's), and in pieces of
///           P_PIECE_BINS bins along the strip, ≥ P_MIN_FILLED_FRACTION of them hold
///           ≥ r + √(r + 1) cracks (r: the piece's reference)
/// ```
pub fn p_link(
    cracks: &[CrackEvent],
    crack_idx: &[usize],
    m: &Measurement,
    a: usize,
    b: usize,
    layer: &Layer,
    opts: &MeasureOptions,
) -> bool {
    let (fa, fb) = (&m.all_fractures[a], &m.all_fractures[b]);
    let bin = m
        .spectral
        .as_ref()
        .map(|p| p.bin_m)
        .or(m.link_m.map(|l| 0.5 * l))
        .unwrap_or(0.05 * layer.thickness_m);
    let w = P_STRIP_BINS * bin;
    let keep = super::selector(layer, opts);
    // A's and B's own cracks are not a link (those of a fracture between them may be crossed)
    let mut in_fracture = vec![false; cracks.len()];
    for &i in m.all_members[a].iter().chain(&m.all_members[b]) {
        in_fracture[i] = true;
    }
    // the box spanned by the two segments
    let xs = [fa.x0_m, fa.x1_m, fb.x0_m, fb.x1_m];
    let ys = [fa.y0_m, fa.y1_m, fb.y0_m, fb.y1_m];
    let (x_lo, x_hi) = (
        xs.iter().copied().fold(f64::INFINITY, f64::min) - w,
        xs.iter().copied().fold(f64::NEG_INFINITY, f64::max) + w,
    );
    let (y_lo, y_hi) = (
        ys.iter().copied().fold(f64::INFINITY, f64::min) - w,
        ys.iter().copied().fold(f64::NEG_INFINITY, f64::max) + w,
    );
    let pts: Vec<[f64; 2]> = crack_idx
        .iter()
        .filter(|&&i| !in_fracture[i] && keep(&cracks[i]))
        .map(|&i| [cracks[i].x_m, cracks[i].y_m])
        .filter(|p| p[0] >= x_lo && p[0] <= x_hi && p[1] >= y_lo && p[1] <= y_hi)
        .collect();
    let region = m.region;
    let area = (x_hi.min(region.x_max_m) - x_lo.max(region.x_min_m)).max(0.0)
        * (y_hi.min(region.y_max_m) - y_lo.max(region.y_min_m)).max(0.0);
    if pts.is_empty() || area <= 0.0 {
        return false;
    }
    let density = pts.len() as f64 / area;
    // A's and B's own cracks per metre: their strips' count per metre less the background's
    // (their strips are 2w wide, as the P strip)
    let riedel_density = ((m.all_members[a].len() + m.all_members[b].len()) as f64
        / (fa.trace_length_m + fb.trace_length_m).max(bin)
        - density * 2.0 * w)
        .max(0.0);
    let seg = |f: &Fracture| ([f.x0_m, f.y0_m], [f.x1_m - f.x0_m, f.y1_m - f.y0_m]);
    let (pa, da) = seg(fa);
    let (pb, db) = seg(fb);
    let len_a = fa.length_m.max(bin);
    let n_along = (len_a / bin).ceil() as usize + 1;
    let sense = if fa.omega_deg < 0.0 { -1.0 } else { 1.0 };
    let max_synthetic = P_MAX_SYNTHETIC_ANGLE_DEG.min(fa.omega_deg.abs() - P_MIN_OFF_STRIKE_DEG);
    if max_synthetic < -P_MAX_ANGLE_DEG {
        return false;
    }
    let n_ang = ((P_MAX_ANGLE_DEG + max_synthetic) / P_ANGLE_STEP_DEG).floor() as usize + 1;
    let tol_b = bin / fb.length_m.max(bin);
    let cross = |u: [f64; 2], v: [f64; 2]| u[0] * v[1] - u[1] * v[0];
    for ia in 0..n_along {
        let s = ia as f64 / (n_along - 1).max(1) as f64;
        let p = [pa[0] + s * da[0], pa[1] + s * da[1]];
        for ib in 0..n_ang {
            let th = sense * (-P_MAX_ANGLE_DEG + ib as f64 * P_ANGLE_STEP_DEG).to_radians();
            let d = [th.sin(), th.cos()];
            // p + r·d = pb + q·db
            let den = cross(d, db);
            if den.abs() < 1e-12 {
                continue;
            }
            let e = [pb[0] - p[0], pb[1] - p[1]];
            let r = cross(e, db) / den;
            let q = cross(e, d) / den;
            if !(-tol_b..=1.0 + tol_b).contains(&q) {
                continue;
            }
            // the strip runs from A to B, towards increasing or decreasing y
            let (r0, r1) = if r >= 0.0 { (0.0, r) } else { (r, 0.0) };
            let len = r1 - r0;
            if len < 2.0 * bin {
                continue;
            }
            let piece = P_PIECE_BINS * bin;
            let n_pieces = ((len / piece).round() as usize).max(1);
            let mut counts = vec![0usize; n_pieces];
            for q in &pts {
                let rel = [q[0] - p[0], q[1] - p[1]];
                let along = rel[0] * d[0] + rel[1] * d[1];
                let across = cross(d, rel);
                if across.abs() <= w && along >= r0 && along <= r1 {
                    let i = ((along - r0) / len * n_pieces as f64) as usize;
                    counts[i.min(n_pieces - 1)] += 1;
                }
            }
            let count: usize = counts.iter().sum();
            let reference = density * 2.0 * w * len;
            let excess = count as f64 - reference;
            if excess < P_EXCESS_SIGMAS * (reference + 1.0).sqrt()
                || excess / len < P_MIN_DENSITY_RATIO * riedel_density
            {
                continue;
            }
            let r_piece = reference / n_pieces as f64;
            let filled = counts
                .iter()
                .filter(|&&c| c as f64 >= r_piece + (r_piece + 1.0).sqrt())
                .count();
            if filled as f64 >= P_MIN_FILLED_FRACTION * n_pieces as f64 {
                return true;
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shared_counts_the_intersection() {
        assert_eq!(shared(&[1, 3, 5, 7], &[2, 3, 4, 7, 9]), 2);
        assert_eq!(shared(&[], &[1]), 0);
        assert_eq!(shared(&[1, 2], &[1, 2]), 2);
    }
}
