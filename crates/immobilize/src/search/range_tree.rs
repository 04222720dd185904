//! A merge-sort tree: points in the order of a first key, each node holding the second
//! keys of its leaves sorted, so that the points of a run of consecutive positions whose
//! second key lies in a [`Slot`] are counted in O(log^2 n) and listed in one step per
//! point (the rectilinear routines of thesis section 3.3.4).

use super::slot::Slot;

/// Points (first key, second key, id) in the order of their first keys, with a
/// merge-sort tree of their second keys: how many, and which, of a run of consecutive
/// positions have their second key in a [`Slot`], in O(log^2 n) plus one step per point
/// listed.
pub(crate) struct RangeTree {
    first: Vec<f64>,
    size: usize,
    /// Node `i` (heap order, leaves from `size`): (second key, id) of its leaves,
    /// ascending, ties by id.
    nodes: Vec<Vec<(f64, usize)>>,
}

impl RangeTree {
    pub(crate) fn new(mut points: Vec<(f64, f64, usize)>) -> RangeTree {
        points.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
        let size = points.len().next_power_of_two();
        let mut nodes = vec![Vec::new(); 2 * size];
        for (i, &(_, k, id)) in points.iter().enumerate() {
            nodes[size + i] = vec![(k, id)];
        }
        for i in (1..size).rev() {
            let mut merged = [&nodes[2 * i][..], &nodes[2 * i + 1][..]].concat();
            merged.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            nodes[i] = merged;
        }
        RangeTree { first: points.iter().map(|p| p.0).collect(), size, nodes }
    }

    pub(crate) fn len(&self) -> usize {
        self.first.len()
    }

    /// How many first keys are below `t`.
    pub(crate) fn below(&self, t: f64) -> usize {
        self.first.partition_point(|&l| l < t)
    }

    /// The positions whose first key lies in `s`.
    pub(crate) fn positions(&self, s: Slot) -> (usize, usize) {
        s.positions(&self.first, |&x| x)
    }

    /// The nodes covering positions `i..j`, left to right.
    fn cover(&self, i: usize, j: usize) -> Vec<usize> {
        let (mut left, mut right) = (Vec::new(), Vec::new());
        let (mut l, mut r) = (i + self.size, j + self.size);
        while l < r {
            if l & 1 == 1 {
                left.push(l);
                l += 1;
            }
            if r & 1 == 1 {
                r -= 1;
                right.push(r);
            }
            l >>= 1;
            r >>= 1;
        }
        left.extend(right.into_iter().rev());
        left
    }

    /// The entries of node `k` with second key in `s`.
    fn within(&self, k: usize, s: Slot) -> &[(f64, usize)] {
        let node = &self.nodes[k];
        let (i, j) = s.positions(node, |x| x.0);
        &node[i..j]
    }

    /// `#{p in i..j : second(p) in s}`.
    pub(crate) fn count(&self, i: usize, j: usize, s: Slot) -> u64 {
        self.cover(i, j).into_iter().map(|k| self.within(k, s).len() as u64).sum()
    }

    /// `#{p in i..j : a < second(p) <= b}`.
    pub(crate) fn count_hi(&self, i: usize, j: usize, a: f64, b: f64) -> u64 {
        self.cover(i, j)
            .into_iter()
            .map(|k| {
                let node = &self.nodes[k];
                let (lo, hi) = (node.partition_point(|x| x.0 <= a), node.partition_point(|x| x.0 <= b));
                hi.saturating_sub(lo) as u64
            })
            .sum()
    }

    /// The ids of positions `i..j` with second key in `s` (`None`: all of them).
    pub(crate) fn each(
        &self,
        i: usize,
        j: usize,
        s: Option<Slot>,
        f: &mut dyn FnMut(usize) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        for k in self.cover(i, j) {
            let entries = match s {
                Some(s) => self.within(k, s),
                None => &self.nodes[k][..],
            };
            entries.iter().try_for_each(|&(_, id)| f(id))?;
        }
        Ok(())
    }
}
