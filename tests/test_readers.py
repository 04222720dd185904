"""Part readers: SVG, DXF, WKT, GeoJSON, CSV (python/immobilize/io/).

Files come from the libraries themselves (ezdxf writes the DXF drawings, ElementTree
the SVG documents) and from hand-written text with units, transforms, both
orientations, duplicate closing points and unsupported content. The same part read
from JSON, SVG and DXF must give bit-identical vertices and identical enumerations.
"""

from __future__ import annotations

import json
import math
import random
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import ezdxf
import numpy as np
import pytest

from immobilize import ImmobilizeError, Polygon, PartFileError
from immobilize.io import (
    read_csv_part,
    read_dxf_part,
    read_geojson_part,
    read_part,
    read_svg_part,
    read_wkt_part,
)
from immobilize.io._outline import Piece, chain_pieces, flatten_bezier, flatten_elliptic_arc

ROOT = Path(__file__).resolve().parents[1]
BRACKET_JSON = ROOT / "examples" / "bracket.json"
# examples/bracket.json: counter-clockwise, integer coordinates, v2 v6 v7 concave.
BRACKET = [[0, 0], [26, 0], [32, 6], [38, 0], [64, 0], [64, 14], [28, 14], [20, 22],
           [20, 48], [0, 48]]
SVG_NS = "http://www.w3.org/2000/svg"
SQUARE = [[0, 0], [4, 0], [4, 4], [0, 4]]


def bits(array) -> bytes:
    return np.ascontiguousarray(array, dtype=np.float64).tobytes()


def assert_same_vertices(part, vertices):
    expected = np.array(vertices, dtype=np.float64)
    assert part.vertices.shape == expected.shape
    assert bits(part.vertices) == bits(expected), part.vertices.tolist()


