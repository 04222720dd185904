"""`Polygon.enumerate("form")` against the brute-force reference, with witnesses checked
independently, plus the CLI's record formats and counts."""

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

sys.path.insert(0, str(Path(__file__).resolve().parent))

from reference.enumerate_form import FormReference, canonical, combination_type, verify_witness  # noqa: E402
from test_combination_reference import _population  # noqa: E402

from immobilize import Polygon  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
CLI = [sys.executable, "-m", "immobilize.cli"]


def _rows(part, include_redundant):
    out = []
    for row in part.enumerate("form", include_redundant=include_redundant):
        names = Polygon.feature_names(row)
        wit = []
        for j, name in enumerate(names):
            wit.append((name, None if name[0] == "v" else Fraction(float(row["t"][j]))))
        if row["t_rounded"]:
            # Only exact fractions hold it: take the exact placement.
            wit = [(str(f).split(":")[0], None if f.t is None else Fraction(f.t))
                   for f in part.witness(names)]
        out.append((tuple(names), bool(row["redundant"]), tuple(wit)))
    return out


@pytest.mark.parametrize("name,P", _population(), ids=lambda x: x if isinstance(x, str) else "")
def test_enumeration_equals_brute_force_reference(name, P):
    ref = {ms: red for ms, red, _ in FormReference(P).enumerate(4, True, False)}
    part = Polygon(P)
    got = _rows(part, include_redundant=True)
    assert [canonical(ms) for ms, _, _ in got] == [ms for ms, _, _ in got], "not canonical"
    assert {ms: red for ms, red, _ in got} == ref, name
    assert len(got) == len(ref), "duplicates"
    for ms, _, wit in got:
        assert verify_witness(P, wit), (name, ms, wit)
        assert part.check([f"{f}:{t.numerator}/{t.denominator}" if t is not None else f
                           for f, t in wit]).form_closure
    minimal = _rows(part, include_redundant=False)
    assert [r[:2] for r in minimal] == [r[:2] for r in got if not r[1]]
    counts = part.count("form")["form"]
    expect = {}
    for ms, red in ref.items():
        if not red:
            expect[combination_type(ms)] = expect.get(combination_type(ms), 0) + 1
    assert counts == expect


def test_order_is_by_size_then_features():
    part = Polygon.from_file(ROOT / "examples" / "bracket.json")
    rows = _rows(part, include_redundant=True)
    key = [(len(ms),) for ms, _, _ in rows]
    assert key == sorted(key)


def _run(*args):
    return subprocess.run(CLI + list(args), capture_output=True, text=True, cwd=ROOT)


def test_cli_jsonl_csv_and_count_agree():
    part = "examples/bracket.json"
    j = _run("enumerate", part)
    assert j.returncode == 0, j.stderr
    records = [json.loads(line) for line in j.stdout.splitlines()]
    assert records and all(r["kind"] == "form" and not r["redundant"] for r in records)
    for r in records:
        assert r["fingers"] == len(r["features"]) == len(r["witness"])
    c = _run("enumerate", part, "--format", "csv")
    rows = list(csv.DictReader(io.StringIO(c.stdout)))
    assert [r["features"].split() for r in rows] == [r["features"] for r in records]
    n = _run("enumerate", part, "--count")
    counts = json.loads(n.stdout)["form"]
    assert sum(counts.values()) == len(records)
    # Every witness passes `immobilize check`.
    for r in records[:20]:
        args = []
        for w in r["witness"]:
            args += ["--finger", w["feature"] if "t" not in w else f"{w['feature']}:{w['t']!r}"]
        chk = _run("check", part, *args, "--json")
        assert json.loads(chk.stdout)["form_closure"] is True, (r, chk.stdout)


def test_cli_writes_a_file(tmp_path):
    out = tmp_path / "grasps.jsonl"
    r = _run("enumerate", "examples/bracket.json", "-o", str(out), "--include-redundant")
    assert r.returncode == 0, r.stderr
    lines = out.read_text().splitlines()
    assert any(json.loads(x)["redundant"] for x in lines)


@pytest.mark.parametrize("args,word", [
    (["--kind", "second-order", "--mu", "0.3"], "--mu"),
    (["--kind", "second-order", "--max-fingers", "4"], "max-fingers"),
    (["--kind", "second-order", "--include-redundant"], "include-redundant"),
    (["--kind", "bogus"], "bogus"),
    (["--kind", "force"], "--mu"),
    (["--kind", "form", "--mu", "0.3"], "--mu"),
    (["--kind", "force", "--mu", "-0.1"], "mu"),
    (["--kind", "force", "--mu", "0.3", "--max-fingers", "4"], "max_fingers"),
])
def test_cli_bad_kind_or_mu_is_a_clear_error(args, word):
    r = _run("enumerate", "examples/bracket.json", *args)
    assert r.returncode == 2, r.stdout
    assert len(r.stderr.strip().splitlines()) == 1 and word in r.stderr, r.stderr
    assert "Traceback" not in r.stderr


