"""Benchmark parts, shared by the benchmark scripts."""

from __future__ import annotations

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
