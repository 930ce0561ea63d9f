//! Seed derivation: every random choice of a study comes from one user seed, split into
//! independent streams by what it is for, so that adding a run never shifts another.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The generator behind every seeded choice (ChaCha8: a stream fixed across platforms
/// and `rand` releases).
pub type StudyRng = ChaCha8Rng;

/// SplitMix64's finaliser: a bijective mix of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A generator for the stream named by `parts` under `seed`.
pub fn stream(seed: u64, parts: &[u64]) -> StudyRng {
    let key = parts.iter().fold(mix(seed), |acc, &p| mix(acc ^ mix(p)));
    StudyRng::seed_from_u64(key)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: u64 = stream(1, &[4, 2]).random();
        let b: u64 = stream(1, &[4, 2]).random();
        let c: u64 = stream(1, &[2, 4]).random();
        let d: u64 = stream(2, &[4, 2]).random();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, d);
    }
}
