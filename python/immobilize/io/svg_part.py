"""SVG parts: the outline drawn by ``polygon``, ``polyline``, ``path``, ``rect`` and ``line``.

Parsing, styles, ``<use>`` references, ``display: none`` and the transforms of nested
groups are svgelements' (1.9); this module walks the shapes it returns, applies each
shape's full transform itself (so that exactly representable transforms keep
coordinates exact) and hands the outlines to :mod:`immobilize.io._outline`.

What becomes the part
    Every rendered shape is geometry: ``polygon`` and ``rect`` are closed, a ``path``
    subpath is closed by ``Z`` (or by ending where it started), ``polyline``, ``line`` and
    open subpaths are pieces that must join end to end into loops. Exactly one outer
    loop must remain (``contour=K`` picks one of several); a loop inside it is a hole,
    refused until holes are supported. ``text`` and ``image`` are ignored.

Units and coordinates
    The part's unit is the unit of the root ``width`` (else ``height``): ``mm``, ``cm``,
    ``in``, ``pt``, ``pc`` or ``px`` (a unitless width is CSS pixels, ``px``; ``Q`` is read
    as a quarter millimetre and reported as ``mm``). With a ``viewBox`` one user unit is
    ``width / viewBox-width`` of that unit (``height`` likewise; a uniform scale unless
    ``preserveAspectRatio="none"``); without one, a user unit is a CSS pixel (1/96 in).
    Without a root width and height (or with percentages or font-relative units) the
    coordinates are the user coordinates and the part has no unit. The viewBox origin
    and alignment offsets are not applied: a translation changes no grasp, and leaving it
    out keeps coordinates exact. SVG's y axis points down; the reader negates y (exactly)
    so that the part, drawn y-up as in the other formats, looks as it does in the SVG.

Curves
    ``C``/``S``/``Q``/``T``/``A`` path commands, rounded ``rect`` corners, ``circle`` and
    ``ellipse`` are refused with the element and the command unless ``flatten=TOL`` is
    given; then each curve becomes chords within ``TOL`` (in the part's unit) of it.

Places in messages
    ``<path id="outline">`` when the element has an id, else ``<path> #2`` (the second
    ``path`` in document order, counting from 1); ``subpath 2`` inside a path.
"""

from __future__ import annotations

import io
import math
import os
import re
import xml.etree.ElementTree as ET
from fractions import Fraction

from immobilize.errors import PartFileError
from immobilize.io._outline import (
    OutlineError,
    Piece,
    check_read_options,
    curve_hint,
    flatten_bezier,
    flatten_elliptic_arc,
    fmt,
    outline_errors,
    polygon_from_pieces,
    require,
)

__all__ = ["read_svg_part"]

# CSS pixels per unit. Exact ratios: conversions between them are done in fractions.
_PX_PER_UNIT = {
    "px": Fraction(1), "in": Fraction(96), "cm": Fraction(9600, 254),
    "mm": Fraction(960, 254), "Q": Fraction(240, 254), "pt": Fraction(4, 3), "pc": Fraction(16),
}
_UNIT_NAME = {"": "px", "px": "px", "in": "in", "cm": "cm", "mm": "mm", "Q": "mm",
              "pt": "pt", "pc": "pc"}
_ROOT_FRAME_ATTRS = ("width", "height", "viewBox", "preserveAspectRatio")
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_CURVE_NAMES = {"CubicBezier": ("C", "S", "cubic Bézier"),
                "QuadraticBezier": ("Q", "T", "quadratic Bézier"),
                "Arc": ("A", "A", "elliptical arc")}

#: Elements of the drawing once every ``<use>`` is expanded (svgelements copies each
#: referenced subtree). Ten nested groups of ten ``<use>`` each are 10^10 elements from a
#: 2 kB file; the count is made on the XML tree first, without expanding anything.
MAX_SVG_ELEMENTS = 1_000_000
#: Nesting depth of elements, ``<use>`` expansions included (svgelements and the XML
#: writer recurse per level).
MAX_SVG_DEPTH = 500
#: Elements outside this namespace (or none) are not SVG.
SVG_NAMESPACE = "http://www.w3.org/2000/svg"
_XLINK_HREF = "{http://www.w3.org/1999/xlink}href"


def _svgelements(name: str):
    return require("svgelements", name, "SVG")


