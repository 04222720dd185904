"""CSV parts: one vertex ``x,y`` per line.

The format::

    # bracket, drawn in millimetres
    # units: mm
    x,y
    0,0
    26,0
    ...

- Comma-separated (Python's ``csv`` module: fields may be quoted); spaces around a field
  are ignored. Blank lines, and lines whose first character other than a space is
  ``#``, are skipped.
- A comment ``# units: <unit>`` (the word ``units`` in any case) gives the part's unit;
  without one the part has none.
- The first row may be the header ``x,y`` (any case). Every other row is exactly two
  decimal numbers (``12``, ``-0.5``, ``1.5e-3``), read as the nearest double.
- The vertices are the rows in order, either orientation; a last row repeating the
  first is a closing point and is dropped.

Errors name the line: ``part.csv:7: y = "abc" is not a number``; the engine's
validation message gets the lines of the vertices it names.
"""

from __future__ import annotations

import csv
import math
import os
from decimal import Decimal, InvalidOperation
import re

from immobilize.errors import InvalidPartError, PartFileError
from immobilize.io._outline import check_read_options

__all__ = ["read_csv_part"]

_NUMBER = re.compile(r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?")
_UNITS = re.compile(r"#\s*units\s*[:=]\s*(\S+)\s*$", re.IGNORECASE)


def read_csv_part(path: str | os.PathLike, *, flatten: float | None = None,
                  contour: int | None = None):
    """Read a polygon part from a CSV file of vertices.

    Parameters
    ----------
    path : str or path-like
    flatten : float, optional
        Accepted for uniformity with the other readers; a CSV file has no curves.
    contour : int, optional
        Only 0 (or None): a CSV file holds one outline.

    Returns
    -------
    Polygon

    Raises
    ------
    PartFileError
        ``part.csv:4: expected two numbers x,y, got 3 fields``, or the engine's
        validation message followed by the lines of the vertices it names.

    Examples
    --------
    >>> from immobilize.io import read_csv_part
    >>> part = read_csv_part("bracket.csv")  # doctest: +SKIP
    """
    from immobilize.parts import Polygon

    flatten, contour = check_read_options(flatten, contour)
    name = os.fspath(path)
    if contour:
        raise PartFileError(name, f"contour {contour}: a CSV file holds one outline (contour 0)")
    try:
        with open(path, encoding="utf-8-sig", newline="") as stream:
            lines = stream.read().splitlines()
    except OSError as exc:
        raise PartFileError(name, f"cannot read file: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise PartFileError(name, f"not UTF-8 text (byte {exc.start})") from None
    units = None
    vertices: list[list[float]] = []
    rows: list[int] = []   # line number of each vertex
    first_row = True
    for number, line in enumerate(lines, start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            match = _UNITS.match(stripped)
            if match:
                if units is not None and units != match.group(1):
                    raise PartFileError(name, f"units {match.group(1)!r} differ from the "
                                              f"earlier {units!r}", number)
                units = match.group(1)
            continue
        try:
            fields = [f.strip() for f in next(csv.reader([line], skipinitialspace=True))]
        except csv.Error as exc:
            raise PartFileError(name, f"malformed CSV: {exc}", number) from None
        if first_row and [f.lower() for f in fields] == ["x", "y"]:
            first_row = False
            continue
        if len(fields) != 2:
            expect = "the header x,y or " if first_row else ""
            raise PartFileError(name, f"expected {expect}two numbers x,y, got "
                                      f"{len(fields)} field{'s' if len(fields) != 1 else ''}",
                                number)
        first_row = False
        vertex = []
        for value, axis in zip(fields, "xy"):
            if not _NUMBER.fullmatch(value):
                raise PartFileError(name, f"{axis} = {value!r} is not a number", number)
            x = float(value)
            if not math.isfinite(x):
                raise PartFileError(name, f"{axis} = {value} is beyond the range of doubles",
                                    number)
            # The decimal the file writes, exactly (docs/formats.md, Exactness); the
            # double where decimal's exponent range ends (1e-99999999999999999999).
            try:
                vertex.append(Decimal(value.strip()))
            except InvalidOperation:
                vertex.append(x)
        vertices.append(vertex)
        rows.append(number)
    if len(vertices) > 1 and vertices[-1] == vertices[0]:
        vertices.pop()
        rows.pop()
    try:
        return Polygon(vertices, units=units)
    except InvalidPartError as exc:
        where = ", ".join(f"vertex {v} is line {rows[v]}" for v in exc.vertices
                          if 0 <= v < len(rows))
        if not where and exc.edges:
            n = len(rows)
            where = ", ".join(f"edge {e} is lines {rows[e]}-{rows[(e + 1) % n]}"
                              for e in exc.edges if 0 <= e < n)
        raise PartFileError(name, f"{exc}" + (f" ({where})" if where else "")) from exc
