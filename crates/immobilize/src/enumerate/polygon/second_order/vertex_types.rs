//! Beyond the thesis: every other combination of two or three frictionless fingers with a
//! concave vertex (two vertices, a vertex with two edges, two vertices with an edge,
//! three vertices), found by angular ranges, and the candidate loop that decides each.

use rayon::prelude::*;

use crate::kernel::{Approx, Dyadic, Ring, Sign};
use crate::part::{Feature, Finger};
use crate::search::kd_tree::Iv;
use super::candidate::{cand, key_of, Cand, Src};
use super::decide::{admits_combo, antiparallel, pinch, redundant_triple, sides};
use super::geometry::{csu_contacts, div, dot, pt, seg_cross, sub, Cf, Geometry, Seg};
use super::pairs::{seg_upper, Angles};
use super::triples::triples_of;

/// Exactly: is `p` on the line of force of the vertex contact `c` (its edge's normal line
/// through its vertex)?
fn on_line(g: &Geometry<'_>, p: [f64; 2], c: Cf) -> bool {
    let Cf::Vc(cv, _) = c else { return false };
    let sg = g.cf_seg(c);
    let w = g.vpoint(cv);
    fn eval<R: Ring>(sg: Seg, w: [f64; 2], p: [f64; 2]) -> R {
        let d = sub(&pt::<R>(sg.b), &pt::<R>(sg.a));
        dot(&d, &sub(&pt::<R>(p), &pt::<R>(w)))
    }
    eval::<Approx>(sg, w, p).certain_sign().unwrap_or_else(|| eval::<Dyadic>(sg, w, p).sign()).is_zero()
}

fn feature_of(g: &Geometry<'_>, c: Cf) -> Feature {
    match c {
        Cf::Edge(e) => Feature::Edge(e),
        Cf::Vc(cv, _) => Feature::Vertex(g.verts[cv].0),
    }
}

/// The admitted pairs and the candidate triples that contain a concave vertex.
pub(crate) struct VertexTypes {
    /// Minimal two-vertex combinations (sorted vertex indices) with their source.
    pub(crate) pairs: Vec<Cand>,
    /// Candidate three-finger combinations with a vertex (not yet filtered for
    /// minimality, possibly repeated).
    pub(crate) triples: Vec<Cand>,
}