def write(tmp_path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def svg_text(body: str, **root) -> str:
    attrs = " ".join(f'{k.replace("_", "-") if k != "viewBox" else k}="{v}"'
                     for k, v in root.items())
    return f'<svg xmlns="{SVG_NS}" {attrs}>{body}</svg>'


def points_attr(vertices) -> str:
    return " ".join(f"{x},{y}" for x, y in vertices)


def flip(vertices):
    # SVG's y points down and the reader negates it: write (x, -y) to read (x, y).
    return [[x, -y] for x, y in vertices]


# -- the same part from JSON, SVG and DXF ----------------------------------------------

def bracket_svg_by_elementtree(path: Path) -> None:
    """The bracket as an ElementTree-written SVG: mm, viewBox at half scale, nested
    groups (translate, then scale 2), and the polygon in local coordinates."""
    root = ET.Element(f"{{{SVG_NS}}}svg", width="64mm", height="48mm", viewBox="0 -96 128 96")
    outer = ET.SubElement(root, f"{{{SVG_NS}}}g", transform="translate(10 -20)")
    inner = ET.SubElement(outer, f"{{{SVG_NS}}}g", transform="scale(2)")
    # user coordinates U = (2x, -2y) = (10, -20) + 2 p  =>  p = (x - 5, 10 - y)
    local = [[x - 5, 10 - y] for x, y in BRACKET]
    ET.SubElement(inner, f"{{{SVG_NS}}}polygon", id="bracket", points=points_attr(local),
                  style="fill:#ccc;stroke:#000")
    ET.SubElement(root, f"{{{SVG_NS}}}text", x="0", y="10").text = "bracket, mm"
    ET.ElementTree(root).write(path, xml_declaration=True, encoding="utf-8")


def bracket_svg_path_rotated(path: Path) -> None:
    """The bracket as one path with relative commands, under an exact 90-degree
    rotation matrix, in a document without units (plus an explicit closing point)."""
    # user coordinates U = (x, -y); matrix(0 1 -1 0 0 0) maps p to (-p_y, p_x),
    # so p = (U_y, -U_x) = (-y, -x).
    local = [(-y, -x) for x, y in BRACKET] + [(-BRACKET[0][1], -BRACKET[0][0])]
    d = [f"M {local[0][0]} {local[0][1]}"]
    for (x0, y0), (x1, y1) in zip(local, local[1:]):
        if y0 == y1:
            d.append(f"h {x1 - x0}")
        elif x0 == x1:
            d.append(f"v {y1 - y0}")
        else:
            d.append(f"l {x1 - x0} {y1 - y0}")
    d.append("Z")
    body = f'<g transform="matrix(0 1 -1 0 0 0)"><path id="outline" d="{" ".join(d)}"/></g>'
    path.write_text(svg_text(body))


def bracket_dxf(path: Path, how: str) -> None:
    doc = ezdxf.new("R2010", units=4)   # $INSUNITS 4: millimetres
    msp = doc.modelspace()
    doc.layers.add("OUTLINE", color=7)
    if how == "lwpolyline":
        msp.add_lwpolyline(BRACKET, close=True, dxfattribs={"layer": "OUTLINE"})
    elif how == "lines":
        rng = random.Random(7)
        edges = [(BRACKET[i], BRACKET[(i + 1) % len(BRACKET)]) for i in range(len(BRACKET))]
        rest = edges[1:]
        rng.shuffle(rest)
        for a, b in [edges[0]] + rest:     # e0 first: the loop starts at v0, v0 -> v1
            if rng.random() < 0.5 and (a, b) != edges[0]:
                a, b = b, a
            msp.add_line(a, b, dxfattribs={"layer": "OUTLINE"})
    elif how == "insert":
        block = doc.blocks.new("BRACKET")
        block.add_lwpolyline([(x - 100, y - 200) for x, y in BRACKET], close=True)
        msp.add_blockref("BRACKET", (100, 200))
    msp.add_text("BRACKET 64 x 48", dxfattribs={"height": 2.5}).set_placement((0, -10))
    dim = msp.add_linear_dim(base=(0, -5), p1=(0, 0), p2=(64, 0))
    dim.render()
    doc.saveas(path)


@pytest.fixture(scope="module")
def bracket_files(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("bracket")
    files = {"json": BRACKET_JSON}
    files["svg-elementtree"] = tmp / "bracket.svg"
    bracket_svg_by_elementtree(files["svg-elementtree"])
    files["svg-path"] = tmp / "bracket-path.svg"
    bracket_svg_path_rotated(files["svg-path"])
    for how in ("lwpolyline", "lines", "insert"):
        files[f"dxf-{how}"] = tmp / f"bracket-{how}.dxf"
        bracket_dxf(files[f"dxf-{how}"], how)
    files["wkt"] = tmp / "bracket.wkt"
    files["wkt"].write_text("POLYGON ((" + ", ".join(f"{x} {y}" for x, y in BRACKET + BRACKET[:1])
                            + "))\n")
    files["geojson"] = tmp / "bracket.geojson"
    files["geojson"].write_text(json.dumps({
        "type": "Feature", "properties": {"name": "bracket", "units": "mm"},
        "geometry": {"type": "Polygon", "coordinates": [BRACKET + BRACKET[:1]]}}))
    files["csv"] = tmp / "bracket.csv"
    files["csv"].write_text("# bracket\n# units: mm\nx,y\n"
                            + "".join(f"{x},{y}\n" for x, y in BRACKET))
    return files


@pytest.mark.parametrize("kind", ["svg-elementtree", "svg-path", "dxf-lwpolyline", "dxf-lines",
                                  "dxf-insert", "wkt", "geojson", "csv"])
def test_same_part_same_vertices_and_enumeration(bracket_files, kind):
    reference = Polygon.from_file(bracket_files["json"])
    part = Polygon.from_file(bracket_files[kind])
    assert_same_vertices(part, reference.vertices)
    expected_units = {"svg-path": None, "wkt": None}.get(kind, "mm")
    assert part.units == expected_units
    if kind.startswith(("svg", "dxf")):
        ours, theirs = part.enumerate("form"), reference.enumerate("form")
        assert ours.dtype == theirs.dtype and len(ours) == len(theirs) > 0
        assert ours.tobytes() == theirs.tobytes()


# -- SVG ------------------------------------------------------------------------------

@pytest.mark.parametrize("root, scale, units", [
    ({"width": "64mm", "height": "48mm", "viewBox": "0 0 128 96"}, 0.5, "mm"),
    ({"width": "6.4cm", "viewBox": "0 0 64 48"}, 0.1, "cm"),            # height follows
    ({"height": "48mm", "viewBox": "0 0 64 48"}, 1.0, "mm"),            # width follows
    ({"width": "2in", "height": "1in"}, 1 / 96, "in"),                  # user unit = px
    ({"width": "72pt", "height": "72pt", "viewBox": "0 0 36 36"}, 2.0, "pt"),
    ({"width": "256Q", "viewBox": "0 0 64 48"}, 1.0, "mm"),             # 4 Q = 1 mm
    ({"width": "640", "height": "480"}, 1.0, "px"),                     # unitless = px
    ({"width": "100%", "height": "100%", "viewBox": "0 0 64 48"}, 1.0, None),
    ({}, 1.0, None),
])
def test_svg_units(tmp_path, root, scale, units):
    body = f'<polygon points="{points_attr(flip(BRACKET))}"/>'
    part = read_svg_part(write(tmp_path, "p.svg", svg_text(body, **root)))
    assert part.units == units
    np.testing.assert_allclose(part.vertices, np.array(BRACKET) * scale, rtol=1e-15)


def test_svg_non_uniform_scale_only_with_preserve_aspect_ratio_none(tmp_path):
    body = f'<polygon points="{points_attr(flip(SQUARE))}"/>'
    frame = {"width": "8mm", "height": "4mm", "viewBox": "0 0 4 4"}
    meet = read_svg_part(write(tmp_path, "a.svg", svg_text(body, **frame)))
    assert_same_vertices(meet, SQUARE)                              # min(2, 1) = 1
    stretched = read_svg_part(write(tmp_path, "b.svg", svg_text(
        body, preserveAspectRatio="none", **frame)))
    assert_same_vertices(stretched, [[2 * x, y] for x, y in SQUARE])
    sliced = read_svg_part(write(tmp_path, "c.svg", svg_text(
        body, preserveAspectRatio="xMinYMin slice", **frame)))
    assert_same_vertices(sliced, [[2 * x, 2 * y] for x, y in SQUARE])


def test_svg_transform_on_element_and_nested_groups(tmp_path):
    body = ('<g transform="translate(100 0)"><g transform="scale(-1 1)">'
            f'<polygon transform="translate(1 2)" points="{points_attr(flip(SQUARE))}"/>'
            "</g></g>")
    part = read_svg_part(write(tmp_path, "t.svg", svg_text(body)))
    # x -> 100 - (x + 1); y -> -(-y + 2)
    assert_same_vertices(part, [[99 - x, y - 2] for x, y in SQUARE])


def test_svg_clockwise_and_counter_clockwise_keep_file_order(tmp_path):
    ccw = read_svg_part(write(tmp_path, "a.svg", svg_text(
        f'<polygon points="{points_attr(flip(BRACKET))}"/>')))
    cw = read_svg_part(write(tmp_path, "b.svg", svg_text(
        f'<polygon points="{points_attr(flip(BRACKET[::-1]))}"/>')))
    assert ccw.orientation == "ccw" and cw.orientation == "cw"
    assert_same_vertices(cw, BRACKET[::-1])
    assert ccw.concave_vertices.tolist() == [2, 6, 7]
    assert cw.concave_vertices.tolist() == [2, 3, 7]      # 9 - i for i in 7, 6, 2


@pytest.mark.parametrize("element", [
    f'<polygon points="{points_attr(flip(SQUARE + SQUARE[:1]))}"/>',
    f'<polygon points="{points_attr(flip(SQUARE + SQUARE[:1] + SQUARE[:1]))}"/>',
    f'<polyline points="{points_attr(flip(SQUARE + SQUARE[:1]))}"/>',
    '<path d="M 0 0 L 4 0 L 4 -4 L 0 -4 L 0 0 Z"/>',
    '<path d="M 0 0 L 4 0 L 4 -4 L 0 -4 L 0 0"/>',
    '<path d="m 0 0 h 4 v -4 h -4 z"/>',
    '<rect x="0" y="-4" width="4" height="4"/>',
    ('<line x1="0" y1="0" x2="4" y2="0"/><line x1="4" y1="-4" x2="4" y2="0"/>'
     '<polyline points="4,-4 0,-4 0,0"/>'),
])
def test_svg_closing_points_and_closed_forms(tmp_path, element):
    part = read_svg_part(write(tmp_path, "s.svg", svg_text(element)))
    assert part.n == 4
    assert {tuple(v) for v in part.vertices.tolist()} == {tuple(map(float, v)) for v in SQUARE}


def test_svg_real_looking_inkscape_file(tmp_path):
    text = f"""<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<!-- Created with Inkscape (http://www.inkscape.org/) -->
<svg width="64mm" height="48mm" viewBox="0 0 64 48" version="1.1" id="svg5"
   inkscape:version="1.3.2" sodipodi:docname="bracket.svg"
   xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"
   xmlns:sodipodi="http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd"
   xmlns="http://www.w3.org/2000/svg" xmlns:svg="http://www.w3.org/2000/svg"
   xmlns:xlink="http://www.w3.org/1999/xlink">
  <sodipodi:namedview id="namedview7" pagecolor="#ffffff" inkscape:document-units="mm"/>
  <defs id="defs2"><style>.cut {{ fill: none; stroke: #ff0000; stroke-width: 0.1 }}</style>
    <polygon id="template" points="{points_attr([[x, y - 48] for x, y in flip(BRACKET)])}"/>
  </defs>
  <g inkscape:label="Layer 1" inkscape:groupmode="layer" id="layer1" transform="translate(0,48)">
    <use xlink:href="#template" class="cut"/>
    <text x="2" y="-2" style="font-size:3px">bracket</text>
  </g>
  <g id="hidden" style="display:none"><rect x="0" y="0" width="1" height="1"/></g>
</svg>"""
    part = read_svg_part(write(tmp_path, "bracket.svg", text))
    assert_same_vertices(part, BRACKET)
    assert part.units == "mm"


@pytest.mark.parametrize("d, command, what", [
    ("M 0 0 L 4 0 C 5 -1 5 -3 4 -4 L 0 -4 Z", "C", "cubic"),
    ("M 0 0 L 4 0 C 5 -1 5 -2 4 -2 S 5 -3 4 -4 L 0 -4 Z", "C", "cubic"),
    ("M 0 0 L 4 0 Q 6 -2 4 -4 L 0 -4 Z", "Q", "quadratic"),
    ("M 0 0 L 4 0 A 2 2 0 0 0 4 -4 L 0 -4 Z", "A", "arc"),
])
def test_svg_curves_refused_naming_element_and_command(tmp_path, d, command, what):
    path = write(tmp_path, "c.svg", svg_text(f'<path id="outline" d="{d}"/>'))
    with pytest.raises(PartFileError) as err:
        read_svg_part(path)
    message = str(err.value)
    assert message.startswith(f"{path}: ") and '<path id="outline">' in message
    assert f"segment 3, {command} (" in message and what in message
    assert "--flatten" in message
    part = read_svg_part(path, flatten=0.01)
    assert part.n > 5


def test_svg_smooth_curve_named_by_its_command(tmp_path):
    path = write(tmp_path, "c.svg", svg_text(
        '<path d="M 0 0 L 4 0 L 4 -2 S 5 -3 4 -4 L 0 -4 Z"/>'))
    with pytest.raises(PartFileError, match=r"<path> #1: segment 4, S \(cubic"):
        read_svg_part(path)


@pytest.mark.parametrize("element, pattern", [
    ('<circle id="disc" cx="0" cy="0" r="5"/>', r'<circle id="disc"> is curved \(a circle\)'),
    ('<ellipse cx="0" cy="0" rx="5" ry="2"/>', r"<ellipse> #1 is curved"),
    ('<rect width="10" height="5" rx="1"/>', r"<rect> #1 has rounded corners"),
])
def test_svg_round_shapes_refused_then_flattened(tmp_path, element, pattern):
    path = write(tmp_path, "r.svg", svg_text(element))
    with pytest.raises(PartFileError, match=pattern):
        read_svg_part(path)
    assert read_svg_part(path, flatten=0.05).n >= 8


def test_svg_flattened_circle_within_tolerance_in_part_units(tmp_path):
    # r = 1 user unit, scaled by 10 by a group and by 1 mm per user unit: radius 10 mm.
    path = write(tmp_path, "o.svg", svg_text(
        '<g transform="translate(3 4) scale(10)"><circle cx="0" cy="0" r="1"/></g>',
        width="100mm", viewBox="0 0 100 100"))
    tol = 0.01
    part = read_svg_part(path, flatten=tol)
    center = np.array([3.0, -4.0])
    radii = np.linalg.norm(part.vertices - center, axis=1)
    np.testing.assert_allclose(radii, 10.0, rtol=1e-12)
    mids = (part.vertices + np.roll(part.vertices, -1, axis=0)) / 2
    sagitta = 10.0 - np.linalg.norm(mids - center, axis=1)
    assert sagitta.max() <= tol * (1 + 1e-9)
    assert sagitta.max() > tol / 4          # not wastefully fine either
    assert part.units == "mm"


def test_flatten_bezier_bound_holds():
    ctrl = [(0.0, 0.0), (1.0, 3.0), (3.0, -2.0), (4.0, 1.0)]
    tol = 0.003
    points = [ctrl[0]] + flatten_bezier(ctrl, tol)
    assert points[-1] == ctrl[-1]
    t = np.linspace(0, 1, 4001)[:, None]
    p = np.array(ctrl)
    curve = ((1 - t) ** 3 * p[0] + 3 * (1 - t) ** 2 * t * p[1] + 3 * (1 - t) * t ** 2 * p[2]
             + t ** 3 * p[3])
    poly = np.array(points)
    a, b = poly[:-1], poly[1:]
    ab = b - a
    s = np.clip(((curve[:, None, :] - a) * ab).sum(-1) / (ab * ab).sum(-1), 0, 1)
    dist = np.linalg.norm(curve[:, None, :] - (a + s[..., None] * ab), axis=-1).min(axis=1)
    assert dist.max() <= tol


def test_flatten_elliptic_arc_ends_exactly_and_keeps_tolerance():
    pts = flatten_elliptic_arc((0.0, 0.0), (3.0, 1.0), (-0.5, 2.0), 0.3, 2.0, 1e-3,
                               end=(9.0, 9.0))
    assert pts[-1] == (9.0, 9.0)
    whole = flatten_elliptic_arc((0.0, 0.0), (1.0, 0.0), (0.0, 1.0), 0.0, 2 * math.pi, 10.0)
    assert len(whole) == 3


@pytest.mark.parametrize("body, pattern", [
    ('<rect width="10" height="10"/><rect x="2" y="2" width="3" height="3"/>',
     r"<rect> #1 has 1 inner loop \(<rect> #2\): holes are not supported yet"),
    ('<path id="frame" d="M0 0 H10 V-10 H0 Z M2 -2 V-4 H4 V-2 Z"/>',
     r'<path id="frame">, subpath 1 has 1 inner loop \(<path id="frame">, subpath 2\): holes'),
])
def test_svg_holes_refused(tmp_path, body, pattern):
    path = write(tmp_path, "h.svg", svg_text(body))
    with pytest.raises(PartFileError, match=pattern) as err:
        read_svg_part(path)
    assert str(err.value).startswith(f"{path}: ")


def test_svg_several_outlines_need_contour(tmp_path):
    body = ('<rect id="left" width="4" height="4"/>'
            '<rect id="right" x="10" width="2" height="4"/>')
    path = write(tmp_path, "two.svg", svg_text(body))
    with pytest.raises(PartFileError, match=r'2 separate outlines \(0: <rect id="left">; '
                                            r'1: <rect id="right">\).*--contour K'):
        read_svg_part(path)
    right = read_svg_part(path, contour=1)
    assert right.bbox == (10.0, -4.0, 12.0, 0.0)
    with pytest.raises(PartFileError, match="contour 2: the file has 2 outlines"):
        read_svg_part(path, contour=2)


@pytest.mark.parametrize("text, pattern", [
    (svg_text('<polygon points="0,0 1,0'), r":1:\d+: malformed XML"),
    ("<html><body/></html>", r"not an SVG document: the root element is <html>"),
    (svg_text('<path id="p" d="M 0 0 L 4 0 L 4 4 K 0 4 Z"/>'),
     r'<path id="p">: malformed path data at character 19'),
    (svg_text('<polygon points="0,0 4,0 4"/>'), r"<polygon> #1: points has an odd number"),
    (svg_text('<polyline id="u" points="0,0 4,0 4,4"/>'),
     r'<polyline id="u"> is open, from \(0, 0\) to \(4, -4\), and no other piece meets its '
     "ends: the outline is not closed"),
    (svg_text('<line x1="0" y1="0" x2="1" y2="0"/><line x1="0" y1="0" x2="0" y2="1"/>'
              '<line x1="0" y1="0" x2="1" y2="1"/>'), r"3 piece ends meet at \(0, 0\)"),
    (svg_text('<polygon id="bow" points="0,0 2,-2 2,0 0,-2"/>'),
     r'<polygon id="bow">: .*(intersect|simple)'),
    (svg_text("<text>nothing drawn</text>"), r"no outline found"),
    (svg_text("", width="abc"), r'<svg>: width = .abc.: expected a positive length'),
    (svg_text("", viewBox="0 0 10"), r"<svg>: viewBox = .0 0 10.: expected four numbers"),
])
def test_svg_errors(tmp_path, text, pattern):
    path = write(tmp_path, "bad.svg", text)
    with pytest.raises(PartFileError, match=pattern) as err:
        read_svg_part(path)
    assert str(err.value).startswith(str(path)) and "\n" not in str(err.value)


# -- DXF ------------------------------------------------------------------------------

def new_dxf(units: int | None = 4):
    doc = ezdxf.new("R2010", units=units) if units is not None else ezdxf.new("R2010")
    if units is None:
        doc.header["$INSUNITS"] = 0
    return doc, doc.modelspace()


@pytest.mark.parametrize("code, units", [(4, "mm"), (1, "in"), (6, "m"), (0, None)])
def test_dxf_units_from_insunits(tmp_path, code, units):
    doc, msp = new_dxf(code)
    msp.add_lwpolyline(SQUARE, close=True)
    doc.saveas(tmp_path / "u.dxf")
    part = read_dxf_part(tmp_path / "u.dxf")
    assert part.units == units
    assert_same_vertices(part, SQUARE)       # never converted


def test_dxf_clockwise_duplicate_closing_point_and_open_but_closed(tmp_path):
    doc, msp = new_dxf()
    cw = BRACKET[::-1]
    msp.add_lwpolyline(cw + cw[:1], close=True)
    doc.saveas(tmp_path / "a.dxf")
    part = read_dxf_part(tmp_path / "a.dxf")
    assert part.orientation == "cw"
    assert_same_vertices(part, cw)
    doc, msp = new_dxf()
    msp.add_lwpolyline(BRACKET + BRACKET[:1], close=False)   # closed by its points only
    doc.saveas(tmp_path / "b.dxf")
    assert_same_vertices(read_dxf_part(tmp_path / "b.dxf"), BRACKET)


def test_dxf_polyline_2d_and_3d(tmp_path):
    doc, msp = new_dxf()
    msp.add_polyline2d(BRACKET, close=True)
    doc.saveas(tmp_path / "p2.dxf")
    assert_same_vertices(read_dxf_part(tmp_path / "p2.dxf"), BRACKET)
    doc, msp = new_dxf()
    msp.add_polyline3d([(x, y, 5) for x, y in BRACKET], close=True)
    doc.saveas(tmp_path / "p3.dxf")
    assert_same_vertices(read_dxf_part(tmp_path / "p3.dxf"), BRACKET)


def test_dxf_mirrored_extrusion_goes_through_ocs(tmp_path):
    doc, msp = new_dxf()
    msp.add_lwpolyline(SQUARE, close=True, dxfattribs={"extrusion": (0, 0, -1)})
    doc.saveas(tmp_path / "m.dxf")
    assert_same_vertices(read_dxf_part(tmp_path / "m.dxf"), [[-x, y] for x, y in SQUARE])


def test_dxf_line_loop_joins_endpoints_within_tolerance_only(tmp_path):
    noise = 1e-12
    doc, msp = new_dxf()
    msp.add_line((0, 0), (4, 0))
    msp.add_line((4, 4), (4 + noise, 0))          # reversed, end off by 1e-12
    msp.add_line((4, 4), (0, 4))
    msp.add_line((0, 4), (0, 0))
    doc.saveas(tmp_path / "near.dxf")
    part = read_dxf_part(tmp_path / "near.dxf")
    # A joined vertex is where the piece leaving it starts: v1 is the reversed LINE's start.
    assert_same_vertices(part, [[0, 0], [4 + noise, 0], [4, 4], [0, 4]])
    doc, msp = new_dxf()
    msp.add_line((0, 0), (4, 0))
    msp.add_line((4, 4), (4.001, 0))              # a real gap
    msp.add_line((4, 4), (0, 4))
    msp.add_line((0, 4), (0, 0))
    doc.saveas(tmp_path / "gap.dxf")
    with pytest.raises(PartFileError, match=r"LINE \(handle \w+\) ends at \(4, 0\), where no "
                                            r"other piece starts or ends"):
        read_dxf_part(tmp_path / "gap.dxf")
    assert read_dxf_part(tmp_path / "gap.dxf", join_tolerance=0.01).n == 4


def test_dxf_bulge_refused_then_flattened(tmp_path):
    doc, msp = new_dxf()
    # a 4 x 4 square whose top edge bulges outward as a half circle (bulge 1)
    pl = msp.add_lwpolyline([(0, 0, 0), (4, 0, 0), (4, 4, 1), (0, 4, 0)], format="xyb",
                            close=True)
    doc.saveas(tmp_path / "b.dxf")
    with pytest.raises(PartFileError) as err:
        read_dxf_part(tmp_path / "b.dxf")
    assert f"LWPOLYLINE (handle {pl.dxf.handle}): segment 2 (from vertex 2) has bulge 1" in \
        str(err.value) and "--flatten" in str(err.value)
    part = read_dxf_part(tmp_path / "b.dxf", flatten=0.01)
    arc = part.vertices[3:-1]
    assert len(arc) > 5
    np.testing.assert_allclose(np.linalg.norm(arc - [2, 4], axis=1), 2, rtol=1e-12)
    assert (arc[:, 1] > 4).all()                  # counter-clockwise bulge: outward here


def test_dxf_arc_and_lines_loop_with_flatten(tmp_path):
    doc, msp = new_dxf()
    msp.add_line((0, 0), (10, 0))
    arc = msp.add_arc((10, 5), 5, -90, 90)        # computed ends: (10 + 3e-16, 0) ...
    msp.add_line((10, 10), (0, 10))
    msp.add_line((0, 10), (0, 0))
    doc.saveas(tmp_path / "d.dxf")
    with pytest.raises(PartFileError, match=rf"ARC \(handle {arc.dxf.handle}\) is curved"):
        read_dxf_part(tmp_path / "d.dxf")
    part = read_dxf_part(tmp_path / "d.dxf", flatten=0.001)
    assert part.vertices[:2].tolist() == [[0, 0], [10, 0]]
    assert part.vertices[:, 0].max() == pytest.approx(15, abs=0.001)


@pytest.mark.parametrize("add", [
    lambda msp: msp.add_circle((1, 2), 3),
    lambda msp: msp.add_ellipse((0, 0), major_axis=(4, 1), ratio=0.5),
    lambda msp: msp.add_spline([(0, 0), (4, 3), (8, 0), (4, -3), (0, 0)]),
])
def test_dxf_round_entities_with_flatten(tmp_path, add):
    doc, msp = new_dxf()
    entity = add(msp)
    doc.saveas(tmp_path / "o.dxf")
    with pytest.raises(PartFileError, match=rf"{entity.dxftype()} \(handle "
                                            rf"{entity.dxf.handle}\) is curved"):
        read_dxf_part(tmp_path / "o.dxf")
    part = read_dxf_part(tmp_path / "o.dxf", flatten=0.01)
    assert part.n >= 8


def test_dxf_holes_and_several_outlines(tmp_path):
    doc, msp = new_dxf()
    outer = msp.add_lwpolyline([(0, 0), (10, 0), (10, 10), (0, 10)], close=True)
    inner = msp.add_lwpolyline([(2, 2), (2, 4), (4, 4), (4, 2)], close=True)
    doc.saveas(tmp_path / "h.dxf")
    with pytest.raises(PartFileError) as err:
        read_dxf_part(tmp_path / "h.dxf")
    assert str(err.value) == (
        f"{tmp_path / 'h.dxf'}: LWPOLYLINE (handle {outer.dxf.handle}) has 1 inner loop "
        f"(LWPOLYLINE (handle {inner.dxf.handle})): holes are not supported yet; give the "
        "outer boundary alone")
    doc, msp = new_dxf()
    msp.add_lwpolyline([(0, 0), (10, 0), (10, 10), (0, 10)], close=True)
    msp.add_lwpolyline([(20, 0), (30, 0), (30, 10)], close=True)
    doc.saveas(tmp_path / "two.dxf")
    with pytest.raises(PartFileError, match="2 separate outlines"):
        read_dxf_part(tmp_path / "two.dxf")
    assert read_dxf_part(tmp_path / "two.dxf", contour=1).n == 3


def test_dxf_unsupported_and_bad_files(tmp_path):
    doc, msp = new_dxf()
    msp.add_lwpolyline(SQUARE, close=True)
    face = msp.add_3dface([(0, 0, 0), (1, 0, 0), (1, 1, 0)])
    doc.saveas(tmp_path / "f.dxf")
    with pytest.raises(PartFileError, match=rf"3DFACE \(handle {face.dxf.handle}\): 3DFACE "
                                            "entities are not supported"):
        read_dxf_part(tmp_path / "f.dxf")
    doc, msp = new_dxf()
    msp.add_lwpolyline(SQUARE, close=True)
    msp.add_line((0, 0, 1), (5, 5, 1))
    doc.saveas(tmp_path / "z.dxf")
    with pytest.raises(PartFileError, match="must lie in one plane parallel to XY"):
        read_dxf_part(tmp_path / "z.dxf")
    garbage = write(tmp_path, "g.dxf", "this is not\na drawing\n")
    with pytest.raises(PartFileError, match="not a DXF file"):
        read_dxf_part(garbage)
    whole = (tmp_path / "f.dxf").read_text()
    truncated = write(tmp_path, "t.dxf", whole[: len(whole) // 3])
    with pytest.raises(PartFileError, match="malformed DXF"):
        read_dxf_part(truncated)


# -- WKT, GeoJSON, CSV ---------------------------------------------------------------------

def test_wkt_forms_and_errors(tmp_path):
    ring = ", ".join(f"{x} {y}" for x, y in SQUARE + SQUARE[:1])
    hole = "1 1, 1 2, 2 2, 1 1"
    assert_same_vertices(read_wkt_part(write(tmp_path, "a.wkt", f"POLYGON (({ring}))")), SQUARE)
    assert_same_vertices(read_wkt_part(write(tmp_path, "b.wkt", f"MULTIPOLYGON ((({ring})))")),
                         SQUARE)
    z = ", ".join(f"{x} {y} 7" for x, y in SQUARE + SQUARE[:1])
    assert_same_vertices(read_wkt_part(write(tmp_path, "z.wkt", f"POLYGON Z (({z}))")), SQUARE)
    decimals = write(tmp_path, "d.wkt", "POLYGON ((0.1 0.2, 3.3 0.2, 0.1 4.7, 0.1 0.2))")
    assert_same_vertices(read_wkt_part(decimals), [[0.1, 0.2], [3.3, 0.2], [0.1, 4.7]])
    two = write(tmp_path, "two.wkt", f"MULTIPOLYGON ((({ring})), ((10 0, 11 0, 10 1, 10 0)))")
    with pytest.raises(PartFileError, match=r"2 separate polygons \(0: MULTIPOLYGON member 0"):
        read_wkt_part(two)
    assert read_wkt_part(two, contour=1).n == 3
    cases = {
        f"POLYGON (({ring}), ({hole}))": r"POLYGON has 1 inner ring \(holes\): holes are not "
                                         "supported yet",
        "POINT (1 2)": r"POINT: expected a POLYGON",
        "POLYGON ((0 0, 1 0, 0 1, 0 0)": r"malformed WKT: ParseException",
        "POLYGON ((0 0, 1 0, 0 1))": r"malformed WKT: .*closed",
        "POLYGON EMPTY": "POLYGON is empty",
        "": "empty file",
    }
    for text, pattern in cases.items():
        with pytest.raises(PartFileError, match=pattern):
            read_wkt_part(write(tmp_path, "e.wkt", text))


def test_geojson_forms(tmp_path):
    polygon = {"type": "Polygon", "coordinates": [SQUARE + SQUARE[:1]]}
    forms = [
        (polygon, None),
        ({"type": "Polygon", "coordinates": [SQUARE]}, None),               # unclosed ring
        ({"type": "MultiPolygon", "coordinates": [[SQUARE]]}, None),
        ({"type": "Feature", "properties": {"units": "mm"}, "geometry": polygon}, "mm"),
        ({"type": "FeatureCollection", "units": "in",
          "features": [{"type": "Feature", "properties": None, "geometry": polygon}]}, "in"),
        ({"type": "Polygon", "coordinates": [[[x, y, 3] for x, y in SQUARE]]}, None),
    ]
    for data, units in forms:
        part = read_geojson_part(write(tmp_path, "p.geojson", json.dumps(data)))
        assert_same_vertices(part, SQUARE)
        assert part.units == units


@pytest.mark.parametrize("data, pattern", [
    ({"type": "Polygon", "coordinates": [SQUARE, [[1, 1], [1, 2], [2, 2]]]},
     r"the geometry.coordinates has 1 inner ring \(holes\): holes are not supported yet"),
    ({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon",
                                                           "coordinates": [SQUARE]}},
        {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon",
                                                           "coordinates": [SQUARE]}}]},
     r"2 separate polygons \(0: features\[0\].geometry.coordinates; 1: features\[1\]"),
    ({"type": "Feature", "geometry": {"type": "LineString", "coordinates": SQUARE}},
     r"the Feature.geometry: LineString is not a polygon"),
    ({"type": "Feature", "geometry": None}, r"the Feature.geometry is null"),
    ({"type": "Polygon", "coordinates": [[[0, 0], [1, "a"], [0, 1]]]},
     r"the geometry.coordinates\[0\]\[1\]: y = \"a\" is not a number"),
    ({"type": "Polygon", "coordinates": [[[0, 0, 0], [1, 0, 1], [0, 1, 0]]]},
     r"z varies"),
    ({"coordinates": []}, r'missing "type"'),
])
def test_geojson_errors(tmp_path, data, pattern):
    path = write(tmp_path, "bad.geojson", json.dumps(data))
    with pytest.raises(PartFileError, match=pattern) as err:
        read_geojson_part(path)
    assert str(err.value).startswith(f"{path}: ")


