"""Degenerate inputs where floating point alone would lie.

Parallel edges, collinear (straight-angle) vertices, exactly concurrent lines of force
(the origin exactly on the boundary of the wrench hull), coordinates near 1e9 + 0.5,
parts at 1e-9 scale, and one-ulp perturbations (``math.nextafter``) on both sides of a
degeneracy. Every verdict is compared with the rational-arithmetic reference in
``tests/reference``; ``test_naive_float_gets_these_wrong`` shows that a plain double
evaluation (numpy determinants) decides some of the same cases wrongly, so agreement
here means something.
"""

from __future__ import annotations

import math
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from reference.exact_lp import max_common_slack, positively_spans, rank  # noqa: E402
from reference.polygons import is_simple, perpendicular_feet, regular  # noqa: E402
from reference.wrenches import ExactPolygon  # noqa: E402

_core = pytest.importorskip("immobilize._core")

MUS = [Fraction(1, 10), Fraction(1, 4), Fraction(1, 2), Fraction(1)]
OFFSET = 1e9 + 0.5


def e(i, t):
    num, den = Fraction(t).as_integer_ratio()
    return ("e", i, num, den)


def reference(verts, fingers, mu=None):
    return positively_spans(ExactPolygon(verts).generators(fingers, mu))


def check(verts, fingers, mu=None, **kw):
    part = _core.Polygon(np.array(verts, dtype=np.float64))
    return part.check(fingers, mu=None if mu is None else Fraction(mu).as_integer_ratio(),
                      **kw)


def assert_agrees(verts, fingers, mus=MUS):
    """Engine == reference for form closure and force closure at each mu; certificates
    of negative verdicts verified against the reference wrenches. Returns the verdicts."""
    assert is_simple(verts)
    EP = ExactPolygon(verts)
    exp_form = reference(verts, fingers)
    out = {None: exp_form}
    for mu in [None] + list(mus):
        r = check(verts, fingers, mu=mu)
        assert r["form_closure"] == exp_form, (verts, fingers)
        if not exp_form:
            _assert_certificate(r["form_certificate"], EP.generators(fingers))
        if mu is not None:
            exp = reference(verts, fingers, mu)
            assert r["force_closure"] == exp, (verts, fingers, mu)
            out[mu] = exp
            if not exp:
                _assert_certificate(r["force_certificate"], EP.generators(fingers, mu))
    return out


def _assert_certificate(cert, G):
    assert cert is not None
    c = [Fraction(s) for s in cert["exact"]]
    assert any(c)
    assert all(sum(a * b for a, b in zip(c, g)) >= 0 for g in G)


def translate(P, dx, dy):
    out = [(x + dx, y + dy) for x, y in P]
    assert all(Fraction(x) + Fraction(dx) == Fraction(X) and Fraction(y) + Fraction(dy)
               == Fraction(Y) for (x, y), (X, Y) in zip(P, out)), "translation not exact"
    return out


def scale(P, s):
    return [(x * s, y * s) for x, y in P]


# ------------------------------------------------------------------------------------
# parallel edges
# ------------------------------------------------------------------------------------

RECT = [(0.0, 0.0), (4.0, 0.0), (4.0, 2.0), (0.0, 2.0)]


def test_opposed_fingers_on_parallel_edges():
    # bottom at x = 1 pushes up, top at x = 1 pushes down: one line, two directions
    fingers = [e(0, 0.25), e(2, 0.75)]
    mus = [Fraction(0), Fraction(1, 2 ** 60)] + MUS
    v = assert_agrees(RECT, fingers, mus=mus)
    assert v == {None: False, Fraction(0): False, Fraction(1, 2 ** 60): True,
                 **{mu: True for mu in MUS}}
    # the same fingers far from the origin and at 1e-9-ish exact scale
    for P in (translate(RECT, OFFSET, -OFFSET), scale(RECT, 2.0 ** -30)):
        assert assert_agrees(P, fingers, mus=mus) == v


def test_parallel_walls_only_give_rank_two_without_friction():
    # four fingers on two parallel edges: every force is vertical
    fingers = [e(0, 0.25), e(0, 0.75), e(2, 0.25), e(2, 0.75)]
    G = ExactPolygon(RECT).generators(fingers)
    assert rank(G) == 2
    v = assert_agrees(RECT, fingers)
    assert v[None] is False and v[Fraction(1, 10)] is True


