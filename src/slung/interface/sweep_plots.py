"""Figures of a sweep (``slung.sweep.load_sweep``'s dataset): a box plot of each chosen metric
per grid point (a histogram without a grid), a scatter of each metric against each random
parameter, and a success-rate map for a 2-D grid. Angles in degrees."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from slung.interface.plots import _figure, save_png
from slung.simulation.metrics import UNITS
from slung.sweep.spec import setting_label

__all__ = ["save_sweep_figures"]


def _values(ds: xr.Dataset, metric: str) -> tuple[np.ndarray, str]:
    v = ds[metric].values.astype(float)
    unit = UNITS.get(metric, "")
    if unit == "rad":
        return np.degrees(v), "deg"
    return v, unit


def _label(metric: str, unit: str) -> str:
    return f"{metric} [{unit}]" if unit and unit != "1" else metric


def _grid_labels(ds: xr.Dataset, grid: list[str]) -> np.ndarray:
    if not grid:
        return np.array(["all"] * ds.sizes["run"], dtype=object)
    cols = [ds[k].values for k in grid]
    short = [".".join(k.split(".")[-2:]) for k in grid]
    rows = [
        ", ".join(f"{k}={setting_label(c[i])}" for k, c in zip(short, cols, strict=True))
        for i in range(ds.sizes["run"])
    ]
    return np.array(rows, dtype=object)


def _box(ds: xr.Dataset, metric: str, grid: list[str]) -> Any:
    v, unit = _values(ds, metric)
    labels = _grid_labels(ds, grid)
    groups = list(dict.fromkeys(labels))
    fig, (ax,) = _figure(1, height=3.6)
    data = [v[(labels == g) & np.isfinite(v)] for g in groups]
    if grid:
        ax.boxplot(data, tick_labels=groups, showmeans=True)
        ax.tick_params(axis="x", labelrotation=20 if len(groups) > 3 else 0, labelsize=8)
        ok = [int(ds["ok"].values[labels == g].sum()) for g in groups]
        n = [int((labels == g).sum()) for g in groups]
        counts = ", ".join(f"{a}/{b}" for a, b in zip(ok, n, strict=True))
        ax.set_title(f"{metric} per grid point (ok: {counts})", fontsize=10)
    else:
        ax.hist(data[0], bins=min(40, max(5, int(math.sqrt(max(1, data[0].size))))), color="C0")
        ax.set_ylabel("runs")
        ax.set_title(f"{metric} over {v.size} runs", fontsize=10)
    ax.set_xlabel("" if grid else _label(metric, unit))
    if grid:
        ax.set_ylabel(_label(metric, unit))
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _scatter(ds: xr.Dataset, metric: str, key: str, grid: list[str]) -> Any:
    v, unit = _values(ds, metric)
    x = ds[key].values.astype(float)
    labels = _grid_labels(ds, grid)
    fig, (ax,) = _figure(1, height=3.6)
    ok = ds["ok"].values.astype(bool)
    for j, g in enumerate(dict.fromkeys(labels)):
        sel = labels == g
        ax.scatter(x[sel & ok], v[sel & ok], s=10, color=f"C{j % 10}", label=g if grid else "ok")
        if np.any(sel & ~ok):
            ax.scatter(x[sel & ~ok], v[sel & ~ok], s=22, marker="x", color=f"C{j % 10}")
    ax.set_xlabel(key)
    ax.set_ylabel(_label(metric, unit))
    ax.set_title(f"{metric} against {key} (x: task failed)", fontsize=10)
    ax.grid(alpha=0.3)
    if grid:
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _success_map(ds: xr.Dataset, grid: list[str]) -> Any:
    a, b = grid
    va, vb = list(dict.fromkeys(ds[a].values.tolist())), list(dict.fromkeys(ds[b].values.tolist()))
    rate = np.full((len(vb), len(va)), np.nan)
    ok, ca, cb = ds["ok"].values, ds[a].values, ds[b].values
    for i, x in enumerate(va):
        for j, y in enumerate(vb):
            sel = (ca == x) & (cb == y)
            if np.any(sel):
                rate[j, i] = ok[sel].mean()
    fig, (ax,) = _figure(1, height=3.8)
    im = ax.imshow(rate, origin="lower", vmin=0.0, vmax=1.0, cmap="RdYlGn", aspect="auto")
    ax.set_xticks(range(len(va)), [setting_label(x) for x in va])
    ax.set_yticks(range(len(vb)), [setting_label(y) for y in vb])
    for i in range(len(va)):
        for j in range(len(vb)):
            if np.isfinite(rate[j, i]):
                ax.text(i, j, f"{100 * rate[j, i]:.0f}%", ha="center", va="center", fontsize=8)
    ax.set_xlabel(a)
    ax.set_ylabel(b)
    ax.set_title("task success rate", fontsize=10)
    fig.colorbar(im, ax=ax)
    fig.tight_layout()
    return fig


def save_sweep_figures(ds: xr.Dataset, out: str | Path, metrics: list[str], grid: list[str],
                       random: list[str], scatter: bool = True) -> list[Path]:  # fmt: skip
    """Write the sweep's figures into ``out`` (PNG); metrics absent from the runs are skipped;
    ``scatter=False``: no scatter against the random parameters."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    names = [m for m in metrics if m in ds and np.any(np.isfinite(ds[m].values))]
    paths = [save_png(_box(ds, m, grid), out / f"{'box' if grid else 'hist'}_{m}.png") for m in names]
    for key in random if scatter else []:
        if ds[key].dtype.kind in "biuf":
            paths += [save_png(_scatter(ds, m, key, grid), out / f"scatter_{m}_vs_{key}.png") for m in names]
    if len(grid) == 2:
        paths.append(save_png(_success_map(ds, grid), out / "success_rate.png"))
    return paths
