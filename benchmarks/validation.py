"""Polygon validation time against the number of vertices (issue 27: the simplicity
check was quadratic; the Shamos-Hoey sweep is O(n log n)).

    .venv/bin/python benchmarks/validation.py [--out benchmarks/results/validation.json]

Parts: random star polygons (sorted random angles, random radii 1 to 3: long zigzag
edges, many of them over any vertical line, the old check's worst case) and regular
polygons, each validated by ``Polygon(...)`` (finiteness, zero-length edges, repeated
vertices, simplicity, orientation, concave vertices), the median of 3 runs.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from immobilize import Polygon

HERE = Path(__file__).resolve().parent


def star(n: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    a = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
    r = rng.uniform(1.0, 3.0, n)
    return np.c_[r * np.cos(a), r * np.sin(a)]


def regular(n: int) -> np.ndarray:
    a = 2.0 * np.pi * np.arange(n) / n
    return np.c_[np.cos(a), np.sin(a)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(HERE / "results" / "validation.json"))
    args = ap.parse_args()
    rows = []
    for family, make in (("random star", star), ("regular", regular)):
        for n in (1_000, 10_000, 100_000, 200_000, 1_000_000):
            v = make(n)
            times = []
            for _ in range(3):
                t0 = time.perf_counter()
                Polygon(v)
                times.append(time.perf_counter() - t0)
            row = {"family": family, "n": n, "seconds": round(float(np.median(times)), 4),
                   "us_per_vertex": round(1e6 * float(np.median(times)) / n, 3)}
            rows.append(row)
            print(f"{family:12s} n={n:>9,d} {row['seconds']:8.3f} s ({row['us_per_vertex']:.2f} us/vertex)",
                  flush=True)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    meta = {"command": "python benchmarks/validation.py", "cpus": os.cpu_count(),
            "python": platform.python_version(), "date": time.strftime("%Y-%m-%d")}
    out.write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
