"""DXF parts: the outline drawn in model space by polylines, lines and (flattened) curves.

Parsing is ezdxf's (1.4); this module turns model-space entities into pieces for
:mod:`immobilize.io._outline`, which chains them and picks the outer boundary.

What becomes the part
    - LWPOLYLINE and 2-D POLYLINE: closed by their flag, or by ending where they start;
      open ones are pieces. Spline-fit POLYLINEs use their fit vertices (the straight
      segments the program draws), never the control frame. 3-D POLYLINEs are read
      when they are flat.
    - LINE: pieces, chained end to end into loops. Endpoints are joined when they are
      within ``JOIN_TOLERANCE_RELATIVE`` (1e-9) of the drawing's size, only so that
      endpoints meant to be equal but written or computed with rounding still meet; the
      joined vertex keeps the coordinates of the piece that starts there.
    - INSERT: the block's entities, placed by ezdxf (nested blocks too).
    - Annotation (TEXT, MTEXT, DIMENSION, HATCH, POINT, LEADER, XLINE, RAY, ...) is
      ignored; any other entity (3DFACE, SOLID, MESH, REGION, ...) is an error naming it.
    - Curves: bulges in polylines, ARC, CIRCLE, ELLIPSE and SPLINE are refused unless
      ``flatten=TOL`` is given. Then circular and elliptical arcs and non-rational
      splines (through their Bézier pieces) are replaced by chords within ``TOL`` by the
      bounds of :mod:`immobilize.io._outline`; rational splines use ezdxf's own
      flattening at ``TOL`` (its criterion: the distance at each segment's midpoint).

Units and coordinates
    The header variable ``$INSUNITS`` names the unit (4 is ``mm``, 1 ``in``, 6 ``m``, ...;
    0 or missing: no unit); coordinates are used as written, never converted. Entities
    with the default extrusion (0, 0, 1) are read as written; others go through their
    object coordinate system. Every point must end up at one height (z): the part lies
    in a plane parallel to XY.

Places in messages
    ``LWPOLYLINE (handle 2F)``; block entities as ``LINE in INSERT (handle 31)``.
"""

from __future__ import annotations

import math
import os

from immobilize.errors import PartFileError
from immobilize.io._outline import (
    OutlineError,
    Piece,
    check_read_options,
    curve_hint,
    flatten_bezier,
    flatten_elliptic_arc,
    fmt,
    outline_errors,
    polygon_from_pieces,
    require,
)

__all__ = ["read_dxf_part", "INSUNITS"]

#: $INSUNITS codes and the unit names reported for them.
INSUNITS = {
    1: "in", 2: "ft", 3: "mi", 4: "mm", 5: "cm", 6: "m", 7: "km", 8: "uin", 9: "mil",
    10: "yd", 11: "angstrom", 12: "nm", 13: "um", 14: "dm", 15: "dam", 16: "hm", 17: "Gm",
    18: "au", 19: "ly", 20: "pc", 21: "us-ft", 22: "us-in", 23: "us-yd", 24: "us-mi",
}

_IGNORED = frozenset({
    "TEXT", "MTEXT", "ATTRIB", "ATTDEF", "DIMENSION", "ARC_DIMENSION",
    "LARGE_RADIAL_DIMENSION", "LEADER", "MLEADER", "MULTILEADER", "HATCH", "MPOLYGON",
    "POINT", "VIEWPORT", "IMAGE", "WIPEOUT", "TOLERANCE", "ACAD_TABLE", "SHAPE",
    "PDFUNDERLAY", "DWFUNDERLAY", "DGNUNDERLAY", "OLE2FRAME", "XLINE", "RAY",
})
_SPLINE_FRAME_CONTROL_POINT = 16
#: Entities of model space once every INSERT (and MINSERT grid) is expanded. Eight
#: nested blocks of ten INSERTs each are 10^8 entities from a small file; the count is
#: made on the block table first, without expanding anything.
MAX_DXF_ENTITIES = 1_000_000
#: Blocks nested in blocks, deeper than this, are refused.
MAX_DXF_BLOCK_DEPTH = 32
_FULL_TURN = 2 * math.pi


def _ezdxf(name: str):
    return require("ezdxf", name, "DXF")


