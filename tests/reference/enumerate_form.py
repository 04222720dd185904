"""Brute-force reference for issue 3: every minimal form-closure multiset of features.

A *feature* of a polygon is an edge ``e<i>`` (from vertex i to vertex i+1 in file order)
or a concave vertex ``v<i>`` (FORMATS.md). A *multiset* of at most four features carries
one frictionless point finger per entry: an edge may carry two fingers (at different t),
a vertex one. The reference decides every candidate multiset on its own, exactly, and
enumerates the minimal ones (no proper sub-multiset admits form closure).

What "admits form closure" means
--------------------------------
Some placement (each edge finger strictly inside its edge, 0 < t < 1; two fingers on one
edge at their own t) for which the finger wrenches positively span R^3 (thesis Theorem
2.2). Wrenches are ``(n, p x n)`` with the unnormalised inward normal n (positive scaling
never changes positive span).

The decision, kept linear (REFERENCE-NOTES.md)
----------------------------------------------
An edge finger at ``p = a + t d`` with weight l contributes
``l (n, a x n) + l t (0, 0, d x n) = u1 w(1) + u2 w(0)`` with ``u1 = l t``,
``u2 = l (1 - t)``, where ``w(0) = (n, a x n)`` and ``w(1) = (n, b x n)`` are the wrenches
at the two endpoints a, b of the edge. So 0 < t < 1 and l > 0 is exactly u1, u2 > 0, and
``t = u1 / (u1 + u2)``. A vertex finger contributes its two fixed wrenches (the normals of
its two edges at the vertex) with positive weights. With A the 3 x N matrix of these
endpoint / vertex generators (one pair of columns per finger, duplicates kept) let

    L = {u : A u = 0}        (linear subspace)
    F = {u in L : u > 0}     (the strictly positive equilibria)

A placement is in form closure iff its wrenches have rank 3 and a strictly positive
combination summing to 0; so the multiset admits form closure iff F contains a point u
at which the *realised* wrenches ``u1_j w_j(1) + u2_j w_j(0)`` (one per edge finger,
scaled by l_j > 0) together with the fixed vertex wrenches have rank 3.

Step 1 (is F empty?). One exact LP on the columns of A: maximise a common slack s with
``A u = 0``, ``u >= s``, ``sum u <= 1`` (``exact_lp._maximize_int``, integer simplex with
Bland's rule; the optimal u is re-verified exactly). F is empty iff s* = 0 (any u in F,
scaled down, is feasible with s = min u > 0). The self-test cross-checks every such "no"
with the dual certificate of ``exact_lp.separating_direction``.

Step 2 (the rank trap). The optimum u* is strictly positive, so u* is in F; if its rank
is 3 we are done. But at u* all lines of force may be concurrent (on a square the
symmetric optimum puts every finger at t = 1/2: all normals meet at the centre, rank 2)
though other points of F have rank 3. The rank-deficient set is algebraic: every 3 x 3
minor of the realised matrix M(u) is a polynomial of degree <= 3 in u (each edge row is
linear in u, vertex rows are constant). And F, if non-empty, is an *open* subset of L
(strict inequalities only). A polynomial vanishing on a non-empty open subset of L
vanishes on all of L. Hence

    some point of F has rank 3   <=>   rank M(u) = 3 for some u in L (anywhere in L).

To decide the right-hand side exactly, take a basis B (r columns) of L and test the
points ``u = B y`` for y in the principal lattice of order 3,
``{y in Z^r : y >= 0, sum y <= 3}``. This lattice is unisolvent for polynomials of degree
<= 3 in r variables, so a minor that vanishes on all of it vanishes on L. Therefore:

* no lattice point has rank 3  =>  every minor vanishes identically on L  =>  no
  placement in F has rank 3: the answer is False, with proof (reason ``"concurrent"``).
* some lattice point u0 has rank 3, say minor p(u0) != 0  =>  on the segment
  ``u(tau) = u* + tau (u0 - u*)`` the polynomial ``p(u(tau))`` has degree <= 3 and is not
  zero at tau = 1, so it has at most 3 roots. Choose delta > 0 with u(tau) > 0 for
  0 < tau <= delta (exact ratio test); among tau in {delta, delta/2, delta/3, delta/4}
  at least one gives rank 3, and that u(tau) lies in F: an exact witness.

When can the whole of F be rank-deficient while F is not empty? Only when every
placement in F has all lines of force through one point (rank 2; parallel lines count,
meeting at infinity). One edge finger's line moves when t moves, so this needs the
equilibrium itself to pin the placements to a lower-dimensional set, or all force
directions parallel (e.g. two fingers on each of two opposite parallel edges: four
vertical lines, equilibrium exists, rank 2 for every t). The proof above covers every
such case without having to list them. (Across the test population every such case
was already rejected by the normals test of step 0; with that test switched off the
lattice proof answers them, which the self-test exercises.)

Step 0 (pruning, each a proof; ``stats`` counts which step decided). Positive span of
R^3 needs at least 4 generators (#edge fingers + 2 #vertex fingers >= 4). The force
parts (normals) of a positively spanning set positively span R^2 (linear projection),
and normals do not depend on t: an exact integer half-plane test rejects the rest. No
floating point is used anywhere.

Witnesses and independent checks
--------------------------------
A witness gives the exact t (a ``Fraction``) of every edge finger, in multiset order.
``verify_witness`` rebuilds the wrenches from the original float coordinates with
``wrenches.ExactPolygon`` (torque about the file's origin, no translation or scaling)
and decides positive span with ``exact_lp.positively_spans`` (a different LP set-up):
it shares nothing with the decision above except the simplex core.

Multiplicity limits
-------------------
* Three fingers on one straight edge never help: their wrenches w(t1), w(t2), w(t3)
  lie on one segment (w is affine in t), so the middle one is a positive combination of
  the outer two and the positive hull, hence positive spanning, is unchanged without it.
  A multiset with an edge three times admits form closure iff the one with that edge
  twice does, and is never minimal. ``admits_form_closure`` rejects it (assertion);
  ``enumerate_form`` never generates it, also not with ``include_redundant``.
* Two fingers at one vertex give the same two wrenches twice: rejected likewise.

Minimality
----------
Adding fingers never destroys form closure (the extra wrenches only enlarge the positive
hull). So a form-closure multiset is *redundant* iff one of its sub-multisets with one
finger fewer admits form closure, and minimal otherwise. Sub-multisets are taken as
multisets: (e0, e0, e1, e2) has the sub-multisets (e0, e1, e2), (e0, e0, e2) and
(e0, e0, e1). Replacing a vertex finger by a finger on an incident edge is *not* a
sub-multiset (thesis 3.2.3 footnote 3, 3.2.4 case 1): such triples stay minimal.

Multisets are returned as tuples of feature names in canonical order: edges before
vertices, each by numeric index (``("e2", "e10", "v3")``), see ``canonical``.
"""

