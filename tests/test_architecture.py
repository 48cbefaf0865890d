"""The package's architecture, checked: imports flow one way through the layers, no
module imports itself back through a cycle (top-level or in-function imports), every
import inside a function says why beside it, and a new controller is one module plus
one registry entry (the worked example of docs/architecture.md)."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "mjbound"

#: Layers, lowest first: a module may import its own layer and those below it.
LAYERS = ("errors", "config", "robot", "control", "metrics", "sim", "analysis", "scale",
          "viz", "gym", "experiments", "cli")
#: The controller registry is a table of names the config validates against: it sits
#: with the config, below the controllers it names (it imports none of them).
LAYER_OF = {"mjbound.control.registry": "config"}


def _module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in PACKAGE.rglob("*.py")}


def _resolve(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    base = module.split(".") if is_package else module.split(".")[:-1]
    if node.level:
        base = base[:len(base) - (node.level - 1)]
        return ".".join(base + ([node.module] if node.module else []))
    return node.module or ""


def _imports(name: str, path: Path, modules: dict[str, Path]):
    """(target module, line, in a function) for every import of an mjbound module."""
    tree = ast.parse(path.read_text())
    is_package = path.name == "__init__.py"
    functions = [n for n in ast.walk(tree)
                 if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))]
    inside = {id(n) for f in functions for n in ast.walk(f)}
    out = []
    for node in ast.walk(tree):
        targets = []
        if isinstance(node, ast.ImportFrom):
            mod = _resolve(name, is_package, node)
            for alias in node.names:
                sub = f"{mod}.{alias.name}"
                targets.append(sub if sub in modules else mod)
        elif isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        for t in targets:
            if t.split(".")[0] == "mjbound":
                out.append((t, node.lineno, id(node) in inside))
    return out


def _graph(*, packages: bool = True) -> dict[str, set[str]]:
    """Module -> the mjbound modules it imports. packages: also the package
    ``__init__``s an import runs first (importing a.b.c runs a/__init__ and
    a/b/__init__), but for the importer's own packages, which are already loading."""
    modules = _modules()
    graph = {m: set() for m in modules}
    for name, path in modules.items():
        for target, _, _ in _imports(name, path, modules):
            parts = target.split(".")
            deps = ([".".join(parts[:k]) for k in range(2, len(parts) + 1)] if packages
                    else [target])
            graph[name] |= {d for d in deps if d in modules and d != name
                            and not name.startswith(d + ".")}
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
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
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_cycle_finder_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_the_package_has_no_import_cycles():
    assert _cycles(_graph()) == []


def _layer(module: str) -> int:
    if module in LAYER_OF:
        return LAYERS.index(LAYER_OF[module])
    parts = module.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else -1


def test_imports_flow_down_the_layers():
    bad = []
    for name, deps in _graph(packages=False).items():
        if name in ("mjbound", "mjbound.__main__"):
            continue
        assert _layer(name) >= 0, f"{name} is in no layer: add its subpackage to LAYERS"
        bad += [f"{name} -> {d}" for d in deps if _layer(d) > _layer(name)]
    assert bad == []


def test_every_import_inside_a_function_says_why():
    modules = _modules()
    silent = []
    for name, path in modules.items():
        lines = path.read_text().splitlines()
        tree = ast.parse("\n".join(lines))
        for f in ast.walk(tree):
            if not isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(f):
                if isinstance(node, (ast.Import, ast.ImportFrom)):
                    # the reason is a comment on the import's line or on the lines of
                    # imports (or a try:) right above it
                    k = node.lineno - 1
                    ok, j = "#" in lines[k], k - 1
                    while not ok and j >= 0 and lines[j].strip().startswith(
                            ("import ", "from ", "#", "try:")):
                        ok, j = "#" in lines[j], j - 1
                    if not ok:
                        silent.append(f"{path.relative_to(PACKAGE)}:{node.lineno}: "
                                      f"{lines[k].strip()}")
    assert silent == []


def test_the_top_level_holds_only_a_handful_of_modules():
    top = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert top == ["__init__.py", "__main__.py", "errors.py"]
    assert {p.name for p in PACKAGE.iterdir() if p.is_dir() and p.name != "__pycache__"} \
        == set(LAYERS) - {"errors"}


# The worked example of docs/architecture.md, "Adding a controller": one module with a
# Controller subclass (here, inline) and one registry entry (here, `register`).
from mjbound.control.base import Controller, ControllerState  # noqa: E402


class ZeroTorque(Controller):
    """Zero torque on every motor, servos off: the robot falls as a passive mechanism."""

    name = "zero-torque"

    def __init__(self, configs, layout, kp):
        super().__init__(configs, layout, kp)
        self._ctrl = np.zeros((self.nsim, layout.nu))

    def reset(self, time, detector):
        return ControllerState.initial(time, detector.contact, np.zeros((self.nsim, 2)))

    def __call__(self, time, qpos, qvel, detector, state):
        return self._ctrl


def test_a_new_controller_runs_alone_and_in_a_batch_by_class_or_name():
    from mjbound import config as cfg
    from mjbound.control import registry
    from mjbound.sim.batch import run_batch
    from mjbound.sim.run import run

    c = cfg.replace(cfg.RunConfig(), {"scenario.duration": 1.0})
    single = run(c, controller=ZeroTorque)
    assert "zero-torque" in registry.names()
    assert single.config.scenario.controller == "zero-torque"  # the summary says what ran
    assert np.all(single.log["ctrl"] == 0)
    assert single.summary["status"] == "fell"  # no torque: the trunk sinks to the ground
    named = cfg.replace(c, {"scenario.controller": "zero-torque"})
    batch = run_batch([named, named], nthread=2)
    for r in batch:
        assert r.summary["t_end_s"] == single.summary["t_end_s"]
        assert np.array_equal(r.log["qpos"], single.log["qpos"])
    # a controller that is not registered and has no name cannot be named in a config
    with pytest.raises(cfg.ConfigError, match="scenario.controller = 'nobody'"):
        cfg.replace(c, {"scenario.controller": "nobody"})


def test_the_registry_feeds_the_config_the_cli_and_fields():
    from mjbound import config as cfg
    from mjbound.cli import make_parser
    from mjbound.control import registry

    for name in registry.NAMES:
        assert registry.get(name).name == name
        assert registry.describe(name)
    row = next(r for r in cfg.describe_fields() if r["name"] == "scenario.controller")
    assert row["range"].split(", ")[:len(registry.NAMES)] == list(registry.NAMES)
    run_parser = make_parser()._subparsers._group_actions[0].choices["run"]
    choices = next(a.choices for a in run_parser._actions if a.dest == "controller")
    assert tuple(choices) == registry.NAMES
