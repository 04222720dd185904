"""Brute-force reference for force closure with Coulomb friction: every minimal multiset.

Features and multisets are those of ``enumerate_form`` (FORMATS.md): edges ``e<i>`` (vertex
i to vertex i+1 in file order) and concave vertices ``v<i>``; a multiset of at most three
features carries one frictional point finger per entry, an edge at most two (each at its
own t), a vertex one. The reference decides every candidate multiset on its own, by one
exact LP plus an exact rank argument, and enumerates the minimal ones (thesis chapter 5:
"2e", "1v+1e", "1v+2e", "2v+1e", and the rest of the types up to three fingers).

The contract
------------
* Edge finger at ``p = a + t d``, ``0 < t < 1``, unnormalised inward normal n
  (``|n| = |d|``). Its forces are the friction cone spanned by ``f+ = n + mu d`` and
  ``f- = n - mu d``; generator wrenches ``(f, p x f)`` for both (only the normal n when
  ``mu = 0``).
* Concave-vertex finger at v: the cone of the four directions ``n1 +- mu d1``,
  ``n2 +- mu d2`` of the two incident edges (the two normals when ``mu = 0``), at v.
* A multiset admits force closure if some placement makes the generator wrenches
  positively span R^3: rank 3 and a strictly positive combination summing to 0.

``mu`` is a non-negative ``Fraction`` or float; a float means the exact value of the double.
Positive scaling of a direction never changes positive span, so every direction is kept
as the integer vector ``q n +- p d`` for ``mu = p / q`` (polynomial in the input, as
STYLE.md asks), on integer coordinates (below).

The decision, kept linear (REFERENCE-NOTES.md)
----------------------------------------------
Let a, b be the endpoints of the edge. For one direction f of an edge finger,
``p x f = a x f + t (d x f)``, so with weights ``l_f > 0`` the finger contributes

    sum_f l_f (f, a x f)  +  m (0, 0, d x f)        with  m = t * L,  L = sum_f l_f,

and ``d x f = d x n`` is the same for both cone edges (``d x d = 0``). Equivalently, in
*corner* weights: ``u(f, a) (f, a x f) + u(f, b) (f, b x f)`` for each f, with
``l_f = u(f, a) + u(f, b)`` and ``m = sum_f u(f, b)``. The two descriptions give the same
realisable sums with strictly positive weights: from corner weights > 0 take
``t = m / L`` (strictly inside (0, 1)); conversely, given ``l_f > 0`` and ``0 < m < L``,
split m into ``u(f, b)`` in ``(0, l_f)`` (possible exactly because ``0 < m < L``).
A vertex finger contributes its fixed generators ``(f, v x f)`` with positive weights.

With A the 3 x N matrix of all corner / vertex columns (one block per finger, duplicates
kept for a doubled edge) and

    L = {u : A u = 0},     F = {u in L : u > 0},

the multiset admits force closure iff F contains a point whose *realised* generators have
rank 3. For an edge finger the realised generators are ``(f, p x f)`` scaled by L > 0,
i.e. the rows ``r_f(u) = L (f, a x f) + m (0, 0, d x f)``: linear in u.

Step 1 (is F empty?). One exact LP: maximise a common slack s with ``A u = 0``,
``u >= s``, ``sum u <= 1`` (``exact_lp._maximize_int``, integer simplex with Bland's
rule; the optimum is re-verified exactly). F is empty iff the optimum is 0. The self-test
cross-checks every such "no" with the dual certificate of ``exact_lp.separating_direction``.

Step 2 (the rank). If the realised generators at the optimum u* have rank 3, u* is the
witness. Otherwise (the rank trap): every 3 x 3 minor of the realised matrix is a
polynomial of degree <= 3 in u (edge rows linear, vertex rows constant) and F is an open
subset of L, so *some point of F has rank 3 iff rank 3 holds somewhere on L*. That is
decided exactly on the points ``u = B y`` (B an integer basis of L) for y in the principal
lattice ``{y in Z^r : y >= 0, sum y <= 3}``, which is unisolvent for polynomials of degree
<= 3: no lattice point of rank 3 proves that no placement of F has rank 3 (reason
``"concurrent"``). If a lattice point u0 has rank 3 (minor p(u0) != 0), then
``p(u* + tau (u0 - u*))`` is a non-zero polynomial of degree <= 3 in tau, so one of four
distinct small tau > 0 (where the point stays in F, exact ratio test) gives rank 3.

When is the rank automatic? (Proved here, checked by ``stats``, not relied upon.)
    Let mu > 0 and let the multiset have at least two distinct features. Distinct
    features put their fingers at distinct points: open edges of a simple polygon are
    disjoint from each other and from every vertex. Take fingers at points p != q.
    At p the directions include two linearly independent ones (``f+`` and ``f-``: their
    cross product is ``2 mu (d x n) != 0``; at a vertex the two cone edges of one incident
    edge), so the realised generators at p span the plane ``W_p = {(f, p x f)}`` of all
    wrenches whose line passes through p. A generator ``(h, q x h)`` at q lies in W_p iff
    ``(q - p) x h = 0``, i.e. h is parallel to q - p; the two independent directions at q
    cannot both be. Hence the rank is 3 at every placement, the trap is never entered
    (``stats["trap"]`` stays 0 for such multisets; the self-test asserts it). With
    mu > 0 the trap can only be entered by a single vertex finger (four directions that
    positively span the plane once mu > 1, all through one point: rank 2, "concurrent").
    With mu = 0 the trap is the one of the frictionless form-closure reference.

Step 0 (pruning, each a proof; ``stats`` counts which step decided).
* Fewer than 4 generators never positively span R^3 (a spanning set of <= 3 vectors is a
  basis, which has no non-trivial vanishing combination). Generators: 2 per frictional
  edge finger (1 when mu = 0), 4 per frictional vertex finger (2 when mu = 0). So with
  mu = 0 two or three edge fingers, and one vertex and one edge, are rejected here.
* The force parts (first two coordinates) of a positively spanning set positively span
  R^2 (the projection is linear and onto: lift any target x to (x, 0), write it as a
  non-negative combination, project). The force directions do not depend on t, so an exact
  integer half-plane test on them rejects the rest. It shows in particular that a single
  edge (all its directions have ``(n +- mu d) . n = |n|^2 > 0``), or one edge twice,
  never admits force closure.
No floating point is used anywhere; ``prune=False`` skips the half-plane test (the
self-test checks that it never changes a verdict).

Multiplicity limits
-------------------
Three fingers on one straight edge never help: for each fixed direction f the wrench
``(f, p x f)`` is affine in t, so the middle finger's generators are positive
combinations of the outer ones' and the positive hull is unchanged without it. So edges
carry at most two fingers (also in ``include_redundant`` mode), vertices one (a second
gives the same generators again).

Minimality
----------
Adding fingers never destroys force closure (extra generators only enlarge the positive
hull, and the rank cannot drop). So a multiset is *redundant* iff a sub-multiset with
one finger fewer admits force closure (if a smaller proper sub-multiset admits, so does
every multiset between it and the whole). By default this reference still runs the LP
on every redundant candidate and asserts that it admits (a free check of the monotonicity
proof and of the LP), so each verdict is its own; ``decide_redundant=False`` skips those
LPs and takes the proof's word (the way ``enumerate_form`` works), for speed.

Witnesses
---------
A witness gives the exact t (a ``Fraction``) of every edge finger, in multiset order, and
None for vertex fingers. ``verify_witness`` rebuilds the wrenches from the original float
coordinates with ``wrenches.ExactPolygon`` (rational mu cone edges, torque about the
file's origin, no translation or scaling) and decides positive span with
``exact_lp.positively_spans`` (rank plus a max-slack LP on the fixed generators): it shares
nothing with the decision above except the simplex core.
"""

