"""Peak memory of `regions` (counts and listings) and of counts on large generic parts.

Usage::

    .venv/bin/python benchmarks/peak_memory.py [--stars 100,200,400,800] [--timeout 600]
        [--out benchmarks/results/peak_memory.json]

Every job is one fresh CLI process; its peak resident set size is the kernel's
``ru_maxrss`` of that child (``os.wait4``), its time the wall clock. Jobs:

- ``regions examples/bracket.json --epsilon E --count`` and ``-o FILE`` (a listing,
  streamed in groups of at most 65,536 records) for E = 4, 1, 0.5;
- ``enumerate STAR --count`` (form closure, every type) on random star polygons of n
  vertices (sorted random angles, radii 1 to 3: generic, no symmetry), the case issue 27
  reported at 15.4 GB for n = 2,000; a job over ``--timeout`` seconds is stopped and
  recorded as such.

Recorded, never asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
from parts import star  # noqa: E402

CLI = [sys.executable, "-m", "immobilize.cli"]


def run(args: list[str], timeout: float) -> dict:
    start = time.monotonic()
    proc = subprocess.Popen(CLI + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    stopped = False
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            break
        if time.monotonic() - start > timeout:
            os.killpg(proc.pid, signal.SIGKILL)
            pid, status, usage = os.wait4(proc.pid, 0)
            stopped = True
            break
        time.sleep(0.05)
    seconds = time.monotonic() - start
    out = proc.stdout.read().decode()[-400:]
    err = proc.stderr.read().decode()[-400:]
    return {"args": args, "seconds": round(seconds, 2), "peak_rss_mb": round(usage.ru_maxrss / 1024, 1),
            "status": "stopped at timeout" if stopped else os.waitstatus_to_exitcode(status),
            "stdout_tail": out.strip()[-200:], "stderr_tail": err.strip()[-200:]}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--stars", default="100,200,400,800")
    ap.add_argument("--epsilons", default="4,1,0.5")
    ap.add_argument("--timeout", type=float, default=600.0)
    ap.add_argument("--out", default=str(HERE / "results" / "peak_memory.json"))
    opts = ap.parse_args()
    bracket = str(ROOT / "examples" / "bracket.json")
    jobs = []
    with tempfile.TemporaryDirectory() as tmp:
        for eps in opts.epsilons.split(","):
            jobs.append(run(["regions", bracket, "--epsilon", eps, "--count"], opts.timeout))
            listing = os.path.join(tmp, "regions.jsonl")
            job = run(["regions", bracket, "--epsilon", eps, "-o", listing], opts.timeout)
            job["file_mb"] = round(os.path.getsize(listing) / 2**20, 1) if os.path.exists(listing) else None
            jobs.append(job)
        for n in [int(x) for x in opts.stars.split(",") if x]:
            path = os.path.join(tmp, f"star{n}.json")
            Path(path).write_text(json.dumps({"type": "polygon", "vertices": star(n).vertices.tolist()}))
            job = run(["enumerate", path, "--count"], opts.timeout)
            job["args"][1] = f"star{n}.json"
            jobs.append(job)
    for j in jobs:
        print(f"{' '.join(j['args']):60s} {j['seconds']:8.2f} s {j['peak_rss_mb']:9.1f} MB  {j['status']}")
    Path(opts.out).parent.mkdir(parents=True, exist_ok=True)
    Path(opts.out).write_text(json.dumps({
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform()},
        "date": time.strftime("%Y-%m-%d"),
        "jobs": jobs,
    }, indent=1) + "\n")


if __name__ == "__main__":
    main()
