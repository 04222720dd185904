//! The second-order decision of one combination of at most three fingers, from the
//! criterion directly (docs/theory.md): three contacts with concurrent lines of force
//! (CSU), a pinching pair with normals that span the plane, or form closure. Below the
//! searches, importing none of them; the candidate loop's test.

use crate::enumerate::polygon::combination::admits_form_closure;
use crate::grasp::Grasp;
use crate::kernel::{Approx, Dyadic, Ring, Sign};
use crate::part::{Feature, Polygon};
use super::candidate::{cand, key_of, Src};
use super::geometry::{cross, csu_contacts, dot, pt, seg_cross, sub, Cf, Geometry, Seg};
use super::witness::{cand_grasp, triple_grasp};

/// Exactly: are the two segments antiparallel?
pub(crate) fn antiparallel(p: Seg, q: Seg) -> bool {
    fn eval<R: Ring>(p: Seg, q: Seg) -> Option<bool> {
        let dp = sub(&pt::<R>(p.b), &pt::<R>(p.a));
        let dq = sub(&pt::<R>(q.b), &pt::<R>(q.a));
        if !cross(&dp, &dq).certain_sign()?.is_zero() {
            return Some(false);
        }
        Some(dot(&dp, &dq).certain_sign()? == Sign::Negative)
    }
    eval::<Approx>(p, q).unwrap_or_else(|| eval::<Dyadic>(p, q).expect("exact"))
}

/// Exactly: do two contacts pinch the part (antiparallel normals on one line, squeezing
/// it between them) for some placement?
pub(crate) fn pinch(g: &Geometry<'_>, c1: Cf, c2: Cf) -> bool {
    let (s1, s2) = (g.cf_seg(c1), g.cf_seg(c2));
    if !antiparallel(s1, s2) {
        return false;
    }
    fn eval<R: Ring>(g: &Geometry<'_>, c1: Cf, c2: Cf) -> Option<bool> {
        let (s1, s2) = (g.cf_seg(c1), g.cf_seg(c2));
        let a1 = pt::<R>(s1.a);
        let d1 = sub(&pt::<R>(s1.b), &a1);
        let a2 = pt::<R>(s2.a);
        let d2 = sub(&pt::<R>(s2.b), &a2);
        let pos = |x: R| -> Option<bool> { Some(x.certain_sign()? == Sign::Positive) };
        Some(match (c1, c2) {
            (Cf::Edge(_), Cf::Edge(_)) => {
                let b1 = pt::<R>(s1.b);
                let b2 = pt::<R>(s2.b);
                pos(dot(&d1, &b1).sub(&dot(&d1, &b2)))?
                    && pos(dot(&d1, &a2).sub(&dot(&d1, &a1)))?
                    && pos(cross(&d1, &sub(&a2, &a1)))?
            }
            (Cf::Vc(cv, _), Cf::Edge(_)) | (Cf::Edge(_), Cf::Vc(cv, _)) => {
                let (ae, de, be) = if matches!(c1, Cf::Edge(_)) {
                    (a1, d1, pt::<R>(s1.b))
                } else {
                    (a2, d2, pt::<R>(s2.b))
                };
                let p = pt::<R>(g.vpoint(cv));
                pos(dot(&de, &sub(&p, &ae)))? && pos(dot(&de, &sub(&be, &p)))? && pos(cross(&de, &sub(&p, &ae)))?
            }
            (Cf::Vc(v, _), Cf::Vc(w, _)) => {
                let rel = sub(&pt::<R>(g.vpoint(w)), &pt::<R>(g.vpoint(v)));
                dot(&d1, &rel).certain_sign()?.is_zero() && pos(cross(&d1, &rel))?
            }
        })
    }
    eval::<Approx>(g, c1, c2).unwrap_or_else(|| eval::<Dyadic>(g, c1, c2).expect("exact"))
}

/// Strict sides of the normals of `others` relative to the line of the normal of `u`:
/// (some strictly positive, some strictly negative).
pub(crate) fn sides(u: Seg, others: &[Seg]) -> (bool, bool) {
    let mut s = (false, false);
    for &o in others {
        match seg_cross(u, o) {
            Sign::Positive => s.0 = true,
            Sign::Negative => s.1 = true,
            Sign::Zero => {}
        }
    }
    s
}

