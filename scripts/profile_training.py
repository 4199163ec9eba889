"""Share of PPO's training wall time spent stepping the environment (goal: <= 5 %).

    .venv/bin/python scripts/profile_training.py [--env Planar2Track-v0] [--steps 8192] \
        [--env-kwargs control_dt:0.01] [--out results/profile_training.json]

PPO is built exactly as ``scripts/train.py`` would (``hyperparams/ppo.yml``, wrappers, VecNormalize)
and trained for ``--steps`` env steps twice: with ``DummyVecEnv`` (env code runs in the learner's
process, so the timed share is the env's own compute) and with the entry's ``SubprocVecEnv``
(the share is the time the learner waits for its workers, IPC included). The vectorised env is
wrapped in :class:`TimedVecEnv`, which accumulates the wall time of ``step_async`` +
``step_wait`` (and ``reset``); the share is that over the wall time of ``model.learn``.

Measured on the shared 2-core machine (``--steps 8192 --out models/evaluation/profile_training.json``,
Planar2Track-v0 at control_dt 10 ms, 4 envs): DummyVecEnv 39.6 % (3.9 of 9.8 s, 832 steps/s),
SubprocVecEnv 57.4 % (6.6 of 11.4 s, 716 steps/s) — far above the 5 % goal: one env step (20
PyBullet steps of 0.5 ms plus the wrappers) costs ~0.48 ms against ~0.72 ms of PPO per-step
compute with 64×64 networks.
"""

from __future__ import annotations

import argparse
import ast
import json
import time
from pathlib import Path
from typing import Any

from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from fuzzy_envs.io import write_text_atomic

ROOT = Path(__file__).resolve().parent.parent  #: the project folder (hyperparams/)


class TimedVecEnv(VecEnvWrapper):
    """Accumulate the wall time [s] spent in the wrapped VecEnv's step and reset."""

    def __init__(self, venv: VecEnv) -> None:
        super().__init__(venv)
        self.env_seconds = 0.0
        self.steps = 0

    def reset(self) -> Any:
        t0 = time.perf_counter()
        obs = self.venv.reset()
        self.env_seconds += time.perf_counter() - t0
        return obs

    def step_async(self, actions: Any) -> None:
        t0 = time.perf_counter()
        self.venv.step_async(actions)
        self.env_seconds += time.perf_counter() - t0

    def step_wait(self) -> Any:
        t0 = time.perf_counter()
        out = self.venv.step_wait()
        self.env_seconds += time.perf_counter() - t0
        self.steps += self.num_envs
        return out


def profile(env_id: str, env_kwargs: dict[str, Any], steps: int, vec_env: str, seed: int = 0) -> dict[str, Any]:
    """Train PPO for ``steps`` env steps; returns wall time, env time and their ratio."""
    import gymnasium as gym
    import torch
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    import fuzzy_envs  # noqa: F401
    from baselines.rl.config import algo_class, chain_wrappers, preprocess, read_entry

    torch.set_num_threads(1)
    cfg = preprocess("ppo", env_id, read_entry(ROOT / "hyperparams" / "ppo.yml", env_id))
    spec = gym.spec(env_id)
    venv = make_vec_env(lambda **kw: gym.make(spec, **kw), n_envs=cfg.n_envs, seed=seed, env_kwargs=env_kwargs,
                        wrapper_class=chain_wrappers(cfg.wrappers), monitor_kwargs=dict(cfg.monitor_kwargs),
                        vec_env_cls=SubprocVecEnv if vec_env == "subproc" else DummyVecEnv)
    timed = TimedVecEnv(venv)
    env: VecEnv = VecNormalize(timed, **cfg.normalize_kwargs) if cfg.normalize else timed
    model = algo_class("ppo")(env=env, seed=seed, device="cpu", verbose=0, **cfg.model_kwargs)
    t0 = time.perf_counter()
    model.learn(steps)
    wall = time.perf_counter() - t0
    env.close()
    return {"env_id": env_id, "env_kwargs": env_kwargs, "vec_env": vec_env, "n_envs": cfg.n_envs,
            "steps": timed.steps, "wall_s": wall, "env_s": timed.env_seconds,
            "env_share_pct": 100.0 * timed.env_seconds / wall, "steps_per_s": timed.steps / wall}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="Planar2Track-v0")
    ap.add_argument("--steps", type=int, default=8192)
    ap.add_argument("--env-kwargs", nargs="+", default=["control_dt:0.01"])
    ap.add_argument("--vec-env", nargs="+", choices=("dummy", "subproc"), default=["dummy", "subproc"])
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    kwargs: dict[str, Any] = {}
    for item in args.env_kwargs:
        key, _, value = item.partition(":")
        try:
            kwargs[key] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            kwargs[key] = value
    rows = [profile(args.env, kwargs, args.steps, v) for v in args.vec_env]
    for r in rows:
        print(f"{r['vec_env']:8s} n_envs={r['n_envs']} steps={r['steps']} wall={r['wall_s']:.1f} s "
              f"env={r['env_s']:.1f} s share={r['env_share_pct']:.1f} % ({r['steps_per_s']:.0f} steps/s)")
    if args.out is not None:
        write_text_atomic(args.out, json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
