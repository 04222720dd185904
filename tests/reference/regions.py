"""Brute-force reference for independent form-closure regions (thesis chapter 7).

Everything here is exact (``fractions.Fraction`` and the integer simplex of
``exact_lp``) except the few float formulas that *define* the public contract (edge
lengths, patch break points), which are evaluated with exactly the float operations the
engine is to copy, and then taken exactly. The module shares no code with the engine
(it never imports ``immobilize``): wrenches come from ``wrenches.ExactPolygon``, positive
span from ``exact_lp.positively_spans``, the minimal multisets from
``enumerate_form.enumerate_form``.

Regions
-------
A *feature multiset* is as in ``enumerate_form``: edges ``e<i>`` (an edge may appear
twice, one finger each) and concave vertices ``v<i>``. A *region* gives every edge
finger one closed interval ``[t_min, t_max]`` of its edge parameter (``p = v_i + t d_i``)
and vertex fingers nothing. The region *holds* when every placement with each edge
finger anywhere in its closed interval is in form closure (the wrenches positively span
R^3). Intervals with ``t_min == t_max`` (a point) are allowed; so are the end points
``t = 0`` and ``t = 1`` (patch 0 starts at the vertex): a finger there is the finger at
the end point of the edge *with that edge's normal* (the conservative convention).

Why the corners suffice (and in fact two of them)
-------------------------------------------------
G fails to positively span R^3 iff some c != 0 has ``c . g >= 0`` for every g in G
(Gordan / Farkas). A finger on edge e at t has the single wrench
``g(t) = (n, a x n) + t (0, 0, d x n)`` (a the start vertex, d the edge vector, n the
unnormalised inward normal); its force part does not depend on t and its torque is
affine in t with slope ``d x n = +|d|^2`` on a counter-clockwise part and ``-|d|^2`` on
a clockwise one: the same sign for every edge. Vertex wrenches are fixed. Suppose some
placement t in the box fails, with c = (c_x, c_y, c_tau):

* c_tau = 0: the conditions ``(c_x, c_y) . n >= 0`` do not involve t at all, so every
  corner (indeed every placement) fails too;
* c_tau != 0: scale it to +1 or -1. Each edge finger j enters exactly one condition,
  ``(c_x, c_y) . n_j + c_tau * tau_j(t_j) >= 0``, which is monotone in t_j alone. Moving
  every t_j to the end of its interval that makes ``c_tau * tau_j`` largest keeps every
  condition true: that corner fails as well. Since all slopes have one sign, this
  corner is "every finger at t_min" or "every finger at t_max".

Hence a box holds iff its 2^k corners hold, iff just the two *extreme corners* (all
t_min, all t_max) hold. This is stronger than, and independent of, the multilinearity
argument of REFERENCE-NOTES.md (which is only immediate for four generators).
``region_holds`` tests all 2^k corners (the extreme two first, so failures are cheap),
and raises AssertionError if the extreme two hold but another corner fails, or if a
random interior sample fails while the corners hold (either would refute the theory).
``box_lp_holds`` decides the same question a third way, by one exact LP per sign of
c_tau on the joint linear system in (c_x, c_y, t) and an exact 2-D test of the normals;
it returns a failing placement as a certificate.

Patches (float conventions the engine copies bit for bit)
---------------------------------------------------------
Edge i runs from v_i to v_{i+1} (file order); ``dx, dy`` are the float differences,
``length = math.sqrt(dx*dx + dy*dy)`` (in that order), and for epsilon > 0
``t_k = (float(k) * epsilon) / length``. Patch k of edge i is the closed interval
``[t_k, t_{k+1}]`` for ``k = 0 .. K_i - 1`` with K_i the number of k >= 0 with
``t_{k+1} <= 1.0`` (the leftover piece shorter than epsilon at the far end is dropped).
Halving epsilon refines every patch exactly: ``float(2k) * (epsilon/2)`` is the rounding
of the same real number as ``float(k) * epsilon``, so break point 2k at epsilon/2 equals
break point k at epsilon, bit for bit, and patch k splits into patches 2k and 2k+1.

``patch_regions`` loops over every minimal form-closure multiset with an edge finger and
every assignment of patches (for an edge that appears twice, patch indices p <= p'; the
same patch twice is allowed) and keeps those whose patch box holds. No pruning beyond
the early exit of the corner loop.

Margins (length units)
----------------------
The margin of a region is its smallest half-width over edge fingers in length units,
``(t_max - t_min) / 2 * length_i`` (float length as above, taken exactly).
``best_margin_lower_bound`` searches regions of common half-width delta centred on a
grid (see its docstring) and returns the best margin found: a lower bound on the best
margin of the combination. ``placement_radius_check`` tests a claimed L-infinity radius
of robustness around one placement from both sides.
"""

