"""Batched numpy envs (fuzzy_envs.vector) against the PyBullet env, measured in one run (on demand, not a test).

    .venv/bin/python scripts/bench_vector.py [--ids ...] [--sizes 1 64 1024 4096] [--seconds 1.0]
                                             [--repeats 3] [--ppo-steps 262144] [--torch-threads 1] [--no-ppo]

1. **Env throughput.** For each tracking id (and the seed-000 Reach ids) at its default control and physics
   periods: env steps/s and physics steps/s (env steps × physics steps per control step) of
   ``gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")`` for every N (zero input, default
   episodes, autoresets included), beside the PyBullet env ``gym.make(id)`` (one env, the same periods), and the
   ratio of physics steps/s. Interleaved repeats, best of each (the machine is shared). On the 4R / 7-DOF arms
   also the numpy servo (``compiled_servo=False``) beside the compiled one, as a ratio from the same repeats.
2. **PPO.** stable-baselines3 PPO (64×64 networks, VecNormalize, actions rescaled to [−1, 1], ``control_dt`` 10 ms
   as in ``hyperparams/ppo.yml``) on Planar2Track-v0: the vector env with N = 1024 and rollouts sized for many
   envs (n_steps 16, batch 4096; 10 epochs as in ppo.yml, and 5), the PyBullet env with the same settings on 64
   envs (``DummyVecEnv``; 1024 PyBullet clients in one process are impractical), and the PyBullet env as
   ``hyperparams/ppo.yml`` trains it
   today (4 envs, n_steps 512, batch 128, 10 epochs). Env steps/s of ``learn`` and the env's share of its wall
   time (time inside the VecEnv's step and reset). torch runs on ``--torch-threads`` (default 1; see ``ppo``).
"""

from __future__ import annotations

import argparse
import time
import warnings
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

import fuzzy_envs  # noqa: F401 - registers the ids

TRACKING = ("Planar2Track-v0", "DirectDrive2Track-v0", "ScaraTrack-v0")
KINEMATIC = ("Planar2Reach-v0", "Planar4Reach-v0", "Arm7Reach-v0")  # PathTrack: the same arms and servo
COMPILED = ("Planar4Reach-v0", "Arm7Reach-v0", "Planar4PathTrack-v0", "Arm7PathTrack-v0")


def _rate(step: Callable[[], Any], seconds: float) -> float:
    """Calls of ``step`` per second over about ``seconds`` [s] (after a short warm-up)."""
    for _ in range(3):
        step()
    calls, t0 = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - t0) < seconds:
        for _ in range(10):
            step()
        calls += 10
    return calls / elapsed


def vector_rate(env_id: str, n_envs: int, seconds: float, **kwargs: Any) -> tuple[float, int]:
    """(vector steps/s, physics steps per control step) of the batched env with ``n_envs`` arms (zero input, the
    default episodes; autoresets included); ``kwargs`` go to ``gym.make_vec``."""
    env = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", **kwargs)
    env.reset(seed=0)
    actions = np.zeros((n_envs, env.single_action_space.shape[0]))
    rate = _rate(lambda: env.step(actions), seconds)
    substeps = env.unwrapped.n_substeps
    env.close()
    return rate, substeps


def pybullet_rate(env_id: str, seconds: float) -> float:
    """Steps/s of the PyBullet env (``gym.make``, default wrappers; zero input, reset at each episode's end)."""
    env = gym.make(env_id)
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape)

    def step() -> None:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()

    rate = _rate(step, seconds)
    env.close()
    return rate


def throughput(ids: list[str], sizes: list[int], seconds: float, repeats: int) -> None:
    print("## Env throughput (default periods; physics steps/s = env steps/s × physics steps per control step)\n")
    print(f"| {'env':22s} | {'N':>5s} | {'env steps/s':>12s} | {'physics steps/s':>15s} | {'× PyBullet env':>14s} |")
    print(f"|{'-' * 24}|{'-' * 7}|{'-' * 14}|{'-' * 17}|{'-' * 16}|")
    numpy_rows = []
    for env_id in ids:
        # the 4R / 7-DOF arms' servo runs compiled; its numpy version is measured beside it in the same repeats
        both = env_id in COMPILED
        vec_best = dict.fromkeys(sizes, 0.0)
        np_best = dict.fromkeys(sizes, 0.0)
        pb_best, substeps = 0.0, 1
        for _ in range(repeats):  # interleaved: each repeat sees the same load on both sides
            pb_best = max(pb_best, pybullet_rate(env_id, seconds))
            for n in sizes:
                rate, substeps = vector_rate(env_id, n, seconds)
                vec_best[n] = max(vec_best[n], rate * n)
                if both:
                    rate, _ = vector_rate(env_id, n, seconds, compiled_servo=False)
                    np_best[n] = max(np_best[n], rate * n)
        pb_phys = pb_best * substeps
        print(f"| {env_id:22s} | {'PyB':>5s} | {pb_best:12,.0f} | {pb_phys:15,.0f} | {1.0:14.2f} |")
        for n in sizes:
            phys = vec_best[n] * substeps
            print(f"| {'':22s} | {n:5d} | {vec_best[n]:12,.0f} | {phys:15,.0f} | {phys / pb_phys:14.1f} |")
        if both:
            numpy_rows += [(env_id, n, vec_best[n], np_best[n]) for n in sizes]
    print()
    if numpy_rows:
        print("## Compiled servo (numba) against the numpy servo of the same env (env steps/s, same repeats)\n")
        print(f"| {'env':22s} | {'N':>5s} | {'compiled':>10s} | {'numpy':>10s} | {'ratio':>6s} |")
        print(f"|{'-' * 24}|{'-' * 7}|{'-' * 12}|{'-' * 12}|{'-' * 8}|")
        for env_id, n, fast, slow in numpy_rows:
            print(f"| {env_id:22s} | {n:5d} | {fast:10,.0f} | {slow:10,.0f} | {fast / slow:6.1f} |")
        print()


