"""Shared pieces of the fuzz suite (issue 27): the example budget, the contract every
target asserts, and a guard that turns a hang into a failure.

The budget is ``FUZZ_EXAMPLES`` examples per target (default 40, so that ``make test``
stays quick; ``make test-full`` runs 2000). ``FUZZ_TIMEOUT`` seconds (default 30) is
how long one example may take before it counts as a hang.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
from pathlib import Path

from hypothesis import HealthCheck, settings

from immobilize.errors import ImmobilizeError

ROOT = Path(__file__).resolve().parents[2]
BRACKET_JSON = ROOT / "examples" / "bracket.json"
# examples/bracket.json, counter-clockwise, v2 v6 v7 concave.
BRACKET = [[0, 0], [26, 0], [32, 6], [38, 0], [64, 0], [64, 14], [28, 14], [20, 22],
           [20, 48], [0, 48]]

EXAMPLES = max(1, int(os.environ.get("FUZZ_EXAMPLES", "40")))
TIMEOUT = float(os.environ.get("FUZZ_TIMEOUT", "30"))

#: The settings of every target: the budget, no deadline (the hang guard bounds the time
#: instead), no example database (each run explores afresh; findings become regression
#: tests in test_fuzz_findings.py).
FUZZ = settings(max_examples=EXAMPLES, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.filter_too_much,
                                       HealthCheck.function_scoped_fixture])


class Hang(Exception):
    """One example ran longer than ``FUZZ_TIMEOUT`` seconds."""


@contextlib.contextmanager
def no_hang(what: object = "", seconds: float = TIMEOUT):
    """Fail with :class:`Hang` if the body runs longer than ``seconds`` (SIGALRM: the
    engine asks for signals between chunks of work, so a long computation stops)."""
    if not hasattr(signal, "setitimer"):
        yield
        return

    message = f"more than {seconds} s: {what!r}"[:2000]
    fired = []

    def on_alarm(signum, frame):
        fired.append(True)
        raise Hang(message)

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    except KeyboardInterrupt:
        # The engine reports an exception from a signal handler as KeyboardInterrupt.
        if fired:
            raise Hang(message) from None
        raise
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def contract(call, *args, what: object = None, seconds: float | None = None, **kwargs):
    """``call(*args, **kwargs)`` under the error contract: it returns, or raises an
    :class:`ImmobilizeError`; anything else (ValueError, TypeError, RecursionError, the
    core's PanicException, a hang) fails the test. Returns ``(result, error)``."""
    try:
        with no_hang(what if what is not None else (args, kwargs), seconds or TIMEOUT):
            return call(*args, **kwargs), None
    except ImmobilizeError as exc:
        message = str(exc)
        assert message and "\n" not in message, f"not one line: {message!r}"
        return None, exc


def add_tests_dir_to_path() -> None:
    """Make ``tests/`` importable (``from test_cli_errors import ...``)."""
    here = str(ROOT / "tests")
    if here not in sys.path:
        sys.path.insert(0, here)
