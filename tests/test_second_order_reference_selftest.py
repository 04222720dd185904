"""Self-test of the brute-force second-order reference ``reference/enumerate_second_order.py``.

The reference is what the second-order enumerator is compared with on every run, so it
is checked here on its own:

* every triangle (random floats and integers, both orientations, acute, right and
  obtuse, slivers) has exactly the triple {e0, e1, e2} and nothing else; a rectangle
  and every rectilinear polygon have nothing;
* two hand-made polygons with hand-computed answers: a pair that holds and two that do
  not (one fails the slab, one the cone), a triple that holds and a triangular triple
  whose slabs miss each other;
* the exact Fourier-Motzkin decision against an exact LP (maximal common slack, the
  simplex of ``reference/exact_lp.py``) and against sampled candidate points (averages of
  intersections of boundary lines), on random strict systems and on the slab triples of
  random polygons;
* the pairwise-intersection triangle criterion against a second formulation (the
  normals positively span the plane and the three open half-planes have a common point);
* the pair criterion (Lemma 6.1 with the two edges of v shrunk onto v) against the
  literal statement of Lemma 6.5 (the normal of e in the open cone of the negated
  normals of v's edges, v in the open simplex S(e));
* the triangle criterion against the exact second-order check ``Polygon.check``: with
  the fingers at the feet of the perpendiculars from a common point of the slabs (a
  concurrent placement, the only kind that can be in equilibrium) the check says
  second-order immobile exactly when the reference's triangle criterion holds;
* orientation and re-indexing: the reversed vertex list gives the mapped answer.
"""

from __future__ import annotations

import itertools
import random
import sys
from fractions import Fraction
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from immobilize import Polygon  # noqa: E402

from reference.enumerate_second_order import (  # noqa: E402
    SecondOrderReference,
    canonical,
    second_order_reference,
    strictly_feasible,
    triangular,
)
from reference.exact_lp import OPTIMAL, maximize, positively_spans  # noqa: E402
from reference.polygons import (  # noqa: E402
    comb,
    histogram,
    is_simple,
    polygon,
    polyomino,
    polyomino_unit,
    slit,
    star,
    star_int,
    triangle,
)

EMPTY = {"3e": set(), "1v+1e": set()}
TRIPLE = {"3e": {("e0", "e1", "e2")}, "1v+1e": set()}

# Hand polygon 1 (counter-clockwise). Concave: v1 = (1, 0) (turn (1,0) -> (3,-1/2) is
# clockwise) and v4 = (2, 1), the bottom of the V notch between e3 and e4.
#   e0 (0,0)-(1,0)     n = (0, 1)       slab 0 < x < 1
#   e1 (1,0)-(4,-1/2)  n = (1/2, 3)     slab 0 < 3(x-1) - y/2 < 37/4
#   e2 (4,-1/2)-(4,3)  n = (-7/2, 0)
#   e3 (4,3)-(2,1)     n = (2, -2)      slab 3 < x + y < 7
#   e4 (2,1)-(0,3)     n = (-2, -2)
#   e5 (0,3)-(0,0)     n = (3, 0)
# v4: -n3 = (-2, 2), -n4 = (2, 2); the open cone they span is {|x| < y}.
#   (e1, v4): n1 = (1/2, 3) is in the cone; (v4 - v1).d1 = (1,1).(3,-1/2) = 5/2 in
#             (0, 37/4); n1.(v4 - v1) = 7/2 > 0: holds.
#   (e0, v4): n0 = (0, 1) in the cone, v4 in H(e0), but x = 2 is not in (0, 1): fails.
#   (e2, v4), (e5, v4): horizontal normals, not in the cone: fail.
# v1: -n0 = (0,-1), -n1 = (-1/2,-3): a thin downward cone, which no edge normal enters.
# So the pairs are exactly {(e1, v4)}.
# Triple (e0, e2, e3): n0 + n2 * 2/7 + n3 / 2 = 0 (positive span); the lines y = 0, x = 4,
# y = x - 1 meet pairwise in (4,0), (1,0), (4,3), inside H of the third edge each
# (n3.(4,0) = 8 > 2, n2.(1,0) = -7/2 > -14, 3 > 0); (9/10, 29/10) is in all three slabs.
HAND_PAIR = [(0.0, 0.0), (1.0, 0.0), (4.0, -0.5), (4.0, 3.0), (2.0, 1.0), (0.0, 3.0)]

