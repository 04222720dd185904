"""JSON polygon parts.

Accepted shapes (FORMATS.md):

- ``{"type": "polygon", "vertices": [[x, y], ...], "units": "mm"}`` (``type`` and
  ``units`` optional);
- a bare list of ``[x, y]`` pairs;
- a list of contours, each a list of ``[x, y]`` pairs, as in the interesting-polygon
  archive: the first contour is the outer boundary, the others are holes. A single
  contour is read as the polygon; holes are refused until the engine supports them.

This module checks only the structure of the JSON. Geometric validity (at least three
vertices, finite coordinates, no repeated vertex, no zero-length edge, no
self-intersection) is the engine's job: its message is reported with the file name in
front. Python's ``json`` accepts ``NaN`` and ``Infinity`` and reads ``1e400`` as
infinity; those reach the engine, which reports the vertex.
"""

from __future__ import annotations

import decimal
import json
import math
import os
from decimal import Decimal
from numbers import Real
from typing import Any

from immobilize.errors import InvalidPartError, PartFileError

__all__ = ["read_json_part", "vertices_from_json"]



def _known_types() -> tuple[str, ...]:
    """The part file ``"type"`` names of the part kinds this version reads."""
    import immobilize.parts  # noqa: F401  (defines Polygon, registering "polygon")
    from immobilize.part import PART_KINDS

    return tuple(PART_KINDS)


def _part_class(data: Any):
    """The part class the parsed JSON's ``"type"`` names (``"polygon"`` when absent)."""
    from immobilize.part import PART_KINDS

    kind = data.get("type", "polygon") if isinstance(data, dict) else "polygon"
    if kind not in _known_types():
        raise _Structure(
            f"\"type\": unknown part type {_show(kind)} (this version reads "
            + ", ".join(f'"{k}"' for k in _known_types()) + ")")
    return PART_KINDS[kind]


class _Structure(Exception):
    """The JSON parses but is not a part; the message says where, without the file."""


