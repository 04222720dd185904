"""The force-closure enumerator ``Polygon.enumerate("force", mu=...)`` against the
brute-force reference ``reference/enumerate_force.py``, and its properties.

* Set equality of the minimal multisets (at most three frictional fingers) with the
  reference on the shared population of ``test_force_reference_selftest`` (random and
  adversarial parts of at most 8 vertices, a third clockwise: stars, integer stars,
  polyominoes, combs, slits, parallel edges, collinear runs, triangles, regular polygons,
  big offsets and tiny scales), for each mu in 0.1, 0.25, 0.5, 1; on every second part
  also with ``include_redundant=True``, redundant flags included.
* Every engine witness with ``t_rounded`` False passes the exact single-grasp check
  ``Polygon.check(fingers, mu=mu).force_closure`` (t written as the exact ``p/q`` of the
  double).
* mu = 0: the "force" answer is the "form" answer with at most three fingers.
* ``count`` agrees with ``enumerate``; the admitted set grows with mu; counts and sets are
  invariant under exact rigid motions (dyadic translation, quarter turn, mirror with
  reversed vertex order and re-indexed features) and power-of-two scaling.

The reference results are cached for the session (``reference_result``), so the
self-test file reuses them.
"""

from __future__ import annotations

import json
import math
import sys
from collections import Counter
from fractions import Fraction
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from immobilize import Polygon  # noqa: E402

from reference.enumerate_force import as_exact_mu, canonical, combination_type  # noqa: E402
from reference.polygons import population  # noqa: E402
from test_force_reference_selftest import (  # noqa: E402
    MAX_N,
    MIN_POPULATION,
    MUS,
    force_population,
    reference_result,
)

POPULATION = force_population()
NAMES = [name for name, _ in POPULATION]
PARTS = dict(POPULATION)
REDUNDANT_NAMES = NAMES[::2]


def _ids(x):
    return str(x)


# ------------------------------------------------------------------------------------
# reading the engine's answer
# ------------------------------------------------------------------------------------

def _finger_string(name, t):
    return name if name[0] == "v" else f"{name}:{Fraction(float(t))}"


def _engine(P, mu, include_redundant=False, kind="force"):
    """(part, {multiset: (redundant, witness fingers or None if t_rounded)}, rounded)."""
    part = Polygon(P)
    if kind == "force":
        rows = part.enumerate("force", mu=mu, include_redundant=include_redundant,
                              max_fingers=3)
    else:
        rows = part.enumerate("form", include_redundant=include_redundant, max_fingers=3)
    out = {}
    rounded = 0
    for row in rows:
        names = Polygon.feature_names(row)
        ms = tuple(names)
        assert ms == canonical(names), f"not in canonical order: {names}"
        assert ms not in out, f"listed twice: {names}"
        assert 1 <= len(ms) <= 3
        ts = [row["t"][k] for k in range(len(ms))]
        for f, t in zip(ms, ts):
            if f[0] == "v":
                assert math.isnan(t), (names, ts)
            else:
                assert 0.0 <= t <= 1.0, (names, ts)
        if bool(row["t_rounded"]):
            rounded += 1
            witness = None
        else:
            for f, t in zip(ms, ts):
                assert f[0] == "v" or 0.0 < t < 1.0, (names, ts)
            witness = [_finger_string(f, t) for f, t in zip(ms, ts)]
        out[ms] = (bool(row["redundant"]), witness)
    return part, out, rounded


def _check_witnesses(part, got, mu, label):
    bad = []
    for ms, (_, fingers) in got.items():
        if fingers is not None and not part.check(fingers, mu=mu).force_closure:
            bad.append(fingers)
    assert not bad, f"{label}: {len(bad)} witnesses fail the exact check, e.g. {bad[:3]}"


def _diff(label, want, got):
    missing = sorted(want - got)
    extra = sorted(got - want)
    assert not missing and not extra, (
        f"{label}: missing {len(missing)} {missing[:6]}, extra {len(extra)} {extra[:6]}")


# ------------------------------------------------------------------------------------
# against the reference
# ------------------------------------------------------------------------------------

@pytest.mark.parametrize("mu", MUS, ids=_ids)
def test_population_size_per_mu(mu):
    # Every mu is compared on the whole population; it must not silently shrink.
    assert len(POPULATION) >= MIN_POPULATION, len(POPULATION)
    assert len(REDUNDANT_NAMES) >= MIN_POPULATION // 2
    assert all(len(P) <= MAX_N for P in PARTS.values())


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("mu", MUS, ids=_ids)
def test_minimal_combinations_match_reference(mu, name):
    P = PARTS[name]
    part, got, _ = _engine(P, mu)
    assert not any(red for red, _ in got.values()), "redundant row without include_redundant"
    _check_witnesses(part, got, as_exact_mu(mu), f"{name} mu={mu}")
    _, full = reference_result(name, mu)
    want = {m for m, red, _ in full if not red}
    _diff(f"{name} mu={mu}", want, set(got))


