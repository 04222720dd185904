"""Polygon parts.

A part is a simple polygon given by its vertices in file order, in either orientation.
Every index the API takes or returns (``e<i>``, ``v<i>``) refers to that file order,
whatever orientation the engine uses internally. Coordinates are exact IEEE doubles:
nothing here rounds, snaps or merges them; the engine validates the polygon (at least 3
vertices, finite coordinates, no repeated vertex, no zero-length edge, no
self-intersection) and decides every verdict in exact arithmetic.

The class is a thin layer over ``immobilize._core.Polygon``: each method converts its
arguments, calls the core in one line and converts the result back.
"""

from __future__ import annotations

import os
from fractions import Fraction
from typing import Iterable

import numpy as np

from immobilize import _core
from immobilize.closure import CheckResult, Finger, as_mu, mu_to_core, parse_finger
from immobilize.errors import InvalidGraspError, InvalidPartError, core_errors

__all__ = ["Polygon"]


def _as_fingers(fingers: Iterable[str | Finger]) -> list[Finger]:
    if isinstance(fingers, (str, Finger)):
        raise InvalidGraspError(
            f"fingers: expected a list of fingers, got the single finger {str(fingers)!r}; "
            f"write [{str(fingers)!r}]", kind="malformed-finger")
    return [parse_finger(f) for f in fingers]


