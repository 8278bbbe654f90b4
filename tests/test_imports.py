"""The package's modules import one another as a DAG, function-level imports included (issue 34): the graph
is built from the source (every `import` and `from ... import` of a dembench module anywhere in a file), and
a cycle fails the test."""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "dembench"


def modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(ROOT).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def import_graph() -> dict[str, set[str]]:
    """module -> the dembench modules it imports (a name imported from a package that is itself a module of
    the package counts as that module)."""
    mods = modules()

    def known(name: str) -> str:
        while name not in mods and "." in name:
            name = name.rsplit(".", 1)[0]
        return name

    graph = {m: set() for m in mods}
    for m, path in mods.items():
        here = m.split(".") if path.name == "__init__.py" else m.split(".")[:-1]
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names if a.name.split(".")[0] == "dembench"]
            elif isinstance(node, ast.ImportFrom):
                base = (".".join(here[:len(here) - node.level + 1] + ([node.module] if node.module else []))
                        if node.level else node.module or "")
                if base.split(".")[0] != "dembench":
                    continue
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base for a in node.names]
            else:
                continue
            graph[m] |= {known(t) for t in targets} - {m}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[frozenset]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    index, low, on, stack, out, counter = {}, {}, set(), [], [], [0]
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        on.add(root)
        while work:
            v, children = work[-1]
            w = next(children, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = set()
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.add(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    out.append(frozenset(comp))
    return out


def test_modules_import_one_another_as_a_dag():
    found = cycles(import_graph())
    assert not found, f"import cycles: {[sorted(c) for c in found]}"


def test_the_scan_finds_a_cycle_and_function_level_imports():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [frozenset({"a", "b", "c"})]
    assert not cycles({"a": {"b"}, "b": set()})
    graph = import_graph()
    assert "dembench.shapes.registry" in graph["dembench.particles"]    # imported inside Particles.build
    assert "dembench.search.direct" in graph["dembench.search.verlet"]


# The layers of docs/architecture.md, lowest first: a module imports only modules of its own layer or below.
LAYERS = (
    ("state", ("dembench", "dembench.kinds", "dembench.particles", "dembench.quaternion", "dembench.validate")),
    ("files", ("dembench.io", "dembench.paths")),
    ("kernels", ("dembench.records", "dembench.search", "dembench.shapes", "dembench.physics")),
    ("scenes", ("dembench.config", "dembench.scene", "dembench.paper", "dembench.paper_code")),
    ("engine", ("dembench.simulation", "dembench.parallel", "dembench.runs", "dembench.notices",
                "dembench.progress", "dembench.compile")),
    ("studies", ("dembench.bench", "dembench.model", "dembench.advise")),
    ("report", ("dembench.report",)),
    ("faces", ("dembench.cli", "dembench.cli_options", "dembench.errors", "dembench.entry")),
)
# the edges that go up, each with its reason (docs/architecture.md)
UPWARD = {
    ("dembench.io.snapshot", "dembench.shapes.contacts"): "a snapshot stores the engine's contacts",
    ("dembench.particles", "dembench.shapes.registry"): "a body's mass properties are its shape's",
    ("dembench.io.hdf5", "dembench.shapes.registry"): "a bed file names the kinds it refuses",
    ("dembench.io.snapshot", "dembench.shapes.registry"): "a restart names the kinds it refuses",
}


def layer_of(module: str) -> int:
    """The index in LAYERS of the longest prefix naming `module` (KeyError: a module in no layer)."""
    best = max(((k, len(p)) for k, (_, prefixes) in enumerate(LAYERS) for p in prefixes
                if module == p or module.startswith(p + ".")), key=lambda kp: kp[1], default=None)
    if best is None:
        raise KeyError(f"{module}: in no layer of LAYERS (add it where it belongs)")
    return best[0]


def upward_edges(graph: dict[str, set[str]]) -> list[str]:
    return sorted(f"{m} ({LAYERS[layer_of(m)][0]}) imports {t} ({LAYERS[layer_of(t)][0]})"
                  for m, targets in graph.items() for t in targets
                  if layer_of(t) > layer_of(m) and (m, t) not in UPWARD)


def test_every_module_imports_only_its_layer_and_those_below():
    graph = import_graph()
    assert not upward_edges(graph)
    assert all((m, t) in {(m, t) for m in graph for t in graph[m]} for m, t in UPWARD), "a stale exception"


def test_an_import_that_goes_up_a_layer_is_found():
    planted = {**import_graph(), "dembench.physics.forces": {"dembench.bench.runner"}}
    assert upward_edges(planted) == ["dembench.physics.forces (kernels) imports dembench.bench.runner (studies)"]
