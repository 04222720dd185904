"""Benchmark parts and timing, shared by the benchmark scripts."""

from __future__ import annotations

import time

import numpy as np

from immobilize import Polygon


def comb(teeth: int) -> Polygon:
    """A rectilinear integer comb: parallel edges and collinear runs everywhere."""
    w = 2 * teeth - 1
    v = [(0, 0), (w, 0), (w, 3)]
    for k in range(teeth - 1):
        x = w - 2 * k - 1
        v += [(x, 3), (x, 1), (x - 1, 1), (x - 1, 3)]
    v.append((0, 3))
    return Polygon(np.array(v, dtype=float))


def star(n: int, rng: np.random.Generator | int = 1) -> Polygon:
    """A random star-shaped n-gon around the origin."""
    rng = np.random.default_rng(rng) if isinstance(rng, int) else rng
    ang = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
    r = rng.uniform(1.0, 3.0, n)
    return Polygon(np.c_[r * np.cos(ang), r * np.sin(ang)])


def convex(n: int, seed: int = 2) -> Polygon:
    """A random convex n-gon (on an ellipse): no concave vertex, four-edge grasps only."""
    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
    return Polygon(np.c_[1.5 * np.cos(ang), np.sin(ang)])


def staircase(steps: int, seed: int = 3) -> Polygon:
    """A random rectilinear staircase-sided part: concave vertices of all four kinds."""
    rng = np.random.default_rng(seed)
    xs = np.cumsum(rng.integers(1, 4, steps + 1)).astype(float)
    low = rng.integers(0, 6, steps).astype(float)
    high = low + rng.integers(6, 12, steps)
    v = []
    for i in range(steps):
        v += [(xs[i], low[i]), (xs[i + 1], low[i])]
    for i in reversed(range(steps)):
        v += [(xs[i + 1], high[i]), (xs[i], high[i])]
    out = [v[0]]
    for p in v[1:]:
        if p != out[-1]:
            out.append(p)
    return Polygon(np.array(out))


def timed(fn):
    """`(fn(), seconds)`."""
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0
