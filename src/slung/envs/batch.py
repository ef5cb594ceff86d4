"""Rows of environments over the batch kernel: reset draws, one action for all, episode ends.

:class:`EnvBatch` knows nothing of Gymnasium: it holds the kernel's arrays for ``n``
environments, draws each episode (start, goal, load, cable, wind, a rotor failure) from a
``numpy.random.Generator``, and steps every row by one action. The single and the vector
environment both fly through it, so row j of a vector env seeded ``s`` is the single env
seeded ``s + j``, step for step.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from slung.control.flc import NS_FLC, flc_parameters
from slung.envs.config import EnvConfig
from slung.envs.kernel import (
    ACTION_MODES,
    G_ARENA,
    G_DT,
    G_IXX,
    G_IYY,
    G_IZZ,
    G_KW,
    G_MODE,
    G_NSUB,
    G_PEN,
    G_RATE_RP,
    G_RATE_Y,
    G_RES_A,
    G_RES_YAW,
    G_W0,
    NG,
    NOBS,
    NSCR,
    SCRATCH,
    observe_envs,
    step_env,
    step_envs,
)
from slung.params import Params
from slung.plant import layout as ix
from slung.plant.actuators import actuator_arrays
from slung.plant.model import params_array
from slung.scenarios.schema import Limits
from slung.sensing.ekf import E_ON, X_XH, estimator_arrays
from slung.sensing.sensors import NMEAS, latency_steps, sensor_arrays
from slung.simulation.loop import LIM
from slung.simulation.step import LIM_ATT, LIM_BOUND, LIM_CABLE
from slung.wind import WindField

__all__ = ["OPTIONS", "EnvBatch", "observation_bounds"]

OPTIONS = ("load_mass", "cable_length", "wind", "rotor_failure", "failure_time", "goal")
"""Keys a reset's ``options`` may hold (see :meth:`EnvBatch.reset_row`)."""

_STATE_BOUND = 1e3  # a state entry beyond this has diverged


def observation_bounds(config: EnvConfig) -> np.ndarray:
    """The observation's finite bounds hi (the space is [-hi, hi]), in OBS_NAMES order."""
    arena = config.arena
    return np.array(
        [arena] * 3 + [30.0] * 3 + [math.pi / 2, math.pi / 2, math.pi] + [50.0] * 3
        + [math.pi / 2] * 2 + [50.0] * 2 + [1.0] * 4
    )  # fmt: skip


