"""The HTML report, read as text: self-contained, the counts of Polygon.count, every grasp
(up to the cap) in the embedded table, the best grasps by margin drawn, deterministic.
tests/test_report_browser.py opens it in Chromium."""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser

import pytest

from immobilize import Polygon
from immobilize.records import combination_type, records_from_array
from immobilize.report import MAX_ROWS, render_report, write_report

BRACKET = [[0, 0], [26, 0], [32, 6], [38, 0], [64, 0],
           [64, 14], [28, 14], [20, 22], [20, 48], [0, 48]]


class _Page(HTMLParser):
    """Tags with their attributes, and the text of each <script>."""

    def __init__(self, page: str):
        super().__init__(convert_charrefs=True)
        self.tags: list[tuple[str, dict]] = []
        self.scripts: list[tuple[dict, str]] = []
        self._script: dict | None = None
        self.feed(page)

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))
        if tag == "script":
            self._script = dict(attrs)

    def handle_data(self, data):
        if self._script is not None:
            self.scripts.append((self._script, data))
            self._script = None


def _data(page: str) -> dict:
    [text] = [t for a, t in _Page(page).scripts if a.get("id") == "grasp-data"]
    return json.loads(text)


@pytest.fixture(scope="module")
def part():
    return Polygon(BRACKET, units="mm")


@pytest.fixture(scope="module")
def page(part):
    return render_report(part, mu=0.3, title="bracket.json")


def test_self_contained(page):
    parsed = _Page(page)
    tags = [t for t, _ in parsed.tags]
    assert "link" not in tags and "iframe" not in tags and "img" not in tags
    for tag, attrs in parsed.tags:
        assert "src" not in attrs, tag
        assert not attrs.get("href", "#").split("#")[0], (tag, attrs)
    assert not re.search(r"url\((?!#)|@import|https?://(?!www\.w3\.org/2000/svg)", page)
    assert tags.count("svg") == 4   # the part, the best form, force and second-order grasps


def test_counts_table_is_polygon_count(part, page):
    expected = {**part.count("form"), **part.count("force", mu=0.3), **part.count("second-order")}
    cells = re.findall(r'<tr><td>([\w-]+)</td><td><code>([^<]+)</code></td><td class="n">([\d,]+)',
                       page)
    got: dict = {}
    for kind, name, n in cells:
        got.setdefault(kind, {})[name] = int(n.replace(",", ""))
    assert got == expected


def test_every_grasp_in_the_table(part, page):
    data = _data(page)
    rows = data["rows"]
    assert data["columns"] == ["kind", "#", "type", "features", "witness", "margin", "quality"]
    form = [r for r in rows if r[0] == "form"]
    force = [r for r in rows if r[0] == "force"]
    second = [r for r in rows if r[0] == "second-order"]
    assert len(form) == len(part.enumerate("form")) and len(force) == len(
        part.enumerate("force", mu=0.3)) and len(second) == len(part.enumerate("second-order"))
    assert [r[1] for r in form] == list(range(1, len(form) + 1))
    assert all(r[2] == combination_type(r[3].split()) for r in rows)
    assert {r[2] for r in form} == set(part.count("form")["form"])
    assert all(r[5] is not None and r[5] > 0 for r in form)     # form witnesses have margins
    assert all(r[5] is None for r in force)
    # The margin is Polygon.check's on the (unrounded) witness.
    witness = records_from_array(part.enumerate("form")[:1])[0].witness
    assert form[0][5] == pytest.approx(part.check(witness).margin, rel=1e-5)
    # The quality is the row's (4 digits), positive for every form witness.
    assert form[0][6] == pytest.approx(float(part.enumerate("form")["quality"][0]), rel=1e-3)
    assert all(r[6] is not None and r[6] >= 0 for r in rows)
    assert "cap" not in page.split('id="grasps"')[1].split("<table")[0]


def test_best_form_grasps_are_the_most_robust(page, part):
    best = page.split('id="best"')[1].split('id="grasps"')[0]
    drawn = [int(n) for n in re.findall(r'class="title"[^>]*>#(\d+)  form', best)]
    assert drawn == [1, 2, 3, 4, 5, 6]
    # the six of the ranked enumeration, each drawn with its region's bands
    ranked = part.enumerate("form", top=6)
    form = best.split('id="best-form-arrow"')[1].split('id="best-force-arrow"')[0]
    for row in ranked:
        names = Polygon.feature_names(row)
        label = " ".join(n if n[0] == "v" else f"{n}:{float(row['t'][j]):.3g}"
                         for j, n in enumerate(names))
        assert label in form, label
    assert form.count('class="region"') >= sum(
        sum(1 for n in Polygon.feature_names(r) if n[0] == "e") for r in ranked)
    # the best is at least as robust as any witness in the table
    margins = [r[5] for r in _data(page)["rows"] if r[0] == "form"]
    assert float(ranked["margin"][0]) >= max(margins) * (1 - 1e-9)
    force = [int(n) for n in re.findall(r'class="title"[^>]*>#(\d+)  force', best)]
    assert len(force) == 6


def test_cap_is_said(part, tmp_path):
    path = tmp_path / "report.html"
    summary = write_report(part, path, max_rows=10, best=2)
    so = part.count("second-order")
    assert summary == {"counts": {**part.count("form"), **so},
                       "rows": {"form": 10, "second-order": 10},
                       "total": {"form": 123, "second-order": sum(so["second-order"].values())}}
    page = path.read_text(encoding="utf-8")
    assert len(_data(page)["rows"]) == 20   # ten per kind
    assert "The table holds the first 10 of 123 form-closure combinations" in page
    assert MAX_ROWS == 20_000


def test_no_friction_no_force(part):
    page = render_report(part)
    assert {r[0] for r in _data(page)["rows"]} == {"form", "second-order"}
    assert "<option>force</option>" not in page


def test_deterministic_and_escaped(part):
    title = "a </script><b>&"
    first = render_report(part, title=title, max_rows=5)
    assert first == render_report(part, title=title, max_rows=5)
    assert "</script><b>" not in first and "a &lt;/script&gt;&lt;b&gt;&amp;" in first


def test_kind_without_grasps():
    # Three frictionless fingers never hold a triangle: no force closure at mu = 0.
    triangle = Polygon([[0, 0], [4, 0], [0, 3]])
    page = render_report(triangle, mu=0)
    # (its three edges hold it to second order)
    assert {r[0] for r in _data(page)["rows"]} == {"form", "second-order"}
    assert "No force closure combination." in page
    assert "None drawn" in render_report(triangle, max_rows=0)
