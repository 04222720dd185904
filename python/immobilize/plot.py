"""Pictures of a part and its grasps, as SVG (standard library only) or PNG (matplotlib).

What a picture shows:

- the part, filled, with every edge labelled ``e<i>`` outside its midpoint and every
  concave vertex marked (a small square) and labelled ``v<i>``;
- each finger as a dot, with a short arrow showing the direction it pushes (the inward
  normal of its edge; a concave-vertex finger pushes along both incident normals) and
  that direction continued as a dashed *line of force* across the part; with ``mu``,
  the two friction-cone edges ``n +- mu d`` (``d`` the unit edge direction) and the
  cone between them, shaded;
- where a grasp record carries a ``"region"`` (FORMATS.md, ``--rank margin``), each edge
  finger's independent interval ``[t_min, t_max]`` as a green band along its edge: any
  placement with every finger inside its band holds the part;
- a title and the verdict of ``Polygon.check`` for the grasp.

:func:`render_svg` and :func:`render_png` draw one grasp; :func:`render_grasps_svg` and
:func:`render_grasps_png` draw several (grasp records, for instance the first lines of an
``immobilize enumerate`` JSONL file) as small multiples in a grid, one panel per grasp;
:func:`write_picture` picks the format from the file suffix.

How it is built: the geometry is computed once, in pixels, into a small scene of
polygons, polylines, circles, rectangles and texts (``_Scene``); the scene is written out
as SVG text or painted on a matplotlib canvas, so both formats show the same picture.
The y axis points up, as in the part file (SVG's points down, hence the flip). SVG output
is deterministic: the same input gives the same bytes. Geometry here is rounded floating
point; it is for looking at, never for deciding anything.
"""

from __future__ import annotations

import math
import os
from typing import Iterable, Sequence
from xml.sax.saxutils import escape, quoteattr

import numpy as np

from immobilize.closure import Finger, as_mu, parse_finger
from immobilize.errors import ImmobilizeError, InvalidGraspError

__all__ = ["render_svg", "render_png", "render_grasps_svg", "render_grasps_png",
           "write_picture", "PICTURE_SUFFIXES"]

#: The file suffixes :func:`write_picture` (and ``immobilize plot -o``) can write.
PICTURE_SUFFIXES = (".svg", ".png")

_MARGIN = 24.0        # px around the drawing
_BAND = 58.0          # px for the title and verdict lines above it
_PANEL_BAND = 54.0    # px for the three text lines of a grid panel
_GRID_HEAD = 48.0     # px for the grid's title and (one line of) legend
_LINE = 12.0          # px per further legend line
_PAD = 0.18           # world padding around the bounding box, as a fraction of its span
_PX_PER_INCH = 100.0  # matplotlib: figure inches = pixels / 100, at scale 1
_COLORS = {
    "part": "#d6e0ea", "edge": "#2c3e50", "label": "#34495e", "concave": "#8e44ad",
    "finger": "#c0392b", "force": "#c0392b", "cone": "#e67e22", "region": "#27ae60",
    "panel": "#c8d0d8",
}


class PlotError(ImmobilizeError):
    """A picture cannot be made as asked (unknown format, missing matplotlib)."""


# -- public API ------------------------------------------------------------------------

def render_svg(part, fingers: Iterable[str | Finger] = (), *, mu=None,
               region: Sequence[dict] | None = None,
               path: str | os.PathLike | None = None, size: int = 640,
               title: str | None = None, id_prefix: str = "imm") -> str:
    """Draw a part and a grasp as an SVG document.

    Parameters
    ----------
    part : Polygon
    fingers : iterable of str or Finger, optional
        The grasp; checked with :meth:`Polygon.check` (so bad fingers raise
        ``InvalidGraspError``) and its verdict written under the title.
    mu : float, Fraction or str, optional
        Friction coefficient: draws the friction cones and adds force closure.
    region : sequence of dict, optional
        Independent intervals, as in a grasp record's ``"region"``:
        ``{"feature": "e0", "t_min": 0.31, "t_max": 0.52}`` per edge finger (vertex
        entries are accepted and draw nothing more than the finger).
    path : str or path-like, optional
        Also write the document to this file.
    size : int
        Width of the picture in pixels (the height follows the part's aspect ratio).
    title : str, optional
        First line of the picture (for instance the part's file name).
    id_prefix : str
        Prefix of the document's ``id`` attributes; give each picture its own when
        several are inlined in one HTML page.

    Returns
    -------
    str
        The SVG document.

    Examples
    --------
    >>> from immobilize import Polygon
    >>> part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
    >>> svg = render_svg(part, ["e0:0.5", "v3"])
    >>> svg.startswith("<svg") and svg.count("<circle") == 2
    True
    """
    svg = _single_scene(part, fingers, mu, region, size, title, id_prefix).to_svg()
    if path is not None:
        _write_text(path, svg)
    return svg


