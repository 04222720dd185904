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

Every minimal combination (``minimal_all``, ``second_order_reference_all``):

* hand parts with hand-derived answers: the L shape (held only by its concave vertex
  pinching the bottom edge plus the left edge; the pinch alone fails because the normals
  do not span), a U slot (its walls push the arms apart and do not pinch, the walls of
  each arm do; exactly five three-finger grasps), two vertices by concurrent normals
  (a normal line of one vertex's edge through the other; shifted by 1/2 it fails), two
  vertices by a pinch, three vertices of an H, and a vertex with two fingers on one
  edge in form closure only (a C clip);
* single fingers, two edges, an edge with two fingers never admit;
* each piece against a second formulation: the angular span test against the exact LP,
  the common point with fixed lines against the exact LP with equality rows, the pinch
  against its case-by-case statement, the concurrent test of contact triples against
  Lemma 6.5 / the CSU triple test and against positive span + half-plane LP + LP
  common point; the generic decision restricted to "3e" and "1v+1e" against the lemma
  reference; the cached span test and the multiset generator against direct versions;
* against the exact check of single grasps: for every minimal combination of small
  mixed parts a placement built from each of its ways (the feet of an exact concurrent
  point, the common line of a pinch, the form-closure reference's witness) is
  second-order immobile by ``Polygon.check`` (and in form closure for that way), and
  multisets that do not admit fail at random placements.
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
    ALL_TYPES,
    CONCURRENT as BY_CONCURRENT,
    FORM_CLOSURE,
    PINCH,
    Contact,
    SecondOrderReference,
    canonical,
    combination_type,
    feasible_with_equalities,
    positively_spans_plane,
    second_order_reference,
    second_order_reference_all,
    strictly_feasible,
    triangular,
)
from reference.enumerate_form import FormReference  # noqa: E402
from reference.exact_lp import OPTIMAL, maximize, positively_spans  # noqa: E402
from reference.polygons import (  # noqa: E402
    comb,
    histogram,
    is_simple,
    parallel,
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

# --- hand parts for the other combination types (pinches, two vertices) -------------
#
# L shape (counter-clockwise), concave v3 = (1, 1). Inward normals: e0 (y = 0) (0, 1),
# e1 (x = 3) (-1, 0), e2 (y = 1, 1 < x < 3) (0, -1), e3 (x = 1, 1 < y < 3) (-1, 0),
# e4 (y = 3) (0, -1), e5 (x = 0) (1, 0). The finger at v3 is the contacts (v3, e2)
# (normal (0, -1), line of force x = 1) and (v3, e3) (normal (-1, 0), line of force
# y = 1).
# * (v3, e2) pinches e0: antiparallel, x = 1 lies in the slab 0 < x < 3 of e0, v3 is in
#   H(e0) (y = 1 > 0) and e0's line y = 0 is in H(e2) (y < 1): the lower arm is
#   squeezed between the vertex and the bottom. But v3 and e0 alone have the normals
#   (0, -1), (-1, 0), (0, 1): nothing points right, so {e0, v3} does not admit.
# * (v3, e3) pinches e5 (y = 1 in 0 < y < 3, x = 1 > 0), but again nothing points up.
# * {e0, e5, v3}: the pinch of (v3, e2) with e0, and the normals (0, -1), (-1, 0),
#   (0, 1), (1, 0) span: admits, and {e0, e5}, {e0, v3}, {e5, v3} do not (two edges
#   never; {e5, v3} has no upward normal). No other multiset can span: the only normals
#   pointing right and up are e5 and e0, a vertex is needed for four directions, and no
#   three pairwise non-parallel normals exist (so no concurrent triple).
#   So the answer is exactly {(e0, e5, v3)}, by a pinch (and in form closure too: the
#   form-closure reference's "1v+2e": 1 of the same part).
L_SHAPE = [(0.0, 0.0), (3.0, 0.0), (3.0, 1.0), (1.0, 1.0), (1.0, 3.0), (0.0, 3.0)]

# U shape (counter-clockwise) with a slot 1 < x < 3, y > 1. Inward normals: e0 (y = 0)
# (0, 1); e1 (x = 4) (-1, 0); e2 (y = 4, 3 < x < 4) (0, -1); e3 (x = 3, 1 < y < 4)
# (1, 0); e4 (y = 1, 1 < x < 3) (0, -1); e5 (x = 1, 1 < y < 4) (-1, 0); e6 (y = 4,
# 0 < x < 1) (0, -1); e7 (x = 0) (1, 0). Concave v4 = (3, 1) (contacts (v4, e3): normal
# (1, 0), (v4, e4): (0, -1)) and v5 = (1, 1) ((v5, e4): (0, -1), (v5, e5): (-1, 0)).
# * The slot walls e3 and e5 have antiparallel normals and overlapping y-ranges, but
#   they push the arms apart: e5's line x = 1 is not in H(e3) = {x > 3}: no pinch.
#   The walls of each arm pinch: e1 / e3 (x = 3 is in H(e1) = {x < 4}, x = 4 in H(e3)),
#   e5 / e7; and the bottom e0 pinches e2, e4, e6.
# * (v4, e3) pinches e1 (y = 1 in (0, 4), x = 3 < 4) but not e5: y = 1 is the end of
#   e5's range (1, 4), not inside it. Likewise (v5, e5) pinches e7, not e3.
# * (v4, e3) and (v5, e5) lie on one line y = 1 with antiparallel normals, but each is
#   outside the other's half-plane: no pinch.
# * No two fingers admit: v4 gives (1, 0), (0, -1), and spanning would need an edge
#   normal with x < 0 < y strictly; v5 likewise (x > 0, y > 0); {v4, v5} has no upward
#   normal. Three fingers need the only upward normal, e0, and a normal opposite each
#   remaining direction: {e0, e1, v4}, {e0, e5, v4} ((v4, e4) pinches e0), {e0, e3,
#   v5}, {e0, e7, v5} ((v5, e4) pinches e0) and {e0, v4, v5}; no concurrent triples
#   (rectilinear). Exactly these five, each by a pinch.
U_SLOT = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (3.0, 4.0), (3.0, 1.0), (1.0, 1.0), (1.0, 4.0),
          (0.0, 4.0)]

# A V notch over a step (counter-clockwise): concave v6 = (0, 0), the bottom of the notch
# (edges e5 (2,2)-(0,0), normal (2, -2), and e6 (0,0)-(-2,2), normal (-2, -2)), and
# concave v1 = (0, -2), the corner of the step (edges e0 (-3,-2)-(0,-2), normal (0, 3),
# line of force x = 0 at v1; e1 (0,-2)-(0,-3), normal (1, 0)).
# {v1, v6} by concurrent normals: the line of force x = 0 of (v1, e0) passes through v6,
# where both lines of force of v6 meet; the normals (1, -1), (-1, -1), (0, 1) span;
# v6 is in H(e0) (0 > -2): the lines y = x, y = -x, y = -2 bound a triangle. No pinch (no
# antiparallel normals) and no form closure (about the origin the four wrenches are
# (1, -1, 0), (-1, -1, 0), (0, 1, 0), (1, 0, 2): no negative torque).
# V_STEP_SHIFTED moves the step to x = 1/2: the line x = 1/2 misses v6, so {v1, v6}
# does not admit at all.
V_STEP = [(-3.0, -2.0), (0.0, -2.0), (0.0, -3.0), (3.0, -3.0), (3.0, 2.0), (2.0, 2.0),
          (0.0, 0.0), (-2.0, 2.0), (-3.0, 2.0)]
V_STEP_SHIFTED = [(-3.0, -2.0), (0.5, -2.0), (0.5, -3.0), (3.0, -3.0), (3.0, 2.0), (2.0, 2.0),
                  (0.0, 0.0), (-2.0, 2.0), (-3.0, 2.0)]

# Two V notches whose vertices squeeze the part along one diagonal (counter-clockwise):
# v2 = (0, -1) (edges e1 with normal (-1, 1) and e2 with (1, 1)) and v7 = (-2, 1)
# (edges e6 with normal (1, -1) and e7 with (-1, -1)). (v2, e1) and (v7, e6) have
# antiparallel normals, v7 - v2 = (-2, 2) is along them, v7 is in H(e1)
# (-x + y = 3 > -1) and v2 in H(e6) (x - y = 1 > -3): a pinch, and the four normals
# (-1, 1), (1, 1), (1, -1), (-1, -1) span: {v2, v7} admits by the pinch.
CROSS_NOTCHES = [(-4.0, -2.0), (-1.0, -2.0), (0.0, -1.0), (1.0, -2.0), (3.0, -2.0), (3.0, 2.0),
                 (-1.0, 2.0), (-2.0, 1.0), (-3.0, 2.0), (-4.0, 2.0)]

# H shape: the bridge 1 < x < 2, 1 < y < 2 between two posts; concave v2 = (1, 1),
# v3 = (2, 1), v8 = (2, 2), v9 = (1, 2). (v3, e2) (normal (0, 1)) and (v8, e8) (normal
# (0, -1)) squeeze the bridge along x = 2; {v2, v3, v8} spans ((-1, 0) from v2) and its
# pairs do not admit ({v2, v3}: nothing points down, {v3, v8}: nothing left, {v2, v8}:
# no pinch, no concurrent triple, and no equilibrium: the horizontal forces balance only
# with equal weights, and then the torques about the origin are -(l1 + l2) != 0).
H_SHAPE = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (2.0, 1.0), (2.0, 0.0), (3.0, 0.0), (3.0, 3.0),
           (2.0, 3.0), (2.0, 2.0), (1.0, 2.0), (1.0, 3.0), (0.0, 3.0)]