def test_joining_line_exactly_on_the_friction_cone_boundary():
    # bottom (0.5, 0) and top (2.5, 2): the joining line is at 45 degrees, so mu = 1 puts
    # it exactly on both cone boundaries (not force closure); one ulp more and it is inside
    fingers = [e(0, 0.125), e(2, 0.375)]
    below, above = math.nextafter(1.0, 0.0), math.nextafter(1.0, 2.0)
    v = assert_agrees(RECT, fingers, mus=[Fraction(below), Fraction(1), Fraction(above)])
    assert v[Fraction(below)] is False and v[Fraction(1)] is False
    assert v[Fraction(above)] is True
    P = translate(RECT, OFFSET, OFFSET)
    assert assert_agrees(P, fingers, mus=[Fraction(below), Fraction(1), Fraction(above)]) == v


def test_thin_slit_walls():
    for width in (2.0 ** -20, 1e-7, 2.0 ** -40):
        P = [(0.0, 0.0), (4.0, 0.0), (4.0, 2.0), (1.0 + width, 2.0), (1.0 + width, 1.0),
             (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)]
        EP = ExactPolygon(P)
        assert EP.concave_vertices() == [4, 5]
        # fingers on both slit walls at the same height: opposed and collinear
        walls = [e(3, 0.5), e(5, 0.5)]
        assert assert_agrees(P, walls)[None] is False
        for extra in ([e(0, 0.5)], [e(0, 0.25), e(2, 0.125)], [("v", 4), ("v", 5)],
                      [e(1, 0.5), e(7, 0.5), e(0, 0.75)]):
            assert_agrees(P, walls + extra)


# ------------------------------------------------------------------------------------
# collinear vertices
# ------------------------------------------------------------------------------------

SQUARE = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)]
PINWHEEL = [e(0, 0.25), e(2, 0.25), e(3, 0.75), e(1, 0.75)]  # form closure


def test_straight_angle_vertices_change_nothing():
    assert assert_agrees(SQUARE, PINWHEEL)[None] is True
    # the same square with a straight-angle vertex in the middle of every edge
    P = [(0.0, 0.0), (2.0, 0.0), (4.0, 0.0), (4.0, 2.0), (4.0, 4.0), (2.0, 4.0),
         (0.0, 4.0), (0.0, 2.0)]
    part = _core.Polygon(np.array(P))
    assert list(part.concave_vertices()) == [] == ExactPolygon(P).concave_vertices()
    same = [e(0, 0.5), e(4, 0.5), e(7, 0.5), e(3, 0.5)]  # same contact points
    # half-length edges: the same wrenches at half the (unnormalised) magnitude
    assert [tuple(2 * x for x in g) for g in ExactPolygon(P).generators(same)] == \
        ExactPolygon(SQUARE).generators(PINWHEEL)
    assert assert_agrees(P, same)[None] is True
    # a vertex finger on a straight angle is not a concave-vertex finger
    with pytest.raises(_core.InvalidGraspError):
        part.check([("v", 1)] + same)
    # fingers on two collinear edges: both normals identical
    assert assert_agrees(P, [e(0, 0.5), e(1, 0.5), e(4, 0.5), e(5, 0.5)])[None] is False


def test_collinear_run_with_concave_neighbours():
    # L shape whose long edges carry straight-angle vertices at dyadic points
    P = [(0.0, 0.0), (2.0, 0.0), (4.0, 0.0), (4.0, 1.0), (2.0, 1.0), (1.0, 1.0),
         (1.0, 2.0), (1.0, 4.0), (0.0, 4.0), (0.0, 2.0)]
    EP = ExactPolygon(P)
    assert EP.concave_vertices() == [5]
    for fingers in ([("v", 5), e(0, 0.5), e(8, 0.5)], [("v", 5), e(1, 0.5), e(9, 0.5)],
                    [("v", 5), e(0, 0.5), e(9, 0.5)], [("v", 5), e(2, 0.5), e(7, 0.5)],
                    [e(0, 0.5), e(1, 0.5), e(3, 0.5), e(6, 0.5), e(8, 0.5)]):
        assert_agrees(P, fingers)


# ------------------------------------------------------------------------------------
# exactly concurrent lines of force
# ------------------------------------------------------------------------------------

TRI = [(0.0, 0.0), (4.0, 0.0), (0.0, 4.0)]
# feet of the perpendiculars from (1, 1): all three lines of force pass through it
TRI_CONCURRENT = [e(0, 0.25), e(1, 0.5), e(2, 0.75)]
TRI_EXTRAS = [e(0, 0.75), e(1, 0.25), e(1, 0.75), e(2, 0.25), e(0, 0.125)]


