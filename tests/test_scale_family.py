"""The scale family P x 2^k, k in -1000..1000: every answer is the answer for P, scaled.

Multiplying every coordinate by a power of two is exact and changes no decision. The
engine reads every part in a working frame (the part times 2^-scale, its largest
coordinate in [1, 2)), so its constructions in doubles see the same numbers for every k:
decisions, counts, witnesses, rankings and region counts must be identical, margins and
meets exactly 2^k times P's (areas 4^k), certificates P's with the torque scaled. Before
the working frame, margins came out 5e-324 at 2^260 and rankings changed at 2^-300.
"""

from __future__ import annotations

import json
import math
import random
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from immobilize import Polygon

ROOT = Path(__file__).resolve().parent.parent
BRACKET = json.loads((ROOT / "examples" / "bracket.json").read_text())["vertices"]

#: Every 50th k, the ends, and the exponents that broke before.
KS = sorted(set(range(-1000, 1001, 50)) | {-999, -601, -600, -300, -1, 1, 260, 999})


def _star(seed: int, n: int = 14) -> list[list[float]]:
    rng = random.Random(seed)
    angles = sorted(rng.uniform(0, 2 * math.pi) for _ in range(n))
    return [[round(rng.uniform(3, 10) * math.cos(a), 3), round(rng.uniform(3, 10) * math.sin(a), 3)]
            for a in angles]


STAIR = [[0, 0], [6, 0], [6, 2], [4, 2], [4, 4], [2, 4], [2, 6], [0, 6]]

PARTS = {"bracket": BRACKET, "star": _star(3), "stair": STAIR}


def _scaled(vertices, k: int) -> Polygon:
    return Polygon([[math.ldexp(float(x), k), math.ldexp(float(y), k)] for x, y in vertices])


class _Length:
    """Values of length dimension ``power`` (1: lengths, 2: areas): P x 2^k must give
    P's values times 2^(power k), rounded once (as the engine's scaling does)."""

    def __init__(self, values, power: int = 1):
        self.values = np.asarray(values, dtype=float)
        self.power = power

    def at(self, k: int) -> str:
        with np.errstate(over="ignore", under="ignore"):   # an area at 4^1000 is inf
            return repr(np.ldexp(self.values, self.power * k).tolist())


def _text(value, k: int) -> str:
    # repr makes NaN equal to NaN (missing meets); lengths are scaled first.
    if isinstance(value, _Length):
        return value.at(k)
    if isinstance(value, tuple):
        return "(" + ", ".join(_text(v, k) for v in value) + ")"
    return repr(value)


def _answers(part: Polygon, k: int) -> dict:
    """Everything asked of part P x 2^k; lengths asked for are P's times 2^k."""
    out: dict = {}
    out["form"] = part.count("form")
    out["force"] = part.count("force", mu=0.25)
    out["second"] = part.count("second-order")
    ranked = part.enumerate(rank="margin", top=12)
    out["ranked"] = (ranked["features"].tolist(), ranked["is_vertex"].tolist(),
                     _Length(ranked["margin"]), ranked["t_min"].tolist(),
                     ranked["t_max"].tolist(), ranked["t"].tolist())
    out["over"] = len(part.enumerate(rank="margin", min_margin=math.ldexp(1.5, k)))
    so = part.enumerate("second-order")
    out["so"] = (so["features"].tolist(), so["t"].tolist(), so["via"].tolist(),
                 _Length(so["meet"]), _Length(so["region_area"], 2),
                 _Length(so["region_radius"]), _Length(so["clearance"]))
    out["regions"] = part.count_regions(math.ldexp(2.0, k), max_fingers=3)
    out["grid"] = part.patch_grid(0, math.ldexp(0.75, k)).tolist()
    form = part.enumerate("form")
    checks = []
    for row in form[:: max(1, len(form) // 12)]:
        fingers = [f"v{f}" if v else f"e{f}:{float(t)!r}" for f, v, t in
                   zip(row["features"], row["is_vertex"], row["t"]) if f >= 0]
        result = part.check(fingers)
        checks.append((result.form_closure, _Length([np.nan if result.margin is None else result.margin])))
    out["checks"] = tuple(checks)
    # A grasp that fails, with its certificate: (cx, cy, c_tau) of P is (cx, cy, c_tau 2^-k)
    # of P x 2^k up to a positive factor; brought back to P's and made primitive.
    failed = part.check(["e0:0.5", "e2:0.5"])
    c = [Fraction(x) for x in failed.form_certificate["exact"]]
    c[2] *= Fraction(2) ** k
    scale = max(abs(x) for x in c)
    out["certificate"] = tuple(x / scale for x in c)
    region = part.region(Polygon.feature_names(ranked[0]))
    out["region"] = (_Length([region["margin"]]), [(r.get("t_min"), r.get("t_max")) for r in region["region"]])
    return out


@pytest.fixture(scope="module", params=sorted(PARTS))
def reference(request):
    name = request.param
    return name, _answers(Polygon(PARTS[name]), 0)


@pytest.mark.parametrize("k", KS)
def test_the_scale_family_gives_the_same_answers(reference, k):
    name, expected = reference
    got = _answers(_scaled(PARTS[name], k), k)
    for key in expected:
        assert _text(got[key], 0) == _text(expected[key], k), (name, k, key)


def test_the_working_frame_is_the_part_itself_for_readers():
    # Vertices, bounding box and edge lengths are reported as given, not scaled.
    part = _scaled(BRACKET, 300)
    assert part.vertices[1, 0] == math.ldexp(26.0, 300)
    assert part.bbox == (0.0, 0.0, math.ldexp(64.0, 300), math.ldexp(48.0, 300))
    assert part.edge_lengths[0] == math.ldexp(26.0, 300)