# A C clip (counter-clockwise): a V notch with apex v4 = (3, 1) in the top of the lower
# arm (edges e3 with normal (1, -1), e4 with (-1, -1)) under the lower side e7 of the
# upper arm, y = 4 for 1 < x < 6, normal (0, 1). The normal of e7 is in the cone of
# (-1, 1), (1, 1) and v4 is in the slab of e7, but not in H(e7) = {y > 4}: {v4, e7}
# fails Lemma 6.5. Two fingers on e7, at x1 < 3 < x2, and v4 spread the arms apart and
# are in form closure: about v4 the wrenches are (1, -1, 0), (-1, -1, 0),
# (0, 1, x1 - 3), (0, 1, x2 - 3), rank 3, and a = b, c + d = 2a,
# c (x1 - 3) + d (x2 - 3) = 0 has a positive solution. So {e7, e7, v4} is a minimal
# "1v+2e(1x2)", in form closure only (no pinch: nothing is antiparallel to the normals
# involved; no concurrent triple: the two fingers on e7 are parallel).
C_CLIP = [(0.0, 0.0), (6.0, 0.0), (6.0, 2.0), (4.0, 2.0), (3.0, 1.0), (2.0, 2.0), (1.0, 2.0),
          (1.0, 4.0), (6.0, 4.0), (6.0, 5.0), (0.0, 5.0)]

