//! The `segments` method: fractures as continuous runs of cracks along straight strips, taken
//! one at a time, strongest first (a Hough transform over segments rather than lines).
//!
//! Written for the fields the two other methods miss (issue 23, `tests/labelled.rs`): an
//! irregular set, fractures of different lengths and strikes side by side, a background that
//! percolates at DBSCAN's link distance. It assumes no period (unlike [`super::spectral`]) and
//! no gap between fractures (unlike [`super::dbscan`]); what it asks of a fracture is that its
//! cracks lie in a narrow straight strip, continuously, well above the background's density.
//!
//! # Steps
//! ```text
//! 0. scales     r = the median crack size ½(Ra + Rb) of the selected cracks (≈ a radius);
//!               w = strip width (default 3·r), g = largest gap along a fracture (default 3·r),
//!               b = r the bin along a strip; λ = selected cracks / area of the measured region
//!               (cut to their bounding box), p = 1 − exp(−λ·w·b) the chance that the
//!               background occupies a bin, q = p + κ·(1 − p) (κ = segment_contrast, 0.3)
//! 1. scan       for every strike ω on a 1° grid over ±[10°, 85°]: v along (sin ω, cos ω), u
//!               across; strips of width w every w/2 in u; in each, the cracks binned along v
//! 2. candidate  in each strip, Kadane's maximum sub-array over its occupied bins (each +1,
//!               each bin spanned −q, a gap over g ends the run): the stretch occupied more often
//!               than q. A candidate when it is ≥ l_min long (default 0.3·T), holds c ≥
//!               min_cracks cracks, and stands out of the count f of the denser of the two
//!               strips next to it (w to either side) over the same stretch, a fracture being
//!               narrow, and out of the mean background λ·w·l:
//!               c ≥ 3·f, c − f ≥ 4·√(f + 1), and with e = λ·w·l: c ≥ 2·e, c − e ≥ 6·√(e + 1)
//! 3. take       the candidate of largest excess c − f, over all strikes and strips: a fracture,
//!               its line the PCA line of its cracks; every remaining crack within w of that
//!               segment is removed; back to 1 until no candidate is left
//! 4. keep       fractures ≥ min_length long (default 0.5·T) whose excess is ≥ 0.3 × the
//!               strongest's, of the sense holding the larger excess: the longer set, whose ω
//!               and spacing the measurement reports; every fracture found goes to the tracking
//! 5. S          a fracture's position along the fault is the y where its segment crosses x = 0,
//!               or its mid-point's y when the segment does not reach the fault (the rule of the
//!               hand labels, `tests/fixtures/labelled/README.md`); S = successive differences
//! ```
//! The constants (3, 4, 2, 6, 0.3, 10°) and the defaults were chosen on the five labelled fields
//! of `tests/fixtures/labelled/` first made and on a uniform background (no fracture found).
//! The flanks were moved from 2·w (their mean) to w (the denser) on 2026-12-23, chosen on those
//! fields and the first held-out one (Yade seed 13), where the 2·w flanks let strips along a
//! wide damage zone win at low angles: on their 13 labelled offsets the `longer` comparisons
//! passing went from 2 to 4, the median ω error from 7.7° to 2.6°, the median spacing error
//! from 44 % to 11 % (`scripts/measure_vs_labels.py`). Yade seed 14 was made and labelled after
//! that change (`docs/results.md` has what the method does there).
//!
//! Deterministic: the scan runs in parallel over strikes, and the candidate is the maximum of a
//! total order (excess, then strike index, strip, start), so the result does not depend on the
//! number of threads.

use rayon::prelude::*;

use super::{Fracture, MIN_CROSSING_DEG, MeasureOptions, Region, fit_line, median};
use crate::dem::cracks::CrackEvent;

