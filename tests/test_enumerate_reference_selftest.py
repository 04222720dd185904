"""Self-test of the brute-force form-closure enumerator ``reference/enumerate_form.py``.

The reference is what the fast enumerator (issue 3) is compared with on every run, so it
is checked here on its own: hand-derived answers (triangle, rectangle, L-shape, plus
sign, a three-vertex part of thesis Lemma 3.4), the proof paths of the exact decision
(the rank trap at the max-slack point, the "every equilibrium is concurrent" proof, the
pruning), agreement with an independent dual certificate and with random exact sampling
of placements, invariance under reversal, cyclic shift and exact similarity, and the
minimal / redundant semantics, with every witness re-checked by the exact LP on fixed
wrenches (``exact_lp.positively_spans``). No compiled code is used.
"""

from __future__ import annotations

import itertools
import random
import sys
import time
from collections import Counter
from fractions import Fraction
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from reference.enumerate_form import (  # noqa: E402
    FormReference,
    admits_form_closure,
    canonical,
    combination_type,
    enumerate_form,
    features,
    to_record,
    verify_witness,
)
from reference.exact_lp import positively_spans, separating_direction  # noqa: E402
from reference.polygons import comb, polygon, polyomino, population, star  # noqa: E402
from reference.wrenches import ExactPolygon  # noqa: E402

TRIANGLES = {
    "right": [(0.0, 0.0), (4.0, 0.0), (0.0, 3.0)],
    "obtuse": [(0.0, 0.0), (10.0, 0.0), (11.0, 1.0)],
    "sliver": [(0.0, 0.0), (1.0, 0.0), (0.5, 2.0 ** -30)],
    "cw-float": [(0.1, 0.7), (-0.3, -0.2), (0.9, -0.4)],
}
RECTANGLE = [(0.0, 0.0), (4.0, 0.0), (4.0, 2.0), (0.0, 2.0)]
SQUARE = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)]
L_SHAPE = [(0.0, 0.0), (3.0, 0.0), (3.0, 1.0), (1.0, 1.0), (1.0, 3.0), (0.0, 3.0)]
PLUS = [(1.0, 0.0), (2.0, 0.0), (2.0, 1.0), (3.0, 1.0), (3.0, 2.0), (2.0, 2.0),
        (2.0, 3.0), (1.0, 3.0), (1.0, 2.0), (0.0, 2.0), (0.0, 1.0), (1.0, 1.0)]
# Concave v0 = (0,0), v3 = (4,0), v6 = (0,4): each pushes along the lines to the other
# two, so the six vertex wrenches are three opposite pairs on three non-concurrent lines
# (thesis 3.2.4, case 2 / Lemma 3.4).
THREE_NOTCH = [(0.0, 0.0), (0.0, -1.0), (4.0, -1.0), (4.0, 0.0), (5.0, 1.0), (1.0, 5.0),
               (0.0, 4.0), (-1.0, 4.0), (-1.0, 0.0)]


def _sets(res, redundant=None):
    return {m for m, red, _ in res if redundant is None or red == redundant}


def _minimal(poly, **kw):
    return _sets(enumerate_form(poly, **kw))


def _is_submultiset(a, b) -> bool:
    ca, cb = Counter(a), Counter(b)
    return all(cb[k] >= v for k, v in ca.items())


def _proper_submultisets(ms):
    out = set()
    for k in range(len(ms)):
        for sub in itertools.combinations(ms, k):
            out.add(tuple(sub))
    return out


@pytest.fixture(scope="module")
def small_population():
    """Population polygons with at most 12 vertices (dense 13+-gons are slow)."""
    return [(name, P) for name, P in population() if len(P) <= 12]


# ------------------------------------------------------------------------------------
# features and names
# ------------------------------------------------------------------------------------

