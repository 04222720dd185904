"""Fuzz ``immobilize.Polygon(vertices)`` (issue 27) with arbitrary input: floats of every
kind (NaN, infinities, subnormals, huge), integers beyond 64 bits, duplicates, collinear
runs, 0 to 2 vertices, nested lists of the wrong shape, strings, None, numpy arrays of
odd dtypes. Each call returns a Polygon or raises an InvalidPartError (an
ImmobilizeError), never another exception.
"""

from __future__ import annotations

import math
import sys
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fuzz_common import FUZZ, contract  # noqa: E402

from immobilize import InvalidPartError, Polygon  # noqa: E402

FLOATS = st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True)
SPECIAL = st.sampled_from([0.0, -0.0, 5e-324, 2.2250738585072014e-308, 1.7976931348623157e308,
                           float("nan"), float("inf"), -float("inf"), 1.0, 2 ** 53 + 1.0])
INTS = st.one_of(st.integers(-1000, 1000), st.integers(), st.sampled_from([2 ** 63, 2 ** 64, 10 ** 400, -10 ** 400]))
ODD = st.one_of(st.none(), st.booleans(), st.text(max_size=5), st.binary(max_size=5),
                st.sampled_from(["1.5", "nan", "1e309", "", " 3 ", "0x10"]),
                st.fractions(max_denominator=10 ** 30), st.decimals(allow_nan=True),
                st.complex_numbers(max_magnitude=10), st.just(Fraction(1, 3)),
                st.just(Decimal("1e99999")), st.just(object()), st.just({}), st.just(set()))
COORD = st.one_of(FLOATS, SPECIAL, INTS, ODD)
NICE = st.integers(-20, 20).map(float)


@st.composite
def vertex_lists(draw):
    how = draw(st.sampled_from(["pairs", "pairs", "nice", "duplicates", "collinear", "few",
                                "ragged", "nested", "scalar", "array"]))
    if how == "pairs":
        return draw(st.lists(st.lists(COORD, min_size=2, max_size=2), max_size=8))
    if how == "nice":
        return draw(st.lists(st.tuples(NICE, NICE), min_size=3, max_size=10))
    if how == "duplicates":
        pts = draw(st.lists(st.tuples(NICE, NICE), min_size=1, max_size=6))
        return draw(st.lists(st.sampled_from(pts), min_size=1, max_size=10))
    if how == "collinear":
        a, b = draw(NICE), draw(NICE)
        xs = draw(st.lists(NICE, min_size=1, max_size=8))
        extra = draw(st.lists(st.tuples(NICE, NICE), max_size=2))
        return [(x, a * x + b) for x in xs] + extra
    if how == "few":
        return draw(st.lists(st.tuples(COORD, COORD), max_size=2))
    if how == "ragged":
        return draw(st.lists(st.lists(COORD, max_size=4), max_size=6))
    if how == "nested":
        return draw(st.recursive(COORD, lambda inner: st.lists(inner, max_size=4)
                                 | st.tuples(inner, inner), max_leaves=20))
    if how == "scalar":
        return draw(COORD)
    dtype = draw(st.sampled_from(["float64", "float32", "float16", "int8", "uint64", "int64",
                                  "complex128", "object", "U3", "bool", "datetime64[s]"]))
    shape = draw(st.sampled_from([(0,), (0, 2), (3, 2), (5, 2), (4, 3), (2, 2, 2), (6,), (4, 2)]))
    values = draw(st.lists(st.integers(-50, 50), min_size=int(np.prod(shape)),
                           max_size=int(np.prod(shape))))
    try:
        return np.array(values, dtype=dtype).reshape(shape)
    except (TypeError, ValueError, OverflowError):
        return np.array(values, dtype="float64").reshape(shape)


@FUZZ
@given(vertices=vertex_lists(), units=st.one_of(st.none(), st.sampled_from(["mm", "in", ""])))
def test_polygon_is_built_or_refused(vertices, units):
    part, error = contract(Polygon, vertices, units=units, what=vertices)
    if error is None:
        assert isinstance(part, Polygon) and part.n >= 3
        assert np.isfinite(part.vertices).all()
    else:
        assert isinstance(error, InvalidPartError), repr(error)


@FUZZ
@given(k=st.integers(-1074, 1023), vertices=st.lists(st.tuples(NICE, NICE), min_size=3, max_size=8))
def test_scaled_polygon_is_built_or_refused(k, vertices):
    """Scaled to the ends of the double range (underflow to subnormals and zero,
    overflow to infinity)."""
    def scale(x: float) -> float:
        try:
            return math.ldexp(x, k)
        except OverflowError:
            return math.copysign(math.inf, x)

    scaled = [(scale(x), scale(y)) for x, y in vertices]
    part, error = contract(Polygon, scaled, what=(k, vertices))
    assert error is None or isinstance(error, InvalidPartError), repr(error)
