"""Reading parts from files, one module per format, chosen by file suffix.

===========  =====================================  ===================================
suffix       module                                 parsed by
===========  =====================================  ===================================
``.json``    :mod:`immobilize.io.json_part`         ``json`` (FORMATS.md part files)
``.svg``     :mod:`immobilize.io.svg_part`          svgelements
``.dxf``     :mod:`immobilize.io.dxf_part`          ezdxf
``.wkt``     :mod:`immobilize.io.wkt_part`          shapely (GEOS)
``.geojson`` :mod:`immobilize.io.geojson_part`      ``json``
``.csv``     :mod:`immobilize.io.csv_part`          ``csv``
===========  =====================================  ===================================

A file without a suffix is read as JSON. The SVG, DXF and WKT readers need the
optional ``readers`` extra (``pip install 'immobilize[readers]'``); without it they say
so. The vector readers share :mod:`immobilize.io._outline` (chaining pieces, the outer
boundary, flattening curves). Every reader raises :class:`immobilize.PartFileError`
with a one-line message naming the file and the place in it (line, element, entity
handle, vertex).
"""

from __future__ import annotations

import os
from pathlib import Path

from immobilize.errors import PartFileError
from immobilize.io._outline import check_read_options
from immobilize.io.csv_part import read_csv_part
from immobilize.io.dxf_part import read_dxf_part
from immobilize.io.geojson_part import read_geojson_part
from immobilize.io.json_part import read_json_part
from immobilize.io.svg_part import read_svg_part
from immobilize.io.wkt_part import read_wkt_part

__all__ = [
    "FORMATS",
    "read_part",
    "read_json_part",
    "read_svg_part",
    "read_dxf_part",
    "read_wkt_part",
    "read_geojson_part",
    "read_csv_part",
]

#: Format name -> (file suffix, reader).
FORMATS = {
    "json": (".json", read_json_part),
    "svg": (".svg", read_svg_part),
    "dxf": (".dxf", read_dxf_part),
    "wkt": (".wkt", read_wkt_part),
    "geojson": (".geojson", read_geojson_part),
    "csv": (".csv", read_csv_part),
}
_BY_SUFFIX = {suffix: fmt for fmt, (suffix, _) in FORMATS.items()}


def read_part(path: str | os.PathLike, *, flatten: float | None = None,
              contour: int | None = None, format: str | None = None):
    """Read a part file of any supported format.

    Parameters
    ----------
    path : str or path-like
    flatten : float, optional
        Replace curves (SVG and DXF) by chords within this distance, in the part's
        length unit; without it, a curve is an error naming it. No effect on formats
        without curves.
    contour : int, optional
        Which outline to read (0-based, in file order) when the file holds several
        separate outlines (SVG, DXF, WKT MULTIPOLYGON, GeoJSON). Holes are refused
        whatever this says.
    format : str, optional
        ``"json"``, ``"svg"``, ``"dxf"``, ``"wkt"``, ``"geojson"`` or ``"csv"``, to override
        the file suffix.

    Returns
    -------
    Part
        The part class the file names (JSON ``"type"``); a :class:`~immobilize.Polygon`
        for every format of this version.

    Raises
    ------
    PartFileError
        An unknown suffix, or any problem the reader finds.
    ImmobilizeError
        A bad ``flatten``, ``contour`` or ``format`` value.

    Examples
    --------
    >>> from immobilize.io import read_part
    >>> part = read_part("examples/bracket.json")  # doctest: +SKIP
    >>> part = read_part("drawing.svg", flatten=0.01)  # doctest: +SKIP
    """
    from immobilize.errors import ImmobilizeError

    flatten, contour = check_read_options(flatten, contour)
    name = os.fspath(path)
    if format is None:
        suffix = Path(name).suffix.lower()
        if suffix == "":
            format = "json"
        elif suffix not in _BY_SUFFIX:
            raise PartFileError(
                name, f"unknown part format {suffix!r}: this version reads "
                      + ", ".join(s for s, _ in FORMATS.values()))
        else:
            format = _BY_SUFFIX[suffix]
    elif format not in FORMATS:
        raise ImmobilizeError(f"format = {format!r}: expected one of {', '.join(FORMATS)}")
    if format == "json":
        if contour:
            raise PartFileError(name, f"contour {contour}: a JSON part file holds one "
                                      "outline (contour 0)")
        return read_json_part(path)
    return FORMATS[format][1](path, flatten=flatten, contour=contour)
