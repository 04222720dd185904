"""``_core.Polygon.check`` against the independent exact LP reference (tests/reference).

Over the test population (seeded random, adversarial and archive polygons, then the
generated adversarial parts of ``adversarial_population``, which keep it large and varied
in a bare clone, where the archive in ``../shared`` is absent) and more than
10,000 finger sets, the engine's form-closure and force-closure verdicts (mu in 0.1, 0.25,
0.5, 1) must equal the reference's, force closure at mu = 0 must equal form closure, and
every negative verdict's exact certificate c must satisfy ``c . g >= 0`` for every
generator wrench g that the reference builds. The batch check is held to the same
verdicts. The work is spread over two processes.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import random
import sys
import time
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from reference.exact_lp import (  # noqa: E402
    max_common_slack,
    maximize,
    positively_spans,
    primitive,
    rank,
    separating_direction,
)
from reference.polygons import (  # noqa: E402
    ARCHIVE_MISSING,
    ARCHIVE_PRESENT,
    adversarial_population,
    archive_outer,
    archive_paths,
    concurrent_fingers,
    from_archive,
    is_simple,
    population,
    random_fingers,
)
from reference.wrenches import ExactPolygon  # noqa: E402

_core = pytest.importorskip("immobilize._core")

MUS = [Fraction(1, 10), Fraction(1, 4), Fraction(1, 2), Fraction(1)]
BATCH_MUS = [Fraction(1, 4), Fraction(1, 2), Fraction(1)]  # exact as doubles
# Random finger sets per polygon: enough that the population gets >= 10,000 in all
# (plus the constructed concurrent sets), whether or not the archive parts are present.
MIN_SETS_TOTAL = 10_200
SETS_PER_POLYGON = 92
SEED = 0x5EED


# ------------------------------------------------------------------------------------
# the reference itself, on hand-made cases
# ------------------------------------------------------------------------------------

def test_lp_textbook_cases():
    r = maximize([3, 5], A_ub=[[1, 0], [0, 2], [3, 2]], b_ub=[4, 12, 18])
    assert (r.status, r.value, r.x) == ("optimal", 36, [2, 6])
    r = maximize([1, 1], A_eq=[[1, -1]], b_eq=[-1], A_ub=[[1, 1]], b_ub=[3])
    assert (r.status, r.value, r.x) == ("optimal", 3, [1, 2])
    assert maximize([1], A_eq=[[1]], b_eq=[-1]).status == "infeasible"
    assert maximize([1, 0], A_ub=[[-1, 1]], b_ub=[0]).status == "unbounded"
    assert maximize([-1], A_ub=[[-1]], b_ub=[-2]).value == -2
    # Beale's example cycles under Dantzig's rule; Bland's rule must terminate.
    c = [0, 0, 0, Fraction(3, 4), -20, Fraction(1, 2), -6]
    A = [[1, 0, 0, Fraction(1, 4), -8, -1, 9], [0, 1, 0, Fraction(1, 2), -12, -Fraction(1, 2), 3],
         [0, 0, 1, 0, 0, 1, 0]]
    r = maximize(c, A_eq=A, b_eq=[0, 0, 1])
    assert r.status == "optimal" and r.value == Fraction(5, 4)
    # redundant equality rows are dropped after phase 1
    r = maximize([1, 1], A_eq=[[1, 1], [2, 2]], b_eq=[1, 2])
    assert r.status == "optimal" and r.value == 1


def test_positive_span_hand_cases():
    simplex = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (-1, -1, -1)]
    assert positively_spans(simplex) and separating_direction(simplex) is None
    assert not positively_spans(simplex[:3])
    axes = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    assert positively_spans(axes)
    assert max_common_slack(axes)[0] == Fraction(1, 6)
    assert not positively_spans(axes[:5])
    # positively spans a plane only: rank 2 although the max slack is positive
    plane = [(1, 0, 0), (0, 1, 0), (-1, -1, 0), (1, 1, 0)]
    assert max_common_slack(plane)[0] > 0 and rank(plane) == 2
    assert not positively_spans(plane)
    # origin on a facet: rank 3, slack 0
    facet = [(1, 0, 0), (0, 1, 0), (-1, -1, 0), (0, 0, 1)]
    assert rank(facet) == 3 and max_common_slack(facet)[0] == 0
    assert not positively_spans(facet)
    c = separating_direction(facet)
    assert all(sum(a * b for a, b in zip(c, g)) >= 0 for g in facet) and any(c)


def test_primal_and_dual_reference_agree():
    rng = random.Random(3)
    seen = [0, 0]
    for _ in range(1500):
        G = [tuple(rng.randint(-2, 2) for _ in range(3)) for _ in range(rng.randint(1, 9))]
        a = positively_spans(G)
        assert a == (separating_direction(G) is None), G
        seen[a] += 1
    assert min(seen) > 200


def test_reference_wrenches_hand_case():
    # counter-clockwise square of side 4; unnormalised inward normals have length 4
    EP = ExactPolygon([(0, 0), (4, 0), (4, 4), (0, 4)])
    assert EP.ccw and EP.concave_vertices() == []
    assert EP.generators([("e", 0, 1, 4)]) == [(0, 4, 4)]
    assert EP.generators([("e", 1, 1, 2)]) == [(-4, 0, 8)]
    assert EP.generators([("e", 0, 1, 4)], mu=Fraction(1, 2)) == [(2, 4, 4), (-2, 4, 4)]
    # clockwise L: vertex 3 at (1, 1) is concave
    EP = ExactPolygon([(0, 0), (0, 2), (1, 2), (1, 1), (2, 1), (2, 0)])
    assert not EP.ccw and EP.concave_vertices() == [3]
    assert sorted(EP.generators([("v", 3)])) == [(-1, 0, 1), (0, -1, -1)]


# ------------------------------------------------------------------------------------
# the comparison
# ------------------------------------------------------------------------------------

def _parse_exact(cert):
    return [Fraction(s) for s in cert["exact"]]


def _verify_certificate(cert, G):
    """None if cert is a valid exact certificate for generators G, else a reason."""
    if cert is None:
        return "missing certificate"
    c = _parse_exact(cert)
    if not any(c):
        return "zero certificate"
    bad = [g for g in G if sum(a * b for a, b in zip(c, g)) < 0]
    if bad:
        return f"c . g < 0 for {len(bad)} generators (first {bad[0]})"
    w = cert["wrench"]
    if abs(math.fsum(x * x for x in w) - 1.0) > 1e-9:
        return f"float wrench not unit length: {w}"
    big = max(abs(v) for v in c)
    unit = [float(v / big) for v in c]
    norm = math.sqrt(math.fsum(u * u for u in unit))
    if math.fsum(a * b / norm for a, b in zip(unit, w)) < 1 - 1e-9:
        return f"float wrench {w} is not the direction of the exact one {cert['exact']}"
    return None


def _finger_sets(index, EP, rng):
    sets = [random_fingers(rng, EP) for _ in range(_SETS_PER_POLYGON or SETS_PER_POLYGON)]
    # exactly concurrent lines of force: feet of perpendiculars from one point,
    # sometimes with extra random fingers (origin on a facet of the hull)
    xs = [v[0] for v in EP.v]
    ys = [v[1] for v in EP.v]
    points = [((min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2),
              (sum(xs) / EP.n, sum(ys) / EP.n)]
    for _ in range(3):
        a, b = rng.choice(EP.v), rng.choice(EP.v)
        points.append(((a[0] + b[0]) / 2, (a[1] + b[1]) / 2))
    for P in points:
        fs = concurrent_fingers(rng, EP, P)
        if fs is None:
            continue
        if rng.random() < 0.5:
            fs = fs + random_fingers(rng, EP, k=rng.randint(1, 2))
        sets.append(fs[:8])
    return sets


def _run_polygon(job):
    """Compare engine and reference on one polygon; returns counts and mismatches."""
    index, name, verts = job
    rng = random.Random(SEED * 1000 + index)
    EP = ExactPolygon(verts)
    part = _core.Polygon(np.array(verts, dtype=np.float64))
    problems = []
    counts = {"form": [0, 0], **{str(m): [0, 0] for m in MUS}}
    if part.orientation != EP.orientation:
        problems.append((0, name, verts, None, None, "orientation", EP.orientation,
                         part.orientation))
    if list(part.concave_vertices()) != EP.concave_vertices():
        problems.append((0, name, verts, None, None, "concave_vertices",
                         EP.concave_vertices(), list(part.concave_vertices())))
    sets = _finger_sets(index, EP, rng)
    # the engine's own generator wrenches (a debugging aid) are the reference's, up to a
    # positive scaling of each (compared as primitive integer vectors on their rays)
    for fingers in sets[:4] + sets[-2:]:
        for mu in (None, Fraction(1, 4)):
            try:
                got = part.finger_wrenches(fingers, mu=None if mu is None
                                           else mu.as_integer_ratio())
                got = sorted(primitive([Fraction(x) for x in w]) for w in got)
            except Exception as e:  # noqa: BLE001
                got = f"{type(e).__name__}: {e}"
            exp = sorted(primitive(g) for g in EP.generators(fingers, mu))
            if got != exp:
                problems.append((len(fingers), name, verts, fingers, mu, "finger_wrenches",
                                 exp, got))
    expected = []
    for fingers in sets:
        G0 = EP.generators(fingers)
        form = positively_spans(G0)
        counts["form"][form] += 1
        verdicts = {"form": form}
        gens = {None: G0, Fraction(0): G0}
        for mu in MUS:
            gens[mu] = EP.generators(fingers, mu)
            verdicts[mu] = positively_spans(gens[mu])
            counts[str(mu)][verdicts[mu]] += 1
        expected.append(verdicts)

        def bad(mu, what, exp, got):
            problems.append((len(fingers), name, verts, fingers, mu, what, exp, got))

        for mu in [Fraction(0)] + MUS:
            try:
                r = part.check(fingers, mu=mu.as_integer_ratio(), second_order=False,
                               margin=False)
            except Exception as e:  # noqa: BLE001 - any exception is a mismatch
                bad(mu, "exception", None, f"{type(e).__name__}: {e}")
                break
            if r["form_closure"] != form:
                bad(None, "form_closure", form, r["form_closure"])
            exp_force = form if mu == 0 else verdicts[mu]
            if r["force_closure"] != exp_force:
                bad(mu, "force_closure", exp_force, r["force_closure"])
            if not r["form_closure"]:
                why = _verify_certificate(r["form_certificate"], G0)
                if why:
                    bad(None, "form_certificate", None, why)
            elif r["form_certificate"] is not None:
                bad(None, "form_certificate", None, "certificate on a positive verdict")
            if not r["force_closure"]:
                why = _verify_certificate(r["force_certificate"], gens[mu])
                if why:
                    bad(mu, "force_certificate", None, why)
            elif r["force_certificate"] is not None:
                bad(mu, "force_certificate", None, "certificate on a positive verdict")
    # batch check: same sets grouped by finger count, t as doubles
    batch_checked = 0
    by_k = {}
    for s, fingers in enumerate(sets):
        if all(f[0] == "v" or Fraction(float(Fraction(f[2], f[3]))) == Fraction(f[2], f[3])
               for f in fingers):
            by_k.setdefault(len(fingers), []).append(s)
    for k, idx in sorted(by_k.items()):
        feats = np.array([[f[1] for f in sets[s]] for s in idx], dtype=np.int64)
        ts = np.array([[f[2] / f[3] if f[0] == "e" else 0.5 for f in sets[s]] for s in idx],
                      dtype=np.float64)
        isv = np.array([[f[0] == "v" for f in sets[s]] for s in idx], dtype=bool)
        for mu in [None] + BATCH_MUS:
            try:
                out = part.check_batch(feats, ts, is_vertex=isv,
                                       mu=None if mu is None else float(mu))
            except Exception as e:  # noqa: BLE001
                problems.append((k, name, verts, sets[idx[0]], mu, "batch exception", None,
                                 f"{type(e).__name__}: {e}"))
                continue
            for row, s in enumerate(idx):
                if bool(out["form_closure"][row]) != expected[s]["form"]:
                    problems.append((k, name, verts, sets[s], None, "batch form_closure",
                                     expected[s]["form"], bool(out["form_closure"][row])))
                if mu is not None and bool(out["force_closure"][row]) != expected[s][mu]:
                    problems.append((k, name, verts, sets[s], mu, "batch force_closure",
                                     expected[s][mu], bool(out["force_closure"][row])))
        batch_checked += len(idx)
    return {"name": name, "sets": len(sets), "counts": counts, "problems": problems,
            "batch": batch_checked}


_RESULTS = None
_SETS_PER_POLYGON = None


def _results():
    global _RESULTS, _SETS_PER_POLYGON
    if _RESULTS is None:
        # the generated parts last: the others keep their indices (and finger sets)
        pop = population() + adversarial_population()
        _SETS_PER_POLYGON = max(SETS_PER_POLYGON, -(-MIN_SETS_TOTAL // len(pop)))
        jobs = [(i, name, P) for i, (name, P) in enumerate(pop)]
        # large polygons first so the two workers finish together
        jobs.sort(key=lambda j: -len(j[2]))
        t0 = time.perf_counter()
        procs = min(2, os.cpu_count() or 1)
        if procs > 1:
            with mp.get_context("fork").Pool(procs) as pool:
                res = pool.map(_run_polygon, jobs, chunksize=1)
        else:
            res = [_run_polygon(j) for j in jobs]
        _RESULTS = (pop, res, time.perf_counter() - t0)
    return _RESULTS


def _describe(p):
    k, name, verts, fingers, mu, what, exp, got = p
    return (f"{what} on {name} ({len(verts)} vertices {verts if len(verts) <= 12 else '...'})"
            f" fingers={fingers} mu={mu}: expected {exp}, got {got}")


def test_population_is_large_and_varied():
    """Large and varied without the archive's parts (so in a bare clone too)."""
    pop, res, _ = _results()
    generated = [name for name, _ in pop if not from_archive(name)]
    assert len(generated) >= 50
    assert sum(r["sets"] for r in res if not from_archive(r["name"])) >= 10_000
    assert max(len(P) for name, P in pop if not from_archive(name)) >= 100
    names = {name.split("-")[0] for name in generated}
    families = ["star", "star_int", "polyomino", "polyomino_unit", "histogram", "comb",
                "slit", "parallel", "collinear_run", "exact_symmetric", "triangle",
                "regular", "offset", "scale", "two_opt", "spiral", "rotated_rational",
                "many_collinear", "near_degenerate"]
    for fam in families:
        assert fam in names, fam


