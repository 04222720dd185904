"""Independent form-closure regions (issue 6, thesis chapter 7): patches, the engine
against the exact reference ``reference/regions.py``. Most robust regions, ranking and
check margins are in ``test_regions_reference.py``; the hand shapes, exact maps and CLI
helpers both use are in ``regions_common.py``.

* Patches: ``Polygon.regions(eps)`` equals the brute force ``patch_regions`` as a set on
  small parts (a doubled edge on a triangle, concave vertices on L and plus shapes), with
  ``patch_grid`` bit for bit the reference's break points, rows grouped per combination
  in enumeration order (lexicographic within one, a finger with most patches fastest),
  ``count_regions`` per type; halving epsilon refines exactly
  (every sub-tuple of a holding tuple holds, and a tuple all of whose sub-tuples hold
  holds), also to eps/4.
* Invariance of patch counts under translation, quarter turns, re-indexing and scaling
  (epsilon scaled too).
* The CLI: ``regions`` JSONL, CSV, ``--count``, ``--plot``; usage errors of ``regions``
  and of ``enumerate --rank margin`` (exit 2, one line).
"""


import csv
import functools
import io
import itertools
import json
import math
import random
import sys
from collections import Counter, defaultdict
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from immobilize import Polygon  # noqa: E402

from reference.enumerate_form import combination_type  # noqa: E402
from reference.polygons import (  # noqa: E402
    polygon,
    polyomino,
    scale,
    star,
    star_int,
    translate,
    triangle,
)
from reference.regions import (  # noqa: E402
    patch_breaks,
    patch_count,
    patch_regions,
    region_holds,
)

from regions_common import (  # noqa: E402
    CLI_PARTS,
    HAND,
    L_SHAPE,
    PLUS,
    RECT,
    SQUARE,
    TRIANGLE,
    _engine_patch_set,
    _eps,
    _exact_map,
    _is_edge,
    _quarter,
    _run,
    _scale_f,
    _translate,
    cli_part_files,
)


# ------------------------------------------------------------------------------------
# 3. patches against the brute force
# ------------------------------------------------------------------------------------

def _patch_parts():
    rng = random.Random(0x9A7C)
    out = [("square", SQUARE, (3, 4)), ("L", L_SHAPE, (2, 3)), ("triangle", TRIANGLE, (4, 5)),
           ("rect", RECT, (3,)), ("plus", PLUS, (2,)),
           ("L-cw", L_SHAPE[::-1], (3,)),
           ("notch", [(float(x), float(y)) for x, y in HAND["notch"]], (2,)),
           ("U", [(float(x), float(y)) for x, y in HAND["U"]], (2,)),
           ("L-offset-1e9", translate(L_SHAPE, 1e9 + 0.5, -(1e9 + 0.5)), (3,)),
           ("triangle-scale-1e-9", scale(TRIANGLE, 1e-9), (4,))]
    for k in range(6):
        P = polygon(lambda r: star(r, n=r.randint(4, 6)), rng.randrange(2 ** 32))
        out.append((f"star-{k}", P[::-1] if k % 2 else P, (3,)))
    for k in range(3):
        P = polygon(lambda r: star_int(r, n=r.randint(4, 6), R=20), rng.randrange(2 ** 32))
        out.append((f"star-int-{k}", P, (3, 4) if len(P) <= 4 else (3,)))
    for k in range(3):
        P = polygon(lambda r: polyomino(r, cells=r.randint(2, 4)), rng.randrange(2 ** 32))
        out.append((f"polyomino-{k}", P, (4,) if len(P) <= 4 else (3,)))
    for k in range(2):
        out.append((f"triangle-{k}", polygon(triangle, rng.randrange(2 ** 32)), (4, 5)))
    out.append(("star-scale-1e-9", scale(out[10][1], 1e-9), (3,)))
    # more random and adversarial parts, coarser (at least 50 parts in all)
    more = random.Random(0x9A7D)
    for k in range(12):
        P = polygon(lambda r: star(r, n=r.randint(4, 6)), more.randrange(2 ** 32))
        out.append((f"star-b-{k}", P[::-1] if k % 3 == 1 else P, (2,)))
    for k in range(5):
        P = polygon(lambda r: star_int(r, n=r.randint(4, 6), R=12), more.randrange(2 ** 32))
        out.append((f"star-int-b-{k}", P[::-1] if k % 2 else P, (2,)))
    for k in range(4):
        P = polygon(lambda r: polyomino(r, cells=r.randint(2, 5)), more.randrange(2 ** 32))
        out.append((f"polyomino-b-{k}", P, (2,)))
    for k in range(4):
        P = polygon(triangle, more.randrange(2 ** 32))
        out.append((f"triangle-b-{k}", P[::-1] if k % 2 else P, (3,)))
    out.append(("U-cw", [(float(x), float(y)) for x, y in HAND["U"]][::-1], (2,)))
    out.append(("plus-offset-1e9", translate(PLUS, 1e9 + 0.5, -(1e9 + 0.5)), (2,)))
    return out


