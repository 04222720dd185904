"""The HTML report of a part: counts, the best grasps drawn, and a table of all grasps.

``immobilize report PART -o report.html [--mu MU]`` and :func:`write_report` write one
self-contained HTML file (inline CSS, inline SVG pictures, inline JavaScript; no
external resource, so it opens offline and can be mailed as is):

- **The part**: its picture with indexed edges and concave vertices, and a summary.
- **Counts** per kind and combination type, from :meth:`Polygon.count`: form closure
  always (minimal combinations of at most four frictionless fingers), force closure
  when ``mu`` is given (at most three fingers with Coulomb friction ``mu``).
- **Best grasps**, drawn as small multiples (:func:`immobilize.plot.render_grasps_svg`).
  Form closure: the ``best`` most robust combinations of the whole enumeration
  (``Polygon.enumerate("form", top=best)``: each with its independent region, ranked by
  its margin, docs/theory.md), drawn at the region's centre with the region's intervals.
  Force closure: the first ``best``
  combinations with the fewest fingers, in enumeration order (there is no force-closure
  quality measure yet).
- **All grasps**: a table with one row per combination (kind, number in enumeration
  order, combination type, features, witness with ``t`` to 6 digits, margin), sortable
  by any column and filtered by words (each must be a feature, a kind or a combination
  type of the row), 100 rows a page. The page embeds at most ``max_rows`` rows per kind
  (default :data:`MAX_ROWS`, 20,000: the first ones in enumeration order) and says so
  when a kind has more; ``immobilize enumerate`` writes them all. The table's state can
  be given in the address: ``report.html#q=v2&kind=form&sort=margin&desc=1``.

The file is deterministic: the same part and options give the same bytes.
"""

from __future__ import annotations

import html
import json
import math
import os
import numpy as np

from immobilize.closure import as_mu
from immobilize.parts import GRASP_DTYPE
from immobilize.plot import render_grasps_svg, render_svg
from immobilize.records import GraspRecord, records_from_array

__all__ = ["render_report", "write_report", "MAX_ROWS", "BEST"]

#: Default cap on the table rows embedded per kind of closure.
MAX_ROWS = 20_000
#: Default number of best grasps drawn per kind.
BEST = 6


def write_report(part, path: str | os.PathLike, *, mu=None, title: str | None = None,
                 max_rows: int = MAX_ROWS, best: int = BEST) -> dict:
    """Write the HTML report of a part (see the module documentation for its content).

    Parameters
    ----------
    part : Polygon
    path : str or path-like
        The HTML file to write.
    mu : float, Fraction or str, optional
        Friction coefficient: adds force closure (counts, best grasps, rows).
    title : str, optional
        Heading of the page (for instance the part's file name).
    max_rows : int
        At most this many table rows per kind (the first in enumeration order).
    best : int
        Best grasps drawn per kind.

    Returns
    -------
    dict
        ``{"counts": {...}, "rows": {"form": embedded, ...}, "total": {"form": n, ...}}``.

    Examples
    --------
    >>> from immobilize import Polygon
    >>> part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
    >>> write_report(part, "report.html")["total"]  # doctest: +SKIP
    {'form': 5}
    """
    page, summary = _build(part, mu, title, max_rows, best)
    with open(path, "w", encoding="utf-8") as stream:
        stream.write(page)
    return summary


def render_report(part, *, mu=None, title: str | None = None, max_rows: int = MAX_ROWS,
                  best: int = BEST) -> str:
    """The HTML report of :func:`write_report`, as a string.

    Examples
    --------
    >>> from immobilize import Polygon
    >>> page = render_report(Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]]))
    >>> page.startswith("<!DOCTYPE html>") and "<svg" in page
    True
    """
    return _build(part, mu, title, max_rows, best)[0]


# -- collecting --------------------------------------------------------------------------

