"""Independent form-closure regions (issue 6, thesis chapter 7): the engine against the
exact reference ``reference/regions.py``; most robust regions, ranking and check
margins. Patches (``Polygon.regions``) are in ``test_regions_patches_reference.py``; the
hand shapes, exact maps and CLI helpers both use are in ``regions_common.py``.

* Most robust regions (``Polygon.region``): on a population of small random and
  adversarial parts (the shared population's parts of at most ``SMALL_N`` edges, extra
  random and integer stars, polyominoes, histograms, combs, saw combs, slits, parallel
  families, triangles, rectilinear hand shapes, clockwise copies, 1e9 offsets and 1e-9
  scales), for up to ``CAP`` combinations per part, spread over every combination type
  present: the region holds by the reference (all corners, random interior samples on
  a share), ``0 < t_min <= t_max < 1``, the margin is the smallest half-width, the
  witness and the ranked row's ``t`` are the centre, the engine's own exact test agrees,
  and the box grown by ``GROW`` of the margin on every finger fails (so the margin is
  within that of the supremum). Vertex-only combinations get the bounding-box diagonal.
* Near-optimality from below: the margin is at least the reference's grid lower bound
  (``best_margin_lower_bound``) on small combinations.
* Ranking: ``enumerate("form", rank="margin")`` is the plain enumeration sorted by
  ``region(...)["margin"]`` (ties by fewer fingers, then features); ``top`` and
  ``min_margin`` cut that list; ``count`` with them counts it.
* ``check(...).margin`` is the L-infinity robustness radius (``placement_radius_check``
  from both sides) at region centres, random placements inside regions and the plain
  enumeration's witnesses; at least the region's margin at its centre, at most the
  distance to the nearest edge end. The check margin is computed in floats: both sides
  get an absolute slack of 16 doubles of the part's size (it matters only for radii of
  the order of rounding errors).
* Invariance of margins under exact motions (quarter and half turns, mirror with
  reversal, cyclic re-indexing, power-of-two translation) and linear scaling under
  power-of-two scales, up to a relative 1e-9 plus a few doubles (the region's ends are
  doubles in [0, 1]).
* The CLI: ``enumerate --rank margin`` JSONL and CSV, ``--top``, ``--min-margin``,
  ``--count``.

Engine results per part are cached for the session.
"""


import csv
import functools
import io
import itertools
import json
import math
import random
import sys
import zlib
from collections import Counter, defaultdict
from fractions import Fraction
from pathlib import Path

import numpy as np

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from immobilize import Finger, Polygon  # noqa: E402
from immobilize.records import read_grasp_records  # noqa: E402

from reference.enumerate_form import canonical, combination_type, verify_witness  # noqa: E402
from reference.polygons import (  # noqa: E402
    comb,
    histogram,
    is_simple,
    parallel,
    polygon,
    polyomino,
    polyomino_unit,
    population,
    regular,
    scale,
    slit,
    star,
    star_int,
    translate,
    triangle,
)
from reference.regions import (  # noqa: E402
    best_margin_lower_bound,
    edge_length,
    placement_radius_check,
    region_holds,
)

from regions_common import (  # noqa: E402
    CLI_PARTS,
    HAND,
    L_SHAPE,
    REL,
    SQUARE,
    TRIANGLE,
    ULP,
    _bbox_diagonal,
    _exact_map,
    _half,
    _is_edge,
    _key,
    _mirror,
    _quarter,
    _run,
    _scale_f,
    _translate,
    cli_part_files,
)

SMALL_N = 10  # parts of the shared population with at most this many edges
HAND_N = 12  # hand shapes (plus, H) may have a few more
CAP = 40  # combinations per part checked against the reference
SAMPLE_EVERY = 2  # every second checked region also gets random interior samples
SAMPLES = 12
GROW = Fraction(1, 10 ** 4)  # grown box: every half-width + GROW * margin must fail
QUANTUM = Fraction(4) * Fraction(ULP)  # a few doubles near t = 1
# The engine optimises in doubles (torque sums of terms of the part's size): on thin
# slits, where the margin is ~1e-13 of the part, it may fall short of the supremum by a
# few dozen rounding units of the part's size (docs/theory.md); the region stays exact.
ROUNDING = Fraction(64) * Fraction(ULP)
FIRST = Fraction(2.0 ** -1074)  # the first double inside an edge (t > 0)
LAST = Fraction(1.0 - 2.0 ** -53)  # the last double inside an edge (t < 1)
MIN_PARTS = 60
MIN_REGIONS = 1000


# ------------------------------------------------------------------------------------
# the population and the session cache
# ------------------------------------------------------------------------------------

