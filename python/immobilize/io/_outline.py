"""From drawn geometry to one polygon: pieces, loops, the outer boundary, curves.

Vector files (SVG, DXF, WKT, GeoJSON) do not store "a polygon part"; they store drawn
geometry. Every vector reader extracts :class:`Piece` objects in file order and hands
them to :func:`polygon_from_pieces`, which

1. keeps each closed piece as a loop and chains the open pieces end to end into loops
   (:func:`chain_pieces`): two endpoints are joined when they are within the join
   tolerance, the one tolerance of this module (``JOIN_TOLERANCE_RELATIVE``);
2. chooses the outer boundary (:func:`choose_outline`): a loop inside another loop is a
   hole, and holes are refused until the engine supports them; several separate outer
   loops are refused unless the caller chose one (``contour=K``);
3. removes duplicate closing points and builds the :class:`~immobilize.Polygon`, whose
   validation message is reported after the file and the place.

Curved pieces are approximated only on request (``flatten=TOL``): :func:`flatten_bezier`
and :func:`flatten_elliptic_arc` place the fewest evenly spaced points whose chords
stay within ``TOL`` of the curve, by the bounds given in their docs. Everything here is
plain floating point: the readers' constructions (transforms, flattened curves) are
rounded, and the engine then uses the resulting doubles exactly. Straight geometry with
exactly representable coordinates and transforms comes through bit for bit.
"""

from __future__ import annotations

import contextlib
import importlib
import math
import numbers
from dataclasses import dataclass
from decimal import Decimal
from typing import Iterator, Sequence

import numpy as np

from immobilize.errors import ImmobilizeError, InvalidPartError, PartFileError

__all__ = [
    "JOIN_TOLERANCE_RELATIVE",
    "MAX_FLATTEN_SEGMENTS",
    "OutlineError",
    "Piece",
    "Loop",
    "check_read_options",
    "outline_errors",
    "drop_closing_duplicates",
    "chain_pieces",
    "choose_outline",
    "make_polygon",
    "polygon_from_pieces",
    "polygon_from_rings",
    "flatten_bezier",
    "flatten_elliptic_arc",
    "curve_hint",
    "fmt",
]

#: Endpoints of two different pieces (or the two ends of one piece) closer than this
#: fraction of the drawing's bounding-box diagonal are the same point. CAD programs
#: write the shared endpoint of two LINEs from one stored value, so they are normally
#: bit-identical; the tolerance only absorbs the last-digit noise of endpoints that are
#: computed (an ARC's ends from its centre and angles) or written with rounding. It never
#: moves a vertex to a new place: the joined vertex keeps the coordinates of the piece
#: that starts there (in the loop's direction).
JOIN_TOLERANCE_RELATIVE = 1e-9

#: A single curve that would need more segments than this at the requested flatten
#: tolerance is refused (the tolerance is too small for a usable polygon).
MAX_FLATTEN_SEGMENTS = 100_000

Point = tuple[float, float]


class OutlineError(Exception):
    """A problem with the geometry; the message names the place but not the file."""


@dataclass
class Piece:
    """One drawn open or closed polyline, in the part's final coordinates.

    Attributes
    ----------
    points : list of (float, float)
        Vertices in drawing order. A closed piece does not repeat its first point (a
        repeated one is removed later anyway).
    closed : bool
        True when the file says the piece is closed (SVG ``Z``, a ``polygon`` element,
        a closed LWPOLYLINE, a CIRCLE).
    where : str
        The place in the file, for messages: ``<path id="outline">``, ``LINE (handle 2F)``.
    """

    points: list[Point]
    closed: bool
    where: str


@dataclass
class Loop:
    """A closed outline: vertices without a closing duplicate, and where it came from."""

    points: list[Point]
    where: str
    order: int = 0


def fmt(x: float) -> str:
    """Format a coordinate for a message (``10``, ``0.5``, ``1.234567891e-05``)."""
    return f"{x + 0.0:.10g}"   # + 0.0: no "-0" for a negated zero


def _pt(p: Point) -> str:
    return f"({fmt(p[0])}, {fmt(p[1])})"


