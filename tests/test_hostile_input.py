"""Hostile and extreme input through the real command line (issue 27): each case exits
with status 2 and one line naming the problem, within a time bound, or, where the input is
valid, answers instead of failing. Small generated inputs only.

The classes covered so far: options that were ignored (``--count -o F``), exit 1
("internal error") instead of 2 (numbers beyond Python's digit limit, feature indices
beyond 64 bits, a full standard output), counts beyond 64 bits, and panics at extreme
scales (the exact witness of a part scaled by 2^1017).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from test_cli_errors import assert_one_line_error, run_cli  # noqa: E402
from test_thesis_families import comb  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BRACKET = str(ROOT / "examples" / "bracket.json")
#: Seconds a refusal may take: the point is that hostile input is refused at once.
QUICK = 30


#: Peak resident memory a refusal may take (the CLI alone is about 60 MB).
MEMORY_MB = 1024
#: Address space the child may reserve at all, so that a runaway allocation fails in the
#: child instead of taking the machine (the test then fails on its exit status).
ADDRESS_SPACE = 16 << 30


def _limit_address_space():
    import resource
    resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))


def timed_cli(*args: str) -> subprocess.CompletedProcess:
    """Run the CLI; assert it ends within QUICK seconds and MEMORY_MB of peak memory (the
    child's own ``ru_maxrss``, from ``wait4``)."""
    t0 = time.perf_counter()
    child = subprocess.Popen([sys.executable, "-m", "immobilize.cli", *args], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, preexec_fn=_limit_address_space)
    texts: dict[str, bytes] = {}
    readers = [threading.Thread(target=lambda k=k, f=f: texts.__setitem__(k, f.read()))
               for k, f in (("out", child.stdout), ("err", child.stderr))]
    for r in readers:
        r.start()
    while True:
        pid, status, usage = os.wait4(child.pid, os.WNOHANG)
        if pid:
            break
        if time.perf_counter() - t0 > QUICK:
            child.kill()
            os.wait4(child.pid, 0)
            raise AssertionError(f"more than {QUICK} s: {args}")
        time.sleep(0.01)
    child.returncode = os.waitstatus_to_exitcode(status)
    for r in readers:
        r.join()
    peak_mb = usage.ru_maxrss / 1024
    assert peak_mb < MEMORY_MB, (peak_mb, args)
    return subprocess.CompletedProcess(child.args, child.returncode, texts["out"].decode(),
                                       texts["err"].decode())


def scaled(tmp_path, k: int) -> str:
    data = json.loads(Path(BRACKET).read_text())
    path = tmp_path / f"bracket-2^{k}.json"
    path.write_text(json.dumps({"type": "polygon",
                                "vertices": [[x * 2.0 ** k, y * 2.0 ** k] for x, y in data["vertices"]]}))
    return str(path)


# -- options honoured -----------------------------------------------------------------

@pytest.mark.parametrize("args", [["enumerate", BRACKET, "--count"],
                                  ["enumerate", BRACKET, "--kind", "force", "--mu", "0.3", "--count"],
                                  ["regions", BRACKET, "--epsilon", "4", "--count"]])
def test_counts_go_to_the_output_file(tmp_path, args):
    out = tmp_path / "counts.json"
    proc = timed_cli(*args, "-o", str(out))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "", proc.stdout
    assert out.exists(), "-o was ignored"
    printed = timed_cli(*args).stdout
    assert out.read_text() == printed and json.loads(printed)
    assert proc.stderr.strip() == f"wrote counts to {out}"


def test_an_unwritable_count_file_is_one_line(tmp_path):
    bad = str(tmp_path / "no-such-folder" / "counts.json")
    assert_one_line_error(timed_cli("enumerate", BRACKET, "--count", "-o", bad), "cannot write", "counts.json")


# -- exit 2, not an internal error ----------------------------------------------------

@pytest.mark.parametrize("finger,pattern", [
    (f"e{2 ** 63}:0.5", r"edge index 9223372036854775808 does not exist"),
    (f"v{'9' * 30}", r"vertex index .* does not exist"),
    ("e0:1/" + "1" * 5000, r"t has 5001 digits: at most 4300"),
    ("e0:0." + "1" * 5000, r"t has 5001 digits: at most 4300"),
])
def test_numbers_too_large_for_an_index_or_too_long_to_read(finger, pattern):
    line = assert_one_line_error(timed_cli("check", BRACKET, "-f", finger, "-f", "e1:0.5"), pattern)
    assert len(line) < 300, "the message quotes the number, abridged"


def test_a_friction_coefficient_of_many_digits():
    assert_one_line_error(timed_cli("check", BRACKET, "-f", "e0:0.5", "--mu", "1/" + "3" * 5000),
                          r"mu = .* has 5001 digits: at most 4300")


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full on this system")
@pytest.mark.parametrize("args", [["info", BRACKET], ["enumerate", BRACKET, "--count"],
                                  ["enumerate", BRACKET]])
def test_a_full_standard_output_is_one_line(args):
    with open("/dev/full", "w") as full:
        proc = subprocess.run([sys.executable, "-m", "immobilize.cli", *args], stdout=full,
                              stderr=subprocess.PIPE, text=True, timeout=60)
    assert_one_line_error(proc, r"cannot write|No space left")


def test_a_top_beyond_64_bits_keeps_every_combination():
    top = run_cli("enumerate", BRACKET, "--rank", "margin", "--top", str(2 ** 64), "--count")
    every = run_cli("enumerate", BRACKET, "--rank", "margin", "--count")
    assert top.returncode == 0 and every.returncode == 0, (top.stderr, every.stderr)
    assert json.loads(top.stdout) == json.loads(every.stdout)


# -- extreme scales -------------------------------------------------------------------

def test_ranking_a_part_near_the_double_range_does_not_panic(tmp_path):
    # The exact witness of a part scaled by 2^1017 is a fraction of integers beyond the
    # double range; its value was inf/inf and the construction panicked ("finite").
    proc = timed_cli("enumerate", scaled(tmp_path, 1017), "--rank", "margin", "--top", "1")
    assert proc.returncode == 0, proc.stderr
    assert "panicked" not in proc.stderr and "Traceback" not in proc.stderr
    (record,) = [json.loads(line) for line in proc.stdout.splitlines()]
    assert record["kind"] == "form" and record["fingers"] == len(record["features"])


# -- work a small input asks for: stated limits -----------------------------------------

@pytest.mark.parametrize("epsilon", ["1e-7", "1e-9", "5e-324"])
@pytest.mark.parametrize("mode", [["--count"], ["-o", "OUT"], []])
def test_a_tiny_patch_length_is_refused_before_any_work(tmp_path, epsilon, mode):
    # Regression: 1e-9 aborted on a 208 GB allocation, 5e-324 ran without end.
    out = tmp_path / "regions.jsonl"
    args = [str(out) if a == "OUT" else a for a in mode]
    line = assert_one_line_error(timed_cli("regions", BRACKET, "--epsilon", epsilon, *args),
                                 r"epsilon = .*patches.*at most 16777216 in all", "--max-patches")
    assert len(line) < 300
    assert not out.exists(), "a refused question leaves no file"


def test_the_patch_limit_can_be_raised_and_lowered():
    ok = timed_cli("regions", BRACKET, "--epsilon", "4", "--count", "--max-patches", "100000")
    assert ok.returncode == 0 and json.loads(ok.stdout)["region"], ok.stderr
    assert_one_line_error(timed_cli("regions", BRACKET, "--epsilon", "4", "--count", "--max-patches", "10"),
                          "at most 10 in all")


def test_the_patch_limit_in_python():
    from immobilize import InvalidGraspError, Polygon

    part = Polygon.from_file(BRACKET)
    for call in (lambda: part.regions(1e-9), lambda: part.count_regions(1e-9),
                 lambda: part.write_regions(None, epsilon=1e-9), lambda: part.regions(4.0, max_patches=10)):
        with pytest.raises(InvalidGraspError) as err:
            call()
        assert err.value.kind == "too-many-patches", err.value
    with pytest.raises(InvalidGraspError):
        part.patch_grid(0, 1e-12)
    assert len(part.regions(4.0, max_patches=10**6)) == len(part.regions(4.0))


# -- smaller ones -----------------------------------------------------------------------

def test_complex_vertices_are_refused_not_truncated():
    import numpy as np

    from immobilize import InvalidPartError, Polygon

    with pytest.raises(InvalidPartError, match="complex"):
        Polygon(np.array([[0, 0], [3, 0], [0, 3]]) + 1j)
    with pytest.raises(InvalidPartError, match="complex"):
        Polygon([[0, 0], [3, 0], [0, 3 + 0j]])


def test_units_with_control_characters_are_refused(tmp_path):
    # `info` echoes the unit to the terminal: an escape sequence there is an attack.
    path = tmp_path / "part.json"
    path.write_text(json.dumps({"vertices": [[0, 0], [3, 0], [0, 3]], "units": "mm\x1b[31mRED"}))
    assert_one_line_error(timed_cli("info", str(path)), r'"units": expected a short unit name')


def test_a_part_spanning_the_range_of_doubles_is_refused(tmp_path):
    """One coordinate near 1e300 and another near 1e-300: no exact power-of-two scaling
    brings the part near 1, so margins, regions and qualities would overflow or round
    away; the part is refused (issue 27: constructions correct at every scale the
    decisions are, or refused with a clear error)."""
    from immobilize import InvalidPartError, Polygon
    span = [[0.0, 0.0], [1e300, 0.0], [1e300, 1e300], [1e-300, 1e300]]
    with pytest.raises(InvalidPartError) as err:
        Polygon(span)
    assert err.value.kind == "coordinate-span" and err.value.vertices == (1, 3)
    path = tmp_path / "span.json"
    path.write_text(json.dumps({"vertices": span}))
    assert_one_line_error(timed_cli("info", str(path)), r"span more than doubles hold", r"v1", r"v3")
    # The same shape without the tiny detail, and at either end of the range alone, reads.
    for k in (-1000, 0, 1000):
        Polygon([[math.ldexp(x, k), math.ldexp(y, k)] for x, y in [[0, 0], [3, 0], [3, 3], [1, 3]]])
    Polygon([[0.0, 0.0], [1e300, 0.0], [1e300, 1e300], [0.0, 1e300]])


def test_a_negative_svg_rect_is_not_a_part(tmp_path):
    path = tmp_path / "neg.svg"
    path.write_text('<svg xmlns="http://www.w3.org/2000/svg"><rect width="-5" height="3"/></svg>')
    assert_one_line_error(timed_cli("info", str(path)), r"width = -5 is negative")


def test_a_tolerance_below_the_arc_resolution_is_one_line(tmp_path):
    # 1 - 1e-300 rounds to 1: no chord is short enough, the segment count is infinite.
    path = tmp_path / "circle.svg"
    path.write_text('<svg xmlns="http://www.w3.org/2000/svg"><circle r="1"/></svg>')
    assert_one_line_error(timed_cli("info", str(path), "--flatten", "1e-300"),
                          r"flattening needs more than \d+ segments")


def test_an_unknown_xml_encoding_is_one_line(tmp_path):
    path = tmp_path / "enc.svg"
    path.write_text('<?xml version="1.0" encoding="klingon"?>'
                    '<svg xmlns="http://www.w3.org/2000/svg"><rect width="5" height="3"/></svg>')
    assert_one_line_error(timed_cli("info", str(path)), r"cannot decode the XML: unknown encoding")


@pytest.mark.parametrize("line,pattern", [("[" * 100000, "nested too deeply"),
                                          ('{"a": 1' + "0" * 5000 + "}", "a number has too many digits")])
def test_hostile_grasp_files_are_one_line(tmp_path, line, pattern):
    path = tmp_path / "grasps.jsonl"
    path.write_text(line + "\n")
    assert_one_line_error(timed_cli("plot", BRACKET, "--grasps", str(path), "-o", str(tmp_path / "g.svg")),
                          r"grasps.jsonl:1: malformed JSON: " + pattern)


# -- drawings that expand ------------------------------------------------------------

_SVG = '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink">{}</svg>'


def _fan_svg(levels: int, width: int) -> str:
    groups = ['<g id="g0"><rect width="1" height="1"/></g>']
    for k in range(1, levels + 1):
        groups.append(f'<g id="g{k}">' + f'<use xlink:href="#g{k - 1}"/>' * width + "</g>")
    return _SVG.format("<defs>" + "".join(groups) + f'</defs><use xlink:href="#g{levels}"/>')


@pytest.mark.parametrize("body,pattern", [
    # 10^10 rects from 2 kB: refused before svgelements copies anything.
    (_fan_svg(10, 10), r"the drawing expands to more than 1000000 elements once <use> "
                       r"references are copied \(<g id=\"g\d+\"> alone has \d+"),
    ('<g id="a"><rect width="1" height="1"/><use xlink:href="#a"/></g>',
     r'<use href="#a"> refers to <g id="a">, which contains it: a <use> cycle'),
    ('<use id="u" href="#v"/><use id="v" href="#u"/>', r"which contains it: a <use> cycle"),
    ("<g>" * 3000 + '<rect width="1" height="1"/>' + "</g>" * 3000,
     r"elements are nested more than 500 deep"),
])
def test_svg_expansion_is_measured_before_it_is_made(tmp_path, body, pattern):
    path = tmp_path / "fan.svg"
    path.write_text(body if body.startswith("<svg") else _SVG.format(body))
    assert_one_line_error(timed_cli("info", str(path)), pattern)


def test_svg_uses_under_the_limit_are_expanded(tmp_path):
    # 3 levels of 10: a thousand copies of the rect, all read (and refused as separate
    # outlines, which counts them).
    path = tmp_path / "fan.svg"
    path.write_text(_fan_svg(3, 10))
    assert_one_line_error(timed_cli("info", str(path)), r": 1000 separate outlines")


def _dxf(tmp_path, build) -> str:
    ezdxf = pytest.importorskip("ezdxf")
    doc = ezdxf.new()
    build(doc)
    path = tmp_path / "part.dxf"
    doc.saveas(path)
    return str(path)


def _dxf_fan(doc):
    b = doc.blocks.new("B0")
    b.add_lwpolyline([(0, 0), (1, 0), (1, 1)], close=True)
    for k in range(1, 9):
        b = doc.blocks.new(f"B{k}")
        for i in range(10):
            b.add_blockref(f"B{k - 1}", (2 * i, 0))
    doc.modelspace().add_blockref("B8", (0, 0))


def _dxf_minsert(doc):
    doc.blocks.new("B0").add_lwpolyline([(0, 0), (1, 0), (1, 1)], close=True)
    grid = doc.modelspace().add_blockref("B0", (0, 0))
    grid.dxf.row_count = grid.dxf.column_count = 100_000
    grid.dxf.row_spacing = grid.dxf.column_spacing = 2


def _dxf_cycle(doc):
    a, b = doc.blocks.new("A"), doc.blocks.new("B")
    a.add_blockref("B", (0, 0))
    b.add_blockref("A", (0, 0))
    b.add_lwpolyline([(0, 0), (1, 0), (1, 1)], close=True)
    doc.modelspace().add_blockref("A", (0, 0))


def _dxf_deep(doc):
    doc.blocks.new("B0").add_lwpolyline([(0, 0), (1, 0), (1, 1)], close=True)
    for k in range(1, 40):
        doc.blocks.new(f"B{k}").add_blockref(f"B{k - 1}", (0, 0))
    doc.modelspace().add_blockref("B39", (0, 0))


@pytest.mark.parametrize("build,pattern", [
    (_dxf_fan, r'INSERT \(handle \w+\) of block "B8" expands to 100000000 entities: model '
               r"space would hold more than 1000000"),
    (_dxf_minsert, r'of block "B0" expands to 10000000000 entities'),
    (_dxf_cycle, r'block "A" -> "B" -> "A" inserts itself'),
    (_dxf_deep, r"blocks nested more than 32 deep"),
])
def test_dxf_expansion_is_measured_before_it_is_made(tmp_path, build, pattern):
    assert_one_line_error(timed_cli("info", _dxf(tmp_path, build)), pattern)


# -- validation in n log n ------------------------------------------------------------

def test_a_large_star_validates_quickly():
    # The pairwise simplicity check took 27 s on this part (100,000 zigzag edges, many
    # over any vertical line); the sweep takes about half a second.
    import numpy as np

    from immobilize import Polygon

    rng = np.random.default_rng(1)
    a = np.sort(rng.uniform(0.0, 2.0 * np.pi, 200_000))
    r = rng.uniform(1.0, 3.0, 200_000)
    t0 = time.perf_counter()
    part = Polygon(np.c_[r * np.cos(a), r * np.sin(a)])
    assert time.perf_counter() - t0 < QUICK
    assert part.n == 200_000


# -- interruptions and write errors -----------------------------------------------------

def _comb_file(tmp_path, teeth: int = 400) -> str:
    path = tmp_path / f"comb{teeth}.json"
    path.write_text(json.dumps({"vertices": comb(teeth)}))
    return str(path)


def _star_file(tmp_path, n: int = 300) -> str:
    """A random star (benchmarks/parts.py): counting its form closure takes seconds."""
    import numpy as np

    rng = np.random.default_rng(1)
    a = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
    r = rng.uniform(1.0, 3.0, n)
    path = tmp_path / f"star{n}.json"
    path.write_text(json.dumps({"vertices": np.c_[r * np.cos(a), r * np.sin(a)].tolist()}))
    return str(path)


def _stopped(args, sig, tmp_path, wait=1.5):
    """(process, seconds from the signal to the exit, files left in tmp_path); the
    process carries ``stderr_text`` and ``peak_mb`` (its own ``ru_maxrss``, from
    ``wait4``)."""
    import signal

    before = set(tmp_path.iterdir())
    p = subprocess.Popen([sys.executable, "-m", "immobilize.cli", *args], stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(wait)
    assert p.poll() is None, "finished before the signal: the case is too small"
    t0 = time.perf_counter()
    p.send_signal(sig)
    while True:
        pid, status, usage = os.wait4(p.pid, os.WNOHANG)
        if pid:
            break
        if time.perf_counter() - t0 > 60:
            p.kill()
            os.wait4(p.pid, 0)
            raise AssertionError(f"still running 60 s after the signal: {args}")
        time.sleep(0.01)
    seconds = time.perf_counter() - t0
    p.returncode = os.waitstatus_to_exitcode(status)
    p.stderr_text = p.stderr.read()
    p.stderr.close()
    p.peak_mb = usage.ru_maxrss / 1024
    return p, seconds, set(tmp_path.iterdir()) - before


@pytest.mark.parametrize("signame,status,word", [("SIGINT", 130, "interrupted"), ("SIGTERM", 143, "terminated")])
@pytest.mark.parametrize("what", ["records", "all kinds", "regions", "region count", "count"])
def test_a_signal_stops_within_a_second_and_leaves_no_partial_file(tmp_path, signame, status, word, what):
    # Regression: Ctrl-C stopped 5.6 s later (or never: 88 s for regions, minutes for a
    # region count) and left a partial file; SIGTERM left it silently.
    import signal

    out = tmp_path / "out.jsonl"
    comb = _comb_file(tmp_path)
    star = _star_file(tmp_path)
    args = {"records": ["enumerate", comb, "-o", str(out)],
            "all kinds": ["enumerate", comb, "--kind", "all", "--mu", "0.3", "-o", str(out)],
            "regions": ["regions", BRACKET, "--epsilon", "0.5", "-o", str(out)],
            "region count": ["regions", BRACKET, "--epsilon", "0.1", "--count"],
            "count": ["enumerate", star, "--count"]}[what]
    p, seconds, left = _stopped(args, getattr(signal, signame), tmp_path)
    assert p.returncode == status, (p.returncode, p.stderr_text)
    assert p.stderr_text.strip().endswith(word) or word in p.stderr_text, p.stderr_text
    assert len(p.stderr_text.strip().splitlines()) == 1, p.stderr_text
    assert seconds < 5, f"stopped {seconds:.1f} s after the signal"
    assert p.peak_mb < MEMORY_MB, (p.peak_mb, what)
    assert not left - {Path(comb), Path(star)}, f"left behind: {left}"


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full on this system")
@pytest.mark.parametrize("args", [["enumerate", BRACKET, "-o", "/dev/full"],
                                  ["regions", BRACKET, "--epsilon", "4", "-o", "/dev/full"]])
def test_a_full_disk_names_the_file(args):
    assert_one_line_error(timed_cli(*args), r"/dev/full: cannot write: No space left")


def test_a_failed_write_keeps_the_old_file(tmp_path):
    # The new records go to a temporary name; the old file is replaced only when complete.
    out = tmp_path / "grasps.jsonl"
    out.write_text("old\n")
    proc = run_cli("enumerate", BRACKET, "--kind", "force", "--mu", "-1", "-o", str(out))
    assert proc.returncode == 2 and out.read_text() == "old\n"
    ok = run_cli("enumerate", BRACKET, "-o", str(out))
    assert ok.returncode == 0 and out.read_text().count("\n") == 123
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grasps.jsonl"]
