"""Fuzz the engine's entry points (issue 27) on valid random parts: star-shaped and
rectilinear polygons of 3 to 12 vertices, scaled exactly by 2^k (k from -1000 to 1000),
asked ``check``, ``count``, ``enumerate`` (ranked too), ``region``, ``patch_grid``,
``count_regions`` and ``witness`` with random arguments, valid and not. Each call answers
or raises an ImmobilizeError; never another exception (no ValueError, TypeError,
OverflowError or the core's PanicException), never a hang.
"""

from __future__ import annotations

import math
import sys
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fuzz_common import FUZZ, contract  # noqa: E402

from immobilize import InvalidPartError, Polygon  # noqa: E402
from immobilize.closure import Finger  # noqa: E402


# -- parts -------------------------------------------------------------------------------

@st.composite
def star_vertices(draw):
    """Integer vertices at strictly increasing angles around the origin, one per sector
    (sectors narrowed so that rounding keeps the order): a simple polygon."""
    n = draw(st.integers(3, 12))
    width = 2 * math.pi / n
    out = []
    for i in range(n):
        a = draw(st.floats(i * width + 0.15 * width, (i + 1) * width - 0.15 * width))
        r = draw(st.integers(20, 100))
        out.append((round(r * math.cos(a)), round(r * math.sin(a))))
    return out


@st.composite
def rectilinear_vertices(draw):
    """A histogram: columns of distinct neighbouring heights on a common base."""
    m = draw(st.integers(1, 5))
    widths = draw(st.lists(st.integers(1, 30), min_size=m, max_size=m))
    heights = [draw(st.integers(1, 30))]
    for _ in range(m - 1):
        heights.append(draw(st.integers(1, 30).filter(lambda h, p=heights[-1]: h != p)))
    xs = [0]
    for w in widths:
        xs.append(xs[-1] + w)
    out = [(0, 0), (xs[-1], 0)]
    for i in reversed(range(m)):
        out += [(xs[i + 1], heights[i]), (xs[i], heights[i])]
    return out


@st.composite
def parts(draw):
    vertices = draw(st.one_of(star_vertices(), rectilinear_vertices()))
    if draw(st.booleans()):
        vertices = vertices[::-1]
    shift = draw(st.integers(0, len(vertices) - 1))
    vertices = vertices[shift:] + vertices[:shift]
    k = draw(st.one_of(st.just(0), st.integers(-1000, 1000), st.sampled_from([-1000, 1000, 1017 - 7])))
    scaled = [(math.ldexp(x, k), math.ldexp(y, k)) for x, y in vertices]
    try:
        part = Polygon(scaled)
    except InvalidPartError:
        assume(False)
    return part, k


def size(part: Polygon) -> float:
    xmin, ymin, xmax, ymax = part.bbox
    return max(xmax - xmin, ymax - ymin)


# -- arguments ---------------------------------------------------------------------------

T_TEXT = st.one_of(
    st.floats(0, 1).map(repr),
    st.fractions(0, 1, max_denominator=10 ** 6).map(str),
    st.sampled_from(["0.5", "1/3", "2/3", "0.25", "0", "1", "-0", "0.0", "1.0", "1e-400", "nan",
                     "inf", "-inf", "1/0", "0/0", "-1/3", "4/3", "1.5", "-0.5", "9" * 5000,
                     "0." + "3" * 5000, "1/" + "7" * 5000, "0.5e", " 0.5", "0.5 ", "½", "\u0660.5",
                     "1_0/3", "0x1p-1", "5e-324", "0.9999999999999999999", "1e-320"]),
)


@st.composite
def index(draw, n):
    return draw(st.one_of(st.integers(0, n - 1), st.integers(-3, n + 3),
                          st.sampled_from([2 ** 32, 2 ** 63, 2 ** 64, 10 ** 30])))


@st.composite
def finger_text(draw, n):
    how = draw(st.sampled_from(["edge", "edge", "edge", "vertex", "garbage", "object"]))
    if how == "edge":
        return f"e{draw(index(n))}:{draw(T_TEXT)}"
    if how == "vertex":
        return f"v{draw(index(n))}"
    if how == "garbage":
        return draw(st.one_of(st.text(max_size=10), st.sampled_from(
            ["e", "v", "e0", "e0:", ":0.5", "e0:0.5:1", "E0:0.5", "e 0:0.5", "e00:0.5", "e+1:0.5",
             "v-1", "v1.0", "x3", "", " ", "e0;0.5", "e١:0.5", "v" + "9" * 5000, "e0:0,5"])))
    return draw(st.one_of(st.none(), st.integers(), st.floats(), st.just(b"e0:0.5"),
                          st.just(("e", 0, 0.5)), st.just(Finger.vertex(0)),
                          st.just(Finger.edge(0, 0.5)), st.just(Finger.edge(n + 1, 0.5))))


