"""Benchmark of one resolved-rate IK step for the 7-DOF arm: FIKM vs pseudo-inverse vs DLS (seed 000).

Every timed call includes the Jacobian (computed from the DH table inside ``step``), as the seed's
Table IV counts it.  All three run in the same process, interleaved, on the same configurations, so
the ratios are meaningful even on a loaded machine.  Also reports the rule-generation time per arm
(seed Fig. 2, not needed by the indirect step) and optionally writes Figs. 7–8 and Table II.

    .venv/bin/python scripts/bench_ik.py [--repeats 20000] [--no-generation] [--out results/fikm]
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from agents.fikm import FuzzyInverseKinematics, generate_rule_base
from agents.fikm.plots import plot_membership_functions
from baselines.ik import DampedLeastSquaresIK, PseudoInverseIK
from fuzzy_envs.io import write_text_atomic
from fuzzy_envs.robots.dh import arm7, planar2r_kin, planar4r_kin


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


def time_steps(steps: dict, qs: np.ndarray, dxs: np.ndarray, opts: Options) -> dict[str, float]:
    """Median over rounds of the mean time per call [µs], methods interleaved round by round."""
    per = max(1, opts.repeats // opts.rounds)
    samples: dict[str, list[float]] = {k: [] for k in steps}
    for r in range(opts.rounds):
        q, dx = qs[r % len(qs)], dxs[r % len(dxs)]
        for name, fn in steps.items():
            t0 = time.perf_counter()
            for _ in range(per):
                fn(q, dx)
            samples[name].append((time.perf_counter() - t0) / per * 1e6)
    return {k: float(np.median(v)) for k, v in samples.items()}


def main(opts: Options) -> None:
    dh = arm7()
    rng = np.random.default_rng(0)
    qs = rng.uniform(-1.0, 1.0, size=(16, dh.n_joints))
    dxs = rng.uniform(-0.05, 0.05, size=(16, 3))
    fikm, pinv, dls = FuzzyInverseKinematics(dh), PseudoInverseIK(dh), DampedLeastSquaresIK(dh)
    steps = {
        "FIKM (indirect, eqs. 28-30)": fikm.step,
        "pseudo-inverse": pinv.step,
        "DLS": dls.step,
        "Jacobian only": lambda q, dx: dh.position_and_jacobian_lists(q.tolist()),
    }
    for fn in steps.values():  # warm-up
        fn(qs[0], dxs[0])
    res = time_steps(steps, qs, dxs, opts)
    base = res["FIKM (indirect, eqs. 28-30)"]
    print(
        f"One resolved-rate step of the 7-DOF arm incl. Jacobian (median of {opts.rounds} rounds, "
        f"{opts.repeats} calls each method)"
    )
    for name, us in res.items():
        print(f"  {name:<30s} {us:8.2f} µs   ratio to FIKM {us / base:5.2f}")
    goal = "met" if base <= 30.0 and base < res["pseudo-inverse"] else "NOT met"
    print(f"  goal FIKM ≤ 30 µs and cheaper than pinv: {goal}")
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
