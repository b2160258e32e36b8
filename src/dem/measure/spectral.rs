//! The spectral measurement: a periodogram over strike ω and spacing S (a Radon-like scan),
//! robust to a uniform background of scattered cracks.
//!
//! # Statistic
//! ```text
//! strike (sin ω, cos ω), normal (cos ω, −sin ω):  u = x·cos ω − y·sin ω   (across strike)
//!                                                 v = x·sin ω + y·cos ω   (along strike)
//! fractures crossing x = 0 every S along y are periodic in u with λ = S·|sin ω|
//! wave vector  k = (cos ω, −sin ω)/λ = (|cot ω|/S, −sign ω/S)
//! F(ω, S) = Σ_k exp(2πi·k·p_k)                      (p_k = (x_k, y_k))
//! Z(ω, S) = F − X(k_x)·Y(k_y)/N                     X, Y: the same sums over x alone, y alone
//! P(ω, S) = |Z|²/N
//! ```
//! Z removes what the marginal distributions of x and y alone predict (the band's and the
//! field's edges, a fault-parallel damage zone, a crack density that varies along y): the null
//! hypothesis is "x and y independent", which an oblique periodic structure breaks. Under that
//! null P is ≈ Exp(1) for independent cracks; cracks come in clumps (one particle breaks several
//! bonds) which scales P up, so P is divided by median(P)/ln 2 (the grid is mostly
//! noise; the median of Exp(1) is ln 2; only the shorter half of the spacings is used, where the
//! marginals remove no variance). The false-alarm probability of the grid's maximum is
//! 1 − (1 − exp(−P_norm))^M with M = 3·W_x·L_y·(cot 5° − cot 85°)·(1/S_min² − 1/S_max²): 3 times
//! the number of independent cells (resolution 1/W_x × 1/L_y) of the scanned wave-vector domain,
//! the factor calibrated on uniform fields ([`TRIALS_CALIBRATION`]).
//!
//! # Speed
//! Per angle the cracks are binned in u (bin λ_min/12, sinc(π/12) = 0.989 at the shortest λ)
//! and in x, and the sums over the bins use the recurrence exp(2πi·f·(u₀ + b·h)) = z₀·r^b: one
//! complex multiply-add per bin and spacing. Angles run in parallel (rayon); each angle is
//! sequential and the results are collected in angle order, so nothing depends on the number
//! of threads.

use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::{LN_2, TAU};

use super::{Fracture, Layer, MIN_CROSSING_DEG, MeasureOptions, bounding_box, fit_line, median};
use crate::dem::cracks::CrackEvent;

/// Largest |ω| scanned [deg] (a fracture nearly across the fault: λ ≈ S).
pub const MAX_OMEGA_DEG: f64 = 85.0;
/// Default smallest spacing scanned as a fraction of T [-].
pub const DEFAULT_S_MIN_FRACTION: f64 = 0.3;
/// Half-width of a fracture's strip as a multiple of the u-bin (≈ 2 median crack sizes) [-].
pub const STRIP_BINS: f64 = 2.0;
/// Bin along strike, for a fracture's extent, as a multiple of the u-bin [-].
pub const ALONG_BINS: f64 = 4.0;
/// A fracture's cracks exceed its reference strips' by at least this many √(reference + 1)
/// (the run along strike is the best of many, so well above 3) [-].
pub const EXCESS_SIGMAS: f64 = 5.0;
/// A fracture's segment comes within this fraction of T of the fault trace [-]: en-echelon
/// fractures straddle the fault they grow above; a strip of background far from it is not one.
pub const MAX_FAULT_GAP_FRACTION: f64 = 0.25;
/// Factor on the count of resolution cells in the trial number M [-]: with M = the count alone,
/// 40 uniform fields of 3000 cracks gave a median false-alarm probability of 0.19 (0.5 if
/// calibrated), the oversampled grid and the scatter of the median noise level making the
/// maximum's tail heavier; × 3 brings the median to ≈ 0.5 (checked in `tests/measure.rs`).
pub const TRIALS_CALIBRATION: f64 = 3.0;
/// Harmonics summed to refine ω [-].
pub const REFINE_HARMONICS: usize = 4;
/// Half-span of the ω refinement around the grid's peak [deg].
pub const REFINE_SPAN_DEG: f64 = 6.0;
/// Step of the ω refinement [deg].
pub const REFINE_STEP_DEG: f64 = 0.1;
/// Most bins per axis of one angle's histogram [-] (caps memory when S_min is tiny).
const MAX_BINS: usize = 1 << 16;
/// Most spacings scanned [-].
const MAX_SPACINGS: usize = 1000;

