"""Decimal input means what it says (issue 20): a coordinate a part file writes as a
decimal is that decimal, not its nearest double.

The engine decides a part read from decimals with at most k digits after the point as
the part times 10^k (integers, exact as doubles): every decision is then the decimal
part's. Checked against the integer part itself (``Polygon(ints)``, an independent way
to the same exact part) for every reader, with lengths scaled back by 10^k, wrenches and
certificates exact in the file's unit, and the issue's parallelogram, whose
rounding-only grasps disappear.
"""

from __future__ import annotations

from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest

from immobilize import Polygon
from immobilize.io import read_part
from test_trust import _fingers, parallelogram, scaled_integers, symmetric_polygon

RECT = parallelogram(0.5, 40, 20, 4)  # the issue's example, as decimals


def _write(tmp_path, dec, fmt: str):
    text = {str(x) for p in dec for x in p}
    assert all("E" not in t for t in text)
    if fmt == "json":
        path = tmp_path / "p.json"
        path.write_text('{"type": "polygon", "vertices": [' +
                        ", ".join(f"[{x}, {y}]" for x, y in dec) + '], "units": "mm"}')
    elif fmt == "csv":
        path = tmp_path / "p.csv"
        path.write_text("x,y\n" + "".join(f"{x},{y}\n" for x, y in dec))
    elif fmt == "wkt":
        path = tmp_path / "p.wkt"
        ring = list(dec) + [dec[0]]
        path.write_text("POLYGON ((" + ", ".join(f"{x} {y}" for x, y in ring) + "))")
    elif fmt == "geojson":
        path = tmp_path / "p.geojson"
        ring = list(dec) + [dec[0]]
        path.write_text('{"type": "Polygon", "coordinates": [[' +
                        ", ".join(f"[{x}, {y}]" for x, y in ring) + "]]}")
    else:
        path = tmp_path / "p.svg"
        pts = " ".join(f"{x},{y}" for x, y in dec)
        path.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="100mm" '
                        f'viewBox="0 0 100 100"><polygon points="{pts}"/></svg>')
    return path


#: SVG is read with y pointing up (a mirror image): tested on its own below.
FORMATS = ["json", "csv", "wkt", "geojson"]


def test_the_issues_parallelogram_is_exact_and_loses_its_rounding_only_grasps(tmp_path):
    part = read_part(_write(tmp_path, RECT, "json"))
    assert part.decimals == 4
    assert part.vertices.tolist() == [[float(x), float(y)] for x, y in RECT]
    combos = {tuple(Polygon.feature_names(r)) for r in part.enumerate("form")}
    assert ("e0", "e0", "e1", "e2") not in combos and ("e1", "e1", "e2", "e3") not in combos
    assert ("e0", "e1", "e2", "e3") in combos
    # As doubles they are there (tests/test_trust.py: with a quality of about 0).
    doubles = Polygon([[float(x), float(y)] for x, y in RECT])
    assert doubles.decimals == 0
    assert ("e0", "e0", "e1", "e2") in {tuple(Polygon.feature_names(r)) for r in doubles.enumerate("form")}


CASES = {
    "rect": (RECT, 4),
    "hexagon": (symmetric_polygon(3, 0.37, 4), 4),
    "octagon": (symmetric_polygon(4, 0.11, 3, centre=(-7.1, 2.9), r=4.0), 3),
    "notched": ([[Decimal(a), Decimal(b)] for a, b in
                 [("0", "0"), ("3.25", "0"), ("3.25", "1.5"), ("1.125", "1.5"), ("1.125", "2.75"),
                  ("0", "2.75")]], 3),
}


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("name", list(CASES))
def test_every_reader_decides_the_decimal_part(tmp_path, name, fmt):
    dec, digits = CASES[name]
    part = read_part(_write(tmp_path, dec, fmt))
    ints = Polygon(scaled_integers(dec, digits))
    assert 0 < part.decimals <= digits
    k = 10 ** part.decimals
    scaled = Polygon([[float(Fraction(str(x)) * k), float(Fraction(str(y)) * k)] for x, y in dec])
    # Same decisions: the same combinations with the same witnesses and qualities.
    a, b = part.enumerate("form"), scaled.enumerate("form")
    assert [Polygon.feature_names(r) for r in a] == [Polygon.feature_names(r) for r in b]
    assert np.array_equal(a["t"], b["t"], equal_nan=True)
    assert np.array_equal(a["quality"], b["quality"])
    assert part.count("force", mu="1/2") == scaled.count("force", mu="1/2")
    assert part.count("second-order") == scaled.count("second-order")
    # Lengths in the file's unit: the integer part's, divided by 10^k once.
    for row in a[:10]:
        fingers = _fingers(row)
        m, n = part.check(fingers), scaled.check(fingers)
        assert m.form_closure == n.form_closure
        assert m.margin == n.margin / k
        r, s = part.region(Polygon.feature_names(row)), scaled.region(Polygon.feature_names(row))
        assert r["margin"] == s["margin"] / k
    assert ints.count() == part.count()


