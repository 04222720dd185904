"""Self-test of the brute-force force-closure reference ``reference/enumerate_force.py``.

The reference is what the fast force-closure enumerator is compared with on every run, so
it is checked here on its own: hand-derived answers (square and rectangle, a 3-4-5
triangle at its exact friction thresholds, an L-shape with its concave vertex), the proof
paths of the decision (the half-plane pruning, the dual certificate of every "no
equilibrium", the rank argument), mu = 0 against the frictionless form-closure reference,
monotonicity in mu, invariance under reversal of the vertex order and exact similarity,
and the existing exact single-grasp check ``Polygon.check(fingers, mu=mu).force_closure``:
random placements it accepts must be admitted by the reference, and every reference
witness must pass it.

The shared test population (``force_population``) and a session cache of reference
results (``reference_result``) live here too; ``test_force_reference.py`` (the engine
against the reference) imports them, so each reference enumeration runs once per session.
"""

from __future__ import annotations

import functools
import itertools
import random
import sys
import time
from collections import Counter
from fractions import Fraction
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from reference.enumerate_force import (  # noqa: E402
    ForceReference,
    admits_force_closure,
    as_exact_mu,
    canonical,
    combination_type,
    enumerate_force,
    verify_witness,
    witness_to_fingers,
)
from reference.enumerate_form import FormReference, witness_fingers  # noqa: E402
from reference.exact_lp import maximize, separating_direction  # noqa: E402
from reference.polygons import (  # noqa: E402
    collinear_run,
    comb,
    histogram,
    parallel,
    polygon,
    polyomino,
    polyomino_unit,
    population,
    regular,
    slit,
    star,
    star_int,
    triangle,
)
from reference.wrenches import ExactPolygon  # noqa: E402

MUS = (0.1, 0.25, 0.5, 1.0)  # the engine comparison's friction coefficients (doubles)
MAX_N = 8  # multisets of at most three of n + m features: keep n small
MIN_POPULATION = 100

SQUARE = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
RECTANGLE = [(0.0, 0.0), (4.0, 0.0), (4.0, 1.0), (0.0, 1.0)]
DIAMOND = [(0.0, -2.0), (2.0, 0.0), (0.0, 2.0), (-2.0, 0.0)]
# Right triangle 3-4-5: e0 = (0,0)-(4,0), e1 = (4,0)-(0,3), e2 = (0,3)-(0,0).
TRIANGLE_345 = [(0.0, 0.0), (4.0, 0.0), (0.0, 3.0)]
L_SHAPE = [(0.0, 0.0), (3.0, 0.0), (3.0, 1.0), (1.0, 1.0), (1.0, 3.0), (0.0, 3.0)]
# An inverted T: a 2 x 2 block on a 4 x 1 base, concave v3 = (3, 1) and v6 = (1, 1).
NOTCH = [(0.0, 0.0), (4.0, 0.0), (4.0, 1.0), (3.0, 1.0), (3.0, 3.0), (1.0, 3.0), (1.0, 1.0),
         (0.0, 1.0)]
# A thin slanted V-slot cut from the top: at its bottom v4 the inward normals of the two
# walls are nearly opposite (about 179.43 degrees apart), so already for mu > 0.005 (the
# tangent of half the 0.57-degree gap) the four cone edges of the vertex alone positively
# span the plane.
SPIKE = [(0.0, 0.0), (6.0, 0.0), (6.0, 6.0), (3.0, 6.0), (3.05, 1.0), (2.95, 6.0),
         (0.0, 6.0)]


# ------------------------------------------------------------------------------------
# the shared population and the session cache
# ------------------------------------------------------------------------------------

def _small_random(seed=0xF0C5, count=56):
    """Small random and adversarial parts (at most MAX_N vertices), every third one
    clockwise: stars (float and integer), polyominoes, combs (rectilinear and saw),
    slits, parallel-edge parts, collinear runs, triangles, histograms."""
    rng = random.Random(seed)
    gens = [
        lambda r: star(r, n=r.randint(4, MAX_N)),
        lambda r: star_int(r, n=r.randint(4, MAX_N)),
        lambda r: polyomino(r, cells=r.randint(2, 4)),
        lambda r: comb(r, teeth=2, saw=r.random() < 0.5),
        slit,
        parallel,
        collinear_run,
        triangle,
        lambda r: histogram(r, k=r.randint(1, 2)),
        lambda r: polyomino_unit(r, cells=r.randint(2, 3)),
    ]
    out = []
    k = 0
    while len(out) < count:
        P = polygon(gens[k % len(gens)], rng.randrange(2 ** 32))
        if len(P) <= MAX_N:
            out.append((f"small-{k}", P[::-1] if k % 3 == 1 else P))
        k += 1
    return out


