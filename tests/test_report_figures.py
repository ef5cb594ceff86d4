"""The report's figures drawn in side processes: the same files as drawn here, errors named."""

from __future__ import annotations

import pytest

import slung
from slung.interface.report_figures import FigurePool, section_figures
from slung.scenarios.schema import load


@pytest.fixture(scope="module")
def runs():
    short = {name: load(name).model_copy(update={"duration": 3.0}) for name in ("hover", "square-flc-load")}
    return {name: slung.simulate(sc) for name, sc in short.items()}


def test_the_pool_writes_the_files_drawn_here_byte_for_byte(runs, tmp_path):
    here = {n: section_figures(r, tmp_path / "here" / n) for n, r in runs.items()}
    pool = FigurePool([(n, (r, tmp_path / "pool" / n)) for n, r in runs.items()], workers=2)
    seen = []
    there = pool.wait(lambda done, total: seen.append((done, total)))
    assert list(there) == list(runs) and seen[-1] == (2, 2)
    for n in runs:
        assert [p.name for p in there[n]] == [p.name for p in here[n]] and here[n]
        for a, b in zip(here[n], there[n], strict=True):
            assert a.read_bytes() == b.read_bytes(), a.name
    assert not [p for p in pool._procs if p.is_alive()]


def test_a_failing_section_is_named_and_no_worker_is_left(runs, tmp_path):
    r = runs["hover"]
    pool = FigurePool([("fine", (r, tmp_path / "fine")), ("broken", (r, tmp_path / "b", {"x": r}, ["nope"]))])
    with pytest.raises(RuntimeError, match="the figures of broken: KeyError"):
        pool.wait()
    pool.stop()
    assert not [p for p in pool._procs if p.is_alive()]
