"""Output-size families of thesis chapter 3 (Figure 3.5): parts whose concave vertices
never pair up, and parts where Theta(m^2) pairs of concave vertices hold the part alone.
Counts come from the engine and are checked against the brute-force reference on the
small members."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from reference.enumerate_form import FormReference  # noqa: E402

from immobilize import Polygon  # noqa: E402


def staircase_band(k: int) -> list[tuple[int, int]]:
    """A band between two parallel staircases of k steps, wide enough that every
    concave corner of the upper staircase lies strictly north-east of every concave
    corner of the lower one: each such pair holds the part with two fingers."""
    w = 4 * k + 1
    lower = [(0, 2 * k)]
    x, y = 0, 2 * k
    for _ in range(k):
        y -= 2
        lower.append((x, y))
        x += 2
        lower.append((x, y))
    upper = [(px + w, py + w) for px, py in lower]
    return lower + upper[::-1]


def comb(teeth: int) -> list[tuple[int, int]]:
    """A comb: 2(teeth - 1) concave vertices, all pushing down, so no two hold it."""
    w = 2 * teeth - 1
    v = [(0, 0), (w, 0), (w, 3)]
    for k in range(teeth - 1):
        x = w - 2 * k - 1
        v += [(x, 3), (x, 1), (x - 1, 1), (x - 1, 3)]
    v.append((0, 3))
    return v


def _vertex_pairs(part: Polygon) -> int:
    return part.count("form")["form"].get("2v", 0)


@pytest.mark.parametrize("k", [2, 3, 4, 6, 10, 16])
def test_staircase_band_has_quadratically_many_vertex_pairs(k):
    part = Polygon(staircase_band(k))
    m = len(part.concave_vertices)
    assert m == 2 * k - 1
    # k corners on one staircase, k - 1 on the other: every cross pair, nothing else.
    assert _vertex_pairs(part) == k * (k - 1)


@pytest.mark.parametrize("teeth", [3, 6, 12, 24])
def test_comb_has_no_vertex_pair(teeth):
    part = Polygon(comb(teeth))
    assert len(part.concave_vertices) == 2 * (teeth - 1)
    assert _vertex_pairs(part) == 0


@pytest.mark.parametrize("P", [staircase_band(3), comb(3)])
def test_families_agree_with_the_reference(P):
    ref = [ms for ms, red, _ in FormReference(P).enumerate(4, False, False)
           if len(ms) == 2 and all(f[0] == "v" for f in ms)]
    assert len(ref) == _vertex_pairs(Polygon(P))
