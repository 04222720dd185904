"""Fingers, friction coefficients and the result of a grasp check.

A *finger* is a frictionless (or, with ``mu``, Coulomb) point contact on one feature of
a polygon part, named as in FORMATS.md:

- ``e<i>:<t>``: a finger inside edge ``i`` (from vertex ``i`` to vertex ``i+1`` in file
  order), at ``p = v_i + t (v_{i+1} - v_i)`` with ``0 < t < 1``;
- ``v<i>``: a finger at the concave (reflex) vertex ``i``, which pushes along the
  inward normals of both incident edges.

Exactness: the engine decides on exact rationals. A decimal ``t`` (``e0:0.1``) means the
IEEE double nearest to it, exactly as a JSON coordinate does; ``p/q`` (``e0:1/3``) is the
exact fraction. Both cross to the core as a pair of integers ``(num, den)``.
"""

from __future__ import annotations

import math
import operator
import re
from dataclasses import dataclass, field
from fractions import Fraction
from numbers import Rational, Real
from typing import Any, Union

from immobilize.errors import InvalidGraspError

__all__ = ["Finger", "parse_finger", "parse_number", "as_mu", "CheckResult"]

Number = Union[float, Fraction]



# The InvalidGraspError kinds raised here; the core raises the others.
def _malformed(message: str) -> InvalidGraspError:
    return InvalidGraspError(message, kind="malformed-finger")


def _t_range(message: str) -> InvalidGraspError:
    return InvalidGraspError(message, kind="t-out-of-range")


def _bad_mu(message: str) -> InvalidGraspError:
    return InvalidGraspError(message, kind="bad-mu")


#: The most digits a number of a finger, of mu or of a feature index may have (Python's
#: limit on reading integers from text). Beyond it the input is refused, naming the limit.
MAX_DIGITS = 4300
#: Feature indices fit the engine's 64-bit indices; no part has nearly as many features.
MAX_INDEX = 2**63 - 1

_FEATURE = re.compile(r"([ev])(\d+)")
_FINGER = re.compile(r"\s*([ev])(\d+)(?::(.*))?\s*")
_DECIMAL = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_FRACTION = re.compile(r"([+-]?\d+)/(\d+)")


def parse_number(text: str) -> Number | None:
    """Read ``t`` or ``mu`` as written on the command line.

    Parameters
    ----------
    text : str
        A decimal (``0.25``, ``1e-3``), read as the nearest double, or a fraction
        ``p/q``, read exactly.

    Returns
    -------
    float or Fraction or None
        None when the text is neither (the caller words the error, it knows the context).

    Raises
    ------
    ValueError
        When the text has more than :data:`MAX_DIGITS` digits.

    Examples
    --------
    >>> parse_number("0.25")
    0.25
    >>> parse_number("1/3")
    Fraction(1, 3)
    >>> parse_number("abc") is None
    True
    """
    text = text.strip()
    digits = sum(c.isdigit() for c in text)
    if digits > MAX_DIGITS:
        raise _TooLong(digits)
    if _DECIMAL.fullmatch(text):
        return float(text)
    match = _FRACTION.fullmatch(text)
    if match and int(match.group(2)) != 0:
        return Fraction(int(match.group(1)), int(match.group(2)))
    return None


class _TooLong(ValueError):
    """A number with more than MAX_DIGITS digits; the caller says where it was."""

    def __init__(self, digits: int):
        super().__init__(digits)
        self.digits = digits


def _too_long(where: str, exc: _TooLong) -> InvalidGraspError:
    return InvalidGraspError(f"{where} has {exc.digits} digits: at most {MAX_DIGITS} are read",
                             kind="too-many-digits")


def _abridged(text: str, keep: int = 24) -> str:
    """A long text cut for a one-line message."""
    return text if len(text) <= keep else f"{text[:keep // 2]}...{text[-keep // 2:]}"


def _exact(value: Any) -> Number:
    # bool is an int, and True as a position is surely a mistake.
    if isinstance(value, bool) or not isinstance(value, Real):
        raise TypeError(f"expected a number, got {value!r}")
    if isinstance(value, Rational):
        return Fraction(value)
    return float(value)


def _show(value: Number) -> str:
    if isinstance(value, Fraction):
        return str(value)
    return repr(float(value))


def _ratio(value: Number) -> tuple[int, int]:
    return value.as_integer_ratio()


