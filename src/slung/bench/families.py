"""The bench's task families: each draws one scenario per seed, always the same one.

A family's seed ``s`` draws from ``numpy.random.default_rng([SUITE_SEED, crc32(name), s])``, so
a task is fixed by (suite version, family, seed) and two entrants fly exactly the same tasks.
Seeds 0-99 are for tuning, seeds from 1000 on for reporting (``slung.bench.run`` enforces it).

Every scenario family starts airborne with the load hanging still, flies with load drag on (a
drawn drag area), stops for at least 5 s after each move (so the after-stop metrics exist) and
ends with a 12 s hover. A move of ``D`` metres lasts ``max(k T_L, sqrt(5.77 D / a_max))``:
``k`` swing periods ``T_L = 2 pi sqrt(L / g)`` (k drawn 1-6), but never faster than a
minimum-jerk leg with peak acceleration ``a_max = 3 m/s^2`` (about 17 deg of tilt): a task the
vehicle cannot fly tests nothing.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["A_MAX", "FAMILIES", "SUITE_SEED", "SUITE_VERSION", "Family", "family_names", "task_rng"]

SUITE_VERSION = "1"
"""Bumped whenever a family draws differently (scores of different versions do not compare)."""
SUITE_SEED = 20261217
"""The suite's own seed, first entry of every task's seed sequence."""
A_MAX = 3.0
"""Peak reference acceleration a drawn move may ask for [m/s^2]."""
MIN_JERK_PEAK = 10.0 / math.sqrt(3.0)
"""Peak acceleration of a minimum-jerk move of 1 m in 1 s [m/s^2]."""
G = 9.81


@dataclass(frozen=True)
class Family:
    """A task family: ``draw(rng)`` returns one scenario's data (a dict the scenario schema
    validates); ``env`` families are Gymnasium episodes instead (``draw`` gives the env's
    config and reset options)."""

    name: str
    description: str
    draw: Callable[[np.random.Generator], dict[str, Any]]
    env: bool = False
    coop: bool = False
    """A cooperative-transport scenario (``slung.coop``), entered only by the cooperative entrants."""


def task_rng(family: str, seed: int) -> np.random.Generator:
    """The generator of task ``seed`` of ``family`` (the same on every machine)."""
    return np.random.default_rng([SUITE_SEED, zlib.crc32(family.encode()), seed])


def _load(rng: np.random.Generator, heavy: bool | None = None) -> dict[str, Any]:
    """A load: light (0.2-0.6 kg) or heavy (0.6-1.5 kg), cable 0.5-4 m, drag area 0.02-0.3 m^2."""
    heavy = bool(rng.integers(2)) if heavy is None else heavy
    m_L = float(rng.uniform(0.6, 1.5) if heavy else rng.uniform(0.2, 0.6))
    return {
        "m_L": m_L,
        "L": float(rng.uniform(0.5, 4.0)),
        "S_L": float(rng.uniform(0.02, 0.3)),
        "load_drag": True,
    }


def _duration(rng: np.random.Generator, distance: float, L: float) -> float:
    """A move's duration: k swing periods (k in 1-6), never above A_MAX peak acceleration."""
    periods = float(rng.uniform(1.0, 6.0)) * 2.0 * math.pi * math.sqrt(L / G)
    return round(max(periods, math.sqrt(MIN_JERK_PEAK * distance / A_MAX), 1.0), 3)


def _route(
    params: dict[str, Any],
    start: list[float],
    moves: list[list[float]],
    durations: list[float],
    dwells: list[float],
    **extra: Any,
) -> dict[str, Any]:
    """A route scenario from ``start`` through ``moves``, ending with a 12 s hover."""
    dwells = [*dwells[:-1], max(dwells[-1], 12.0)]
    total = 1.0 + sum(durations) + sum(dwells)
    return {
        "duration": round(total, 3),
        "log_period": 0.02,
        "params": params,
        "initial": {"position": start},
        "trajectory": {
            "kind": "route",
            "start": start,
            "t_start": 1.0,
            "waypoints": moves,
            "leg_durations": durations,
            "dwells": dwells,
        },
        "controller": {"kind": "flc"},
        **extra,
    }


def _altitude(rng: np.random.Generator, L: float) -> float:
    """A start altitude that leaves the load 1.5-3 m above the ground."""
    return round(L + 0.1 + float(rng.uniform(1.5, 3.0)), 3)