pub(crate) fn vertex_types(g: &Geometry<'_>, ang: &Angles, form: &[(Vec<Feature>, Vec<Finger>)]) -> VertexTypes {
    let n = g.segs.len();
    let m = g.verts.len();
    let segs_of = |cv: usize| {
        let (_, a, b) = g.verts[cv];
        [g.segs[a], g.segs[b]]
    };
    // Two vertices: concurrent normals (a line of one vertex through the other), pinches.
    let per_v: Vec<(Vec<Cand>, Vec<(Cf, Cf)>)> = (0..m)
        .into_par_iter()
        .map(|v| {
            let mut pairs = Vec::new();
            let mut pinches = Vec::new();
            let pv = g.vpoint(v);
            for w in v + 1..m {
                let pw = g.vpoint(w);
                let mut found = false;
                for (x, y, p) in [(v, w, pv), (w, v, pw)] {
                    for z in g.contacts(y) {
                        if !found && on_line(g, p, z) {
                            let [c1, c2] = g.contacts(x);
                            if csu_contacts(g, [c1, c2, z]) {
                                let k = [key_of(c1), key_of(c2), key_of(z)];
                                pairs.push(cand(
                                    &[Feature::Vertex(g.verts[v].0), Feature::Vertex(g.verts[w].0)],
                                    Src::Csu(k),
                                ));
                                found = true;
                            }
                        }
                    }
                }
                for c1 in g.contacts(v) {
                    for c2 in g.contacts(w) {
                        if pinch(g, c1, c2) {
                            let all = [segs_of(v), segs_of(w)].concat();
                            let (p, q) = sides(g.cf_seg(c1), &all);
                            if p && q {
                                if !found {
                                    pairs.push(cand(
                                        &[Feature::Vertex(g.verts[v].0), Feature::Vertex(g.verts[w].0)],
                                        Src::Pinch(key_of(c1), key_of(c2)),
                                    ));
                                    found = true;
                                }
                            } else {
                                pinches.push((c1, c2));
                            }
                        }
                    }
                }
            }
            (pairs, pinches)
        })
        .collect();
    let mut pairs: Vec<Cand> = Vec::new();
    let mut vv_pinches: Vec<(Cf, Cf)> = Vec::new();
    for (p, q) in per_v {
        pairs.extend(p);
        vv_pinches.extend(q);
    }
    for (i, (fs, _)) in form.iter().enumerate() {
        if fs.len() == 2 {
            pairs.push(cand(fs, Src::Form(i as u32)));
        }
    }
    pairs.sort();
    pairs.dedup_by(|a, b| a.features() == b.features());

    // Three fingers with a vertex.
    let mut triples: Vec<Cand> = Vec::new();
    // The vertex contacts sorted by the angle of their normals, and their vertices.
    let cowner: Vec<usize> = (0..m).flat_map(|v| [v, v]).collect();
    let cang = Angles::of((0..m).flat_map(segs_of).collect());
    // (1) concurrent normals of a vertex contact and two more contacts (not all three
    // vertex contacts): the dominance search from each vertex contact.
    let found: Vec<Vec<Cand>> = (0..m)
        .into_par_iter()
        .map(|v| {
            let mut out = Vec::new();
            let mut others: Vec<Cf> = (0..n).map(Cf::Edge).collect();
            for w in v + 1..m {
                others.extend(g.contacts(w));
            }
            for base in g.contacts(v) {
                let (_, prs) = triples_of(g, base, &others, false);
                for (i, j) in prs {
                    let (c1, c2) = (others[i as usize], others[j as usize]);
                    if matches!((c1, c2), (Cf::Vc(..), Cf::Vc(..))) {
                        continue;
                    }
                    let fs = [feature_of(g, base), feature_of(g, c1), feature_of(g, c2)];
                    out.push(cand(&fs, Src::Csu([key_of(base), key_of(c1), key_of(c2)])));
                }
            }
            // (2) three vertex contacts, one per vertex, concurrent: crossings along the
            // base contact's line, grouped where their intervals overlap.
            let pv = pt::<Approx>(g.vpoint(v));
            for base in g.contacts(v) {
                let sb = g.cf_seg(base);
                let db = sub(&pt::<Approx>(sb.b), &pt::<Approx>(sb.a));
                let mb = [db[1].neg(), db[0]];
                let mut cr: Vec<(Iv, Cf)> = Vec::new();
                for w in v + 1..m {
                    let pw = pt::<Approx>(g.vpoint(w));
                    for c in g.contacts(w) {
                        let s = g.cf_seg(c);
                        let d = sub(&pt::<Approx>(s.b), &pt::<Approx>(s.a));
                        let k = dot(&d, &mb);
                        if k.sign() == Some(Sign::Zero) {
                            continue;
                        }
                        cr.push((div(dot(&d, &sub(&pw, &pv)), k), c));
                    }
                }
                cr.sort_by(|a, b| a.0.lo.total_cmp(&b.0.lo));
                let mut i = 0;
                while i < cr.len() {
                    let mut hi = cr[i].0.hi;
                    let mut j = i + 1;
                    while j < cr.len() && cr[j].0.lo <= hi {
                        hi = hi.max(cr[j].0.hi);
                        j += 1;
                    }
                    // Only contacts on opposite sides of the base normal can span with it.
                    let (mut plus, mut minus) = (Vec::new(), Vec::new());
                    for x in i..j {
                        match seg_cross(sb, g.cf_seg(cr[x].1)) {
                            Sign::Positive => plus.push(x),
                            Sign::Negative => minus.push(x),
                            Sign::Zero => {}
                        }
                    }
                    // ... and then only pairs with n1 x n2 > 0 (the three normals span).
                    let mang = Angles::of(minus.iter().map(|&y| g.cf_seg(cr[y].1)).collect());
                    for &x in &plus {
                        for y in mang.half_turn(g, g.cf_seg(cr[x].1), Sign::Positive).map(|k| minus[k]) {
                            let (c1, c2) = (cr[x].1, cr[y].1);
                            let (Cf::Vc(w1, _), Cf::Vc(w2, _)) = (c1, c2) else { continue };
                            if w1 != w2 && csu_contacts(g, [base, c1, c2]) {
                                let fs = [feature_of(g, base), feature_of(g, c1), feature_of(g, c2)];
                                out.push(cand(&fs, Src::Csu([key_of(base), key_of(c1), key_of(c2)])));
                            }
                        }
                    }
                    i = j;
                }
            }
            out
        })
        .collect();
    for f in found {
        triples.extend(f);
    }
    // (3) two antiparallel edges pinching, a vertex whose normals straddle their line.
    let mut class_start = vec![0usize];
    for p in 1..n {
        let (i, j) = (ang.order[p - 1], ang.order[p]);
        if ang.upper[i] != ang.upper[j] || !seg_cross(g.segs[i], g.segs[j]).is_zero() {
            class_start.push(p);
        }
    }
    class_start.push(n);
    let rev = |s: Seg| Seg { a: s.b, b: s.a };
    for c in 0..class_start.len() - 1 {
        let first = ang.order[class_start[c]];
        let r = rev(g.segs[first]);
        let pos = ang.position(g, r, seg_upper(r), false);
        if pos >= n || !antiparallel(g.segs[first], g.segs[ang.order[pos]]) {
            continue;
        }
        let d = class_start.partition_point(|&x| x <= pos) - 1;
        if d <= c {
            continue; // each pair of classes once
        }
        let straddling: Vec<usize> = (0..m)
            .filter(|&v| {
                let (p, q) = sides(g.segs[first], &segs_of(v));
                p && q
            })
            .collect();
        if straddling.is_empty() {
            continue;
        }
        for &e1 in &ang.order[class_start[c]..class_start[c + 1]] {
            for &e2 in &ang.order[class_start[d]..class_start[d + 1]] {
                if pinch(g, Cf::Edge(e1), Cf::Edge(e2)) {
                    for &v in &straddling {
                        let fs = [Feature::Edge(e1), Feature::Edge(e2), Feature::Vertex(g.verts[v].0)];
                        triples.push(cand(&fs, Src::Pinch(key_of(Cf::Edge(e1)), key_of(Cf::Edge(e2)))));
                    }
                }
            }
        }
    }
    // (4) a vertex contact pinching with an edge, and a third finger on the other side.
    let ve: Vec<Vec<Cand>> = (0..m)
        .into_par_iter()
        .map(|v| {
            let mut out = Vec::new();
            let [ca, cb] = g.contacts(v);
            for (c, other) in [(ca, cb), (cb, ca)] {
                let sc = g.cf_seg(c);
                let so = g.cf_seg(other);
                let r = rev(sc);
                let lo = ang.position(g, r, seg_upper(r), false);
                let hi = ang.position(g, r, seg_upper(r), true);
                let want = seg_cross(sc, so).flip();
                for &e in &ang.order[lo..hi] {
                    if !pinch(g, c, Cf::Edge(e)) {
                        continue;
                    }
                    let src = Src::Pinch(key_of(c), key_of(Cf::Edge(e)));
                    for e2 in ang.half_turn(g, sc, want) {
                        let fs = [Feature::Vertex(g.verts[v].0), Feature::Edge(e), Feature::Edge(e2)];
                        out.push(cand(&fs, src));
                    }
                    let mut last = usize::MAX;
                    let mut ws: Vec<usize> = cang.half_turn(g, sc, want).map(|k| cowner[k]).collect();
                    ws.sort_unstable();
                    for w in ws {
                        if w != v && w != last {
                            let fs = [Feature::Vertex(g.verts[v].0), Feature::Vertex(g.verts[w].0), Feature::Edge(e)];
                            out.push(cand(&fs, src));
                        }
                        last = w;
                    }
                }
            }
            out
        })
        .collect();
    for f in ve {
        triples.extend(f);
    }
    // (5) two vertex contacts pinching whose other normals lie on one side: a third finger
    // with a normal on the other side.
    for &(c1, c2) in &vv_pinches {
        let (Cf::Vc(v, _), Cf::Vc(w, _)) = (c1, c2) else { continue };
        let sc = g.cf_seg(c1);
        let all = [segs_of(v), segs_of(w)].concat();
        let (p, _) = sides(sc, &all);
        let want = if p { Sign::Negative } else { Sign::Positive };
        let (fv, fw) = (Feature::Vertex(g.verts[v].0), Feature::Vertex(g.verts[w].0));
        let src = Src::Pinch(key_of(c1), key_of(c2));
        for e in ang.half_turn(g, sc, want) {
            triples.push(cand(&[fv, fw, Feature::Edge(e)], src));
        }
        let mut zs: Vec<usize> = cang.half_turn(g, sc, want).map(|k| cowner[k]).collect();
        zs.sort_unstable();
        zs.dedup();
        for z in zs {
            if z != v && z != w {
                triples.push(cand(&[fv, fw, Feature::Vertex(g.verts[z].0)], src));
            }
        }
    }
    // (6) form closure with three fingers.
    for (i, (fs, _)) in form.iter().enumerate() {
        if fs.len() == 3 {
            triples.push(cand(fs, Src::Form(i as u32)));
        }
    }
    VertexTypes { pairs, triples }
}