HAND_PARTS = [("hand-pair", HAND_PAIR), ("hand-triple", HAND_TRIPLE), ("touch", TOUCH),
              ("concurrent", CONCURRENT), ("L-shape", L_SHAPE), ("U-slot", U_SLOT),
              ("V-step", V_STEP), ("V-step-shifted", V_STEP_SHIFTED),
              ("cross-notches", CROSS_NOTCHES), ("H-shape", H_SHAPE), ("C-clip", C_CLIP)]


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


# ------------------------------------------------------------------------------------
# every minimal combination: hand cases
# ------------------------------------------------------------------------------------

def _empty_all():
    return {t: set() for t in ALL_TYPES}


def _answer(minimal):
    out = _empty_all()
    for ms in minimal:
        out[combination_type(ms)].add(ms)
    return out


def _quarter_turn(P):
    return [(-y, x) for x, y in P]


def _reverse_all(result, n):
    return {k: {_reverse_names(m, n) for m in v} for k, v in result.items()}


def test_l_shape_is_held_by_a_vertex_pinch_and_a_third_edge():
    R = SecondOrderReference(L_SHAPE)
    assert R.ccw and R.concave == [3]
    assert R.contacts_of("v3") == [Contact(3, 2), Contact(3, 3)]
    # (v3, e2) pinches e0, (v3, e3) pinches e5; nothing else pinches a vertex contact
    assert R.pinch(Contact(3, 2), Contact(None, 0))
    assert R.pinch(Contact(None, 0), Contact(3, 2))  # symmetric
    assert R.pinch(Contact(3, 3), Contact(None, 5))
    assert not R.pinch(Contact(3, 2), Contact(None, 4))  # equal normals
    assert not R.pinch(Contact(3, 3), Contact(None, 1))  # equal normals
    # e1 (x = 3, 0 < y < 1) and e5 (x = 0, 0 < y < 3): the lower arm, squeezed
    assert R.pinch(Contact(None, 1), Contact(None, 5))
    # e0 and e2 squeeze the lower arm, e0 and e4 the whole part
    assert R.pinch(Contact(None, 0), Contact(None, 2)) and R.pinch(Contact(None, 0), Contact(None, 4))
    # P fails for {e0, v3} only because the normals do not span
    assert not positively_spans_plane([R.normal[c.edge] for c in R.contacts(("e0", "v3"))])
    assert R.ways(("e0", "v3")) == frozenset()
    assert R.ways(("e5", "v3")) == frozenset()
    assert R.ways(("e0", "e5", "v3")) == {PINCH}
    assert R.form_closure(("e0", "e5", "v3"))  # F holds as well
    want = _answer([("e0", "e5", "v3")])
    assert R.result_all() == want
    assert R.minimal_all() == {("e0", "e5", "v3"): {PINCH}}
    n = len(L_SHAPE)
    assert second_order_reference_all(L_SHAPE[::-1]) == _reverse_all(want, n)
    assert second_order_reference_all(_quarter_turn(L_SHAPE)) == want
    # a three-finger grasp: nothing with two
    assert all(not v for v in second_order_reference_all(L_SHAPE, max_fingers=2).values())


