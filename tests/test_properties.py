"""Properties of ``_core.Polygon.check`` that hold whatever the verdicts are.

* Invariance under exactly representable rigid motions and similarities: translation by
  dyadic offsets (only where the translated doubles are exact), rotation by 90 degrees,
  mirrors (which swap the orientation), scaling by powers of two.
* Invariance under re-indexing: a cyclic shift of the vertex list (fingers remapped), and
  reversal of the vertex order (edge e_i becomes e_{n-2-i} mod n with t -> 1 - t; vertex
  v_i becomes v_{n-1-i}).
* Monotonicity: force closure at mu implies force closure at every larger mu; form
  closure implies force closure for every mu and second-order immobility.

Seeded random parts and finger sets from ``tests/reference`` (the shared population, with
the archive's parts when ``../shared`` is beside the clone, and the generated adversarial
parts), plus a hypothesis test on random integer parts.
"""

from __future__ import annotations

import random
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parent))

from reference.polygons import (  # noqa: E402
    ARCHIVE_MISSING,
    ARCHIVE_PRESENT,
    adversarial_population,
    archive_outer,
    archive_paths,
    is_simple,
    polygon,
    population,
    random_fingers,
    star_int,
)
from reference.wrenches import ExactPolygon  # noqa: E402

_core = pytest.importorskip("immobilize._core")

MUS = [Fraction(1, 10), Fraction(1, 4), Fraction(1, 2), Fraction(1)]
LADDER = [Fraction(0), Fraction(1, 64), Fraction(1, 10), Fraction(1, 4), Fraction(1, 2),
          Fraction(1), Fraction(2), Fraction(8)]


def verdicts(verts, fingers):
    part = _core.Polygon(np.array(verts, dtype=np.float64))
    out = []
    for mu in MUS:
        r = part.check(fingers, mu=mu.as_integer_ratio(), second_order=True, margin=False)
        out.append((r["form_closure"], r["force_closure"], r["second_order"]))
    return out


# ------------------------------------------------------------------------------------
# maps: (vertex map, finger map given n)
# ------------------------------------------------------------------------------------

def _same_fingers(fingers, n):
    return list(fingers)


def _translate(dx, dy):
    def vmap(P):
        Q = [(x + dx, y + dy) for x, y in P]
        exact = all(Fraction(x) + Fraction(dx) == Fraction(X)
                    and Fraction(y) + Fraction(dy) == Fraction(Y)
                    for (x, y), (X, Y) in zip(P, Q))
        return Q if exact else None
    return vmap, _same_fingers


def _linear(a, b, c, d):
    def vmap(P):
        return [(a * x + b * y, c * x + d * y) for x, y in P]
    return vmap, _same_fingers


def _scale(k):
    s = 2.0 ** k

    def vmap(P):
        Q = [(x * s, y * s) for x, y in P]
        exact = all(Fraction(X) == Fraction(x) * Fraction(s) and Fraction(Y)
                    == Fraction(y) * Fraction(s) for (x, y), (X, Y) in zip(P, Q))
        return Q if exact else None
    return vmap, _same_fingers


def _shift(s):
    def vmap(P):
        n = len(P)
        return [P[(j + s) % n] for j in range(n)]

    def fmap(fingers, n):
        out = []
        for f in fingers:
            if f[0] == "e":
                out.append(("e", (f[1] - s) % n, f[2], f[3]))
            else:
                out.append(("v", (f[1] - s) % n))
        return out
    return vmap, fmap


def _reverse():
    def vmap(P):
        return P[::-1]

    def fmap(fingers, n):
        out = []
        for f in fingers:
            if f[0] == "e":
                t = 1 - Fraction(f[2], f[3])
                out.append(("e", (n - 2 - f[1]) % n, t.numerator, t.denominator))
            else:
                out.append(("v", n - 1 - f[1]))
        return out
    return vmap, fmap


