"""Peak memory while streaming form-closure records to a file.

Usage::

    .venv/bin/python benchmarks/stream_memory.py [--max-teeth 400] [--format csv]
        [--out benchmarks/results/stream_memory.json]

Each run is a fresh Python process that builds a rectilinear comb and calls
``Polygon.write_grasps`` (the engine writes every record, witness included, as it is
found); the parent reads the child's peak resident set size from ``getrusage``. The comb
with 400 teeth (1,600 edges) has 128.3 million minimal combinations, so the last run
streams more than 10^8 records. The file is deleted after each run. Recorded, never
asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent

CHILD = """
import resource, sys, time
sys.path.insert(0, {bench!r})
from parts import comb
part = comb({teeth})
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t0 = time.perf_counter()
n = part.write_grasps({path!r}, format={fmt!r})
print(n, time.perf_counter() - t0, base, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def run(teeth: int, fmt: str, tmp: Path) -> dict:
    path = tmp / f"comb{teeth}.{fmt}"
    code = CHILD.format(bench=str(HERE), teeth=teeth, path=str(path), fmt=fmt)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    records, seconds, base_kib, peak_kib = proc.stdout.split()
    base_kib, peak_kib = int(base_kib), int(peak_kib)
    size = path.stat().st_size
    path.unlink()
    return {"teeth": teeth, "edges": 4 * teeth, "records": int(records), "seconds": round(float(seconds), 2),
            "us_per_record": round(1e6 * float(seconds) / max(int(records), 1), 3),
            "file_bytes": size, "rss_before_mib": round(base_kib / 1024, 1),
            "peak_rss_mib": round(peak_kib / 1024, 1)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-teeth", type=int, default=400)
    ap.add_argument("--format", default="csv", choices=["csv", "jsonl"])
    ap.add_argument("--out", default=str(HERE / "results" / "stream_memory.json"))
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp())
    rows = []
    teeth = 25
    while teeth <= args.max_teeth:
        row = run(teeth, args.format, tmp)
        rows.append(row)
        print(f"comb {row['edges']:5d} edges: {row['records']:>12,d} records in {row['seconds']:8.1f}s "
              f"({row['us_per_record']:.2f} us/rec, {row['file_bytes'] / 2**30:6.2f} GiB), "
              f"peak RSS {row['rss_before_mib']:6.1f} -> {row['peak_rss_mib']:6.1f} MiB", flush=True)
        teeth *= 2
    meta = {"command": "python benchmarks/stream_memory.py" + (f" --max-teeth {args.max_teeth}"
                                                               if args.max_teeth != 400 else ""),
            "format": args.format, "cpus": os.cpu_count(), "python": platform.python_version(),
            "date": time.strftime("%Y-%m-%d"),
            "note": "rss_before: the child's peak after importing and building the part; "
                    "peak_rss: its peak after streaming every record"}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n")
    print(f"recorded in {out}")


if __name__ == "__main__":
    main()
