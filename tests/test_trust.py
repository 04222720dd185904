"""Grasps a user can trust (issue 20), on parts as CAD tools export them.

- Every form-closure witness sits well inside its combination's most robust region: its
  margin is at least 3/4 of the region's (docs/theory.md, "Witnesses"), checked with the
  engine's margin and, independently, by the exact box test of ``reference.regions``.
- Every witness a record prints holds as printed: the ``t`` text of each JSONL record,
  fed back to ``check``, is in form (force) closure; second-order witnesses, which need
  exactly concurrent normals, hold with their ``t_exact``.
- The quality agrees with an independent computation (``reference.quality``: exact
  geometry, Qhull's hull) on more than 50 parts, is positive exactly for grasps in
  closure, and separates the grasps that exist only through the rounding of the part's
  coordinates (below 1e-4 of the part's best) from the real ones.
"""

from __future__ import annotations

import json
import math
import random
from decimal import Decimal, getcontext
from fractions import Fraction

import numpy as np
import pytest

from immobilize import Polygon
from reference import polygons as ref_polygons
from reference import quality as ref_quality
from reference.regions import placement_radius_check
from test_thesis_families import comb

getcontext().prec = 60


# ----------------------------------------------------------------------------- parts

def _rounded(x: float, digits: int) -> Decimal:
    return Decimal(repr(x)).quantize(Decimal(1).scaleb(-digits))


def parallelogram(angle: float, w: float, h: float, digits: int, origin=(0.0, 0.0)) -> list[Decimal]:
    """A w x h rectangle rotated by ``angle``, coordinates rounded to ``digits``
    decimals, the fourth vertex the exact decimal sum: an exact parallelogram in
    decimal, not in doubles."""
    c, s = math.cos(angle), math.sin(angle)
    p0 = [_rounded(origin[0], digits), _rounded(origin[1], digits)]
    p1 = [_rounded(origin[0] + w * c, digits), _rounded(origin[1] + w * s, digits)]
    p3 = [_rounded(origin[0] - h * s, digits), _rounded(origin[1] + h * c, digits)]
    p2 = [p1[0] + p3[0] - p0[0], p1[1] + p3[1] - p0[1]]
    return [p0, p1, p2, p3]


def symmetric_polygon(m: int, angle: float, digits: int, centre=(3.3, 1.7), r: float = 10.0):
    """A regular 2m-gon about ``centre``, ``m`` vertices rounded and the others their
    exact decimal reflections through the centre: opposite sides exactly parallel in
    decimal, not in doubles."""
    c = [_rounded(centre[0], digits), _rounded(centre[1], digits)]
    half = [[_rounded(centre[0] + r * math.cos(angle + k * math.pi / m), digits),
             _rounded(centre[1] + r * math.sin(angle + k * math.pi / m), digits)] for k in range(m)]
    return half + [[2 * c[0] - x, 2 * c[1] - y] for x, y in half]


def regular(n: int, digits: int, r: float = 1.0) -> list[Decimal]:
    return [[_rounded(r * math.cos(2 * math.pi * k / n), digits),
             _rounded(r * math.sin(2 * math.pi * k / n), digits)] for k in range(n)]


def floats(dec) -> list[list[float]]:
    return [[float(x), float(y)] for x, y in dec]


def scaled_integers(dec, digits: int) -> list[list[float]]:
    """The decimal part times 10^digits: integers, exact as doubles (the exact decimal
    part, scaled)."""
    k = Decimal(10) ** digits
    out = [[float(int(x * k)), float(int(y * k))] for x, y in dec]
    assert all(abs(v) < 2**53 for p in out for v in p)
    return out


NEAR_SYMMETRIC = {
    # The issue's example: 40 x 20, 0.5 rad, 4 decimals.
    "rect-0.5": floats(parallelogram(0.5, 40, 20, 4)),
    "rect-1.1": floats(parallelogram(1.1, 35, 12, 3, origin=(5.25, -2.5))),
    "square-0.7": floats(parallelogram(0.7, 10, 10, 4, origin=(1.0, 2.0))),
    "hexagon-12": floats(regular(6, 12)),
    "octagon-6": floats(regular(8, 6, r=25.0)),
    "hexagon-sym": floats(symmetric_polygon(3, 0.37, 4)),
    "comb-5": [list(map(float, p)) for p in comb(5)],
}


