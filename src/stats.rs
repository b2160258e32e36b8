//! Order statistics shared by the fit's bootstrap and the inversion's bands: one type-7
//! quantile (Hyndman & Fan 1996, linear interpolation between order statistics; R's and numpy's
//! default), by sort or by selection.

/// Quantile `q` ∈ [0, 1] of sorted data, linear interpolation (Hyndman & Fan type 7).
pub fn quantile_sorted(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let h = (v.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = h.ceil() as usize;
    v[lo] + (h - lo as f64) * (v[hi] - v[lo])
}

/// Quantile `q` ∈ [0, 1] of unsorted data, as [`quantile_sorted`] would give on the sorted data
/// (type 7), by selection instead of a full sort (O(n)). Reorders `v`.
pub fn quantile_select(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let h = (v.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let (_, x_lo, right) = v.select_nth_unstable_by(lo, f64::total_cmp);
    let x_lo = *x_lo;
    if h == lo as f64 || right.is_empty() {
        return x_lo;
    }
    let x_hi = right.iter().copied().min_by(f64::total_cmp).unwrap_or(x_lo);
    x_lo + (h - lo as f64) * (x_hi - x_lo)
}
