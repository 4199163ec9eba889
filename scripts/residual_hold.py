"""What a residual model's correction does while the reference holds still, on the PyBullet env:

    python scripts/residual_hold.py models/residual_ppo_sofc/ScaraTrack-v0/s0 --payload 4.0

One episode of the env's paper reference (seed 0, the model's control period) driven by the model; over the last
``--window`` seconds it prints per joint the mean tracking error [mrad], the applied correction (after its dead
zone) mean ± std and the base's input mean [the input's units, N·m on the torque arms]. On the SCARA's step a
correction that stays away from zero while q_d stands still is countered by the base with a steady error.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folder", type=Path, help="a residual model folder (metadata.json, model.zip)")
    ap.add_argument("--payload", type=float, default=0.0, help="payload [kg] (the env's range)")
    ap.add_argument("--window", type=float, default=0.5, help="the hold window at the episode's end [s]")
    a = ap.parse_args(argv)
    import fuzzy_envs  # noqa: F401  (registers the envs)
    from baselines.rl.residual import ResidualPolicy

    meta_file = a.folder / "metadata.json"
    if not meta_file.is_file():
        print(f"error: {meta_file} not found (a trained model folder is needed)", file=sys.stderr)
        return 2
    meta = json.loads(meta_file.read_text())
    if not meta.get("residual"):
        print(f"error: {a.folder} is not a residual model (its metadata has no 'residual' section)", file=sys.stderr)
        return 2
    control_dt = meta.get("env_kwargs", {}).get("control_dt")
    env = gym.make(meta["env_id"], payload_kg=a.payload, **({"control_dt": control_dt} if control_dt else {}))
    policy = ResidualPolicy.load(a.folder, env)
    obs, _ = env.reset(seed=0)
    policy.reset()
    errors, corrections, bases = [], [], []
    done = False
    while not done:
        u_base, delta = policy.parts(obs)
        obs, _, term, trunc, info = env.step(np.clip(u_base + delta, policy.low, policy.high).astype(np.float32))
        errors.append(info["error"])
        corrections.append(delta)
        bases.append(u_base)
        done = term or trunc
    env.close()
    k = max(1, round(a.window / env.unwrapped.control_dt))
    e, d, b = (np.asarray(x)[-k:] for x in (errors, corrections, bases))
    print(f"{a.folder} on {meta['env_id']}, payload {a.payload} kg, last {k} steps:")
    for j in range(e.shape[1]):
        print(f"  joint {j + 1}: error {1e3 * e[:, j].mean():8.2f} mrad   correction {d[:, j].mean():7.2f} ± "
              f"{d[:, j].std():5.2f}   base {b[:, j].mean():7.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