# --- PPO -----------------------------------------------------------------------------------------------------------
def _pybullet_venv(env_id: str, n_envs: int, env_kwargs: dict[str, Any]) -> Any:
    from gymnasium.wrappers import RescaleAction
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv

    return make_vec_env(
        env_id, n_envs=n_envs, seed=0, vec_env_cls=DummyVecEnv, env_kwargs=env_kwargs,
        wrapper_class=lambda e: RescaleAction(e, -1.0, 1.0),
    )  # fmt: skip


def ppo_rate(venv: Any, steps: int, **ppo_kwargs: Any) -> tuple[float, float]:
    """(env steps/s of ``PPO.learn``, env share of its wall time) for ``steps`` env steps."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from baselines.rl.callbacks import TimedVecEnv

    timed = TimedVecEnv(venv)
    model = PPO(
        "MlpPolicy", VecNormalize(timed), gamma=0.98, gae_lambda=0.95, learning_rate=3e-4, seed=0, device="cpu",
        policy_kwargs={"log_std_init": -2, "ortho_init": False, "net_arch": {"pi": [64, 64], "vf": [64, 64]}},
        **ppo_kwargs,
    )  # fmt: skip
    t0 = time.perf_counter()
    model.learn(steps)
    wall = time.perf_counter() - t0
    return model.num_timesteps / wall, timed.env_seconds / wall


def ppo(steps: int, torch_threads: int) -> None:
    import torch

    from fuzzy_envs.vector.sb3 import make_sb3_vec_env

    # one thread: on this 2-core machine shared with other jobs, 2 torch threads are oversubscribed and PPO's
    # update runs ~8x slower (measured); the env itself is single-threaded numpy either way
    torch.set_num_threads(torch_threads)
    env_id, kw = "Planar2Track-v0", {"control_dt": 0.01}
    many = {"n_steps": 16, "batch_size": 4096, "n_epochs": 10}  # ppo.yml's epochs; rollouts sized for 1024 envs
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rate, share = ppo_rate(make_sb3_vec_env(env_id, 1024, **kw), steps, **many)
        rows.append(("vector env, N = 1024", "n_steps 16, batch 4096, 10 epochs", rate, share))
        rate, share = ppo_rate(make_sb3_vec_env(env_id, 1024, **kw), steps, **{**many, "n_epochs": 5})
        rows.append(("vector env, N = 1024", "n_steps 16, batch 4096, 5 epochs", rate, share))
        rate, share = ppo_rate(_pybullet_venv(env_id, 64, kw), max(8192, steps // 8), **{**many, "n_steps": 64})
        rows.append(("PyBullet env, 64 × DummyVecEnv", "n_steps 64, batch 4096, 10 epochs", rate, share))
        rate, share = ppo_rate(
            _pybullet_venv(env_id, 4, kw), 4096, n_steps=512, batch_size=128, n_epochs=10, use_sde=True,
            sde_sample_freq=4,
        )  # fmt: skip
        rows.append(("PyBullet env, 4 × DummyVecEnv", "hyperparams/ppo.yml (n_steps 512, batch 128)", rate, share))
    print(f"## PPO on {env_id} (control_dt 10 ms, 64×64 MLP, VecNormalize, {torch.get_num_threads()} torch thread(s); "
          f"{steps} steps on the vector env)\n")  # fmt: skip
    print(f"| {'env':32s} | {'PPO settings':46s} | {'env steps/s':>11s} | {'env share':>9s} |")
    print(f"|{'-' * 34}|{'-' * 48}|{'-' * 13}|{'-' * 11}|")
    for name, settings, rate, share in rows:
        print(f"| {name:32s} | {settings:46s} | {rate:11,.0f} | {share:9.1%} |")
    print(f"\nvector / PyBullet with the same settings: {rows[0][2] / rows[2][2]:.1f}×; "
          f"vs today's ppo.yml: {rows[0][2] / rows[3][2]:.1f}×")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ids", nargs="+", default=[*TRACKING, *KINEMATIC])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024, 4096])
    ap.add_argument("--seconds", type=float, default=1.0, help="per measurement [s]")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ppo-steps", type=int, default=262144, help="env steps of the vector-env PPO run")
    ap.add_argument("--torch-threads", type=int, default=1)
    ap.add_argument("--no-ppo", action="store_true")
    args = ap.parse_args()
    throughput(args.ids, args.sizes, args.seconds, args.repeats)
    if not args.no_ppo:
        ppo(args.ppo_steps, args.torch_threads)


if __name__ == "__main__":
    main()
