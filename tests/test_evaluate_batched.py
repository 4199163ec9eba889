"""``evaluate(..., backend="batched")`` against the PyBullet evaluation of the same seeds, metric by metric.

Every metric of a batched row must equal the PyBullet row to 1e-6 relative. The compute-time columns are
not compared (different loops). The Reach/PathTrack envs' Cartesian error metrics (``e_*``, [m]) also get an
absolute 1e-7 m: PyBullet reports the tool position in single precision (≲ 6e-8 m off, the documented
difference in :mod:`fuzzy_envs.vector.kinematic`), which is the whole value of an ``e_ss`` of ~1e-9 m.
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest

import fuzzy_envs  # noqa: F401 - registers the ids
from agents import AdaptiveFuzzyCTC, LyapunovFuzzyPD
from baselines import PD, ComputedTorque
from baselines.ik import PseudoInverseIK
from fuzzy_envs.evaluation import evaluate

RTOL = 1e-6
ATOL_CARTESIAN = 1e-7  # m, PyBullet's single-precision link frame
SKIP = {"policy", "env_id", "seed", "compute_mean_us", "compute_p99_us"}
SEEDS = range(5)

CASES = [
    ("Planar2Track-v0", PD.from_env, {"duration": 1.0}),
    ("Planar2Track-v0", LyapunovFuzzyPD.from_env, {"duration": 1.0, "payload_kg": 0.205}),
    ("DirectDrive2Track-v0", PD.from_env, {"duration": 1.0}),
    ("DirectDrive2Track-v0", ComputedTorque.from_env, {"duration": 1.0, "plant_perturbation": 0.2}),
    ("ScaraTrack-v0", PD.from_env, {"duration": 0.5}),
    ("ScaraTrack-v0", ComputedTorque.from_env, {"duration": 0.5, "payload_kg": 2.0}),
    ("Planar2Reach-v0", PseudoInverseIK.from_env, {}),
]


def max_relative(a: pd.DataFrame, b: pd.DataFrame) -> dict[str, float]:
    """Per metric column: the largest |a − b| / |a| over the rows (NaN in both counts as equal)."""
    assert list(a.columns) == list(b.columns)
    assert a["seed"].tolist() == b["seed"].tolist()
    out = {}
    for col in a.columns:
        if col in SKIP:
            continue
        x, y = a[col].to_numpy(float), b[col].to_numpy(float)
        both_nan = np.isnan(x) & np.isnan(y)
        assert np.array_equal(np.isnan(x), np.isnan(y)), col
        diff = np.where(both_nan, 0.0, np.abs(x - y))
        out[col] = float(np.max(diff / np.maximum(np.abs(np.where(both_nan, 1.0, x)), 1e-300)))
        tol = RTOL * np.abs(x) + (ATOL_CARTESIAN if col.startswith("e_") else 0.0)
        assert np.all(diff <= np.where(both_nan, 0.0, tol)), (col, x, y)
    return out


@pytest.mark.parametrize(("env_id", "factory", "kwargs"), CASES, ids=lambda v: getattr(v, "__qualname__", str(v)))
def test_batched_rows_equal_pybullet_rows(env_id, factory, kwargs):
    single = evaluate(factory, env_id, SEEDS, **kwargs)
    batched = evaluate(factory, env_id, SEEDS, backend="batched", **kwargs)
    rel = max_relative(single, batched)
    joint = {k: v for k, v in rel.items() if not k.startswith("e_")}  # e_*: Cartesian [m], see the docstring
    worst = max(joint, key=joint.get)
    cart = [c for c in rel if c.startswith("e_")]
    gap = max((float((single[c] - batched[c]).abs().max()) for c in cart), default=0.0)
    print(f"\n{env_id} {factory.__qualname__}: max relative difference {joint[worst]:.1e} ({worst})"
          + (f", Cartesian errors within {gap:.1e} m" if cart else ""))


def test_arbitrary_seed_list_and_env_instance():
    """Any seed list (unordered, repeated) maps env i to seeds[i]; an env instance gives its id and kwargs."""
    seeds = [7, 3, 3, 100]
    env = gym.make("Planar2Track-v0", duration=0.3, random_initial_error=0.1)
    try:
        single = evaluate(PD.from_env(env), env, seeds)
        batched = evaluate(PD.from_env(env), env, seeds, backend="batched", batch_size=3)
    finally:
        env.close()
    max_relative(single, batched)
    assert batched["rms_j1"].iloc[1] == batched["rms_j1"].iloc[2]
    assert batched["rms_j1"].nunique() == 3  # the random initial errors differ per seed


def test_stateful_controller_one_instance_per_env():
    """AFC (stateful): the factory is called per seed and each instance drives its own env."""
    kwargs = {"duration": 0.3, "random_initial_error": 0.05}
    single = evaluate(AdaptiveFuzzyCTC.from_env, "DirectDrive2Track-v0", range(3), **kwargs)
    batched = evaluate(AdaptiveFuzzyCTC.from_env, "DirectDrive2Track-v0", range(3), backend="batched", **kwargs)
    max_relative(single, batched)


def test_refusals():
    env = gym.make("DirectDrive2Track-v0", duration=0.1)
    try:
        afc = AdaptiveFuzzyCTC.from_env(env)
        with pytest.raises(ValueError, match=r"stateful.*factory"):
            evaluate(afc, env, range(2), backend="batched")
    finally:
        env.close()
    with pytest.raises(ValueError, match="no batched env"):
        evaluate(PD.from_env, "WireDiggerTrack-v0", range(2), backend="batched")
    with pytest.raises(ValueError, match="backend must be"):
        evaluate(PD.from_env, "Planar2Track-v0", range(1), backend="gpu")
    with pytest.raises(ValueError, match="batch_size"):
        evaluate(PD.from_env, "Planar2Track-v0", range(1), backend="batched", batch_size=0)


@pytest.mark.slow
def test_timing_1000_seeds(capsys):
    """Printed, not asserted: 1000 seeds of PD on Planar2Track-v0 (10 s episodes) in one batched rollout
    against 20 PyBullet episodes scaled to 1000 (run with ``-m slow -s``)."""
    t0 = time.perf_counter()
    batched = evaluate(PD.from_env, "Planar2Track-v0", range(1000), backend="batched")
    t_batched = time.perf_counter() - t0
    t0 = time.perf_counter()
    single = evaluate(PD.from_env, "Planar2Track-v0", range(20))
    t_single = (time.perf_counter() - t0) * 1000 / 20
    max_relative(single, batched.iloc[:20].reset_index(drop=True))
    with capsys.disabled():
        print(
            f"\n1000 seeds of PD on Planar2Track-v0: batched {t_batched:.1f} s, PyBullet {t_single:.0f} s "
            f"(20 seeds × 50), ×{t_single / t_batched:.0f}"
        )


def test_evaluate_command_batched(tmp_path, capsys):
    """``fuzzy-envs evaluate --backend batched`` (= scripts/evaluate.py): the same table as the PyBullet run."""
    import pandas as pd

    from fuzzybench.cli import run_command

    common = ["--policy", "PD", "--env", "Planar2Track-v0", "--seeds", "0", "4", "--kw", "duration=0.2"]
    assert run_command("evaluate", [*common, "--out", str(tmp_path / "b"), "--backend", "batched"]) == 0
    assert run_command("evaluate", [*common, "--out", str(tmp_path / "p")]) == 0
    batched, single = (pd.read_csv(tmp_path / k / "results.csv") for k in ("b", "p"))
    max_relative(single.drop(columns="condition"), batched.drop(columns="condition"))
    args = ["--policy", "PD", "--env", "WireDiggerTrack-v0", "--out", str(tmp_path / "d"), "--backend", "batched"]
    assert run_command("evaluate", args) == 2
    assert "no batched env" in capsys.readouterr().err
