"""Benchmark of the seed-001 fuzzy inverse dynamics: fit time and batch ``inverse_dynamics`` time.

Usage:  python scripts/bench_fuzzy_id.py [--n-samples 20000] [--n-states 10000] [--repeats 20]

Budgets (issue 7): fitting ~20 000 samples ≤ 2 min; ``inverse_dynamics`` on 10 000 states ≤ 20 ms.
Data: :func:`agents.fuzzy_id.synthetic.default_dataset` (seed-004 2-link arm, multisine excitation).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import numpy as np

from agents.fuzzy_id import FuzzyInverseDynamics, nrmse
from agents.fuzzy_id.synthetic import default_dataset, multisine_trajectory, two_link_inverse_dynamics


@dataclass(frozen=True)
class Args:
    """Options.

    Attributes:
        n_samples: samples of the identification data set.
        n_states: batch size of the ``inverse_dynamics`` timing.
        repeats: timing repetitions (the median and the minimum are reported).
    """

    n_samples: int = 20_000
    n_states: int = 10_000
    repeats: int = 20


def main() -> None:
    """Fit, time, print."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n-samples", type=int, default=Args.n_samples)
    p.add_argument("--n-states", type=int, default=Args.n_states)
    p.add_argument("--repeats", type=int, default=Args.repeats)
    args = Args(**{k.replace("-", "_"): v for k, v in vars(p.parse_args()).items()})

    q, qd, qdd, tau = default_dataset(args.n_samples)
    t0 = time.perf_counter()
    model = FuzzyInverseDynamics.fit(q, qd, qdd, tau)
    fit_s = time.perf_counter() - t0
    print(f"fit: {args.n_samples} samples, {model.n_outputs} outputs: {fit_s:.2f} s  (budget 120 s)")
    for k, rep in enumerate(model.reports):
        print(
            f"  output {k}: c={rep.n_clusters}, m={rep.m}, inputs={rep.inputs}, "
            f"validation NRMSE={model.validation_nrmse[k]:.3f}"
        )

    qs, qds, qdds = multisine_trajectory(args.n_states, seed=123)
    err = nrmse(two_link_inverse_dynamics(qs, qds, qdds), model.inverse_dynamics(qs, qds, qdds))
    print(f"NRMSE on a fresh excitation (seed 123): {np.round(err, 3).tolist()}")
    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        model.inverse_dynamics(qs, qds, qdds)
        times.append(time.perf_counter() - t0)
    print(
        f"inverse_dynamics on {args.n_states} states: median {1e3 * np.median(times):.2f} ms, "
        f"min {1e3 * np.min(times):.2f} ms  (budget 20 ms)"
    )


if __name__ == "__main__":
    main()