/// The periodogram's peak: the spectral ω and S, their power and significance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpectralPeak {
    /// Strike of the fractures at the peak, refined [deg].
    pub omega_deg: f64,
    /// Spacing along y at the peak, refined [m] (the fundamental, see `harmonic`).
    pub spacing_m: f64,
    /// Period across strike λ = S·|sin ω| [m].
    pub wavelength_m: f64,
    /// Raw power |Z|²/N at the refined fundamental (ω, S) [-].
    pub power: f64,
    /// Median of the raw power over the shorter half of the spacings scanned [-] (ln 2 ≈ 0.69
    /// for independent uniform cracks; more when cracks come in clumps).
    pub noise_median: f64,
    /// `power` over median/ln 2 (≈ Exp(1)-distributed under the null) [-].
    pub power_norm: f64,
    /// Independent trials M of the scan [-].
    pub n_trials: f64,
    /// False-alarm probability 1 − (1 − exp(−power_norm_grid_max))^M of the grid's maximum, the
    /// statistic searched [-].
    pub false_alarm: f64,
    /// false_alarm ≤ `max_false_alarm`.
    pub significant: bool,
    /// The grid's maximum lies on the boundary of the scan (first or last spacing, |ω| = 5° or
    /// 85°): not a resolved peak. Fractures are extracted only when `significant` and not
    /// `on_edge`.
    pub on_edge: bool,
    /// The global maximum of the grid was at spacing S/harmonic [-]: 1 when it was the
    /// fundamental, k when S = k × the maximum's spacing was kept by the harmonic rule (ω and
    /// S are then refined at the maximum, S = k × its spacing).
    pub harmonic: u32,
    /// Normalised power at the global maximum of the grid (before the harmonic rule) [-].
    pub power_norm_grid_max: f64,
    /// Smallest spacing scanned [m].
    pub s_min_m: f64,
    /// Largest spacing scanned [m].
    pub s_max_m: f64,
    /// Angles scanned [-].
    pub n_omega: usize,
    /// Spacings scanned per angle [-].
    pub n_spacing: usize,
    /// u-bin used for the fractures' positions [m].
    pub bin_m: f64,
}

/// What the spectral method hands back to [`super::measure`].
pub(super) struct SpectralResult {
    pub peak: Option<SpectralPeak>,
    pub fractures: Vec<Fracture>,
    pub n_candidates: usize,
    pub n_in_fractures: usize,
    /// The kept fractures on the finest comb (the grid's maximum before the harmonic rule),
    /// with their cracks (indices into `used`).
    pub all: Vec<(Fracture, Vec<usize>)>,
}

/// Complex number as (re, im).
#[derive(Clone, Copy, Debug, Default)]
struct C(f64, f64);

impl C {
    fn cis(a: f64) -> C {
        let (s, c) = a.sin_cos();
        C(c, s)
    }
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn norm2(self) -> f64 {
        self.0 * self.0 + self.1 * self.1
    }
    fn conj(self) -> C {
        C(self.0, -self.1)
    }
}

/// A 1-D histogram with bin centres lo + (b + ½)·h.
struct Hist {
    lo: f64,
    h: f64,
    counts: Vec<f64>,
}

impl Hist {
    fn new(values: impl Iterator<Item = f64> + Clone, h_wanted: f64) -> Hist {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values.clone() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        let range = (hi - lo).max(0.0);
        let mut n = ((range / h_wanted).floor() as usize + 1).max(1);
        let mut h = h_wanted;
        if n > MAX_BINS {
            n = MAX_BINS;
            h = range / (n as f64 - 1.0);
        }
        let mut counts = vec![0.0; n];
        for v in values {
            let b = (((v - lo) / h) as usize).min(n - 1);
            counts[b] += 1.0;
        }
        Hist { lo, h, counts }
    }

    /// Σ_b counts_b·exp(2πi·f·centre_b).
    fn sum(&self, f: f64) -> C {
        let mut z = C::cis(TAU * f * (self.lo + 0.5 * self.h));
        let r = C::cis(TAU * f * self.h);
        let mut acc = C(0.0, 0.0);
        for &c in &self.counts {
            if c != 0.0 {
                acc.0 += c * z.0;
                acc.1 += c * z.1;
            }
            z = z.mul(r);
        }
        acc
    }
}

/// Exact Σ_k exp(2πi·(kx·x_k + ky·y_k)) (the check of the histogram sums).
#[cfg(test)]
fn exact_sum(pts: &[[f64; 2]], kx: f64, ky: f64) -> C {
    let mut acc = C(0.0, 0.0);
    for p in pts {
        let z = C::cis(TAU * (kx * p[0] + ky * p[1]));
        acc.0 += z.0;
        acc.1 += z.1;
    }
    acc
}

/// The scan's grid and its power.
struct Grid {
    ky: Vec<f64>,    // 1/S [1/m]
    power: Vec<f64>, // raw |Z|²/N, omegas.len() × ky.len(), row-major
}