def read_svg_part(path: str | os.PathLike, *, flatten: float | None = None,
                  contour: int | None = None, join_tolerance: float | None = None):
    """Read a polygon part from an SVG drawing.

    Parameters
    ----------
    path : str or path-like
    flatten : float, optional
        Replace curves by chords within this distance (in the part's unit); without it,
        curves are an error.
    contour : int, optional
        Which outer outline to read (0-based, in document order) when there are several.
    join_tolerance : float, optional
        Absolute distance under which endpoints of open pieces are joined (default:
        ``JOIN_TOLERANCE_RELATIVE`` of the drawing's size, see :mod:`immobilize.io._outline`).

    Returns
    -------
    Polygon

    Raises
    ------
    PartFileError
        ``part.svg:3:5: malformed XML: ...``, ``part.svg: <path id="p">: segment 3, C
        (cubic Bézier) from (4, 0) is curved; give --flatten TOL ...``, holes, several
        outlines, or the engine's validation message after the element.

    Examples
    --------
    >>> from immobilize.io import read_svg_part
    >>> part = read_svg_part("bracket.svg")  # doctest: +SKIP
    """
    flatten, contour = check_read_options(flatten, contour)
    name = os.fspath(path)
    se = _svgelements(name)
    try:
        with open(path, "rb") as stream:
            data = stream.read()
    except OSError as exc:
        raise PartFileError(name, f"cannot read file: {exc.strerror or exc}") from None
    try:
        root = ET.fromstring(data)
    except (LookupError, UnicodeError) as exc:
        # An encoding the XML declaration names that Python does not know, or bytes
        # that are not in it.
        raise PartFileError(name, f"cannot decode the XML: {exc}") from None
    except ET.ParseError as exc:
        line, col = exc.position
        message = re.sub(r": line \d+, column \d+$", "", str(exc))
        raise PartFileError(name, f"malformed XML: {message}", line, col + 1) from None
    if _local(root.tag) != "svg":
        raise PartFileError(name, f"not an SVG document: the root element is <{_local(root.tag)}>")
    namespace = root.tag[1:].rsplit("}", 1)[0] if root.tag.startswith("{") else None
    if namespace not in (None, SVG_NAMESPACE):
        # svgelements would return a bare element without shapes (an AttributeError).
        raise PartFileError(name, f"not an SVG document: the root <svg> is in the namespace "
                                  f"{namespace!r}, not {SVG_NAMESPACE!r}")
    with outline_errors(name):
        _check_expansion(root)
        sx, sy, units = _root_frame(root, se)
    # The root viewport is applied here (exactly), not by svgelements (which rounds
    # 1/25.4): give it the document without the root's frame attributes.
    for attr in _ROOT_FRAME_ATTRS:
        root.attrib.pop(attr, None)
    try:
        document = se.SVG.parse(io.BytesIO(ET.tostring(root)), reify=False)
    except Exception as exc:  # noqa: BLE001 - svgelements raises assorted types
        raise PartFileError(name, f"cannot parse the SVG: {type(exc).__name__}: {exc}") from None
    with outline_errors(name):
        pieces = _pieces(document, se, sx, sy, units, flatten)
    return polygon_from_pieces(name, pieces, units, contour=contour,
                               join_tolerance=join_tolerance)


def _check_expansion(root) -> None:
    """Refuse a document that expands to too many elements, nests too deeply, or whose
    ``<use>`` refers to an element containing it; before svgelements expands anything.

    One depth-first pass over the XML tree, iterative, with the size and depth of each
    element's expansion memoised, so a shared subtree is measured once.
    """
    ids: dict[str, ET.Element] = {}
    for element in root.iter():
        key = element.get("id")
        if key is not None:
            ids.setdefault(key, element)

    def parts(element):
        kids = [k for k in element if isinstance(k.tag, str)]
        if _local(element.tag) == "use":
            ref = (element.get("href") or element.get(_XLINK_HREF) or "").strip()
            target = ids.get(ref[1:]) if ref.startswith("#") else None
            if target is not None:
                kids.append(target)
        return kids

    measured: dict[ET.Element, tuple[int, int]] = {}   # element -> (elements, depth)
    open_: set[ET.Element] = set()   # on the current path
    # (element, None) to enter it; (element, its parts) to finish it.
    stack: list[tuple[ET.Element, list | None]] = [(root, None)]
    while stack:
        element, kids = stack.pop()
        if kids is not None:
            open_.discard(element)
            count, depth = 1, 0
            for kid in kids:
                c, d = measured[kid]
                count += c
                depth = max(depth, d)
            measured[element] = (count, depth + 1)
            if count > MAX_SVG_ELEMENTS:
                raise OutlineError(
                    f"the drawing expands to more than {MAX_SVG_ELEMENTS} elements once "
                    f"<use> references are copied ({_label_of(element)} alone has {count})")
            if depth + 1 > MAX_SVG_DEPTH:
                raise OutlineError(f"elements are nested more than {MAX_SVG_DEPTH} deep "
                                   f"(<use> references included), at {_label_of(element)}")
            continue
        if element in measured:
            continue
        open_.add(element)
        kids = parts(element)
        stack.append((element, kids))
        for kid in kids:
            if kid in open_:
                raise OutlineError(
                    f"{_label_of(element)} refers to {_label_of(kid)}, which contains it: "
                    "a <use> cycle")
            if kid not in measured:
                stack.append((kid, None))


