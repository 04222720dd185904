"""Errors raised by immobilize.

Every error a user can cause by giving bad input is an :class:`ImmobilizeError`, which
is a :class:`ValueError`, so ``except ValueError`` keeps working for callers who do not
care about the details. Each message is one line that names the problem and where it
is (file, line and column, vertex or edge index, finger); the command-line tool prints it
unchanged after ``immobilize: error:``.

The compiled core raises its own ``InvalidPartError`` and ``InvalidGraspError``; the
Python layer translates them (:func:`core_errors`) into the classes defined here, so that
users catch everything from ``immobilize`` and never import ``immobilize._core``.
"""

from __future__ import annotations

import contextlib
from typing import Iterator, Sequence

__all__ = [
    "ImmobilizeError",
    "InvalidPartError",
    "InvalidGraspError",
    "PartFileError",
    "GraspFileError",
    "core_errors",
]


class ImmobilizeError(ValueError):
    """Base class of every bad-input error raised by immobilize."""


class InvalidPartError(ImmobilizeError):
    """The part itself is not valid (too few vertices, self-intersection, ...).

    Attributes
    ----------
    kind : str or None
        Machine-readable reason: ``too-few-vertices``, ``non-finite``,
        ``repeated-vertex``, ``zero-length-edge``, ``self-intersection``,
        ``coordinate-span`` (coordinates from near the top of the range of doubles to
        below what one scaling keeps exact), or ``bad-shape`` when the vertex array is
        not (n, 2).
    vertices : tuple of int
        File indices of the vertices involved.
    edges : tuple of int
        File indices of the edges involved.

    Examples
    --------
    >>> from immobilize import Polygon, InvalidPartError
    >>> try:
    ...     Polygon([[0, 0], [1, 0]])
    ... except InvalidPartError as err:
    ...     print(err.kind)
    too-few-vertices
    """

    def __init__(self, message: str, kind: str | None = None,
                 vertices: Sequence[int] = (), edges: Sequence[int] = ()):
        super().__init__(message)
        self.kind = kind
        self.vertices = tuple(vertices)
        self.edges = tuple(edges)


class InvalidGraspError(ImmobilizeError):
    """A finger or the friction coefficient is not valid for the part.

    Attributes
    ----------
    finger : int or None
        Position of the offending finger in the list given (0-based), when known.
    grasp : int or None
        Row of the offending grasp in a batch, when known.
    kind : str or None
        Machine-readable reason: ``malformed-finger``, ``missing-edge``,
        ``missing-vertex``, ``t-out-of-range``, ``convex-vertex``, ``no-fingers``,
        ``too-many-fingers``, ``bad-mu`` or ``bad-array``.

    Examples
    --------
    >>> from immobilize import parse_finger, InvalidGraspError
    >>> try:
    ...     parse_finger("x3")
    ... except InvalidGraspError as err:
    ...     print(err)
    finger 'x3': expected e<i>:<t> or v<i>
    """

    def __init__(self, message: str, finger: int | None = None, grasp: int | None = None,
                 kind: str | None = None):
        super().__init__(message)
        self.finger = finger
        self.grasp = grasp
        self.kind = kind


class PartFileError(ImmobilizeError):
    """A part file cannot be read or does not describe a valid part.

    ``str()`` is one line, ``file:line:col: message``, with line and column present only
    when the problem has a position in the text (malformed JSON).

    Attributes
    ----------
    file : str
        The path as the user gave it.
    message : str
        The problem, without the file name.
    line, col : int or None
        1-based position in the file, when known.

    Examples
    --------
    >>> from immobilize import PartFileError
    >>> str(PartFileError("part.json", "malformed JSON: Expecting ',' delimiter", 3, 14))
    "part.json:3:14: malformed JSON: Expecting ',' delimiter"
    """

    def __init__(self, file: str, message: str, line: int | None = None,
                 col: int | None = None):
        self.file = str(file)
        self.message = message
        self.line = line
        self.col = col
        super().__init__(str(self))

    def __str__(self) -> str:
        where = self.file
        if self.line is not None:
            where += f":{self.line}"
            if self.col is not None:
                where += f":{self.col}"
        return f"{where}: {self.message}"


class GraspFileError(PartFileError):
    """A grasp-record file (``immobilize plot --grasps``) cannot be read.

    Same one-line form and attributes as :class:`PartFileError`: ``file:line: message``,
    ``line`` being the record's line.

    Examples
    --------
    >>> from immobilize.errors import GraspFileError
    >>> str(GraspFileError("grasps.jsonl", '"witness": expected a non-empty list', 4))
    'grasps.jsonl:4: "witness": expected a non-empty list'
    """


def _one_line(exc: BaseException) -> str:
    # The contract promises one-line messages; keep the promise even if one slips.
    return " ".join(str(exc).split())


@contextlib.contextmanager
def core_errors(finger_names: Sequence[str] | None = None) -> Iterator[None]:
    """Translate the compiled core's errors into the classes of this module.

    Parameters
    ----------
    finger_names : sequence of str, optional
        The fingers as the user wrote them, so that a grasp error can quote the finger
        (``finger e9:0.5: ...``) rather than only its position in the list.

    Examples
    --------
    >>> from immobilize.errors import core_errors
    >>> with core_errors():
    ...     pass
    """
    from immobilize import _core

    try:
        yield
    except _core.InvalidPartError as exc:
        raise InvalidPartError(
            _one_line(exc),
            kind=getattr(exc, "kind", None),
            vertices=getattr(exc, "vertices", ()) or (),
            edges=getattr(exc, "edges", ()) or (),
        ) from exc
    except _core.InvalidGraspError as exc:
        finger = getattr(exc, "finger", None)
        grasp = getattr(exc, "grasp", None)
        message = _one_line(exc)
        if finger_names is not None and finger is not None and 0 <= finger < len(finger_names):
            message = _quote_finger(message, finger, finger_names[finger])
        raise InvalidGraspError(message, finger=finger, grasp=grasp,
                                kind=getattr(exc, "kind", None)) from exc


def _quote_finger(message: str, index: int, name: str) -> str:
    # The core names a finger by its list position ("finger 2: ..."); users wrote
    # "e9:0.5", which is what they will recognise on the command line.
    prefix = f"finger {index}: "
    if message.startswith(prefix):
        message = message[len(prefix):]
    return f"finger {name}: {message}"
