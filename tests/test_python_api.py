"""The Python API: construction, fingers, exact t, batch checks, error types."""

from __future__ import annotations

import doctest
import importlib
import json
import math
import random
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from immobilize import (
    CheckResult,
    Finger,
    ImmobilizeError,
    InvalidGraspError,
    InvalidPartError,
    PartFileError,
    Polygon,
    parse_finger,
)
from immobilize.closure import as_mu

L_SHAPE = [[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]]
BRACKET = [[0, 0], [26, 0], [32, 6], [38, 0], [64, 0],
           [64, 14], [28, 14], [20, 22], [20, 48], [0, 48]]


# -- construction ------------------------------------------------------------------

@pytest.mark.parametrize("vertices", [
    L_SHAPE,
    [tuple(v) for v in L_SHAPE],
    np.array(L_SHAPE, dtype=np.int32),
    np.asfortranarray(np.array(L_SHAPE, dtype=np.float32)),
    np.array([[x, y, 9] for x, y in L_SHAPE], dtype=float)[:, :2],   # strided view
])
def test_construction_from_array_likes(vertices):
    part = Polygon(vertices, units="mm")
    assert part.n == 6 and part.units == "mm"
    assert part.vertices.dtype == np.float64 and part.vertices.flags.c_contiguous
    np.testing.assert_array_equal(part.vertices, np.array(L_SHAPE, dtype=float))
    assert part.orientation == "ccw"
    assert part.is_rectilinear
    assert part.bbox == (0.0, 0.0, 3.0, 3.0)
    assert part.concave_vertices.tolist() == [3]
    np.testing.assert_allclose(part.edge_lengths, [3, 1, 2, 2, 1, 3])


def test_vertices_are_read_only():
    part = Polygon(L_SHAPE)
    with pytest.raises(ValueError):
        part.vertices[0, 0] = 5.0


def test_clockwise_file_keeps_file_indices():
    part = Polygon(L_SHAPE[::-1])
    assert part.orientation == "cw"
    assert part.concave_vertices.tolist() == [2]   # file index of (1, 1) in reversed order
    np.testing.assert_allclose(part.edge_lengths, [1, 2, 2, 1, 3, 3])


def test_info_shape():
    info = Polygon(BRACKET, units="mm").info()
    assert set(info) == {"n_vertices", "n_edges", "orientation", "rectilinear", "bbox",
                         "concave_vertices", "edges", "units"}
    assert info["concave_vertices"] == ["v2", "v6", "v7"]
    assert info["edges"][9] == {"index": 9, "feature": "e9", "from": [0.0, 48.0],
                                "to": [0.0, 0.0], "length": 48.0}