impl Grid {
    fn p(&self, i: usize, j: usize) -> f64 {
        self.power[i * self.ky.len() + j]
    }
}

/// Power |Z|²/N at wave vector (kx, ky) from exact sums, and the phase of Z.
fn exact_power(pts: &[[f64; 2]], kx: f64, ky: f64) -> (f64, f64) {
    let n = pts.len() as f64;
    let (mut f, mut x, mut y) = (C(0.0, 0.0), C(0.0, 0.0), C(0.0, 0.0));
    for p in pts {
        let a = C::cis(TAU * kx * p[0]);
        let b = C::cis(TAU * ky * p[1]);
        let ab = a.mul(b);
        f = C(f.0 + ab.0, f.1 + ab.1);
        x = C(x.0 + a.0, x.1 + a.1);
        y = C(y.0 + b.0, y.1 + b.1);
    }
    let xy = x.mul(y);
    let z = C(f.0 - xy.0 / n, f.1 - xy.1 / n);
    (z.norm2() / n, z.1.atan2(z.0))
}

/// Wave vector of (ω [rad], ky = 1/S [1/m]).
fn wave_vector(omega: f64, ky: f64) -> (f64, f64) {
    let a = omega.sin().abs();
    let f = ky / a;
    (f * omega.cos(), -f * omega.sin())
}

/// Raw powers |Z|²/N at strike `w` [rad] for each 1/S in `ks` [1/m], with `ysum` = Y(k) for
/// each k (exact sums over y); the histograms' bins follow the smallest spacing `s_min` [m].
fn powers_at(pts: &[[f64; 2]], w: f64, ks: &[f64], ysum: &[C], s_min: f64) -> Vec<f64> {
    let n = pts.len() as f64;
    let (s, c) = w.sin_cos();
    let a = s.abs();
    let lambda_min = s_min * a;
    let hu = Hist::new(pts.iter().map(|p| p[0] * c - p[1] * s), lambda_min / 12.0);
    // kx = |cot ω|·k: shortest x period s_min·|tan ω|
    let hx = Hist::new(pts.iter().map(|p| p[0]), s_min * a / c / 12.0);
    ks.iter()
        .zip(ysum)
        .map(|(&k, &yk)| {
            let f = k / a;
            let fu = hu.sum(f);
            let xk = hx.sum(f * c);
            // ky' = −f·sin ω = −sign(ω)·k
            let y = if s > 0.0 { yk.conj() } else { yk };
            let xy = xk.mul(y);
            let z = C(fu.0 - xy.0 / n, fu.1 - xy.1 / n);
            z.norm2() / n
        })
        .collect()
}

/// Exact Y(k) = Σ exp(2πi·k·y) for each k.
fn y_sums(pts: &[[f64; 2]], ks: &[f64]) -> Vec<C> {
    ks.iter()
        .map(|&k| {
            pts.iter().fold(C(0.0, 0.0), |acc, p| {
                let z = C::cis(TAU * k * p[1]);
                C(acc.0 + z.0, acc.1 + z.1)
            })
        })
        .collect()
}

fn scan(pts: &[[f64; 2]], omegas: &[f64], ky: &[f64], s_min: f64) -> Grid {
    let ysum = y_sums(pts, ky);
    let rows: Vec<Vec<f64>> = omegas
        .par_iter()
        .map(|&w| powers_at(pts, w, ky, &ysum, s_min))
        .collect();
    Grid {
        ky: ky.to_vec(),
        power: rows.concat(),
    }
}

