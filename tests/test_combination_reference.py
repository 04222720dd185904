"""The engine's exact combination decision (does a multiset of features admit a
form-closure placement?) against the brute-force LP reference, on every multiset of at
most four fingers of every small polygon of the test population; every witness the
engine returns is confirmed by the independent exact check."""

from __future__ import annotations

import itertools
import os
import sys
from collections import Counter
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from reference.enumerate_form import (  # noqa: E402
    FormReference,
    canonical,
    combination_type,
    verify_witness,
)
from reference.polygons import population  # noqa: E402

_core = pytest.importorskip("immobilize._core")
np = pytest.importorskip("numpy")

MAX_N = 10  # multisets grow as n^4: keep the suite fast


def _multisets(feats):
    edges = [f for f in feats if f[0] == "e"]
    verts = [f for f in feats if f[0] == "v"]
    pool = edges + edges + verts  # an edge may carry two fingers, a vertex one
    seen = set()
    for k in range(2, 5):
        for combo in itertools.combinations(range(len(pool)), k):
            ms = canonical(pool[i] for i in combo)
            if ms not in seen:
                seen.add(ms)
                yield ms


def _core_tuple(name):
    return (name[0], int(name[1:]))


def _small_random(seed=20261213):
    """More small random star-shaped and orthogonal parts and combs (at most MAX_N
    vertices), a third of them clockwise."""
    import random
    from reference.polygons import comb, polygon, polyomino, star, star_int
    rng = random.Random(seed)
    gens = [lambda r: star(r, n=r.randint(5, MAX_N)), lambda r: star_int(r, n=r.randint(5, MAX_N)),
            lambda r: polyomino(r, cells=r.randint(3, 5)), lambda r: comb(r, teeth=2, saw=r.random() < 0.5)]
    out = []
    k = 0
    while len(out) < 48:
        P = polygon(gens[k % len(gens)], rng.randrange(2 ** 32))
        if 6 <= len(P) <= MAX_N:
            out.append((f"small-{k}", P[::-1] if k % 3 == 1 else P))
        k += 1
    return out


def _population():
    from test_enumerate_reference_selftest import L_SHAPE, PLUS, THREE_NOTCH
    # Hand-made parts for the vertex-heavy types (2v, 3v) random parts rarely have.
    extra = [("L", L_SHAPE), ("plus", PLUS), ("three-notch", THREE_NOTCH)]
    return [(name, P) for name, P in population() if len(P) <= MAX_N] + _small_random() + extra


def test_population_is_large_enough():
    assert len(_population()) >= 100


@pytest.mark.parametrize("name,P", _population(), ids=lambda x: x if isinstance(x, str) else "")
def test_combination_decision_matches_reference(name, P):
    ref = FormReference(P)
    expected = {ms for ms, _, _ in ref.enumerate(4, True, False)}
    part = _core.Polygon(np.array(P, dtype=float))
    got = set()
    for ms in _multisets(ref.features()):
        admits, witness = part.witness([_core_tuple(f) for f in ms])
        if admits:
            got.add(ms)
            wit = []
            for f in witness:
                if f[0] == "e":
                    from fractions import Fraction
                    wit.append((f"e{f[1]}", Fraction(f[2], f[3])))
                else:
                    wit.append((f"v{f[1]}", None))
            assert verify_witness(P, wit), (name, ms, witness)
    missing = sorted(expected - got)
    extra = sorted(got - expected)
    assert not missing and not extra, f"{name}: missing {missing[:5]}, extra {extra[:5]}"


def test_population_covers_the_combination_types():
    types = Counter()
    for name, P in _population():
        for ms, _, _ in FormReference(P).enumerate(4, True, False):
            types[combination_type(ms)] += 1
    for t in ["4e", "4e(1x2)", "1v+2e", "1v+2e(1x2)", "1v+3e", "2v+1e", "2v+2e", "3v+1e", "2v", "3v"]:
        assert types[t] > 0, (t, types)
