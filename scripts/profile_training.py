"""Share of PPO's training wall time spent stepping the environment (goal: <= 5 %), on both backends.

    .venv/bin/python scripts/profile_training.py [--env Planar2Track-v0] [--steps 8192] \
        [--env-kwargs control_dt:0.01] [--vec-env dummy subproc batched:64 batched:256] \
        [--out results/profile_training.json]

PPO is built exactly as ``scripts/train.py`` would (``hyperparams/ppo.yml``, wrappers, VecNormalize)
and trained for ``--steps`` env steps once per ``--vec-env`` item, in one run: ``dummy`` (the PyBullet
envs in ``DummyVecEnv``: env code runs in the learner's process, so the timed share is the env's own
compute), ``subproc`` (the entry's ``SubprocVecEnv``: the share is the time the learner waits for its
workers, IPC included) and ``batched:N`` (the batched backend, ``scripts/train.py --backend batched
--n-envs N``: N arms of :mod:`fuzzy_envs.vector` through :mod:`fuzzy_envs.vector.sb3`, with ``n_steps``
scaled to keep the entry's rollout size n_steps × n_envs, so PPO's update work per env step is the
same). The vectorised env is wrapped in :class:`baselines.rl.callbacks.TimedVecEnv`, which accumulates the wall time of
``step_async`` + ``step_wait`` (and ``reset``); the share is that over the wall time of ``model.learn``.

Measured on the shared 2-core machine (``--steps 32768``, Planar2Track-v0 at control_dt 10 ms, one run):

| backend | n_envs | wall [s] | env [s] | env share | steps/s | env-only steps/s |
| --- | --- | --- | --- | --- | --- | --- |
| dummy | 4 | 17.9 | 6.95 | 38.8 % | 1830 | 4713 |
| subproc | 4 | 27.3 | 13.54 | 49.6 % | 1201 | 2420 |
| batched:64 | 64 | 6.7 | 0.34 | 5.1 % | 4884 | 95695 |
| batched:256 | 256 | 7.1 | 0.13 | 1.9 % | 4629 | 244230 |

On PyBullet one env step (20 PyBullet steps of 0.5 ms plus the wrappers) costs about as much as PPO's own
per-step compute, so the env takes 39-50 % of the wall time; on the batched backend it takes 2-5 % (the 5 %
goal is met from N = 64 on) and PPO itself (64×64 networks, 10 epochs) is what is left.
"""

from __future__ import annotations

import argparse
import ast
import json
import time
from pathlib import Path
from typing import Any

from stable_baselines3.common.vec_env import VecEnv

from baselines.rl.callbacks import TimedVecEnv
from fuzzy_envs.io import write_text_atomic

ROOT = Path(__file__).resolve().parent.parent  #: the project folder (hyperparams/)


def profile(env_id: str, env_kwargs: dict[str, Any], steps: int, vec_env: str, seed: int = 0) -> dict[str, Any]:
    """Train PPO for ``steps`` env steps (``vec_env``: dummy, subproc or batched:N); returns wall time, env time
    and their ratio."""
    import gymnasium as gym
    import torch
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    import fuzzy_envs  # noqa: F401
    from baselines.rl.config import algo_class, chain_wrappers, preprocess, read_entry

    torch.set_num_threads(1)
    cfg = preprocess("ppo", env_id, read_entry(ROOT / "hyperparams" / "ppo.yml", env_id))
    rollout = cfg.model_kwargs.get("n_steps", 2048) * cfg.n_envs
    if vec_env.startswith("batched"):
        from fuzzy_envs.vector.sb3 import make_sb3_vec_env

        n_envs = int(vec_env.partition(":")[2] or 64)
        cfg.model_kwargs["n_steps"] = max(1, rollout // n_envs)  # the same rollout size as the entry's
        keywords = tuple(cfg.monitor_kwargs.get("info_keywords", ()))
        venv = make_sb3_vec_env(env_id, n_envs, rescale_action=bool(cfg.wrappers), info_keys=keywords, **env_kwargs)
        venv.seed(seed)
    else:
        n_envs = cfg.n_envs
        spec = gym.spec(env_id)
        venv = make_vec_env(lambda **kw: gym.make(spec, **kw), n_envs=n_envs, seed=seed, env_kwargs=env_kwargs,
                            wrapper_class=chain_wrappers(cfg.wrappers), monitor_kwargs=dict(cfg.monitor_kwargs),
                            vec_env_cls=SubprocVecEnv if vec_env == "subproc" else DummyVecEnv)
    timed = TimedVecEnv(venv)
    env: VecEnv = VecNormalize(timed, **cfg.normalize_kwargs) if cfg.normalize else timed
    model = algo_class("ppo")(env=env, seed=seed, device="cpu", verbose=0, **cfg.model_kwargs)
    t0 = time.perf_counter()
    model.learn(steps)
    wall = time.perf_counter() - t0
    env.close()
    return {"env_id": env_id, "env_kwargs": env_kwargs, "vec_env": vec_env, "n_envs": n_envs,
            "steps": timed.steps, "wall_s": wall, "env_s": timed.env_seconds,
            "env_share_pct": 100.0 * timed.env_seconds / wall, "steps_per_s": timed.steps / wall}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="Planar2Track-v0")
    ap.add_argument("--steps", type=int, default=8192)
    ap.add_argument("--env-kwargs", nargs="+", default=["control_dt:0.01"])
    ap.add_argument("--vec-env", nargs="+", default=["dummy", "subproc", "batched:64", "batched:256"],
                    help="dummy, subproc (PyBullet envs) or batched:N (fuzzy_envs.vector with N arms)")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    kwargs: dict[str, Any] = {}
    for item in args.env_kwargs:
        key, _, value = item.partition(":")
        try:
            kwargs[key] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            kwargs[key] = value
    for v in args.vec_env:
        kind, _, n = v.partition(":")
        if kind not in ("dummy", "subproc", "batched") or (n and (kind != "batched" or not n.isdigit())):
            ap.error(f"--vec-env items are dummy, subproc or batched:N, got {v!r}")
    rows = [profile(args.env, kwargs, args.steps, v) for v in args.vec_env]
    print(f"PPO on {args.env} {kwargs}, {args.steps} env steps per row")
    print("| backend | n_envs | env steps | wall [s] | env [s] | env share | steps/s | env-only steps/s |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        env_rate = r["steps"] / max(r["env_s"], 1e-9)
        print(f"| {r['vec_env']} | {r['n_envs']} | {r['steps']} | {r['wall_s']:.1f} | {r['env_s']:.2f} | "
              f"{r['env_share_pct']:.1f} % | {r['steps_per_s']:.0f} | {env_rate:.0f} |")
    if args.out is not None:
        write_text_atomic(args.out, json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