def _build(part, mu, title, max_rows, best) -> tuple[str, dict]:
    mu = as_mu(mu)
    if not isinstance(max_rows, int) or isinstance(max_rows, bool) or max_rows < 0:
        raise ValueError(f"max_rows = {max_rows!r}: expected a non-negative integer")
    if not isinstance(best, int) or isinstance(best, bool) or best < 0:
        raise ValueError(f"best = {best!r}: expected a non-negative integer")
    jobs = [("form", None)] + ([("force", mu)] if mu is not None else []) + [("second-order", None)]
    counts: dict = {}
    tables: dict[str, _Rows] = {}
    for kind, m in jobs:
        counts.update(part.count(kind, mu=m))
        tables[kind] = _first_rows(part, kind, m, max_rows)
    total = {kind: sum(counts[kind].values()) for kind, _ in jobs}
    chosen = {kind: _best(part, rows, best) for kind, rows in tables.items()}
    summary = {"counts": counts, "rows": {k: len(v.rows) for k, v in tables.items()},
               "total": total}
    return _page(part, mu, title or "part", counts, total, tables, chosen, max_rows), summary


class _Rows:
    """The embedded rows of one kind: :meth:`Polygon.enumerate` rows and their margins."""

    def __init__(self, kind: str, mu, rows: np.ndarray, margins: np.ndarray):
        self.kind, self.mu, self.rows, self.margins = kind, mu, rows, margins


def _first_rows(part, kind, mu, max_rows) -> _Rows:
    """The first ``max_rows`` grasps of a kind, with the margin of each form witness."""
    chunks, n = [], 0
    if max_rows > 0:
        for batch in part.iter_enumerate(kind, mu=mu, batch_size=min(max_rows, 65536)):
            chunks.append(batch[: max_rows - n])
            n += len(chunks[-1])
            if n >= max_rows:
                break
    rows = np.concatenate(chunks) if chunks else np.zeros(0, dtype=GRASP_DTYPE)
    margins = _margins(part, rows) if kind == "form" else np.full(len(rows), np.nan)
    return _Rows(kind, mu, rows, margins)


def _margins(part, rows) -> np.ndarray:
    """``Polygon.check_batch`` margins of the witnesses, one per row (NaN for none)."""
    margins = np.full(len(rows), np.nan)
    for k in np.unique(rows["fingers"]).tolist():
        pick = np.flatnonzero(rows["fingers"] == k)
        sel = rows[pick]
        # Vertex fingers ignore t; the engine still wants a value inside (0, 1).
        t = np.where(sel["is_vertex"][:, :k], 0.5, sel["t"][:, :k])
        out = part.check_batch(sel["features"][:, :k], t, is_vertex=sel["is_vertex"][:, :k],
                               margin=True)
        margins[pick] = np.where(out["form_closure"], out["margin"], np.nan)
    return margins


def _best(part, table: _Rows, best: int) -> list[GraspRecord]:
    """Form: the most robust combinations of the whole enumeration, each with its
    independent region (``Polygon.enumerate("form", top=best)``), numbered by rank;
    force: fewest fingers first; second order: fewest fingers, then the largest
    clearance; ties in enumeration order (numbered by table row)."""
    n = len(table.rows)
    if table.kind == "form":
        ranked = part.enumerate("form", top=best)
        records = records_from_array(ranked, "form", part=part)
        return [_numbered(r, k + 1) for k, r in enumerate(records)]
    if table.kind == "second-order" and n:
        clear = np.where(np.isnan(table.rows["clearance"]), -np.inf, table.rows["clearance"])
        order = np.lexsort((np.arange(n), -clear, table.rows["fingers"]))
    else:
        order = np.lexsort((np.arange(n), table.rows["fingers"]))
    pick = order[:best]
    records = records_from_array(table.rows[pick], table.kind, mu=table.mu,
                                 margins=table.margins[pick], part=part)
    return [_numbered(r, int(j) + 1) for r, j in zip(records, pick)]


def _numbered(record: GraspRecord, number: int) -> GraspRecord:
    return GraspRecord(kind=record.kind, features=record.features, witness=record.witness,
                       mu=record.mu, redundant=record.redundant, margin=record.margin,
                       region=record.region, number=number)