from __future__ import annotations

import itertools
import math
import re
from collections import Counter
from fractions import Fraction
from typing import Iterable, Sequence

from .exact_lp import OPTIMAL, _maximize_int, _rank_int, _row_echelon, positively_spans
from .wrenches import ExactPolygon, cross

__all__ = [
    "FormReference",
    "features",
    "canonical",
    "admits_form_closure",
    "enumerate_form",
    "verify_witness",
    "witness_fingers",
    "combination_type",
    "to_record",
]

_FEATURE = re.compile(r"^([ev])(\d+)$")


def _parse(name: str) -> tuple[str, int]:
    m = _FEATURE.match(name)
    if not m:
        raise ValueError(f"bad feature name {name!r}")
    return m.group(1), int(m.group(2))


def _key(name: str):
    kind, i = _parse(name)
    return (kind != "e", i)


def canonical(multiset: Iterable[str]) -> tuple[str, ...]:
    """The multiset as a tuple in canonical order: edges, then vertices, by index."""
    return tuple(sorted(multiset, key=_key))


def combination_type(multiset: Iterable[str]) -> str:
    """A short name of the combination type, e.g. ``"2v+1e"`` or ``"4e(2 on one)"``."""
    ms = list(multiset)
    ne = sum(1 for f in ms if f[0] == "e")
    nv = len(ms) - ne
    parts = []
    if nv:
        parts.append(f"{nv}v")
    if ne:
        parts.append(f"{ne}e")
    s = "+".join(parts)
    doubled = sum(1 for f, c in Counter(ms).items() if f[0] == "e" and c == 2)
    if doubled:
        s += f"({doubled}x2)"
    return s