/// Parabolic offset of the maximum of (a, b, c) at (−1, 0, 1), in [−½, ½].
fn parabolic(a: f64, b: f64, c: f64) -> f64 {
    let d = a - 2.0 * b + c;
    if d < 0.0 {
        (0.5 * (a - c) / d).clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

/// Run the spectral method on the selected cracks.
pub(super) fn run(used: &[&CrackEvent], layer: &Layer, opts: &MeasureOptions) -> SpectralResult {
    let empty = SpectralResult {
        peak: None,
        fractures: Vec::new(),
        n_candidates: 0,
        n_in_fractures: 0,
        all: Vec::new(),
    };
    let pts: Vec<[f64; 2]> = used.iter().map(|c| [c.x_m, c.y_m]).collect();
    if pts.len() < opts.min_cracks.max(2) {
        return empty;
    }
    let t = layer.thickness_m;
    let (lo, hi) = bounding_box(&pts);
    let (wx, ly) = (hi[0] - lo[0], hi[1] - lo[1]);
    let size = median(
        used.iter()
            .map(|c| c.size_m)
            .filter(|s| s.is_finite() && *s > 0.0),
    );
    let s_min = opts.s_min_m.unwrap_or(DEFAULT_S_MIN_FRACTION * t);
    let s_max = opts.s_max_m.unwrap_or(f64::INFINITY).min(0.5 * ly);
    if s_max.is_nan() || s_max <= s_min || wx <= 0.0 {
        return empty;
    }
    let bin = opts.bin_m.or(size).unwrap_or(0.05 * t);
    let (k_lo, k_hi) = (1.0 / s_max, 1.0 / s_min);
    let ky = spacing_axis(k_lo, k_hi, ly);
    let n_s = ky.len();
    let step = opts.omega_step_deg;
    let omegas = omega_axis(step);
    let grid = scan(&pts, &omegas, &ky, s_min);

    let med = noise_median(&grid, omegas.len());
    let noise = if med > 0.0 { med / LN_2 } else { 1.0 };
    let (bi, bj) = grid_max(&grid, omegas.len());
    let p_grid_max = grid.p(bi, bj);
    let harmonic = harmonic(&grid, &omegas, (bi, bj), k_lo, opts.harmonic_ratio);
    let (omega, k_ref) = refine_at_max(&pts, &grid, &omegas, (bi, bj), step);
    let k_ref = k_ref / harmonic as f64;
    let omega = refine_omega(&pts, omega, k_ref, bin);
    // Power and phase of the fundamental (the phase places the fractures).
    let (kx, kyv) = wave_vector(omega, k_ref);
    let (power, phase) = exact_power(&pts, kx, kyv);
    let spacing = 1.0 / k_ref;
    let lambda = spacing * omega.sin().abs();
    let power_norm = power / noise;
    let cot = |d: f64| 1.0 / d.to_radians().tan();
    let n_trials = (TRIALS_CALIBRATION
        * wx
        * ly
        * (cot(MIN_CROSSING_DEG) - cot(MAX_OMEGA_DEG))
        * (k_hi * k_hi - k_lo * k_lo))
        .max(1.0);
    // The statistic searched is the grid's maximum: its false-alarm probability.
    let false_alarm = -(n_trials * (-(-(p_grid_max / noise)).exp()).ln_1p()).exp_m1();
    let on_edge = on_edge(&omegas, n_s, (bi, bj));
    let significant = false_alarm <= opts.max_false_alarm;
    let peak = SpectralPeak {
        omega_deg: omega.to_degrees(),
        spacing_m: spacing,
        wavelength_m: lambda,
        power,
        noise_median: med,
        power_norm,
        n_trials,
        false_alarm,
        significant,
        on_edge,
        harmonic,
        power_norm_grid_max: p_grid_max / noise,
        s_min_m: s_min,
        s_max_m: s_max,
        n_omega: omegas.len(),
        n_spacing: n_s,
        bin_m: bin,
    };
    if !significant || on_edge {
        return SpectralResult {
            peak: Some(peak),
            ..empty
        };
    }
    let field = Field {
        pts: &pts,
        used,
        bin_m: bin,
        layer,
        opts,
    };
    let comb = Comb {
        omega_rad: omega,
        lambda_m: lambda,
        phase_rad: phase,
    };
    let (fractures, members, n_in) = extract(&field, comb);
    // The finest comb: the grid's maximum, k·(1/S) when the harmonic rule chose k. A comb
    // position without a fracture has no excess over its neighbours and is not kept, so this
    // finds the short fractures between the longer ones too.
    let all_of = |fr: Vec<Fracture>, mem: Vec<Vec<usize>>| -> Vec<(Fracture, Vec<usize>)> {
        fr.into_iter().zip(mem).filter(|(f, _)| f.kept).collect()
    };
    let all = if harmonic == 1 {
        all_of(fractures.clone(), members)
    } else {
        let k_fine = k_ref * harmonic as f64;
        let (kx, kyv) = wave_vector(omega, k_fine);
        let (_, phase_fine) = exact_power(&pts, kx, kyv);
        let fine = Comb {
            omega_rad: omega,
            lambda_m: lambda / harmonic as f64,
            phase_rad: phase_fine,
        };
        let (fr, mem, _) = extract(&field, fine);
        all_of(fr, mem)
    };
    SpectralResult {
        peak: Some(peak),
        n_candidates: fractures.len(),
        fractures,
        n_in_fractures: n_in,
        all,
    }
}

/// The scan's 1/S from `k_lo` to `k_hi` [1/m], 1/(4·`ly`) apart (`ly` the field's extent along
/// y [m]), at least 3 and at most [`MAX_SPACINGS`].
fn spacing_axis(k_lo: f64, k_hi: f64, ly: f64) -> Vec<f64> {
    let dk = 1.0 / (4.0 * ly);
    let n_s = (((k_hi - k_lo) / dk).ceil() as usize + 1).clamp(3, MAX_SPACINGS);
    (0..n_s)
        .map(|j| k_lo + (k_hi - k_lo) * j as f64 / (n_s - 1) as f64)
        .collect()
}

/// The scan's strikes [rad], increasing: ±[`MIN_CROSSING_DEG`] to ±[`MAX_OMEGA_DEG`] every
/// `step` [deg], the negative ones first.
fn omega_axis(step: f64) -> Vec<f64> {
    let n_half = ((MAX_OMEGA_DEG - MIN_CROSSING_DEG) / step).floor() as usize + 1;
    let mut omegas: Vec<f64> = (0..n_half)
        .rev()
        .map(|i| -(MIN_CROSSING_DEG + i as f64 * step).to_radians())
        .collect();
    omegas.extend((0..n_half).map(|i| (MIN_CROSSING_DEG + i as f64 * step).to_radians()));
    omegas
}

/// Noise level: the median raw power over the shorter half of the spacings (larger 1/S), where
/// the marginals' prediction is ≈ 0 and removes no variance (at long spacings it does, which
/// would pull the median down and inflate every normalised power).
fn noise_median(grid: &Grid, n_omega: usize) -> f64 {
    let n_s = grid.ky.len();
    let mut sorted: Vec<f64> = (0..n_omega)
        .flat_map(|i| (n_s / 2..n_s).map(move |j| (i, j)))
        .map(|(i, j)| grid.p(i, j))
        .collect();
    sorted.sort_by(f64::total_cmp);
    sorted[sorted.len() / 2]
}

/// The grid's global maximum (ω index, 1/S index): the first of equal ones.
fn grid_max(grid: &Grid, n_omega: usize) -> (usize, usize) {
    let (mut bi, mut bj) = (0, 0);
    for i in 0..n_omega {
        for j in 0..grid.ky.len() {
            if grid.p(i, j) > grid.p(bi, bj) {
                (bi, bj) = (i, j);
            }
        }
    }
    (bi, bj)
}

/// Harmonic rule: the largest k whose spacing k·S (same ω ± 3°, 1/S within ± 5 %) of the
/// maximum at (bi, bj) still holds ≥ `ratio` of the maximum's power is the fundamental; 1 when
/// none does. `k_lo` is the smallest 1/S scanned [1/m].
#[allow(clippy::needless_range_loop)]
fn harmonic(grid: &Grid, omegas: &[f64], (bi, bj): (usize, usize), k_lo: f64, ratio: f64) -> u32 {
    let ky = &grid.ky;
    let n_s = ky.len();
    let p_grid_max = grid.p(bi, bj);
    let mut harmonic = 1u32;
    for k in 2..=8u32 {
        let target = ky[bj] / k as f64;
        if target < k_lo * 0.95 {
            break;
        }
        let mut best: Option<(usize, usize)> = None;
        for i in 0..omegas.len() {
            if (omegas[i] - omegas[bi]).abs() > 3f64.to_radians() || omegas[i] * omegas[bi] < 0.0 {
                continue;
            }
            for j in 0..n_s {
                if (ky[j] - target).abs() <= 0.05 * target
                    && best.is_none_or(|(a, b)| grid.p(i, j) > grid.p(a, b))
                {
                    best = Some((i, j));
                }
            }
        }
        if let Some((i, j)) = best
            && grid.p(i, j) >= ratio * p_grid_max
        {
            harmonic = k;
        }
    }
    harmonic
}

/// Refine at the global maximum (fi, fj): parabola through the neighbours in ω (same sign) and
/// in 1/S, the grid point kept where the parabola overshot. A harmonic shares the
/// fundamental's ω and has k times its 1/S, with the same absolute resolution in each: the
/// maximum fixes ω and S best, and S = k × its spacing. (ω [rad], 1/S [1/m]); `step` is the
/// grid's step in ω [deg].
fn refine_at_max(
    pts: &[[f64; 2]],
    grid: &Grid,
    omegas: &[f64],
    (fi, fj): (usize, usize),
    step: f64,
) -> (f64, f64) {
    let ky = &grid.ky;
    let n_s = ky.len();
    let di = if fi > 0
        && fi + 1 < omegas.len()
        && omegas[fi - 1] * omegas[fi] > 0.0
        && omegas[fi + 1] * omegas[fi] > 0.0
    {
        parabolic(grid.p(fi - 1, fj), grid.p(fi, fj), grid.p(fi + 1, fj))
    } else {
        0.0
    };
    let dj = if fj > 0 && fj + 1 < n_s {
        parabolic(grid.p(fi, fj - 1), grid.p(fi, fj), grid.p(fi, fj + 1))
    } else {
        0.0
    };
    let omega = omegas[fi] + di * step.to_radians();
    let k_ref = ky[fj] + dj * (ky[1] - ky[0]);
    let (kx, kyv) = wave_vector(omega, k_ref);
    let (power_max, _) = exact_power(pts, kx, kyv);
    let (gkx, gky) = wave_vector(omegas[fi], ky[fj]);
    let (gp, _) = exact_power(pts, gkx, gky);
    if gp > power_max {
        // the parabola overshot: keep the grid point
        (omegas[fi], ky[fj])
    } else {
        (omega, k_ref)
    }
}

/// ω [rad] refined about `omega` at the fundamental's 1/S `k_ref` [1/m]. ω of the fundamental's
/// peak is only as sharp as λ/length (tens of degrees for short fractures); its harmonics share
/// it and are h times sharper. Refine ω on the summed power of the first [`REFINE_HARMONICS`]
/// harmonics (those with λ/h ≥ 2 bins of `bin` [m]), ± [`REFINE_SPAN_DEG`] in steps of
/// 5·[`REFINE_STEP_DEG`], then ± 5 steps of [`REFINE_STEP_DEG`] around the best.
fn refine_omega(pts: &[[f64; 2]], omega: f64, k_ref: f64, bin: f64) -> f64 {
    let lam = |w: f64| (1.0 / k_ref) * w.sin().abs();
    let n_h = (1..=REFINE_HARMONICS)
        .take_while(|&h| lam(omega) / h as f64 >= 2.0 * bin)
        .count()
        .max(1);
    let ks: Vec<f64> = (1..=n_h).map(|h| k_ref * h as f64).collect();
    let ys = y_sums(pts, &ks);
    let summed = |w: f64| -> f64 { powers_at(pts, w, &ks, &ys, 1.0 / ks[n_h - 1]).iter().sum() };
    let ok = |w: f64| {
        w.signum() == omega.signum()
            && w.abs() >= MIN_CROSSING_DEG.to_radians()
            && w.abs() <= MAX_OMEGA_DEG.to_radians()
    };
    // coarse (5 steps) over the span, then fine around the coarse best
    let best_of = |centre: f64, half: f64, step: f64| -> f64 {
        let n = (half / step).round() as i64;
        let cands: Vec<f64> = (-n..=n)
            .map(|i| centre + (i as f64 * step).to_radians())
            .filter(|&w| ok(w))
            .collect();
        let sums: Vec<f64> = cands.par_iter().map(|&w| summed(w)).collect();
        let mut best = 0;
        for i in 0..sums.len() {
            if sums[i] > sums[best] {
                best = i;
            }
        }
        cands.get(best).copied().unwrap_or(centre)
    };
    let coarse = 5.0 * REFINE_STEP_DEG;
    let w1 = best_of(omega, REFINE_SPAN_DEG, coarse);
    best_of(w1, coarse, REFINE_STEP_DEG)
}

/// Whether the maximum at (bi, bj) lies on the boundary of the scan (first or last spacing,
/// |ω| at 5° or 85°): not a resolved peak, the true maximum may lie outside, e.g. a slow
/// modulation of the damage zone at S ≥ S_max. No fractures are extracted from it.
fn on_edge(omegas: &[f64], n_s: usize, (bi, bj): (usize, usize)) -> bool {
    bj == 0
        || bj + 1 == n_s
        || bi == 0
        || bi + 1 == omegas.len()
        || omegas[bi - 1] * omegas[bi] < 0.0
        || omegas[bi + 1] * omegas[bi] < 0.0
}

/// The selected cracks a peak's fractures are extracted from, and what they are kept by.
#[derive(Clone, Copy)]
struct Field<'a> {
    /// (x, y) of the selected cracks [m].
    pts: &'a [[f64; 2]],
    /// The selected cracks, in the order of `pts`.
    used: &'a [&'a CrackEvent],
    /// The u-bin: the histogram's bin across strike [m].
    bin_m: f64,
    /// The measured layer (T for the fault gap and the minimum length).
    layer: &'a Layer,
    /// The measurement's options.
    opts: &'a MeasureOptions,
}

