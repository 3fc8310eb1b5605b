"""swbench's modules import along the layers its package docstring writes down, and no import
goes round in a circle: every ``import`` of every module, function-level ones included."""

import ast
import re
from pathlib import Path

import pytest

import swbench

PACKAGE = Path(swbench.__file__).parent
#: the one upward import, named in the package docstring: ``swbench.run`` looked up in the API
LAZY_API = ("swbench", "swbench.api")


def _layers(doc):
    """{unit: layer} from the docstring's ``layer K  unit unit ...`` lines."""
    rows = re.findall(r"^\s*layer\s+(\d+)\s+(.+)$", doc, re.MULTILINE)
    assert rows, "the package docstring has no layer table"
    return {unit: int(k) for k, units in rows for unit in units.split()}


def _modules(root):
    found = {}
    for path in sorted(root.rglob("*.py")):
        if "__pycache__" in path.parts:
            continue
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        found[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return found


def imports(root):
    """{module: the swbench modules it imports}, from every import statement anywhere in it; a
    name imported from a package is that submodule where one exists, else the package."""
    modules = _modules(root)
    graph = {}
    for name, path in modules.items():
        targets = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                targets |= {a.name for a in node.names if a.name.split(".")[0] == "swbench"}
            elif isinstance(node, ast.ImportFrom):
                assert node.level == 0, f"{name}: a relative import"
                if (node.module or "").split(".")[0] == "swbench":
                    targets |= {f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in modules else node.module
                                for a in node.names}
        graph[name] = targets - {name}
    return graph


def unit(module):
    """The layer table's name of a module: a subpackage's modules are the subpackage."""
    parts = module.split(".")
    return "swbench" if len(parts) == 1 else parts[1]


def layer_violations(graph, layers):
    """Every import of a module from a layer above its own (or of a module the table does not place)."""
    bad = []
    for module, targets in sorted(graph.items()):
        for target in sorted(targets):
            if (module, target) == LAZY_API:
                continue
            a, b = unit(module), unit(target)
            if a not in layers or b not in layers:
                bad.append(f"{module} -> {target}: {a if a not in layers else b} is in no layer")
            elif layers[b] > layers[a]:
                bad.append(f"{module} (layer {layers[a]}) imports {target} (layer {layers[b]})")
    return bad


def circles(graph):
    """Every import circle, as the modules on it (depth-first search for back edges)."""
    edges = {m: sorted(t for t in targets if (m, t) != LAZY_API and t in graph) for m, targets in graph.items()}
    state, stack, found = {}, [], []

    def visit(module):
        state[module] = "open"
        stack.append(module)
        for target in edges[module]:
            if state.get(target) == "open":
                found.append(stack[stack.index(target):] + [target])
            elif target not in state:
                visit(target)
        stack.pop()
        state[module] = "done"

    for module in sorted(edges):
        if module not in state:
            visit(module)
    return found


def test_every_module_imports_only_from_its_layer_or_below():
    assert layer_violations(imports(PACKAGE), _layers(swbench.__doc__)) == []


def test_no_import_goes_round_in_a_circle():
    assert circles(imports(PACKAGE)) == []


def test_the_layer_table_places_every_module():
    layers = _layers(swbench.__doc__)
    assert {unit(m) for m in imports(PACKAGE)} - set(layers) == set()


@pytest.mark.parametrize("planted, caught", [
    # the circle this test was written against: the schema taking the pair skips from the executor
    (("swbench.results", "swbench.matrix"), {"layer", "circle"}),
    # the cache writing its entries through the results module (above it), no circle today
    (("swbench.cache", "swbench.results"), {"layer"}),
    # the compile helpers reaching up to a time loop, which compiles with them
    (("swbench.jit", "swbench.stepping"), {"layer", "circle"}),
    # a time loop importing a solver's kernel module: the same layer, allowed while no circle
    (("swbench.stepping", "swbench.solvers.sph.compiled"), set()),
])
def test_planted_imports_turn_the_rules_red(planted, caught):
    graph = imports(PACKAGE)
    module, target = planted
    graph[module] = graph[module] | {target}
    layers = _layers(swbench.__doc__)
    got = set()
    if any(line.startswith(f"{module} ") for line in layer_violations(graph, layers)):
        got.add("layer")
    if any(module in circle and target in circle for circle in circles(graph)):
        got.add("circle")
    assert got == caught
