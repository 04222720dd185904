//! Directions sorted by angle, exactly: the index of the angular walks.
//!
//! Every force direction of a polygon is the inward normal of one of its `n` edges (a
//! concave vertex contributes the normals of its two edges), so one exact angular sort of
//! the edges answers every question the walks ask: the edges whose normal lies in the
//! open half-turn after (before) a given one form one contiguous range of the sorted
//! order, found by binary search once per edge; the largest gap of a set of fixed
//! normals; and, by a range-maximum query, whether some remaining concave vertex has a
//! normal in a given range. The sort and every comparison come from exact predicates
//! ([`Directions`]).

use crate::kernel::Sign;

/// Exact predicates on directions `0..len()` (nonzero vectors): what the index sorts and
/// compares by. A polygon's are the inward normals of its edges.
pub trait Directions {
    fn len(&self) -> usize;
    /// Exactly: does direction `i` point into the half-turn `[0, pi)` of angles
    /// (`y > 0`, or `y = 0` and `x > 0`)?
    fn upper(&self, i: usize) -> bool;
    /// The exact sign of the cross product of directions `i` and `j`.
    fn cross(&self, i: usize, j: usize) -> Sign;
}

/// Range maximum over a circular array (sparse table).
struct RangeMax {
    t: Vec<Vec<u32>>,
}

impl RangeMax {
    pub(crate) fn new(a: Vec<u32>) -> RangeMax {
        let n = a.len();
        let mut t = vec![a];
        let mut w = 1;
        while 2 * w <= n {
            let prev = t.last().unwrap();
            let next: Vec<u32> = (0..=n - 2 * w).map(|i| prev[i].max(prev[i + w])).collect();
            t.push(next);
            w *= 2;
        }
        RangeMax { t }
    }

    fn linear(&self, lo: usize, hi: usize) -> u32 {
        if lo >= hi {
            return 0;
        }
        let k = (usize::BITS - 1 - (hi - lo).leading_zeros()) as usize;
        self.t[k][lo].max(self.t[k][hi - (1 << k)])
    }

    fn circular(&self, start: usize, len: usize) -> u32 {
        let n = self.t[0].len();
        if len >= n {
            return self.linear(0, n);
        }
        let s = start % n;
        if s + len <= n {
            self.linear(s, s + len)
        } else {
            self.linear(s, n).max(self.linear(0, s + len - n))
        }
    }
}

/// The fixed normals' largest gap.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Gap {
    /// The normals positively span the plane.
    Spans,
    /// One gap of at least a half-turn, counter-clockwise from the normal of edge `s` to
    /// that of edge `t` (`s == t`: a single direction, the whole turn).
    One { s: usize, t: usize },
    /// Two opposite directions only: two gaps of exactly a half-turn.
    Two,
}

/// Edges sorted by the angle of their inward normals (exactly), ties by index.
pub struct AngularIndex {
    n: usize,
    /// Sorted position -> edge, and edge -> sorted position.
    pub order: Vec<usize>,
    pub rank: Vec<usize>,
    /// By sorted position: first position of its class of equal directions, and its size.
    pub(crate) cstart: Vec<usize>,
    pub(crate) clen: Vec<usize>,
    /// By edge: how many positions after its class lie in the open half-turn after it.
    half: Vec<usize>,
    /// By edge: how many positions before its class lie in the open half-turn before it.
    back: Vec<usize>,
    /// By sorted position: 1 + the largest index (into `cv`) of a concave vertex having
    /// that normal, 0 if none.
    vmax: RangeMax,
    /// The concave vertices, in index order.
    pub cv: Vec<usize>,
    /// By vertex: its index into `cv` (`u32::MAX` if not concave).
    pub cv_index: Vec<u32>,
}