def check_read_options(flatten, contour) -> tuple[float | None, int | None]:
    """Validate the reader options shared by every format.

    Parameters
    ----------
    flatten : float or None
        Largest distance allowed between a curve and the chords replacing it, in the
        part's length unit; ``None`` refuses curves.
    contour : int or None
        Which outer outline to read (0-based, in file order) when a file has several.

    Returns
    -------
    (flatten, contour)

    Examples
    --------
    >>> check_read_options(0.01, None)
    (0.01, None)
    """
    if flatten is not None:
        if isinstance(flatten, bool) or not isinstance(flatten, numbers.Real) \
                or not math.isfinite(flatten) or flatten <= 0:
            raise ImmobilizeError(
                f"flatten = {flatten!r}: expected a positive tolerance (a length in the "
                "part's unit, such as 0.01)")
        flatten = float(flatten)
    if contour is not None:
        if isinstance(contour, bool) or not isinstance(contour, numbers.Integral) or contour < 0:
            raise ImmobilizeError(
                f"contour = {contour!r}: expected a non-negative outline index (0 is the first)")
        contour = int(contour)
    return flatten, contour


@contextlib.contextmanager
def outline_errors(name: str) -> Iterator[None]:
    """Turn :class:`OutlineError` into :class:`PartFileError` for file ``name``."""
    try:
        yield
    except OutlineError as exc:
        raise PartFileError(name, str(exc)) from None


def curve_hint(units: str | None) -> str:
    """The advice appended to every "curves are refused" message."""
    unit = units or "drawing units"
    return f"give --flatten TOL (Python: flatten=TOL; TOL in {unit}) to replace curves by chords"


def drop_closing_duplicates(points: list[Point]) -> list[Point]:
    """Remove trailing copies of the first point (exact equality).

    Examples
    --------
    >>> drop_closing_duplicates([(0, 0), (1, 0), (0, 1), (0, 0)])
    [(0, 0), (1, 0), (0, 1)]
    """
    points = list(points)
    while len(points) > 1 and points[-1] == points[0]:
        points.pop()
    return points


# -- chaining -----------------------------------------------------------------------

def _extent(pieces: Sequence[Piece]) -> float:
    xs = [p[0] for piece in pieces for p in piece.points if math.isfinite(p[0])]
    ys = [p[1] for piece in pieces for p in piece.points if math.isfinite(p[1])]
    if not xs or not ys:
        return 0.0
    return math.hypot(max(xs) - min(xs), max(ys) - min(ys))


class _EndIndex:
    """Endpoints bucketed on a grid of the join tolerance (exact keys when it is 0)."""

    def __init__(self, tol: float):
        self.tol = tol
        self.cells: dict[tuple, list[tuple[int, int, Point]]] = {}

    def _key(self, p: Point) -> tuple:
        if self.tol <= 0 or not (math.isfinite(p[0]) and math.isfinite(p[1])):
            return ("exact", p[0], p[1])
        return (math.floor(p[0] / self.tol), math.floor(p[1] / self.tol))

    def add(self, piece: int, end: int, p: Point) -> None:
        self.cells.setdefault(self._key(p), []).append((piece, end, p))

    def near(self, p: Point) -> list[tuple[int, int]]:
        key = self._key(p)
        if key[0] == "exact":
            return [(k, e) for k, e, q in self.cells.get(key, ()) if q == p]
        out = []
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for k, e, q in self.cells.get((key[0] + dx, key[1] + dy), ()):
                    if math.hypot(q[0] - p[0], q[1] - p[1]) <= self.tol:
                        out.append((k, e))
        return out