MU = st.one_of(
    st.none(), st.floats(), st.fractions(), st.integers(),
    st.sampled_from(["0.3", "1/3", "0", "-0", "-1", "nan", "inf", "1e309", "abc", "", "9" * 5000,
                     "1/0", "0.3 ", True, False, Decimal("0.3"), Decimal("NaN"), complex(1, 0),
                     [0.3], Fraction(10 ** 400, 3), 10 ** 400, 2 ** 64, np.float64(0.5),
                     np.int64(1), np.float32("nan")]),
)
KIND = st.sampled_from(["form", "form", "force", "force", "second-order", "all", "", "FORM", None, 3])


@st.composite
def features(draw, n):
    one = st.one_of(st.builds(lambda i: f"e{i}", index(n)), st.builds(lambda i: f"v{i}", index(n)),
                    st.sampled_from(["e", "v", "x0", "", "e0:0.5", "v1:0.5", "e-0", 0, None, 1.5]))
    return draw(st.one_of(st.lists(one, max_size=5), st.sampled_from(["e0", None, 0, ""])))


# -- targets -----------------------------------------------------------------------------

@FUZZ
@given(part_k=parts(), data=st.data())
def test_check(part_k, data):
    part, _ = part_k
    fingers = data.draw(st.lists(finger_text(part.n), max_size=5), label="fingers")
    how = data.draw(st.sampled_from(["list", "strings", "strings", "tuple", "generator", "other"]))
    if how == "strings":
        fingers = [f for f in fingers if isinstance(f, str)]
    elif how == "tuple":
        fingers = tuple(fingers)
    elif how == "generator":
        fingers = (f for f in fingers)
    elif how == "other":
        fingers = data.draw(st.sampled_from([None, 3, "e0:0.5", b"e0:0.5", {"e0:0.5": 1},
                                             Finger.vertex(0), np.array(["e0:0.5", "e1:0.5"])]))
    mu = data.draw(MU, label="mu")
    contract(part.check, fingers, mu=mu)


@FUZZ
@given(part_k=parts(), kind=KIND, mu=MU, data=st.data())
def test_count(part_k, kind, mu, data):
    part, _ = part_k
    max_fingers = data.draw(st.sampled_from([None, None, 2, 3, 4, 5, 1, 0, -1, 2.0, True]))
    include_redundant = data.draw(st.booleans())
    algorithm = data.draw(st.sampled_from(["auto", "auto", "loop", "fast", None]))
    top = data.draw(st.sampled_from([None, None, None, 0, 3, -1, 2 ** 70, 1.5]))
    contract(part.count, kind, mu=mu, include_redundant=include_redundant,
             max_fingers=max_fingers, algorithm=algorithm, top=top)


@FUZZ
@given(part_k=parts(), kind=KIND, data=st.data())
def test_enumerate(part_k, kind, data):
    part, _ = part_k
    s = size(part)
    mu = data.draw(st.one_of(st.none(), MU) if kind == "force" else st.one_of(st.none(), st.none(), MU))
    rank = data.draw(st.sampled_from([None, "margin", "margin", "bogus"]))
    top = data.draw(st.sampled_from([None, 0, 1, 5, -1, 2 ** 70, 1.5, True, "3", np.int64(2)]))
    min_margin = data.draw(st.sampled_from([None, 0, 0.0, -1, math.nan, math.inf, "x", 1e308, "0.5"])
                           | st.floats(0, 1).map(lambda f: f * s))
    max_fingers = data.draw(st.sampled_from([None, None, 2, 3, 4, 5]))
    sample = data.draw(st.sampled_from([None, None, None, 0, 3, -2, 2 ** 70]))
    seed = data.draw(st.sampled_from([0, 1, -1, 2 ** 64, 2 ** 64 - 1]))
    algorithm = data.draw(st.sampled_from(["auto", "loop"]))
    rows, error = contract(part.enumerate, kind, mu=mu, rank=rank, top=top, min_margin=min_margin,
                           max_fingers=max_fingers, sample=sample, seed=seed, algorithm=algorithm,
                           include_redundant=data.draw(st.booleans()))
    if error is None and kind == "form" and len(rows):
        # The witness of a row (the ranked region's centre) is in form closure, exactly.
        row = rows[data.draw(st.integers(0, len(rows) - 1))]
        if not row["t_rounded"]:
            fingers = [f"v{int(row['features'][j])}" if row["is_vertex"][j]
                       else Finger.edge(int(row["features"][j]), float(row["t"][j]))
                       for j in range(int(row["fingers"]))]
            result, _ = contract(part.check, fingers)
            assert result is not None and result.form_closure, (part.vertices.tolist(), row)