from __future__ import annotations

import itertools
import math
import random
from fractions import Fraction

from .enumerate_form import _parse, canonical, enumerate_form, FormReference
from .exact_lp import INFEASIBLE, OPTIMAL, maximize, positively_spans
from .wrenches import ExactPolygon, cross

__all__ = [
    "edge_length",
    "patch_breaks",
    "patch_count",
    "corner_placements",
    "placement_holds",
    "region_holds",
    "corners_hold",
    "extreme_corners_hold",
    "box_lp_holds",
    "patch_regions",
    "region_margin",
    "best_margin_region",
    "best_margin_lower_bound",
    "placement_radius_check",
]

# Interior limit of the margin search: intervals must lie in [END, 1 - END].
END = Fraction(1, 2 ** 30)


# ------------------------------------------------------------------------------------
# float conventions (the contract) and exact helpers
# ------------------------------------------------------------------------------------

def _floats(vertices):
    return [(float(x), float(y)) for x, y in vertices]


def edge_length(vertices, i: int) -> float:
    """``math.sqrt(dx*dx + dy*dy)`` with the float differences of edge i (file order)."""
    V = _floats(vertices)
    n = len(V)
    (x0, y0), (x1, y1) = V[i], V[(i + 1) % n]
    dx = x1 - x0
    dy = y1 - y0
    return math.sqrt(dx * dx + dy * dy)


def patch_breaks(vertices, epsilon: float, i: int) -> list[float]:
    """Break points ``t_0 .. t_K`` of edge i (K = number of patches; t_0 = 0.0)."""
    epsilon = float(epsilon)
    if not epsilon > 0:
        raise ValueError("epsilon must be positive")
    length = edge_length(vertices, i)
    out = [(float(0) * epsilon) / length]
    k = 0
    while True:
        t_next = (float(k + 1) * epsilon) / length
        if not t_next <= 1.0:
            break
        out.append(t_next)
        k += 1
    return out


def patch_count(vertices, epsilon: float, i: int) -> int:
    return len(patch_breaks(vertices, epsilon, i)) - 1


def _ep(vertices) -> ExactPolygon:
    return vertices if isinstance(vertices, ExactPolygon) else ExactPolygon(vertices)


def _finger(name: str, t):
    kind, i = _parse(name)
    if kind == "v":
        assert t is None, (name, t)
        return ("v", i)
    t = Fraction(t)
    return ("e", i, t.numerator, t.denominator)


def _edge_slots(features) -> list[int]:
    return [j for j, f in enumerate(features) if _parse(f)[0] == "e"]


def _check_intervals(features, intervals):
    assert len(features) == len(intervals), (features, intervals)
    out = []
    for f, iv in zip(features, intervals):
        if _parse(f)[0] == "v":
            assert iv is None, (f, iv)
            out.append(None)
        else:
            lo, hi = Fraction(iv[0]), Fraction(iv[1])
            assert 0 <= lo <= hi <= 1, (f, iv)
            out.append((lo, hi))
    return out


def placement_holds(EP, features, ts) -> bool:
    """One placement (``ts`` aligned with ``features``, None for vertices) is in form
    closure: exact positive span of its wrenches."""
    EP = _ep(EP)
    return positively_spans(EP.generators([_finger(f, t) for f, t in zip(features, ts)]))


