"""The engine's layout, as ARCHITECTURE.md draws it, checked on the sources.

- No import circle: the files of the engine crate, with an edge from a file to every
  file that defines an item it uses (through ``use`` or a qualified path, re-exports
  followed to the definition), form no cycle; nor do its top-level modules
  (``kernel``, ``part``, ``grasp``, ``wrench``, ``closure``, ``query``, ``search``,
  ``enumerate``, ``io``).
- The per-combination decisions of a part kind (``enumerate/<kind>/combination/``) import
  none of its enumerators.
- No source file over 1,200 lines (engine, binding, Python package, tests, benchmarks).
- No public function of the engine whose name spells out a mode that a query parameter
  carries (a kind of immobility, a part kind, counting, batching, progress, ...): those
  are parameters of the few methods of ``enumerate::Enumerate``.

Test code (``#[cfg(test)]`` modules and ``tests.rs`` files) may import anything and is
left out of the graph.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ENGINE = ROOT / "crates" / "immobilize" / "src"
MAX_LINES = 1200
LAYERS = ["kernel", "part", "grasp", "wrench", "closure", "query", "search", "enumerate", "io"]
ITEM = re.compile(r"^(pub(?:\([a-z]+\))? )?(?:unsafe )?(?:const fn|fn|struct|enum|trait|type|const|static|mod) "
                  r"([A-Za-z_][A-Za-z0-9_]*)")


def _strip(text: str) -> str:
    """The code without comments, strings and test modules (a lexer good enough for this
    crate: no raw strings with quotes inside, no nested block comments)."""
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r'b?"(?:\\.|[^"\\])*"', '""', text, flags=re.S)
    text = re.sub(r"'(?:\\.|[^'\\])'", "' '", text)
    text = "\n".join(line.split("//")[0] for line in text.split("\n"))
    # Drop `#[cfg(test)]` items: a module block, a use line, or a function.
    out, lines, i = [], text.split("\n"), 0
    while i < len(lines):
        if lines[i].strip().startswith("#[cfg(test)]"):
            j = i + 1
            depth, started = 0, False
            while j < len(lines):
                depth += lines[j].count("{") - lines[j].count("}")
                started |= "{" in lines[j]
                if (started and depth <= 0) or (not started and lines[j].rstrip().endswith(";")):
                    break
                j += 1
            i = j + 1
            continue
        out.append(lines[i])
        i += 1
    return "\n".join(out)


class Module:
    def __init__(self, path: Path, segs: tuple[str, ...]):
        self.path, self.segs = path, segs
        self.code = _strip(path.read_text())
        self.defs: set[str] = set()
        self.public_defs: set[str] = set()
        self.children: dict[str, bool] = {}  # child module -> declared pub
        for line in self.code.split("\n"):
            m = ITEM.match(line)
            if not m:
                continue
            name, vis = m.group(2), (m.group(1) or "").strip()
            if re.match(r"(pub(\([a-z]+\))? )?mod ", line):
                if line.rstrip().endswith(";"):
                    self.children[name] = vis == "pub"
                continue
            self.defs.add(name)
            if vis == "pub":
                self.public_defs.add(name)
        self.uses = list(_use_paths(self.code))


def _use_paths(code: str):
    """(path segments, is a re-export) of every `use` leaf, and every qualified path in
    the code."""
    for m in re.finditer(r"^\s*(pub(?:\([a-z]+\))? )?use ([^;]+);", code, flags=re.M):
        for path in _expand(m.group(2).replace("\n", " ")):
            yield tuple(p.strip() for p in path.split("::")), bool(m.group(1))
    for m in re.finditer(r"(?<![A-Za-z0-9_:])((?:crate|super)(?:::[A-Za-z_][A-Za-z0-9_]*)+)", code):
        yield tuple(m.group(1).split("::")), False


def _expand(tree: str) -> list[str]:
    """The leaves of a use tree: `a::{b, c::{d, e}}` -> a::b, a::c::d, a::c::e."""
    tree = tree.strip()
    if "{" not in tree:
        return [tree.split(" as ")[0].strip()]
    head, rest = tree.split("{", 1)
    body = rest[: rest.rindex("}")]
    parts, depth, cur = [], 0, ""
    for ch in body:
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
            continue
        depth += ch == "{"
        depth -= ch == "}"
        cur += ch
    parts.append(cur)
    out = []
    for p in parts:
        if p.strip():
            for leaf in _expand(p):
                out.append(head + leaf if leaf != "self" else head.rstrip(":"))
    return out


def _modules() -> dict[tuple[str, ...], Module]:
    mods = {}
    for f in sorted(ENGINE.rglob("*.rs")):
        rel = f.relative_to(ENGINE).with_suffix("").parts
        if rel[-1] == "tests":
            continue
        segs = rel[:-1] if rel[-1] in ("mod", "lib") else rel
        mods[tuple(segs)] = Module(f, tuple(segs))
    return mods


MODULES = _modules()


def _resolve(start: tuple[str, ...], path: tuple[str, ...], seen=None) -> Path | None:
    """The file that defines the item `path` names from module `start`, or None for
    items outside the crate (std, other crates) and glob imports."""
    seen = seen or set()
    if (start, path) in seen:
        return None
    seen.add((start, path))
    if not path or path[-1] == "*":
        return None
    first = path[0]
    if first == "crate":
        mod, rest = (), path[1:]
    elif first == "super":
        mod, rest = start, path
        while rest and rest[0] == "super":
            mod, rest = mod[:-1], rest[1:]
    elif first == "self":
        mod, rest = start, path[1:]
    elif first in MODULES[start].children or first in MODULES[start].defs:
        mod, rest = start, path
    else:
        # A name brought in by a `use` of this module, or another crate.
        for used, _ in MODULES[start].uses:
            if used and used[-1] == first and used != path:
                target = _resolve(start, used + path[1:], seen)
                if target is not None:
                    return target
        return None
    while rest:
        here = MODULES.get(mod)
        if here is None:
            return None
        name = rest[0]
        if name in here.children:
            mod, rest = mod + (name,), rest[1:]
            continue
        if name in here.defs:
            return here.path
        for used, reexport in here.uses:
            if reexport and used and used[-1] == name:
                return _resolve(mod, used + rest[1:], seen)
        return None
    here = MODULES.get(mod)
    return here.path if here is not None else None


def _edges() -> dict[Path, set[Path]]:
    edges: dict[Path, set[Path]] = {}
    for segs, m in MODULES.items():
        out = edges.setdefault(m.path, set())
        for path, reexport in m.uses:
            if reexport and path and path[0] not in ("crate", "super", "self"):
                # `pub use child::X` in a parent names the child's item: no dependence.
                if path[0] in m.children:
                    continue
            target = _resolve(segs, path)
            if target is not None and target != m.path:
                out.add(target)
    return edges


def _cycles(graph: dict) -> list[list]:
    """The strongly connected components with more than one node (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(comp)

    for v in list(graph):
        if v not in index:
            visit(v)
    return out


def _rel(p: Path) -> str:
    return str(p.relative_to(ENGINE))


def test_the_resolver_sees_the_imports():
    # The checks below are only as good as the graph: it must hold the edges one can read
    # off the sources.
    edges = _edges()
    form = ENGINE / "enumerate" / "polygon" / "form" / "mod.rs"
    assert ENGINE / "enumerate" / "polygon" / "combination" / "mod.rs" in edges[form]
    assert ENGINE / "kernel" / "sign.rs" in edges[ENGINE / "part" / "polygon.rs"]
    assert sum(len(v) for v in edges.values()) > 200


def test_no_import_circle_between_files():
    cycles = _cycles(_edges())
    assert not cycles, "files that import each other in a circle: " + "; ".join(
        " <-> ".join(sorted(_rel(p) for p in c)) for c in cycles)


def test_no_import_circle_between_layers():
    top = {}
    for src, dsts in _edges().items():
        a = src.relative_to(ENGINE).parts[0].removesuffix(".rs")
        for d in dsts:
            b = d.relative_to(ENGINE).parts[0].removesuffix(".rs")
            if a != b and a != "lib":
                top.setdefault(a, set()).add(b)
    assert not _cycles(top), _cycles(top)
    rank = {name: i for i, name in enumerate(LAYERS)}
    upward = [(a, b) for a, bs in top.items() for b in bs if rank[b] > rank[a]]
    assert not upward, f"layers importing layers above them (ARCHITECTURE.md order {LAYERS}): {upward}"


def test_combination_decisions_import_no_enumerator():
    kinds = [p for p in (ENGINE / "enumerate").iterdir() if p.is_dir()]
    assert kinds, "no part kind under enumerate/"
    for kind in kinds:
        below = kind / "combination"
        if not below.is_dir():
            continue
        for src, dsts in _edges().items():
            if below in src.parents:
                bad = [d for d in dsts if kind in d.parents and below not in d.parents]
                assert not bad, f"{_rel(src)} imports enumerators {[_rel(d) for d in bad]}"


def _sources():
    for folder, pattern in [("crates", "*.rs"), ("python", "*.py"), ("tests", "*.py"),
                            ("benchmarks", "*.py")]:
        yield from (ROOT / folder).rglob(pattern)


def test_no_file_over_the_limit():
    long = {str(p.relative_to(ROOT)): n for p in _sources()
            if (n := p.read_text().count("\n")) > MAX_LINES}
    assert not long, f"files over {MAX_LINES} lines: {long}"


# A kind of immobility, a part kind, or an output mode spelled into a function name.
MODE_WORDS = re.compile(r"(^|_)(form|force|second_order|polygon|rectilinear|batched|progress|pipelined)(_|$)"
                        r"|^(count|enumerate|sample|per_edge|per_feature)_")


def _public_functions():
    """(module, name) of every function reachable from outside the crate: declared `pub`
    in a module whose every ancestor is a `pub mod`, as a free function or a method of
    an inherent impl."""
    for segs, m in MODULES.items():
        chain, ok = (), True
        for s in segs:
            parent = MODULES.get(chain)
            if parent is None or not parent.children.get(s, False):
                ok = False
                break
            chain = chain + (s,)
        if not ok:
            continue
        code = re.sub(r"^impl(<[^>]*>)? [A-Za-z_][A-Za-z0-9_<>, ']* for [^{]*\{.*?^\}", "", m.code,
                      flags=re.M | re.S)
        code = re.sub(r"^(pub )?trait [^{]*\{.*?^\}", "", code, flags=re.M | re.S)
        for f in re.finditer(r"^\s*pub fn ([a-z_][a-z0-9_]*)", code, flags=re.M):
            yield "::".join(segs), f.group(1)


def test_no_public_function_spells_out_a_mode():
    bad = [f"{mod}::{name}" for mod, name in _public_functions() if MODE_WORDS.search(name)]
    assert not bad, f"public functions whose names spell a mode a Query carries: {bad}"


@pytest.mark.parametrize("name,expected", [
    ("count_force_polygon_progress", True), ("enumerate_form_polygon_batched", True),
    ("admits_form_closure", True), ("sample_form_polygon", True), ("count", False),
    ("feature_counts", False), ("grasps", False), ("witness", False), ("check_grasp", False),
    ("patch_counts", False), ("formation", False)])
def test_the_mode_rule_reads_names(name, expected):
    assert bool(MODE_WORDS.search(name)) == expected
