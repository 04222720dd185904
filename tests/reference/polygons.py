"""Seeded generators of simple polygons and of finger sets, plus an exact simplicity test.

Every generator takes a ``random.Random`` (or a seed) and returns a list of ``(x, y)``
Python floats; ``is_simple`` checks the result exactly with Fractions, and ``polygon``
retries until it holds. Families:

* random star-shaped (random angles and radii), float and integer coordinates;
* random orthogonal polygons: a random polyomino on a random non-uniform grid traced to
  its boundary (rejecting holes and pinch points), the same on a uniform power-of-two
  grid with every grid vertex kept (``polyomino_unit``: unit edges, so perpendicular
  feet land on t = 1/2 exactly), and double-sided histograms;
* combs (rectilinear teeth and saw teeth), thin slits, parallel edges, collinear runs
  (straight-angle vertices), regular polygons (float and exactly symmetric integer ones),
  triangles;
* transforms: translation to 1e9 + 0.5 offsets, 1e-9 and 2^-30 scale; every third
  random part is reversed so both orientations occur;
* the outer contours of the interesting-polygon archive (``ARCHIVE_DIR``, in
  ``../shared`` beside the clone; absent from a bare clone: ``ARCHIVE_PRESENT``,
  ``ARCHIVE_MISSING``);
* generated adversarial parts (``adversarial_population``, not in ``population``:
  suites whose size and variety came largely from the archive's parts add them after
  their own, so that they stay large and varied in a bare clone): random simple
  polygons that are not star-shaped (``two_opt``: random points untangled by 2-opt
  moves, like the archive's random polygons; ``spiral``), rectilinear parts turned by a
  rational (Pythagorean) angle with exact integer coordinates (``rotated_rational``),
  many straight-angle vertices per edge (``many_collinear``) and near-degenerate parts
  (``near_degenerate``: a vertex 1e-12 off a straight line, edges 2^-40 off parallel, a
  1e-9 chamfer, a spike 1e-10 from an edge, a rectilinear part turned by a float angle).

Finger sets (tuples of the binding contract) come from ``random_fingers`` (1 to 8
fingers, edge fingers at random or dyadic t, concave-vertex fingers, repeated edges) and
``concurrent_fingers`` (feet of perpendiculars from one point: every line of force passes
through it exactly).
"""

from __future__ import annotations

import json
import math
import random
from fractions import Fraction
from pathlib import Path
from typing import Callable

from .wrenches import ExactPolygon, cross

REPO_ROOT = Path(__file__).resolve().parents[2]
ARCHIVE_DIR = REPO_ROOT / ".." / "shared" / "parts" / "interesting-polygon-archive"
#: The archive is beside the clone in CI, not in a bare ``git clone``: tests that need it
#: skip with ``ARCHIVE_MISSING`` as the reason.
ARCHIVE_PRESENT = ARCHIVE_DIR.is_dir()
ARCHIVE_MISSING = "../shared/parts/interesting-polygon-archive not beside the clone"

DYADIC_T = [Fraction(1, 2), Fraction(1, 4), Fraction(3, 4), Fraction(1, 8),
            Fraction(3, 8), Fraction(5, 8), Fraction(7, 8), Fraction(1, 16)]


def _rng(seed_or_rng) -> random.Random:
    if isinstance(seed_or_rng, random.Random):
        return seed_or_rng
    return random.Random(seed_or_rng)


# ----------------------------------------------------------------------------------
# exact simplicity
# ----------------------------------------------------------------------------------

def _orient(a, b, c):
    v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return (v > 0) - (v < 0)


def _on_segment(a, b, p):
    return (min(a[0], b[0]) <= p[0] <= max(a[0], b[0])
            and min(a[1], b[1]) <= p[1] <= max(a[1], b[1]))


def segments_intersect(a, b, c, d) -> bool:
    """Closed segments ab and cd share a point (exact)."""
    o1, o2, o3, o4 = _orient(a, b, c), _orient(a, b, d), _orient(c, d, a), _orient(c, d, b)
    if o1 != o2 and o3 != o4 and o1 * o2 <= 0 and o3 * o4 <= 0:
        if o1 != 0 or o2 != 0:
            return True
    if o1 == 0 and _on_segment(a, b, c):
        return True
    if o2 == 0 and _on_segment(a, b, d):
        return True
    if o3 == 0 and _on_segment(c, d, a):
        return True
    if o4 == 0 and _on_segment(c, d, b):
        return True
    return False