def archive_parts(limit: int = 6, max_vertices: int = 40) -> dict:
    if not ref_polygons.ARCHIVE_PRESENT:
        return {}
    out = {}
    for path in ref_polygons.archive_paths():
        try:
            V = ref_polygons.archive_outer(path)
        except Exception:
            continue
        if 4 <= len(V) <= max_vertices:
            out[f"archive:{path.stem}"] = V
        if len(out) >= limit:
            break
    return out


def _fingers(row) -> list[str]:
    out = []
    for j in range(int(row["fingers"])):
        i = int(row["features"][j])
        out.append(f"v{i}" if row["is_vertex"][j] else f"e{i}:{float(row['t'][j])!r}")
    return out


def _spread(rows, k: int):
    """At most k rows, spread over the array."""
    if len(rows) <= k:
        return list(rows)
    step = len(rows) / k
    return [rows[int(i * step)] for i in range(k)]


#: The near-symmetric parts and (beside the clone) a few archive parts.
ALL_PARTS = {**NEAR_SYMMETRIC, **archive_parts()}


# ----------------------------------------------------------------------------- witnesses

def test_archive_parts_are_among_the_parts():
    if not ref_polygons.ARCHIVE_PRESENT:
        pytest.skip(ref_polygons.ARCHIVE_MISSING)
    assert any(name.startswith("archive:") for name in ALL_PARTS)


@pytest.mark.parametrize("name", list(ALL_PARTS))
def test_form_witnesses_keep_three_quarters_of_the_region_margin(name):
    V = ALL_PARTS[name]
    part = Polygon(V)
    rows = part.enumerate("form")
    if len(rows) > 400:
        rows = rows[np.linspace(0, len(rows) - 1, 400).astype(int)]
    assert len(rows)
    boxes = 0
    by_reference = set(_spread(list(range(len(rows))), 40))
    for i, row in enumerate(rows):
        names = Polygon.feature_names(row)
        region = part.region(names)
        assert region is not None
        if region["region"] is None or region["margin"] == 0 or math.isinf(region["margin"]):
            continue  # no box of doubles holds, or vertex fingers only
        boxes += 1
        fingers = _fingers(row)
        got = part.check(fingers)
        assert got.form_closure
        want = 0.75 * region["margin"]
        assert got.margin >= want * (1 - 1e-9), (name, names, got.margin, region["margin"])
        if i not in by_reference:
            continue
        # Independently: the box of half-width 3/4 of the region's margin about the
        # witness holds (exact LPs at its corners).
        placed = [(f, None) if f.startswith("v") else (f.split(":")[0], float(f.split(":")[1]))
                  for f in fingers]
        below, _ = placement_radius_check(V, placed, want * (1 - 1e-6))
        assert below, (name, names)
    assert boxes >= 1


def _placed(fingers: list[str]):
    """``"e3:0.25"`` / ``"v2"`` as ``(name, Fraction t | None)`` for the references."""
    out = []
    for f in fingers:
        name, _, t = f.partition(":")
        out.append((name, Fraction(t) if t else None))
    return out


FORCE_MUS = (Fraction(1, 4), Fraction(3, 5))
FORCE_PARTS = {k: ALL_PARTS[k] for k in ("rect-0.5", "hexagon-12", "octagon-6", "comb-5")}
FORCE_PARTS.update({k: v for k, v in ALL_PARTS.items() if k.startswith("archive:")})