def read_dxf_part(path: str | os.PathLike, *, flatten: float | None = None,
                  contour: int | None = None, join_tolerance: float | None = None):
    """Read a polygon part from the model space of a DXF drawing.

    Parameters
    ----------
    path : str or path-like
    flatten : float, optional
        Replace curves (bulges, ARC, CIRCLE, ELLIPSE, SPLINE) by chords within this
        distance, in drawing units; without it, curves are an error.
    contour : int, optional
        Which outer outline to read (0-based, in file order) when there are several.
    join_tolerance : float, optional
        Absolute distance under which endpoints are joined (default: 1e-9 of the
        drawing's size).

    Returns
    -------
    Polygon

    Raises
    ------
    PartFileError
        ``part.dxf: malformed DXF: ...``, ``part.dxf: LWPOLYLINE (handle 2F): segment 2
        has bulge 0.5, an arc; give --flatten TOL ...``, an unsupported entity, holes,
        several outlines, or the engine's validation message after the entity.

    Examples
    --------
    >>> from immobilize.io import read_dxf_part
    >>> part = read_dxf_part("bracket.dxf")  # doctest: +SKIP
    """
    flatten, contour = check_read_options(flatten, contour)
    name = os.fspath(path)
    ezdxf = _ezdxf(name)
    try:
        doc = ezdxf.readfile(name)
    except OSError as exc:
        if exc.errno is not None or isinstance(exc, FileNotFoundError):
            raise PartFileError(name, f"cannot read file: {exc.strerror or exc}") from None
        raise PartFileError(name, "not a DXF file (no DXF structure found)") from None
    except Exception as exc:  # noqa: BLE001 - ezdxf raises assorted types on bad input
        detail = " ".join(str(exc).split()) or "the file ends early or is inconsistent"
        raise PartFileError(name, f"malformed DXF: {type(exc).__name__}: {detail}") from None
    code = doc.header.get("$INSUNITS", 0)
    units = INSUNITS.get(code) if isinstance(code, int) else None
    reader = _Reader(flatten, units)
    with outline_errors(name):
        _check_expansion(doc)
        for entity in doc.modelspace():
            reader.entity(entity)
    return polygon_from_pieces(name, reader.pieces, units, contour=contour,
                               join_tolerance=join_tolerance)


def _check_expansion(doc) -> None:
    """Refuse a drawing whose INSERTs expand to too many entities, nest too deeply or
    insert a block into itself; before ezdxf expands anything. Each block's size is
    measured once."""
    sizes: dict[str, int] = {}

    def block_size(name: str, path: list[str]) -> int:
        if name in sizes:
            return sizes[name]
        if name in path:
            chain = " -> ".join(f'"{b}"' for b in path[path.index(name):] + [name])
            raise OutlineError(f"block {chain} inserts itself")
        if len(path) >= MAX_DXF_BLOCK_DEPTH:
            raise OutlineError(f'blocks nested more than {MAX_DXF_BLOCK_DEPTH} deep (at block "{name}")')
        block = doc.blocks.get(name)
        total = 0 if block is None else entities_size(block, path + [name])
        sizes[name] = total
        return total

    def entities_size(entities, path: list[str]) -> int:
        total = 0
        for e in entities:
            if e.dxftype() == "INSERT":
                total += max(1, e.mcount) * block_size(e.dxf.name, path)
            else:
                total += 1
        return total

    total = 0
    for e in doc.modelspace():
        if e.dxftype() != "INSERT":
            total += 1
            continue
        inserted = max(1, e.mcount) * block_size(e.dxf.name, [])
        total += inserted
        if total > MAX_DXF_ENTITIES:
            raise OutlineError(
                f'INSERT (handle {e.dxf.handle}) of block "{e.dxf.name}" expands to {inserted} '
                f"entities: model space would hold more than {MAX_DXF_ENTITIES}")
    if total > MAX_DXF_ENTITIES:
        raise OutlineError(f"model space holds more than {MAX_DXF_ENTITIES} entities")