@functools.lru_cache(maxsize=None)
def _population_tuple():
    pop = [(name, P) for name, P in population() if len(P) <= MAX_N]
    pop += _small_random()
    pop += [("square", SQUARE), ("rectangle-cw", RECTANGLE[::-1]), ("diamond", DIAMOND),
            ("triangle-345", TRIANGLE_345), ("L", L_SHAPE), ("notch-cw", NOTCH[::-1]),
            ("spike", SPIKE),
            ("regular-7", regular(7, r=3.0, phase=0.1))]
    names = [name for name, _ in pop]
    assert len(set(names)) == len(names), Counter(names).most_common(3)
    return tuple((name, tuple(P)) for name, P in pop)


def force_population():
    """(name, vertices) of the shared population: every part has at most MAX_N vertices."""
    return [(name, list(P)) for name, P in _population_tuple()]


def fully_decided(name) -> bool:
    """Whether ``reference_result`` decides the redundant candidates of this part by
    their own LPs too (every fourth part of the population; the rest take redundancy from
    the monotonicity proof, which is exact but skips those LPs)."""
    return name in _fully_decided_names()


@functools.lru_cache(maxsize=None)
def _fully_decided_names():
    return frozenset(name for name, _ in _population_tuple()[::4])


@functools.lru_cache(maxsize=None)
def _reference(name, mu):
    P = dict(_population_tuple())[name]
    R = ForceReference(P, mu)
    full = R.enumerate(include_redundant=True, verify=False,
                       decide_redundant=fully_decided(name))
    return R, full


def reference_result(name, mu):
    """(ForceReference, enumerate(include_redundant=True)) for a population part, cached
    for the session (mu a float or Fraction). Witnesses are not re-verified here:
    ``test_witnesses_and_minimality`` and ``test_every_reference_witness_passes_the_
    engine_check`` verify them."""
    return _reference(name, as_exact_mu(mu))


def _sets(res, redundant=None):
    return {m for m, red, _ in res if redundant is None or red == redundant}


def _is_submultiset(a, b) -> bool:
    ca, cb = Counter(a), Counter(b)
    return all(cb[k] >= v for k, v in ca.items())


def test_population_is_large_and_varied():
    pop = force_population()
    assert len(pop) >= MIN_POPULATION, len(pop)
    assert all(3 <= len(P) <= MAX_N for _, P in pop)
    cw = sum(1 for _, P in pop if not ExactPolygon(P).ccw)
    concave = sum(1 for _, P in pop if ExactPolygon(P).concave_vertices())
    triangles = sum(1 for _, P in pop if len(P) == 3)
    assert cw >= 25 and concave >= 30 and triangles >= 5, (cw, concave, triangles)


# ------------------------------------------------------------------------------------
# hand-derived answers
# ------------------------------------------------------------------------------------

def _two_finger_rule(pairs_admitted, feats):
    """Every admitted multiset of these convex parts (no concave vertex) is an admitted
    pair or a triple containing one (proved per part below). Returns the expected
    (minimal set, redundant set) at most three fingers, edges at most twice."""
    minimal = set(pairs_admitted)
    redundant = set()
    for combo in itertools.combinations_with_replacement(feats, 3):
        if max(Counter(combo).values()) > 2:
            continue
        if any(_is_submultiset(p, combo) for p in pairs_admitted):
            redundant.add(canonical(combo))
    return minimal, redundant


SQUARE_MUS = [Fraction(1, 1000), 0.1, 0.25, 0.5, 1.0, 1.0 + 2.0 ** -20, Fraction(3, 2),
              2.0, 10.0]


@pytest.mark.parametrize("P", [SQUARE, RECTANGLE[::-1], DIAMOND],
                         ids=["square", "rectangle-cw", "diamond"])
