"""What every part kind offers: the base class of :class:`~immobilize.Polygon` and of the
part kinds to come (parts bounded by arcs, rectilinear polyhedra, hinged chains).

A part kind is a subclass of :class:`Part` that names its file ``"type"``
(``type_name``), holds its compiled core object in ``_core`` and says how its features
are named; every question (``check``, ``enumerate``, ``iter_enumerate``, ``count``,
``write_grasps``, ``feature_counts``, ``witness``, ``info``) is asked here once, as one
:class:`_core.Query` and one call into the core (docs/binding-contract.md). Readers
return the class the file's ``"type"`` names (:data:`PART_KINDS`).
"""

from __future__ import annotations

import abc
import math
import os
from fractions import Fraction
from typing import Iterable

import numpy as np

from immobilize import _core
from immobilize.closure import CheckResult, Finger, as_mu, mu_to_core, parse_finger
from immobilize.errors import InvalidGraspError, core_errors

__all__ = ["Part", "PART_KINDS", "query", "GRASP_DTYPE", "RANKED_DTYPE", "SECOND_ORDER_DTYPE",
           "VIA_NAMES"]

#: Part file ``"type"`` -> the class that reads it (filled as part kinds are defined).
PART_KINDS: dict[str, type["Part"]] = {}


def _as_fingers(fingers: Iterable[str | Finger]) -> list[Finger]:
    if isinstance(fingers, (str, Finger)):
        raise InvalidGraspError(
            f"fingers: expected a list of fingers, got the single finger {str(fingers)!r}; "
            f"write [{str(fingers)!r}]", kind="malformed-finger")
    if isinstance(fingers, bytes) or not isinstance(fingers, Iterable):
        raise InvalidGraspError(f"fingers: expected a list of fingers such as ['e0:0.5', 'v3'], "
                                f"got {fingers!r}"[:200], kind="malformed-finger")
    return [parse_finger(f) for f in fingers]


def query(kind: str = "form", *, mu=None, include_redundant: bool = False,
          max_fingers: int | None = None, algorithm: str = "auto", rank: str | None = None,
          top: int | None = None, min_margin: float | None = None, sample: int | None = None,
          seed: int = 0, min_quality: float | None = None):
    """The core's :class:`_core.Query` for these options, validated here first so that
    every bad option is an :class:`~immobilize.InvalidGraspError` with a ``kind``.

    Examples
    --------
    >>> query("force", mu=0.5).max_fingers
    3
    >>> query(top=10).ranked
    True
    >>> query(rank="quality", top=10).ranked
    False
    """
    k, mu_core, _ = _job(kind, mu, max_fingers, include_redundant)
    by_quality = rank == "quality"
    min_quality = _min_quality(min_quality)
    if by_quality:
        if min_margin is not None:
            raise InvalidGraspError("min_margin goes with rank='margin', not rank='quality'",
                                    kind="bad-rank")
        top, ranked = _top(top), False
    else:
        ranked, top, min_margin = _rank(kind, rank, top, min_margin, include_redundant)
    sample, seed = _sample(kind, sample, seed, ranked or by_quality)
    algorithm = "auto" if _fast(algorithm) else "loop"
    with core_errors():
        return _core.Query(kind, mu_core, k, include_redundant, ranked, top, min_margin, sample,
                           seed, algorithm, True, min_quality, by_quality)


def _min_quality(q) -> float | None:
    """A validated quality threshold."""
    if q is None:
        return None
    try:
        v = float(q)
    except (TypeError, ValueError, OverflowError):
        v = math.nan
    if isinstance(q, bool) or not math.isfinite(v) or v < 0:
        raise InvalidGraspError(f"min_quality = {q!r}: expected a finite number >= 0"[:200],
                                kind="bad-min-quality")
    return v