def render_png(part, fingers: Iterable[str | Finger] = (), *, mu=None,
               region: Sequence[dict] | None = None,
               path: str | os.PathLike | None = None, size: int = 640,
               title: str | None = None, scale: float = 1.0) -> bytes:
    """Draw a part and a grasp as a PNG image (needs matplotlib: the ``plot`` extra).

    Same picture and parameters as :func:`render_svg`; ``scale`` multiplies the
    resolution (2 gives a 1280-pixel-wide image for ``size=640``) without changing the
    layout.

    Returns
    -------
    bytes
        The PNG file's contents (also written to ``path`` when given).

    Examples
    --------
    >>> from immobilize import Polygon
    >>> png = render_png(Polygon([[0, 0], [4, 0], [0, 3]]), ["e0:0.5"])  # doctest: +SKIP
    >>> png[:8] == b"\\x89PNG\\r\\n\\x1a\\n"  # doctest: +SKIP
    True
    """
    scene = _single_scene(part, fingers, mu, region, size, title, "imm")
    return _png(scene, path, scale)


def render_grasps_svg(part, grasps: Iterable, *, mu=None, columns: int | None = None,
                      size: int = 360, title: str | None = None,
                      path: str | os.PathLike | None = None, id_prefix: str = "imm") -> str:
    """Draw several grasps of one part as small multiples: one panel per grasp, in a grid.

    Parameters
    ----------
    part : Polygon
    grasps : iterable
        Grasp records (:class:`immobilize.records.GraspRecord`, or their dictionaries as
        in FORMATS.md), or plain lists of fingers. Each panel shows the record's number,
        kind and combination type, its fingers (``t`` to 3 digits) and the verdict of
        :meth:`Polygon.check` on its witness; a record's ``"region"`` is drawn.
    mu : float, Fraction or str, optional
        Friction coefficient for the grasps that have none of their own (a force record
        always uses its ``mu``).
    columns : int, optional
        Panels per row; default up to 3.
    size : int
        Width of one panel in pixels.
    title : str, optional
        Line above the grid (for instance the part's file name).
    path : str or path-like, optional
        Also write the document to this file.
    id_prefix : str
        Prefix of the ``id`` attributes (see :func:`render_svg`).

    Returns
    -------
    str
        The SVG document.

    Examples
    --------
    >>> from immobilize import Polygon
    >>> part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
    >>> svg = render_grasps_svg(part, [["e0:0.5", "v3"], ["e5:0.5"]])
    >>> svg.count('class="panel"')
    2
    """
    svg = _grid_scene(part, grasps, mu, columns, size, title, id_prefix).to_svg()
    if path is not None:
        _write_text(path, svg)
    return svg


def render_grasps_png(part, grasps: Iterable, *, mu=None, columns: int | None = None,
                      size: int = 360, title: str | None = None,
                      path: str | os.PathLike | None = None, scale: float = 1.0) -> bytes:
    """:func:`render_grasps_svg` as a PNG image (needs matplotlib: the ``plot`` extra).

    Returns
    -------
    bytes
        The PNG file's contents (also written to ``path`` when given).
    """
    return _png(_grid_scene(part, grasps, mu, columns, size, title, "imm"), path, scale)