# -- the page ----------------------------------------------------------------------------

def _page(part, mu, title, counts, total, tables, chosen, max_rows) -> str:
    from immobilize import __version__

    esc = html.escape
    units = part.units or ""
    xmin, ymin, xmax, ymax = part.bbox
    concave = ", ".join(f"v{i}" for i in part.concave_vertices.tolist()) or "none"
    orientation = {"ccw": "counter-clockwise", "cw": "clockwise"}[part.orientation]
    mu_text = "" if mu is None else f", force closure with mu = {_show(mu)}"
    out = [
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>immobilize report: {esc(title)}</title>",
        f"<style>{_CSS}</style>",
        "</head>",
        "<body>",
        "<header>",
        f"<h1>{esc(title)}</h1>",
        f'<p class="summary">Polygon with {part.n} vertices, {orientation}, bounding box '
        f"({_num(xmin)}, {_num(ymin)}) to ({_num(xmax)}, {_num(ymax)})"
        f"{' ' + esc(units) if units else ''}; "
        f"concave vertices: {esc(concave)}. Form closure{esc(mu_text)}. "
        f"Written by immobilize {esc(__version__)}.</p>",
        "</header>",
        '<div class="columns">',
        '<section id="part">',
        "<h2>The part</h2>",
        '<div class="figure">' + _inline(render_svg(part, title=title, id_prefix="part",
                                                      size=520)) + "</div>",
        "</section>",
        '<section id="counts">',
        "<h2>Counts</h2>",
        "<p>Minimal combinations of fingers (no proper sub-multiset holds the part): form "
        "closure with at most four frictionless fingers"
        + ("" if mu is None else f", force closure with at most three fingers and friction "
           f"mu = {esc(_show(mu))}")
        + ", second-order immobility (curvature included) with two or three frictionless "
        "fingers. A type such as <code>1v+2e</code> is one finger at a concave vertex and two on "
        "edges; <code>(1x2)</code> marks an edge carrying two fingers.</p>",
        _counts_table(counts, total),
        "</section>",
        "</div>",
        '<section id="best">',
        "<h2>Best grasps</h2>",
    ]
    n_form = len(tables["form"].rows)
    out.append(f"<p>Form closure: the most robust of all {total['form']:,} combinations, "
               "each with its independent region (green bands: any placement with every "
               "finger inside its band holds the part), ranked by its margin (the "
               "smallest half-width, in the part's unit); the drawn placement is the "
               "region's centre. Numbers are ranks.</p>")
    out.append(_figure(part, chosen["form"], None, title, "best-form", "form closure",
                       total["form"]))
    if mu is not None:
        out.append("<p>Force closure: the first combinations with the fewest fingers, in "
                   "enumeration order (no force-closure quality measure yet).</p>")
        out.append(_figure(part, chosen["force"], mu, title, "best-force", "force closure",
                           total["force"]))
    out.append("<p>Second order: the fewest fingers first, then the largest clearance (how "
               "far the edge fingers are from the ends of their edges).</p>")
    out.append(_figure(part, chosen["second-order"], None, title, "best-second-order",
                       "second-order", total["second-order"]))
    out += ["</section>", '<section id="grasps">', "<h2>All grasps</h2>"]
    for kind, table in tables.items():
        if total[kind] > len(table.rows):
            out.append(f'<p class="cap">The table holds the first {len(table.rows):,} of '
                       f"{total[kind]:,} {_WHAT[kind]} combinations (the report embeds at "
                       f"most {max_rows:,} per kind); <code>immobilize enumerate</code> writes "
                       "them all.</p>")
    options = "".join(f"<option>{k}</option>" for k in tables)
    out.append("<p>Click a column heading to sort by it (again to reverse). Witness "
               "positions are rounded to 6 digits here; the records of <code>immobilize "
               "enumerate</code> carry them exactly.</p>")
    out.append(_TABLE_CONTROLS.replace("<!--kinds-->", options))
    out.append('<table id="grasp-table"><thead><tr>'
               '<th data-col="0" data-type="text">kind</th>'
               '<th data-col="1" data-type="num">#</th>'
               '<th data-col="2" data-type="text">type</th>'
               '<th data-col="3" data-type="text">features</th>'
               '<th data-col="4" data-type="text">witness</th>'
               f'<th data-col="5" data-type="num">margin{f" ({esc(units)})" if units else ""}</th>'
               '<th data-col="6" data-type="num" title="wrench-space quality of the witness '
               '(Ferrari-Canny epsilon, docs/theory.md)">quality</th>'
               "</tr></thead><tbody></tbody></table>")
    out.append('<noscript><p>The table needs JavaScript; <code>immobilize enumerate PART '
               "--format jsonl</code> gives the same records.</p></noscript>")
    out.append("</section>")
    out.append('<script type="application/json" id="grasp-data">'
               + _json_for_script(_table_data(tables, units)) + "</script>")
    out.append(f"<script>{_JS}</script>")
    out += ["</body>", "</html>", ""]
    return "\n".join(out)


