"""Cost per control step of a stateful base over N plants: one ``batch(N)`` object against N per-plant instances.

``python scripts/bench_batch_bases.py [--n-envs 1024] [--steps 200] [--repeats 3]`` prints ms per step of N
plants (best of the repeats) for SOFC on ``ScaraTrack-v0`` and AFC on ``DirectDrive2Track-v0`` at the RL
control period (10 ms), driven both ways on the same observations, and the ratio measured in the same run —
the cost the residual vector wrapper (``baselines.rl.residual.ResidualVectorAction``) pays per batched step.
"""

from __future__ import annotations

import argparse
from typing import Any

import gymnasium as gym
import numpy as np

import fuzzy_envs  # noqa: F401  (registers the envs)
from agents import AdaptiveFuzzyCTC, SelfOrganizingFuzzy
from fuzzybench.timing import time_predict

CASES = (("ScaraTrack-v0", SelfOrganizingFuzzy), ("DirectDrive2Track-v0", AdaptiveFuzzyCTC))


def observations(env_id: str, cls: Any, n_envs: int, steps: int) -> np.ndarray:
    """``(steps, n_envs, obs_dim)``: one closed-loop episode of ``cls`` on the PyBullet env (its paper reference,
    so the base adapts and learns as in training), each plant's copy offset by small noise."""
    env = gym.make(env_id, control_dt=0.01)
    policy = cls.from_env(env)
    obs, _ = env.reset(seed=0)
    rows = []
    for _ in range(steps):
        rows.append(obs)
        obs, _, term, trunc, _ = env.step(policy.predict(obs)[0])
        if term or trunc:
            obs, _ = env.reset()
    env.close()
    rng = np.random.default_rng(0)
    seq = np.asarray(rows)[:, None, :]
    return (seq + rng.normal(0.0, 1e-3, (steps, n_envs, seq.shape[-1]))).astype(seq.dtype)


class PerPlant:
    """N per-plant instances driven as one batch: ``predict`` calls instance i on row i."""

    def __init__(self, policies: list[Any]) -> None:
        self.policies = policies

    def predict(self, batch: np.ndarray) -> list[Any]:
        return [p.predict(batch[i]) for i, p in enumerate(self.policies)]

    def reset(self) -> None:
        for p in self.policies:
            p.reset()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-envs", type=int, default=1024)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    print(f"{'env':22s} {'base':22s} {'batched ms':>11s} {'per plant ms':>13s} {'ratio':>7s}")
    for env_id, cls in CASES:
        env = gym.make(env_id, control_dt=0.01)
        singles = [cls.from_env(env) for _ in range(a.n_envs)]
        env.close()
        batch = singles[0].batch(a.n_envs)
        obs = observations(env_id, cls, a.n_envs, a.steps)
        t_batch = 1e-3 * time_predict(batch, list(obs), a.repeats)  # µs → ms per step of N plants
        t_single = 1e-3 * time_predict(PerPlant(singles), list(obs), a.repeats)
        print(f"{env_id:22s} {cls.__name__:22s} {t_batch:11.2f} {t_single:13.2f} {t_single / t_batch:7.1f}")


if __name__ == "__main__":
    main()
