"""Simulation results: an xarray.Dataset over ``time`` with named signals, saved as netCDF.

xarray is imported when a result's dataset is first used: a run read through its status,
metrics and signals (``result["x"]``) never imports it (xarray, pandas and, through xarray's
duck-array probe, dask: about 1.7 s of a second process's start under a profiler on the 2-core
AMD machine; docs/engine.md gives the start-up measured without one).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from slung.params import Params
from slung.status import SimStatus

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["UNITS", "Result", "load_result"]

UNITS = {
    "x": "m", "y": "m", "z": "m", "phi": "rad", "theta": "rad", "psi": "rad",
    "phiL": "rad", "thetaL": "rad", "vx": "m/s", "vy": "m/s", "vz": "m/s",
    "p": "rad/s", "q": "rad/s", "r": "rad/s", "dphiL": "rad/s", "dthetaL": "rad/s",
    "u": "N", "tau_p": "N m", "tau_q": "N m", "tau_r": "N m",
    "T1": "N", "T2": "N", "T3": "N", "T4": "N", "Fx": "N", "Fy": "N", "Fz": "N",
    "phiL_H": "rad", "thetaL_H": "rad", "dphiL_H": "rad/s", "dthetaL_H": "rad/s",
    "x_ref": "m", "y_ref": "m", "z_ref": "m", "psi_ref": "rad",
    "vx_ref": "m/s", "vy_ref": "m/s", "vz_ref": "m/s", "dpsi_ref": "rad/s",
    "ax_ref": "m/s^2", "ay_ref": "m/s^2", "az_ref": "m/s^2", "ddpsi_ref": "rad/s^2",
    "x_cor": "m", "y_cor": "m",
    "wind_x": "m/s", "wind_y": "m/s", "wind_z": "m/s", "wind_L_x": "m/s", "wind_L_y": "m/s",
    "wind_L_z": "m/s",
    "xL": "m", "yL": "m", "zL": "m", "xL_plan": "m", "yL_plan": "m", "zL_plan": "m",
    "vxL_plan": "m/s", "vyL_plan": "m/s", "vzL_plan": "m/s",
    "axL_plan": "m/s^2", "ayL_plan": "m/s^2", "azL_plan": "m/s^2",
    "tension": "N", "cable_state": "-",
    "omega1": "rad/s", "omega2": "rad/s", "omega3": "rad/s", "omega4": "rad/s",
}  # fmt: skip
"""Units of the logged plant, reference and anti-swing signals; a controller's own signals
carry theirs (``signals``)."""


class Result:
    """One run: ``dataset`` (xarray), ``status`` (:class:`SimStatus`) and the parameters used."""

    def __init__(self, dataset: xr.Dataset) -> None:
        self._dataset: xr.Dataset | None = dataset
        self._parts: tuple[np.ndarray, dict[str, np.ndarray], dict[str, str], dict[str, str]] | None = None

    @classmethod
    def from_columns(
        cls,
        time: np.ndarray,
        columns: Mapping[str, np.ndarray],
        units: Mapping[str, str],
        attrs: Mapping[str, str],
    ) -> Result:
        """A result whose dataset (``time`` [s], one variable per column with its unit from
        ``units``, the string ``attrs``) is built on first use of :attr:`dataset`."""
        r = cls.__new__(cls)
        r._dataset = None
        r._parts = (time, dict(columns), dict(units), dict(attrs))
        return r

    @property
    def dataset(self) -> xr.Dataset:
        """The run as an xarray.Dataset over ``time``; built once, on first use."""
        if self._dataset is None:
            import xarray as xr

            t, columns, units, attrs = self._parts
            self._dataset = xr.Dataset(
                {k: ("time", v, {"units": units.get(k, "")}) for k, v in columns.items()},
                coords={"time": ("time", t, {"units": "s"})},
                attrs=attrs,
            )
            self._parts = None
        return self._dataset

    @property
    def _attrs(self) -> Mapping[str, str]:
        return self._dataset.attrs if self._dataset is not None else self._parts[3]

    @property
    def status(self) -> SimStatus:
        return SimStatus[self._attrs["status"]]

    @property
    def message(self) -> str:
        return str(self._attrs["status_message"])

    @property
    def params(self) -> Params:
        return Params(**json.loads(self._attrs["params"]))

    @property
    def scenario(self) -> dict[str, Any]:
        return json.loads(self._attrs["scenario"])

    def __getitem__(self, name: str) -> np.ndarray:
        if self._dataset is None:
            t, columns, _, _ = self._parts
            if name == "time":
                return t
            if name in columns:
                return columns[name]
        return self.dataset[name].values

    @property
    def time(self) -> np.ndarray:
        return self["time"]

    def metrics(self) -> dict[str, float]:
        """Figures of merit (see :mod:`slung.simulation.metrics`): errors [m], angles [rad], times [s]."""
        return json.loads(self._attrs["metrics"])

    @property
    def dwells(self) -> list[tuple[float, float]]:
        """The reference's hover windows (start, end) [s]."""
        return [tuple(d) for d in json.loads(self._attrs.get("dwells", "[]"))]

    def save(self, path: str | Path) -> Path:
        """Write netCDF4 (h5netcdf) to ``path``; written to a temporary file, then renamed."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".part")
        encoding = {name: {"zlib": True, "complevel": 4} for name in self.dataset.data_vars}
        self.dataset.to_netcdf(tmp, engine="h5netcdf", encoding=encoding)
        tmp.replace(path)
        return path

    def to_csv(self, path: str | Path) -> Path:
        """Write every logged variable as CSV: one row per sample, ``time`` first; the header
        names each column with its unit, ``x [m]``; a ``# `` comment line above it gives the
        scenario, status and slung version. Written to a temporary file, then renamed."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        ds = self.dataset
        names = [n for n in ds.data_vars if ds[n].dims == ("time",)]
        cols = [ds["time"].values] + [ds[n].values for n in names]
        head = ["time [s]"] + [f"{n} [{ds[n].attrs.get('units', '')}]".replace(" []", "") for n in names]
        name = self.scenario.get("name", "")
        meta = f"# slung {ds.attrs.get('slung_version', '')}, scenario {name}, status {self.status.name}"
        tmp = path.with_name(path.name + ".part")
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(meta + "\n" + ",".join(head) + "\n")
            np.savetxt(f, np.column_stack(cols), delimiter=",", fmt="%.10g")
        tmp.replace(path)
        return path

    def __repr__(self) -> str:
        return f"Result(status={self.status.name}, t_end={self.time[-1]:.3f} s, n={self.time.size})"


def load_result(path: str | Path) -> Result:
    """Read a result saved with :meth:`Result.save`."""
    import xarray as xr

    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no result file {path}")
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return Result(ds.load())