_WHAT = {"form": "form-closure", "force": "force-closure", "second-order": "second-order"}


def _figure(part, chosen, mu, title, prefix, what, total) -> str:
    if not chosen:
        if total == 0:
            return f'<p class="none">No {what} combination.</p>'
        return '<p class="none">None drawn (best = 0 or max_rows = 0).</p>'
    svg = render_grasps_svg(part, chosen, mu=mu, title=f"best {what}",
                            id_prefix=prefix, size=340)
    return f'<div class="figure">{_inline(svg)}</div>'


def _inline(svg: str) -> str:
    # Inline SVG in HTML: same markup; let it shrink with the window.
    return svg.replace("<svg ", '<svg class="picture" ', 1).strip()


def _counts_table(counts: dict, total: dict) -> str:
    rows = ['<table id="counts-table"><thead><tr><th>kind</th><th>combination type</th>'
            '<th class="n">count</th></tr></thead><tbody>']
    for kind, by_type in counts.items():
        for name in sorted(by_type, key=_type_key):
            rows.append(f'<tr><td>{html.escape(kind)}</td><td><code>{html.escape(name)}</code>'
                        f'</td><td class="n">{by_type[name]:,}</td></tr>')
        rows.append(f'<tr class="total"><td>{html.escape(kind)}</td><td>all</td>'
                    f'<td class="n">{total[kind]:,}</td></tr>')
    rows.append("</tbody></table>")
    return "".join(rows)


def _type_key(name: str) -> tuple:
    # "1v+2e(1x2)": by number of fingers, then the name.
    base = name.split("(")[0]
    fingers = sum(int(p[:-1]) for p in base.split("+") if p[:-1].isdigit())
    return (fingers, name)


def _table_data(tables: dict, units: str) -> dict:
    # Straight from the arrays: a GraspRecord per row would cost seconds for 20,000 rows.
    rows = []
    for kind, table in tables.items():
        types = _types(table.rows)
        features = table.rows["features"].tolist()
        vertex = table.rows["is_vertex"].tolist()
        ts = table.rows["t"].tolist()
        margins = table.margins.tolist()
        qualities = table.rows["quality"].tolist()
        for j, k in enumerate(table.rows["fingers"].tolist()):
            names = [("v" if vertex[j][i] else "e") + str(features[j][i]) for i in range(k)]
            witness = " ".join(name if vertex[j][i] else f"{name}:{ts[j][i]:.6g}"
                               for i, name in enumerate(names))
            m, q = margins[j], qualities[j]
            rows.append([kind, j + 1, types[j], " ".join(names), witness,
                         None if math.isnan(m) else float(f"{m:.6g}"),
                         None if math.isnan(q) else float(f"{q:.4g}")])
    return {"columns": ["kind", "#", "type", "features", "witness", "margin", "quality"],
            "units": units, "rows": rows}


