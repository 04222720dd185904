"""Self-test of the independent-region reference ``reference/regions.py`` (thesis ch. 7).

The reference alone (no engine, no compiled code): hand-derived regions on a square, an
L shape (one concave vertex and two edges) and a triangle with two fingers on one edge;
the corner theorem checked three ways (all 2^k corners, the two extreme corners, an
exact LP over the whole box) and against random interior samples on random small
stars of both orientations; the float patch conventions (break points, dropped
leftover, exact halving); monotonicity of ``patch_regions`` under halving epsilon;
``placement_radius_check`` on a rectangle whose radius is derived by hand; and the grid
lower bound on the best margin.
"""

from __future__ import annotations

import itertools
import math
import random
import sys
from fractions import Fraction as F
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from reference.enumerate_form import enumerate_form  # noqa: E402
from reference.polygons import polygon, star, star_int  # noqa: E402
from reference.regions import (  # noqa: E402
    END,
    best_margin_lower_bound,
    best_margin_region,
    box_lp_holds,
    corner_placements,
    corners_hold,
    edge_length,
    extreme_corners_hold,
    patch_breaks,
    patch_count,
    patch_regions,
    placement_holds,
    placement_radius_check,
    region_holds,
    region_margin,
)
from reference.wrenches import ExactPolygon  # noqa: E402

SQUARE = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)]
SQ4 = ("e0", "e1", "e2", "e3")
# L shape, ccw; v3 = (2, 2) is concave, its finger pushes down (e2) and left (e3).
L_SHAPE = [(0.0, 0.0), (4.0, 0.0), (4.0, 2.0), (2.0, 2.0), (2.0, 4.0), (0.0, 4.0)]
L_MS = ("e0", "e5", "v3")
TRIANGLE = [(0.0, 0.0), (4.0, 0.0), (0.0, 4.0)]
TRI_MS = ("e0", "e0", "e1", "e2")
RECT = [(0.0, 0.0), (8.0, 0.0), (8.0, 2.0), (0.0, 2.0)]
# plus sign: concave v2, v5, v8, v11
PLUS = [(1.0, 0.0), (2.0, 0.0), (2.0, 1.0), (3.0, 1.0), (3.0, 2.0), (2.0, 2.0),
        (2.0, 3.0), (1.0, 3.0), (1.0, 2.0), (0.0, 2.0), (0.0, 1.0), (1.0, 1.0)]


def _all_decisions(P, ms, iv):
    """All four exact deciders; they must agree."""
    a = region_holds(P, ms, iv)
    b = corners_hold(P, ms, iv)
    c = extreme_corners_hold(P, ms, iv)
    d, cert = box_lp_holds(P, ms, iv)
    assert a == b == c == d, (ms, iv, a, b, c, d)
    if not d:  # the certificate is a failing placement inside the box
        EP = ExactPolygon(P)
        for t, x in zip(cert, iv):
            assert (t is None) == (x is None)
            if t is not None:
                assert F(x[0]) <= t <= F(x[1])
        assert not placement_holds(EP, ms, cert)
    return a


# ------------------------------------------------------------------------------------
# hand cases
# ------------------------------------------------------------------------------------

def _square_fc(t):
    """Square of side 4, fingers on e0..e3 at t0..t3. e0 (bottom, x0 = 4 t0) and e2
    (top, x2 = 4 - 4 t2) push up and down, e1 (right, y1 = 4 t1) and e3 (left,
    y3 = 4 - 4 t3) left and right. Force balance pairs them (l0 = l2, l1 = l3); the
    torques about the origin are 4 (x0 - x2) l0 and 4 (y1 - y3) l1, so an equilibrium
    with positive weights and rank 3 exists iff (x0 - x2) (y1 - y3) < 0, i.e.
    (t0 + t2 - 1) (t1 + t3 - 1) < 0 (zero: a pair of collinear opposite forces, or all
    four lines through one point, e.g. every t = 1/2 meets at the centre)."""
    return (t[0] + t[2] - 1) * (t[1] + t[3] - 1) < 0