def test_u_slot_walls_do_not_pinch_the_arm_walls_do():
    R = SecondOrderReference(U_SLOT)
    assert R.ccw and R.concave == [4, 5]
    E = [Contact(None, i) for i in range(8)]
    assert not R.pinch(E[3], E[5])  # the slot walls push the arms apart
    assert R.pinch(E[1], E[3]) and R.pinch(E[5], E[7]) and R.pinch(E[1], E[7])
    assert R.pinch(E[0], E[2]) and R.pinch(E[0], E[4]) and R.pinch(E[0], E[6])
    assert not R.pinch(E[2], E[4]) and not R.pinch(E[1], E[5])  # equal normals
    v4x, v4y, v5y, v5x = Contact(4, 3), Contact(4, 4), Contact(5, 4), Contact(5, 5)
    assert R.pinch(v4x, E[1]) and not R.pinch(v4x, E[5])  # y = 1 is an end of e5's range
    assert R.pinch(v5x, E[7]) and not R.pinch(v5x, E[3])
    assert R.pinch(v4y, E[0]) and R.pinch(v5y, E[0])
    assert not R.pinch(v4x, v5x)  # one line y = 1, but pushing apart
    # {e0, e4}: a pinch, but two normals never span
    assert R.ways(("e0", "e4")) == frozenset()
    want = [("e0", "e1", "v4"), ("e0", "e5", "v4"), ("e0", "e3", "v5"), ("e0", "e7", "v5"),
            ("e0", "v4", "v5")]
    assert R.minimal_all() == {canonical(m): {PINCH} for m in want}
    assert R.result_all() == _answer(canonical(m) for m in want)
    n = len(U_SLOT)
    assert second_order_reference_all(U_SLOT[::-1]) == _reverse_all(R.result_all(), n)


def test_two_vertices_by_concurrent_normals_and_by_a_pinch():
    R = SecondOrderReference(V_STEP)
    assert R.ccw and R.concave == [1, 6]
    assert R.concurrent(Contact(1, 0), Contact(6, 5), Contact(6, 6))
    assert not R.concurrent(Contact(1, 1), Contact(6, 5), Contact(6, 6))  # (1, 0) does not span
    assert not R.form_closure(("v1", "v6"))
    assert R.ways(("v1", "v6")) == {BY_CONCURRENT}
    # v6 is on the slab boundary x = 0 of e0: the edge finger cannot replace v1
    assert not R.vertex_in_slab(6, 0) and R.ways(("e0", "v6")) == frozenset()
    res = R.result_all()
    assert res["2v"] == {("v1", "v6")} and res["1v+1e"] == set()
    S = SecondOrderReference(V_STEP_SHIFTED)
    assert S.concave == [1, 6]
    assert not S.concurrent(Contact(1, 0), Contact(6, 5), Contact(6, 6))
    assert S.ways(("v1", "v6")) == frozenset() and not S.form_closure(("v1", "v6"))
    assert S.result_all()["2v"] == set()
    # the pinch of two vertices
    C = SecondOrderReference(CROSS_NOTCHES)
    assert C.ccw and C.concave == [2, 7]
    assert C.pinch(Contact(2, 1), Contact(7, 6))
    assert not C.pinch(Contact(2, 2), Contact(7, 7))  # antiparallel, but not on one line
    assert C.ways(("v2", "v7")) == {PINCH}
    assert C.result_all()["2v"] == {("v2", "v7")}
    # H: three vertices by a pinch of two of them
    H = SecondOrderReference(H_SHAPE)
    assert H.concave == [2, 3, 8, 9]
    assert H.pinch(Contact(3, 2), Contact(8, 8))
    assert not H.pinch(Contact(2, 2), Contact(8, 8))  # (1, 1) and (2, 2): not on one line
    for pair in (("v2", "v3"), ("v3", "v8"), ("v2", "v8")):
        assert H.ways(pair) == frozenset(), pair
    assert not H.form_closure(("v2", "v8"))
    assert H.ways(("v2", "v3", "v8")) == {PINCH}
    assert ("v2", "v3", "v8") in H.result_all()["3v"]


def test_a_vertex_and_two_fingers_on_one_edge_in_form_closure():
    R = SecondOrderReference(C_CLIP)
    assert R.ccw and 4 in R.concave
    assert R.vertex_in_slab(4, 7) and not R.pair_holds(4, 7)
    assert R.ways(("e7", "v4")) == frozenset() and R.ways(("e7", "e7")) == frozenset()
    assert R.ways(("e7", "e7", "v4")) == {FORM_CLOSURE}
    assert ("e7", "e7", "v4") in R.result_all()["1v+2e(1x2)"]
    # the hand placement x1 = 2, x2 = 4 (t = 1/5, 3/5) is in form closure, and one
    # with both fingers on one side of x = 3 (t = 1/5, 2/5) is not immobile at all
    part = Polygon(C_CLIP)
    res = part.check(["e7:1/5", "e7:3/5", "v4"])
    assert res.form_closure and res.second_order
    res = part.check(["e7:1/5", "e7:2/5", "v4"])
    assert not res.form_closure and not res.second_order
    n = len(C_CLIP)
    assert second_order_reference_all(C_CLIP[::-1]) == _reverse_all(R.result_all(), n)