def test_geojson_malformed_json_has_line_and_column(tmp_path):
    path = write(tmp_path, "bad.geojson", '{"type": "Polygon",\n "coordinates": [[0, 0]')
    with pytest.raises(PartFileError, match=r"bad.geojson:2:\d+: malformed JSON"):
        read_geojson_part(path)


def test_csv_forms(tmp_path):
    texts = [
        "0,0\n4,0\n4,4\n0,4\n",
        "x,y\n0,0\n4,0\n4,4\n0,4\n0,0\n",                        # header, closing point
        "# a square\n#units: mm\n\n X , Y \n 0 , 0\n4.0,0e0\n4,4\n0,4\n",
        '"x","y"\n"0","0"\n4,0\n4,4\n0,4\n',
    ]
    for i, text in enumerate(texts):
        part = read_csv_part(write(tmp_path, f"{i}.csv", text))
        assert_same_vertices(part, SQUARE)
        assert part.units == ("mm" if "units" in text else None)
    cw = read_csv_part(write(tmp_path, "cw.csv", "0,4\n4,4\n4,0\n0,0\n"))
    assert cw.orientation == "cw"


@pytest.mark.parametrize("text, pattern", [
    ("x,y\n0,0\n4,0,1\n4,4\n", r":3: expected two numbers x,y, got 3 fields"),
    ("0,0\n4,zero\n4,4\n", r":2: y = 'zero' is not a number"),
    ("0,0\n1_0,0\n4,4\n", r":2: x = '1_0' is not a number"),
    ("0,0\n1e400,0\n4,4\n", r":2: x = 1e400 is beyond the range"),
    ("x;y\n0;0\n", r":1: expected the header x,y or two numbers x,y, got 1 field"),
    ("# units: mm\n# units: in\n0,0\n", r":2: units 'in' differ"),
    ("0,0\n2,2\n2,0\n0,2\n", r"(intersect|simple).*line"),
    ("0,0\n4,0\n", r"3"),
])
def test_csv_errors(tmp_path, text, pattern):
    path = write(tmp_path, "bad.csv", text)
    with pytest.raises(PartFileError, match=pattern) as err:
        read_csv_part(path)
    assert str(err.value).startswith(str(path))