def simplicity_problem(vertices) -> str | None:
    """None if the vertex list is a valid simple polygon, else a short reason."""
    n = len(vertices)
    if n < 3:
        return "too-few-vertices"
    if any(not (math.isfinite(x) and math.isfinite(y)) for x, y in vertices):
        return "non-finite"
    V = [(Fraction(x), Fraction(y)) for x, y in vertices]
    if len(set(V)) != n:
        return "repeated-vertex"
    # adjacent edges: overlap only when they fold back on each other
    for i in range(n):
        a, b, c = V[i - 1], V[i], V[(i + 1) % n]
        d1 = (b[0] - a[0], b[1] - a[1])
        d2 = (c[0] - b[0], c[1] - b[1])
        if cross(d1, d2) == 0 and d1[0] * d2[0] + d1[1] * d2[1] < 0:
            return "self-intersection"
    # non-adjacent edges: no common point at all (bounding boxes first)
    boxes = []
    for i in range(n):
        a, b = V[i], V[(i + 1) % n]
        boxes.append((min(a[0], b[0]), max(a[0], b[0]), min(a[1], b[1]), max(a[1], b[1])))
    for i in range(n):
        bi = boxes[i]
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue
            bj = boxes[j]
            if bi[1] < bj[0] or bj[1] < bi[0] or bi[3] < bj[2] or bj[3] < bi[2]:
                continue
            if segments_intersect(V[i], V[(i + 1) % n], V[j], V[(j + 1) % n]):
                return "self-intersection"
    if sum(cross(V[i], V[(i + 1) % n]) for i in range(n)) == 0:
        return "zero-area"
    return None


def is_simple(vertices) -> bool:
    return simplicity_problem(vertices) is None


def polygon(gen: Callable[[random.Random], list], seed, tries: int = 200) -> list:
    """Call ``gen(rng)`` until it returns a simple polygon (deterministic in seed)."""
    rng = _rng(seed)
    for _ in range(tries):
        P = gen(rng)
        if is_simple(P):
            return P
    raise RuntimeError(f"{gen.__name__} produced no simple polygon")


# ----------------------------------------------------------------------------------
# families
# ----------------------------------------------------------------------------------

def star(rng, n=None, r_min=0.25, r_max=1.0):
    """Random star-shaped polygon about the origin (float coordinates)."""
    rng = _rng(rng)
    n = n or rng.randint(3, 24)
    while True:
        angles = sorted(rng.uniform(0, 2 * math.pi) for _ in range(n))
        gaps = [angles[i + 1] - angles[i] for i in range(n - 1)]
        gaps.append(2 * math.pi - angles[-1] + angles[0])
        if max(gaps) < 0.95 * math.pi and min(gaps) > 1e-3:
            break
    return [(r * math.cos(a), r * math.sin(a))
            for a, r in ((a, rng.uniform(r_min, r_max)) for a in angles)]


def star_int(rng, n=None, R=None):
    """Random star-shaped polygon with small integer coordinates."""
    rng = _rng(rng)
    n = n or rng.randint(3, 16)
    R = R or rng.choice([8, 20, 100, 1000])
    P = star(rng, n)
    return [(float(round(x * R)), float(round(y * R))) for x, y in P]


def polyomino(rng, cells=None, xs=None, ys=None, merge=True):
    """Random orthogonal polygon: a simply connected polyomino traced to its boundary.

    Cells are added one at a time next to the current shape and kept only if the shape
    stays free of holes and pinch points. Grid lines are random (non-uniform widths)
    unless given. With ``merge=False`` straight-angle vertices on the grid stay in.
    """
    rng = _rng(rng)
    cells = cells or rng.randint(2, 40)
    S = {(0, 0)}
    attempts = 0
    while len(S) < cells and attempts < 20 * cells:
        attempts += 1
        i, j = rng.choice(sorted(S))
        di, dj = rng.choice([(1, 0), (-1, 0), (0, 1), (0, -1)])
        c = (i + di, j + dj)
        if c in S:
            continue
        if _trace(S | {c}) is not None:
            S.add(c)
    loop = _trace(S)
    imin = min(i for i, _ in S)
    jmin = min(j for _, j in S)
    W = max(i for i, _ in S) - imin + 2
    H = max(j for _, j in S) - jmin + 2
    if xs is None:
        xs = _grid_lines(rng, W)
    if ys is None:
        ys = _grid_lines(rng, H)
    pts = [(xs[i - imin], ys[j - jmin]) for i, j in loop]
    if merge:
        pts = _drop_straight(pts)
    return pts