def test_single_fingers_and_edge_pairs_never_admit():
    for P in [L_SHAPE, U_SLOT, V_STEP, CROSS_NOTCHES, H_SHAPE, C_CLIP, HAND_PAIR] + \
            _mixed_parts(0x51, 16):
        R = SecondOrderReference(P)
        for k in (1, 2):
            for ms in R.multisets(k):
                if all(f[0] == "e" for f in ms):
                    assert R.ways(ms) == frozenset(), (P, ms)
        for f in R.features():
            assert R.ways((f,)) == frozenset(), (P, f)
        for ms in R.multisets(3):
            if len(set(ms)) < 3 and all(f[0] == "e" for f in ms):
                assert R.ways(ms) == frozenset(), (P, ms)  # e, e, f


# ------------------------------------------------------------------------------------
# every minimal combination: the pieces against second formulations
# ------------------------------------------------------------------------------------

def _mixed_parts(seed, count):
    """Small stars, integer stars, saw and square combs, polyominoes, histograms, slits,
    parallel-edge parts (U shapes, zonogons), both orientations."""
    rng = random.Random(seed)
    gens = [lambda r: star(r, n=r.randint(4, 9)), lambda r: star_int(r, n=r.randint(4, 10)),
            lambda r: comb(r, teeth=r.randint(2, 3), saw=True),
            lambda r: comb(r, teeth=r.randint(2, 3), saw=False),
            lambda r: polyomino(r, cells=r.randint(3, 7)), lambda r: histogram(r, k=r.randint(2, 4)),
            slit, parallel]
    out = []
    for k in range(count):
        P = polygon(gens[k % len(gens)], rng.randrange(2 ** 32))
        if len(P) > 16:
            continue
        out.append(P[::-1] if k % 3 == 1 else P)
    return out


def test_positive_span_of_the_plane_against_the_lp():
    assert positively_spans_plane([(1, 0), (0, 1), (-1, -1)])
    assert not positively_spans_plane([(1, 0), (-1, 0)])
    assert not positively_spans_plane([(1, 0), (-1, 0), (0, 1)])  # a closed half-plane
    assert positively_spans_plane([(1, 0), (-1, 0), (0, 1), (0, -1)])
    assert not positively_spans_plane([(1, 0), (2, 0), (0, 1), (-3, 1)])
    assert positively_spans_plane([(1, 0), (2, 0), (0, 1), (-3, -1)])
    assert not positively_spans_plane([(1, 1)] * 5)
    rng = random.Random(0x5A)
    yes = no = 0
    for _ in range(1500):
        k = rng.randint(1, 6)
        vecs = []
        while len(vecs) < k:
            v = (rng.randint(-3, 3), rng.randint(-3, 3))
            if v != (0, 0):
                vecs.append(v)
        got = positively_spans_plane(vecs)
        assert got == positively_spans(vecs, d=2), vecs
        yes += got
        no += not got
    assert yes > 200 and no > 200, (yes, no)


def test_polygon_normal_spans_and_multisets_against_direct_versions():
    """``normals_span`` (angles sorted once per polygon, cached) is
    ``positively_spans_plane`` of the normals; ``multisets`` is every canonical multiset
    with an edge at most twice and a vertex at most once; ``sub_multisets`` drops one
    finger in every distinct way."""
    rng = random.Random(0x5B)
    for P in _mixed_parts(0x5C, 24) + [L_SHAPE, U_SLOT, C_CLIP]:
        R = SecondOrderReference(P)
        for _ in range(200):
            edges = [rng.randrange(R.n) for _ in range(rng.randint(1, 5))]
            assert R.normals_span(edges) == positively_spans_plane(
                [R.normal[e] for e in edges]), (P, edges)
        feats = R.features()
        for k in (1, 2, 3):
            want = sorted({canonical(c) for c in itertools.product(feats, repeat=k)
                           if all(c.count(f) <= (2 if f[0] == "e" else 1) for f in c)})
            got = list(R.multisets(k))
            assert sorted(got) == want and len(set(got)) == len(got), (P, k)
            for ms in got[::7]:
                subs = {canonical(ms[:i] + ms[i + 1:]) for i in range(k)}
                assert sorted(R.sub_multisets(ms)) == sorted(subs), ms