def test_concurrent_feet_are_what_the_construction_says():
    assert perpendicular_feet(ExactPolygon(TRI), (1, 1)) == TRI_CONCURRENT
    G = ExactPolygon(TRI).generators(TRI_CONCURRENT)
    assert rank(G) == 2  # every wrench lies in the plane of forces through (1, 1)


@pytest.mark.parametrize("extra", TRI_EXTRAS)
@pytest.mark.parametrize("where", ["origin", "offset", "tiny"])
def test_origin_exactly_on_the_hull_boundary(extra, where):
    P = {"origin": TRI, "offset": translate(TRI, OFFSET, OFFSET),
         "tiny": scale(TRI, 2.0 ** -30)}[where]
    fingers = TRI_CONCURRENT + [extra]
    G = ExactPolygon(P).generators(fingers)
    # rank 3, but the only equilibrium has zero weight on the extra finger
    assert rank(G) == 3 and max_common_slack(G)[0] == 0
    r = check(P, fingers)
    assert r["form_closure"] is False
    _assert_certificate(r["form_certificate"], G)
    assert_agrees(P, fingers)


@pytest.mark.parametrize("extra", TRI_EXTRAS)
@pytest.mark.parametrize("offset", [0.0, OFFSET, 2.0 ** 30 + 0.5, 1e6 + 0.25, 1e12])
def test_one_ulp_either_side_of_concurrency(extra, offset):
    fingers = TRI_CONCURRENT + [extra]
    base = [(x + offset, y + offset) for x, y in TRI]
    seen = set()
    for vi in range(3):
        for ci in range(2):
            for direction in (math.inf, -math.inf):
                P = [list(v) for v in base]
                P[vi][ci] = math.nextafter(P[vi][ci], direction)
                v = assert_agrees([tuple(p) for p in P], fingers, mus=[Fraction(1, 10)])
                seen.add(v[None])
    # the perturbations really do fall on both sides of the degeneracy
    assert seen == {True, False}


def test_one_ulp_perturbation_of_the_finger_parameter():
    for extra in TRI_EXTRAS:
        seen = set()
        for k in range(3):
            for direction in (1.0, 0.0):
                fingers = list(TRI_CONCURRENT) + [extra]
                t = fingers[k][2] / fingers[k][3]
                fingers[k] = e(fingers[k][1], math.nextafter(t, direction))
                seen.add(assert_agrees(TRI, fingers, mus=[Fraction(1, 4)])[None])
        assert seen == {True, False}


def test_five_fingers_through_one_point_plus_one():
    # all normals of the exact octagon pass through its centre (1.5, 1.5)
    P = [(1.0, 0.0), (2.0, 0.0), (3.0, 1.0), (3.0, 2.0), (2.0, 3.0), (1.0, 3.0),
         (0.0, 2.0), (0.0, 1.0)]
    mids = [e(i, 0.5) for i in range(8)]
    assert rank(ExactPolygon(P).generators(mids)) == 2
    assert assert_agrees(P, mids)[None] is False
    assert assert_agrees(P, mids[:5] + [e(0, 0.25)])[None] is False
    # same-handed pinwheel: all four torques turn one way about the centre
    assert assert_agrees(P, [e(0, 0.25), e(2, 0.25), e(4, 0.25), e(6, 0.25)])[None] is False
    assert assert_agrees(P, [e(0, 0.25), e(2, 0.75), e(4, 0.25), e(6, 0.75)])[None] is True
    # far away and tiny: same verdicts (exact translation and power-of-two scaling)
    for Q in (translate(P, OFFSET, OFFSET), scale(P, 2.0 ** -30), scale(P, 2.0 ** 500)):
        assert assert_agrees(Q, mids)[None] is False
        assert assert_agrees(Q, [e(0, 0.25), e(2, 0.75), e(4, 0.25), e(6, 0.75)])[None]


def test_rational_concurrency_on_float_parts():
    # feet of perpendiculars on float polygons: exact rational t with big denominators
    count = 0
    for n in (5, 6, 7, 9):
        P = regular(n, r=1.5, phase=0.1)
        EP = ExactPolygon(P)
        for point in [(0.0, 0.0), (0.1, -0.2), (1e-3, 2.0 ** -20)]:
            feet = perpendicular_feet(EP, point)
            if len(feet) < 4:
                continue
            assert rank(EP.generators(feet)) == 2
            assert assert_agrees(P, feet[:8])[None] is False
            assert assert_agrees(P, feet[:3] + [e(0, 0.5)])[None] is False
            count += 1
    assert count >= 6


