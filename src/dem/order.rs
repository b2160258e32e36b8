//! Spatial ordering of the particles (a Morton, or Z-order, curve over cubic cells).
//!
//! Packings come in arbitrary order (Yade's files and the generator are in random order), so a
//! bond's two particles are usually far apart in memory, and so are the particles one thread
//! works on. [`crate::dem::Sim::new`] stores the particles along a Morton curve instead: the
//! particles of a run of indices are close in space, so a bond's data is mostly in cache and
//! each rayon thread, which takes contiguous index ranges, touches a compact region whose
//! boundary with the other threads' regions is small. The curve's first bit splits the box
//! across its longest axis (the coordinates have more bits along it), so two threads split a
//! long box into two short halves.
//!
//! Measured on the reference prism (`riedel sim sims/uniaxial_compression.toml --threads 1|2`,
//! docs/dem.md "Speed"), sorting alone made one thread 1.4× faster and the parallel stages
//! scale 1.75× instead of 1.2–1.5× at two threads.

use super::math::V3;

/// Bits per coordinate in a key (3 × 21 = 63 bits).
const BITS: u32 = 21;

/// Spread the low 21 bits of `v` so that bit b goes to bit 3·b.
fn spread(v: u64) -> u64 {
    let mut x = v & 0x1f_ffff;
    x = (x | (x << 32)) & 0x001f_0000_0000_ffff;
    x = (x | (x << 16)) & 0x001f_0000_ff00_00ff;
    x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
    x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
    x = (x | (x << 2)) & 0x1249_2492_4924_9249;
    x
}

/// Morton key of cell coordinates (x, y, z): bits interleaved z y x from the most significant.
pub fn morton_key(c: [u64; 3]) -> u64 {
    spread(c[0]) | (spread(c[1]) << 1) | (spread(c[2]) << 2)
}

/// The order of `pos` [m] along a Morton curve over cubic cells of width `cell_m` [m] (clamped
/// up so that no axis needs more than 2²¹ cells): `order[k]` is the index in `pos` of the k-th
/// particle along the curve. Particles in one cell keep their input order, so the result is
/// a deterministic permutation.
pub fn morton_order(pos: &[V3], cell_m: f64) -> Vec<u32> {
    assert!(cell_m > 0.0 && cell_m.is_finite(), "cell size must be > 0");
    let (lo, hi) = super::grid::bounds(pos);
    let span = (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max);
    let cell = cell_m.max(span / ((1u64 << BITS) - 1) as f64);
    let max_c = ((1u64 << BITS) - 1) as f64;
    let mut keyed: Vec<(u64, u32)> = pos
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let c = [0, 1, 2].map(|a| ((p[a] - lo[a]) / cell).floor().clamp(0.0, max_c) as u64);
            (morton_key(c), k as u32)
        })
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, k)| k).collect()
}

/// The inverse of a permutation: `inv[perm[k]] = k`.
pub fn inverse(perm: &[u32]) -> Vec<u32> {
    let mut inv = vec![0u32; perm.len()];
    for (k, &p) in perm.iter().enumerate() {
        inv[p as usize] = k as u32;
    }
    inv
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng as _;

    #[test]
    fn key_interleaves_bits() {
        assert_eq!(morton_key([1, 0, 0]), 0b001);
        assert_eq!(morton_key([0, 1, 0]), 0b010);
        assert_eq!(morton_key([0, 0, 1]), 0b100);
        assert_eq!(morton_key([3, 0, 0]), 0b001_001);
        let m = (1u64 << BITS) - 1;
        assert_eq!(morton_key([m, m, m]), (1u64 << 63) - 1);
        // each coordinate's bits land only on its own positions
        for a in 0..3 {
            let mut c = [0; 3];
            c[a] = m;
            assert_eq!(morton_key(c), 0x1249_2492_4924_9249 << a);
        }
    }

    #[test]
    fn order_is_a_permutation_and_local() {
        let mut rng = crate::rng::stream(4, 0);
        let pos: Vec<V3> = (0..4000)
            .map(|_| {
                [
                    rng.random_range(0.0..40.0),
                    rng.random_range(0.0..10.0),
                    rng.random_range(0.0..10.0),
                ]
            })
            .collect();
        let order = morton_order(&pos, 1.0);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert!(seen.iter().enumerate().all(|(k, &v)| v as usize == k));
        assert_eq!(morton_order(&pos, 1.0), order, "deterministic");
        let inv = inverse(&order);
        assert!((0..order.len()).all(|k| inv[order[k] as usize] as usize == k));
        // consecutive particles along the curve are close: mean step far below the random one
        let step = |o: &[u32]| {
            o.windows(2)
                .map(|w| {
                    super::super::math::norm(super::super::math::sub(
                        pos[w[1] as usize],
                        pos[w[0] as usize],
                    ))
                })
                .sum::<f64>()
                / (o.len() - 1) as f64
        };
        let identity: Vec<u32> = (0..pos.len() as u32).collect();
        assert!(
            step(&order) < 0.15 * step(&identity),
            "{} vs {}",
            step(&order),
            step(&identity)
        );
        // near pairs split between the two halves of the curve (two threads' shares) are few:
        // a random order splits half of them
        let half_of = inverse(&order);
        let pairs = crate::dem::grid::pairs_brute_force(&pos, &vec![0.5; pos.len()], 1.0, 0.0);
        let cut = pairs
            .iter()
            .filter(|(i, j)| {
                (half_of[*i as usize] as usize) < pos.len() / 2
                    && (half_of[*j as usize] as usize) >= pos.len() / 2
                    || (half_of[*j as usize] as usize) < pos.len() / 2
                        && (half_of[*i as usize] as usize) >= pos.len() / 2
            })
            .count();
        assert!(
            (cut as f64) < 0.1 * pairs.len() as f64,
            "{cut} of {} pairs cut",
            pairs.len()
        );
    }

    #[test]
    fn ties_keep_input_order() {
        let pos = vec![
            [0.1, 0.1, 0.1],
            [5.0, 0.0, 0.0],
            [0.2, 0.2, 0.2],
            [0.3, 0.0, 0.0],
        ];
        assert_eq!(morton_order(&pos, 1.0), vec![0, 2, 3, 1]);
    }
}