def test_square_hand_formula():
    EP = ExactPolygon(SQUARE)
    rng = random.Random(1)
    for _ in range(150):
        t = [F(rng.randrange(0, 17), 16) for _ in range(4)]
        assert placement_holds(EP, SQ4, t) == _square_fc(t), t


def test_square_regions():
    # around (0.4, 0.6, 0.4, 0.6): t0 + t2 - 1 = -0.2, t1 + t3 - 1 = 0.2; a box of
    # half-width h in t moves each sum by 2h: holds iff h < 0.1.
    c = [F(2, 5), F(3, 5), F(2, 5), F(3, 5)]
    for h, want in ((F(9, 100), True), (F(1, 10) - F(1, 10 ** 12), True),
                    (F(1, 10), False), (F(11, 100), False)):
        iv = [(x - h, x + h) for x in c]
        assert _all_decisions(SQUARE, SQ4, iv) is want, h
    assert region_holds(SQUARE, SQ4, [(x - F(9, 100), x + F(9, 100)) for x in c],
                        samples=100, rng=2)
    # (0.01, 0.99) on every edge: the all-t_min corner has both sums = -0.98 (same
    # sign: fails), and the box contains t = 1/2 everywhere (all lines through the
    # centre, rank 2).
    wide = [(0.01, 0.99)] * 4
    assert not _all_decisions(SQUARE, SQ4, wide)
    assert not placement_holds(ExactPolygon(SQUARE), SQ4, [F(1, 2)] * 4)
    assert not placement_holds(ExactPolygon(SQUARE), SQ4, [F(1, 100)] * 4)
    # a point region (t_min == t_max) is one placement
    assert _all_decisions(SQUARE, SQ4, [(x, x) for x in c])
    assert not _all_decisions(SQUARE, SQ4, [(F(1, 2), F(1, 2))] * 4)


def test_l_shape_regions():
    """(e0, e5, v3): bottom finger at (x, 0) up, left finger at (0, y) right (e5 runs
    down: y = 4 - 4 t5), vertex finger at (2, 2) down and left. Force balance fixes the
    vertex weights (2 mu0, 2 mu5); the torque balance is mu0 (x - 2) = mu5 (y - 2), so
    form closure iff (x - 2)(y - 2) > 0, i.e. (t0 - 1/2)(1/2 - t5) > 0 (at x = 2 or
    y = 2 an edge force is collinear with a vertex force)."""
    assert L_MS in {m for m, red, _ in enumerate_form(L_SHAPE, 4) if not red}
    EP = ExactPolygon(L_SHAPE)
    for a, b in itertools.product(range(1, 16), repeat=2):
        t0, t5 = F(a, 16), F(b, 16)
        assert placement_holds(EP, L_MS, [t0, t5, None]) == (
            (t0 - F(1, 2)) * (F(1, 2) - t5) > 0)
    assert _all_decisions(L_SHAPE, L_MS, [(0.6, 0.9), (0.1, 0.4), None])
    assert _all_decisions(L_SHAPE, L_MS, [(0.1, 0.4), (0.6, 0.9), None])
    assert region_holds(L_SHAPE, L_MS, [(0.6, 0.9), (0.1, 0.4), None], samples=100, rng=3)
    # x = 2 inside the box: fails at an interior placement and at a corner
    assert not _all_decisions(L_SHAPE, L_MS, [(0.4, 0.6), (0.1, 0.4), None])
    # wrong quadrant: fails everywhere
    assert not _all_decisions(L_SHAPE, L_MS, [(0.6, 0.9), (0.6, 0.9), None])
    # closed interval up to the half: t0 = 1/2 is in the box -> fails
    assert not _all_decisions(L_SHAPE, L_MS, [(0.5, 0.9), (0.1, 0.4), None])
    # patch box of the whole half-edges, touching the vertex ends: t0 in [1/2, 1]
    # fails (t0 = 1/2), [0.5 + 2^-20, 1] x [0, 0.5 - 2^-20] holds (corners at the ends
    # use the edge normal: x = 4, y = 4 are fine).
    d = F(1, 2 ** 20)
    assert _all_decisions(L_SHAPE, L_MS, [(F(1, 2) + d, F(1)), (F(0), F(1, 2) - d), None])


