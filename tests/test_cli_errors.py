"""Every bad input of FORMATS.md "Errors", one test each, through the real command line.

Each case must exit with status 2 and print exactly one non-empty line on standard error,
no traceback, and that line must say where the problem is (file and line:column, vertex
or edge index, finger).
"""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest

L_SHAPE = [[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]]  # v3 concave, v0 convex


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "immobilize.cli", *args],
                          capture_output=True, text=True, timeout=60)


def assert_one_line_error(proc: subprocess.CompletedProcess, *patterns: str) -> str:
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    assert "Traceback" not in proc.stderr and "panicked" not in proc.stderr, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].strip(), proc.stderr
    line = lines[0]
    assert line.startswith("immobilize: error: "), line
    for pattern in patterns:
        assert re.search(pattern, line), (pattern, line)
    return line


def write_part(tmp_path, data, name: str = "part.json") -> str:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return str(path)


@pytest.fixture
def l_part(tmp_path) -> str:
    return write_part(tmp_path, {"type": "polygon", "vertices": L_SHAPE, "units": "mm"})


def edge(i: int) -> str:
    return rf"(\be{i}\b|\bedge {i}\b)"


def vertex(i: int) -> str:
    return rf"(\bv{i}\b|\bvertex {i}\b)"


# -- part files --------------------------------------------------------------------

def test_unreadable_file(tmp_path):
    missing = str(tmp_path / "missing.json")
    assert_one_line_error(run_cli("info", missing), re.escape(missing))


def test_malformed_json_names_line_and_column(tmp_path):
    text = '{\n  "type": "polygon",\n  "vertices": [[0, 0], [1, 0] [1, 1]]\n}\n'
    path = write_part(tmp_path, text)
    line = assert_one_line_error(run_cli("info", path), re.escape(f"{path}:3:31:"))
    assert "JSON" in line


def test_fewer_than_three_vertices(tmp_path):
    path = write_part(tmp_path, {"vertices": [[0, 0], [1, 0]]})
    assert_one_line_error(run_cli("info", path), re.escape(path), r"\b3\b|three")


def test_repeated_vertex(tmp_path):
    # v2 and v5 coincide without being neighbours (a zero-length edge is its own case).
    path = write_part(tmp_path, [[0, 0], [2, 0], [1, 1], [2, 2], [0, 2], [1, 1]])
    assert_one_line_error(run_cli("info", path), re.escape(path), vertex(2), vertex(5))


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity", "1e400"])
def test_non_finite_coordinate(tmp_path, literal):
    path = write_part(tmp_path, f'[[0, 0], [1, {literal}], [1, 1], [0, 1]]')
    assert_one_line_error(run_cli("info", path), re.escape(path), vertex(1))


def test_zero_length_edge(tmp_path):
    path = write_part(tmp_path, [[0, 0], [1, 0], [1, 0], [1, 1], [0, 1]])
    assert_one_line_error(run_cli("info", path), re.escape(path), edge(1))


def test_self_intersecting_edges_names_both(tmp_path):
    path = write_part(tmp_path, [[0, 0], [2, 2], [2, 0], [0, 2]])  # bow tie: e0 crosses e2
    line = assert_one_line_error(run_cli("info", path), re.escape(path))
    assert re.search(edge(0), line) or re.search(r"edges 0 and 2", line), line
    assert re.search(edge(2), line) or re.search(r"edges 0 and 2", line), line


# -- fingers and friction ----------------------------------------------------------

def test_finger_on_missing_edge(l_part):
    assert_one_line_error(run_cli("check", l_part, "--finger", "e9:0.5"), edge(9))


def test_finger_on_missing_vertex(l_part):
    assert_one_line_error(run_cli("check", l_part, "--finger", "v9"), vertex(9))


def test_t_zero(l_part):
    assert_one_line_error(run_cli("check", l_part, "--finger", "e0:0"), edge(0), r"\bt\b")


def test_t_one(l_part):
    assert_one_line_error(run_cli("check", l_part, "--finger", "e0:1"), edge(0), r"\bt\b")


def test_t_beyond_one(l_part):
    assert_one_line_error(run_cli("check", l_part, "--finger", "e2:1.5"), edge(2), r"1\.5")


def test_malformed_finger(l_part):
    assert_one_line_error(run_cli("check", l_part, "--finger", "x3"), "x3", r"e<i>:<t>")


