//! Cell list: counting sort of particles into cubic cells (deterministic order), pair search
//! over the 27 neighbouring cells.

use rayon::prelude::*;

use super::math::{V3, norm2, sub};

/// A uniform cell list over the particles' bounding box.
///
/// `cell_start[c]..cell_start[c + 1]` indexes `items`, the particles of cell `c` in increasing
/// index order (counting sort), so that every search visits pairs in the same order.
#[derive(Debug, Clone)]
pub struct CellGrid {
    origin: V3,
    inv_cell: f64,
    dims: [usize; 3],
    cell_start: Vec<u32>,
    items: Vec<u32>,
}

/// Bounding box of the points `pos` [m]: (min corner, max corner); (+∞, −∞) when empty.
pub fn bounds(pos: &[V3]) -> (V3, V3) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in pos {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    (lo, hi)
}

/// When the bounding box needs cells wider than asked for, the grid spans the box of the
/// spheres without the 1/`TRIM_DIVISOR` lowest and highest along each axis [-].
pub const TRIM_DIVISOR: usize = 1000;

/// Bounding box of `pos` without its `k` lowest and `k` highest coordinates along each axis
/// [m] (the plain bounding box for k = 0). `pos` is not empty.
pub fn trimmed_bounds(pos: &[V3], k: usize) -> (V3, V3) {
    if k == 0 {
        return bounds(pos);
    }
    let (mut lo, mut hi) = ([0.0; 3], [0.0; 3]);
    let mut c = Vec::with_capacity(pos.len());
    for a in 0..3 {
        c.clear();
        c.extend(pos.iter().map(|p| p[a]));
        let n = c.len();
        lo[a] = *c.select_nth_unstable_by(k, f64::total_cmp).1;
        hi[a] = *c.select_nth_unstable_by(n - 1 - k, f64::total_cmp).1;
    }
    (lo, hi)
}

/// The spheres (indices, increasing) whose centre lies farther outside the box of the others
/// (the bounding box without the 1/[`TRIM_DIVISOR`] outermost along each axis) than half that
/// box's smallest extent: fallen out through a base, or flung off. None for fewer than
/// [`TRIM_DIVISOR`] spheres (nothing is trimmed).
pub fn far_out(pos: &[V3]) -> Vec<usize> {
    let k = pos.len() / TRIM_DIVISOR;
    if k == 0 {
        return Vec::new();
    }
    let (lo, hi) = trimmed_bounds(pos, k);
    let margin = 0.5 * (0..3).map(|a| hi[a] - lo[a]).fold(f64::INFINITY, f64::min);
    (0..pos.len())
        .filter(|&i| (0..3).any(|a| !(pos[i][a] >= lo[a] - margin && pos[i][a] <= hi[a] + margin)))
        .collect()
}

