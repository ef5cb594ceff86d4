"""Scores of a bench dataset and its markdown leaderboard.

Per (entrant, family): ``success`` (share of the tasks whose status is ok), ``refused`` (tasks
the entrant declined in one line, e.g. a plan it cannot fly) and, for every scored metric, the
median, the 90th percentile and the worst over **all** the tasks it entered, a failed or refused
task counting as +inf: a failure never improves a score (the median stays finite while at least
half the tasks succeed, the p90 while 90 % do).
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

__all__ = ["BASELINE", "SCORED", "leaderboard", "relative", "scores"]

SCORED = {
    "rms_error": ("RMS error", "m", 1.0),
    "excess_swing_rms": ("excess swing", "deg", math.degrees(1.0)),
    "swing_peak_ratio": ("peak ratio", "", 1.0),
    "swing_peak": ("abs. peak", "deg", math.degrees(1.0)),
    "after_stop_residual": ("after stop", "deg", math.degrees(1.0)),
    "arrival_time": ("arrival", "s", 1.0),
}
"""Scored metric -> (label, unit on screen, factor from SI to that unit)."""
BASELINE = "flc"
"""The entrant :func:`relative` and the leaderboard compare the others with."""


def _stats(values: np.ndarray) -> tuple[float, float, float]:
    if values.size == 0:
        return (math.nan, math.nan, math.nan)
    return (float(np.median(values)), float(np.quantile(values, 0.9, method="higher")), float(np.max(values)))


def scores(ds: xr.Dataset) -> xr.Dataset:
    """An (entrant, family) dataset: ``n``, ``success``, ``refused``, ``errors`` (tasks whose
    controller or policy raised: status ERROR, the exception in the task's message) and ``<metric>_{median,
    p90, worst}`` (SI units; NaN where the metric does not exist for that family)."""
    entrants = list(dict.fromkeys(ds["entrant"].values.tolist()))
    families = list(dict.fromkeys(ds["family"].values.tolist()))
    shape = (len(entrants), len(families))
    out = {k: np.full(shape, np.nan) for k in ("n", "success", "refused", "errors")}
    for m in SCORED:
        for s in ("median", "p90", "worst"):
            out[f"{m}_{s}"] = np.full(shape, np.nan)
    ent, fam = ds["entrant"].values, ds["family"].values
    ok = ds["ok"].values.astype(bool)
    refused = ds["status"].values == "REFUSED"
    raised = ds["status"].values == "ERROR"
    for i, e in enumerate(entrants):
        for j, f in enumerate(families):
            sel = (ent == e) & (fam == f)
            n = int(sel.sum())
            if n == 0:
                continue
            out["n"][i, j] = n
            out["success"][i, j] = ok[sel].mean()
            out["refused"][i, j] = refused[sel].sum()
            out["errors"][i, j] = raised[sel].sum()
            for m in SCORED:
                v = ds[m].values[sel].astype(float)
                if np.all(np.isnan(v[ok[sel]])) and ok[sel].any():
                    continue  # the metric does not exist for this family
                v = np.where(ok[sel] & np.isfinite(v), v, np.inf)
                med, p90, worst = _stats(v)
                out[f"{m}_median"][i, j], out[f"{m}_p90"][i, j], out[f"{m}_worst"][i, j] = med, p90, worst
    return xr.Dataset(
        {k: (("entrant", "family"), v) for k, v in out.items()},
        coords={"entrant": entrants, "family": families},
        attrs=dict(ds.attrs),
    )


def relative(ds: xr.Dataset, metric: str = "excess_swing_rms", baseline: str = BASELINE) -> xr.Dataset:
    """An (entrant, family) dataset of the per-task ratio ``metric`` / the baseline's on the same
    task: ``n`` (the tasks compared: those the baseline completes with the metric > 0),
    ``median``, ``p90`` (90th percentile, the higher sample) and ``worst``; a task the entrant
    fails counts +inf (a failure never looks better), one it completes without the metric is left
    out. Entrants and families with nothing to compare are left out (empty without the baseline)."""
    ent, fam, seed = ds["entrant"].values, ds["family"].values, ds["seed"].values
    ok = ds["ok"].values.astype(bool)
    value = ds[metric].values.astype(float)
    rows = list(zip(ent.tolist(), fam.tolist(), seed.tolist(), ok.tolist(), value.tolist(), strict=True))
    base = {(f, s): v for e, f, s, o, v in rows if e == baseline and o and v > 0.0}  # NaN > 0 is False
    ratios: dict[tuple[str, str], list[float]] = {}
    for e, f, s, o, v in rows:
        if e == baseline or (f, s) not in base or (o and not math.isfinite(v)):
            continue
        ratios.setdefault((e, f), []).append(v / base[(f, s)] if o else math.inf)
    entrants = [e for e in dict.fromkeys(ent.tolist()) if any(k[0] == e for k in ratios)]
    families = [f for f in dict.fromkeys(fam.tolist()) if any(k[1] == f for k in ratios)]
    shape = (len(entrants), len(families))
    out = {k: np.full(shape, np.nan) for k in ("n", "median", "p90", "worst")}
    for i, e in enumerate(entrants):
        for j, f in enumerate(families):
            r = ratios.get((e, f))
            if r:
                out["n"][i, j] = len(r)
                out["median"][i, j], out["p90"][i, j], out["worst"][i, j] = _stats(np.array(r))
    return xr.Dataset(
        {k: (("entrant", "family"), v) for k, v in out.items()},
        coords={"entrant": entrants, "family": families},
        attrs={"metric": metric, "baseline": baseline},
    )


def _fmt(v: float, factor: float, digits: int) -> str:
    if math.isnan(v):
        return "-"
    if math.isinf(v):
        return "fail"
    return f"{v * factor:.{digits}f}"


def leaderboard(sc: xr.Dataset, rel: xr.Dataset | None = None) -> str:
    """The markdown leaderboard: a summary (success and median RMS per family), then one table
    per family, entrants ranked by success, then median RMS error; with ``rel``
    (:func:`relative`) a last table of the per-task ratios to the baseline."""
    fams = [str(f) for f in sc["family"].values]
    ents = [str(e) for e in sc["entrant"].values]
    lines = [
        f"Suite version {sc.attrs.get('suite_version', '?')}, seeds {sc.attrs.get('seeds', '?')} "
        f"({sc.attrs.get('split', '?')}). Cell: success % / median RMS error [m]; a failed task counts "
        "as +inf in every statistic ('fail' where it decides one); '-': not entered.",
        "",
        *_head(fams),
    ]
    for i, e in enumerate(ents):
        cells = []
        for j in range(len(fams)):
            n = sc["n"].values[i, j]
            if np.isnan(n):
                cells.append("-")
                continue
            rms = _fmt(sc["rms_error_median"].values[i, j], 1.0, 3)
            cells.append(f"{100 * sc['success'].values[i, j]:.0f} / {rms}")
        lines.append(f"| {e} | " + " | ".join(cells) + " |")
    for j, f in enumerate(fams):
        entered = [i for i in range(len(ents)) if not np.isnan(sc["n"].values[i, j])]
        rank = sorted(
            entered, key=lambda i: (-sc["success"].values[i, j], _key(sc["rms_error_median"].values[i, j]))
        )
        lines += ["", f"#### {f}", ""]
        head = ["entrant", "tasks", "success %", "refused", "raised"]
        cols = []
        for m, (label, unit, factor) in SCORED.items():
            if np.all(np.isnan(sc[f"{m}_median"].values[entered, j])):
                continue
            digits = 3 if unit == "m" else (2 if unit in ("deg", "") else 1)
            cols.append((m, factor, digits))
            u = f" [{unit}]" if unit else ""
            head += [f"{label}{u} median", "p90", "worst"]
        lines += ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
        for i in rank:
            row = [
                ents[i],
                f"{sc['n'].values[i, j]:.0f}",
                f"{100 * sc['success'].values[i, j]:.0f}",
                f"{sc['refused'].values[i, j]:.0f}",
                f"{sc['errors'].values[i, j]:.0f}",
            ]
            for m, factor, digits in cols:
                row += [_fmt(sc[f"{m}_{s}"].values[i, j], factor, digits) for s in ("median", "p90", "worst")]
            lines.append("| " + " | ".join(row) + " |")
    if rel is not None and rel.sizes["entrant"] and rel.sizes["family"]:
        lines += _relative_table(rel)
    return "\n".join(lines) + "\n"


def _head(fams: list[str]) -> list[str]:
    """The heading rows of a table with one column per family."""
    return ["| entrant | " + " | ".join(fams) + " |", "| --- |" + " --- |" * len(fams)]


def _relative_table(rel: xr.Dataset) -> list[str]:
    label = SCORED[rel.attrs["metric"]][0]
    base = rel.attrs["baseline"]
    fams = [str(f) for f in rel["family"].values]
    lines = [
        "",
        f"#### {label} per task relative to {base}",
        "",
        f"Cell: median / p90, over the tasks {base} completes, of the entrant's {label} divided by "
        f"{base}'s on the same task (a task the entrant fails counts as +inf; families where {base} "
        "completes none are left out).",
        "",
        *_head(fams),
    ]
    for i, e in enumerate(rel["entrant"].values):
        cells = [
            "-" if np.isnan(rel["n"].values[i, j])
            else f"{_fmt(rel['median'].values[i, j], 1.0, 2)} / {_fmt(rel['p90'].values[i, j], 1.0, 2)}"
            for j in range(len(fams))
        ]  # fmt: skip
        lines.append(f"| {e} | " + " | ".join(cells) + " |")
    return lines


def _key(v: float) -> float:
    return math.inf if math.isnan(v) else v