def test_features_and_canonical_order():
    assert features(L_SHAPE) == ["e0", "e1", "e2", "e3", "e4", "e5", "v3"]
    # clockwise copy: vertex i of the reversed list is vertex 5 - i
    assert features(L_SHAPE[::-1]) == ["e0", "e1", "e2", "e3", "e4", "e5", "v2"]
    assert features(PLUS)[-4:] == ["v2", "v5", "v8", "v11"]
    # a straight-angle vertex is not concave
    assert features([(0.0, 0.0), (2.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)]) == [
        "e0", "e1", "e2", "e3", "e4"]
    assert canonical(["v3", "e10", "e2", "e2"]) == ("e2", "e2", "e10", "v3")
    assert combination_type(("e0", "e0", "e3", "v5")) == "1v+3e(1x2)"


def test_multiplicity_limits():
    with pytest.raises(AssertionError, match="third finger"):
        admits_form_closure(TRIANGLES["right"], ("e0", "e0", "e0", "e1"))
    with pytest.raises(AssertionError, match="vertex takes one"):
        admits_form_closure(L_SHAPE, ("v3", "v3"))
    with pytest.raises(ValueError):
        admits_form_closure(L_SHAPE, ("e0", "v2"))  # v2 is convex
    # the three-on-one-edge argument itself: the middle wrench is a positive
    # combination of the outer two, so it never changes the positive hull
    EP = ExactPolygon(TRIANGLES["obtuse"])
    w = [EP.generators([("e", 0, k, 4)])[0] for k in (1, 2, 3)]
    assert [a + b for a, b in zip(w[0], w[2])] == [2 * x for x in w[1]]


# ------------------------------------------------------------------------------------
# hand-derived answers
# ------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(TRIANGLES))
def test_triangle_needs_two_fingers_on_one_edge(name):
    # Three fingers give 3 wrenches (never a positive basis of R^3); four fingers need
    # all three normals (two alone lie in a half-plane), so one edge carries two. Each
    # such multiset works: put the three fingers at the incircle's touching points
    # (concurrent normals, equilibrium, rank 2), then split one finger into two on
    # either side of its touching point: (0, 0, d x n) leaves the plane, rank 3.
    P = TRIANGLES[name]
    expected = {("e0", "e0", "e1", "e2"), ("e0", "e1", "e1", "e2"), ("e0", "e1", "e2", "e2")}
    res = enumerate_form(P, include_redundant=True)
    assert _sets(res) == expected and not _sets(res, True)
    assert admits_form_closure(P, ("e0", "e1", "e2")) == (False, None)
    assert not admits_form_closure(P, ("e0", "e0", "e1", "e1"))[0]


@pytest.mark.parametrize("P", [RECTANGLE, RECTANGLE[::-1], SQUARE])
def test_rectangle_one_finger_per_side(P):
    # Four fingers must cover the four normal directions, so only (e0, e1, e2, e3)
    # can work; it does (pinwheel), and nothing with two on one side can.
    res = enumerate_form(P, include_redundant=True)
    assert _sets(res) == {("e0", "e1", "e2", "e3")} and not _sets(res, True)
    assert not admits_form_closure(P, ("e0", "e0", "e1", "e2"))[0]
    ok, w = admits_form_closure(P, ("e0", "e1", "e2", "e3"))
    assert ok and len(set(t for _, t in w)) > 1  # not all at the concurrent t = 1/2


def test_square_max_slack_point_is_the_rank_trap():
    # The symmetric max-slack optimum puts every finger at t = 1/2: all four normals
    # meet at the centre, rank 2. The reference must still find a rank-3 placement.
    R = FormReference(SQUARE)
    ok, w = R.admits_form_closure(("e0", "e1", "e2", "e3"))
    assert ok and R.stats["trap"] == 1 and R.stats["trap-escaped"] == 1
    at_half = [("e", i, 1, 2) for i in range(4)]
    assert not positively_spans(R.EP.generators(at_half))
    assert verify_witness(SQUARE, w)