impl CellGrid {
    /// Sort `pos` into cells of width ≥ `cell_m` [m]. When the bounding box would need more than
    /// ~2 cells per particle, the grid spans the box trimmed of the 0.1 % outermost spheres along
    /// each axis (the others clamped into its edge cells), and the width is enlarged only if
    /// that still does not fit (sparse clouds stay cheap).
    ///
    /// Never panics: a cell width that is not finite and > 0, or a bounding box that is not
    /// finite (a NaN or infinite coordinate, or an extent past f64's range), gives a single cell
    /// (every pair is then visited: correct, O(N²)). Callers that must stay fast refuse such
    /// inputs first with a clear error (see [`check_extent`]).
    pub fn build(pos: &[V3], cell_m: f64) -> Self {
        let (mut lo, mut hi) = bounds(pos);
        if pos.is_empty() {
            lo = [0.0; 3];
            hi = [0.0; 3];
        }
        let mut ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let degenerate =
            !(cell_m > 0.0 && cell_m.is_finite()) || ext.iter().any(|e| !e.is_finite());
        let max_cells = (2 * pos.len()).max(27) as f64;
        let (dims, cell) = if degenerate {
            for a in 0..3 {
                if !lo[a].is_finite() {
                    lo[a] = 0.0;
                }
            }
            ([1usize, 1, 1], f64::INFINITY)
        } else {
            // the grid's dims at width `cell`, when they are finite and within the budget
            let dims_at = |ext: [f64; 3], cell: f64| {
                let d = ext.map(|e| (e / cell).floor() + 1.0);
                (d.iter().all(|x| x.is_finite()) && d[0] * d[1] * d[2] <= max_cells)
                    .then(|| d.map(|x| x as usize))
            };
            if dims_at(ext, cell_m).is_none() {
                // A few spheres far from the others (one fallen out through the base, or
                // flung off) would stretch the box and force wide cells: O(N²) stepping. The
                // grid then spans the trimmed box instead; the spheres outside it are clamped
                // into its edge cells, which keeps every pair within one cell width in
                // neighbouring cells (clamping never separates two cells' indices more).
                (lo, hi) = trimmed_bounds(pos, pos.len() / TRIM_DIVISOR);
                ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
            }
            let mut cell = cell_m;
            // enlarge by steps of 1.25 until the grid fits its budget (at most ~200 steps from
            // any finite width to any finite extent)
            loop {
                if let Some(d) = dims_at(ext, cell) {
                    break (d, cell);
                }
                cell *= 1.25;
                if !cell.is_finite() {
                    break ([1, 1, 1], f64::INFINITY);
                }
            }
        };
        let n_cells = dims[0] * dims[1] * dims[2];
        let inv_cell = 1.0 / cell; // 0 for the single-cell grid
        let key = |p: &V3| -> usize {
            let c: Vec<usize> = (0..3)
                .map(|a| (((p[a] - lo[a]) * inv_cell).max(0.0) as usize).min(dims[a] - 1))
                .collect();
            (c[2] * dims[1] + c[1]) * dims[0] + c[0]
        };
        let keys: Vec<u32> = pos.iter().map(|p| key(p) as u32).collect();
        let mut cell_start = vec![0u32; n_cells + 1];
        for &k in &keys {
            cell_start[k as usize + 1] += 1;
        }
        for c in 0..n_cells {
            cell_start[c + 1] += cell_start[c];
        }
        let mut fill = cell_start.clone();
        let mut items = vec![0u32; pos.len()];
        for (i, &k) in keys.iter().enumerate() {
            items[fill[k as usize] as usize] = i as u32;
            fill[k as usize] += 1;
        }
        CellGrid {
            origin: lo,
            inv_cell,
            dims,
            cell_start,
            items,
        }
    }

    /// Cell coordinates of a point (clamped into the grid).
    fn coords(&self, p: &V3) -> [usize; 3] {
        let mut c = [0usize; 3];
        for a in 0..3 {
            let x = ((p[a] - self.origin[a]) * self.inv_cell).max(0.0) as usize;
            c[a] = x.min(self.dims[a] - 1);
        }
        c
    }

    /// Call `f(j)` for every particle `j` in the 27 cells around `p`.
    pub fn for_each_near(&self, p: &V3, mut f: impl FnMut(u32)) {
        let c = self.coords(p);
        let lo = |a: usize| c[a].saturating_sub(1);
        let hi = |a: usize| (c[a] + 1).min(self.dims[a] - 1);
        for z in lo(2)..=hi(2) {
            for y in lo(1)..=hi(1) {
                let row = (z * self.dims[1] + y) * self.dims[0];
                let (s, e) = (
                    self.cell_start[row + lo(0)],
                    self.cell_start[row + hi(0) + 1],
                );
                for &j in &self.items[s as usize..e as usize] {
                    f(j);
                }
            }
        }
    }
}

/// Largest bounding-box extent [m] a DEM packing may have, in units of its largest radius:
/// past it the cell grid would hold almost every sphere in a few cells (a sphere far outside its
/// box, or a unit error), and stepping would crawl.
pub const MAX_EXTENT_RADII: f64 = 1e6;

