"""GeoJSON parts: a ``Polygon``, or a Feature / FeatureCollection holding one polygon.

GeoJSON (RFC 7946) is JSON, parsed by Python's ``json``; this module checks the
structure and reports where it is wrong (``features[1].geometry.coordinates[0][3]``).

- Accepted: a ``Polygon`` geometry; a ``MultiPolygon`` (each member is one outline); a
  ``Feature`` whose geometry is one of those; a ``FeatureCollection`` of such features.
  Every polygon in the file is an outline, in file order: exactly one is expected, or
  ``contour=K`` picks one. Other geometry types (and null geometries) are refused.
- The exterior ring (the first) is the part, in the order written, either orientation;
  the closing point may be repeated (as RFC 7946 asks) or not. Inner rings (holes) are
  refused until holes are supported.
- Positions are ``[x, y]``, or ``[x, y, z]`` with the same z everywhere (dropped).
  Coordinates are plane coordinates in the part's unit, not longitude and latitude.
- Units: a ``"units"`` string in the Feature's ``properties``, or a top-level
  ``"units"`` member; none by default.
"""

from __future__ import annotations

import json
import math
import os
from numbers import Real
from typing import Any

from immobilize.errors import PartFileError
from immobilize.io._outline import check_read_options, polygon_from_rings

__all__ = ["read_geojson_part"]


class _Structure(Exception):
    """The JSON parses but is not a GeoJSON polygon; the message says where."""


def read_geojson_part(path: str | os.PathLike, *, flatten: float | None = None,
                      contour: int | None = None):
    """Read a polygon part from a GeoJSON file.

    Parameters
    ----------
    path : str or path-like
    flatten : float, optional
        Accepted for uniformity with the other readers; GeoJSON has no curves.
    contour : int, optional
        Which polygon to read (0-based, in file order) when the file has several.

    Returns
    -------
    Polygon

    Raises
    ------
    PartFileError
        ``part.geojson:4:7: malformed JSON: ...``, ``part.geojson: features[0].geometry:
        LineString is not a polygon``, holes, several polygons, or the engine's message.

    Examples
    --------
    >>> from immobilize.io import read_geojson_part
    >>> part = read_geojson_part("bracket.geojson")  # doctest: +SKIP
    """
    flatten, contour = check_read_options(flatten, contour)
    name = os.fspath(path)
    try:
        with open(path, encoding="utf-8-sig") as stream:
            text = stream.read()
    except OSError as exc:
        raise PartFileError(name, f"cannot read file: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise PartFileError(name, f"not UTF-8 text (byte {exc.start})") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise PartFileError(name, f"malformed JSON: {exc.msg}", exc.lineno, exc.colno) from None
    except (RecursionError, ValueError):
        raise PartFileError(name, "malformed JSON: nested too deeply, or a number too "
                                  "long") from None
    try:
        outlines, units = _outlines(data)
    except _Structure as exc:
        raise PartFileError(name, str(exc)) from None
    return polygon_from_rings(name, outlines, units, contour=contour)


def _outlines(data: Any):
    if not isinstance(data, dict):
        raise _Structure(f"expected a GeoJSON object, got {_show(data)}")
    kind = data.get("type")
    units = _units(data.get("units"), "units")
    outlines: list = []
    if kind == "FeatureCollection":
        features = data.get("features")
        if not isinstance(features, list):
            raise _Structure('"features": expected a list of Features')
        for i, feature in enumerate(features):
            units = _merge(units, _feature(feature, f"features[{i}]", outlines), f"features[{i}]")
    elif kind == "Feature":
        units = _merge(units, _feature(data, "the Feature", outlines), "the Feature")
    else:
        _geometry(data, "the geometry", outlines)
    return outlines, units


def _feature(feature: Any, where: str, outlines: list) -> str | None:
    if not isinstance(feature, dict) or feature.get("type") != "Feature":
        raise _Structure(f"{where}: expected a Feature, got {_show(feature)}")
    properties = feature.get("properties") or {}
    units = _units(properties.get("units") if isinstance(properties, dict) else None,
                   f"{where}.properties.units")
    _geometry(feature.get("geometry"), f"{where}.geometry", outlines)
    return units


def _geometry(geometry: Any, where: str, outlines: list) -> None:
    if geometry is None:
        raise _Structure(f"{where} is null: expected a Polygon")
    if not isinstance(geometry, dict):
        raise _Structure(f"{where}: expected a geometry object, got {_show(geometry)}")
    kind = geometry.get("type")
    coordinates = geometry.get("coordinates")
    if kind == "Polygon":
        outlines.append(_polygon(coordinates, f"{where}.coordinates"))
    elif kind == "MultiPolygon":
        if not isinstance(coordinates, list):
            raise _Structure(f"{where}.coordinates: expected a list of polygons")
        for i, polygon in enumerate(coordinates):
            outlines.append(_polygon(polygon, f"{where}.coordinates[{i}]"))
    elif isinstance(kind, str):
        raise _Structure(f"{where}: {kind} is not a polygon (expected Polygon or MultiPolygon)")
    else:
        raise _Structure(f'{where}: missing "type" (expected "Polygon", "Feature" or '
                         '"FeatureCollection")')


def _polygon(rings: Any, where: str):
    if not isinstance(rings, list) or not rings:
        raise _Structure(f"{where}: expected a list of rings (the exterior first)")
    ring = _ring(rings[0], f"{where}[0]")
    return ring, len(rings) - 1, where


def _ring(ring: Any, where: str) -> list[tuple[float, float]]:
    if not isinstance(ring, list):
        raise _Structure(f"{where}: expected a list of positions [x, y]")
    out, heights = [], set()
    for i, position in enumerate(ring):
        if not isinstance(position, list) or len(position) not in (2, 3):
            raise _Structure(f"{where}[{i}]: expected [x, y], got {_show(position)}")
        values = [_number(v, f"{where}[{i}]", axis) for v, axis in zip(position, "xyz")]
        if len(values) == 3:
            heights.add(values[2])
        out.append((values[0], values[1]))
    if len(heights) > 1:
        raise _Structure(f"{where}: z varies from {min(heights)} to {max(heights)}: "
                         "the part must be flat")
    return out


def _number(value: Any, where: str, axis: str) -> float:
    if isinstance(value, bool) or not isinstance(value, Real):
        raise _Structure(f"{where}: {axis} = {_show(value)} is not a number")
    try:
        return float(value)
    except OverflowError:
        return math.inf if value > 0 else -math.inf


def _units(value: Any, where: str) -> str | None:
    if value is None or isinstance(value, str):
        return value
    raise _Structure(f'{where}: expected a string such as "mm", got {_show(value)}')


def _merge(units: str | None, more: str | None, where: str) -> str | None:
    if more is None or units == more:
        return units
    if units is None:
        return more
    raise _Structure(f'{where}: units "{more}" differ from "{units}"')


def _show(value: Any, limit: int = 40) -> str:
    text = json.dumps(value, allow_nan=True)
    return text if len(text) <= limit else text[: limit - 3] + "..."