@pytest.mark.parametrize("mu", FORCE_MUS, ids=str)
@pytest.mark.parametrize("name", list(FORCE_PARTS))
def test_force_witnesses_keep_three_quarters_of_the_force_region_margin(name, mu):
    """Force-closure witnesses are the centres of their combination's most robust
    force-closure box (docs/theory.md, "Witnesses"): the engine's force margin of the
    witness is at least 3/4 of the region's, and, independently, the box of that
    half-width about the witness holds at its two extreme corners and at random
    placements inside (one exact LP of ``reference.enumerate_force`` each)."""
    from reference.enumerate_force import verify_witness
    V = FORCE_PARTS[name]
    part = Polygon(V)
    rows = part.enumerate("force", mu=mu)
    assert len(rows)
    rows = _spread(list(rows), 60)
    lengths = part.edge_lengths
    rng = random.Random(hash((name, mu)) & 0xFFFF)
    boxes = 0
    for i, row in enumerate(rows):
        names = Polygon.feature_names(row)
        region = part.region(names, mu=mu)
        assert region is not None, (name, names)
        if region["region"] is None or region["margin"] == 0 or math.isinf(region["margin"]):
            continue
        boxes += 1
        fingers = _fingers(row)
        got = part.check(fingers, mu=mu)
        assert got.force_closure
        want = 0.75 * region["margin"]
        assert got.force_margin >= want * (1 - 1e-9), (name, names, got.force_margin, region["margin"])
        if i % 4:
            continue
        # The box of half-width `want` about the witness, in t per edge (shrunk by a
        # relative 1e-6 for the rounding of the lengths).
        placed = _placed(fingers)
        half = {}
        for nm, t in placed:
            if t is not None:
                half[nm] = Fraction(want * (1 - 1e-6) / float(lengths[int(nm[1:])]))
        def at(pick):
            return [(nm, t if t is None else t + pick(half[nm])) for nm, t in placed]
        corners = [at(lambda h: -h), at(lambda h: h)]
        inside = [at(lambda h: h * Fraction(rng.randint(-1000, 1000), 1000)) for _ in range(2)]
        for placement in corners + inside:
            assert verify_witness(V, placement, mu), (name, names, placement)
    assert boxes >= 1, name


@pytest.mark.parametrize("name", ["rect-0.5", "octagon-6", "comb-5"])
def test_force_region_holds_iff_its_two_extreme_corners_hold(name):
    """The box test under friction against the reference LP at the corners: for random
    boxes of the part's force-closure combinations, ``region_holds(..., mu=)`` says yes
    exactly when both extreme corners (every finger at its interval's low end, every
    finger at its high end) are in force closure, and a box that holds holds at random
    placements inside."""
    from reference.enumerate_force import verify_witness
    mu = Fraction(1, 3)
    V = ALL_PARTS[name]
    part = Polygon(V)
    rows = _spread(list(part.enumerate("force", mu=mu)), 25)
    rng = random.Random(7)
    seen = {True: 0, False: 0}
    for row in rows:
        names = Polygon.feature_names(row)
        for _ in range(4):
            ivs, lo, hi = [], [], []
            for nm in names:
                if nm.startswith("v"):
                    ivs.append(None)
                    lo.append((nm, None))
                    hi.append((nm, None))
                    continue
                # Exact doubles, so the engine and the reference see the same box.
                a, b = sorted(Fraction(rng.randint(1, 999) / 1000) for _ in range(2))
                ivs.append((float(a), float(b)))
                lo.append((nm, a))
                hi.append((nm, b))
            holds = part.region_holds(names, ivs, mu=mu)
            assert holds == (verify_witness(V, lo, mu) and verify_witness(V, hi, mu)), (name, names, ivs)
            seen[holds] += 1
            if holds:
                mid = [(nm, t if t is None else (t + u) / 2) for (nm, t), (_, u) in zip(lo, hi)]
                assert verify_witness(V, mid, mu)
    assert seen[True] and seen[False], seen


def test_the_issues_rectangle_gets_usable_witnesses():
    """The issue's report: e0 e1 e2 e3 had every finger at t = 0.5 (margin 1.2e-5)."""
    part = Polygon(NEAR_SYMMETRIC["rect-0.5"])
    row = next(r for r in part.enumerate("form") if Polygon.feature_names(r) == ["e0", "e1", "e2", "e3"])
    got = part.check(_fingers(row))
    assert got.margin > 2.0
    assert not all(t == 0.5 for t in row["t"])
    # Short decimals: the record prints at most three digits after the point.
    assert all(len(repr(float(t)).split(".")[1]) <= 3 for t in row["t"])