/// Does a three-finger candidate contain an admitted pair?
pub(crate) fn redundant_triple(fs: &[Feature], l65: &std::collections::HashSet<(usize, usize)>, vv: &std::collections::HashSet<(usize, usize)>) -> bool {
    for i in 0..fs.len() {
        for j in i + 1..fs.len() {
            match (fs[i], fs[j]) {
                (Feature::Edge(e), Feature::Vertex(v)) | (Feature::Vertex(v), Feature::Edge(e)) => {
                    if l65.contains(&(v, e)) {
                        return true;
                    }
                }
                (Feature::Vertex(v), Feature::Vertex(w)) => {
                    if v == w || vv.contains(&(v.min(w), v.max(w))) {
                        return true;
                    }
                }
                _ => {}
            }
        }
    }
    false
}

/// How a multiset of features (validated, at most three fingers) can hold the part to
/// second order, decided directly from the criterion (see docs/theory.md): some three
/// contacts with concurrent lines of force (CSU), or a pinching pair of contacts with
/// normals that span the plane, or form closure. `None` when it cannot. The
/// brute-force baseline of the searches; [`Src::Form`] with `u32::MAX` asks for the
/// form-closure witness.
pub(crate) fn admits_combo(g: &Geometry<'_>, fs: &[Feature]) -> Option<Src> {
    let mut cs: Vec<(usize, Cf)> = Vec::new(); // (finger, contact)
    for (i, f) in fs.iter().enumerate() {
        match *f {
            Feature::Edge(e) => cs.push((i, Cf::Edge(e))),
            Feature::Vertex(v) => {
                let cv = g.verts.iter().position(|t| t.0 == v)?;
                for c in g.contacts(cv) {
                    cs.push((i, c));
                }
            }
        }
    }
    if fs.len() >= 2 && admits_form_closure(g.part, fs) {
        return Some(Src::Form(u32::MAX));
    }
    // Concurrent normals: three contacts of distinct fingers, or both of a vertex and one
    // more.
    for x in 0..cs.len() {
        for y in x + 1..cs.len() {
            for z in y + 1..cs.len() {
                let (fx, fy, fz) = (cs[x].0, cs[y].0, cs[z].0);
                let distinct = fx != fy && fy != fz && fx != fz;
                let vertex_pair = (fx == fy && fy != fz && matches!(cs[x].1, Cf::Vc(..)))
                    || (fy == fz && fx != fy && matches!(cs[y].1, Cf::Vc(..)))
                    || (fx == fz && fx != fy && matches!(cs[x].1, Cf::Vc(..)));
                if (distinct || vertex_pair) && csu_contacts(g, [cs[x].1, cs[y].1, cs[z].1]) {
                    return Some(Src::Csu([key_of(cs[x].1), key_of(cs[y].1), key_of(cs[z].1)]));
                }
            }
        }
    }
    // A pinch, with normals on both sides of its line.
    let all: Vec<Seg> = cs.iter().map(|c| g.cf_seg(c.1)).collect();
    for x in 0..cs.len() {
        for y in x + 1..cs.len() {
            if cs[x].0 != cs[y].0 && pinch(g, cs[x].1, cs[y].1) {
                let (p, q) = sides(g.cf_seg(cs[x].1), &all);
                if p && q {
                    return Some(Src::Pinch(key_of(cs[x].1), key_of(cs[y].1)));
                }
            }
        }
    }
    None
}

/// Exactly: does the multiset of features (validated, at most three fingers) admit a
/// placement that immobilizes the part to second order? `None` for more than three
/// fingers.
pub fn admits_second_order(part: &Polygon, features: &[Feature]) -> Option<bool> {
    if features.len() > 3 {
        return None;
    }
    let g = Geometry::new(part);
    Some(admits_combo(&g, features).is_some())
}

/// A second-order witness (with where its normals meet) for a combination of at most
/// three fingers that admits one.
pub fn second_order_witness(part: &Polygon, features: &[Feature]) -> Option<Grasp> {
    if features.len() > 3 {
        return None;
    }
    let g = Geometry::new(part);
    let src = admits_combo(&g, features)?;
    let mut fs = features.to_vec();
    fs.sort_unstable();
    if let [Feature::Edge(a), Feature::Edge(b), Feature::Edge(c)] = fs[..] {
        if a != b && b != c {
            return Some(triple_grasp(&g, [a, b, c], true));
        }
    }
    Some(cand_grasp(&g, &cand(&fs, src), &[], true))
}
