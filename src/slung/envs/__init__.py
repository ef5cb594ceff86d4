"""Gymnasium environments (``pip install 'slung[gym]'``).

Importing this package registers ``slung/SlungLoad-v0``::

    import gymnasium as gym
    import slung.envs  # noqa: F401  (registers the environment)

    env = gym.make("slung/SlungLoad-v0", task="waypoint", action="residual")
    envs = gym.make_vec("slung/SlungLoad-v0", num_envs=64)  # the batch kernel, rows in threads

Tasks ``hover`` and ``waypoint``, action modes ``residual``, ``rates``, ``thrusts``
(``slung.envs.config``); docs/interop.md.
"""

from __future__ import annotations

try:
    import gymnasium
except ImportError:  # pragma: no cover - exercised by a test with gymnasium hidden
    raise ImportError("slung's Gymnasium environment needs gymnasium: pip install 'slung[gym]'") from None

from slung.envs.config import ACTIONS, TASKS, EnvConfig, Randomization

__all__ = ["ACTIONS", "ENV_ID", "TASKS", "EnvConfig", "Randomization", "register"]

ENV_ID = "slung/SlungLoad-v0"


def register() -> None:
    """Register ``slung/SlungLoad-v0`` with Gymnasium (done on import; repeat calls are no-ops)."""
    if ENV_ID in gymnasium.registry:
        return
    gymnasium.register(
        id=ENV_ID,
        entry_point="slung.envs.env:SlungLoadEnv",
        vector_entry_point="slung.envs.vector:SlungLoadVectorEnv",
        disable_env_checker=False,
    )


register()
