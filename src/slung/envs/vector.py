"""``gymnasium.make_vec("slung/SlungLoad-v0", num_envs=N)``: N environments in one batch kernel.

Rows run in parallel threads (numba ``prange``), one kernel call per step for all of them.
Autoreset is Gymnasium's default next-step mode: the step after an episode ends resets that
row (reward 0, not terminated, not truncated) and returns its first observation. Seeded with
``s``, row j draws exactly what ``SlungLoadEnv`` seeded ``s + j`` draws (as ``SyncVectorEnv``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from slung.envs.batch import EnvBatch
from slung.envs.config import EnvConfig
from slung.envs.env import make_config
from slung.envs.kernel import NOBS
from slung.params import Params

__all__ = ["SlungLoadVectorEnv"]


class SlungLoadVectorEnv(VectorEnv):
    """``num_envs`` environments of one configuration (keywords as :class:`SlungLoadEnv`)."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}  # noqa: RUF012

    def __init__(
        self, num_envs: int = 1, config: EnvConfig | None = None, params: Params | None = None,
        **overrides: Any,
    ) -> None:  # fmt: skip
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"slung env: num_envs must be a whole number >= 1 (got {num_envs!r})")
        self.config = make_config(config, overrides)
        self.num_envs = num_envs
        self._batch = EnvBatch(self.config, num_envs, params, parallel=True)
        hi = self._batch.hi.astype(np.float32)
        self.single_observation_space = spaces.Box(-hi, hi, shape=(NOBS,), dtype=np.float32)
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._rngs = [np.random.default_rng() for _ in range(num_envs)]
        self._done = np.zeros(num_envs, dtype=bool)
        self._all = np.ones(num_envs, dtype=bool)

    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        n = self.num_envs
        if seed is not None:
            seeds = [seed + j for j in range(n)] if isinstance(seed, int) else list(seed)
            if len(seeds) != n:
                raise ValueError(f"slung env: {n} seeds expected, got {len(seeds)}")
            self._rngs = [np.random.default_rng(s) for s in seeds]
        for j in range(n):
            self._batch.reset_row(j, self._rngs[j], options)
        self._done[:] = False
        return self._batch.obs.copy(), {}

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        b = self._batch
        b.set_actions(actions)
        restart = np.flatnonzero(self._done)
        for j in restart:  # next-step autoreset
            b.reset_row(int(j), self._rngs[j])
        b.skip[:] = self._done
        b.advance()
        terminated = b.status >= 0
        truncated = ~terminated & (b.steps >= b.max_steps)
        rewards = b.rew.copy()
        if restart.size:
            rewards[restart] = 0.0
            terminated[restart] = False
            truncated[restart] = False
        self._done = terminated | truncated
        infos = {"t": b.t.copy(), "_t": self._all, "status": b.status.copy(), "_status": self._all}
        return b.obs.copy(), rewards, terminated, truncated, infos
