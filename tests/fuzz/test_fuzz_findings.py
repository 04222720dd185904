"""What the fuzz targets found (issue 27), one plain test each with the exact input.

Python-layer findings are fixed and tested here; engine findings (python/immobilize/_core)
are recorded as strict xfails, so that the fix in the core shows up as an XPASS to remove.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fuzz_common import BRACKET_JSON, add_tests_dir_to_path  # noqa: E402

add_tests_dir_to_path()

from test_cli_errors import assert_one_line_error, run_cli  # noqa: E402

from immobilize import InvalidGraspError, PartFileError, Polygon  # noqa: E402
from immobilize.io import read_part  # noqa: E402

SQUARE = [[0, 0], [4, 0], [4, 4], [0, 4]]


@pytest.fixture
def square():
    return Polygon(SQUARE)


# -- features and fingers that are not lists: TypeError ---------------------------------

@pytest.mark.parametrize("features", [None, 0, 1.5, "e0", b"e0"])
def test_features_not_a_list(square, features):
    for call in (lambda: square.region(features), lambda: square.witness(features),
                 lambda: square.region_holds(features, [])):
        with pytest.raises(InvalidGraspError, match="features: expected a list"):
            call()


@pytest.mark.parametrize("fingers", [None, 3, b"e0:0.5"])
def test_fingers_not_a_list(square, fingers):
    for call in (lambda: square.check(fingers), lambda: square.wrenches(fingers)):
        with pytest.raises(InvalidGraspError, match="fingers: expected a list"):
            call()
    assert square.check(f for f in ["e0:0.5", "e1:0.5", "e2:0.5", "e3:0.5"]).form_closure is not None


# -- an epsilon beyond the doubles: OverflowError ------------------------------------------

@pytest.mark.parametrize("call", ["regions", "count_regions", "write_regions", "patch_grid"])
def test_epsilon_beyond_the_doubles(square, call):
    eps = 10 ** 400
    run = {"regions": lambda: square.regions(eps), "count_regions": lambda: square.count_regions(eps),
           "write_regions": lambda: square.write_regions(None, epsilon=eps),
           "patch_grid": lambda: square.patch_grid(0, eps)}[call]
    with pytest.raises(InvalidGraspError, match="epsilon = 1000.*expected a finite patch length"):
        run()


# -- patch_grid's edge: OverflowError and TypeError from the core's unsigned index ---------

@pytest.mark.parametrize("edge", [-1, 4, 2 ** 64, None, "x", [0], True])
def test_patch_grid_edge_that_does_not_exist(square, edge):
    with pytest.raises(InvalidGraspError, match=r"the part has 4 edges, e0 to e3") as err:
        square.patch_grid(edge, 1.0)
    assert err.value.kind == "missing-edge"


@pytest.mark.parametrize("epsilon", [None, "x", [1.0]])
def test_patch_grid_epsilon_not_a_number(square, epsilon):
    with pytest.raises(InvalidGraspError, match="expected a finite patch length"):
        square.patch_grid(0, epsilon)


def test_patch_grid_still_answers(square):
    assert square.patch_grid(1, 1.0).tolist() == [0, 0.25, 0.5, 0.75, 1]
    assert square.patch_grid("2", 4.0).tolist() == [0, 1]


# -- an <svg> root outside the SVG namespace: AttributeError, exit 1 --------------------

def test_svg_root_in_another_namespace(tmp_path):
    # Found as one flipped byte: xmlns:ns0="http:./www.w3.org/2000/svg".
    path = tmp_path / "part.svg"
    path.write_text('<svg xmlns="http://example.com/x"><polygon points="0,0 4,0 0,4"/></svg>')
    with pytest.raises(PartFileError, match=r"not an SVG document: the root <svg> is in the "
                                            r"namespace 'http://example.com/x'"):
        read_part(path)
    assert_one_line_error(run_cli("info", str(path)), "namespace")
    plain = tmp_path / "plain.svg"
    plain.write_text('<svg><polygon points="0,0 4,0 0,4"/></svg>')
    assert read_part(plain).n == 3


# -- engine findings (not fixed here: crates/) -----------------------------------------

def test_patch_grid_of_an_epsilon_beyond_length_times_max_double():
    # Found by the fuzz suite: the working frame (epsilon times 2^34 here) overflowed and
    # the grid came out empty; an epsilon longer than the edge gives [0.] at every scale.
    part = Polygon([[0, 0], [1e-10, 0], [0, 1e-10]])
    assert part.patch_grid(0, 1e298).tolist() == [0.0]      # the ratio is 1e308: fine
    assert part.patch_grid(0, 1e299).tolist() == [0.0]      # 1e309 = inf: []


def test_bracket_still_reads():
    assert read_part(BRACKET_JSON).n == 10
    assert math.isfinite(read_part(BRACKET_JSON).edge_lengths.sum())


# -- a WKT number beyond the doubles: numpy's overflow warning on standard error ---------

def test_wkt_number_beyond_the_doubles_is_one_line(tmp_path):
    import warnings

    path = tmp_path / "part.wkt"
    path.write_text("POLYGON ((0 0, 1e309 0, 0 1, 0 0))")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(PartFileError, match="vertex v1 has a non-finite coordinate"):
            read_part(path)
    assert_one_line_error(run_cli("info", str(path)), "non-finite")


# -- decimal input (issue 20): numbers that decimal cannot scale ---------------------

@pytest.mark.parametrize("suffix, text", [
    (".json", '{"vertices": [[0, 0], [1e999999999999999999999999999999, 0], [0, 1]]}'),
    (".json", '{"vertices": [[0, 0], [0.' + "1" * 5000 + ', 0], [0, 1]]}'),
    (".csv", "x,y\n0,0\n0." + "1" * 5000 + ",0\n0,1\n"),
    (".csv", "x,y\n0,0\n1e-99999999999999999999999,1\n0,1\n"),
])
def test_numbers_beyond_what_decimal_scales_are_read_or_refused(tmp_path, suffix, text):
    # Found by the fuzz suite: decimal's exponent range, and int() of 5,000 digits, raised
    # inside the reader; such numbers are read as their nearest doubles.
    path = tmp_path / f"part{suffix}"
    path.write_text(text)
    try:
        part = read_part(path)
    except PartFileError as exc:
        assert "\n" not in str(exc)
    else:
        assert part.decimals == 0


def test_a_second_order_witness_of_four_fingers_is_an_error_of_the_contract():
    # Found by the fuzz suite: a plain ValueError from the core.
    part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
    with pytest.raises(InvalidGraspError, match="second-order witnesses are built for"):
        part.witness(["e0", "e1", "e2", "e3"], kind="second-order")