def polyomino_unit(rng, cells=None):
    """Orthogonal polygon on a uniform power-of-two grid with every grid vertex kept.

    All edges have the same power-of-two length, so the feet of perpendiculars from any
    midpoint of two vertices sit at t = 1/2 exactly: exactly concurrent lines of force
    with dyadic t (see ``concurrent_fingers``).
    """
    rng = _rng(rng)
    step = rng.choice([1.0, 2.0, 0.5, 2.0 ** -10, 2.0 ** 10])
    lines = [k * step for k in range(64)]
    return polyomino(rng, cells or rng.randint(3, 30), xs=lines, ys=lines, merge=False)


def _grid_lines(rng, k):
    kind = rng.choice(["int", "dyadic", "float"])
    if kind == "int":
        steps = [rng.randint(1, 5) for _ in range(k)]
    elif kind == "dyadic":
        steps = [rng.choice([0.25, 0.5, 1.0, 2.0, 0.125]) for _ in range(k)]
    else:
        steps = [rng.uniform(0.1, 3.0) for _ in range(k)]
    out, acc = [], 0.0
    for s in steps:
        out.append(acc)
        acc += s
    return out


def _trace(S):
    """Boundary loop (grid vertices, ccw) of a polyomino, or None on holes/pinches."""
    edges = {}
    for i, j in S:
        corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
        for k in range(4):
            a, b = corners[k], corners[(k + 1) % 4]
            if (b, a) in edges:
                del edges[(b, a)]
            else:
                edges[(a, b)] = True
    nxt = {}
    for a, b in edges:
        if a in nxt:
            return None  # pinch point: two boundary edges leave one vertex
        nxt[a] = b
    start = min(nxt)
    loop = [start]
    cur = nxt[start]
    while cur != start:
        loop.append(cur)
        cur = nxt[cur]
    if len(loop) != len(nxt):
        return None  # several boundary loops: a hole
    return loop


def _drop_straight(pts):
    V = [(Fraction(x), Fraction(y)) for x, y in pts]
    n = len(V)
    keep = []
    for i in range(n):
        a, b, c = V[i - 1], V[i], V[(i + 1) % n]
        if cross((b[0] - a[0], b[1] - a[1]), (c[0] - b[0], c[1] - b[1])) != 0:
            keep.append(pts[i])
    return keep


def histogram(rng, k=None):
    """Double-sided histogram: a rectilinear polygon, x-monotone, with random columns."""
    rng = _rng(rng)
    k = k or rng.randint(1, 12)
    xs = [0.0]
    for _ in range(k):
        xs.append(xs[-1] + rng.choice([1.0, 2.0, 0.5, 3.0, rng.uniform(0.2, 2)]))
    tops, bots = [], []
    for c in range(k):
        while True:
            bot = float(rng.randint(-6, 3))
            top = float(rng.randint(int(bot) + 1, 8))
            if c == 0 or (min(top, tops[-1]) > max(bot, bots[-1])):
                break
        tops.append(top)
        bots.append(bot)
    pts = []
    for c in range(k):  # bottom profile left to right
        pts.append((xs[c], bots[c]))
        pts.append((xs[c + 1], bots[c]))
    for c in reversed(range(k)):  # top profile right to left
        pts.append((xs[c + 1], tops[c]))
        pts.append((xs[c], tops[c]))
    # remove duplicates where neighbouring columns share a height
    out = []
    for p in pts:
        if not out or out[-1] != p:
            out.append(p)
    if out[0] == out[-1]:
        out.pop()
    return _drop_straight(out) if rng.random() < 0.5 else out