/// A comb of fracture positions across strike.
#[derive(Clone, Copy)]
struct Comb {
    /// Strike ω [rad].
    omega_rad: f64,
    /// Period across strike λ [m].
    lambda_m: f64,
    /// Phase of Z at the comb's wave vector: places the positions, f·u ≡ phase/2π (mod 1)
    /// [rad].
    phase_rad: f64,
}

/// The fractures of a significant peak: one per period in u of `comb`, each the cracks of a
/// strip |u − u_m| ≤ w over the best run along strike where the strip holds more cracks than
/// the two strips half a period away. Kept: ≥ min_cracks, ≥ min_length, excess ≥
/// [`EXCESS_SIGMAS`]·√(reference + 1), and within [`MAX_FAULT_GAP_FRACTION`]·T of the fault.
/// (fractures, their cracks as indices into `field.used`, cracks in kept fractures).
fn extract(field: &Field, comb: Comb) -> (Vec<Fracture>, Vec<Vec<usize>>, usize) {
    let strips = Strips::new(*field, comb);
    let mut fractures = Vec::new();
    let mut members = Vec::new();
    let mut n_in = 0;
    for (id, uc) in strips.centres(comb.phase_rad) {
        if let Some((f, idx)) = strips.fracture_at(id, uc) {
            if f.kept {
                n_in += idx.len();
            }
            fractures.push(f);
            members.push(idx);
        }
    }
    (fractures, members, n_in)
}

