"""Write ``predicates.txt``: near-degenerate 3x3 wrench-triple determinants, exact signs.

Each line is ``w1x w1y w1t w2x w2y w2t w3x w3y w3t sign``: nine IEEE doubles written with
``float.hex()`` (exact) and the sign (-1, 0 or 1) of det[w1; w2; w3] (rows), computed
with ``fractions.Fraction``. The cases are where a plain floating-point determinant is
unreliable: exact zeros from integer and dyadic data, the same perturbed by one ulp
either way, huge (1e150) and tiny (1e-150) magnitudes whose products overflow or
underflow, mixed scales, catastrophic cancellation from nearly concurrent lines of force
far from the origin, and cases found where the naive double determinant has the wrong
sign. Deterministic: run ``python tests/golden/make_predicates.py`` to regenerate.
"""

from __future__ import annotations

import math
import random
from fractions import Fraction
from pathlib import Path

OUT = Path(__file__).with_name("predicates.txt")


def det_exact(w1, w2, w3) -> int:
    a = [[Fraction(v) for v in w] for w in (w1, w2, w3)]
    d = (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
         - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
         + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))
    return (d > 0) - (d < 0)


def det_naive(w1, w2, w3) -> float:
    a = (w1, w2, w3)
    return (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))


def naive_sign(w1, w2, w3):
    d = det_naive(w1, w2, w3)
    if math.isnan(d):
        return None
    return (d > 0) - (d < 0)


def wrench(p, n):
    """Floating wrench (n, p x n) of a force n at p (rounded: the input is what it is)."""
    return (n[0], n[1], p[0] * n[1] - p[1] * n[0])