def corner_placements(features, intervals, extreme_first=True):
    """All 2^k corner placements (t lists aligned with ``features``); with
    ``extreme_first`` the all-t_min and all-t_max corners come first."""
    iv = _check_intervals(features, intervals)
    slots = _edge_slots(features)
    k = len(slots)
    seen = set()
    order = []
    if extreme_first:
        order += [(0,) * k, (1,) * k]
    order += list(itertools.product((0, 1), repeat=k))
    for bits in order:
        ts = [None] * len(features)
        for j, b in zip(slots, bits):
            ts[j] = iv[j][b]
        key = tuple(ts)
        if key in seen:
            continue
        seen.add(key)
        yield ts


def _extreme(features, intervals):
    iv = _check_intervals(features, intervals)
    lows = [None if x is None else x[0] for x in iv]
    highs = [None if x is None else x[1] for x in iv]
    return lows, highs


def extreme_corners_hold(vertices, features, intervals) -> bool:
    """The two extreme corners (every finger at t_min; every finger at t_max) hold.
    Equivalent to the whole box holding (module docstring)."""
    EP = _ep(vertices)
    lows, highs = _extreme(features, intervals)
    return placement_holds(EP, features, lows) and placement_holds(EP, features, highs)


def corners_hold(vertices, features, intervals) -> bool:
    """All 2^k corners hold (no early cross-check; plain loop, for self-tests)."""
    EP = _ep(vertices)
    return all(placement_holds(EP, features, ts)
               for ts in corner_placements(features, intervals, extreme_first=False))


def _random_inside(rng, lo, hi):
    if lo == hi:
        return lo
    return lo + (hi - lo) * Fraction(rng.randrange(1, 2 ** 20), 2 ** 20)


def region_holds(vertices, features, intervals, samples: int = 0, rng=None,
                 corners: str = "all") -> bool:
    """Exact: every placement of the closed box ``intervals`` is in form closure.

    ``intervals`` is aligned with ``features``: ``(t_min, t_max)`` (floats or Fractions,
    0 <= t_min <= t_max <= 1) for edge fingers, ``None`` for vertex fingers.
    ``corners="all"`` tests every one of the 2^k corners (the two extreme corners first,
    early exit on the first failure; AssertionError if the extreme two hold and another
    fails); ``corners="extreme"`` tests only the two extreme corners (equivalent, by the
    argument in the module docstring; used by the margin search for speed).
    ``samples > 0``: when the corners hold, that many random interior placements (exact
    dyadic rationals strictly inside each non-degenerate interval) are tested too and
    must hold (AssertionError otherwise).
    """
    EP = _ep(vertices)
    features = list(features)
    if corners == "extreme":
        ok = extreme_corners_hold(EP, features, intervals)
    elif corners == "all":
        ok = True
        for idx, ts in enumerate(corner_placements(features, intervals)):
            if not placement_holds(EP, features, ts):
                if idx >= 2:
                    raise AssertionError(
                        f"extreme corners hold but corner {ts} fails: {features} "
                        f"{intervals} (the two-corner theorem is broken)")
                ok = False
                break
    else:
        raise ValueError(corners)
    if ok and samples:
        rng = rng if isinstance(rng, random.Random) else random.Random(rng)
        iv = _check_intervals(features, intervals)
        for _ in range(samples):
            ts = [None if x is None else _random_inside(rng, *x) for x in iv]
            if not placement_holds(EP, features, ts):
                raise AssertionError(
                    f"corners hold but the interior placement {ts} fails: "
                    f"{features} {intervals}")
    return ok


