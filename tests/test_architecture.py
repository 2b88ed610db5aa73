"""The package's import graph: one way, lowest layer first, no cycle (function-level imports
included).

Every ``.py`` file of rotornlp is parsed with ``ast`` (nothing is imported or executed); every
``import``/``from ... import`` anywhere in the file -- module level, inside functions and
methods, under ``if TYPE_CHECKING`` -- is an edge, relative imports resolved against the
importing module's package. ``from rotornlp.stability import constraint`` is an edge to the
module ``rotornlp.stability.constraint``; ``from rotornlp.stability import stability_check``
one to the package ``rotornlp.stability`` (its ``__init__``). Importing ``a.b.c`` from outside
``a.b`` also runs ``a/b/__init__.py``: an edge to ``a.b`` as well (not to the root package,
whose ``__init__`` imports the API lazily on attribute access). ``importlib.import_module``
with a literal name counts too (a computed name cannot be followed).

Nodes are modules (one file each), the finest grain at which Python can deadlock or half-
initialize a module, so the cycle check sees every real cycle, also one inside a package.
The layering is checked per group: a stage package (section, beam, aero, stability) is one
group whose modules may import one another (the cycle check still applies inside), a
top-level module is a group of its own. An import must go to a strictly lower layer or stay
inside its group.

Adding a module: put it in ``LAYERS`` (the test fails for a module that is in no layer).
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parents[1] / "rotornlp"
ROOT = "rotornlp"

# Lowest first. "pkg.*" is a package and all its modules (one group); a plain name is one
# module (the more specific entry wins: rotornlp.stability.__main__ is a command line, not
# part of the stability stage).
LAYERS: list[tuple[str, tuple[str, ...]]] = [
    ("errors", ("rotornlp.errors",)),
    # numerics and plumbing every stage may use; no physics
    ("foundation", ("rotornlp.symbolic", "rotornlp.yamlio", "rotornlp.jsonio",
                    "rotornlp.newton", "rotornlp.kkt", "rotornlp.ipopt_monitor",
                    "rotornlp.limits", "rotornlp.outdir")),
    # the physical stages, each knowing nothing of the others but the foundation
    ("stages", ("rotornlp.section.*", "rotornlp.beam.*", "rotornlp.aero.*")),
    # the problem file: validated against the stages' vocabularies (materials, layup
    # families, the airfoil box, the atmosphere), so above them; nothing of the model.
    # The declared schema, the typed result, the raw document and its readers, the
    # operating blocks and the blade/section blocks, then the facade (load_problem)
    ("problem schema", ("rotornlp.schema.*",)),
    ("problem types", ("rotornlp.problem_types",)),
    ("problem document", ("rotornlp.problem_document",)),
    ("problem operating", ("rotornlp.problem_operating",)),
    ("problem validate", ("rotornlp.problem_validate",)),
    ("problem", ("rotornlp.problem", "rotornlp.paper_model")),
    # design variables -> section -> beam data of one blade (BladeStructure)
    ("blade", ("rotornlp.blade",)),
    # one flight condition: beam + loads + inflow + trim on a BladeStructure
    ("rotor", ("rotornlp.rotor",)),
    ("model", ("rotornlp.model",)),
    ("graphs", ("rotornlp.graphs",)),
    # design guards (issue 14): limits on the beam states and section data of a condition
    ("guards", ("rotornlp.guards",)),
    ("analysis", ("rotornlp.analysis",)),
    # the SAND NLP's constraint rows (a mixin of rotornlp.nlp.SandProblem)
    ("nlp constraints", ("rotornlp.nlp_constraints",)),
    # the SAND NLP and the aeroelastic stability (linearization, constraint)
    ("nlp, stability", ("rotornlp.nlp", "rotornlp.stability.*")),
    ("nested", ("rotornlp.nested",)),
    # plain-data outputs the API writes: result.json/report.md/plots, the --check text
    ("report design", ("rotornlp.report_design",)),
    ("report, check", ("rotornlp.report", "rotornlp.check")),
    # a solve's result (result.json fields, plots, tables) and the optimization jobs that
    # RotorProblem mixes in
    ("result", ("rotornlp.result",)),
    ("optimization", ("rotornlp.optimization",)),
    ("api", ("rotornlp.api",)),
    # the work behind a command line: analysis/optimization jobs with their files, grids
    # of them on Dask, the beam's stand-alone cases
    ("jobs", ("rotornlp.run", "rotornlp.sweep", "rotornlp.beam.cli", "rotornlp.perf")),
    # command lines and the package facade (rotornlp.load -> rotornlp.api, lazily)
    ("command lines", ("rotornlp", "rotornlp.solve", "rotornlp.bench",
                       "rotornlp.beam.__main__",
                       "rotornlp.section.__main__", "rotornlp.stability.__main__")),
]


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        parts = list(path.relative_to(PACKAGE_DIR.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _is_package(name: str) -> bool:
    return MODULES[name].name == "__init__.py"


def _imports(name: str):
    """(line, target module) for every rotornlp import in module ``name``."""
    path = MODULES[name]
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    package = name if _is_package(name) else name.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            for alias in node.names:
                sub = f"{module}.{alias.name}"
                yield node.lineno, sub if sub in MODULES else module
        elif (isinstance(node, ast.Call) and node.args
              and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)
              and getattr(node.func, "attr", getattr(node.func, "id", None)) == "import_module"):
            yield node.lineno, node.args[0].value  # importlib.import_module("rotornlp.x")


def _edges() -> list[tuple[str, int, str]]:
    """(importer, line, imported) with the implicit package __init__ edges."""
    edges = []
    for name in MODULES:
        for line, target in _imports(name):
            if target != ROOT and not target.startswith(ROOT + "."):
                continue
            edges.append((name, line, target))
            parts = target.split(".")
            for k in range(2, len(parts)):  # parents a.b of a.b.c, not the root
                parent = ".".join(parts[:k])
                if name != parent and not name.startswith(parent + "."):
                    edges.append((name, line, parent))
    return edges


def _group(name: str) -> tuple[int, str]:
    """(layer index, group entry) of a module: the most specific LAYERS entry."""
    best = None
    for index, (_, entries) in enumerate(LAYERS):
        for entry in entries:
            if entry.endswith(".*"):
                stem = entry[:-2]
                hit = name == stem or name.startswith(stem + ".")
                rank = len(stem)
            else:
                hit, rank = name == entry, len(entry) + 1  # exact beats a wildcard
            if hit and (best is None or rank > best[0]):
                best = (rank, index, entry)
    if best is None:
        raise AssertionError(f"{name} ({MODULES[name]}) is in no layer: add it to LAYERS "
                             f"in {Path(__file__).name}")
    return best[1], best[2]


def _where(name: str, line: int) -> str:
    return f"{MODULES[name].relative_to(PACKAGE_DIR.parent)}:{line}"


def test_every_import_resolves_to_a_module():
    unknown = [f"{_where(a, line)}: {a} imports {b}, which is no module of the package"
               for a, line, b in _edges() if b not in MODULES]
    assert not unknown, "\n".join(unknown)


def test_every_module_has_a_layer():
    for name in MODULES:
        _group(name)
    stale = [entry for _, entries in LAYERS for entry in entries
             if entry.removesuffix(".*") not in MODULES]
    assert not stale, f"LAYERS names modules that do not exist: {stale}"


def _layer_violations(edges) -> list[str]:
    wrong = []
    for importer, line, target in edges:
        if target not in MODULES:
            continue
        (low, group), (high, target_group) = _group(importer), _group(target)
        if group != target_group and high >= low:
            wrong.append(f"{_where(importer, line)}: {importer} (layer {LAYERS[low][0]!r}) "
                         f"imports {target} (layer {LAYERS[high][0]!r}): "
                         + ("a module may not import another of its own layer"
                            if high == low else "a lower layer may not import a higher one"))
    return wrong


def test_imports_go_down_the_layers():
    wrong = _layer_violations(_edges())
    assert not wrong, "\n".join(wrong)


def test_the_layer_check_refuses_an_upward_import():
    """The checker itself: the import this issue removed (blade -> rotor) and one inside a
    layer are refused; rotor -> blade, and a stage importing its own package, are not."""
    wrong = _layer_violations([("rotornlp.blade", 26, "rotornlp.rotor"),
                               ("rotornlp.nlp", 1, "rotornlp.stability.constraint")])
    assert len(wrong) == 2
    assert wrong[0].startswith("rotornlp/blade.py:26: rotornlp.blade (layer 'blade') imports "
                               "rotornlp.rotor (layer 'rotor')")
    assert _layer_violations([("rotornlp.rotor", 1, "rotornlp.blade"),
                              ("rotornlp.section.fe", 1, "rotornlp.section")]) == []


def _cycles(edges) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan), or a module
    importing itself."""
    graph: dict[str, set[str]] = {name: set() for name in MODULES}
    for a, _, b in edges:
        if b in graph:
            graph[a].add(b)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out = []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1 or v in graph[v]:
                out.append(sorted(component))

    for name in sorted(graph):
        if name not in index:
            visit(name)
    return out


