"""The SVG picture: well-formed, one dot per finger, labels, y axis up, deterministic."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest

from immobilize import InvalidGraspError, Polygon
from immobilize.plot import render_svg

BRACKET = [[0, 0], [26, 0], [32, 6], [38, 0], [64, 0],
           [64, 14], [28, 14], [20, 22], [20, 48], [0, 48]]
SVG = "{http://www.w3.org/2000/svg}"


def _parse(svg: str) -> ET.Element:
    return ET.fromstring(svg)


def _texts(root: ET.Element, cls: str) -> list[str]:
    return [e.text for e in root.iter(f"{SVG}text") if e.get("class") == cls]


@pytest.mark.parametrize("fingers, mu", [
    ([], None),
    (["e0:0.5"], None),
    (["v2", "e5:0.5", "e8:0.5"], None),
    (["v2", "e5:0.5", "e8:0.5", "e9:1/3"], 0.3),
])
def test_svg_is_xml_with_one_circle_per_finger(fingers, mu):
    root = _parse(render_svg(Polygon(BRACKET), fingers, mu=mu))
    assert root.tag == f"{SVG}svg" and root.get("viewBox")
    assert len(list(root.iter(f"{SVG}circle"))) == len(fingers)


def test_edge_and_concave_vertex_labels():
    root = _parse(render_svg(Polygon(BRACKET), ["e0:0.5"]))
    assert sorted(_texts(root, "edge-label")) == sorted(f"e{i}" for i in range(10))
    assert sorted(_texts(root, "vertex-label")) == ["v2", "v6", "v7"]
    assert len([e for e in root.iter(f"{SVG}rect") if e.get("class") == "concave"]) == 3


def test_lines_of_force_and_friction_cones():
    root = _parse(render_svg(Polygon(BRACKET), ["v2", "e5:0.5"], mu=0.25))
    lines = [e for e in root.iter(f"{SVG}polyline") if e.get("class") == "line-of-force"]
    cones = [e for e in root.iter(f"{SVG}polyline") if e.get("class") == "cone-edge"]
    assert len(lines) == 3        # the vertex finger pushes along two normals
    assert len(cones) == 6        # two cone edges per normal


def test_verdict_in_title():
    root = _parse(render_svg(Polygon(BRACKET), ["v2", "e5:0.5", "e8:0.5"], mu=0.3,
                             title="bracket.json"))
    verdict = _texts(root, "verdict")[0]
    assert "form closure: yes" in verdict and "force closure" in verdict
    assert _texts(root, "title")[0].startswith("bracket.json")


def test_y_axis_points_up():
    root = _parse(render_svg(Polygon([[0, 0], [4, 0], [0, 4]]), ["e0:0.5"]))
    dot = next(root.iter(f"{SVG}circle"))
    points = [tuple(map(float, p.split(","))) for p in
              next(e for e in root.iter(f"{SVG}polygon") if e.get("class") == "part")
              .get("points").split()]
    # Vertex (0, 4) is the top of the part, so it has the smallest SVG y.
    assert points[2][1] < points[0][1] == points[1][1]
    assert float(dot.get("cy")) == pytest.approx(points[0][1])


def test_deterministic_and_written(tmp_path):
    part = Polygon(BRACKET)
    path = tmp_path / "out.svg"
    first = render_svg(part, ["v2", "e5:0.5"], mu=0.3, path=path)
    assert first == render_svg(part, ["v2", "e5:0.5"], mu=0.3)
    assert path.read_text() == first


def test_bad_finger_raises():
    with pytest.raises(InvalidGraspError):
        render_svg(Polygon(BRACKET), ["v0"])
