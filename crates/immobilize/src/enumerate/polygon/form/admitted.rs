//! The admitted combinations of the smaller sizes, as packed keys: what the walks cut by
//! (a prefix containing an admitted combination has only redundant completions) and
//! what marks redundant candidates, with the extensions that complete a sub-multiset.

use std::collections::{HashMap, HashSet};
use std::hash::{BuildHasherDefault, Hasher};

use crate::part::Feature;

/// A minimal fast hash for packed multiset keys (the keys are not adversarial).
#[derive(Default)]
pub struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u64(&mut self, w: u64) {
        self.0 = (self.0.rotate_left(5) ^ w).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
    fn write_u128(&mut self, w: u128) {
        self.write_u64(w as u64);
        self.write_u64((w >> 64) as u64);
    }
}

/// Minimal admitted multisets of the sizes done so far, as packed keys.
pub type KeySet = HashSet<u128, BuildHasherDefault<KeyHasher>>;

/// For each minimal admitted multiset `M` and edge `z` in it: `key(M - z) -> z`. The
/// edges that turn a prefix's sub-multiset into an admitted combination.
pub type ExtMap = HashMap<u128, Vec<u32>, BuildHasherDefault<KeyHasher>>;

/// Adds a minimal admitted multiset (sorted) to the extension map.
pub fn add_extensions(ext: &mut ExtMap, ms: &[Feature]) {
    for (i, &f) in ms.iter().enumerate() {
        if let Feature::Edge(z) = f {
            if i > 0 && ms[i - 1] == f {
                continue;
            }
            let mut sub = [Feature::Edge(0); 4];
            let mut l = 0;
            for (j, &g) in ms.iter().enumerate() {
                if j != i {
                    sub[l] = g;
                    l += 1;
                }
            }
            ext.entry(key(&sub[..l])).or_default().push(z as u32);
        }
    }
}

fn code(f: Feature) -> u128 {
    match f {
        Feature::Edge(i) => 2 * i as u128 + 1,
        Feature::Vertex(v) => 2 * v as u128 + 2,
    }
}

/// The key of a sorted multiset (at most four features).
pub fn key(sorted: &[Feature]) -> u128 {
    sorted.iter().fold(0u128, |acc, &f| acc << 32 | code(f))
}

/// The sorted multiset of a key ([`key`] backwards: every code is non-zero, so the
/// number of non-zero 32-bit groups is the length).
pub fn features_of(key: u128) -> ([Feature; 4], usize) {
    let mut out = [Feature::Edge(0); 4];
    let len = (0..4).filter(|&i| (key >> (32 * i)) as u32 != 0).count();
    for (j, slot) in out[..len].iter_mut().enumerate() {
        let c = (key >> (32 * (len - 1 - j))) as u32 as usize;
        *slot = if c % 2 == 1 { Feature::Edge((c - 1) / 2) } else { Feature::Vertex((c - 2) / 2) };
    }
    (out, len)
}

fn wrenches(f: Feature) -> usize {
    match f {
        Feature::Edge(_) => 1,
        Feature::Vertex(_) => 2,
    }
}

/// Does the sorted multiset contain one of `set` (itself included when `include_self`)?
/// Only sub-multisets of at least two features and four wrenches can be admitted.
pub fn contains_admitted(sorted: &[Feature], set: &KeySet, include_self: bool) -> bool {
    if set.is_empty() {
        return false;
    }
    let k = sorted.len();
    let full = (1u32 << k) - 1;
    let mut sub = [Feature::Edge(0); 4];
    for mask in 1..=full {
        if (mask == full && !include_self) || mask.count_ones() < 2 {
            continue;
        }
        let mut len = 0;
        let mut w = 0;
        for (i, &f) in sorted.iter().enumerate() {
            if mask >> i & 1 == 1 {
                sub[len] = f;
                len += 1;
                w += wrenches(f);
            }
        }
        if w >= 4 && set.contains(&key(&sub[..len])) {
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_decode_to_their_multisets() {
        let cases: [&[Feature]; 5] = [
            &[Feature::Edge(0), Feature::Edge(0)],
            &[Feature::Edge(3), Feature::Vertex(0)],
            &[Feature::Edge(1), Feature::Edge(7), Feature::Vertex(2)],
            &[Feature::Edge(5), Feature::Edge(5), Feature::Edge(9), Feature::Vertex(1_000_000)],
            &[Feature::Vertex(4), Feature::Vertex(8), Feature::Vertex(12)],
        ];
        for ms in cases {
            let (f, len) = features_of(key(ms));
            assert_eq!(&f[..len], ms);
        }
    }
}
