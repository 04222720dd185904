"""Force-closure enumeration through the CLI and the Python entry points: records,
CSV, counts, `--kind all`, exact friction coefficients, batches."""

from __future__ import annotations

import csv
import io
import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from immobilize import Polygon

ROOT = Path(__file__).resolve().parent.parent
CLI = [sys.executable, "-m", "immobilize.cli"]
PART = "examples/bracket.json"


def _run(*args):
    return subprocess.run(CLI + list(args), capture_output=True, text=True, cwd=ROOT)


def test_force_records_csv_and_count_agree():
    j = _run("enumerate", PART, "--kind", "force", "--mu", "0.3")
    assert j.returncode == 0, j.stderr
    records = [json.loads(line) for line in j.stdout.splitlines()]
    assert records and all(r["kind"] == "force" and r["mu"] == 0.3 for r in records)
    part = Polygon.from_file(ROOT / PART)
    for r in records:
        fingers = [w["feature"] if "t" not in w else f"{w['feature']}:{w.get('t_exact', repr(w['t']))}"
                   for w in r["witness"]]
        assert part.check(fingers, mu=0.3).force_closure, r
        assert not r["redundant"] and r["fingers"] == len(r["features"]) <= 3
    c = _run("enumerate", PART, "--kind", "force", "--mu", "0.3", "--format", "csv")
    rows = list(csv.DictReader(io.StringIO(c.stdout)))
    assert list(rows[0]) == ["kind", "features", "fingers", "redundant", "witness", "mu", "quality"]
    assert [r["features"].split() for r in rows] == [r["features"] for r in records]
    assert {r["mu"] for r in rows} == {"0.3"}
    n = _run("enumerate", PART, "--kind", "force", "--mu", "0.3", "--count")
    counts = json.loads(n.stdout)["force"]
    assert sum(counts.values()) == len(records)


def test_kind_all_writes_both_kinds(tmp_path):
    out = tmp_path / "all.jsonl"
    r = _run("enumerate", PART, "--kind", "all", "--mu", "0.3", "-o", str(out))
    assert r.returncode == 0, r.stderr
    kinds = [json.loads(line)["kind"] for line in out.read_text().splitlines()]
    part = Polygon.from_file(ROOT / PART)
    assert kinds.count("form") == len(part.enumerate("form"))
    assert kinds.count("force") == len(part.enumerate("force", mu=0.3))
    assert kinds.count("second-order") == len(part.enumerate("second-order"))
    order = ["form", "force", "second-order"]
    assert kinds == sorted(kinds, key=order.index)  # form, then force, then second order
    c = json.loads(_run("enumerate", PART, "--kind", "all", "--mu", "0.3", "--count").stdout)
    assert set(c) == {"form", "force", "second-order"}
    assert sum(c["force"].values()) == kinds.count("force")
    # Without --mu, all is every frictionless kind.
    c = json.loads(_run("enumerate", PART, "--kind", "all", "--count").stdout)
    assert set(c) == {"form", "second-order"}


def test_exact_fraction_mu_is_kept_exact():
    r = _run("enumerate", PART, "--kind", "force", "--mu", "1/3")
    recs = [json.loads(line) for line in r.stdout.splitlines()]
    assert recs and all(x["mu_exact"] == "1/3" for x in recs)
    part = Polygon.from_file(ROOT / PART)
    # 1/3 is not the double 0.333...: the engine uses the fraction itself.
    third = {tuple(Polygon.feature_names(g)) for g in part.enumerate("force", mu=Fraction(1, 3))}
    assert {tuple(x["features"]) for x in recs} == third


def test_iter_enumerate_force_equals_enumerate():
    part = Polygon.from_file(ROOT / PART)
    whole = part.enumerate("force", mu=0.5, include_redundant=True)
    batches = list(part.iter_enumerate("force", mu=0.5, include_redundant=True, batch_size=7))
    assert sum(len(b) for b in batches) == len(whole) and len(batches) > 1
    assert np.array_equal(np.concatenate(batches)["features"], whole["features"])


def test_doubled_edges_are_only_redundant_with_friction():
    """K_e + K_e = K_e: with mu > 0 two fingers on one edge never help (docs/theory.md),
    so such multisets appear, redundant, only with include_redundant."""
    part = Polygon([[0, 0], [4, 0], [1, 3]])  # a triangle
    minimal = part.enumerate("force", mu=1.5)
    every = part.enumerate("force", mu=1.5, include_redundant=True)
    doubled = [g for g in every
               if len(set(Polygon.feature_names(g))) < len(Polygon.feature_names(g))]
    assert doubled and all(g["redundant"] for g in doubled)
    assert all(len(set(Polygon.feature_names(g))) == len(Polygon.feature_names(g)) for g in minimal)


@pytest.mark.parametrize("mu", [0.0, 0.2])
def test_count_equals_records(mu):
    part = Polygon.from_file(ROOT / PART)
    counts = part.count("force", mu=mu)["force"]
    assert sum(counts.values()) == len(part.enumerate("force", mu=mu))


def test_exact_witness_of_every_rounded_row():
    """Rows whose placement doubles cannot express (t_rounded) get it exactly from
    Polygon.witness(features, mu=...); every witness it gives is in force closure. A slit
    1e-14 wide: its force regions are below the doubles' resolution (a slit 1e-7 wide
    gets boxes of doubles, and witnesses of doubles, for every row)."""
    slit = [(0.0, 2.0), (1.2, 2.0), (1.2, 0.125), (1.20000000000001, 0.125), (1.20000000000001, 2.0),
            (4.0, 2.0), (4.0, 0.0), (0.0, 0.0)]
    part = Polygon(slit)
    rows = part.enumerate("force", mu=0.1)
    rounded = rows[rows["t_rounded"]]
    assert len(rounded) > 0
    for row in rows:
        fingers = part.witness(Polygon.feature_names(row), mu=0.1)
        assert fingers is not None and part.check(fingers, mu=0.1).force_closure
    assert any(isinstance(f.t, Fraction) for row in rounded
               for f in part.witness(Polygon.feature_names(row), mu=0.1) if f.kind == "e")
    assert part.witness(["e0"], mu=0.1) is None  # one finger never holds a part
    for pair in (["e1", "v3"], ["e0", "e4"]):  # a doubled edge adds nothing
        doubled = [pair[0]] + pair
        assert (part.witness(doubled, mu=0.1) is None) == (part.witness(pair, mu=0.1) is None)
    w = part.witness(["e1", "e1", "v3"], mu=0.1)
    assert w is not None and part.check(w, mu=0.1).force_closure and len(w) == 3
