"""Exact linear programming over ``fractions.Fraction`` and positive spanning of R^d.

A finite set G of vectors positively spans R^d if and only if

* G has rank d (exact Gaussian elimination, ``rank``), and
* there is a combination ``sum(l_g * g) = 0`` with every ``l_g > 0``.

The second condition is an LP: maximise a common slack s subject to
``sum(l_g * g) = 0``, ``l_g >= s`` and ``sum(l_g) <= 1``; it holds iff the optimum s is
positive (``max_common_slack``). Substituting ``l_g = s + y_g`` with ``y_g >= 0`` keeps
every variable non-negative, so the LP is in the form ``maximize`` takes.

``separating_direction`` is the dual view, used to cross-check the primal one: G fails
to positively span iff some non-zero c has ``c . g >= 0`` for every g.

The solver is a dense two-phase tableau simplex with Bland's rule (smallest index enters,
ties in the ratio test leave by smallest basic index), so it terminates on the heavily
degenerate LPs that symmetric parts produce. The tableau is kept in integers with one
common denominator (Edmonds' integer pivoting, as in lrs): every entry is a minor of the
starting integer matrix, so each update divides exactly, and Python ints are an order of
magnitude faster than Fractions. Every answer that feeds a verdict is re-verified with
exact arithmetic (the primal weights really sum to zero; the dual direction really has
``c . g >= 0``).

No determinant of a vector triple is formed anywhere in this module.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

__all__ = [
    "LPResult",
    "maximize",
    "rank",
    "null_vector",
    "max_common_slack",
    "positively_spans",
    "separating_direction",
]

OPTIMAL = "optimal"
INFEASIBLE = "infeasible"
UNBOUNDED = "unbounded"


@dataclass
class LPResult:
    status: str
    value: Fraction | None = None
    x: list[Fraction] | None = None
    pivots: int = 0


def _pivot(T: list[list[int]], r: int, c: int, D: int) -> int:
    """Integer (Edmonds/Bareiss) pivot: the tableau is T / D with every entry an integer.

    Rows other than r become (p * row - row[c] * T[r]) / D, divisions exact because all
    entries are minors of the starting integer matrix; the new denominator is p. A
    negative p is made positive by negating the whole tableau (values T / D unchanged).
    Returns the new denominator.
    """
    pr = T[r]
    p = pr[c]
    for i, row in enumerate(T):
        if i != r:
            f = row[c]
            if f:
                T[i] = [(p * a - f * b) // D for a, b in zip(row, pr)]
            elif p != D:
                T[i] = [(p * a) // D for a in row]
    if p < 0:
        for i, row in enumerate(T):
            T[i] = [-a for a in row]
        p = -p
    return p


def _run(T, basis, allowed, D, max_pivots=100_000):
    """Simplex iterations on integer tableau T / D whose last row is the objective row.

    The objective row holds the negated reduced costs: a negative entry in an allowed
    column means that column improves the (maximised) objective. Entering column: the
    smallest improving index; leaving row: minimum ratio, ties to the smallest basic
    index (Bland's rule). Returns (status, pivots, D).
    """
    m = len(T) - 1
    pivots = 0
    while True:
        obj = T[m]
        enter = -1
        for j in allowed:
            if obj[j] < 0:
                enter = j
                break
        if enter < 0:
            return OPTIMAL, pivots, D
        leave = -1
        bn = bd = 0  # best ratio bn / bd, bd > 0
        for i in range(m):
            a = T[i][enter]
            if a > 0:
                rhs = T[i][-1]
                if leave < 0:
                    better = True
                else:
                    lhs, rhs_ = rhs * bd, bn * a
                    better = lhs < rhs_ or (lhs == rhs_ and basis[i] < basis[leave])
                if better:
                    bn, bd, leave = rhs, a, i
        if leave < 0:
            return UNBOUNDED, pivots, D
        D = _pivot(T, leave, enter, D)
        basis[leave] = enter
        pivots += 1
        if pivots > max_pivots:  # pragma: no cover - Bland's rule cannot cycle
            raise RuntimeError("simplex did not terminate")


def _integer_row(values) -> list[int]:
    """A positive multiple of a row of Fractions with integer entries."""
    den = 1
    for v in values:
        den = math.lcm(den, v.denominator)
    return [v.numerator * (den // v.denominator) for v in values]


def maximize(
    c: Sequence,
    A_eq: Sequence[Sequence] = (),
    b_eq: Sequence = (),
    A_ub: Sequence[Sequence] = (),
    b_ub: Sequence = (),
) -> LPResult:
    """Maximise ``c . x`` subject to ``A_eq x = b_eq``, ``A_ub x <= b_ub``, ``x >= 0``.

    Data may be ints, Fractions or floats (taken exactly); the answer is exact. Each
    constraint row (with its right-hand side) and the objective are scaled by positive
    integers to integer entries, which changes neither the feasible set nor the optimiser.
    """
    n = len(c)
    c = [Fraction(v) for v in c]
    eq, ub = [], []
    for a, b in zip(A_eq, b_eq):
        assert len(a) == n
        eq.append(_integer_row([Fraction(v) for v in a] + [Fraction(b)]))
    for a, b in zip(A_ub, b_ub):
        assert len(a) == n
        ub.append(_integer_row([Fraction(v) for v in a] + [Fraction(b)]))
    status, xnum, D, pivots = _maximize_int(_integer_row(c), eq, ub)
    if status != OPTIMAL:
        return LPResult(status, pivots=pivots)
    x = [Fraction(v, D) for v in xnum]
    return LPResult(OPTIMAL, sum(ci * xi for ci, xi in zip(c, x)), x, pivots)


def _maximize_int(c, eq, ub):
    """Integer core of ``maximize``: rows are integer lists ``coefficients + [rhs]``.

    Returns (status, numerators of x, common denominator D, pivots).
    """
    n = len(c)
    rows = [(r, "eq") for r in eq] + [(r, "ub") for r in ub]
    n_slack = len(ub)
    need_art = [i for i, (r, kind) in enumerate(rows) if kind == "eq" or r[-1] < 0]
    n_art = len(need_art)
    first_art = n + n_slack
    width = first_art + n_art
    T, basis = [], []
    s_col = n
    art_of = {i: first_art + k for k, i in enumerate(need_art)}
    for i, (r, kind) in enumerate(rows):
        row = r[:-1] + [0] * (n_slack + n_art) + [r[-1]]
        slack = None
        if kind == "ub":
            slack = s_col
            row[slack] = 1
            s_col += 1
        if row[-1] < 0:
            row = [-v for v in row]
        if i in art_of:
            row[art_of[i]] = 1
            basis.append(art_of[i])
        else:
            basis.append(slack)
        T.append(row)
    D = 1
    total = 0
    if n_art:
        # Phase 1: maximise -(sum of artificials), made canonical for the start basis.
        obj = [0] * (width + 1)
        for i in need_art:
            obj[art_of[i]] = 1
        for i in need_art:
            obj = [o - v for o, v in zip(obj, T[i])]
        T.append(obj)
        status, p, D = _run(T, basis, range(width), D)
        total += p
        assert status == OPTIMAL
        if T[-1][-1] != 0:
            return INFEASIBLE, None, D, total
        T.pop()
        # Drive zero-level artificials out of the basis; drop redundant rows.
        i = 0
        while i < len(T):
            if basis[i] >= first_art:
                col = next((j for j in range(first_art) if T[i][j] != 0), None)
                if col is None:
                    del T[i]
                    del basis[i]
                    continue
                D = _pivot(T, i, col, D)
                basis[i] = col
                total += 1
            i += 1
        T = [row[:first_art] + [row[-1]] for row in T]
        width = first_art
    # Phase 2: objective row D * (-c), made canonical (integer throughout: the basic
    # entries are D * (-c_j) and the basic rows carry D in their basic column).
    obj = [-D * v for v in c] + [0] * (width - n) + [0]
    for i, j in enumerate(basis):
        f = obj[j]
        if f:
            q = f // D
            obj = [o - q * v for o, v in zip(obj, T[i])]
    T.append(obj)
    status, p, D = _run(T, basis, range(width), D)
    total += p
    if status == UNBOUNDED:
        return UNBOUNDED, None, D, total
    x = [0] * width
    for i, j in enumerate(basis):
        x[j] = T[i][-1]
    return OPTIMAL, x[:n], D, total


def primitive(g) -> list[int]:
    """The primitive integer vector on the ray of a rational vector g (g != 0)."""
    g = [Fraction(v) for v in g]
    den = 1
    for v in g:
        den = math.lcm(den, v.denominator)
    ints = [v.numerator * (den // v.denominator) for v in g]
    k = 0
    for v in ints:
        k = math.gcd(k, v)
    return [v // k for v in ints] if k else ints


def _rank_int(G) -> int:
    """Rank of integer vectors by fraction-free elimination."""
    rows = [list(g) for g in G if any(g)]
    if not rows:
        return 0
    d = len(rows[0])
    r = 0
    for col in range(d):
        piv = next((i for i in range(r, len(rows)) if rows[i][col] != 0), None)
        if piv is None:
            continue
        rows[r], rows[piv] = rows[piv], rows[r]
        pr = rows[r]
        p = pr[col]
        for i in range(r + 1, len(rows)):
            f = rows[i][col]
            if f:
                new = [p * a - f * b for a, b in zip(rows[i], pr)]
                k = 0
                for v in new:
                    k = math.gcd(k, v)
                rows[i] = [v // k for v in new] if k else new
        r += 1
        if r == len(rows):
            break
    return r


def _row_echelon(vectors):
    rows = [[Fraction(v) for v in vec] for vec in vectors]
    if not rows:
        return [], []
    d = len(rows[0])
    pivots = []
    r = 0
    for col in range(d):
        piv = next((i for i in range(r, len(rows)) if rows[i][col] != 0), None)
        if piv is None:
            continue
        rows[r], rows[piv] = rows[piv], rows[r]
        p = rows[r][col]
        rows[r] = [v / p for v in rows[r]]
        for i in range(len(rows)):
            if i != r and rows[i][col] != 0:
                f = rows[i][col]
                rows[i] = [a - f * b for a, b in zip(rows[i], rows[r])]
        pivots.append(col)
        r += 1
        if r == len(rows):
            break
    return rows[:r], pivots


def rank(vectors: Sequence[Sequence]) -> int:
    """Exact rank of a list of vectors (Gaussian elimination over Fractions)."""
    return len(_row_echelon(vectors)[1])


def null_vector(vectors: Sequence[Sequence], d: int = 3) -> list[Fraction]:
    """A non-zero c with ``c . g = 0`` for every g (requires rank < d)."""
    rows, pivots = _row_echelon(vectors)
    free = next(j for j in range(d) if j not in pivots)
    c = [Fraction(0)] * d
    c[free] = Fraction(1)
    for row, pc in zip(rows, pivots):
        c[pc] = -row[free]
    return c


def max_common_slack(G: Sequence[Sequence]) -> tuple[Fraction, list[Fraction]]:
    """Optimum of: max s, ``sum l_g g = 0``, ``l_g >= s``, ``sum l_g <= 1``.

    Returns (s, l) for the vectors exactly as given. The point l is verified exactly
    before it is returned.
    """
    G = [[Fraction(v) for v in g] for g in G]
    m = len(G)
    if m == 0:
        return Fraction(0), []
    d = len(G[0])
    c = [1] + [0] * m  # variables: s, y_1..y_m ; l_g = s + y_g
    A_eq = [[sum(g[k] for g in G)] + [g[k] for g in G] for k in range(d)]
    res = maximize(c, A_eq, [0] * d, [[m] + [1] * m], [1])
    assert res.status == OPTIMAL  # l = 0, s = 0 is feasible and s <= 1/m
    s = res.value
    lam = [s + y for y in res.x[1:]]
    for k in range(d):
        assert sum(l * g[k] for l, g in zip(lam, G)) == 0
    assert all(l >= s for l in lam) and sum(lam) <= 1 and s >= 0
    return s, lam


def _slack_positive_int(G) -> bool:
    """max common slack > 0 for primitive integer vectors G (integer LP, verified)."""
    m = len(G)
    d = len(G[0])
    eq = [[sum(g[k] for g in G)] + [g[k] for g in G] + [0] for k in range(d)]
    ub = [[m] + [1] * m + [1]]
    status, x, D, _ = _maximize_int([1] + [0] * m, eq, ub)
    assert status == OPTIMAL
    s = x[0]
    lam = [s + y for y in x[1:]]  # l_g * D
    for k in range(d):  # exact primal check: sum l_g g = 0, l_g >= s >= 0
        assert sum(l * g[k] for l, g in zip(lam, G)) == 0
    assert s >= 0 and all(l >= s for l in lam) and sum(lam) <= D
    return s > 0


def separating_direction(G: Sequence[Sequence], d: int = 3) -> list[Fraction] | None:
    """A non-zero c with ``c . g >= 0`` for all g, or None if G positively spans R^d.

    Rank-deficient G: an exact null vector. Full rank: maximise ``sum_g c . g`` over
    ``c . g >= 0``, ``-1 <= c_k <= 1`` (c split into non-negative parts); the optimum is
    positive iff such a c exists. Independent of ``max_common_slack`` (dual side).
    """
    G = [[Fraction(v) for v in g] for g in G]
    if rank(G) < d:
        return null_vector(G, d) if G else [Fraction(1)] + [Fraction(0)] * (d - 1)
    # variables: c+ (d), c- (d); c = c+ - c-
    tot = [sum(g[k] for g in G) for k in range(d)]
    obj = tot + [-v for v in tot]
    A_ub = []
    b_ub = []
    for g in G:  # -(c . g) <= 0
        A_ub.append([-v for v in g] + list(g))
        b_ub.append(0)
    for k in range(d):  # c+_k <= 1, c-_k <= 1
        row = [0] * (2 * d)
        row[k] = 1
        A_ub.append(row)
        b_ub.append(1)
        row = [0] * (2 * d)
        row[d + k] = 1
        A_ub.append(row)
        b_ub.append(1)
    res = maximize(obj, A_ub=A_ub, b_ub=b_ub)
    assert res.status == OPTIMAL
    if res.value == 0:
        return None
    cvec = [res.x[k] - res.x[d + k] for k in range(d)]
    assert any(cvec) and all(sum(a * b for a, b in zip(cvec, g)) >= 0 for g in G)
    return cvec


def positively_spans(G: Sequence[Sequence], d: int = 3) -> bool:
    """True iff the vectors G positively span R^d (rank d and max common slack > 0).

    Each vector is first replaced by the primitive integer vector on its ray (a positive
    scaling, which preserves positive spanning) so the LP runs on small integers.
    """
    P = [primitive(g) for g in G if any(Fraction(v) for v in g)]
    if len(P) <= d or _rank_int(P) < d:
        return False
    return _slack_positive_int(P)
