#!/usr/bin/env bash
# Runs every benchmark and records its numbers under benchmarks/results/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
.venv/bin/python benchmarks/batch_check.py "$@"
.venv/bin/python benchmarks/enumerate_form.py
.venv/bin/python benchmarks/enumerate_force.py
.venv/bin/python benchmarks/enumerate_second_order.py
.venv/bin/python benchmarks/regions.py
.venv/bin/python benchmarks/feature_stats.py
.venv/bin/python benchmarks/rect_three_fingers.py
.venv/bin/python benchmarks/validation.py
