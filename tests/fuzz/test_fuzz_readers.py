"""Fuzz the part readers (issue 27): a valid part in each format, mutated at random
(flipped bytes, truncation, duplicated, removed and swapped lines, numbers replaced by
1e309, NaN, -0 or thousands of digits, nested elements, unicode and control characters,
empty files), read through :func:`immobilize.io.read_part`. Each read returns a Polygon
or raises an ImmobilizeError (a PartFileError naming the file), in one line, quickly.
"""

from __future__ import annotations

import io
import json
import re
import sys
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import ezdxf
import pytest
from hypothesis import given
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fuzz_common import BRACKET, FUZZ, contract  # noqa: E402

from immobilize import Polygon  # noqa: E402
from immobilize.errors import ImmobilizeError  # noqa: E402
from immobilize.io import read_part  # noqa: E402

SVG_NS = "http://www.w3.org/2000/svg"


# -- valid files, one per format ---------------------------------------------------------

def _ring(vertices, close: bool):
    return list(vertices) + (list(vertices[:1]) if close else [])


def render_json(vertices, variant: int) -> str:
    data = {"type": "polygon", "vertices": vertices}
    if variant % 2:
        data["units"] = "mm"
    return json.dumps(data, indent=2 if variant % 3 else None)


def render_geojson(vertices, variant: int) -> str:
    geometry = {"type": "Polygon", "coordinates": [_ring(vertices, variant % 2 == 0)]}
    if variant % 3 == 1:
        return json.dumps({"type": "Feature", "properties": {"units": "mm"}, "geometry": geometry})
    if variant % 3 == 2:
        return json.dumps({"type": "FeatureCollection", "features": [
            {"type": "Feature", "properties": None, "geometry": geometry}]})
    return json.dumps(geometry)


def render_wkt(vertices, variant: int) -> str:
    ring = ", ".join(f"{x} {y}" for x, y in _ring(vertices, True))
    return f"MULTIPOLYGON ((({ring})))\n" if variant % 2 else f"POLYGON (({ring}))\n"


def render_csv(vertices, variant: int) -> str:
    head = "# bracket\n# units: mm\nx,y\n" if variant % 2 else ""
    return head + "".join(f"{x},{y}\n" for x, y in _ring(vertices, variant % 3 == 0))


def render_svg(vertices, variant: int) -> str:
    root = ET.Element(f"{{{SVG_NS}}}svg", width="64mm", height="48mm", viewBox="0 -48 64 48")
    parent = ET.SubElement(root, f"{{{SVG_NS}}}g", transform="translate(1 -1)") if variant % 2 else root
    flipped = [(x, -y) for x, y in vertices]
    if variant % 3 == 0:
        ET.SubElement(parent, f"{{{SVG_NS}}}polygon", id="part",
                      points=" ".join(f"{x},{y}" for x, y in flipped))
    elif variant % 3 == 1:
        d = "M " + " L ".join(f"{x} {y}" for x, y in flipped) + " Z"
        ET.SubElement(parent, f"{{{SVG_NS}}}path", id="part", d=d)
    else:
        # A curved side: an error without flatten, chords with it.
        (x0, y0), (x1, y1) = flipped[0], flipped[1]
        d = (f"M {x0} {y0} Q {(x0 + x1) / 2} {(y0 + y1) / 2 + 3} {x1} {y1} L "
             + " L ".join(f"{x} {y}" for x, y in flipped[2:]) + " Z")
        ET.SubElement(parent, f"{{{SVG_NS}}}path", id="part", d=d)
    return ET.tostring(root, encoding="unicode")


def render_dxf(vertices, variant: int) -> str:
    doc = ezdxf.new("R12" if variant % 3 == 2 else "R2010", units=4)
    msp = doc.modelspace()
    if variant % 3 == 0:
        msp.add_lwpolyline(vertices, close=True)
    elif variant % 3 == 1:
        for a, b in zip(vertices, vertices[1:] + vertices[:1]):
            msp.add_line(a, b)
    else:
        msp.add_polyline2d(vertices, close=True)
    if variant % 2:
        msp.add_arc((100, 100), 5, 0, 90)       # a curve: an error without flatten
    stream = io.StringIO()
    doc.write(stream)
    return stream.getvalue()


RENDER = {".json": render_json, ".geojson": render_geojson, ".wkt": render_wkt,
          ".csv": render_csv, ".svg": render_svg, ".dxf": render_dxf}
_BASES: dict[tuple[str, int, bool], bytes] = {}


def base(suffix: str, variant: int, reverse: bool) -> bytes:
    key = (suffix, variant, reverse)
    if key not in _BASES:
        vertices = [list(v) for v in (BRACKET[::-1] if reverse else BRACKET)]
        _BASES[key] = RENDER[suffix](vertices, variant).encode("utf-8")
    return _BASES[key]