def test_wrenches_and_certificates_are_exact_in_the_files_unit(tmp_path):
    part = read_part(_write(tmp_path, RECT, "json"))
    V = [(Fraction(str(x)), Fraction(str(y))) for x, y in RECT]
    fingers = ["e0:1/3", "e1:0.25", "e2:1/2"]
    got = part.wrenches(fingers)
    # The inward normal (-dy, dx) of a counter-clockwise part, and its torque about the
    # origin, from the exact decimals.
    for (fx, fy, tau), f in zip(got, fingers):
        e, t = f.split(":")
        i = int(e[1:])
        t = Fraction(t)
        (ax, ay), (bx, by) = V[i], V[(i + 1) % 4]
        n = (-(by - ay), bx - ax)
        p = (ax + t * (bx - ax), ay + t * (by - ay))
        want = (n[0], n[1], p[0] * n[1] - p[1] * n[0])
        # Positive multiples of one another (the wrench's scale carries no meaning).
        w = (Fraction(fx), Fraction(fy), Fraction(tau))
        ratio = w[0] / want[0] if want[0] else w[1] / want[1]
        assert ratio > 0 and all(w[j] == ratio * want[j] for j in range(3)), (f, w, want)
    # Not in form closure (three fingers): the certificate resists no wrench exactly.
    res = part.check(fingers)
    cert = [Fraction(c) for c in res.form_certificate["exact"]]
    for fx, fy, tau in got:
        assert cert[0] * Fraction(fx) + cert[1] * Fraction(fy) + cert[2] * Fraction(tau) >= 0


def test_decimals_too_long_for_exact_doubles_fall_back_to_the_nearest_doubles(tmp_path):
    dec = [[Decimal("0"), Decimal("0")], [Decimal("1.00000000000000000001"), Decimal("0")],
           [Decimal("0"), Decimal("1")]]
    part = Polygon(dec)
    assert part.decimals == 0
    assert part.vertices.tolist() == [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]
    # Floats beside decimals: the doubles decide.
    assert Polygon([[Decimal("0.1"), 0.2], [1, 0], [0, 1]]).decimals == 0
    assert Polygon([[Decimal("0.5"), 0], [1, 0], [0, 1]]).decimals == 1


def test_json_errors_still_echo_the_value(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text('{"vertices": [[0.5, 0.25], [1.5], [0, 1]]}')
    with pytest.raises(Exception) as err:
        read_part(path)
    assert "[1.5]" in str(err.value)
    path.write_text('{"vertices": [[0, 0], [1e400, 0], [0, 1]]}')
    with pytest.raises(Exception) as err:
        read_part(path)
    assert "vertex v1 has a non-finite coordinate" in str(err.value)


def test_an_svg_polygon_is_read_as_its_decimals(tmp_path):
    part = read_part(_write(tmp_path, RECT, "svg"))
    assert part.decimals == 4
    # The mirror image (y up) of the decimal parallelogram: no rounding-only grasps.
    combos = {tuple(Polygon.feature_names(r)) for r in part.enumerate("form")}
    assert all(len(set(c)) == 4 for c in combos), combos