def comb(rng, teeth=None, saw=None):
    """Comb with many teeth (rectilinear teeth, or saw teeth) on a rectangular back."""
    rng = _rng(rng)
    teeth = teeth or rng.randint(2, 30)
    saw = rng.random() < 0.3 if saw is None else saw
    w = rng.choice([1.0, 0.5, 0.25, rng.uniform(0.1, 1.0)])
    g = rng.choice([1.0, 0.5, 2.0, rng.uniform(0.05, 1.0)])
    h = rng.choice([4.0, 8.0, 1.0, rng.uniform(0.5, 10)])
    base = rng.choice([1.0, 2.0, 0.5])
    total = teeth * w + (teeth - 1) * g
    pts = [(0.0, -base), (total, -base)]
    x = total
    for k in range(teeth):  # right to left along the top
        if saw:
            pts.append((x, 0.0))
            pts.append((x - w / 2, h))
            pts.append((x - w, 0.0))
        else:
            if k > 0:
                pts.append((x, 0.0))
            pts.append((x, h))
            pts.append((x - w, h))
            if k < teeth - 1:
                pts.append((x - w, 0.0))
        x -= w + g
    if saw:
        pts.pop()  # (0, 0) is straight between the last tooth and the back
    return pts


def slit(rng, width=None):
    """Rectangle with a thin slit cut from the top: two nearly touching parallel edges."""
    rng = _rng(rng)
    width = width or rng.choice([2.0 ** -20, 1e-7, 2.0 ** -40, 1e-12])
    W, H = rng.choice([(4.0, 2.0), (1.0, 1.0), (8.0, 8.0)])
    depth = H * rng.choice([0.5, 0.75, 0.9375])
    x0 = W * rng.choice([0.5, 0.25, 0.3])
    return [(0.0, 0.0), (W, 0.0), (W, H), (x0 + width, H), (x0 + width, H - depth),
            (x0, H - depth), (x0, H), (0.0, H)]


def parallel(rng):
    """Polygons dominated by parallel edges: parallelograms, trapezoids, zonogons, L's."""
    rng = _rng(rng)
    kind = rng.randrange(5)
    if kind == 0:  # parallelogram
        a = (rng.uniform(1, 5), rng.uniform(-1, 1))
        b = (rng.uniform(-2, 2), rng.uniform(1, 5))
        return [(0.0, 0.0), a, (a[0] + b[0], a[1] + b[1]), b]
    if kind == 1:  # trapezoid with integer coordinates
        w = rng.randint(4, 20)
        h = rng.randint(1, 10)
        s = rng.randint(1, w // 2 - 1) if w >= 4 else 1
        return [(0.0, 0.0), (float(w), 0.0), (float(w - s), float(h)), (float(s), float(h))]
    if kind == 2:  # centrally symmetric hexagon / octagon (zonogon)
        k = rng.choice([3, 4])
        gens = []
        for i in range(k):
            ang = math.pi * (i + rng.uniform(0.1, 0.9)) / k
            gens.append((math.cos(ang) * 2, math.sin(ang) * 2))
        pts = [(0.0, 0.0)]
        for gx, gy in gens + [(-x, -y) for x, y in gens]:
            x, y = pts[-1]
            pts.append((x + gx, y + gy))
        pts.pop()
        return pts
    if kind == 3:  # rotated rectangle with an exactly parallel notch
        return [(0.0, 0.0), (4.0, 2.0), (3.0, 4.0), (2.0, 3.5), (2.5, 2.5), (1.5, 2.0),
                (1.0, 3.0), (-1.0, 2.0)]
    # U shape (two inner parallel walls)
    a, b = rng.choice([(1.0, 3.0), (0.5, 3.5), (1.5, 2.5)])
    return [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (b, 4.0), (b, 1.0), (a, 1.0), (a, 4.0),
            (0.0, 4.0)]


def collinear_run(rng, base=None):
    """A polygon with extra vertices inside its edges (straight-angle vertices)."""
    rng = _rng(rng)
    P = base or rng.choice([
        [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)],
        [(0.0, 0.0), (8.0, 0.0), (8.0, 2.0), (2.0, 2.0), (2.0, 8.0), (0.0, 8.0)],
        [(0.0, 0.0), (6.0, 0.0), (3.0, 6.0)],
        [(0.0, 0.0), (4.0, 0.0), (4.0, 1.0), (1.0, 1.0), (1.0, 3.0), (4.0, 3.0),
         (4.0, 4.0), (0.0, 4.0)],
    ])
    out = []
    n = len(P)
    for i in range(n):
        a, b = P[i], P[(i + 1) % n]
        out.append(a)
        k = rng.choice([0, 1, 1, 2, 3])
        ts = sorted(set(rng.choice([0.5, 0.25, 0.75, 0.125, 0.375]) for _ in range(k)))
        for t in ts:
            out.append((a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])))
    return out