/// Default strip width in median crack sizes (3 sizes ≈ 1.5 diameters) [-].
pub const DEFAULT_WIDTH_SIZES: f64 = 3.0;
/// Default largest gap along a fracture in median crack sizes (3 sizes ≈ 1.5 diameters) [-].
pub const DEFAULT_GAP_SIZES: f64 = 3.0;
/// Default shortest run found, as a fraction of T [-].
pub const DEFAULT_MIN_RUN_FRACTION: f64 = 0.3;
/// Default contrast κ: a fracture's strip has its bins occupied more often than the
/// background's chance p by κ of the way to 1 [-].
pub const DEFAULT_CONTRAST: f64 = 0.3;
/// The flanking strips of a candidate lie this many half-width bins to either side (w: the
/// strips next to it, touching it) [-]. At 2·w (4 bins, before 2026-12-23) a strip along the
/// axis of a damage zone wider than ~4·w stood out of its flanks and won with a long run at
/// a low angle, strung across the oblique fractures (ω 11–24° low on the held-out Yade field).
const FLANK_BINS: i64 = 2;
/// A fracture holds at least this many times the count of the denser of its flanking strips
/// (a fracture is narrow: it stands out of the strips on both sides of it, not of their mean) [-].
const MIN_RATIO: f64 = 3.0;
/// A fracture holds at least this many times what the mean background puts in its strip [-].
const MIN_BACKGROUND_RATIO: f64 = 2.0;
/// A fracture's excess over the mean background is at least this many √(e + 1) [-]: the scan
/// tries ~10⁵ strips and stretches, so the threshold of one test would pass background runs.
const MIN_BACKGROUND_Z: f64 = 6.0;
/// A fracture's excess over its flanks is at least this many √(flank count + 1) [-].
const MIN_Z: f64 = 4.0;
/// A kept fracture's excess is at least this fraction of the strongest fracture's [-]: the
/// weak bands between the longer ones are found (and tracked) but are not of the longer set.
const MIN_STRENGTH: f64 = 0.3;
/// Strikes within this of the fault are not scanned [deg]: bands along the fault core (Y and
/// P shears, the notch's damage) are not members of the en-echelon set.
pub const MIN_STRIKE_DEG: f64 = 10.0;
/// Step of the strike grid [deg].
const OMEGA_STEP_DEG: f64 = 1.0;
/// Largest |ω| scanned [deg].
const OMEGA_MAX_DEG: f64 = 85.0;
/// At most this many fractures are taken [-].
const MAX_FRACTURES: usize = 200;

/// What the method found.
pub(crate) struct Segments {
    /// Every fracture taken, in the order taken; `kept` marks the longer set.
    pub fractures: Vec<Fracture>,
    /// Every fracture with its cracks (indices into the selection), ordered along the fault.
    pub all: Vec<(Fracture, Vec<usize>)>,
    /// Cracks in a taken fracture [-].
    pub n_in_fractures: usize,
}

/// The resolved settings of one measurement.
#[derive(Debug, Clone, Copy)]
struct Scales {
    /// Strip width w [m].
    width_m: f64,
    /// Largest gap along a run g [m].
    gap_m: f64,
    /// Shortest run l_min [m].
    min_run_m: f64,
    /// Background density λ [m⁻²].
    density_m2: f64,
    /// Bin along the strips b [m].
    bin_m: f64,
    /// Score of a bin spanned q = p + κ·(1 − p), p = 1 − exp(−λ·w·b) the background's chance
    /// of occupying it [-].
    bin_cost: f64,
    /// Ratio R of a candidate's count to its flanks' [-].
    min_ratio: f64,
    /// Significance Z of its excess [-].
    min_z: f64,
    /// A kept fracture's excess over the strongest one's [-].
    min_strength: f64,
}

/// The best run of one scan.
#[derive(Debug, Clone)]
struct Candidate {
    excess: f64,
    omega_index: usize,
    strip: i64,
    v0: f64,
    members: Vec<usize>,
}

impl Candidate {
    /// The total order of the candidates: larger excess first, then the smaller strike index,
    /// strip and start (so that ties never depend on the scan's order).
    fn better_than(&self, o: &Candidate) -> bool {
        match self.excess.total_cmp(&o.excess) {
            std::cmp::Ordering::Greater => true,
            std::cmp::Ordering::Less => false,
            std::cmp::Ordering::Equal => {
                (self.omega_index, self.strip, self.v0.to_bits())
                    < (o.omega_index, o.strip, o.v0.to_bits())
            }
        }
    }
}

