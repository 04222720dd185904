"""report.html in headless Chromium (Debian's chromium package; `make test` installs it).

Chromium loads the page from a file, runs its script and prints the resulting DOM
(--dump-dom); the checks read the drawing (inline SVG with the part's outline) and the
table the script built (rows > 0, sorted and filtered as the address asks). A screenshot
(--screenshot) must be a picture of the page, not a blank one. Each run keeps Chromium's
profile and home directory inside the test's tmp directory.

Without Chromium the tests skip locally, with the reason; in CI (CI=true) they fail.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import pytest

from immobilize import Polygon
from immobilize.report import write_report

ROOT = Path(__file__).resolve().parents[1]
BRACKET = ROOT / "examples" / "bracket.json"
WINDOW = (1200, 1500)


def _chromium() -> str:
    found = shutil.which("chromium") or ("/usr/bin/chromium" if os.access(
        "/usr/bin/chromium", os.X_OK) else None)
    if found:
        return found
    reason = ("Chromium is not installed: `make test` installs Debian's chromium "
              "(apt-get install --no-install-recommends chromium)")
    if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
        pytest.fail(f"{reason}; CI must run the browser test")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The report of the bracket with friction, and a Chromium runner."""
    chromium = _chromium()
    base = tmp_path_factory.mktemp("browser")
    report = base / "report.html"
    summary = write_report(Polygon.from_file(BRACKET), report, mu=0.3, title="bracket.json")
    home = base / "home"
    home.mkdir()
    env = {**os.environ, "HOME": str(home), "XDG_CONFIG_HOME": str(home / ".config"),
           "XDG_CACHE_HOME": str(home / ".cache")}

    def run(*args: str, fragment: str = "") -> subprocess.CompletedProcess:
        cmd = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
               "--disable-extensions", "--disable-dev-shm-usage", "--hide-scrollbars",
               f"--user-data-dir={base / 'profile'}", *args, report.as_uri() + fragment]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=90, env=env)
        assert proc.returncode == 0, proc.stderr[-2000:]
        return proc

    return run, summary, base


class _Dom(HTMLParser):
    """What the checks need from the dumped DOM."""

    def __init__(self, text: str):
        super().__init__(convert_charrefs=True)
        self.body: dict = {}
        self.svgs = 0
        self.part_outlines: list[str] = []
        self.rows: list[list[str]] = []
        self.status = ""
        self._in = {"grasps": False, "tbody": False, "td": False, "status": False}
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "body":
            self.body = a
        elif tag == "svg":
            self.svgs += 1
        elif tag == "polygon" and a.get("class") == "part":
            self.part_outlines.append(a.get("points", ""))
        elif tag == "table" and a.get("id") == "grasp-table":
            self._in["grasps"] = True
        elif tag == "tbody" and self._in["grasps"]:
            self._in["tbody"] = True
        elif tag == "tr" and self._in["tbody"]:
            self.rows.append([])
        elif tag == "td" and self._in["tbody"]:
            self._in["td"] = True
            self.rows[-1].append("")
        elif a.get("id") == "grasp-status":
            self._in["status"] = True

    def handle_endtag(self, tag):
        if tag == "table":
            self._in["grasps"] = self._in["tbody"] = False
        elif tag == "td":
            self._in["td"] = False
        elif tag == "span":
            self._in["status"] = False

    def handle_data(self, data):
        if self._in["td"]:
            self.rows[-1][-1] += data
        elif self._in["status"]:
            self.status += data


def test_drawing_and_table_are_present(site):
    run, summary, _ = site
    dom = _Dom(run("--dump-dom").stdout)
    embedded = summary["rows"]["form"] + summary["rows"]["force"] + summary["rows"]["second-order"]
    assert dom.body.get("data-table-ready") == str(embedded)      # the script ran to its end
    # The part, the best form-closure and the best force-closure grasps.
    assert dom.svgs >= 3
    assert dom.part_outlines and all(len(p.split()) == 10 for p in dom.part_outlines)
    # The first page of the table: 100 rows of seven cells, features and witness filled in.
    assert len(dom.rows) == 100 and all(len(r) == 7 for r in dom.rows)
    assert all(r[0] in ("form", "force") and r[3] and r[4] for r in dom.rows)
    assert dom.status.startswith(f"rows 1\u2013100 of {embedded}")


def test_table_follows_the_address(site):
    run, _, _ = site
    dom = _Dom(run("--dump-dom", fragment="#q=v2%201v%2B2e&kind=form&sort=margin&desc=1").stdout)
    part = Polygon.from_file(BRACKET)
    expected = sum(1 for r in part.enumerate("form")
                   if "v2" in Polygon.feature_names(r) and r["fingers"] == 3
                   and sum(r["is_vertex"][:3]) == 1 and len(set(Polygon.feature_names(r))) == 3)
    assert 0 < len(dom.rows) == expected
    assert all(r[0] == "form" and r[2] == "1v+2e" and "v2" in r[3].split() for r in dom.rows)
    margins = [float(r[5]) for r in dom.rows]
    assert margins == sorted(margins, reverse=True)
    assert f"of {expected} (filtered from" in dom.status


def test_screenshot_shows_the_page(site):
    run, _, base = site
    shot = base / "report.png"
    run(f"--screenshot={shot}", f"--window-size={WINDOW[0]},{WINDOW[1]}")
    data = shot.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    size = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert size == WINDOW
    image = pytest.importorskip("PIL.Image").open(shot).convert("RGB")
    colours = image.getcolors(maxcolors=1 << 20)
    # A blank or error page has a handful of colours; the drawing and text have many.
    assert colours is not None and len(colours) > 200