def test_the_hexagon_with_twelve_digits_gets_witnesses_of_its_region():
    part = Polygon(NEAR_SYMMETRIC["hexagon-12"])
    four = [r for r in part.enumerate("form") if int(r["fingers"]) == 4
            and len(set(Polygon.feature_names(r))) == 4]
    assert four
    for row in four:
        region = part.region(Polygon.feature_names(row))
        assert part.check(_fingers(row)).margin >= 0.75 * region["margin"] * (1 - 1e-9)
        assert region["margin"] > 0.05


def _records(part, tmp_path, **kw) -> list[dict]:
    path = tmp_path / "r.jsonl"
    part.write_grasps(path, **kw)
    # parse_float keeps every number as the text the record prints.
    return [json.loads(line, parse_float=str) for line in path.read_text().splitlines()]


def _printed(rec, exact: bool = False) -> list[str]:
    out = []
    for w in rec["witness"]:
        if "t" not in w:
            out.append(w["feature"])
        else:
            out.append(f"{w['feature']}:{w['t_exact'] if exact and 't_exact' in w else w['t']}")
    return out


@pytest.mark.parametrize("name", list(ALL_PARTS))
def test_printed_witnesses_hold_as_printed(name, tmp_path):
    part = Polygon(ALL_PARTS[name])
    form = _records(part, tmp_path)
    assert form
    for rec in _spread(form, 60) + [r for r in form if any("t_exact" in w for w in r["witness"])]:
        if any("t_exact" in w for w in rec["witness"]):
            # No placement of doubles holds (every one that does sits within rounding of
            # a degenerate one): the record says so with a zero quality, and its exact
            # placement holds.
            assert float(rec["quality"]) < 1e-12, (name, rec)
            assert part.check(_printed(rec, exact=True)).form_closure, (name, rec)
            continue
        assert part.check(_printed(rec)).form_closure, (name, rec)
        assert float(rec["quality"]) >= 0
    for rec in _spread(_records(part, tmp_path, kind="force", mu="1/2"), 40):
        got = part.check(_printed(rec), mu=Fraction(1, 2))
        assert got.force_closure, (name, rec)
    for rec in _spread(_records(part, tmp_path, kind="second-order"), 20):
        assert part.check(_printed(rec, exact=True)).second_order, (name, rec)


# ----------------------------------------------------------------------------- quality

def _quality_parts() -> dict:
    parts = dict(NEAR_SYMMETRIC)
    for seed in range(40):
        parts[f"star-{seed}"] = ref_polygons.polygon(lambda r: ref_polygons.star(r, n=r.randint(5, 12)), seed)
    for seed in range(6):
        parts[f"polyomino-{seed}"] = ref_polygons.polygon(ref_polygons.polyomino, seed)
    parts.update(archive_parts(limit=4))
    return parts


QUALITY_PARTS = _quality_parts()


def _ref_fingers(fingers: list[str]):
    out = []
    for f in fingers:
        if f.startswith("v"):
            out.append(("v", int(f[1:]), None))
        else:
            e, t = f.split(":")
            out.append(("e", int(e[1:]), Fraction(float(t)) if "/" not in t else Fraction(t)))
    return out


def test_quality_parts_are_many():
    assert len(QUALITY_PARTS) >= 50