# Hand polygon 2 (counter-clockwise, convex except nothing: all turns left).
#   e1 (9,-1)-(11,-1)  n = (0, 2)   slab 9 < x < 11,      H: y > -1
#   e2 (11,-1)-(20,0)  n = (-1, 9)  slab 98 < 9x + y < 180, H: -x + 9y > -20
#   e3 (20,0)-(19,1)   n = (-1,-1)  slab 18 < x - y < 20, H: x + y < 20
#   e5 (0,1)-(0,0)     n = (1, 0)   slab 0 < y < 1,       H: x > 0
# (e1, e3, e5): the lines y = -1, x + y = 20, x = 0 bound the triangle (0,-1), (21,-1),
# (0,20) (each vertex strictly inside the third half-plane): triangular; but the slabs
# need x < 11 and x - y > 18 with y > 0: empty.
# (e2, e3, e5): lines meet in (20,0), (0,-20/9), (0,20), each inside the third H;
# (19, 1/2) is in all three slabs: holds.
HAND_TRIPLE = [(0.0, 0.0), (9.0, -1.0), (11.0, -1.0), (20.0, 0.0), (19.0, 1.0), (0.0, 1.0)]

# Touching slabs (counter-clockwise; straight vertices v1 and v5, concave v2 = (4, 0)).
#   e0 (0,0)-(1,0)   slab 0 < x < 1,      H: y > 0
#   e2 (4,0)-(3,-1)  slab 2 < x + y < 4,  H: x - y > 4
#   e4 (6,-1)-(6,0)  slab -1 < y < 0,     H: x < 6
#   e5 (6,0)-(6,1)   slab 0 < y < 1,      H: x < 6
# (e0, e2, e5): triangular (the lines meet in (4,0), (6,0), (6,2), each inside the
# third H), but the closed slabs meet only in (1, 1): the open ones do not.
# (e5, v2) and (e4, v2): the normal (-1, 0) is in the cone of -n1 = (0,-1) and
# -n2 = (-1, 1), but v2 = (4, 0) lies on the boundary line y = 0 of both slabs: fail.
TOUCH = [(0.0, 0.0), (1.0, 0.0), (4.0, 0.0), (3.0, -1.0), (6.0, -1.0), (6.0, 0.0), (6.0, 1.0),
         (0.0, 1.0)]

# Concurrent supporting lines (counter-clockwise crown): e0 on y = 0 (H: y > 0), e4 on
# y = x (H: x - y > 0), e7 on y = -x (H: x + y < 0) all pass through the origin, so the
# triangle of (e0, e4, e7) is a point; the slabs -1 < x < 1, 10 < x + y < 12,
# 10 < y - x < 12 meet (around (0, 11)).
CONCURRENT = [(-1.0, 0.0), (1.0, 0.0), (8.0, 0.0), (8.0, 7.0), (6.0, 6.0), (5.0, 5.0),
              (0.0, 10.0), (-5.0, 5.0), (-6.0, 6.0), (-8.0, 7.0), (-8.0, 0.0)]

HAND_PARTS = [("hand-pair", HAND_PAIR), ("hand-triple", HAND_TRIPLE), ("touch", TOUCH),
              ("concurrent", CONCURRENT)]


# ------------------------------------------------------------------------------------
# independent helpers
# ------------------------------------------------------------------------------------