class _Reader:
    def __init__(self, flatten: float | None, units: str | None):
        self.flatten = flatten
        self.units = units
        self.pieces: list[Piece] = []
        self.height: tuple[float, str] | None = None

    # -- entities -----------------------------------------------------------------

    def entity(self, e, where: str | None = None, depth: int = 0) -> None:
        kind = e.dxftype()
        if where is None:
            where = f"{kind} (handle {e.dxf.handle})"
        if kind in _IGNORED:
            return
        handler = {
            "LINE": self._line, "LWPOLYLINE": self._lwpolyline, "POLYLINE": self._polyline,
            "INSERT": self._insert, "ARC": self._arc, "CIRCLE": self._circle,
            "ELLIPSE": self._ellipse, "SPLINE": self._spline,
        }.get(kind)
        if handler is None:
            raise OutlineError(f"{where}: {kind} entities are not supported (this reader "
                               "takes LWPOLYLINE, POLYLINE, LINE, and with --flatten ARC, "
                               "CIRCLE, ELLIPSE, SPLINE)")
        handler(e, where, depth)

    def _insert(self, e, where: str, depth: int) -> None:
        if depth > MAX_DXF_BLOCK_DEPTH:   # measured by _check_expansion; kept as a guard
            raise OutlineError(f"{where}: blocks nested more than {MAX_DXF_BLOCK_DEPTH} deep")
        inserts = list(e.multi_insert()) if e.mcount > 1 else [e]
        for insert in inserts:
            for child in insert.virtual_entities():
                self.entity(child, f"{child.dxftype()} in {where}", depth + 1)

    def _line(self, e, where: str, depth: int) -> None:
        self.add([self.wcs(e.dxf.start, where), self.wcs(e.dxf.end, where)], False, where)

    def _lwpolyline(self, e, where: str, depth: int) -> None:
        vertices = [(float(x), float(y), float(b)) for x, y, b in e.get_points("xyb")]
        elevation = float(e.dxf.elevation)
        local = self._with_bulges(vertices, bool(e.closed), where)
        ocs = self._ocs(e)
        self.add([self.wcs((x, y, elevation), where, ocs) for x, y in local], bool(e.closed), where)

    def _polyline(self, e, where: str, depth: int) -> None:
        if e.is_poly_face_mesh or e.is_polygon_mesh:
            raise OutlineError(f"{where}: polygon and polyface meshes are not supported")
        drawn = [v for v in e.vertices if not v.dxf.flags & _SPLINE_FRAME_CONTROL_POINT]
        if e.is_3d_polyline:
            self.add([self.wcs(v.dxf.location, where) for v in drawn], e.is_closed, where)
            return
        elevation = float(e.dxf.elevation.z)
        vertices = [(float(v.dxf.location.x), float(v.dxf.location.y), float(v.dxf.bulge))
                    for v in drawn]
        local = self._with_bulges(vertices, e.is_closed, where)
        ocs = self._ocs(e)
        self.add([self.wcs((x, y, elevation), where, ocs) for x, y in local], e.is_closed, where)

    def _arc(self, e, where: str, depth: int) -> None:
        self.need_flatten(where, "an ARC")
        start = math.radians(float(e.dxf.start_angle))
        sweep = math.radians((float(e.dxf.end_angle) - float(e.dxf.start_angle)) % 360.0)
        self._circle_like(e, where, start, sweep or _FULL_TURN)

    def _circle(self, e, where: str, depth: int) -> None:
        self.need_flatten(where, "a CIRCLE")
        self._circle_like(e, where, 0.0, _FULL_TURN)

    def _circle_like(self, e, where: str, start: float, sweep: float) -> None:
        c, r = e.dxf.center, float(e.dxf.radius)
        first = (c.x + r * math.cos(start), c.y + r * math.sin(start))
        local = [first] + flatten_elliptic_arc((c.x, c.y), (r, 0.0), (0.0, r), start, sweep,
                                               self.flatten, where=where)
        closed = sweep == _FULL_TURN
        if closed:
            local.pop()
        ocs = self._ocs(e)
        self.add([self.wcs((x, y, float(c.z)), where, ocs) for x, y in local], closed, where)

    def _ellipse(self, e, where: str, depth: int) -> None:
        self.need_flatten(where, "an ELLIPSE")
        tool = e.construction_tool()
        c, u, v = tool.center, tool.major_axis, tool.minor_axis
        if u.z != 0 or v.z != 0:
            raise OutlineError(f"{where}: not parallel to the XY plane")
        start = float(tool.start_param)
        sweep = (float(tool.end_param) - start) % _FULL_TURN
        sweep = sweep if sweep > 1e-12 else _FULL_TURN
        closed = sweep == _FULL_TURN
        first = (c.x + u.x * math.cos(start) + v.x * math.sin(start),
                 c.y + u.y * math.cos(start) + v.y * math.sin(start))
        points = [first] + flatten_elliptic_arc((c.x, c.y), (u.x, u.y), (v.x, v.y), start,
                                                sweep, self.flatten, where=where)
        if closed:
            points.pop()
        self.add([self.wcs((x, y, float(c.z)), where) for x, y in points], closed, where)

    def _spline(self, e, where: str, depth: int) -> None:
        self.need_flatten(where, "a SPLINE")
        tool = e.construction_tool()
        if tool.is_rational:
            points3 = list(e.flattening(self.flatten))
        else:
            points3, z = [], None
            for ctrl in tool.bezier_decomposition():
                zs = {float(p.z) for p in ctrl}
                z = min(zs) if z is None else z
                if zs != {z}:
                    raise OutlineError(f"{where}: not parallel to the XY plane")
                if not points3:
                    points3.append((float(ctrl[0].x), float(ctrl[0].y), z))
                flat = flatten_bezier([(float(p.x), float(p.y)) for p in ctrl],
                                      self.flatten, where)
                points3.extend((x, y, z) for x, y in flat)
        closed = bool(e.closed)
        points = [self.wcs(p, where) for p in points3]
        if closed and len(points) > 1 and points[-1] == points[0]:
            points.pop()
        self.add(points, closed, where)

    # -- helpers --------------------------------------------------------------------

    def need_flatten(self, where: str, what: str) -> None:
        if self.flatten is None:
            raise OutlineError(f"{where} is curved ({what}); {curve_hint(self.units)}")

    def _with_bulges(self, vertices, closed: bool, where: str) -> list[tuple[float, float]]:
        n = len(vertices)
        out: list[tuple[float, float]] = []
        for i, (x, y, bulge) in enumerate(vertices):
            out.append((x, y))
            if bulge == 0 or (not closed and i == n - 1) or n < 2:
                continue
            if self.flatten is None:
                raise OutlineError(
                    f"{where}: segment {i} (from vertex {i}) has bulge {fmt(bulge)}, an arc; "
                    f"{curve_hint(self.units)}")
            nx, ny, _ = vertices[(i + 1) % n]
            out.extend(_bulge_points((x, y), (nx, ny), bulge, self.flatten, where)[:-1])
        return out

    @staticmethod
    def _ocs(e):
        extrusion = e.dxf.get("extrusion", None)
        if extrusion is None or tuple(extrusion) == (0.0, 0.0, 1.0):
            return None
        from ezdxf.math import OCS

        return OCS(extrusion)

    def wcs(self, p, where: str, ocs=None) -> tuple[float, float]:
        if ocs is not None:
            p = ocs.to_wcs(p)
        x, y = float(p[0]), float(p[1])
        z = float(p[2]) if len(p) > 2 else 0.0
        if self.height is None:
            self.height = (z, where)
        elif z != self.height[0]:
            raise OutlineError(
                f"{where} lies at z = {fmt(z)} and {self.height[1]} at z = "
                f"{fmt(self.height[0])}: the part must lie in one plane parallel to XY")
        return (x, y)

    def add(self, points, closed: bool, where: str) -> None:
        self.pieces.append(Piece(points, closed, where))


def _bulge_points(p, q, bulge: float, tol: float, where: str) -> list[tuple[float, float]]:
    """Points after ``p`` on the arc from ``p`` to ``q`` with this bulge (ending at ``q``).

    The bulge is ``tan(theta / 4)`` for the included angle ``theta``, positive
    counter-clockwise; the centre lies ``(L / 2) (1 - b**2) / (2 b)`` to the left of the
    chord's midpoint (``L`` the chord length).
    """
    dx, dy = q[0] - p[0], q[1] - p[1]
    chord = math.hypot(dx, dy)
    if chord == 0:
        return [q]
    theta = 4 * math.atan(bulge)
    offset = (chord / 2) * (1 - bulge * bulge) / (2 * bulge)
    cx = (p[0] + q[0]) / 2 - dy / chord * offset
    cy = (p[1] + q[1]) / 2 + dx / chord * offset
    r = math.hypot(p[0] - cx, p[1] - cy)
    t0 = math.atan2(p[1] - cy, p[0] - cx)
    return flatten_elliptic_arc((cx, cy), (r, 0.0), (0.0, r), t0, theta, tol, q, where)
