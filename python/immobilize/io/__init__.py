"""Reading parts from files, one module per format.

Only JSON polygon parts (FORMATS.md) exist so far; SVG, DXF and STL readers will sit
beside :mod:`immobilize.io.json_part` and be chosen here by file suffix. Every reader
raises :class:`immobilize.PartFileError` with a one-line message naming the file and the
place in it.
"""

from __future__ import annotations

import os

from immobilize.io.json_part import read_json_part

__all__ = ["read_part", "read_json_part"]


def read_part(path: str | os.PathLike):
    """Read a part file.

    Parameters
    ----------
    path : str or path-like
        A JSON part file. Other suffixes are read as JSON too until other formats exist.

    Returns
    -------
    Polygon

    Raises
    ------
    PartFileError

    Examples
    --------
    >>> from immobilize.io import read_part
    >>> part = read_part("examples/bracket.json")  # doctest: +SKIP
    """
    return read_json_part(path)