def hot_span(suffix: str, data: bytes) -> tuple[int, int]:
    """Where the geometry is: mutations aim there half of the time (a DXF file is mostly
    tables that do not matter to the part)."""
    if suffix == ".dxf":
        start = data.find(b"ENTITIES")
        end = data.find(b"ENDSEC", start)
        if start >= 0 and end > start:
            return start, end
    return 0, len(data)


# -- mutations ---------------------------------------------------------------------------

NUMBERS = [b"1e309", b"-1e309", b"1e308", b"1.7976931348623157e308", b"4.9e-324", b"1e-400",
           b"NaN", b"nan", b"-nan", b"inf", b"-Infinity", b"-0", b"-0.0", b"+0", b"0x10",
           b"1_0", b"0", b"1", b"-1", b"00", b"1.", b".5", b"1e", b"--1", b"1/3", b"\xd9\xa3",
           b"9" * 4301, b"9" * 20000, b"0." + b"1" * 5000, b"1e" + b"9" * 30,
           b"1" + b"0" * 400, b"18446744073709551616", b"-9223372036854775809"]
FRAGMENTS = {
    ".json": [b"[", b"]", b"{", b"}", b",", b":", b'"vertices"', b'"type"', b'"units"',
              b'"polygon"', b'"circle"', b"null", b"true", b"[]", b"{}", b"[[0,0]]",
              b'"\\ud800"', b'"\\u0000"'],
    ".geojson": [b"[", b"]", b"{", b"}", b",", b'"coordinates"', b'"type"', b'"Polygon"',
                 b'"MultiPolygon"', b'"Feature"', b'"FeatureCollection"', b'"features"',
                 b'"geometry"', b'"GeometryCollection"', b'"geometries"', b"null", b"[]"],
    ".wkt": [b"POLYGON", b"MULTIPOLYGON", b"GEOMETRYCOLLECTION", b"EMPTY", b" Z ", b" M ",
             b" ZM ", b"(", b")", b",", b"((0 0, 1 0, 0 1, 0 0))", b"SRID=4326;", b"POINT (1 2)"],
    ".csv": [b",", b";", b"\n", b"\r\n", b"#", b"# units: in\n", b"# units: mm\n", b"x,y\n",
             b'"', b'""', b"1,2,3\n", b" , \n"],
    ".svg": [b"<g>", b"</g>", b'<g transform="scale(1e308)">', b'<g transform="rotate(45)">',
             b'<g transform="matrix(0 0 0 0 0 0)">', b'<use href="#part"/>',
             b'<use xlink:href="#part" xmlns:xlink="http://www.w3.org/1999/xlink"/>',
             b'<rect width="1e309" height="2"/>', b'<circle r="5"/>', b'<ellipse rx="1" ry="1e-300"/>',
             b'<path d="M 0 0 A 1 1 0 0 0 1e300 0 Z"/>', b'<polygon points="0,0 1,0"/>',
             b"<!--", b"-->", b"<![CDATA[", b"]]>", b"&amp;", b"&#0;", b"&#x110000;", b"&undefined;",
             b'<?xml version="1.0" encoding="x-unknown"?>', b'width="0"', b'viewBox="0 0 0 0"',
             b'viewBox="0 0 1e309 1"', b' transform="skewX(90)"', b"<svg>", b"</svg>"],
    ".dxf": [b"  0\nSECTION\n", b"  0\nENDSEC\n", b"  0\nEOF\n", b"  0\nLINE\n", b"  0\nINSERT\n",
             b"  0\nARC\n", b"  0\nCIRCLE\n", b"  0\nSPLINE\n", b"  0\nHATCH\n", b"  0\nVERTEX\n",
             b"  0\nSEQEND\n", b" 10\n", b" 20\n", b" 42\n1e300\n", b" 42\n", b" 90\n", b" 90\n99999999\n",
             b" 70\n", b" 70\n1\n", b"  2\n*Model_Space\n", b"  8\n0\n", b"999\n", b"  5\n", b"330\n"],
}
TEXT = st.text(max_size=12)
PAYLOAD = st.one_of(
    st.sampled_from(NUMBERS),
    st.sampled_from(NUMBERS),
    st.binary(max_size=16),
    TEXT.map(lambda s: s.encode("utf-8", "surrogatepass")),
    st.sampled_from([b"\x00", b"\x1b", b"\r", b"\t", b"\x0c", b"\x7f", b"\xff", b"\xef\xbb\xbf",
                     "é".encode(), "\u202e".encode(), "\u2028".encode(), "\U0001F600".encode(),
                     "\ufeff".encode(), "\xa0".encode(), "\u0663".encode(), b"\xed\xa0\x80"]),
)
_NUMBER = re.compile(rb"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


@st.composite
def mutation(draw, suffix: str):
    op = draw(st.sampled_from(["flip", "truncate", "insert", "number", "number", "number", "dup-line",
                               "del-line", "swap-lines", "nest", "fragment", "whole"]))
    pos = draw(st.floats(0, 1))
    hot = draw(st.booleans())
    if op == "fragment":
        payload = draw(st.sampled_from(FRAGMENTS[suffix]))
    elif op == "nest":
        payload = draw(st.sampled_from([10, 100, 1000, 100_000]))
    elif op == "flip":
        payload = draw(st.integers(1, 255))
    else:
        payload = draw(PAYLOAD)
    return op, pos, hot, payload


def _at(pos: float, lo: int, hi: int) -> int:
    return lo + min(int(pos * (hi - lo + 1)), hi - lo)


def mutate(suffix: str, data: bytes, op, pos, hot, payload) -> bytes:
    lo, hi = hot_span(suffix, data) if hot else (0, len(data))
    i = _at(pos, lo, hi)
    if op == "flip":
        if not data:
            return data
        i = min(i, len(data) - 1)
        return data[:i] + bytes([data[i] ^ payload]) + data[i + 1:]
    if op == "truncate":
        return data[:i]
    if op in ("insert", "fragment"):
        return data[:i] + payload + data[i:]
    if op == "whole":
        return payload
    if op == "number":
        found = [m for m in _NUMBER.finditer(data) if lo <= m.start() <= hi] or list(_NUMBER.finditer(data))
        if not found:
            return data[:i] + payload + data[i:]
        m = found[_at(pos, 0, len(found) - 1)]
        return data[:m.start()] + payload + data[m.end():]
    if op == "nest":
        depth = payload
        if suffix in (".json", ".geojson"):
            found = list(_NUMBER.finditer(data))
            if found:
                m = found[_at(pos, 0, len(found) - 1)]
                return data[:m.start()] + b"[" * depth + m.group() + b"]" * depth + data[m.end():]
            return b"[" * depth + data + b"]" * depth
        if suffix == ".svg":
            j = data.find(b"<", 1)
            j = j if j > 0 else len(data)
            k = data.rfind(b"</svg>")
            k = k if k >= j else len(data)
            return data[:j] + b"<g>" * depth + data[j:k] + b"</g>" * depth + data[k:]
        if suffix == ".wkt":
            return data.replace(b"((", b"(" * depth, 1)
        lines = data.splitlines(keepends=True) or [b""]
        j = _at(pos, 0, len(lines) - 1)
        return b"".join(lines[:j] + lines[j:j + 2] * min(depth, 1000) + lines[j:])
    lines = data.splitlines(keepends=True)
    if not lines:
        return data
    j = _at(pos, 0, len(lines) - 1)
    if hot and (lo, hi) != (0, len(data)):
        first = data[:lo].count(b"\n")
        last = data[:hi].count(b"\n")
        j = _at(pos, min(first, len(lines) - 1), min(last, len(lines) - 1))
    if op == "dup-line":
        return b"".join(lines[:j + 1] + lines[j:])
    if op == "del-line":
        return b"".join(lines[:j] + lines[j + 1:])
    if op == "swap-lines":
        k = min(j + 1 + int(pos * 7), len(lines) - 1)
        lines[j], lines[k] = lines[k], lines[j]
        return b"".join(lines)
    raise AssertionError(op)


@pytest.fixture(scope="module")
def fuzz_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz-readers")


@pytest.mark.parametrize("suffix", sorted(RENDER))
@FUZZ
@given(variant=st.integers(0, 5), reverse=st.booleans(), data=st.data(),
       flatten=st.sampled_from([None, None, None, 0.01, 1.0, 1e-9]),
       contour=st.sampled_from([None, None, None, 0, 1]))
def test_mutated_part_file_is_read_or_refused(fuzz_dir, suffix, variant, reverse, data,
                                              flatten, contour):
    text = base(suffix, variant, reverse)
    for op in data.draw(st.lists(mutation(suffix), min_size=1, max_size=4), label="mutations"):
        text = mutate(suffix, text, *op)
    path = fuzz_dir / f"part{suffix}"
    path.write_bytes(text)
    if suffix == ".json" and contour:
        contour = None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part, error = contract(read_part, path, flatten=flatten, contour=contour,
                               what=(suffix, text[:300]))
    # A warning would be a second line on the command line's standard error.
    assert not caught, [str(w.message) for w in caught]
    if error is None:
        assert isinstance(part, Polygon)
        assert part.n >= 3
    else:
        assert isinstance(error, ImmobilizeError)
        assert str(path) in str(error) or "flatten" in str(error) or "contour" in str(error), str(error)


@pytest.mark.parametrize("suffix", sorted(RENDER))
def test_unmutated_bases_are_read(suffix, fuzz_dir):
    """The bases themselves are valid parts (except the curved and arc variants without
    flatten), so that the fuzzer starts from real files."""
    for variant in range(6):
        path = fuzz_dir / f"base{suffix}"
        path.write_bytes(base(suffix, variant, False))
        curved = (suffix == ".svg" and variant % 3 == 2) or (suffix == ".dxf" and variant % 2)
        if curved:
            with pytest.raises(ImmobilizeError, match="flatten"):
                read_part(path)
            if suffix == ".svg":
                assert read_part(path, flatten=0.01).n > 10
        else:
            assert read_part(path).n == len(BRACKET), (suffix, variant)