def chain_pieces(pieces: Sequence[Piece], join_tolerance: float | None = None) -> list[Loop]:
    """Turn pieces into closed loops, in file order.

    A closed piece is a loop. Open pieces are chained end to end: every endpoint must
    meet exactly one endpoint of another piece (or the other end of its own piece),
    within ``join_tolerance``. The loop starts with the first piece of the chain in file
    order and follows its drawing direction; later pieces are reversed when needed.

    Parameters
    ----------
    pieces : sequence of Piece
    join_tolerance : float, optional
        Absolute distance under which two endpoints are the same point; by default
        ``JOIN_TOLERANCE_RELATIVE`` times the bounding-box diagonal of the open pieces.

    Returns
    -------
    list of Loop

    Raises
    ------
    OutlineError
        An endpoint that meets no other piece (the outline is not closed), or that
        meets several (the outline branches).

    Examples
    --------
    >>> lines = [Piece([(0, 0), (1, 0)], False, "a"), Piece([(0, 1), (1, 0)], False, "b"),
    ...          Piece([(0, 1), (0, 0)], False, "c")]
    >>> chain_pieces(lines)[0].points
    [(0, 0), (1, 0), (0, 1)]
    """
    loops: list[Loop] = []
    open_pieces: list[tuple[int, Piece]] = []
    for order, piece in enumerate(pieces):
        if len(piece.points) == 0:
            continue
        if piece.closed:
            loops.append(Loop(drop_closing_duplicates(piece.points), piece.where, order))
        elif len(piece.points) >= 2 and piece.points[-1] == piece.points[0]:
            loops.append(Loop(drop_closing_duplicates(piece.points), piece.where, order))
        elif len(piece.points) >= 2:
            open_pieces.append((order, piece))
        # A lone point (an SVG "M x y" with nothing after it) draws nothing.
    if open_pieces:
        loops.extend(_chain_open(open_pieces, join_tolerance))
    loops.sort(key=lambda loop: loop.order)
    return loops


def _chain_open(open_pieces: list[tuple[int, Piece]], join_tolerance: float | None) -> list[Loop]:
    pieces = [piece for _, piece in open_pieces]
    if join_tolerance is None:
        join_tolerance = JOIN_TOLERANCE_RELATIVE * _extent(pieces)
    index = _EndIndex(join_tolerance)
    ends = [(piece.points[0], piece.points[-1]) for piece in pieces]
    for k, (a, b) in enumerate(ends):
        index.add(k, 0, a)
        index.add(k, 1, b)
    partner: dict[tuple[int, int], tuple[int, int]] = {}
    for k in range(len(pieces)):
        for end in (0, 1):
            p = ends[k][end]
            matches = [m for m in index.near(p) if m != (k, end)]
            if not matches:
                other = ends[k][1 - end]
                if end == 0 and not [m for m in index.near(other) if m != (k, 1)]:
                    raise OutlineError(
                        f"{pieces[k].where} is open, from {_pt(p)} to {_pt(other)}, and no "
                        "other piece meets its ends: the outline is not closed")
                raise OutlineError(
                    f"{pieces[k].where} {'starts' if end == 0 else 'ends'} at {_pt(p)}, where "
                    "no other piece starts or ends: the outline is not closed")
            if len(matches) > 1:
                names = ", ".join(pieces[m[0]].where for m in [(k, end)] + matches[:4])
                raise OutlineError(
                    f"{len(matches) + 1} piece ends meet at {_pt(p)} ({names}): an outline "
                    "must not branch")
            partner[(k, end)] = matches[0]
    used = [False] * len(pieces)
    loops = []
    for start in range(len(pieces)):
        if used[start]:
            continue
        points: list[Point] = []
        k, entry = start, 0   # enter piece k at its end `entry`
        count = 0
        while not used[k]:
            used[k] = True
            count += 1
            seq = pieces[k].points if entry == 0 else pieces[k].points[::-1]
            points.extend(seq[:-1])   # the last point is the next piece's first
            exit_end = 1 - entry
            k, entry = partner[(k, exit_end)]
        first = pieces[start]
        where = first.where if count == 1 else f"the loop of {count} pieces from {first.where}"
        loops.append(Loop(points, where, open_pieces[start][0]))
    return loops


# -- the outer boundary ---------------------------------------------------------------
#
# Which loop lies inside which tells holes from separate outlines. It is never a decision
# about a grasp, so plain floating point serves; but a drawing can hold many loops (a
# hostile or mistaken file: 100,000 rectangles), so it is output-sensitive: a loose grid
# hierarchy finds the loops whose bounding boxes could contain a given loop, and the
# ring test (vectorised) runs only on those.

