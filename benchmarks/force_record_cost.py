"""Cost per force-closure record: ``write_grasps(kind="force")`` of one benchmark part to
a JSONL file, for instruction counts under valgrind (steadier than times on a shared
machine).

    valgrind --tool=cachegrind --cache-sim=no .venv/bin/python benchmarks/force_record_cost.py star80 1/4
    valgrind --tool=cachegrind --cache-sim=no .venv/bin/python benchmarks/force_record_cost.py none 1/4

``none`` builds a 6-vertex star and writes nothing: the Python start-up to subtract.
Parts: ``star80`` (``parts.star(80)``), ``comb50`` (``parts.comb(50)``). Prints the
number of records. Results: benchmarks/RESULTS.md, "A cheaper region search".
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from parts import comb, star  # noqa: E402

PARTS = {"star80": lambda: star(80), "comb50": lambda: comb(50), "none": lambda: star(6)}


def main(argv: list[str]) -> None:
    name, mu = argv[1], argv[2]
    part = PARTS[name]()
    if name == "none":
        return
    with tempfile.TemporaryDirectory() as d:
        print(part.write_grasps(Path(d) / "force.jsonl", kind="force", mu=mu))


if __name__ == "__main__":
    main(sys.argv)
