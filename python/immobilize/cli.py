"""The ``immobilize`` command-line tool.

Commands mirror the Python API: ``info`` (``Polygon.info``), ``check``
(``Polygon.check``), ``enumerate`` (``Polygon.enumerate`` / ``count`` /
``write_grasps``), ``plot`` (``immobilize.plot.write_picture``) and ``report``
(``immobilize.report.write_report``).

Error policy (FORMATS.md): every bad input, including a usage mistake, exits with status
2 after printing exactly one line on standard error, ``immobilize: error: <where>:
<problem>``; never a traceback. Click therefore runs with ``standalone_mode=False`` so
that its own errors come back here to be printed our way. A bug (an exception that is
not bad input) prints one line too and exits 1; set ``IMMOBILIZE_DEBUG=1`` for the
traceback.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import sys
import threading
from pathlib import Path

import click

from immobilize import __version__
from immobilize.closure import as_mu, parse_finger
from immobilize.errors import ImmobilizeError
from immobilize.part import Part
from immobilize.parts import Polygon

__all__ = ["cli", "main"]

EXIT_BAD_INPUT = 2
EXIT_BUG = 1
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143
_TERMINATED = False


def _on_sigterm(signum, frame):
    # SIGTERM stops a run as Ctrl-C does (the engine asks for signals between chunks), so
    # that the partial output is removed; the exit status says which.
    global _TERMINATED
    _TERMINATED = True
    raise KeyboardInterrupt

_PART = click.argument("part", metavar="PART")
_FINGERS = click.option(
    "--finger", "-f", "fingers", multiple=True, metavar="F",
    help="A finger: e<i>:<t> on edge i (0 < t < 1, decimal or p/q) or v<i> at concave "
         "vertex i. Repeat for each finger.")
_MU = click.option("--mu", metavar="MU", default=None,
                   help="Coulomb friction coefficient (>= 0); adds the force-closure test.")


def _remember_read_option(ctx: click.Context, param: click.Parameter, value):
    # The reader options are not passed to the commands: _read_part finds them here, so
    # each command reads its PART the same way without a parameter of its own.
    if param.name == "flatten" and value is not None and not (math.isfinite(value) and value > 0):
        raise click.BadParameter("expected a positive length such as 0.01 (the largest "
                                 "distance from a curve to its chords, in the part's unit)",
                                 ctx=ctx, param=param)
    ctx.meta[f"immobilize.read.{param.name}"] = value
    return value


def _reader_options(command):
    """The PART reading options: --flatten TOL and --contour K (see docs/formats.md)."""
    command = click.option(
        "--contour", type=click.IntRange(min=0), default=None, metavar="K",
        expose_value=False, callback=_remember_read_option,
        help="Read outline K (0-based, file order) of a file holding several.")(command)
    return click.option(
        "--flatten", type=float, default=None, metavar="TOL", expose_value=False,
        callback=_remember_read_option,
        help="Replace curves in SVG/DXF parts by chords within TOL (part units); "
             "without it curves are an error.")(command)


def _read_part(part: str) -> Part:
    """The part in the file, of the kind the file names."""
    meta = click.get_current_context().meta
    return Part.from_file(part, flatten=meta.get("immobilize.read.flatten"),
                          contour=meta.get("immobilize.read.contour"))


class _OutputError(ImmobilizeError):
    """A file we were asked to write cannot be written."""


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", "-V", prog_name="immobilize",
                      message="%(prog)s %(version)s")
def cli() -> None:
    """Decide immobilizing grasps of polygon parts with point fingers."""


@cli.command()
@_PART
@_reader_options
@click.option("--json", "as_json", is_flag=True, help="Print JSON instead of text.")
def info(part: str, as_json: bool) -> None:
    """Describe a part: edges, concave vertices, orientation, bounding box."""
    polygon = _read_part(part)
    data = polygon.info()
    if as_json:
        click.echo(json.dumps(data, indent=2))
        return
    units = f" {data['units']}" if data["units"] else ""
    xmin, ymin, xmax, ymax = data["bbox"]
    orientation = {"ccw": "counter-clockwise", "cw": "clockwise"}[data["orientation"]]
    concave = ", ".join(data["concave_vertices"]) or "none"
    click.echo(f"{part}: polygon, {data['n_vertices']} vertices, {orientation}, "
               f"{'rectilinear' if data['rectilinear'] else 'not rectilinear'}")
    click.echo(f"bounding box: ({_num(xmin)}, {_num(ymin)}) to ({_num(xmax)}, {_num(ymax)})"
               f"{units}")
    click.echo(f"concave vertices: {concave}")
    click.echo("edges:")
    for edge in data["edges"]:
        i = edge["index"]
        j = (i + 1) % data["n_vertices"]
        click.echo(f"  e{i:<3} v{i} {_point(edge['from'])} -> v{j} {_point(edge['to'])}"
                   f"  length {_num(edge['length'])}{units}")


@cli.command()
@_PART
@_reader_options
@_FINGERS
@_MU
@click.option("--json", "as_json", is_flag=True, help="Print the FORMATS.md JSON object.")
def check(part: str, fingers: tuple[str, ...], mu: str | None, as_json: bool) -> None:
    """Decide form closure, force closure (with --mu) and second-order immobility."""
    parsed = [parse_finger(f) for f in fingers]
    mu_value = as_mu(mu)
    polygon = _read_part(part)
    if not parsed:
        raise click.UsageError("no fingers given; add --finger e<i>:<t> or --finger v<i>")
    result = polygon.check(parsed, mu=mu_value)
    if as_json:
        click.echo(json.dumps(result.to_dict()))
        return
    units = f" {polygon.units}" if polygon.units else ""
    click.echo(f"part: {part} ({polygon.n} vertices)")
    click.echo(f"fingers: {' '.join(str(f) for f in parsed) or '(none)'}")
    margin = f"  (margin {result.margin:.6g}{units})" if result.form_closure else ""
    click.echo(f"form closure:  {_yes(result.form_closure)}{margin}")
    if result.force_closure is not None:
        fmargin = (f", margin {result.force_margin:.6g}{units}"
                   if result.force_closure and result.force_margin is not None else "")
        click.echo(f"force closure: {_yes(result.force_closure)}  (mu = {mu.strip()}{fmargin})")
    click.echo(f"second order:  {_yes(result.second_order)}  "
               f"({result.second_order_method})")
    friction = (f"  (with friction: {result.force_quality:.6g})"
                if result.force_quality is not None else "")
    click.echo(f"quality:       {result.quality:.6g}{friction}")
    for name, cert in (("form", result.form_certificate), ("force", result.force_certificate)):
        if cert:
            wrench = ", ".join(f"{c:.6g}" for c in cert["wrench"])
            click.echo(f"not in {name} closure: the fingers cannot resist the wrench "
                       f"(fx, fy, tau) = ({wrench})")


@cli.command()
@_PART
@_reader_options
@_FINGERS
@_MU
@click.option("--grasps", "grasps_file", default=None, metavar="FILE",
              help="Draw grasp records from FILE (JSONL, as 'immobilize enumerate' writes), "
                   "one panel each, instead of --finger.")
@click.option("--top", type=click.IntRange(min=1), default=6, show_default=True, metavar="K",
              help="With --grasps: draw the first K records of the file.")
@click.option("--columns", type=click.IntRange(min=1), default=None, metavar="N",
              help="With --grasps: panels per row (default up to 3).")
@click.option("--output", "-o", "output", required=True, metavar="OUT.svg|png",
              help="Picture to write: .svg (no dependency) or .png (matplotlib).")
def plot(part: str, fingers: tuple[str, ...], mu: str | None, grasps_file: str | None,
         top: int, columns: int | None, output: str) -> None:
    """Draw a part with its fingers, their lines of force and friction cones.

    With --grasps, draw the first --top records of a grasp-record file as small
    multiples: each panel shows one witness placement, its verdict and, when the record
    has one, its independent intervals. --mu applies to records without their own mu
    (force records always use theirs).
    """
    from immobilize.plot import PICTURE_SUFFIXES, write_picture

    suffix = Path(output).suffix.lower()
    if suffix not in PICTURE_SUFFIXES:
        raise _OutputError(f"{output}: cannot write {suffix or 'suffix-less'} pictures; "
                           "use .svg or .png")
    if grasps_file is not None and fingers:
        raise click.UsageError("give either --finger or --grasps FILE, not both")
    parsed = [parse_finger(f) for f in fingers]
    mu_value = as_mu(mu)
    polygon = _read_part(part)
    records = None
    if grasps_file is not None:
        from immobilize.records import read_grasp_records

        records = read_grasp_records(grasps_file, limit=top)
    try:
        write_picture(output, polygon, parsed, grasps=records, mu=mu_value, title=part,
                      columns=columns)
    except OSError as exc:
        raise _OutputError(f"{output}: cannot write file: {exc.strerror or exc}") from None
    click.echo(f"wrote {output}")


@cli.command()
@_PART
@_reader_options
@_MU
@click.option("--output", "-o", "output", required=True, metavar="REPORT.html",
              help="The HTML file to write (one self-contained file).")
@click.option("--max-rows", type=click.IntRange(min=0), default=None, metavar="N",
              help="At most N table rows per kind (default 20,000; the first ones).")
@click.option("--best", type=click.IntRange(min=0), default=None, metavar="K",
              help="Best grasps drawn per kind (default 6).")
def report(part: str, mu: str | None, output: str, max_rows: int | None,
           best: int | None) -> None:
    """Write an HTML report: counts, the best grasps drawn, a table of all grasps.

    Form closure always; force closure too with --mu. See docs/cli.md.
    """
    from immobilize.report import BEST, MAX_ROWS, write_report

    mu_value = as_mu(mu)
    polygon = _read_part(part)
    try:
        summary = write_report(polygon, output, mu=mu_value, title=part,
                               max_rows=MAX_ROWS if max_rows is None else max_rows,
                               best=BEST if best is None else best)
    except OSError as exc:
        raise _OutputError(f"{output}: cannot write file: {exc.strerror or exc}") from None
    shown = ", ".join(f"{summary['rows'][k]:,} of {summary['total'][k]:,} {k}"
                      for k in summary["total"])
    click.echo(f"wrote {output} ({shown} grasps in the table)")


@cli.command()
@_PART
@_reader_options
@click.option("--kind", default="form", show_default=True, metavar="KIND",
              help="form (frictionless form closure, up to 4 fingers), force (Coulomb "
                   "friction, up to 3 fingers; needs --mu), second-order (frictionless, "
                   "curvature included: CSU edge triples and vertex-edge pairs) or all "
                   "(form, force when --mu is given, then second-order).")
@click.option("--mu", default=None, metavar="MU",
              help="Friction coefficient for --kind force or all (decimal or p/q).")
@click.option("--format", "fmt", type=click.Choice(["jsonl", "csv"]), default="jsonl",
              show_default=True, help="Record format.")
@click.option("--output", "-o", "output", default=None, metavar="FILE",
              help="Write records to FILE instead of standard output.")
@click.option("--include-redundant", is_flag=True,
              help="Also report combinations of which a proper sub-multiset already holds.")
@click.option("--count", "count_only", is_flag=True,
              help="Print counts per kind and combination type instead of records.")
@click.option("--max-fingers", type=click.IntRange(2, 4), default=None,
              help="At most 4 for form closure (default 4), 3 for force closure and second "
                   "order (default 3).")
@click.option("--rank", type=click.Choice(["margin", "quality"]), default=None,
              help="margin (form closure): give each combination its most robust region (an "
                   "interval per edge finger; records get \"margin\" and \"region\", the "
                   "witness is the region's centre) and list the best first. quality (every "
                   "kind): list the records best quality first.")
@click.option("--min-quality", type=float, default=None, metavar="Q",
              help="Only records whose witness has at least quality Q (the \"quality\" field, "
                   "in [0, 1]; see docs/theory.md); with --count, count only those.")
@click.option("--top", type=click.IntRange(min=0), default=None, metavar="K",
              help="With --rank: only the first K records (by margin, the others are cut by "
                   "bounds, not ranked).")
@click.option("--min-margin", type=float, default=None, metavar="M",
              help="With --rank margin: only combinations whose margin is at least M "
                   "(length units).")
@click.option("--per-feature", is_flag=True,
              help="With --count (form closure): also how many combinations use each edge "
                   "and concave vertex, per combination type (a table with --format csv).")
@click.option("--sample", type=click.IntRange(min=0), default=None, metavar="K",
              help="Form closure: only K records, drawn uniformly at random among all "
                   "combinations (all of them when there are fewer), in the usual order.")
@click.option("--seed", type=click.IntRange(min=0, max=2**64 - 1), default=0, show_default=True,
              help="Seed of --sample (the same seed gives the same records).")
def enumerate(part: str, kind: str, mu: str | None, fmt: str, output: str | None,
              include_redundant: bool, count_only: bool, max_fingers: int | None,
              rank: str | None, min_quality: float | None, top: int | None,
              min_margin: float | None, per_feature: bool, sample: int | None,
              seed: int) -> None:
    """Every minimal combination of fingers that immobilizes the part, with a witness."""
    if kind not in ("form", "force", "second-order", "all"):
        raise click.UsageError(f"--kind {kind!r}: expected form, force, second-order or all")
    if per_feature and (not count_only or kind != "form" or rank is not None):
        raise click.UsageError("--per-feature goes with --count and --kind form (no --rank)")
    if sample is not None and (kind != "form" or rank is not None or count_only):
        raise click.UsageError("--sample is for --kind form records (no --rank, no --count)")
    if (top is not None or min_margin is not None) and rank is None:
        raise click.UsageError("--top and --min-margin need --rank margin")
    if min_quality is not None and not (math.isfinite(min_quality) and min_quality >= 0):
        raise click.UsageError(f"--min-quality {min_quality}: expected a finite number >= 0")
    if (min_quality is not None or rank == "quality") and (per_feature or sample is not None):
        raise click.UsageError("--min-quality and --rank quality go without --per-feature "
                               "and --sample")
    if rank == "quality" and min_margin is not None:
        raise click.UsageError("--min-margin goes with --rank margin")
    if rank == "margin":
        if kind != "form":
            raise click.UsageError(f"--rank margin is for --kind form, not {kind}")
        if include_redundant:
            raise click.UsageError("--rank margin reports minimal combinations only "
                                   "(no --include-redundant)")
        if min_margin is not None and not (math.isfinite(min_margin) and min_margin >= 0):
            raise click.UsageError(f"--min-margin {min_margin}: expected a finite number >= 0")
    if kind == "force" and mu is None:
        raise click.UsageError(f"--kind {kind} needs --mu MU (the friction coefficient)")
    if kind in ("form", "second-order") and mu is not None:
        raise click.UsageError(f"--mu is for --kind force or all ({kind} is frictionless)")
    if kind == "second-order" and include_redundant:
        raise click.UsageError("--include-redundant is not available for --kind second-order "
                               "(every superset of a reported combination holds the part too)")
    if kind == "second-order" and max_fingers == 4:
        raise click.UsageError("--kind second-order: --max-fingers 2 or 3 (four frictionless "
                               "fingers are the form-closure enumeration)")
    polygon = _read_part(part)
    if kind == "all":
        jobs = [("form", None)] + ([("force", mu)] if mu is not None else [])
        if not include_redundant:
            jobs.append(("second-order", None))
    else:
        jobs = [(kind, mu)]
    fingers = {k: (None if max_fingers is None else
                   (min(max_fingers, 3) if kind == "all" and k != "form" else max_fingers))
               for k, _ in jobs}
    progress = _progress_bar() if sys.stderr.isatty() else None
    if per_feature:
        try:
            table = polygon.feature_counts(include_redundant=include_redundant,
                                           max_fingers=fingers["form"], progress=progress)
        finally:
            if progress is not None:
                click.echo("", err=True)
        _write_feature_counts(table, fmt, output)
        return
    if count_only:
        counts = {}
        try:
            for k, m in jobs:
                if rank == "margin":
                    counts.update(polygon.count(k, max_fingers=fingers[k], progress=progress,
                                                top=top, min_margin=min_margin
                                                if min_margin is not None else 0.0,
                                                min_quality=min_quality))
                    continue
                counts.update(polygon.count(k, mu=m, include_redundant=include_redundant,
                                            max_fingers=fingers[k], progress=progress,
                                            min_quality=min_quality,
                                            **({"rank": "quality", "top": top}
                                               if rank == "quality" else {})))
        finally:
            if progress is not None:
                click.echo("", err=True)
        _write_text(json.dumps(counts) + "\n", output, "counts")
        return
    if kind == "all" and fmt == "csv":
        raise click.UsageError("--kind all writes JSONL only (the CSV columns differ per kind)")
    sys.stdout.flush()
    written = 0
    with _writing(progress), _staged(output if len(jobs) > 1 else None) as target:
        if target is not None:
            open(target, "w").close()  # one file for all kinds, appended in turn
        for k, m in jobs:
            written += polygon.write_grasps(target or output, kind=k, mu=m, format=fmt,
                                            include_redundant=include_redundant,
                                            max_fingers=fingers[k], progress=progress,
                                            append=len(jobs) > 1, rank=rank, top=top,
                                            min_margin=min_margin, sample=sample, seed=seed,
                                            min_quality=min_quality)
    if output is not None:
        click.echo(f"wrote {written} records to {output}", err=True)


def _write_feature_counts(table, fmt: str, output: str | None) -> None:
    """`enumerate --count --per-feature`: JSON (counts per type, and per feature) or a
    CSV table (one row per feature)."""
    types = [t for t in table.dtype.names if t not in ("feature", "total")]
    if fmt == "csv":
        lines = [",".join(["feature", "total", *types])]
        lines += [",".join([str(r["feature"]), str(int(r["total"]))] + [str(int(r[t])) for t in types])
                  for r in table]
        text = "\n".join(lines) + "\n"
    else:
        per = {str(r["feature"]): {"total": int(r["total"]), **{t: int(r[t]) for t in types}}
               for r in table}
        text = json.dumps({"kind": "form", "per_feature": per}) + "\n"
    _write_text(text, output, f"per-feature counts of {len(table)} features")


@cli.command()
@_PART
@_reader_options
@click.option("--epsilon", "-e", "epsilon", type=float, required=True, metavar="E",
              help="Patch length, in the part's length unit: each edge is cut into closed "
                   "patches of length E from its start vertex (a shorter last piece is "
                   "dropped).")
@click.option("--format", "fmt", type=click.Choice(["jsonl", "csv"]), default="jsonl",
              show_default=True, help="Record format.")
@click.option("--output", "-o", "output", default=None, metavar="FILE",
              help="Write records to FILE instead of standard output.")
@click.option("--count", "count_only", is_flag=True,
              help="Print counts per combination type instead of records.")
@click.option("--max-fingers", type=click.IntRange(2, 4), default=4, show_default=True,
              help="At most this many fingers.")
@click.option("--plot", "picture", default=None, metavar="FILE",
              help="Also draw the part with its --top most robust grasps and their "
                   "intervals (SVG or PNG by extension).")
@click.option("--top", type=click.IntRange(min=1), default=6, show_default=True, metavar="K",
              help="How many grasps --plot draws.")
@click.option("--max-patches", type=click.IntRange(min=1), default=2**24, show_default=True,
              metavar="N", help="At most N patches on all edges together; a smaller "
                                "--epsilon is refused before any work.")
def regions(part: str, epsilon: float, fmt: str, output: str | None, count_only: bool,
            max_fingers: int, picture: str | None, top: int, max_patches: int) -> None:
    """Every independent form-closure region made of edge patches (thesis chapter 7).

    A record is a minimal form-closure combination with one patch per edge finger such
    that every placement of the fingers anywhere in their patches (vertex fingers at
    their vertex) holds the part, decided exactly.
    """
    if not (math.isfinite(epsilon) and epsilon > 0):
        raise click.UsageError(f"--epsilon {epsilon}: expected a finite patch length > 0")
    polygon = _read_part(part)
    progress = _progress_bar() if sys.stderr.isatty() else None
    with _writing(progress):
        if count_only:
            counts = polygon.count_regions(epsilon, max_fingers=max_fingers, progress=progress,
                                           max_patches=max_patches)
            _write_text(json.dumps(counts) + "\n", output, "counts")
        else:
            sys.stdout.flush()
            n = polygon.write_regions(output, epsilon=epsilon, format=fmt,
                                      max_fingers=max_fingers, progress=progress,
                                      max_patches=max_patches)
            if output is not None:
                click.echo(f"wrote {n} records to {output}", err=True)
    if picture is not None:
        _plot_best(polygon, picture, top, max_fingers)


def _plot_best(polygon: Polygon, picture: str, top: int, max_fingers: int) -> None:
    """Draw the part with its ``top`` most robust grasps and their intervals."""
    from immobilize.plot import PICTURE_SUFFIXES, write_picture
    from immobilize.records import records_from_array

    suffix = Path(picture).suffix.lower()
    if suffix not in PICTURE_SUFFIXES:
        raise _OutputError(f"{picture}: cannot write {suffix or 'suffix-less'} pictures; "
                           "use .svg or .png")
    rows = polygon.enumerate("form", max_fingers=max_fingers, rank="margin", top=top)
    records = records_from_array(rows, "form", part=polygon)
    try:
        write_picture(picture, polygon, [], grasps=records, title="most robust grasps")
    except OSError as exc:
        raise _OutputError(f"{picture}: cannot write file: {exc.strerror or exc}") from None
    click.echo(f"wrote {picture} ({len(records)} most robust grasps)", err=True)


def _write_text(text: str, output: str | None, what: str) -> None:
    """`text` to standard output, or to the file `output` (then a line on standard error
    says what was written): `-o` means the same for every command that prints."""
    if output is None:
        click.echo(text, nl=False)
        return
    try:
        with open(output, "w") as f:
            f.write(text)
    except OSError as exc:
        raise _OutputError(f"{output}: cannot write file: {exc.strerror or exc}") from None
    click.echo(f"wrote {what} to {output}", err=True)


@contextlib.contextmanager
def _staged(output: str | None):
    """A temporary name beside `output` to write it under, renamed to `output` when the
    block completes and removed when it does not, so that an interrupted or failed run
    leaves no partial file under the name asked for (None for standard output; a pipe
    or a device is written in place). The engine does the same for one write."""
    if output is None or (os.path.exists(output) and not os.path.isfile(output)):
        yield None if output is None else output
        return
    temp = f"{output}.partial-{os.getpid()}"
    try:
        yield temp
        os.replace(temp, output)
    except BaseException:
        with contextlib.suppress(OSError):
            os.remove(temp)
        raise


@contextlib.contextmanager
def _writing(progress):
    """Around writing records: an unwritable output is a one-line error (a closed pipe
    is left to ``main``), and the progress line is ended."""
    try:
        yield
    except OSError as exc:
        if isinstance(exc, BrokenPipeError):
            raise
        raise _OutputError(str(exc)) from None
    finally:
        if progress is not None:
            click.echo("", err=True)


def _progress_bar():
    """A one-line progress report on standard error (only used on a terminal)."""
    def report(done: int, total: int) -> None:
        frac = done / total if total else 1.0
        bar = "#" * int(30 * frac)
        click.echo(f"\renumerating [{bar:<30}] {100 * frac:5.1f}%",
                   err=True, nl=False)
    return report


def _yes(flag: bool) -> str:
    return "yes" if flag else "no"


def _num(x: float) -> str:
    return f"{x:.10g}"


def _point(p) -> str:
    return f"({_num(p[0])}, {_num(p[1])})"


def _usage_where(exc: click.UsageError) -> str:
    # "immobilize check" -> "check: ", so the line says which command was misused.
    ctx = exc.ctx
    words = ctx.command_path.split()[1:] if ctx is not None else []
    return f"{' '.join(words)}: " if words else ""


def _fail(message: str, status: int) -> int:
    # One line, whatever the message contains: scripts read stderr line by line.
    click.echo(f"immobilize: {' '.join(message.split())}", err=True)
    return status


def _silence_stdout() -> None:
    # What is left in the buffer would fail again when Python flushes it at exit.
    try:
        sys.stdout = open(os.devnull, "w")
    except OSError:
        pass


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return (and, as a script, exit with) the status.

    Examples
    --------
    >>> main(["--version"])  # doctest: +SKIP
    immobilize 0.1.0
    0
    """
    args = sys.argv[1:] if argv is None else argv
    if argv is None and threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        status = cli.main(args, prog_name="immobilize", standalone_mode=False)
    except ImmobilizeError as exc:
        return _fail(f"error: {exc}", EXIT_BAD_INPUT)
    except click.exceptions.NoArgsIsHelpError:
        return _fail("error: missing command; try 'immobilize --help'", EXIT_BAD_INPUT)
    except click.UsageError as exc:
        return _fail(f"error: {_usage_where(exc)}{exc.format_message()}", EXIT_BAD_INPUT)
    except click.ClickException as exc:
        return _fail(f"error: {exc.format_message()}", EXIT_BAD_INPUT)
    except (click.Abort, KeyboardInterrupt):
        if _TERMINATED:
            return _fail("terminated (no output file was left under its name)", EXIT_TERMINATED)
        return _fail("interrupted", EXIT_INTERRUPTED)
    except BrokenPipeError:
        # The reader went away (| head); that is not an error of ours.
        sys.stderr.close()
        return 0
    except OSError as exc:
        # Standard output cannot be written (a full disk): the output is incomplete.
        _silence_stdout()
        return _fail(f"error: cannot write to standard output: {exc.strerror or exc}",
                     EXIT_BAD_INPUT)
    except Exception as exc:  # noqa: BLE001 - the promise is: never a traceback
        if os.environ.get("IMMOBILIZE_DEBUG"):
            raise
        return _fail(f"internal error: {type(exc).__name__}: {exc} "
                     "(set IMMOBILIZE_DEBUG=1 for the traceback)", EXIT_BUG)
    return status if isinstance(status, int) else 0


if __name__ == "__main__":
    sys.exit(main())
