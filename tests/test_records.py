"""Reading grasp records back: what `immobilize enumerate --format jsonl` writes, hand-written
records (t_exact, region), and one-line errors naming the file and the line."""

from __future__ import annotations

import json
from collections import Counter
from fractions import Fraction

import pytest

from immobilize import Polygon
from immobilize.errors import GraspFileError, PartFileError
from immobilize.records import (GraspRecord, combination_type, read_grasp_records,
                                records_from_array)

BRACKET = [[0, 0], [26, 0], [32, 6], [38, 0], [64, 0],
           [64, 14], [28, 14], [20, 22], [20, 48], [0, 48]]


@pytest.mark.parametrize("kind, mu", [("form", None), ("force", 0.3)])
def test_engine_records_read_back(tmp_path, kind, mu):
    part = Polygon(BRACKET)
    path = tmp_path / "grasps.jsonl"
    written = part.write_grasps(path, kind=kind, mu=mu)
    records = read_grasp_records(path)
    assert len(records) == written > 0
    assert {r.kind for r in records} == {kind}
    assert all(r.mu == mu for r in records)
    assert [r.number for r in records] == list(range(1, written + 1))
    # The combination types are the ones count() names.
    assert dict(Counter(r.combination_type for r in records)) == part.count(kind, mu=mu)[kind]
    for r in records[:20]:
        result = part.check(r.witness, mu=mu)
        assert result.form_closure if kind == "form" else result.force_closure
    # The same rows from the array API.
    rows = records_from_array(part.enumerate(kind, mu=mu), kind, mu=mu)
    assert [(r.features, r.witness) for r in rows] == [(r.features, r.witness) for r in records]


def test_exact_mu_read_back(tmp_path):
    path = tmp_path / "force.jsonl"
    Polygon(BRACKET).write_grasps(path, kind="force", mu="1/3")
    records = read_grasp_records(path, limit=3)
    assert all(r.mu == Fraction(1, 3) for r in records)
    assert records[0].to_dict()["mu_exact"] == "1/3"


def test_limit_stops_early(tmp_path):
    path = tmp_path / "g.jsonl"
    Polygon(BRACKET).write_grasps(path)
    with path.open("a") as stream:
        stream.write("not json at all\n")       # never reached with a limit
    assert len(read_grasp_records(path, limit=6)) == 6
    assert read_grasp_records(path, limit=0) == []


def test_hand_written_record_with_exact_t_and_region(tmp_path):
    record = {"kind": "form", "features": ["e0", "e5", "v3"], "fingers": 3, "redundant": False,
              "witness": [{"feature": "e0", "t": 0.3333333333333333, "t_exact": "1/3"},
                          {"feature": "e5", "t": 0.61}, {"feature": "v3"}],
              "margin": 0.013,
              "region": [{"feature": "e0", "t_min": 0.31, "t_max": 0.52},
                         {"feature": "e5", "t_min": 0.5, "t_max": 0.7}, {"feature": "v3"}]}
    path = tmp_path / "ranked.jsonl"
    path.write_text("\n" + json.dumps(record) + "\n\n")
    [r] = read_grasp_records(path)
    assert r.number == 2 and r.where() == f"{path}:2"
    assert r.witness[0].t == Fraction(1, 3) and r.witness[1].t == 0.61
    assert r.margin == 0.013 and len(r.region) == 3
    assert r.to_dict()["witness"][0]["t_exact"] == "1/3"
    assert GraspRecord.from_dict(r.to_dict()).witness == r.witness


@pytest.mark.parametrize("features, name", [
    (["e0", "e5", "v3"], "1v+2e"), (["e1", "e1", "e4", "e6"], "4e(1x2)"),
    (["v2", "v6"], "2v"), (["e2", "e10", "e2", "e10"], "4e(2x2)"), (["e0", "v3", "v7"], "2v+1e"),
])
def test_combination_type(features, name):
    assert combination_type(features) == name


@pytest.mark.parametrize("line, pattern", [
    ('{"kind": "form", "features": ["e0"]', r":1:\d+: malformed JSON"),
    ("[1, 2]", r":1: expected a JSON object"),
    ('{"kind": "form", "features": ["e0"], "witness": []}',
     r":1: \"witness\": expected a non-empty"),
    ('{"witness": [{"feature": "e0"}]}', r":1: witness\[0\]: edge finger e0 needs a number"),
    ('{"witness": [{"feature": "e0", "t": 1.5}]}', r":1: witness\[0\]: .*strictly between 0 and 1"),
    ('{"witness": [{"feature": "q0"}]}', r":1: witness\[0\]: .*expected"),
    ('{"features": ["e1"], "witness": [{"feature": "e0", "t": 0.5}]}', r":1: \"features\""),
    ('{"mu": -1, "witness": [{"feature": "e0", "t": 0.5}]}', r":1: \"mu\": .*non-negative"),
    ('{"witness": [{"feature": "e0", "t": 0.5}], "region": [{"feature": "e0", "t_min": 0.6,'
     ' "t_max": 0.5}]}', r":1: \"region\"\[0\]: e0: expected numbers 0 <= t_min <= t_max"),
])
def test_bad_records_name_file_and_line(tmp_path, line, pattern):
    path = tmp_path / "bad.jsonl"
    path.write_text(line + "\n")
    with pytest.raises(GraspFileError, match=pattern) as info:
        read_grasp_records(path)
    message = str(info.value)
    assert message.startswith(str(path)) and "\n" not in message
    assert isinstance(info.value, PartFileError) and info.value.line == 1


def test_unreadable_file(tmp_path):
    with pytest.raises(GraspFileError, match="cannot read file"):
        read_grasp_records(tmp_path / "missing.jsonl")
    binary = tmp_path / "binary.jsonl"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(GraspFileError, match="not a UTF-8 text file"):
        read_grasp_records(binary)


def comb_part(teeth: int) -> Polygon:
    w = 2 * teeth - 1
    v = [(0, 0), (w, 0), (w, 3)]
    for k in range(teeth - 1):
        x = w - 2 * k - 1
        v += [(x, 3), (x, 1), (x - 1, 1), (x - 1, 3)]
    return Polygon(v + [(0, 3)])


def test_streamed_file_equals_the_array_rows_in_order(tmp_path):
    """Records pass through the writing thread in blocks of 1 MiB: every record arrives,
    whole and in order (a part with several MiB of records)."""
    part = comb_part(24)
    path = tmp_path / "g.jsonl"
    written = part.write_grasps(path)
    assert path.stat().st_size > 3 * (1 << 20)
    records = read_grasp_records(path)
    rows = records_from_array(part.enumerate("form"), "form")
    assert written == len(records) == len(rows)
    assert [(r.features, r.witness) for r in rows] == [(r.features, r.witness) for r in records]


@pytest.mark.skipif(not __import__("os").path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("kind", ["form", "regions"])
def test_a_full_disk_is_an_error_not_a_short_file(kind):
    part = comb_part(12)
    with pytest.raises(OSError, match="No space left"):
        if kind == "form":
            part.write_grasps("/dev/full")
        else:
            part.write_regions("/dev/full", epsilon=0.25)