def _transport(rng: np.random.Generator, legs: int | None = None, **extra: Any) -> dict[str, Any]:
    params = _load(rng)
    alt = _altitude(rng, params["L"])
    here = [0.0, 0.0, alt]
    moves, durations, dwells = [], [], []
    for _ in range(int(rng.integers(1, 4)) if legs is None else legs):
        d, heading = float(rng.uniform(3.0, 20.0)), float(rng.uniform(-math.pi, math.pi))
        dz = float(rng.uniform(-1.0, 1.0))
        nxt = [here[0] + d * math.cos(heading), here[1] + d * math.sin(heading), max(here[2] + dz, alt - 0.5)]
        moves.append([round(v, 3) for v in nxt])
        durations.append(_duration(rng, math.dist(here, nxt), params["L"]))
        dwells.append(round(float(rng.uniform(5.0, 10.0)), 3))
        here = nxt
    return _route(params, [0.0, 0.0, alt], moves, durations, dwells, **extra)


def transport(rng: np.random.Generator) -> dict[str, Any]:
    return _transport(rng)


def climb(rng: np.random.Generator) -> dict[str, Any]:
    params = _load(rng)
    low = _altitude(rng, params["L"])
    rise = float(rng.uniform(2.0, 8.0))
    up_first = bool(rng.integers(2))
    start = [0.0, 0.0, low if up_first else low + rise]
    other = [0.0, 0.0, low + rise if up_first else low]
    d1 = _duration(rng, rise, params["L"]) * 0.5
    d2 = _duration(rng, rise, params["L"]) * 0.5
    d1, d2 = (max(d, math.sqrt(MIN_JERK_PEAK * rise / A_MAX)) for d in (d1, d2))
    dw = [round(float(rng.uniform(5.0, 10.0)), 3) for _ in range(2)]
    return _route(params, start, [other, start], [round(d1, 3), round(d2, 3)], dw)


def yaw(rng: np.random.Generator) -> dict[str, Any]:
    """A transport leg flown at a drawn heading (yaw held at 30-180 deg from the start's 0)."""
    data = _transport(rng, legs=1)
    data["trajectory"]["psi"] = round(float(rng.choice([-1.0, 1.0]) * rng.uniform(math.pi / 6, math.pi)), 4)
    return data


def steady_wind(rng: np.random.Generator) -> dict[str, Any]:
    speed, heading = float(rng.uniform(1.0, 6.0)), float(rng.uniform(-math.pi, math.pi))
    wind = {"seed": 0, "steady": [speed * math.cos(heading), speed * math.sin(heading), 0.0], "ramp": 10.0}
    data = _transport(rng, legs=1, wind=wind)
    data["trajectory"]["t_start"] = 12.0  # the wind has risen before the move
    data["trajectory"]["dwells"][0] = max(data["trajectory"]["dwells"][0], 12.0)
    data["duration"] = round(data["duration"] + 11.0, 3)
    return data


def gust(rng: np.random.Generator) -> dict[str, Any]:
    data = _transport(rng, legs=1)
    traj = data["trajectory"]
    heading = float(rng.uniform(-math.pi, math.pi))
    amp = float(rng.uniform(2.0, 5.0))
    start = float(rng.uniform(1.0, 1.0 + traj["leg_durations"][0] + traj["dwells"][0] - 4.0))
    data["wind"] = {
        "seed": 0,
        "gust": [
            {
                "start": round(start, 3),
                "duration": round(float(rng.uniform(1.0, 4.0)), 3),
                "amplitude": [amp * math.cos(heading), amp * math.sin(heading), 0.0],
            }
        ],
    }
    return data


def turbulence(rng: np.random.Generator) -> dict[str, Any]:
    speed, heading = float(rng.uniform(0.0, 5.0)), float(rng.uniform(-math.pi, math.pi))
    wind = {
        "seed": int(rng.integers(0, 2**31)),
        "steady": [speed * math.cos(heading), speed * math.sin(heading), 0.0],
        "ramp": 10.0,
        "turbulence": {"model": "dryden", "severity": "moderate"},
    }
    data = _transport(rng, legs=int(rng.integers(1, 3)), wind=wind)
    data["params"]["S_L"] = round(min(data["params"]["S_L"], 0.15), 4)  # a package, not a sail
    return data


def uncertainty(rng: np.random.Generator) -> dict[str, Any]:
    """The plant differs from the controller's model: vehicle mass and inertia +-25 %, body
    drag x0.5-2, load mass +-40 %, cable +-20 % (the controller keeps the drawn nominal)."""
    data = _transport(rng, legs=int(rng.integers(1, 3)))
    p = data["params"]
    nominal = {"m_L": p["m_L"], "L": p["L"]}
    scale = lambda lo, hi: float(rng.uniform(lo, hi))  # noqa: E731
    p.update(
        m=2.0 * scale(0.75, 1.25),
        Ixx=1.25 * scale(0.75, 1.25),
        Iyy=1.25 * scale(0.75, 1.25),
        Izz=2.5 * scale(0.75, 1.25),
        k_t=0.95 * scale(0.5, 2.0),
        m_L=p["m_L"] * scale(0.6, 1.4),
        L=p["L"] * scale(0.8, 1.2),
    )
    data["controller"]["nominal"] = {"m": 2.0, "Ixx": 1.25, "Iyy": 1.25, "Izz": 2.5, "k_t": 0.95, **nominal}
    return data