def box_lp_holds(vertices, features, intervals):
    """Third, independent decision of "the box holds": ``(True, None)`` or
    ``(False, failing placement)``.

    The box fails iff some c != 0 has ``c . g >= 0`` for every wrench g of some
    placement in it. With c_tau = 0 that is a statement about the normals alone
    (decided by the exact 2-D positive span of the force parts); with c_tau = +-1 it is
    the linear system ``(c_x, c_y) . n_i + sigma tau_i(t) >= 0`` in (c_x, c_y, t) with t
    in the box (exact LP feasibility, one LP per sigma). A feasible point gives the
    failing placement, re-verified with ``positively_spans``.
    """
    EP = _ep(vertices)
    features = list(features)
    iv = _check_intervals(features, intervals)
    # rows: (n, tau0, slot or None, slope) per generator, tau = tau0 + slope * s
    rows = []
    slots = []
    normals = []
    for j, (f, x) in enumerate(zip(features, iv)):
        kind, i = _parse(f)
        if kind == "v":
            for g in EP.finger_generators(("v", i)):
                rows.append(((g[0], g[1]), g[2], None, 0))
                normals.append((g[0], g[1]))
        else:
            a, d, nn = EP.v[i], EP.d[i], EP.normal[i]
            lo, hi = x
            slope = cross(d, nn)
            tau_lo = cross(a, nn) + lo * slope
            rows.append((nn, tau_lo, len(slots), slope))
            slots.append((j, lo, hi))
            normals.append(nn)
    if not positively_spans(normals, d=2):
        # c = (c_f, 0) with c_f . n >= 0 for all n: every placement fails; any corner
        lows, _ = _extreme(features, intervals)
        return False, lows
    k = len(slots)
    for sigma in (1, -1):
        # variables: p1, p2, q1, q2 (c_f = p - q), s_0..s_{k-1} (t_j = lo_j + s_j)
        A_ub, b_ub = [], []
        for nn, tau_lo, slot, slope in rows:
            r = [-nn[0], -nn[1], nn[0], nn[1]] + [0] * k
            if slot is not None:
                r[4 + slot] = -sigma * slope
            A_ub.append(r)
            b_ub.append(sigma * tau_lo)
        for m, (_, lo, hi) in enumerate(slots):
            r = [0] * (4 + k)
            r[4 + m] = 1
            A_ub.append(r)
            b_ub.append(hi - lo)
        res = maximize([0] * (4 + k), A_ub=A_ub, b_ub=b_ub)
        if res.status == INFEASIBLE:
            continue
        assert res.status == OPTIMAL
        x = res.x
        cf = (x[0] - x[2], x[1] - x[3])
        ts = [None] * len(features)
        for m, (j, lo, hi) in enumerate(slots):
            ts[j] = lo + x[4 + m]
            assert lo <= ts[j] <= hi
        G = EP.generators([_finger(f, t) for f, t in zip(features, ts)])
        c = (cf[0], cf[1], Fraction(sigma))
        assert all(c[0] * g[0] + c[1] * g[1] + c[2] * g[2] >= 0 for g in G)
        assert not positively_spans(G)
        return False, ts
    return True, None


# ------------------------------------------------------------------------------------
# patches
# ------------------------------------------------------------------------------------

def _patch_choices(features, counts):
    """Per canonical multiset: every patch index tuple (aligned, None for vertices),
    p <= p' for an edge that appears twice."""
    groups = []  # (positions, edge index)
    j = 0
    while j < len(features):
        kind, i = _parse(features[j])
        if kind == "v":
            j += 1
            continue
        pos = [j]
        while j + len(pos) < len(features) and features[j + len(pos)] == features[j]:
            pos.append(j + len(pos))
        groups.append((pos, i))
        j += len(pos)
    per_group = [list(itertools.combinations_with_replacement(range(counts[i]), len(pos)))
                 for pos, i in groups]
    for combo in itertools.product(*per_group):
        out = [None] * len(features)
        for (pos, _), ps in zip(groups, combo):
            for q, p in zip(pos, ps):
                out[q] = p
        yield tuple(out)


def patch_intervals(breaks, features, patch_tuple):
    out = []
    for f, p in zip(features, patch_tuple):
        if p is None:
            out.append(None)
        else:
            b = breaks[_parse(f)[1]]
            out.append((Fraction(b[p]), Fraction(b[p + 1])))
    return out