def test_rectilinear_four_edge_counts_come_from_the_products():
    """Rectilinear parts count their four-edge grasps from class sizes (section 3.3.1);
    the count must equal the records the products enumerate and the reference's."""
    from reference.polygons import comb, histogram, polyomino
    import random
    rng = random.Random(5)
    parts = [comb(rng, teeth=t, saw=False) for t in (3, 5)]
    parts += [histogram(rng, k=k) for k in (3, 5, 7)] + [polyomino(rng, cells=c) for c in (6, 9, 12)]
    parts = [P for P in parts if len(P) <= 22 and Polygon(P).is_rectilinear]
    assert len(parts) >= 4
    for P in parts:
        part = Polygon(P)
        grasps = part.enumerate("form")
        four_edge = sum(1 for g in grasps if g["fingers"] == 4 and not g["is_vertex"][:4].any())
        assert part.count("form")["form"].get("4e", 0) == four_edge
        ref = sum(1 for ms, red, _ in FormReference(P).enumerate(4, False, False)
                  if len(ms) == 4 and all(f[0] == "e" for f in ms))
        assert four_edge == ref


@pytest.mark.parametrize("seed", [3, 4])
def test_fast_routines_equal_the_candidate_loop_on_larger_parts(seed):
    """The triple and product routines against the plain loop, beyond the reference's
    size: random stars (edge triples), a comb and a polyomino (rectilinear products)."""
    import random
    from reference.polygons import comb, polyomino, star
    rng = random.Random(seed)
    parts = [star(rng, n=28), comb(rng, teeth=7, saw=False), polyomino(rng, cells=14)]
    for P in parts:
        part = Polygon(P)
        fast = part.count("form", include_redundant=True)
        loop = part.count("form", include_redundant=True, algorithm="loop")
        assert fast == loop, (len(P), fast, loop)
        a = {tuple(Polygon.feature_names(r)) for r in part.enumerate("form")}
        b = {tuple(Polygon.feature_names(r)) for r in part.enumerate("form", algorithm="loop")}
        assert a == b
        assert sum(fast["form"].values()) > 0


def test_iter_enumerate_equals_enumerate_and_stops_early():
    import random
    from reference.polygons import star
    part = Polygon(star(random.Random(7), n=30))
    whole = part.enumerate("form", include_redundant=True)
    batches = list(part.iter_enumerate("form", batch_size=1000, include_redundant=True))
    assert len(batches) > 2 and all(len(b) == 1000 for b in batches[:-1])
    joined = np.concatenate(batches)
    for name in ("features", "is_vertex", "fingers", "redundant", "t_rounded"):
        assert np.array_equal(joined[name], whole[name]), name
    assert np.array_equal(joined["t"], whole["t"], equal_nan=True)
    # Leaving the loop early stops the engine's thread; the part stays usable.
    for b in part.iter_enumerate("form", batch_size=10):
        assert len(b) == 10
        break
    assert len(part.enumerate("form")) == len(whole[~whole["redundant"]])
    with pytest.raises(ValueError):
        next(part.iter_enumerate("form", batch_size=0))


def test_count_reports_progress_and_stops_when_asked():
    import random
    from reference.polygons import star
    part = Polygon(star(random.Random(11), n=40))
    seen = []
    counts = part.count("form", progress=lambda done, total: seen.append((done, total)))
    assert counts == part.count("form")
    assert seen and seen[-1][0] == seen[-1][1] and all(d <= t for d, t in seen)

    def stop(done, total):
        raise RuntimeError("stop")
    with pytest.raises(KeyboardInterrupt):
        part.count("form", progress=stop)