def test_triangle_two_on_one_edge():
    """Right triangle (0,0), (4,0), (0,4); (e0, e0, e1, e2). Scaled wrenches: e0 at
    x: (0, 1, x); e1 at (4 - 4s, 4s): (-1, -1, 8s - 4); e2 at (0, y), y = 4 - 4u:
    (1, 0, -y). Force balance: l2 = l1, la + lb = l1; torque: la xa + lb xb =
    l1 (4 - 8s + y). So form closure iff q = y + 4 - 8s (the x where the e1 and e2
    lines meet) lies strictly between xa and xb."""
    assert TRI_MS in {m for m, red, _ in enumerate_form(TRIANGLE, 4) if not red}
    EP = ExactPolygon(TRIANGLE)
    rng = random.Random(4)
    for _ in range(100):
        ta, tb, s, u = (F(rng.randrange(1, 16), 16) for _ in range(4))
        xa, xb, y = 4 * ta, 4 * tb, 4 - 4 * u
        q = y + 4 - 8 * s
        assert placement_holds(EP, TRI_MS, [ta, tb, s, u]) == (min(xa, xb) < q < max(xa, xb))
    # xa in [0.2, 0.6], xb in [2, 2.8], s in [0.48, 0.52], y in [0.9, 1.1]:
    # q in [0.74, 1.26], strictly between.
    good = [(0.05, 0.15), (0.5, 0.7), (0.48, 0.52), (0.725, 0.775)]
    assert _all_decisions(TRIANGLE, TRI_MS, good)
    assert region_holds(TRIANGLE, TRI_MS, good, samples=100, rng=5)
    # the same with the two e0 fingers listed the other way round
    assert _all_decisions(TRIANGLE, TRI_MS, [good[1], good[0], good[2], good[3]])
    # s in [0.3, 0.7]: q ranges over [-0.7, 2.8], leaves (0.6, 2)
    assert not _all_decisions(TRIANGLE, TRI_MS, [good[0], good[1], (0.3, 0.7), good[3]])
    # overlapping e0 intervals: both fingers may take the same place -> fails
    assert not _all_decisions(TRIANGLE, TRI_MS, [(0.05, 0.5), (0.4, 0.7), good[2], good[3]])


# ------------------------------------------------------------------------------------
# corners versus samples on random stars
# ------------------------------------------------------------------------------------

def test_corners_versus_samples_random_stars():
    rng = random.Random(20240611)
    seen = {True: 0, False: 0}
    types = set()
    for k in range(8):
        gen = star if k % 2 else star_int
        P = polygon(lambda r: gen(r, n=rng.randint(4, 8)), rng.randrange(2 ** 32))
        if k % 4 >= 2:
            P = P[::-1]  # clockwise: the torque slopes change sign
        res = [(m, w) for m, red, w in enumerate_form(P, 4) if not red and
               any(f[0] == "e" for f in m)]
        rng.shuffle(res)
        with_v = [r for r in res if any(f[0] == "v" for f in r[0])]
        res = with_v[:5] + [r for r in res if r not in with_v][:5]
        EP = ExactPolygon(P)
        for ms, w in res:
            iv = []
            for f, t in w:
                if t is None:
                    iv.append(None)
                    continue
                h = F(rng.choice([1e-4, 1e-3, 1e-2, 0.05, 0.1, 0.3])) * F(rng.random())
                lo, hi = max(F(0), t - h), min(F(1), t + h)
                if rng.random() < 0.1:
                    lo = hi  # a point interval
                iv.append((lo, hi))
            ok = _all_decisions(P, ms, iv)
            seen[ok] += 1
            types.add((len([f for f in ms if f[0] == "v"]), ok))
            corners = [placement_holds(EP, ms, ts) for ts in corner_placements(ms, iv)]
            if ok:
                assert all(corners)
                assert region_holds(P, ms, iv, samples=200, rng=rng)
            else:
                assert not all(corners)
    assert seen[True] >= 10 and seen[False] >= 5, seen
    assert {(1, True), (1, False), (0, True), (0, False)} <= types, types