def _label_of(element) -> str:
    tag = _local(element.tag)
    key = element.get("id")
    if key is not None:
        return f'<{tag} id="{key}">'
    ref = element.get("href") or element.get(_XLINK_HREF)
    return f'<{tag} href="{ref}">' if ref is not None else f"<{tag}>"


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else str(tag)


def _length(se, root, attr: str):
    text = root.get(attr)
    if text is None:
        return None
    length = se.Length(text.strip())
    if length.units not in _PX_PER_UNIT and length.units != "":
        return None   # %, em, ex, vw, ...: no physical size
    if not (math.isfinite(length.amount) and length.amount > 0):
        raise OutlineError(f"<svg>: {attr} = {text!r}: expected a positive length such as 100mm")
    return length


def _root_frame(root, se) -> tuple[float, float, str | None]:
    """(x scale, y scale, unit) from user units to the part's unit."""
    width, height = _length(se, root, "width"), _length(se, root, "height")
    viewbox = root.get("viewBox")
    box = None
    if viewbox is not None:
        numbers = [float(n) for n in _NUMBER.findall(viewbox)]
        if len(numbers) != 4 or not all(math.isfinite(n) for n in numbers) \
                or numbers[2] <= 0 or numbers[3] <= 0:
            raise OutlineError(f"<svg>: viewBox = {viewbox!r}: expected four numbers "
                               "min-x min-y width height, with a positive width and height")
        box = numbers
    reference = width if width is not None else height
    if reference is None:
        return 1.0, 1.0, None
    unit = reference.units or "px"
    per_unit = _PX_PER_UNIT[unit]
    if unit == "Q":
        per_unit = _PX_PER_UNIT["mm"]   # report millimetres

    def in_unit(length) -> float:
        if length is None:
            return None
        ratio = _PX_PER_UNIT[length.units or "px"] / per_unit
        return length.amount if ratio == 1 else float(Fraction(length.amount) * ratio)

    if box is None:
        scale = float(1 / per_unit)   # a user unit is a CSS pixel
        return scale, scale, _UNIT_NAME[unit]
    w, h = in_unit(width), in_unit(height)
    sx = w / box[2] if w is not None else None
    sy = h / box[3] if h is not None else None
    if sx is None:
        sx = sy
    if sy is None:
        sy = sx
    aspect = (root.get("preserveAspectRatio") or "xMidYMid meet").split()
    if "none" not in aspect:
        sx = sy = (max if "slice" in aspect else min)(sx, sy)
    return sx, sy, _UNIT_NAME[unit]


def _label(element, counts: dict[str, int]) -> str:
    tag = element.values.get("tag", type(element).__name__.lower())
    counts[tag] = counts.get(tag, 0) + 1
    ident = element.values.get("id")
    return f'<{tag} id="{ident}">' if ident else f"<{tag}> #{counts[tag]}"


def _check_path_data(se, element, label: str) -> None:
    # svgelements stops quietly at the first error in path data (as SVG viewers
    # render up to it); a part must not lose an edge silently.
    d = element.values.get("d", "") or ""
    lexer = se.SVGLexicalParser()
    try:
        lexer.parse(se.Path(), d)
    except (ValueError, TypeError, IndexError):
        raise OutlineError(f"{label}: malformed path data near character {lexer.pos + 1} "
                           f"of d: {d[max(0, lexer.pos - 10):lexer.pos + 10]!r}") from None
    if d[lexer.pos:].strip(" \t\r\n,"):
        raise OutlineError(f"{label}: malformed path data at character {lexer.pos + 1} of d: "
                           f"{d[lexer.pos:lexer.pos + 20]!r}")


def _check_points(element, label: str) -> None:
    text = element.values.get("points", "") or ""
    numbers = _NUMBER.findall(text)
    if len(numbers) % 2:
        raise OutlineError(f"{label}: points has an odd number of coordinates ({len(numbers)})")


def _check_rect(element, label: str) -> None:
    # SVG: "A negative value for width or height is an error"; a viewer draws nothing,
    # svgelements would draw the mirrored rectangle.
    for attr in ("width", "height"):
        text = str(element.values.get(attr, "") or "").strip()
        if text.startswith("-"):
            raise OutlineError(f"{label}: {attr} = {text} is negative (an error in SVG; "
                               "nothing is drawn)")