def test_vertex_finger_on_convex_vertex(l_part):
    assert_one_line_error(run_cli("check", l_part, "--finger", "v0"), vertex(0), "convex")


def test_negative_mu(l_part):
    proc = run_cli("check", l_part, "--finger", "e0:0.5", "--mu", "-0.1")
    assert_one_line_error(proc, r"mu = -0\.1", "non-negative")


# -- beyond the FORMATS.md list: same one-line rule ---------------------------------

def test_vertex_not_a_pair(tmp_path):
    path = write_part(tmp_path, {"vertices": [[0, 0], [1, 0], "abc"]})
    assert_one_line_error(run_cli("info", path), re.escape(path), r'vertex 2: expected \[x, y\], got "abc"')


def test_coordinate_not_a_number(tmp_path):
    path = write_part(tmp_path, {"vertices": [[0, 0], [1, "a"], [1, 1]]})
    assert_one_line_error(run_cli("info", path), vertex(1), "not a number")


def test_unknown_part_type(tmp_path):
    path = write_part(tmp_path, {"type": "arcs", "vertices": L_SHAPE})
    assert_one_line_error(run_cli("info", path), re.escape(path), '"arcs"')


def test_contours_with_holes_refused(tmp_path):
    outer = [[0, 0], [10, 0], [10, 10], [0, 10]]
    hole = [[2, 2], [2, 4], [4, 4]]
    path = write_part(tmp_path, [outer, hole])
    assert_one_line_error(run_cli("info", path), re.escape(path), "2 contours", "hole")


def test_plot_unsupported_format(l_part, tmp_path):
    out = str(tmp_path / "grasp.pdf")
    assert_one_line_error(run_cli("plot", l_part, "-o", out), re.escape(out), "svg", "png")


def test_plot_grasps_and_fingers_together(l_part, tmp_path):
    grasps = write_part(tmp_path, "", "grasps.jsonl")
    assert_one_line_error(run_cli("plot", l_part, "--grasps", grasps, "--finger", "v3",
                                  "-o", str(tmp_path / "g.svg")), "plot: ", "--grasps")


@pytest.mark.parametrize("lines, patterns", [
    (['{"kind": "form", "witness": [{"feature": "e0", "t": 0.5}]}', "{oops"],
     [r":2:2: malformed JSON"]),
    (['{"kind": "form", "witness": [{"feature": "e0", "t": 0.5}, {"feature": "e9", "t": 0.5}]}'],
     [r":1: ", edge(9)]),
    (['{"kind": "form", "witness": [{"feature": "v0"}]}'], [r":1: ", vertex(0), "convex"]),
    (['{"witness": [{"feature": "e0", "t": 0.5}], "region": [{"feature": "e7", "t_min": 0.1,'
      ' "t_max": 0.2}]}'], [r":1: ", edge(7)]),
])
def test_plot_bad_grasp_records(l_part, tmp_path, lines, patterns):
    grasps = write_part(tmp_path, "\n".join(lines) + "\n", "grasps.jsonl")
    out = str(tmp_path / "g.svg")
    assert_one_line_error(run_cli("plot", l_part, "--grasps", grasps, "-o", out),
                          re.escape(grasps), *patterns)


def test_plot_missing_grasp_file(l_part, tmp_path):
    missing = str(tmp_path / "missing.jsonl")
    assert_one_line_error(run_cli("plot", l_part, "--grasps", missing,
                                  "-o", str(tmp_path / "g.svg")), re.escape(missing))


def test_report_unwritable_output(l_part, tmp_path):
    out = str(tmp_path / "no-such-dir" / "report.html")
    assert_one_line_error(run_cli("report", l_part, "-o", out), re.escape(out), "cannot write")


def test_report_bad_mu(l_part, tmp_path):
    assert_one_line_error(run_cli("report", l_part, "--mu", "-1", "-o",
                                  str(tmp_path / "r.html")), "mu", "non-negative")


def test_unknown_option(l_part):
    assert_one_line_error(run_cli("check", l_part, "--fnger", "e0:0.5"), "--fnger")


def test_missing_argument():
    assert_one_line_error(run_cli("check"), "PART")


def test_mu_not_a_number(l_part):
    assert_one_line_error(run_cli("check", l_part, "--mu", "lots"), "mu", "lots")