def test_l_shape():
    # v3 = (1,1) pushes down and left; up comes only from e0, right only from e5, so
    # every combination with v3 contains (v3, e0, e5), which works (fingers at x = y =
    # 3/2). Edge quadruples need one edge per direction: e0, e5, one of the left-facing
    # e1/e3 and one of the down-facing e2/e4; all four work (the up and right fingers
    # range over the whole 3-unit side, so the pinwheel sign condition is satisfiable).
    res = enumerate_form(L_SHAPE, include_redundant=True)
    minimal = {("e0", "e5", "v3"), ("e0", "e1", "e2", "e5"), ("e0", "e1", "e4", "e5"),
               ("e0", "e2", "e3", "e5"), ("e0", "e3", "e4", "e5")}
    redundant = {canonical(("e0", "e5", "v3", e)) for e in features(L_SHAPE)[:6]}
    assert _sets(res, False) == minimal
    assert _sets(res, True) == redundant
    assert len(redundant) == 6  # e0 and e5 may carry a second finger
    ok, w = admits_form_closure(L_SHAPE, ("e0", "e5", "v3"))
    assert ok and verify_witness(L_SHAPE, w)
    # equilibrium a (x - 1) = b (y - 1): both fingers at 1 is rank 2, not closure
    EP = ExactPolygon(L_SHAPE)
    assert not positively_spans(EP.generators([("e", 0, 1, 3), ("e", 5, 2, 3), ("v", 3)]))


def test_two_concave_vertices_hold_the_plus_sign():
    # Diagonally opposite inner corners push (up, right) and (down, left) along four
    # lines forming a pinwheel: form closure with two fingers. Adjacent corners miss a
    # direction.
    res = enumerate_form(PLUS)
    pairs = {m for m in _sets(res) if len(m) == 2}
    assert pairs == {("v2", "v8"), ("v5", "v11")}
    for a, b in itertools.combinations(["v2", "v5", "v8", "v11"], 2):
        assert admits_form_closure(PLUS, (a, b))[0] == ((a, b) in pairs)
    types = Counter(combination_type(m) for m in _sets(res))
    assert set(types) == {"2v", "2v+1e", "2v+2e", "1v+2e", "1v+3e", "4e"}


def test_three_concave_vertices_of_opposite_pairs():
    R = FormReference(THREE_NOTCH)
    assert R.features()[-3:] == ["v0", "v3", "v6"]
    ok, w = R.admits_form_closure(("v0", "v3", "v6"))
    assert ok and w == (("v0", None), ("v3", None), ("v6", None))
    for pair in itertools.combinations(("v0", "v3", "v6"), 2):
        assert not R.admits_form_closure(pair)[0]
    G = R.EP.generators([("v", 0), ("v", 3), ("v", 6)])
    assert positively_spans(G)
    assert not any(positively_spans(list(s)) for s in itertools.combinations(G, 5))
    res = R.enumerate()
    assert ("v0", "v3", "v6") in _sets(res)
    assert {"3v", "2v+1e", "1v+2e", "1v+2e(1x2)", "1v+3e", "2v+2e", "4e", "4e(1x2)"} <= {
        combination_type(m) for m in _sets(res)}


# ------------------------------------------------------------------------------------
# the proof paths of the decision
# ------------------------------------------------------------------------------------

def test_every_equilibrium_concurrent_is_proved_false():
    # Two fingers on each of two opposite sides: equilibria exist (four vertical lines)
    # but every placement has rank 2. With the normals test switched off the decision
    # must reach the lattice proof and answer False.
    R = FormReference(RECTANGLE)
    fids = (0, 0, 2, 2)
    assert R.decide(fids, prune=False) == (False, None, "concurrent")
    assert R.decide(fids, prune=True) == (False, None, "normals")


