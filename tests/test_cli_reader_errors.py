"""Reader errors on the command line: exit status 2, one line on stderr, no traceback.

A few cases run the real command line in a subprocess, as tests/test_cli_errors.py does;
the rest call ``immobilize.cli.main`` in-process (the same code path after argument
parsing, without an interpreter start per case) to keep the suite fast.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys

import ezdxf
import pytest

from immobilize.cli import main

SQUARE = [[0, 0], [4, 0], [4, 4], [0, 4]]
SVG = '<svg xmlns="http://www.w3.org/2000/svg" width="40mm" viewBox="0 0 40 40">{}</svg>'


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "immobilize.cli", *args],
                          capture_output=True, text=True, timeout=60)


def check_line(returncode: int, stderr: str, *patterns: str) -> str:
    assert returncode == 2, (returncode, stderr)
    assert "Traceback" not in stderr and "panicked" not in stderr, stderr
    lines = stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("immobilize: error: "), stderr
    for pattern in patterns:
        assert re.search(pattern, lines[0]), (pattern, lines[0])
    return lines[0]


def in_process(capsys, *args: str, patterns=()) -> str:
    status = main(list(args))
    captured = capsys.readouterr()
    return check_line(status, captured.err, *patterns)


def write(tmp_path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def dxf(tmp_path, name: str, build) -> str:
    doc = ezdxf.new("R2010", units=4)
    build(doc.modelspace())
    path = tmp_path / name
    doc.saveas(path)
    return str(path)


# -- through a real subprocess -------------------------------------------------------

def test_svg_curve_without_flatten_subprocess(tmp_path):
    path = write(tmp_path, "c.svg", SVG.format('<path id="cam" d="M0 0 H10 Q 12 5 10 10 H0 Z"/>'))
    proc = run_cli("info", path)
    check_line(proc.returncode, proc.stderr, re.escape(path), r'<path id="cam">',
               r"segment 3, Q \(quadratic", "--flatten TOL")
    ok = run_cli("info", path, "--flatten", "0.05")
    assert ok.returncode == 0 and "vertices" in ok.stdout, ok.stderr


def test_dxf_holes_subprocess(tmp_path):
    path = dxf(tmp_path, "h.dxf", lambda msp: (
        msp.add_lwpolyline([(0, 0), (10, 0), (10, 10), (0, 10)], close=True),
        msp.add_circle((5, 5), 2)))
    proc = run_cli("enumerate", path, "--count", "--flatten", "0.1")
    check_line(proc.returncode, proc.stderr, re.escape(path), r"LWPOLYLINE \(handle \w+\) has 1 "
               r"inner loop \(CIRCLE \(handle \w+\)\)", "holes are not supported yet")


def test_bad_flatten_value_subprocess(tmp_path):
    path = write(tmp_path, "s.svg", SVG.format('<rect width="4" height="4"/>'))
    proc = run_cli("check", path, "--flatten", "-0.5", "--finger", "e0:0.5")
    check_line(proc.returncode, proc.stderr, r"check: .*--flatten", "positive")


# -- in-process --------------------------------------------------------------------

@pytest.mark.parametrize("command", [
    ["info"], ["check", "--finger", "e0:0.5"], ["enumerate", "--count"],
])
def test_every_part_command_reports_reader_errors(tmp_path, capsys, command):
    path = write(tmp_path, "o.svg", SVG.format('<circle id="disc" cx="5" cy="5" r="5"/>'))
    in_process(capsys, command[0], path, *command[1:],
               patterns=(re.escape(path), r'<circle id="disc"> is curved', "--flatten"))


def test_plot_reports_reader_errors(tmp_path, capsys):
    path = write(tmp_path, "o.svg", SVG.format('<ellipse cx="5" cy="5" rx="5" ry="2"/>'))
    out = str(tmp_path / "o-plot.svg")
    in_process(capsys, "plot", path, "-o", out, patterns=(r"<ellipse> #1 is curved",))
    assert main(["plot", path, "-o", out, "--flatten", "0.05"]) == 0
    capsys.readouterr()


@pytest.mark.parametrize("name, text, patterns", [
    ("two.svg", SVG.format('<rect width="4" height="4"/><rect x="10" width="4" height="4"/>'),
     (r"2 separate outlines", r"--contour K")),
    ("bad.svg", "<svg xmlns='http://www.w3.org/2000/svg'><polygon points='0,0 1,0'>",
     (r"bad\.svg:1:\d+: malformed XML",)),
    ("open.svg", SVG.format('<polyline id="edge" points="0,0 4,0 4,4"/>'),
     (r'<polyline id="edge"> is open', "not closed")),
    ("bow.svg", SVG.format('<polygon id="bow" points="0,0 2,2 2,0 0,2"/>'),
     (r'<polygon id="bow">: ', r"\be0\b|\bedge 0\b")),
    ("hole.wkt", "POLYGON ((0 0, 10 0, 10 10, 0 10, 0 0), (2 2, 2 4, 4 4, 2 2))",
     (r"hole\.wkt: POLYGON has 1 inner ring", "holes are not supported yet")),
    ("line.geojson", json.dumps({"type": "Feature", "geometry": {"type": "LineString",
                                                                 "coordinates": SQUARE}}),
     (r"line\.geojson: the Feature\.geometry: LineString is not a polygon",)),
    ("bad.csv", "x,y\n0,0\n4,four\n4,4\n", (r"bad\.csv:3: y = 'four' is not a number",)),
    ("part.stl", "solid part\nendsolid\n", (r"part\.stl: unknown part format '\.stl'",)),
    ("missing.dxf", None, (r"missing\.dxf: cannot read file",)),
    ("garbage.dxf", "not a drawing\n", (r"garbage\.dxf: not a DXF file",)),
])
def test_reader_errors(tmp_path, capsys, name, text, patterns):
    path = write(tmp_path, name, text) if text is not None else str(tmp_path / name)
    in_process(capsys, "info", path, patterns=patterns)


def test_dxf_bulge_and_unsupported_entity(tmp_path, capsys):
    bulged = dxf(tmp_path, "b.dxf", lambda msp: msp.add_lwpolyline(
        [(0, 0, 0), (4, 0, 0.5), (4, 4, 0), (0, 4, 0)], format="xyb", close=True))
    in_process(capsys, "info", bulged, patterns=(
        r"LWPOLYLINE \(handle \w+\): segment 1 \(from vertex 1\) has bulge 0\.5, an arc",
        "--flatten TOL"))
    assert main(["info", bulged, "--flatten", "0.01"]) == 0
    capsys.readouterr()
    solid = dxf(tmp_path, "s.dxf", lambda msp: (
        msp.add_lwpolyline(SQUARE, close=True), msp.add_solid([(0, 0), (1, 0), (0, 1)])))
    in_process(capsys, "info", solid, patterns=(r"SOLID \(handle \w+\): SOLID entities are "
                                                "not supported",))


def test_contour_option(tmp_path, capsys):
    path = write(tmp_path, "two.svg", SVG.format(
        '<rect width="4" height="4"/><rect x="10" width="2" height="4"/>'))
    assert main(["info", path, "--contour", "1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["bbox"] == [10, -4, 12, 0]
    in_process(capsys, "info", path, "--contour", "5",
               patterns=(r"contour 5: the file has 2 outlines",))
    in_process(capsys, "info", path, "--contour", "-1", patterns=(r"--contour",))
