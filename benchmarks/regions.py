"""Independent regions: the best grasps first, against ranking everything; patch regions.

Usage::

    .venv/bin/python benchmarks/regions.py [--quick] [--out benchmarks/results/regions.json]

What it measures (recorded, never asserted):

- **Top K against the full ranking.** ``Polygon.enumerate("form", top=K)`` (the K most
  robust combinations: the enumeration streams, and a combination is ranked only when its
  bound, half its shortest edge, can still enter) against
  ``Polygon.enumerate("form", rank="margin")`` (the most robust region of every minimal
  combination, sorted), on rectilinear combs (n = 100 to 1600), random convex polygons
  (edges only) and random stars (dense). The plain enumeration's time without witnesses
  (``Polygon.count`` with ``min_margin=None`` is the count of ``enumerate``) is reported
  next to it, and the share of combinations that were ranked.
- **Time per ranked combination** (full ranking / K).
- **Patch regions.** ``Polygon.count_regions(eps)`` and ``Polygon.write_regions`` on
  combs (eps = the tooth width) and stars (eps = 1/20 of the part's diameter): time,
  records, time per record against only writing the same bytes to a new file (medians
  of 5, `enumerate_form.measure_writing`).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from enumerate_form import measure_writing  # noqa: E402
from parts import comb, convex, star, timed  # noqa: E402


def rank_row(part, full_up_to: int) -> dict:
    counts, t_count = timed(lambda: part.count("form"))
    k = sum(counts["form"].values())
    row = {"n": part.n, "combinations": k, "count_seconds": round(t_count, 4)}
    for top in (10, 100):
        best, t_top = timed(lambda: part.enumerate("form", top=top))
        row[f"top{top}_seconds"] = round(t_top, 4)
        row[f"top{top}_best_margin"] = float(best["margin"][0]) if len(best) else None
    if k <= full_up_to:
        full, t_full = timed(lambda: part.enumerate("form", rank="margin"))
        row["full_seconds"] = round(t_full, 4)
        row["us_per_ranked_combination"] = round(1e6 * t_full / max(k, 1), 3)
        row["top10_speedup"] = round(t_full / row["top10_seconds"], 1)
        same = part.enumerate("form", top=10)
        row["top10_equals_full"] = bool(
            np.array_equal(same["features"], full["features"][:10])
            and np.array_equal(same["margin"], full["margin"][:10]))
    return row


def patch_row(part, eps: float, write_up_to: int) -> dict:
    counts, t_count = timed(lambda: part.count_regions(eps))
    k = sum(counts["region"].values())
    row = {"n": part.n, "epsilon": eps, "records": k, "counts": counts["region"],
           "count_seconds": round(t_count, 4)}
    if k <= write_up_to:
        with tempfile.TemporaryDirectory() as d:
            n, t_write, t_only, size = measure_writing(lambda path: part.write_regions(path, epsilon=eps), Path(d))
        row.update({"write_seconds": round(t_write, 4), "bytes_per_record": round(size / max(n, 1), 1),
                    "us_per_record": round(1e6 * t_write / max(n, 1), 3),
                    "write_only_us_per_record": round(1e6 * t_only / max(n, 1), 3)})
    return row


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default="benchmarks/results/regions.json")
    args = ap.parse_args()
    q = args.quick
    out = {"machine": {"cpus": os.cpu_count(), "platform": platform.platform()},
           "command": "python benchmarks/regions.py" + (" --quick" if q else ""),
           "ranking": {}, "patches": {}}
    fams = {
        "comb": ([25, 50] if q else [25, 50, 100, 200, 400], lambda t: comb(t)),
        "convex": ([100] if q else [100, 200, 400], lambda n: convex(n)),
        "star": ([50] if q else [50, 100, 200], lambda n: star(n)),
    }
    for name, (sizes, make) in fams.items():
        rows = []
        for s in sizes:
            part = make(s)
            row = rank_row(part, full_up_to=2_500_000)
            rows.append(row)
            full = (f"full {row['full_seconds']:.2f}s ({row['us_per_ranked_combination']:.2f} us each) "
                    f"-> top-10 {row['top10_speedup']}x, same {row['top10_equals_full']}"
                    if "full_seconds" in row else "full: skipped")
            print(f"rank {name:6s} n={row['n']:5d} K={row['combinations']:>10,} count {row['count_seconds']:.2f}s "
                  f"top-10 {row['top10_seconds']:.2f}s top-100 {row['top100_seconds']:.2f}s {full}", flush=True)
        out["ranking"][name] = rows
    pfams = {
        "comb": ([25, 50] if q else [25, 50, 100], lambda t: comb(t), lambda p: 1.0),
        "star": ([20] if q else [20, 40, 60], lambda n: star(n),
                 lambda p: float(np.hypot(p.bbox[2] - p.bbox[0], p.bbox[3] - p.bbox[1])) / 20),
    }
    for name, (sizes, make, eps_of) in pfams.items():
        rows = []
        for s in sizes:
            part = make(s)
            row = patch_row(part, eps_of(part), write_up_to=5_000_000)
            rows.append(row)
            w = (f"write {row['write_seconds']:.2f}s ({row['us_per_record']:.2f} us/rec, write only "
                 f"{row['write_only_us_per_record']:.2f}, {row['bytes_per_record']} B/rec)"
                 if "write_seconds" in row else "")
            print(f"patches {name:5s} n={row['n']:5d} eps={row['epsilon']:.3g} records={row['records']:>11,} "
                  f"count {row['count_seconds']:.2f}s {w}", flush=True)
        out["patches"][name] = rows
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
