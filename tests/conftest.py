"""Shared test set-up: library caches go to a temporary directory, not the home directory.

matplotlib (PNG pictures) writes its font list to MPLCONFIGDIR, by default under
~/.config; the tests point it at a directory removed when the run ends (building the list
afresh costs about a second, once per run). Subprocesses of the tests inherit it.
"""

from __future__ import annotations

import os
import shutil
import tempfile


def pytest_configure(config):
    if "MPLCONFIGDIR" not in os.environ:
        path = tempfile.mkdtemp(prefix="immobilize-tests-mpl-")
        os.environ["MPLCONFIGDIR"] = path
        config.stash_mpl_dir = path


def pytest_unconfigure(config):
    path = getattr(config, "stash_mpl_dir", None)
    if path:
        shutil.rmtree(path, ignore_errors=True)
        del os.environ["MPLCONFIGDIR"]