# -- dispatch, options, missing libraries ------------------------------------------------

def test_read_part_dispatches_by_suffix_and_format(tmp_path, bracket_files):
    for kind, path in bracket_files.items():
        assert read_part(path).n == 10, kind
    bare = tmp_path / "part"                      # no suffix: JSON
    bare.write_text(json.dumps(SQUARE))
    assert read_part(bare).n == 4
    odd = tmp_path / "part.txt"
    odd.write_text("0,0\n4,0\n4,4\n0,4\n")
    with pytest.raises(PartFileError, match=r"unknown part format '\.txt': this version reads "
                                            r"\.json, \.svg, \.dxf, \.wkt, \.geojson, \.csv"):
        read_part(odd)
    assert read_part(odd, format="csv").n == 4
    upper = tmp_path / "PART.SVG"
    upper.write_text(svg_text('<rect width="1" height="1"/>'))
    assert Polygon.from_file(upper).n == 4


def test_read_options_are_checked(tmp_path):
    for bad in (0, -1, math.nan, math.inf, "0.1", True):
        with pytest.raises(ImmobilizeError, match="flatten"):
            read_part(BRACKET_JSON, flatten=bad)
    for bad in (-1, 1.5, "1"):
        with pytest.raises(ImmobilizeError, match="contour"):
            read_part(BRACKET_JSON, contour=bad)
    with pytest.raises(ImmobilizeError, match="format"):
        read_part(BRACKET_JSON, format="stl")
    assert read_part(BRACKET_JSON, flatten=0.1, contour=0).n == 10
    with pytest.raises(PartFileError, match="contour 1: a JSON part file holds one outline"):
        read_part(BRACKET_JSON, contour=1)


