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

import contextlib
import math
import os
from decimal import Decimal
from fractions import Fraction
from typing import Iterable

import numpy as np

from immobilize import _core
from immobilize.closure import Finger, as_mu, mu_to_core
from immobilize.errors import InvalidGraspError, InvalidPartError, core_errors
from immobilize.part import (GRASP_DTYPE, RANKED_DTYPE, SECOND_ORDER_DTYPE, VIA_NAMES, Part,
                             _as_fingers, _feature_items, _fingers_from_core, _max_fingers)

__all__ = ["Polygon", "GRASP_DTYPE", "MAX_PATCHES", "RANKED_DTYPE", "REGION_DTYPE",
           "SECOND_ORDER_DTYPE", "VIA_NAMES"]


class Polygon(Part):
    """A simple polygon part.

    Parameters
    ----------
    vertices : array_like, shape (n, 2)
        Vertex coordinates in file order, either orientation. Numbers are used
        exactly (a double is its dyadic value). ``decimal.Decimal`` coordinates (with
        ints) mean the decimals they say: the part is decided as those decimals times
        ``10^k``, exactly (see :attr:`decimals`); the part readers give a file's decimals
        this way.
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

    type_name = "polygon"

    def __init__(self, vertices, units: str | None = None):
        decimal = _decimal_vertices(vertices)
        array = _as_vertex_array(vertices)
        with core_errors():
            if decimal is None:
                self._core = _core.Polygon(array)
            else:
                scaled, k = decimal
                self._core = _core.Polygon.with_decimals(scaled, array, k)
        self._units = units
        # Immutable part: fetch once, hand out a read-only view.
        self._vertices = np.array(self._core.vertices, dtype=np.float64)
        self._vertices.flags.writeable = False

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
    def decimals(self) -> int:
        """How many digits after the point the part's decimals have, when it was given as
        decimals (``decimal.Decimal`` coordinates, or a part file's text): the engine then
        decides on the part times ``10^decimals``, integers exact as doubles, so the
        decimal part is what is decided; lengths come back in the part's unit. 0 for
        parts given as doubles (a double is its dyadic value) and for decimals too long
        to scale into exact doubles (the nearest doubles decide).

        Examples
        --------
        >>> from decimal import Decimal as D
        >>> Polygon([[D("0"), D("0")], [D("35.1033"), D("19.177")], [D("25.5148"), D("36.7287")],
        ...          [D("-9.5885"), D("17.5517")]]).decimals
        4
        >>> Polygon([[0, 0], [1, 0], [0, 1]]).decimals
        0
        """
        return self._core.decimals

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

    @classmethod
    def from_json(cls, data) -> "Polygon":
        """The polygon of a parsed JSON part (FORMATS.md): ``{"type": "polygon",
        "vertices": [...], "units": "mm"}``, a bare list of ``[x, y]`` pairs or a list of
        one contour.

        Examples
        --------
        >>> Polygon.from_json({"vertices": [[0, 0], [1, 0], [0, 1]], "units": "mm"}).units
        'mm'
        """
        from immobilize.io.json_part import vertices_from_json

        vertices, units = vertices_from_json(data)
        return cls(vertices, units=units)

    def _finger_features(self) -> tuple[list[str], list[int]]:
        n = self.n
        names = [f"e{i}" for i in range(n)] + [f"v{int(v)}" for v in self.concave_vertices]
        index = list(range(n)) + [n + int(v) for v in self.concave_vertices]
        return names, index

    # -- grasps ------------------------------------------------------------------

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

    # ------------------------------------------------------------------ regions

    def region(self, features, *, mu=None) -> dict | None:
        """The most robust independent region of a form- or force-closure combination.

        Every edge finger gets a closed interval of its edge such that any placement
        with each finger inside its interval (vertex fingers at their vertex) holds the
        part in form closure (force closure with friction ``mu``); the smallest
        half-width (the *margin*, in the part's length unit) is as large as the engine's
        search finds (docs/theory.md, "Independent regions"). That the region holds is
        decided exactly.

        Parameters
        ----------
        features : list of str
            Feature names such as ``["e0", "e5", "v3"]``.
        mu : float, Fraction or str, optional
            Coulomb friction: the region of force closure (``mu = 0`` is form closure).

        Returns
        -------
        dict or None
            ``{"margin": m, "region": [{"feature": "e0", "t_min": .., "t_max": ..},
            {"feature": "v3"}, ...], "witness": [Finger, ...]}`` (the witness is the
            region's centre), or None when the combination admits no form closure (no
            force closure with ``mu``). On near-degenerate parts where no box of doubles
            holds (every holding placement needs non-double positions, or force closure
            holds at isolated placements only), ``"region"`` is None, ``"margin"`` 0 and
            the witness exact (Fractions).

        Examples
        --------
        >>> part = Polygon([[0, 0], [4, 0], [4, 4], [0, 4]])
        >>> r = part.region(["e0", "e1", "e2", "e3"])
        >>> 0.99 < r["margin"] < 1.0
        True

        Two fingers on opposite sides of the square hold it with friction 0.5 while the
        line between them stays inside both friction cones: each may slide 1 from the
        middle.

        >>> r = part.region(["e0", "e2"], mu=0.5)
        >>> 0.99 < r["margin"] < 1.0
        True
        """
        items = _feature_items(features)
        mu = as_mu(mu)
        with core_errors():
            raw = self._core.region(items, mu=mu_to_core(mu))
        if raw is None:
            return None
        margin, intervals, fingers = raw
        witness = _fingers_from_core(fingers)
        if intervals is None:
            return {"margin": float(margin), "region": None, "witness": witness}
        region = []
        for name, iv in zip(list(features), intervals):
            if iv is None:
                region.append({"feature": name})
            else:
                region.append({"feature": name, "t_min": iv[0], "t_max": iv[1]})
        return {"margin": float(margin), "region": region, "witness": witness}

    def region_holds(self, features, intervals, *, mu=None) -> bool:
        """Exactly: does every placement inside the closed intervals hold the part?

        Parameters
        ----------
        features : list of str
        intervals : list
            One ``(t_min, t_max)`` per edge feature (``0 <= t_min <= t_max <= 1``; an end
            at 0 or 1 is a finger at the edge's end, pressing along that edge's normal)
            and ``None`` per vertex feature.
        mu : float, Fraction or str, optional
            Coulomb friction: is every placement in force closure?

        Examples
        --------
        >>> part = Polygon([[0, 0], [4, 0], [4, 4], [0, 4]])
        >>> part.region_holds(["e0", "e1", "e2", "e3"], [(0.1, 0.2), (0.6, 0.7)] * 2)
        True
        >>> part.region_holds(["e0", "e1", "e2", "e3"], [(0.1, 0.6), (0.6, 0.7)] * 2)
        False
        """
        items = _feature_items(features)
        ivs = [None if iv is None else (float(iv[0]), float(iv[1])) for iv in intervals]
        mu = as_mu(mu)
        with core_errors():
            try:
                return bool(self._core.region_holds(items, ivs, mu=mu_to_core(mu)))
            except ValueError as e:
                raise InvalidGraspError(str(e), kind="bad-interval") from None

    def patch_grid(self, edge: int, epsilon: float) -> np.ndarray:
        """The patch ends ``t_0 = 0 < t_1 < ... <= 1`` of edge ``edge`` for patch length
        ``epsilon``: ``t_k = (k * epsilon) / length`` in doubles, ``length =
        sqrt(dx*dx + dy*dy)``; a last piece shorter than ``epsilon`` is dropped."""
        try:
            index = int(edge)
        except (TypeError, ValueError, OverflowError):
            index = None
        if index is None or isinstance(edge, bool) or not 0 <= index < self.n:
            # The core takes an unsigned 64-bit index: a negative, huge or non-integer
            # edge would be an OverflowError or TypeError there.
            raise InvalidGraspError(f"edge {edge!r}: the part has {self.n} edges, e0 to "
                                    f"e{self.n - 1}", kind="missing-edge")
        try:
            return self._core.patch_grid(index, _epsilon(epsilon))
        except ValueError as e:
            raise InvalidGraspError(str(e), kind="bad-epsilon") from None

    def regions(self, epsilon: float, *, max_fingers: int = 4,
                max_patches: int | None = None) -> np.ndarray:
        """Every independent form-closure region made of edge patches of length
        ``epsilon`` (thesis chapter 7).

        Each edge is cut into closed patches of length ``epsilon`` from its start vertex
        (:meth:`patch_grid`). A row is a minimal form-closure combination with at least
        one edge finger and one patch per edge finger (two fingers on one edge: patches
        ``p <= p'``) such that every placement with each finger anywhere in its patch
        holds the part, decided exactly. This covers the thesis' patch quadruples,
        (concave vertex, two patches) and (two concave vertices, patch), and every other
        minimal combination type.

        ``max_patches`` bounds the patches of all edges together (default
        :data:`MAX_PATCHES`, 2^24): an ``epsilon`` that would cut more raises
        :class:`InvalidGraspError` (``kind="too-many-patches"``) before any work.

        Returns
        -------
        numpy.ndarray
            Structured array (:data:`REGION_DTYPE`): ``features``, ``is_vertex``,
            ``patch`` (int64, 4; -1 for vertices and padding), ``t_min``, ``t_max``
            (float64, 4) and ``fingers``; combinations in the order of
            :meth:`enumerate`, the patch tuples of one combination together.

        Examples
        --------
        >>> part = Polygon([[0, 0], [4, 0], [4, 4], [0, 4]])
        >>> len(part.regions(1.0))
        18
        """
        eps = _epsilon(epsilon)
        with core_errors(), _patch_limit():
            raw = self._core.patches(eps, _max_fingers(max_fingers), _max_patches(max_patches))
        out = np.zeros(len(raw["fingers"]), dtype=REGION_DTYPE)
        for name in REGION_DTYPE.names:
            out[name] = raw[name]
        return out

    def count_regions(self, epsilon: float, *, max_fingers: int = 4, progress=None,
                      max_patches: int | None = None) -> dict:
        """Number of :meth:`regions` rows per combination type, counted without
        listing them: ``{"region": {"4e": 120, "1v+2e": 8, ...}}``."""
        eps = _epsilon(epsilon)
        with core_errors(), _patch_limit():
            return {"region": dict(self._core.patch_counts(eps, _max_fingers(max_fingers), progress,
                                                           _max_patches(max_patches)))}

    def write_regions(self, path=None, *, epsilon: float, format: str = "jsonl",
                      max_fingers: int = 4, progress=None, max_patches: int | None = None) -> int:
        """Stream :meth:`regions` as records (docs/formats.md, region records) to a file
        or standard output; returns the number of records."""
        eps = _epsilon(epsilon)
        if format not in ("jsonl", "csv"):
            raise InvalidGraspError(f"format {format!r}: expected 'jsonl' or 'csv'", kind="bad-format")
        target = None if path is None else os.fspath(path)
        with _patch_limit():
            return self._core.write_patches(target, eps, format, _max_fingers(max_fingers),
                                            progress, _max_patches(max_patches))

    @staticmethod
    def feature_names(row) -> list[str]:
        """The feature names (``"e0"``, ``"v3"``) of one row of :meth:`enumerate`."""
        k = int(row["fingers"])
        return [("v" if row["is_vertex"][j] else "e") + str(int(row["features"][j]))
                for j in range(k)]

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


#: Rows of :meth:`Polygon.regions`: one holding patch combination each.
REGION_DTYPE = np.dtype([("features", np.int64, (4,)), ("is_vertex", np.bool_, (4,)),
                         ("patch", np.int64, (4,)), ("t_min", np.float64, (4,)),
                         ("t_max", np.float64, (4,)), ("fingers", np.uint8)])

#: The default bound on the patches of all edges together (:meth:`Polygon.regions`).
MAX_PATCHES = 2**24


def _max_patches(m) -> int:
    if m is None:
        return MAX_PATCHES
    if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or not 1 <= m < 2**64:
        raise InvalidGraspError(f"max_patches = {m!r}: expected an integer from 1 to 2^64 - 1",
                                kind="bad-max-patches")
    return int(m)


@contextlib.contextmanager
def _patch_limit():
    """The core's refusal of an epsilon that cuts too many patches, as an
    :class:`InvalidGraspError` (a bad option, not a bug)."""
    try:
        yield
    except ValueError as exc:
        if "patches" in str(exc) and "at most" in str(exc):
            raise InvalidGraspError(str(exc), kind="too-many-patches") from None
        raise


def _epsilon(epsilon) -> float:
    try:
        e = float(epsilon)
    except (TypeError, ValueError, OverflowError):
        e = math.nan  # not a number, or an integer beyond the doubles (10**400)
    if not math.isfinite(e) or e <= 0:
        raise InvalidGraspError(f"epsilon = {epsilon!r}: expected a finite patch length > 0",
                                kind="bad-epsilon")
    return e



#: Decimal coordinates scaled to integers must stay below this to be exact doubles.
_EXACT_INTEGERS = 2**53


def _decimal_vertices(vertices) -> tuple[np.ndarray, int] | None:
    """Decimal input means what it says: when some coordinate is a ``decimal.Decimal``
    (the part readers give them for the decimals of a text file), ``(scaled, k)`` with
    ``scaled`` the part times ``10^k``, exactly, as integer-valued doubles (``k`` the most
    digits after the point); the engine decides on ``scaled`` and reports lengths in the
    file's unit. None for plain numbers (a double is its dyadic value), and when the
    scaled integers would not be exact doubles (then the nearest doubles decide, as
    documented in docs/formats.md)."""
    if isinstance(vertices, np.ndarray) or not isinstance(vertices, (list, tuple)):
        return None
    try:
        flat = [c for v in vertices for c in v]
    except TypeError:
        return None
    if not any(isinstance(c, Decimal) for c in flat):
        return None
    if len(flat) != 2 * len(vertices):
        return None  # ragged: the array check reports it
    decs = []
    for c in flat:
        if isinstance(c, bool):
            return None
        if isinstance(c, Decimal):
            if not c.is_finite():
                return None  # the engine names the vertex
            decs.append(c)
        elif isinstance(c, int):
            decs.append(Decimal(c))
        else:
            return None  # a float beside decimals: the doubles decide
    # Integer arithmetic only (Decimal's own operations round to its context).
    parts = []
    for d in decs:
        sign, digits, exponent = d.as_tuple()
        digits = list(digits)
        while exponent < 0 and len(digits) > 1 and digits[-1] == 0:
            digits.pop()
            exponent += 1
        while digits and digits[0] == 0 and len(digits) > 1:
            digits.pop(0)
        if len(digits) > 16:
            return None  # 17 significant digits or more: no integer below 2^53
        n = int("".join(map(str, digits)) or "0")
        parts.append((-n if sign else n, exponent if n else 0))
    k = max(0, max(-e for _, e in parts))
    if k > 400 or max(e for _, e in parts) > 400:
        return None
    scaled = [n * 10 ** (e + k) for n, e in parts]
    if any(abs(x) >= _EXACT_INTEGERS for x in scaled):
        return None
    ints = np.array([float(x) for x in scaled], dtype=np.float64).reshape(-1, 2)
    return np.ascontiguousarray(ints), k


def _as_vertex_array(vertices) -> np.ndarray:
    try:
        complex_input = np.iscomplexobj(np.asarray(vertices))
    except (TypeError, ValueError, OverflowError):
        complex_input = False  # ragged or not numbers: the conversion below says so
    if complex_input:
        # float64 would drop the imaginary parts with only a warning.
        raise InvalidPartError("vertices: expected real numbers, got complex ones", kind="bad-shape")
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
