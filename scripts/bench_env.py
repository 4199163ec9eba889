"""Env stepping cost vs a raw PyBullet loop on the same URDF, measured in one run.

``python scripts/bench_env.py [--steps 20000]``: for each tracking env at one physics step per
control step, steps/s through ``gym.make`` (with its default wrappers) and of a raw loop
(getJointStates + setJointMotorControlArray + stepSimulation), and their ratio. Interleaved
repeats, best of each, because the machine is shared and noisy.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
import pybullet as p

import fuzzy_envs  # noqa: F401
from fuzzy_envs.robots.urdf import write_urdf

#: env id → physics step = control step [s] (planar2's back-EMF damping needs < 0.84 ms explicitly)
TRACKING = {"Planar2Track-v0": 5e-4, "DirectDrive2Track-v0": 2.5e-3, "ScaraTrack-v0": 1e-3}


def raw_loop(spec, dt: float, steps: int) -> float:
    cid = p.connect(p.DIRECT)
    try:
        p.setPhysicsEngineParameter(fixedTimeStep=dt, physicsClientId=cid)
        body = p.loadURDF(str(write_urdf(spec)), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE,
                          physicsClientId=cid)
        joints = list(range(spec.n_dof))
        p.setJointMotorControlArray(body, joints, p.VELOCITY_CONTROL, forces=[0.0] * len(joints), physicsClientId=cid)
        tau = [0.01] * len(joints)
        t0 = time.perf_counter()
        for _ in range(steps):
            p.getJointStates(body, joints, physicsClientId=cid)
            p.setJointMotorControlArray(body, joints, p.TORQUE_CONTROL, forces=tau, physicsClientId=cid)
            p.stepSimulation(physicsClientId=cid)
        return steps / (time.perf_counter() - t0)
    finally:
        p.disconnect(cid)


def env_loop(env_id: str, dt: float, steps: int) -> float:
    env = gym.make(env_id, physics_dt=dt, control_dt=dt, duration=1e6)
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape, np.float32)
    t0 = time.perf_counter()
    for _ in range(steps):
        env.step(action)
    rate = steps / (time.perf_counter() - t0)
    env.close()
    return rate


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    print(f"{'env':24s} {'env steps/s':>12s} {'raw steps/s':>12s} {'best ratio':>10s} {'median pair':>11s}")
    for env_id, dt in TRACKING.items():
        spec = gym.make(env_id).unwrapped.plant_spec
        env_rates, raw_rates = [], []
        for _ in range(args.repeats):  # interleaved pairs: both halves of a pair see the same load
            env_rates.append(env_loop(env_id, dt, args.steps))
            raw_rates.append(raw_loop(spec, dt, args.steps))
        e, r = max(env_rates), max(raw_rates)
        pair = float(np.median(np.array(raw_rates) / np.array(env_rates)))
        print(f"{env_id:24s} {e:12.0f} {r:12.0f} {r / e:10.2f} {pair:11.2f}")


if __name__ == "__main__":
    main()