@pytest.mark.parametrize("mu", SQUARE_MUS, ids=str)
def test_rectangles_opposite_sides_always_adjacent_iff_mu_above_one(P, mu):
    # Two contacts hold a part in force closure iff the segment between them lies in the
    # interior of both friction cones (Nguyen 1988). Opposite sides: fingers facing each
    # other along a common normal, inside both open cones for every mu > 0. Adjacent
    # sides (right angle): the segment makes angles a, b with the two normals with
    # a + b = 90 degrees, so both < atan(mu) needs atan(mu) > 45 degrees, i.e. mu > 1;
    # for mu > 1 the isosceles placement (a = b = 45 degrees) works.
    # Triples with no admitted pair: three distinct sides contain an opposite pair; a
    # doubled side with an adjacent one has the directions of that adjacent pair, which
    # for mu <= 1 lie in a closed half-plane (for the bottom/right sides of the unit
    # square: (+-mu, 1) and (-1, +-mu) all have (-1, 1) . f >= 0), so they fail.
    feats = ["e0", "e1", "e2", "e3"]
    pairs = {("e0", "e2"), ("e1", "e3")}
    if as_exact_mu(mu) > 1:
        pairs |= {("e0", "e1"), ("e1", "e2"), ("e2", "e3"), ("e0", "e3")}
    minimal, redundant = _two_finger_rule(pairs, feats)
    res = enumerate_force(P, mu, include_redundant=True)
    assert _sets(res, False) == minimal
    assert _sets(res, True) == redundant
    assert {combination_type(m) for m in minimal} == {"2e"}


@pytest.mark.parametrize("P", [SQUARE, RECTANGLE, TRIANGLE_345, regular(6)])
def test_frictionless_convex_parts_have_nothing_with_three_fingers(P):
    # mu = 0 and no concave vertex: at most three generators (one normal per finger),
    # fewer than the four a positive basis of R^3 needs.
    R = ForceReference(P, 0)
    assert R.enumerate(include_redundant=True) == []
    assert R.stats["generators"] == R.stats["decide"]


def _triangle_expected(mu):
    # Adjacent sides meeting at interior angle alpha: by Nguyen's criterion the segment
    # between the contacts must make angles < phi = atan(mu) with both inward normals;
    # the angle between one normal and the other's negative is alpha, so alpha < 2 phi is
    # needed, and the isosceles placement near the vertex achieves it: admitted iff
    # tan(alpha / 2) = sin(alpha) / (1 + cos(alpha)) < mu. Exactly: 1/3 at (4,0)
    # (e0, e1: cos = 4/5), 1/2 at (0,3) (e1, e2: cos = 3/5), 1 at (0,0) (e2, e0).
    # A doubled side with an adjacent one has the pair's four directions, which
    # positively span the plane iff alpha < 2 phi too (the two gaps between the cones
    # are pi - alpha - 2 phi and pi + alpha - 2 phi): admitted iff the pair is.
    # Three sides: fingers at the incircle's touching points have concurrent normals in
    # equilibrium with positive weights; each normal is half the sum of its two cone
    # edges, and the rank is 3 (distinct points, mu > 0): admitted for every mu > 0,
    # minimal iff no pair is.
    mu = as_exact_mu(mu)
    thresholds = {("e0", "e1"): Fraction(1, 3), ("e1", "e2"): Fraction(1, 2),
                  ("e0", "e2"): Fraction(1)}
    pairs = {p for p, th in thresholds.items() if mu > th}
    minimal, redundant = _two_finger_rule(pairs, ["e0", "e1", "e2"])
    if pairs:
        redundant.add(("e0", "e1", "e2"))
    else:
        minimal.add(("e0", "e1", "e2"))
    return minimal, redundant


TRIANGLE_MUS = [Fraction(1, 10 ** 6), 0.1, 1 / 3, Fraction(1, 3), Fraction(1, 3) + Fraction(1, 10 ** 12),
                0.4, 0.5, 0.5 + 2.0 ** -40, 0.75, 1.0, Fraction(1) + Fraction(1, 10 ** 9), 3.0]


@pytest.mark.parametrize("mu", TRIANGLE_MUS, ids=str)
@pytest.mark.parametrize("orient", ["ccw", "cw"])
def test_triangle_345_at_its_exact_thresholds(mu, orient):
    minimal, redundant = _triangle_expected(mu)
    P = TRIANGLE_345
    if orient == "cw":
        # reversed order: e_i -> e_{n-2-i} (n = 3): e0 <-> e1, e2 stays
        P = P[::-1]
        ren = {"e0": "e1", "e1": "e0", "e2": "e2"}
        minimal = {canonical(ren[f] for f in m) for m in minimal}
        redundant = {canonical(ren[f] for f in m) for m in redundant}
    res = enumerate_force(P, mu, include_redundant=True)
    assert _sets(res, False) == minimal
    assert _sets(res, True) == redundant