/// Steps 0–5 on the selected cracks `used` at `points` (x, y) [m] of `region`, for a layer of
/// thickness `thickness_m` [m]; fractures shorter than `min_length_m` [m] are found but not kept.
pub(crate) fn run(
    used: &[&CrackEvent],
    points: &[[f64; 2]],
    region: &Region,
    opts: &MeasureOptions,
    thickness_m: f64,
    min_length_m: f64,
) -> Segments {
    let Some(scales) = scales(used, points, region, opts, thickness_m) else {
        return Segments {
            fractures: Vec::new(),
            all: Vec::new(),
            n_in_fractures: 0,
        };
    };
    let n_omega = (2.0 * (OMEGA_MAX_DEG - MIN_STRIKE_DEG) / OMEGA_STEP_DEG).round() as usize + 2;
    let omegas: Vec<f64> = (0..n_omega)
        .map(|k| {
            let a = MIN_STRIKE_DEG + (k / 2) as f64 * OMEGA_STEP_DEG;
            if k % 2 == 0 { a } else { -a }
        })
        .filter(|a| a.abs() <= OMEGA_MAX_DEG + 1e-9)
        .map(f64::to_radians)
        .collect();
    let mut alive = vec![true; points.len()];
    let mut taken: Vec<(Fracture, Vec<usize>)> = Vec::new();
    let mut excess: Vec<f64> = Vec::new();
    while taken.len() < MAX_FRACTURES {
        let best = omegas
            .par_iter()
            .enumerate()
            .filter_map(|(k, &w)| best_run(points, &alive, w, k, &scales, opts.min_cracks))
            .reduce_with(|a, b| if a.better_than(&b) { a } else { b });
        let Some(best) = best else { break };
        let Some(mut f) = fit_line(taken.len() as u32, &best.members, points, used) else {
            break;
        };
        remove_near(points, &mut alive, &f, scales.width_m);
        for &i in &best.members {
            alive[i] = false;
        }
        f.y_at_fault_m = position_along_fault(&f);
        excess.push(best.excess);
        taken.push((f, best.members));
    }
    let strongest = excess.iter().copied().fold(0.0, f64::max);
    for ((f, _), e) in taken.iter_mut().zip(&excess) {
        f.kept = f.length_m >= min_length_m && *e >= scales.min_strength * strongest;
    }
    // One set: the sense that holds the larger excess among the kept; the other sense's
    // fractures (conjugates, the end walls' damage) are found but not kept.
    let by_sense = |sign: f64| -> f64 {
        taken
            .iter()
            .zip(&excess)
            .filter(|((f, _), _)| f.kept && f.omega_deg * sign > 0.0)
            .map(|(_, e)| e)
            .sum()
    };
    let sense = if by_sense(-1.0) > by_sense(1.0) {
        -1.0
    } else {
        1.0
    };
    for (f, _) in taken.iter_mut() {
        f.kept &= f.omega_deg * sense > 0.0;
    }
    let n_in_fractures = taken.iter().map(|(_, m)| m.len()).sum();
    let fractures: Vec<Fracture> = taken.iter().map(|(f, _)| *f).collect();
    let mut all = taken;
    all.sort_by(|a, b| along_fault(&a.0).total_cmp(&along_fault(&b.0)));
    Segments {
        fractures,
        all,
        n_in_fractures,
    }
}

/// Step 0; `None` without a usable crack size or area.
fn scales(
    used: &[&CrackEvent],
    points: &[[f64; 2]],
    region: &Region,
    opts: &MeasureOptions,
    thickness_m: f64,
) -> Option<Scales> {
    let size = median(
        used.iter()
            .map(|c| c.size_m)
            .filter(|s| s.is_finite() && *s > 0.0),
    );
    let width_m = opts
        .segment_width_m
        .or(size.map(|s| DEFAULT_WIDTH_SIZES * s))?;
    let gap_m = opts.segment_gap_m.or(size.map(|s| DEFAULT_GAP_SIZES * s))?;
    let min_run_m = opts
        .segment_min_run_m
        .unwrap_or(DEFAULT_MIN_RUN_FRACTION * thickness_m);
    let (lo, hi) = super::bounding_box(points);
    let x = (lo[0].max(region.x_min_m), hi[0].min(region.x_max_m));
    let y = (lo[1].max(region.y_min_m), hi[1].min(region.y_max_m));
    let area = (x.1 - x.0) * (y.1 - y.0);
    let bin_m = size?;
    let density_m2 = points.len() as f64 / area;
    let p = 1.0 - (-density_m2 * width_m * bin_m).exp();
    (area.is_finite() && area > 0.0).then_some(Scales {
        width_m,
        gap_m,
        min_run_m,
        density_m2,
        bin_m,
        bin_cost: p + opts.segment_contrast * (1.0 - p),
        min_ratio: MIN_RATIO,
        min_z: MIN_Z,
        min_strength: MIN_STRENGTH,
    })
}

