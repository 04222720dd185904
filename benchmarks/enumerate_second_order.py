"""Second-order enumeration: time against n, growth against n^2 log^3 n + K, per record.

Usage::

    .venv/bin/python benchmarks/enumerate_second_order.py [--quick] [--out benchmarks/results/enumerate_second_order.json]

Families:

- **saw combs** (n = 100 to 3200): triangular teeth on a straight back, so no two edges
  are parallel except the teeth's own sides; few results per edge (the CSU triples of a
  tooth's two sides with the back, and the vertex-edge pairs of each valley);
- **rectilinear combs** (n = 100 to 3200): no CSU triple and no Lemma 6.5 pair at all
  (axis normals never lie strictly inside a cone), but pinches between the teeth;
- **random convex polygons** (n = 100 to 3200): edge triples only (no concave vertex),
  a constant fraction of all n^3/6 triples: the thesis' search of section 6.2 alone,
  counted without listing;
- **random star-shaped polygons** (n = 50 to 400): dense results of every type.

For each part it times ``Polygon.count("second-order")`` (no records; the edge triples
are counted by whole kd-tree subtrees), ``Polygon.write_grasps`` to a file (witnesses and
JSONL records) where the output is small enough, the cost of only writing as many
records, and the straightforward brute-force loop (``algorithm="loop"``: every
candidate multiset of two or three fingers decided by the exact criterion) where it
finishes in reasonable time. It reports the count time divided by ``n^2 log2^3 n + K``
(the thesis' bound for the edge triples, section 6.2), whose flatness across n is the
claim. Recorded, never asserted.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from immobilize import Polygon

sys.path.insert(0, str(Path(__file__).resolve().parent))
from enumerate_form import measure_writing  # noqa: E402
from parts import comb, convex, star  # noqa: E402

HERE = Path(__file__).resolve().parent


def saw(teeth: int) -> Polygon:
    """A saw comb: `teeth` triangular teeth (height 3, width 1, gaps 1) on a back."""
    w = 2.0 * teeth
    v = [(0.0, -1.0), (w, -1.0)]
    x = w
    for _ in range(teeth):
        v += [(x, 0.0), (x - 0.5, 3.0)]
        x -= 2.0
    v.append((0.0, 0.0))
    return Polygon(np.array(v))


def lemma65_ranges(part: Polygon) -> int:
    """How many (concave vertex, edge) candidates the angular ranges of the Lemma 6.5 search
    hold: edges whose inward normal lies strictly inside the vertex's cone (doubles; a
    measurement, not a decision)."""
    v = np.asarray(part.vertices, float)
    n = len(v)
    d = np.roll(v, -1, axis=0) - v
    if part.orientation == "cw":
        d = -d
    nrm = np.c_[-d[:, 1], d[:, 0]]
    total = 0
    for k in part.concave_vertices.tolist():
        a, b = ((k - 1) % n, k) if part.orientation == "ccw" else (k, (k - 1) % n)
        u1, u2 = -nrm[a], -nrm[b]
        s = np.sign(u1[0] * u2[1] - u1[1] * u2[0])
        inside = ((np.sign(u1[0] * nrm[:, 1] - u1[1] * nrm[:, 0]) == s)
                  & (np.sign(nrm[:, 0] * u2[1] - nrm[:, 1] * u2[0]) == s))
        total += int(inside.sum())
    return total


def bound(n: int, k: int) -> float:
    return n * n * math.log2(n) ** 3 + k


def measure(part: Polygon, write_up_to: int, loop: bool) -> dict:
    t0 = time.perf_counter()
    counts = part.count("second-order")["second-order"]
    t_count = time.perf_counter() - t0
    k = sum(counts.values())
    row = {"n": part.n, "concave": len(part.concave_vertices), "counts": counts, "results": k,
           "lemma65_range_candidates": lemma65_ranges(part),
           "count_seconds": round(t_count, 4),
           "count_ns_per_bound_unit": round(1e9 * t_count / bound(part.n, k), 4)}
    if k <= write_up_to:
        with tempfile.TemporaryDirectory() as d:
            written, t_write, t_plain, size = measure_writing(
                lambda path: part.write_grasps(path, kind="second-order"), Path(d))
        row.update(enumerate_seconds=round(t_write, 4), records=written,
                   us_per_record=round(1e6 * t_write / max(written, 1), 3),
                   write_only_us_per_record=round(1e6 * t_plain / max(written, 1), 3),
                   bytes_per_record=round(size / max(written, 1), 1))
    if loop:
        t0 = time.perf_counter()
        slow = part.count("second-order", algorithm="loop")["second-order"]
        t_loop = time.perf_counter() - t0
        assert slow == counts, (slow, counts)  # the benchmark is no test; but never print wrong numbers
        row.update(loop_count_seconds=round(t_loop, 3), count_speedup_over_loop=round(t_loop / t_count, 1))
    return row


def text(family: str, r: dict) -> str:
    s = (f"{family:6s} n={r['n']:5d} results={r['results']:>12,d} count {r['count_seconds']:8.3f}s "
         f"({r['count_ns_per_bound_unit']:.3f} ns per n^2 log^3 n + K)")
    if "enumerate_seconds" in r:
        s += (f" enumerate {r['enumerate_seconds']:7.3f}s ({r['us_per_record']:.2f} us/rec, write only "
              f"{r['write_only_us_per_record']:.2f}, {r['bytes_per_record']:.0f} B/rec)")
    if "loop_count_seconds" in r:
        s += f" loop {r['loop_count_seconds']:.1f}s -> {r['count_speedup_over_loop']:.1f}x"
    return s


def growth(rows: list[dict]) -> list[dict]:
    """Exponent of count time per doubling of n, next to the bound's."""
    out = []
    for a, b in zip(rows, rows[1:]):
        if a["count_seconds"] > 0.02:
            out.append({"n": [a["n"], b["n"]],
                        "time_exponent": round(math.log(b["count_seconds"] / a["count_seconds"]) / math.log(b["n"] / a["n"]), 2),
                        "bound_exponent": round(math.log(bound(b["n"], b["results"]) / bound(a["n"], a["results"])) / math.log(b["n"] / a["n"]), 2)})
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes only")
    ap.add_argument("--out", default=str(HERE / "results" / "enumerate_second_order.json"))
    args = ap.parse_args()
    plan = {
        "saw": ([50, 100] if args.quick else [50, 100, 200, 400, 800, 1600], saw, 3_000_000, 100),
        "comb": ([25, 50] if args.quick else [25, 50, 100, 200, 400, 800], comb, 3_000_000, 50),
        "convex": ([100, 200] if args.quick else [100, 200, 400, 800, 1600, 3200], convex, 3_000_000, 200),
        "star": ([50, 100] if args.quick else [50, 100, 200, 400], star, 3_000_000, 100),
    }
    results: dict = {"machine": {"cpus": os.cpu_count(), "python": platform.python_version()},
                     "command": "benchmarks/enumerate_second_order.py", "families": {}}
    for family, (sizes, make, write_up_to, loop_up_to) in plan.items():
        rows = []
        for s in sizes:
            part = make(s)
            r = measure(part, write_up_to, loop=s <= loop_up_to)
            print(text(family, r), flush=True)
            rows.append(r)
        results["families"][family] = {"rows": rows, "growth": growth(rows)}
        for g in results["families"][family]["growth"]:
            print(f"      n {g['n'][0]} -> {g['n'][1]}: time ~ n^{g['time_exponent']}, "
                  f"n^2 log^3 n + K ~ n^{g['bound_exponent']}")
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(results, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