def test_missing_reader_library_says_how_to_install(tmp_path, monkeypatch, bracket_files):
    for module, kind in (("ezdxf", "dxf-lwpolyline"), ("svgelements", "svg-path"),
                         ("shapely", "wkt")):
        monkeypatch.setitem(sys.modules, module, None)   # import now raises ImportError
        with pytest.raises(PartFileError, match=rf"needs the {module} package: pip install "
                                                r"'immobilize\[readers\]'"):
            read_part(bracket_files[kind])
        monkeypatch.undo()
    # The formats without an extra library still read.
    assert read_part(bracket_files["geojson"]).n == read_part(bracket_files["csv"]).n == 10


def test_chain_pieces_orders_loops_by_file_position():
    pieces = [Piece([(0, 0), (1, 0)], False, "a"), Piece([(5, 5), (6, 5), (5, 6)], True, "b"),
              Piece([(1, 0), (0, 1)], False, "c"), Piece([(0, 1), (0, 0)], False, "d")]
    loops = chain_pieces(pieces)
    assert [loop.where for loop in loops] == ["the loop of 3 pieces from a", "b"]
    assert loops[0].points == [(0, 0), (1, 0), (0, 1)]


# -- the outer boundary against the pairwise reference ------------------------------------

def _pairwise_inside(inner, outer) -> bool:
    # The classification written the plain way: twice the area by the shoelace sum, every
    # point of the inner loop cast against the whole outer ring.
    def area2(ps):
        return abs(sum(ps[i][0] * ps[(i + 1) % len(ps)][1] - ps[(i + 1) % len(ps)][0] * ps[i][1]
                       for i in range(len(ps))))

    def strictly_inside(p, ring):
        x, y = p
        inside = False
        for i in range(len(ring)):
            (x1, y1), (x2, y2) = ring[i], ring[(i + 1) % len(ring)]
            if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
                inside = not inside
        return inside

    if len(outer) < 3 or area2(inner) >= area2(outer):
        return False
    return 2 * sum(strictly_inside(p, outer) for p in inner) > len(inner)


