"""The loop's variants (simulation/loop.py): the same numbers as the loop with every path, only
the paths their runs take compiled, and at most one of them per process."""

import numpy as np
import pytest
from numba import types as nbt
from numba.core import ir
from numba.core.analysis import dead_branch_prune
from numba.core.compiler import run_frontend

from slung.control.dispatch import KERNELS
from slung.plant import layout as ix
from slung.scenarios.schema import Scenario, load
from slung.sensing.ekf import E_ON
from slung.simulation import loop
from slung.simulation.run import prepare


def _short(name: str, duration: float) -> Scenario:
    d = load(name).model_dump()
    d["duration"] = duration
    return Scenario.from_dict(d)


def _fly(sc: Scenario, fn) -> tuple:
    pr = prepare(sc)
    m, tm, st, s, logs = pr.model, pr.timing, pr.state, pr.scratch, pr.logs
    fn(m, tm, st, s, logs, -1, tm.n_steps)
    return st, logs


def _key(sc: Scenario) -> tuple[int, bool, bool]:
    pr = prepare(sc)
    return pr.timing.kind, bool(pr.model.est[E_ON] != 0.0), bool(pr.model.p[ix.P_CABLE] != 0.0)


@pytest.mark.parametrize(
    ("name", "key"), [("square-flc-load", (1, False, True)), ("square-flc-load-real", (1, True, True))]
)
def test_a_variant_flies_the_same_numbers_as_the_loop_with_every_path(name, key):
    """Bit for bit: one body, the pruned branches are the ones the run does not take (the
    estimator's with the sensors off, the other controllers)."""
    sc = _short(name, 8.0)
    assert _key(sc) == key
    general, variant = _fly(sc, loop.run_loop), _fly(sc, loop.loop_variant(*key))
    fields = loop.LoopState._fields + loop.Logs._fields
    for a, b, field in zip(general[0] + general[1], variant[0] + variant[1], fields, strict=True):
        assert np.array_equal(a, b), field
    logs = general[1]
    assert logs.t.shape[0] > 100 and np.ptp(logs.x[:, ix.Z]) > 1.5  # it flew (the route's climb)
    assert logs.xh.shape[1] == (ix.NX if key[1] else 0)  # the estimate, with the estimator only
    assert not key[1] or np.all(logs.xh[:-1, ix.Z] != 0.0)


@pytest.mark.parametrize("name", ["square-flc-load-real", "square-nnflc-load-real", "takeoff"])
def test_a_variant_refuses_a_run_it_does_not_cover(name):
    """The FLC's variant without the estimator: not for the EKF's run, the NN-FLC, the hover
    controller; a run that takes fewer paths (the rod, not the hybrid cable) it flies alike."""
    sc = _short(name, 1.0)
    with pytest.raises(ValueError, match="without a path the run takes"):
        _fly(sc, loop.loop_variant(1, False, True))
    rod = _short("eight-flc", 3.0)
    assert _key(rod) == (1, False, False)
    assert np.array_equal(_fly(rod, loop.loop_variant(1, False, True))[1].x, _fly(rod, loop.run_loop)[1].x)


def _called_globals(kind: int, estimator: bool, hybrid: bool) -> set[str]:
    """The globals a variant's body still refers to after numba's dead-branch pruning (what
    its compilation types and compiles)."""
    body = loop._body("probe", KERNELS[kind] if kind >= 0 else loop.controller_step, kind, estimator, hybrid)
    func_ir = run_frontend(body)
    dead_branch_prune(func_ir, (nbt.int64,) * 7)
    names = set()
    for blk in func_ir.blocks.values():
        for stmt in blk.find_insts(ir.Assign):
            if isinstance(stmt.value, ir.Global | ir.FreeVar):
                names.add(stmt.value.name)
    return names


def test_a_variant_leaves_out_the_paths_its_runs_do_not_take():
    every = _called_globals(loop._ANY, True, True)
    assert {"ekf_correct", "ekf_predict", "sense", "hybrid_step", "_STEP"} <= every
    flc_rod = _called_globals(1, False, False)
    assert not {"ekf_correct", "ekf_predict", "sense", "hybrid_step"} & flc_rod
    assert "_STEP" in flc_rod and "rk4_step" in flc_rod  # its own controller, the flight step
    assert {"ekf_correct", "hybrid_step"} <= _called_globals(1, True, True)
    assert "_STEP" not in _called_globals(loop.PYTHON, False, True)  # a Python controller's


def test_a_process_compiles_at_most_one_variant_besides_the_general_loop(monkeypatch):
    made = []
    monkeypatch.setattr(loop, "loop_variant", lambda *key: made.append(key) or ("variant", key))
    monkeypatch.setattr(loop, "_FIRST", [])
    monkeypatch.setattr(loop, "_general_ready", lambda: False)
    assert loop.loop_for_run(1, False, True) == ("variant", (1, False, True))
    assert loop.loop_for_run(1, False, True) == ("variant", (1, False, True))  # the same key again
    assert loop.loop_for_run(2, False, True) is loop.run_loop  # any other: the general loop
    assert loop.loop_for_run(1, True, True) is loop.run_loop
    monkeypatch.setattr(loop, "_FIRST", [])
    monkeypatch.setattr(loop, "_general_ready", lambda: True)  # compiled already (here or on disk)
    assert loop.loop_for_run(1, False, True) is loop.run_loop
    monkeypatch.setattr(loop, "_FIRST", [])
    monkeypatch.setattr(loop, "_general_ready", lambda: False)
    loop.general_only()  # slung reproduce's choice
    assert loop.loop_for_run(1, False, True) is loop.run_loop
    assert made == [(1, False, True)] * 2