def _extra_parts():
    rng = random.Random(0x6E61)
    out = []

    def add(name, P, max_n=SMALL_N):
        P = [(float(x), float(y)) for x, y in P]
        if len(P) <= max_n and is_simple(P):
            out.append((name, P))

    for k in range(12):
        P = polygon(lambda r: star(r, n=r.randint(4, 9)), rng.randrange(2 ** 32))
        add(f"x-star-{k}", P[::-1] if k % 3 == 1 else P)
    for k in range(8):
        P = polygon(lambda r: star_int(r, n=r.randint(4, 9)), rng.randrange(2 ** 32))
        add(f"x-star-int-{k}", P[::-1] if k % 3 == 1 else P)
    for k in range(8):
        P = polygon(lambda r: polyomino(r, cells=r.randint(3, 7)), rng.randrange(2 ** 32))
        add(f"x-polyomino-{k}", P[::-1] if k % 2 else P)
    for k in range(2):
        P = polygon(lambda r: polyomino_unit(r, cells=3), rng.randrange(2 ** 32))
        add(f"x-polyomino-unit-{k}", P)
    for k in range(4):
        P = polygon(lambda r: histogram(r, k=r.randint(2, 3)), rng.randrange(2 ** 32))
        add(f"x-histogram-{k}", P[::-1] if k % 2 else P)
    for k in range(2):
        add(f"x-comb-{k}", polygon(lambda r: comb(r, teeth=2, saw=False), rng.randrange(2 ** 32)))
        add(f"x-saw-{k}", polygon(lambda r: comb(r, teeth=2, saw=True), rng.randrange(2 ** 32)))
    for k in range(2):
        add(f"x-slit-{k}", polygon(slit, rng.randrange(2 ** 32)))
    for k in range(5):
        P = polygon(parallel, rng.randrange(2 ** 32))
        add(f"x-parallel-{k}", P[::-1] if k % 2 else P)
    for k in range(6):
        P = polygon(triangle, rng.randrange(2 ** 32))
        add(f"x-triangle-{k}", P[::-1] if k % 2 else P)
    for name, P in HAND.items():
        P = [(float(x), float(y)) for x, y in P]
        add(f"x-hand-{name}", P, HAND_N)
        if name in ("L", "plus", "notch", "U", "triangle"):
            add(f"x-hand-{name}-cw", P[::-1], HAND_N)
    for k in range(3):
        base = polygon(lambda r: star(r, n=r.randint(5, 8)), rng.randrange(2 ** 32))
        add(f"x-offset-1e9-{k}", translate(base, 1e9 + 0.5, -(1e9 + 0.5)))
        add(f"x-scale-1e-9-{k}", scale(base, 1e-9))
    L = [(float(x), float(y)) for x, y in HAND["U"]]
    add("x-hand-U-offset-1e9", translate(L, 1e9 + 0.5, -(1e9 + 0.5)))
    add("x-hand-U-scale-1e-9", scale(L, 1e-9))
    return out


@functools.lru_cache(maxsize=None)
def _population_tuple():
    pop, seen = [], set()
    for name, P in list(population()) + _extra_parts():
        key = tuple(map(tuple, P))
        if len(P) > (HAND_N if name.startswith("x-hand") else SMALL_N) or key in seen:
            continue
        seen.add(key)
        pop.append((name, key))
    return tuple(pop)


POPULATION = [(name, [tuple(p) for p in P]) for name, P in _population_tuple()]
NAMES = [name for name, _ in POPULATION]
PARTS = dict(POPULATION)


NO_DOUBLE_BOX = []  # (part, combination) whose regions have no box of doubles


def _intervals(reg):
    """Reference intervals (floats) of a ``Polygon.region`` answer."""
    return [(x["t_min"], x["t_max"]) if "t_min" in x else None for x in reg["region"]]


@functools.lru_cache(maxsize=None)
def engine_part(name):
    return Polygon(PARTS[name])


@functools.lru_cache(maxsize=None)
def engine_plain(name):
    """The plain enumeration's combinations (canonical tuples), in row order."""
    rows = engine_part(name).enumerate("form")
    out = []
    for row in rows:
        names = tuple(Polygon.feature_names(row))
        assert names == canonical(names), (name, names)
        assert not bool(row["redundant"]), (name, names)
        out.append(names)
    assert len(set(out)) == len(out), name
    return tuple(out)


@functools.lru_cache(maxsize=None)
def engine_regions(name):
    """{combination: Polygon.region(...)} for every combination of the enumeration."""
    part = engine_part(name)
    return {ms: part.region(list(ms)) for ms in engine_plain(name)}


@functools.lru_cache(maxsize=None)
def engine_ranked(name):
    rows = engine_part(name).enumerate("form", rank="margin")
    rows.flags.writeable = False
    return rows