def _lp_point_eq(eqs, rows):
    """A point with every ``a x + b y = c`` of eqs and every ``a x + b y < c`` of rows,
    by the exact simplex (maximal common slack), or None."""
    A_eq, b_eq, A_ub, b_ub = [], [], [], []
    for a, b, c in eqs:
        A_eq.append([a, -a, b, -b, 0])
        b_eq.append(c)
    for a, b, c in rows:
        A_ub.append([a, -a, b, -b, 1])
        b_ub.append(c)
    A_ub.append([0, 0, 0, 0, 1])
    b_ub.append(1)
    res = maximize([0, 0, 0, 0, 1], A_eq=A_eq, b_eq=b_eq, A_ub=A_ub, b_ub=b_ub)
    if res.status != OPTIMAL or res.value <= 0:
        return None
    x, y = res.x[0] - res.x[1], res.x[2] - res.x[3]
    assert all(a * x + b * y == c for a, b, c in eqs)
    assert all(a * x + b * y < c for a, b, c in rows)
    return (x, y)


def test_common_point_with_fixed_lines_against_the_lp():
    assert feasible_with_equalities([(1, 0, 0)], [(-1, 1, 0), (1, 1, 1)])  # x = 0, 0 < y < 1
    assert not feasible_with_equalities([(1, 0, 0)], [(0, 1, 0), (0, -1, 0)])
    assert not feasible_with_equalities([(1, 0, 0)], [(-1, 0, 0)])  # x = 0 and x > 0
    assert not feasible_with_equalities([(1, 1, 1), (2, 2, 3)], [])  # parallel lines
    assert feasible_with_equalities([(1, 1, 1), (2, 2, 2)], [(1, 0, 5)])  # one line twice
    assert feasible_with_equalities([(1, -1, 0), (1, 1, 2)], [(1, 0, 2)])  # (1, 1), x < 2
    assert not feasible_with_equalities([(1, -1, 0), (1, 1, 2)], [(1, 0, 1)])  # x < 1 fails
    assert not feasible_with_equalities([(0, 0, 1)], [])
    rng = random.Random(0xEE)
    yes = no = 0
    for _ in range(600):
        eqs = _random_rows(rng, rng.choice([1, 1, 2, 3]))
        rows = _random_rows(rng, rng.randint(0, 5))
        got = feasible_with_equalities(eqs, rows)
        assert got == (_lp_point_eq(eqs, rows) is not None), (eqs, rows)
        yes += got
        no += not got
    assert yes > 60 and no > 60, (yes, no)


def _pinch_literal(R, a, b):
    """The pinch conditions in the words of the criterion, case by case."""
    n = R.n
    if a.vertex is not None and b.vertex is None:
        a, b = b, a
    na, nb = R.normal[a.edge], R.normal[b.edge]
    antiparallel = na[0] * nb[1] == na[1] * nb[0] and na[0] * nb[0] + na[1] * nb[1] < 0
    if not antiparallel:
        return False

    def in_h(p, e):
        (nx, ny), c = R.line(e)
        return nx * p[0] + ny * p[1] > c

    if a.vertex is None and b.vertex is None:
        # projections of the two edges on their common direction overlap in an open
        # interval; each edge strictly on the inner side of the other
        d = R.d[a.edge]
        pa = sorted(d[0] * p[0] + d[1] * p[1] for p in (R.V[a.edge], R.V[(a.edge + 1) % n]))
        pb = sorted(d[0] * p[0] + d[1] * p[1] for p in (R.V[b.edge], R.V[(b.edge + 1) % n]))
        overlap = max(pa[0], pb[0]) < min(pa[1], pb[1])
        return overlap and in_h(R.V[b.edge], a.edge) and in_h(R.V[a.edge], b.edge)
    if a.vertex is None:
        # edge a against the vertex contact b: the vertex strictly inside the open slab
        # and the open half-plane of the edge
        return R.vertex_in_slab(b.vertex, a.edge) and in_h(R.V[b.vertex], a.edge)
    # two vertex contacts: w - v along the normal, w strictly inside H of v's edge
    v, w = R.V[a.vertex], R.V[b.vertex]
    along = (w[0] - v[0]) * na[1] - (w[1] - v[1]) * na[0] == 0
    return along and in_h(w, a.edge)


def test_pinch_against_its_literal_statement():
    counts = {"ee": [0, 0], "ve": [0, 0], "vv": [0, 0]}
    for P in _mixed_parts(0x9C, 80) + [L_SHAPE, U_SLOT, CROSS_NOTCHES, H_SHAPE]:
        R = SecondOrderReference(P)
        contacts = [c for f in R.features() for c in R.contacts_of(f)]
        for a, b in itertools.combinations(contacts, 2):
            if a.vertex is not None and a.vertex == b.vertex:
                continue
            got = R.pinch(a, b)
            assert got == R.pinch(b, a) == _pinch_literal(R, a, b), (P, a, b)
            kind = "vv" if a.vertex is not None and b.vertex is not None else (
                "ee" if a.vertex is None and b.vertex is None else "ve")
            counts[kind][got] += 1
    assert all(no > 100 and yes > 10 for no, yes in counts.values()), counts


