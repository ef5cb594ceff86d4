"""The robustness section of ``slung reproduce``: the bundled anti-swing sweeps, their figures,
and a table of each grid point against the first (no anti-swing), run by run on the same draws."""

from __future__ import annotations

import html
import shutil
from collections.abc import Callable
from pathlib import Path

import numpy as np
import xarray as xr

from slung.simulation.metrics import UNITS
from slung.sweep.spec import setting_label

__all__ = ["PAIRED", "ROBUSTNESS_SWEEPS", "robustness_tables", "run_robustness"]

ROBUSTNESS_SWEEPS = ("antiswing-robustness", "antiswing-uncertainty")
PAIRED = 3
"""The first this many of a sweep's metrics get a paired ratio column."""


def run_robustness(
    name: str, out: Path, progress: Callable[[int, int, int], None] | None = None
) -> tuple[xr.Dataset, list[Path], object]:
    """Run a bundled sweep afresh into ``out`` with its figures; (dataset, figures, spec)."""
    from slung.interface.sweep_plots import save_sweep_figures
    from slung.sweep import load_sweep_spec, run_sweep

    spec = load_sweep_spec(name)
    if out.exists():
        shutil.rmtree(out)
    ds = run_sweep(spec, out, progress=progress)
    figures = save_sweep_figures(
        ds, out / "figures", spec.output.metrics, list(spec.vary.grid), list(spec.vary.random), scatter=False
    )  # fmt: skip (the box plots)
    return ds, figures, spec


def _fmt(metric: str, v: float) -> str:
    return f"{np.degrees(v):.3f}" if UNITS.get(metric) == "rad" else f"{v:.3f}"


def robustness_tables(ds: xr.Dataset, key: str, runs: int, metrics: list[str]) -> tuple[str, str]:
    """(markdown, html) tables: per grid value, runs ok, the median of each metric, and, for
    the first ``PAIRED`` metrics, the median and the largest of its ratio to the first grid
    value on the same draws."""
    values = list(dict.fromkeys(ds[key].values.tolist()))
    head = (
        ["setting", "ok"]
        + [f"{m} median" for m in metrics]
        + [f"{m} / none (median, max)" for m in metrics[:PAIRED]]
    )
    rows = []
    first = {m: ds[m].values[:runs] for m in metrics}
    for g, val in enumerate(values):
        sl = slice(g * runs, (g + 1) * runs)
        row = [setting_label(val), f"{int(ds['ok'].values[sl].sum())}/{runs}"]
        row += [_fmt(m, float(np.nanmedian(ds[m].values[sl]))) for m in metrics]
        for m in metrics[:PAIRED]:
            r = ds[m].values[sl] / first[m]
            r = r[np.isfinite(r)]
            row.append(f"{np.median(r):.2f} ({np.max(r):.2f})" if r.size else "-")
        rows.append(row)
    md = "| " + " | ".join(head) + " |\n" + "|---" * len(head) + "|\n"
    md += "".join("| " + " | ".join(r) + " |\n" for r in rows)
    th = "".join(f"<th>{html.escape(h)}</th>" for h in head)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows)
    return md, f"<table><tr>{th}</tr>{body}</table>"
