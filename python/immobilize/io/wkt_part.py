"""WKT parts: one ``POLYGON`` (or a ``MULTIPOLYGON`` with one member).

Parsing is shapely's (2.2, GEOS's WKT reader, which reads each decimal as the nearest
double, like Python's ``float``). The exterior ring is the part, in the order written
(either orientation), without its closing point. Inner rings (holes) are refused until
holes are supported; a ``MULTIPOLYGON`` with several members needs ``contour=K``. Other
geometry types are refused. ``Z`` coordinates are accepted when every point has the
same z (it is dropped). WKT carries no unit: the part has none.
"""

from __future__ import annotations

import os
import warnings

from immobilize.errors import PartFileError
from immobilize.io._outline import check_read_options, fmt, polygon_from_rings, require

__all__ = ["read_wkt_part"]


def _shapely(name: str):
    return require("shapely", name, "WKT")


def read_wkt_part(path: str | os.PathLike, *, flatten: float | None = None,
                  contour: int | None = None):
    """Read a polygon part from a WKT file.

    Parameters
    ----------
    path : str or path-like
    flatten : float, optional
        Accepted for uniformity with the other readers; WKT has no curves here.
    contour : int, optional
        Which member of a MULTIPOLYGON to read (0-based).

    Returns
    -------
    Polygon

    Raises
    ------
    PartFileError
        ``part.wkt: malformed WKT: ParseException: Expected word but encountered end of
        stream``, ``part.wkt: POLYGON has 1 inner ring (holes): holes are not supported
        yet; ...``, or the engine's validation message.

    Examples
    --------
    >>> from immobilize.io import read_wkt_part
    >>> part = read_wkt_part("bracket.wkt")  # doctest: +SKIP
    """
    flatten, contour = check_read_options(flatten, contour)
    name = os.fspath(path)
    shapely = _shapely(name)
    try:
        with open(path, encoding="utf-8-sig") as stream:
            text = stream.read()
    except OSError as exc:
        raise PartFileError(name, f"cannot read file: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise PartFileError(name, f"not UTF-8 text (byte {exc.start})") from None
    if not text.strip():
        raise PartFileError(name, "empty file: expected a WKT POLYGON")
    try:
        with warnings.catch_warnings():
            # A number beyond the doubles (1e309) reads as inf with numpy's "overflow"
            # warning, a second line on standard error; the non-finite vertex is refused
            # below, naming it.
            warnings.simplefilter("ignore", RuntimeWarning)
            geometry = shapely.from_wkt(text.strip())
    except shapely.errors.ShapelyError as exc:
        raise PartFileError(name, f"malformed WKT: {' '.join(str(exc).split())}") from None
    kind = geometry.geom_type
    if kind == "Polygon":
        members = [(geometry, "POLYGON")]
    elif kind == "MultiPolygon":
        members = [(g, f"MULTIPOLYGON member {i}") for i, g in enumerate(geometry.geoms)]
    else:
        raise PartFileError(name, f"{kind.upper()}: expected a POLYGON (or a MULTIPOLYGON)")
    outlines = []
    for polygon, where in members:
        if polygon.is_empty:
            raise PartFileError(name, f"{where} is empty")
        coords = shapely.get_coordinates(polygon.exterior, include_z=polygon.has_z)
        if polygon.has_z:
            heights = set(coords[:, 2].tolist())
            if len(heights) > 1:
                low, high = min(heights), max(heights)
                raise PartFileError(name, f"{where}: z varies from {fmt(low)} to {fmt(high)}: "
                                          "the part must be flat")
        ring = [(x, y) for x, y in coords[:, :2].tolist()]
        outlines.append((ring, len(polygon.interiors), where))
    return polygon_from_rings(name, outlines, None, contour=contour)
