"""Three-finger form-closure combinations of rectilinear parts (thesis 3.3.2 to 3.3.4).

Usage::

    .venv/bin/python benchmarks/rect_three_fingers.py [--quick] [--out benchmarks/results/rect_three_fingers.json]

For rectilinear combs (100 to 3200 edges) and random rectilinear staircases, times
``Polygon.count(max_fingers=3)`` (every three-finger type from coordinate comparisons:
two vertices compared pairwise, a vertex with two edges counted per vertex by binary
searches, two vertices with an edge and three vertices counted per vertex pair from
merge-sort trees and prefix tables) and ``write_grasps(max_fingers=3)`` to a new JSONL
file (up to 5 million records), and the loop (``algorithm="loop"``) where it finishes
quickly. Recorded, never asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from parts import comb, staircase, timed  # noqa: E402

HERE = Path(__file__).resolve().parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes only")
    ap.add_argument("--out", default=str(HERE / "results" / "rect_three_fingers.json"))
    args = ap.parse_args()
    parts = [("comb", t, comb(t)) for t in ([25, 100] if args.quick else [25, 100, 200, 400, 800])]
    parts += [("staircase", s, staircase(s)) for s in ([50] if args.quick else [50, 200, 400, 800])]
    rows = []
    for family, size, part in parts:
        counts, t_count = timed(lambda: part.count(max_fingers=3)["form"])
        written = t_write = None
        if sum(counts.values()) <= 5_000_000:
            with tempfile.TemporaryDirectory() as tmp:
                target = os.path.join(tmp, "out.jsonl")
                written, t_write = timed(lambda: part.write_grasps(target, max_fingers=3))
        loop = None
        if part.n <= 400:
            lc, loop = timed(lambda: part.count(max_fingers=3, algorithm="loop")["form"])
            assert lc == counts, (family, size)
        row = dict(family=family, size=size, edges=part.n, counts=counts, results=sum(counts.values()),
                   count_s=t_count, write_s=t_write, records=written, loop_s=loop)
        rows.append(row)
        print(json.dumps(row), flush=True)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(dict(machine=platform.machine(), cpus=os.cpu_count(), rows=rows), indent=1))


if __name__ == "__main__":
    main()
