"""Brute-force exact reference for the second-order enumeration
(``Polygon.enumerate("second-order")``; thesis J.-S. Cheong, chapter 6).

Every candidate is decided on its own, in exact integer arithmetic, straight from the
statements of the lemmas (no range trees, no angle sorting, no sweep):

* ``"3e"``: three distinct edges ``i < j < k`` (Lemma 6.1, the CSU condition):

  (i) the three open normal slabs ``s(e)`` have a common point. ``s(e)`` for the edge
      ``a -> b`` (``d = b - a``) is ``{p : a.d < p.d < b.d}``: two strict linear
      inequalities, six for the triple. Their common point is decided by exact
      Fourier-Motzkin elimination (``strictly_feasible``): eliminate y, then x; each
      step keeps the rows with a zero coefficient and combines every row with a positive
      coefficient with every row with a negative one by positive integer multipliers,
      which keeps the inequalities strict. For strict systems this projection is exact
      (the fibre over a feasible x is an open interval, never a single point).

  (ii) triangular triple, by the criterion in the proof of Lemma 6.3: the three
      supporting lines are pairwise non-parallel and each pairwise intersection point
      lies strictly inside the open half-plane ``H`` of the third edge
      (``triangular``).

* ``"1v+1e"``: a concave (reflex, interior angle above 180 degrees; straight vertices
  are not concave) vertex v and an edge e, by the proof of Lemma 6.5: the two edges of
  v shrunk onto v and e satisfy Lemma 6.1, i.e. v lies in the open slab ``s(e)`` (the
  slabs of the shrunk edges are the two normal lines through v, which meet only at v)
  and the supporting lines of v's two edges and of e form a triangular triple (the same
  pairwise-intersection criterion; the intersection of the first two lines is v).

The float coordinates are taken exactly (``Fraction``), translated so that vertex 0 is
the origin and multiplied by the common denominator, so everything below is a Python
integer; translation and positive scaling change none of the predicates. The interior
side comes from the sign of the signed area: the inward normal of ``d`` is ``(-dy, dx)``
for a counter-clockwise vertex list and ``(dy, -dx)`` for a clockwise one. Edge ``i``
runs from vertex ``i`` to vertex ``i + 1`` (mod n) in file order.

Feature names are ``"e<i>"`` and ``"v<i>"`` in file order; a combination is the tuple of
its names in ``canonical`` order (edges before vertices, each by index).
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Iterable, Sequence

__all__ = [
    "TYPES",
    "SecondOrderReference",
    "canonical",
    "combination_type",
    "integer_vertices",
    "second_order_reference",
    "strictly_feasible",
    "triangular",
]

TYPES = ("3e", "1v+1e")


# ------------------------------------------------------------------------------------
# names
# ------------------------------------------------------------------------------------

def _key(name: str):
    return (0 if name[0] == "e" else 1, int(name[1:]))


def canonical(names: Iterable[str]) -> tuple[str, ...]:
    """Feature names in canonical order: edges, then vertices, each by index."""
    return tuple(sorted(names, key=_key))


def combination_type(names: Iterable[str]) -> str:
    """``"3e"``, ``"1v+1e"`` (and ``"2v"``, ``"1v+2e"``, ``"1v+2e(1x2)"`` (one edge
    carrying two fingers), ... for other combinations)."""
    names = list(names)
    nv = sum(1 for f in names if f[0] == "v")
    ne = len(names) - nv
    if nv and ne:
        s = f"{nv}v+{ne}e"
    else:
        s = f"{nv}v" if nv else f"{ne}e"
    doubled = sum(1 for f in set(names) if f[0] == "e" and names.count(f) == 2)
    return s + (f"({doubled}x2)" if doubled else "")


# ------------------------------------------------------------------------------------
# exact integer geometry
# ------------------------------------------------------------------------------------

def integer_vertices(vertices) -> list[tuple[int, int]]:
    """The vertices exactly, translated (vertex 0 to the origin) and scaled by a positive
    integer to integer coordinates."""
    F = [(Fraction(float(x)), Fraction(float(y))) for x, y in vertices]
    ox, oy = F[0]
    rel = [(x - ox, y - oy) for x, y in F]
    den = 1
    for x, y in rel:
        den = math.lcm(den, x.denominator, y.denominator)
    out = [(int(x * den), int(y * den)) for x, y in rel]
    assert all(Fraction(X, den) == x and Fraction(Y, den) == y
               for (X, Y), (x, y) in zip(out, rel))
    return out


def _gcd_row(row):
    g = 0
    for v in row:
        g = math.gcd(g, v)
    return tuple(v // g for v in row) if g > 1 else tuple(row)


def strictly_feasible(rows: Sequence[Sequence[int]]) -> bool:
    """Is there a real point x with ``a . x < c`` for every row ``(a_1, ..., a_k, c)``?

    Exact Fourier-Motzkin elimination over the integers, last variable first. A row whose
    coefficient of the eliminated variable is zero is kept as it is; a row ``p`` with a
    positive and a row ``q`` with a negative coefficient are combined as
    ``(-q_k) p + p_k q`` (both multipliers positive, so the sum of two strict
    inequalities stays strict). When no variable is left every row reads ``0 < c``.
    """
    rows = [tuple(int(v) for v in r) for r in rows]
    if not rows:
        return True
    k = len(rows[0]) - 1
    for var in range(k - 1, -1, -1):
        pos, neg, nxt = [], [], []
        for r in rows:
            a = r[var]
            if a > 0:
                pos.append(r)
            elif a < 0:
                neg.append(r)
            else:
                nxt.append(r[:var] + r[var + 1:])
        for p in pos:
            for q in neg:
                mp, mq = -q[var], p[var]  # both > 0
                comb = tuple(mp * x + mq * y for x, y in zip(p, q))
                assert comb[var] == 0
                nxt.append(_gcd_row(comb[:var] + comb[var + 1:]))
        # drop exact duplicates (they change nothing)
        rows = list(dict.fromkeys(nxt))
        if not rows:
            return True  # every remaining row was eliminated: the last variable is free
    return all(r[0] > 0 for r in rows)


def triangular(lines: Sequence[tuple[tuple[int, int], int]]) -> bool:
    """Criterion of the proof of Lemma 6.3 for three lines ``n . p = c`` with open
    half-planes ``H = {p : n . p > c}``: pairwise non-parallel, and the intersection of
    every two lines strictly inside H of the third."""
    assert len(lines) == 3
    for i, j, k in ((0, 1, 2), (0, 2, 1), (1, 2, 0)):
        (nix, niy), ci = lines[i]
        (njx, njy), cj = lines[j]
        (nkx, nky), ck = lines[k]
        det = nix * njy - niy * njx
        if det == 0:
            return False
        # intersection point = (X, Y) / det (Cramer)
        X = ci * njy - niy * cj
        Y = nix * cj - njx * ci
        s = nkx * X + nky * Y - ck * det  # = det * (n_k . p - c_k)
        if s == 0 or (s > 0) != (det > 0):
            return False
    return True


# ------------------------------------------------------------------------------------
# the reference
# ------------------------------------------------------------------------------------

class SecondOrderReference:
    """Exact data of one polygon and the two decisions."""

    def __init__(self, vertices):
        V = integer_vertices(vertices)
        n = self.n = len(V)
        self.V = V
        area2 = sum(V[i][0] * V[(i + 1) % n][1] - V[i][1] * V[(i + 1) % n][0]
                    for i in range(n))
        assert area2 != 0, "zero signed area"
        self.ccw = area2 > 0
        sg = 1 if self.ccw else -1
        self.d, self.normal, self.c = [], [], []
        self.slab_rows = []
        for i in range(n):
            a, b = V[i], V[(i + 1) % n]
            dx, dy = b[0] - a[0], b[1] - a[1]
            assert (dx, dy) != (0, 0), "zero-length edge"
            nx, ny = -sg * dy, sg * dx
            self.d.append((dx, dy))
            self.normal.append((nx, ny))
            self.c.append(nx * a[0] + ny * a[1])
            # a.d < p.d < b.d  as rows (coefficients, rhs) of  coeff . p < rhs
            self.slab_rows.append(((-dx, -dy, -(a[0] * dx + a[1] * dy)),
                                   (dx, dy, b[0] * dx + b[1] * dy)))
        # reflex vertices: the turn at v has the opposite sign of the orientation
        self.concave = []
        for i in range(n):
            (ax, ay), (bx, by) = self.d[i - 1], self.d[i]
            turn = ax * by - ay * bx
            if sg * turn < 0:
                self.concave.append(i)

    # -- single predicates ----------------------------------------------------------

    def line(self, e):
        return (self.normal[e], self.c[e])

    def slabs_meet(self, edges) -> bool:
        """The open normal slabs of the edges have a common point (Fourier-Motzkin)."""
        rows = []
        for e in edges:
            rows.extend(self.slab_rows[e])
        return strictly_feasible(rows)

    def triangular_triple(self, edges) -> bool:
        return triangular([self.line(e) for e in edges])

    def vertex_in_slab(self, v, e) -> bool:
        (x, y), (dx, dy) = self.V[v], self.d[e]
        ax, ay = self.V[e]
        s = (x - ax) * dx + (y - ay) * dy
        return 0 < s < dx * dx + dy * dy

    def vertex_lines_triangular(self, v, e) -> bool:
        n = self.n
        return triangular([self.line((v - 1) % n), self.line(v), self.line(e)])

    def triple_holds(self, i, j, k) -> bool:
        return len({i, j, k}) == 3 and self.triangular_triple((i, j, k)) \
            and self.slabs_meet((i, j, k))

    def pair_holds(self, v, e) -> bool:
        assert v in self.concave
        return self.vertex_in_slab(v, e) and self.vertex_lines_triangular(v, e)

    # -- all candidates --------------------------------------------------------------

    def triples(self) -> set[tuple[str, ...]]:
        n = self.n
        N, C = self.normal, self.c
        # pairwise intersections of supporting lines, once: (det, X, Y), p = (X, Y)/det
        inter = {}
        for i in range(n):
            (nix, niy), ci = N[i], C[i]
            for j in range(i + 1, n):
                (njx, njy), cj = N[j], C[j]
                det = nix * njy - niy * njx
                if det:
                    inter[i, j] = (det, ci * njy - niy * cj, nix * cj - njx * ci)

        def inside(p, k):
            det, X, Y = p
            s = N[k][0] * X + N[k][1] * Y - C[k] * det
            return s != 0 and (s > 0) == (det > 0)

        out = set()
        for i in range(n):
            for j in range(i + 1, n):
                pij = inter.get((i, j))
                if pij is None:
                    continue
                for k in range(j + 1, n):
                    pik = inter.get((i, k))
                    pjk = inter.get((j, k))
                    if pik is None or pjk is None:
                        continue
                    if not (inside(pij, k) and inside(pik, j) and inside(pjk, i)):
                        continue
                    if self.slabs_meet((i, j, k)):
                        out.add((f"e{i}", f"e{j}", f"e{k}"))
        return out

    def pairs(self) -> set[tuple[str, ...]]:
        out = set()
        for v in self.concave:
            for e in range(self.n):
                if self.pair_holds(v, e):
                    out.add(canonical((f"e{e}", f"v{v}")))
        return out

    def result(self) -> dict[str, set[tuple[str, ...]]]:
        return {"3e": self.triples(), "1v+1e": self.pairs()}


def second_order_reference(vertices) -> dict[str, set[tuple[str, ...]]]:
    """``{"3e": {("e0", "e1", "e2"), ...}, "1v+1e": {("e5", "v3"), ...}}``: every edge
    triple satisfying Lemma 6.1 and every (concave vertex, edge) pair satisfying
    Lemma 6.5, as canonical feature-name tuples."""
    return SecondOrderReference(vertices).result()