def test_bad_shape():
    with pytest.raises(InvalidPartError) as err:
        Polygon([[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    assert err.value.kind == "bad-shape"
    with pytest.raises(InvalidPartError):
        Polygon([[0, 0], [1], [0, 1]])
    with pytest.raises(InvalidPartError):
        Polygon([["a", "b"], [1, 0], [0, 1]])


# -- both orientations give the same verdicts ---------------------------------------

def _random_grasp(rng: random.Random, part: Polygon) -> list[Finger]:
    concave = part.concave_vertices.tolist()
    fingers = []
    for _ in range(rng.randint(2, 6)):
        if concave and rng.random() < 0.2:
            fingers.append(Finger.vertex(rng.choice(concave)))
        else:
            fingers.append(Finger.edge(rng.randrange(part.n), Fraction(rng.randint(1, 96), 97)))
    return fingers


def _reversed_finger(f: Finger, n: int) -> Finger:
    # Reversing the file order maps vertex i to n-1-i and edge i (v_i -> v_i+1) to edge
    # n-2-i traversed the other way, so t becomes 1 - t (exact for fractions).
    if f.kind == "v":
        return Finger.vertex(n - 1 - f.index)
    return Finger.edge((n - 2 - f.index) % n, 1 - f.t)


@pytest.mark.parametrize("vertices", [L_SHAPE, BRACKET])
def test_both_orientations_same_verdicts(vertices):
    ccw, cw = Polygon(vertices), Polygon(vertices[::-1])
    assert {ccw.orientation, cw.orientation} == {"ccw", "cw"}
    rng = random.Random(7)
    positives = 0
    for _ in range(150):
        grasp = _random_grasp(rng, ccw)
        mirrored = [_reversed_finger(f, ccw.n) for f in grasp]
        a, b = ccw.check(grasp, mu=Fraction(1, 4)), cw.check(mirrored, mu=Fraction(1, 4))
        assert (a.form_closure, a.force_closure, a.second_order) == \
               (b.form_closure, b.force_closure, b.second_order), (grasp, mirrored)
        if a.form_closure:
            positives += 1
            assert math.isclose(a.margin, b.margin, rel_tol=1e-9)
    assert positives > 0


# -- fingers -----------------------------------------------------------------------

def test_parse_finger_forms():
    assert parse_finger("e0:0.25") == Finger("e0", 0.25) == Finger.edge(0, 0.25)
    assert parse_finger("e12:1/3").t == Fraction(1, 3)
    assert isinstance(parse_finger("e12:1/3").t, Fraction)
    assert isinstance(parse_finger("e0:0.1").t, float)
    assert parse_finger("v3") == Finger.vertex(3)
    assert parse_finger(" e1:0.5 ") == Finger.edge(1, 0.5)
    assert parse_finger(Finger.vertex(2)) == Finger.vertex(2)


def test_finger_str_round_trips():
    for text in ["e0:0.25", "e3:1/3", "v3", "e1:0.1", "e2:1e-05"]:
        assert str(parse_finger(text)) == text
        assert parse_finger(str(parse_finger(text))) == parse_finger(text)


def test_finger_to_core():
    assert parse_finger("e2:1/3").to_core() == ("e", 2, 1, 3)
    assert parse_finger("e0:0.1").to_core() == ("e", 0, *(0.1).as_integer_ratio())
    assert parse_finger("v3").to_core() == ("v", 3)


def test_finger_is_frozen_and_hashable():
    f = Finger.edge(0, 0.5)
    with pytest.raises(AttributeError):
        f.t = 0.2
    assert len({f, Finger.edge(0, Fraction(1, 2)), Finger.vertex(1)}) == 2


@pytest.mark.parametrize("text, message", [
    ("x3", "finger 'x3': expected e<i>:<t> or v<i>"),
    ("e0", "needs a position"),
    ("v3:0.5", "takes no position"),
    ("e0:abc", "not a number"),
    ("e0:0", "strictly between 0 and 1"),
    ("e0:1", "strictly between 0 and 1"),
    ("e0:1.5", "strictly between 0 and 1"),
    ("e0:-1/3", "strictly between 0 and 1"),
    ("e0:1/0", "not a number"),
    ("e0:nan", "not a number"),
    ("e0:1e400", "finite"),
    ("e-1:0.5", "expected e<i>:<t> or v<i>"),
])
def test_parse_finger_errors(text, message):
    with pytest.raises(InvalidGraspError) as err:
        parse_finger(text)
    assert message in str(err.value)
    assert "\n" not in str(err.value)


def test_exact_fraction_t_decides_degenerate_grasp():
    # Pinwheel on a 3x3 square: bottom finger at x1 = 3 t0, top finger at x2 = 3 - 3 t2.
    # With t0 = 1/3 and t2 = 2/3 exactly, x1 = x2: the vertical lines of force coincide
    # and no torque balances the side fingers, so no form closure. The decimal strings
    # are the nearest doubles, for which x1 < x2 exactly: form closure, by a hair.
    square = Polygon([[0, 0], [3, 0], [3, 3], [0, 3]])
    sides = ["e1:0.5", "e3:0.75"]
    assert not square.check(["e0:1/3", "e2:2/3", *sides]).form_closure
    assert square.check(["e0:0.3333333333333333", "e2:0.6666666666666666", *sides]).form_closure


def _proportional(w, expected) -> bool:
    # Wrenches are exact up to a positive factor (see Polygon.wrenches).
    w, expected = [Fraction(x) for x in w], [Fraction(x) for x in expected]
    k = next(a / b for a, b in zip(w, expected) if b != 0)
    return k > 0 and all(a == k * b for a, b in zip(w, expected))


def test_wrenches_exact():
    # Edge e0 of this triangle has inward normal (0, 2) at p = (1, 0): torque 2.
    for vertices in ([[0, 0], [2, 0], [0, 2]], [[2, 0], [0, 0], [0, 2]]):
        [w] = Polygon(vertices).wrenches(["e0:1/2"])
        assert _proportional(w, (0, 2, 2)), w
    # Friction cone edges n +- mu d with d = (2, 0) and mu = 1/2: (+-1, 2), torque 2.
    cone = Polygon([[0, 0], [2, 0], [0, 2]]).wrenches(["e0:1/2"], mu=Fraction(1, 2))
    assert len(cone) == 2
    assert any(_proportional(w, (1, 2, 2)) for w in cone)
    assert any(_proportional(w, (-1, 2, 2)) for w in cone)


# -- results -----------------------------------------------------------------------

def test_check_result_types():
    part = Polygon(BRACKET, units="mm")
    r = part.check(["v2", "e5:0.5", "e8:0.5"])
    assert isinstance(r, CheckResult)
    assert r.form_closure is True and r.second_order is True and r.force_closure is None
    assert r.margin > 0 and r.form_certificate is None
    assert "force_closure" not in r.to_dict()
    r = part.check(["v2", "e5:0.5", "e8:0.5"], mu=0.3)
    assert r.force_closure is True and r.to_dict()["force_closure"] is True


def test_negative_verdict_certificate_is_unresisted():
    part = Polygon(BRACKET)
    fingers = ["e0:0.5", "e5:0.5", "e8:0.5"]
    r = part.check(fingers)
    assert not r.form_closure and r.margin is None
    c = [Fraction(x) for x in r.form_certificate["exact"]]
    assert any(c)
    for w in part.wrenches(fingers):
        assert sum(ci * wi for ci, wi in zip(c, w)) >= 0
    r = part.check(["e0:0.5", "e9:0.5"], mu=Fraction(1, 2))
    assert r.force_closure is False
    c = [Fraction(x) for x in r.force_certificate["exact"]]
    assert any(c)
    for w in part.wrenches(["e0:0.5", "e9:0.5"], mu=Fraction(1, 2)):
        assert sum(ci * wi for ci, wi in zip(c, w)) >= 0


# -- batch -------------------------------------------------------------------------

def _batch(rng: np.random.Generator, part: Polygon, grasps: int, k: int):
    features = rng.integers(0, part.n, size=(grasps, k))
    t = rng.uniform(0.01, 0.99, size=(grasps, k))
    concave = part.concave_vertices
    is_vertex = rng.random((grasps, k)) < 0.15
    features[is_vertex] = rng.choice(concave, size=int(is_vertex.sum()))
    t[is_vertex] = 0.5
    return features, t, is_vertex


def _fingers(row_f, row_t, row_v):
    return [Finger.vertex(int(f)) if v else Finger.edge(int(f), float(t))
            for f, t, v in zip(row_f, row_t, row_v)]


def test_check_batch_agrees_with_check():
    part = Polygon(BRACKET)
    rng = np.random.default_rng(3)
    features, t, is_vertex = _batch(rng, part, 300, 4)
    out = part.check_batch(features, t, is_vertex=is_vertex, mu=0.3,
                           second_order=True, margin=True)
    assert set(out) == {"form_closure", "force_closure", "second_order", "margin"}
    for key in ("form_closure", "force_closure", "second_order"):
        assert out[key].shape == (300,) and out[key].dtype == np.bool_
    assert out["margin"].shape == (300,) and out["margin"].dtype == np.float64
    for g in range(300):
        r = part.check(_fingers(features[g], t[g], is_vertex[g]), mu=0.3)
        assert bool(out["form_closure"][g]) == r.form_closure
        assert bool(out["force_closure"][g]) == r.force_closure
        assert bool(out["second_order"][g]) == r.second_order
        if r.form_closure:
            assert math.isclose(out["margin"][g], r.margin, rel_tol=1e-9)
        else:
            assert math.isnan(out["margin"][g])
    assert out["form_closure"].any() and not out["form_closure"].all()


def test_check_batch_default_keys_and_edge_only():
    part = Polygon(L_SHAPE)
    rng = np.random.default_rng(5)
    features = rng.integers(0, 6, size=(50, 4)).astype(np.int32)
    t = rng.uniform(0.05, 0.95, size=(50, 4))
    out = part.check_batch(features, t)
    assert set(out) == {"form_closure"} and out["form_closure"].shape == (50,)
    for g in range(50):
        grasp = [Finger.edge(int(f), float(x)) for f, x in zip(features[g], t[g])]
        assert bool(out["form_closure"][g]) == part.check(grasp).form_closure


@pytest.mark.parametrize("features, t, is_vertex", [
    ([[0.0, 1.0]], [[0.5, 0.5]], None),                     # float indices
    ([0, 1], [0.5, 0.5], None),                             # 1-D
    ([[0, 1]], [[0.5, 0.5, 0.5]], None),                    # shape mismatch
    ([[0, 1]], [["a", "b"]], None),                         # strings
    ([[0, 1]], [[0.5, 0.5]], [[0, 1]]),                     # is_vertex not bool
    ([[0, 1]], [[0.5, 0.5]], [[True, False, False]]),       # is_vertex shape
])
def test_check_batch_bad_arrays(features, t, is_vertex):
    with pytest.raises(InvalidGraspError):
        Polygon(L_SHAPE).check_batch(features, t, is_vertex=is_vertex)


def test_check_batch_bad_entry():
    with pytest.raises(InvalidGraspError):
        Polygon(L_SHAPE).check_batch([[0, 9]], [[0.5, 0.5]])
    with pytest.raises(InvalidGraspError):
        Polygon(L_SHAPE).check_batch([[0, 1]], [[0.5, 1.5]])
    with pytest.raises(InvalidGraspError):
        Polygon(L_SHAPE).check_batch([[0, 1]], [[0.5, 0.5]], mu=-1.0)


# -- error types -------------------------------------------------------------------

@pytest.mark.parametrize("vertices, kind", [
    ([[0, 0], [1, 0]], "too-few-vertices"),
    ([[0, 0], [1, math.nan], [0, 1]], "non-finite"),
    ([[0, 0], [2, 0], [1, 1], [2, 2], [0, 2], [1, 1]], "repeated-vertex"),
    ([[0, 0], [1, 0], [1, 0], [0, 1]], "zero-length-edge"),
    ([[0, 0], [2, 2], [2, 0], [0, 2]], "self-intersection"),
])
def test_invalid_part_kinds(vertices, kind):
    with pytest.raises(InvalidPartError) as err:
        Polygon(vertices)
    assert err.value.kind == kind
    assert isinstance(err.value, ImmobilizeError) and isinstance(err.value, ValueError)
    assert "\n" not in str(err.value)


def test_self_intersection_names_both_edges():
    with pytest.raises(InvalidPartError) as err:
        Polygon([[0, 0], [2, 2], [2, 0], [0, 2]])
    assert set(err.value.edges) == {0, 2}


@pytest.mark.parametrize("fingers, index", [
    (["e9:0.5"], 0), (["e0:0.5", "v0"], 1), (["e0:0.5", "e1:0.5", "v9"], 2),
])
def test_invalid_grasp_names_finger(fingers, index):
    with pytest.raises(InvalidGraspError) as err:
        Polygon(L_SHAPE).check(fingers)
    assert err.value.finger == index
    assert str(err.value).startswith(f"finger {fingers[index]}: ")


def test_single_string_is_not_a_finger_list():
    with pytest.raises(InvalidGraspError):
        Polygon(L_SHAPE).check("e0:0.5")


@pytest.mark.parametrize("mu, message", [
    (-0.1, "mu = -0.1: the friction coefficient must be non-negative"),
    (Fraction(-1, 3), "mu = -1/3: the friction coefficient must be non-negative"),
    (math.inf, "must be finite"),
    (math.nan, "must be finite"),
    ("abc", "must be a number"),
])
def test_bad_mu(mu, message):
    with pytest.raises(InvalidGraspError) as err:
        Polygon(L_SHAPE).check(["e0:0.5"], mu=mu)
    assert message in str(err.value)


def test_mu_forms():
    assert as_mu("0.3") == 0.3 and as_mu("1/3") == Fraction(1, 3) and as_mu(0) == 0
    assert as_mu(None) is None


def test_part_file_error(tmp_path):
    with pytest.raises(PartFileError) as err:
        Polygon.from_file(tmp_path / "nope.json")
    assert err.value.file.endswith("nope.json") and "cannot read" in str(err.value)
    assert isinstance(err.value, ImmobilizeError)
    assert str(PartFileError("p.json", "bad", 3, 14)) == "p.json:3:14: bad"
    assert str(PartFileError("p.json", "bad")) == "p.json: bad"


def test_from_file_forms(tmp_path):
    forms = {
        "object.json": {"type": "polygon", "vertices": L_SHAPE, "units": "mm"},
        "bare.json": L_SHAPE,
        "only_vertices.json": {"vertices": L_SHAPE},
        "contours.json": [L_SHAPE],
    }
    for name, data in forms.items():
        (tmp_path / name).write_text(json.dumps(data))
        part = Polygon.from_file(tmp_path / name)
        np.testing.assert_array_equal(part.vertices, np.array(L_SHAPE, dtype=float))
        assert part.units == ("mm" if name == "object.json" else None)


def test_from_file_engine_error_has_file_name(tmp_path):
    path = tmp_path / "bowtie.json"
    path.write_text("[[0, 0], [2, 2], [2, 0], [0, 2]]")
    with pytest.raises(PartFileError) as err:
        Polygon.from_file(path)
    assert str(err.value).startswith(f"{path}: ")
    assert isinstance(err.value.__cause__, InvalidPartError)


ARCHIVE = Path(__file__).resolve().parents[2] / "shared" / "parts" / "interesting-polygon-archive"


@pytest.mark.skipif(not ARCHIVE.is_dir(),
                    reason="../shared/parts/interesting-polygon-archive not beside the clone")
def test_reads_interesting_polygon_archive():
    files = sorted(ARCHIVE.glob("*.json"))
    assert files
    for path in files:
        contours = json.loads(path.read_text())
        if len(contours) == 1:
            part = Polygon.from_file(path)
            assert part.n == len(contours[0])
        else:
            with pytest.raises(PartFileError, match=f"{len(contours)} contours"):
                Polygon.from_file(path)


def test_error_kinds():
    with pytest.raises(InvalidGraspError) as err:
        parse_finger("x3")
    assert err.value.kind == "malformed-finger"
    with pytest.raises(InvalidGraspError) as err:
        parse_finger("e0:1")
    assert err.value.kind == "t-out-of-range"
    with pytest.raises(InvalidGraspError) as err:
        Polygon(L_SHAPE).check(["v0"])
    assert err.value.kind == "convex-vertex"
    with pytest.raises(InvalidGraspError) as err:
        Polygon(L_SHAPE).check(["e0:0.5"], mu=-1)
    assert err.value.kind == "bad-mu"


@pytest.mark.parametrize("module", ["immobilize.closure", "immobilize.errors", "immobilize.part",
                                    "immobilize.parts", "immobilize.io.json_part",
                                    "immobilize.plot", "immobilize.records",
                                    "immobilize.report", "immobilize"])
def test_docstring_examples(module, monkeypatch):
    # The Examples sections are documentation users copy: keep them true.
    monkeypatch.chdir(Path(__file__).resolve().parents[1])
    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
