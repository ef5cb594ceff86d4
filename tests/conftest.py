"""Shared helpers for the physics tests."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from slung import Params
from slung.simulation.loop import general_only

DATA = Path(__file__).parent / "data"

general_only()  # each test process flies every kind of run: one loop, not a variant first


@pytest.fixture(scope="session")
def plant_vectors() -> dict:
    return json.loads((DATA / "plant_vectors.json").read_text())


def random_state(rng: np.random.Generator, scale: float = 1.0) -> np.ndarray:
    """A random state away from singularities (|theta|, |thetaL| < 0.6 rad)."""
    x = rng.uniform(-1.0, 1.0, 16) * scale
    x[2] = abs(x[2]) + 5.0
    x[3:8] = rng.uniform(-0.6, 0.6, 5)
    return x


def variant(name: str, **changes):
    """A bundled scenario with some tables changed: a table given with a ``kind`` replaces the
    scenario's, any other table is merged key by key, plain fields are replaced."""
    from slung.scenarios.schema import Scenario, load

    data = load(name).model_dump()
    for key, value in changes.items():
        if isinstance(value, dict) and isinstance(data.get(key), dict) and "kind" not in value:
            data[key] = {**data[key], **value}
        else:
            data[key] = value
    return Scenario.from_dict(data)


def no_drag(**kw) -> Params:
    return Params(k_t=0.0, k_r=0.0, load_drag=False, **kw)


def transport_targets_missed(m: dict, none: dict) -> list[str]:
    """The issue's transport targets that a run misses (an empty list: all met)."""
    miss = []
    if not m["excess_swing_rms"] <= 0.5 * none["excess_swing_rms"]:
        miss.append("excess")
    if not m["swing_peak_ratio"] <= 1.3:
        miss.append("peak ratio")
    if not m["swing_peak"] <= none["swing_peak"]:
        miss.append("absolute peak")
    if not m["settle_time_0p5deg"] <= 3.0:
        miss.append("settle")
    if not m["after_stop_residual"] <= 0.3 * none["after_stop_residual"]:
        miss.append("after-stop")
    if not m["rms_error"] <= 0.15:
        miss.append("tracking")
    return miss
