"""Form-closure enumeration: time against n, per candidate and per record.

Usage::

    .venv/bin/python benchmarks/enumerate_form.py [--quick] [--out benchmarks/results/enumerate_form.json]

For rectilinear combs (n = 100 to 3200), random star-shaped polygons (dense results, up
to 300 vertices), convex polygons and random rectilinear staircases (dense results of
every vertex type, up to 374 edges), times ``Polygon.count`` (counts per combination
type, no records), ``Polygon.write_grasps`` to a file (witnesses and JSONL records) where
the output is small enough, the cost of only writing the same number of records, and
the straightforward brute-force loop (``algorithm="loop"``: every candidate multiset
decided by the engine's own exact test) where it finishes in reasonable time; where it
does not, its time is estimated from its measured rate per candidate on the largest
member of the family it ran on. Recorded, never asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

from immobilize import Polygon

import sys
sys.path.insert(0, str(Path(__file__).resolve().parent))
from parts import comb, convex, staircase, star  # noqa: E402

HERE = Path(__file__).resolve().parent






def candidates(part: Polygon) -> int:
    e, m = part.n, len(part.concave_vertices)
    from math import comb as C
    total = 0
    for k in range(2, 5):
        for d in range(k // 2 + 1):
            for s in range(k - 2 * d + 1):
                v = k - 2 * d - s
                total += C(e, d) * C(e - d, s) * C(m, v)
    return total


def write_only(src: Path, dst: Path) -> float:
    """Seconds to only write the bytes of `src` (records the engine wrote) to a new file
    `dst`, in blocks of 1 MiB from Python: the cost of writing the records and nothing
    else."""
    data = src.read_bytes()
    dst.unlink(missing_ok=True)
    t0 = time.perf_counter()
    with open(dst, "wb") as f:
        for i in range(0, len(data), 1 << 20):
            f.write(data[i:i + (1 << 20)])
    t = time.perf_counter() - t0
    dst.unlink()
    return t


def measure_writing(write, tmp: Path, repeats: int = 5) -> tuple[int, float, float, int]:
    """`(records, engine seconds, write-only seconds, bytes)`: medians of `repeats` runs
    of `write(path)` (the engine enumerating, building witnesses and writing the records
    to a new file) and of writing the same bytes without computing them."""
    path = tmp / "g.jsonl"
    engine, plain = [], []
    for _ in range(repeats):
        path.unlink(missing_ok=True)
        t0 = time.perf_counter()
        written = write(path)
        engine.append(time.perf_counter() - t0)
        plain.append(write_only(path, tmp / "plain.jsonl"))
    size = path.stat().st_size
    path.unlink()
    return written, float(np.median(engine)), float(np.median(plain)), size


def timing_row(head: dict, cand: int, counts: dict, t_count: float, written, t_write, t_plain,
               t_loop, estimated: bool) -> dict:
    """One recorded row: `head` and the measured times, per candidate and per record."""
    results = sum(counts.values())
    return {**head, "candidates": cand, "results": results, "records": written, "counts": counts,
            "count_seconds": round(t_count, 4),
            "enumerate_seconds": None if t_write is None else round(t_write, 4),
            "ns_per_candidate": round(1e9 * t_count / cand, 2),
            "us_per_record": None if t_write is None else round(1e6 * t_write / max(written, 1), 3),
            "write_only_us_per_record": None if t_plain is None else round(1e6 * t_plain / max(written, 1), 3),
            "loop_count_seconds": None if t_loop is None else round(t_loop, 4),
            "loop_estimated": estimated,
            "count_speedup_over_loop": None if t_loop is None else round(t_loop / t_count, 1)}


def timing_text(row: dict) -> str:
    """The printed summary of a row."""
    enum = ("" if row["enumerate_seconds"] is None else
            f" enumerate {row['enumerate_seconds']:8.3f}s ({row['us_per_record']:.2f} us/rec, "
            f"write only {row['write_only_us_per_record']:.2f})")
    loop = row["loop_count_seconds"]
    return (f"candidates={row['candidates']:>14,d} results={row['results']:>13,d} "
            f"count {row['count_seconds']:8.3f}s{enum}"
            + ("" if loop is None else
               f" loop {'~' if row['loop_estimated'] else ''}{loop:.1f}s -> {row['count_speedup_over_loop']:.1f}x"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes only")
    ap.add_argument("--out", default=str(HERE / "results" / "enumerate_form.json"))
    args = ap.parse_args()
    sizes = {"comb": [5, 10, 20] if args.quick else [5, 10, 20, 25, 40, 50, 100, 200, 400, 800],
             "star": [20, 40] if args.quick else [20, 40, 60, 80, 120, 200, 260, 300],
             "convex": [50, 100] if args.quick else [50, 100, 200],
             "staircase": [10] if args.quick else [10, 20, 50, 100]}
    # The plain candidate loop too, where it finishes in reasonable time (the 200-vertex
    # star is the dense target and runs for a few minutes).
    loop_parts = {"comb": lambda n: n <= 160, "star": lambda n: n <= 80 or n == 200,
                  "convex": lambda n: n <= 200, "staircase": lambda n: n <= 100}
    # Records written (with witnesses) only up to this many edges.
    write_up_to = {"comb": 400, "star": 120, "convex": 200, "staircase": 200}
    loop_rate = {}
    rows = []
    tmp = Path(tempfile.mkdtemp())
    for family, ns in sizes.items():
        for size in ns:
            part = {"comb": comb, "star": star, "convex": convex, "staircase": staircase}[family](size)
            cand = candidates(part)
            t0 = time.perf_counter()
            counts = part.count("form")["form"]
            t_count = time.perf_counter() - t0
            written = t_write = t_plain = None
            if part.n <= write_up_to[family]:
                written, t_write, t_plain, _ = measure_writing(part.write_grasps, tmp)
            t_loop = None
            estimated = False
            if loop_parts[family](part.n):
                t0 = time.perf_counter()
                assert part.count("form", algorithm="loop")["form"] == counts
                t_loop = time.perf_counter() - t0
                loop_rate[family] = t_loop / cand
            elif family in loop_rate:
                t_loop, estimated = loop_rate[family] * cand, True
            row = timing_row({"family": family, "n_edges": part.n, "concave": int(len(part.concave_vertices)),
                              "rectilinear": bool(part.is_rectilinear)},
                             cand, counts, t_count, written, t_write, t_plain, t_loop, estimated)
            rows.append(row)
            print(f"{family:5s} n={part.n:4d} m={row['concave']:4d} " + timing_text(row), flush=True)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    meta = {"command": "python benchmarks/enumerate_form.py" + (" --quick" if args.quick else ""),
            "cpus": os.cpu_count(), "python": platform.python_version(), "date": time.strftime("%Y-%m-%d")}
    out.write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n")
    print(f"recorded in {out}")


if __name__ == "__main__":
    main()
