"""Benchmark of one resolved-rate IK step on the three seed-000 arms: FIKM vs pseudo-inverse vs DLS.

Per arm (Planar2Reach, Planar4Reach, Arm7Reach): the full ``predict`` of each policy (observation
split, Jacobian from the DH table — as the seed's Table IV counts it —, FIKM's adaptive gain,
oscillation detection and filters, action clipping), then the resolution step alone on a given
Jacobian (FIKM's eqs. 28–30, ``pinv(J) @ dx``, the DLS solve) and the Jacobian alone.  All methods
run in the same process, interleaved round by round, on the same observations, so the ratios are
meaningful even on a loaded machine.  Also reports the rule-generation time per arm
(seed Fig. 2, not needed by the indirect step) and optionally writes Figs. 7–8 and Table II.

    .venv/bin/python scripts/bench_ik.py [--repeats 20000] [--no-generation] [--out results/fikm]
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np

import fuzzy_envs  # noqa: F401  (registers the env ids)
from agents.fikm import FuzzyInverseKinematics, generate_rule_base
from agents.fikm.controller import indirect_map
from agents.fikm.plots import plot_membership_functions
from baselines.ik import DampedLeastSquaresIK, PseudoInverseIK
from fuzzy_envs.io import write_text_atomic
from fuzzy_envs.robots.dh import DHTable, arm7, planar2r_kin, planar4r_kin

ARMS = ("Planar2Reach-v0", "Planar4Reach-v0", "Arm7Reach-v0")


@dataclass(frozen=True)
class Options:
    """Command-line options.

    Attributes:
        repeats: timed calls per method (split into interleaved rounds).
        rounds: interleaved rounds; the reported time is the median over rounds [µs/step].
        generation: also generate the rule base of each arm and report the time.
        out: folder for Table II (text) and Figs. 7–8 (png); nothing written when empty.
    """

    repeats: int = 20000
    rounds: int = 20
    generation: bool = True
    out: str = ""


def time_steps(steps: dict, args: list[tuple], opts: Options) -> dict[str, float]:
    """Median over rounds of the mean time per call [µs], methods interleaved round by round, every
    method called on the same argument tuples."""
    per = max(1, opts.repeats // opts.rounds)
    samples: dict[str, list[float]] = {k: [] for k in steps}
    for r in range(opts.rounds):
        a = args[r % len(args)]
        for name, fn in steps.items():
            t0 = time.perf_counter()
            for _ in range(per):
                fn(*a)
            samples[name].append((time.perf_counter() - t0) / per * 1e6)
    return {k: float(np.median(v)) for k, v in samples.items()}


def arm_observations(env_id: str, count: int = 16) -> tuple[object, list[np.ndarray]]:
    """The env (kinematic servo) and ``count`` observations of it: random joint angles in ±1 rad and
    targets 1–5 cm from the end effector, so FIKM, pinv and DLS see exactly the same inputs."""
    env = gym.make(env_id, servo="kinematic")
    env.reset(seed=0)
    base = env.unwrapped
    dh, lay = base.dh_table, base.obs_layout
    size = max(s.stop for s in lay.values())
    rng = np.random.default_rng(0)
    out = []
    for _ in range(count):
        q = rng.uniform(-1.0, 1.0, dh.n_joints)
        x = dh.forward_kinematics(q)
        obs = np.zeros(size, np.float32)
        obs[lay["q"]], obs[lay["ee_pos"]] = q, x
        obs[lay["ee_ref"]] = x + rng.uniform(-0.05, 0.05, dh.task_dim)
        out.append(obs)
    return env, out


def mapping_steps(dh: DHTable, q0: list[float], rcond: float, damping: float) -> dict:
    """The resolution step alone on a given Jacobian (lists for FIKM, arrays for pinv and DLS, as
    each policy holds it) and the Jacobian alone; each takes (jac, dx, jac array, dx array)."""
    lam2 = damping**2 * np.eye(dh.task_dim)
    return {
        "Jacobian": lambda jac, dx, ja, da: dh.position_and_jacobian_lists(q0),
        "FIKM map": lambda jac, dx, ja, da: indirect_map(jac, dx),
        "pinv map": lambda jac, dx, ja, da: np.linalg.pinv(ja, rcond=rcond) @ da,
        "DLS map": lambda jac, dx, ja, da: ja.T @ np.linalg.solve(ja @ ja.T + lam2, da),
    }


def main(opts: Options) -> None:
    print(
        f"µs per call, median of {opts.rounds} interleaved rounds ({opts.repeats} calls per method), same "
        "observations for every method"
    )
    print(f"  {'arm':<16s} {'FIKM':>7s} {'pinv':>7s} {'DLS':>7s} {'FIKM/pinv':>9s}   "
          f"{'Jacobian':>8s} {'FIKM map':>8s} {'pinv map':>8s} {'DLS map':>8s}")  # fmt: skip
    met = True
    for env_id in ARMS:
        env, observations = arm_observations(env_id)
        base = env.unwrapped  # type: ignore[attr-defined]
        dh, lay = base.dh_table, base.obs_layout
        fikm = FuzzyInverseKinematics.from_env(env)
        pinv, dls = PseudoInverseIK.from_env(env), DampedLeastSquaresIK.from_env(env)
        jacs = []
        for obs in observations:
            _, jac = dh.position_and_jacobian_lists(obs[lay["q"]].astype(float).tolist())
            dx = (obs[lay["ee_ref"]].astype(float) - obs[lay["ee_pos"]].astype(float)).tolist()
            jacs.append((jac, dx, np.array(jac), np.array(dx)))
        predict = {"FIKM": fikm.predict, "pinv": pinv.predict, "DLS": dls.predict}
        q0 = observations[0][lay["q"]].astype(float).tolist()
        mapping = mapping_steps(dh, q0, pinv.rcond, dls.damping)
        for obs in observations[:2]:  # warm-up
            for fn in predict.values():
                fn(obs)
        fikm.reset()
        res = time_steps(predict, [(o,) for o in observations], opts)
        res |= time_steps(mapping, jacs, opts)
        ratio = res["FIKM"] / res["pinv"]
        met &= ratio < 1.0 and res["FIKM map"] <= 10.0
        print(
            f"  {env_id:<16s} {res['FIKM']:7.2f} {res['pinv']:7.2f} {res['DLS']:7.2f} {ratio:9.2f}   "
            f"{res['Jacobian']:8.2f} {res['FIKM map']:8.2f} {res['pinv map']:8.2f} {res['DLS map']:8.2f}"
        )
        env.close()
    print(
        f"  goal FIKM predict < pinv predict on every arm and FIKM mapping step <= 10 µs: {'met' if met else 'NOT met'}"
    )
    if not opts.generation:
        return
    print("Rule generation from DH parameters (seed Fig. 2), per arm:")
    for arm in (planar2r_kin(), planar4r_kin(), arm7()):
        rb = generate_rule_base(arm)
        sets = ", ".join(f"{e.j_max:.3g} m: {e.dr_centers.size}x{e.j_centers.size}" for e in rb.elements)
        print(
            f"  {arm.name:<13s} {rb.generation_time:7.2f} s  {len(rb.elements)} distinct models, "
            f"{rb.n_rules} rules, max e_inf {rb.max_inference_error:.5f}  [{sets}]"
        )
        if opts.out and arm.name == "planar2r_kin":
            out = Path(opts.out)
            out.mkdir(parents=True, exist_ok=True)
            write_text_atomic(out / "table_ii_2r_J11.txt", rb.table(0, 0) + "\n")
            plot_membership_functions(rb.elements[int(rb.element_index[0, 0])], out / "fig7_8_2r_J11.png")
            print(f"  wrote {out / 'table_ii_2r_J11.txt'} and {out / 'fig7_8_2r_J11.png'}")


def parse() -> Options:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=Options.repeats)
    p.add_argument("--rounds", type=int, default=Options.rounds)
    p.add_argument("--no-generation", dest="generation", action="store_false")
    p.add_argument("--out", default=Options.out)
    a = p.parse_args()
    return Options(repeats=a.repeats, rounds=a.rounds, generation=a.generation, out=a.out)


if __name__ == "__main__":
    main(parse())