def test_float_mu_is_the_exact_double():
    # 1/3 as a double is slightly below 1/3: e0/e1 of the 3-4-5 triangle just fails,
    # and the exact value 1/3 fails too (strict), the next rational above passes.
    assert as_exact_mu(1 / 3) < Fraction(1, 3)
    assert as_exact_mu(0.1) == Fraction(0.1) != Fraction(1, 10)
    assert not admits_force_closure(TRIANGLE_345, ("e0", "e1"), 1 / 3)[0]
    assert not admits_force_closure(TRIANGLE_345, ("e0", "e1"), Fraction(1, 3))[0]
    ok, w = admits_force_closure(TRIANGLE_345, ("e0", "e1"), Fraction(1, 3) + Fraction(1, 10 ** 15))
    assert ok and verify_witness(TRIANGLE_345, w, Fraction(1, 3) + Fraction(1, 10 ** 15))
    with pytest.raises(ValueError):
        as_exact_mu(-0.5)
    with pytest.raises(ValueError):
        as_exact_mu(float("inf"))


@pytest.mark.parametrize("mu", [Fraction(1, 100), 0.25, 1.0, 4.0])
def test_l_shape_concave_vertex(mu):
    # v3 = (1, 1) pushes down along e2's normal (0, -1) and left along e3's (-1, 0).
    # (v3, e0): a finger at (1, 0) pushes up along the same vertical line; with the
    # frictionless normals this is an equilibrium of two opposite forces, and splitting
    # each normal into its two cone edges gives four generators (two at each of two
    # distinct points) in strictly positive equilibrium of rank 3: positively spanning,
    # so adding the vertex's other two generators keeps it so. Same for (v3, e5). No
    # single finger ever works, so both pairs are minimal. At mu = 0 the pair has three
    # generators: never.
    R = ForceReference(L_SHAPE, mu)
    res = R.enumerate()
    for pair in (("e0", "v3"), ("e5", "v3")):
        assert pair in _sets(res), (mu, pair)
    assert not ForceReference(L_SHAPE, 0).admits_force_closure(("e0", "v3"))[0]
    assert "1v+1e" in {combination_type(m) for m in _sets(res)}


def test_single_finger_never():
    # One edge: one or two generators, fewer than four (and every direction has
    # (n +- mu d) . n = |n|^2 > 0: a half-plane, checked with the pruning off). One
    # vertex: all lines of force through v, so every generator lies in the plane
    # {(f, v x f)} (rank 2), decided by the lattice proof when the LP finds equilibria.
    why = Counter()
    for name, P in force_population()[::3] + [("spike", SPIKE)]:
        for mu in (0, Fraction(1, 10), 1.0, 5.0, 100.0):
            R = ForceReference(P, mu)
            for (f,) in R.multisets(1):
                ok, _, reason = R.decide((f,))
                assert not ok, (name, mu, R.name(f))
                why[(R.name(f)[0], reason)] += 1
                if f < R.n:
                    assert reason == "generators"
                    cols = R._columns([f], [])
                    assert not ForceReference._strictly_positive_equilibrium(cols)
    assert why[("v", "concurrent")] > 0 and why[("v", "directions")] > 0, why


def test_spike_vertex_alone_is_the_rank_trap():
    # Below mu = 0.005 the vertex's four directions lie in a half-plane (pruned); above
    # it they positively span the plane, so the LP finds strictly positive equilibria,
    # all through v4 (rank 2): the lattice proof must answer "concurrent". With one more
    # finger the rank is 3 (two distinct points, mu > 0).
    for mu, why in ((0.004, "directions"), (0.006, "concurrent")):
        R = ForceReference(SPIKE, mu)
        assert R.decide((R.fid("v4"),)) == (False, None, why)
    R = ForceReference(SPIKE, 5.0)
    assert R.concave == [4]
    assert R.decide((R.fid("v4"),)) == (False, None, "concurrent")
    assert R.stats["trap"] == 1 and R.stats["concurrent"] == 1
    ok, w = R.admits_force_closure(("e0", "v4"))
    assert ok and R.stats["trap-distinct-features"] == 0


