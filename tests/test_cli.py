"""Happy paths of the command line: info, check, plot, report, --version."""

from __future__ import annotations

import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

import immobilize
from immobilize import Polygon

ROOT = Path(__file__).resolve().parents[1]
BRACKET = str(ROOT / "examples" / "bracket.json")
DEMO_GRASP = ["v2", "e5:0.5", "e8:0.5"]  # the grasp `make demo` shows
FORMATS_KEYS = {"form_closure", "second_order", "margin"}


def run_cli(*args: str) -> subprocess.CompletedProcess:
    proc = subprocess.run([sys.executable, "-m", "immobilize.cli", *args],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    return proc


def finger_args(fingers):
    return [arg for f in fingers for arg in ("--finger", f)]


def test_version():
    assert run_cli("--version").stdout.strip() == f"immobilize {immobilize.__version__}"


def test_info_text():
    out = run_cli("info", BRACKET).stdout
    assert "10 vertices" in out and "counter-clockwise" in out
    assert "concave vertices: v2, v6, v7" in out
    assert all(f"e{i} " in out for i in range(10))


def test_info_json_matches_api():
    data = json.loads(run_cli("info", BRACKET, "--json").stdout)
    assert data == json.loads(json.dumps(Polygon.from_file(BRACKET).info()))
    assert data["n_vertices"] == data["n_edges"] == 10
    assert data["orientation"] == "ccw" and data["rectilinear"] is False
    assert data["bbox"] == [0, 0, 64, 48]
    assert data["concave_vertices"] == ["v2", "v6", "v7"]
    assert data["units"] == "mm"
    assert data["edges"][0] == {"index": 0, "feature": "e0", "from": [0, 0], "to": [26, 0],
                                "length": 26}


def test_demo_grasp_is_form_closure():
    data = json.loads(run_cli("check", BRACKET, *finger_args(DEMO_GRASP), "--json").stdout)
    assert data["form_closure"] is True and data["second_order"] is True
    assert data["margin"] > 0


def test_check_json_without_mu_has_no_force_closure():
    data = json.loads(run_cli("check", BRACKET, *finger_args(DEMO_GRASP), "--json").stdout)
    assert FORMATS_KEYS <= set(data)
    assert "force_closure" not in data and "force_certificate" not in data
    assert list(data)[:3] == ["form_closure", "second_order", "margin"]


def test_check_json_with_mu_has_force_closure():
    proc = run_cli("check", BRACKET, *finger_args(DEMO_GRASP), "--mu", "0.3", "--json")
    data = json.loads(proc.stdout)
    assert FORMATS_KEYS | {"force_closure"} <= set(data)
    assert list(data)[:4] == ["form_closure", "force_closure", "second_order", "margin"]
    assert isinstance(data["force_closure"], bool)
    assert proc.stdout.count("\n") == 1  # one JSON object on one line


def test_check_json_negative_verdict_has_null_margin_and_certificate():
    data = json.loads(run_cli("check", BRACKET, "--finger", "e0:0.5", "--json").stdout)
    assert data["form_closure"] is False and data["margin"] is None
    cert = data["form_certificate"]
    assert len(cert["wrench"]) == 3 and len(cert["exact"]) == 3


@pytest.mark.parametrize("fingers, mu", [
    (DEMO_GRASP, None),
    (DEMO_GRASP, "0.3"),
    (["e0:1/3", "e4:0.5", "e7:0.25", "e9:2/3"], None),
    (["e0:0.5", "e5:0.5"], "0.5"),
    (["v6", "v7", "e9:0.5"], "1/10"),
])
def test_check_json_agrees_with_api(fingers, mu):
    data = json.loads(run_cli("check", BRACKET, *finger_args(fingers),
                              *(["--mu", mu] if mu else []), "--json").stdout)
    expected = Polygon.from_file(BRACKET).check(fingers, mu=mu).to_dict()
    assert data == json.loads(json.dumps(expected))


def test_check_text():
    out = run_cli("check", BRACKET, *finger_args(DEMO_GRASP), "--mu", "0.3").stdout
    assert "form closure:  yes" in out and "force closure:" in out and "second order:" in out


def test_check_text_negative_verdict_shows_certificate():
    out = run_cli("check", BRACKET, "--finger", "e0:0.5").stdout
    assert "form closure:  no" in out and "cannot resist" in out


def test_plot_writes_svg(tmp_path):
    out = tmp_path / "bracket.svg"
    proc = run_cli("plot", BRACKET, *finger_args(DEMO_GRASP), "--mu", "0.3", "-o", str(out))
    assert str(out) in proc.stdout
    root = ET.parse(out).getroot()
    circles = [e for e in root.iter() if e.tag.endswith("circle")]
    assert len(circles) == len(DEMO_GRASP)


def test_plot_without_fingers(tmp_path):
    out = tmp_path / "part.svg"
    run_cli("plot", BRACKET, "-o", str(out))
    ET.parse(out)


def test_plot_writes_png(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "bracket.png"
    run_cli("plot", BRACKET, *finger_args(DEMO_GRASP), "--mu", "0.3", "-o", str(out))
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("suffix", [".svg", ".png"])
def test_plot_grasps_from_enumerate(tmp_path, suffix):
    if suffix == ".png":
        pytest.importorskip("matplotlib")
    grasps = tmp_path / "grasps.jsonl"
    # What `immobilize enumerate --kind force --mu 0.3 -o grasps.jsonl` writes.
    Polygon.from_file(BRACKET).write_grasps(grasps, kind="force", mu=0.3)
    out = tmp_path / f"grasps{suffix}"
    proc = run_cli("plot", BRACKET, "--grasps", str(grasps), "--top", "4", "--columns", "2",
                   "-o", str(out))
    assert str(out) in proc.stdout
    if suffix == ".svg":
        root = ET.parse(out).getroot()
        panels = [g for g in root.iter() if g.tag.endswith("}g") and g.get("class") == "panel"]
        assert len(panels) == 4 and float(root.get("width")) == 2 * 360
        cones = [e for e in root.iter() if e.get("class") == "cone-edge"]
        assert cones  # force records draw their friction cones
    else:
        assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_report_writes_html(tmp_path):
    out = tmp_path / "report.html"
    proc = run_cli("report", BRACKET, "--mu", "0.3", "-o", str(out))
    assert proc.stdout.strip() == (f"wrote {out} (123 of 123 form, 44 of 44 force, 27 of 27 "
                                   "second-order grasps in the table)")
    page = out.read_text()
    assert page.startswith("<!DOCTYPE html>") and 'id="grasp-data"' in page


def test_a_reader_that_stops_early_ends_the_run_quietly(tmp_path):
    """`immobilize enumerate PART | head -1`: the closed pipe stops the engine's writing
    thread, and the tool exits 0 without a traceback."""
    w = 2 * 40 - 1
    v = [[0, 0], [w, 0], [w, 3]]
    for k in range(39):
        x = w - 2 * k - 1
        v += [[x, 3], [x, 1], [x - 1, 1], [x - 1, 3]]
    part = tmp_path / "comb.json"
    part.write_text(json.dumps({"vertices": v + [[0, 3]]}))
    proc = subprocess.Popen([sys.executable, "-m", "immobilize.cli", "enumerate", str(part), "--kind", "form"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    first = proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read()
    assert proc.wait(timeout=120) == 0, err
    assert json.loads(first)["kind"] == "form"
    assert b"Traceback" not in err