def _lp_point(rows):
    """A point strictly satisfying every ``a x + b y < c`` (Fractions), or None: maximise
    a common slack s <= 1 with ``a x + b y + s <= c`` by the exact simplex (x and y
    split into non-negative parts)."""
    A_ub, b_ub = [], []
    for a, b, c in rows:
        A_ub.append([a, -a, b, -b, 1])
        b_ub.append(c)
    A_ub.append([0, 0, 0, 0, 1])
    b_ub.append(1)
    res = maximize([0, 0, 0, 0, 1], A_ub=A_ub, b_ub=b_ub)
    if res.status != OPTIMAL or res.value <= 0:
        return None
    x = res.x[0] - res.x[1]
    y = res.x[2] - res.x[3]
    assert all(a * x + b * y < c for a, b, c in rows)
    return (x, y)


def _satisfies(rows, p):
    return all(a * p[0] + b * p[1] < c for a, b, c in rows)


def _sampled_point(rows, box=None):
    """A strictly feasible point among the corners of the closed region (intersections of
    two boundary lines satisfying every row with <=) and the averages of two or three of
    them, or None. An open bounded convex polygon contains the centroid of any three
    non-collinear corners, so for a bounded region (or with ``box``: |x|, |y| < box
    added) None means infeasible; a point found is checked, so it always means feasible.
    """
    if box is not None:
        rows = list(rows) + [(1, 0, box), (-1, 0, box), (0, 1, box), (0, -1, box)]
    corners = []
    for (a1, b1, c1), (a2, b2, c2) in itertools.combinations(rows, 2):
        det = a1 * b2 - a2 * b1
        if det:
            p = (Fraction(c1 * b2 - c2 * b1, det), Fraction(a1 * c2 - a2 * c1, det))
            if all(a * p[0] + b * p[1] <= c for a, b, c in rows):
                corners.append(p)
    corners = list(dict.fromkeys(corners))
    for k in (1, 2, 3):
        for combo in itertools.combinations(corners, k):
            p = (sum(q[0] for q in combo) / k, sum(q[1] for q in combo) / k)
            if _satisfies(rows, p):
                return p
    return None


def _half_plane_rows(lines):
    # n . p > c  <=>  -n . p < -c
    return [(-n[0], -n[1], -c) for n, c in lines]


def _in_open_cone(w, u1, u2):
    """w = l1 u1 + l2 u2 with l1, l2 > 0 (Cramer; u1, u2 not parallel)."""
    det = u1[0] * u2[1] - u1[1] * u2[0]
    if det == 0:
        return False
    l1 = Fraction(w[0] * u2[1] - w[1] * u2[0], det)
    l2 = Fraction(u1[0] * w[1] - u1[1] * w[0], det)
    return l1 > 0 and l2 > 0


def _lemma_6_5(R: SecondOrderReference, v, e) -> bool:
    """Lemma 6.5 as stated: eta_e in Cone^-(eta'_v, eta''_v) and v in S(e) = s(e) & H(e)."""
    n = R.n
    m1, m2 = R.normal[(v - 1) % n], R.normal[v]
    cone = _in_open_cone(R.normal[e], (-m1[0], -m1[1]), (-m2[0], -m2[1]))
    x, y = R.V[v]
    (nx, ny), c = R.line(e)
    in_h = nx * x + ny * y > c
    (r1, r2) = R.slab_rows[e]
    in_slab = _satisfies([r1, r2], (x, y))
    return cone and in_h and in_slab


def _random_rows(rng, m):
    rows = []
    for _ in range(m):
        a = rng.choice([0, 0, rng.randint(-5, 5)])
        b = rng.choice([0, rng.randint(-5, 5), rng.randint(-5, 5)])
        c = rng.randint(-8, 8)
        rows.append((a, b, c))
    return rows


def _finger(e, t):
    t = Fraction(t)
    return f"e{e}:{t.numerator}/{t.denominator}"