@pytest.mark.parametrize("mu", [0, 0.25, 1.0])
def test_multiplicity_limits(mu):
    R = ForceReference(L_SHAPE, mu)
    with pytest.raises(AssertionError, match="third finger"):
        R.decide((0, 0, 0))
    with pytest.raises(AssertionError, match="vertex takes one"):
        R.decide((R.fid("v3"), R.fid("v3")))
    with pytest.raises(ValueError):
        R.fid("v2")  # convex
    # doubled edges are generated, tripled ones and doubled vertices are not
    ms = list(R.multisets(3))
    assert (0, 0, 1) in ms and (0, 0, 0) not in ms
    assert all(Counter(m)[R.fid("v3")] <= 1 for m in ms)
    # the third-finger argument: the middle wrench of one direction at three t's is the
    # mean of the outer two (the generator is affine in t)
    EP = ExactPolygon(L_SHAPE)
    gens = [EP.generators([("e", 0, k, 4)], Fraction(1, 2)) for k in (1, 2, 3)]
    for j in range(2):
        assert [a + b for a, b in zip(gens[0][j], gens[2][j])] == [2 * x for x in gens[1][j]]


def test_the_frictionless_rank_trap_is_proved():
    # Two frictionless fingers on each of two opposite sides: equilibria exist (four
    # vertical lines), every placement has rank 2. With the half-plane test off the
    # decision must reach the lattice proof. With friction (any mu > 0) it is admitted.
    R = ForceReference(RECTANGLE, 0)
    assert R.decide((0, 0, 2, 2), prune=False) == (False, None, "concurrent")
    assert R.decide((0, 0, 2, 2)) == (False, None, "directions")
    assert ForceReference(RECTANGLE, Fraction(1, 100)).decide((0, 0, 2, 2))[0]


# ------------------------------------------------------------------------------------
# the proof paths against independent checks
# ------------------------------------------------------------------------------------

def test_mu_zero_equals_the_form_closure_reference():
    # mu = 0: the friction cone is the normal, a vertex pushes along its two normals:
    # exactly frictionless form closure, decided by a different code path (two corner
    # columns per finger and the form reference's own LP set-up).
    pop = force_population() + [("notch", NOTCH), ("three-notch", _THREE_NOTCH),
                                ("plus", PLUS)]
    types = Counter()
    for name, P in pop:
        R = ForceReference(P, 0)
        got = {(m, r) for m, r, _ in R.enumerate(include_redundant=True)}
        want = {(m, r) for m, r, _ in FormReference(P).enumerate(3, True, False)}
        assert got == want, (name, sorted(got ^ want)[:5])
        types.update(combination_type(m) for m, r in got if not r)
    assert {"2v", "1v+2e", "2v+1e", "3v"} <= set(types), types


PLUS = [(1.0, 0.0), (2.0, 0.0), (2.0, 1.0), (3.0, 1.0), (3.0, 2.0), (2.0, 2.0),
        (2.0, 3.0), (1.0, 3.0), (1.0, 2.0), (0.0, 2.0), (0.0, 1.0), (1.0, 1.0)]
_THREE_NOTCH = [(0.0, 0.0), (0.0, -1.0), (4.0, -1.0), (4.0, 0.0), (5.0, 1.0), (1.0, 5.0),
                (0.0, 4.0), (-1.0, 4.0), (-1.0, 0.0)]


def _stiemke_certificate(cols):
    """A c with ``c . g >= 0`` for every column and ``> 0`` for one, or None.

    Stiemke's alternative: exactly one of "some u > 0 has sum u_g g = 0" and "such a c
    exists" holds. Maximise ``sum_g c . g`` over ``c . g >= 0``, ``-1 <= c_k <= 1`` (c
    split into non-negative parts, ``exact_lp.maximize`` on Fractions): the optimum is
    positive iff c exists. The dual side of the reference's primal LP, set up apart from
    it (and unlike ``separating_direction`` valid for rank-deficient columns too).
    """
    d = 3
    tot = [sum(g[k] for g in cols) for k in range(d)]
    A_ub, b_ub = [], []
    for g in cols:
        A_ub.append([-v for v in g] + list(g))
        b_ub.append(0)
    for k in range(2 * d):
        row = [0] * (2 * d)
        row[k] = 1
        A_ub.append(row)
        b_ub.append(1)
    res = maximize(tot + [-v for v in tot], A_ub=A_ub, b_ub=b_ub)
    assert res.status == "optimal"
    if res.value == 0:
        return None
    return [res.x[k] - res.x[d + k] for k in range(d)]


