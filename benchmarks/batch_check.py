"""Throughput of the vectorised batch check from Python.

Usage::

    .venv/bin/python benchmarks/batch_check.py [--grasps 1000000] [--out benchmarks/results/batch_check.json]

Builds a random star-shaped 40-gon and the outer contour of a real part, draws random
4-finger grasps (edge fingers at uniform t; a second set with one concave-vertex finger
each), and times ``Polygon.check_batch`` for form closure alone, with friction, with
second order and with the margin. It also times the one-grasp-at-a-time Python loop over
``Polygon.check`` on a sample, for comparison. Numbers are recorded, never asserted.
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

import sys
sys.path.insert(0, str(Path(__file__).resolve().parent))
from parts import comb, star  # noqa: E402

HERE = Path(__file__).resolve().parent
ARCHIVE = HERE.parent.parent / "shared" / "parts" / "interesting-polygon-archive"






def timed(fn, repeat: int = 3) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def bench_part(name: str, part: Polygon, grasps: int, rng: np.random.Generator,
               grid: int | None = None) -> list[dict]:
    n = part.n
    features = rng.integers(0, n, (grasps, 4)).astype(np.int64)
    if grid:
        # dyadic t on a grid: exact zero determinants (degenerate grasps) are common
        t = rng.integers(1, grid, (grasps, 4)) / grid
    else:
        t = rng.uniform(0.001, 0.999, (grasps, 4))
    rows = []
    for label, kw in [
        ("form", {}),
        ("form+force(mu=0.3)", {"mu": 0.3}),
        ("form+second_order", {"second_order": True}),
        ("form+margin", {"margin": True}),
    ]:
        secs = timed(lambda: part.check_batch(features, t, **kw))
        fc = float(part.check_batch(features[:100000], t[:100000], **kw)["form_closure"].mean())
        rows.append({"part": name, "n": n, "fingers": "4 edge", "what": label, "grasps": grasps,
                     "seconds": round(secs, 4), "grasps_per_second": round(grasps / secs),
                     "form_closure_fraction": round(fc, 4)})
    concave = part.concave_vertices
    if len(concave):
        f2 = features.copy()
        f2[:, 0] = rng.choice(concave, grasps)
        isv = np.zeros_like(f2, dtype=bool)
        isv[:, 0] = True
        secs = timed(lambda: part.check_batch(f2, t, is_vertex=isv))
        rows.append({"part": name, "n": n, "fingers": "1 vertex + 3 edge", "what": "form", "grasps": grasps,
                     "seconds": round(secs, 4), "grasps_per_second": round(grasps / secs)})
    # The per-grasp Python loop, on a sample.
    sample = min(5000, grasps)
    fingers = [[f"e{features[g, j]}:{float(t[g, j])!r}" for j in range(4)] for g in range(sample)]
    secs = timed(lambda: [part.check(f) for f in fingers], repeat=1)
    rows.append({"part": name, "n": n, "fingers": "4 edge", "what": "python loop over Polygon.check",
                 "grasps": sample, "seconds": round(secs, 4), "grasps_per_second": round(sample / secs)})
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grasps", type=int, default=1_000_000)
    ap.add_argument("--out", default=str(HERE / "results" / "batch_check.json"))
    args = ap.parse_args()
    rng = np.random.default_rng(20261213)
    parts = [("random star 40-gon", star(40, rng))]
    real = ARCHIVE / "skimage-horse.json"
    if real.exists():
        outer = json.loads(real.read_text())[0]
        parts.append(("skimage-horse (outer contour)", Polygon(outer)))
    rows = []
    for name, part in parts:
        rows += bench_part(name, part, args.grasps, rng)
    rows += bench_part("integer comb, 20 teeth, t on a 1/16 grid", comb(20), args.grasps, rng, grid=16)
    for r in rows:
        print(f"{r['part']:32s} {r['fingers']:18s} {r['what']:32s} {r['grasps']:>8d} grasps "
              f"{r['seconds']:8.3f} s  {r['grasps_per_second']:>10,d} grasps/s")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    meta = {"command": "python benchmarks/batch_check.py --grasps %d" % args.grasps,
            "cpus": os.cpu_count(), "machine": platform.machine(), "python": platform.python_version(),
            "date": time.strftime("%Y-%m-%d")}
    out.write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n")
    print(f"recorded in {out}")


if __name__ == "__main__":
    main()