def _foot_t(R, p, e):
    """Parameter of the foot of the perpendicular from p (integer frame) on edge e."""
    (ax, ay), (dx, dy) = R.V[e], R.d[e]
    return Fraction((p[0] - ax) * dx + (p[1] - ay) * dy, dx * dx + dy * dy)


def _random_parts(seed, count):
    rng = random.Random(seed)
    gens = [lambda r: star(r, n=r.randint(3, 9)), lambda r: star_int(r, n=r.randint(3, 9)),
            lambda r: comb(r, teeth=r.randint(2, 3), saw=True), triangle]
    out = []
    for k in range(count):
        P = polygon(gens[k % len(gens)], rng.randrange(2 ** 32))
        out.append(P[::-1] if k % 3 == 1 else P)
    return out


# ------------------------------------------------------------------------------------
# hand-derived answers
# ------------------------------------------------------------------------------------

def _angle_kind(P):
    V = [(Fraction(x), Fraction(y)) for x, y in P]
    dots = []
    for i in range(3):
        a, b, c = V[i - 1], V[i], V[(i + 1) % 3]
        dots.append((a[0] - b[0]) * (c[0] - b[0]) + (a[1] - b[1]) * (c[1] - b[1]))
    if min(dots) < 0:
        return "obtuse"
    if min(dots) == 0:
        return "right"
    return "acute"


def test_every_triangle_has_exactly_its_one_triple():
    rng = random.Random(0x7A1)
    kinds = {"obtuse": 0, "acute": 0, "right": 0}
    orient = {True: 0, False: 0}
    tested = 0
    while tested < 200:
        P = triangle(rng) if tested % 2 else [(rng.uniform(-5, 5), rng.uniform(-5, 5))
                                              for _ in range(3)]
        if not is_simple(P):
            continue
        if rng.random() < 0.5:
            P = P[::-1]
        R = SecondOrderReference(P)
        assert R.concave == []
        assert R.result() == TRIPLE, P
        assert R.triangular_triple((0, 1, 2)) and R.slabs_meet((0, 1, 2))
        kinds[_angle_kind(P)] += 1
        orient[R.ccw] += 1
        tested += 1
    # a very obtuse and a very thin one by hand
    for P in ([(0.0, 0.0), (10.0, 0.0), (5.0, 0.01)], [(0.0, 0.0), (1.0, 0.0), (-3.0, 0.5)],
              [(0.0, 0.0), (1.0, 0.0), (0.5, 2.0 ** -30)], [(0.0, 0.0), (0.0, 3.0), (4.0, 0.0)]):
        assert second_order_reference(P) == TRIPLE, P
        assert second_order_reference(P[::-1]) == TRIPLE, P
    assert kinds["obtuse"] > 20 and kinds["acute"] > 20 and kinds["right"] > 0, kinds
    assert orient[True] > 50 and orient[False] > 50, orient


def test_rectangle_and_rectilinear_polygons_have_nothing():
    for P in ([(0.0, 0.0), (4.0, 0.0), (4.0, 1.0), (0.0, 1.0)],
              [(0.0, 0.0), (0.0, 1.0), (4.0, 1.0), (4.0, 0.0)]):
        assert second_order_reference(P) == EMPTY
    rng = random.Random(0x5EC)
    gens = [polyomino, polyomino_unit, histogram, lambda r: comb(r, saw=False), slit]
    concave_seen = tested = 0
    for k in range(40):
        P = polygon(gens[k % len(gens)], rng.randrange(2 ** 32))
        if k % 2:
            P = P[::-1]
        R = SecondOrderReference(P)
        if not all(dx == 0 or dy == 0 for dx, dy in R.d):
            continue  # e.g. a comb whose last tooth ends at 3.6e-15 instead of 0
        tested += 1
        concave_seen += bool(R.concave)
        assert R.result() == EMPTY, P
    assert tested >= 30 and concave_seen >= 20, (tested, concave_seen)


