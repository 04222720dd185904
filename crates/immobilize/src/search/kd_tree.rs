//! A kd-tree of points whose six coordinates are rigorous intervals, searched with the
//! union of two orthants (each a conjunction of four strict inequalities): every node
//! knows for sure whether its box satisfies the query, fails it, or cannot tell, so a
//! subtree that certainly satisfies it is reported (or counted) whole and a point the
//! intervals cannot decide is handed back as uncertain, for an exact test. The thesis'
//! 4-D range trees of the CSU triple search (section 6.2) in practice.


/// A closed interval certainly containing an exact value (possibly unbounded).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Iv {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
}

/// The whole line: nothing known.
pub(crate) const WHOLE: Iv = Iv { lo: f64::NEG_INFINITY, hi: f64::INFINITY };


#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
enum Tri {
    No,
    Maybe,
    Yes,
}

/// One inequality on a coordinate of the stored points: `point > threshold` or
/// `point < threshold`.
#[derive(Clone, Copy)]
pub(crate) struct Cond {
    pub(crate) dim: usize,
    pub(crate) greater: bool,
    pub(crate) t: Iv,
}

impl Cond {
    /// For every value in `[lo, hi]`.
    #[inline]
    fn status(&self, lo: f64, hi: f64) -> Tri {
        if self.greater {
            if lo > self.t.hi {
                Tri::Yes
            } else if hi <= self.t.lo {
                Tri::No
            } else {
                Tri::Maybe
            }
        } else if hi < self.t.lo {
            Tri::Yes
        } else if lo >= self.t.hi {
            Tri::No
        } else {
            Tri::Maybe
        }
    }
}

/// The union of two orthants, each a conjunction of four conditions.
pub(crate) struct Query {
    pub(crate) alt: [[Cond; 4]; 2],
}

impl Query {
    #[inline]
    fn status(&self, lo: &[f64; 6], hi: &[f64; 6]) -> Tri {
        let mut best = Tri::No;
        for conj in &self.alt {
            let mut s = Tri::Yes;
            for c in conj {
                s = s.min(c.status(lo[c.dim], hi[c.dim]));
                if s == Tri::No {
                    break;
                }
            }
            best = best.max(s);
            if best == Tri::Yes {
                break;
            }
        }
        best
    }
}

struct Node {
    start: u32,
    end: u32,
    /// Children (`u32::MAX` for a leaf).
    left: u32,
    right: u32,
    lo: [f64; 6],
    hi: [f64; 6],
}

pub(crate) struct KdTree {
    /// Point coordinates in tree order.
    lo: Vec<[f64; 6]>,
    hi: Vec<[f64; 6]>,
    id: Vec<u32>,
    nodes: Vec<Node>,
}

const LEAF: usize = 8;

impl KdTree {
    pub(crate) fn new(mut pts: Vec<(u32, [Iv; 6])>) -> KdTree {
        let mut nodes = Vec::new();
        if !pts.is_empty() {
            build(&mut pts, 0, &mut nodes);
        }
        KdTree {
            lo: pts.iter().map(|p| p.1.map(|c| c.lo)).collect(),
            hi: pts.iter().map(|p| p.1.map(|c| c.hi)).collect(),
            id: pts.iter().map(|p| p.0).collect(),
            nodes,
        }
    }

    /// Visits every stored point the query may accept, `(id, certain)`; with
    /// `count_whole`, subtrees that certainly satisfy it are not visited but counted, and
    /// the count is returned.
    pub(crate) fn search(&self, q: &Query, count_whole: bool, mut visit: impl FnMut(u32, bool)) -> u64 {
        let mut whole = 0u64;
        if self.nodes.is_empty() {
            return 0;
        }
        let mut stack = vec![0u32];
        while let Some(k) = stack.pop() {
            let nd = &self.nodes[k as usize];
            match q.status(&nd.lo, &nd.hi) {
                Tri::No => continue,
                Tri::Yes => {
                    if count_whole {
                        whole += (nd.end - nd.start) as u64;
                    } else {
                        for &i in &self.id[nd.start as usize..nd.end as usize] {
                            visit(i, true);
                        }
                    }
                }
                Tri::Maybe => {
                    if nd.left == u32::MAX {
                        for p in nd.start as usize..nd.end as usize {
                            match q.status(&self.lo[p], &self.hi[p]) {
                                Tri::No => {}
                                Tri::Yes => visit(self.id[p], true),
                                Tri::Maybe => visit(self.id[p], false),
                            }
                        }
                    } else {
                        stack.push(nd.right);
                        stack.push(nd.left);
                    }
                }
            }
        }
        whole
    }
}

fn mid(c: Iv) -> f64 {
    if c.lo.is_finite() && c.hi.is_finite() {
        0.5 * (c.lo + c.hi)
    } else {
        0.0
    }
}

fn build(pts: &mut [(u32, [Iv; 6])], offset: usize, nodes: &mut Vec<Node>) -> u32 {
    let mut lo = [f64::INFINITY; 6];
    let mut hi = [f64::NEG_INFINITY; 6];
    for p in pts.iter() {
        for d in 0..6 {
            lo[d] = lo[d].min(p.1[d].lo);
            hi[d] = hi[d].max(p.1[d].hi);
        }
    }
    let me = nodes.len() as u32;
    nodes.push(Node {
        start: offset as u32,
        end: (offset + pts.len()) as u32,
        left: u32::MAX,
        right: u32::MAX,
        lo,
        hi,
    });
    if pts.len() <= LEAF {
        return me;
    }
    let mut best = (0usize, -1.0f64);
    for d in 0..6 {
        let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in pts.iter() {
            let m = mid(p.1[d]);
            a = a.min(m);
            b = b.max(m);
        }
        if b - a > best.1 {
            best = (d, b - a);
        }
    }
    let dim = best.0;
    let h = pts.len() / 2;
    pts.select_nth_unstable_by(h, |x, y| mid(x.1[dim]).total_cmp(&mid(y.1[dim])));
    let (left, right) = pts.split_at_mut(h);
    let l = build(left, offset, nodes);
    let r = build(right, offset + h, nodes);
    nodes[me as usize].left = l;
    nodes[me as usize].right = r;
    me
}