PATCH_PARTS = [(name, [(float(x), float(y)) for x, y in P], divs)
               for name, P, divs in _patch_parts()]
PATCH_CASES = [(name, div) for name, _, divs in PATCH_PARTS for div in divs]
PATCH_P = {name: P for name, P, _ in PATCH_PARTS}


@functools.lru_cache(maxsize=None)
def reference_patches(name, div):
    P = PATCH_P[name]
    return frozenset(patch_regions(P, _eps(P, div)))


def test_patch_comparison_is_large():
    assert len(PATCH_PARTS) >= 50
    total = sum(len(reference_patches(nm, d)) for nm, d in PATCH_CASES)
    types = Counter(combination_type(ms) for nm, d in PATCH_CASES
                    for ms, _ in reference_patches(nm, d))
    nonempty = sum(1 for nm, d in PATCH_CASES if reference_patches(nm, d))
    assert total >= 500 and nonempty >= 18, (total, nonempty)
    for kind in ("4e", "4e(1x2)", "1v+2e", "1v+3e", "2v+2e", "2v+1e"):
        assert types[kind] >= 1, types
    # a doubled edge on the triangle, concave vertices on the L shape
    assert any(combination_type(ms) == "4e(1x2)" for d in (4, 5)
               for ms, _ in reference_patches("triangle", d))
    assert any(combination_type(ms) == "1v+2e" for ms, _ in reference_patches("L", 2))
    translated = sum(1 for nm, P, _ in PATCH_PARTS
                     if _exact_map(P, _translate(1024.0, -512.0)) is not None)
    assert translated >= 8, translated