def _spread_pick(items, k, key):
    """Up to k items, round robin over the groups of ``key`` (every group represented
    when k allows), each group in its own order spread evenly."""
    groups = defaultdict(list)
    for it in items:
        groups[key(it)].append(it)
    order = []
    for g in sorted(groups):
        lst = groups[g]
        step = max(1, len(lst) // max(1, k // len(groups)))
        order.append(lst[::step] + [x for j, x in enumerate(lst) if j % step])
    out = []
    for layer in itertools.zip_longest(*order):
        out += [x for x in layer if x is not None]
    return out[:k]


@functools.lru_cache(maxsize=None)
def selected(name):
    """Up to ``CAP`` combinations of the part to check against the reference, every
    combination type present represented."""
    return tuple(_spread_pick(engine_plain(name), CAP, combination_type))


# ------------------------------------------------------------------------------------
# 1. most robust regions hold, by the reference
# ------------------------------------------------------------------------------------

def test_the_region_comparison_is_large_and_varied():
    assert len(NAMES) >= MIN_PARTS, len(NAMES)
    checked = sum(len(selected(nm)) for nm in NAMES)
    assert checked >= MIN_REGIONS, checked
    types = Counter()
    for nm in NAMES:
        types.update(combination_type(ms) for ms in selected(nm))
    for kind in ("4e", "4e(1x2)", "1v+2e", "1v+3e", "2v+1e", "2v+2e", "2v", "1v+2e(1x2)"):
        assert types[kind] >= 1, types
    assert types["4e(1x2)"] >= 100 and types["1v+2e"] >= 50, types
    # every type present in a part is checked on that part
    for nm in NAMES:
        assert {combination_type(m) for m in engine_plain(nm)} == \
            {combination_type(m) for m in selected(nm)}, nm
    cw = sum(1 for nm in NAMES if sum(
        (x1 - x0) * (y1 + y0) for (x0, y0), (x1, y1) in
        zip(PARTS[nm], PARTS[nm][1:] + PARTS[nm][:1])) > 0)
    assert cw >= 20, cw
    for fam in ("star", "star_int", "x-star-int", "polyomino", "histogram", "x-comb", "x-saw",
                "slit", "parallel", "triangle", "offset-1e9", "scale-1e-9", "x-hand-plus",
                "x-hand-triangle", "regular"):
        assert any(nm.startswith(fam) for nm in NAMES), fam


def _grown_box(P, ms, reg):
    """The region with every edge finger's interval grown on both sides by ``GROW *
    margin`` (length units) plus ``QUANTUM`` (in t: a few doubles, the resolution of the
    interval ends near t = 1), as exact intervals; None when some grown interval would
    leave its edge at both ends (or the region has no intervals). An interval leaving at
    one end is clipped there and grown twice as much at the other, so every half-width
    grows by at least as much: the grown box has margin ``> (1 + GROW) * margin``, more
    than the supremum if the engine's margin is within ``GROW`` of it (up to the
    resolution of doubles), so it must fail."""
    if reg["region"] is None:
        return None
    margin = Fraction(reg["margin"])
    xs, ys = [p[0] for p in P], [p[1] for p in P]
    size = Fraction(math.hypot(max(xs) - min(xs), max(ys) - min(ys)))
    out = []
    for f, x in zip(ms, reg["region"]):
        if not _is_edge(f):
            out.append(None)
            continue
        if "t_min" not in x:
            return None
        lo, hi = Fraction(x["t_min"]), Fraction(x["t_max"])
        d = (GROW * margin + ROUNDING * size) / Fraction(edge_length(P, int(f[1:]))) + QUANTUM
        lo, hi = lo - d, hi + d
        # A region must stay inside the open edge: the grown box is clipped at the first
        # and last doubles inside it, not at the vertices (a box reaching t = 1 may hold
        # where no region can go).
        if lo < FIRST:
            lo, hi = FIRST, hi + (FIRST - lo)
        elif hi > LAST:
            lo, hi = lo - (hi - LAST), LAST
        if lo < FIRST or hi > LAST:
            return None
        out.append((lo, hi))
    return out


@pytest.mark.parametrize("name", NAMES)
def test_most_robust_regions_hold(name):
    """Every checked combination's region holds by the reference, lies inside the open
    edges, has the margin as its smallest half-width and the witness near its centre; the
    ranked row agrees and its witness is in form closure; the engine's exact box test
    agrees; the box grown by ``GROW`` times the margin on every finger fails (margin
    within that of the supremum)."""
    P = PARTS[name]
    part = engine_part(name)
    regs = engine_regions(name)
    ranked = {tuple(Polygon.feature_names(r)): r for r in engine_ranked(name)}
    assert set(ranked) == set(regs), name
    rng = random.Random(zlib.crc32(name.encode()))
    diag = _bbox_diagonal(P)
    bad = []
    for idx, ms in enumerate(selected(name)):
        reg = regs[ms]
        if reg is None:
            bad.append(("a form-closure combination without a region", ms))
            continue
        margin = reg["margin"]
        row = ranked[ms]
        assert float(row["margin"]) == margin, (name, ms, float(row["margin"]), margin)
        if reg["region"] is None:
            # No box of doubles holds (near-degenerate float parts): margin 0, the exact
            # witness, which the reference confirms, and a ranked row saying so.
            assert margin == 0.0, (name, ms, margin)
            assert [w.feature for w in reg["witness"]] == list(ms), (name, ms)
            assert verify_witness(P, [(w.feature, w.t) for w in reg["witness"]]), (name, ms)
            assert bool(row["t_rounded"]) and np.isnan(row["t_min"][:len(ms)]).all(), (name, ms)
            NO_DOUBLE_BOX.append((name, ms))
            continue
        assert [x["feature"] for x in reg["region"]] == list(ms), (name, ms, reg)
        edges = [j for j, f in enumerate(ms) if _is_edge(f)]
        if [w.feature for w in reg["witness"]] != list(ms) or \
                any("t_min" not in reg["region"][j] for j in edges):
            bad.append(("edge fingers without an interval", ms, margin, reg["region"],
                        [str(w) for w in reg["witness"]]))
            continue
        witness = [Finger(f) if j not in edges else Finger(f, float(row["t"][j]))
                   for j, f in enumerate(ms)]
        if not part.check(witness).form_closure:
            bad.append(("ranked witness not in form closure", ms, [str(w) for w in witness]))
        iv = _intervals(reg)
        if not edges:
            assert abs(margin - diag) <= 1e-12 * diag, (name, ms, margin, diag)
            assert region_holds(P, ms, iv), (name, ms)
            continue
        halves = []
        for j in edges:
            lo, hi = iv[j]
            assert 0.0 < lo <= hi < 1.0, (name, ms, iv)
            length = edge_length(P, int(ms[j][1:]))
            halves.append(0.5 * (hi - lo) * length)
            w = reg["witness"][j].t
            # The recommended placement: within a quarter of the half-width of the middle.
            mid = lo + 0.5 * (hi - lo)
            assert lo <= w <= hi and abs(w - mid) <= 0.125 * (hi - lo) + 1e-15, (name, ms, iv, w)
            assert float(row["t_min"][j]) == lo and float(row["t_max"][j]) == hi, (name, ms)
            assert float(row["t"][j]) == w, (name, ms, float(row["t"][j]), w)
        assert all(h >= margin * (1 - REL) for h in halves), (name, ms, margin, halves)
        assert min(halves) <= margin * (1 + REL), (name, ms, margin, halves)
        samples = SAMPLES if idx % SAMPLE_EVERY == 0 else 0
        if not region_holds(P, ms, iv, samples=samples, rng=rng):
            bad.append(("region fails", ms, iv, margin))
            continue
        assert part.region_holds(list(ms), iv), (name, ms, iv)
        grown = _grown_box(P, ms, reg)
        if grown is not None and region_holds(P, ms, grown, corners="extreme"):
            bad.append(("the grown box holds: the margin is not near the supremum", ms,
                        iv, margin, [None if g is None else tuple(map(float, g))
                                     for g in grown]))
    assert not bad, f"{name}: {len(bad)} bad regions, e.g. {bad[:3]}"


def test_most_grown_boxes_are_tested():
    """The grown-box test is skipped only where a grown interval would cover its whole
    edge (the margin is then capped by the edge, not by form closure)."""
    tested = total = 0
    for name in NAMES:
        for ms in selected(name):
            if any(map(_is_edge, ms)):
                total += 1
                tested += _grown_box(PARTS[name], ms, engine_regions(name)[ms]) is not None
    assert tested >= 0.5 * total and tested >= 800, (tested, total)


def test_region_of_a_combination_without_form_closure_is_none():
    part = Polygon(TRIANGLE)
    for ms in (["e0", "e1", "e2"], ["e0", "e0", "e1"], ["e0", "e1"]):
        assert part.region(ms) is None, ms
    sq = Polygon(SQUARE)
    assert sq.region(["e0", "e0", "e2", "e2"]) is None  # parallel forces: rank 2
    # order of the given features: the answer is aligned with it
    reg = Polygon(L_SHAPE).region(["v3", "e5", "e0"])
    ref = Polygon(L_SHAPE).region(["e0", "e5", "v3"])
    assert reg["margin"] == ref["margin"]
    assert [x["feature"] for x in reg["region"]] == ["v3", "e5", "e0"]
    assert reg["region"][2] == ref["region"][0] and reg["region"][1] == ref["region"][1]


def _slot(w, x0=0.5):
    """Unit square with a slot of width w cut from the top down to y = 1/2; v4 and v5
    are the concave corners at its bottom. (e0, v4, v5) holds the part exactly when the
    e0 finger is strictly under the slot: x0 < x < x0 + w, a t-interval of width w."""
    return [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (x0 + w, 1.0), (x0 + w, 0.5), (x0, 0.5),
            (x0, 1.0), (0.0, 1.0)]


@pytest.mark.parametrize("w", [1e-7, 1e-9, 1e-10, 1e-12])
def test_thin_slot_region_is_not_degenerate(w):
    """The middle half of the slot holds (reference), a region of margin w/4; the
    supremum is w/2. Smallest failing case found: w = 1e-10 (w = 1e-9 is fine)."""
    P = _slot(w)
    ms = ("e0", "v4", "v5")
    ww = Fraction(P[3][0]) - Fraction(P[5][0])
    known = [(float(Fraction(P[5][0]) + ww / 4), float(Fraction(P[5][0]) + 3 * ww / 4)),
             None, None]
    assert region_holds(P, ms, known, samples=20, rng=1)
    known_margin = 0.5 * (known[0][1] - known[0][0]) * edge_length(P, 0)
    reg = Polygon(P).region(list(ms))
    assert reg is not None and region_holds(P, ms, _intervals(reg))
    assert reg["margin"] >= known_margin, (w, reg, known, known_margin)


def test_region_of_a_combination_without_double_placements(tmp_path):
    """regular(6) (a float hexagon) with (e0, e0, e1, e4): it admits form closure
    (exact witness, not a double). Whatever the engine answers must be a region: None,
    or an interval per edge finger, a witness of edge fingers, and a ranked row whose
    witness is in form closure."""
    P = [(math.cos(2 * math.pi * k / 6), math.sin(2 * math.pi * k / 6)) for k in range(6)]
    ms = ["e0", "e0", "e1", "e4"]
    part = Polygon(P)
    assert part.witness(ms) is not None
    reg = part.region(ms)
    assert reg is not None
    assert [w.feature for w in reg["witness"]] == ms, [str(w) for w in reg["witness"]]
    if reg["region"] is None:
        # every form-closure placement needs non-double positions: the exact witness
        assert reg["margin"] == 0.0
        assert part.check(reg["witness"]).form_closure, [str(w) for w in reg["witness"]]
    else:
        assert all("t_min" in x and "t_max" in x for x in reg["region"]), reg["region"]
    # its ranked record reads back: "region": null, margin 0, the exact witness
    out = tmp_path / "ranked.jsonl"
    part.write_grasps(out, rank="margin")
    recs = [json.loads(line) for line in out.read_text().splitlines()]
    rec = next(r for r in recs if r["features"] == ms)
    if reg["region"] is None:
        assert rec["region"] is None and rec["margin"] == 0.0, rec
        assert all("t_exact" in w for w in rec["witness"]), rec["witness"]
    assert len(read_grasp_records(out)) == len(recs)
    rows = [r for r in part.enumerate("form", rank="margin") if Polygon.feature_names(r) == ms]
    assert len(rows) == 1
    row = rows[0]
    fingers = [Finger(f, float(row["t"][j])) for j, f in enumerate(ms)]
    assert part.check(fingers).form_closure or bool(row["t_rounded"]), (
        [str(f) for f in fingers], float(row["margin"]), row["t_min"].tolist())


# ------------------------------------------------------------------------------------
# 2. near-optimality: at least the reference's grid lower bound
# ------------------------------------------------------------------------------------

GRID = {1: 8, 2: 8, 3: 3, 4: 1}  # grid of the lower bound per number of edge fingers


def _near_opt_cases():
    out = []
    for name in NAMES[::2]:
        by_k = defaultdict(list)
        for ms in selected(name):
            k = sum(map(_is_edge, ms))
            if k:
                by_k[k].append(ms)
        for k, lst in sorted(by_k.items()):
            take = 2 if k <= 2 else 1
            out += [(name, ms) for ms in lst[:take]]
    return out


NEAR_OPT = _near_opt_cases()


def test_near_optimality_population():
    kinds = Counter(sum(map(_is_edge, ms)) for _, ms in NEAR_OPT)
    assert len(NEAR_OPT) >= 60 and all(kinds[k] >= 5 for k in (1, 2, 3, 4)), kinds


@pytest.mark.parametrize("name", sorted({nm for nm, _ in NEAR_OPT}, key=NAMES.index))
def test_margin_at_least_the_grid_lower_bound(name):
    P = PARTS[name]
    regs = engine_regions(name)
    bad = []
    for nm, ms in NEAR_OPT:
        if nm != name:
            continue
        k = sum(map(_is_edge, ms))
        lb = best_margin_lower_bound(P, ms, grid=GRID[k], steps=24)
        got = regs[ms]["margin"]
        if not got >= lb * (1 - 1e-6):
            bad.append((ms, got, lb))
    assert not bad, f"{name}: margin below the reference's lower bound: {bad}"



# ------------------------------------------------------------------------------------
# 5. ranking, top-K and min_margin
# ------------------------------------------------------------------------------------

def _rank_key(ms, margin):
    return (-margin, len(ms), [_key(f) for f in ms])


def _listing(rows):
    return [(tuple(Polygon.feature_names(r)), float(r["margin"])) for r in rows]


def _same_rows(a, b):
    if len(a) != len(b):
        return False
    for x, y in zip(a, b):
        if Polygon.feature_names(x) != Polygon.feature_names(y):
            return False
        for fld in ("margin", "t", "t_min", "t_max"):
            u, v = x[fld], y[fld]
            if not all(p == q or (math.isnan(p) and math.isnan(q))
                       for p, q in zip(u.ravel(), v.ravel())):
                return False
    return True


def _big_parts():
    """Parts with more than 16 edges, where --top first runs on the longest edges only."""
    rng = random.Random(0x70F)
    out = []
    for k in range(4):
        P = polygon(lambda r: star(r, n=r.randint(24, 40)), rng.randrange(2 ** 32))
        out.append((f"big-star-{k}", P[::-1] if k % 2 else P))
    for k in range(3):
        P = polygon(lambda r: star_int(r, n=r.randint(20, 30), R=40), rng.randrange(2 ** 32))
        out.append((f"big-star-int-{k}", P))
    for k in range(3):
        out.append((f"big-comb-{k}", polygon(lambda r: comb(r, teeth=r.randint(5, 9), saw=k == 1),
                                             rng.randrange(2 ** 32))))
    out.append(("big-regular-30", regular(30, r=2.0, phase=0.05)))
    return out


BIG_PARTS = _big_parts()


@pytest.mark.parametrize("name,P", BIG_PARTS, ids=[n for n, _ in BIG_PARTS])
def test_top_k_on_parts_with_many_edges(name, P):
    """--top K on parts of 20 to 40 edges (the longest-edges-first passes): the first K
    rows of the full ranking, for K small and large, with and without min_margin."""
    assert len(P) > 16
    part = Polygon(P)
    full = part.enumerate("form", rank="margin")
    assert len(full) > 50, (name, len(full))
    for K in (1, 3, 17, 200):
        top = part.enumerate("form", top=K)
        assert _same_rows(top, full[:K]), (name, K)
    M = float(full["margin"][len(full) // 4])
    kept = full[full["margin"] >= M]
    assert _same_rows(part.enumerate("form", min_margin=M), kept), name
    assert _same_rows(part.enumerate("form", top=9, min_margin=M), kept[:9]), name


@pytest.mark.parametrize("name", NAMES)
def test_ranking_top_k_and_min_margin(name):
    part = engine_part(name)
    full = engine_ranked(name)
    listing = _listing(full)
    regs = engine_regions(name)
    want = sorted(((ms, regs[ms]["margin"]) for ms in engine_plain(name)),
                  key=lambda x: _rank_key(*x))
    assert listing == want, name
    types = [combination_type(ms) for ms, _ in listing]
    assert part.count("form") == {"form": dict(Counter(types))}
    for K in (1, 5, 20):
        top = part.enumerate("form", rank="margin", top=K)
        assert _same_rows(top, full[:K]), (name, K)
        assert part.count("form", top=K) == {"form": dict(Counter(types[:K]))}, (name, K)
    margins = [m for _, m in listing]
    cut_points = {0.0, 2.0 * (margins[0] if margins else 1.0) + 1.0}
    if margins:
        cut_points |= {margins[len(margins) // 2], margins[-1],
                       math.nextafter(margins[len(margins) // 3], math.inf)}
    for M in sorted(cut_points):
        kept = [k for k, m in enumerate(margins) if m >= M]
        rows = part.enumerate("form", rank="margin", min_margin=M)
        assert _listing(rows) == [listing[k] for k in kept], (name, M)
        assert part.count("form", min_margin=M) == \
            {"form": dict(Counter(types[k] for k in kept))}, (name, M)
        both = part.enumerate("form", rank="margin", min_margin=M, top=3)
        assert _listing(both) == [listing[k] for k in kept[:3]], (name, M)


# ------------------------------------------------------------------------------------
# 6. check's margin is the robustness radius
# ------------------------------------------------------------------------------------

RADIUS_PER_PART = 3  # combinations per part; each gives its centre and two placements


def _has_intervals(ms, reg):
    return reg is not None and reg["region"] is not None and all("t_min" in x for f, x in zip(ms, reg["region"])
                                   if _is_edge(f))


def _radius_cases(name):
    """(combination, placement, region margin or None) per case: the centres of the
    most robust regions, two random placements inside each, and the plain enumeration's
    witness of the combination (when a double)."""
    rng = random.Random(len(name) * 7919 + len(PARTS[name]))
    regs = engine_regions(name)
    sel = [ms for ms in selected(name) if any(map(_is_edge, ms)) and _has_intervals(ms, regs[ms])]
    sel = _spread_pick(sel, RADIUS_PER_PART, lambda ms: sum(map(_is_edge, ms)))
    plain = dict(zip(engine_plain(name), engine_part(name).enumerate("form")))
    out = []
    for ms in sel:
        reg = regs[ms]
        out.append((ms, [(f, w.t) for f, w in zip(ms, reg["witness"])], reg["margin"]))
        iv = _intervals(reg)
        for _ in range(2):
            out.append((ms, [(f, None if x is None else x[0] + (x[1] - x[0]) * rng.random())
                             for f, x in zip(ms, iv)], None))
        row = plain[ms]
        if not bool(row["t_rounded"]):
            out.append((ms, [(f, float(row["t"][j]) if _is_edge(f) else None)
                             for j, f in enumerate(ms)], None))
    return out


@functools.lru_cache(maxsize=None)
def radius_results(name):
    """Per case: (combination, placement, check margin, holds_below, fails_above,
    problems). The reference's box below uses ``margin - ABS`` and its box above
    ``margin + ABS``, ``ABS`` = 16 doubles of the part's size: the margin is computed in
    floats, so a radius of the order of rounding errors cannot be checked relatively."""
    P = PARTS[name]
    part = engine_part(name)
    slack = 16 * ULP * _bbox_diagonal(P)
    out = []
    for ms, fingers, region_margin in _radius_cases(name):
        problems = []
        res = part.check([Finger(f, t) for f, t in fingers])
        m = res.margin
        if not res.form_closure or m is None or not m > 0:
            out.append((ms, fingers, m, None, None, ["not form closure or no margin"]))
            continue
        if region_margin is not None and not m >= 0.75 * region_margin * (1 - REL):
            # The recommended placement sits within a quarter of each half-width of the
            # region's centre (a short decimal): 3/4 of the region lies about it.
            problems.append(f"radius {m!r} below 3/4 of the region's margin {region_margin!r}")
        cap = min(min(t, 1 - t) * edge_length(P, int(f[1:])) for f, t in fingers if _is_edge(f))
        if not m <= cap * (1 + REL) + slack:
            problems.append(f"radius {m!r} beyond the distance {cap!r} to an edge end")
        if slack <= REL * m * 1e-3:
            below, above = placement_radius_check(P, fingers, m)
        else:
            below = placement_radius_check(P, fingers, max(m - slack, 0.0))[0]
            above = placement_radius_check(P, fingers, m + slack)[1]
        if below is not True:
            problems.append("the box below fails")
        if above not in (True, None):
            problems.append("the box above holds")
        out.append((ms, fingers, m, below, above, problems))
    return out


@pytest.mark.parametrize("name", NAMES)
def test_check_margin_is_the_radius(name):
    """``check(...).margin`` is the L-infinity robustness radius: the box of that
    half-width (1 - 1e-9) about the placement holds, the box of (1 + 1e-6) fails or
    leaves an edge; it is at least 3/4 of the region's margin at the region's recommended
    placement, and at most the distance to the nearest edge end."""
    bad = [r for r in radius_results(name) if r[5]]
    assert not bad, f"{name}: {len(bad)} check margins are not the radius, e.g. {bad[:3]}"


def test_radius_checks_are_two_sided_in_a_good_share():
    """Many radii are set by form closure (the box above fails), not by an end of an
    edge (None): the upper side of the check is exercised."""
    stats = Counter()
    for name in NAMES:
        stats.update(r[4] for r in radius_results(name) if not r[5])
    total = sum(stats.values())
    assert total >= 500 and stats[True] >= 0.3 * total, stats


def test_check_margin_of_a_failing_placement():
    part = Polygon(SQUARE)
    res = part.check(["e0:0.5", "e1:0.5", "e2:0.5", "e3:0.5"])  # all lines through the centre
    assert not res.form_closure and res.margin is None, res
    res = part.check(["e0:0.4", "e1:0.6", "e2:0.4", "e3:0.6"])  # radius 0.1 in t: 0.4
    assert res.form_closure and abs(res.margin - 0.4) <= 1e-12, res



# ------------------------------------------------------------------------------------
# 7. invariance of margins
# ------------------------------------------------------------------------------------

def _margins(P):
    rows = Polygon(P).enumerate("form", rank="margin")
    return {tuple(Polygon.feature_names(r)): float(r["margin"]) for r in rows}


def _remap(d, edge, vertex):
    return {canonical(f"e{edge(int(f[1:]))}" if f[0] == "e" else f"v{vertex(int(f[1:]))}"
                      for f in ms): m for ms, m in d.items()}


INVARIANCE_NAMES = [nm for nm in NAMES[::3]]


def _close(a, b, slack):
    return a == b or abs(a - b) <= REL * max(abs(a), abs(b)) + slack


def test_invariance_population():
    assert len(INVARIANCE_NAMES) >= 25
    translated = sum(1 for nm in INVARIANCE_NAMES
                     if _exact_map(PARTS[nm], _translate(1024.0, -512.0)) is not None)
    assert translated >= 8, translated


@pytest.mark.parametrize("name", INVARIANCE_NAMES)
def test_margin_invariance_under_exact_motions(name):
    P = PARTS[name]
    n = len(P)
    base = {ms: engine_regions(name)[ms]["margin"] for ms in engine_plain(name)}
    ident = lambda i: i  # noqa: E731
    rev_e, rev_v = (lambda i: (n - 2 - i) % n), (lambda i: n - 1 - i)
    cases = []
    for label, f, s in [("quarter-turn", _quarter, 1.0), ("half-turn", _half, 1.0),
                        ("translate-2^10", _translate(1024.0, -512.0), 1.0),
                        ("translate-2^-3", _translate(0.125, 0.25), 1.0),
                        ("scale-2^-7", _scale_f(2.0 ** -7), 2.0 ** -7),
                        ("scale-2^5", _scale_f(32.0), 32.0)]:
        Q = _exact_map(P, f)
        if Q is not None:
            cases.append((label, Q, ident, ident, s))
    cases.append(("mirror+reverse", _exact_map(P, _mirror)[::-1], rev_e, rev_v, 1.0))
    cases.append(("shift-1", P[1:] + P[:1], lambda i: (i + 1) % n, lambda i: (i + 1) % n, 1.0))
    bad = []
    for label, Q, edge, vertex, s in cases:
        # the region's ends are doubles in [0, 1]: a few of them in length units
        slack = 8 * ULP * max(edge_length(Q, i) for i in range(n))
        got = _remap(_margins(Q), edge, vertex)
        assert set(got) == set(base), (name, label)
        for ms, m in base.items():
            want = _bbox_diagonal(Q) if all(f[0] == "v" for f in ms) else m * s
            if not _close(got[ms], want, slack):
                bad.append((label, ms, want, got[ms], (got[ms] - want) / want))
    assert not bad, f"{name}: {len(bad)} margins change, e.g. {bad[:4]}"



# ------------------------------------------------------------------------------------
# 8. the CLI: ranked records
# ------------------------------------------------------------------------------------

@pytest.fixture(params=list(CLI_PARTS))
def cli_part(request, tmp_path):
    return cli_part_files(request.param, tmp_path)


def _fingers_of_region(region):
    return [(x["feature"], (x["t_min"], x["t_max"]) if "t_min" in x else None) for x in region]


def test_cli_ranked_records(cli_part, tmp_path):
    path, P, part = cli_part
    full = part.enumerate("form", rank="margin")
    K = 12
    r = _run("enumerate", path, "--rank", "margin", "--top", K)
    assert r.returncode == 0, r.stderr
    recs = [json.loads(line) for line in r.stdout.splitlines()]
    assert len(recs) == min(K, len(full)) and len(recs) >= 5
    margins = [rec["margin"] for rec in recs]
    assert all(a >= b for a, b in zip(margins, margins[1:])), margins
    for rec, row in zip(recs, full):
        names = Polygon.feature_names(row)
        assert rec["kind"] == "form" and rec["features"] == names
        assert rec["fingers"] == len(names) and rec["redundant"] is False
        assert rec["margin"] == float(row["margin"])
        assert [x["feature"] for x in rec["region"]] == names
        assert [w["feature"] for w in rec["witness"]] == names
        for j, (x, w) in enumerate(zip(rec["region"], rec["witness"])):
            if names[j][0] == "v":
                assert set(x) == {"feature"} and "t" not in w
            else:
                assert x["t_min"] == float(row["t_min"][j]) and x["t_max"] == float(row["t_max"][j])
                assert w["t"] == float(row["t"][j])
    # a couple verified by the reference (every corner, samples)
    rng = random.Random(5)
    for rec in recs[:2] + recs[-1:]:
        iv = [v for _, v in _fingers_of_region(rec["region"])]
        assert region_holds(P, rec["features"], iv, samples=5, rng=rng), rec
    # CSV
    c = _run("enumerate", path, "--rank", "margin", "--top", K, "--format", "csv")
    assert c.returncode == 0, c.stderr
    assert c.stdout.splitlines()[0] == "kind,features,fingers,redundant,witness,margin,region,quality"
    table = list(csv.DictReader(io.StringIO(c.stdout)))
    assert len(table) == len(recs)
    for line, rec in zip(table, recs):
        assert line["kind"] == "form" and line["features"].split() == rec["features"]
        assert float(line["margin"]) == rec["margin"]
        items = line["region"].split()
        assert len(items) == len(rec["region"])
        for item, x in zip(items, rec["region"]):
            parts = item.split(":")
            assert parts[0] == x["feature"]
            if "t_min" in x:
                assert [float(parts[1]), float(parts[2])] == [x["t_min"], x["t_max"]]
            else:
                assert len(parts) == 1
    # --min-margin and --count
    M = recs[len(recs) // 2]["margin"]
    m = _run("enumerate", path, "--rank", "margin", "--min-margin", repr(M))
    assert m.returncode == 0, m.stderr
    mrecs = [json.loads(line) for line in m.stdout.splitlines()]
    assert [x["features"] for x in mrecs] == \
        [Polygon.feature_names(r) for r in full if float(r["margin"]) >= M]
    n = _run("enumerate", path, "--rank", "margin", "--top", K, "--count")
    assert n.returncode == 0, n.stderr
    assert json.loads(n.stdout) == part.count("form", top=K) == \
        {"form": dict(Counter(combination_type(x["features"]) for x in recs))}
    n = _run("enumerate", path, "--rank", "margin", "--min-margin", repr(M), "--count")
    assert n.returncode == 0, n.stderr
    assert json.loads(n.stdout) == part.count("form", min_margin=M)
    # write_grasps gives the same records
    out = tmp_path / "g.jsonl"
    assert part.write_grasps(out, kind="form", rank="margin", top=K) == len(recs)
    assert [json.loads(line) for line in out.read_text().splitlines()] == recs