@dataclass(frozen=True)
class Finger:
    """One point finger on a feature of a polygon part.

    Parameters
    ----------
    feature : str
        ``"e<i>"`` (edge ``i``) or ``"v<i>"`` (vertex ``i``), file-order indices.
    t : float or Fraction or None
        Position along an edge, strictly between 0 and 1, measured from vertex ``i``
        toward vertex ``i+1``; None for a vertex finger. A float means that exact
        double, a Fraction that exact rational.

    Examples
    --------
    >>> from fractions import Fraction
    >>> str(Finger.edge(0, 0.25))
    'e0:0.25'
    >>> str(Finger.edge(2, Fraction(1, 3)))
    'e2:1/3'
    >>> Finger.vertex(3)
    Finger(feature='v3', t=None)
    """

    feature: str
    t: Number | None = field(default=None)

    def __post_init__(self) -> None:
        if not isinstance(self.feature, str) or not _FEATURE.fullmatch(self.feature):
            raise _malformed(
                f"finger {self.feature!r}: expected a feature e<i> or v<i>")
        if self.kind == "v":
            if self.t is not None:
                raise _malformed(
                    f"finger {self.feature}:{self.t}: a vertex finger takes no position t")
            return
        if self.t is None:
            raise _malformed(
                f"finger {self.feature}: an edge finger needs a position, "
                f"e.g. {self.feature}:0.5")
        try:
            t = _exact(self.t)
        except TypeError as exc:
            raise _malformed(f"finger {self.feature}:{self.t!r}: {exc}") from None
        object.__setattr__(self, "t", t)
        if isinstance(t, float) and not math.isfinite(t):
            raise _t_range(f"finger {self}: t must be a finite number")
        if not 0 < t < 1:
            raise _t_range(
                f"finger {self}: t = {_show(t)} must be strictly between 0 and 1")

    @classmethod
    def edge(cls, i: int, t: Number) -> "Finger":
        """A finger on edge ``e<i>`` at parameter ``t``.

        Examples
        --------
        >>> Finger.edge(0, 0.5)
        Finger(feature='e0', t=0.5)
        """
        return cls(f"e{_index(i)}", t)

    @classmethod
    def vertex(cls, i: int) -> "Finger":
        """A finger at the concave vertex ``v<i>``.

        Examples
        --------
        >>> Finger.vertex(3).index
        3
        """
        return cls(f"v{_index(i)}")

    @property
    def kind(self) -> str:
        """``"e"`` for an edge finger, ``"v"`` for a vertex finger.

        Examples
        --------
        >>> Finger.vertex(3).kind
        'v'
        """
        return self.feature[0]

    @property
    def index(self) -> int:
        """File index of the edge or vertex.

        Examples
        --------
        >>> Finger.edge(4, 0.5).index
        4
        """
        return int(self.feature[1:])

    def to_core(self) -> tuple:
        """The tuple form that ``immobilize._core`` takes.

        Examples
        --------
        >>> from fractions import Fraction
        >>> Finger.edge(0, Fraction(1, 3)).to_core()
        ('e', 0, 1, 3)
        >>> Finger.vertex(3).to_core()
        ('v', 3)
        """
        if self.kind == "v":
            return ("v", self.index)
        num, den = _ratio(self.t)
        return ("e", self.index, num, den)

    def to_dict(self) -> dict:
        """The witness form of FORMATS.md: ``{"feature": "e0", "t": 0.42}``.

        Examples
        --------
        >>> Finger.vertex(3).to_dict()
        {'feature': 'v3'}
        """
        if self.kind == "v":
            return {"feature": self.feature}
        return {"feature": self.feature, "t": float(self.t)}

    def __str__(self) -> str:
        if self.kind == "v":
            return self.feature
        return f"{self.feature}:{_show(self.t)}"


def _index(i: Any) -> int:
    try:
        if isinstance(i, bool):
            raise TypeError
        i = operator.index(i)
    except TypeError:
        raise _malformed(f"feature index {i!r}: expected a non-negative integer") from None
    if i < 0:
        raise _malformed(f"feature index {i}: expected a non-negative integer")
    if i > MAX_INDEX:
        raise InvalidGraspError(f"feature index {_abridged(str(i))} does not exist (indices are below 2^63)",
                                kind="missing-feature")
    return i