def patch_regions(vertices, epsilon: float, max_fingers: int = 4, multisets=None):
    """Every (canonical features, patch index tuple) whose closed patch box holds, over
    the minimal form-closure multisets (``enumerate_form``) with an edge finger.

    ``multisets`` (optional) restricts the loop to the given canonical multisets (they
    must be minimal form-closure ones; used by self-tests)."""
    V = _floats(vertices)
    EP = ExactPolygon(V)
    n = EP.n
    breaks = [patch_breaks(V, epsilon, i) for i in range(n)]
    counts = [len(b) - 1 for b in breaks]
    if multisets is None:
        FR = FormReference(V)
        multisets = [ms for ms, red, _ in enumerate_form(FR, max_fingers) if not red]
    out = set()
    for ms in multisets:
        ms = canonical(ms)
        if not _edge_slots(ms):
            continue
        for pt in _patch_choices(ms, counts):
            if region_holds(EP, ms, patch_intervals(breaks, ms, pt)):
                out.add((ms, pt))
    return out


# ------------------------------------------------------------------------------------
# margins
# ------------------------------------------------------------------------------------

def region_margin(vertices, features, intervals) -> Fraction | float:
    """Exact smallest half-width in length units (math.inf without edge fingers)."""
    iv = _check_intervals(features, intervals)
    best = None
    for f, x in zip(features, iv):
        if x is None:
            continue
        m = (x[1] - x[0]) / 2 * Fraction(edge_length(vertices, _parse(f)[1]))
        best = m if best is None else min(best, m)
    return math.inf if best is None else best


def _float_up(x: Fraction) -> float:
    f = float(x)
    if Fraction(f) < x:
        f = math.nextafter(f, math.inf)
    return f


def _float_down(x: Fraction) -> float:
    f = float(x)
    if Fraction(f) > x:
        f = math.nextafter(f, -math.inf)
    return f


def best_margin_region(vertices, features, grid: int = 8, steps: int = 30):
    """(margin, intervals) of the best region found by the grid search, or
    (0.0, None) when none holds even with half-width 0; (inf, [None...]) for vertex-only
    multisets.

    Search. Let U = min over edge fingers of length_i / 2 (exact) and
    delta_j = U j / 2^steps (j = 0 .. 2^steps). A *centre kind* per edge finger is a grid
    centre ``c = (m + 0.5) / grid`` (m = 0 .. grid-1) or one of the two end kinds whose
    interval touches ``END = 2^-30`` resp. ``1 - END``. For half-width delta the
    finger's interval is ``[c - h, c + h]`` (h = delta / length_i), resp.
    ``[END, END + 2h]`` and ``[1 - END - 2h, 1 - END]``, with the end points rounded
    inward to doubles; it counts only if it lies within [END, 1 - END]. For every
    combination of kinds (unordered for an edge that appears twice) "the region holds at
    delta_j" is monotone in j (nested boxes), so its largest holding j is found exactly
    by bisection on the lattice; a combination is bisected only if it holds at the
    lattice point above the best so far (one test otherwise). Each test is
    ``region_holds(corners="extreme")``; the winning region is re-checked with all
    corners. The answer is the best combination's exact lattice threshold, so refining
    the grid by a factor 3 (grid g's centres are among grid 3g's) never lowers it.
    Cost: about (grid + 2)^k region tests (2 LPs each) for k edge fingers.
    """
    V = _floats(vertices)
    EP = ExactPolygon(V)
    features = list(features)
    slots = _edge_slots(features)
    if not slots:
        return math.inf, [None] * len(features)
    lengths = {j: Fraction(edge_length(V, _parse(features[j])[1])) for j in slots}
    U = min(lengths.values()) / 2
    N = 2 ** steps
    kinds = ["lo", "hi"] + list(range(grid))

    def interval(kind, h):
        if kind == "lo":
            lo, hi = END, END + 2 * h
        elif kind == "hi":
            lo, hi = 1 - END - 2 * h, 1 - END
        else:
            c = Fraction(2 * kind + 1, 2 * grid)
            lo, hi = c - h, c + h
        lo, hi = _float_up(lo), _float_down(hi)
        if lo > hi or lo < END or hi > 1 - END:
            return None
        return (lo, hi)

    def region(combo, j):
        delta = U * j / N
        iv = [None] * len(features)
        for s, kind in zip(slots, combo):
            x = interval(kind, delta / lengths[s])
            if x is None:
                return None
            iv[s] = x
        return iv

    def holds(combo, j):
        iv = region(combo, j)
        return iv is not None and region_holds(EP, features, iv, corners="extreme")

    # kind choices per slot; an edge appearing twice gets unordered pairs
    groups = []
    for s in slots:
        if groups and features[groups[-1][-1]] == features[s]:
            groups[-1].append(s)
        else:
            groups.append([s])
    per_group = [list(itertools.combinations_with_replacement(kinds, len(g)))
                 for g in groups]
    best_j, best_combo = -1, None
    for choice in itertools.product(*per_group):
        combo = tuple(k for part in choice for k in part)
        j = best_j + 1
        if j > N or not holds(combo, j):
            continue
        lo, hi = j, N + 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if holds(combo, mid):
                lo = mid
            else:
                hi = mid
        best_j, best_combo = lo, combo
    if best_combo is None:
        return 0.0, None
    iv = region(best_combo, best_j)
    assert region_holds(EP, features, iv, corners="all")
    return _float_down(Fraction(region_margin(V, features, iv))), iv


