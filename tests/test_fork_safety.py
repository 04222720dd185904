"""Regression: a batch check in a child forked after the parent ran one used to hang.

Rayon's global thread pool does not survive fork(); the binding gives a forked child a
pool of its own (crates/immobilize-py/src/lib.rs, ``in_fork_safe_pool``).
"""

import multiprocessing as mp

import numpy as np

from immobilize import Polygon

SQUARE = [[0, 0], [4, 0], [4, 4], [0, 4]]


def _child_batch(_):
    part = Polygon(SQUARE)
    features = np.tile(np.arange(4, dtype=np.int64), (50_000, 1))
    t = np.full((50_000, 4), 0.25)
    return int(part.check_batch(features, t)["form_closure"].sum())


def test_batch_check_in_a_child_forked_after_the_parent_used_it():
    expected = _child_batch(None)  # the parent's pool is now running
    with mp.get_context("fork").Pool(2) as pool:
        got = pool.map_async(_child_batch, range(2)).get(timeout=120)
    assert got == [expected, expected]


def test_batch_errors_name_the_grasp_across_chunks():
    part = Polygon(SQUARE)
    features = np.tile(np.arange(4, dtype=np.int64), (200_000, 1))
    t = np.full((200_000, 4), 0.5)
    t[150_000, 2] = 1.5
    try:
        part.check_batch(features, t)
    except ValueError as e:
        assert "grasp 150000" in str(e), str(e)
    else:
        raise AssertionError("t = 1.5 accepted")
