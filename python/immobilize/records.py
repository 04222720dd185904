"""Grasp records: reading back what ``immobilize enumerate --format jsonl`` writes.

A record (FORMATS.md, "Grasp records") is one JSON object per line::

    {"kind": "form", "features": ["e0", "e5", "v3"], "fingers": 3, "redundant": false,
     "witness": [{"feature": "e0", "t": 0.42}, {"feature": "e5", "t": 0.61}, {"feature": "v3"}]}

Force records carry ``"mu"`` (and ``"mu_exact"``, ``"p/q"``, when it is not a double);
ranked records (``--rank margin``) carry ``"margin"`` and ``"region"`` (one
``{"feature", "t_min", "t_max"}`` per edge finger, ``{"feature"}`` per
vertex finger). A witness edge finger may carry ``"t_exact"`` (``"p/q"``) when its
position is not a double; it is then used instead of ``t``.

:func:`read_grasp_records` reads such a file (the pictures of ``immobilize plot
--grasps`` come from it); :func:`records_from_array` turns rows of
:meth:`Polygon.enumerate` into the same objects. Nothing here decides closure: a record's
witness is checked again with :meth:`Polygon.check` wherever a verdict is shown.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass
from fractions import Fraction
from typing import Iterable, Sequence

from immobilize.closure import Finger, as_mu, parse_finger
from immobilize.errors import GraspFileError, ImmobilizeError, InvalidGraspError

__all__ = ["GraspRecord", "read_grasp_records", "records_from_array", "combination_type",
           "validate_region"]

_FEATURE = re.compile(r"[ev][0-9]+")


def combination_type(features: Iterable[str]) -> str:
    """The combination type of a multiset of features, as ``Polygon.count`` names it.

    ``<n>v+<m>e``, with ``(<k>x2)`` appended when ``k`` edges (or vertices) carry two
    fingers each.

    Examples
    --------
    >>> combination_type(["e0", "e5", "v3"])
    '1v+2e'
    >>> combination_type(["e1", "e1", "e4", "e6"])
    '4e(1x2)'
    """
    features = list(features)
    edges = sorted(f for f in features if f.startswith("e"))
    vertices = sorted(f for f in features if f.startswith("v"))
    parts = []
    if vertices:
        parts.append(f"{len(vertices)}v")
    if edges:
        parts.append(f"{len(edges)}e")
    name = "+".join(parts)
    ordered = edges + vertices
    doubled = sum(1 for a, b in zip(ordered, ordered[1:]) if a == b)
    return name + (f"({doubled}x2)" if doubled else "")


@dataclass(frozen=True)
class GraspRecord:
    """One grasp record (FORMATS.md), with its witness as :class:`Finger` objects.

    Attributes
    ----------
    kind : str or None
        ``"form"``, ``"force"``, ``"second-order"``; None for a bare list of fingers.
    features : tuple of str
        The multiset of features, as in the record.
    witness : tuple of Finger
        The witness placement (exact ``t`` when the record has ``t_exact``).
    mu : float or Fraction or None
        The friction coefficient of a force record.
    redundant : bool
    margin : float or None
        Present in ranked records.
    region : tuple of dict or None
        The independent intervals of a ranked record, as in the file.
    number : int or None
        1-based line number in the file the record was read from.
    source : str or None
        That file's name.

    Examples
    --------
    >>> r = GraspRecord.from_dict({"kind": "form", "features": ["e0", "v3"],
    ...     "witness": [{"feature": "e0", "t": 0.5}, {"feature": "v3"}]})
    >>> [str(f) for f in r.witness], r.combination_type
    (['e0:0.5', 'v3'], '1v+1e')
    """

    kind: str | None
    features: tuple[str, ...]
    witness: tuple[Finger, ...]
    mu: float | Fraction | None = None
    redundant: bool = False
    margin: float | None = None
    region: tuple[dict, ...] | None = None
    number: int | None = None
    source: str | None = None

    def where(self) -> str:
        """``file:line`` of a record read from a file, else ``grasp``."""
        if self.source is None:
            return "grasp" if self.number is None else f"grasp #{self.number}"
        return f"{self.source}:{self.number}"

    @property
    def fingers(self) -> int:
        """Number of fingers."""
        return len(self.witness)

    @property
    def combination_type(self) -> str:
        """``"1v+2e"``, ``"4e(1x2)"``, ... (see :func:`combination_type`)."""
        return combination_type(self.features)

    @classmethod
    def from_fingers(cls, fingers: Iterable[str | Finger]) -> "GraspRecord":
        """A record-like object for a plain list of fingers (kind None)."""
        witness = tuple(parse_finger(f) for f in fingers)
        return cls(kind=None, features=tuple(f.feature for f in witness), witness=witness)

    @classmethod
    def from_dict(cls, data: dict, number: int | None = None,
                  source: str | None = None) -> "GraspRecord":
        """Read one record object; raises ``ValueError`` naming the bad field."""
        if not isinstance(data, dict):
            raise ValueError("expected a JSON object (one grasp record per line)")
        kind = data.get("kind")
        if kind is not None and not isinstance(kind, str):
            raise ValueError(f"\"kind\" {kind!r}: expected a string such as \"form\"")
        witness = data.get("witness")
        if not isinstance(witness, list) or not witness:
            raise ValueError("\"witness\": expected a non-empty list of fingers")
        fingers = tuple(_witness_finger(w, j) for j, w in enumerate(witness))
        features = data.get("features", [f.feature for f in fingers])
        if (not isinstance(features, list) or not all(isinstance(f, str) for f in features)
                or sorted(features) != sorted(f.feature for f in fingers)):
            raise ValueError("\"features\": expected the list of the witness's features")
        mu = data.get("mu_exact") if isinstance(data.get("mu_exact"), str) else data.get("mu")
        try:
            mu = as_mu(mu) if mu is not None else None
        except InvalidGraspError as exc:
            raise ValueError(f"\"mu\": {exc}") from None
        margin = data.get("margin")
        if margin is not None and not (isinstance(margin, (int, float))
                                       and not isinstance(margin, bool) and math.isfinite(margin)):
            raise ValueError(f"\"margin\" {margin!r}: expected a number")
        region = data.get("region")
        if region is not None:
            region = tuple(validate_region(region, None, where="\"region\""))
        return cls(kind=kind, features=tuple(features), witness=fingers, mu=mu,
                   redundant=bool(data.get("redundant", False)),
                   margin=None if margin is None else float(margin), region=region,
                   number=number, source=source)

    def to_dict(self) -> dict:
        """The FORMATS.md object (``t`` as a double; ``t_exact`` when it is not one)."""
        out: dict = {} if self.kind is None else {"kind": self.kind}
        if self.mu is not None:
            out["mu"] = float(self.mu)
            if isinstance(self.mu, Fraction) and Fraction(float(self.mu)) != self.mu:
                out["mu_exact"] = f"{self.mu.numerator}/{self.mu.denominator}"
        out.update(features=list(self.features), fingers=self.fingers, redundant=self.redundant)
        witness = []
        for f in self.witness:
            entry = f.to_dict()
            if f.kind == "e" and isinstance(f.t, Fraction) and Fraction(float(f.t)) != f.t:
                entry["t_exact"] = f"{f.t.numerator}/{f.t.denominator}"
            witness.append(entry)
        out["witness"] = witness
        if self.margin is not None:
            out["margin"] = self.margin
        if self.region is not None:
            out["region"] = [dict(r) for r in self.region]
        return out


def _feature_key(feature: str) -> tuple[int, int]:
    # Edges before vertices, each by index (e2 before e10), as the engine writes them.
    return (feature[0] == "v", int(feature[1:]))


def _witness_finger(entry, j: int) -> Finger:
    where = f"witness[{j}]"
    if not isinstance(entry, dict) or not isinstance(entry.get("feature"), str):
        raise ValueError(f"{where}: expected {{\"feature\": \"e0\", \"t\": 0.5}} or "
                         "{\"feature\": \"v3\"}")
    feature = entry["feature"]
    if not _FEATURE.fullmatch(feature):
        raise ValueError(f"{where}: feature {feature!r}: expected e<i> or v<i>")
    try:
        if feature.startswith("v"):
            return parse_finger(feature)
        exact = entry.get("t_exact")
        if isinstance(exact, str):
            return parse_finger(f"{feature}:{exact}")
        t = entry.get("t")
        if isinstance(t, bool) or not isinstance(t, (int, float)):
            raise ValueError(f"{where}: edge finger {feature} needs a number \"t\"")
        return Finger(feature, float(t))
    except InvalidGraspError as exc:
        raise ValueError(f"{where}: {exc}") from None


def validate_region(region, n: int | None, where: str = "region") -> list[dict]:
    """Check a ``"region"`` list and return it as plain dictionaries.

    Parameters
    ----------
    region : list of dict
        ``{"feature": "e0", "t_min": 0.31, "t_max": 0.52}`` per edge finger,
        ``{"feature": "v3"}`` per vertex finger.
    n : int or None
        Number of edges of the part, to check the indices; None skips that check.

    Raises
    ------
    ValueError
        Naming the entry and the problem.

    Examples
    --------
    >>> validate_region([{"feature": "e0", "t_min": 0.25, "t_max": 0.5}], 4)
    [{'feature': 'e0', 't_min': 0.25, 't_max': 0.5}]
    """
    if not isinstance(region, (list, tuple)):
        raise _region_error(f"{where}: expected a list of intervals")
    out = []
    for j, entry in enumerate(region):
        at = f"{where}[{j}]"
        if not isinstance(entry, dict) or not isinstance(entry.get("feature"), str):
            raise _region_error(f"{at}: expected {{\"feature\": \"e0\", \"t_min\": ..., "
                                "\"t_max\": ...}}")
        feature = entry["feature"]
        if not _FEATURE.fullmatch(feature):
            raise _region_error(f"{at}: feature {feature!r}: expected e<i> or v<i>")
        if n is not None and int(feature[1:]) >= n:
            raise _region_error(f"{at}: feature {feature}: the part has {n} "
                                f"{'edges' if feature[0] == 'e' else 'vertices'}")
        if feature[0] == "v":
            out.append({"feature": feature})
            continue
        lo, hi = entry.get("t_min"), entry.get("t_max")
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                   for v in (lo, hi)) or not 0 <= lo <= hi <= 1:
            raise _region_error(f"{at}: {feature}: expected numbers 0 <= t_min <= t_max <= 1, "
                                f"got t_min = {lo!r}, t_max = {hi!r}")
        out.append({"feature": feature, "t_min": float(lo), "t_max": float(hi)})
    return out


def _region_error(message: str) -> ImmobilizeError:
    return InvalidGraspError(message, kind="bad-region")


def read_grasp_records(path: str | os.PathLike, limit: int | None = None) -> list[GraspRecord]:
    """Read grasp records from a JSONL file, in file order.

    Parameters
    ----------
    path : str or path-like
        A file written by ``immobilize enumerate --format jsonl`` (or by hand). Blank
        lines are skipped.
    limit : int, optional
        Stop after this many records (the rest of the file is not read).

    Returns
    -------
    list of GraspRecord
        ``number`` is each record's line number.

    Raises
    ------
    GraspFileError
        One line, ``file:line: problem``, for an unreadable file, malformed JSON or a
        record that is not a grasp.

    Examples
    --------
    >>> records = read_grasp_records("grasps.jsonl", limit=6)  # doctest: +SKIP
    """
    name = os.fspath(path)
    out: list[GraspRecord] = []
    if limit is not None and limit <= 0:
        return out
    try:
        stream = open(name, encoding="utf-8")
    except OSError as exc:
        raise GraspFileError(name, f"cannot read file: {exc.strerror or exc}") from None
    with stream:
        try:
            for number, line in enumerate(stream, start=1):
                if not line.strip():
                    continue
                try:
                    data = json.loads(line)
                except json.JSONDecodeError as exc:
                    raise GraspFileError(name, f"malformed JSON: {exc.msg}", number,
                                         exc.colno) from None
                except RecursionError:
                    raise GraspFileError(name, "malformed JSON: nested too deeply", number) from None
                except ValueError:
                    # An integer beyond Python's digit limit (4,300).
                    raise GraspFileError(name, "malformed JSON: a number has too many digits",
                                         number) from None
                try:
                    out.append(GraspRecord.from_dict(data, number, name))
                except ValueError as exc:
                    raise GraspFileError(name, str(exc), number) from None
                if limit is not None and len(out) >= limit:
                    break
        except UnicodeDecodeError:
            raise GraspFileError(name, "not a UTF-8 text file (expected JSON lines)") from None
    return out


def records_from_array(grasps, kind: str = "form", *, mu=None,
                       margins: Sequence[float] | None = None, part=None) -> list[GraspRecord]:
    """Turn rows of :meth:`Polygon.enumerate` into :class:`GraspRecord` objects.

    Parameters
    ----------
    grasps : numpy structured array
        Rows of :meth:`Polygon.enumerate` / :meth:`Polygon.iter_enumerate`.
    kind : str
        The kind the rows were enumerated for.
    mu : optional
        Their friction coefficient (force closure).
    margins : sequence of float, optional
        A margin per row (NaN for none), e.g. from ``Polygon.check_batch(margin=True)``.
        Rows of ``Polygon.enumerate(..., rank="margin")`` bring their own margin and
        ``region`` instead.
    part : Polygon, optional
        For a row flagged ``t_rounded``, take the exact witness from
        :meth:`Polygon.witness` (of the same kind) instead of the rounded ``t``.

    Examples
    --------
    >>> from immobilize import Polygon
    >>> part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
    >>> records_from_array(part.enumerate("form"))[0].combination_type
    '1v+2e'
    """
    mu = as_mu(mu)
    ranked = grasps.dtype.names is not None and "t_min" in grasps.dtype.names
    out = []
    for j, row in enumerate(grasps):
        k = int(row["fingers"])
        names = [("v" if row["is_vertex"][i] else "e") + str(int(row["features"][i]))
                 for i in range(k)]
        exact = (part.witness(names, mu=mu if kind == "force" else None, kind=kind)
                 if part is not None and bool(row["t_rounded"]) else None)
        fingers = tuple(exact) if exact else tuple(
            Finger(name) if name[0] == "v" else Finger(name, float(row["t"][i]))
            for i, name in enumerate(names))
        margin = None
        if margins is not None and math.isfinite(margins[j]):
            margin = float(margins[j])
        region = None
        if ranked:
            # rows of enumerate(rank="margin"): the row's margin and region (none when no
            # box of doubles holds: NaN intervals)
            margin = float(row["margin"])
            if all(name[0] == "v" or math.isfinite(row["t_min"][i]) for i, name in enumerate(names)):
                region = tuple({"feature": name} if name[0] == "v" else
                               {"feature": name, "t_min": float(row["t_min"][i]),
                                "t_max": float(row["t_max"][i])}
                               for i, name in enumerate(names))
        out.append(GraspRecord(kind=kind, features=tuple(sorted((f.feature for f in fingers),
                                                                key=_feature_key)),
                               witness=fingers, mu=mu, redundant=bool(row["redundant"]),
                               margin=margin, region=region))
    return out