def _types(rows: np.ndarray) -> list[str]:
    """:func:`combination_type` of every row, computed on the arrays."""
    if len(rows) == 0:
        return []
    k = rows["fingers"].astype(np.int64)
    slot = np.arange(4)[None, :]
    used = slot < k[:, None]
    nv = (rows["is_vertex"] & used).sum(axis=1)
    # Sort each row's (vertex?, index) keys; unused slots get distinct negative keys.
    key = np.where(used, rows["is_vertex"].astype(np.int64) * (1 << 40) + rows["features"],
                   -1 - slot)
    key = np.sort(key, axis=1)
    doubled = (key[:, 1:] == key[:, :-1]).sum(axis=1)
    names: dict = {}
    out = []
    for triple in zip(nv.tolist(), (k - nv).tolist(), doubled.tolist()):
        if triple not in names:
            v, e, d = triple
            name = "+".join(([f"{v}v"] if v else []) + ([f"{e}e"] if e else []))
            names[triple] = name + (f"({d}x2)" if d else "")
        out.append(names[triple])
    return out


def _json_for_script(data) -> str:
    # Inside <script>, "</" could close the element; JSON allows "<\/" for it.
    return json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")


def _num(x: float) -> str:
    return f"{x:.10g}"


def _show(mu) -> str:
    return str(mu)


