"""Independent reference for the wrench-space quality (Ferrari and Canny's epsilon).

Shares no code with the engine (it never imports ``immobilize``). The definition is the
one of docs/theory.md ("Quality"): every contact presses with a unit force; a
frictionless finger on an edge gives ``(n, (p - c) x n / rho)`` with ``n`` the inward unit
normal, ``p`` the contact, ``c`` the area centroid and ``rho`` the largest distance from
``c`` to a vertex; a finger at a concave vertex gives the wrenches of both its edges'
normals; with friction ``mu`` each normal is replaced by the two edges of its cone,
``(n +- mu d) / sqrt(1 + mu^2)`` (``d`` the unit edge direction). The quality is the
radius of the largest ball about the origin inside the convex hull of these wrenches.

How it is computed here, differently from the engine (doubles, every triple of
wrenches tried as a facet):

* the geometry is exact: ``fractions.Fraction`` coordinates, the exact area centroid,
  exact contact points and squared lengths; the square roots (unit normals, ``rho``,
  the friction factor) are taken with ``decimal`` at 50 digits;
* the hull is Qhull's (``scipy.spatial.ConvexHull``) on the wrenches rounded to doubles
  once; the ball's radius is the smallest distance from the origin to a facet plane
  (Qhull's unit-normal equations), 0 when the origin is outside a facet, when Qhull
  finds the hull flat (fewer than four affinely independent wrenches), or when some
  wrench is repeated so that Qhull cannot build it.
"""

from __future__ import annotations

import decimal
from fractions import Fraction

import numpy as np
from scipy.spatial import ConvexHull, QhullError

_CTX = decimal.Context(prec=50)


def _dec(x: Fraction) -> decimal.Decimal:
    return _CTX.divide(decimal.Decimal(x.numerator), decimal.Decimal(x.denominator))


def _sqrt(x: Fraction) -> decimal.Decimal:
    return _CTX.sqrt(_dec(x))


def _orientation(V) -> int:
    a2 = sum(V[i][0] * V[(i + 1) % len(V)][1] - V[(i + 1) % len(V)][0] * V[i][1] for i in range(len(V)))
    return 1 if a2 > 0 else -1


def centroid(V) -> tuple[Fraction, Fraction]:
    """The exact area centroid of the polygon ``V`` (Fractions)."""
    n = len(V)
    a2 = cx = cy = Fraction(0)
    for i in range(n):
        (x0, y0), (x1, y1) = V[i], V[(i + 1) % n]
        w = x0 * y1 - x1 * y0
        a2 += w
        cx += (x0 + x1) * w
        cy += (y0 + y1) * w
    return cx / (3 * a2), cy / (3 * a2)


def contact_wrenches(vertices, fingers, mu=0) -> list[tuple[float, float, float]]:
    """The unit contact wrenches of ``fingers`` (``[(kind, index, t)]`` with kind ``"e"``
    or ``"v"``, ``t`` a Fraction for edges) on the polygon ``vertices``, rounded to
    doubles at the end."""
    V = [(Fraction(x), Fraction(y)) for x, y in vertices]
    n = len(V)
    sigma = _orientation(V)
    cx, cy = centroid(V)
    rho = _sqrt(max((x - cx) ** 2 + (y - cy) ** 2 for x, y in V))
    mu = Fraction(mu)
    k = 1 / _sqrt(1 + mu * mu)
    out = []

    def add(px, py, e):
        (ax, ay), (bx, by) = V[e], V[(e + 1) % n]
        dx, dy = bx - ax, by - ay
        length = _sqrt(dx * dx + dy * dy)
        tx, ty = _dec(dx) / length, _dec(dy) / length
        nx, ny = (-ty, tx) if sigma > 0 else (ty, -tx)
        rx, ry = _dec(px - cx) / rho, _dec(py - cy) / rho
        forces = [(nx, ny)] if mu == 0 else [
            (k * (nx + _dec(mu) * tx), k * (ny + _dec(mu) * ty)),
            (k * (nx - _dec(mu) * tx), k * (ny - _dec(mu) * ty))]
        for fx, fy in forces:
            out.append((float(fx), float(fy), float(rx * fy - ry * fx)))

    for kind, i, t in fingers:
        if kind == "e":
            (ax, ay), (bx, by) = V[i], V[(i + 1) % n]
            t = Fraction(t)
            add(ax + t * (bx - ax), ay + t * (by - ay), i)
        else:
            add(V[i][0], V[i][1], (i - 1) % n)
            add(V[i][0], V[i][1], i)
    return out


def hull_epsilon(points) -> float:
    """The radius of the largest ball about the origin inside the hull of ``points``."""
    P = np.asarray(points, dtype=float)
    if len(P) < 4:
        return 0.0
    try:
        hull = ConvexHull(P)
    except QhullError:
        return 0.0  # flat: no ball fits
    # Qhull's facets: normal . x + offset <= 0 inside, unit normals.
    dist = -hull.equations[:, 3]
    return max(0.0, float(dist.min()))


def quality(vertices, fingers, mu=0) -> float:
    """The quality of a placement (see the module)."""
    return hull_epsilon(contact_wrenches(vertices, fingers, mu))
