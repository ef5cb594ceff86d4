"""One run's files (result.nc, metrics.json, figures) and the report's figures rendered in side
processes while the rest of the report is built.

Drawing and saving the report's figures is about 70 s of one core on the 2-core AMD machine,
matplotlib's own work that threads cannot share (it holds the GIL): :class:`FigurePool` renders
them in spawned worker processes from the moment the runs are done, while the main process runs
the sweeps, the studies and the bench.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

from slung.interface.files import write_text
from slung.interface.plots import save_analysis, save_comparisons, save_figures
from slung.simulation.metrics import UNITS
from slung.simulation.result import Result

__all__ = ["FigurePool", "run_metrics", "section_figures", "write_run", "write_text"]


def run_metrics(result: Result) -> dict:
    """A run's metrics.json: status, its sentence, the metrics (SI: angles in rad) and their units."""
    metrics = result.metrics()
    return {"status": result.status.name, "message": result.message, "metrics": metrics,
            "units": {k: UNITS.get(k, "") for k in metrics}}  # fmt: skip


def write_run(result: Result, out: Path) -> list[Path]:
    """result.nc, metrics.json and the figures of one run into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    result.save(out / "result.nc")
    write_text(out / "metrics.json", json.dumps(run_metrics(result), indent=2))
    return save_figures(result, out)


def section_figures(
    result: Result,
    out: Path,
    runs: dict[str, Result] | None = None,
    compare: list[str] | None = None,
    scenario: Any = None,
    analysis: list[str] | None = None,
) -> list[Path]:
    """One report section's files: :func:`write_run`, then the comparison groups ``compare`` of
    ``runs`` (label -> result) and the analysis groups of ``scenario``; the figures' paths."""
    figures = write_run(result, out)
    if runs:
        figures += save_comparisons(runs, out, compare)
    if analysis:
        figures += save_analysis(scenario, out, analysis)
    return figures


def _work(conn: Any) -> None:
    """A worker: jobs (name, args) from ``conn`` until None; sends (name, figures, error) each."""
    while (job := conn.recv()) is not None:
        name, args = job
        try:
            conn.send((name, section_figures(*args), None))
        except Exception as exc:  # the parent raises it, with the section's name
            conn.send((name, None, f"{type(exc).__name__}: {exc}"))
            return


class FigurePool:
    """Render report sections' figures in ``workers`` spawned processes (default: the CPU count,
    at most 4) from the moment the jobs are given; :meth:`wait` gives each section's figure
    paths. Jobs and answers go through pipes (no semaphores: an interrupted build that ends
    with ``os._exit`` leaves nothing for multiprocessing's resource tracker to report)."""

    def __init__(self, jobs: list[tuple[str, tuple[Any, ...]]], workers: int | None = None) -> None:
        """``jobs``: (section name, the arguments of :func:`section_figures`), dealt in turn."""
        ctx = multiprocessing.get_context("spawn")
        n = max(1, min(workers or min(4, os.cpu_count() or 1), len(jobs)))
        self.names = [name for name, _ in jobs]
        self._procs: list[Any] = []
        self._conns: list[Any] = []
        old = signal.signal(signal.SIGINT, signal.SIG_IGN)  # an ignored signal stays so in them
        try:
            for _ in range(n):
                here, there = ctx.Pipe()
                proc = ctx.Process(target=_work, args=(there,), daemon=True)
                proc.start()
                there.close()
                self._procs.append(proc)
                self._conns.append(here)
        finally:
            signal.signal(signal.SIGINT, old)
        for k, conn in enumerate(self._conns):  # fed from threads: a worker reads as it starts up
            share = jobs[k::n]
            threading.Thread(target=_feed, args=(conn, share), daemon=True).start()

    def wait(self, progress: Callable[[int, int], None] | None = None) -> dict[str, list[Path]]:
        """Every section's figures, ``progress(done, total)`` meanwhile; a worker's error or
        death is raised here as RuntimeError naming the section."""
        from multiprocessing.connection import wait

        total = len(self.names)
        out: dict[str, list[Path]] = {}
        open_conns = list(self._conns)
        while len(out) < total:
            if not open_conns:
                codes = [p.exitcode for p in self._procs]
                raise RuntimeError(f"the figures' processes ended early (exit codes {codes})")
            for conn in wait(open_conns, timeout=0.2):
                try:
                    name, figures, error = conn.recv()
                except EOFError:
                    open_conns.remove(conn)
                    continue
                if error is not None:
                    raise RuntimeError(f"the figures of {name}: {error}")
                out[name] = figures
            if progress is not None:
                progress(len(out), total)
        for proc in self._procs:
            proc.join()
        return {name: out[name] for name in self.names}

    def stop(self) -> None:
        """End the workers now (after an error or an interrupt elsewhere); idle after wait."""
        for proc in self._procs:
            if proc.is_alive():
                proc.kill()
            proc.join()


def _feed(conn: Any, jobs: list[tuple[str, tuple[Any, ...]]]) -> None:
    try:
        for job in jobs:
            conn.send(job)
        conn.send(None)
    except OSError:  # the worker is gone: wait() says so
        pass
