"""Controller cost per step: every available policy's ``predict`` on its env, beside PD, in one run.

``python scripts/bench_policies.py [--calls 2000] [--repeats 5]`` prints µs per call (best of the
repeats, single observation) and the ratio to PD on the same env measured in the same run — ratios
are what survive a shared, noisy machine. Goals from the issues: LyapunovFuzzyPD ≤ 20 µs,
AdaptiveFuzzyCTC ≤ 50 µs, SelfOrganizingFuzzy ≤ 30 µs, FIKM ≤ 30 µs (7-DOF).
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import fuzzy_envs
from fuzzybench.policies import available_policies
from fuzzybench.timing import time_predict


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    policies = available_policies()
    print(f"{'env':22s} {'policy':22s} {'µs/call':>9s} {'× PD':>7s}")
    for env_id in fuzzy_envs.ENV_IDS:
        names = [n for n, e in policies.items() if e.applies_to(env_id)]
        if not names:
            continue
        reference = "PD" if "PD" in names else names[0]
        kwargs = {k: v for n in names for k, v in policies[n].env_kwargs.items()}
        env = gym.make(env_id, **kwargs)
        obs, _ = env.reset(seed=0)
        rng = np.random.default_rng(0)
        observations = [obs + rng.normal(0, 1e-3, obs.shape).astype(obs.dtype) for _ in range(args.calls)] \
            if isinstance(obs, np.ndarray) else [obs] * args.calls
        costs = {n: time_predict(policies[n].factory(env), observations, args.repeats) for n in names}
        for n, us in costs.items():
            print(f"{env_id:22s} {n:22s} {us:9.1f} {us / costs[reference]:7.2f}")
        env.close()


if __name__ == "__main__":
    main()