impl AngularIndex {
    /// The index of `part`; edges of one direction are ordered by `ties` (lower end,
    /// upper end) when given, then by index.
    ///
    /// The directions are those of the edges of a closed chain of `n = dirs.len()` edges,
    /// and `concave` (increasing) lists the vertices that carry two directions each:
    /// vertex `v` those of edges `v - 1` and `v` (a polygon's concave vertices).
    pub fn new(dirs: &impl Directions, concave: Vec<usize>, ties: Option<&[(f64, f64)]>) -> AngularIndex {
        use std::cmp::Ordering;
        let n = dirs.len();
        let upper: Vec<bool> = (0..n).map(|i| dirs.upper(i)).collect();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&i, &j| {
            if upper[i] != upper[j] {
                return if upper[i] { Ordering::Less } else { Ordering::Greater };
            }
            match dirs.cross(i, j) {
                Sign::Positive => Ordering::Less,
                Sign::Negative => Ordering::Greater,
                Sign::Zero => match ties {
                    Some(t) => t[i].0.total_cmp(&t[j].0).then(t[i].1.total_cmp(&t[j].1)).then(i.cmp(&j)),
                    None => i.cmp(&j),
                },
            }
        });
        let mut rank = vec![0; n];
        for (p, &e) in order.iter().enumerate() {
            rank[e] = p;
        }
        let mut cstart = vec![0; n];
        for p in 1..n {
            let (a, b) = (order[p - 1], order[p]);
            let same = upper[a] == upper[b] && dirs.cross(a, b) == Sign::Zero;
            cstart[p] = if same { cstart[p - 1] } else { p };
        }
        let mut clen = vec![0; n];
        for p in 0..n {
            clen[cstart[p]] += 1;
        }
        for p in 0..n {
            clen[p] = clen[cstart[p]];
        }
        let prefix = |m: usize, pred: &dyn Fn(usize) -> bool| -> usize {
            let (mut lo, mut hi) = (0, m);
            while lo < hi {
                let mid = (lo + hi) / 2;
                if pred(mid) {
                    lo = mid + 1;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        let mut half = vec![0; n];
        let mut back = vec![0; n];
        for x in 0..n {
            let p = rank[x];
            let (cs, cl) = (cstart[p], clen[p]);
            let m = n - cl;
            half[x] = prefix(m, &|k| dirs.cross(x, order[(cs + cl + k) % n]) == Sign::Positive);
            back[x] = prefix(m, &|k| dirs.cross(x, order[(cs + n - 1 - k) % n]) == Sign::Negative);
        }
        let cv = concave;
        let mut cv_index = vec![u32::MAX; n];
        for (i, &v) in cv.iter().enumerate() {
            cv_index[v] = i as u32;
        }
        // Edge e is a side of vertices e and e + 1.
        let vm: Vec<u32> = order
            .iter()
            .map(|&e| {
                [e, (e + 1) % n]
                    .iter()
                    .filter(|&&v| cv_index[v] != u32::MAX)
                    .map(|&v| cv_index[v] + 1)
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        AngularIndex { n, order, rank, cstart, clen, half, back, vmax: RangeMax::new(vm), cv, cv_index }
    }

    /// The largest gap of the normals of `dirs` (edge indices).
    pub fn gap(&self, table: &impl Directions, dirs: &[usize]) -> Gap {
        let mut cls = [0usize; 9];
        let mut k = 0;
        for &d in dirs {
            let c = self.cstart[self.rank[d]];
            if !cls[..k].contains(&c) {
                cls[k] = c;
                k += 1;
            }
        }
        let cls = &mut cls[..k];
        cls.sort_unstable();
        if k == 1 {
            let s = self.order[cls[0]];
            return Gap::One { s, t: s };
        }
        let mut found = None;
        let mut count = 0;
        for i in 0..k {
            let (u, w) = (self.order[cls[i]], self.order[cls[(i + 1) % k]]);
            if table.cross(u, w) != Sign::Positive {
                count += 1;
                found = Some((u, w));
            }
        }
        match (count, found) {
            (0, _) => Gap::Spans,
            (1, Some((s, t))) => Gap::One { s, t },
            _ => Gap::Two,
        }
    }

    /// Can the concave vertices after `cv[last]` (all of them when `last` is `None`)
    /// possibly close the gap? Some must have a normal in the open half-turn after `s`
    /// and some in the open half-turn before `t`.
    pub fn vertices_may_close(&self, gap: Gap, last: Option<usize>) -> bool {
        let Gap::One { s, t } = gap else {
            return true;
        };
        let need = last.map_or(1, |l| l as u32 + 2);
        let ps = self.rank[s];
        let after = self.vmax.circular(self.cstart[ps] + self.clen[ps], self.half[s]);
        if after < need {
            return false;
        }
        let pt = self.rank[t];
        let before = self.vmax.circular(self.cstart[pt] + self.n - self.back[t], self.back[t]);
        before >= need
    }

    /// The frame of an edge walk that must close `gap`.
    pub fn frame(&self, gap: Gap) -> Frame {
        match gap {
            Gap::Spans | Gap::Two => Frame { start: 0, lower: 0, covered: true, end0: self.n, threshold: 0 },
            Gap::One { s, t } => {
                let ps = self.rank[s];
                let start = (self.cstart[ps] + self.clen[ps]) % self.n;
                let rot_t = (self.cstart[self.rank[t]] + self.n - start) % self.n;
                let rot_t = if s == t { self.n - self.clen[ps] } else { rot_t };
                Frame {
                    start,
                    lower: 0,
                    covered: false,
                    end0: self.half[s],
                    threshold: rot_t.saturating_sub(self.back[t]),
                }
            }
        }
    }

    /// The frame of a four-edge walk whose first (smallest-angle) edge is `e1`: the
    /// other edges come at or after it in the sorted order, and the last one needed must
    /// lie in the open half-turn before `e1`, which, after `e1`, exists only when `e1`
    /// points into the upper half-turn.
    pub fn frame_from_edge(&self, e1: usize) -> Frame {
        let p = self.rank[e1];
        let (cs, cl) = (self.cstart[p], self.clen[p]);
        let end0 = (cs + cl + self.half[e1]).min(self.n);
        let threshold = if cs < self.back[e1] { cs + self.n - self.back[e1] } else { self.n };
        Frame { start: 0, lower: p, covered: false, end0, threshold }
    }

    /// Per sorted position: how many allowed edges of its direction come before it.
    pub fn allowed_before(&self, allowed: &[bool]) -> Vec<usize> {
        let mut out = vec![0; self.n];
        for p in 0..self.n {
            out[p] = if self.cstart[p] == p { 0 } else { out[p - 1] + allowed[self.order[p - 1]] as usize };
        }
        out
    }

    #[inline]
    pub fn edge_at(&self, fr: &Frame, rot: usize) -> usize {
        let p = rot + fr.start;
        self.order[if p >= self.n { p - self.n } else { p }]
    }

    pub fn end_of(&self, fr: &Frame, x: usize) -> usize {
        let p = self.rank[x];
        let rot_c = (self.cstart[p] + self.n - fr.start) % self.n;
        (rot_c + self.clen[p] + self.half[x]).min(self.n)
    }

    /// Rotated position of edge `e` in the frame.
    pub fn rot(&self, fr: &Frame, e: usize) -> usize {
        (self.rank[e] + self.n - fr.start) % self.n
    }
}

/// Where an edge walk starts and what closes its gap.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    /// Sorted position of rotated position 0.
    pub(crate) start: usize,
    /// First rotated position allowed.
    pub lower: usize,
    pub covered: bool,
    /// Rotated positions before this bound are within a half-turn of the gap's start.
    pub end0: usize,
    /// A rotated position at or after this closes the gap.
    pub threshold: usize,
}