def parse_finger(text: str | Finger) -> Finger:
    """Read a finger written as ``e<i>:<t>`` or ``v<i>``.

    Parameters
    ----------
    text : str or Finger
        ``"e0:0.25"`` (decimal: the nearest double), ``"e0:1/3"`` (exact fraction) or
        ``"v3"``. A :class:`Finger` is returned unchanged.

    Returns
    -------
    Finger

    Raises
    ------
    InvalidGraspError
        With a one-line message quoting the text, e.g.
        ``finger 'x3': expected e<i>:<t> or v<i>``.

    Examples
    --------
    >>> parse_finger("e0:0.25")
    Finger(feature='e0', t=0.25)
    >>> parse_finger("e1:1/3")
    Finger(feature='e1', t=Fraction(1, 3))
    >>> parse_finger("v3")
    Finger(feature='v3', t=None)
    """
    if isinstance(text, Finger):
        return text
    if not isinstance(text, str):
        raise _malformed(f"finger {text!r}: expected a string such as 'e0:0.5' or 'v3'")
    match = _FINGER.fullmatch(text)
    if not match:
        raise _malformed(f"finger {text!r}: expected e<i>:<t> or v<i>")
    kind, index, position = match.groups()
    if len(index) > 20 or int(index) > MAX_INDEX:
        what = "edge" if kind == "e" else "vertex"
        raise InvalidGraspError(
            f"finger {_abridged(text)}: {what} index {_abridged(index)} does not exist "
            f"(indices are below 2^63)", kind=f"missing-{what}")
    feature = f"{kind}{int(index)}"
    if kind == "v":
        if position is not None:
            raise _malformed(
                f"finger {text!r}: a vertex finger takes no position; write {feature}")
        return Finger(feature)
    if position is None:
        raise _malformed(
            f"finger {text!r}: an edge finger needs a position, e.g. {feature}:0.5")
    try:
        t = parse_number(position)
    except _TooLong as exc:
        raise _too_long(f"finger {_abridged(text)}: t", exc) from None
    if t is None:
        raise _malformed(
            f"finger {text!r}: t = {position.strip()!r} is not a number "
            f"(write a decimal such as 0.25 or a fraction such as 1/3)")
    # Check here too so the message quotes t as typed ("t = 1", not "t = 1.0").
    written = f"finger {feature}:{position.strip()}: t = {position.strip()}"
    if isinstance(t, float) and not math.isfinite(t):
        raise _t_range(f"{written} is not a finite number")
    if not 0 < t < 1:
        raise _t_range(f"{written} must be strictly between 0 and 1")
    return Finger(feature, t)


def as_mu(mu: Any) -> Number | None:
    """Validate a friction coefficient.

    Parameters
    ----------
    mu : float, Fraction, str or None
        Coulomb friction coefficient; a string is read like ``t`` (decimal or ``p/q``).
        None means frictionless (no force-closure test).

    Returns
    -------
    float or Fraction or None

    Raises
    ------
    InvalidGraspError
        ``mu = -0.1: the friction coefficient must be non-negative`` and the like.

    Examples
    --------
    >>> as_mu("1/4")
    Fraction(1, 4)
    >>> as_mu(0.3)
    0.3
    """
    if mu is None:
        return None
    if isinstance(mu, str):
        try:
            value = parse_number(mu)
        except _TooLong as exc:
            raise _too_long(f"mu = {_abridged(mu.strip())}", exc) from None
        if value is None:
            raise _bad_mu(
                f"mu = {mu.strip()!r}: the friction coefficient must be a number "
                f"(a decimal such as 0.3 or a fraction such as 1/3)")
    else:
        try:
            value = _exact(mu)
        except TypeError:
            raise _bad_mu(
                f"mu = {mu!r}: the friction coefficient must be a number") from None
    if isinstance(value, float) and not math.isfinite(value):
        raise _bad_mu(f"mu = {_show(value)}: the friction coefficient must be finite")
    if value < 0:
        raise _bad_mu(
            f"mu = {_show(value)}: the friction coefficient must be non-negative")
    return value


def mu_to_core(mu: Number | None) -> tuple[int, int] | None:
    """``mu`` as the ``(num, den)`` pair the core takes (None stays None).

    Examples
    --------
    >>> mu_to_core(0.25)
    (1, 4)
    """
    return None if mu is None else _ratio(mu)