def regular(n, r=1.0, phase=0.0):
    """Float regular n-gon (symmetric up to rounding: normals nearly concurrent)."""
    return [(r * math.cos(phase + 2 * math.pi * k / n), r * math.sin(phase + 2 * math.pi * k / n))
            for k in range(n)]


def exact_symmetric(rng):
    """Exactly symmetric integer polygons: all edge normals through the centre."""
    rng = _rng(rng)
    kind = rng.randrange(4)
    if kind == 0:
        s = float(rng.choice([1, 2, 4, 8]))
        return [(0.0, 0.0), (s, 0.0), (s, s), (0.0, s)]
    if kind == 1:  # octagon
        return [(1.0, 0.0), (2.0, 0.0), (3.0, 1.0), (3.0, 2.0), (2.0, 3.0), (1.0, 3.0),
                (0.0, 2.0), (0.0, 1.0)]
    if kind == 2:  # plus sign (concave, symmetric)
        return [(1.0, 0.0), (2.0, 0.0), (2.0, 1.0), (3.0, 1.0), (3.0, 2.0), (2.0, 2.0),
                (2.0, 3.0), (1.0, 3.0), (1.0, 2.0), (0.0, 2.0), (0.0, 1.0), (1.0, 1.0)]
    # diamond
    return [(0.0, -2.0), (2.0, 0.0), (0.0, 2.0), (-2.0, 0.0)]


def triangle(rng):
    rng = _rng(rng)
    kind = rng.randrange(4)
    if kind == 0:
        return [(rng.uniform(-1, 1), rng.uniform(-1, 1)) for _ in range(3)]
    if kind == 1:
        return [(float(rng.randint(-9, 9)), float(rng.randint(-9, 9))) for _ in range(3)]
    if kind == 2:
        s = float(rng.choice([1, 2, 4]))
        return [(0.0, 0.0), (s, 0.0), (0.0, s)]
    # thin sliver
    return [(0.0, 0.0), (1.0, 0.0), (0.5, rng.choice([1e-6, 2.0 ** -30, 1e-3]))]


def _proper_crossing(a, b, c, d) -> bool:
    """Segments ab and cd cross at a point inside both (float orientation tests; the
    result is checked exactly by ``polygon``)."""
    def o(p, q, r):
        v = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
        return (v > 0) - (v < 0)
    return o(a, b, c) * o(a, b, d) < 0 and o(c, d, a) * o(c, d, b) < 0


def two_opt(rng, n=None, integer=None):
    """Random simple polygon, in general not star-shaped (many concave vertices facing
    each other across the part, like the archive's random polygons): random points in a
    square (floats, or integers on a grid of 30 to 1000), visited in random order, every
    pair of crossing edges replaced by reversing the path between them (a 2-opt move:
    the tour gets shorter, so this ends; the orientation tests are in floats, so the
    passes are capped, and ``polygon`` checks the result exactly)."""
    rng = _rng(rng)
    n = n or rng.randint(8, 40)
    integer = rng.random() < 0.4 if integer is None else integer
    if integer:
        R = rng.choice([30, 100, 1000])
        pts = sorted({(float(rng.randint(0, R)), float(rng.randint(0, R))) for _ in range(n)})
    else:
        pts = [(rng.random(), rng.random()) for _ in range(n)]
    rng.shuffle(pts)
    m = len(pts)
    changed, passes = True, 0
    while changed and passes < 10 * m:
        changed, passes = False, passes + 1
        for i in range(m - 2):
            for j in range(i + 2, m if i else m - 1):
                if _proper_crossing(pts[i], pts[i + 1], pts[j], pts[(j + 1) % m]):
                    pts[i + 1:j + 1] = pts[i + 1:j + 1][::-1]
                    changed = True
    return pts


def spiral(rng, turns=None, per_turn=None):
    """A thick spiral arm (an outer and an inner side joined at both ends), jittered: far
    from star-shaped, ``2 * (turns * per_turn + 1)`` vertices."""
    rng = _rng(rng)
    turns = turns or rng.randint(1, 3)
    per_turn = per_turn or rng.randint(8, 12)
    k = turns * per_turn
    pitch, width = 1.0, rng.uniform(0.35, 0.6)
    outer, inner = [], []
    for j in range(k + 1):
        a = 2 * math.pi * j / per_turn
        r = 1.0 + pitch * a / (2 * math.pi)
        jit = rng.uniform(-0.05, 0.05)
        outer.append(((r + width / 2 + jit) * math.cos(a), (r + width / 2 + jit) * math.sin(a)))
        inner.append(((r - width / 2 + jit) * math.cos(a), (r - width / 2 + jit) * math.sin(a)))
    return outer + inner[::-1]