def test_no_import_cycle():
    edges = _edges()
    messages = []
    for component in _cycles(edges):
        members = set(component)
        lines = [f"  {_where(a, line)}: {a} -> {b}" for a, line, b in edges
                 if a in members and b in members]
        messages.append("import cycle among " + ", ".join(component) + ":\n"
                        + "\n".join(sorted(set(lines))))
    assert not messages, "\n".join(messages)


def test_the_cycle_finder_finds_a_cycle():
    """The checker itself: a two-module cycle and a self-import are found, a chain is not."""
    a, b, c = sorted(MODULES)[:3]
    assert _cycles([(a, 1, b), (b, 2, a)]) == [sorted([a, b])]
    assert _cycles([(c, 1, c)]) == [[c]]
    assert _cycles([(a, 1, b), (b, 2, c)]) == []


def test_rotornlp_sweep_is_the_sweep_module():
    """``rotornlp.sweep`` used to be a function of rotornlp.api until the module
    rotornlp.sweep was first imported, and the module from then on; now it is always the
    module (imported on first access, in a fresh interpreter so nothing imported it before),
    and the API does not import it."""
    import subprocess
    import sys

    code = ("import sys, rotornlp; m = rotornlp.sweep; "
            "assert m is sys.modules['rotornlp.sweep'], m; assert callable(m.run_sweep); "
            "import rotornlp.api as api; assert not hasattr(api, 'sweep')")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=PACKAGE_DIR.parent)
    assert run.returncode == 0, run.stderr