def test_hand_made_pairs():
    assert is_simple(HAND_PAIR)
    for P, flip in ((HAND_PAIR, False), (HAND_PAIR[::-1], True)):
        R = SecondOrderReference(P)
        n = R.n
        v = (lambda i: n - 1 - i) if flip else (lambda i: i)
        e = (lambda i: (n - 2 - i) % n) if flip else (lambda i: i)
        assert R.ccw is (not flip)
        assert sorted(R.concave) == sorted([v(1), v(4)])
        # (e1, v4) holds
        assert R.vertex_in_slab(v(4), e(1)) and R.vertex_lines_triangular(v(4), e(1))
        assert R.pair_holds(v(4), e(1))
        # (e0, v4): the cone and H hold, the slab does not
        assert not R.vertex_in_slab(v(4), e(0)) and R.vertex_lines_triangular(v(4), e(0))
        assert not R.pair_holds(v(4), e(0))
        # (e2, v4): v4 is in the slab of e2 (-1/2 < 1 < 3) but the normal is horizontal
        assert R.vertex_in_slab(v(4), e(2)) and not R.vertex_lines_triangular(v(4), e(2))
        assert not R.pair_holds(v(4), e(2))
        assert R.pairs() == {canonical((f"e{e(1)}", f"v{v(4)}"))}
        assert canonical((f"e{e(0)}", f"e{e(2)}", f"e{e(3)}")) in R.triples()


def test_hand_made_triples():
    assert is_simple(HAND_TRIPLE)
    R = SecondOrderReference(HAND_TRIPLE)
    assert R.ccw and R.concave == []
    # the integer frame is the float frame here (vertex 0 at the origin, integers)
    assert R.V == [(int(x), int(y)) for x, y in HAND_TRIPLE]
    assert R.triangular_triple((1, 3, 5)) and not R.slabs_meet((1, 3, 5))
    assert not R.triple_holds(1, 3, 5)
    assert R.triangular_triple((2, 3, 5)) and R.slabs_meet((2, 3, 5))
    rows = [r for e in (2, 3, 5) for r in R.slab_rows[e]]
    assert _satisfies(rows, (Fraction(19), Fraction(1, 2)))
    got = R.triples()
    assert ("e2", "e3", "e5") in got and ("e1", "e3", "e5") not in got
    # e1 and e4 are parallel: no triple holds both
    assert not any({"e1", "e4"} <= set(t) for t in got)


def test_touching_slabs_and_concurrent_lines():
    assert is_simple(TOUCH) and is_simple(CONCURRENT)
    R = SecondOrderReference(TOUCH)
    assert R.ccw and R.concave == [2]
    assert R.triangular_triple((0, 2, 5)) and not R.slabs_meet((0, 2, 5))
    rows = [r for e in (0, 2, 5) for r in R.slab_rows[e]]
    assert all(a + b <= c for a, b, c in rows)  # (1, 1) is in every closed slab
    for e in (4, 5):
        assert R.vertex_lines_triangular(2, e) and not R.vertex_in_slab(2, e)
        assert not R.pair_holds(2, e)
    assert ("e0", "e2", "e5") not in R.triples() and R.pairs() == set()
    R = SecondOrderReference(CONCURRENT)
    assert R.ccw
    assert R.slabs_meet((0, 4, 7)) and not R.triangular_triple((0, 4, 7))
    rows = [r for e in (0, 4, 7) for r in R.slab_rows[e]]
    # vertex 0 is the origin of the integer frame: (0, 11) is (1, 11) there
    assert _satisfies(rows, (Fraction(1), Fraction(11)))
    assert ("e0", "e4", "e7") not in R.triples()


# ------------------------------------------------------------------------------------
# Fourier-Motzkin against an exact LP and against sampled points
# ------------------------------------------------------------------------------------