PYTHAGOREAN = [(3, 4, 5), (5, 12, 13), (8, 15, 17), (7, 24, 25), (20, 21, 29)]


def rotated_rational(rng):
    """A rectilinear part with integer coordinates (polyomino, comb, histogram, or an L, U
    or plus) turned by a rational angle (cos, sin) = (a / c, b / c) and scaled by c: the
    coordinates stay exact integers, perpendicular and parallel edges stay exactly so,
    none of them axis-parallel."""
    rng = _rng(rng)
    a, b, c = rng.choice(PYTHAGOREAN)
    if rng.random() < 0.5:
        a, b = b, a
    kind = rng.randrange(4)
    if kind == 0:
        lines = [float(k) for k in range(64)]
        P = polyomino(rng, rng.randint(3, 14), xs=lines, ys=lines)
    elif kind == 1:
        # rounded to eighths (``polygon`` retries if that breaks it)
        P = [(round(8 * x), round(8 * y)) for x, y in comb(rng, rng.randint(2, 5), saw=False)]
    elif kind == 2:
        P = [(round(8 * x), round(8 * y)) for x, y in histogram(rng, k=rng.randint(2, 6))]
    else:
        P = rng.choice([
            [(0, 0), (3, 0), (3, 1), (1, 1), (1, 3), (0, 3)],
            [(0, 0), (5, 0), (5, 3), (4, 3), (4, 1), (1, 1), (1, 3), (0, 3)],
            [(1, 0), (2, 0), (2, 1), (3, 1), (3, 2), (2, 2), (2, 3), (1, 3), (1, 2), (0, 2),
             (0, 1), (1, 1)]])
    dx, dy = rng.randint(-50, 50), rng.randint(-50, 50)
    return [(float(a * x - b * y + dx), float(b * x + a * y + dy)) for x, y in P]


def many_collinear(rng):
    """A part with many straight-angle vertices: every edge of an integer base (a random
    two_opt polygon, a rectilinear one or a triangle) split at up to seven of its eighths,
    so the coordinates stay exact."""
    rng = _rng(rng)
    kind = rng.randrange(3)
    if kind == 0:
        base = polygon(lambda r: two_opt(r, n=r.randint(5, 9), integer=True),
                       rng.randrange(2 ** 32))
    elif kind == 1:
        base = [(0.0, 0.0), (8.0, 0.0), (8.0, 8.0), (4.0, 8.0), (4.0, 4.0), (0.0, 4.0)]
    else:
        base = [(0.0, 0.0), (16.0, 0.0), (8.0, 24.0)]
    out = []
    n = len(base)
    for i in range(n):
        a, b = base[i], base[(i + 1) % n]
        out.append(a)
        for t in sorted(rng.sample(range(1, 8), rng.randint(1, 7))):
            out.append((a[0] + t * (b[0] - a[0]) / 8, a[1] + t * (b[1] - a[1]) / 8))
    return out