def _primitive_int(vec) -> tuple[int, ...]:
    g = 0
    for x in vec:
        g = math.gcd(g, x)
    return tuple(x // g for x in vec) if g else tuple(vec)


class FormReference:
    """Exact data of one polygon: integer endpoint and vertex wrenches per feature.

    The part is translated (by its vertex 0) and scaled (by the common denominator of
    the translated coordinates) to integer coordinates. Translation and positive scaling
    change wrenches by an invertible linear map times a positive factor, so positive
    span is unchanged, and t (a ratio of lengths along an edge) is unchanged too.
    """

    def __init__(self, vertices: Sequence[Sequence[float]]):
        self.vertices = [(float(x), float(y)) for x, y in vertices]
        self.EP = ExactPolygon(self.vertices)
        EP = self.EP
        n = self.n = EP.n
        ox, oy = EP.v[0]
        rel = [(x - ox, y - oy) for x, y in EP.v]
        den = 1
        for x, y in rel:
            den = math.lcm(den, x.denominator, y.denominator)
        V = [(int(x * den), int(y * den)) for x, y in rel]
        assert all(Fraction(a, den) == b for (a, _), (b, _) in zip(V, rel))
        sgn = 1 if EP.ccw else -1
        self.normal = []
        self.w0, self.w1 = [], []
        for i in range(n):
            a, b = V[i], V[(i + 1) % n]
            d = (b[0] - a[0], b[1] - a[1])
            nn = (-d[1], d[0]) if sgn > 0 else (d[1], -d[0])
            w0 = (nn[0], nn[1], cross(a, nn))
            w1 = (nn[0], nn[1], cross(b, nn))
            g = 0
            for x in w0 + w1:
                g = math.gcd(g, x)
            self.normal.append(_primitive_int(nn))
            self.w0.append(tuple(x // g for x in w0))
            self.w1.append(tuple(x // g for x in w1))
        self.concave = EP.concave_vertices()
        self.vertex_w = {}
        for i in self.concave:
            p = V[i]
            ws = []
            for e in ((i - 1) % n, i):
                nn = self.normal[e]
                ws.append(_primitive_int((nn[0], nn[1], cross(p, nn))))
            self.vertex_w[i] = ws
        # feature ids: edge i -> i, concave vertex i -> n + i (ints sort canonically)
        self.feature_ids = list(range(n)) + [n + i for i in self.concave]
        self.stats = Counter()

    # -- names ---------------------------------------------------------------------

    def name(self, fid: int) -> str:
        return f"e{fid}" if fid < self.n else f"v{fid - self.n}"

    def fid(self, name: str) -> int:
        kind, i = _parse(name)
        if kind == "e":
            if not 0 <= i < self.n:
                raise ValueError(f"no edge {name}")
            return i
        if i not in self.vertex_w:
            raise ValueError(f"{name} is not a concave vertex")
        return self.n + i

    def features(self) -> list[str]:
        return [self.name(f) for f in self.feature_ids]

    # -- the exact decision --------------------------------------------------------

    def _normals(self, fids):
        out = []
        for f in fids:
            if f < self.n:
                out.append(self.normal[f])
            else:
                v = f - self.n
                out.append(self.normal[(v - 1) % self.n])
                out.append(self.normal[v])
        return out

    @staticmethod
    def _normals_span_plane(N) -> bool:
        """Exact: the 2-D vectors N positively span R^2 (lie in no closed half-plane).

        If they lie in a closed half-plane, turn its boundary until it meets one of them,
        g: then every h has cross(g, h) >= 0 (or every h has <= 0). Conversely such a g
        bounds a closed half-plane containing all of N.
        """
        for g in N:
            pos = neg = False
            for h in N:
                c = g[0] * h[1] - g[1] * h[0]
                if c > 0:
                    pos = True
                elif c < 0:
                    neg = True
            if not (pos and neg):
                return False
        return True

    def _columns(self, edges, verts):
        cols = []
        for e in edges:
            cols.append(self.w1[e])
            cols.append(self.w0[e])
        for v in verts:
            cols.extend(self.vertex_w[v])
        return cols

    @staticmethod
    def _positive_dependency(cols):
        """Integer u > 0 with sum u_g g = 0 (max common slack, verified), or None."""
        m = len(cols)
        eq = [[sum(g[k] for g in cols)] + [g[k] for g in cols] + [0] for k in range(3)]
        ub = [[m] + [1] * m + [1]]
        status, x, D, _ = _maximize_int([1] + [0] * m, eq, ub)
        assert status == OPTIMAL
        s = x[0]
        if s <= 0:
            return None
        u = [s + y for y in x[1:]]
        g = 0
        for v in u:
            g = math.gcd(g, v)
        u = [v // g for v in u]
        assert all(v > 0 for v in u)
        for k in range(3):
            assert sum(v * c[k] for v, c in zip(u, cols)) == 0
        return u

    def _realised(self, u, edges, verts):
        rows = []
        for j, e in enumerate(edges):
            u1, u2 = u[2 * j], u[2 * j + 1]
            a, b = self.w1[e], self.w0[e]
            rows.append(tuple(u1 * x + u2 * y for x, y in zip(a, b)))
        for v in verts:
            rows.extend(self.vertex_w[v])
        return rows

    def _rank_at(self, u, edges, verts) -> int:
        return _rank_int(self._realised(u, edges, verts))

    @staticmethod
    def _null_basis(cols):
        """Integer basis (as columns u) of {u : sum u_g g = 0}."""
        m = len(cols)
        rows = [[c[k] for c in cols] for k in range(3)]
        R, piv = _row_echelon(rows)
        free = [j for j in range(m) if j not in piv]
        basis = []
        for f in free:
            u = [Fraction(0)] * m
            u[f] = Fraction(1)
            for row, pc in zip(R, piv):
                u[pc] = -row[f]
            den = 1
            for x in u:
                den = math.lcm(den, x.denominator)
            basis.append([int(x * den) for x in u])
        return basis

    @staticmethod
    def _lattice(r, order=3):
        """The principal lattice {y in Z^r : y >= 0, sum y <= order}."""
        for total in range(order + 1):
            for combo in itertools.combinations_with_replacement(range(r), total):
                y = [0] * r
                for i in combo:
                    y[i] += 1
                yield y

    def _rank_trap(self, ustar, cols, edges, verts):
        """A point of F with rank 3 near u*, or None when no point of F has rank 3."""
        basis = self._null_basis(cols)
        m = len(cols)
        u0 = None
        for y in self._lattice(len(basis)):
            cand = [sum(yk * b[i] for yk, b in zip(y, basis)) for i in range(m)]
            if self._rank_at(cand, edges, verts) == 3:
                u0 = cand
                break
        if u0 is None:
            return None
        # u(tau) = u* + tau (u0 - u*) stays > 0 for tau < limit; take delta = limit / 2
        us = [Fraction(v) for v in ustar]
        diff = [a - b for a, b in zip(u0, us)]
        limit = Fraction(1)
        for a, dlt in zip(us, diff):
            if dlt < 0:
                limit = min(limit, a / -dlt)
        delta = limit / 2
        for k in (1, 2, 3, 4):
            tau = delta / k
            u = [a + tau * dlt for a, dlt in zip(us, diff)]
            den = 1
            for x in u:
                den = math.lcm(den, x.denominator)
            ui = [int(x * den) for x in u]
            assert all(x > 0 for x in ui)
            for c in range(3):
                assert sum(x * col[c] for x, col in zip(ui, cols)) == 0
            if self._rank_at(ui, edges, verts) == 3:
                return ui
        raise AssertionError("a cubic with four roots: the rank argument is broken")

    def _check_multiplicity(self, fids):
        for f, c in Counter(fids).items():
            if f < self.n:
                assert c <= 2, (
                    f"e{f} carries {c} fingers: a third finger on one straight edge "
                    "never helps (its wrench lies between the other two)")
            else:
                assert c == 1, f"v{f - self.n} carries {c} fingers: a vertex takes one"

    def decide(self, fids, prune=True):
        """(admits form closure, witness t list per edge finger or None, reason).

        ``fids`` is a canonical tuple of feature ids. Reasons for False:
        ``"generators"`` (< 4 wrenches), ``"normals"`` (force directions do not
        positively span the plane), ``"no-equilibrium"`` (LP optimum 0),
        ``"concurrent"`` (equilibria exist but every one has rank 2, by the lattice
        proof). ``prune=False`` skips the normals test (for self-tests).
        """
        self._check_multiplicity(fids)
        edges = [f for f in fids if f < self.n]
        verts = [f - self.n for f in fids if f >= self.n]
        self.stats["decide"] += 1
        if len(edges) + 2 * len(verts) < 4:
            self.stats["generators"] += 1
            return False, None, "generators"
        if prune and not self._normals_span_plane(self._normals(fids)):
            self.stats["normals"] += 1
            return False, None, "normals"
        cols = self._columns(edges, verts)
        self.stats["lp"] += 1
        u = self._positive_dependency(cols)
        if u is None:
            self.stats["no-equilibrium"] += 1
            return False, None, "no-equilibrium"
        if self._rank_at(u, edges, verts) != 3:
            self.stats["trap"] += 1
            u = self._rank_trap(u, cols, edges, verts)
            if u is None:
                self.stats["concurrent"] += 1
                return False, None, "concurrent"
            self.stats["trap-escaped"] += 1
        ts = [Fraction(u[2 * j], u[2 * j] + u[2 * j + 1]) for j in range(len(edges))]
        self.stats["yes"] += 1
        return True, ts, "form-closure"

    # -- public-facing helpers ----------------------------------------------------

    def witness(self, fids, ts):
        """Witness tuple ((name, t or None), ...) in multiset order."""
        out, k = [], 0
        for f in fids:
            if f < self.n:
                out.append((self.name(f), ts[k]))
                k += 1
            else:
                out.append((self.name(f), None))
        return tuple(out)

    def admits_form_closure(self, multiset, verify=True, prune=True):
        fids = tuple(sorted(self.fid(x) for x in multiset))
        ok, ts, _ = self.decide(fids, prune=prune)
        if not ok:
            return False, None
        w = self.witness(fids, ts)
        if verify:
            assert verify_witness(self.EP, w), (multiset, w)
        return True, w

    def multisets(self, k):
        """Canonical multisets of k features (edges at most twice, vertices once)."""
        n = self.n
        for combo in itertools.combinations_with_replacement(self.feature_ids, k):
            ok = True
            for a, b, c in zip(combo, combo[1:], combo[2:]):
                if a == c:  # sorted: three equal in a row
                    ok = False
                    break
            if ok:
                for a, b in zip(combo, combo[1:]):
                    if a == b and a >= n:
                        ok = False
                        break
            if ok:
                yield combo

    def enumerate(self, max_fingers=4, include_redundant=False, verify=True):
        fc = {}  # canonical fid tuple -> (witness-ts or None, sub-multiset or None)
        results = []
        for k in range(1, max_fingers + 1):
            for fids in self.multisets(k):
                sub = None
                for i in range(k):
                    if i and fids[i] == fids[i - 1]:
                        continue
                    s = fids[:i] + fids[i + 1:]
                    if s in fc:
                        sub = s
                        break
                if sub is not None:
                    fc[fids] = (None, sub)
                    if include_redundant:
                        results.append((fids, True))
                    continue
                ok, ts, _ = self.decide(fids)
                if ok:
                    fc[fids] = (ts, None)
                    results.append((fids, False))
        out = []
        for fids, red in results:
            w = self._witness_of(fids, fc)
            if verify:
                assert verify_witness(self.EP, w), (fids, w)
            out.append((tuple(self.name(f) for f in fids), red, w))
        return out

    def _witness_of(self, fids, fc):
        """Witness of a form-closure multiset: its own, or a sub-multiset's witness
        with every extra edge finger at t = 1/2 (adding fingers keeps form closure)."""
        ts, sub = fc[fids]
        if sub is None:
            return self.witness(fids, ts)
        wsub = list(self._witness_of(sub, fc))
        extra = list(fids)
        for f in sub:
            extra.remove(f)
        (f,) = extra
        wsub.append((self.name(f), Fraction(1, 2) if f < self.n else None))
        order = {nm: i for i, nm in enumerate(self.name(x) for x in self.feature_ids)}
        return tuple(sorted(wsub, key=lambda p: (order[p[0]],
                                                  -1 if p[1] is None else p[1])))


# ------------------------------------------------------------------------------------
# module-level API
# ------------------------------------------------------------------------------------

def _ref(vertices) -> FormReference:
    return vertices if isinstance(vertices, FormReference) else FormReference(vertices)


def features(vertices) -> list[str]:
    """Edges e0..e{n-1}, then the concave vertices v<i> (exact), as names."""
    return _ref(vertices).features()


def admits_form_closure(vertices, multiset, verify=True):
    """(True, witness) if some placement of the fingers of ``multiset`` puts the part
    in form closure, else (False, None). ``witness`` is ``((feature, t), ...)`` in the
    canonical order of the multiset, t an exact ``Fraction`` for edge fingers and None
    for vertex fingers. ``vertices`` may be a ``FormReference`` (reuses its data)."""
    return _ref(vertices).admits_form_closure(multiset, verify=verify)


def enumerate_form(vertices, max_fingers=4, include_redundant=False, verify=True):
    """Every multiset of at most ``max_fingers`` fingers that admits form closure:
    minimal ones, plus the redundant ones when ``include_redundant``. Returns a list
    of ``(multiset, redundant, witness)`` ordered by size, then canonically."""
    return _ref(vertices).enumerate(max_fingers, include_redundant, verify)


def witness_fingers(witness):
    """The witness as finger tuples of the binding contract (``wrenches``)."""
    out = []
    for name, t in witness:
        kind, i = _parse(name)
        if kind == "e":
            t = Fraction(t)
            out.append(("e", i, t.numerator, t.denominator))
        else:
            out.append(("v", i))
    return out


def verify_witness(vertices, witness) -> bool:
    """Independent exact check: wrenches rebuilt from the float coordinates
    (``ExactPolygon``), positive span by ``exact_lp.positively_spans``."""
    EP = vertices if isinstance(vertices, ExactPolygon) else ExactPolygon(vertices)
    for name, t in witness:
        if name[0] == "e":
            assert 0 < t < 1, (name, t)
    return positively_spans(EP.generators(witness_fingers(witness)))


def to_record(multiset, redundant, witness) -> dict:
    """A FORMATS.md grasp record (``kind`` form); ``t`` rounded to a float, the exact
    value kept as ``"t_exact"`` (``"p/q"``)."""
    wit = []
    for name, t in witness:
        if t is None:
            wit.append({"feature": name})
        else:
            wit.append({"feature": name, "t": float(t), "t_exact": str(Fraction(t))})
    return {"kind": "form", "features": list(multiset), "fingers": len(multiset),
            "redundant": bool(redundant), "witness": wit}
