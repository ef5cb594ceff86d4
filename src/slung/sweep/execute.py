"""Running a sweep's runs: chunks of runs, each run the same prepare -> run -> collect as
``slung.simulate``, in threads (the compiled loop releases the GIL, so runs advance in
parallel while another thread builds its result), in process or on Dask workers."""

from __future__ import annotations

import json
import math
import os
from typing import Any

import numpy as np

from slung._threads import thread_map
from slung.scenarios.schema import Scenario
from slung.sweep.spec import SweepSpec, scenario_of

__all__ = [
    "ERROR",
    "TRACE_VARS",
    "assemble",
    "chunk_size",
    "chunks",
    "run_chunk",
    "run_chunk_task",
    "run_one",
    "trace_times",
    "warm",
]

TRACE_VARS = ("x", "y", "z", "x_ref", "y_ref", "z_ref", "phi", "theta", "phiL", "thetaL", "xP", "yP", "zP")
"""The variables kept as decimated traces (float32, on the sweep's trace grid)."""

ERROR = -1
"""Status code of a run that raised instead of returning a result (its message says why)."""

TARGET_CHUNK_SECONDS = 3.0
"""A chunk is sized to about this much compute (Dask: 0.2-1 ms overhead per task)."""


def chunk_size(spec: SweepSpec, duration: float, dt: float) -> int:
    """Runs per chunk: ``output.chunk``, else about TARGET_CHUNK_SECONDS of work (at ~1.2 us per
    step), 50..500 runs, never more than the sweep has."""
    if spec.output.chunk is not None:
        return min(spec.output.chunk, spec.n_runs)
    per_run = 1.2e-6 * duration / dt
    return max(1, min(spec.n_runs, max(50, min(500, math.ceil(TARGET_CHUNK_SECONDS / per_run)))))


def chunks(n_runs: int, size: int) -> list[range]:
    """The run indices of each chunk."""
    return [range(i, min(i + size, n_runs)) for i in range(0, n_runs, size)]


def run_one(spec: SweepSpec, base: dict[str, Any], i: int, trace_t: np.ndarray) -> dict[str, Any]:
    """Run ``i``: status, message, metrics and (on ``trace_t``) its traces; an exception is
    its status (ERROR), never the sweep's end. A single-vehicle run is ``slung.simulate``'s
    prepare and loop with :func:`~slung.simulation.run.summarize` (its status, message and
    metrics, without the dataset nobody keeps)."""
    from slung.simulation.run import prepare, run, summarize

    sc = scenario_of(spec, i, base)
    try:
        if "vehicles" in base:
            from slung.coop import simulate_coop

            r = simulate_coop(sc)
            status, message, raw, columns = int(r.status), r.message, r.metrics(), r.dataset
        else:
            s = summarize(run(prepare(sc)))
            status, message, raw, columns = int(s.status), s.message, s.metrics, s.columns
    except Exception as exc:
        return {"status": ERROR, "message": f"{type(exc).__name__}: {exc}", "metrics": {}}
    metrics = {k: (np.nan if v is None else float(v)) for k, v in raw.items() if not isinstance(v, str)}
    out: dict[str, Any] = {"status": status, "message": message, "metrics": metrics}
    if trace_t.size:
        t = np.asarray(columns["time"])
        out["traces"] = {
            v: np.interp(trace_t, t, np.asarray(columns[v]), right=np.nan).astype(np.float32)
            for v in TRACE_VARS
            if v in columns and np.shape(columns[v]) == t.shape
        }
    return out


_WARM: set[str] = set()


def warm(sc: Scenario) -> None:
    """Compile (or load from the cache) this controller's kernels once per process, before
    threads would each try to: a run of two steps."""
    from slung.simulation import simulate

    key = sc.controller.kind
    if key not in _WARM:
        if hasattr(sc, "vehicles"):
            from slung.coop import simulate_coop

            simulate_coop(sc.model_copy(update={"duration": 2 * sc.dt}))
        else:
            simulate(sc.model_copy(update={"duration": 2 * sc.dt}))
        _WARM.add(key)


def trace_times(spec: SweepSpec, base: dict[str, Any]) -> np.ndarray:
    """The trace grid [s]: 0 to the longest run at ``output.trace_rate`` (empty: no traces)."""
    rate = spec.output.trace_rate
    return np.arange(0.0, spec.longest(base)[0] + 1e-9, 1.0 / rate) if rate > 0 else np.zeros(0)


def run_chunk(
    spec: SweepSpec, base: dict[str, Any], indices: range | list[int], threads: int | None = None
) -> dict[str, Any]:
    """Run the given runs (in ``threads`` threads, default the cores) and :func:`assemble` them."""
    indices = list(indices)
    trace_t = trace_times(spec, base)
    threads = threads or min(len(indices), os.cpu_count() or 1)
    if threads <= 1:
        records = [run_one(spec, base, i, trace_t) for i in indices]
    else:
        warm(scenario_of(spec, indices[0], base))
        records = thread_map(lambda i: run_one(spec, base, i, trace_t), indices, threads)
    return assemble(spec, indices, records, trace_t)


def _scalar(value: Any) -> Any:
    """An override as a coordinate value: a table or a list as its JSON text."""
    return json.dumps(value, sort_keys=True) if isinstance(value, dict | list | tuple) else value


def assemble(
    spec: SweepSpec, indices: list[int], records: list[dict[str, Any]], trace_t: np.ndarray
) -> dict[str, Any]:
    """Runs' records as plain arrays (picklable): run, status, message, the overrides, every
    metric (NaN where a run has none), the traces (run, trace time) when kept."""
    names = sorted({k for r in records for k in r["metrics"]})
    over = [spec.overrides(i) for i in indices]
    chunk: dict[str, Any] = {
        "run": np.array(indices, dtype=np.int64),
        "status": np.array([r["status"] for r in records], dtype=np.int64),
        "message": [r["message"] for r in records],
        "overrides": {k: [_scalar(o[k]) for o in over] for k in spec.keys},
        "metrics": {n: np.array([r["metrics"].get(n, np.nan) for r in records], dtype=float) for n in names},
        "trace_time": trace_t,
        "traces": {},
    }
    if trace_t.size:
        for v in TRACE_VARS:
            rows = [r.get("traces", {}).get(v) for r in records]
            if any(row is not None for row in rows):
                blank = np.full(trace_t.size, np.nan, dtype=np.float32)
                chunk["traces"][v] = np.stack([row if row is not None else blank for row in rows])
    return chunk


def run_chunk_task(spec_data: dict[str, Any], base: dict[str, Any], indices: list[int]) -> dict[str, Any]:
    """A chunk as a Dask task: everything it needs travels with it (the spec, the base scenario)."""
    return run_chunk(SweepSpec.model_validate(spec_data), base, indices, threads=1)