def test_pruning_and_lp_agree_with_independent_checks(small_population):
    """The normals test never changes a verdict; every "no equilibrium" has a dual
    certificate from ``separating_direction``; every yes is positively spanning."""
    seen = Counter()
    for name, P in small_population[::5] + [("L", L_SHAPE), ("plus", PLUS),
                                            ("three", THREE_NOTCH)]:
        R = FormReference(P)
        for k in (2, 3, 4):
            for fids in R.multisets(k):
                ok, ts, why = R.decide(fids, prune=True)
                ok2, _, why2 = R.decide(fids, prune=False)
                assert ok == ok2, (name, fids, why, why2)
                seen[why] += 1
                seen["noprune-" + why2] += 1
                if why in ("no-equilibrium", "form-closure"):
                    edges = [f for f in fids if f < R.n]
                    verts = [f - R.n for f in fids if f >= R.n]
                    cols = R._columns(edges, verts)
                    c = separating_direction(cols)
                    if why == "form-closure":
                        assert c is None, (name, fids)
                    else:
                        assert c is not None and any(
                            sum(a * b for a, b in zip(c, g)) > 0 for g in cols), (name, fids)
    assert seen["no-equilibrium"] > 50 and seen["form-closure"] > 500
    assert seen["noprune-concurrent"] > 50  # the lattice proof ran many times


def _random_t(rng):
    return Fraction(rng.randrange(1, 64), 64) if rng.random() < 0.5 else Fraction(
        rng.randrange(1, 10 ** 6), 10 ** 6)


@pytest.mark.parametrize("P", [TRIANGLES["obtuse"], L_SHAPE, THREE_NOTCH,
                               polygon(lambda r: star(r, 7), 5),
                               polygon(lambda r: polyomino(r, 6), 7)])
