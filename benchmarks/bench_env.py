"""Gymnasium environment throughput: env steps per second (one step = one 20 ms action, 20 plant
steps of 1 ms), a single env raw and through ``gymnasium.make``'s wrappers, and the vector env
with 64 rows; every action mode. Best of 5 timed blocks, episodes resetting as they end.

Run:  python benchmarks/bench_env.py    (prints figures only)
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np

import slung.envs  # noqa: F401  (registers slung/SlungLoad-v0)

MODES = {"residual": 0.0, "rates": 2 * 3 * 9.81 / 60 - 1, "thrusts": 2 * 3 * 9.81 / 60 - 1}


def _single(env: gym.Env, a: np.ndarray, n: int) -> float:
    env.reset(seed=0)
    best = np.inf
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(n):
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        best = min(best, time.perf_counter() - t0)
    return n / best


def _vector(envs, a: np.ndarray, n: int) -> float:
    envs.reset(seed=0)
    envs.step(a)
    best = np.inf
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(n):
            envs.step(a)
        best = min(best, time.perf_counter() - t0)
    return n * envs.num_envs / best


def main() -> None:
    print("mode      single raw   single gym.make   vector 64   (env steps/s; x 20 plant steps)")
    for mode, a0 in MODES.items():
        a = np.array([a0, 0.0, 0.0, 0.0] if mode != "thrusts" else [a0] * 4, dtype=np.float32)
        made = gym.make("slung/SlungLoad-v0", action=mode)
        raw = _single(made.unwrapped, a, 2000)
        wrapped = _single(made, a, 2000)
        envs = gym.make_vec("slung/SlungLoad-v0", num_envs=64, action=mode)
        vec = _vector(envs, np.tile(a, (64, 1)), 300)
        us = 1e6 / (vec * 20)
        print(f"{mode:9s} {raw:10.0f}   {wrapped:15.0f}   {vec:9.0f}   ({us:.2f} us per plant step, vector)")


if __name__ == "__main__":
    main()
