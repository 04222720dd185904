//! A candidate combination of the second-order search with what holds the part (its
//! source), the key its witness is built from.

use crate::part::Feature;
use super::geometry::Cf;

/// What a candidate combination holds the part by, to build its witness.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Src {
    // (in the order of preference when a combination is found more than once)
    Form(u32),
    Csu([CfKey; 3]),
    Pinch(CfKey, CfKey),
}

/// `Cf` with an order (for sorting candidates).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct CfKey(u32, u32);

pub(crate) fn key_of(c: Cf) -> CfKey {
    match c {
        Cf::Edge(e) => CfKey(u32::MAX, e as u32),
        Cf::Vc(cv, e) => CfKey(cv as u32, e as u32),
    }
}

pub(crate) fn cf_of(k: CfKey) -> Cf {
    if k.0 == u32::MAX {
        Cf::Edge(k.1 as usize)
    } else {
        Cf::Vc(k.0 as usize, k.1 as usize)
    }
}

#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Cand {
    /// Sorted features (the first `len`).
    pub(crate) f: [Feature; 3],
    len: u8,
    pub(crate) src: Src,
}

impl Cand {
    pub(crate) fn features(&self) -> &[Feature] {
        &self.f[..self.len as usize]
    }
}

pub(crate) fn cand(features: &[Feature], src: Src) -> Cand {
    let mut f = [features[0]; 3];
    f[..features.len()].copy_from_slice(features);
    f[..features.len()].sort_unstable();
    Cand { f, len: features.len() as u8, src }
}