# ------------------------------------------------------------------------------------
# patches
# ------------------------------------------------------------------------------------

def test_patch_conventions():
    assert patch_breaks(SQUARE, 1.0, 0) == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert patch_count(SQUARE, 1.5, 1) == 2  # 1.5, 3.0; the leftover 1.0 is dropped
    assert patch_count(SQUARE, 5.0, 2) == 0
    assert patch_count(SQUARE, 4.0, 3) == 1
    # the hypotenuse of TRIANGLE: length sqrt(32) computed as in the contract
    assert edge_length(TRIANGLE, 1) == math.sqrt(16.0 + 16.0)
    rng = random.Random(7)
    for _ in range(40):
        P = polygon(lambda r: star(r, n=6), rng.randrange(2 ** 32))
        eps = rng.uniform(0.01, 0.5)
        for i in range(len(P)):
            a, b = patch_breaks(P, eps, i), patch_breaks(P, eps / 2, i)
            length = edge_length(P, i)
            assert a[0] == 0.0 and all(x < y for x, y in zip(a, a[1:]))
            assert a[-1] <= 1.0 and (float(len(a)) * eps) / length > 1.0
            assert a == [(float(k) * eps) / length for k in range(len(a))]
            # halving: break 2k at eps/2 is break k at eps, bit for bit
            assert len(b) >= 2 * len(a) - 1
            assert all(b[2 * k] == a[k] for k in range(len(a)))


def _square_patch_expected(eps):
    K = patch_count(SQUARE, eps, 0)
    br = patch_breaks(SQUARE, eps, 0)
    out = set()
    for pt in itertools.product(range(K), repeat=4):
        # t0 + t2 - 1 over the box: [lo, hi], likewise t1 + t3 - 1
        A = (br[pt[0]] + br[pt[2]] - 1, br[pt[0] + 1] + br[pt[2] + 1] - 1)
        B = (br[pt[1]] + br[pt[3]] - 1, br[pt[1] + 1] + br[pt[3] + 1] - 1)
        if (A[1] < 0 < B[0]) or (B[1] < 0 < A[0]):
            out.add((SQ4, pt))
    return out


def _sub_choices(P, eps, ms, pt):
    """The fine patch tuples (at eps / 2) of the sub-boxes of a coarse patch box."""
    choices = []
    for f, p in zip(ms, pt):
        if p is None:
            choices.append([None])
        else:
            assert patch_count(P, eps / 2, int(f[1:])) >= 2 * p + 2
            choices.append([2 * p, 2 * p + 1])
    out = set()
    for sub in itertools.product(*choices):
        sub = list(sub)
        for j in range(len(ms) - 1):  # an edge twice: patches as a sorted pair
            if ms[j] == ms[j + 1] and ms[j][0] == "e" and sub[j] > sub[j + 1]:
                sub[j], sub[j + 1] = sub[j + 1], sub[j]
        out.add(tuple(sub))
    return out


def _refines(coarse, fine, P, eps, multisets=None):
    """A coarse patch box is the union of its sub-boxes (patch k = patches 2k and
    2k + 1 at eps / 2, exactly), so it holds iff every sub-box holds: the coarse
    regions are exactly the coarse tuples all of whose sub-choices are fine regions."""
    for ms, pt in coarse:
        for sub in _sub_choices(P, eps, ms, pt):
            assert (ms, sub) in fine, (ms, pt, sub)
    counts = [patch_count(P, eps, i) for i in range(len(P))]
    mss = multisets or {ms for ms, _ in fine}
    for ms in mss:
        choices = [[None] if f[0] == "v" else range(counts[int(f[1:])]) for f in ms]
        for pt in itertools.product(*choices):
            if any(ms[j] == ms[j + 1] and ms[j][0] == "e" and pt[j] > pt[j + 1]
                   for j in range(len(ms) - 1)):
                continue
            if all((ms, sub) in fine for sub in _sub_choices(P, eps, ms, pt)):
                assert (ms, pt) in coarse, (ms, pt)


