"""``run_sweep``: every chunk of a sweep that the store lacks, in process (threads) or on a Dask
cluster, each stored as it completes; then the whole sweep as one dataset."""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import xarray as xr

from slung.scenarios.schema import ScenarioError
from slung.sweep.execute import (
    assemble,
    chunk_size,
    chunks,
    run_chunk,
    run_chunk_task,
    run_one,
    trace_times,
    warm,
)
from slung.sweep.spec import SweepSpec, scenario_of
from slung.sweep.store import chunk_dataset, done_chunks, load_sweep, open_store, write_chunk

__all__ = ["run_sweep"]

CONNECT_TIMEOUT = "20s"
"""How long to try to reach a Dask scheduler before giving up with one line."""

Progress = Callable[[int, int, int], None]
"""Called with (runs done, runs failed, runs in all) after each chunk."""


def run_sweep(
    spec: SweepSpec,
    out: str | Path,
    *,
    resume: bool = False,
    threads: int | None = None,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: Progress | None = None,
) -> xr.Dataset:
    """Run the sweep into the store ``out`` and return :func:`~slung.sweep.load_sweep` of it.

    threads: in-process threads (default: the cores); scheduler: the address of a running Dask
    scheduler (``tcp://host:8786``); workers: start a local Dask cluster of that many
    single-threaded worker processes. Results are the same numbers in every mode.
    """
    out = Path(out)
    base = spec.base_data()
    size = chunk_size(spec, *spec.longest(base))
    parts = chunks(spec.n_runs, size)
    done = failed = 0

    def start() -> list[int]:
        """Create (or check) the store, once the runs can start: the chunks still to run."""
        nonlocal done
        open_store(out, spec, len(parts), size, resume)
        todo = [k for k in range(len(parts)) if k not in done_chunks(out)]
        done = sum(len(parts[k]) for k in range(len(parts)) if k not in todo)
        if progress is not None:
            progress(done, failed, spec.n_runs)
        return todo

    def store(k: int, chunk: dict) -> None:
        nonlocal done, failed
        ds = chunk_dataset(chunk, spec)
        write_chunk(out, k, ds)
        done += ds.sizes["run"]
        failed += int((~ds["ok"]).sum())
        if progress is not None:
            progress(done, failed, spec.n_runs)

    if scheduler is not None or workers is not None:
        _on_dask(spec, base, parts, start, store, scheduler, workers)
    else:
        _in_process(spec, base, parts, start(), store, threads or os.cpu_count() or 1)
    return load_sweep(out)


def _in_process(spec, base, parts, todo, store, threads) -> None:
    """All runs through one pool of threads (no wait at chunk ends); each chunk stored, in
    order, as soon as its runs are done."""
    trace_t = trace_times(spec, base)
    if threads <= 1:
        for k in todo:
            store(k, run_chunk(spec, base, parts[k], 1))
        return
    if todo:
        warm(scenario_of(spec, parts[todo[0]][0], base))
    pool = ThreadPoolExecutor(threads)
    futures = {k: [pool.submit(run_one, spec, base, i, trace_t) for i in parts[k]] for k in todo}
    try:
        for k in todo:
            records = [f.result() for f in futures[k]]
            store(k, assemble(spec, list(parts[k]), records, trace_t))
    except BaseException:  # interrupted: drop what has not started, keep what is stored, and do
        pool.shutdown(wait=False, cancel_futures=True)  # not wait for the runs in flight
        raise
    pool.shutdown(wait=True)


def _on_dask(spec, base, parts, start, store, scheduler, workers) -> None:
    """The chunks on a Dask cluster; the store is made only once the scheduler answers."""
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise ScenarioError(
            "Dask is not installed: pip install 'slung[dask]' (dask distributed) to use "
            "--scheduler or --workers"
        ) from None
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)  # fmt: skip
    try:
        try:
            client = Client(scheduler if scheduler is not None else cluster, timeout=CONNECT_TIMEOUT)
        except OSError as exc:
            raise ScenarioError(f"cannot reach the Dask scheduler {scheduler}: {exc}") from None
        with client:
            todo = start()
            data = spec.model_dump(mode="json")
            futures = {client.submit(run_chunk_task, data, base, list(parts[k]), pure=False): k for k in todo}
            for fut in as_completed(futures):
                store(futures[fut], fut.result())
    finally:
        if cluster is not None:
            cluster.close()