def test_random_placements_never_contradict(P):
    """Exact checks of random placements: whenever one is in form closure the reference
    says so; for these fat cases random search also finds every reference answer."""
    rng = random.Random(len(P))
    R = FormReference(P)
    EP = R.EP
    res = R.enumerate(include_redundant=True)
    fc = _sets(res)
    found = set()
    for k in (2, 3, 4):
        for fids in R.multisets(k):
            names = tuple(R.name(f) for f in fids)
            tries = 40 if names in fc else 4
            for _ in range(tries):
                w = tuple((nm, _random_t(rng) if nm[0] == "e" else None) for nm in names)
                if verify_witness(EP, w):
                    assert names in fc, (names, w)
                    found.add(names)
                    break
    missed = fc - found  # thin regions (obtuse triangle, e1 twice) may be missed
    assert len(missed) <= max(1, len(fc) // 10), sorted(missed)


# ------------------------------------------------------------------------------------
# invariance
# ------------------------------------------------------------------------------------

def _rename(ms, n, mapping):
    out = []
    for f in ms:
        i = int(f[1:])
        out.append(f[0] + str(mapping(f[0], i, n)))
    return canonical(out)


def _reverse_map(kind, i, n):
    return (n - 2 - i) % n if kind == "e" else n - 1 - i


def test_invariance_under_reversal_and_shift(small_population):
    rng = random.Random(11)
    cases = small_population[1::6] + [("L", L_SHAPE), ("plus", PLUS), ("three", THREE_NOTCH)]
    for name, P in cases:
        n = len(P)
        base = enumerate_form(P, include_redundant=True)
        want = {(m, red) for m, red, _ in base}
        # reversal: e_i -> e_{n-2-i}, v_i -> v_{n-1-i}, t -> 1 - t
        rev = enumerate_form(P[::-1], include_redundant=True)
        got = {(_rename(m, n, _reverse_map), red) for m, red, _ in rev}
        assert got == want, name
        EPr = ExactPolygon(P[::-1])
        for m, red, w in base[:20]:
            wr = tuple((f[0] + str(_reverse_map(f[0], int(f[1:]), n)),
                        None if t is None else 1 - t) for f, t in w)
            assert verify_witness(EPr, wr), (name, m, wr)
        # cyclic shift by s: e_i -> e_{i-s}, v_i -> v_{i-s}
        s = rng.randrange(1, n)
        sh = enumerate_form(P[s:] + P[:s], include_redundant=True)
        got = {(_rename(m, n, lambda k, i, n: (i + s) % n), red) for m, red, _ in sh}
        assert got == want, (name, s)


def test_invariance_under_exact_similarity():
    for P in (L_SHAPE, PLUS, THREE_NOTCH, TRIANGLES["obtuse"]):
        want = {(m, r) for m, r, _ in enumerate_form(P, include_redundant=True)}
        for dx, dy, s in ((1024.0, -3.5, 1.0), (0.0, 0.0, 2.0 ** -20), (2.0 ** 30, 1.0, 8.0)):
            Q = [(x * s + dx, y * s + dy) for x, y in P]
            got = {(m, r) for m, r, _ in enumerate_form(Q, include_redundant=True)}
            assert got == want


# ------------------------------------------------------------------------------------
# witnesses and the minimal / redundant semantics
# ------------------------------------------------------------------------------------

def test_witnesses_and_minimality(small_population):
    types = Counter()
    for name, P in small_population + [("L", L_SHAPE), ("plus", PLUS),
                                      ("three", THREE_NOTCH)]:
        R = FormReference(P)
        full = R.enumerate(include_redundant=True, verify=False)
        minimal = R.enumerate(verify=False)
        assert [(m, r) for m, r, _ in minimal] == [(m, r) for m, r, _ in full if not r]
        EP = ExactPolygon(P)
        mins = _sets(full, False)
        fc = _sets(full)
        for m, red, w in full:
            assert [f for f, _ in w] == list(m), (name, m, w)
            assert all((t is None) == (f[0] == "v") for f, t in w)
            assert all(0 < t < 1 for _, t in w if t is not None)
            assert verify_witness(EP, w), (name, m, w)
            if red:
                assert any(_is_submultiset(a, m) and a != m for a in mins), (name, m)
            rec = to_record(m, red, w)
            assert rec["fingers"] == len(m) and rec["redundant"] == red
            types[combination_type(m) + (" redundant" if red else "")] += 1
        # minimal: no proper sub-multiset admits form closure (decided afresh)
        fresh = FormReference(P)
        for m in mins:
            for sub in _proper_submultisets(m):
                assert not fresh.admits_form_closure(sub, verify=False)[0], (name, m, sub)
        # every valid superset (at most 4 fingers) of a form-closure multiset is listed
        feats = R.features()
        for m in fc:
            if len(m) < 4:
                for f in feats:
                    sup = canonical(m + (f,))
                    c = Counter(sup)
                    if all(c[x] <= (2 if x[0] == "e" else 1) for x in c):
                        assert sup in fc, (name, m, sup)
    # the combination types that must occur somewhere in this population
    for t in ("4e", "4e(1x2)", "1v+2e", "1v+2e(1x2)", "1v+3e", "2v", "2v+1e", "2v+2e",
              "3v", "1v+3e redundant", "2v+1e redundant", "2v+2e redundant"):
        assert types[t] > 0, (t, types)


def test_speed_on_typical_parts():
    """Loose bounds (the reference runs on every test run): a random 10-gon, a random
    orthogonal 12-gon and a 3-tooth comb, minimal enumeration with verified witnesses."""
    rng = random.Random(5)
    while True:
        ortho = polygon(polyomino, rng.randrange(2 ** 32))
        if len(ortho) == 12:
            break
    parts = {"star10": polygon(lambda r: star(r, 10), 11), "ortho12": ortho,
             "comb": comb(random.Random(3), teeth=3, saw=False)}
    for name, P in parts.items():
        t0 = time.perf_counter()
        res = enumerate_form(P)
        dt = time.perf_counter() - t0
        assert res and dt < 5.0, (name, dt)
