"""A learning baseline for the bench: a residual policy on the FLC, trained with PPO
(stable-baselines3), scored on the bench's hover-damp and waypoint families against the FLC it
wraps (docs/bench.md, "A trained learning baseline").

    pip install ".[rl,gym]"   # stable-baselines3 and torch (on x86-64 Linux, the CPU build)
    python examples/train_residual_ppo.py --minutes 15 --out ppo-residual.zip

Training: the env's hover task (``slung/SlungLoad-v0``, action mode ``residual``: accelerations
added to the FLC's outer loop and a yaw offset, 50 Hz), loads of 0.2-1.5 kg on 0.5-3 m cables
drawn per episode, 8 environments, for the wall-clock budget given. Scoring: the bench's report
seeds (from 1000 on: never the env seeds it trained on), the trained policy against ``flc-env``
(the same FLC with a zero residual) on both env families.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def make_env(seed: int):
    import gymnasium as gym

    import slung.envs  # noqa: F401  (registers slung/SlungLoad-v0)

    def thunk():
        env = gym.make(
            "slung/SlungLoad-v0",
            task="hover",
            action="residual",
            randomize={"load_mass": (0.2, 1.5), "cable_length": (0.5, 3.0)},
        )
        env.reset(seed=seed)
        return env

    return thunk


def train(minutes: float, out: str, seed: int = 0) -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import DummyVecEnv

    class Budget(BaseCallback):
        def __init__(self, seconds: float) -> None:
            super().__init__()
            self.end = time.perf_counter() + seconds

        def _on_step(self) -> bool:
            return time.perf_counter() < self.end

    env = DummyVecEnv([make_env(seed + i) for i in range(8)])
    model = PPO("MlpPolicy", env, n_steps=256, batch_size=512, learning_rate=3e-4, gamma=0.99, seed=seed,
                policy_kwargs={"net_arch": [64, 64]}, verbose=0)  # fmt: skip
    t0 = time.perf_counter()
    model.learn(total_timesteps=10**9, callback=Budget(60.0 * minutes))
    print(f"trained {model.num_timesteps} env steps in {time.perf_counter() - t0:.0f} s")
    model.save(out)


def policy_of(path: str):
    """The trained model as the bench's policy: obs -> action (deterministic)."""
    from stable_baselines3 import PPO

    model = PPO.load(path, device="cpu")

    def act(obs: np.ndarray) -> np.ndarray:
        return model.predict(np.asarray(obs, dtype=np.float32), deterministic=True)[0]

    return act


def score(path: str, seeds: int = 20) -> str:
    import slung.bench as bench

    entrant = bench.policy_entrant("ppo-residual", policy_of(path), "residual", "PPO residual on the FLC")
    ds = bench.run([entrant, "flc-env"], ["hover-damp", "waypoint"], seeds=seeds, report=True, threads=1)
    return bench.leaderboard(bench.scores(ds))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=15.0, help="training wall-clock budget")
    ap.add_argument("--out", default="ppo-residual.zip")
    ap.add_argument("--score-only", action="store_true", help="score an already trained model")
    args = ap.parse_args()
    if not args.score_only:
        train(args.minutes, args.out)
    print(score(args.out))


if __name__ == "__main__":
    main()