/// The cracks in the comb's frame (u across strike, v along it) and the bins along strike.
struct Strips<'a> {
    /// The cracks and the rules.
    field: Field<'a>,
    /// Period across strike λ [m].
    lambda: f64,
    /// sin ω.
    sin: f64,
    /// cos ω.
    cos: f64,
    /// u of each crack [m].
    u: Vec<f64>,
    /// v of each crack [m].
    v: Vec<f64>,
    /// The cracks' histogram in u.
    hist: Hist,
    /// Half-width of a fracture's strip [m].
    w: f64,
    /// Smallest v [m].
    v_lo: f64,
    /// The bin along strike [m].
    vb: f64,
    /// Bins along strike [-].
    n_vb: usize,
    /// Smallest x and y of the cracks [m].
    lo: [f64; 2],
    /// Largest x and y of the cracks [m].
    hi: [f64; 2],
}

impl<'a> Strips<'a> {
    fn new(field: Field<'a>, comb: Comb) -> Self {
        let (pts, bin) = (field.pts, field.bin_m);
        let lambda = comb.lambda_m;
        let (s, c) = comb.omega_rad.sin_cos();
        let u: Vec<f64> = pts.iter().map(|p| p[0] * c - p[1] * s).collect();
        let v: Vec<f64> = pts.iter().map(|p| p[0] * s + p[1] * c).collect();
        let hist = Hist::new(u.iter().copied(), bin);
        let w = (STRIP_BINS * bin).min(0.25 * lambda);
        let vb = ALONG_BINS * bin;
        let (v_lo, v_hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let n_vb = (((v_hi - v_lo) / vb).floor() as usize + 1).min(MAX_BINS);
        let (lo, hi) = bounding_box(pts);
        Strips {
            field,
            lambda,
            sin: s,
            cos: c,
            u,
            v,
            hist,
            w,
            v_lo,
            vb,
            n_vb,
            lo,
            hi,
        }
    }

    /// The bin along strike of `x` = v [m].
    fn vbin(&self, x: f64) -> usize {
        (((x - self.v_lo) / self.vb) as usize).min(self.n_vb - 1)
    }

    /// Whether (u, v) lies in the cracks' bounding box: (u, v) back to (x, y),
    /// x = u·cos ω + v·sin ω, y = −u·sin ω + v·cos ω.
    fn inside(&self, uu: f64, vv: f64) -> bool {
        let (s, c) = (self.sin, self.cos);
        let x = uu * c + vv * s;
        let y = -uu * s + vv * c;
        (self.lo[0]..=self.hi[0]).contains(&x) && (self.lo[1]..=self.hi[1]).contains(&y)
    }

    /// The strips' centres: per phase-aligned position of the comb (at `phase` [rad]), the
    /// densest bin of the smoothed histogram within a quarter period, (period index, u [m]).
    fn centres(&self, phase: f64) -> Vec<(u32, f64)> {
        let (hist, lambda) = (&self.hist, self.lambda);
        let nb = hist.counts.len();
        let smooth: Vec<f64> = (0..nb)
            .map(|b| {
                let g = |k: isize| {
                    let i = b as isize + k;
                    if i < 0 || i >= nb as isize {
                        0.0
                    } else {
                        hist.counts[i as usize]
                    }
                };
                0.25 * g(-1) + 0.5 * g(0) + 0.25 * g(1)
            })
            .collect();
        let u_lo = hist.lo;
        let u_hi = hist.lo + nb as f64 * hist.h;
        // u of the first phase-aligned position: f·u ≡ phase/2π (mod 1)
        let u0 = phase / TAU * lambda;
        let m_lo = ((u_lo - u0) / lambda).floor() as i64;
        let m_hi = ((u_hi - u0) / lambda).ceil() as i64;
        let mut centres: Vec<(u32, f64)> = Vec::new();
        for m in m_lo..=m_hi {
            let um = u0 + m as f64 * lambda;
            let (a, b) = (um - 0.25 * lambda, um + 0.25 * lambda);
            if b < u_lo || a > u_hi {
                continue;
            }
            let ba = (((a - u_lo) / hist.h).floor().max(0.0)) as usize;
            let bb = ((((b - u_lo) / hist.h).ceil()) as usize).min(nb - 1);
            let mut best = ba;
            for k in ba..=bb {
                if smooth[k] > smooth[best] {
                    best = k;
                }
            }
            if smooth[best] > 0.0 {
                let uc = u_lo + (best as f64 + 0.5) * hist.h;
                if centres.last().is_none_or(|&(_, l)| uc - l > 0.5 * lambda) {
                    centres.push(((m - m_lo) as u32, uc));
                }
            }
        }
        centres
    }

    /// The fracture of the strip about `uc` [m] (period `id`), kept or not, with its cracks;
    /// `None` without a well-populated run along strike or a line to fit.
    fn fracture_at(&self, id: u32, uc: f64) -> Option<(Fracture, Vec<usize>)> {
        let Field {
            pts,
            used,
            layer,
            opts,
            ..
        } = self.field;
        let (u, v, w, lambda, n_vb) = (&self.u, &self.v, self.w, self.lambda, self.n_vb);
        let mut ns = vec![0.0f64; n_vb];
        let mut nl = vec![0.0f64; n_vb];
        let mut nh = vec![0.0f64; n_vb];
        for k in 0..pts.len() {
            let d = u[k] - uc;
            if d.abs() <= w {
                ns[self.vbin(v[k])] += 1.0;
            } else if (d + 0.5 * lambda).abs() <= w {
                nl[self.vbin(v[k])] += 1.0;
            } else if (d - 0.5 * lambda).abs() <= w {
                nh[self.vbin(v[k])] += 1.0;
            }
        }
        // The reference of a bin along strike: the mean of the strips half a period away whose
        // centre lies in the selected cracks' bounding box (at a corner one of them is outside
        // the field and would count as empty); none inside → no excess.
        let nr: Vec<f64> = (0..n_vb)
            .map(|b| {
                let vc = self.v_lo + (b as f64 + 0.5) * self.vb;
                let mut sum = 0.0;
                let mut n = 0.0;
                for (cnt, ur) in [(nl[b], uc - 0.5 * lambda), (nh[b], uc + 0.5 * lambda)] {
                    if self.inside(ur, vc) {
                        sum += cnt;
                        n += 1.0;
                    }
                }
                if n > 0.0 { sum / n } else { ns[b] }
            })
            .collect();
        // Kadane on excess − √(ref + 1): the longest well-populated run along strike.
        let (mut best, mut best_a, mut best_b) = (0.0, 0, 0);
        let (mut cur, mut start) = (0.0, 0);
        for b in 0..n_vb {
            let score = ns[b] - nr[b] - (nr[b] + 1.0).sqrt();
            if cur <= 0.0 {
                cur = 0.0;
                start = b;
            }
            cur += score;
            if cur > best {
                (best, best_a, best_b) = (cur, start, b);
            }
        }
        if best <= 0.0 {
            return None;
        }
        let excess: f64 = (best_a..=best_b).map(|b| ns[b] - nr[b]).sum();
        let refsum: f64 = (best_a..=best_b).map(|b| nr[b]).sum();
        let idx: Vec<usize> = (0..pts.len())
            .filter(|&k| (u[k] - uc).abs() <= w && (best_a..=best_b).contains(&self.vbin(v[k])))
            .collect();
        let mut f = fit_line(id, &idx, pts, used)?;
        // closest approach of the segment to the fault trace x = 0
        let gap = if f.x0_m * f.x1_m <= 0.0 {
            0.0
        } else {
            f.x0_m.abs().min(f.x1_m.abs())
        };
        f.kept = idx.len() >= opts.min_cracks
            && gap <= MAX_FAULT_GAP_FRACTION * layer.thickness_m
            && excess >= EXCESS_SIGMAS * (refsum + 1.0).sqrt()
            && f.length_m >= opts.min_length_for(layer);
        Some((f, idx))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_sum_matches_exact() {
        let pts: Vec<[f64; 2]> = (0..200)
            .map(|k| [((k * 37) % 101) as f64 * 0.7, 0.0])
            .collect();
        let h = Hist::new(pts.iter().map(|p| p[0]), 0.01);
        for f in [0.01, 0.1, 0.37] {
            let a = h.sum(f);
            let b = exact_sum(&pts, f, 0.0);
            assert!(
                (a.0 - b.0).abs() < 2.0 && (a.1 - b.1).abs() < 2.0,
                "{a:?} {b:?}"
            );
        }
    }

    #[test]
    fn parabola_vertex() {
        assert!((parabolic(1.0, 2.0, 1.0)).abs() < 1e-12);
        assert!((parabolic(0.0, 3.0, 4.0) - 0.5).abs() < 1e-12 || parabolic(0.0, 3.0, 4.0) > 0.0);
        assert_eq!(parabolic(1.0, 0.0, 1.0), 0.0);
    }
}