def unmodelled_load(rng: np.random.Generator) -> dict[str, Any]:
    """A load the controller's model does not have (it believes it flies alone)."""
    data = _transport(rng, legs=int(rng.integers(1, 3)))
    data["controller"]["nominal"] = {"load_attached": False}
    return data


def rotor_failure(rng: np.random.Generator) -> dict[str, Any]:
    """Rotor 2 or 4 lost during a move with a light load; the rotor opposite it is reversible
    (2 N), as the thesis strategy needs (docs/fault.md)."""
    params = _load(rng, heavy=False)
    data = _transport(rng, legs=1)
    data["params"].update(params, reversible=[False, False, False, False], thrust_reverse_max=2.0)
    rotor = int(rng.choice([2, 4]))  # the thesis cases, which both fault strategies cover
    data["params"]["reversible"][(rotor + 1) % 4] = True  # the opposite rotor (1<->3, 2<->4)
    data["params"]["L"] = min(data["params"]["L"], data["trajectory"]["start"][2] - 1.6)
    traj = data["trajectory"]
    t_fail = float(rng.uniform(3.0, 1.0 + traj["leg_durations"][0]))
    data["events"] = {"rotor_failure": {"rotor": rotor, "time": round(t_fail, 3)}}
    data["controller"] = {"kind": "ftc", "detection_delay": 0.1}
    return data


def real(rng: np.random.Generator) -> dict[str, Any]:
    """Transport on real rotors (20-50 ms lag) and sensors (IMU with biases, GNSS-grade or
    motion-capture position, hook encoder or none), through the EKF."""
    data = _transport(rng, legs=int(rng.integers(1, 3)))
    bias = lambda s: [round(float(v), 5) for v in rng.uniform(-s, s, 3)]  # noqa: E731
    data["actuators"] = {"tau_motor": round(float(rng.uniform(0.02, 0.05)), 4)}
    sensors: dict[str, Any] = {
        "imu": {"gyro_bias": bias(0.005), "accel_bias": bias(0.05)},
        "position": {"kind": "mocap"},
    }
    if rng.uniform() < 0.75:
        sensors["encoder"] = {}
    data["sensors"] = sensors
    data["estimator"] = {"kind": "ekf"}
    return data


def pickup_setdown(rng: np.random.Generator) -> dict[str, Any]:
    """Pick the load up from the ground, carry it 3-20 m, set it down on a spot and land."""
    params = _load(rng)
    params["L"] = float(rng.uniform(0.8, 2.5))
    alt = round(params["L"] + float(rng.uniform(1.5, 3.0)), 3)
    d, heading = float(rng.uniform(3.0, 20.0)), float(rng.uniform(-math.pi, math.pi))
    goal = [round(d * math.cos(heading), 3), round(d * math.sin(heading), 3)]
    start = [0.0, 0.0, round(params["L"] * 0.5, 3)]
    climb_t = round(max(5.0, math.sqrt(MIN_JERK_PEAK * (alt - start[2]) / A_MAX)), 3)
    data = _route(
        params,
        start,
        [[0.0, 0.0, alt], [goal[0], goal[1], alt]],
        [climb_t, _duration(rng, d, params["L"])],
        [3.0, 5.0],
        cable={"model": "inextensible"},
    )
    traj = data["trajectory"]
    traj["pickup"] = {"climb_speed": 0.1, "lift": 0.5}
    traj["set_down"] = {
        "position": goal,
        "tolerance": 0.15,
        "then": "land",
        "aside": [round(0.8 * math.sqrt(0.6 * params["L"] - 0.21), 3), 0.0],
    }
    data["duration"] = round(data["duration"] + 30.0 + 2.0 * alt / 0.2, 3)  # lowering at 0.2 m/s, landing
    return data


COOP_A_MAX = 1.5
"""Peak reference acceleration of a cooperative move [m/s^2] (a formation turns slowly)."""
COOP_SPACING = 1.0
"""Least distance between neighbouring vehicles of a drawn formation at the start [m]."""