def test_float_regular_polygons_are_nearly_but_not_exactly_symmetric():
    # midpoint fingers of a float regular polygon: the normals nearly meet at the centre
    for n in (6, 8, 12, 16):
        P = regular(n)
        EP = ExactPolygon(P)
        for fingers in ([e(i, 0.5) for i in range(0, n, n // 4)],
                        [e(i, 0.5) for i in range(n)][:8],
                        [e(i, 0.5) for i in range(1, n, max(1, n // 5))]):
            assert_agrees(P, fingers[:8])
        assert EP.concave_vertices() == []


# ------------------------------------------------------------------------------------
# big offsets and tiny scales
# ------------------------------------------------------------------------------------

L_PART = [(0.0, 0.0), (3.0, 0.0), (3.0, 1.0), (1.0, 1.0), (1.0, 3.0), (0.0, 3.0)]
L_GRASPS = [[e(0, 0.5), e(1, 0.5), e(4, 0.5), e(5, 0.5)],
            [("v", 3), e(0, 0.5), e(5, 0.5)],
            [("v", 3), e(0, 1 / 3), e(5, 2 / 3)],
            [e(0, 0.25), e(0, 0.75), e(2, 0.5), e(5, 0.5)],
            [e(0, 0.1), e(2, 0.3), e(3, 0.7), e(5, 0.9), e(4, 0.5)]]


@pytest.mark.parametrize("grasp", range(len(L_GRASPS)))
def test_offsets_and_scales(grasp):
    fingers = L_GRASPS[grasp]
    base = assert_agrees(L_PART, fingers)
    exact_maps = [translate(L_PART, OFFSET, OFFSET), translate(L_PART, -OFFSET, 0.5),
                  scale(L_PART, 2.0 ** -30), scale(L_PART, 2.0 ** -100),
                  scale(L_PART, 2.0 ** 100), scale(L_PART, 2.0 ** 400)]
    for P in exact_maps:  # exact maps preserve the verdicts
        assert assert_agrees(P, fingers) == base
    rounded = [scale(L_PART, 1e-9), scale(L_PART, 1e-150),
               [(x * 1e-9 + 1e-3, y * 1e-9) for x, y in L_PART],
               [(x + 1e9 + 0.1, y + 1e9 + 0.3) for x, y in L_PART],
               [(x * 1e9 + 0.5, y * 1e9 + 0.5) for x, y in L_PART]]
    for P in rounded:  # rounded maps: whatever the exact data say
        if is_simple(P):
            assert_agrees(P, fingers)


@pytest.mark.parametrize("factor", [2.0 ** -540, 2.0 ** -1000, 1e-300, 2.0 ** 600, 2.0 ** 900],
                         ids=["2^-540", "2^-1000", "1e-300", "2^600", "2^900"])
def test_extreme_exponents(factor):
    # scalings where products of coordinates underflow below the smallest subnormal (or
    # overflow): the data are still exact rationals, so the verdicts must be exact too
    P = scale(L_PART, factor)
    assert ExactPolygon(P).concave_vertices() == [3]
    assert list(_core.Polygon(np.array(P)).concave_vertices()) == [3]
    for fingers in L_GRASPS:
        base = assert_agrees(L_PART, fingers)
        v = assert_agrees(P, fingers)
        if math.frexp(factor)[0] == 0.5:  # a power of two: an exact map
            assert v == base


@pytest.mark.parametrize("exponent", [-500, -539, -540, -600, -1000])
def test_tiny_dart_is_a_valid_part(exponent):
    # a dart (concave vertex 1) scaled by an exact power of two: still simple, still ccw,
    # vertex 1 still concave, whatever products of coordinates do in double precision
    P = scale([(0.0, 0.0), (2.0, 1.0), (4.0, 0.0), (2.0, 3.0)], 2.0 ** exponent)
    assert is_simple(P) and ExactPolygon(P).concave_vertices() == [1]
    part = _core.Polygon(np.array(P))
    assert part.orientation == "ccw"
    assert list(part.concave_vertices()) == [1]
    assert_agrees(P, [("v", 1), e(2, 0.5), e(3, 0.5)])


@pytest.mark.parametrize("tri,exponent", [
    ([(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)], -538),
    ([(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)], -1000),
    ([(0.0, 2.0), (-2.0, 3.0), (-6.0, 2.0)], -539),
    ([(0.0, 2.0), (-2.0, 3.0), (-6.0, 2.0)], 512),
    ([(0.0, 2.0), (-2.0, 3.0), (-6.0, 2.0)], 1000),
])
def test_tiny_and_huge_triangles_are_valid_parts(tri, exponent):
    # exact power-of-two scalings of simple triangles are simple triangles: products of
    # coordinates under- or overflow in double precision, the exact orientation does not
    P = scale(tri, 2.0 ** exponent)
    assert is_simple(P)
    part = _core.Polygon(np.array(P))
    assert part.orientation == ExactPolygon(P).orientation
    assert_agrees(P, [e(0, 0.5), e(1, 0.5), e(2, 0.5)])


# ------------------------------------------------------------------------------------
# naive floating point really does lie on these inputs
# ------------------------------------------------------------------------------------

def naive_wrenches(P, fingers):
    P = np.asarray(P, dtype=np.float64)
    n = len(P)
    area = sum(P[i, 0] * P[(i + 1) % n, 1] - P[i, 1] * P[(i + 1) % n, 0] for i in range(n))
    W = []
    for f in fingers:
        i, t = f[1], f[2] / f[3]
        a, d = P[i], P[(i + 1) % n] - P[i]
        nrm = np.array([-d[1], d[0]]) if area > 0 else np.array([d[1], -d[0]])
        p = a + t * d
        W.append([nrm[0], nrm[1], p[0] * nrm[1] - p[1] * nrm[0]])
    return np.array(W)


def naive_form_closure_4(W):
    """Four wrenches positively span R^3 iff the signed 3x3 cofactors share a strict sign
    (the unique dependency has all-positive weights): evaluated with numpy.linalg.det."""
    D = [(-1) ** i * np.linalg.det(np.delete(W, i, axis=0)) for i in range(4)]
    return all(x > 0 for x in D) or all(x < 0 for x in D)


def test_naive_float_gets_these_wrong():
    wrong = []
    for extra in TRI_EXTRAS:
        for offset in (0.0, OFFSET, 1e12):
            for vi in range(3):
                for ci in range(2):
                    for direction in (math.inf, -math.inf):
                        P = [[x + offset, y + offset] for x, y in TRI]
                        P[vi][ci] = math.nextafter(P[vi][ci], direction)
                        P = [tuple(p) for p in P]
                        fingers = TRI_CONCURRENT + [extra]
                        exact = reference(P, fingers)
                        if naive_form_closure_4(naive_wrenches(P, fingers)) != exact:
                            wrong.append((P, fingers, exact))
    assert len(wrong) >= 10, "numpy got every case right: the cases are too easy"
    # false positives too (naive claims form closure where there is none)
    assert any(not exact for _, _, exact in wrong)
    for P, fingers, exact in wrong:
        assert check(P, fingers)["form_closure"] == exact
    # exactly concurrent lines of force (rational feet on a float pentagon): the double
    # determinant of the three wrenches is not zero, so doubles miss the concurrency
    nonzero = 0
    for point in [(0.0, 0.0), (0.1, -0.2), (1e-3, 2.0 ** -20)]:
        P = regular(5, r=1.5, phase=0.1)
        feet = perpendicular_feet(ExactPolygon(P), point)[:3]
        assert rank(ExactPolygon(P).generators(feet)) == 2
        nonzero += np.linalg.det(naive_wrenches(P, feet)) != 0
        assert check(P, feet + [e(0, 0.5)])["form_closure"] is False
    assert nonzero >= 1


def test_golden_predicate_file_signs_are_exact():
    path = Path(__file__).resolve().parent / "golden" / "predicates.txt"
    lines = path.read_text().splitlines()
    assert 150 <= len(lines) <= 400
    signs = []
    for line in lines:
        parts = line.split()
        assert len(parts) == 10
        w = [Fraction(float.fromhex(s)) for s in parts[:9]]
        a = [w[0:3], w[3:6], w[6:9]]
        d = (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
             - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
             + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))
        assert int(parts[9]) == (d > 0) - (d < 0), line
        assert all(float.fromhex(s).hex() == s for s in parts[:9])
        signs.append(int(parts[9]))
    assert min(signs.count(-1), signs.count(0), signs.count(1)) >= 40


def test_golden_predicate_file_is_what_its_script_writes(tmp_path):
    import importlib.util

    here = Path(__file__).resolve().parent / "golden"
    spec = importlib.util.spec_from_file_location("make_predicates", here / "make_predicates.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.main(tmp_path / "predicates.txt")
    assert (tmp_path / "predicates.txt").read_text() == (here / "predicates.txt").read_text()
