"""Exact finger wrenches of a polygon part, rebuilt from its vertex list.

Every input double is an exact dyadic rational, so ``Fraction(x)`` loses nothing.

* Orientation: the sign of the exact (doubled) signed area.
* Edge i runs from v_i to v_{i+1} (file order), d_i = v_{i+1} - v_i. Its inward normal is
  d_i turned a quarter toward the interior: (-d_y, d_x) for a counter-clockwise part,
  (d_y, -d_x) for a clockwise one. Unnormalised, |n| = |d|.
* Vertex i is concave (reflex) when the turn d_{i-1} x d_i has the sign opposite to the
  orientation; a straight angle (turn 0) is not concave.
* A finger on edge i at t: p = v_i + t d_i, wrench (n, p x n), torque about the origin.
  A finger at a concave vertex contributes the wrenches of both incident edge normals at
  that vertex.
* Coulomb friction mu: the cone edges n + mu d and n - mu d at the same point replace n
  (for a vertex finger, the four cone edges of both incident edges).

Fingers use the tuples of the binding contract: ``("e", i, num, den)`` and ``("v", i)``.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Iterable, Sequence

__all__ = [
    "ExactPolygon",
    "cross",
    "finger_t",
]


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def finger_t(f) -> Fraction:
    return Fraction(f[2], f[3])


class ExactPolygon:
    """A polygon with exact rational vertices (no validation beyond orientation)."""

    def __init__(self, vertices: Iterable[Sequence[float]]):
        self.v = [(Fraction(x), Fraction(y)) for x, y in vertices]
        self.n = len(self.v)
        area2 = sum(
            cross(self.v[i], self.v[(i + 1) % self.n]) for i in range(self.n)
        )
        if area2 == 0:
            raise ValueError("zero signed area")
        self.ccw = area2 > 0
        self.d = [
            (self.v[(i + 1) % self.n][0] - self.v[i][0],
             self.v[(i + 1) % self.n][1] - self.v[i][1])
            for i in range(self.n)
        ]
        if self.ccw:
            self.normal = [(-dy, dx) for dx, dy in self.d]
        else:
            self.normal = [(dy, -dx) for dx, dy in self.d]
        sgn = 1 if self.ccw else -1
        self.concave = [
            sgn * cross(self.d[i - 1], self.d[i]) < 0 for i in range(self.n)
        ]

    @property
    def orientation(self) -> str:
        return "ccw" if self.ccw else "cw"

    def concave_vertices(self) -> list[int]:
        return [i for i in range(self.n) if self.concave[i]]

    # -- contact points and force directions ------------------------------------------

    def point(self, finger):
        if finger[0] == "e":
            i = finger[1]
            t = finger_t(finger)
            (x, y), (dx, dy) = self.v[i], self.d[i]
            return (x + t * dx, y + t * dy)
        return self.v[finger[1]]

    def directions(self, edge: int, mu: Fraction | None):
        """Force directions of a finger on edge ``edge`` (normal, or the two cone edges)."""
        n = self.normal[edge]
        if mu is None:
            return [n]
        d = self.d[edge]
        return [
            (n[0] + mu * d[0], n[1] + mu * d[1]),
            (n[0] - mu * d[0], n[1] - mu * d[1]),
        ]

    def finger_edges(self, finger) -> list[int]:
        if finger[0] == "e":
            return [finger[1]]
        i = finger[1]
        if not self.concave[i]:
            raise ValueError(f"vertex {i} is not concave")
        return [(i - 1) % self.n, i]

    def finger_generators(self, finger, mu=None) -> list[tuple]:
        mu = None if mu is None else Fraction(mu)
        p = self.point(finger)
        out = []
        for e in self.finger_edges(finger):
            for f in self.directions(e, mu):
                out.append((f[0], f[1], cross(p, f)))
        return out

    def generators(self, fingers, mu=None) -> list[tuple]:
        """All generator wrenches of the fingers (mu None: frictionless)."""
        out = []
        for f in fingers:
            out.extend(self.finger_generators(f, mu))
        return out