@pytest.mark.parametrize("name", REDUNDANT_NAMES)
@pytest.mark.parametrize("mu", MUS, ids=_ids)
def test_redundant_flags_match_reference(mu, name):
    P = PARTS[name]
    part, got, _ = _engine(P, mu, include_redundant=True)
    _check_witnesses(part, got, as_exact_mu(mu), f"{name} mu={mu} redundant")
    _, full = reference_result(name, mu)
    want = {(m, red) for m, red, _ in full}
    _diff(f"{name} mu={mu} include_redundant", want, {(m, red) for m, (red, _) in got.items()})


@pytest.mark.parametrize("mu", MUS, ids=_ids)
def test_most_witnesses_are_exact_doubles(mu):
    # The witness check above skips rows with t_rounded; it must not be most of them.
    rows = rounded = 0
    for name in NAMES:
        _, got, r = _engine(PARTS[name], mu)
        rows += len(got)
        rounded += r
    assert rows > 500 and rounded <= rows // 10, (rows, rounded)


@pytest.mark.parametrize("mu", MUS, ids=_ids)
def test_every_witness_in_the_records_is_exact(mu, tmp_path):
    """The rows the array marks ``t_rounded`` carry their exact placement in the JSONL
    records (``t_exact``): every record of every part, rounded or not, passes the exact
    check as written."""
    checked = rounded = 0
    # The population's records all get witnesses of doubles (the centres of boxes of
    # doubles); a slit one ulp wide has force regions below the doubles' resolution,
    # whose witnesses need exact fractions.
    slit = [(0.0, 2.0), (1.2, 2.0), (1.2, 0.125), (1.2000000000000002, 0.125),
            (1.2000000000000002, 2.0), (4.0, 2.0), (4.0, 0.0), (0.0, 0.0)]
    for name, vertices in [*((n, PARTS[n]) for n in NAMES), ("slit-one-ulp", slit)]:
        part = Polygon(vertices)
        out = tmp_path / f"{name}.jsonl"
        part.write_grasps(out, kind="force", mu=mu, include_redundant=name in REDUNDANT_NAMES)
        for line in out.read_text().splitlines():
            rec = json.loads(line)
            assert rec["kind"] == "force" and rec["mu"] == float(mu)
            fingers = []
            for w in rec["witness"]:
                if "t" in w:
                    rounded += "t_exact" in w
                    fingers.append(f"{w['feature']}:{w.get('t_exact', repr(w['t']))}")
                else:
                    fingers.append(w["feature"])
            assert part.check(fingers, mu=mu).force_closure, (name, rec)
            checked += 1
    assert checked > 500, checked
    assert rounded > 0, "no exact-fraction witness was exercised"


def test_the_comparison_covers_the_combination_types():
    types = Counter()
    for mu in MUS:
        for name in NAMES:
            _, full = reference_result(name, mu)
            types.update(combination_type(m) for m, red, _ in full if not red)
    for t in ("2e", "1v+1e", "2v", "3e", "1v+2e", "2v+1e"):
        assert types[t] > 0, (t, types)


# ------------------------------------------------------------------------------------
# mu = 0 is form closure
# ------------------------------------------------------------------------------------

def _mu_zero_parts():
    extra = [(name, P) for name, P in population() if MAX_N < len(P) <= 12]
    return POPULATION[::2] + extra


@pytest.mark.parametrize("name,P", _mu_zero_parts(), ids=lambda x: x if isinstance(x, str) else "")
def test_mu_zero_force_is_form_with_three_fingers(name, P):
    for include_redundant in (False, True):
        part, force, _ = _engine(P, 0, include_redundant=include_redundant)
        _, form, _ = _engine(P, 0, include_redundant=include_redundant, kind="form")
        assert {(m, r) for m, (r, _) in force.items()} == {(m, r) for m, (r, _) in form.items()}
        _check_witnesses(part, force, Fraction(0), f"{name} mu=0")
    counts = part.count("force", mu=0)
    assert counts == {"force": dict(Counter(combination_type(m) for m in force if not force[m][0]))}


# ------------------------------------------------------------------------------------
# properties of the engine
# ------------------------------------------------------------------------------------

@pytest.mark.parametrize("mu", MUS + (2.0,), ids=_ids)
def test_count_matches_enumerate(mu):
    for name in NAMES[::5]:
        P = PARTS[name]
        part = Polygon(P)
        for include_redundant in (False, True):
            _, got, _ = _engine(P, mu, include_redundant=include_redundant)
            want = Counter(combination_type(m) for m in got)
            counts = part.count("force", mu=mu, include_redundant=include_redundant)
            assert set(counts) == {"force"}
            assert {k: v for k, v in counts["force"].items() if v} == dict(want), (name, mu)