class EnvBatch:
    """``n`` environments of one configuration on the plant ``params`` (the FLC's nominal model;
    the draws change the plant, not the controller's belief). ``parallel``: rows in threads."""

    def __init__(self, config: EnvConfig, n: int, params: Params | None = None, parallel: bool = False):
        self.config = config
        self.params = params or Params()
        if not self.params.load_attached:
            raise ValueError("slung env: the plant must carry a load (load_attached = true)")
        self.n = n
        rnd = config.randomize
        L_max = rnd.cable_length[1] if rnd.cable_length is not None else self.params.L
        drop = config.goal_climb if config.task == "waypoint" else config.perturbation[0]
        lowest = config.altitude - drop
        if lowest + self.params.hook_offset[2] - L_max <= 0.0:
            raise ValueError(
                f"slung env: a {L_max:g} m cable leaves the load on the ground at {lowest:g} m "
                "(raise altitude or shorten the cable range)"
            )
        self._kernel = step_envs if parallel else step_env
        g = np.zeros(NG)
        g[G_MODE] = ACTION_MODES[config.action]
        g[G_NSUB] = config.substeps
        g[G_DT] = config.dt
        g[G_RES_A], g[G_RES_YAW] = config.residual_max
        g[G_RATE_RP], g[G_RATE_Y] = config.rate_max
        g[G_KW] = config.rate_gain
        g[G_IXX], g[G_IYY], g[G_IZZ] = self.params.Ixx, self.params.Iyy, self.params.Izz
        g[G_W0 : G_W0 + 4] = config.reward_weights
        g[G_PEN] = config.terminal_penalty
        g[G_ARENA] = config.arena
        self.g = g
        # the engine's ground rules with the scenario defaults: a touchdown of the vehicle
        # (LANDED, GROUNDED, CRASHED) or of the load (LOAD_SET_DOWN, LOAD_GROUND_STRIKE) ends it
        lim = np.array([float(getattr(Limits(), name)) for name in LIM])
        lim[LIM_ATT], lim[LIM_CABLE], lim[LIM_BOUND] = config.att_max, config.cable_max, _STATE_BOUND
        self.lim = lim
        self.hi = observation_bounds(config)
        self.c = flc_parameters(self.params, config.flc_gains, config.dt)
        self._p0 = params_array(self.params)
        self.max_steps = round(config.horizon * config.control_rate)
        self.x = np.zeros((n, ix.NX))
        self.p = np.tile(self._p0, (n, 1))
        self.cs = np.zeros((n, NS_FLC))
        self.fail_t = np.full((n, 4), np.inf)
        self.t = np.zeros(n)
        self.goal = np.zeros((n, 4))
        self.act = np.zeros((n, 4))
        self.skip = np.zeros(n, dtype=np.uint8)
        self.scr = np.zeros((n, NSCR))
        self._act, ast = actuator_arrays(config.actuators, self._p0, config.dt)
        self._ast0 = ast
        self.ast = np.tile(ast, (n, 1))
        self._still = WindField(None, 1.0, config.dt)  # a row's steady wind is in its plant array
        # sensors and the EKF (off: zero-width rows the kernel never reads)
        self.sp, ss = sensor_arrays(config.sensors, config.dt)
        lat = latency_steps(self.sp)
        self._lat = lat
        self.ep, xe = estimator_arrays(
            config.estimator, self._p0, np.zeros(ix.NX), ast, self.sp, lat, config.dt
        )
        self.ss = np.tile(ss, (n, 1))
        self.meas = np.zeros((n, NMEAS))
        self.xe = np.tile(xe, (n, 1))
        self.estimating = self.ep[E_ON] != 0.0
        self.obs = np.zeros((n, NOBS), dtype=np.float32)
        self.rew = np.zeros(n)
        self.status = np.full(n, -1, dtype=np.int64)
        self.steps = np.zeros(n, dtype=np.int64)
        self.failed_rotor = np.zeros(n, dtype=np.int64)
        self._rows = np.zeros(1, dtype=np.int64)

    # ---- episodes -------------------------------------------------------------------------
    def reset_row(self, i: int, rng: np.random.Generator, options: Mapping[str, Any] | None = None) -> None:
        """Start episode of row i: the task's start and goal, then the draws of
        ``config.randomize`` with ``options`` overriding them. Options: ``load_mass`` [kg],
        ``cable_length`` [m], ``failure_time`` [s] (a number, or a (low, high) pair to draw
        from); ``wind`` (a speed [m/s] from a drawn direction, a (low, high) speed range, or an
        (x, y, z) vector [m/s]); ``rotor_failure`` (true: a drawn rotor, 1..4: that one,
        false: none); ``goal`` (x, y, z) [m] for the waypoint task."""
        opts = dict(options or {})
        unknown = sorted(set(opts) - set(OPTIONS))
        if unknown:
            valid = ", ".join(OPTIONS)
            raise ValueError(f"slung env: unknown reset option {unknown[0]!r} (options: {valid})")
        cfg, rnd = self.config, self.config.randomize
        m_L = _value(rng, opts.get("load_mass", rnd.load_mass), "load_mass", self.params.m_L, True)
        L = _value(rng, opts.get("cable_length", rnd.cable_length), "cable_length", self.params.L, True)
        wind = _wind(rng, opts.get("wind", rnd.wind_speed))
        rotor = _rotor(rng, opts.get("rotor_failure", None), rnd.rotor_failure)
        t_fail = _value(rng, opts.get("failure_time", rnd.failure_time), "failure_time", 1.0, False)
        hz = self.params.hook_offset[2]
        alt = cfg.altitude
        if cfg.task == "waypoint" and "goal" in opts:
            goal = _vector(opts["goal"], "goal")
        elif cfg.task == "waypoint":
            d = rng.uniform(*cfg.goal_distance)
            heading = rng.uniform(-math.pi, math.pi)
            climb = rng.uniform(-1.0, 1.0) * cfg.goal_climb
            goal = np.array([d * math.cos(heading), d * math.sin(heading), alt + climb])
        else:
            if "goal" in opts:
                raise ValueError("slung env: option 'goal' is for the waypoint task (hover holds its start)")
            goal = np.array([0.0, 0.0, alt])
        for z, what in ((alt, "altitude"), (goal[2], "goal")):
            if z + hz - L <= 0.0:
                raise ValueError(f"slung env: {what} {z:g} m leaves the load on the ground (cable {L:g} m)")
        if np.linalg.norm(goal - [0.0, 0.0, alt]) >= cfg.arena:
            raise ValueError(f"slung env: goal is beyond the arena ({cfg.arena:g} m)")
        x = self.x[i]
        x[:] = 0.0
        x[ix.Z] = alt
        if cfg.task == "hover":
            off, vel, ang = cfg.perturbation
            x[ix.X : ix.Z + 1] += rng.uniform(-off, off, 3)
            x[ix.VX : ix.VZ + 1] = rng.uniform(-vel, vel, 3)
            x[ix.PHIL : ix.THETAL + 1] = rng.uniform(-ang, ang, 2)
        p = self.p[i]
        p[:] = self._p0
        p[ix.P_ML], p[ix.P_L] = m_L, L
        if wind is not None:
            p[ix.P_DISTURBED] = 1.0
            p[ix.P_DIST + ix.D_WV : ix.P_DIST + ix.D_WV + 3] = wind
            p[ix.P_DIST + ix.D_WL : ix.P_DIST + ix.D_WL + 3] = wind
        self.fail_t[i] = np.inf
        if rotor:
            self.fail_t[i, rotor - 1] = t_fail
        self.failed_rotor[i] = rotor
        self.goal[i, :3] = goal
        self.goal[i, 3] = 0.0
        self.cs[i] = 0.0
        self.ast[i] = self._ast0
        self.scr[i] = 0.0  # nothing of the last episode (held inputs, ground contact) carries over
        if self.estimating:  # fresh noise and a fresh initial error for every episode
            sens = cfg.sensors
            seeds = rng.integers(0, 2**31, 4)
            sens = sens.model_copy(update={
                name: getattr(sens, name).model_copy(update={"seed": int(sd)})
                for name, sd in zip(("imu", "position", "encoder"), seeds[:3], strict=True)
                if getattr(sens, name) is not None
            })  # fmt: skip
            _, self.ss[i] = sensor_arrays(sens, cfg.dt)
            est = cfg.estimator.model_copy(update={"seed": int(seeds[3])})
            _, self.xe[i] = estimator_arrays(est, self._p0, x, self._ast0, self.sp, self._lat, cfg.dt)
            self.scr[i, SCRATCH.fields["xh"].offset : SCRATCH.fields["xh"].stop] = self.xe[
                i, X_XH : X_XH + ix.NX
            ]
            self.scr[i, SCRATCH.fields["h_rot"].offset] = 0.0
            self.meas[i] = 0.0
        self.t[i] = 0.0
        self.steps[i] = 0
        self.status[i] = -1
        self._rows[0] = i
        seen = (
            self.scr[:, SCRATCH.fields["xh"].offset : SCRATCH.fields["xh"].stop]
            if self.estimating
            else self.x
        )
        observe_envs(
            np.ascontiguousarray(seen), self.goal, self.fail_t, self.t, self.hi, self._rows, self.obs
        )

    def episode(self, i: int) -> dict[str, Any]:
        """What row i's episode drew: load mass [kg], cable [m], wind [m/s], failed rotor (0: none)
        and its failure time [s], goal [m]."""
        p = self.p[i]
        rotor = int(self.failed_rotor[i])
        return {
            "load_mass": float(p[ix.P_ML]),
            "cable_length": float(p[ix.P_L]),
            "wind": p[ix.P_DIST + ix.D_WV : ix.P_DIST + ix.D_WV + 3].copy(),
            "rotor_failure": rotor,
            "failure_time": float(self.fail_t[i, rotor - 1]) if rotor else math.inf,
            "goal": self.goal[i, :3].copy(),
        }

    # ---- stepping -------------------------------------------------------------------------
    def set_actions(self, actions: np.ndarray) -> None:
        """Actions (n, 4) in [-1, 1], clipped there; a non-finite action is refused."""
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != self.act.shape:
            raise ValueError(f"slung env: actions of shape {self.act.shape} expected, got {a.shape}")
        if not np.isfinite(a).all():
            raise ValueError("slung env: the action is not finite (NaN or inf)")
        np.clip(a, -1.0, 1.0, out=self.act)

    def advance(self) -> None:
        """Every row not marked in ``skip`` flies one action; obs, rew, status updated."""
        self._kernel(self.g, self.lim, self.hi, self.c, self.x, self.p, self.cs, self.fail_t, self.t,
                     self.goal, self.act, self.skip, self.scr, self.obs, self.rew, self.status, self._act,
                     self.ast, self._still.params, self._still.table, self.sp, self.ss, self.meas, self.ep,
                     self.xe)  # fmt: skip
        self.steps += self.skip == 0


