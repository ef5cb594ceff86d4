"""The package's layers and seams: no upward import, no cycle, one registry of controllers."""

from __future__ import annotations

import ast
import typing
from pathlib import Path

import numpy as np
import pytest

import slung
from slung import Params

SRC = Path(slung.__file__).parent

LAYERS = {
    "slung._cache_guard": 0,
    "slung._threads": 0,
    "slung.params": 0,
    "slung.status": 0,
    "slung.layout": 0,
    "slung.plant": 1,
    "slung.trajectory": 2,
    "slung.wind": 2,
    "slung.sensing": 2,
    "slung.control": 3,
    "slung.scenarios": 4,
    "slung.scenario": 4,
    "slung.simulation": 5,
    "slung.coop": 5,
    "slung.analysis": 6,
    "slung.sweep": 6,
    "slung.interop": 6,
    "slung.envs": 6,
    "slung.bench": 6,
    "slung.interface": 7,
    "slung": 8,
}
"""Bottom to top: a module may import its own layer and those below, never one above."""


def _module_name(path: Path) -> str:
    parts = ["slung", *path.relative_to(SRC).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _layer(module: str) -> int:
    while module not in LAYERS:
        module = module.rsplit(".", 1)[0]
    return LAYERS[module]


def _imports() -> dict[str, set[str]]:
    """Every slung module and the slung modules it imports (at module level or in a function)."""
    graph: dict[str, set[str]] = {}
    modules = {_module_name(p) for p in SRC.rglob("*.py")}
    for path in SRC.rglob("*.py"):
        name = _module_name(path)
        deps: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("slung"):
                for alias in node.names:  # "from slung.control import flc" imports a module
                    sub = f"{node.module}.{alias.name}"
                    deps.add(sub if sub in modules else node.module)
            elif isinstance(node, ast.Import):
                deps.update(a.name for a in node.names if a.name.startswith("slung"))
        graph[name] = {d for d in deps if d != name}
    return graph


def test_no_module_imports_a_layer_above_its_own():
    upward = [
        f"{mod} (layer {_layer(mod)}) imports {dep} (layer {_layer(dep)})"
        for mod, deps in _imports().items()
        for dep in deps
        if _layer(dep) > _layer(mod)
    ]
    assert not upward, upward


def test_the_package_has_no_import_cycle():
    graph = _imports()
    state: dict[str, int] = {}
    cycles: list[list[str]] = []

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for dep in graph.get(node, ()):
            if dep not in graph:
                continue
            if state.get(dep) == 1:
                cycles.append([*path[path.index(dep) :], dep] if dep in path else [node, dep])
            elif dep not in state:
                visit(dep, [*path, dep])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    assert not cycles, cycles


def test_the_contract_module_knows_no_controller():
    assert _imports()["slung.control.base"] <= {"slung.params"}


def test_registry_and_dispatch_agree():
    """Each built-in's kind integer runs that built-in's own kernel, sample for sample."""
    from slung.control.base import NAUX
    from slung.control.dispatch import controller_signals, controller_step
    from slung.control.kernel import no_signals
    from slung.control.registry import BUILTINS, kind_of

    p = Params()
    rng = np.random.default_rng(1)
    x = np.zeros(16)
    x[:3] = (0.1, -0.2, 5.0)
    x[3:8] = rng.uniform(-0.05, 0.05, 5)
    x[8:16] = rng.uniform(-0.1, 0.1, 8)
    ref = np.zeros(12)
    ref[:3] = (0.5, 0.0, 5.2)
    for kind, (spec, cls) in enumerate(BUILTINS):
        ctrl = spec().build(p, 1e-3, (2, 0.0) if spec.needs_rotor_failure else None)
        assert type(ctrl) is cls and kind_of(ctrl) == kind
        c = ctrl.kernel_parameters()
        s_dispatch, s_own = ctrl.init(p), ctrl.init(p)
        out = [(np.zeros(4), np.zeros(NAUX)), (np.zeros(4), np.zeros(NAUX))]
        for t in (0.0, 0.5):  # before and after a fault controller's detection
            controller_step(kind, c, s_dispatch, t, x, ref, *out[0])
            cls.step_kernel(c, s_own, t, x, ref, *out[1])
            assert np.array_equal(out[0][0], out[1][0]) and np.any(out[0][0] != 0.0), spec.__name__
            assert np.array_equal(out[0][1], out[1][1]) and np.array_equal(s_dispatch, s_own)
            controller_signals(kind, c, s_dispatch, out[0][1])  # the signals only logged
            cls.signals_kernel(c, s_own, out[1][1])
            assert np.array_equal(out[0][1], out[1][1]), spec.__name__
        if cls.signals_kernel is not no_signals:  # (the NN-FLC's weight norms)
            assert np.any(out[0][1][2:4] != 0.0), spec.__name__
    assert kind_of(object()) == -1


def test_the_scenario_schema_takes_exactly_the_registered_controllers():
    from slung.control.registry import SPECS
    from slung.scenarios.schema import ControllerSpec

    union = typing.get_args(typing.get_args(ControllerSpec)[0])
    assert union == SPECS
    kinds = {typing.get_args(s.model_fields["kind"].annotation)[0] for s in SPECS}
    assert kinds == {"hover", "flc", "nnflc", "ftc", "relaxed"}
    with pytest.raises(slung.ScenarioError, match="controller"):
        slung.Scenario.from_dict({"duration": 1.0, "controller": {"kind": "pid"}})
