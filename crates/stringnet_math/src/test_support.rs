//! Generators shared by the unit tests of several modules.

use crate::Vec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` points uniformly distributed on the unit sphere (rejection sampling in the unit ball),
/// deterministic for `seed`.
pub fn random_unit_points(n: usize, seed: u64) -> Vec<Vec3> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            loop {
                let v = Vec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                );
                if v.length() > 0.1 && v.length() < 1.0 {
                    break v.normalize();
                }
            }
        })
        .collect()
}