def test_pruning_and_lp_agree_with_dual_certificates():
    """The half-plane test never changes a verdict; every "no equilibrium" has a dual
    certificate c (c . g >= 0 for every corner generator, > 0 for one) from
    ``separating_direction``; every yes has positively spanning corner generators; with
    mu > 0 the rank trap is entered only by single features (module doc)."""
    seen = Counter()
    for j, (name, P) in enumerate(force_population()[::10] + [("notch", NOTCH),
                                                             ("spike", SPIKE)]):
        for mu in ((0.1, 1.0) if j % 2 else (0.25, 0.5)):
            R = ForceReference(P, mu)
            for k in (1, 2, 3):
                for fids in R.multisets(k):
                    ok, _, why = R.decide(fids, prune=True)
                    ok2, _, why2 = R.decide(fids, prune=False)
                    assert ok == ok2, (name, mu, fids, why, why2)
                    seen[why] += 1
                    seen["noprune-" + why2] += 1
                    if (why == "no-equilibrium" or seen["noprune-" + why2] % 5 == 0) and (
                            why2 in ("no-equilibrium", "force-closure")):
                        cols = R._columns(*R._split(fids))
                        c = _stiemke_certificate(cols)
                        if why2 == "force-closure":
                            assert c is None, (name, fids)
                        else:
                            assert c is not None, (name, fids)
                            dots = [sum(a * b for a, b in zip(c, g)) for g in cols]
                            assert min(dots) >= 0 and max(dots) > 0, (name, fids)
            assert R.stats["trap-distinct-features"] == 0, (name, mu)
    assert seen["no-equilibrium"] >= 10 and seen["force-closure"] > 300, seen
    assert seen["noprune-no-equilibrium"] > seen["no-equilibrium"], seen


@pytest.mark.parametrize("mu", MUS)
def test_rank_is_automatic_with_friction_and_two_features(mu):
    # The proof in the module doc, checked over the whole population: no multiset with
    # two distinct features ever enters the rank trap when mu > 0.
    total = Counter()
    for name, _ in force_population():
        R, _full = reference_result(name, mu)
        total.update(R.stats)
        assert R.stats["trap-distinct-features"] == 0, name
    assert total["yes"] > 1000, total


def test_monotone_in_mu():
    # n +- mu d is a positive combination of n + mu' d and n - mu' d for mu < mu'
    # (weights (1 + mu/mu')/2 and (1 - mu/mu')/2), so every generator at mu lies in the
    # cone at mu' at the same point: the admitted set can only grow with mu, starting
    # from frictionless form closure at mu = 0. Each mu is decided afresh.
    ladder = [0, Fraction(1, 20), 0.1, 0.25, 0.5, 1.0, 2.0]
    grew = 0
    for name, P in force_population()[1::4] + [("notch", NOTCH), ("L", L_SHAPE)]:
        prev = set()
        for mu in ladder:
            cur = _sets(enumerate_force(P, mu, include_redundant=True, verify=False,
                                        decide_redundant=False))
            assert prev <= cur, (name, mu, sorted(prev - cur)[:5])
            grew += len(cur - prev) > 0 and bool(prev)
            prev = cur
    assert grew > 20, grew


def _reverse_name(f, n):
    i = int(f[1:])
    return f"e{(n - 2 - i) % n}" if f[0] == "e" else f"v{n - 1 - i}"


