//! DBSCAN (Ester et al. 1996) on points in the plane, with the crate's cell list so that a crack
//! field of 10⁵ points clusters in O(n).
//!
//! # Definition (the one both implementations follow)
//! ```text
//! N(p)      = { q : |q − p|² ≤ eps² }            (p itself included)
//! core(p)   ⇔ |N(p)| ≥ min_points
//! clusters  = connected components of the core points, two core points being linked
//!             when they are within eps of each other
//! border q  = a non-core point with a core point in N(q): it joins the cluster with the
//!             lowest id among those of its core neighbours
//! noise     = every other point
//! ids       = 0, 1, … in the order of each cluster's lowest-index core point
//! ```
//! Classic DBSCAN gives a border point to whichever cluster reaches it first; when clusters are
//! expanded in index order that is the rule above, which makes the labels independent of the
//! order in which neighbours are visited (so the cell-list and brute-force versions agree).

use crate::dem::grid::CellGrid;

/// Cluster labels of a point set.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Clusters {
    /// Per point: its cluster id, or `None` for noise.
    pub labels: Vec<Option<u32>>,
    /// Number of clusters (ids are `0..n_clusters`).
    pub n_clusters: usize,
}

/// DBSCAN of `points` ((x, y) [m]) with link distance `eps` [m] (> 0) and `min_points` (≥ 1,
/// the point itself counted), using a uniform grid of cell width ≥ `eps`: O(n) for a field of
/// bounded density.
pub fn dbscan(points: &[[f64; 2]], eps: f64, min_points: usize) -> Clusters {
    assert!(eps > 0.0 && eps.is_finite(), "eps must be finite and > 0");
    let pos: Vec<[f64; 3]> = points.iter().map(|p| [p[0], p[1], 0.0]).collect();
    let grid = CellGrid::build(&pos, eps);
    let eps2 = eps * eps;
    let neighbours = |i: usize, out: &mut Vec<u32>| {
        out.clear();
        let p = points[i];
        grid.for_each_near(&pos[i], |j| {
            if within(p, points[j as usize], eps2) {
                out.push(j);
            }
        });
    };
    run(points.len(), min_points, neighbours)
}

/// The O(n²) reference for [`dbscan`] (tests, and tiny sets).
pub fn dbscan_brute_force(points: &[[f64; 2]], eps: f64, min_points: usize) -> Clusters {
    let eps2 = eps * eps;
    let neighbours = |i: usize, out: &mut Vec<u32>| {
        out.clear();
        for (j, q) in points.iter().enumerate() {
            if within(points[i], *q, eps2) {
                out.push(j as u32);
            }
        }
    };
    run(points.len(), min_points, neighbours)
}

#[inline]
fn within(p: [f64; 2], q: [f64; 2], eps2: f64) -> bool {
    let dx = q[0] - p[0];
    let dy = q[1] - p[1];
    dx * dx + dy * dy <= eps2
}

/// The algorithm, given a neighbour query (the order of the neighbours does not matter).
fn run(n: usize, min_points: usize, mut neighbours: impl FnMut(usize, &mut Vec<u32>)) -> Clusters {
    let mut buf = Vec::new();
    let core: Vec<bool> = (0..n)
        .map(|i| {
            neighbours(i, &mut buf);
            buf.len() >= min_points
        })
        .collect();
    let mut labels: Vec<Option<u32>> = vec![None; n];
    let mut n_clusters = 0u32;
    let mut stack = Vec::new();
    // Core components, seeded in index order.
    for seed in 0..n {
        if !core[seed] || labels[seed].is_some() {
            continue;
        }
        let id = n_clusters;
        n_clusters += 1;
        labels[seed] = Some(id);
        stack.push(seed);
        while let Some(i) = stack.pop() {
            neighbours(i, &mut buf);
            for &j in &buf {
                let j = j as usize;
                if core[j] && labels[j].is_none() {
                    labels[j] = Some(id);
                    stack.push(j);
                }
            }
        }
    }
    // Border points: the lowest cluster id among their core neighbours.
    for i in 0..n {
        if core[i] {
            continue;
        }
        neighbours(i, &mut buf);
        labels[i] = buf
            .iter()
            .filter(|&&j| core[j as usize])
            .filter_map(|&j| labels[j as usize])
            .min();
    }
    Clusters {
        labels,
        n_clusters: n_clusters as usize,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn grid_dbscan_equals_brute_force(
            pts in prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 0..400),
            eps in 0.02f64..0.3,
            min_points in 1usize..7,
        ) {
            let p: Vec<[f64; 2]> = pts.iter().map(|q| [q.0, q.1]).collect();
            prop_assert_eq!(dbscan(&p, eps, min_points), dbscan_brute_force(&p, eps, min_points));
        }

        #[test]
        fn grid_dbscan_equals_brute_force_on_clumps(
            centres in prop::collection::vec((-5.0f64..5.0, -5.0f64..5.0), 1..6),
            offsets in prop::collection::vec((0usize..6, -0.4f64..0.4, -0.4f64..0.4), 0..300),
            eps in 0.05f64..0.5,
            min_points in 2usize..6,
        ) {
            let p: Vec<[f64; 2]> = offsets
                .iter()
                .map(|&(c, dx, dy)| {
                    let c = centres[c % centres.len()];
                    [c.0 + dx, c.1 + dy]
                })
                .collect();
            prop_assert_eq!(dbscan(&p, eps, min_points), dbscan_brute_force(&p, eps, min_points));
        }
    }

    #[test]
    fn two_blobs_and_noise() {
        let mut p = Vec::new();
        for k in 0..10 {
            p.push([k as f64 * 0.1, 0.0]);
            p.push([10.0 + k as f64 * 0.1, 0.0]);
        }
        p.push([5.0, 5.0]);
        let c = dbscan(&p, 0.15, 3);
        assert_eq!(c.n_clusters, 2);
        assert_eq!(c.labels[0], Some(0));
        assert_eq!(c.labels[1], Some(1));
        assert_eq!(c.labels[20], None);
    }

    #[test]
    fn empty_and_far_apart_points() {
        assert_eq!(dbscan(&[], 1.0, 3).n_clusters, 0);
        // A sparse cloud over a huge extent must not allocate a huge grid.
        let p = [[0.0, 0.0], [1e9, 1e9], [0.5, 0.0]];
        let c = dbscan(&p, 1.0, 2);
        assert_eq!(c.labels, vec![Some(0), None, Some(0)]);
    }
}
