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


def chunk_dataset(chunk: dict[str, Any], spec: SweepSpec) -> xr.Dataset:
    """A chunk's arrays as a dataset with a ``run`` dimension."""
    run = chunk["run"]
    data: dict[str, Any] = {
        "status": ("run", np.array([_status_name(int(c)) for c in chunk["status"]], dtype=object)),
        "ok": ("run", np.array([int(c) >= 0 and SimStatus(int(c)).ok for c in chunk["status"]])),
        "message": ("run", np.array(chunk["message"], dtype=object)),
    }
    for name, values in chunk["metrics"].items():
        data[name] = ("run", values, {"units": UNITS.get(name, "")})
    coords: dict[str, Any] = {"run": ("run", run)}
    for key, values in chunk["overrides"].items():
        arr = np.array(values)
        coords[key] = ("run", arr.astype(object) if arr.dtype.kind in "UO" else arr)
    if chunk["traces"]:
        coords["trace_time"] = ("trace_time", chunk["trace_time"], {"units": "s"})
        for v, arr in chunk["traces"].items():
            data[f"trace_{v}"] = (("run", "trace_time"), arr, {"units": RESULT_UNITS.get(v, "")})
    return xr.Dataset(data, coords=coords, attrs={"sweep": spec.name, "base": spec.base})


def write_chunk(out: Path, k: int, ds: xr.Dataset) -> None:
    """Store chunk ``k`` atomically (temporary name, then rename)."""
    path = _chunk_path(out, k)
    tmp = path.with_name(f".{path.name}.part")
    ds.to_netcdf(tmp, engine="h5netcdf")
    os.replace(tmp, path)


def load_sweep(out: str | Path) -> xr.Dataset:
    """The stored runs of a sweep as one dataset (``run`` dimension; the overrides as
    coordinates; status, ok, message and every metric as variables; ``trace_*`` when kept)."""
    out = Path(out)
    if not (out / "sweep.json").exists():
        raise ScenarioError(f"{out}: not a sweep store (no sweep.json)")
    parts = []
    for path in sorted((out / "chunks").glob("chunk-*.nc")):
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            parts.append(ds.load())
    if not parts:
        raise ScenarioError(f"{out}: the sweep has no finished chunks yet")
    names = set().union(*(p.data_vars for p in parts))
    for p in parts:  # a metric some runs lack (e.g. swing without a load): NaN there
        for n in names - set(p.data_vars):
            p[n] = ("run", np.full(p.sizes["run"], np.nan), {"units": UNITS.get(n, "")})
    meta = json.loads((out / "sweep.json").read_text())
    ds = xr.concat(parts, dim="run", data_vars="all", coords="different", compat="equals")
    ds = ds.sortby("run")
    ds.attrs.update(n_runs=meta["n_runs"], complete=int(ds.sizes["run"] == meta["n_runs"]))
    return ds