def test_concurrent_contacts_against_lemma_6_5_and_the_lp():
    """``concurrent`` of a vertex's two contacts and an edge is Lemma 6.5 (``pair_holds``);
    of three edge contacts it is ``triple_holds``; with one or more vertex contacts the
    common point agrees with the exact LP with equality rows."""
    checked = {0: 0, 1: 0, 2: 0, 3: 0}
    held = {0: 0, 1: 0, 2: 0, 3: 0}
    for P in _mixed_parts(0xC0, 60):
        R = SecondOrderReference(P)
        contacts = [c for f in R.features() for c in R.contacts_of(f)]
        for v in R.concave:
            a, b = R.contacts_of(f"v{v}")
            for e in range(R.n):
                assert R.concurrent(a, b, Contact(None, e)) == R.pair_holds(v, e), (P, v, e)
        for trio in itertools.combinations(contacts, 3):
            fixed = sum(1 for k in trio if k.vertex is not None)
            got = R.concurrent(*trio)
            if fixed == 0:
                assert got == R.triple_holds(*(k.edge for k in trio)), (P, trio)
            eqs = [R._force_row(k) for k in trio if k.vertex is not None]
            rows = [r for k in trio if k.vertex is None for r in R.slab_rows[k.edge]]
            lines = [R.line(k.edge) for k in trio]
            other = (positively_spans([R.normal[k.edge] for k in trio], d=2)
                     and _lp_point(_half_plane_rows(lines)) is not None
                     and _lp_point_eq(eqs, rows) is not None)
            assert got == other, (P, trio)
            checked[fixed] += 1
            held[fixed] += got
    assert all(checked[k] > 200 for k in range(4)), checked
    assert held[0] > 50 and held[1] > 20 and held[2] > 5, held


def test_generic_decision_agrees_with_the_lemmas():
    """``minimal_all`` restricted to three edges and to a vertex with one edge is the
    Lemma 6.1 / 6.5 reference (the same predicates reached by another route: there
    through ``triples`` and ``pairs``, here through contacts and ``ways``)."""
    for P in _mixed_parts(0x61, 48) + [HAND_PAIR, HAND_TRIPLE, TOUCH, CONCURRENT]:
        R = SecondOrderReference(P)
        got = R.result_all()
        assert set(got) == set(ALL_TYPES), (P, set(got))
        assert got["3e"] == R.triples() and got["1v+1e"] == R.pairs(), P
        two = R.result_all(max_fingers=2)
        assert two == {k: (v if k in ("1v+1e", "2v") else set()) for k, v in got.items()}


# ------------------------------------------------------------------------------------
# every minimal combination against the exact check of single grasps
# ------------------------------------------------------------------------------------

def _concurrent_point(R, trio):
    """An exact common point of the three lines of force (the fixed ones through their
    vertices, the free ones anywhere in their open slabs)."""
    eqs = [R._force_row(k) for k in trio if k.vertex is not None]
    rows = [r for k in trio if k.vertex is None for r in R.slab_rows[k.edge]]
    if len(eqs) >= 2:
        (a1, b1, c1), (a2, b2, c2) = eqs[:2]
        det = a1 * b2 - a2 * b1
        assert det != 0
        p = (Fraction(c1 * b2 - c2 * b1, det), Fraction(a1 * c2 - a2 * c1, det))
    elif len(eqs) == 1:
        k = next(k for k in trio if k.vertex is not None)
        v, nv = R.V[k.vertex], R.normal[k.edge]
        lo, hi = None, None  # p = v + s n: each row a.p < c is (a.n) s < c - a.v
        for a, b, c in rows:
            coef = a * nv[0] + b * nv[1]
            rhs = Fraction(c - a * v[0] - b * v[1])
            assert coef != 0
            if coef > 0:
                hi = rhs / coef if hi is None else min(hi, rhs / coef)
            else:
                lo = rhs / coef if lo is None else max(lo, rhs / coef)
        assert lo is not None and hi is not None and lo < hi
        s = (lo + hi) / 2
        p = (v[0] + s * nv[0], v[1] + s * nv[1])
    else:
        p = _lp_point(rows)
    assert p is not None
    assert all(a * p[0] + b * p[1] == c for a, b, c in eqs)
    assert all(a * p[0] + b * p[1] < c for a, b, c in rows)
    return p