class Polygon:
    """A simple polygon part.

    Parameters
    ----------
    vertices : array_like, shape (n, 2)
        Vertex coordinates in file order, either orientation. Converted to a
        C-contiguous float64 array; the values are used exactly.
    units : str, optional
        Length unit of the coordinates (``"mm"``), reported back and used in margins.

    Raises
    ------
    InvalidPartError
        When the vertices do not form a valid simple polygon; ``kind``, ``vertices``
        and ``edges`` say what and where.

    Examples
    --------
    >>> from immobilize import Polygon
    >>> part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]], units="mm")
    >>> part.n, part.orientation, part.concave_vertices.tolist()
    (6, 'ccw', [3])
    """

    def __init__(self, vertices, units: str | None = None):
        array = _as_vertex_array(vertices)
        with core_errors():
            self._core = _core.Polygon(array)
        self._units = units
        # Immutable part: fetch once, hand out a read-only view.
        self._vertices = np.array(self._core.vertices, dtype=np.float64)
        self._vertices.flags.writeable = False

    @classmethod
    def from_file(cls, path: str | os.PathLike) -> "Polygon":
        """Read a part file (see FORMATS.md).

        Parameters
        ----------
        path : str or path-like

        Returns
        -------
        Polygon

        Raises
        ------
        PartFileError
            With a one-line message naming the file and the place.

        Examples
        --------
        >>> part = Polygon.from_file("examples/bracket.json")  # doctest: +SKIP
        """
        from immobilize.io import read_part

        return read_part(path)

    # -- description -------------------------------------------------------------

    @property
    def n(self) -> int:
        """Number of vertices (and of edges).

        Examples
        --------
        >>> Polygon([[0, 0], [1, 0], [0, 1]]).n
        3
        """
        return self._core.n

    @property
    def vertices(self) -> np.ndarray:
        """Vertices in file order, float64 array (n, 2), read-only.

        Examples
        --------
        >>> Polygon([[0, 0], [1, 0], [0, 1]]).vertices.shape
        (3, 2)
        """
        return self._vertices

    @property
    def units(self) -> str | None:
        """Length unit, or None when the part did not say.

        Examples
        --------
        >>> Polygon([[0, 0], [1, 0], [0, 1]], units="mm").units
        'mm'
        """
        return self._units

    @property
    def orientation(self) -> str:
        """``"ccw"`` or ``"cw"``: the orientation of the file's vertex order.

        Examples
        --------
        >>> Polygon([[0, 0], [0, 1], [1, 0]]).orientation
        'cw'
        """
        return self._core.orientation

    @property
    def is_rectilinear(self) -> bool:
        """Whether every edge is axis-parallel.

        Examples
        --------
        >>> Polygon([[0, 0], [2, 0], [2, 1], [0, 1]]).is_rectilinear
        True
        """
        return bool(self._core.is_rectilinear)

    @property
    def bbox(self) -> tuple[float, float, float, float]:
        """Bounding box ``(xmin, ymin, xmax, ymax)``.

        Examples
        --------
        >>> Polygon([[0, 0], [2, 0], [2, 1], [0, 1]]).bbox
        (0.0, 0.0, 2.0, 1.0)
        """
        return tuple(float(v) for v in self._core.bbox)

    @property
    def concave_vertices(self) -> np.ndarray:
        """File indices of the concave (reflex) vertices, increasing, int64.

        A straight-angle vertex is not concave and carries no vertex finger.

        Examples
        --------
        >>> Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]]).concave_vertices
        array([3])
        """
        return np.asarray(self._core.concave_vertices(), dtype=np.int64)

    @property
    def edge_lengths(self) -> np.ndarray:
        """Length of each edge ``e<i>`` (float64, rounded: for display only).

        Examples
        --------
        >>> Polygon([[0, 0], [3, 0], [0, 4]]).edge_lengths.tolist()
        [3.0, 5.0, 4.0]
        """
        return np.asarray(self._core.edge_lengths(), dtype=np.float64)

    def info(self) -> dict:
        """What ``immobilize info --json`` prints.

        Returns
        -------
        dict
            ``n_vertices``, ``n_edges``, ``orientation``, ``rectilinear``, ``bbox``
            (``[xmin, ymin, xmax, ymax]``), ``concave_vertices`` (``["v3", ...]``),
            ``edges`` (one ``{"index", "feature", "from", "to", "length"}`` per edge,
            ``from``/``to`` being vertex coordinates) and ``units``.

        Examples
        --------
        >>> info = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]]).info()
        >>> info["concave_vertices"], info["edges"][0]["length"]
        (['v3'], 3.0)
        """
        vertices = self.vertices.tolist()
        lengths = self.edge_lengths.tolist()
        n = self.n
        return {
            "n_vertices": n,
            "n_edges": n,
            "orientation": self.orientation,
            "rectilinear": self.is_rectilinear,
            "bbox": list(self.bbox),
            "concave_vertices": [f"v{i}" for i in self.concave_vertices.tolist()],
            "edges": [
                {"index": i, "feature": f"e{i}", "from": vertices[i],
                 "to": vertices[(i + 1) % n], "length": lengths[i]}
                for i in range(n)
            ],
            "units": self.units,
        }

    # -- grasps ------------------------------------------------------------------

    def check(self, fingers: Iterable[str | Finger], mu=None) -> CheckResult:
        """Decide form closure, force closure (with ``mu``) and second-order immobility.

        Parameters
        ----------
        fingers : iterable of str or Finger
            ``"e0:0.25"``, ``"e0:1/3"`` (exact), ``"v3"`` or :class:`Finger` objects.
        mu : float, Fraction or str, optional
            Coulomb friction coefficient, non-negative; a float is used exactly.

        Returns
        -------
        CheckResult

        Raises
        ------
        InvalidGraspError
            A finger on a missing feature, ``t`` outside (0, 1), a vertex finger on a
            convex vertex, a negative ``mu``.

        Examples
        --------
        >>> part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
        >>> r = part.check(["e0:0.5", "e1:0.5", "e4:0.5", "e5:0.5"])
        >>> type(r.form_closure)
        <class 'bool'>
        """
        parsed = _as_fingers(fingers)
        mu = as_mu(mu)
        with core_errors([str(f) for f in parsed]):
            raw = self._core.check([f.to_core() for f in parsed], mu=mu_to_core(mu))
        return CheckResult.from_core(raw, mu)

    def check_batch(self, features, t, *, is_vertex=None, mu=None,
                    second_order: bool = False, margin: bool = False) -> dict:
        """Check many grasps of ``k`` fingers each, without a Python loop.

        Parameters
        ----------
        features : array_like of int, shape (G, k)
            Edge index (or vertex index where ``is_vertex``) of each finger.
        t : array_like of float, shape (G, k)
            Edge parameter of each finger, strictly inside (0, 1); ignored for vertex
            fingers. Each double is used exactly.
        is_vertex : array_like of bool, shape (G, k), optional
            True where the finger is a vertex finger; default all edge fingers.
        mu : float, optional
            Friction coefficient; adds ``force_closure``.
        second_order, margin : bool
            Also compute ``second_order`` and ``margin`` (slower).

        Returns
        -------
        dict of numpy.ndarray, each of length G
            ``form_closure`` (bool), ``force_closure`` (bool, with ``mu``),
            ``second_order`` (bool, when asked), ``margin`` (float64, NaN when not form
            closure, when asked).

        Examples
        --------
        >>> part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
        >>> out = part.check_batch([[0, 1, 4, 5]], [[0.5, 0.5, 0.5, 0.5]])
        >>> out["form_closure"].shape
        (1,)
        """
        features, t, is_vertex = _batch_arrays(features, t, is_vertex)
        mu = as_mu(mu)
        with core_errors():
            return self._core.check_batch(
                features, t, is_vertex, None if mu is None else float(mu),
                bool(second_order), bool(margin))

    def wrenches(self, fingers: Iterable[str | Finger], mu=None) -> list[tuple[Fraction, ...]]:
        """The exact generator wrenches ``(f_x, f_y, tau)`` of the fingers.

        One wrench per inward normal (a concave vertex has two) or, with ``mu``, per
        friction cone edge ``n +- mu d``; torques are about the coordinate origin. Each
        wrench is exact up to a positive factor (the engine clears the denominators of
        ``t`` and ``mu``), which changes no closure verdict: only directions matter.

        Parameters
        ----------
        fingers : iterable of str or Finger
        mu : float, Fraction or str, optional

        Returns
        -------
        list of tuple of Fraction

        Examples
        --------
        >>> [(fx, fy, tau)] = Polygon([[0, 0], [2, 0], [0, 2]]).wrenches(["e0:1/2"])
        >>> fx == 0 and fy > 0 and tau == fy    # the normal (0, 2) at p = (1, 0)
        True
        """
        parsed = _as_fingers(fingers)
        mu = as_mu(mu)
        with core_errors([str(f) for f in parsed]):
            raw = self._core.finger_wrenches([f.to_core() for f in parsed], mu=mu_to_core(mu))
        return [tuple(Fraction(c) for c in w) for w in raw]

    def __repr__(self) -> str:
        units = f", units={self.units!r}" if self.units else ""
        return f"Polygon(n={self.n}, orientation={self.orientation!r}{units})"


