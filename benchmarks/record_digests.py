"""SHA-256 digests of every record the engine writes for the example and benchmark parts.

A refactoring changes no behaviour when these digests are equal before and after it:

    .venv/bin/python benchmarks/record_digests.py --out before.json     # on the old build
    .venv/bin/python benchmarks/record_digests.py --out after.json      # on the new build
    .venv/bin/python benchmarks/record_digests.py --compare before.json after.json

Each entry streams one output (form, force, second-order, ranked, sampled and region
records in JSONL and CSV; counts, per-feature counts, witnesses, regions and checks as
canonical JSON) through a pipe into SHA-256, so no record file touches the disk. The
parts: ``examples/``, the families of the benchmark scripts (combs, random stars, convex
polygons, staircases, saws) at the sizes those scripts write records for, and the
polygon archive in ``../shared/parts`` when it is there. ``--quick`` keeps the small
parts only (about five minutes); ``--bench`` digests instead exactly what each benchmark
script computes and writes, at every size it runs (the outputs of
``enumerate_form.py``, ``enumerate_force.py``, ``enumerate_second_order.py``,
``rect_three_fingers.py``, ``regions.py``, ``feature_stats.py``, ``batch_check.py`` and
``stream_memory.py``; about an hour).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from immobilize import Polygon
from immobilize.io import read_part

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from enumerate_second_order import saw  # noqa: E402
from parts import comb, convex, staircase, star  # noqa: E402

ARCHIVE = HERE.parent.parent / "shared" / "parts" / "interesting-polygon-archive"


def piped(write) -> tuple[str, int]:
    """`(sha256, bytes)` of what `write(path)` writes to `path` (a FIFO)."""
    with tempfile.TemporaryDirectory() as d:
        fifo = os.path.join(d, "records")
        os.mkfifo(fifo)
        h, size = hashlib.sha256(), [0]

        def drain():
            with open(fifo, "rb") as f:
                while chunk := f.read(1 << 20):
                    h.update(chunk)
                    size[0] += len(chunk)

        t = threading.Thread(target=drain)
        t.start()
        try:
            write(fifo)
        finally:
            # A writer that failed before opening the FIFO leaves the reader waiting.
            if t.is_alive():
                try:
                    with open(fifo, "wb", opener=lambda p, fl: os.open(p, fl | os.O_NONBLOCK)):
                        pass
                except OSError:
                    pass
            t.join()
    return h.hexdigest(), size[0]


def canonical(x) -> str:
    def conv(o):
        if isinstance(o, np.ndarray):
            if o.dtype.names:
                return {n: conv(o[n]) for n in o.dtype.names}
            return o.tolist()
        if isinstance(o, (np.integer,)):
            return int(o)
        if isinstance(o, (np.floating, float)):
            return repr(float(o))
        if isinstance(o, dict):
            return {str(k): conv(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [conv(v) for v in o]
        return str(o) if not isinstance(o, (int, bool, type(None), str)) else o
    return json.dumps(conv(x), sort_keys=True)


def safe(fn):
    """`fn()`, or its error as a value: a panic or an error is behaviour to keep too."""
    try:
        return fn()
    except (Exception, BaseException) as e:  # pyo3's PanicException is a BaseException
        if isinstance(e, KeyboardInterrupt):
            raise
        return ["error", type(e).__name__, str(e)]


def digest_value(x) -> tuple[str, int]:
    b = canonical(x).encode()
    return hashlib.sha256(b).hexdigest(), len(b)


def plan(part: Polygon, size: str) -> list[tuple[str, object]]:
    """(name, job) pairs for one part; a job is a callable writing to a path, or a value
    callable (tagged "value")."""
    jobs: list[tuple[str, object]] = []
    w = part.write_grasps
    small = size == "small"
    jobs.append(("form.jsonl", lambda p: w(p, kind="form")))
    jobs.append(("force-0.25.jsonl", lambda p: w(p, kind="force", mu=0.25)))
    jobs.append(("force-1.jsonl", lambda p: w(p, kind="force", mu=1.0)))
    jobs.append(("second-order.jsonl", lambda p: w(p, kind="second-order")))
    jobs.append(("ranked-top100.jsonl", lambda p: w(p, top=100)))
    jobs.append(("sample-500.jsonl", lambda p: w(p, sample=500, seed=3)))
    jobs.append(("count", ("value", lambda: [part.count(k, mu=m) for k, m in
                                             (("form", None), ("force", 0.25), ("force", 1.0),
                                              ("force", 0), ("second-order", None))])))
    jobs.append(("feature-counts", ("value", lambda: part.feature_counts())))
    if small:
        jobs.append(("form.csv", lambda p: w(p, kind="form", format="csv")))
        jobs.append(("form-redundant.jsonl", lambda p: w(p, kind="form", include_redundant=True)))
        jobs.append(("force-0.3-redundant.csv",
                     lambda p: w(p, kind="force", mu=0.3, include_redundant=True, format="csv")))
        jobs.append(("force-0.jsonl", lambda p: w(p, kind="force", mu=0)))
        jobs.append(("second-order.csv", lambda p: w(p, kind="second-order", format="csv")))
        jobs.append(("ranked.jsonl", lambda p: w(p, rank="margin")))
        jobs.append(("ranked-min.csv", lambda p: w(p, min_margin=0.05, format="csv")))
        jobs.append(("form-3.jsonl", lambda p: w(p, kind="form", max_fingers=3)))
        jobs.append(("loop-counts", ("value", lambda: [
            part.count("form", algorithm="loop"), part.count("force", mu=0.5, algorithm="loop"),
            part.count("second-order", algorithm="loop")])))
        jobs.append(("arrays", ("value", lambda: [
            part.enumerate("form"), part.enumerate("force", mu=0.5), part.enumerate("second-order"),
            part.enumerate(top=20), part.enumerate(sample=50, seed=1),
            [b for b in part.iter_enumerate("form", batch_size=999)]])))
        diag = float(np.hypot(part.bbox[2] - part.bbox[0], part.bbox[3] - part.bbox[1]))
        eps = diag / 20
        jobs.append(("regions.jsonl", lambda p: part.write_regions(p, epsilon=eps)))
        jobs.append(("regions.csv", lambda p: part.write_regions(p, epsilon=eps, format="csv")))
        jobs.append(("regions-values", ("value", lambda: [
            part.count_regions(eps), part.regions(eps, max_fingers=3)])))

        def per_combination():
            rows = part.enumerate("form")[:60]
            out = []
            for r in rows:
                f = Polygon.feature_names(r)
                reg = safe(lambda: part.region(f))
                out.append([f, safe(lambda: [str(x) for x in part.witness(f)]),
                            safe(lambda: [str(x) for x in (part.witness(f, mu=0.2) or [])]),
                            reg if not isinstance(reg, dict) else
                            [reg["margin"], reg["region"], [str(x) for x in reg["witness"]]]])
                fingers = [str(x) for x in part.witness(f)]
                c = part.check(fingers, mu=0.3)
                out.append([c.form_closure, c.force_closure, c.second_order, c.margin])
            for r in part.enumerate("second-order")[:30]:
                f = Polygon.feature_names(r)
                out.append(safe(lambda: [str(x) for x in part.witness(f, kind="second-order")]))
            return out
        jobs.append(("per-combination", ("value", per_combination)))
    return jobs


def parts(quick: bool) -> list[tuple[str, Polygon, str]]:
    out = []
    for f in sorted((HERE.parent / "examples").glob("*.json")):
        out.append((f"examples/{f.name}", read_part(f), "small"))
    out += [(f"comb({t})", comb(t), "small") for t in (4, 10, 25)]
    out += [(f"star({n})", star(n), "small") for n in (20, 40, 60)]
    out += [("convex(100)", convex(100), "small"), ("staircase(20)", staircase(20), "small"),
            ("saw(50)", saw(50), "small")]
    if ARCHIVE.is_dir():
        for f in sorted(ARCHIVE.glob("*.json")):
            try:
                p = read_part(f)
            except Exception:  # archive files the readers refuse are not ours to digest
                continue
            out.append((f"archive/{f.name}", p, "small" if p.n <= 60 else "large"))
    if not quick:
        out += [(f"comb({t})", comb(t), "large") for t in (50, 100, 200)]
        out += [(f"star({n})", star(n), "large") for n in (80, 120, 200)]
        out += [("convex(200)", convex(200), "large"), ("convex(400)", convex(400), "large"),
                ("staircase(50)", staircase(50), "large"), ("saw(400)", saw(400), "large")]
    return out


def bench_plan() -> list[tuple[str, Polygon, list]]:
    """(name, part, jobs) for what the benchmark scripts compute and write (their sizes and
    their limits on what they write)."""
    fam = {"comb": comb, "star": star, "convex": convex, "staircase": staircase, "saw": saw}
    jobs: dict[tuple[str, int], list] = {}

    def add(f, size, name, job):
        jobs.setdefault((f, size), []).append((name, job))

    def value(fn):
        return ("value", fn)

    # enumerate_form.py: counts everywhere, records up to its write limits (edges).
    for f, sizes, limit in [("comb", [5, 10, 20, 25, 40, 50, 100, 200, 400, 800], 400),
                            ("star", [20, 40, 60, 80, 120, 200, 260, 300], 120),
                            ("convex", [50, 100, 200], 200), ("staircase", [10, 20, 50, 100], 200)]:
        for n in sizes:
            add(f, n, "form-count", lambda p: value(lambda: p.count("form")))
            add(f, n, "form.jsonl", lambda p, limit=limit: (lambda path: p.write_grasps(path)) if p.n <= limit else None)
    # enumerate_force.py
    for f, sizes, mus, limit in [("comb", [25, 50, 100, 200, 400, 800], {0.25: 3200, 1.0: 800}, 800),
                                 ("star", [40, 80, 120, 200], {0.25: 200, 1.0: 200}, 120)]:
        for n in sizes:
            for mu, largest in mus.items():
                add(f, n, f"force-{mu}-count", lambda p, mu=mu, largest=largest:
                    value(lambda: p.count("force", mu=mu)) if p.n <= largest else None)
                add(f, n, f"force-{mu}.jsonl", lambda p, mu=mu, largest=largest, limit=limit:
                    (lambda path: p.write_grasps(path, kind="force", mu=mu))
                    if p.n <= min(largest, limit) else None)
    # enumerate_second_order.py: records up to 3,000,000.
    for f, sizes in [("saw", [50, 100, 200, 400, 800, 1600]), ("comb", [25, 50, 100, 200, 400, 800]),
                     ("convex", [100, 200, 400, 800, 1600, 3200]), ("star", [50, 100, 200, 400])]:
        for n in sizes:
            add(f, n, "second-order-count", lambda p: value(lambda: p.count("second-order")))
            add(f, n, "second-order.jsonl", lambda p: (lambda path: p.write_grasps(path, kind="second-order"))
                if sum(p.count("second-order")["second-order"].values()) <= 3_000_000 else None)
    # rect_three_fingers.py: records up to 5,000,000.
    for f, sizes in [("comb", [25, 100, 200, 400, 800]), ("staircase", [50, 200, 400, 800])]:
        for n in sizes:
            add(f, n, "form-3-count", lambda p: value(lambda: p.count(max_fingers=3)))
            add(f, n, "form-3.jsonl", lambda p: (lambda path: p.write_grasps(path, max_fingers=3))
                if sum(p.count(max_fingers=3)["form"].values()) <= 5_000_000 else None)
    # regions.py: top 10 and 100, the full ranking up to 2,500,000; patches.
    for f, sizes in [("comb", [25, 50, 100, 200, 400]), ("convex", [100, 200, 400]), ("star", [50, 100, 200])]:
        for n in sizes:
            add(f, n, "top10-100", lambda p: value(lambda: [p.enumerate("form", top=10),
                                                             p.enumerate("form", top=100)]))
            add(f, n, "ranked.jsonl", lambda p: (lambda path: p.write_grasps(path, rank="margin"))
                if sum(p.count("form")["form"].values()) <= 2_500_000 else None)
    for f, sizes, eps_of in [("comb", [25, 50, 100], lambda p: 1.0),
                             ("star", [20, 40, 60], lambda p: float(np.hypot(p.bbox[2] - p.bbox[0],
                                                                             p.bbox[3] - p.bbox[1])) / 20)]:
        for n in sizes:
            add(f, n, "patch-counts", lambda p, e=eps_of: value(lambda: p.count_regions(e(p))))
            add(f, n, "regions.jsonl", lambda p, e=eps_of: (lambda path: p.write_regions(path, epsilon=e(p)))
                if sum(p.count_regions(e(p))["region"].values()) <= 5_000_000 else None)
    # feature_stats.py
    for f, sizes in [("comb", [25, 50, 100, 200, 400]), ("star", [60, 120, 200]), ("convex", [100, 200])]:
        for n in sizes:
            add(f, n, "feature-counts-sample", lambda p: value(lambda: [p.feature_counts(),
                                                                         p.enumerate("form", sample=1000, seed=1)]))
    # batch_check.py (on a tenth of its grasps) and stream_memory.py (the 1,600-edge comb, CSV).
    for f, n in [("star", 40), ("comb", 20)]:
        add(f, n, "check-batch", lambda p: value(lambda: _check_batch(p)))
    add("comb", 400, "form.csv", lambda p: lambda path: p.write_grasps(path, format="csv"))
    out = []
    for (f, n), js in jobs.items():
        out.append((f"{f}({n})", fam[f](n), js))
    return out


def _check_batch(part: Polygon, grasps: int = 100_000) -> list:
    rng = np.random.default_rng(20261213)
    features = rng.integers(0, part.n, (grasps, 4))
    t = rng.random((grasps, 4))
    return [part.check_batch(features, t, **kw) for kw in
            ({}, {"mu": 0.3}, {"second_order": True}, {"margin": True})]


def run_bench() -> dict:
    out = {}
    for name, part, js in bench_plan():
        t0 = time.perf_counter()
        for job_name, make in js:
            job = make(part)
            if job is None:
                continue
            out[f"bench {name} {job_name}"] = digest_job(job)
        print(f"{name:40s} {time.perf_counter() - t0:7.1f} s", flush=True)
    return out


def digest_job(job):
    """The digest of one job: a ``("value", f)`` pair digests ``f()``, anything else is
    piped; an error is the behaviour to keep, so it is recorded in place of the digest."""
    try:
        return digest_value(job[1]()) if isinstance(job, tuple) else piped(job)
    except BaseException as e:
        if isinstance(e, KeyboardInterrupt):
            raise
        return ["error", type(e).__name__, str(e)]


def run(quick: bool) -> dict:
    out = {}
    for name, part, size in parts(quick):
        t0 = time.perf_counter()
        for job_name, job in plan(part, size):
            out[f"{name} {job_name}"] = digest_job(job)
        print(f"{name:40s} {time.perf_counter() - t0:7.1f} s", flush=True)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--bench", action="store_true")
    ap.add_argument("--out")
    ap.add_argument("--compare", nargs=2, metavar=("BEFORE", "AFTER"))
    args = ap.parse_args()
    if args.compare:
        a, b = (json.loads(Path(p).read_text()) for p in args.compare)
        diff = sorted(k for k in a.keys() | b.keys() if a.get(k) != b.get(k))
        for k in diff:
            print(f"DIFFERS {k}: {a.get(k)} -> {b.get(k)}")
        print(f"{len(a)} and {len(b)} digests, {len(diff)} differ")
        sys.exit(1 if diff else 0)
    d = run_bench() if args.bench else run(args.quick)
    total = sum(v[1] for v in d.values() if isinstance(v, (list, tuple)) and len(v) == 2 and isinstance(v[1], int))
    print(f"{len(d)} digests of {total / 1e9:.2f} GB")
    if args.out:
        Path(args.out).write_text(json.dumps(d, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