class Part(abc.ABC):
    """A part that fingers can hold: the questions every part kind answers.

    Subclasses set ``type_name`` (their part-file ``"type"``), build ``self._core`` (the
    compiled part) and implement :meth:`info` and :meth:`_finger_features`.
    """

    #: The part file ``"type"`` of this kind.
    type_name: str = ""
    _core: object

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if cls.type_name:
            PART_KINDS[cls.type_name] = cls

    @classmethod
    def from_file(cls, path: str | os.PathLike, *, flatten: float | None = None,
                  contour: int | None = None) -> "Part":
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
        Part
            The class the file's ``"type"`` names (:data:`PART_KINDS`).

        Raises
        ------
        PartFileError
            With a one-line message naming the file and the place.

        Examples
        --------
        >>> from immobilize import Polygon
        >>> part = Polygon.from_file("examples/bracket.json")  # doctest: +SKIP
        >>> part = Polygon.from_file("bracket.dxf", flatten=0.01)  # doctest: +SKIP
        """
        from immobilize.io import read_part

        return read_part(path, flatten=flatten, contour=contour)

    @abc.abstractmethod
    def info(self) -> dict:
        """What ``immobilize info --json`` prints about the part."""

    @abc.abstractmethod
    def _finger_features(self) -> tuple[list[str], list[int]]:
        """The features that can carry a finger, as ``(names, core indices)``: the rows
        of :meth:`feature_counts`."""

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
        >>> from immobilize import Polygon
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


    # ------------------------------------------------------------------ enumeration

    def enumerate(self, kind: str = "form", *, mu=None, include_redundant: bool = False,
                  max_fingers: int | None = None, algorithm: str = "auto",
                  rank: str | None = None, top: int | None = None,
                  min_margin: float | None = None, sample: int | None = None,
                  seed: int = 0, min_quality: float | None = None) -> np.ndarray:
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
        rank : {None, "margin", "quality"}
            ``"quality"`` (every kind): the rows best quality first (ties in the
            enumeration's order), ``top`` the first ``top``; they are ranked in memory.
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
        min_quality : float, optional
            Keep only rows whose witness has at least this quality (every kind).

        Returns
        -------
        numpy.ndarray
            A structured array, one row per combination in deterministic order, with
            fields ``features`` (int64, 4; feature index, -1 past ``fingers``),
            ``is_vertex`` (bool, 4), ``t`` (float64, 4; the witness placement, NaN for
            vertex fingers and padding), ``fingers`` (uint8), ``redundant`` (bool) and
            ``t_rounded`` (bool), and ``quality`` (float64): the wrench-space quality of
            the witness (Ferrari and Canny's epsilon of its unit contact wrenches,
            docs/theory.md; with ``mu``'s friction cones for ``"force"``), in
            ``[0, 1]``; a grasp that holds only through the rounding of the part's
            coordinates has a quality near 1e-16. Every witness is in form (force)
            closure, checked exactly; form-closure witnesses sit near the centre of the
            combination's most robust region (at least 3/4 of its margin).
            ``t_rounded`` marks the rare combination whose form-closure placements are
            all too close to a vertex for doubles: ``t`` is then rounded, and
            :meth:`witness` gives the exact placement (the JSONL records carry it as
            ``t_exact``).

        Examples
        --------
        >>> from immobilize import Polygon
        >>> part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
        >>> grasps = part.enumerate("form")
        >>> len(grasps), Polygon.feature_names(grasps[0])
        (5, ['e0', 'e5', 'v3'])
        """
        q = query(kind, mu=mu, include_redundant=include_redundant, max_fingers=max_fingers,
                  algorithm=algorithm, rank=rank, top=top, min_margin=min_margin,
                  sample=sample, seed=seed, min_quality=min_quality)
        return _rows(self._core.enumerate(q), kind == "second-order", q.ranked)

    def iter_enumerate(self, kind: str = "form", *, mu=None, batch_size: int = 65536,
                       include_redundant: bool = False, max_fingers: int | None = None,
                       rank: str | None = None, top: int | None = None,
                       min_margin: float | None = None, min_quality: float | None = None):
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
        >>> from immobilize import Polygon
        >>> part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
        >>> sum(len(b) for b in part.iter_enumerate("form", batch_size=2))
        5
        """
        q = query(kind, mu=mu, include_redundant=include_redundant, max_fingers=max_fingers,
                  rank=rank, top=top, min_margin=min_margin, min_quality=min_quality)
        if int(batch_size) < 1:
            raise InvalidGraspError(f"batch_size {batch_size!r}: expected a positive integer",
                                    kind="bad-batch-size")
        for raw in self._core.iter(q, int(batch_size)):
            yield _rows(raw, kind == "second-order", q.ranked)

    def count(self, kind: str = "form", *, mu=None, include_redundant: bool = False,
              max_fingers: int | None = None, algorithm: str = "auto", progress=None,
              top: int | None = None, min_margin: float | None = None,
              min_quality: float | None = None, rank: str | None = None) -> dict:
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
        ``min_quality`` counts only the combinations whose witness has at least that
        quality: these are listed (with witnesses) and counted one by one; with
        ``rank="quality"``, ``top`` counts the ``top`` best by quality.

        Examples
        --------
        >>> from immobilize import Polygon
        >>> Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]]).count()
        {'form': {'1v+2e': 1, '4e': 4}}
        """
        q = query(kind, mu=mu, include_redundant=include_redundant, max_fingers=max_fingers,
                  algorithm=algorithm, top=top, min_margin=min_margin,
                  min_quality=min_quality, rank=rank)
        return {kind: dict(self._core.count(q, progress))}

    def write_grasps(self, path=None, *, kind: str = "form", mu=None, format: str = "jsonl",
                     include_redundant: bool = False, max_fingers: int | None = None,
                     progress=None, append: bool = False, rank: str | None = None,
                     top: int | None = None, min_margin: float | None = None,
                     sample: int | None = None, seed: int = 0,
                     min_quality: float | None = None) -> int:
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
        # The kind and the ranking are checked before the format, the sample after it.
        _job(kind, mu, max_fingers, include_redundant)
        _rank(kind, rank, top, min_margin, include_redundant)
        if format not in ("jsonl", "csv"):
            raise InvalidGraspError(f"format {format!r}: expected 'jsonl' or 'csv'", kind="bad-format")
        q = query(kind, mu=mu, include_redundant=include_redundant, max_fingers=max_fingers,
                  rank=rank, top=top, min_margin=min_margin, sample=sample, seed=seed,
                  min_quality=min_quality)
        target = None if path is None else os.fspath(path)
        return self._core.write(q, target, format, progress, append)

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
        >>> from immobilize import Polygon
        >>> part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
        >>> c = part.feature_counts()
        >>> [(str(r["feature"]), int(r["total"])) for r in c if r["total"]][:3]
        [('e0', 5), ('e1', 2), ('e2', 2)]
        """
        if kind != "form":
            raise InvalidGraspError(f"feature_counts is for kind 'form', not {kind!r}", kind="bad-kind")
        q = query(kind, include_redundant=include_redundant, max_fingers=max_fingers)
        raw = self._core.feature_counts(q, progress)
        names, index = self._finger_features()
        types = sorted(raw, key=lambda t: (-sum(raw[t]), t))
        out = np.zeros(len(names), dtype=[("feature", "U12"), ("total", "u8")] + [(t, "u8") for t in types])
        out["feature"] = names
        for t in types:
            out[t] = np.asarray(raw[t], dtype=np.uint64)[index]
            out["total"] += out[t]
        return out


    def witness(self, features, mu=None, kind: str | None = None) -> list[Finger] | None:
        """A form-closure placement for a combination (force closure with friction
        ``mu``; second-order immobility with ``kind="second-order"``), or None if it has
        none. The form-closure placement is the one the records give: near the centre of
        the combination's most robust region, at short decimals (exact Fractions only
        where no placement of doubles holds).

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
        >>> from immobilize import Polygon
        >>> part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
        >>> [str(f) for f in part.witness(["e0", "e5", "v3"])]
        ['e0:0.7', 'e5:0.3', 'v3']
        >>> part.witness(["e0", "e1"]) is None
        True
        """
        items = _feature_items(features)
        if kind not in (None, "form", "force", "second-order"):
            raise InvalidGraspError(f"kind {kind!r}: expected 'form', 'force' or 'second-order'",
                                    kind="bad-kind")
        m = as_mu(mu)
        core_kind = "second-order" if kind == "second-order" else "form" if m is None else "force"
        try:
            with core_errors():
                admits, fingers = self._core.witness(items, core_kind, mu_to_core(m))
        except ValueError as exc:
            # A combination the question is not built for (second order: at most three
            # fingers of the shapes of docs/formats.md), said in one line.
            raise InvalidGraspError(f"features {list(features)!r}: {exc}"[:300],
                                    kind="unsupported-combination") from None
        if not admits:
            return None
        return _fingers_from_core(fingers)


GRASP_DTYPE = np.dtype([("features", np.int64, (4,)), ("is_vertex", np.bool_, (4,)),
                        ("t", np.float64, (4,)), ("fingers", np.uint8), ("redundant", np.bool_),
                        ("t_rounded", np.bool_), ("quality", np.float64)])
#: Rows of ``enumerate(..., rank="margin")``: the most robust region of each combination.
RANKED_DTYPE = np.dtype(GRASP_DTYPE.descr + [
    ("margin", np.float64), ("t_min", np.float64, (4,)), ("t_max", np.float64, (4,))])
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
    names = ("features", "is_vertex", "t", "fingers", "redundant", "t_rounded", "quality")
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
    """Validated (rank by margin?, top, min_margin) for the core."""
    if rank == "quality":
        return False, None, None
    if rank not in (None, "margin"):
        raise InvalidGraspError(f"rank {rank!r}: expected 'margin' or 'quality'", kind="bad-rank")
    ranked = rank == "margin" or top is not None or min_margin is not None
    if not ranked:
        return False, None, None
    if kind != "form":
        raise InvalidGraspError(f"ranking by margin is for kind 'form', not {kind!r}", kind="bad-rank")
    if include_redundant:
        raise InvalidGraspError("ranking by margin reports minimal combinations only "
                                "(no include_redundant)", kind="bad-option")
    top = _top(top)
    if min_margin is not None:
        try:
            m = float(min_margin)
        except (TypeError, ValueError):
            m = math.nan
        if not math.isfinite(m) or m < 0:
            raise InvalidGraspError(f"min_margin = {min_margin!r}: expected a finite number >= 0",
                                    kind="bad-min-margin")
        min_margin = m
    return True, top, min_margin


def _top(top) -> int | None:
    """A validated ``top`` of a ranking (by margin or by quality)."""
    if top is None:
        return None
    if isinstance(top, bool) or not isinstance(top, (int, np.integer)) or top < 0:
        raise InvalidGraspError(f"top = {top!r}: expected an integer >= 0", kind="bad-top")
    # More than any part has combinations keeps them all: the core counts in 64 bits.
    return min(int(top), 2**63 - 1)


def _sample(kind: str, sample, seed, ranked: bool) -> tuple[int | None, int]:
    """Validated (sample, seed) for the core."""
    if sample is None:
        return None, 0
    if kind != "form" or ranked:
        raise InvalidGraspError("sample is for kind 'form' without ranking", kind="bad-sample")
    for name, v in (("sample", sample), ("seed", seed)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
            raise InvalidGraspError(f"{name} = {v!r}: expected an integer >= 0", kind=f"bad-{name}")
    if seed >= 2**64:
        raise InvalidGraspError(f"seed = {seed!r}: expected an integer from 0 to 2^64 - 1",
                                kind="bad-seed")
    # A sample larger than the part's combinations is all of them (64-bit counts).
    return min(int(sample), 2**64 - 1), int(seed)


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
    if isinstance(features, (str, bytes)) or not isinstance(features, Iterable):
        raise InvalidGraspError(f"features: expected a list of feature names such as "
                                f"['e0', 'v3'], got {features!r}"[:200], kind="malformed-finger")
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