/// Step 1–2 at strike `omega` [rad]: the candidate run of largest excess, if any.
fn best_run(
    points: &[[f64; 2]],
    alive: &[bool],
    omega: f64,
    omega_index: usize,
    s: &Scales,
    min_cracks: usize,
) -> Option<Candidate> {
    let (sin, cos) = omega.sin_cos();
    let half = 0.5 * s.width_m;
    // (strip, v, index): each crack lies in the two strips that overlap its half-width bin.
    let mut e: Vec<(i64, f64, usize)> = Vec::new();
    for (i, p) in points.iter().enumerate() {
        if !alive[i] {
            continue;
        }
        let v = p[0] * sin + p[1] * cos;
        let u = p[0] * cos - p[1] * sin;
        let bin = (u / half).floor() as i64;
        e.push((bin - 1, v, i));
        e.push((bin, v, i));
    }
    e.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut groups: Vec<(i64, usize, usize)> = Vec::new();
    for (k, x) in e.iter().enumerate() {
        match groups.last_mut() {
            Some(g) if g.0 == x.0 => g.2 = k + 1,
            _ => groups.push((x.0, k, k + 1)),
        }
    }
    // cracks of strip `strip` with v in [v0, v1]
    let count = |strip: i64, v0: f64, v1: f64| -> f64 {
        match groups.binary_search_by(|g| g.0.cmp(&strip)) {
            Ok(g) => {
                let r = &e[groups[g].1..groups[g].2];
                (r.partition_point(|x| x.1 <= v1) - r.partition_point(|x| x.1 < v0)) as f64
            }
            Err(_) => 0.0,
        }
    };
    // the larger count of the two strips next to it (w to either side, 2 half-width bins)
    let flanks = |strip: i64, v0: f64, v1: f64| {
        count(strip - FLANK_BINS, v0, v1).max(count(strip + FLANK_BINS, v0, v1))
    };
    let mut best: Option<Candidate> = None;
    for &(_, start, end) in &groups {
        strip_best(
            &e[start..end],
            s,
            min_cracks,
            omega_index,
            &flanks,
            &mut best,
        );
    }
    best
}

/// Step 2 in one strip (entries sorted by v): Kadane's maximum sub-array over its occupied
/// bins along v, each +1, each bin spanned −q, a gap longer than g ending the run. A sub-run
/// of at least l_min and min_cracks is a candidate when its c cracks stand out of the count
/// f of the denser of its flanking strips (`flanks`) and of the mean background e = λ·w·l:
/// c ≥ 3·f, c − f ≥ Z·√(f + 1), c ≥ 2·e and c − e ≥ 6·√(e + 1); the candidate of largest
/// excess c − f replaces `best`.
fn strip_best(
    strip: &[(i64, f64, usize)],
    s: &Scales,
    min_cracks: usize,
    omega_index: usize,
    flanks: &dyn Fn(i64, f64, f64) -> f64,
    best: &mut Option<Candidate>,
) {
    // occupied bins: (bin index, first entry, one past the last entry)
    let mut bins: Vec<(i64, usize, usize)> = Vec::new();
    for (k, x) in strip.iter().enumerate() {
        let b = (x.1 / s.bin_m).floor() as i64;
        match bins.last_mut() {
            Some(last) if last.0 == b => last.2 = k + 1,
            _ => bins.push((b, k, k + 1)),
        }
    }
    let max_gap_bins = (s.gap_m / s.bin_m).ceil() as i64;
    let (mut cur, mut from) = (f64::NEG_INFINITY, 0);
    for i in 0..bins.len() {
        let fresh = 1.0 - s.bin_cost;
        let extend = if i > 0 && bins[i].0 - bins[i - 1].0 <= max_gap_bins {
            cur + 1.0 - s.bin_cost * (bins[i].0 - bins[i - 1].0) as f64
        } else {
            f64::NEG_INFINITY
        };
        if extend >= fresh {
            cur = extend;
        } else {
            (cur, from) = (fresh, i);
        }
        let run = &strip[bins[from].1..bins[i].2];
        let c = run.len() as f64;
        let (v0, v1) = (run[0].1, run[run.len() - 1].1);
        if v1 - v0 < s.min_run_m
            || run.len() < min_cracks
            || best.as_ref().is_some_and(|b| c <= b.excess)
        {
            continue;
        }
        let f = flanks(run[0].0, v0, v1);
        let excess = c - f;
        let e = s.density_m2 * s.width_m * (v1 - v0);
        if c >= s.min_ratio * f
            && c >= MIN_BACKGROUND_RATIO * e
            && c - e >= MIN_BACKGROUND_Z * (e + 1.0).sqrt()
            && excess >= s.min_z * (f + 1.0).sqrt()
            && best.as_ref().is_none_or(|b| excess > b.excess)
        {
            *best = Some(Candidate {
                excess,
                omega_index,
                strip: run[0].0,
                v0,
                members: run.iter().map(|x| x.2).collect(),
            });
        }
    }
}