/// The candidate loop: every multiset of two or three fingers with a concave vertex,
/// decided by [`admits_combo`]; pairs, then the triples without an admitted pair.
pub(crate) fn vertex_types_loop(g: &Geometry<'_>, max_fingers: usize) -> (Vec<Cand>, Vec<Cand>, Vec<Cand>) {
    let n = g.segs.len();
    let m = g.verts.len();
    let vx = |cv: usize| Feature::Vertex(g.verts[cv].0);
    let mut ve = Vec::new();
    let mut vv = Vec::new();
    for v in 0..m {
        for e in 0..n {
            let fs = vec![Feature::Edge(e), vx(v)];
            if let Some(src) = admits_combo(g, &fs) {
                ve.push(cand(&fs, src));
            }
        }
        for w in v + 1..m {
            let fs = vec![vx(v), vx(w)];
            if let Some(src) = admits_combo(g, &fs) {
                vv.push(cand(&fs, src));
            }
        }
    }
    let l65: std::collections::HashSet<(usize, usize)> = ve
        .iter()
        .map(|c| match (c.f[0], c.f[1]) {
            (Feature::Edge(e), Feature::Vertex(v)) => (v, e),
            _ => unreachable!("an edge and a vertex"),
        })
        .collect();
    let pairs: std::collections::HashSet<(usize, usize)> = vv
        .iter()
        .map(|c| match (c.f[0], c.f[1]) {
            (Feature::Vertex(v), Feature::Vertex(w)) => (v.min(w), v.max(w)),
            _ => unreachable!("two vertices"),
        })
        .collect();
    let mut tr = Vec::new();
    if max_fingers >= 3 {
        let mut cands: Vec<Vec<Feature>> = Vec::new();
        for v in 0..m {
            for e1 in 0..n {
                for e2 in e1..n {
                    cands.push(vec![Feature::Edge(e1), Feature::Edge(e2), vx(v)]);
                }
            }
            for w in v + 1..m {
                for e in 0..n {
                    cands.push(vec![Feature::Edge(e), vx(v), vx(w)]);
                }
                for z in w + 1..m {
                    cands.push(vec![vx(v), vx(w), vx(z)]);
                }
            }
        }
        tr = cands
            .into_par_iter()
            .filter(|fs| !redundant_triple(fs, &l65, &pairs))
            .filter_map(|fs| admits_combo(g, &fs).map(|src| cand(&fs, src)))
            .collect();
    }
    (ve, vv, tr)
}