_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;margin:0 auto;max-width:1120px;
padding:16px 24px;color:#2c3e50;line-height:1.4}
h1{font-size:1.6em;margin:.2em 0}h2{font-size:1.25em;border-bottom:1px solid #d6e0ea;
padding-bottom:.2em;margin-top:1.6em}
.summary{color:#34495e}.columns{display:flex;flex-wrap:wrap;gap:0 40px;align-items:flex-start}
.columns>section{flex:1 1 420px;min-width:0}
.figure{overflow-x:auto}svg.picture{max-width:100%;height:auto}
table{border-collapse:collapse;font-size:.92em}th,td{padding:3px 10px;text-align:left;
border-bottom:1px solid #e5e9ee}td.n,th.n{text-align:right;font-variant-numeric:tabular-nums}
tr.total td{font-weight:bold;border-bottom:2px solid #c8d0d8}
#grasp-table th{cursor:pointer;user-select:none;background:#f3f6f9;position:sticky;top:0}
#grasp-table th.sorted-asc::after{content:" \\25B2"}
#grasp-table th.sorted-desc::after{content:" \\25BC"}
#grasp-table td:nth-child(2),#grasp-table td:nth-child(6){text-align:right;
font-variant-numeric:tabular-nums}
#grasp-table td:nth-child(5){font-family:ui-monospace,monospace;font-size:.9em}
.controls{display:flex;flex-wrap:wrap;gap:8px 16px;align-items:center;margin:8px 0}
.controls input[type=search]{width:16em;padding:3px 6px}
.cap{background:#fff6e5;border-left:4px solid #e67e22;padding:6px 10px}
code{background:#f3f6f9;padding:0 3px;border-radius:3px}
"""

_TABLE_CONTROLS = """<div class="controls">
<label>filter <input type="search" id="grasp-filter" placeholder="e.g. v2 e5 1v+2e"
 title="Words separated by spaces; each must be a feature, a kind or a combination type
 of the row"></label>
<label>kind <select id="grasp-kind"><option value="">all</option><!--kinds--></select></label>
<button type="button" id="grasp-prev">&#8592; previous</button>
<button type="button" id="grasp-next">next &#8594;</button>
<span id="grasp-status" aria-live="polite"></span>
</div>"""

# The table: rows come from the JSON above; filter, sort and page without a server.
_JS = r"""
(function () {
  "use strict";
  var data = JSON.parse(document.getElementById("grasp-data").textContent);
  var rows = data.rows, PAGE = 100;
  var tbody = document.querySelector("#grasp-table tbody");
  var heads = document.querySelectorAll("#grasp-table th");
  var filter = document.getElementById("grasp-filter");
  var kindSel = document.getElementById("grasp-kind");
  var status = document.getElementById("grasp-status");
  var state = {q: "", kind: "", sort: -1, desc: false, page: 0};
  var names = {kind: 0, number: 1, type: 2, features: 3, witness: 4, margin: 5, quality: 6};
  var words = rows.map(function (r) {
    var w = {}; w[r[0]] = 1; w[r[2]] = 1;
    r[3].split(" ").forEach(function (f) { w[f] = 1; });
    return w;
  });
  var view = [];

  function fromHash() {
    var h = window.location.hash.replace(/^#/, "");
    h.split("&").forEach(function (kv) {
      var p = kv.split("="), k = p[0], v = decodeURIComponent(p.slice(1).join("=") || "");
      if (k === "q") state.q = v;
      else if (k === "kind") state.kind = v;
      else if (k === "sort" && names.hasOwnProperty(v)) state.sort = names[v];
      else if (k === "desc") state.desc = v === "1";
      else if (k === "page") state.page = Math.max(0, (parseInt(v, 10) || 1) - 1);
    });
    filter.value = state.q;
    kindSel.value = state.kind;
  }

  function compute() {
    var tokens = state.q.split(/\s+/).filter(function (t) { return t.length > 0; });
    view = [];
    for (var i = 0; i < rows.length; i++) {
      if (state.kind && rows[i][0] !== state.kind) continue;
      var ok = true;
      for (var j = 0; j < tokens.length && ok; j++) ok = words[i].hasOwnProperty(tokens[j]);
      if (ok) view.push(i);
    }
    if (state.sort >= 0) {
      var c = state.sort, sign = state.desc ? -1 : 1;
      view.sort(function (a, b) {
        var x = rows[a][c], y = rows[b][c];
        if (x === y) return a - b;
        if (x === null) return 1;
        if (y === null) return -1;
        return (x < y ? -1 : 1) * sign;
      });
    }
  }

  function render() {
    var pages = Math.max(1, Math.ceil(view.length / PAGE));
    state.page = Math.min(state.page, pages - 1);
    var start = state.page * PAGE, end = Math.min(view.length, start + PAGE);
    var frag = document.createDocumentFragment();
    for (var i = start; i < end; i++) {
      var r = rows[view[i]], tr = document.createElement("tr");
      for (var c = 0; c < r.length; c++) {
        var td = document.createElement("td");
        td.textContent = r[c] === null ? "" : String(r[c]);
        tr.appendChild(td);
      }
      frag.appendChild(tr);
    }
    tbody.textContent = "";
    tbody.appendChild(frag);
    status.textContent = view.length === 0 ? "no matching grasp" :
      "rows " + (start + 1) + "\u2013" + end + " of " + view.length +
      (view.length < rows.length ? " (filtered from " + rows.length + ")" : "") +
      ", page " + (state.page + 1) + " of " + pages;
    for (var h = 0; h < heads.length; h++) {
      heads[h].className = h === state.sort ? (state.desc ? "sorted-desc" : "sorted-asc") : "";
    }
    document.getElementById("grasp-prev").disabled = state.page === 0;
    document.getElementById("grasp-next").disabled = state.page >= pages - 1;
  }

  function update() { compute(); render(); }

  filter.addEventListener("input", function () {
    state.q = filter.value; state.page = 0; update();
  });
  kindSel.addEventListener("change", function () {
    state.kind = kindSel.value; state.page = 0; update();
  });
  document.getElementById("grasp-prev").addEventListener("click", function () {
    state.page--; render();
  });
  document.getElementById("grasp-next").addEventListener("click", function () {
    state.page++; render();
  });
  Array.prototype.forEach.call(heads, function (th, h) {
    th.addEventListener("click", function () {
      if (state.sort === h) state.desc = !state.desc; else { state.sort = h; state.desc = false; }
      state.page = 0; update();
    });
  });
  fromHash();
  update();
  document.body.setAttribute("data-table-ready", String(rows.length));
})();
"""
