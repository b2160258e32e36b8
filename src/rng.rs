//! Reproducible random streams.
//!
//! Every parallel task (a bootstrap replicate, a Monte-Carlo chunk, a packing) draws from its own
//! generator seeded from `(seed, index)`, so that results are bit-identical whatever the number of
//! threads and whatever order rayon schedules the tasks in.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

/// The generator used throughout the crate.
pub type Rng = ChaCha8Rng;

/// An independent generator for task `index` of a run seeded by `seed`.
///
/// The 256-bit ChaCha key holds `seed` and `index` directly (no hashing collisions), so the
/// streams of different tasks never overlap.
pub fn stream(seed: u64, index: u64) -> Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&index.to_le_bytes());
    key[16..24].copy_from_slice(b"riedel\0\0");
    ChaCha8Rng::from_seed(key)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng as _;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream(7, 1), |r, _| Some(r.random()))
            .collect();
        let b: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream(7, 1), |r, _| Some(r.random()))
            .collect();
        let c: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream(7, 2), |r, _| Some(r.random()))
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}