def read_json_part(path: str | os.PathLike):
    """Read a JSON part file: the part class its ``"type"`` names builds the part.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    Part
        A :class:`~immobilize.Polygon` for ``"type": "polygon"`` (or no type).

    Raises
    ------
    PartFileError
        ``part.json: cannot read file: No such file or directory``,
        ``part.json:3:14: malformed JSON: Expecting ',' delimiter``,
        ``part.json: vertex 2: expected [x, y], got "abc"``, or the engine's validation
        message after the file name.

    Examples
    --------
    >>> from immobilize.io import read_json_part
    >>> part = read_json_part("examples/bracket.json")  # doctest: +SKIP
    """
    name = os.fspath(path)
    try:
        with open(path, encoding="utf-8-sig") as stream:
            text = stream.read()
    except OSError as exc:
        raise PartFileError(name, f"cannot read file: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise PartFileError(name, f"not UTF-8 text (byte {exc.start})") from None
    try:
        # Decimals stay the decimals the file writes (docs/formats.md, Exactness).
        data = json.loads(text, parse_float=_decimal)
    except json.JSONDecodeError as exc:
        raise PartFileError(name, f"malformed JSON: {exc.msg}", exc.lineno, exc.colno) from None
    except RecursionError:
        raise PartFileError(name, "malformed JSON: nested too deeply") from None
    except ValueError:
        # Plain ValueError: an integer longer than Python's digit limit (4300).
        raise PartFileError(name, "malformed JSON: a number has too many digits") from None
    try:
        return _part_class(data).from_json(data)
    except _Structure as exc:
        raise PartFileError(name, str(exc)) from None
    except InvalidPartError as exc:
        raise PartFileError(name, str(exc)) from exc


def vertices_from_json(data: Any) -> tuple[list[list[float]], str | None]:
    """Extract ``(vertices, units)`` from parsed JSON.

    Parameters
    ----------
    data : object
        What ``json.load`` returned.

    Returns
    -------
    vertices : list of [x, y]
        ``decimal.Decimal`` for the decimals and integers of the text (``json.loads``
        with ``parse_float=Decimal``), floats for values beyond the doubles.
    units : str or None

    Examples
    --------
    >>> vertices_from_json({"vertices": [[0, 0], [1, 0], [0, 1]], "units": "mm"})[0][1]
    [Decimal('1'), Decimal('0')]
    >>> vertices_from_json([[[0, 0], [1, 0], [0, 1]]])[0][2]
    [Decimal('0'), Decimal('1')]
    """
    if isinstance(data, dict):
        kind = data.get("type", "polygon")
        if kind not in _known_types():
            raise _Structure(
                f"\"type\": unknown part type {_show(kind)} (this version reads "
                + ", ".join(f'"{k}"' for k in _known_types()) + ")")
        if "vertices" not in data:
            raise _Structure('missing "vertices": expected a list of [x, y] pairs')
        units = data.get("units")
        if units is not None and not isinstance(units, str):
            raise _Structure(f"\"units\": expected a string such as \"mm\", got {_show(units)}")
        if units is not None and (not units.isprintable() or len(units) > 32):
            # It is echoed to terminals: no control characters, no essays.
            raise _Structure(f"\"units\": expected a short unit name such as \"mm\", got {_show(units)}")
        return _pairs(data["vertices"], '"vertices"', ""), units
    if isinstance(data, list):
        if data and isinstance(data[0], list) and data[0] and isinstance(data[0][0], list):
            return _contours(data), None
        return _pairs(data, "the part", ""), None
    raise _Structure(
        'expected a part object {"type": "polygon", "vertices": [...]} or a list of '
        f"[x, y] pairs, got {_show(data)}")


def _contours(data: list) -> list[list[float]]:
    if len(data) > 1:
        holes = len(data) - 1
        raise _Structure(
            f"{len(data)} contours (the outer boundary and {holes} "
            f"hole{'s' if holes > 1 else ''}): parts with holes are not supported yet; "
            "give the outer contour alone")
    return _pairs(data[0], "contour 0", "contour 0, ")


def _pairs(value: Any, what: str, place: str) -> list[list[float]]:
    if not isinstance(value, list):
        raise _Structure(f"{place}{what}: expected a list of [x, y] pairs, got {_show(value)}")
    out = []
    for i, vertex in enumerate(value):
        if not isinstance(vertex, list) or len(vertex) != 2:
            raise _Structure(f"{place}vertex {i}: expected [x, y], got {_show(vertex)}")
        out.append([_coordinate(c, f"{place}vertex {i}", axis)
                    for c, axis in zip(vertex, "xy")])
    return out


def _coordinate(value: Any, where: str, axis: str) -> float | Decimal:
    if isinstance(value, Decimal):
        # Beyond the doubles (1e400): infinity, which the engine reports by vertex.
        return value if abs(value) < _HUGE else (math.inf if value > 0 else -math.inf)
    if isinstance(value, bool) or not isinstance(value, Real):
        raise _Structure(f"{where}: {axis} = {_show(value)} is not a number")
    if isinstance(value, int) and abs(value) < 2**53:
        return Decimal(value)  # exact, and a decimal beside the others
    try:
        return float(value)
    except OverflowError:
        # An integer beyond the double range: the engine reports it as non-finite,
        # exactly as it does for 1e400, which json already turned into infinity.
        return math.inf if value > 0 else -math.inf


def _decimal(text: str) -> Decimal | float:
    """A JSON number with a fraction or an exponent: its decimal, or the nearest double
    when the exponent is beyond what ``decimal`` holds (``1e999999999999999999``)."""
    try:
        return Decimal(text)
    except decimal.InvalidOperation:
        return float(text)


#: Decimals at least this large are beyond the doubles.
_HUGE = Decimal("1.8e308")


def _plain(value: Any) -> Any:
    """JSON text for what ``parse_float=Decimal`` made (error messages echo values)."""
    if isinstance(value, Decimal):
        return float(value)
    raise TypeError(type(value).__name__)


def _show(value: Any, limit: int = 40) -> str:
    text = json.dumps(value, allow_nan=True, default=_plain)
    return text if len(text) <= limit else text[: limit - 3] + "..."