def write_picture(path: str | os.PathLike, part, fingers: Iterable[str | Finger] = (), *,
                  grasps: Iterable | None = None, mu=None, title: str | None = None,
                  columns: int | None = None) -> None:
    """Write a picture of one grasp, or of several (``grasps``), in the format of the suffix.

    ``.svg`` uses :func:`render_svg` / :func:`render_grasps_svg`, ``.png``
    :func:`render_png` / :func:`render_grasps_png`.

    Raises
    ------
    PlotError
        For another suffix, or a PNG without matplotlib installed.
    OSError
        When the file cannot be written.
    """
    suffix = os.path.splitext(os.fspath(path))[1].lower()
    if suffix not in PICTURE_SUFFIXES:
        raise PlotError(f"{os.fspath(path)}: cannot write {suffix or 'suffix-less'} pictures; "
                        "use .svg or .png")
    if grasps is None:
        if suffix == ".svg":
            render_svg(part, fingers, mu=mu, title=title, path=path)
        else:
            render_png(part, fingers, mu=mu, title=title, path=path)
    elif suffix == ".svg":
        render_grasps_svg(part, grasps, mu=mu, title=title, columns=columns, path=path)
    else:
        render_grasps_png(part, grasps, mu=mu, title=title, columns=columns, path=path)


# -- scene: primitives in pixels, written as SVG or painted with matplotlib --------------

class _Scene:
    """What the picture is made of, in pixel coordinates (y down).

    Items are ``(tag, attributes, text)`` in painting order; attribute names are SVG's.
    The vocabulary is small on purpose (polygon, polyline, circle, rect, text, group), so
    that ``_paint_matplotlib`` can draw every item the SVG writer writes.
    """

    def __init__(self, width: float, height: float, prefix: str):
        self.width, self.height, self.prefix = width, height, prefix
        self.items: list[tuple[str, dict, str | None]] = []
        self.clips: dict[str, tuple[float, float, float, float]] = {}

    def clip(self, x: float, y: float, w: float, h: float) -> str:
        name = f"{self.prefix}-plot" + (f"-{len(self.clips)}" if self.clips else "")
        self.clips[name] = (x, y, w, h)
        return name

    def add(self, tag: str, text: str | None = None, **attrs) -> None:
        self.items.append((tag, {k.rstrip("_").replace("_", "-"): v
                                 for k, v in attrs.items() if v is not None}, text))

    def group(self, cls: str, **data) -> None:
        self.items.append(("g", {"class": cls, **{f"data-{k}": v for k, v in data.items()}},
                           None))

    def end_group(self) -> None:
        self.items.append(("/g", {}, None))

    def to_svg(self) -> str:
        w, h, p = self.width, self.height, self.prefix
        clips = "".join(f'<clipPath id="{name}"><rect x="{x:.2f}" y="{y:.2f}" '
                        f'width="{cw:.2f}" height="{ch:.2f}"/></clipPath>'
                        for name, (x, y, cw, ch) in self.clips.items())
        arrow = (f'<marker id="{p}-arrow" viewBox="0 0 10 10" refX="9" refY="5" '
                 'markerWidth="6" markerHeight="6" orient="auto">'
                 f'<path d="M0,0 L10,5 L0,10 z" fill="{_COLORS["force"]}"/></marker>')
        lines = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0f}" height="{h:.0f}" '
                 f'viewBox="0 0 {w:.2f} {h:.2f}" font-family="sans-serif">',
                 f"<defs>{arrow}{clips}</defs>",
                 f'<rect width="{w:.2f}" height="{h:.2f}" fill="white"/>']
        for tag, attrs, text in self.items:
            if tag == "/g":
                lines.append("</g>")
                continue
            out = []
            for key, value in attrs.items():
                if key == "points":
                    value = " ".join(f"{x:.2f},{y:.2f}" for x, y in value)
                elif key == "clip-path":
                    value = f"url(#{value})"
                elif key == "marker-end":
                    value = f"url(#{p}-arrow)"
                elif isinstance(value, float):
                    value = f"{value:.2f}"
                out.append(f"{key}={quoteattr(str(value))}")
            head = f"<{tag} {' '.join(out)}"
            if tag == "g":
                lines.append(head + ">")
            elif tag == "circle" and text is not None:
                lines.append(f"{head}><title>{escape(text)}</title></circle>")
            elif text is not None:
                lines.append(f"{head}>{escape(text)}</{tag}>")
            else:
                lines.append(head + "/>")
        return "\n".join(lines) + "\n</svg>\n"