def _pinch_ts(R, a, b):
    """Parameters t of the edge contacts of a pinching pair on one common line of force."""
    na = R.normal[a.edge]
    u = (-na[1], na[0])
    fixed = [k for k in (a, b) if k.vertex is not None]
    if fixed:
        v = R.V[fixed[0].vertex]
        s = Fraction(u[0] * v[0] + u[1] * v[1])
    else:
        ivs = []
        for k in (a, b):
            p, q = R.V[k.edge], R.V[(k.edge + 1) % R.n]
            ivs.append(sorted((u[0] * p[0] + u[1] * p[1], u[0] * q[0] + u[1] * q[1])))
        lo, hi = max(iv[0] for iv in ivs), min(iv[1] for iv in ivs)
        s = Fraction(lo + hi, 2)
    out = {}
    for k in (a, b):
        if k.vertex is None:
            p, d = R.V[k.edge], R.d[k.edge]
            t = (s - u[0] * p[0] - u[1] * p[1]) / (u[0] * d[0] + u[1] * d[1])
            assert 0 < t < 1
            out[k] = t
    return out


def _placement(R, ms, way):
    """Finger strings of a placement of the multiset that holds by ``way``."""
    K = R.contacts(ms)
    ts = {}  # position in K -> t
    if way == FORM_CLOSURE:
        ok, w = FormReference(R.vertices).admits_form_closure(ms)
        assert ok
        return [name if t is None else _finger(int(name[1:]), t) for name, t in w]
    if way == BY_CONCURRENT:
        idx = next(t for t in itertools.combinations(range(len(K)), 3)
                   if R.concurrent(*(K[i] for i in t)))
        p = _concurrent_point(R, [K[i] for i in idx])
        for i in idx:
            if K[i].vertex is None:
                ts[i] = _foot_t(R, p, K[i].edge)
    else:
        idx = next(t for t in itertools.combinations(range(len(K)), 2)
                   if R.pinch(*(K[i] for i in t)))
        got = _pinch_ts(R, K[idx[0]], K[idx[1]])
        for i in idx:
            if K[i] in got:
                ts[i] = got[K[i]]
    out, j = [], 0
    free = iter([Fraction(1, 3), Fraction(2, 3)])
    for f in ms:
        if f[0] == "v":
            out.append(f)
            j += 2
        else:
            t = ts.get(j)
            out.append(_finger(int(f[1:]), t if t is not None else next(free)))
            j += 1
    return out


def test_every_way_of_every_minimal_combination_passes_the_exact_check():
    """For every minimal combination of small mixed parts, a placement built from each
    of its ways (feet of a concurrent point; the pinch line; the form-closure
    reference's witness) is second-order immobile by ``Polygon.check`` (and in form
    closure for the form-closure way). Every two-finger multiset that does not admit,
    and every three-finger one whose normals span, fails at three placements."""
    ways = {BY_CONCURRENT: 0, PINCH: 0, FORM_CLOSURE: 0}
    types = set()
    rejected = 0
    rng = random.Random(0xE7)
    parts = _mixed_parts(0xA11, 60) + [L_SHAPE, U_SLOT, V_STEP, CROSS_NOTCHES, H_SHAPE, C_CLIP]
    for P in parts:
        R = SecondOrderReference(P)
        part = Polygon(P)
        minimal = R.minimal_all()
        for ms, ws in minimal.items():
            types.add(combination_type(ms))
            for way in ws:
                fingers = _placement(R, ms, way)
                res = part.check(fingers)
                assert res.second_order, (P, ms, way, fingers, res)
                if way == FORM_CLOSURE:
                    assert res.form_closure, (P, ms, fingers, res)
                ways[way] += 1
        # multisets that do not admit (sub-multisets of minimal ones included)
        for k in (2, 3):
            for ms in R.multisets(k):
                if ms in minimal or any(s in minimal for s in R.sub_multisets(ms)):
                    continue
                if any(R.ways(s) for s in R.sub_multisets(ms)):
                    continue
                assert not R.ways(ms), (P, ms)  # else it would be minimal
                if k == 3 and not positively_spans_plane([R.normal[c.edge] for c in R.contacts(ms)]):
                    continue
                for _ in range(3):
                    fingers = [f if f[0] == "v" else _finger(int(f[1:]), _random_t(rng))
                               for f in ms]
                    res = part.check(fingers)
                    assert not res.second_order, (P, ms, fingers, res)
                    rejected += 1
    assert all(c > 100 for c in ways.values()), ways
    assert types == set(ALL_TYPES), types
    assert rejected > 5000, rejected


def _random_t(rng):
    return Fraction(rng.randint(1, 63), 64) if rng.random() < 0.5 else \
        Fraction(rng.randint(1, 10 ** 6 - 1), 10 ** 6)