@pytest.mark.parametrize("name", list(QUALITY_PARTS))
def test_quality_agrees_with_an_independent_hull(name):
    V = QUALITY_PARTS[name]
    part = Polygon(V)
    rng = random.Random(name)
    checked = 0
    for kind, mu in (("form", None), ("force", Fraction(1, 2)), ("force", Fraction(3, 10))):
        rows = part.enumerate(kind, mu=mu)
        for row in _spread(rows, 8):
            fingers = _fingers(row)
            want = ref_quality.quality(V, _ref_fingers(fingers), mu or 0)
            assert abs(row["quality"] - want) <= 1e-9, (name, kind, fingers, row["quality"], want)
            checked += 1
    # Random placements, in closure or not: positive exactly for closure (up to the
    # rounding floor), and equal to the reference.
    for _ in range(12):
        fingers = [f"e{rng.randrange(len(V))}:{rng.random():.6f}" for _ in range(rng.randint(3, 5))]
        if any(float(f.split(":")[1]) <= 0 for f in fingers):
            continue
        got = part.check(fingers, mu=Fraction(1, 2))
        want = ref_quality.quality(V, _ref_fingers(fingers))
        assert abs(got.quality - want) <= 1e-9, (name, fingers)
        assert got.quality > 0 or not got.form_closure or want < 1e-12
        assert got.quality == 0 or got.form_closure
        want_f = ref_quality.quality(V, _ref_fingers(fingers), Fraction(1, 2))
        assert abs(got.force_quality - want_f) <= 1e-9, (name, fingers)
        assert got.force_quality == 0 or got.force_closure
    assert checked


def _combinations(part) -> dict[tuple, float]:
    rows = part.enumerate("form")
    return {tuple(Polygon.feature_names(r)): float(r["quality"]) for r in rows}


ROUNDED = {
    "rect-0.5": (parallelogram(0.5, 40, 20, 4), 4),
    "rect-1.1": (parallelogram(1.1, 35, 12, 3, origin=(5.25, -2.5)), 3),
    "rect-2.3": (parallelogram(2.3, 7, 3, 5, origin=(0.1, 0.2)), 5),
    "square-0.7": (parallelogram(0.7, 10, 10, 4, origin=(1.0, 2.0)), 4),
    "hexagon-sym": (symmetric_polygon(3, 0.37, 4), 4),
    "octagon-sym": (symmetric_polygon(4, 0.11, 3, centre=(-7.1, 2.9), r=4.0), 3),
}


@pytest.mark.parametrize("name", list(ROUNDED))
def test_grasps_that_exist_only_through_rounding_have_a_tiny_quality(name):
    dec, digits = ROUNDED[name]
    as_doubles = _combinations(Polygon(floats(dec)))
    exact = set(_combinations(Polygon(scaled_integers(dec, digits))))
    best = max(as_doubles.values())
    assert best > 0.01
    rounding_only = set(as_doubles) - exact
    for c in rounding_only:
        assert as_doubles[c] < 1e-4 * best, (name, c, as_doubles[c], best)
    for c in set(as_doubles) & exact:
        assert as_doubles[c] >= 1e-4 * best, (name, c, as_doubles[c], best)



def test_the_issues_parallelogram_has_grasps_only_through_rounding():
    dec, digits = ROUNDED["rect-0.5"]
    as_doubles = _combinations(Polygon(floats(dec)))
    exact = set(_combinations(Polygon(scaled_integers(dec, digits))))
    assert {("e0", "e0", "e1", "e2"), ("e1", "e1", "e2", "e3")} <= set(as_doubles) - exact


def test_check_reports_the_force_margin_of_the_records_witness(tmp_path):
    """``check --mu M --json`` gives ``force_margin`` (null unless in force closure): for
    the bracket's force-closure records it is at least 3/4 of the combination's force
    region, in the file's unit; the text output shows it on the force-closure line."""
    from pathlib import Path
    from test_cli import finger_args, run_cli
    bracket = Path(__file__).resolve().parents[1] / "examples" / "bracket.json"
    part = Polygon.from_file(bracket)
    recs = _spread(_records(part, tmp_path, kind="force", mu="0.3"), 5)
    assert recs
    for rec in recs:
        got = json.loads(run_cli("check", str(bracket), *finger_args(_printed(rec)), "--mu", "0.3", "--json").stdout)
        assert got["force_closure"] is True
        region = part.region(rec["features"], mu="0.3")
        assert got["force_margin"] >= 0.75 * region["margin"] * (1 - 1e-9) > 0
    text = run_cli("check", str(bracket), "--finger", "e5:0.5", "--finger", "e8:0.5", "--mu", "0.3").stdout
    assert "force closure: no  (mu = 0.3)" in text
    held = run_cli("check", str(bracket), *finger_args(_printed(recs[0])), "--mu", "0.3").stdout
    assert "force closure: yes  (mu = 0.3, margin " in held