def test_fourier_motzkin_small_hand_cases():
    assert strictly_feasible([])
    assert strictly_feasible([(0, 0, 1)])
    assert not strictly_feasible([(0, 0, 0)])
    assert not strictly_feasible([(1, 0, 0), (-1, 0, 0)])  # x < 0 and x > 0
    assert strictly_feasible([(1, 0, 1), (-1, 0, 0)])  # 0 < x < 1
    assert not strictly_feasible([(1, 0, 1), (-1, 0, -1)])  # 1 < x < 1
    assert not strictly_feasible([(1, -1, 0), (-1, 1, 0)])  # x < y < x
    assert strictly_feasible([(1, -1, 0), (-1, 1, 1)])  # x < y < x + 1
    assert strictly_feasible([(0, 1, 0)])  # y < 0, x free
    assert not strictly_feasible([(0, 1, 0), (0, -1, 0), (1, 0, 5)])
    # a triangle and its degenerate (zero-area) version
    assert strictly_feasible([(-1, 0, 0), (0, -1, 0), (1, 1, 1)])
    assert not strictly_feasible([(-1, 0, 0), (0, -1, 0), (1, 1, 0)])


def test_fourier_motzkin_agrees_with_exact_lp_and_samples():
    rng = random.Random(0xF4)
    yes = no = sampled = 0
    for _ in range(400):
        rows = _random_rows(rng, rng.randint(1, 6))
        fm = strictly_feasible(rows)
        p = _lp_point(rows)
        assert fm == (p is not None), rows
        # |c| <= 8 and |a|, |b| <= 5: a non-empty region has points with |x|, |y| < 1000
        # (its corners are within 80 of the origin, its bounding lines within 8)
        assert fm == (_sampled_point(rows, box=1000) is not None), rows
        yes += fm
        no += not fm
    assert yes > 80 and no > 80, (yes, no)


def test_slab_decision_agrees_with_exact_lp_and_samples():
    yes = no = sampled = 0
    for P in _random_parts(0x51AB, 24):
        R = SecondOrderReference(P)
        for tri in itertools.combinations(range(R.n), 3):
            rows = [r for e in tri for r in R.slab_rows[e]]
            fm = R.slabs_meet(tri)
            assert fm == (_lp_point(rows) is not None), (P, tri)
            dirs = [R.d[e] for e in tri]
            bounded = any(a[0] * b[1] - a[1] * b[0] for a, b in itertools.combinations(dirs, 2))
            if bounded:  # two crossing slabs: the region is bounded
                assert fm == (_sampled_point(rows) is not None), (P, tri)
                sampled += 1
            yes += fm
            no += not fm
    assert yes > 100 and no > 100 and sampled > 200, (yes, no, sampled)


# ------------------------------------------------------------------------------------
# the triangle and pair criteria against second formulations
# ------------------------------------------------------------------------------------

def test_triangle_criterion_is_positive_span_plus_common_point():
    rng = random.Random(0x7B)
    yes = no = 0
    for _ in range(1500):
        lines = []
        for _ in range(3):
            nvec = (0, 0)
            while nvec == (0, 0):
                nvec = (rng.randint(-4, 4), rng.randint(-4, 4))
            lines.append((nvec, rng.randint(-6, 6)))
        crit = triangular(lines)
        other = positively_spans([n for n, _ in lines], d=2) and \
            strictly_feasible(_half_plane_rows(lines))
        assert crit == other, lines
        yes += crit
        no += not crit
    assert yes > 100 and no > 100, (yes, no)


def test_polygon_triples_triangle_criterion_second_formulation():
    checked = yes = 0
    for P in _random_parts(0x7C, 40):
        R = SecondOrderReference(P)
        for tri in itertools.combinations(range(R.n), 3):
            lines = [R.line(e) for e in tri]
            other = positively_spans([n for n, _ in lines], d=2) and \
                _lp_point(_half_plane_rows(lines)) is not None
            assert R.triangular_triple(tri) == other, (P, tri)
            checked += 1
            yes += other
    assert checked > 300 and yes > 50, (checked, yes)