@pytest.mark.parametrize("name,div", PATCH_CASES)
def test_patch_regions_match_the_brute_force(name, div):
    P = PATCH_P[name]
    eps = _eps(P, div)
    part = Polygon(P)
    for i in range(len(P)):
        grid = part.patch_grid(i, eps)
        assert grid.tolist() == patch_breaks(P, eps, i), (name, i)
    rows = _engine_patch_set(part, eps)
    got = {(ms, pt) for ms, pt, _ in rows}
    assert len(got) == len(rows), (name, "a patch tuple listed twice")
    want = reference_patches(name, div)
    missing, extra = sorted(want - got, key=str), sorted(got - want, key=str)
    assert not missing and not extra, (
        f"{name} eps={eps!r}: missing {len(missing)} {missing[:4]}, "
        f"extra {len(extra)} {extra[:4]}")
    # row fields: t_min / t_max are the patch ends, padding; doubled edges p <= p'
    breaks = [patch_breaks(P, eps, i) for i in range(len(P))]
    for ms, pt, r in rows:
        for j, (f, p) in enumerate(zip(ms, pt)):
            if p is None:
                assert int(r["patch"][j]) == -1 and math.isnan(r["t_min"][j])
            else:
                b = breaks[int(f[1:])]
                assert float(r["t_min"][j]) == b[p] and float(r["t_max"][j]) == b[p + 1]
        for j in range(len(ms) - 1):
            if ms[j] == ms[j + 1] and _is_edge(ms[j]):
                assert pt[j] <= pt[j + 1], (ms, pt)
        for j in range(len(ms), 4):
            assert int(r["features"][j]) == -1 and int(r["patch"][j]) == -1
    # order: combinations in enumeration order, each contiguous
    order = [ms for ms in engine_plain_of(P) if any(map(_is_edge, ms))]
    seq = [ms for k, (ms, _, _) in enumerate(rows) if k == 0 or rows[k - 1][0] != ms]
    assert len(seq) == len(set(seq)), (name, "a combination's rows are not contiguous")
    pos = {ms: k for k, ms in enumerate(order)}
    assert [pos[ms] for ms in seq] == sorted(pos[ms] for ms in seq), name
    # within a combination: lexicographic in some order of its edge fingers, one with
    # the most patches varying fastest (docs/formats.md)
    groups = defaultdict(list)
    for ms, pt, _ in rows:
        groups[ms].append(pt)
    for ms, pts in groups.items():
        slots = [j for j, f in enumerate(ms) if _is_edge(f)]
        most = max(len(breaks[int(ms[j][1:])]) for j in slots)
        assert any(len(breaks[int(ms[perm[-1]][1:])]) == most and
                   all(a < b for a, b in zip(*[[tuple(pt[j] for j in perm) for pt in pts][k:]
                                              for k in (0, 1)]))
                   for perm in itertools.permutations(slots)), (name, ms, pts[:8])
    counts = part.count_regions(eps)
    assert set(counts) == {"region"}
    assert sum(counts["region"].values()) == len(rows), (name, counts, len(rows))
    assert counts["region"] == dict(Counter(combination_type(ms) for ms, _ in want)), name
    # max_fingers=3 keeps the combinations of at most three fingers
    three = {(ms, pt) for ms, pt, _ in _engine_patch_set(part, eps, max_fingers=3)}
    assert three == {(ms, pt) for ms, pt in want if len(ms) <= 3}, name


def engine_plain_of(P):
    rows = Polygon(P).enumerate("form")
    return [tuple(Polygon.feature_names(r)) for r in rows]


# ------------------------------------------------------------------------------------
# 4. monotonicity under halving epsilon (engine alone)
# ------------------------------------------------------------------------------------

def _sub_choices(ms, pt, factor):
    choices = [[None] if p is None else list(range(factor * p, factor * p + factor))
               for p in pt]
    out = set()
    for sub in itertools.product(*choices):
        sub = list(sub)
        for j in range(len(ms) - 1):
            if ms[j] == ms[j + 1] and _is_edge(ms[j]) and sub[j] > sub[j + 1]:
                sub[j], sub[j + 1] = sub[j + 1], sub[j]
        out.add(tuple(sub))
    return out