def best_margin_lower_bound(vertices, features, grid: int = 8, steps: int = 30) -> float:
    """A lower bound on the best margin of the combination ``features`` (length units):
    the margin of the best holding region found by ``best_margin_region`` (0.0 if none,
    math.inf for vertex-only multisets). The engine's best margin must be >= this, up to
    a relative 1e-6. Keep it to small multisets: cost ~ (grid + 2)^k."""
    return best_margin_region(vertices, features, grid, steps)[0]


def placement_radius_check(vertices, fingers, margin):
    """Test a claimed robustness margin m of one placement from both sides.

    ``fingers``: ``[(feature, t), ...]`` (t float or Fraction for edges, None for
    vertices). Box below: every edge finger in ``t +- m (1 - 10^-9) / length_i``; box
    above: half-width ``m (1 + 10^-6)`` (both factors exact rationals). Returns
    ``(holds_below, fails_above)``: whether the box below holds, and whether the box
    above fails (some corner not in form closure). If an interval of the box below
    leaves [0, 1] it is clipped to [0, 1] for ``holds_below``; if an interval of the box
    above leaves [0, 1], ``fails_above`` is None (the radius may then be capped by an
    end of an edge rather than by form closure). Without edge fingers:
    ``(placement holds, None)``.
    """
    V = _floats(vertices)
    EP = ExactPolygon(V)
    features = [f for f, _ in fingers]
    ts = [None if t is None else Fraction(t) for _, t in fingers]
    slots = _edge_slots(features)
    if not slots:
        return placement_holds(EP, features, ts), None
    lengths = {j: Fraction(edge_length(V, _parse(features[j])[1])) for j in slots}

    def box(factor):
        iv, left = [None] * len(features), False
        for j in slots:
            if margin == math.inf:
                lo, hi = Fraction(-1), Fraction(2)
            else:
                h = Fraction(margin) * factor / lengths[j]
                lo, hi = ts[j] - h, ts[j] + h
            if lo < 0 or hi > 1:
                left = True
                lo, hi = max(lo, Fraction(0)), min(hi, Fraction(1))
            iv[j] = (lo, hi)
        return iv, left

    below, _ = box(1 - Fraction(1, 10 ** 9))
    holds_below = region_holds(EP, features, below)
    above, left = box(1 + Fraction(1, 10 ** 6))
    fails_above = None if left else not region_holds(EP, features, above)
    return holds_below, fails_above