@pytest.mark.skipif(not ARCHIVE_PRESENT, reason=ARCHIVE_MISSING)
def test_population_has_the_archive_parts():
    """With the archive beside the clone (CI), every simple part of it is compared."""
    pop, res, _ = _results()
    want = {f"archive-{path.stem}" for path in archive_paths() if is_simple(archive_outer(path))}
    assert want and {name for name, _ in pop if from_archive(name)} == want
    assert all(r["sets"] >= SETS_PER_POLYGON for r in res if from_archive(r["name"]))


def test_check_agrees_with_reference():
    pop, res, elapsed = _results()
    problems = [p for r in res for p in r["problems"]]
    if problems:
        problems.sort(key=lambda p: (p[0], len(p[2])))
        lines = [_describe(p) for p in problems[:10]]
        pytest.fail(f"{len(problems)} disagreements; smallest first:\n" + "\n".join(lines))


def test_batch_check_was_exercised():
    _, res, _ = _results()
    assert sum(r["batch"] for r in res) >= 5_000


def test_verdict_mix_is_not_trivial():
    _, res, _ = _results()
    total = {}
    for r in res:
        for key, (neg, pos) in r["counts"].items():
            t = total.setdefault(key, [0, 0])
            t[0] += neg
            t[1] += pos
    for key, (neg, pos) in total.items():
        n = neg + pos
        assert pos >= 0.2 * n and neg >= 0.2 * n, (key, neg, pos)