LADDER = [0, Fraction(1, 20), 0.1, 0.25, 0.5, 1.0, 2.0, 8.0]


@pytest.mark.parametrize("name", NAMES[1::3])
def test_admitted_set_grows_with_mu(name):
    # n +- mu d is a positive combination of the cone edges at any larger mu.
    P = PARTS[name]
    prev = set()
    for mu in LADDER:
        _, got, _ = _engine(P, mu, include_redundant=True)
        cur = set(got)
        assert prev <= cur, (name, mu, sorted(prev - cur)[:5])
        prev = cur


def _exact_map(P, f):
    """f applied to every vertex, or None when some image coordinate is not exact."""
    out = []
    for x, y in P:
        X, Y, exact = f(x, y)
        if X != exact[0] or Y != exact[1]:
            return None
        out.append((float(X), float(Y)))
    return out


def _translate(dx, dy):
    def f(x, y):
        return x + dx, y + dy, (Fraction(x) + Fraction(dx), Fraction(y) + Fraction(dy))
    return f


def _scale(s):
    def f(x, y):
        return x * s, y * s, (Fraction(x) * Fraction(s), Fraction(y) * Fraction(s))
    return f


def _quarter_turn(x, y):
    return -y, x, (-Fraction(y), Fraction(x))


def _mirror(x, y):
    return -x, y, (-Fraction(x), Fraction(y))


def _reverse_name(f, n):
    i = int(f[1:])
    return f"e{(n - 2 - i) % n}" if f[0] == "e" else f"v{n - 1 - i}"


def _types(got):
    return Counter(combination_type(m) + ("*" if red else "") for m, (red, _) in got.items())


@pytest.mark.parametrize("mu", [0.25, 1.0], ids=_ids)
def test_invariance_under_exact_rigid_motion_and_scaling(mu):
    translated = 0
    for name in NAMES[::3]:
        P = PARTS[name]
        n = len(P)
        _, base, _ = _engine(P, mu, include_redundant=True)
        want = {(m, red) for m, (red, _) in base.items()}
        maps = [("quarter-turn", _quarter_turn), ("scale-2^-20", _scale(2.0 ** -20)),
                ("scale-2^7", _scale(2.0 ** 7)), ("translate", _translate(1024.5, -3.25)),
                ("translate-small", _translate(0.125, 0.5))]
        for label, f in maps:
            Q = _exact_map(P, f)
            if Q is None:
                assert label.startswith("translate"), (name, label)
                continue
            translated += label.startswith("translate")
            part_q, got, _ = _engine(Q, mu, include_redundant=True)
            assert {(m, red) for m, (red, _) in got.items()} == want, (name, label)
            assert part_q.count("force", mu=mu, include_redundant=True) == \
                Polygon(P).count("force", mu=mu, include_redundant=True), (name, label)
        # mirror, then reverse the vertex order (orientation restored): features re-indexed
        M = _exact_map(P, _mirror)[::-1]
        _, got, _ = _engine(M, mu, include_redundant=True)
        mapped = {(canonical(_reverse_name(f, n) for f in m), red) for m, (red, _) in got.items()}
        assert mapped == want, (name, "mirror+reverse")
        assert _types(got) == _types(base)
    assert translated >= 10, translated


# ------------------------------------------------------------------------------------
# one combination of more fingers than the enumeration lists
# ------------------------------------------------------------------------------------

def test_witness_of_four_to_six_fingers_matches_the_reference():
    # Regression: `witness(features, mu=...)` of four or more features indexed past the
    # corner selection of three features and panicked. The decision and the witness now
    # take up to eight fingers (the corner lemma holds for any number of features).
    import random

    from reference.enumerate_force import ForceReference

    rng = random.Random(20261222)
    names = NAMES[::3]
    yes = no = 0
    for name in names:
        P = PARTS[name]
        part = Polygon(P)
        for mu in (0.1, 0.5):
            ref = ForceReference(P, mu)
            feats = ref.features()
            for _ in range(6):
                k = rng.randint(4, min(6, len(feats) + 1))
                ms = []
                while len(ms) < k:
                    f = rng.choice(feats)
                    if ms.count(f) < (2 if f[0] == "e" else 1):
                        ms.append(f)
                ms = list(canonical(ms))
                want, _ = ref.admits_force_closure(ms)
                got = part.witness(ms, mu=mu)
                assert (got is not None) == want, (name, mu, ms)
                if got is not None:
                    yes += 1
                    fingers = [str(f) for f in got]
                    assert sorted(f.split(":")[0] for f in fingers) == sorted(ms)
                    assert part.check(fingers, mu=mu).force_closure, (name, mu, ms, fingers)
                else:
                    no += 1
    assert yes >= 20 and no >= 5, (yes, no)