def _png(scene: _Scene, path, scale: float) -> bytes:
    import io

    if not (isinstance(scale, (int, float)) and math.isfinite(scale) and scale > 0):
        raise PlotError(f"scale = {scale!r}: expected a positive number")
    buffer = io.BytesIO()
    _paint_matplotlib(scene, buffer, float(scale))
    data = buffer.getvalue()
    if path is not None:
        with open(path, "wb") as stream:
            stream.write(data)
    return data


def _paint_matplotlib(scene: _Scene, stream, scale: float) -> None:
    """Paint the scene with matplotlib's Agg canvas (no pyplot, no global state)."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.colors import to_rgba
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D
        from matplotlib.patches import Circle, Polygon as MplPolygon, Rectangle
    except ImportError:
        raise PlotError("PNG pictures need matplotlib: pip install 'immobilize[plot]' "
                        "(or write .svg)") from None
    pt = 72.0 / _PX_PER_INCH    # points per pixel: the figure is pixels / 100 inches wide
    fig = Figure(figsize=(scene.width / _PX_PER_INCH, scene.height / _PX_PER_INCH),
                 dpi=_PX_PER_INCH * scale)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, scene.width)
    ax.set_ylim(scene.height, 0)
    ax.set_axis_off()
    clips = {name: Rectangle((x, y), w, h, transform=ax.transData, fill=False)
             for name, (x, y, w, h) in scene.clips.items()}

    def color(attrs, key, opacity_key):
        value = attrs.get(key, "none")
        if value == "none":
            return "none"
        return to_rgba(value, float(attrs.get(opacity_key, 1.0)))

    for z, (tag, a, text) in enumerate(scene.items):
        width = float(a.get("stroke-width", 0)) * pt
        artist = None
        if tag == "polygon":
            artist = MplPolygon(a["points"], closed=True,
                                facecolor=color(a, "fill", "fill-opacity"),
                                edgecolor=color(a, "stroke", "stroke-opacity"), linewidth=width,
                                joinstyle="round")
            ax.add_patch(artist)
        elif tag == "polyline":
            xs, ys = zip(*a["points"])
            dash = a.get("stroke-dasharray")
            style = ((0, tuple(float(d) * pt / max(width, 1e-9) for d in dash.split(",")))
                     if dash else "-")
            artist = Line2D(xs, ys, color=color(a, "stroke", "stroke-opacity"), linewidth=width,
                            linestyle=style, solid_capstyle=a.get("stroke-linecap", "butt"))
            ax.add_line(artist)
            if "marker-end" in a:
                _arrowhead(ax, a["points"], float(a.get("stroke-width", 1)), z)
        elif tag == "circle":
            artist = Circle((float(a["cx"]), float(a["cy"])), float(a["r"]),
                            facecolor=color(a, "fill", "fill-opacity"),
                            edgecolor=color(a, "stroke", "stroke-opacity"), linewidth=width)
            ax.add_patch(artist)
        elif tag == "rect":
            artist = Rectangle((float(a.get("x", 0)), float(a.get("y", 0))),
                               float(a["width"]), float(a["height"]),
                               facecolor=color(a, "fill", "fill-opacity"),
                               edgecolor=color(a, "stroke", "stroke-opacity"), linewidth=width)
            ax.add_patch(artist)
        elif tag == "text":
            anchor = {"start": "left", "middle": "center", "end": "right"}
            artist = ax.text(float(a["x"]), float(a["y"]), text,
                             fontsize=float(a.get("font-size", 12)) * pt,
                             color=a.get("fill", "black"),
                             ha=anchor[a.get("text-anchor", "start")],
                             va="center" if a.get("dominant-baseline") == "central" else "baseline",
                             fontweight=a.get("font-weight", "normal"), family="sans-serif")
        if artist is not None:
            artist.set_zorder(z)
            if "clip-path" in a:
                artist.set_clip_path(clips[a["clip-path"]])
    fig.savefig(stream, format="png", facecolor="white", metadata={"Software": None})


def _arrowhead(ax, points, stroke_width: float, z: int) -> None:
    # The SVG marker: a triangle 6 stroke widths long and wide, its tip 0.1 past the end.
    from matplotlib.patches import Polygon as MplPolygon

    (x0, y0), (x1, y1) = points[-2], points[-1]
    length = math.hypot(x1 - x0, y1 - y0) or 1.0
    dx, dy = (x1 - x0) / length, (y1 - y0) / length
    s = 6.0 * stroke_width
    tip = (x1 + 0.1 * s * dx, y1 + 0.1 * s * dy)
    base = (x1 - 0.9 * s * dx, y1 - 0.9 * s * dy)
    corners = [tip, (base[0] - 0.5 * s * dy, base[1] + 0.5 * s * dx),
               (base[0] + 0.5 * s * dy, base[1] - 0.5 * s * dx)]
    head = MplPolygon(corners, closed=True, facecolor=_COLORS["force"], edgecolor="none")
    head.set_zorder(z)
    ax.add_patch(head)


def _write_text(path, text: str) -> None:
    with open(path, "w", encoding="utf-8") as stream:
        stream.write(text)


# -- layout ------------------------------------------------------------------------------

class _Canvas:
    """World coordinates (y up) to pixels (y down), with padding, a title band and an
    offset (the panel's corner in a grid)."""

    def __init__(self, vertices: np.ndarray, size: float, band: float = _BAND,
                 origin: tuple[float, float] = (0.0, 0.0)):
        lo, hi = vertices.min(axis=0), vertices.max(axis=0)
        self.span = float(max(hi - lo))
        pad = _PAD * self.span
        self.x0, self.y1 = float(lo[0]) - pad, float(hi[1]) + pad
        world_w, world_h = float(hi[0] - lo[0]) + 2 * pad, float(hi[1] - lo[1]) + 2 * pad
        self.scale = (size - 2 * _MARGIN) / max(world_w, world_h)
        self.plot_w, self.plot_h = world_w * self.scale, world_h * self.scale
        self.ox, self.oy = origin
        self.band = band
        self.width = size
        self.height = band + self.plot_h + 2 * _MARGIN
        self.left = self.ox + (size - self.plot_w) / 2
        self.top = self.oy + band + _MARGIN

    def xy(self, p) -> tuple[float, float]:
        return (self.left + (p[0] - self.x0) * self.scale,
                self.top + (self.y1 - p[1]) * self.scale)

    def pts(self, points) -> list[tuple[float, float]]:
        return [self.xy(p) for p in points]


def _single_scene(part, fingers, mu, region, size, title, prefix) -> _Scene:
    fingers = [parse_finger(f) for f in fingers]
    mu = as_mu(mu)
    region = _as_region(part, region)
    result = part.check(fingers, mu=mu) if fingers else None
    legend = _wrap(_legend(mu, bool(region)) if fingers else _PART_LEGEND,
                   size - 2 * _MARGIN, 10)
    canvas = _Canvas(part.vertices, size, _BAND + _LINE * (len(legend) - 1))
    scene = _Scene(canvas.width, canvas.height, prefix)
    _draw_grasp(scene, canvas, part, fingers, mu, region)
    grasp = " ".join(str(f) for f in fingers)
    x = _MARGIN
    scene.add("text", f"{title or 'part'}" + (f": {grasp}" if grasp else ""), class_="title",
              x=x, y=22.0, font_size="14", font_weight="bold", fill=_COLORS["edge"])
    verdict = _verdict(mu, result, part.units) if fingers else _describe(part)
    scene.add("text", verdict, class_="verdict", x=x, y=40.0,
              font_size="12", fill=_COLORS["edge"])
    for j, line in enumerate(legend):
        scene.add("text", line, class_="legend", x=x, y=55.0 + _LINE * j, font_size="10",
                  fill=_COLORS["label"])
    return scene


def _grid_scene(part, grasps, mu, columns, size, title, prefix) -> _Scene:
    from immobilize.records import GraspRecord

    default_mu = as_mu(mu)
    records = [g if isinstance(g, GraspRecord) else
               GraspRecord.from_dict(g) if isinstance(g, dict) else
               GraspRecord.from_fingers(g) for g in grasps]
    count = len(records)
    columns = min(3, max(count, 1)) if columns is None else int(columns)
    if columns < 1:
        raise PlotError(f"columns = {columns}: expected a positive number of panels per row")
    rows = max(1, math.ceil(count / columns))
    probe = _Canvas(part.vertices, size, _PANEL_BAND)
    width, panel_h = columns * size, probe.height
    any_mu = default_mu is not None or any(r.mu is not None for r in records)
    any_region = any(r.region for r in records)
    legend = _wrap(_legend(any_mu, any_region), width - 2 * _MARGIN, 10)
    top = _GRID_HEAD + _LINE * (len(legend) - 1)
    scene = _Scene(width, top + rows * panel_h, prefix)
    kinds = sorted({r.kind for r in records if r.kind})
    head = f"{title or 'part'}: {count} grasp{'s' * (count != 1)}"
    if kinds:
        head += f" ({', '.join(kinds)})"
    scene.add("text", head, class_="title", x=_MARGIN, y=22.0, font_size="14",
              font_weight="bold", fill=_COLORS["edge"])
    for j, line in enumerate(legend):
        scene.add("text", line, class_="legend", x=_MARGIN, y=40.0 + _LINE * j,
                  font_size="10", fill=_COLORS["label"])
    if not records:
        scene.add("text", "no grasps", class_="verdict", x=_MARGIN, y=top + 20.0,
                  font_size="12", fill=_COLORS["edge"])
    for k, record in enumerate(records):
        ox, oy = (k % columns) * size, top + (k // columns) * panel_h
        canvas = _Canvas(part.vertices, size, _PANEL_BAND, origin=(ox, oy))
        m = record.mu if record.mu is not None else default_mu
        fingers = list(record.witness)
        try:
            region = _as_region(part, record.region)
            result = part.check(fingers, mu=m) if fingers else None
        except InvalidGraspError as exc:
            raise InvalidGraspError(f"{record.where()}: {exc}", kind=exc.kind) from None
        scene.group("panel", grasp=str(k + 1))
        scene.add("rect", class_="panel-frame", x=ox + 4, y=oy + 4, width=size - 8.0,
                  height=panel_h - 8.0, fill="none", stroke=_COLORS["panel"], stroke_width="1",
                  rx="6")
        _draw_grasp(scene, canvas, part, fingers, m, region)
        number = record.number if record.number is not None else k + 1
        label = f"#{number}"
        if record.kind:
            label += f"  {record.kind}"
        label += f"  {record.combination_type}"
        x = ox + 14
        scene.add("text", label, class_="title", x=x, y=oy + 22.0, font_size="13",
                  font_weight="bold", fill=_COLORS["edge"])
        scene.add("text", " ".join(_short(f) for f in fingers) or "(no fingers)",
                  class_="fingers", x=x, y=oy + 37.0, font_size="11", fill=_COLORS["finger"])
        scene.add("text", _verdict(m, result, part.units, compact=True), class_="verdict",
                  x=x, y=oy + 51.0, font_size="10.5", fill=_COLORS["edge"])
        scene.end_group()
    return scene


# -- drawing -----------------------------------------------------------------------------

def _draw_grasp(scene: _Scene, canvas: _Canvas, part, fingers: list[Finger], mu,
                region: list[dict]) -> None:
    clip = scene.clip(canvas.left, canvas.top, canvas.plot_w, canvas.plot_h)
    normals = _inward_normals(part.vertices, part.orientation)
    _draw_part(scene, canvas, part)
    _draw_regions(scene, canvas, part, region)
    _draw_labels(scene, canvas, part, normals, fingers)
    for f in fingers:
        _draw_finger(scene, canvas, part, normals, f, mu, clip)


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return v / math.hypot(v[0], v[1])


def _inward_normals(vertices: np.ndarray, orientation: str) -> np.ndarray:
    # The interior lies left of each edge of a ccw polygon: rotate d by +90 degrees.
    d = np.roll(vertices, -1, axis=0) - vertices
    left = np.stack([-d[:, 1], d[:, 0]], axis=1)
    return left if orientation == "ccw" else -left


def _draw_part(scene: _Scene, canvas: _Canvas, part) -> None:
    scene.add("polygon", class_="part", points=canvas.pts(part.vertices), fill=_COLORS["part"],
              stroke=_COLORS["edge"], stroke_width="1.5", stroke_linejoin="round")


def _draw_regions(scene: _Scene, canvas: _Canvas, part, region: list[dict]) -> None:
    vertices, n = part.vertices, part.n
    for entry in region:
        if "t_min" not in entry:
            continue            # a vertex finger: its region is the vertex itself
        i = int(entry["feature"][1:])
        a, b = vertices[i], vertices[(i + 1) % n]
        lo, hi = float(entry["t_min"]), float(entry["t_max"])
        ends = [a + lo * (b - a), a + hi * (b - a)]
        scene.add("polyline", class_="region", points=canvas.pts(ends), stroke=_COLORS["region"],
                  stroke_width="7", stroke_opacity="0.55", stroke_linecap="round", fill="none",
                  data_feature=entry["feature"], data_t_min=f"{lo:.6g}", data_t_max=f"{hi:.6g}")


def _label(scene: _Scene, canvas: _Canvas, p, outward, text: str, cls: str, color: str,
           px: float, size: str = "11") -> None:
    x, y = canvas.xy(p)
    x, y = x + outward[0] * px, y - outward[1] * px   # screen y is flipped
    scene.add("text", text, class_=cls, x=x, y=y, font_size=size, fill=color,
              text_anchor="middle", dominant_baseline="central")


def _label_position(i: int, fingers: list[Finger]) -> float:
    # Keep an edge's label clear of the fingers on that edge (often at its midpoint).
    taken = [float(f.t) for f in fingers if f.kind == "e" and f.index == i]
    candidates = (0.5, 0.25, 0.75, 0.1, 0.9)
    return max(candidates, key=lambda c: (min((abs(c - t) for t in taken), default=1.0) > 0.12,
                                          -candidates.index(c)))


def _draw_labels(scene: _Scene, canvas: _Canvas, part, normals: np.ndarray,
                 fingers: list[Finger]) -> None:
    vertices, n = part.vertices, part.n
    for i in range(n):
        s = _label_position(i, fingers)
        at = vertices[i] + s * (vertices[(i + 1) % n] - vertices[i])
        _label(scene, canvas, at, -_unit(normals[i]), f"e{i}", "edge-label", _COLORS["label"], 11)
    held = {f.index for f in fingers if f.kind == "v"}
    for i in part.concave_vertices.tolist():
        x, y = canvas.xy(vertices[i])
        scene.add("rect", class_="concave", x=x - 3.5, y=y - 3.5, width="7", height="7",
                  fill=_COLORS["concave"])
        if i in held:
            continue  # the finger's own label already says v<i>
        inward = _unit(_unit(normals[i - 1]) + _unit(normals[i]))
        _label(scene, canvas, vertices[i], -inward, f"v{i}", "vertex-label",
               _COLORS["concave"], 13)


def _contact(part, finger: Finger, normals: np.ndarray):
    """Contact point, inward unit normals and unit edge directions of a finger."""
    vertices, n, i = part.vertices, part.n, finger.index
    edges = [i] if finger.kind == "e" else [(i - 1) % n, i]
    if finger.kind == "e":
        t = float(finger.t)
        p = vertices[i] + t * (vertices[(i + 1) % n] - vertices[i])
    else:
        p = vertices[i]
    dirs = [_unit(vertices[(j + 1) % n] - vertices[j]) for j in edges]
    return p, [_unit(normals[j]) for j in edges], dirs


def _draw_finger(scene: _Scene, canvas: _Canvas, part, normals: np.ndarray, finger: Finger,
                 mu, clip: str) -> None:
    p, units, dirs = _contact(part, finger, normals)
    reach = 1.6 * canvas.span           # longer than any chord of the part
    tail = 0.10 * canvas.span
    scene.group("finger-group", finger=str(finger))
    for nrm, d in zip(units, dirs):
        if mu:
            rays = [_unit(nrm + float(mu) * d), _unit(nrm - float(mu) * d)]
            r = 0.3 * canvas.span
            cone = canvas.pts([p, p + r * rays[0], p + r * rays[1]])
            scene.add("polygon", class_="cone", points=cone, fill=_COLORS["cone"],
                      fill_opacity="0.18", stroke="none")
            for ray in rays:
                scene.add("polyline", class_="cone-edge", points=canvas.pts([p, p + r * ray]),
                          stroke=_COLORS["cone"], stroke_width="1.2", fill="none")
        scene.add("polyline", class_="line-of-force", points=canvas.pts([p, p + reach * nrm]),
                  stroke=_COLORS["force"], stroke_width="1", stroke_dasharray="5,4", fill="none",
                  clip_path=clip)
        scene.add("polyline", class_="push", points=canvas.pts([p - tail * nrm, p]),
                  stroke=_COLORS["force"], stroke_width="2", fill="none", marker_end="arrow")
    x, y = canvas.xy(p)
    scene.add("circle", str(finger), class_="finger", cx=x, cy=y, r="4.5",
              fill=_COLORS["finger"], stroke="white", stroke_width="1")
    back = _unit(sum(units))
    _label(scene, canvas, p - (tail * 1.25) * back, -back, _short(finger), "finger-label",
           _COLORS["finger"], 8)
    scene.end_group()


def _short(finger: Finger) -> str:
    """A finger as a label: as written when short, else with ``t`` to 3 digits."""
    text = str(finger)
    if len(text) <= 10 or finger.kind == "v":
        return text
    return f"{finger.feature}:{float(finger.t):.3g}"


def _as_region(part, region) -> list[dict]:
    """Validated ``region`` entries (see :func:`render_svg`)."""
    from immobilize.records import validate_region

    return validate_region(region, part.n, where="region") if region else []


def _describe(part) -> str:
    concave = part.concave_vertices.tolist()
    return (f"{part.n} edges e0-e{part.n - 1}; "
            + (f"{len(concave)} concave vertices: {', '.join(f'v{i}' for i in concave)}"
               if concave else "convex: no concave vertex"))


def _verdict(mu, result, units, compact: bool = False) -> str:
    if result is None:
        return "no fingers"
    yes = {True: "yes", False: "no"}
    if compact:
        parts = [f"form {yes[result.form_closure]}"]
        if result.force_closure is not None:
            parts.append(f"force (mu {mu}) {yes[result.force_closure]}")
        parts.append(f"2nd order {yes[result.second_order]}")
        if result.margin is not None:
            parts.append(f"margin {result.margin:.3g}{' ' + units if units else ''}")
        parts.append(f"quality {_quality(result):.2g}")
        return " \u00b7 ".join(parts)
    parts = [f"form closure: {yes[result.form_closure]}"]
    if result.force_closure is not None:
        parts.append(f"force closure (mu = {mu}): {yes[result.force_closure]}")
    parts.append(f"second order: {yes[result.second_order]}")
    if result.margin is not None:
        parts.append(f"margin {result.margin:.4g}{' ' + units if units else ''}")
    parts.append(f"quality {_quality(result):.3g}")
    return " | ".join(parts)


def _quality(result) -> float:
    """The quality a legend shows: with friction when the check had ``mu``."""
    return result.force_quality if result.force_quality is not None else result.quality


def _wrap(text: str, width_px: float, font_px: float) -> list[str]:
    """Break a legend into lines that fit (a sans-serif character is ~0.55 em wide)."""
    limit = max(20, int(width_px / (0.55 * font_px)))
    lines, line = [], ""
    for word in text.split(" "):
        if line and len(line) + 1 + len(word) > limit:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}" if line else word
    return lines + [line]


_PART_LEGEND = ("e<i>: edge from vertex i to vertex i+1 (file order); square: concave "
                "vertex v<i>, which can carry a finger")


def _legend(mu, region: bool) -> str:
    return ("dot: finger; arrow: push along the inward normal; dashed: line of force; "
            "square: concave vertex" + ("; shaded: friction cone" if mu else "")
            + ("; green band: independent interval" if region else ""))