/// Remove every alive crack within `width` [m] of the segment of `f` (its extent along the
/// axis widened by `width` at both ends).
fn remove_near(points: &[[f64; 2]], alive: &mut [bool], f: &Fracture, width: f64) {
    let (dx, dy) = (f.x1_m - f.x0_m, f.y1_m - f.y0_m);
    let len = dx.hypot(dy);
    if len <= 0.0 {
        return;
    }
    let (ax, ay) = (dx / len, dy / len);
    for (i, p) in points.iter().enumerate() {
        if !alive[i] {
            continue;
        }
        let (px, py) = (p[0] - f.x0_m, p[1] - f.y0_m);
        let along = px * ax + py * ay;
        let across = (px * ay - py * ax).abs();
        if across <= width && along >= -width && along <= len + width {
            alive[i] = false;
        }
    }
}

/// Step 5: the y where the segment crosses x = 0, or its mid-point's y when it does not reach
/// the fault; `None` for a fracture parallel to the fault (|ω| < [`MIN_CROSSING_DEG`]) [m].
fn position_along_fault(f: &Fracture) -> Option<f64> {
    if f.omega_deg.abs() < MIN_CROSSING_DEG {
        return None;
    }
    if f.x0_m * f.x1_m <= 0.0 && f.x0_m != f.x1_m {
        let t = f.x0_m / (f.x0_m - f.x1_m);
        Some(f.y0_m + t * (f.y1_m - f.y0_m))
    } else {
        Some(0.5 * (f.y0_m + f.y1_m))
    }
}

/// The order of the fractures along the fault (tracking): their position, else their centroid.
fn along_fault(f: &Fracture) -> f64 {
    f.y_at_fault_m.unwrap_or(f.centroid_y_m)
}

#[cfg(test)]
mod tests {
    use super::super::{Layer, MeasureMethod, measure};
    use super::*;
    use crate::dem::cracks::CrackKind;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn crack(x: f64, y: f64) -> CrackEvent {
        CrackEvent {
            step: 0,
            time_s: 0.0,
            x_m: x,
            y_m: y,
            z_m: 0.0,
            kind: CrackKind::Tensile,
            size_m: 5.0,
            nx: 1.0,
            ny: 0.0,
            nz: 0.0,
            energy_j: 0.0,
            i: 0,
            j: 1,
        }
    }

