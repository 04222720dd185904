"""Fuzz the command line (issue 27): random argument vectors for ``info``, ``check``,
``enumerate --count`` and ``regions --count`` on examples/bracket.json, with option values
negative, huge, non-numeric or missing. Every run exits 0, or 2 with exactly one line
``immobilize: error: ...`` on standard error. Fewer examples than the other targets
(``FUZZ_EXAMPLES // 10``, at least 5): each is a process.
"""

from __future__ import annotations

import sys
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fuzz_common import BRACKET_JSON, EXAMPLES, FUZZ, add_tests_dir_to_path  # noqa: E402

add_tests_dir_to_path()

from test_cli_errors import assert_one_line_error, run_cli  # noqa: E402

PART = str(BRACKET_JSON)
NUMBER = st.one_of(
    st.integers(-10, 100).map(str), st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["0", "-0", "-1", "1e309", "-1e309", "nan", "inf", "9" * 5000, "1/3", "1/0",
                     "0x10", "1_000", "", " ", "abc", "2", "4", "0.3", "18446744073709551616",
                     "-9223372036854775809", "1e-320", "٣", "--", "-h"]),
    st.text(max_size=6),
)
FINGER = st.one_of(
    st.builds(lambda i, t: f"e{i}:{t}", st.integers(-2, 12), st.sampled_from(["0.5", "1/3", "0", "1", "nan", "9" * 5000])),
    st.builds(lambda i: f"v{i}", st.integers(-2, 12)),
    st.sampled_from(["v2", "e5:0.5", "e8:0.5", "x", "", "e" + "9" * 30 + ":0.5"]),
    st.text(max_size=6),
)


def opt(name, values):
    return st.tuples(st.just(name), values).map(list)


@st.composite
def argv(draw):
    command = draw(st.sampled_from(["info", "check", "enumerate", "regions"]))
    part = draw(st.sampled_from([PART, PART, PART, "missing.json", "", "-"]))
    args = [command, part]
    options = {
        "info": [st.just(["--json"])],
        "check": [opt("-f", FINGER), opt("--mu", NUMBER), st.just(["--json"])],
        "enumerate": [st.just(["--count"]), opt("--kind", st.sampled_from(["form", "force", "second-order", "all", "x", ""])),
                      opt("--mu", NUMBER), opt("--max-fingers", NUMBER), st.just(["--rank", "margin"]),
                      opt("--top", NUMBER), opt("--min-margin", NUMBER), st.just(["--include-redundant"]),
                      st.just(["--per-feature"]), opt("--format", st.sampled_from(["jsonl", "csv", "x"])),
                      opt("--sample", NUMBER), opt("--seed", NUMBER)],
        "regions": [st.just(["--count"]), opt("--epsilon", NUMBER), opt("-e", st.sampled_from(["4", "8", "16", "1e-9"])),
                    opt("--max-fingers", NUMBER), opt("--max-patches", NUMBER),
                    opt("--format", st.sampled_from(["jsonl", "csv"]))],
    }[command] + [opt("--flatten", NUMBER), opt("--contour", NUMBER), st.just(["--bogus"])]
    for extra in draw(st.lists(st.sampled_from(options), max_size=5)):
        args += draw(extra)
    if command in ("enumerate", "regions") and draw(st.integers(0, 9)):
        args.append("--count")       # records of the whole bracket would be slow to print
    if command == "enumerate" and "--kind" not in args and draw(st.booleans()):
        # Second-order and form counts of the bracket are quick; keep force small too.
        args += ["--kind", draw(st.sampled_from(["form", "second-order"]))]
    if command == "regions" and not {"--epsilon", "-e"} & set(args):
        args += ["--epsilon", draw(st.sampled_from(["4", "8", "x", "-1"]))]
    if command == "check" and draw(st.integers(0, 3)):
        args += ["-f", "v2", "-f", "e5:0.5", "-f", "e8:0.5"]
    return args


@settings(FUZZ, max_examples=max(5, EXAMPLES // 10))
@given(args=argv())
def test_cli_exits_0_or_2_with_one_line(args):
    if "--count" not in args and args[0] in ("enumerate", "regions"):
        args = args + ["-o", "/dev/null"]
    proc = run_cli(*args)
    assert proc.returncode in (0, 2), (args, proc.returncode, proc.stderr[-2000:])
    if proc.returncode == 2:
        assert_one_line_error(proc)
    else:
        assert "Traceback" not in proc.stderr, proc.stderr