def _reference_outline(loops, contour):
    """('ok', index) or ('outlines', count) or ('holes', count) or ('range', count)."""
    container = [[j for j in range(len(loops)) if j != i and _pairwise_inside(loops[i], loops[j])]
                 for i in range(len(loops))]
    outer = [i for i in range(len(loops)) if not container[i]]
    if contour is None:
        if len(outer) > 1:
            return ("outlines", len(outer))
        chosen = outer[0] if outer else 0
    elif contour >= len(outer):
        return ("range", len(outer))
    else:
        chosen = outer[contour]
    holes = sum(chosen in c for c in container)
    return ("holes", holes) if holes else ("ok", chosen)


def _nested_loops(rng, depth, x, y, size, out):
    # A polygon inscribed in the square, then children in disjoint quarter squares of
    # its inscribed square: loops that never cross, nested to any depth.
    k = rng.choice([3, 4, 5, 8, 40, 100])
    turn = rng.random() * 2 * math.pi
    r = size / 2 * rng.uniform(0.8, 1.0)
    cx, cy = x + size / 2, y + size / 2
    out.append([(cx + r * math.cos(turn + 2 * math.pi * i / k),
                 cy + r * math.sin(turn + 2 * math.pi * i / k)) for i in range(k)])
    if depth == 0:
        return
    inner = r * math.cos(math.pi / k) / math.sqrt(2) * 0.95   # half-side of a square inside
    quarter = inner
    for qx in (0, 1):
        for qy in (0, 1):
            if rng.random() < 0.5:
                _nested_loops(rng, depth - 1, cx - inner + qx * quarter, cy - inner + qy * quarter,
                              quarter * 0.95, out)


