"""A sweep's store: one netCDF file per finished chunk under ``DIR/chunks``, written through a
temporary name and renamed, so a file is either whole or absent; ``DIR/sweep.json`` records
what the runs are (the spec and its digest) so that ``--resume`` continues only the same sweep.

Why netCDF chunk files rather than one Zarr store: no extra dependency (h5netcdf already writes
every run's ``result.nc``), each file is self-describing and opens anywhere, and a kill can at
worst lose the chunks in flight — a half-written file never carries the final name.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from slung.scenarios.schema import ScenarioError
from slung.simulation.metrics import UNITS
from slung.simulation.result import UNITS as RESULT_UNITS
from slung.status import SimStatus
from slung.sweep.execute import ERROR
from slung.sweep.spec import SweepSpec

__all__ = ["chunk_dataset", "done_chunks", "load_sweep", "open_store", "write_chunk"]


def _status_name(code: int) -> str:
    return "ERROR" if code == ERROR else SimStatus(code).name


def open_store(out: Path, spec: SweepSpec, n_chunks: int, chunk: int, resume: bool) -> None:
    """Create the store (or check, on resume, that it holds this very sweep). A store that
    holds no finished chunk yet (a sweep stopped before its first) is taken over afresh."""
    meta = {"name": spec.name, "digest": spec.digest(), "n_runs": spec.n_runs, "chunk": chunk,
            "n_chunks": n_chunks, "spec": spec.model_dump(mode="json")}  # fmt: skip
    path = out / "sweep.json"
    if path.exists() and done_chunks(out):  # a store with no finished chunk is simply reused
        old = json.loads(path.read_text())
        if not resume:
            raise ScenarioError(
                f"{out} already holds sweep '{old.get('name')}': pass --resume to continue it, "
                "or choose another --out"
            )
        if old.get("digest") != meta["digest"] or old.get("chunk") != chunk:
            raise ScenarioError(
                f"{out} holds a different sweep (its file, base scenario or chunking changed): "
                "cannot resume it; choose another --out"
            )
        return
    (out / "chunks").mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(".sweep.json.part")
    tmp.write_text(json.dumps(meta, indent=2))
    tmp.replace(path)


def _chunk_path(out: Path, k: int) -> Path:
    return out / "chunks" / f"chunk-{k:06d}.nc"


def done_chunks(out: Path) -> set[int]:
    """The chunks already stored."""
    return {int(p.stem.split("-")[1]) for p in (out / "chunks").glob("chunk-*.nc")}


LAYOUT = 2
"""The chunk files' layout: 2 packs the metrics into one (run, metric) variable and the traces
into one (run, trace_var, trace_time) variable (a few variables a file instead of one per
metric and trace: a 50-run chunk writes in 60 ms instead of 340, and reads through h5py in
about 5 ms instead of 250); 1, the layout before, is still read."""


def chunk_dataset(chunk: dict[str, Any], spec: SweepSpec) -> xr.Dataset:
    """A chunk's arrays as a dataset with a ``run`` dimension, in the packed LAYOUT: status,
    ok, message, ``metric_value`` (run, metric) and ``trace`` (run, trace_var, trace_time)
    [float32]; the overrides as coordinates."""
    run = chunk["run"]
    names = list(chunk["metrics"])
    values = np.stack([chunk["metrics"][n] for n in names], axis=1) if names else np.zeros((len(run), 0))
    data: dict[str, Any] = {
        "status": ("run", np.array([_status_name(int(c)) for c in chunk["status"]], dtype=object)),
        "ok": ("run", np.array([int(c) >= 0 and SimStatus(int(c)).ok for c in chunk["status"]])),
        "message": ("run", np.array(chunk["message"], dtype=object)),
        "metric_value": (("run", "metric"), values.astype(float)),
    }
    coords: dict[str, Any] = {"run": ("run", run), "metric": ("metric", np.array(names, dtype=object))}
    for key, vals in chunk["overrides"].items():
        arr = np.array(vals)
        coords[key] = ("run", arr.astype(object) if arr.dtype.kind in "UO" else arr)
    if chunk["traces"]:
        tv = list(chunk["traces"])
        coords["trace_time"] = ("trace_time", chunk["trace_time"], {"units": "s"})
        coords["trace_var"] = ("trace_var", np.array(tv, dtype=object))
        data["trace"] = (
            ("run", "trace_var", "trace_time"),
            np.stack([chunk["traces"][v] for v in tv], axis=1),
        )
    attrs = {
        "sweep": spec.name,
        "base": spec.base,
        "layout": LAYOUT,
        "keys": json.dumps(list(chunk["overrides"])),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def write_chunk(out: Path, k: int, ds: xr.Dataset) -> None:
    """Store chunk ``k`` atomically (temporary name, then rename)."""
    path = _chunk_path(out, k)
    tmp = path.with_name(f".{path.name}.part")
    ds.to_netcdf(tmp, engine="h5netcdf")
    os.replace(tmp, path)


def _read_packed(path: Path) -> dict[str, Any] | None:
    """A chunk file of the packed LAYOUT read straight through h5py (no per-variable decoding
    machinery: a few ms a file), as plain arrays; None for a file of another layout."""
    import h5py

    def arr(d: h5py.Dataset) -> np.ndarray:
        if h5py.check_string_dtype(d.dtype) is not None:
            return np.array(d.asstr()[()], dtype=object)
        a = d[()]
        return a.astype(bool) if d.attrs.get("dtype") in ("bool", b"bool") else a

    with h5py.File(path, "r") as f:
        if int(np.ravel(f.attrs.get("layout", 1))[0]) != LAYOUT:
            return None
        keys = json.loads(f.attrs["keys"])
        out = {name: arr(f[name]) for name in ("run", "status", "ok", "message", "metric_value", "metric")}
        out["overrides"] = {k: arr(f[k]) for k in keys}
        if "trace" in f:
            out.update(trace=arr(f["trace"]), trace_var=arr(f["trace_var"]), trace_time=arr(f["trace_time"]))
    return out


def _read_layout1(path: Path, keys: list[str]) -> dict[str, Any]:
    """A chunk file of the first layout (one variable per metric and trace) as plain arrays."""
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        ds = ds.load()
    fixed = {"status", "ok", "message"}
    metrics = [n for n in ds.data_vars if n not in fixed and not n.startswith("trace_")]
    traces = [n[len("trace_") :] for n in ds.data_vars if n.startswith("trace_")]
    out: dict[str, Any] = {n: ds[n].values for n in ("run", "status", "ok", "message")}
    out["metric"] = np.array(metrics, dtype=object)
    out["metric_value"] = (
        np.stack([ds[n].values for n in metrics], axis=1) if metrics else np.zeros((ds.sizes["run"], 0))
    )
    out["overrides"] = {k: ds[k].values for k in keys}
    if traces:
        out["trace_var"] = np.array(traces, dtype=object)
        out["trace"] = np.stack([ds[f"trace_{v}"].values for v in traces], axis=1)
        out["trace_time"] = ds["trace_time"].values
    return out


def _gather(
    parts: list[dict[str, Any]],
    names_key: str,
    values_key: str,
    tail: tuple[int, ...],
    dtype: type,
    sort: bool = False,
) -> tuple[list[str], np.ndarray]:
    """The union of the parts' packed columns (their names under ``names_key``, values (run,
    name, *tail) under ``values_key``; names in first-seen order, or sorted), runs in the parts'
    order; NaN where a part lacks one."""
    names = list(dict.fromkeys(n for p in parts for n in p.get(names_key, np.zeros(0)).tolist()))
    if sort:
        names.sort()
    rows = sum(p["run"].size for p in parts)
    block = np.full((rows, len(names), *tail), np.nan, dtype=dtype)
    row = 0
    for p in parts:
        n = p["run"].size
        for j, name in enumerate(p.get(names_key, np.zeros(0)).tolist()):
            block[row : row + n, names.index(name)] = p[values_key][:, j]
        row += n
    return names, block


def load_sweep(out: str | Path) -> xr.Dataset:
    """The stored runs of a sweep as one dataset (``run`` dimension; the overrides as
    coordinates; status, ok, message and every metric as variables; ``trace_*`` (run,
    trace_time) [float32] when kept), sorted by run."""
    out = Path(out)
    if not (out / "sweep.json").exists():
        raise ScenarioError(f"{out}: not a sweep store (no sweep.json)")
    meta = json.loads((out / "sweep.json").read_text())
    keys = SweepSpec.model_validate(meta["spec"]).keys
    parts = []
    for path in sorted((out / "chunks").glob("chunk-*.nc")):
        parts.append(_read_packed(path) or _read_layout1(path, keys))
    if not parts:
        raise ScenarioError(f"{out}: the sweep has no finished chunks yet")
    runs = np.concatenate([p["run"] for p in parts])
    order = np.argsort(runs, kind="stable")
    data: dict[str, Any] = {
        n: ("run", np.concatenate([p[n] for p in parts])[order]) for n in ("status", "ok", "message")
    }
    names, metric = _gather(parts, "metric", "metric_value", (), np.float64, sort=True)
    metric = metric[order]
    for j, name in enumerate(names):  # a metric some runs lack (e.g. swing without a load): NaN there
        data[name] = ("run", metric[:, j], {"units": UNITS.get(name, "")})
    coords: dict[str, Any] = {"run": ("run", runs[order])}
    for k in keys:
        coords[k] = ("run", np.concatenate([p["overrides"][k] for p in parts])[order])
    traced = [p for p in parts if "trace" in p]
    if traced:
        tt = traced[0]["trace_time"]
        coords["trace_time"] = ("trace_time", tt, {"units": "s"})
        tvars, block = _gather(parts, "trace_var", "trace", (tt.size,), np.float32)
        block = block[order]
        for j, v in enumerate(tvars):
            data[f"trace_{v}"] = (("run", "trace_time"), block[:, j], {"units": RESULT_UNITS.get(v, "")})
    ds = xr.Dataset(data, coords=coords, attrs={"sweep": meta["name"], "base": meta["spec"]["base"]})
    ds.attrs.update(n_runs=meta["n_runs"], complete=int(ds.sizes["run"] == meta["n_runs"]))
    return ds
