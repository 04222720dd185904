"""Per-feature counts and uniform samples of form-closure combinations, against counting.

Usage::

    .venv/bin/python benchmarks/feature_stats.py [--quick] [--out benchmarks/results/feature_stats.json]

For rectilinear combs (n = 100 to 1600 edges; most combinations are four-edge products),
random stars (dense, every type walked) and convex polygons (four-edge triples), times
``Polygon.count`` (counts per type), ``Polygon.feature_counts`` (counts per type and
feature) and ``Polygon.enumerate(sample=1000)`` (1000 combinations drawn uniformly, with
witnesses). On rectilinear parts the four-edge grasps are counted per edge from class
sizes and sampled by rank from the products; the other types are walked once.
Recorded, never asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from parts import comb, convex, star, timed  # noqa: E402

HERE = Path(__file__).resolve().parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes only")
    ap.add_argument("--out", default=str(HERE / "results" / "feature_stats.json"))
    args = ap.parse_args()
    cases = [("comb", t) for t in ([25, 100] if args.quick else [25, 50, 100, 200, 400])]
    cases += [("star", n) for n in ([60] if args.quick else [60, 120, 200])]
    cases += [("convex", n) for n in ([100] if args.quick else [100, 200])]
    rows = []
    for family, size in cases:
        part = {"comb": comb, "star": star, "convex": convex}[family](size)
        counts, t_count = timed(lambda: part.count()["form"])
        table, t_feat = timed(part.feature_counts)
        sample, t_sample = timed(lambda: part.enumerate("form", sample=1000, seed=1))
        total = sum(counts.values())
        # Consistency (cheap): every combination of k fingers is counted by k features at
        # most, and by the distinct ones exactly.
        assert int(table["total"].sum()) <= 4 * total and len(sample) == min(1000, total)
        row = {"family": family, "n_edges": part.n, "rectilinear": bool(part.is_rectilinear),
               "combinations": total, "four_edge_share": round(counts.get("4e", 0) / max(total, 1), 4),
               "count_seconds": round(t_count, 4), "feature_counts_seconds": round(t_feat, 4),
               "sample_1000_seconds": round(t_sample, 4)}
        rows.append(row)
        print(f"{family:6s} n={part.n:5d} combinations={total:>13,} (4e {row['four_edge_share']:.0%}) "
              f"count {t_count:7.3f}s  per-feature {t_feat:7.3f}s  sample 1000 {t_sample:7.3f}s", flush=True)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    meta = {"command": "python benchmarks/feature_stats.py" + (" --quick" if args.quick else ""),
            "cpus": os.cpu_count(), "python": platform.python_version(), "date": time.strftime("%Y-%m-%d")}
    out.write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n")
    print(f"recorded in {out}")


if __name__ == "__main__":
    main()
