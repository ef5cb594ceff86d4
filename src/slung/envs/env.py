"""``slung/SlungLoad-v0``: one quadrotor with a slung load as a Gymnasium environment.

Observation (``OBS_NAMES``, float32, finite bounds): goal minus CG position, velocity, Euler
angles, body rates, inertial load angles and rates, failed-rotor flags. Action: four numbers in
[-1, 1], read by the action mode (``config.ACTIONS``). Reward per action ``exp(-c)``,
c = w0 |e| + w1 |theta_L| + w2 |dtheta_L| + w3 |a|^2, less ``terminal_penalty`` on termination.
``terminated``: crash, load on the ground, attitude or cable limit, divergence, out of the
arena; ``truncated``: the episode's time is up.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from pydantic import ValidationError

from slung.envs.batch import EnvBatch
from slung.envs.config import EnvConfig, config_error
from slung.envs.kernel import NOBS
from slung.params import Params
from slung.status import SimStatus

__all__ = ["SlungLoadEnv", "make_config"]


def make_config(config: EnvConfig | None, overrides: dict[str, Any]) -> EnvConfig:
    """An :class:`EnvConfig` from keyword overrides (one-line ValueError on a bad field)."""
    try:
        if config is None:
            return EnvConfig(**overrides)
        return EnvConfig(**{**config.model_dump(), **overrides}) if overrides else config
    except ValidationError as exc:
        raise config_error(exc) from None


class SlungLoadEnv(gym.Env):
    """One environment. ``gymnasium.make("slung/SlungLoad-v0", task=..., action=..., ...)``
    passes its keywords to :class:`~slung.envs.config.EnvConfig`; ``params`` is the plant
    (and the FLC's nominal model)."""

    metadata = {"render_modes": [], "render_fps": 50}  # noqa: RUF012 - Gymnasium's convention

    def __init__(self, config: EnvConfig | None = None, params: Params | None = None, **overrides: Any):
        self.config = make_config(config, overrides)
        self.metadata = {**self.metadata, "render_fps": self.config.control_rate}
        self._batch = EnvBatch(self.config, 1, params)
        hi = self._batch.hi.astype(np.float32)
        self.observation_space = spaces.Box(-hi, hi, shape=(NOBS,), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        self._act = np.zeros((1, 4))

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._batch.reset_row(0, self.np_random, options)
        return self._batch.obs[0].copy(), self._batch.episode(0)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        b = self._batch
        if b.status[0] >= 0:
            raise RuntimeError("slung env: the episode has terminated; call reset()")
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            kind = type(action).__name__
            raise ValueError(f"slung env: the action must be 4 numbers, got {kind}") from None
        if a.size != 4:
            raise ValueError(f"slung env: an action of 4 numbers expected, got shape {a.shape}")
        self._act[0] = a.reshape(4)
        b.set_actions(self._act)
        b.advance()
        code = int(b.status[0])
        terminated = code >= 0
        truncated = not terminated and int(b.steps[0]) >= b.max_steps
        info = {"t": float(b.t[0]), "status": SimStatus(code) if terminated else None}
        return b.obs[0].copy(), float(b.rew[0]), terminated, truncated, info

    @property
    def state(self) -> np.ndarray:
        """The 16 plant states now (``slung.plant.STATE_NAMES``)."""
        return self._batch.x[0].copy()
