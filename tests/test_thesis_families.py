"""Output-size families of thesis chapter 3: parts whose concave vertices never pair up
and parts where Theta(m^2) pairs of concave vertices hold the part alone (Figure 3.5),
parts with Theta(m n^2) combinations of a concave vertex and two edges and Theta(m^2 n)
of two concave vertices and an edge (Figures 3.7(b), 3.9(b)), parts with many concave
vertices none of which holds the part with two edges (Figure 3.7(a)), and parts with
many concave vertices none of which pairs up, with or without an edge (Figure 3.9(a)).
Counts come from the engine and are checked against the brute-force reference on the
small members."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from reference.enumerate_form import FormReference, combination_type  # noqa: E402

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


def notched_wedge(m: int, k: int) -> list[tuple[float, float]]:
    """Figures 3.7(b) and 3.9(b): a tall part whose bottom and top are chains of k edges
    with inward normals along (-5, 4) and (-5, -4), and whose left side carries m
    V-notches, concave vertices with normals along (1, 1) and (1, -1). Almost every notch
    holds the part with one edge of each chain (Theta(m k^2) combinations of a concave
    vertex and two edges), and almost every two notches with one chain edge (Theta(m^2 k)
    combinations of two concave vertices and an edge), while no two notches hold it
    alone: their forces all push right. Chains on integer points, so that they are
    exactly straight."""
    tall = 12 * k
    v = [(4.0 * i, 5.0 * i) for i in range(k + 1)]
    v += [(4.0 * (k - i), 5.0 * k + tall + 5.0 * i) for i in range(1, k + 1)]
    top = 10 * k + tall
    d = top / (2 * m + 1)
    for j in range(m):
        y = top - d * (2 * j + 1)
        v += [(0.0, y + d / 2), (d / 2, y), (0.0, y - d / 2)]
    return v


def pointed_wedge(m: int, k: int) -> list[tuple[float, float]]:
    """Figure 3.9(a): m V-notches on the left (normals along (1, 1) and (1, -1)) of a
    wedge pointing right whose two chains of k edges have normals along (-5, 6) and
    (-5, -6). No normal of the part lies strictly inside the cone opposite to the
    notches' (within 45 degrees of (-1, 0)), so neither two notches nor two notches and
    an edge can ever span the plane of forces: no such combination holds the part."""
    v = [(6.0 * i, 5.0 * i) for i in range(k + 1)]
    v += [(6.0 * (k - i), 5.0 * k + 5.0 * i) for i in range(1, k + 1)]
    top = 10 * k
    d = top / (2 * m + 1)
    for j in range(m):
        y = top - d * (2 * j + 1)
        v += [(0.0, y + d / 2), (d / 2, y), (0.0, y - d / 2)]
    return v


def notched_blade(m: int, depth: float = 0.5) -> list[tuple[float, float]]:
    """Figure 3.7(a): a flat obtuse triangle A = (0, 0), B = (L, 0), C = (L/2, L/5) whose
    long side carries m shallow V-notches close to A (x between 20 and 10 m + 20, at
    most a tenth of L). A notch's normals lie within atan(depth / 4) of vertical, about
    7 degrees for the default depth. The only normals that close the plane with them
    are those of the short sides, and those sides' normal lines cross far from A, above
    the middle of the base. So no notch holds the part with two edges (nor with one edge
    twice). Deep notches (depth 1) on a flatter triangle do, which the test uses to show
    it can fail."""
    L = 100 * (m + 2)
    v = [(0.0, 0.0)]
    for j in range(m):
        x0 = 20 + 10 * j
        v += [(x0 + 1.0, 0.0), (x0 + 5.0, depth), (x0 + 9.0, 0.0)]
    v += [(float(L), 0.0), (L / 2, L / 5)]
    return v


def _counts(P, max_fingers=3):
    return Polygon(P).count("form", max_fingers=max_fingers)["form"]


def test_notched_wedge_vertex_and_two_edges_grow_as_m_k_squared():
    """Theta(m n^2) (Figure 3.7(b)): doubling k multiplies the (v, e, e) count by about
    four (more than three), doubling m by about two."""
    base = _counts(notched_wedge(4, 16)).get("1v+2e", 0)
    assert base >= 0.5 * 4 * 16 ** 2
    assert _counts(notched_wedge(4, 32)).get("1v+2e", 0) >= 3.0 * base
    assert _counts(notched_wedge(8, 16)).get("1v+2e", 0) >= 1.8 * base


def test_notched_wedge_two_vertices_and_an_edge_grow_as_m_squared_k():
    """Theta(m^2 n) (Figure 3.9(b)): doubling m multiplies the (v, v, e) count by about
    four, doubling k by about two; and no two notches alone hold the part."""
    c = _counts(notched_wedge(8, 8))
    base = c.get("2v+1e", 0)
    assert c.get("2v", 0) == 0
    assert base >= 0.15 * 8 ** 2 * 8
    assert _counts(notched_wedge(16, 8)).get("2v+1e", 0) >= 3.5 * base
    assert _counts(notched_wedge(8, 16)).get("2v+1e", 0) >= 1.6 * base


@pytest.mark.parametrize("m,k", [(2, 2), (6, 4), (12, 8), (24, 4)])
def test_pointed_wedge_has_no_two_vertex_combination(m, k):
    part = Polygon(pointed_wedge(m, k))
    assert len(part.concave_vertices) == m
    c = _counts(pointed_wedge(m, k))
    assert c.get("2v", 0) == 0 and c.get("2v+1e", 0) == 0 and c.get("3v", 0) == 0
    assert c.get("1v+2e", 0) > 0  # the notches still work with two edges


@pytest.mark.parametrize("m", [1, 3, 16, 64])
def test_notched_blade_has_no_vertex_with_two_edges(m):
    part = Polygon(notched_blade(m))
    assert len(part.concave_vertices) == m
    assert _counts(notched_blade(m)).get("1v+2e", 0) == 0
    # The notches are not useless: each holds the part with three edges.
    assert _counts(notched_blade(m), max_fingers=4).get("1v+3e", 0) >= m


def test_deep_notches_on_the_blade_hold_it_with_two_edges():
    L = 100 * (4 + 2)
    flatter = notched_blade(4, depth=1.0)[:-1] + [(L / 2, L / 8)]
    assert _counts(flatter).get("1v+2e", 0) == 4


@pytest.mark.parametrize("P", [notched_wedge(3, 3), pointed_wedge(3, 2)])
def test_wedges_agree_with_the_reference(P):
    ref = {}
    for ms, red, _ in FormReference(P).enumerate(3, False, False):
        if not red:
            ref[combination_type(ms)] = ref.get(combination_type(ms), 0) + 1
    assert _counts(P) == ref
    assert ref.get("1v+2e", 0) > 0


def test_notched_blade_agrees_with_the_reference():
    """The zero is the reference's too, and so are the four-finger combinations."""
    P = notched_blade(2)
    ref = {}
    for ms, red, _ in FormReference(P).enumerate(4, False, False):
        if not red:
            ref[combination_type(ms)] = ref.get(combination_type(ms), 0) + 1
    assert _counts(P, max_fingers=4) == ref
    assert "1v+2e" not in ref and ref.get("1v+3e", 0) == 2
