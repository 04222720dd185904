"""Pictures of a part and a grasp, as SVG, with no dependency beyond the standard library.

What the picture shows:

- the part, filled, with every edge labelled ``e<i>`` outside its midpoint and every
  concave vertex marked (a small square) and labelled ``v<i>``;
- each finger as a dot, with a short arrow showing the direction it pushes (the inward
  normal of its edge; a concave-vertex finger pushes along both incident normals) and
  that direction continued as a dashed *line of force* across the part; with ``mu``,
  the two friction-cone edges ``n +- mu d`` (``d`` the unit edge direction) and the
  cone between them, shaded;
- a title and the verdict of ``Polygon.check`` for the grasp.

The y axis points up, as in the part file (SVG's points down, hence the flip). Output is
deterministic: the same input gives the same bytes. Geometry here is rounded floating
point; it is for looking at, never for deciding anything.
"""

from __future__ import annotations

import math
import os
from typing import Iterable
from xml.sax.saxutils import escape, quoteattr

import numpy as np

from immobilize.closure import Finger, as_mu, parse_finger

__all__ = ["render_svg"]

_MARGIN = 24.0        # px around the drawing
_BAND = 58.0          # px for the title and verdict lines above it
_PAD = 0.18           # world padding around the bounding box, as a fraction of its span
_COLORS = {
    "part": "#d6e0ea", "edge": "#2c3e50", "label": "#34495e", "concave": "#8e44ad",
    "finger": "#c0392b", "force": "#c0392b", "cone": "#e67e22",
}