def _compose(*maps):
    def vmap(P):
        for vm, _ in maps:
            P = vm(P)
            if P is None:
                return None
        return P

    def fmap(fingers, n):
        for _, fm in maps:
            fingers = fm(fingers, n)
        return fingers
    return vmap, fmap


MAPS = {
    "translate(0.5,-0.25)": _translate(0.5, -0.25),
    "translate(1024,2^20+0.5)": _translate(1024.0, 2.0 ** 20 + 0.5),
    "translate(-(1e9+0.5),3.75)": _translate(-(1e9 + 0.5), 3.75),
    "rot90": _linear(0, -1, 1, 0),
    "rot180": _linear(-1, 0, 0, -1),
    "rot270": _linear(0, 1, -1, 0),
    "mirror-x": _linear(-1, 0, 0, 1),
    "mirror-diagonal": _linear(0, 1, 1, 0),
    "scale(2^-7)": _scale(-7),
    "scale(2^3)": _scale(3),
    "scale(2^-30)": _scale(-30),
    "scale(2^40)": _scale(40),
    "shift(1)": _shift(1),
    "shift(-3)": _shift(-3),
    "reverse": _reverse(),
    "reverse+shift(2)": _compose(_reverse(), _shift(2)),
    "mirror+reverse": _compose(_linear(-1, 0, 0, 1), _reverse()),
    "rot90+translate(0.5,0.5)+shift(5)": _compose(_linear(0, -1, 1, 0), _translate(0.5, 0.5),
                                                   _shift(5)),
}


def _cases(seed=77, per_polygon=12):
    rng = random.Random(seed)
    pop = population()
    # every random/adversarial part, and the smaller archive parts
    pop = [(name, P) for name, P in pop if not name.startswith("archive") or len(P) <= 40]
    # then the smaller generated adversarial parts (last: the cases above stay the same)
    pop += [(name, P) for name, P in adversarial_population() if len(P) <= 40]
    out = []
    for name, P in pop:
        EP = ExactPolygon(P)
        for _ in range(per_polygon):
            out.append((name, P, random_fingers(rng, EP)))
    return out


CASES = _cases()
_BASE: dict[int, list] = {}


def base_verdicts(i):
    if i not in _BASE:
        _, P, fingers = CASES[i]
        _BASE[i] = verdicts(P, fingers)
    return _BASE[i]


def test_reindexing_maps_preserve_the_contacts():
    # the finger maps themselves, checked with exact contact points and wrenches
    for name, P, fingers in CASES[::7]:
        EP = ExactPolygon(P)
        for key in ("shift(1)", "shift(-3)", "reverse", "reverse+shift(2)"):
            vmap, fmap = MAPS[key]
            Q = vmap(P)
            EQ = ExactPolygon(Q)
            g = fmap(fingers, len(P))
            assert [EP.point(f) for f in fingers] == [EQ.point(f) for f in g]
            assert sorted(EP.generators(fingers)) == sorted(EQ.generators(g))
            moved = fmap([("v", i) for i in EP.concave_vertices()], len(P))
            assert EQ.concave_vertices() == sorted(f[1] for f in moved)


@pytest.mark.parametrize("key", list(MAPS))
def test_verdicts_are_invariant(key):
    vmap, fmap = MAPS[key]
    tested = 0
    for i, (name, P, fingers) in enumerate(CASES):
        Q = vmap(P)  # every map is exact (or refused), so Q is simple when P is
        if Q is None:
            continue
        g = fmap(fingers, len(P))
        assert verdicts(Q, g) == base_verdicts(i), (key, name, P, fingers, g)
        tested += 1
    assert tested >= 200, (key, tested)


def test_mirror_swaps_orientation():
    for name, P, _ in CASES[::12]:
        Q = [(-x, y) for x, y in P]
        a = _core.Polygon(np.array(P)).orientation
        b = _core.Polygon(np.array(Q)).orientation
        assert {a, b} == {"ccw", "cw"}
        assert _core.Polygon(np.array(P[::-1])).orientation == b


