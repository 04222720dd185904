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

Every minimal combination (``second_order_reference_all``, ``minimal_all``)
--------------------------------------------------------------------------
Beyond the two thesis types, every multiset of at most three fingers (an edge at most
twice, a concave vertex once) is decided on its own, from *contacts*: an edge finger is
one contact anywhere in the edge's relative interior (normal: the edge's inward normal;
supporting line: the edge's line; line of force: a normal line through the finger, so
the possible lines sweep the open slab ``s(e)``); a vertex finger at a concave vertex v
is two contacts at the point v, one with the inward normal of each of its edges (line
of force: that edge's normal line through v, fixed; supporting line: that edge's line).
Two fingers on one edge are two contacts with equal normals. A placement is immobile to
second order iff

* (F) it is in form closure: ``enumerate_form.FormReference.decide`` (the exact
  per-candidate decision of the form-closure reference; needs four wrenches, so at
  least one vertex finger), or
* (C) three of its contacts have concurrent lines of force, normals that positively
  span the plane and supporting lines forming a triangular triple (``concurrent``:
  ``positively_spans_plane``, ``triangular``, and a common point of the fixed lines,
  as equalities, and the open slabs, as strict inequalities, by
  ``feasible_with_equalities``: substitution, then Fourier-Motzkin). A triple may hold
  both contacts of one vertex (Lemma 6.5 for a vertex and an edge; for two vertices v,
  w: a normal line of an edge of w passes through v), or
* (P) two contacts pinch (``pinch``: antiparallel normals, a common line of force for
  some placement, each contact point strictly inside the other's inner half-plane: the
  part is squeezed between them) and the normals of all contacts positively span the
  plane.

