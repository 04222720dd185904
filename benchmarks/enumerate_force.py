"""Force-closure enumeration: time against n, per candidate and per record.

Usage::

    .venv/bin/python benchmarks/enumerate_force.py [--quick] [--out benchmarks/results/enumerate_force.json]

For rectilinear combs (n = 100 to 3200, few results per edge), random star-shaped
polygons (dense results, up to 200 vertices), each at mu = 0.25 and mu = 1 (the
45-degree cones that touch exactly on rectilinear parts, the degenerate case), times
``Polygon.count("force", mu=...)`` (no records), ``Polygon.write_grasps`` to a file
(witnesses and JSONL records) where the output is small enough, the cost of only
writing the same number of records, and the straightforward brute-force loop
(``algorithm="loop"``: every candidate multiset of at most three fingers decided by the
engine's own exact test) where it finishes in reasonable time; elsewhere its time is
estimated from its measured rate per candidate on the largest member of the family it
ran on. Recorded, never asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from math import comb as C
from pathlib import Path

from immobilize import Polygon

sys.path.insert(0, str(Path(__file__).resolve().parent))
from enumerate_form import measure_writing, timing_row, timing_text  # noqa: E402
from parts import comb, star  # noqa: E402

HERE = Path(__file__).resolve().parent


def candidates(part: Polygon) -> int:
    """Multisets of two or three fingers (an edge may carry two, a vertex one)."""
    e, m = part.n, len(part.concave_vertices)
    f = e + m
    return C(f, 2) + e + C(f, 3) + e * (f - 1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes only")
    ap.add_argument("--out", default=str(HERE / "results" / "enumerate_force.json"))
    args = ap.parse_args()
    plan = {  # family -> (sizes in teeth / vertices, mu values, largest n per mu)
        "comb": ([25, 50] if args.quick else [25, 50, 100, 200, 400, 800],
                 {0.25: 3200, 1.0: 800}),
        "star": ([40, 80] if args.quick else [40, 80, 120, 200], {0.25: 200, 1.0: 200}),
    }
    loop_up_to = {"comb": 200, "star": 120}
    write_up_to = {"comb": 800, "star": 120}
    loop_rate: dict = {}
    rows = []
    tmp = Path(tempfile.mkdtemp())
    for family, (sizes, mus) in plan.items():
        for size in sizes:
            part = {"comb": comb, "star": star}[family](size)
            cand = candidates(part)
            for mu, largest in mus.items():
                if part.n > largest:
                    continue
                t0 = time.perf_counter()
                counts = part.count("force", mu=mu)["force"]
                t_count = time.perf_counter() - t0
                written = t_write = t_plain = None
                if part.n <= write_up_to[family]:
                    written, t_write, t_plain, _ = measure_writing(
                        lambda path: part.write_grasps(path, kind="force", mu=mu), tmp)
                t_loop, estimated = None, False
                key = (family, mu)
                if part.n <= loop_up_to[family]:
                    t0 = time.perf_counter()
                    assert part.count("force", mu=mu, algorithm="loop")["force"] == counts
                    t_loop = time.perf_counter() - t0
                    loop_rate[key] = t_loop / cand
                elif key in loop_rate:
                    t_loop, estimated = loop_rate[key] * cand, True
                row = timing_row({"family": family, "mu": mu, "n_edges": part.n,
                                  "concave": int(len(part.concave_vertices))},
                                 cand, counts, t_count, written, t_write, t_plain, t_loop, estimated)
                rows.append(row)
                print(f"{family:4s} mu={mu:<4} n={part.n:4d} m={row['concave']:4d} " + timing_text(row),
                      flush=True)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    meta = {"command": "python benchmarks/enumerate_force.py" + (" --quick" if args.quick else ""),
            "cpus": os.cpu_count(), "python": platform.python_version(), "date": time.strftime("%Y-%m-%d")}
    out.write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n")
    print(f"recorded in {out}")


if __name__ == "__main__":
    main()