@pytest.mark.parametrize("seed", range(60))
def test_outer_boundary_matches_the_pairwise_reference(seed):
    from immobilize.io._outline import Loop, OutlineError, choose_outline

    rng = random.Random(seed)
    loops: list = []
    for t in range(rng.choice([1, 1, 2, 3, 6])):   # separate trees side by side
        _nested_loops(rng, rng.choice([0, 1, 2, 3]), 3.0 * t, rng.uniform(-1, 1),
                      rng.uniform(0.5, 2.5), loops)
    rng.shuffle(loops)
    contour = rng.choice([None, None, 0, 1, 2])
    expected = _reference_outline(loops, contour)
    try:
        chosen = choose_outline([Loop(p, f"loop {i}", i) for i, p in enumerate(loops)], contour)
        got = ("ok", int(chosen.where.split()[1]))
    except OutlineError as exc:
        text = str(exc)
        if "separate outlines" in text:
            got = ("outlines", int(text.split()[0]))
        elif "holes are not supported" in text:
            got = ("holes", int(text.split(" has ")[1].split()[0]))
        else:
            assert "the file has" in text, text
            got = ("range", int(text.split("the file has ")[1].split()[0]))
    assert got == expected


def test_many_loops_are_classified_in_linear_time_not_pairwise():
    from immobilize.io._outline import Loop, OutlineError, choose_outline

    # 20,000 separate squares and one frame around 5,000 of them: the pairwise
    # classification took 400 million ring tests; the grid finds the few real candidates.
    loops = [Loop([(2 * i, 0), (2 * i + 1, 0), (2 * i + 1, 1), (2 * i, 1)], f"sq {i}", i)
             for i in range(20_000)]
    with pytest.raises(OutlineError, match=r"^20000 separate outlines"):
        choose_outline(loops)
    frame = Loop([(-1, -1), (10_000, -1), (10_000, 2), (-1, 2)], "frame", 20_000)
    with pytest.raises(OutlineError, match=r"^15001 separate outlines"):
        choose_outline(loops + [frame])
    with pytest.raises(OutlineError, match=r"^frame has 5000 inner loops"):
        choose_outline(loops + [frame], contour=15_000)   # the frame is the last outline