/// Check that positions and radii are finite and that the bounding box of `pos` spans at most
/// [`MAX_EXTENT_RADII`] largest radii; `Err` says which sphere lies farthest out.
pub fn check_extent(pos: &[V3], radius: &[f64]) -> Result<(), String> {
    for (i, (p, r)) in pos.iter().zip(radius).enumerate() {
        if !(p.iter().all(|x| x.is_finite()) && r.is_finite() && *r > 0.0) {
            return Err(format!(
                "sphere {i} at ({}, {}, {}) m, radius {r} m: coordinates must be finite, the radius finite and > 0",
                p[0], p[1], p[2]
            ));
        }
    }
    let r_max = radius.iter().copied().fold(0.0, f64::max);
    let (lo, hi) = bounds(pos);
    let limit = MAX_EXTENT_RADII * r_max;
    for a in 0..3 {
        let e = hi[a] - lo[a];
        if !(e <= limit) {
            let mut c: Vec<f64> = pos.iter().map(|p| p[a]).collect();
            c.sort_by(f64::total_cmp);
            let mid = c[c.len() / 2];
            let (far, _) = pos
                .iter()
                .enumerate()
                .map(|(i, p)| (i, (p[a] - mid).abs()))
                .fold((0, -1.0), |b, x| if x.1 > b.1 { x } else { b });
            let p = pos[far];
            return Err(format!(
                "the spheres span {e:.3e} m along {}, more than {MAX_EXTENT_RADII:.0e} × the largest radius {r_max:.3e} m (sphere {far} at ({}, {}, {}) m lies far outside the others)",
                ["x", "y", "z"][a],
                p[0],
                p[1],
                p[2]
            ));
        }
    }
    Ok(())
}

/// Every pair `(i, j)`, `i < j`, with centre distance D ≤ `factor`·(Ri + Rj) + `skin` [m],
/// sorted by (i, j). Parallel over i, deterministic.
pub fn pairs_within(pos: &[V3], radius: &[f64], factor: f64, skin: f64) -> Vec<(u32, u32)> {
    let r_max = radius.iter().copied().fold(0.0, f64::max);
    let cell = (factor * 2.0 * r_max + skin).max(f64::MIN_POSITIVE);
    let grid = CellGrid::build(pos, cell);
    let lists: Vec<Vec<(u32, u32)>> = (0..pos.len())
        .into_par_iter()
        .with_min_len(256)
        .map(|i| {
            let mut v = Vec::new();
            let pi = pos[i];
            grid.for_each_near(&pi, |j| {
                let j = j as usize;
                if j > i {
                    let reach = factor * (radius[i] + radius[j]) + skin;
                    if norm2(sub(pos[j], pi)) <= reach * reach {
                        v.push((i as u32, j as u32));
                    }
                }
            });
            v.sort_unstable();
            v
        })
        .collect();
    lists.concat()
}