@dataclass(frozen=True)
class CheckResult:
    """The verdict on one grasp.

    Attributes
    ----------
    form_closure : bool
        Frictionless first-order form closure: the fingers' wrenches positively span
        the plane's wrench space.
    force_closure : bool or None
        Force closure under Coulomb friction ``mu``; None when no ``mu`` was given.
    second_order : bool
        Second-order immobility of frictionless point fingers (true whenever
        ``form_closure`` is).
    margin : float or None
        Robustness margin in the part's length unit, positive; None unless
        ``form_closure``.
    form_certificate, force_certificate : dict or None
        For a negative verdict, a wrench the fingers cannot resist:
        ``{"wrench": [fx, fy, tau], "exact": ["p/q", "p/q", "p/q"]}``; None otherwise.
    second_order_method : str or None
        Which test decided ``second_order`` (``form-closure`` when first order
        already settles it); None if it was not computed.
    mu : float or Fraction or None
        The friction coefficient the check used.
    quality : float
        The wrench-space quality of the placement with frictionless fingers (Ferrari and
        Canny's epsilon, docs/theory.md): in ``[0, 1]``, 0 unless ``form_closure``, and
        below about ``1e-13`` for grasps that hold only through the rounding of the
        part's coordinates.
    force_quality : float or None
        The same with the friction cones of ``mu`` (0 unless ``force_closure``); None
        when no ``mu`` was given.
    force_margin : float or None
        How far every edge finger may slide along its edge and keep force closure
        under ``mu``, in the part's length unit; None unless ``force_closure``
        (docs/theory.md, "Independent regions").

    Examples
    --------
    >>> r = CheckResult(form_closure=True, force_closure=None, second_order=True,
    ...                 margin=0.5, form_certificate=None, force_certificate=None,
    ...                 second_order_method="first-order")
    >>> r.to_dict()["margin"]
    0.5
    """

    form_closure: bool
    force_closure: bool | None
    second_order: bool
    margin: float | None
    form_certificate: dict | None
    force_certificate: dict | None
    second_order_method: str | None
    mu: Number | None = None
    quality: float = 0.0
    force_quality: float | None = None
    force_margin: float | None = None

    @classmethod
    def from_core(cls, raw: dict, mu: Number | None = None) -> "CheckResult":
        """Build from the dict that ``_core.Polygon.check`` returns.

        Examples
        --------
        >>> CheckResult.from_core({"form_closure": False, "second_order": False,
        ...     "margin": None, "form_certificate": None, "force_certificate": None,
        ...     "second_order_method": "none"}).force_closure is None
        True
        """
        margin = raw.get("margin")
        return cls(
            form_closure=bool(raw["form_closure"]),
            force_closure=None if mu is None else bool(raw["force_closure"]),
            second_order=bool(raw["second_order"]),
            margin=None if margin is None else float(margin),
            form_certificate=raw.get("form_certificate"),
            force_certificate=raw.get("force_certificate") if mu is not None else None,
            second_order_method=raw.get("second_order_method"),
            mu=mu,
            quality=float(raw.get("quality", 0.0)),
            force_quality=None if mu is None else float(raw.get("force_quality", 0.0)),
            force_margin=None if raw.get("force_margin") is None else float(raw["force_margin"]),
        )

    def to_dict(self) -> dict:
        """The ``immobilize check --json`` object of FORMATS.md.

        Keys, in order: ``form_closure``, ``force_closure`` (only when ``mu`` was
        given), ``second_order``, ``margin`` (null unless form closure), then the
        extensions ``quality``, ``force_quality`` and ``force_margin`` (with ``mu``; the
        margin null unless force closure), ``second_order_method``,
        ``form_certificate`` and, with ``mu``, ``force_certificate``.

        Examples
        --------
        >>> r = CheckResult(False, None, False, None, None, None, "none")
        >>> list(r.to_dict())
        ['form_closure', 'second_order', 'margin', 'quality', 'second_order_method', 'form_certificate']
        """
        out: dict[str, Any] = {"form_closure": self.form_closure}
        if self.force_closure is not None:
            out["force_closure"] = self.force_closure
        out["second_order"] = self.second_order
        out["margin"] = self.margin if self.form_closure else None
        out["quality"] = self.quality
        if self.force_closure is not None:
            out["force_quality"] = self.force_quality
            out["force_margin"] = self.force_margin if self.force_closure else None
        out["second_order_method"] = self.second_order_method
        out["form_certificate"] = self.form_certificate
        if self.force_closure is not None:
            out["force_certificate"] = self.force_certificate
        return out