def main(out: Path = OUT) -> None:
    rng = random.Random(0x1DEA)
    cases: list[tuple] = []
    seen = set()

    def add(w1, w2, w3):
        rows = tuple(tuple(float(v) for v in w) for w in (w1, w2, w3))
        if any(not math.isfinite(v) for w in rows for v in w) or rows in seen:
            return
        seen.add(rows)
        cases.append(rows)

    # 1. exact zeros from integer and dyadic data
    zeros = []
    for _ in range(18):
        w1 = [rng.randint(-9, 9) for _ in range(3)]
        w2 = [rng.randint(-9, 9) for _ in range(3)]
        a, b = rng.choice([1, -1, 2, 3, -2]), rng.choice([1, -1, 2, -3, 5])
        w3 = [a * x + b * y for x, y in zip(w1, w2)]
        zeros.append((w1, w2, w3))
    for _ in range(6):
        s = [rng.choice([0.5, 0.25, 0.125, 1.5, 0.75]) for _ in range(2)]
        w1 = [rng.randint(-64, 64) / 8 for _ in range(3)]
        w2 = [rng.randint(-64, 64) / 16 for _ in range(3)]
        w3 = [s[0] * x - s[1] * y for x, y in zip(w1, w2)]
        zeros.append((w1, w2, w3))
    zeros.append(([1, 2, 3], [1, 2, 3], [4, 5, 6]))  # repeated row
    zeros.append(([0, 0, 0], [1, 2, 3], [4, 5, 6]))  # zero row
    zeros.append(([1, 0, 5], [0, 1, 7], [-1, -1, -12]))  # three concurrent forces
    # exactly concurrent lines of force: forces through the point c, wrench (n, c x n)
    for c in [(0.5, 0.25), (1e9 + 0.5, -3.0), (3.0, 7.0), (2.0 ** 40, 2.0 ** -3)]:
        ns = [(1.0, 0.0), (0.0, 1.0), (-1.0, -1.0), (1.0, 1.0), (-2.0, 1.0)]
        for k in range(3):
            trio = rng.sample(ns, 3)
            ws = [(n[0], n[1], c[0] * n[1] - c[1] * n[0]) for n in trio]
            if det_exact(*ws) == 0:
                zeros.append(tuple(ws))
    for z in zeros:
        add(*z)

    # 2. one-ulp perturbations of exact zeros, both sides
    for z in zeros[:32]:
        r, c = rng.randrange(3), rng.randrange(3)
        for direction in (math.inf, -math.inf):
            w = [list(map(float, row)) for row in z]
            w[r][c] = math.nextafter(w[r][c], direction)
            add(*w)

    # 3. huge and tiny magnitudes (exact power-of-two scalings keep the sign)
    for z in zeros[:10]:
        for e in (500, -500):  # 2^500 ~ 3e150, 2^-500 ~ 3e-151
            w = [[math.ldexp(float(v), e) for v in row] for row in z]
            add(*w)
            w2 = [row[:] for row in w]
            r, c = rng.randrange(3), rng.randrange(3)
            w2[r][c] = math.nextafter(w2[r][c], math.inf)
            add(*w2)
    for _ in range(4):  # 1e150-style decimal magnitudes (not powers of two)
        w = [[rng.choice([-1, 1]) * rng.uniform(1, 9) * 1e150 for _ in range(3)] for _ in range(3)]
        add(*w)
        w = [[rng.choice([-1, 1]) * rng.uniform(1, 9) * 1e-150 for _ in range(3)] for _ in range(3)]
        add(*w)

    # 4. mixed scales: rows and columns of very different magnitude
    for z in zeros[:6]:
        er = rng.sample([300, 0, -300], 3)
        w = [[math.ldexp(float(v), er[i]) for v in row] for i, row in enumerate(z)]
        add(*w)
        w[0][0] = math.nextafter(w[0][0], -math.inf)
        add(*w)
        ec = [400, 0, -400]
        w = [[math.ldexp(float(v), ec[j]) for j, v in enumerate(row)] for row in z]
        add(*w)
        w[2][1] = math.nextafter(w[2][1], math.inf)
        add(*w)

    # 5. catastrophic cancellation: nearly concurrent lines of force far away
    for k in range(16):
        off = rng.choice([1e9 + 0.5, 1e12, 2.0 ** 45 + 1, 1e6 + 1e-3])
        c = (off + rng.uniform(-1, 1), off * rng.choice([1, -1, 0.5]) + rng.uniform(-1, 1))
        ws = []
        for _ in range(3):
            ang = rng.uniform(0, 2 * math.pi)
            n = (math.cos(ang), math.sin(ang))
            s = rng.uniform(-10, 10)
            p = (c[0] + s * n[0], c[1] + s * n[1])  # p on the line through c along n
            ws.append(wrench(p, n))
        add(*ws)

    # 6. cases where the naive double determinant has the wrong sign (found by search)
    found = 0
    tries = 0
    while found < 16 and tries < 200000:
        tries += 1
        off = rng.choice([1e9 + 0.5, 2.0 ** 33 + 0.25, 1e15])
        c = (off + rng.uniform(-1, 1), rng.uniform(-1, 1) * off)
        ws = []
        for _ in range(3):
            n = (float(rng.randint(-8, 8)), float(rng.randint(-8, 8)))
            if n == (0.0, 0.0):
                n = (1.0, 0.0)
            s = rng.uniform(-4, 4)
            p = (c[0] + s * n[0], c[1] + s * n[1])
            ws.append(wrench(p, n))
        if naive_sign(*ws) != det_exact(*ws):
            add(*ws)
            found += 1

    # 7. a few generic, well-conditioned cases
    for _ in range(6):
        add(*[[rng.uniform(-5, 5) for _ in range(3)] for _ in range(3)])

    # 8. subnormal and extreme entries
    tiny = 5e-324
    add([tiny, 0.0, 0.0], [0.0, tiny, 0.0], [0.0, 0.0, tiny])
    add([1.0, 2.0, 3.0], [2.0, 4.0, math.nextafter(6.0, 7.0)], [tiny, 0.0, 1.0])
    add([1e300, 1.0, 0.0], [1.0, 1e-300, 0.0], [0.0, 0.0, 1.0])

    lines = []
    for rows in cases:
        s = det_exact(*rows)
        lines.append(" ".join(float(v).hex() for w in rows for v in w) + f" {s}")
    out.write_text("\n".join(lines) + "\n")
    signs = [int(l.split()[-1]) for l in lines]
    wrong = sum(1 for rows in cases if naive_sign(*rows) != det_exact(*rows))
    print(f"wrote {len(lines)} cases to {out}: "
          f"{signs.count(-1)} negative, {signs.count(0)} zero, {signs.count(1)} positive; "
          f"naive double determinant wrong on {wrong}")


if __name__ == "__main__":
    main()