def _as_vertex_array(vertices) -> np.ndarray:
    try:
        array = np.asarray(vertices, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InvalidPartError(
            f"vertices: expected an (n, 2) array of numbers ({exc})", kind="bad-shape") from None
    if array.size == 0:
        # An empty list has shape (0,); let the engine say "fewer than 3 vertices".
        array = array.reshape(0, 2)
    if array.ndim != 2 or array.shape[1] != 2:
        raise InvalidPartError(
            f"vertices: expected an (n, 2) array, got shape {array.shape}", kind="bad-shape")
    return np.ascontiguousarray(array)


def _bad_array(message: str) -> InvalidGraspError:
    return InvalidGraspError(message, kind="bad-array")


def _batch_arrays(features, t, is_vertex):
    features = np.asarray(features)
    if features.dtype.kind not in "iu":
        raise _bad_array(f"features: expected integers, got dtype {features.dtype}")
    if features.ndim != 2:
        raise _bad_array(
            f"features: expected a 2-D array (grasps, fingers), got shape {features.shape}")
    t = np.asarray(t)
    if t.dtype.kind not in "iuf":
        raise _bad_array(f"t: expected floats, got dtype {t.dtype}")
    if t.shape != features.shape:
        raise _bad_array(
            f"t: shape {t.shape} does not match features shape {features.shape}")
    if is_vertex is not None:
        is_vertex = np.asarray(is_vertex)
        if is_vertex.dtype.kind != "b":
            raise _bad_array(f"is_vertex: expected booleans, got dtype {is_vertex.dtype}")
        if is_vertex.shape != features.shape:
            raise _bad_array(
                f"is_vertex: shape {is_vertex.shape} does not match features shape "
                f"{features.shape}")
        is_vertex = np.ascontiguousarray(is_vertex, dtype=np.bool_)
    # int64 holds every uint32; larger unsigned indices cannot name a feature anyway.
    return (np.ascontiguousarray(features, dtype=np.int64),
            np.ascontiguousarray(t, dtype=np.float64), is_vertex)