@pytest.mark.parametrize("name,P,eps", [
    ("square", SQUARE, 1.0),
    ("L", L_SHAPE, 1.0),
    ("triangle", TRIANGLE, 1.0),
])
def test_patch_regions_monotone(name, P, eps):
    coarse = patch_regions(P, eps)
    fine = patch_regions(P, eps / 2)
    assert coarse and len(fine) > len(coarse)
    _refines(coarse, fine, P, eps)
    if name == "square":
        # the square's only minimal multiset is SQ4 (the hand formula decides it)
        assert coarse == _square_patch_expected(eps) and len(coarse) == 18
        assert fine == _square_patch_expected(eps / 2)
    if name == "L":
        # (e0, e5, v3) by its formula: t0 box strictly one side of 1/2, t5 the other
        br = patch_breaks(P, eps, 0)
        assert br == patch_breaks(P, eps, 5)
        want = set()
        for p0, p5 in itertools.product(range(len(br) - 1), repeat=2):
            if (br[p0] > 0.5 and br[p5 + 1] < 0.5) or (br[p0 + 1] < 0.5 and br[p5] > 0.5):
                want.add((L_MS, (p0, p5, None)))
        assert {r for r in coarse if r[0] == L_MS} == want
    # every patch tuple reported holds with random interior samples
    rng = random.Random(8)
    for ms, pt in sorted(coarse, key=str)[:6]:
        iv = [None if p is None else
              (patch_breaks(P, eps, int(f[1:]))[p], patch_breaks(P, eps, int(f[1:]))[p + 1])
              for f, p in zip(ms, pt)]
        assert region_holds(P, ms, iv, samples=50, rng=rng)


def test_patch_regions_float_star():
    """Float coordinates (break points not dyadic); the fine pass only over the
    multisets that have coarse regions (the brute force at eps / 2 costs ~8x)."""
    rng = random.Random(9)
    P = polygon(lambda r: star(r, n=5, r_min=0.6), rng.randrange(2 ** 32))
    per = sum(edge_length(P, i) for i in range(len(P)))
    eps = per / 14
    coarse = patch_regions(P, eps)
    mss = {ms for ms, _ in coarse}
    assert len(coarse) >= 3
    fine = patch_regions(P, eps / 2, multisets=mss)
    _refines(coarse, fine, P, eps, multisets=mss)
    for ms, pt in coarse | fine:
        assert len(ms) == len(pt) and all((p is None) == (f[0] == "v") for f, p in zip(ms, pt))


# ------------------------------------------------------------------------------------
# margins
# ------------------------------------------------------------------------------------

def test_placement_radius_check_rectangle():
    """Rectangle 8 x 2; fingers on e0 (x0 = 8 t0), e1 (y1 = 2 t1), e2 (x2 = 8 - 8 t2),
    e3 (y3 = 2 - 2 t3): form closure iff (x0 - x2)(y1 - y3) < 0 (as on the square). At
    t = (1/4, 3/4, 3/8, 1/2): x0 - x2 = 2 - 5 = -3, y1 - y3 = 1.5 - 1 = 0.5. A box of
    half-width m (length units) moves each difference by 2m, so the radius is
    min(3, 0.5) / 2 = 0.25 (the nearest edge end is 0.5 away)."""
    fingers = list(zip(SQ4, [F(1, 4), F(3, 4), F(3, 8), F(1, 2)]))
    assert placement_radius_check(RECT, fingers, 0.25) == (True, True)
    assert placement_radius_check(RECT, fingers, 0.2499) == (True, False)
    assert placement_radius_check(RECT, fingers, 0.2501) == (False, True)
    assert placement_radius_check(RECT, fingers, 0.0) == (True, False)
    # square, t = (0.4, 0.6, 0.4, 0.6): radius 0.1 in t, 0.4 in length units
    sq = list(zip(SQ4, [0.4, 0.6, 0.4, 0.6]))
    assert placement_radius_check(SQUARE, sq, 0.4) == (True, True)
    # square, t = (0.25, 0.75, 0.25, 0.75): radius 1.0 = the distance to the edge ends:
    # the box above leaves the edges (None)
    sq = list(zip(SQ4, [0.25, 0.75, 0.25, 0.75]))
    assert placement_radius_check(SQUARE, sq, 1.0) == (True, None)
    assert placement_radius_check(SQUARE, sq, math.inf) == (False, None)
    # a failing placement: nothing holds below, the box above fails
    bad = list(zip(SQ4, [0.5] * 4))
    assert placement_radius_check(SQUARE, bad, 0.1) == (False, True)
    # vertex fingers only
    assert placement_radius_check(PLUS, [("v2", None), ("v8", None)], 1.0)[1] is None


