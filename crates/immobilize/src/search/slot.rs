//! Slots: the open intervals between consecutive sorted thresholds of one coordinate, and
//! the thresholds themselves as points. A coordinate's comparisons with the thresholds are
//! the same everywhere in one slot, so a rectilinear routine decides each slot once.

/// An interval of one coordinate: the open `(lo, hi)` (ends may be infinite), or the
/// point `lo` when `point`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Slot {
    lo: f64,
    hi: f64,
    point: bool,
}

impl Slot {
    pub(crate) fn open(lo: f64, hi: f64) -> Slot {
        Slot { lo, hi, point: false }
    }

    fn at(t: f64) -> Slot {
        Slot { lo: t, hi: t, point: true }
    }

    pub(crate) fn contains(&self, t: f64) -> bool {
        if self.point {
            t == self.lo
        } else {
            self.lo < t && t < self.hi
        }
    }

    /// The contact of class `k` placed anywhere in the slot, for [`decide`].
    pub(crate) fn contact(&self, k: u8) -> (u8, f64, f64) {
        (k, self.lo, self.hi)
    }

    /// Positions `[i, j)` of the values of the ascending `sorted` in the slot.
    pub(crate) fn positions<T>(&self, sorted: &[T], key: impl Fn(&T) -> f64) -> (usize, usize) {
        let lt = |t: f64| sorted.partition_point(|x| key(x) < t);
        let le = |t: f64| sorted.partition_point(|x| key(x) <= t);
        if self.point {
            (lt(self.lo), le(self.lo))
        } else {
            (le(self.lo), lt(self.hi).max(le(self.lo)))
        }
    }
}

/// The open slots and points that the sorted distinct thresholds `ts` cut an axis
/// into, in order (the first `len`); only the open slots with `open_only`.
pub(crate) fn slots_of(ts: &[f64], open_only: bool) -> ([Slot; 17], usize) {
    assert!(ts.len() <= 8, "at most eight thresholds");
    let mut out = [Slot::open(f64::NEG_INFINITY, f64::INFINITY); 17];
    let mut len = 0;
    let mut lo = f64::NEG_INFINITY;
    for &t in ts {
        out[len] = Slot::open(lo, t);
        len += 1;
        if !open_only {
            out[len] = Slot::at(t);
            len += 1;
        }
        lo = t;
    }
    out[len] = Slot::open(lo, f64::INFINITY);
    (out, len + 1)
}

/// The open slots and points two coordinates cut an axis into: five, or three when
/// they are equal.
pub(crate) fn pair_slots(c1: f64, c2: f64) -> ([Slot; 17], usize) {
    let (t0, t1) = (c1.min(c2), c1.max(c2));
    let ts = [t0, t1];
    slots_of(&ts[..if t0 < t1 { 2 } else { 1 }], false)
}