def cooperative(rng: np.random.Generator) -> dict[str, Any]:
    """2-4 vehicles carry one point payload (0.4-0.8 kg a vehicle) on 1-3 m cables spread
    20-40 deg (long enough to keep neighbours COOP_SPACING apart) through 1-2 moves of 3-12 m
    (docs/cooperative.md); each move 1-4 periods of the payload's pendulum on the cable's
    vertical drop, never above COOP_A_MAX."""
    n = int(rng.integers(2, 5))
    spread = float(rng.uniform(math.radians(20.0), math.radians(40.0)))
    # neighbours at least COOP_SPACING apart (their rotors need 0.7 m): 2 L sin(spread) sin(pi / n)
    shortest = COOP_SPACING / (2.0 * math.sin(spread) * math.sin(math.pi / n))
    length = float(rng.uniform(max(1.0, shortest), 3.0))
    drop = length * math.cos(spread)
    mass = n * float(rng.uniform(0.4, 0.8))
    alt = round(float(rng.uniform(1.5, 3.0)), 3)
    here = [0.0, 0.0, alt]
    moves, durations, dwells = [], [], []
    for _ in range(int(rng.integers(1, 3))):
        d, heading = float(rng.uniform(3.0, 12.0)), float(rng.uniform(-math.pi, math.pi))
        nxt = [here[0] + d * math.cos(heading), here[1] + d * math.sin(heading), alt]
        moves.append([round(v, 3) for v in nxt])
        periods = float(rng.uniform(1.0, 4.0)) * 2.0 * math.pi * math.sqrt(drop / G)
        durations.append(round(max(periods, math.sqrt(MIN_JERK_PEAK * d / COOP_A_MAX)), 3))
        dwells.append(round(float(rng.uniform(5.0, 10.0)), 3))
        here = nxt
    dwells[-1] = max(dwells[-1], 12.0)
    turn = float(rng.uniform(0.0, 2.0 * math.pi / n))
    return {
        "duration": round(1.0 + sum(durations) + sum(dwells), 3),
        "log_period": 0.02,
        "payload": {
            "kind": "point",
            "mass": round(mass, 4),
            "drag_area": round(float(rng.uniform(0.02, 0.15)), 4),
            "position": [0.0, 0.0, alt],
        },
        "trajectory": {
            "kind": "route",
            "start": [0.0, 0.0, alt],
            "t_start": 1.0,
            "waypoints": moves,
            "leg_durations": durations,
            "dwells": dwells,
        },
        "controller": {"kind": "cooperative"},
        "vehicles": [
            {
                "azimuth": round(turn + 2.0 * math.pi * i / n, 6),
                "spread": round(spread, 6),
                "cables": [{"length": round(length, 4)}],
            }
            for i in range(n)
        ],
    }


def hover_damp(rng: np.random.Generator) -> dict[str, Any]:
    """Gymnasium episode: hold the start with the vehicle released off it and the load swinging."""
    return {
        "config": {"task": "hover", "episode_time": 10.0},
        "options": {"load_mass": float(rng.uniform(0.2, 1.5)), "cable_length": float(rng.uniform(0.5, 3.0))},
        "seed": int(rng.integers(0, 2**31)),
    }


def waypoint(rng: np.random.Generator) -> dict[str, Any]:
    """Gymnasium episode: carry the load to a goal 2-6 m away."""
    return {
        "config": {"task": "waypoint", "episode_time": 15.0},
        "options": {"load_mass": float(rng.uniform(0.2, 1.5)), "cable_length": float(rng.uniform(0.5, 3.0))},
        "seed": int(rng.integers(0, 2**31)),
    }


FAMILIES: dict[str, Family] = {
    f.name: f
    for f in (
        Family(
            "transport", "1-3 moves of 3-20 m, each 1-6 swing periods; loads 0.2-1.5 kg on 0.5-4 m", transport
        ),
        Family("climb", "a climb and a descent of 2-8 m", climb),
        Family("yaw", "a transport move flown at a heading of 30-180 deg", yaw),
        Family("wind", "a transport move in a steady wind of 1-6 m/s from any direction", steady_wind),
        Family("gust", "a transport move hit by a 1 - cos gust of 2-5 m/s", gust),
        Family("turbulence", "moderate Dryden turbulence on a mean wind of 0-5 m/s", turbulence),
        Family(
            "uncertainty", "vehicle mass/inertia +-25 %, drag x0.5-2, load +-40 %, cable +-20 %", uncertainty
        ),
        Family("unmodelled-load", "a load the controller's model does not have", unmodelled_load),
        Family("rotor-failure", "a rotor lost during a transport move", rotor_failure),
        Family("real", "real rotors (20-50 ms lag) and sensors through the EKF", real),
        Family(
            "pickup-setdown",
            "pick up from the ground, carry 3-20 m, set down on a spot, land",
            pickup_setdown,
        ),
        Family(
            "cooperative",
            "2-4 vehicles carry one payload (0.4-0.8 kg a vehicle) 3-12 m, twice at most",
            cooperative,
            coop=True,
        ),
        Family(
            "hover-damp",
            "Gymnasium hover task: released off the point with the load swinging",
            hover_damp,
            env=True,
        ),
        Family(
            "waypoint", "Gymnasium waypoint task: carry the load to a goal 2-6 m away", waypoint, env=True
        ),
    )
}
"""Every family of the suite, by name."""


def family_names() -> list[str]:
    return list(FAMILIES)