def test_invariance_under_reversal_and_similarity():
    fast = dict(include_redundant=True, verify=False, decide_redundant=False)
    for name, P in force_population()[2::9] + [("notch", NOTCH), ("L", L_SHAPE)]:
        n = len(P)
        mu = 0.25 if len(P) % 2 else 1.0
        base = enumerate_force(P, mu, **fast)
        want = {(m, r) for m, r, _ in base}
        # reversal: e_i -> e_{n-2-i}, v_i -> v_{n-1-i}, t -> 1 - t
        rev = enumerate_force(P[::-1], mu, **fast)
        got = {(canonical(_reverse_name(f, n) for f in m), r) for m, r, _ in rev}
        assert got == want, name
        EPr = ExactPolygon(P[::-1])
        for m, _, w in base[:10]:
            wr = tuple((_reverse_name(f, n), None if t is None else 1 - t) for f, t in w)
            assert verify_witness(EPr, wr, mu), (name, m, wr)
    # exact similarities of integer parts: translation, power-of-two scale, 90-degree turn
    for P in (L_SHAPE, NOTCH, TRIANGLE_345, _THREE_NOTCH):
        want = {(m, r) for m, r, _ in enumerate_force(P, 0.5, **fast)}
        for dx, dy, s in ((1024.0, -3.5, 1.0), (0.0, 0.0, 2.0 ** -20), (2.0 ** 30, 1.0, 8.0)):
            Q = [(x * s + dx, y * s + dy) for x, y in P]
            assert {(m, r) for m, r, _ in enumerate_force(Q, 0.5, **fast)} == want
        Q = [(-y, x) for x, y in P]
        assert {(m, r) for m, r, _ in enumerate_force(Q, 0.5, **fast)} == want


def _generators(EP, w, mu):
    fingers = [("e", int(f[1:]), t.numerator, t.denominator) if t is not None
               else ("v", int(f[1:])) for f, t in w]
    return EP.generators(fingers, mu)


@pytest.mark.parametrize("mu", MUS)
def test_witnesses_and_minimality(mu):
    """Every witness lists the multiset in order, t strictly inside (0, 1), and
    positively spans (``verify_witness``, primal, for the minimal ones and every
    witness of every eighth part; the dual ``separating_direction`` for the minimal ones of
    every fourth part; ``Polygon.check`` below takes every witness); a redundant multiset contains a minimal one; no proper
    sub-multiset of a minimal one admits (decided afresh); every valid superset of an
    admitted multiset (at most three fingers) is admitted; the minimal-only enumeration
    is the full one without the redundant rows."""
    mu_x = as_exact_mu(mu)
    types = Counter()
    verified = 0
    for k, (name, P) in enumerate(force_population()):
        R, full = reference_result(name, mu)
        EP = ExactPolygon(P)
        mins = _sets(full, False)
        fc = _sets(full)
        minimal_only = R.enumerate(include_redundant=False, verify=False,
                                   decide_redundant=fully_decided(name))
        assert [(m, r, w) for m, r, w in minimal_only] == [x for x in full if not x[1]]
        for m, red, w in full:
            assert tuple(f for f, _ in w) == m
            assert all((t is None) == (f[0] == "v") for f, t in w)
            assert all(0 < t < 1 for _, t in w if t is not None)
            if not red or k % 8 == 0:
                assert verify_witness(EP, w, mu_x), (name, m, w)
                verified += 1
            if not red and k % 4 == 0:
                assert separating_direction(_generators(EP, w, mu_x)) is None, (name, m, w)
            if red:
                assert any(sub in mins for j in range(1, len(m))
                           for sub in itertools.combinations(m, j)), (name, m)
            types[combination_type(m) + (" redundant" if red else "")] += 1
        fresh = ForceReference(P, mu)
        for m in mins:
            for j in range(1, len(m)):
                for sub in set(itertools.combinations(m, j)):
                    assert not fresh.admits_force_closure(sub, verify=False)[0], (name, m, sub)
        feats = R.features()
        for m in fc:
            if len(m) < 3:
                for f in feats:
                    sup = canonical(m + (f,))
                    c = Counter(sup)
                    if all(c[x] <= (2 if x[0] == "e" else 1) for x in c):
                        assert sup in fc, (name, m, sup)
    assert verified > 500, verified
    for t in ("2e", "1v+1e", "2v", "1v+2e", "3e redundant", "3e(1x2) redundant",
              "1v+2e redundant", "1v+2e(1x2) redundant", "2v+1e redundant"):
        assert types[t] > 0, (mu, t, types)


# ------------------------------------------------------------------------------------
# against the existing exact single-grasp check Polygon.check(fingers, mu=mu)
# ------------------------------------------------------------------------------------

def _engine_polygon(P):
    from immobilize import Polygon
    return Polygon(P)


