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

import math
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
    def from_file(cls, path: str | os.PathLike, *, flatten: float | None = None,
                  contour: int | None = None) -> "Polygon":
        """Read a part file: JSON (FORMATS.md), SVG, DXF, WKT, GeoJSON or CSV, by suffix.

        Parameters
        ----------
        path : str or path-like
        flatten : float, optional
            Replace curves (SVG, DXF) by chords within this distance, in the part's
            unit; without it a curve is an error naming it (see docs/formats.md).
        contour : int, optional
            Which outline to read (0-based, file order) when a file holds several.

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
        >>> part = Polygon.from_file("bracket.dxf", flatten=0.01)  # doctest: +SKIP
        """
        from immobilize.io import read_part

        return read_part(path, flatten=flatten, contour=contour)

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

    # ------------------------------------------------------------------ enumeration

    def enumerate(self, kind: str = "form", *, mu=None, include_redundant: bool = False,
                  max_fingers: int | None = None, algorithm: str = "auto",
                  rank: str | None = None, top: int | None = None,
                  min_margin: float | None = None, sample: int | None = None,
                  seed: int = 0) -> np.ndarray:
        """Every minimal combination of fingers that can immobilize the part.

        Parameters
        ----------
        kind : {"form", "force", "second-order"}
            ``"form"``: frictionless form closure with at most four fingers on edges and
            concave vertices (every combination type, two fingers on one edge included).
            ``"force"``: force closure with Coulomb friction ``mu`` and at most three
            fingers (every combination type: two edges, a concave vertex and an edge,
            two or three concave vertices, three edges, ...); with ``mu = 0`` exactly the
            form-closure combinations of at most three fingers.
            ``"second-order"``: frictionless second-order immobility (curvature effects,
            thesis chapter 6) with two or three fingers, every minimal combination: the
            CSU edge triples (Lemma 6.1), the vertex-edge pairs of Lemma 6.5, and beyond
            the thesis two vertices, a vertex with two edges (two on one edge included),
            two vertices with an edge and three vertices, held by concurrent normals, by
            a pinch or in form closure. The array then has the extra fields ``via``
            (``"concurrent-normals"``, ``"pinch"`` or ``"form-closure"``), ``meet``
            (float64, 2; where the witness's normals meet, NaN for a pinch or form
            closure), ``region_area`` and ``region_radius`` (the region of possible
            meeting points: its area, and the distance from ``meet`` to its boundary)
            and ``clearance`` (the smallest distance of an edge finger from an end of its
            edge; NaN without edge fingers). Witnesses with concurrent normals are exact
            rationals, so ``t_rounded`` is set on most rows: :meth:`witness` with
            ``kind="second-order"`` gives an exact witness.
        mu : float, Fraction or str
            The friction coefficient (``kind="force"`` only), ``>= 0``.
        include_redundant : bool
            Also return combinations of which a proper sub-multiset already holds.
        max_fingers : int
            At most 4 for ``"form"`` (default 4), at most 3 for ``"force"`` and
            ``"second-order"`` (default 3; 2 gives the vertex-edge pairs only).
        algorithm : {"auto", "loop"}
            ``"auto"`` picks the fastest exact routine per combination type;
            ``"loop"`` decides every candidate multiset (the brute-force baseline, for
            comparisons).
        rank : {None, "margin"}
            ``"margin"`` (form closure only): give each combination its most robust
            region (an interval per edge finger inside which every placement holds the
            part, the smallest half-width as large as possible) and return the rows best
            first (largest margin; ties by fewer fingers, then features). The array then
            has the fields ``margin`` (the smallest half-width, in the part's length unit;
            the bounding-box diagonal for vertex fingers only), ``t_min`` and ``t_max``
            (float64, 4; NaN for vertex fingers), and ``t`` is the region's centre (the
            recommended placement). See :meth:`region`.
        top : int, optional
            Keep only the ``top`` best rows (implies ``rank="margin"``); combinations
            that cannot enter are cut by bounds, not ranked.
        min_margin : float, optional
            Keep only rows whose margin is at least this (implies ``rank="margin"``).
        sample : int, optional
            Form closure: only ``sample`` rows, drawn uniformly at random among all
            sets of that many combinations (every combination when there are fewer),
            in the deterministic order, with witnesses. Ranks among the four-edge grasps
            of a rectilinear part are read off the sorted-list products; the others are
            found by the enumeration without witnesses.
        seed : int
            Seed of ``sample`` (the same seed gives the same rows).

        Returns
        -------
        numpy.ndarray
            A structured array, one row per combination in deterministic order, with
            fields ``features`` (int64, 4; feature index, -1 past ``fingers``),
            ``is_vertex`` (bool, 4), ``t`` (float64, 4; the witness placement, NaN for
            vertex fingers and padding), ``fingers`` (uint8), ``redundant`` (bool) and
            ``t_rounded`` (bool). Every witness is in form (force) closure, checked
            exactly.
            ``t_rounded`` marks the rare combination whose form-closure placements are
            all too close to a vertex for doubles: ``t`` is then rounded, and
            :meth:`witness` gives the exact placement (the JSONL records carry it as
            ``t_exact``).

        Examples
        --------
        >>> part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
        >>> grasps = part.enumerate("form")
        >>> len(grasps), Polygon.feature_names(grasps[0])
        (5, ['e0', 'e5', 'v3'])
        """
        k, mu_core, so = _job(kind, mu, max_fingers, include_redundant)
        r = _rank(kind, rank, top, min_margin, include_redundant)
        smp = _sample(kind, sample, seed, r[0])
        raw = self._core.enumerate_form(include_redundant, k, True, _fast(algorithm), mu_core, so, *r, *smp)
        return _rows(raw, so, r[0])

    def iter_enumerate(self, kind: str = "form", *, mu=None, batch_size: int = 65536,
                       include_redundant: bool = False, max_fingers: int | None = None,
                       rank: str | None = None, top: int | None = None,
                       min_margin: float | None = None):
        """:meth:`enumerate` as an iterator of structured-array batches, for results too
        large to hold at once.

        The engine runs on its own thread and at most two batches wait for the caller,
        so memory stays flat; the order and the rows are those of :meth:`enumerate`.
        Leaving the loop early stops the enumeration.

        Parameters
        ----------
        batch_size : int
            Rows per batch (the last one may be shorter).

        Yields
        ------
        numpy.ndarray
            Structured arrays with :meth:`enumerate`'s fields.

        Examples
        --------
        >>> part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
        >>> sum(len(b) for b in part.iter_enumerate("form", batch_size=2))
        5
        """
        k, mu_core, so = _job(kind, mu, max_fingers, include_redundant)
        r = _rank(kind, rank, top, min_margin, include_redundant)
        if int(batch_size) < 1:
            raise InvalidGraspError(f"batch_size {batch_size!r}: expected a positive integer",
                                    kind="bad-batch-size")
        for raw in self._core.iter_form(include_redundant, k, int(batch_size), mu_core, so, *r):
            yield _rows(raw, so, r[0])

    def count(self, kind: str = "form", *, mu=None, include_redundant: bool = False,
              max_fingers: int | None = None, algorithm: str = "auto", progress=None,
              top: int | None = None, min_margin: float | None = None) -> dict:
        """Number of combinations per combination type, without building witnesses.

        Counts come from sorted-list products and walk counters, never one record at a
        time. ``progress(done, total)`` (work units) is called between chunks; Ctrl-C
        stops a long count with ``KeyboardInterrupt``.

        Returns
        -------
        dict
            ``{"form": {"4e": 123, "1v+2e": 4, "4e(1x2)": 7, ...}}`` (``{"force": ...}``
            for ``kind="force"``); ``(1x2)`` marks one edge carrying two fingers.

        ``min_margin`` (form closure) counts only the combinations whose most robust
        region (:meth:`region`) has at least that margin, ``top`` only the ``top`` most
        robust ones (see :meth:`enumerate`); these are ranked, one region each.

        Examples
        --------
        >>> Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]]).count()
        {'form': {'1v+2e': 1, '4e': 4}}
        """
        k, mu_core, so = _job(kind, mu, max_fingers, include_redundant)
        r = _rank(kind, None, top, min_margin, include_redundant)
        return {kind: dict(self._core.count_form(include_redundant, k, _fast(algorithm), progress,
                                                 mu_core, so, *r))}

    def write_grasps(self, path=None, *, kind: str = "form", mu=None, format: str = "jsonl",
                     include_redundant: bool = False, max_fingers: int | None = None,
                     progress=None, append: bool = False, rank: str | None = None,
                     top: int | None = None, min_margin: float | None = None,
                     sample: int | None = None, seed: int = 0) -> int:
        """Stream every combination as FORMATS.md records to a file (or standard output).

        The engine writes the records itself, as they are found, so memory stays flat.

        Parameters
        ----------
        path : str or path-like, optional
            Output file; standard output when omitted.
        format : {"jsonl", "csv"}
        progress : callable, optional
            Called as ``progress(done, total)`` (work units) between chunks.
        append : bool
            Append to ``path`` instead of replacing it.
        rank, top, min_margin
            As in :meth:`enumerate`: ranked records carry ``"margin"`` and ``"region"``
            and come best first (they are ranked in memory before writing).
        sample, seed
            As in :meth:`enumerate`: ``sample`` records drawn uniformly at random.

        Returns
        -------
        int
            Number of records written.
        """
        k, mu_core, so = _job(kind, mu, max_fingers, include_redundant)
        r = _rank(kind, rank, top, min_margin, include_redundant)
        if format not in ("jsonl", "csv"):
            raise InvalidGraspError(f"format {format!r}: expected 'jsonl' or 'csv'", kind="bad-format")
        smp = _sample(kind, sample, seed, r[0])
        target = None if path is None else os.fspath(path)
        return self._core.write_form(target, format, include_redundant, k, progress, mu_core,
                                     append, so, *r, *smp)

    def feature_counts(self, kind: str = "form", *, include_redundant: bool = False,
                       max_fingers: int | None = None, progress=None) -> np.ndarray:
        """How many combinations use each feature, per combination type.

        One row per feature that can carry a finger (every edge, then every concave
        vertex) with fields ``feature`` (its name), ``total`` and one uint64 field per
        combination type found (``"4e"``, ``"1v+2e"``, ...). A combination that puts two
        fingers on one edge counts once for it. Four-edge grasps of a rectilinear part
        are counted per edge from the class sizes of the sorted-list products (no grasp
        visited); every other combination is tallied as the enumeration finds it,
        without witnesses or records. ``pandas.DataFrame(part.feature_counts())``
        makes a table of it.

        Examples
        --------
        >>> part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
        >>> c = part.feature_counts()
        >>> [(str(r["feature"]), int(r["total"])) for r in c if r["total"]][:3]
        [('e0', 5), ('e1', 2), ('e2', 2)]
        """
        if kind != "form":
            raise InvalidGraspError(f"feature_counts is for kind 'form', not {kind!r}", kind="bad-kind")
        k, _, _ = _job(kind, None, max_fingers, include_redundant)
        raw = self._core.feature_counts_form(include_redundant, k, progress)
        n = self.n
        names = [f"e{i}" for i in range(n)] + [f"v{int(v)}" for v in self.concave_vertices]
        index = list(range(n)) + [n + int(v) for v in self.concave_vertices]
        types = sorted(raw, key=lambda t: (-sum(raw[t]), t))
        out = np.zeros(len(names), dtype=[("feature", "U12"), ("total", "u8")] + [(t, "u8") for t in types])
        out["feature"] = names
        for t in types:
            out[t] = np.asarray(raw[t], dtype=np.uint64)[index]
            out["total"] += out[t]
        return out

    # ------------------------------------------------------------------ regions

    def region(self, features) -> dict | None:
        """The most robust independent region of a form-closure combination.

        Every edge finger gets a closed interval of its edge such that any placement
        with each finger inside its interval (vertex fingers at their vertex) holds the
        part in form closure; the smallest half-width (the *margin*, in the part's length
        unit) is as large as the engine's search finds (docs/theory.md, "Independent
        regions"). That the region holds is decided exactly.

        Parameters
        ----------
        features : list of str
            Feature names such as ``["e0", "e5", "v3"]``.

        Returns
        -------
        dict or None
            ``{"margin": m, "region": [{"feature": "e0", "t_min": .., "t_max": ..},
            {"feature": "v3"}, ...], "witness": [Finger, ...]}`` (the witness is the
            region's centre), or None when the combination admits no form closure. On
            near-degenerate parts where no box of doubles holds (every form-closure
            placement needs non-double positions), ``"region"`` is None, ``"margin"`` 0
            and the witness exact (Fractions).

        Examples
        --------
        >>> part = Polygon([[0, 0], [4, 0], [4, 4], [0, 4]])
        >>> r = part.region(["e0", "e1", "e2", "e3"])
        >>> 0.99 < r["margin"] < 1.0
        True
        """
        items = _feature_items(features)
        with core_errors():
            raw = self._core.region(items)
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

    def region_holds(self, features, intervals) -> bool:
        """Exactly: does every placement inside the closed intervals hold the part?

        Parameters
        ----------
        features : list of str
        intervals : list
            One ``(t_min, t_max)`` per edge feature (``0 <= t_min <= t_max <= 1``; an end
            at 0 or 1 is a finger at the edge's end, pressing along that edge's normal)
            and ``None`` per vertex feature.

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
        with core_errors():
            try:
                return bool(self._core.region_holds(items, ivs))
            except ValueError as e:
                raise InvalidGraspError(str(e), kind="bad-interval") from None

    def patch_grid(self, edge: int, epsilon: float) -> np.ndarray:
        """The patch ends ``t_0 = 0 < t_1 < ... <= 1`` of edge ``edge`` for patch length
        ``epsilon``: ``t_k = (k * epsilon) / length`` in doubles, ``length =
        sqrt(dx*dx + dy*dy)``; a last piece shorter than ``epsilon`` is dropped."""
        try:
            return self._core.patch_grid(int(edge), float(epsilon))
        except ValueError as e:
            raise InvalidGraspError(str(e), kind="bad-epsilon") from None

    def regions(self, epsilon: float, *, max_fingers: int = 4) -> np.ndarray:
        """Every independent form-closure region made of edge patches of length
        ``epsilon`` (thesis chapter 7).

        Each edge is cut into closed patches of length ``epsilon`` from its start vertex
        (:meth:`patch_grid`). A row is a minimal form-closure combination with at least
        one edge finger and one patch per edge finger (two fingers on one edge: patches
        ``p <= p'``) such that every placement with each finger anywhere in its patch
        holds the part, decided exactly. This covers the thesis' patch quadruples,
        (concave vertex, two patches) and (two concave vertices, patch), and every other
        minimal combination type.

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
        with core_errors():
            raw = self._core.patch_regions(eps, _max_fingers(max_fingers))
        out = np.zeros(len(raw["fingers"]), dtype=REGION_DTYPE)
        for name in REGION_DTYPE.names:
            out[name] = raw[name]
        return out

    def count_regions(self, epsilon: float, *, max_fingers: int = 4, progress=None) -> dict:
        """Number of :meth:`regions` rows per combination type, counted without
        listing them: ``{"region": {"4e": 120, "1v+2e": 8, ...}}``."""
        eps = _epsilon(epsilon)
        with core_errors():
            return {"region": dict(self._core.count_patch_regions(eps, _max_fingers(max_fingers),
                                                                  progress))}

    def write_regions(self, path=None, *, epsilon: float, format: str = "jsonl",
                      max_fingers: int = 4, progress=None) -> int:
        """Stream :meth:`regions` as records (docs/formats.md, region records) to a file
        or standard output; returns the number of records."""
        eps = _epsilon(epsilon)
        if format not in ("jsonl", "csv"):
            raise InvalidGraspError(f"format {format!r}: expected 'jsonl' or 'csv'", kind="bad-format")
        target = None if path is None else os.fspath(path)
        return self._core.write_patch_regions(target, eps, format, _max_fingers(max_fingers),
                                              progress)

    def witness(self, features, mu=None, kind: str | None = None) -> list[Finger] | None:
        """An exact form-closure placement for a combination (force closure with
        friction ``mu``; second-order immobility with ``kind="second-order"``), or None if
        it has none.

        Parameters
        ----------
        features : list of str
            Feature names such as ``["e0", "e0", "e2", "v3"]``.
        mu : float, Fraction or str, optional
            Friction coefficient: the placement is then in force closure (the exact
            placement of a ``t_rounded`` row of ``enumerate("force", mu=...)``).

        Returns
        -------
        list of Finger or None
            Fingers with exact ``t`` (a float when it is a double, else a Fraction).

        Examples
        --------
        >>> part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
        >>> [str(f) for f in part.witness(["e0", "e5", "v3"])]  # doctest: +SKIP
        ['e0:5/8', 'e5:5/8', 'v3']
        >>> part.witness(["e0", "e1"]) is None
        True
        """
        items = _feature_items(features)
        if kind not in (None, "form", "force", "second-order"):
            raise InvalidGraspError(f"kind {kind!r}: expected 'form', 'force' or 'second-order'",
                                    kind="bad-kind")
        m = as_mu(mu)
        with core_errors():
            admits, fingers = self._core.form_closure_witness(items, mu_to_core(m),
                                                              kind == "second-order")
        if not admits:
            return None
        return _fingers_from_core(fingers)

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


GRASP_DTYPE = np.dtype([("features", np.int64, (4,)), ("is_vertex", np.bool_, (4,)),
                        ("t", np.float64, (4,)), ("fingers", np.uint8), ("redundant", np.bool_),
                        ("t_rounded", np.bool_)])
#: Rows of ``enumerate(..., rank="margin")``: the most robust region of each combination.
RANKED_DTYPE = np.dtype(GRASP_DTYPE.descr + [
    ("margin", np.float64), ("t_min", np.float64, (4,)), ("t_max", np.float64, (4,))])
#: Rows of :meth:`Polygon.regions`: one holding patch combination each.
REGION_DTYPE = np.dtype([("features", np.int64, (4,)), ("is_vertex", np.bool_, (4,)),
                         ("patch", np.int64, (4,)), ("t_min", np.float64, (4,)),
                         ("t_max", np.float64, (4,)), ("fingers", np.uint8)])
SECOND_ORDER_DTYPE = np.dtype(GRASP_DTYPE.descr + [
    ("via", "U18"), ("meet", np.float64, (2,)), ("region_area", np.float64),
    ("region_radius", np.float64), ("clearance", np.float64)])
_SECOND_ORDER_FIELDS = ("meet", "region_area", "region_radius", "clearance")
#: How a second-order grasp holds the part (the ``via`` field and record key).
VIA_NAMES = np.array(["concurrent-normals", "pinch", "form-closure"])


def _rows(raw, second_order: bool, ranked: bool = False) -> np.ndarray:
    """The structured array of one batch of core columns."""
    dtype = SECOND_ORDER_DTYPE if second_order else RANKED_DTYPE if ranked else GRASP_DTYPE
    out = np.zeros(len(raw["fingers"]), dtype=dtype)
    names = ("features", "is_vertex", "t", "fingers", "redundant", "t_rounded")
    if second_order and len(out):
        names += _SECOND_ORDER_FIELDS
    if ranked and len(out):
        names += ("margin", "t_min", "t_max")
    for name in names:
        out[name] = raw[name]
    if second_order and len(out):
        out["via"] = VIA_NAMES[raw["via"]]
    return out


def _job(kind: str, mu, max_fingers, include_redundant: bool = False) -> tuple[int, tuple[int, int] | None, bool]:
    """Validated (max_fingers, mu for the core, second order?) of an enumeration."""
    if kind in ("form", "second-order"):
        if mu is not None:
            raise InvalidGraspError(
                f"mu is only for kind='force' ({'form closure' if kind == 'form' else 'second-order immobility'}"
                " is frictionless)", kind="bad-mu")
        if kind == "form":
            return _max_fingers(4 if max_fingers is None else max_fingers), None, False
        k = 3 if max_fingers is None else max_fingers
        if not isinstance(k, int) or not 2 <= k <= 3:
            raise InvalidGraspError(f"max_fingers = {k!r}: expected 2 or 3 for second-order immobility",
                                    kind="bad-max-fingers")
        if include_redundant:
            raise InvalidGraspError(
                "include_redundant is not available for kind 'second-order': every superset of a "
                "reported combination holds the part too", kind="bad-option")
        return k, None, True
    if kind == "force":
        m = as_mu(mu)
        if m is None:
            raise InvalidGraspError("kind 'force' needs a friction coefficient mu (--mu MU)",
                                    kind="bad-mu")
        k = 3 if max_fingers is None else max_fingers
        if not isinstance(k, int) or not 2 <= k <= 3:
            raise InvalidGraspError(f"max_fingers = {k!r}: expected 2 or 3 for force closure",
                                    kind="bad-max-fingers")
        return k, mu_to_core(m), False
    raise InvalidGraspError(f"kind {kind!r}: expected 'form', 'force' or 'second-order'",
                            kind="bad-kind")


def _rank(kind: str, rank, top, min_margin, include_redundant: bool) -> tuple[bool, int | None, float | None]:
    """Validated (rank?, top, min_margin) for the core."""
    if rank not in (None, "margin"):
        raise InvalidGraspError(f"rank {rank!r}: expected 'margin'", kind="bad-rank")
    ranked = rank == "margin" or top is not None or min_margin is not None
    if not ranked:
        return False, None, None
    if kind != "form":
        raise InvalidGraspError(f"ranking by margin is for kind 'form', not {kind!r}", kind="bad-rank")
    if include_redundant:
        raise InvalidGraspError("ranking by margin reports minimal combinations only "
                                "(no include_redundant)", kind="bad-option")
    if top is not None and (isinstance(top, bool) or not isinstance(top, (int, np.integer)) or top < 0):
        raise InvalidGraspError(f"top = {top!r}: expected an integer >= 0", kind="bad-top")
    if min_margin is not None:
        try:
            m = float(min_margin)
        except (TypeError, ValueError):
            m = math.nan
        if not math.isfinite(m) or m < 0:
            raise InvalidGraspError(f"min_margin = {min_margin!r}: expected a finite number >= 0",
                                    kind="bad-min-margin")
        min_margin = m
    return True, None if top is None else int(top), min_margin


def _sample(kind: str, sample, seed, ranked: bool) -> tuple[int | None, int]:
    """Validated (sample, seed) for the core."""
    if sample is None:
        return None, 0
    if kind != "form" or ranked:
        raise InvalidGraspError("sample is for kind 'form' without ranking", kind="bad-sample")
    for name, v in (("sample", sample), ("seed", seed)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0 or v >= 2**64:
            raise InvalidGraspError(f"{name} = {v!r}: expected an integer >= 0", kind=f"bad-{name}")
    return int(sample), int(seed)


def _epsilon(epsilon) -> float:
    try:
        e = float(epsilon)
    except (TypeError, ValueError):
        e = math.nan
    if not math.isfinite(e) or e <= 0:
        raise InvalidGraspError(f"epsilon = {epsilon!r}: expected a finite patch length > 0",
                                kind="bad-epsilon")
    return e


def _fingers_from_core(fingers) -> list[Finger]:
    """Core finger tuples (``("v", i)``, ``("e", i, num, den)``) as Fingers, ``t`` a float
    when it is a double, else a Fraction."""
    out = []
    for f in fingers:
        if f[0] == "v":
            out.append(Finger.vertex(f[1]))
        else:
            t = Fraction(f[2], f[3])
            out.append(Finger.edge(f[1], float(t) if Fraction(float(t)) == t else t))
    return out


def _feature_items(features) -> list[tuple[str, int]]:
    items = []
    for name in features:
        f = parse_finger(name if str(name).startswith("v") else f"{name}:1/2")
        items.append((f.kind, f.index))
    return items


def _fast(algorithm: str) -> bool:
    if algorithm not in ("auto", "loop"):
        raise InvalidGraspError(f"algorithm {algorithm!r}: expected 'auto' or 'loop'",
                                kind="bad-algorithm")
    return algorithm == "auto"


def _max_fingers(k) -> int:
    if not isinstance(k, int) or not 2 <= k <= 4:
        raise InvalidGraspError(f"max_fingers = {k!r}: expected 2, 3 or 4", kind="bad-max-fingers")
    return k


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