def _pieces(document, se, sx: float, sy: float, units: str | None,
            flatten: float | None) -> list[Piece]:
    counts: dict[str, int] = {}
    pieces: list[Piece] = []
    for element in document.elements():
        if not isinstance(element, se.Shape):
            continue
        label = _label(element, counts)
        if isinstance(element, se.Path):
            _check_path_data(se, element, label)
        elif isinstance(element, (se.Polygon, se.Polyline)):
            _check_points(element, label)
        elif isinstance(element, se.Rect):
            _check_rect(element, label)
        m = element.transform
        a, b, c, d, e, f = (float(m.a), float(m.b), float(m.c), float(m.d), float(m.e), float(m.f))

        def place(p, a=a, b=b, c=c, d=d, e=e, f=f):
            x, y = p
            return (sx * (a * x + c * y + e), -(sy * (b * x + d * y + f)))

        local_tol = None
        if flatten is not None:
            stretch = max(abs(sx), abs(sy)) * _sigma(a, b, c, d)
            local_tol = flatten / stretch if stretch > 0 else math.inf
        subpaths = _subpaths(element, se, label, local_tol, units)
        for j, (points, closed) in enumerate(subpaths, start=1):
            where = label if len(subpaths) == 1 else f"{label}, subpath {j}"
            pieces.append(Piece([place(p) for p in points], closed, where))
    return pieces


def _sigma(a: float, b: float, c: float, d: float) -> float:
    s = a * a + b * b + c * c + d * d
    det = a * d - b * c
    return math.sqrt(max(0.0, (s + math.sqrt(max(0.0, s * s - 4 * det * det))) / 2))


def _xy(point) -> tuple[float, float]:
    return (float(point.x), float(point.y))


def _subpaths(element, se, label: str, tol: float | None, units: str | None):
    """[(local points, closed)] for one shape, curves flattened or refused."""
    out: list[tuple[list, bool]] = []
    current: list | None = None
    tag = element.values.get("tag", "")
    for k, seg in enumerate(element.segments(transformed=False), start=1):
        kind = type(seg).__name__
        if isinstance(seg, se.Move):
            if current:
                out.append((current, False))
            current = [_xy(seg.end)]
            continue
        if current is None:
            current = [_xy(seg.start)]
        if isinstance(seg, se.Close):
            out.append((current, True))
            current = None
        elif isinstance(seg, se.Line):
            current.append(_xy(seg.end))
        elif kind in _CURVE_NAMES:
            if tol is None:
                raise OutlineError(_curve_message(seg, kind, tag, label, k, units))
            current.extend(_flatten(seg, se, tol, label))
        else:
            raise OutlineError(f"{label}: unsupported path segment {kind}")
    if current:
        out.append((current, False))
    return out


def _curve_message(seg, kind: str, tag: str, label: str, k: int, units: str | None) -> str:
    plain, smooth, what = _CURVE_NAMES[kind]
    hint = curve_hint(units)
    if tag == "path":
        command = smooth if getattr(seg, "smooth", False) and kind != "Arc" else plain
        start = _xy(seg.start)
        return (f"{label}: segment {k}, {command} ({what}) from ({fmt(start[0])}, "
                f"{fmt(start[1])}), is curved; {hint}")
    if tag == "rect":
        return f"{label} has rounded corners (rx/ry), which are curved; {hint}"
    return f"{label} is curved (a {tag or 'curve'}); {hint}"


def _flatten(seg, se, tol: float, label: str) -> list:
    if isinstance(seg, se.CubicBezier):
        ctrl = [_xy(seg.start), _xy(seg.control1), _xy(seg.control2), _xy(seg.end)]
        return flatten_bezier(ctrl, tol, label)
    if isinstance(seg, se.QuadraticBezier):
        return flatten_bezier([_xy(seg.start), _xy(seg.control), _xy(seg.end)], tol, label)
    # Arc: svgelements gives the centre and the points at t = 0 and t = tau/4 of
    # c + u cos t + v sin t; find the start parameter from the start point.
    c, start, end = _xy(seg.center), _xy(seg.start), _xy(seg.end)
    u = (seg.prx.x - c[0], seg.prx.y - c[1])
    v = (seg.pry.x - c[0], seg.pry.y - c[1])
    det = u[0] * v[1] - u[1] * v[0]
    if det == 0:
        return [end]
    w = (start[0] - c[0], start[1] - c[1])
    t0 = math.atan2((u[0] * w[1] - u[1] * w[0]) / det, (w[0] * v[1] - w[1] * v[0]) / det)
    return flatten_elliptic_arc(c, u, v, t0, float(seg.sweep), tol, end, label)