@pytest.mark.parametrize("mu", MUS)
def test_every_reference_witness_passes_the_engine_check(mu):
    """Minimal witnesses through the public ``Polygon.check`` (exact ``p/q`` strings), the
    many redundant ones through the same core call without the second-order test and
    the margin (a quarter of the time)."""
    np = pytest.importorskip("numpy")
    from immobilize import _core
    mu_x = as_exact_mu(mu)
    mu_core = mu_x.as_integer_ratio()
    checked = 0
    for name, P in force_population():
        _, full = reference_result(name, mu)
        part = _engine_polygon(P)
        core = _core.Polygon(np.array(P, dtype=np.float64))
        for m, red, w in full:
            if not red:
                fingers = witness_to_fingers(w)
                assert part.check(fingers, mu=mu_x).force_closure, (name, m, fingers)
            else:
                fingers = witness_fingers(w)
                r = core.check(fingers, mu=mu_core, second_order=False, margin=False)
                assert r["force_closure"], (name, m, fingers)
            checked += 1
    assert checked > 2000, checked


def _random_t(rng) -> float:
    """A double strictly inside (0, 1): dyadic, uniform, or within 1e-3 of an end (where
    thin regions live)."""
    r = rng.random()
    if r < 0.3:
        return rng.randrange(1, 16) / 16
    if r < 0.5:
        t = rng.uniform(1e-6, 1e-3)
        return t if rng.random() < 0.5 else 1.0 - t
    t = 0.0
    while not 0.0 < t < 1.0:
        t = rng.random()
    return t


@pytest.mark.parametrize("mu", MUS + (Fraction(3, 2),), ids=str)
def test_random_placements_the_engine_accepts_are_admitted(mu):
    """Random placements of every candidate multiset of every second part, decided by the
    existing exact check (``Polygon.check_batch``, each positive confirmed one by one with
    ``Polygon.check``): whenever it says force closure, the reference admits the
    multiset. Admitted multisets get more tries, and their witness nudged by 1e-9 must
    stay in force closure unless a t comes within 1e-9 of an end (force closure is open
    in t, so almost always it does)."""
    np = pytest.importorskip("numpy")
    rng = random.Random(f"force-placements-{mu}")
    mu_x = as_exact_mu(mu)
    positives = negatives = nudged_ok = 0
    for name, P in force_population()[::2 if mu in MUS else 6]:
        if mu in MUS:
            R, full = reference_result(name, mu)
        else:
            R = ForceReference(P, mu)
            full = R.enumerate(include_redundant=True, verify=False, decide_redundant=False)
        admitted = {m: w for m, _, w in full}
        part = _engine_polygon(P)
        for k in (1, 2, 3):
            rows, feats, ts, isv = [], [], [], []
            for fids in R.multisets(k):
                names = tuple(R.name(f) for f in fids)
                for _ in range(4 if names in admitted else 1):
                    rows.append(names)
                    feats.append([int(f[1:]) for f in names])
                    isv.append([f[0] == "v" for f in names])
                    ts.append([0.5 if f[0] == "v" else _random_t(rng) for f in names])
            if not rows:
                continue
            out = part.check_batch(np.array(feats, dtype=np.int64), np.array(ts),
                                   is_vertex=np.array(isv), mu=mu_x)
            for names, t, fc in zip(rows, ts, out["force_closure"]):
                if fc:
                    fingers = [f if f[0] == "v" else f"{f}:{tt!r}" for f, tt in zip(names, t)]
                    assert part.check(fingers, mu=mu_x).force_closure, (name, fingers)
                    assert names in admitted, (name, mu, fingers)
                    positives += 1
                else:
                    negatives += 1
        eps = Fraction(1, 10 ** 9)
        for m, w in list(admitted.items())[::3]:
            nudged = tuple((f, None if t is None else t + eps * rng.choice((-1, 1)))
                           for f, t in w)
            if all(t is None or 0 < t < 1 for _, t in nudged):
                nudged_ok += part.check(witness_to_fingers(nudged), mu=mu_x).force_closure
    assert positives > 300 and negatives > 300, (positives, negatives)
    assert nudged_ok > 50, nudged_ok


def test_speed():
    """Loose bound (the reference runs on every test run): a random 8-gon at mu = 1 with
    every multiset decided by its own LP and every witness verified."""
    P = polygon(lambda r: star(r, 8), 3)
    t0 = time.perf_counter()
    res = enumerate_force(P, 1.0, include_redundant=True)
    dt = time.perf_counter() - t0
    assert res and dt < 5.0, dt