Each of (F), (C), (P) needs the normals of all contacts to span (form closure projects
onto the force plane), which is tested first (``ways``). A multiset is reported iff it
admits (some placement satisfies F, C or P) and none of its sub-multisets with one
finger fewer admits (supersets of an admitting multiset admit: every condition is
monotone in the contacts). The type name counts vertices and edges, a doubled edge adds
``"(1x2)"`` (``combination_type``); the seven types are ``ALL_TYPES`` (two fingers on one
edge, or on two edges, never admit). Multisets with an edge three times (one normal
direction: never admits) or a vertex twice (the same contacts again: admits iff the
multiset with the vertex once does, so never minimal) are not generated.
"""

from __future__ import annotations

import functools
import itertools
import math
from fractions import Fraction
from typing import Iterable, NamedTuple, Sequence

__all__ = [
    "ALL_TYPES",
    "CONCURRENT",
    "FORM_CLOSURE",
    "PINCH",
    "TYPES",
    "Contact",
    "SecondOrderReference",
    "canonical",
    "combination_type",
    "feasible_with_equalities",
    "integer_vertices",
    "positively_spans_plane",
    "second_order_reference",
    "second_order_reference_all",
    "strictly_feasible",
    "triangular",
]

TYPES = ("3e", "1v+1e")
#: Every type of a minimal second-order combination of two or three fingers.
ALL_TYPES = ("1v+1e", "2v", "3e", "1v+2e", "1v+2e(1x2)", "2v+1e", "3v")
CONCURRENT, PINCH, FORM_CLOSURE = "concurrent-normals", "pinch", "form-closure"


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


def _half(v) -> int:
    """0 for directions with angle in [0, pi), 1 for [pi, 2 pi)."""
    return 0 if v[1] > 0 or (v[1] == 0 and v[0] > 0) else 1


def _angle_cmp(a, b) -> int:
    """Exact comparison of the angles of two non-zero integer vectors in [0, 2 pi)."""
    ha, hb = _half(a), _half(b)
    if ha != hb:
        return ha - hb
    c = a[0] * b[1] - a[1] * b[0]
    return -1 if c > 0 else (1 if c < 0 else 0)


def positively_spans_plane(vectors) -> bool:
    """Do the integer 2-vectors positively span the plane?

    Exact angular test: the distinct directions (primitive vectors), sorted by angle,
    span iff every cyclic gap between consecutive directions is below pi, i.e.
    ``cross(d_i, d_{i+1}) > 0`` for every consecutive pair including the wrap-around
    (a gap of exactly pi has cross 0; one or two directions always leave a gap >= pi).
    """
    dirs = set()
    for x, y in vectors:
        x, y = int(x), int(y)
        assert (x, y) != (0, 0), "zero vector"
        g = math.gcd(x, y)
        dirs.add((x // g, y // g))

    order = sorted(dirs, key=functools.cmp_to_key(_angle_cmp))
    m = len(order)
    for i in range(m):
        a, b = order[i], order[(i + 1) % m]
        if a[0] * b[1] - a[1] * b[0] <= 0:
            return False
    return True


def feasible_with_equalities(eqs, rows) -> bool:
    """Is there a real point x with ``a . x = c`` for every ``eqs`` row and ``a . x < c``
    for every ``rows`` row (integer rows ``(a_1, ..., a_k, c)``)?

    Each equality ``e`` with a non-zero coefficient ``e_j`` (made positive by negating
    the equality) eliminates variable j from every other row ``r`` as
    ``e_j r - r_j e``: a positive multiple of r minus a multiple of an equation, which
    keeps an equation an equation and a strict inequality strict on the solution set of
    ``e``, and is equivalent there. An equality left with no coefficient reads
    ``0 = c``. The strict rows left are decided by the Fourier-Motzkin elimination
    ``strictly_feasible``.
    """
    eqs = [tuple(int(v) for v in r) for r in eqs]
    rows = [tuple(int(v) for v in r) for r in rows]
    while eqs:
        e = eqs.pop()
        k = len(e) - 1
        piv = next((j for j in range(k) if e[j] != 0), None)
        if piv is None:
            if e[k] != 0:
                return False
            continue
        if e[piv] < 0:
            e = tuple(-v for v in e)

        def sub(r, e=e, piv=piv, k=k):
            out = tuple(e[piv] * r[j] - r[piv] * e[j] for j in range(k + 1))
            assert out[piv] == 0
            return _gcd_row(out[:piv] + out[piv + 1:])

        eqs = [sub(r) for r in eqs]
        rows = [sub(r) for r in rows]
    return strictly_feasible(rows)


def _contact_key(c):
    return (-1 if c.vertex is None else c.vertex, c.edge)


class Contact(NamedTuple):
    """One frictionless contact of a finger: at the concave vertex ``vertex`` with the
    inward normal of ``edge`` (one of the vertex's two edges; its line of force is the
    normal line of ``edge`` through the vertex), or, with ``vertex`` None, anywhere in
    the relative interior of ``edge`` (its line of force sweeps the open slab)."""

    vertex: int | None
    edge: int


# ------------------------------------------------------------------------------------
# the reference
# ------------------------------------------------------------------------------------

class SecondOrderReference:
    """Exact data of one polygon and the two decisions."""

    def __init__(self, vertices):
        self.vertices = [(float(x), float(y)) for x, y in vertices]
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

    # -- every minimal combination of two or three fingers ---------------------------

    def features(self) -> list[str]:
        """Edges ``e0 .. e{n-1}``, then the concave vertices, as names."""
        return [f"e{i}" for i in range(self.n)] + [f"v{v}" for v in self.concave]

    def contacts_of(self, name: str) -> list[Contact]:
        """The contacts of one finger: one for an edge, two for a concave vertex."""
        i = int(name[1:])
        if name[0] == "e":
            assert 0 <= i < self.n, name
            return [Contact(None, i)]
        assert i in self.concave, f"{name} is not a concave vertex"
        return [Contact(i, (i - 1) % self.n), Contact(i, i)]

    def contacts(self, multiset) -> list[Contact]:
        """Every contact of the multiset's fingers (a doubled edge gives two equal ones,
        one per finger)."""
        cache = self.__dict__.setdefault("_contacts_cache", {})
        out = []
        for f in multiset:
            if f not in cache:
                cache[f] = self.contacts_of(f)
            out.extend(cache[f])
        return out

    def normals_span(self, edges) -> bool:
        """``positively_spans_plane`` of the normals of the given edges, with the edge
        normals sorted by angle once per polygon (the same exact comparison)."""
        if getattr(self, "_rank", None) is None:
            dirs = {}
            for i, (x, y) in enumerate(self.normal):
                g = math.gcd(x, y)
                dirs.setdefault((x // g, y // g), []).append(i)
            order = sorted(dirs, key=functools.cmp_to_key(_angle_cmp))
            self._rank = [0] * self.n
            self._dir = order
            for r, d in enumerate(order):
                for i in dirs[d]:
                    self._rank[i] = r
        ranks = tuple(sorted({self._rank[e] for e in edges}))
        cache = self.__dict__.setdefault("_span_cache", {})
        if ranks not in cache:
            m = len(ranks)
            ok = True
            for i in range(m):
                a, b = self._dir[ranks[i]], self._dir[ranks[(i + 1) % m]]
                if a[0] * b[1] - a[1] * b[0] <= 0:
                    ok = False
                    break
            cache[ranks] = ok
        return cache[ranks]

    def _force_row(self, c: Contact):
        """The line of force of a vertex contact as an equality row
        ``cross(n, p - v) = 0``, i.e. ``-n_y x + n_x y = n_x v_y - n_y v_x``."""
        (nx, ny), (vx, vy) = self.normal[c.edge], self.V[c.vertex]
        return (-ny, nx, nx * vy - ny * vx)

    def concurrent(self, a: Contact, b: Contact, c: Contact) -> bool:
        """(C) for three contacts: their normals positively span the plane, their
        supporting lines form a triangular triple, and some placement makes the three
        lines of force meet: the fixed lines of the vertex contacts (equalities) and the
        open slabs of the edge contacts (strict inequalities) have a common point."""
        trio = tuple(sorted((a, b, c), key=_contact_key))
        cache = self.__dict__.setdefault("_concurrent_cache", {})
        if trio not in cache:
            cache[trio] = self._concurrent(trio)
        return cache[trio]

    def _concurrent(self, trio) -> bool:
        N = [self.normal[k.edge] for k in trio]
        for p, q in itertools.combinations(N, 2):
            if p[0] * q[1] - p[1] * q[0] == 0:
                return False  # parallel supporting lines: never triangular
        if not self.normals_span([k.edge for k in trio]):
            return False
        if not triangular([self.line(k.edge) for k in trio]):
            return False
        eqs = [self._force_row(k) for k in trio if k.vertex is not None]
        rows = [r for k in trio if k.vertex is None for r in self.slab_rows[k.edge]]
        return feasible_with_equalities(eqs, rows)

    def pinch(self, a: Contact, b: Contact) -> bool:
        """(P) for two contacts, without the spanning part: antiparallel normals, one
        common line of force for some placement, and each contact point strictly inside
        the open inner half-plane of the other contact's supporting line.

        The lines of force are then all parallel to the normal n of ``a``; a line of
        force is given by its offset ``s = u . p`` along ``u = (-n_y, n_x)``: a fixed
        offset for a vertex contact, an open interval (the edge projected on u) for an
        edge contact. The supporting lines are parallel to u, so for an edge contact
        any point of its supporting line (its first vertex) stands for its contact
        point in the half-plane test."""
        pair = tuple(sorted((a, b), key=_contact_key))
        cache = self.__dict__.setdefault("_pinch_cache", {})
        if pair not in cache:
            cache[pair] = self._pinch(*pair)
        return cache[pair]

    def _pinch(self, a: Contact, b: Contact) -> bool:
        na, nb = self.normal[a.edge], self.normal[b.edge]
        if na[0] * nb[1] - na[1] * nb[0] != 0 or na[0] * nb[0] + na[1] * nb[1] >= 0:
            return False
        u = (-na[1], na[0])

        def offsets(k):
            if k.vertex is not None:
                s = u[0] * self.V[k.vertex][0] + u[1] * self.V[k.vertex][1]
                return (s, s, True)  # closed: the single offset s
            p, q = self.V[k.edge], self.V[(k.edge + 1) % self.n]
            s0, s1 = u[0] * p[0] + u[1] * p[1], u[0] * q[0] + u[1] * q[1]
            assert s0 != s1
            return (min(s0, s1), max(s0, s1), False)  # open interval

        (lo_a, hi_a, pt_a), (lo_b, hi_b, pt_b) = offsets(a), offsets(b)
        if pt_a and pt_b:
            common = lo_a == lo_b
        elif pt_a:
            common = lo_b < lo_a < hi_b
        elif pt_b:
            common = lo_a < lo_b < hi_a
        else:
            common = max(lo_a, lo_b) < min(hi_a, hi_b)
        if not common:
            return False

        def point(k):
            return self.V[k.vertex] if k.vertex is not None else self.V[k.edge]

        def inside(p, k):
            (nx, ny), c = self.line(k.edge)
            return nx * p[0] + ny * p[1] > c

        return inside(point(a), b) and inside(point(b), a)

    def _form_reference(self):
        if getattr(self, "_form", None) is None:
            from .enumerate_form import FormReference
            self._form = FormReference(self.vertices)
            assert sorted(self._form.concave) == sorted(self.concave)
        return self._form

    def form_closure(self, multiset) -> bool:
        """(F) by the exact per-candidate decision of the form-closure reference
        (``enumerate_form.FormReference.decide``: LP for a strictly positive equilibrium
        of the endpoint and vertex wrenches, then the lattice rank proof)."""
        FR = self._form_reference()
        fids = tuple(sorted(FR.fid(f) for f in multiset))
        return FR.decide(fids)[0]

    def ways(self, multiset) -> frozenset:
        """How some placement of the multiset's fingers is second-order immobile:
        a subset of {CONCURRENT, PINCH, FORM_CLOSURE}; empty when it does not admit.

        Every one of (F), (C) and (P) needs the normals of all contacts to positively
        span the plane (form closure projects onto the force plane; the three normals of
        (C) are among them), so that is tested first. (F) is decided only when neither
        (C) nor (P) holds (it is the costly LP), so FORM_CLOSURE in the answer means
        "form closure is the only way"."""
        K = self.contacts(multiset)
        if not self.normals_span([k.edge for k in K]):
            return frozenset()
        out = set()
        if any(self.concurrent(*t) for t in itertools.combinations(K, 3)):
            out.add(CONCURRENT)
        if any(self.pinch(*p) for p in itertools.combinations(K, 2)):
            out.add(PINCH)
        if not out and sum(2 if f[0] == "v" else 1 for f in multiset) >= 4 \
                and self.form_closure(multiset):
            out.add(FORM_CLOSURE)
        return frozenset(out)

    def multisets(self, k: int):
        """Canonical multisets of k <= 3 fingers: an edge at most twice (three fingers
        on one edge have one normal direction), a vertex once (a second finger there
        repeats its contacts, so it is never minimal)."""
        assert 1 <= k <= 3
        # the features are in canonical order, so every combination is canonical and
        # equal entries are neighbours
        for combo in itertools.combinations_with_replacement(self.features(), k):
            if any(a == b and (a[0] == "v" or a == c)
                   for a, b, c in zip(combo, combo[1:], combo[2:] + (None,))):
                continue
            yield combo

    @staticmethod
    def sub_multisets(multiset):
        """The distinct sub-multisets with one finger fewer."""
        out = [multiset[:i] + multiset[i + 1:] for i in range(len(multiset))
               if i == 0 or multiset[i] != multiset[i - 1]]
        return out

    def minimal_all(self, max_fingers: int = 3) -> dict[tuple[str, ...], frozenset]:
        """Every minimal multiset of at most ``max_fingers`` (2 or 3) fingers that admits
        second-order immobility, with its ``ways``: it admits and no proper
        sub-multiset does. Single fingers are decided too (they never admit)."""
        admits = set()  # the admitting multisets of fewer than max_fingers fingers
        out = {}
        for k in range(1, max_fingers + 1):
            for ms in self.multisets(k):
                if any(s in admits for s in self.sub_multisets(ms)):
                    if k < max_fingers:
                        admits.add(ms)  # admits, not minimal (supersets keep immobility)
                    continue
                w = self.ways(ms)
                if w:
                    out[ms] = w
                    if k < max_fingers:
                        admits.add(ms)
        return out

    def result_all(self, max_fingers: int = 3) -> dict[str, set[tuple[str, ...]]]:
        out = {t: set() for t in ALL_TYPES}
        for ms in self.minimal_all(max_fingers):
            out.setdefault(combination_type(ms), set()).add(ms)
        return out


def second_order_reference(vertices) -> dict[str, set[tuple[str, ...]]]:
    """``{"3e": {("e0", "e1", "e2"), ...}, "1v+1e": {("e5", "v3"), ...}}``: every edge
    triple satisfying Lemma 6.1 and every (concave vertex, edge) pair satisfying
    Lemma 6.5, as canonical feature-name tuples."""
    return SecondOrderReference(vertices).result()


def second_order_reference_all(vertices, max_fingers: int = 3) -> dict[str, set[tuple[str, ...]]]:
    """Every minimal combination of at most ``max_fingers`` (2 or 3) frictionless fingers
    that immobilizes the polygon to second order, by type: ``{"1v+1e": {...}, "2v":
    ..., "3e": ..., "1v+2e": ..., "1v+2e(1x2)": ..., "2v+1e": ..., "3v": ...}`` (every key
    present; a type outside ``ALL_TYPES`` would get its own key, and means a bug)."""
    return SecondOrderReference(vertices).result_all(max_fingers)