/// The O(N²) reference for [`pairs_within`] (tests only, and tiny sets).
pub fn pairs_brute_force(pos: &[V3], radius: &[f64], factor: f64, skin: f64) -> Vec<(u32, u32)> {
    let mut v = Vec::new();
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            let reach = factor * (radius[i] + radius[j]) + skin;
            if norm2(sub(pos[j], pos[i])) <= reach * reach {
                v.push((i as u32, j as u32));
            }
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn cell_list_equals_brute_force(
            pts in prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -0.3f64..0.3, 0.01f64..0.12), 0..300),
            factor in 1.0f64..1.5,
            skin in 0.0f64..0.05,
        ) {
            let pos: Vec<V3> = pts.iter().map(|p| [p.0, p.1, p.2]).collect();
            let radius: Vec<f64> = pts.iter().map(|p| p.3).collect();
            prop_assert_eq!(pairs_within(&pos, &radius, factor, skin), pairs_brute_force(&pos, &radius, factor, skin));
        }
    }

    /// Issue 12: a sphere at 1e20 m, radii or ranges of 1e308, NaN or infinite coordinates
    /// panicked (index out of bounds, "cell size must be > 0"); they must give the pairs.
    #[test]
    fn extreme_inputs_do_not_panic() {
        let r = vec![0.5; 3];
        let far = vec![[0.0; 3], [1e20, 0.0, 0.0], [0.9, 0.0, 0.0]];
        assert_eq!(pairs_within(&far, &r, 1.0, 0.0), vec![(0, 2)]);
        let wide = vec![[-1e308, 0.0, 0.0], [1e308, 0.0, 0.0], [0.9, 0.0, 0.0]];
        assert_eq!(pairs_within(&wide, &r, 1.0, 0.0), Vec::new());
        let huge_r = vec![1e308; 3];
        assert_eq!(
            pairs_within(&far, &huge_r, 1.0, 0.0),
            pairs_brute_force(&far, &huge_r, 1.0, 0.0)
        );
        let nan = vec![
            [f64::NAN, 0.0, 0.0],
            [f64::INFINITY, 0.0, 0.0],
            [0.9, 0.0, 0.0],
        ];
        let _ = pairs_within(&nan, &r, 1.0, 0.0);
        let _ = pairs_within(&far, &r, f64::INFINITY, f64::NAN);
        let e = check_extent(&far, &r).unwrap_err();
        assert!(
            e.contains("sphere 1 at (100000000000000000000, 0, 0) m"),
            "{e}"
        );
        assert!(check_extent(&nan, &r).unwrap_err().contains("sphere 0"));
        assert!(check_extent(&[[0.0; 3], [1.0, 0.0, 0.0]], &[0.5, 0.5]).is_ok());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(16))]
        /// The trimmed grid (a cloud of ≥ 1000 spheres and a few far from it, which trimming
        /// clamps into the edge cells) finds the pairs brute force finds, those among the far
        /// spheres included.
        #[test]
        fn trimmed_grid_equals_brute_force(
            pts in prop::collection::vec((0.0f64..12.0, 0.0f64..12.0, 0.0f64..3.0), 1000..1200),
            far in prop::collection::vec((0usize..3, -1.0f64..1.0, 0.0f64..0.9), 1..4),
        ) {
            let mut pos: Vec<V3> = pts.iter().map(|p| [p.0, p.1, p.2]).collect();
            for (k, (axis, side, dx)) in far.iter().enumerate() {
                let mut p = [6.0 + dx, 6.0, 1.5];
                p[*axis] += side.signum() * 1e4 + k as f64 * 0.3;
                pos.push(p);
            }
            let radius = vec![0.3; pos.len()];
            prop_assert_eq!(pairs_within(&pos, &radius, 1.0, 0.05), pairs_brute_force(&pos, &radius, 1.0, 0.05));
        }
    }

    /// Two spheres 20 km below a packing (as two fell through the base of an Earth 30 km run,
    /// 2026-12-23, and its steps became 30 times slower): the grid keeps its cells, so a search
    /// visits about as many candidates as without them (before the trimming: 4.0 M against 61 k).
    #[test]
    fn a_few_far_spheres_do_not_widen_the_cells() {
        let mut pos = Vec::new();
        for k in 0..5 {
            for j in 0..20 {
                for i in 0..20 {
                    pos.push([i as f64, j as f64, k as f64]);
                }
            }
        }
        let visits = |pos: &[V3]| {
            let g = CellGrid::build(pos, 1.1);
            let mut n = 0usize;
            for p in pos {
                g.for_each_near(p, |_| n += 1);
            }
            n
        };
        let alone = visits(&pos);
        pos.push([3.0, 4.0, -2.0e4]);
        pos.push([3.5, 4.0, -2.0e4]);
        let with_far = visits(&pos);
        assert!(
            with_far < 2 * alone,
            "{with_far} candidates with two far spheres, {alone} without"
        );
        let r = vec![0.55; pos.len()];
        let pairs = pairs_within(&pos, &r, 1.0, 0.0);
        assert_eq!(pairs, pairs_brute_force(&pos, &r, 1.0, 0.0));
        assert!(pairs.contains(&(2000, 2001)));
    }

    #[test]
    fn sparse_cloud_does_not_allocate_huge_grid() {
        let pos = vec![[0.0; 3], [1e6, 1e6, 1e6], [0.1, 0.0, 0.0]];
        let r = vec![0.06; 3];
        assert_eq!(pairs_within(&pos, &r, 1.0, 0.0), vec![(0, 2)]);
    }
}
