"""Shared by ``test_regions_reference.py`` (most robust regions, ranking, check margins)
and ``test_regions_patches_reference.py`` (patches): hand-made parts, tolerances, exact
maps of vertex lists, the coarse patch length, the engine's patch rows and the CLI parts.
"""

from __future__ import annotations

import json
import math
import random
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from immobilize import Polygon  # noqa: E402

from reference.polygons import polygon, star_int  # noqa: E402
from reference.regions import edge_length  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
CLI = [sys.executable, "-m", "immobilize.cli"]

REL = 1e-9
ULP = 2.0 ** -52

SQUARE = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)]
RECT = [(0.0, 0.0), (8.0, 0.0), (8.0, 2.0), (0.0, 2.0)]
L_SHAPE = [(0.0, 0.0), (4.0, 0.0), (4.0, 2.0), (2.0, 2.0), (2.0, 4.0), (0.0, 4.0)]
TRIANGLE = [(0.0, 0.0), (4.0, 0.0), (0.0, 4.0)]
PLUS = [(1.0, 0.0), (2.0, 0.0), (2.0, 1.0), (3.0, 1.0), (3.0, 2.0), (2.0, 2.0),
        (2.0, 3.0), (1.0, 3.0), (1.0, 2.0), (0.0, 2.0), (0.0, 1.0), (1.0, 1.0)]
HAND = {
    "square": SQUARE,
    "rect": RECT,
    "L": L_SHAPE,
    "triangle": TRIANGLE,
    "plus": PLUS,
    "T": [(0, 2), (1, 2), (1, 0), (2, 0), (2, 2), (3, 2), (3, 3), (0, 3)],
    "U": [(0, 0), (5, 0), (5, 3), (4, 3), (4, 1), (1, 1), (1, 3), (0, 3)],
    "H": [(0, 0), (1, 0), (1, 1), (2, 1), (2, 0), (3, 0), (3, 3), (2, 3), (2, 2), (1, 2),
          (1, 3), (0, 3)],
    "S": [(0, 0), (2, 0), (2, 1), (3, 1), (3, 3), (1, 3), (1, 2), (0, 2)],
    "stairs": [(0, 0), (4, 0), (4, 1), (3, 1), (3, 2), (2, 2), (2, 3), (1, 3), (1, 4),
               (0, 4)],
    "L-thin": [(0.0, 0.0), (5.0, 0.0), (5.0, 0.25), (0.25, 0.25), (0.25, 4.0), (0.0, 4.0)],
    "notch": [(0.0, 0.0), (6.0, 0.0), (6.0, 4.0), (3.5, 4.0), (3.0, 2.5), (2.5, 4.0),
              (0.0, 4.0)],
}


def _key(f):
    return (f[0] != "e", int(f[1:]))


def _is_edge(f):
    return f[0] == "e"


def _bbox_diagonal(P):
    xs = [x for x, _ in P]
    ys = [y for _, y in P]
    return math.hypot(max(xs) - min(xs), max(ys) - min(ys))


def _exact_map(P, f):
    out = []
    for x, y in P:
        X, Y, exact = f(x, y)
        if Fraction(X) != exact[0] or Fraction(Y) != exact[1]:
            return None
        out.append((float(X), float(Y)))
    return out


def _translate(dx, dy):
    return lambda x, y: (x + dx, y + dy, (Fraction(x) + Fraction(dx), Fraction(y) + Fraction(dy)))


def _scale_f(s):
    return lambda x, y: (x * s, y * s, (Fraction(x) * Fraction(s), Fraction(y) * Fraction(s)))


def _quarter(x, y):
    return -y, x, (-Fraction(y), Fraction(x))


def _half(x, y):
    return -x, -y, (-Fraction(x), -Fraction(y))


def _mirror(x, y):
    return x, -y, (Fraction(x), -Fraction(y))



def _eps(P, div):
    """Coarse patch length: the perimeter over div * n (about div patches an edge)."""
    n = len(P)
    return sum(edge_length(P, i) for i in range(n)) / (div * n)


def _engine_patch_set(part, eps, max_fingers=4):
    rows = part.regions(eps, max_fingers=max_fingers)
    out = []
    for r in rows:
        names = tuple(Polygon.feature_names(r))
        k = len(names)
        assert int(r["fingers"]) == k
        pt = tuple(None if bool(r["is_vertex"][j]) else int(r["patch"][j]) for j in range(k))
        out.append((names, pt, r))
    return out



def _run(*args):
    return subprocess.run(CLI + [str(a) for a in args], capture_output=True, text=True,
                          cwd=ROOT)


CLI_PARTS = {"plus": PLUS, "star": None}


def _cli_star():
    rng = random.Random(0xC11)
    for _ in range(100):
        P = polygon(lambda r: star_int(r, n=r.randint(7, 9), R=100), rng.randrange(2 ** 32))
        counts = Polygon(P).count("form")["form"]
        if counts.get("1v+2e") and counts.get("4e(1x2)") and sum(counts.values()) >= 30:
            return P
    raise AssertionError("no suitable star")


def cli_part_files(name, tmp_path):
    """(part file, vertices, Polygon) of the CLI part ``name`` (of ``CLI_PARTS``)."""
    P = CLI_PARTS[name] or _cli_star()
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps({"type": "polygon", "vertices": [list(p) for p in P]}))
    return path, [tuple(p) for p in P], Polygon(P)