def test_force_closure_is_monotone_in_mu():
    positives = 0
    for name, P, fingers in CASES:
        part = _core.Polygon(np.array(P))
        seq = [part.check(fingers, mu=mu.as_integer_ratio(), second_order=False,
                          margin=False)["force_closure"] for mu in LADDER]
        first = seq.index(True) if True in seq else len(seq)
        assert seq == [False] * first + [True] * (len(seq) - first), (name, P, fingers, seq)
        positives += first < len(seq)
    assert positives > 0.3 * len(CASES)


def test_form_closure_implies_force_closure_and_second_order():
    forms = 0
    for name, P, fingers in CASES:
        part = _core.Polygon(np.array(P))
        r = part.check(fingers, second_order=True, margin=True)
        if not r["form_closure"]:
            assert r["margin"] is None
            continue
        forms += 1
        assert r["second_order"] is True
        assert r["margin"] is not None and r["margin"] >= 0
        for mu in LADDER:
            assert part.check(fingers, mu=mu.as_integer_ratio(), second_order=False,
                              margin=False)["force_closure"] is True, (P, fingers, mu)
    assert forms > 0.1 * len(CASES)


def test_margin_is_invariant_under_isometries():
    # margin is a length: rigid motions keep it (up to rounding of the reported float,
    # which is absolute: relative to the size of the part)
    for name, P, fingers in CASES[::5]:
        m = _core.Polygon(np.array(P)).check(fingers)["margin"]
        if m is None:
            continue
        size = max(max(x for x, _ in P) - min(x for x, _ in P),
                   max(y for _, y in P) - min(y for _, y in P))
        for key in ("rot90", "mirror-x", "shift(1)", "reverse"):
            vmap, fmap = MAPS[key]
            m2 = _core.Polygon(np.array(vmap(P))).check(fmap(fingers, len(P)))["margin"]
            far = max(max(abs(x), abs(y)) for x, y in P)  # doubles far from the origin
            tol = 1e-12 * size + 4 * 2.0 ** -52 * far
            assert m2 == pytest.approx(m, rel=1e-9, abs=tol), (key, name, fingers)


@settings(max_examples=80, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2 ** 32 - 1), shift=st.integers(0, 50),
       flip=st.booleans(), rot=st.integers(0, 3), k=st.integers(-20, 20),
       dx=st.integers(-2 ** 20, 2 ** 20), dy=st.integers(-2 ** 20, 2 ** 20))
def test_random_integer_parts_under_random_exact_maps(seed, shift, flip, rot, k, dx, dy):
    rng = random.Random(seed)
    P = polygon(star_int, seed)
    n = len(P)
    fingers = [random_fingers(rng, ExactPolygon(P)) for _ in range(3)]
    maps = [_shift(shift % n)]
    if flip:
        maps.append(_reverse())
        maps.append(_linear(-1, 0, 0, 1))
    maps += [_linear(*[(1, 0, 0, 1), (0, -1, 1, 0), (-1, 0, 0, -1), (0, 1, -1, 0)][rot]),
             _scale(k), _translate(dx / 4, dy / 8)]
    vmap, fmap = _compose(*maps)
    Q = vmap(P)
    assert Q is not None  # integer parts: every map here is exact
    for fs in fingers:
        assert verdicts(Q, fmap(fs, n)) == verdicts(P, fs)


@pytest.mark.skipif(not ARCHIVE_PRESENT, reason=ARCHIVE_MISSING)
def test_archive_parts_reversed_and_shifted():
    rng = random.Random(5)
    tested = 0
    for path in archive_paths():
        P = archive_outer(path)
        if not is_simple(P):
            continue
        EP = ExactPolygon(P)
        vmap, fmap = _compose(_reverse(), _shift(rng.randrange(len(P))))
        Q = vmap(P)
        for _ in range(3):
            fs = random_fingers(rng, EP)
            assert verdicts(Q, fmap(fs, len(P))) == verdicts(P, fs), (path.name, fs)
        tested += 1
    assert tested >= 10, tested