def _parent(ms, pt, factor):
    sub = [None if p is None else p // factor for p in pt]
    return tuple(sub)


def _check_refinement(P, eps, factor):
    """Coarse tuples at eps against fine ones at eps / factor: a coarse tuple holds iff
    all of its sub-tuples hold (the coarse box is their union, exactly)."""
    part = Polygon(P)
    coarse = {(ms, pt) for ms, pt, _ in _engine_patch_set(part, eps)}
    fine = {(ms, pt) for ms, pt, _ in _engine_patch_set(part, eps / factor)}
    for i in range(len(P)):
        a, b = patch_count(P, eps, i), patch_count(P, eps / factor, i)
        assert b >= factor * a
        ga, gb = part.patch_grid(i, eps), part.patch_grid(i, eps / factor)
        assert all(gb[factor * k] == ga[k] for k in range(len(ga)))
    for ms, pt in coarse:
        for sub in _sub_choices(ms, pt, factor):
            assert (ms, sub) in fine, ("refinement lost", ms, pt, sub, eps)
    counts = [patch_count(P, eps, i) for i in range(len(P))]
    for ms, pt in fine:
        par = _parent(ms, pt, factor)
        if any(p is not None and p >= counts[int(f[1:])] for f, p in zip(ms, par)):
            continue  # in the leftover piece dropped at eps
        if (ms, par) in coarse:
            continue
        subs = _sub_choices(ms, par, factor)
        assert not all((ms, s) in fine for s in subs), ("coarse tuple missing", ms, par, eps)
    return len(coarse), len(fine)


MONO_CASES = [(name, div) for name, div in PATCH_CASES]
MONO_DEEP = {("square", 3), ("L", 2), ("triangle", 4), ("triangle-0", 4), ("polyomino-0", 3),
             ("star-3", 3)}  # also eps/4, in one step and in two


@pytest.mark.parametrize("name,div", MONO_CASES)
def test_patch_regions_refine_when_halving_epsilon(name, div):
    P = PATCH_P[name]
    eps = _eps(P, div)
    nc, nf = _check_refinement(P, eps, 2)
    assert nf >= nc
    if (name, div) in MONO_DEEP:
        _check_refinement(P, eps / 2, 2)
        _check_refinement(P, eps, 4)


def test_deep_refinement_cases_exist():
    assert MONO_DEEP <= set(MONO_CASES), MONO_DEEP - set(MONO_CASES)


def test_monotonicity_is_not_vacuous():
    tuples = 0
    for name, div in MONO_CASES:
        P = PATCH_P[name]
        tuples += len(Polygon(P).regions(_eps(P, div)))
    assert tuples >= 500, tuples



# ------------------------------------------------------------------------------------
# 7. invariance of patch counts
# ------------------------------------------------------------------------------------

@pytest.mark.parametrize("name,div", [(nm, d[0]) for nm, _, d in PATCH_PARTS])
def test_patch_counts_invariance(name, div):
    P = PATCH_P[name]
    eps = _eps(P, div)
    base = Polygon(P).count_regions(eps)
    n = len(P)
    for label, f, s in [("translate-2^10", _translate(1024.0, -512.0), 1.0),
                        ("translate-2^-3", _translate(0.125, 0.25), 1.0),
                        ("quarter-turn", _quarter, 1.0),
                        ("scale-2^-7", _scale_f(2.0 ** -7), 2.0 ** -7),
                        ("scale-2^5", _scale_f(32.0), 32.0)]:
        Q = _exact_map(P, f)
        if Q is None:
            continue
        assert Polygon(Q).count_regions(eps * s) == base, (name, label)
    S = P[2 % n:] + P[:2 % n]
    assert Polygon(S).count_regions(eps) == base, (name, "shift-2")



# ------------------------------------------------------------------------------------
# 8. the CLI: regions, and usage errors
# ------------------------------------------------------------------------------------

@pytest.fixture(params=list(CLI_PARTS))
def cli_part(request, tmp_path):
    return cli_part_files(request.param, tmp_path)


def test_cli_regions(cli_part, tmp_path):
    path, P, part = cli_part
    eps = _eps(P, 2)
    rows = _engine_patch_set(part, eps)
    assert len(rows) >= 5
    c = _run("regions", path, "--epsilon", repr(eps), "--count")
    assert c.returncode == 0, c.stderr
    assert json.loads(c.stdout) == part.count_regions(eps)
    r = _run("regions", path, "--epsilon", repr(eps))
    assert r.returncode == 0, r.stderr
    recs = [json.loads(line) for line in r.stdout.splitlines()]
    assert len(recs) == len(rows)
    for rec, (ms, pt, row) in zip(recs, rows):
        assert rec["kind"] == "region" and rec["epsilon"] == eps
        assert rec["features"] == list(ms) and rec["fingers"] == len(ms)
        assert [x["feature"] for x in rec["patches"]] == list(ms)
        for j, (x, p) in enumerate(zip(rec["patches"], pt)):
            if p is None:
                assert set(x) == {"feature"}
            else:
                assert x["patch"] == p
                assert x["t_min"] == float(row["t_min"][j]) and x["t_max"] == float(row["t_max"][j])
    # a couple of records hold by the reference
    for rec in recs[:2] + recs[-1:]:
        iv = [(x["t_min"], x["t_max"]) if "patch" in x else None for x in rec["patches"]]
        assert region_holds(P, rec["features"], iv), rec
    out = tmp_path / "r.jsonl"
    o = _run("regions", path, "--epsilon", repr(eps), "-o", out)
    assert o.returncode == 0, o.stderr
    assert [json.loads(line) for line in out.read_text().splitlines()] == recs
    py = tmp_path / "py.jsonl"
    assert part.write_regions(py, epsilon=eps) == len(recs)
    assert [json.loads(line) for line in py.read_text().splitlines()] == recs
    # CSV
    s = _run("regions", path, "--epsilon", repr(eps), "--format", "csv")
    assert s.returncode == 0, s.stderr
    assert s.stdout.splitlines()[0] == "kind,epsilon,features,fingers,patches,region"
    table = list(csv.DictReader(io.StringIO(s.stdout)))
    assert len(table) == len(recs)
    for line, rec in zip(table, recs):
        assert line["kind"] == "region" and float(line["epsilon"]) == eps
        assert line["features"].split() == rec["features"]
        assert int(line["fingers"]) == rec["fingers"]
        want_p = [f"{x['feature']}:{x['patch']}" if "patch" in x else x["feature"]
                  for x in rec["patches"]]
        assert line["patches"].split() == want_p
        for item, x in zip(line["region"].split(), rec["patches"]):
            parts = item.split(":")
            assert parts[0] == x["feature"]
            if "patch" in x:
                assert [float(parts[1]), float(parts[2])] == [x["t_min"], x["t_max"]]
    # --plot
    svg = tmp_path / "best.svg"
    p = _run("regions", path, "--epsilon", repr(eps), "--count", "--plot", svg, "--top", 3)
    assert p.returncode == 0, p.stderr
    text = svg.read_text()
    assert "<svg" in text and text.rstrip().endswith("</svg>"), text[:200]


@pytest.mark.parametrize("args", [
    ["regions", "{part}", "--epsilon", "-1"],
    ["regions", "{part}", "--epsilon", "0"],
    ["regions", "{part}", "--epsilon", "nan"],
    ["regions", "{part}", "--epsilon", "inf"],
    ["enumerate", "{part}", "--top", "3"],
    ["enumerate", "{part}", "--min-margin", "0.1"],
    ["enumerate", "{part}", "--rank", "margin", "--kind", "force", "--mu", "0.3"],
    ["enumerate", "{part}", "--rank", "margin", "--kind", "second-order"],
    ["enumerate", "{part}", "--rank", "margin", "--include-redundant"],
    ["enumerate", "{part}", "--rank", "margin", "--min-margin", "-1"],
    ["enumerate", "{part}", "--rank", "margin", "--min-margin", "nan"],
], ids=["eps-negative", "eps-zero", "eps-nan", "eps-inf", "top-without-rank",
        "min-margin-without-rank", "rank-force", "rank-second-order",
        "rank-include-redundant", "min-margin-negative", "min-margin-nan"])
def test_cli_usage_errors(args, tmp_path):
    path = tmp_path / "L.json"
    path.write_text(json.dumps({"type": "polygon", "vertices": [list(p) for p in L_SHAPE]}))
    r = _run(*[a.replace("{part}", str(path)) for a in args])
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("immobilize: error:"), r.stderr