    /// A synthetic top view of a layer T = 100 m (crack size 5 m, one diameter 10 m): fractures
    /// given as (centre y at x = 0 [m], ω [deg], length [m]), a crack every 3 m along each
    /// with ±2 m of scatter across, over a uniform background of `n_background` cracks in
    /// |x| ≤ 150 m, |y| ≤ 600 m.
    fn field(fractures: &[(f64, f64, f64)], n_background: usize, seed: u64) -> Vec<CrackEvent> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut c = Vec::new();
        for &(y0, w, l) in fractures {
            let (s, co) = w.to_radians().sin_cos();
            let n = (l / 3.0) as usize;
            for k in 0..=n {
                let a = -0.5 * l + k as f64 * l / n as f64;
                let e: f64 = rng.random_range(-2.0..2.0);
                c.push(crack(a * s + e * co, y0 + a * co - e * s));
            }
        }
        for _ in 0..n_background {
            c.push(crack(
                rng.random_range(-150.0..150.0),
                rng.random_range(-600.0..600.0),
            ));
        }
        c
    }

    fn opts() -> MeasureOptions {
        MeasureOptions {
            method: MeasureMethod::Segments,
            slab_m: Some(1.0),
            ..Default::default()
        }
    }

    #[test]
    fn finds_an_irregular_set_over_a_background() {
        // Five fractures at irregular positions and strikes, lengths 0.6–1.2 T, and two short
        // ones (0.35 T) that are found but not kept; 600 background cracks (one per 600 m²:
        // a strip of width w holds 0.025 per metre, a fracture 0.33, a contrast of 13). At a
        // contrast of 5 (1500 background cracks) the method takes background runs as extra
        // fractures and lengthens the real ones: it needs fractures well above the background.
        let set = [
            (-420.0, 30.0, 110.0),
            (-250.0, 36.0, 80.0),
            (-60.0, 26.0, 120.0),
            (90.0, 40.0, 60.0),
            (330.0, 33.0, 100.0),
        ];
        let short = [(-150.0, 30.0, 35.0), (220.0, 30.0, 35.0)];
        let mut all: Vec<_> = set.to_vec();
        all.extend(short);
        let cracks = field(&all, 600, 7);
        let m = measure(&cracks, &Layer::new(0.0, 100.0), &opts()).unwrap();
        // Each fracture of the set is found and kept, at its strike and position.
        for &(y0, w, l) in &set {
            let hit = m.kept().find(|f| {
                (f.omega_deg - w).abs() < 4.0 && (f.y_at_fault_m.unwrap() - y0).abs() < 8.0
            });
            let f =
                hit.unwrap_or_else(|| panic!("({y0}, {w}°, {l} m) not found: {:#?}", m.fractures));
            assert!(
                f.length_m > 0.8 * l && f.length_m < 1.45 * l,
                "{l} m: {}",
                f.length_m
            );
        }
        // (Runs chain background cracks at their ends: lengths come out up to 40 % long.)
        // Measured: one of the short ones, chained to background cracks at a lower strike,
        // passes as a sixth fracture; no more than that.
        assert!((5..=6).contains(&m.n_fractures), "{:#?}", m.fractures);
        // the short ones are found (and go to the tracking)
        assert!(m.all_fractures.len() >= 7, "{}", m.all_fractures.len());
    }

    #[test]
    fn a_uniform_background_holds_no_fracture() {
        let cracks = field(&[], 4000, 3);
        let m = measure(&cracks, &Layer::new(0.0, 100.0), &opts()).unwrap();
        assert_eq!(m.n_fractures, 0);
        assert!(m.omega_mean_deg.is_none() && m.spacing_mean_m.is_none());
    }

    #[test]
    fn a_sinistral_set_is_found_at_negative_strikes() {
        let set = [
            (-200.0, -30.0, 100.0),
            (0.0, -30.0, 100.0),
            (200.0, -30.0, 100.0),
        ];
        let m = measure(&field(&set, 500, 5), &Layer::new(0.0, 100.0), &opts()).unwrap();
        assert_eq!((m.n_fractures, m.n_negative), (3, 3));
        assert!((m.omega_mean_deg.unwrap() + 30.0).abs() < 2.0);
        assert!((m.spacing_mean_m.unwrap() - 200.0).abs() < 5.0);
    }

    #[test]
    fn the_result_does_not_depend_on_the_number_of_threads() {
        let set = [
            (-300.0, 30.0, 100.0),
            (-80.0, 35.0, 90.0),
            (150.0, 28.0, 120.0),
        ];
        let cracks = field(&set, 2000, 11);
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| measure(&cracks, &Layer::new(0.0, 100.0), &opts()).unwrap())
        };
        assert_eq!(run(1), run(2));
    }

    #[test]
    fn empty_and_bad_options() {
        let m = measure(&[], &Layer::new(0.0, 100.0), &opts()).unwrap();
        assert_eq!(m.n_fractures, 0);
        let bad = MeasureOptions {
            segment_contrast: 1.5,
            ..opts()
        };
        let e = measure(&[], &Layer::new(0.0, 100.0), &bad).unwrap_err();
        assert!(e.to_string().contains("measure.segment_contrast"), "{e}");
    }
}
