"""Memory while streaming form-closure records to a file: flat, however many records.

Usage::

    .venv/bin/python benchmarks/stream_memory.py [--teeth 400] [--format csv]
        [--out benchmarks/results/stream_memory.json]

A fresh Python process builds a rectilinear comb and calls ``Polygon.write_grasps`` (the
engine writes every record, witness included, as it is found) while a thread samples,
every half second, the size of the output file and the process's resident set size
(``VmRSS``). The comb with 400 teeth (1,600 edges) has 128.3 million minimal
combinations, so the run streams more than 10^8 records. The structures that grow with
the part (the minimal combinations of three fingers, which decide the redundancy of
larger ones) are built before the four-finger records start; after that the resident
set stays flat while the file grows. The file is deleted afterwards. Recorded, never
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
import json, os, sys, threading, time
sys.path.insert(0, {bench!r})
from parts import comb
path = {path!r}
def rss():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
samples = []
done = threading.Event()
t0 = time.perf_counter()
def sample():
    while not done.wait(0.5):
        size = os.path.getsize(path) if os.path.exists(path) else 0
        samples.append((round(time.perf_counter() - t0, 2), size, round(rss(), 1)))
part = comb({teeth})
base = rss()
threading.Thread(target=sample, daemon=True).start()
n = part.write_grasps(path, format={fmt!r})
done.set()
print(json.dumps({{"records": n, "seconds": time.perf_counter() - t0, "rss_before_mib": base,
                  "file_bytes": os.path.getsize(path), "samples": samples}}))
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--teeth", type=int, default=400)
    ap.add_argument("--format", default="csv", choices=["csv", "jsonl"])
    ap.add_argument("--out", default=str(HERE / "results" / "stream_memory.json"))
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp())
    path = tmp / f"comb{args.teeth}.{args.format}"
    code = CHILD.format(bench=str(HERE), teeth=args.teeth, path=str(path), fmt=args.format)
    try:
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    finally:
        if path.exists():
            path.unlink()
    r = json.loads(proc.stdout)
    samples = r["samples"]
    bytes_per_record = r["file_bytes"] / max(r["records"], 1)
    print(f"comb {4 * args.teeth} edges: {r['records']:,d} records, {r['file_bytes'] / 2**30:.2f} GiB "
          f"in {r['seconds']:.1f} s ({1e6 * r['seconds'] / r['records']:.2f} us/record)")
    print(f"resident set: {r['rss_before_mib']:.1f} MiB after building the part")
    marks = [10**k for k in range(5, 10)]
    for mark in marks:
        hit = next((s for s in samples if s[1] / bytes_per_record >= mark), None)
        if hit:
            print(f"  after {mark:>13,d} records ({hit[0]:7.1f} s): {hit[2]:7.1f} MiB")
    peak = max((s[2] for s in samples), default=r["rss_before_mib"])
    print(f"  peak during the run: {peak:.1f} MiB")
    meta = {"command": "python benchmarks/stream_memory.py" + (f" --teeth {args.teeth}" if args.teeth != 400 else ""),
            "format": args.format, "cpus": os.cpu_count(), "python": platform.python_version(),
            "date": time.strftime("%Y-%m-%d"),
            "samples": "(seconds, file bytes, VmRSS MiB) every 0.5 s"}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"meta": meta, "result": r, "peak_rss_mib": peak}, indent=1) + "\n")
    print(f"recorded in {out}")


if __name__ == "__main__":
    main()