def _value(rng: np.random.Generator, v: Any, name: str, nominal: float, positive: bool) -> float:
    if v is None:
        return nominal
    if isinstance(v, bool) or not isinstance(v, int | float | tuple | list | np.ndarray):
        raise ValueError(f"slung env: {name} must be a number or a (low, high) pair")
    arr = np.asarray(v, dtype=float).ravel()
    if arr.size not in (1, 2) or not np.isfinite(arr).all():
        raise ValueError(f"slung env: {name} must be a finite number or a (low, high) pair")
    lo, hi = arr[0], arr[-1]
    if lo > hi or (positive and lo <= 0.0) or lo < 0.0:
        raise ValueError(f"slung env: {name} must be {'> 0' if positive else '>= 0'} (a range: low <= high)")
    return float(lo if lo == hi else rng.uniform(lo, hi))


def _vector(v: Any, name: str) -> np.ndarray:
    try:
        arr = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        arr = np.zeros(0)
    if arr.shape != (3,) or not np.isfinite(arr).all():
        raise ValueError(f"slung env: {name} must be three finite numbers (x, y, z) [m]")
    return arr


def _wind(rng: np.random.Generator, v: Any) -> np.ndarray | None:
    if v is None:
        return None
    if isinstance(v, list | tuple | np.ndarray) and len(v) == 3:
        return _vector(v, "wind")
    speed = _value(rng, v, "wind", 0.0, False)
    heading = rng.uniform(-math.pi, math.pi)
    return np.array([speed * math.cos(heading), speed * math.sin(heading), 0.0])


def _rotor(rng: np.random.Generator, v: Any, probability: float) -> int:
    if v is None:
        return int(rng.integers(1, 5)) if probability > 0.0 and rng.random() < probability else 0
    if isinstance(v, bool | np.bool_):
        return int(rng.integers(1, 5)) if v else 0
    if isinstance(v, int | np.integer) and 1 <= int(v) <= 4:
        return int(v)
    raise ValueError("slung env: rotor_failure must be true, false or a rotor number 1..4")