#: Points of an inner loop tested against an outer ring: all of a small loop, an evenly
#: spaced sample of a large one (loops of a valid drawing do not cross, so every point
#: of one is on the same side of another; the majority absorbs shared points).
INSIDE_SAMPLE = 64


class _Rings:
    """Bounding boxes, areas and rings of the loops, with a loose grid for box stabbing."""

    def __init__(self, loops: Sequence[Loop]):
        n = len(loops)
        lengths = np.fromiter((len(loop.points) for loop in loops), dtype=np.int64, count=n)
        self.starts = np.concatenate(([0], np.cumsum(lengths)))
        flat = [p for loop in loops for p in loop.points]
        self.points = np.asarray(flat, dtype=float).reshape(-1, 2)
        box = np.full((n, 4), np.nan)
        area = np.zeros(n)
        some = np.flatnonzero(lengths > 0)
        if len(some):
            at = self.starts[some]
            x, y = self.points[:, 0], self.points[:, 1]
            box[some, 0] = np.minimum.reduceat(x, at)
            box[some, 1] = np.minimum.reduceat(y, at)
            box[some, 2] = np.maximum.reduceat(x, at)
            box[some, 3] = np.maximum.reduceat(y, at)
            # Twice the signed area, each point with the next one of its loop.
            following = np.arange(1, len(x) + 1)
            following[self.starts[some + 1] - 1] = at
            cross = x * y[following] - x[following] * y
            area[some] = np.abs(np.add.reduceat(cross, at))
        area[lengths < 3] = 0.0
        self.box, self.area = box, area
        # The grid: level L has cells of side D / 2^L; a box of size s sits at the finest
        # level whose cells are at least s wide, in the cell holding its centre, so it
        # lies within that cell widened by half a cell each side. A point is then in a
        # box only if the box sits in one of the 3 x 3 cells around the point's cell on
        # some level.
        ok = np.isfinite(box[:, 0]) & (lengths >= 3)
        self.levels: dict[int, dict[tuple[int, int], list[int]]] = {}
        if not ok.any():
            return
        self.x0 = float(box[ok, 0].min())
        self.y0 = float(box[ok, 1].min())
        extent = max(float(box[ok, 2].max()) - self.x0, float(box[ok, 3].max()) - self.y0)
        self.side = extent if extent > 0 and math.isfinite(extent) else 1.0
        self.max_level = max(1, min(40, int(math.log2(max(n, 2))) + 2))
        for i, (xa, ya, xb, yb) in zip(np.flatnonzero(ok).tolist(), box[ok].tolist()):
            size = max(xb - xa, yb - ya)
            level = self.max_level
            if size > 0:
                level = min(self.max_level, max(0, int(math.floor(math.log2(self.side / size)))))
            while level > 0 and self.side / 2.0 ** level < size:   # log2 rounded up
                level -= 1
            cell = self.side / 2.0 ** level
            key = (int((0.5 * (xa + xb) - self.x0) // cell),
                   int((0.5 * (ya + yb) - self.y0) // cell))
            self.levels.setdefault(level, {}).setdefault(key, []).append(i)

    def ring(self, i: int):
        return self.points[self.starts[i]:self.starts[i + 1]]

    def candidates(self, i: int) -> list[int]:
        """Loops whose box contains loop ``i``'s box and whose area is larger."""
        box = self.box[i]
        if not self.levels or not math.isfinite(box[0]):
            return []
        px, py = float(box[0]), float(box[1])   # a corner: any container's box holds it
        found: list[int] = []
        for level, cells in self.levels.items():
            cell = self.side / 2.0 ** level
            cx, cy = int((px - self.x0) // cell), int((py - self.y0) // cell)
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    found.extend(cells.get((cx + dx, cy + dy), ()))
        if not found:
            return []
        js = np.asarray(found)
        b = self.box[js]
        keep = ((b[:, 0] <= box[0]) & (b[:, 1] <= box[1]) & (b[:, 2] >= box[2])
                & (b[:, 3] >= box[3]) & (self.area[js] > self.area[i]) & (js != i))
        return [int(j) for j in js[keep]]

    def inside(self, i: int, j: int) -> bool:
        """Is loop ``i`` inside loop ``j`` (most of its points strictly inside the ring)?"""
        pts, ring = self.ring(i), self.ring(j)
        if len(ring) < 3 or len(pts) < 1 or self.area[i] >= self.area[j]:
            return False
        if len(pts) > INSIDE_SAMPLE:
            pts = pts[np.linspace(0, len(pts) - 1, INSIDE_SAMPLE).astype(int)]
        x1, y1 = ring[:, 0], ring[:, 1]
        x2, y2 = np.roll(x1, -1), np.roll(y1, -1)
        hits = 0
        step = max(1, (1 << 20) // len(ring))
        for s in range(0, len(pts), step):
            x = pts[s:s + step, 0:1]
            y = pts[s:s + step, 1:2]
            # Even-odd ray casting; a point on the ring may go either way.
            crossing = (y1 > y) != (y2 > y)
            with np.errstate(divide="ignore", invalid="ignore"):
                xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
            hits += int(np.count_nonzero(np.count_nonzero(crossing & (x < xc), axis=1) % 2))
        return 2 * hits > len(pts)


def _list(loops: Sequence[Loop], numbered: bool = False, limit: int = 4) -> str:
    names = [f"{i}: {loop.where}" if numbered else loop.where
             for i, loop in enumerate(loops[:limit])]
    if len(loops) > limit:
        names.append(f"and {len(loops) - limit} more")
    return "; ".join(names)


def choose_outline(loops: Sequence[Loop], contour: int | None = None) -> Loop:
    """The outer boundary: the one loop not inside another (or the chosen one).

    Parameters
    ----------
    loops : sequence of Loop
        In file order.
    contour : int, optional
        Index (0-based, in file order) of the outer loop to read when there are several.

    Raises
    ------
    OutlineError
        No loop; a hole inside the chosen outline ("holes are not supported yet");
        several outer loops and no ``contour``; ``contour`` out of range.
    """
    if not loops:
        raise OutlineError("no outline found (this reader takes closed polygons, "
                           "polylines and paths, or pieces that join into loops)")
    if len(loops) == 1:   # no holes and no other outline to look for
        if contour is not None and contour >= 1:
            raise OutlineError(f"contour {contour}: the file has 1 outline (0 to 0)")
        return loops[0]
    rings = _Rings(loops)
    outer = [i for i in range(len(loops))
             if not any(rings.inside(i, j) for j in rings.candidates(i))]
    if contour is None:
        if len(outer) > 1:
            raise OutlineError(
                f"{len(outer)} separate outlines ({_list([loops[i] for i in outer], True)}): "
                "keep one part per file, or choose one with --contour K (Python: contour=K)")
        chosen = outer[0] if outer else 0
    else:
        if contour >= len(outer):
            raise OutlineError(
                f"contour {contour}: the file has {len(outer)} outline"
                f"{'s' if len(outer) != 1 else ''} (0 to {len(outer) - 1})")
        chosen = outer[contour]
    b, c = rings.box, rings.box[chosen]
    near = np.flatnonzero((b[:, 0] >= c[0]) & (b[:, 1] >= c[1]) & (b[:, 2] <= c[2])
                          & (b[:, 3] <= c[3]))
    holes = [loops[int(i)] for i in near if i != chosen and rings.inside(int(i), chosen)]
    if holes:
        raise OutlineError(
            f"{loops[chosen].where} has {len(holes)} inner loop{'s' if len(holes) > 1 else ''} "
            f"({_list(holes)}): holes are not supported yet; give the outer boundary alone")
    return loops[chosen]


def make_polygon(name: str, points: Sequence[Point], units: str | None, where: str | None = None):
    """Build the Polygon; the engine's validation message gets the file and the place.

    ``-0.0`` becomes ``0.0`` (a negated zero must not make two files of the same part
    differ in their bits). Coordinates are taken as the shortest decimals of their
    doubles (:func:`as_decimal`): the decimals the file wrote, whenever it wrote them
    with at most 15 significant digits or as a double's shortest form.
    """
    from immobilize.parts import Polygon

    vertices = [[as_decimal(float(x) + 0.0), as_decimal(float(y) + 0.0)]
                for x, y in drop_closing_duplicates(points)]
    try:
        return Polygon(vertices, units=units)
    except InvalidPartError as exc:
        prefix = f"{where}: " if where else ""
        raise PartFileError(name, f"{prefix}{exc}") from exc


def polygon_from_pieces(name: str, pieces: Sequence[Piece], units: str | None, *,
                        contour: int | None = None, join_tolerance: float | None = None):
    """Chain, choose the outer boundary and build the Polygon (see the module doc)."""
    with outline_errors(name):
        loops = chain_pieces(pieces, join_tolerance)
        loop = choose_outline(loops, contour)
    return make_polygon(name, loop.points, units, loop.where)


def as_decimal(x: float):
    """The decimal a reader's double stands for: its shortest repr (``0.1`` for the
    double nearest 0.1), or the double itself when not finite (the engine names it).

    Examples
    --------
    >>> as_decimal(35.1033)
    Decimal('35.1033')
    """
    return Decimal(repr(x)) if math.isfinite(x) else x


def polygon_from_rings(name: str, outlines: Sequence[tuple[Sequence[Point], int, str]],
                       units: str | None, *, contour: int | None = None):
    """Build the Polygon from formats that say which ring is outer (WKT, GeoJSON).

    Parameters
    ----------
    outlines : sequence of (exterior ring, number of inner rings, where)
        One entry per polygon, in file order; rings may repeat their first point.
    """
    if not outlines:
        raise PartFileError(name, "no polygon found")
    if contour is None:
        if len(outlines) > 1:
            names = "; ".join(f"{i}: {where}" for i, (_, _, where) in enumerate(outlines[:4]))
            if len(outlines) > 4:
                names += f"; and {len(outlines) - 4} more"
            raise PartFileError(
                name, f"{len(outlines)} separate polygons ({names}): keep one part per "
                      "file, or choose one with --contour K (Python: contour=K)")
        contour = 0
    if contour >= len(outlines):
        raise PartFileError(name, f"contour {contour}: the file has {len(outlines)} polygon"
                                  f"{'s' if len(outlines) != 1 else ''}")
    ring, holes, where = outlines[contour]
    if holes:
        raise PartFileError(
            name, f"{where} has {holes} inner ring{'s' if holes > 1 else ''} (holes): holes "
                  "are not supported yet; give the outer boundary alone")
    return make_polygon(name, [tuple(p) for p in ring], units, where)


# -- flattening -----------------------------------------------------------------------

def _segments_needed(count: float, where: str) -> int:
    if math.isnan(count):
        return 1
    m = max(1, math.ceil(count)) if math.isfinite(count) else math.inf
    if m > MAX_FLATTEN_SEGMENTS:
        raise OutlineError(
            f"{where}: flattening needs more than {MAX_FLATTEN_SEGMENTS} segments at this "
            "tolerance; give a larger --flatten TOL")
    return m


def _de_casteljau(ctrl: Sequence[Point], t: float) -> Point:
    pts = list(ctrl)
    while len(pts) > 1:
        pts = [((1 - t) * a[0] + t * b[0], (1 - t) * a[1] + t * b[1]) for a, b in zip(pts, pts[1:])]
    return pts[0]


def flatten_bezier(ctrl: Sequence[Point], tol: float, where: str = "curve") -> list[Point]:
    """Points replacing a Bézier curve of any degree, within ``tol`` of it.

    For a Bézier curve ``B`` of degree ``n`` on ``[0, 1]`` and the chord ``L`` joining its
    ends, ``|B(t) - L(t)| <= n (n - 1) / 8 * max_i |P_i - 2 P_(i+1) + P_(i+2)|``; cutting
    ``[0, 1]`` into ``m`` equal pieces divides the second differences by ``m**2``. So
    ``m = ceil(sqrt(n (n - 1) D / (8 tol)))`` pieces put every point of the curve within
    ``tol`` of its chord and every chord point within ``tol`` of the curve.

    Parameters
    ----------
    ctrl : sequence of (x, y)
        The ``n + 1`` control points.
    tol : float
    where : str
        The place, for the "too many segments" message.

    Returns
    -------
    list of (x, y)
        The points after the start, ending exactly with the last control point.

    Examples
    --------
    >>> pts = flatten_bezier([(0, 0), (1, 2), (2, 0)], 0.1)
    >>> len(pts), pts[-1]
    (4, (2, 0))
    """
    n = len(ctrl) - 1
    if n <= 1:
        return [tuple(ctrl[-1])]
    d = max(math.hypot(a[0] - 2 * b[0] + c[0], a[1] - 2 * b[1] + c[1])
            for a, b, c in zip(ctrl, ctrl[1:], ctrl[2:]))
    m = _segments_needed(math.sqrt(n * (n - 1) * d / (8 * tol)), where)
    out = [_de_casteljau(ctrl, k / m) for k in range(1, m)]
    out.append(tuple(ctrl[-1]))
    return out


def _sigma_max(u: Point, v: Point) -> float:
    # Largest singular value of the 2x2 matrix with columns u and v.
    s = u[0] ** 2 + u[1] ** 2 + v[0] ** 2 + v[1] ** 2
    det = u[0] * v[1] - u[1] * v[0]
    return math.sqrt(max(0.0, (s + math.sqrt(max(0.0, s * s - 4 * det * det))) / 2))


def flatten_elliptic_arc(center: Point, u: Point, v: Point, t0: float, sweep: float,
                         tol: float, end: Point | None = None, where: str = "arc") -> list[Point]:
    """Points replacing the arc ``c + u cos t + v sin t``, ``t`` from ``t0`` to ``t0 + sweep``.

    Any ellipse (circles included, and any affine image of one) has this form with
    conjugate vectors ``u``, ``v``. A chord spanning ``delta`` of ``t`` is within
    ``1 - cos(delta / 2)`` of the unit circle's arc, and the affine map ``[u v]``
    stretches distances by at most its largest singular value ``s``; so pieces with
    ``s (1 - cos(delta / 2)) <= tol`` keep arc and chords within ``tol`` of each other.
    A full turn gets at least three pieces.

    Parameters
    ----------
    center, u, v : (x, y)
    t0, sweep : float
        Start parameter and signed sweep, in radians.
    tol : float
    end : (x, y), optional
        The exact end point as the file gives it; replaces the computed last point.
    where : str

    Returns
    -------
    list of (x, y)
        The points after the start.

    Examples
    --------
    >>> pts = flatten_elliptic_arc((0, 0), (1, 0), (0, 1), 0.0, math.pi, 0.01)
    >>> len(pts)
    12
    """
    s = _sigma_max(u, v)
    if s == 0 or not math.isfinite(s) or not math.isfinite(sweep):
        return [end] if end is not None else []
    ratio = 1 - tol / s
    delta = math.pi if ratio <= -1 else min(math.pi, 2 * math.acos(ratio))
    # A tolerance below the doubles' resolution of the arc: no chord is short enough.
    m = _segments_needed(abs(sweep) / delta if delta > 0 else math.inf, where)
    if abs(sweep) >= 2 * math.pi * (1 - 1e-12):
        m = max(m, 3)
    cx, cy = center
    out = []
    for k in range(1, m + 1):
        t = t0 + sweep * k / m
        ct, st = math.cos(t), math.sin(t)
        out.append((cx + u[0] * ct + v[0] * st, cy + u[1] * ct + v[1] * st))
    if end is not None:
        out[-1] = (float(end[0]), float(end[1]))
    return out


def require(module: str, name: str, what: str):
    """Import an optional reader library, or raise a PartFileError for file `name` that
    says which package the `what` format needs and how to install it."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise PartFileError(
            name, f"reading {what} files needs the {module} package: "
                  "pip install 'immobilize[readers]'") from None