def render_svg(part, fingers: Iterable[str | Finger] = (), *, mu=None,
               path: str | os.PathLike | None = None, size: int = 640,
               title: str | None = None) -> str:
    """Draw a part and a grasp as an SVG document.

    Parameters
    ----------
    part : Polygon
    fingers : iterable of str or Finger, optional
        The grasp; checked with :meth:`Polygon.check` (so bad fingers raise
        ``InvalidGraspError``) and its verdict written under the title.
    mu : float, Fraction or str, optional
        Friction coefficient: draws the friction cones and adds force closure.
    path : str or path-like, optional
        Also write the document to this file.
    size : int
        Width of the picture in pixels (the height follows the part's aspect ratio).
    title : str, optional
        First line of the picture (for instance the part's file name).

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
    fingers = [parse_finger(f) for f in fingers]
    mu = as_mu(mu)
    result = part.check(fingers, mu=mu) if fingers else None
    canvas = _Canvas(part.vertices, size)
    normals = _inward_normals(part.vertices, part.orientation)
    body = [_draw_part(canvas, part), _draw_labels(canvas, part, normals, fingers)]
    body += [_draw_finger(canvas, part, normals, f, mu) for f in fingers]
    body.append(_draw_text(canvas, title, fingers, mu, result, part.units))
    svg = canvas.document("\n".join(b for b in body if b))
    if path is not None:
        with open(path, "w", encoding="utf-8") as stream:
            stream.write(svg)
    return svg


class _Canvas:
    """World coordinates (y up) to pixels (y down), with padding and a title band."""

    def __init__(self, vertices: np.ndarray, size: int):
        lo, hi = vertices.min(axis=0), vertices.max(axis=0)
        self.span = float(max(hi - lo))
        pad = _PAD * self.span
        self.x0, self.y1 = float(lo[0]) - pad, float(hi[1]) + pad
        world_w, world_h = float(hi[0] - lo[0]) + 2 * pad, float(hi[1] - lo[1]) + 2 * pad
        self.scale = (size - 2 * _MARGIN) / max(world_w, world_h)
        self.plot_w, self.plot_h = world_w * self.scale, world_h * self.scale
        self.width = size
        self.height = _BAND + self.plot_h + 2 * _MARGIN
        self.left = (size - self.plot_w) / 2

    def xy(self, p) -> tuple[float, float]:
        return (self.left + (p[0] - self.x0) * self.scale,
                _BAND + _MARGIN + (self.y1 - p[1]) * self.scale)

    def pts(self, points) -> str:
        return " ".join(f"{x:.2f},{y:.2f}" for x, y in map(self.xy, points))

    def document(self, body: str) -> str:
        w, h = self.width, self.height
        clip = (f'<clipPath id="imm-plot"><rect x="{self.left:.2f}" y="{_BAND + _MARGIN:.2f}" '
                f'width="{self.plot_w:.2f}" height="{self.plot_h:.2f}"/></clipPath>')
        arrow = ('<marker id="imm-arrow" viewBox="0 0 10 10" refX="9" refY="5" '
                 'markerWidth="6" markerHeight="6" orient="auto">'
                 f'<path d="M0,0 L10,5 L0,10 z" fill="{_COLORS["force"]}"/></marker>')
        return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0f}" height="{h:.0f}" '
                f'viewBox="0 0 {w:.2f} {h:.2f}" font-family="sans-serif">\n'
                f"<defs>{arrow}{clip}</defs>\n"
                f'<rect width="{w:.2f}" height="{h:.2f}" fill="white"/>\n'
                f"{body}\n</svg>\n")


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return v / math.hypot(v[0], v[1])


def _inward_normals(vertices: np.ndarray, orientation: str) -> np.ndarray:
    # The interior lies left of each edge of a ccw polygon: rotate d by +90 degrees.
    d = np.roll(vertices, -1, axis=0) - vertices
    left = np.stack([-d[:, 1], d[:, 0]], axis=1)
    return left if orientation == "ccw" else -left


def _draw_part(canvas: _Canvas, part) -> str:
    return (f'<polygon class="part" points="{canvas.pts(part.vertices)}" '
            f'fill="{_COLORS["part"]}" stroke="{_COLORS["edge"]}" stroke-width="1.5" '
            'stroke-linejoin="round"/>')


def _label(canvas: _Canvas, p, outward, text: str, cls: str, color: str, px: float) -> str:
    x, y = canvas.xy(p)
    x, y = x + outward[0] * px, y - outward[1] * px   # screen y is flipped
    return (f'<text class="{cls}" x="{x:.2f}" y="{y:.2f}" font-size="11" fill="{color}" '
            f'text-anchor="middle" dominant-baseline="central">{escape(text)}</text>')


def _label_position(i: int, fingers: list[Finger]) -> float:
    # Keep an edge's label clear of the fingers on that edge (often at its midpoint).
    taken = [float(f.t) for f in fingers if f.kind == "e" and f.index == i]
    candidates = (0.5, 0.25, 0.75, 0.1, 0.9)
    return max(candidates, key=lambda c: (min((abs(c - t) for t in taken), default=1.0) > 0.12,
                                          -candidates.index(c)))


def _draw_labels(canvas: _Canvas, part, normals: np.ndarray, fingers: list[Finger]) -> str:
    vertices, n = part.vertices, part.n
    out = []
    for i in range(n):
        s = _label_position(i, fingers)
        at = vertices[i] + s * (vertices[(i + 1) % n] - vertices[i])
        out.append(_label(canvas, at, -_unit(normals[i]), f"e{i}", "edge-label",
                          _COLORS["label"], 11))
    held = {f.index for f in fingers if f.kind == "v"}
    for i in part.concave_vertices.tolist():
        x, y = canvas.xy(vertices[i])
        out.append(f'<rect class="concave" x="{x - 3.5:.2f}" y="{y - 3.5:.2f}" width="7" '
                   f'height="7" fill="{_COLORS["concave"]}"/>')
        if i in held:
            continue  # the finger's own label already says v<i>
        inward = _unit(_unit(normals[i - 1]) + _unit(normals[i]))
        out.append(_label(canvas, vertices[i], -inward, f"v{i}", "vertex-label",
                          _COLORS["concave"], 13))
    return "\n".join(out)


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


def _draw_finger(canvas: _Canvas, part, normals: np.ndarray, finger: Finger, mu) -> str:
    p, units, dirs = _contact(part, finger, normals)
    reach = 1.6 * canvas.span           # longer than any chord of the part
    tail = 0.10 * canvas.span
    out = [f'<g class="finger-group" data-finger={quoteattr(str(finger))}>']
    for nrm, d in zip(units, dirs):
        if mu:
            rays = [_unit(nrm + float(mu) * d), _unit(nrm - float(mu) * d)]
            r = 0.3 * canvas.span
            out.append(f'<polygon class="cone" points="{canvas.pts([p, p + r * rays[0], p + r * rays[1]])}" '
                       f'fill="{_COLORS["cone"]}" fill-opacity="0.18" stroke="none"/>')
            out += [f'<polyline class="cone-edge" points="{canvas.pts([p, p + r * ray])}" '
                    f'stroke="{_COLORS["cone"]}" stroke-width="1.2" fill="none"/>' for ray in rays]
        out.append(f'<polyline class="line-of-force" points="{canvas.pts([p, p + reach * nrm])}" '
                   f'stroke="{_COLORS["force"]}" stroke-width="1" stroke-dasharray="5,4" '
                   'fill="none" clip-path="url(#imm-plot)"/>')
        out.append(f'<polyline class="push" points="{canvas.pts([p - tail * nrm, p])}" '
                   f'stroke="{_COLORS["force"]}" stroke-width="2" fill="none" '
                   'marker-end="url(#imm-arrow)"/>')
    x, y = canvas.xy(p)
    out.append(f'<circle class="finger" cx="{x:.2f}" cy="{y:.2f}" r="4.5" '
               f'fill="{_COLORS["finger"]}" stroke="white" stroke-width="1">'
               f"<title>{escape(str(finger))}</title></circle>")
    back = _unit(sum(units))
    out.append(_label(canvas, p - (tail * 1.25) * back, -back, str(finger), "finger-label",
                      _COLORS["finger"], 8))
    out.append("</g>")
    return "\n".join(out)


def _verdict(fingers, mu, result, units) -> str:
    if result is None:
        return "no fingers"
    yes = {True: "yes", False: "no"}
    parts = [f"form closure: {yes[result.form_closure]}"]
    if result.force_closure is not None:
        parts.append(f"force closure (mu = {mu}): {yes[result.force_closure]}")
    parts.append(f"second order: {yes[result.second_order]}")
    if result.margin is not None:
        parts.append(f"margin {result.margin:.4g}{' ' + units if units else ''}")
    return " | ".join(parts)


def _draw_text(canvas: _Canvas, title, fingers, mu, result, units) -> str:
    grasp = " ".join(str(f) for f in fingers)
    head = f"{title or 'part'}" + (f": {grasp}" if grasp else "")
    x = _MARGIN
    return "\n".join([
        f'<text class="title" x="{x:.2f}" y="22" font-size="14" font-weight="bold" '
        f'fill="{_COLORS["edge"]}">{escape(head)}</text>',
        f'<text class="verdict" x="{x:.2f}" y="40" font-size="12" '
        f'fill="{_COLORS["edge"]}">{escape(_verdict(fingers, mu, result, units))}</text>',
        f'<text class="legend" x="{x:.2f}" y="55" font-size="10" fill="{_COLORS["label"]}">'
        "dot: finger; arrow: push along the inward normal; dashed: line of force; "
        "square: concave vertex" + ("; shaded: friction cone" if mu else "") + "</text>",
    ])