def test_best_margin_lower_bound():
    # square: the sup is 1.0 (t0, t2 in [0, 1/2), t1, t3 in (1/2, 1]), not attained
    m1 = best_margin_lower_bound(SQUARE, SQ4, grid=1)
    assert 0.999 < m1 < 1.0
    # rectangle 8 x 2: the short edges bound it: |y1 - y3| < 2 - 2m and 4m < it -> 0.5
    mr = best_margin_lower_bound(RECT, SQ4, grid=3)
    assert 0.499 < mr < 0.5
    # L shape: t0 in (1/2, 1), t5 in (0, 1/2), edges of length 4: sup 1.0
    mL = [best_margin_lower_bound(L_SHAPE, L_MS, grid=g) for g in (1, 3, 9)]
    assert 0.999 < mL[0] <= mL[1] <= mL[2] < 1.0
    # grid centres only (the ends excluded) would give less; check the region found
    m, iv = best_margin_region(TRIANGLE, TRI_MS, grid=1)
    assert m > 0.1 and region_holds(TRIANGLE, TRI_MS, iv, samples=100, rng=10)
    assert abs(float(region_margin(TRIANGLE, TRI_MS, iv)) - m) <= 1e-15 * m
    for x in iv:
        assert END <= F(x[0]) <= F(x[1]) <= 1 - END
    m3 = best_margin_lower_bound(TRIANGLE, TRI_MS, grid=3)
    assert m3 >= m
    # a hand bound for the triangle: the region found must not beat a placement radius
    # check of its own centre (the box of the found margin around the centre holds)
    centre = [None if x is None else (F(x[0]) + F(x[1])) / 2 for x in iv]
    assert placement_radius_check(TRIANGLE, list(zip(TRI_MS, centre)), m)[0]
    # vertex-only multisets: inf
    assert best_margin_lower_bound(PLUS, ("v2", "v8")) == math.inf
    # a combination that never holds: 0.0
    assert best_margin_lower_bound(SQUARE, ("e0", "e0", "e1", "e2"), grid=1) == 0.0


def test_theory_checks_are_live(monkeypatch):
    """The AssertionErrors that guard the corner theorem do fire: with a fake
    placement test that rejects every non-corner placement, the samples raise; with
    one that rejects only a non-extreme corner, the corner loop raises."""
    import reference.regions as R

    c = [F(2, 5), F(3, 5), F(2, 5), F(3, 5)]
    h = F(1, 20)
    iv = [(x - h, x + h) for x in c]
    corners = {tuple(ts) for ts in corner_placements(SQ4, iv)}
    real = R.placement_holds
    monkeypatch.setattr(R, "placement_holds",
                        lambda EP, f, ts: tuple(ts) in corners and real(EP, f, ts))
    assert R.region_holds(SQUARE, SQ4, iv)
    with pytest.raises(AssertionError, match="interior placement"):
        R.region_holds(SQUARE, SQ4, iv, samples=5, rng=1)
    odd = (c[0] - h, c[1] + h, c[2] - h, c[3] - h)
    monkeypatch.setattr(R, "placement_holds",
                        lambda EP, f, ts: tuple(ts) != odd and real(EP, f, ts))
    with pytest.raises(AssertionError, match="two-corner theorem"):
        R.region_holds(SQUARE, SQ4, iv)
