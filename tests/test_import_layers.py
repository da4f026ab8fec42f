"""Imports run one way (DESIGN's layers) and form no cycle; nothing imports an entry point.

Every ``import`` in the package counts, also those inside functions: a deferred import
still ties the two modules together.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "cart"

# bottom to top; a module may import its own layer and those below it
LAYERS = (
    ("base", ("cart", "cart.errors", "cart.config", "cart.parallel", "cart.cli", "cart.provenance")),
    ("logs", ("cart.logs",)),
    ("tss", ("cart.tss",)),
    ("sim", ("cart.sim",)),
    ("data", ("cart.data",)),
    ("modules", ("cart.modules",)),
    ("eval", ("cart.eval",)),
    ("pipelines", ("cart.aggregation", "cart.experiments")),
    ("entry", ("cart.train", "cart.evaluate", "cart.generate", "cart.sim.walk", "cart.replay", "cart.ensemble")),
)
ENTRY_POINTS = dict(LAYERS)["entry"]
# the model knows nothing of MuJoCo: modules sees only the library and the base helpers
ALLOWED_BELOW = {"modules": ("base", "tss"), "logs": ("base",)}


def module_name(path: Path, package: Path = PACKAGE) -> str:
    parts = list(path.relative_to(package.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: Path, root: Path = PACKAGE) -> set[str]:
    """The ``cart`` modules ``path`` imports (absolute and relative, anywhere in the file)."""
    name, out = module_name(path, root), set()
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == "cart"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] == "cart":
                out.add(target)
                # `from cart.sim import task` imports the module cart.sim.task
                out |= {f"{target}.{a.name}" for a in node.names if (root.parent / f"{target}.{a.name}".replace(
                    ".", "/")).with_suffix(".py").exists()}
    return out


def layer_of(module: str) -> str:
    best, best_len = "base", -1
    for layer, prefixes in LAYERS:
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > best_len:
                best, best_len = layer, len(prefix)
    return best


RANK = {layer: i for i, (layer, _) in enumerate(LAYERS)}
GRAPH = {module_name(p): imports_of(p) for p in sorted(PACKAGE.rglob("*.py"))}


def test_the_graph_covers_the_package():
    assert {"cart.sim.task", "cart.eval.runner", "cart.modules.model_io", "cart.train"} <= GRAPH.keys()
    assert "cart.sim.observations" in GRAPH["cart.sim.task"]


@pytest.mark.parametrize("module", sorted(GRAPH))
def test_imports_point_down(module):
    layer = layer_of(module)
    allowed = ALLOWED_BELOW.get(layer)
    for target in GRAPH[module]:
        if target in ("cart",) or target not in GRAPH:
            continue
        target_layer = layer_of(target)
        assert target not in ENTRY_POINTS, f"{module} imports the entry point {target}"
        assert RANK[target_layer] <= RANK[layer], f"{module} ({layer}) imports {target} ({target_layer}): upward"
        if allowed is not None and target_layer != layer:
            assert target_layer in allowed, f"{module} ({layer}) may import only {allowed}, not {target}"


def test_no_import_cycle():
    state: dict[str, int] = {}  # 1 on the stack, 2 done

    def visit(m: str, path: list[str]) -> None:
        state[m] = 1
        for t in sorted(GRAPH.get(m, ())):
            if t not in GRAPH or t == "cart":
                continue
            if state.get(t) == 1:
                cycle = path[path.index(t):] + [t] if t in path else [m, t]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if t not in state:
                visit(t, [*path, t])
        state[m] = 2

    for m in sorted(GRAPH):
        if m not in state:
            visit(m, [m])


def test_the_checker_catches_an_upward_import(tmp_path):
    bad = tmp_path / "cart" / "sim" / "bad.py"
    bad.parent.mkdir(parents=True)
    bad.write_text("def f():\n    from ..eval.runner import run_trials\n")
    found = imports_of(bad, tmp_path / "cart")
    assert found == {"cart.eval.runner"}
    assert RANK[layer_of("cart.eval.runner")] > RANK[layer_of("cart.sim.bad")]


def _closure(start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        m = todo.pop()
        if m in seen or m not in GRAPH:
            continue
        seen.add(m)
        todo += GRAPH[m]
    return seen


def _module_file(module: str) -> Path:
    path = PACKAGE.parent / module.replace(".", "/")
    return path / "__init__.py" if path.is_dir() else path.with_suffix(".py")


@pytest.mark.parametrize("runtime", ["cart.eval.replay", "cart.logs.log_observations"])
def test_the_replay_runtime_needs_no_simulator(runtime):
    """CART over a recorded log: nothing it imports, directly or not, reaches cart.sim or MuJoCo."""
    reached = _closure(runtime)
    assert "cart.modules.cart_module" in reached or runtime.startswith("cart.logs")
    assert not [m for m in reached if m.startswith("cart.sim") or m.startswith("cart.data")]
    for m in reached:
        for node in ast.walk(ast.parse(_module_file(m).read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            assert not [n for n in names if n.split(".")[0] in ("mujoco", "dm_control")], f"{m} imports {names}"
