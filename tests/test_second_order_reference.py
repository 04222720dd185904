"""The second-order enumerator ``Polygon.enumerate("second-order")`` against the
brute-force reference ``reference/enumerate_second_order.py``, and its properties.

* Every type, every part of at most ``ALL_MAX_N`` edges: set equality per combination
  type ("1v+1e", "2v", "3e", "1v+2e", "1v+2e(1x2)", "2v+1e", "3v": every minimal
  multiset of two or three fingers held by concurrent normals, a pinch or form closure)
  with ``SecondOrderReference.minimal_all``; the row's ``via`` is one of the reference's
  ways (or form closure, which the witness check then confirms), and form closure when
  that is the reference's only way.
* The thesis types on every part (up to ``MAX_N`` edges): set equality of "3e" (Lemma
  6.1) and "1v+1e" (Lemma 6.5) with the lemma reference.
* The population: the shared one of ``reference/polygons.py`` (random and adversarial
  parts, the archive parts of at most ``MAX_N`` edges) plus extra random stars, integer
  stars, saw combs, triangles, regular polygons, slits, parallel-edge families,
  collinear runs, rectilinear parts (polyominoes, histograms, square combs, L, T, U, H,
  E, plus and staircase shapes: pinches are common there), 1e9 offsets, 1e-9 scales and
  clockwise copies, the hand parts of the self-test, and the generated adversarial parts
  (``adversarial_population``: random non-star-shaped polygons, spirals, rotated
  rational, many-collinear and near-degenerate parts). The archive is in ``../shared``
  beside the clone (CI), not in a bare clone: the size and variety of the comparison are
  asserted on the parts without it, and that the archive's parts are compared when it
  is there, in a test of their own that skips without it.
* Every row's own witness (the JSONL record's exact ``t_exact``) is second-order
  immobile by the exact check ``Polygon.check``, in form closure when ``via`` says so and
  not in form closure for "3e" and "1v+1e"; so is ``Polygon.witness(...,
  kind="second-order")`` on the parts of at most ``ALL_MAX_N`` edges. The row fields
  agree with the record and with the witness: for concurrent normals every finger has a
  line of force through ``meet`` (a pair's meet is its vertex, exactly), the radius is
  the distance to the nearest slab line, the area is the exact area of the slab region;
  for a pinch or form closure meet, area and radius are NaN (null in the record); the
  clearance is the smallest distance of an edge finger from an end of its edge, NaN
  (null) without edge fingers.
* CSU: every polygon without (exactly) parallel edges has an edge triple.
* Counts and feature sets are invariant under exact rigid motions, mirroring, cyclic
  re-indexing and reversal of the vertex list, and power-of-two scaling.
* ``count`` agrees with ``enumerate``, and the brute-force engine loop with both.
* ``include_redundant`` is refused for second order (``InvalidGraspError``, CLI exit 2).
* The CLI: JSONL records (``via``, null fields), CSV header and empty fields,
  ``--count``, ``check`` of the records' exact witnesses, and the usage errors of
  ``--mu``, ``--max-fingers 4`` and ``--include-redundant``.

The reference and engine results are cached for the session (``reference_result``,
``reference_all``, ``engine_result``, ``engine_records``).
"""

from __future__ import annotations

import csv
import functools
import io
import itertools
import json
import math
import random
import subprocess
import sys
import tempfile
from collections import Counter
from fractions import Fraction
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from immobilize import InvalidGraspError, Polygon  # noqa: E402