@FUZZ
@given(part_k=parts(), data=st.data())
def test_region(part_k, data):
    part, _ = part_k
    feats = data.draw(features(part.n), label="features")
    region, error = contract(part.region, feats)
    if error is None and region is not None and region["region"] is not None:
        intervals = [None if "t_min" not in r else (r["t_min"], r["t_max"]) for r in region["region"]]
        holds, _ = contract(part.region_holds, feats, intervals)
        assert holds, (part.vertices.tolist(), feats, region)


@FUZZ
@given(part_k=parts(), data=st.data())
def test_patch_grid(part_k, data):
    part, _ = part_k
    s = size(part)
    edge = data.draw(st.one_of(index(part.n), st.sampled_from([None, 1.5, "0", "x", [0], True])))
    epsilon = data.draw(st.one_of(
        st.floats(1 / 64, 2).map(lambda f: f * s), st.floats(), st.floats(0, 1e-3).map(lambda f: f * s),
        st.sampled_from([0, -1, None, "x", "1e-3", math.nan, math.inf, 5e-324, 10 ** 400, Fraction(1, 3)])))
    grid, error = contract(part.patch_grid, edge, epsilon)
    if error is None:
        assert len(grid) and grid[0] == 0 and np.all(np.diff(grid) > 0) and grid[-1] <= 1, \
            (part.vertices.tolist(), edge, epsilon, grid)


@FUZZ
@given(part_k=parts(), data=st.data())
def test_count_regions(part_k, data):
    part, _ = part_k
    s = size(part)
    max_fingers = data.draw(st.sampled_from([2, 3, 3, 4, 1, 5, None, 2.5]))
    low = 1 / 16 if max_fingers == 4 else 1 / 64
    tiny = data.draw(st.booleans())
    if tiny:
        # More than 2^24 patches (the perimeter is at least 2 s): refused before any work.
        epsilon = data.draw(st.one_of(st.floats(0, 1e-8).map(lambda f: f * s),
                                      st.sampled_from([5e-324, math.ldexp(s, -60)])))
        max_patches = data.draw(st.sampled_from([None, 1, 100, 2 ** 24, 0, -1, 2 ** 64, 1.5]))
    else:
        epsilon = data.draw(st.one_of(
            st.floats(low, 2).map(lambda f: f * s),
            st.sampled_from([0, -1, None, "x", math.nan, math.inf, -math.inf, 10 ** 400, "2", "4"])))
        max_patches = data.draw(st.sampled_from([None, None, 1, 100, 0, -1, 2 ** 64 - 1, 2 ** 64,
                                                 2 ** 70, 1.5]))
    counts, error = contract(part.count_regions, epsilon, max_fingers=max_fingers,
                             max_patches=max_patches, seconds=5 if tiny else None)
    if tiny and error is None:
        assert max_patches is not None and max_patches >= 2 ** 24, (epsilon, max_patches)


@FUZZ
@given(part_k=parts(), data=st.data())
def test_witness(part_k, data):
    part, _ = part_k
    feats = data.draw(features(part.n), label="features")
    kind = data.draw(st.sampled_from([None, None, "form", "force", "second-order", "bogus"]))
    mu = data.draw(st.one_of(st.none(), MU))
    fingers, error = contract(part.witness, feats, mu=mu, kind=kind)
    if error is None and fingers is not None and kind in (None, "form") and mu is None:
        result, _ = contract(part.check, fingers)
        assert result is not None and result.form_closure, (part.vertices.tolist(), feats, fingers)