def test_pair_criterion_is_lemma_6_5():
    pairs = holds = 0
    for P in _random_parts(0x65, 120):
        R = SecondOrderReference(P)
        for v in R.concave:
            for e in range(R.n):
                assert R.pair_holds(v, e) == _lemma_6_5(R, v, e), (P, v, e)
                pairs += 1
                holds += R.pair_holds(v, e)
    assert pairs > 300 and holds > 20, (pairs, holds)


def test_concave_vertices_are_the_reflex_ones():
    # An L-shape (ccw and cw) and a collinear run: straight vertices are not concave.
    L = [(0.0, 0.0), (3.0, 0.0), (3.0, 1.0), (1.0, 1.0), (1.0, 3.0), (0.0, 3.0)]
    assert SecondOrderReference(L).concave == [3]
    assert SecondOrderReference(L[::-1]).concave == [2]
    run = [(0.0, 0.0), (2.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)]
    assert SecondOrderReference(run).concave == []
    assert SecondOrderReference(run[::-1]).concave == []
    for P in _random_parts(0xCC, 30):
        R = SecondOrderReference(P)
        assert R.concave == [i for i in Polygon(P).concave_vertices.tolist()], P


# ------------------------------------------------------------------------------------
# against the exact single-grasp check
# ------------------------------------------------------------------------------------

def test_concurrent_placements_agree_with_the_exact_check():
    """For every triple whose slabs meet, the fingers at the feet of the perpendiculars
    from a common point of the slabs (an LP point) are second-order immobile by
    ``Polygon.check`` exactly when the reference's triangle criterion holds; the same for
    the pair at v and the foot of v on e when v is in the slab."""
    triples = {True: 0, False: 0}
    pairs = {True: 0, False: 0}
    for P in _random_parts(0xC4EC, 80):
        R = SecondOrderReference(P)
        part = Polygon(P)
        for tri in itertools.combinations(range(R.n), 3):
            rows = [r for e in tri for r in R.slab_rows[e]]
            p = _lp_point(rows)
            assert (p is not None) == R.slabs_meet(tri)
            if p is None:
                continue
            ts = [_foot_t(R, p, e) for e in tri]
            assert all(0 < t < 1 for t in ts)
            res = part.check([_finger(e, t) for e, t in zip(tri, ts)])
            want = R.triangular_triple(tri)
            assert res.second_order == want, (P, tri, ts, res)
            assert not res.form_closure
            triples[want] += 1
        for v in R.concave:
            for e in range(R.n):
                if not R.vertex_in_slab(v, e):
                    continue
                t = _foot_t(R, R.V[v], e)
                assert 0 < t < 1
                res = part.check([_finger(e, t), f"v{v}"])
                want = R.vertex_lines_triangular(v, e)
                assert res.second_order == want, (P, v, e, res)
                pairs[want] += 1
    assert triples[True] > 50 and triples[False] > 20, triples
    assert pairs[True] > 10 and pairs[False] > 10, pairs


# ------------------------------------------------------------------------------------
# orientation and re-indexing
# ------------------------------------------------------------------------------------

def _reverse_names(names, n):
    out = []
    for f in names:
        i = int(f[1:])
        out.append(f"e{(n - 2 - i) % n}" if f[0] == "e" else f"v{n - 1 - i}")
    return canonical(out)


@pytest.mark.parametrize("seed", range(6))
def test_reversal_and_rotation_of_the_vertex_list(seed):
    rng = random.Random(seed)
    for P in _random_parts(rng.randrange(2 ** 32), 8):
        n = len(P)
        base = second_order_reference(P)
        rev = second_order_reference(P[::-1])
        for k in base:
            assert {_reverse_names(m, n) for m in rev[k]} == base[k], (P, k)
        s = rng.randrange(1, n) if n > 1 else 0
        rot = second_order_reference(P[s:] + P[:s])
        for k in base:
            mapped = {canonical(f"{f[0]}{(int(f[1:]) + s) % n}" for f in m) for m in rot[k]}
            assert mapped == base[k], (P, k, s)
