"""The sweep file (TOML, validated, unknown keys rejected) and its expansion into runs.

Run ``i`` of a sweep is grid point ``i // runs``, draw ``j = i % runs``; its random values come
from ``numpy.random.default_rng([seed, j])``: every grid point flies the same draws (common
random numbers, so settings compare pair by pair), and any run can be rebuilt alone
(:func:`scenario_of`) and gives the numbers ``slung.simulate`` gives for that scenario.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from slung.params import format_validation_error
from slung.scenarios.schema import (
    Scenario,
    ScenarioError,
    bundled,
    did_you_mean,
    load,
    read_bundled,
    read_toml,
)

__all__ = [
    "Distribution",
    "SweepSpec",
    "bundled_sweeps",
    "load_sweep_spec",
    "scenario_of",
    "setting_label",
    "validate_runs",
]

_STRICT = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class Distribution(BaseModel):
    """One random parameter: exactly one of uniform = [lo, hi], normal = [mean, std],
    integers = [lo, hi] (inclusive) or choice = [a, b, ...]."""

    model_config = _STRICT
    uniform: tuple[float, float] | None = None
    normal: tuple[float, float] | None = None
    integers: tuple[int, int] | None = None
    choice: list[Any] | None = None

    @model_validator(mode="after")
    def _one(self) -> Distribution:
        given = [k for k in ("uniform", "normal", "integers", "choice") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of uniform, normal, integers, choice")
        if self.uniform is not None and not self.uniform[0] <= self.uniform[1]:
            raise ValueError(f"uniform = {list(self.uniform)}: needs lo <= hi")
        if self.normal is not None and not self.normal[1] >= 0.0:
            raise ValueError(f"normal = {list(self.normal)}: needs std >= 0")
        if self.integers is not None and not self.integers[0] <= self.integers[1]:
            raise ValueError(f"integers = {list(self.integers)}: needs lo <= hi")
        if self.choice is not None and not self.choice:
            raise ValueError("choice: give at least one value")
        return self

    def draw(self, rng: np.random.Generator) -> Any:
        if self.uniform is not None:
            return float(rng.uniform(*self.uniform))
        if self.normal is not None:
            return float(rng.normal(*self.normal))
        if self.integers is not None:
            return int(rng.integers(self.integers[0], self.integers[1], endpoint=True))
        return self.choice[int(rng.integers(len(self.choice)))]  # type: ignore[index]


class Vary(BaseModel):
    model_config = _STRICT
    random: dict[str, Distribution] = Field(default_factory=dict, description="random draws per run")
    grid: dict[str, list[Any]] = Field(default_factory=dict, description="every combination")

    @field_validator("grid")
    @classmethod
    def _non_empty(cls, v: dict[str, list[Any]]) -> dict[str, list[Any]]:
        for key, values in v.items():
            if not values:
                raise ValueError(f"{key}: give at least one value")
        return v


class Output(BaseModel):
    model_config = _STRICT
    trace_rate: float = Field(0.0, ge=0, le=1000, description="Hz of the decimated traces kept; 0: none")
    chunk: int | None = Field(None, ge=1, description="runs per chunk (default: from the run length)")
    metrics: list[str] = Field(
        default_factory=lambda: ["rms_error", "swing_rms", "excess_swing_rms", "after_stop_residual"],
        description="metrics the figures show",
    )


class SweepSpec(BaseModel):
    """A Monte Carlo / grid study over a base scenario (docs/sweeps.md)."""

    model_config = _STRICT
    base: str = Field(..., description="bundled scenario name or a scenario TOML file")
    runs: int = Field(1, ge=1, le=1_000_000, description="random draws per grid point")
    seed: int = Field(0, ge=0, description="sweep seed: draw j draws from default_rng([seed, j])")
    set: dict[str, Any] = Field(default_factory=dict, description="fixed overrides, dotted keys")
    vary: Vary = Field(default_factory=Vary)
    output: Output = Field(default_factory=Output)
    name: str = Field("sweep", description="the sweep's name (the file's stem)")
    source_dir: str = Field(".", description="folder a relative base path is read from")

    @model_validator(mode="after")
    def _disjoint(self) -> SweepSpec:
        keys = [*self.set, *self.vary.random, *self.vary.grid]
        twice = sorted({k for k in keys if keys.count(k) > 1})
        if twice:
            raise ValueError(f"{', '.join(twice)}: set, vary.random and vary.grid must not share keys")
        return self

    @property
    def grid_points(self) -> list[dict[str, Any]]:
        keys = list(self.vary.grid)
        return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*self.vary.grid.values())]

    @property
    def n_runs(self) -> int:
        return math.prod(len(v) for v in self.vary.grid.values()) * self.runs

    @property
    def keys(self) -> list[str]:
        """The varied keys: grid first, then random (the dataset's coordinates)."""
        return [*self.vary.grid, *self.vary.random]

    def digest(self) -> str:
        """A hash of everything that decides the runs' numbers (resume checks it)."""
        data = self.model_dump(exclude={"output", "source_dir"})
        data["chunk"] = self.output.chunk
        data["trace_rate"] = self.output.trace_rate
        data["base_scenario"] = self.base_data()
        return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]

    def base_data(self) -> dict[str, Any]:
        from slung.coop import is_cooperative, load_coop

        path = Path(self.source_dir) / self.base
        where = path if path.suffix == ".toml" else self.base
        if is_cooperative(where):  # a cooperative base: per-vehicle keys such as vehicles.1.params.m
            return load_coop(where).model_dump(mode="json")
        return load(where).model_dump(mode="json")

    def longest(self, base: dict[str, Any]) -> tuple[float, float]:
        """(the longest duration of any grid point, its step) [s], for chunk sizes and traces."""
        scs = [scenario_of(self, g * self.runs, base) for g in range(len(self.grid_points))]
        return max(s.duration for s in scs), min(s.dt for s in scs)

    def overrides(self, i: int) -> dict[str, Any]:
        """The varied values of run ``i`` (grid, then random)."""
        if not 0 <= i < self.n_runs:
            raise ScenarioError(f"run {i}: the sweep has runs 0..{self.n_runs - 1}")
        point = self.grid_points[i // self.runs]
        rng = np.random.default_rng([self.seed, i % self.runs])  # the same draws at every grid point
        return {**point, **{k: d.draw(rng) for k, d in self.vary.random.items()}}


def _put(data: dict[str, Any], key: str, value: Any) -> None:
    """Set a dotted key; a number indexes a list (``vehicles.1.params.m``)."""
    parts = key.split(".")
    node: Any = data
    for j, part in enumerate(parts):
        last = j == len(parts) - 1
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise ScenarioError(f"{key}: {'.'.join(parts[:j])} has entries 0..{len(node) - 1}")
            if last:
                node[int(part)] = value
                return
            node = node[int(part)]
            continue
        if not isinstance(node, dict):
            raise ScenarioError(f"{key}: {'.'.join(parts[:j])} is not a table")
        if last:
            node[part] = value
            return
        if node.get(part) is None:
            node[part] = {}
        node = node[part]


def scenario_of(spec: SweepSpec, i: int, base: dict[str, Any] | None = None) -> Scenario:
    """The scenario of run ``i`` (validated; ``base`` the base scenario's dump, to reuse); a
    ``CoopScenario`` when the base is a cooperative one."""
    data = copy.deepcopy(base if base is not None else spec.base_data())
    values = {**spec.set, **spec.overrides(i)}
    for key, value in values.items():
        _put(data, key, value)
    data["name"] = f"{spec.name}-{i}"
    try:
        if "vehicles" in data:
            from slung.coop import CoopScenario

            return CoopScenario.model_validate(data)  # type: ignore[return-value]
        return Scenario.model_validate(data)
    except ValidationError as exc:
        shown = ", ".join(f"{k} = {v!r}" for k, v in values.items())
        raise ScenarioError(f"{spec.name} run {i} ({shown}): {format_validation_error(exc)}") from None


def bundled_sweeps() -> list[str]:
    """Names of the sweeps shipped with the package (``scenarios/sweeps/*.toml``)."""
    return bundled("sweeps")


def setting_label(value: object) -> str:
    """A short label of a grid value (a coordinate of the sweep's dataset) for tables and
    figures: a table ``{"enabled": true, "method": "zvd"}`` (stored as its JSON text) reads
    ``zvd``, ``{"enabled": false}`` reads ``off``, other keys ``key=value``."""
    if isinstance(value, str) and value[:1] in "{[":
        try:
            value = json.loads(value)
        except json.JSONDecodeError:
            return value
    if isinstance(value, dict):
        if value.get("enabled") is False:
            return "off"
        rest = {k: v for k, v in value.items() if k != "enabled"}
        method = rest.pop("method", None)
        parts = [str(method)] if method is not None else []
        parts += [f"{k}={setting_label(v)}" for k, v in rest.items()]
        return ", ".join(parts) or "on"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(setting_label(v) for v in value) + "]"
    return str(value)


def load_sweep_spec(path: str | Path) -> SweepSpec:
    """Read and validate a sweep file (or a bundled sweep by name); every run's scenario is
    validated too (a bad key or value names itself before anything runs)."""
    if str(path) in bundled_sweeps():
        return _validated(read_bundled(str(path), "sweeps"), f"bundled sweep {path}")
    if not Path(path).exists() and Path(path).suffix != ".toml":
        names = bundled_sweeps()
        raise ScenarioError(f"no sweep file {path} and no bundled sweep of that name"
                            f"{did_you_mean(str(path), names)} (bundled: {', '.join(names)})")  # fmt: skip
    path = Path(path)
    data = read_toml(path, "sweep")
    data.setdefault("name", path.stem)
    data.setdefault("source_dir", str(path.parent.resolve()))
    return _validated(data, str(path))


def _validated(data: dict[str, Any], source: str) -> SweepSpec:
    try:
        spec = SweepSpec.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(f"{source}: " + format_validation_error(exc)) from None
    try:
        validate_runs(spec)
    except ScenarioError as exc:
        raise ScenarioError(f"{source}: {exc}") from None
    return spec


def validate_runs(spec: SweepSpec) -> None:
    """Validate every run's scenario and initial state (about 1 ms each)."""
    from slung.simulation.run import check_initial, initial_state

    try:
        base = spec.base_data()
    except ScenarioError as exc:
        raise ScenarioError(f"base = {spec.base!r}: {exc}") from None
    for i in range(spec.n_runs):
        sc = scenario_of(spec, i, base)
        if "vehicles" in base:  # a cooperative run: its model checks the start
            continue
        try:
            check_initial(initial_state(sc), sc)
        except ScenarioError as exc:
            shown = ", ".join(f"{k} = {v!r}" for k, v in {**spec.set, **spec.overrides(i)}.items())
            raise ScenarioError(f"{spec.name} run {i} ({shown}): {exc}") from None