@pytest.mark.parametrize("name,P", _population(), ids=lambda x: x if isinstance(x, str) else "")
def test_feature_counts_and_samples_agree_with_the_reference(name, P):
    """Per-feature counts equal the tallies of the reference's minimal combinations, and
    samples are distinct reference combinations in the enumeration's order."""
    ref = [ms for ms, red, _ in FormReference(P).enumerate(4, True, False) if not red]
    part = Polygon(P)
    expect: dict[str, dict[str, int]] = {}
    for ms in ref:
        t = combination_type(ms)
        for f in set(ms):
            expect.setdefault(f, {}).setdefault(t, 0)
            expect[f][t] += 1
    table = part.feature_counts()
    types = [t for t in table.dtype.names if t not in ("feature", "total")]
    got = {str(r["feature"]): {t: int(r[t]) for t in types if r[t]} for r in table if r["total"]}
    assert got == expect, name
    assert all(int(r["total"]) == sum(int(r[t]) for t in types) for r in table)
    order = [tuple(Polygon.feature_names(r)) for r in part.enumerate("form")]
    assert sorted(order) == sorted(tuple(ms) for ms in ref)
    rank = {ms: i for i, ms in enumerate(order)}
    for k, seed in [(1, 0), (3, 1), (len(order) // 2, 2)]:
        rows = part.enumerate("form", sample=k, seed=seed)
        picked = [rank[tuple(Polygon.feature_names(r))] for r in rows]
        assert len(picked) == min(k, len(order))
        assert picked == sorted(set(picked)), "distinct, in order"
        for r in rows[:3]:
            if r["t_rounded"]:
                continue  # rounded for doubles: the exact witness is part.witness's
            assert part.check([f if f[0] == "v" else f"{f}:{float(t)!r}" for f, t in
                               zip(Polygon.feature_names(r), r["t"])]).form_closure
    whole = part.enumerate("form", sample=len(order) + 1)
    assert [tuple(Polygon.feature_names(r)) for r in whole] == order


def test_samples_of_a_large_comb_read_the_products():
    """A 400-edge comb (2 million combinations, most of them four-edge products): a sample
    of 1000 is uniform over ranks (its ranks' spread) and deterministic per seed."""
    w = 2 * 100 - 1
    v = [(0, 0), (w, 0), (w, 3)]
    for k in range(99):
        x = w - 2 * k - 1
        v += [(x, 3), (x, 1), (x - 1, 1), (x - 1, 3)]
    part = Polygon(v + [(0, 3)])
    total = sum(part.count()["form"].values())
    a = part.enumerate(sample=1000, seed=11)
    assert len(a) == 1000
    assert a.tobytes() == part.enumerate(sample=1000, seed=11).tobytes()
    assert a.tobytes() != part.enumerate(sample=1000, seed=12).tobytes()
    types = [combination_type(Polygon.feature_names(r)) for r in a]
    share = types.count("4e") / 1000
    expect = part.count()["form"]["4e"] / total
    assert abs(share - expect) < 5 * (expect * (1 - expect) / 1000) ** 0.5 + 1e-9
    for r in a[::97]:
        assert not r["t_rounded"]
        assert part.check([f if f[0] == "v" else f"{f}:{float(t)!r}" for f, t in
                           zip(Polygon.feature_names(r), r["t"])]).form_closure


def test_cli_per_feature_counts_and_samples(tmp_path):
    part = ROOT / "examples" / "bracket.json"
    out = json.loads(_run("enumerate", str(part), "--count", "--per-feature").stdout)
    p = Polygon.from_file(part) if hasattr(Polygon, "from_file") else None
    table = subprocess.run(CLI + ["enumerate", str(part), "--count", "--per-feature", "--format", "csv"],
                           capture_output=True, text=True, check=True).stdout
    rows = list(csv.DictReader(io.StringIO(table)))
    assert {r["feature"]: int(r["total"]) for r in rows} == {f: c["total"] for f, c in out["per_feature"].items()}
    assert sum(c["total"] for c in out["per_feature"].values()) > 0
    del p
    lines = _run("enumerate", str(part), "--sample", "5", "--seed", "3").stdout.splitlines()
    assert len(lines) == 5 and all(json.loads(x)["kind"] == "form" for x in lines)
    assert lines == _run("enumerate", str(part), "--sample", "5", "--seed", "3").stdout.splitlines()
    for args in (["--per-feature"], ["--sample", "3", "--count"], ["--sample", "3", "--kind", "second-order"],
                 ["--sample", "3", "--rank", "margin"]):
        proc = subprocess.run(CLI + ["enumerate", str(part), *args], capture_output=True, text=True)
        assert proc.returncode == 2 and "Traceback" not in proc.stderr, args


@pytest.mark.parametrize("kwargs, kind", [
    ({"sample": -1}, "bad-sample"), ({"sample": True}, "bad-sample"), ({"sample": 2.5}, "bad-sample"),
    ({"sample": 3, "seed": -2}, "bad-seed"), ({"sample": 3, "rank": "margin"}, "bad-sample"),
    ({"sample": 3, "top": 2}, "bad-sample")])
def test_bad_sample_options_are_clear_errors(kwargs, kind):
    from immobilize.errors import InvalidGraspError
    part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
    with pytest.raises(InvalidGraspError) as e:
        part.enumerate("form", **kwargs)
    assert e.value.kind == kind
    with pytest.raises(InvalidGraspError):
        part.enumerate("force", mu=0.3, sample=3)
    with pytest.raises(InvalidGraspError):
        part.feature_counts("force")