from reference.enumerate_second_order import (  # noqa: E402
    ALL_TYPES,
    CONCURRENT,
    FORM_CLOSURE,
    PINCH,
    TYPES,
    SecondOrderReference,
    canonical,
    combination_type,
)
from test_second_order_reference_selftest import CROSS_NOTCHES, HAND_PARTS  # noqa: E402
from reference.polygons import (  # noqa: E402
    ARCHIVE_MISSING,
    ARCHIVE_PRESENT,
    adversarial_population,
    archive_outer,
    archive_paths,
    collinear_run,
    comb,
    from_archive,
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

ROOT = Path(__file__).resolve().parent.parent
CLI = [sys.executable, "-m", "immobilize.cli"]
MAX_N = 64  # the reference is cubic in pure Python: larger archive parts are skipped
ALL_MAX_N = 30  # every type: the reference decides every multiset of three fingers
MIN_COMPARED = 100
MIN_NONEMPTY = 40
VIAS = (CONCURRENT, PINCH, FORM_CLOSURE)

# Rectilinear shapes by hand (counter-clockwise; each also clockwise, below).
RECTILINEAR_SHAPES = {
    "L": [(0, 0), (3, 0), (3, 1), (1, 1), (1, 3), (0, 3)],
    "T": [(0, 2), (1, 2), (1, 0), (2, 0), (2, 2), (3, 2), (3, 3), (0, 3)],
    "U": [(0, 0), (5, 0), (5, 3), (4, 3), (4, 1), (1, 1), (1, 3), (0, 3)],
    "H": [(0, 0), (1, 0), (1, 1), (2, 1), (2, 0), (3, 0), (3, 3), (2, 3), (2, 2), (1, 2),
          (1, 3), (0, 3)],
    "E": [(0, 0), (3, 0), (3, 1), (1, 1), (1, 2), (3, 2), (3, 3), (1, 3), (1, 4), (3, 4),
          (3, 5), (0, 5)],
    "plus": [(1, 0), (2, 0), (2, 1), (3, 1), (3, 2), (2, 2), (2, 3), (1, 3), (1, 2), (0, 2),
             (0, 1), (1, 1)],
    "stairs": [(0, 0), (4, 0), (4, 1), (3, 1), (3, 2), (2, 2), (2, 3), (1, 3), (1, 4), (0, 4)],
    "S": [(0, 0), (2, 0), (2, 1), (3, 1), (3, 3), (1, 3), (1, 2), (0, 2)],
    "L-thin": [(0.0, 0.0), (5.0, 0.0), (5.0, 0.25), (0.25, 0.25), (0.25, 4.0), (0.0, 4.0)],
    "slot-deep": [(0.0, 0.0), (3.0, 0.0), (3.0, 6.0), (2.0, 6.0), (2.0, 0.5), (1.0, 0.5),
                  (1.0, 6.0), (0.0, 6.0)],
}


# ------------------------------------------------------------------------------------
# the population and the session cache
# ------------------------------------------------------------------------------------

def _extra_parts():
    rng = random.Random(0x50D)
    out = []

    def add(name, P):
        out.append((name, P))

    for k in range(12):
        P = polygon(lambda r: star(r, n=r.randint(5, 30)), rng.randrange(2 ** 32))
        add(f"x-star-{k}", P[::-1] if k % 3 == 1 else P)
    for k in range(8):
        P = polygon(lambda r: star_int(r, n=r.randint(4, 16)), rng.randrange(2 ** 32))
        add(f"x-star-int-{k}", P[::-1] if k % 3 == 1 else P)
    for k in range(6):
        P = polygon(lambda r: comb(r, teeth=r.randint(2, 8), saw=True), rng.randrange(2 ** 32))
        add(f"x-saw-{k}", P[::-1] if k % 2 else P)
    for k in range(6):
        P = polygon(triangle, rng.randrange(2 ** 32))
        add(f"x-triangle-{k}", P[::-1] if k % 2 else P)
    for n in (5, 7, 9, 10, 11):
        add(f"x-regular-{n}", regular(n, r=3.0, phase=0.1 * n))
    add("x-regular-7-cw", regular(7)[::-1])
    for k in range(3):
        add(f"x-slit-{k}", polygon(slit, rng.randrange(2 ** 32)))
    for k in range(6):
        P = polygon(parallel, rng.randrange(2 ** 32))
        add(f"x-parallel-{k}", P[::-1] if k % 2 else P)
    for k in range(4):
        add(f"x-collinear-{k}", polygon(collinear_run, rng.randrange(2 ** 32)))
    for k in range(3):
        base = polygon(lambda r: star(r, n=r.randint(5, 14)), rng.randrange(2 ** 32))
        add(f"x-offset-1e9-{k}", translate(base, 1e9 + 0.5, -(1e9 + 0.5)))
        add(f"x-scale-1e-9-{k}", scale(base, 1e-9))
        add(f"x-star-cw-{k}", base[::-1])
    # rectilinear parts, where pinches are common (small enough for the every-type
    # reference: at most ALL_MAX_N edges)
    rect = random.Random(0x2EC7)
    gens = [("polyomino", lambda r: polyomino(r, cells=r.randint(3, 12))),
            ("polyomino_unit", lambda r: polyomino_unit(r, cells=r.randint(3, 10))),
            ("histogram", lambda r: histogram(r, k=r.randint(2, 6))),
            ("comb-square", lambda r: comb(r, teeth=r.randint(2, 6), saw=False))]
    for k in range(24):
        label, gen = gens[k % len(gens)]
        P = polygon(gen, rect.randrange(2 ** 32))
        add(f"x-rect-{label}-{k}", P[::-1] if k % 3 == 1 else P)
    for label, P in RECTILINEAR_SHAPES.items():
        P = [(float(x), float(y)) for x, y in P]
        add(f"x-shape-{label}", P)
        add(f"x-shape-{label}-cw", P[::-1])
    for label in ("L", "U", "H"):
        P = [(float(x), float(y)) for x, y in RECTILINEAR_SHAPES[label]]
        add(f"x-shape-{label}-offset-1e9", translate(P, 1e9 + 0.5, -(1e9 + 0.5)))
        add(f"x-shape-{label}-scale-1e-9", scale(P, 1e-9))
        add(f"x-shape-{label}-turned", [(-y * 0.75, x * 0.75) for x, y in P])
    return out


@functools.lru_cache(maxsize=None)
def _population_tuple():
    pop = [(name, P) for name, P in population() if len(P) <= MAX_N]
    pop += [(name, P) for name, P in _extra_parts() if len(P) <= MAX_N and is_simple(P)]
    # the hand-made parts of the self-test (touching slabs, concurrent lines), also
    # clockwise and turned a quarter
    for name, P in HAND_PARTS:
        pop += [(name, P), (f"{name}-cw", P[::-1]), (f"{name}-turned", [(-y, x) for x, y in P])]
    # last, so that the parts above keep their places (and the slices of NAMES theirs)
    pop += [(name, P) for name, P in adversarial_population() if len(P) <= MAX_N]
    names = [name for name, _ in pop]
    assert len(set(names)) == len(names), Counter(names).most_common(3)
    return tuple((name, tuple(P)) for name, P in pop)


POPULATION = [(name, list(P)) for name, P in _population_tuple()]
NAMES = [name for name, _ in POPULATION]
PARTS = dict(POPULATION)
# the parts without the archive's: what a bare clone compares
GENERATED = [name for name in NAMES if not from_archive(name)]


ALL_NAMES = [name for name in NAMES if len(PARTS[name]) <= ALL_MAX_N]
ALL_SET = set(ALL_NAMES)
ALL_GENERATED = [name for name in ALL_NAMES if not from_archive(name)]


@functools.lru_cache(maxsize=None)
def reference_result(name):
    return SecondOrderReference(PARTS[name]).result()


@functools.lru_cache(maxsize=None)
def reference_all(name):
    """{canonical multiset: frozenset of ways} of every minimal combination."""
    return SecondOrderReference(PARTS[name]).minimal_all()


def reference_all_sets(name):
    out = {t: set() for t in ALL_TYPES}
    for ms in reference_all(name):
        out[combination_type(ms)].add(ms)
    return out


def _is_rectilinear(P) -> bool:
    n = len(P)
    return all(P[i][0] == P[(i + 1) % n][0] or P[i][1] == P[(i + 1) % n][1] for i in range(n))


# ------------------------------------------------------------------------------------
# reading the engine's answer
# ------------------------------------------------------------------------------------

def _engine_sets(rows, label=""):
    """{type: set of canonical name tuples} of an enumerate array, checking its rows.

    Always has every key of ``ALL_TYPES``; a type outside it fails."""
    out = {t: set() for t in ALL_TYPES}
    for row in rows:
        names = Polygon.feature_names(row)
        ms = tuple(names)
        assert ms == canonical(names), f"{label}: not in canonical order: {names}"
        assert int(row["fingers"]) == len(ms) in (2, 3), (label, names)
        assert not bool(row["redundant"]), (label, names)
        assert str(row["via"]) in VIAS, (label, names, row["via"])
        kind = combination_type(ms)
        assert kind in ALL_TYPES, (label, names, kind)
        if kind == "3e":
            assert len(set(ms)) == 3, (label, names)
        assert ms not in out[kind], f"{label}: listed twice: {names}"
        out[kind].add(ms)
    return out


def _engine(P, **kw):
    part = Polygon(P)
    rows = part.enumerate("second-order", **kw)
    return part, rows, _engine_sets(rows)


@functools.lru_cache(maxsize=None)
def engine_result(name):
    """``_engine`` of a population part, cached for the session."""
    part, rows, sets = _engine(PARTS[name])
    rows.flags.writeable = False
    return part, rows, sets


def _counts(sets):
    return {k: len(v) for k, v in sets.items() if v}


def _diff(label, want, got, types=TYPES):
    for kind in types:
        missing = sorted(want[kind] - got[kind])
        extra = sorted(got[kind] - want[kind])
        assert not missing and not extra, (
            f"{label} {kind}: missing {len(missing)} {missing[:6]}, "
            f"extra {len(extra)} {extra[:6]}")


# ------------------------------------------------------------------------------------
# against the reference
# ------------------------------------------------------------------------------------

def test_the_comparison_is_large_and_varied():
    """Large and varied without the archive's parts (so in a bare clone too)."""
    assert len(GENERATED) >= MIN_COMPARED, len(GENERATED)
    nonempty = sum(1 for name in GENERATED if any(reference_result(name).values()))
    assert nonempty >= MIN_NONEMPTY, nonempty
    types = Counter()
    for name in GENERATED:
        for kind, s in reference_result(name).items():
            types[kind] += len(s)
    assert types["3e"] > 1000 and types["1v+1e"] > 100, types
    cw = sum(1 for name in GENERATED if not SecondOrderReference(PARTS[name]).ccw)
    with_pairs = sum(1 for name in GENERATED if reference_result(name)["1v+1e"])
    assert cw >= 25 and with_pairs >= 15, (cw, with_pairs)
    families = {"star", "star_int", "comb", "slit", "parallel", "collinear_run",
                "triangle", "offset-1e9", "scale-1e-9", "x-saw", "x-regular", "two_opt",
                "spiral", "rotated_rational", "many_collinear", "near_degenerate"}
    for fam in families:
        assert any(name.startswith(fam) or name.startswith(f"x-{fam}")
                   for name in GENERATED), fam


@pytest.mark.skipif(not ARCHIVE_PRESENT, reason=ARCHIVE_MISSING)
def test_the_archive_parts_are_compared():
    """With the archive beside the clone, each of its simple parts of at most ``MAX_N``
    edges is in the comparison, those of at most ``ALL_MAX_N`` in the every-type one."""
    simple = {f"archive-{path.stem}": len(P) for path in archive_paths()
              for P in [archive_outer(path)] if is_simple(P)}
    want = {name for name, n in simple.items() if n <= MAX_N}
    assert want and {name for name in NAMES if from_archive(name)} == want
    small = {name for name in want if simple[name] <= ALL_MAX_N}
    assert small and {name for name in ALL_NAMES if from_archive(name)} == small


@pytest.mark.parametrize("name", NAMES)
def test_engine_matches_reference(name):
    _, _, got = engine_result(name)
    _diff(name, reference_result(name), got)


def test_the_every_type_comparison_is_large_and_varied():
    """Large and varied without the archive's parts (so in a bare clone too)."""
    assert len(ALL_GENERATED) >= MIN_COMPARED, len(ALL_GENERATED)
    parts_with = Counter()
    rows = Counter()
    ways = Counter()
    for name in ALL_GENERATED:
        sets = reference_all_sets(name)
        for kind, v in sets.items():
            parts_with[kind] += bool(v)
            rows[kind] += len(v)
        for w in reference_all(name).values():
            ways[tuple(sorted(w))] += 1
    # every type in a few parts, with a few hundred rows over all
    assert all(parts_with[k] >= 5 for k in ALL_TYPES), parts_with
    assert all(rows[k] >= 20 for k in ALL_TYPES), rows
    # every way, and each of them as the only one
    for w in ((CONCURRENT,), (PINCH,), (FORM_CLOSURE,)):
        assert ways[w] >= 40, ways
    rect = [nm for nm in ALL_GENERATED if _is_rectilinear(PARTS[nm])]
    rect_pinch = [nm for nm in rect if any(PINCH in w for w in reference_all(nm).values())]
    cw = sum(1 for nm in ALL_GENERATED if not SecondOrderReference(PARTS[nm]).ccw)
    assert len(rect) >= 40 and len(rect_pinch) >= 25 and cw >= 30, (len(rect), len(rect_pinch), cw)
    for fam in ("star", "star_int", "x-saw", "polyomino", "histogram", "comb", "slit", "x-shape",
                "offset-1e9", "scale-1e-9", "x-rect", "parallel", "L-shape", "U-slot",
                "two_opt", "rotated_rational", "near_degenerate"):
        assert any(fam in nm for nm in ALL_GENERATED), fam


@pytest.mark.parametrize("name", ALL_NAMES)
def test_engine_matches_reference_every_type(name):
    """Set equality per type with the every-type reference, and ``via`` among its
    ways: a concurrent or pinch row must be one the reference finds; a form-closure row
    is confirmed by its witness (``test_every_witness_passes_the_exact_check``), and is
    required when form closure is the reference's only way."""
    _, rows, got = engine_result(name)
    want = reference_all(name)
    _diff(name, reference_all_sets(name), got, ALL_TYPES)
    bad = []
    for row in rows:
        ms = tuple(Polygon.feature_names(row))
        via = str(row["via"])
        ways = want[ms]
        if ways == {FORM_CLOSURE}:
            ok = via == FORM_CLOSURE  # neither concurrent normals nor a pinch exist
        else:
            ok = via == FORM_CLOSURE or via in ways
        if combination_type(ms) in TYPES:
            ok = ok and via == CONCURRENT
        if not ok:
            bad.append((ms, via, sorted(ways)))
    assert not bad, f"{name}: {len(bad)} rows with a wrong via, e.g. {bad[:4]}"


# ------------------------------------------------------------------------------------
# witnesses and the row fields
# ------------------------------------------------------------------------------------

def _diameter(P):
    return max(math.dist(p, q) for p, q in itertools.combinations(P, 2))


@functools.lru_cache(maxsize=None)
def engine_records(name):
    """The JSONL records of ``write_grasps`` for a population part, in row order: the
    enumeration's own exact witnesses (``t_exact``), cached for the session."""
    part, rows, _ = engine_result(name)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "grasps.jsonl"
        written = part.write_grasps(path, kind="second-order")
        records = [json.loads(line) for line in path.read_text().splitlines()]
    assert written == len(records) == len(rows), (name, written, len(records), len(rows))
    return records


def _exact_t(w) -> Fraction:
    return Fraction(w["t_exact"]) if "t_exact" in w else Fraction(w["t"])


WITNESS_SAMPLE = 6  # Polygon.witness: rows per type and part (it takes 0.5 ms a call)
FIELD_SAMPLE = 300  # field checks: rows of a larger part (of ALL_NAMES parts: every row)


def _spread(k, total, sample):
    """Is row k of ``total`` among ``sample`` evenly spread ones?"""
    step = max(1, total // sample)
    return k % step == 0


@pytest.mark.parametrize("name", NAMES)
def test_every_witness_passes_the_exact_check(name):
    """Every row's record witness is second-order immobile by ``Polygon.check``; in form
    closure for ``via`` form closure, never for "3e" and "1v+1e" (fewer than four
    wrenches). So is ``Polygon.witness`` for ``WITNESS_SAMPLE`` rows of each type (on the
    parts of at most ``ALL_MAX_N`` edges; for "3e" and "1v+1e" it is exactly the record's
    witness). The row and record fields are consistent with the witness (module
    docstring): on every row of the parts of ``ALL_NAMES``, on ``FIELD_SAMPLE`` evenly
    spread rows of the larger ones."""
    P = PARTS[name]
    part, rows, _ = engine_result(name)
    records = engine_records(name)
    F = [(Fraction(x), Fraction(y)) for x, y in P]
    n = len(P)
    diam = _diameter(P)
    scale_p = max(max(abs(x), abs(y)) for x, y in P)
    bad = []
    concurrent = 0
    witnessed = Counter()
    for k, (row, rec) in enumerate(zip(rows, records)):
        names = Polygon.feature_names(row)
        kind = combination_type(names)
        via = str(row["via"])
        assert rec["features"] == names and rec["via"] == via, (name, rec, names, via)
        assert [w["feature"] for w in rec["witness"]] == names, (name, rec)
        fingers = _record_fingers(rec)
        res = part.check(fingers)
        if not res.second_order or (via == FORM_CLOSURE and not res.form_closure) or (
                kind in TYPES and res.form_closure):
            bad.append(("record", names, via, fingers, res))
            continue
        if name not in ALL_SET and not _spread(k, len(rows), FIELD_SAMPLE):
            continue
        if name in ALL_SET and witnessed[kind, via] < WITNESS_SAMPLE:
            witnessed[kind, via] += 1
            w = part.witness(names, kind="second-order")
            assert w is not None and [f.feature for f in w] == names, (name, names, w)
            res_w = part.check(w)
            if not res_w.second_order or (kind in TYPES and res_w.form_closure):
                bad.append(("witness", names, via, [str(f) for f in w], res_w))
                continue
            if kind in TYPES:  # there the record's witness is Polygon.witness, exactly
                for wr, f in zip(rec["witness"], w):
                    if f.t is not None:
                        assert _exact_t(wr) == Fraction(f.t), (name, names, wr, f)
        # the exact t of the record against the row's t; the clearance
        edge_ts = []
        for j, wr in enumerate(rec["witness"]):
            if names[j][0] == "v":
                assert "t" not in wr and bool(row["is_vertex"][j]) and math.isnan(row["t"][j])
                continue
            t = _exact_t(wr)
            assert 0 < t < 1, (name, names, t)
            if not bool(row["t_rounded"]):
                assert Fraction(float(row["t"][j])) == t, (name, names, row["t"][j], t)
            else:
                assert abs(float(row["t"][j]) - float(t)) <= 1e-12, (name, names)
            edge_ts.append((int(names[j][1:]), t))
        clearance = float(row["clearance"])
        if edge_ts:
            want = min(float(min(t, 1 - t)) * math.dist(P[e], P[(e + 1) % n]) for e, t in edge_ts)
            assert clearance > 0 and math.isclose(clearance, want, rel_tol=1e-9,
                                                  abs_tol=1e-12 * diam), (name, names, clearance, want)
            assert rec["clearance"] == clearance, (name, rec, clearance)
        else:
            assert math.isnan(clearance) and rec["clearance"] is None, (name, rec, clearance)
        meet = (float(row["meet"][0]), float(row["meet"][1]))
        area, radius = float(row["region_area"]), float(row["region_radius"])
        if via != CONCURRENT:
            assert all(math.isnan(x) for x in meet + (area, radius)), (name, names, via, meet)
            assert rec["meet"] is None and rec["meet_region"] is None, (name, rec)
            continue
        # concurrent normals: every finger has a line of force through meet (in a minimal
        # combination every finger takes part in the concurrent triple)
        concurrent += 1
        assert math.isfinite(meet[0]) and math.isfinite(meet[1]), (name, names)
        assert rec["meet"] == list(meet), (name, rec, meet)
        assert rec["meet_region"] == {"area": area, "radius": radius}, (name, rec)
        assert area >= 0 and radius >= 0, (name, names, area, radius)
        # Not asserted: meet within the bounding box grown by the diameter. The engine
        # takes the meeting point of largest clearance, for a triangle the circumcentre
        # (every finger at t = 1/2), which for obtuse triangles lies far outside: for
        # (0,0), (1,0), (-3,1/2) at y = 18.46, for the sliver (0,0), (1,0), (1/2,2^-30)
        # at y = -2^27. It is still the right point: the normal of every edge finger
        # passes through it (checked below), which pins it down exactly.
        tol = 1e-9 * diam + 8 * math.ulp(max(scale_p, abs(meet[0]), abs(meet[1])))
        mx, my = Fraction(meet[0]), Fraction(meet[1])
        for f, wr in zip(names, rec["witness"]):
            i = int(f[1:])
            if f[0] == "v":
                # the distance from meet to the nearer of the vertex's two normal lines
                dists = []
                for e in ((i - 1) % n, i):
                    (ax, ay), (bx, by) = F[e], F[(e + 1) % n]
                    dx, dy = bx - ax, by - ay  # the normal line through v is along (-dy, dx)
                    vx, vy = F[i]
                    along = (mx - vx) * dx + (my - vy) * dy  # component across the line
                    dists.append(abs(float(along)) / math.hypot(float(dx), float(dy)))
                assert min(dists) <= tol, (name, names, meet, P[i], dists)
                continue
            (ax, ay), (bx, by) = F[i], F[(i + 1) % n]
            dx, dy = bx - ax, by - ay
            length = math.hypot(float(dx), float(dy))
            proj = ((mx - ax) * dx + (my - ay) * dy) / (dx * dx + dy * dy)
            t = _exact_t(wr)
            assert abs(float(proj - t)) * length <= tol, (name, names, float(proj), float(t))
    assert not bad, f"{name}: {len(bad)} witnesses fail the exact check, e.g. {bad[:3]}"
    if name in ALL_SET:
        assert concurrent >= sum(len(reference_result(name)[k]) for k in TYPES), name


# ------------------------------------------------------------------------------------
# the region of meeting points
# ------------------------------------------------------------------------------------
#
# For a triple the possible meeting points are the common region of the three open
# slabs (every point of it is the meeting point of a witness: the feet of its
# perpendiculars; ``test_concurrent_placements_agree_with_the_exact_check`` in the
# self-test), an open convex polygon. The largest disc around ``meet`` inside it has as
# radius the distance from ``meet`` to the nearest of the six slab lines, which is the
# distance of the nearest foot from an end of its edge: the clearance. For a pair the
# region is the vertex alone (area and radius 0).

def _slab_rows(P, edges):
    F = [(Fraction(x), Fraction(y)) for x, y in P]
    n = len(F)
    rows = []
    for e in edges:
        a, b = F[e], F[(e + 1) % n]
        d = (b[0] - a[0], b[1] - a[1])
        rows.append((-d[0], -d[1], -(a[0] * d[0] + a[1] * d[1]), d))
        rows.append((d[0], d[1], b[0] * d[0] + b[1] * d[1], d))
    return rows


def _exact_region_area(P, edges) -> Fraction:
    """Exact area of the closed common region of the slabs: the convex hull of the
    intersections of two slab lines that satisfy every slab inequality (with <=)."""
    rows = _slab_rows(P, edges)
    corners = set()
    for (a1, b1, c1, _), (a2, b2, c2, _) in itertools.combinations(rows, 2):
        det = a1 * b2 - a2 * b1
        if det:
            p = ((c1 * b2 - c2 * b1) / det, (a1 * c2 - a2 * c1) / det)
            if all(a * p[0] + b * p[1] <= c for a, b, c, _ in rows):
                corners.add(p)
    pts = sorted(corners)
    if len(pts) < 3:
        return Fraction(0)

    def turn(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    hull = []
    for seq in (pts, pts[::-1]):  # monotone chain, exact
        chain = []
        for p in seq:
            while len(chain) >= 2 and turn(chain[-2], chain[-1], p) <= 0:
                chain.pop()
            chain.append(p)
        hull += chain[:-1]
    m = len(hull)
    return sum(hull[i][0] * hull[(i + 1) % m][1] - hull[i][1] * hull[(i + 1) % m][0]
               for i in range(m)) / 2


def _radius_at(P, edges, meet) -> float:
    """Distance from the (exact value of the double) meet point to the nearest slab line."""
    m = (Fraction(meet[0]), Fraction(meet[1]))
    best = min((c - a * m[0] - b * m[1]) ** 2 / (d[0] ** 2 + d[1] ** 2)
               for a, b, c, d in _slab_rows(P, edges))
    return math.sqrt(best)


def _region_rows(max_rows_per_part=40):
    """(name, P, names, row) for every pair and for at most ``max_rows_per_part`` triples
    of each part (evenly spread)."""
    out = []
    for name in NAMES:
        P = PARTS[name]
        rows = engine_result(name)[1]
        kinds = [combination_type(Polygon.feature_names(r)) for r in rows]
        triples = [r for r, k in zip(rows, kinds) if k == "3e"]
        pairs = [r for r, k in zip(rows, kinds) if k == "1v+1e"]
        step = max(1, len(triples) // max(1, max_rows_per_part))
        for r in (list(triples[::step]) if max_rows_per_part else []) + pairs:
            out.append((name, P, Polygon.feature_names(r), r))
    return out


def test_pair_meet_is_the_vertex_exactly():
    """The normals of a vertex-edge pair meet at the vertex, a double: ``meet`` is that
    double, not a rounding of it. (The engine build of 2026-12-13 13:16 reports some
    pair meets one ulp off, e.g. star-33 (e11, v3): meet x -0.05775510527459107 for the
    vertex's -0.05775510527459108; the build before gave the vertex exactly.)"""
    bad, checked = [], Counter()
    for name, P, names, row in _region_rows(max_rows_per_part=0):
        if len(names) != 2:
            continue
        v = int(names[1][1:])
        meet = (float(row["meet"][0]), float(row["meet"][1]))
        checked["archive" if from_archive(name) else "generated"] += 1
        if meet != tuple(P[v]):
            bad.append((name, names, meet, tuple(P[v])))
    assert checked["generated"] > 200, checked  # without the archive's parts too
    checked = sum(checked.values())
    assert not bad, (f"{len(bad)} of {checked} pairs, parts {sorted({b[0] for b in bad})}, "
                     f"e.g. {bad[:3]}")


def test_region_radius_is_the_distance_to_the_nearest_slab_line():
    """A triple's ``region_radius`` is the distance from ``meet`` to the nearest slab
    line (never 0: the region is open) and equals the row's clearance; a pair's region is
    the vertex (radius and area 0). (Regression guard: an engine build of 2026-12-13
    reported radius 0 at the 1e9 offsets, e.g. offset-1e9-5 triple e0 e4 e6, whose
    meet is 0.2667 from the nearest slab line, and 2.26047e-10 on scale-1e-9-0 triple
    e3 e5 e8 for a true 2.25965e-10.)"""
    bad, checked = [], 0
    for name, P, names, row in _region_rows():
        meet = (float(row["meet"][0]), float(row["meet"][1]))
        radius = float(row["region_radius"])
        checked += 1
        if len(names) == 2:
            if radius != 0 or float(row["region_area"]) != 0:
                bad.append((name, names, "pair region", radius, float(row["region_area"])))
            continue
        edges = [int(f[1:]) for f in names]
        want = _radius_at(P, edges, meet)
        tol = 1e-9 * want + 8 * math.ulp(max(abs(meet[0]), abs(meet[1]), 1.0))
        if not (radius > 0 and abs(radius - want) <= tol
                and math.isclose(radius, float(row["clearance"]), rel_tol=1e-6, abs_tol=tol)):
            bad.append((name, names, radius, want, float(row["clearance"])))
    assert checked > 2000, checked
    assert not bad, (f"{len(bad)} of {checked} rows, parts {sorted({b[0] for b in bad})}, "
                     f"e.g. {bad[:4]}")


def test_region_area_is_the_exact_area_of_the_slab_intersection():
    """KNOWN ENGINE BUG (kept failing on purpose): ``region_area`` is wrong when two
    edges of the triple are nearly parallel and at large offsets. Hand-checkable:
    the float square ``regular(4)`` (vertices (1,0), (6.1e-17,1), (-1,1.2e-16),
    (-1.8e-16,-1)), triple e0 e2 e3: the region is the square of side sqrt 2 where the
    strip of e3 crosses the (nearly identical) strips of e0 and e2, area 2; the engine
    says 2.25. ``regular(8)``, e0 e4 e6: the strips of e0 and e4 nearly coincide and
    cross the strip of e6 at a right angle, area (2 sin 22.5 deg)^2 = 0.5858; the engine
    says 0.625 (e1 e5 e6 and e1 e5 e7: 0.0 for exact 0.8284 and 0.5858). At the 1e9
    offsets it is 0.0 or 64.0 for regions of area 0.002 to 0.2."""
    bad, checked = [], 0
    for name, P, names, row in _region_rows(max_rows_per_part=15):
        if len(names) == 2:
            continue
        area = float(row["region_area"])
        want = float(_exact_region_area(P, [int(f[1:]) for f in names]))
        checked += 1
        if not math.isclose(area, want, rel_tol=1e-6):
            bad.append((name, names, area, want))
    assert checked > 1000, checked
    assert not bad, (f"{len(bad)} of {checked} rows, parts {sorted({b[0] for b in bad})}, "
                     f"e.g. {bad[:4]}")


def test_most_parts_have_rows_to_check():
    rows = sum(len(engine_result(name)[1]) for name in NAMES)
    assert rows > 2000, rows


# ------------------------------------------------------------------------------------
# the CSU theorem
# ------------------------------------------------------------------------------------

def _has_parallel_edges(P) -> bool:
    F = [(Fraction(x), Fraction(y)) for x, y in P]
    n = len(F)
    d = [(F[(i + 1) % n][0] - F[i][0], F[(i + 1) % n][1] - F[i][1]) for i in range(n)]
    return any(a[0] * b[1] - a[1] * b[0] == 0 for a, b in itertools.combinations(d, 2))


def test_every_polygon_without_parallel_edges_has_an_edge_triple():
    rng = random.Random(0xC5)
    candidates = []
    for k in range(60):
        candidates.append(polygon(lambda r: star(r, n=r.randint(3, 40)), rng.randrange(2 ** 32)))
    for k in range(30):
        candidates.append(polygon(lambda r: star_int(r, n=r.randint(3, 16)),
                                  rng.randrange(2 ** 32)))
    for k in range(10):
        candidates.append(polygon(triangle, rng.randrange(2 ** 32)))
    candidates += [regular(n, r=2.0, phase=0.3) for n in (3, 5, 7, 9, 13)]
    candidates += [P for _, P in POPULATION]
    tested = concave = by_reference = 0
    failures = []
    for k, P in enumerate(candidates):
        if k % 3 == 1:
            P = P[::-1]
        if _has_parallel_edges(P):
            continue
        tested += 1
        part = Polygon(P)
        concave += len(part.concave_vertices) > 0
        counts = part.count("second-order")["second-order"]
        if not counts.get("3e"):
            failures.append(("engine", P))
        if len(P) <= 24:  # the theorem holds for the reference too
            by_reference += 1
            if not SecondOrderReference(P).triples():
                failures.append(("reference", P))
    assert not failures, (f"{len(failures)} parts without parallel edges and without a "
                          f"triple: {failures[:2]}")
    assert tested >= 50 and concave >= 20 and by_reference >= 40, (tested, concave, by_reference)


# ------------------------------------------------------------------------------------
# invariance
# ------------------------------------------------------------------------------------

def _exact_map(P, f):
    """f applied to every vertex, or None when some image coordinate is not exact."""
    out = []
    for x, y in P:
        X, Y, exact = f(x, y)
        if Fraction(X) != exact[0] or Fraction(Y) != exact[1]:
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
    return x, -y, (Fraction(x), -Fraction(y))


def _remap(sets, edge, vertex):
    return {k: {canonical(f"e{edge(int(f[1:]))}" if f[0] == "e" else f"v{vertex(int(f[1:]))}"
                          for f in m) for m in v}
            for k, v in sets.items()}


def _endpoints(P, i):
    n = len(P)
    return {tuple(P[i]), tuple(P[(i + 1) % n])}


INVARIANCE_NAMES = [name for name in NAMES[::3] if len(PARTS[name]) <= 40]


def test_invariance_population_is_large():
    assert len(INVARIANCE_NAMES) >= 30, len(INVARIANCE_NAMES)
    assert sum(1 for nm in INVARIANCE_NAMES if any(reference_result(nm).values())) >= 15


@pytest.mark.parametrize("name", INVARIANCE_NAMES)
def test_invariance_under_exact_motions_and_reindexing(name):
    P = PARTS[name]
    n = len(P)
    base_part, _, base = engine_result(name)
    base_counts = base_part.count("second-order")
    assert base_counts == {"second-order": _counts(base)}
    ident = (lambda i: i)
    cases = []
    for label, f in [("quarter-turn", _quarter_turn), ("mirror-y", _mirror),
                     ("half-turn", lambda x, y: (-x, -y, (-Fraction(x), -Fraction(y)))),
                     ("scale-2^-20", _scale(2.0 ** -20)), ("scale-2^7", _scale(2.0 ** 7)),
                     ("translate", _translate(1024.5, -3.25)),
                     ("translate-small", _translate(0.125, 0.5))]:
        Q = _exact_map(P, f)
        if Q is None:
            assert label.startswith("translate"), (name, label)
            continue
        cases.append((label, Q, ident, ident))
    # reversal: edge i of the reversed list is edge n - 2 - i of P, vertex i is n - 1 - i
    R = P[::-1]
    for i in range(n):
        assert _endpoints(R, i) == _endpoints(P, (n - 2 - i) % n)
        assert tuple(R[i]) == tuple(P[n - 1 - i])
    cases.append(("reverse", R, lambda i: (n - 2 - i) % n, lambda i: n - 1 - i))
    M = _exact_map(P, _mirror)[::-1]  # mirror and reverse: the orientation is restored
    cases.append(("mirror+reverse", M, lambda i: (n - 2 - i) % n, lambda i: n - 1 - i))
    for s in sorted({1, n // 2, n - 1} - {0, n}):
        S = P[s:] + P[:s]
        for i in range(n):
            assert _endpoints(S, i) == _endpoints(P, (i + s) % n)
        cases.append((f"shift-{s}", S, (lambda i, s=s: (i + s) % n), (lambda i, s=s: (i + s) % n)))
    for label, Q, edge, vertex in cases:
        part_q, _, got = _engine(Q)
        assert _remap(got, edge, vertex) == base, (name, label)
        assert part_q.count("second-order") == base_counts, (name, label)


# ------------------------------------------------------------------------------------
# count, loop, max_fingers
# ------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", [nm for nm in NAMES[::2] if len(PARTS[nm]) <= 30])
def test_count_matches_enumerate_and_the_loop(name):
    P = PARTS[name]
    part, _, got = engine_result(name)
    want = {"second-order": _counts(got)}
    assert part.count("second-order") == want
    assert part.count("second-order", algorithm="loop") == want
    loop = _engine_sets(part.enumerate("second-order", algorithm="loop"), name)
    assert loop == got
    pairs_only = _engine_sets(part.enumerate("second-order", max_fingers=2), name)
    assert pairs_only == {k: {m for m in v if len(m) == 2} for k, v in got.items()}
    assert part.count("second-order", max_fingers=2) == \
        {"second-order": _counts(pairs_only)}


# ------------------------------------------------------------------------------------
# the CLI
# ------------------------------------------------------------------------------------

def _run(*args):
    return subprocess.run(CLI + [str(a) for a in args], capture_output=True, text=True,
                          cwd=ROOT)


@functools.lru_cache(maxsize=None)
def _cli_star():
    """A random star with every way of holding and a two-vertex row (the first one of a
    seeded stream with at least three "3e" rows, a "1v+1e" row, a form-closure row and
    a row without edge fingers)."""
    rng = random.Random(0x57A)
    for _ in range(200):
        P = polygon(lambda r: star(r, n=r.randint(7, 12)), rng.randrange(2 ** 32))
        rows = Polygon(P).enumerate("second-order")
        sets = _engine_sets(rows)
        no_edge = any(all(f[0] == "v" for f in Polygon.feature_names(r)) for r in rows)
        if len(sets["3e"]) >= 3 and sets["1v+1e"] and no_edge and \
                FORM_CLOSURE in set(rows["via"].tolist()):
            return tuple(P)
    raise AssertionError("no star with every kind of row")


CLI_PARTS = {"star": None, "cross-notches": CROSS_NOTCHES}


@pytest.fixture(params=list(CLI_PARTS))
def cli_part(request, tmp_path):
    """The star of ``_cli_star`` and CROSS_NOTCHES of the self-test (a two-vertex pinch,
    concurrent pairs and triples, form closure)."""
    P = CLI_PARTS[request.param] or _cli_star()
    P = [list(p) for p in P]
    path = tmp_path / f"{request.param}.json"
    path.write_text(json.dumps({"type": "polygon", "vertices": P}))
    return path, Polygon(P)


RECORD_FIELDS = {"kind", "features", "fingers", "redundant", "witness", "via", "meet",
                 "meet_region", "clearance", "quality"}
CSV_HEADER = ("kind,features,fingers,redundant,witness,via,meet_x,meet_y,region_area,"
              "region_radius,clearance,quality")


def _record_fingers(rec):
    out = []
    for w in rec["witness"]:
        if w["feature"][0] == "v":
            assert "t" not in w
            out.append(w["feature"])
        else:
            out.append(f"{w['feature']}:{w.get('t_exact', repr(w['t']))}")
    return out


def _same(a, b):
    """Equal lists of doubles (NaN equal to NaN)."""
    a = [float(x) for x in a]
    b = [float(x) for x in b]
    return len(a) == len(b) and all(x == y or (math.isnan(x) and math.isnan(y))
                                    for x, y in zip(a, b))


def _csv_number(field):
    return math.nan if field == "" else float(field)


def test_cli_records_csv_and_count(cli_part, tmp_path):
    path, part = cli_part
    rows = part.enumerate("second-order")
    r = _run("enumerate", path, "--kind", "second-order")
    assert r.returncode == 0, r.stderr
    records = [json.loads(line) for line in r.stdout.splitlines()]
    assert len(records) == len(rows) > 0
    kinds, vias = Counter(), Counter()
    no_edge = 0
    for rec, row in zip(records, rows):
        assert set(rec) == RECORD_FIELDS, rec
        assert rec["kind"] == "second-order"
        names = Polygon.feature_names(row)
        assert rec["features"] == names
        assert rec["fingers"] == len(names) and rec["redundant"] is False
        assert [w["feature"] for w in rec["witness"]] == names
        via = str(row["via"])
        assert rec["via"] == via in VIAS, (rec, via)
        if via == CONCURRENT:
            assert _same(rec["meet"], [row["meet"][0], row["meet"][1]])
            assert set(rec["meet_region"]) == {"area", "radius"}
            assert _same([rec["meet_region"]["area"], rec["meet_region"]["radius"]],
                         [row["region_area"], row["region_radius"]])
        else:
            assert rec["meet"] is None and rec["meet_region"] is None, rec
            assert all(math.isnan(float(x)) for x in (row["meet"][0], row["meet"][1],
                                                      row["region_area"], row["region_radius"]))
        if any(f[0] == "e" for f in names):
            assert _same([rec["clearance"]], [row["clearance"]]) and rec["clearance"] > 0
        else:
            no_edge += 1
            assert rec["clearance"] is None and math.isnan(float(row["clearance"])), rec
        res = part.check(_record_fingers(rec))
        assert res.second_order, (rec, res)
        if via == FORM_CLOSURE:
            assert res.form_closure, (rec, res)
        kind = combination_type(names)
        if kind in TYPES:
            # the record's witness is the exact witness of Polygon.witness
            exact = part.witness(names, kind="second-order")
            for w, f in zip(rec["witness"], exact):
                if "t" in w:
                    assert _exact_t(w) == Fraction(f.t), (rec, f)
            assert not res.form_closure, (rec, res)
        kinds[kind] += 1
        vias[via] += 1
    assert kinds["3e"] >= 3 and kinds["1v+1e"] >= 1 and no_edge >= 1, kinds
    assert vias[CONCURRENT] and vias[FORM_CLOSURE], vias
    # -o FILE writes the same records
    out = tmp_path / "so.jsonl"
    r = _run("enumerate", path, "--kind", "second-order", "-o", out)
    assert r.returncode == 0, r.stderr
    assert [json.loads(line) for line in out.read_text().splitlines()] == records
    # CSV: empty fields for the missing numbers
    c = _run("enumerate", path, "--kind", "second-order", "--format", "csv")
    assert c.returncode == 0, c.stderr
    assert c.stdout.splitlines()[0] == CSV_HEADER
    table = list(csv.DictReader(io.StringIO(c.stdout)))
    assert len(table) == len(records)
    for line, rec in zip(table, records):
        assert line["kind"] == "second-order"
        assert line["features"].split() == rec["features"]
        assert line["witness"].split() == _record_fingers(rec)
        assert line["via"] == rec["via"]
        meet = rec["meet"] if rec["meet"] is not None else [math.nan, math.nan]
        region = rec["meet_region"] or {"area": math.nan, "radius": math.nan}
        clearance = math.nan if rec["clearance"] is None else rec["clearance"]
        numbers = ["meet_x", "meet_y", "region_area", "region_radius", "clearance"]
        assert _same([_csv_number(line[k]) for k in numbers],
                     meet + [region["area"], region["radius"], clearance]), (line, rec)
        for k, missing in zip(numbers, [rec["meet"] is None] * 4 + [rec["clearance"] is None]):
            assert (line[k] == "") == missing, (k, line, rec)
    # --count
    n = _run("enumerate", path, "--kind", "second-order", "--count")
    assert n.returncode == 0, n.stderr
    counts = json.loads(n.stdout)
    assert counts == part.count("second-order")
    assert counts == {"second-order": dict(kinds)}


def test_cli_check_of_the_record_witnesses(cli_part):
    path, _ = cli_part
    r = _run("enumerate", path, "--kind", "second-order")
    records = [json.loads(line) for line in r.stdout.splitlines()]
    chosen = [rec for rec in records if combination_type(rec["features"]) == "1v+1e"][:1]
    chosen += [rec for rec in records if combination_type(rec["features"]) == "3e"][:1]
    for via in (PINCH, FORM_CLOSURE):
        chosen += [rec for rec in records if rec["via"] == via][:1]
    assert len(chosen) >= 3 and any(
        "t_exact" in w for rec in records for w in rec["witness"]), records
    for rec in chosen:
        args = ["check", path]
        for f in _record_fingers(rec):
            args += ["--finger", f]
        res = _run(*args, "--json")
        assert res.returncode == 0, res.stderr
        verdict = json.loads(res.stdout)
        assert verdict["second_order"] is True, (rec, verdict)
        if rec["via"] == FORM_CLOSURE:
            assert verdict["form_closure"] is True, (rec, verdict)
        if combination_type(rec["features"]) in TYPES:
            assert verdict["form_closure"] is False, (rec, verdict)


@pytest.mark.parametrize("extra", [["--mu", "0.5"], ["--max-fingers", "4"],
                                   ["--include-redundant"]],
                         ids=["mu", "max-fingers-4", "include-redundant"])
def test_cli_usage_errors(cli_part, extra):
    path, _ = cli_part
    r = _run("enumerate", path, "--kind", "second-order", *extra)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "second-order" in lines[0], r.stderr


def test_include_redundant_is_refused_for_second_order():
    """Every superset of a reported combination holds the part too, so there is no
    redundant second-order list: ``include_redundant=True`` is an error everywhere."""
    part = Polygon(CROSS_NOTCHES)
    calls = [lambda: part.enumerate("second-order", include_redundant=True),
             lambda: part.count("second-order", include_redundant=True),
             lambda: list(part.iter_enumerate("second-order", include_redundant=True)),
             lambda: part.enumerate("second-order", include_redundant=True, max_fingers=2)]
    for call in calls:
        with pytest.raises(InvalidGraspError):
            call()
    with tempfile.TemporaryDirectory() as tmp:
        with pytest.raises(InvalidGraspError):
            part.write_grasps(Path(tmp) / "g.jsonl", kind="second-order", include_redundant=True)
    # without it, and for the other kinds with it, nothing is refused
    assert len(part.enumerate("second-order")) > 0
    assert len(part.enumerate("form", include_redundant=True)) > 0