from __future__ import annotations

import itertools
import math
from collections import Counter
from fractions import Fraction
from typing import Sequence

from .enumerate_form import FormReference, _parse, canonical, combination_type, witness_fingers
from .exact_lp import OPTIMAL, _maximize_int, _rank_int, _row_echelon, positively_spans
from .wrenches import ExactPolygon, cross

__all__ = [
    "ForceReference",
    "as_exact_mu",
    "admits_force_closure",
    "enumerate_force",
    "verify_witness",
    "witness_to_fingers",
    "canonical",
    "combination_type",
]


def as_exact_mu(mu) -> Fraction:
    """``mu`` as an exact non-negative Fraction (a float is the double's exact value)."""
    if isinstance(mu, bool):
        raise TypeError("mu must be a number")
    if isinstance(mu, float) and not math.isfinite(mu):
        raise ValueError(f"mu = {mu!r} is not finite")
    value = Fraction(mu)
    if value < 0:
        raise ValueError(f"mu = {mu!r} must be non-negative")
    return value


def _primitive(vec) -> tuple[int, ...]:
    g = 0
    for x in vec:
        g = math.gcd(g, x)
    return tuple(x // g for x in vec) if g else tuple(vec)


def _directions_span_plane(dirs) -> bool:
    """Exact: the integer 2-D vectors ``dirs`` positively span R^2.

    They fail to iff they lie in a closed half-plane; turning the half-plane's boundary
    until it meets one of them, g, gives a closed half-plane bounded by the line of g that
    contains them all, i.e. all ``cross(g, h)`` of one sign (or 0). Conversely such a g
    exhibits the half-plane. (A zero vector never occurs: cone edges have
    ``f . n = |n|^2 > 0``.)
    """
    for g in dirs:
        pos = neg = False
        for h in dirs:
            c = g[0] * h[1] - g[1] * h[0]
            if c > 0:
                pos = True
            elif c < 0:
                neg = True
        if not (pos and neg):
            return False
    return True


class _EdgeData:
    """Integer data of one edge: endpoints a, b, direction d, inward normal n, and the
    force directions (``q n +- p d`` for mu = p/q > 0, else n)."""

    __slots__ = ("a", "b", "d", "n", "dirs", "corner_a", "corner_b", "dxf")

    def __init__(self, a, b, ccw, p, q):
        self.a, self.b = a, b
        d = self.d = (b[0] - a[0], b[1] - a[1])
        n = self.n = (-d[1], d[0]) if ccw else (d[1], -d[0])
        if p == 0:
            dirs = [n]
        else:
            dirs = [(q * n[0] + p * d[0], q * n[1] + p * d[1]),
                    (q * n[0] - p * d[0], q * n[1] - p * d[1])]
        self.dirs = dirs
        self.corner_a = [(f[0], f[1], cross(a, f)) for f in dirs]
        self.corner_b = [(f[0], f[1], cross(b, f)) for f in dirs]
        self.dxf = [cross(d, f) for f in dirs]


class ForceReference:
    """Exact data of one polygon and one friction coefficient; decides multisets.

    The part is translated (by its vertex 0) and scaled (by the common denominator of the
    translated coordinates) to integer coordinates. A translation maps wrenches by an
    invertible linear map (torque about another point: ``tau' = tau - c x f``), a positive
    scaling multiplies torques by a positive factor; neither changes positive span, nor t
    (a ratio of lengths along an edge), nor mu (directions scale with the part).

    Parameters
    ----------
    vertices : sequence of (float, float)
        File order, either orientation; used exactly.
    mu : float or Fraction
        Coulomb coefficient, >= 0; a float is the exact double.
    """

    def __init__(self, vertices: Sequence[Sequence[float]], mu):
        self.vertices = [(float(x), float(y)) for x, y in vertices]
        self.mu = as_exact_mu(mu)
        self.EP = ExactPolygon(self.vertices)
        EP = self.EP
        n = self.n = EP.n
        ox, oy = EP.v[0]
        rel = [(x - ox, y - oy) for x, y in EP.v]
        den = 1
        for x, y in rel:
            den = math.lcm(den, x.denominator, y.denominator)
        V = [(int(x * den), int(y * den)) for x, y in rel]
        assert all(Fraction(X, den) == x and Fraction(Y, den) == y
                   for (X, Y), (x, y) in zip(V, rel))
        self.V = V
        p, q = self.mu.numerator, self.mu.denominator
        self.edges = [_EdgeData(V[i], V[(i + 1) % n], EP.ccw, p, q) for i in range(n)]
        self.concave = EP.concave_vertices()
        # vertex generators: the directions of both incident edges, applied at v
        self.vertex_dirs, self.vertex_w = {}, {}
        for i in self.concave:
            dirs = self.edges[(i - 1) % n].dirs + self.edges[i].dirs
            self.vertex_dirs[i] = dirs
            self.vertex_w[i] = [(f[0], f[1], cross(V[i], f)) for f in dirs]
        self.feature_ids = list(range(n)) + [n + i for i in self.concave]
        self.stats = Counter()
        self._cache: dict[tuple, tuple] = {}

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

    def fids(self, multiset) -> tuple[int, ...]:
        return tuple(sorted(self.fid(x) for x in multiset))

    # -- the exact decision --------------------------------------------------------

    def _check_multiplicity(self, fids):
        for f, c in Counter(fids).items():
            if f < self.n:
                assert c <= 2, (
                    f"e{f} carries {c} fingers: a third finger on one straight edge "
                    "never helps (its generators lie between the other two's)")
            else:
                assert c == 1, f"v{f - self.n} carries {c} fingers: a vertex takes one"

    def _split(self, fids):
        return ([f for f in fids if f < self.n], [f - self.n for f in fids if f >= self.n])

    def _directions(self, edges, verts):
        out = []
        for e in edges:
            out.extend(self.edges[e].dirs)
        for v in verts:
            out.extend(self.vertex_dirs[v])
        return out

    def _columns(self, edges, verts):
        """Corner columns, per edge finger: (f, a) then (f, b) for each direction f;
        then the fixed vertex generators."""
        cols = []
        for e in edges:
            E = self.edges[e]
            for wa, wb in zip(E.corner_a, E.corner_b):
                cols.append(wa)
                cols.append(wb)
        for v in verts:
            cols.extend(self.vertex_w[v])
        return cols

    def _finger_weights(self, u, edges):
        """(L, m) per edge finger from the corner weights u (``t = m / L``)."""
        out, k = [], 0
        for e in edges:
            L = m = 0
            for _ in self.edges[e].dirs:
                ua, ub = u[k], u[k + 1]
                L += ua + ub
                m += ub
                k += 2
            out.append((L, m))
        return out

    def _realised(self, u, edges, verts):
        """The generators realised by the placement of u, edge rows scaled by L > 0."""
        rows = []
        for e, (L, m) in zip(edges, self._finger_weights(u, edges)):
            E = self.edges[e]
            for wa, dxf in zip(E.corner_a, E.dxf):
                rows.append((L * wa[0], L * wa[1], L * wa[2] + m * dxf))
        for v in verts:
            rows.extend(self.vertex_w[v])
        return rows

    def _rank_at(self, u, edges, verts) -> int:
        return _rank_int([_primitive(r) for r in self._realised(u, edges, verts)])

    @staticmethod
    def _strictly_positive_equilibrium(cols):
        """Integer u > 0 with ``sum u_g g = 0`` (max common slack, verified), or None."""
        m = len(cols)
        eq = [[sum(g[k] for g in cols)] + [g[k] for g in cols] + [0] for k in range(3)]
        ub = [[m] + [1] * m + [1]]
        status, x, _D, _ = _maximize_int([1] + [0] * m, eq, ub)
        assert status == OPTIMAL  # u = 0, s = 0 is feasible; s <= 1/m bounds it
        s = x[0]
        assert s >= 0
        if s == 0:
            return None
        u = list(_primitive([s + y for y in x[1:]]))
        assert all(v > 0 for v in u)
        for k in range(3):
            assert sum(v * c[k] for v, c in zip(u, cols)) == 0
        return u

    # The same integer null basis and principal lattice as the form reference.
    _null_basis = staticmethod(FormReference._null_basis)
    _principal_lattice = staticmethod(FormReference._lattice)

    def _escape_rank_trap(self, ustar, cols, edges, verts):
        """A point of F of rank 3 (integer u > 0), or None when F has none (proof in
        the module doc)."""
        basis = self._null_basis(cols)
        m = len(cols)
        u0 = None
        for y in self._principal_lattice(len(basis)):
            cand = [sum(yk * b[i] for yk, b in zip(y, basis)) for i in range(m)]
            if self._rank_at(cand, edges, verts) == 3:
                u0 = cand
                break
        if u0 is None:
            return None
        us = [Fraction(v) for v in ustar]
        diff = [a - b for a, b in zip(u0, us)]
        limit = Fraction(1)
        for a, dl in zip(us, diff):
            if dl < 0:
                limit = min(limit, a / -dl)
        delta = limit / 2  # u(tau) > 0 for 0 <= tau <= delta
        for k in (1, 2, 3, 4):
            tau = delta / k
            u = [a + tau * dl for a, dl in zip(us, diff)]
            den = 1
            for x in u:
                den = math.lcm(den, x.denominator)
            ui = [int(x * den) for x in u]
            assert all(x > 0 for x in ui)
            for c in range(3):
                assert sum(x * col[c] for x, col in zip(ui, cols)) == 0
            if self._rank_at(ui, edges, verts) == 3:
                return ui
        raise AssertionError("a non-zero cubic with four roots: the rank argument is broken")

    def decide(self, fids, prune=True):
        """(admits force closure, witness t per edge finger or None, reason).

        ``fids`` is a canonical (sorted) tuple of feature ids. Reasons for False:
        ``"generators"`` (< 4 generators), ``"directions"`` (the force directions do not
        positively span the plane), ``"no-equilibrium"`` (LP optimum 0), ``"concurrent"``
        (equilibria exist but every placement has rank < 3, by the lattice proof).
        """
        fids = tuple(fids)
        key = (fids, prune)
        if key in self._cache:
            return self._cache[key]
        self._check_multiplicity(fids)
        edges, verts = self._split(fids)
        self.stats["decide"] += 1
        per_edge = 1 if self.mu == 0 else 2
        per_vertex = 2 if self.mu == 0 else 4
        if per_edge * len(edges) + per_vertex * len(verts) < 4:
            self.stats["generators"] += 1
            out = (False, None, "generators")
        elif prune and not _directions_span_plane(self._directions(edges, verts)):
            self.stats["directions"] += 1
            out = (False, None, "directions")
        else:
            out = self._decide_lp(fids, edges, verts)
        self._cache[key] = out
        return out

    def _decide_lp(self, fids, edges, verts):
        cols = self._columns(edges, verts)
        self.stats["lp"] += 1
        u = self._strictly_positive_equilibrium(cols)
        if u is None:
            self.stats["no-equilibrium"] += 1
            return (False, None, "no-equilibrium")
        if self._rank_at(u, edges, verts) != 3:
            self.stats["trap"] += 1
            if self.mu > 0 and len(set(fids)) >= 2:
                self.stats["trap-distinct-features"] += 1  # impossible (module doc)
            u = self._escape_rank_trap(u, cols, edges, verts)
            if u is None:
                self.stats["concurrent"] += 1
                return (False, None, "concurrent")
            self.stats["trap-escaped"] += 1
        ts = [Fraction(m, L) for L, m in self._finger_weights(u, edges)]
        assert all(0 < t < 1 for t in ts)
        self.stats["yes"] += 1
        return (True, ts, "force-closure")

    # -- public-facing helpers ----------------------------------------------------

    def witness(self, fids, ts):
        """Witness tuple ``((name, t or None), ...)`` in multiset order."""
        out, k = [], 0
        for f in fids:
            if f < self.n:
                out.append((self.name(f), ts[k]))
                k += 1
            else:
                out.append((self.name(f), None))
        return tuple(out)

    def admits_force_closure(self, multiset, verify=True, prune=True):
        """(True, witness) or (False, None) for a multiset of feature names."""
        fids = self.fids(multiset)
        ok, ts, _ = self.decide(fids, prune=prune)
        if not ok:
            return False, None
        w = self.witness(fids, ts)
        if verify:
            assert verify_witness(self.EP, w, self.mu), (multiset, w)
        return True, w

    def multisets(self, k):
        """Canonical multisets (sorted fid tuples) of k features: edges at most twice,
        vertices once."""
        n = self.n
        for combo in itertools.combinations_with_replacement(self.feature_ids, k):
            # sorted: a repeat is a run of equal neighbours
            if any(x == y and (x >= n or (j + 2 < k and combo[j + 2] == x))
                   for j, (x, y) in enumerate(zip(combo, combo[1:]))):
                continue
            yield combo

    def enumerate(self, max_fingers=3, include_redundant=False, verify=True,
                  decide_redundant=True):
        """Every multiset of at most ``max_fingers`` fingers that admits force closure:
        the minimal ones, plus the redundant ones with ``include_redundant``.

        Returns a list of ``(multiset, redundant, witness)``, ordered by size, then
        canonically. Redundancy is read off the sub-multisets with one finger fewer.
        With ``decide_redundant`` (the default) every candidate is decided by its own LP,
        redundant ones included (and asserted to admit, by monotonicity). Without it a
        redundant candidate is admitted by the monotonicity proof alone (module doc) and
        its witness is a sub-multiset's witness plus the extra finger (t = 1/2, or 1/4
        when 1/2 is taken on that edge): faster, for large test populations.
        """
        if not 1 <= max_fingers <= 4:
            raise ValueError(f"max_fingers = {max_fingers}: expected 1 to 4")
        admitted: dict[tuple, tuple] = {}  # fids -> witness
        out = []
        for k in range(1, max_fingers + 1):
            for fids in self.multisets(k):
                sub = None
                if k > 1:
                    for i in range(k):
                        s = fids[:i] + fids[i + 1:]
                        if s in admitted:
                            sub = s
                            break
                redundant = sub is not None
                if redundant and not decide_redundant:
                    self.stats["redundant-by-proof"] += 1
                    w = self._extend_witness(admitted[sub], fids, sub)
                else:
                    ok, ts, why = self.decide(fids)
                    if redundant:
                        assert ok, ("monotonicity broken: a sub-multiset admits but the LP "
                                    "says no", [self.name(f) for f in fids], why)
                    if not ok:
                        continue
                    w = self.witness(fids, ts)
                admitted[fids] = w
                if redundant and not include_redundant:
                    continue
                if verify:
                    assert verify_witness(self.EP, w, self.mu), (fids, w)
                out.append((tuple(self.name(f) for f in fids), redundant, w))
        return out

    def _extend_witness(self, wsub, fids, sub):
        """The witness of ``sub`` plus the one extra finger of ``fids`` (adding a finger
        keeps force closure), in multiset order; doubled edges by increasing t."""
        extra = list(fids)
        for f in sub:
            extra.remove(f)
        (f,) = extra
        name = self.name(f)
        if f < self.n:
            taken = {t for nm, t in wsub if nm == name}
            t = Fraction(1, 2) if Fraction(1, 2) not in taken else Fraction(1, 4)
            item = (name, t)
        else:
            item = (name, None)
        items = list(wsub) + [item]
        order = {self.name(x): i for i, x in enumerate(self.feature_ids)}
        return tuple(sorted(items, key=lambda p: (order[p[0]], -1 if p[1] is None else p[1])))


# ------------------------------------------------------------------------------------
# module-level API
# ------------------------------------------------------------------------------------

def admits_force_closure(vertices, multiset, mu, verify=True):
    """(True, witness) if some placement of the fingers of ``multiset`` holds the part in
    force closure with friction ``mu``, else (False, None)."""
    return ForceReference(vertices, mu).admits_force_closure(multiset, verify=verify)


def enumerate_force(vertices, mu, max_fingers=3, include_redundant=False, verify=True,
                    decide_redundant=True):
    """``ForceReference(vertices, mu).enumerate(...)``."""
    return ForceReference(vertices, mu).enumerate(max_fingers, include_redundant, verify,
                                                  decide_redundant)


def witness_to_fingers(witness) -> list[str]:
    """The witness as finger strings of ``Polygon.check``: ``"e0:p/q"`` (exact) or
    ``"v3"``."""
    out = []
    for name, t in witness:
        if t is None:
            out.append(name)
        else:
            t = Fraction(t)
            out.append(f"{name}:{t.numerator}/{t.denominator}")
    return out


def verify_witness(vertices, witness, mu) -> bool:
    """Independent exact check of a placement: generators rebuilt from the float
    coordinates with rational cone edges ``n +- mu d`` (``ExactPolygon``; mu = 0 gives
    the normal twice, which changes no positive span), positive span of R^3 decided by
    ``exact_lp.positively_spans``."""
    EP = vertices if isinstance(vertices, ExactPolygon) else ExactPolygon(vertices)
    for name, t in witness:
        if name[0] == "e":
            assert 0 < t < 1, (name, t)
    return positively_spans(EP.generators(witness_fingers(witness), as_exact_mu(mu)))
