//! Uniform samples of ranks: `k` distinct ranks of `0..total`, every set of `k` equally
//! likely, deterministic per seed. An enumeration that can find the combination of a
//! given rank samples by ranks (see the polygon form-closure sampling).

use std::collections::HashSet;

/// A small exact generator for sampling (splitmix64), deterministic per seed.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `0..bound` (`bound > 0`), exactly: draws at or above the largest
    /// multiple of `bound` below 2^64 are rejected.
    pub(crate) fn below(&mut self, bound: u64) -> u64 {
        let rest = (u64::MAX % bound + 1) % bound; // 2^64 mod bound
        loop {
            let x = self.next();
            if x <= u64::MAX - rest {
                return x % bound;
            }
        }
    }
}

/// `k` distinct ranks of `0..total`, uniformly among all such sets (Floyd's algorithm),
/// sorted.
pub(crate) fn sample_ranks(total: u64, k: u64, seed: u64) -> Vec<u64> {
    if k >= total {
        return (0..total).collect();
    }
    let mut rng = SplitMix(seed);
    let mut chosen: HashSet<u64> = HashSet::with_capacity(k as usize);
    for j in total - k..total {
        let t = rng.below(j + 1);
        if !chosen.insert(t) {
            chosen.insert(j);
        }
    }
    let mut out: Vec<u64> = chosen.into_iter().collect();
    out.sort_unstable();
    out
}
