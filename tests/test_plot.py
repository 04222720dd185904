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


# -- regions, grids of grasps, PNG -----------------------------------------------------

REGION = [{"feature": "v2"}, {"feature": "e5", "t_min": 0.3, "t_max": 0.7},
          {"feature": "e8", "t_min": 0.25, "t_max": 0.6}]


def _by_class(root: ET.Element, tag: str, cls: str) -> list[ET.Element]:
    return [e for e in root.iter(f"{SVG}{tag}") if e.get("class") == cls]


def test_region_drawn_as_one_band_per_edge_finger():
    root = _parse(render_svg(Polygon(BRACKET), ["v2", "e5:0.5", "e8:0.5"], region=REGION))
    bands = _by_class(root, "polyline", "region")
    assert [b.get("data-feature") for b in bands] == ["e5", "e8"]
    assert (bands[0].get("data-t-min"), bands[0].get("data-t-max")) == ("0.3", "0.7")
    # The band lies on edge e5 (y = 14 in the part, one horizontal line on screen).
    ys = {p.split(",")[1] for p in bands[0].get("points").split()}
    assert len(ys) == 1
    assert "independent interval" in " ".join(_texts(root, "legend"))


@pytest.mark.parametrize("region, pattern", [
    ([{"feature": "e5", "t_min": 0.7, "t_max": 0.3}], "t_min <= t_max"),
    ([{"feature": "e10", "t_min": 0.1, "t_max": 0.3}], "e10: the part has 10 edges"),
    ([{"feature": "x1"}], "expected e<i> or v<i>"),
    ({"feature": "e1"}, "expected a list"),
])
def test_bad_region_raises(region, pattern):
    with pytest.raises(InvalidGraspError, match=pattern):
        render_svg(Polygon(BRACKET), ["v2", "e5:0.5", "e8:0.5"], region=region)


def _records():
    from immobilize.records import GraspRecord

    return [
        GraspRecord.from_dict({"kind": "form", "features": ["e5", "e8", "v2"],
                               "witness": [{"feature": "e5", "t": 0.5}, {"feature": "e8", "t": 0.5},
                                           {"feature": "v2"}], "margin": 10.0, "region": REGION}),
        GraspRecord.from_dict({"kind": "force", "mu": 0.3, "features": ["e0", "e5"],
                               "witness": [{"feature": "e0", "t": 0.9731374335483066},
                                           {"feature": "e5", "t": 0.9801001494015108}]}),
        GraspRecord.from_fingers(["e0:0.5", "e5:1/3", "e9:0.5"]),
    ]


def test_grid_has_one_panel_per_grasp_with_its_verdict():
    from immobilize.plot import render_grasps_svg

    root = _parse(render_grasps_svg(Polygon(BRACKET), _records(), title="bracket"))
    panels = [g for g in root.iter(f"{SVG}g") if g.get("class") == "panel"]
    assert [p.get("data-grasp") for p in panels] == ["1", "2", "3"]
    assert [len(list(p.iter(f"{SVG}circle"))) for p in panels] == [3, 2, 3]
    # The force record draws its cones with its own mu; the others have none.
    assert [len(_by_class(p, "polyline", "cone-edge")) for p in panels] == [0, 4, 0]
    assert len(_by_class(panels[0], "polyline", "region")) == 2
    titles = _texts(root, "title")
    assert titles[0].startswith("bracket: 3 grasps")
    assert titles[1].startswith("#1  form  1v+2e") and titles[2].startswith("#2  force  2e")
    verdicts = _texts(root, "verdict")
    assert verdicts[0].startswith("form yes") and "force (mu 0.3) yes" in verdicts[1]
    # Long witness positions are shortened in the labels, exact in the data.
    assert "e0:0.973" in _texts(root, "fingers")[1]


def test_grid_ids_are_unique_and_resolve():
    from immobilize.plot import render_grasps_svg

    svg = render_grasps_svg(Polygon(BRACKET), _records(), id_prefix="best")
    root = _parse(svg)
    ids = [e.get("id") for e in root.iter() if e.get("id")]
    assert len(ids) == len(set(ids)) and all(i.startswith("best-") for i in ids)
    used = {e.get("clip-path")[5:-1] for e in root.iter() if e.get("clip-path")}
    assert used and used <= set(ids)
    assert svg == render_grasps_svg(Polygon(BRACKET), _records(), id_prefix="best")


def test_grid_columns_and_empty():
    from immobilize.plot import render_grasps_svg

    part = Polygon(BRACKET)
    one_row = _parse(render_grasps_svg(part, _records(), size=300))
    one_col = _parse(render_grasps_svg(part, _records(), size=300, columns=1))
    assert float(one_row.get("width")) == 900 and float(one_col.get("width")) == 300
    assert float(one_col.get("height")) > 2.5 * float(one_row.get("height")) - 200
    assert _texts(_parse(render_grasps_svg(part, [])), "verdict") == ["no grasps"]


def _png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def test_png_has_the_svg_size(tmp_path):
    pytest.importorskip("matplotlib")
    from immobilize.plot import render_png

    part = Polygon(BRACKET)
    root = _parse(render_svg(part, ["v2", "e5:0.5", "e8:0.5"], mu=0.3, region=REGION))
    path = tmp_path / "grasp.png"
    data = render_png(part, ["v2", "e5:0.5", "e8:0.5"], mu=0.3, region=REGION, path=path)
    assert path.read_bytes() == data
    width, height = _png_size(data)
    assert (width, height) == (640, round(float(root.get("viewBox").split()[3])))
    assert _png_size(render_png(part, scale=2)) == (1280, 2 * _png_size(render_png(part))[1])


def test_grid_png(tmp_path):
    pytest.importorskip("matplotlib")
    from immobilize.plot import render_grasps_png

    data = render_grasps_png(Polygon(BRACKET), _records(), columns=2, size=300)
    assert _png_size(data)[0] == 600


def test_write_picture_by_suffix(tmp_path):
    from immobilize.plot import PlotError, write_picture

    part = Polygon(BRACKET)
    write_picture(tmp_path / "a.svg", part, ["e0:0.5"])
    write_picture(tmp_path / "b.svg", part, grasps=_records())
    assert _parse((tmp_path / "a.svg").read_text()).tag == f"{SVG}svg"
    assert 'class="panel"' in (tmp_path / "b.svg").read_text()
    with pytest.raises(PlotError, match=r"\.pdf.*\.svg or \.png"):
        write_picture(tmp_path / "c.pdf", part)