def near_degenerate(rng, kind=None):
    """Parts a hair away from a degenerate one (each still simple, exactly):

    0. a vertex 1e-12 (relative) off the straight line of its neighbours, inward or
       outward (nearly straight, barely concave or convex);
    1. opposite edges 2^-40 off parallel (a trapezoid, or a U whose inner walls lean);
    2. a corner cut by a chamfer of length 1e-9;
    3. a spike whose tip is 1e-10 from a non-adjacent edge (nearly touching);
    4. a rectilinear part turned by a float angle: perpendicular and parallel edges are
       only nearly so after rounding.
    """
    rng = _rng(rng)
    kind = rng.randrange(5) if kind is None else kind
    if kind == 0:
        eps = rng.choice([1e-12, -1e-12, 2.0 ** -40, -(2.0 ** -40)])
        s = rng.choice([1.0, 4.0, 100.0])
        return [(0.0, 0.0), (s / 2, eps * s), (s, 0.0), (s, s), (s / 3, s * 0.75), (0.0, s)]
    if kind == 1:
        d = 2.0 ** -40
        if rng.random() < 0.5:
            return [(0.0, 0.0), (4.0, 0.0), (3.0, 2.0 + d), (1.0, 2.0)][::rng.choice([1, -1])]
        return [(0.0, 0.0), (5.0, 0.0), (5.0, 3.0), (4.0, 3.0), (4.0 - d, 1.0), (1.0 + d, 1.0),
                (1.0, 3.0), (0.0, 3.0)]
    if kind == 2:
        c = rng.choice([1e-9, 2.0 ** -30])
        return [(0.0, 0.0), (2.0 - c, 0.0), (2.0, c), (2.0, 2.0), (1.0, 1.0 + c), (0.0, 2.0)]
    if kind == 3:
        g = rng.choice([1e-10, 2.0 ** -33])
        return [(0.0, 0.0), (4.0, 0.0), (4.0, 1.0), (2.5, 1.0), (2.0, g), (1.5, 1.0),
                (0.0, 1.0)] if rng.random() < 0.5 else \
            [(0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (2.2, 3.0), (2.0, g), (1.8, 3.0), (0.0, 3.0)]
    ang = rng.uniform(0.05, 1.5)
    base = rng.choice([
        [(0, 0), (3, 0), (3, 1), (1, 1), (1, 3), (0, 3)],
        [(0, 0), (5, 0), (5, 3), (4, 3), (4, 1), (1, 1), (1, 3), (0, 3)],
        [(0, 0), (4, 0), (4, 4), (0, 4)]])
    ca, sa = math.cos(ang), math.sin(ang)
    return [(ca * x - sa * y, sa * x + ca * y) for x, y in base]


def translate(P, dx, dy):
    return [(x + dx, y + dy) for x, y in P]


def scale(P, s):
    return [(x * s, y * s) for x, y in P]


def archive_paths():
    """The archive's part files; none when it is not beside the clone."""
    return sorted(ARCHIVE_DIR.glob("*.json"))


def from_archive(name: str) -> bool:
    """Whether a population name is one of the archive's parts."""
    return name.startswith("archive-")


def archive_outer(path) -> list:
    data = json.loads(Path(path).read_text())
    return [(float(x), float(y)) for x, y in data[0]]


# ----------------------------------------------------------------------------------
# the test population
# ----------------------------------------------------------------------------------

FAMILIES = [star, star_int, polyomino, histogram, comb, slit, parallel, collinear_run,
            exact_symmetric, triangle, polyomino_unit]


def population(seed=20240601, n_random=60):
    """(name, vertices) for random, adversarial and archive polygons; all simple."""
    rng = random.Random(seed)
    out = []
    for k in range(n_random + 6):
        fam = FAMILIES[k % len(FAMILIES)]
        P = polygon(fam, rng.randrange(2 ** 32))
        if k % 3 == 1:  # clockwise copies: orientation must not matter
            P = P[::-1]
        out.append((f"{fam.__name__}-{k}", P))
    out += [(f"regular-{n}", regular(n)) for n in (3, 4, 5, 6, 8, 12)]
    out.append(("octagon-exact", exact_symmetric(random.Random(1))))
    # big offsets and tiny scales (checked simple after rounding)
    for k in range(6):
        base = polygon(FAMILIES[k % 4], rng.randrange(2 ** 32))
        out.append((f"offset-1e9-{k}", translate(base, 1e9 + 0.5, -(1e9 + 0.5))))
        out.append((f"scale-1e-9-{k}", scale(base, 1e-9)))
    out.append(("scale-2^-30-plus", scale(exact_symmetric(random.Random(2)), 2.0 ** -30)))
    for path in archive_paths():
        P = archive_outer(path)
        if is_simple(P):
            out.append((f"archive-{path.stem}", P))
    bad = [name for name, P in out if not is_simple(P)]
    assert not bad, bad
    return out


def adversarial_population(seed=0xAD5E):
    """(name, vertices) of the generated adversarial parts (named by family): random
    non-star-shaped polygons of 8 to 60 vertices (``two_opt``, integer and float), two
    spirals, rotated rational, many-collinear and near-degenerate parts (every kind),
    and some of them clockwise, offset by 1e9 + 0.5 or scaled by 1e-9 and by 1e3 (not a
    power of two: rounded, then checked simple). Independent of the archive: they keep a
    population large and varied (many concave vertices facing each other across the
    part, as in the archive's parts) in a bare clone."""
    rng = random.Random(seed)
    out = []

    def add(name, P):
        out.append((name, P[::-1] if len(out) % 3 == 1 else P))

    sizes = [8, 12, 16, 20, 24, 28, 30, 36, 44, 52, 60, 26]
    for k, size in enumerate(sizes):
        add(f"two_opt-{k}", polygon(lambda r, size=size: two_opt(r, n=size, integer=k % 3 == 0),
                                    rng.randrange(2 ** 32)))
    for k, (turns, per) in enumerate([(2, 8), (3, 10)]):
        add(f"spiral-{k}", polygon(lambda r: spiral(r, turns, per), rng.randrange(2 ** 32)))
    for k in range(5):
        add(f"rotated_rational-{k}", polygon(rotated_rational, rng.randrange(2 ** 32)))
    for k in range(4):
        add(f"many_collinear-{k}", polygon(many_collinear, rng.randrange(2 ** 32)))
    for k in range(10):
        add(f"near_degenerate-{k}", polygon(lambda r: near_degenerate(r, k % 5),
                                            rng.randrange(2 ** 32)))
    for k in range(2):
        base = polygon(lambda r: two_opt(r, n=r.randint(10, 16)), rng.randrange(2 ** 32))
        out.append((f"two_opt-offset-1e9-{k}", translate(base, 1e9 + 0.5, -(1e9 + 0.5))))
        out.append((f"two_opt-scale-1e-9-{k}", scale(base, 1e-9)))
        out.append((f"two_opt-scale-1e3-{k}", scale(base, 1e3)))
    return [(name, P) for name, P in out if is_simple(P)]


# ----------------------------------------------------------------------------------
# finger sets
# ----------------------------------------------------------------------------------

def _ratio(t) -> tuple[int, int]:
    return Fraction(t).as_integer_ratio()


def edge_finger(i, t):
    num, den = _ratio(t)
    return ("e", i, num, den)


def random_t(rng):
    r = rng.random()
    if r < 0.3:
        return rng.choice(DYADIC_T)
    t = 0.0
    while not 0.0 < t < 1.0:
        t = rng.random()
    return t


def random_fingers(rng, EP: ExactPolygon, k=None):
    """1 to 8 fingers: edge fingers (random or dyadic t, sometimes two on one edge)
    mixed with concave-vertex fingers."""
    rng = _rng(rng)
    # more weight on larger sets, where form closure becomes common
    k = k or rng.choices(range(1, 9), weights=[2, 2, 2, 4, 4, 5, 5, 6])[0]
    concave = EP.concave_vertices()
    fingers = []
    while len(fingers) < k:
        r = rng.random()
        if concave and r < 0.2:
            fingers.append(("v", rng.choice(concave)))
        elif fingers and r < 0.3:
            prev = rng.choice([f for f in fingers])
            if prev[0] == "e":
                fingers.append(edge_finger(prev[1], random_t(rng)))
            else:
                fingers.append(edge_finger(rng.randrange(EP.n), random_t(rng)))
        else:
            fingers.append(edge_finger(rng.randrange(EP.n), random_t(rng)))
    return fingers


def perpendicular_feet(EP: ExactPolygon, P):
    """Edge fingers whose lines of force pass exactly through the point P."""
    out = []
    P = (Fraction(P[0]), Fraction(P[1]))
    for i in range(EP.n):
        (x, y), (dx, dy) = EP.v[i], EP.d[i]
        t = ((P[0] - x) * dx + (P[1] - y) * dy) / (dx * dx + dy * dy)
        if 0 < t < 1:
            out.append(("e", i, t.numerator, t.denominator))
    return out


def concurrent_fingers(rng, EP: ExactPolygon, P, k=None):
    """A random sub-multiset of the perpendicular feet from P (exactly concurrent lines
    of force), or None when fewer than two feet exist."""
    rng = _rng(rng)
    feet = perpendicular_feet(EP, P)
    if len(feet) < 2:
        return None
    k = k or rng.randint(2, min(6, len(feet)))
    fingers = rng.sample(feet, min(k, len(feet)))
    if rng.random() < 0.2:  # the same contact twice
        fingers.append(rng.choice(fingers))
    return fingers
