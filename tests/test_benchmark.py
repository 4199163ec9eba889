"""The benchmark sweep: local and Ray executors give identical tables; bad names are refused."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pandas as pd
import pytest

import fuzzybench.benchmark.run
from fuzzybench import benchmark


def _script():
    """scripts/benchmark.py as a module (the command line over fuzzybench.benchmark)."""
    path = Path(__file__).resolve().parents[1] / "scripts" / "benchmark.py"
    spec = importlib.util.spec_from_file_location("benchmark_script", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _tasks() -> list[benchmark.Task]:
    kw = {"duration": 0.05}
    return [
        benchmark.Task("PD", "nominal", "ScaraTrack-v0", kw, (0, 1)),
        benchmark.Task("CTC", "plant ±20 %", "ScaraTrack-v0", {"plant_perturbation": 0.2, **kw}, (0, 1)),
    ]


def _table(results: list) -> pd.DataFrame:
    return pd.concat([df for df, _ in results], ignore_index=True).drop(columns=["compute_mean_us", "compute_p99_us"])


def test_local_processes_equal_serial() -> None:
    serial = _table(benchmark.execute(_tasks(), "local", 1))
    parallel = _table(benchmark.execute(_tasks(), "local", 2))
    pd.testing.assert_frame_equal(serial, parallel)
    assert len(serial) == 4


def test_ray_executor_equals_local() -> None:
    pytest.importorskip("ray")
    local = _table(benchmark.execute(_tasks(), "local", 1))
    ray_table = _table(benchmark.execute(_tasks(), "ray", 2))
    pd.testing.assert_frame_equal(local, ray_table)


def test_bootstrap_ci_and_iqm() -> None:
    import numpy as np

    values = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    lo, hi = benchmark.bootstrap_ci(values)
    assert lo < 3.0 < hi
    assert benchmark.bootstrap_ci(values) == (lo, hi)  # seeded: the same table every run
    assert benchmark.bootstrap_ci(np.array([2.0, 2.0, np.nan])) == (2.0, 2.0)  # constant: (v, v), NaN dropped
    assert benchmark.iqm(np.array([0.0, 1.0, 2.0, 3.0, 100.0])) == pytest.approx(2.0)
    # the hand-written IQM this replaced: mean of sorted values [floor(n/4), ceil(3n/4))
    rng = np.random.default_rng(1)
    for n in range(1, 12):
        v = np.sort(rng.normal(size=n))
        assert benchmark.iqm(v) == pytest.approx(v[n // 4: n - n // 4].mean(), rel=1e-14)


def test_unknown_names_are_refused(tmp_path: Path) -> None:
    main = _script().main
    with pytest.raises(SystemExit):
        main(["--policies", "NoSuchPolicy", "--out", str(tmp_path)])
    with pytest.raises(SystemExit):
        main(["--envs", "NoSuchEnv-v0", "--out", str(tmp_path)])
    with pytest.raises(SystemExit):
        main(["--executor", "dask", "--out", str(tmp_path)])
    with pytest.raises(ValueError, match="unknown executor"):
        benchmark.execute(_tasks(), "dask", 1)
    with pytest.raises(ValueError, match="unknown executor"):
        benchmark.BenchmarkOptions(executor="dask")


# --- seeds are samples (issue 11) ---------------------------------------------------------------------------------

#: a short episode per env, long enough for each condition's draw to act (the digging cycle enters the soil
#: about 3 s in, halfway through its penetrate phase)
_SHORT = {"WireDiggerDig-v0": 4.0}
_CHEAP_POLICY = {"Reach": "DampedLeastSquaresIK", "PathTrack": "DampedLeastSquaresIK", "WireDigger": "FuzzyModelBased"}


def _cheap_policy(env_id: str) -> str:
    return next((name for key, name in _CHEAP_POLICY.items() if key in env_id), "PD")


def test_every_multi_seed_condition_draws_per_seed() -> None:
    """Each multi-seed condition of the benchmark gives a different episode per seed (checked on short
    episodes of a cheap policy): a condition that silently became deterministic fails here."""
    import fuzzy_envs

    settings = benchmark.conditions(list(fuzzy_envs.ENV_IDS), quick=True)
    assert {s.env_id for s in settings} == set(fuzzy_envs.ENV_IDS)
    multi = [s for s in settings if s.multi_seed]
    assert {s.env_id for s in multi} == set(fuzzy_envs.ENV_IDS), "every env has a condition with a spread"
    for env_id in fuzzy_envs.ENV_IDS:  # and one single-episode paper reference (and its twin at the RL period)
        single = [s.name for s in settings if s.env_id == env_id and not s.multi_seed]
        assert single[0] == benchmark.PAPER_REFERENCE
        assert all(name.startswith(f"{benchmark.PAPER_REFERENCE} @") for name in single[1:]) and len(single) <= 2
    tasks = [benchmark.Task(_cheap_policy(s.env_id), s.name, s.env_id,
                            {**s.env_kwargs, "duration": _SHORT.get(s.env_id, 0.1)}, (0, 1)) for s in multi]
    table = pd.concat([df for df, _ in benchmark.execute(tasks, "local", 2)], ignore_index=True)
    assert benchmark.identical_seed_groups(table) == []
    benchmark.check_seeds_differ(table)  # does not raise


def test_deterministic_multi_seed_condition_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A multi-seed condition that draws nothing (the old "nominal × 5 seeds") is caught and the report refused."""
    deterministic = benchmark.Setting("nominal × 2", "ScaraTrack-v0", {"duration": 0.05}, "claims to draw")
    table = pd.concat([df for df, _ in benchmark.execute(
        [benchmark.Task("PD", deterministic.name, deterministic.env_id, deterministic.env_kwargs, (0, 1))],
        "local", 1)], ignore_index=True)
    assert benchmark.identical_seed_groups(table) == [("ScaraTrack-v0", "nominal × 2", "PD", 2)]
    with pytest.raises(benchmark.IdenticalSeedsError, match="identical episodes"):
        benchmark.check_seeds_differ(table)
    monkeypatch.setattr(fuzzybench.benchmark.run, "conditions", lambda env_ids, quick: [deterministic])
    with pytest.raises(SystemExit, match="nominal × 2 / PD"):
        _script().main(["--envs", "ScaraTrack-v0", "--policies", "PD", "--seeds", "2", "--workers", "1",
                        "--no-repro", "--out", str(tmp_path)])
    assert (tmp_path / "results.csv").is_file() and not (tmp_path / "report.md").exists()


def test_perturbed_plant_differs_from_nominal_and_between_seeds() -> None:
    """±20 % plant rows are really perturbed (they equalled nominal while PyBullet cached the URDF)."""
    kw = {"duration": 0.5}
    (nominal, _), (perturbed, _) = benchmark.execute([
        benchmark.Task("PD", "nominal", "DirectDrive2Track-v0", kw, (0,)),
        benchmark.Task("PD", "plant ±20 %", "DirectDrive2Track-v0", {"plant_perturbation": 0.2, **kw}, (0, 1)),
    ], "local", 1)
    rms = perturbed["rms_j1"].to_numpy()
    assert rms[0] != pytest.approx(nominal["rms_j1"].iloc[0], rel=1e-3)
    assert rms[1] != pytest.approx(nominal["rms_j1"].iloc[0], rel=1e-3)
    assert rms[0] != pytest.approx(rms[1], rel=1e-3)


def test_ci_only_over_distinct_episodes() -> None:
    """A one-episode cell (or one whose episodes are identical) gets its value and no CI, in the summary and
    in the report; a CI needs ≥ 2 distinct episodes."""
    rows = [("one", 0, 1.0), ("two", 0, 1.0), ("two", 1, 2.0), ("same", 0, 3.0), ("same", 1, 3.0)]
    table = pd.DataFrame([{"policy": "PD", "condition": c, "env_id": "E", "seed": s, "failed": False,
                           "rms_j1": v, "compute_mean_us": 10.0 + s} for c, s, v in rows])
    summary = benchmark.summarize(table, ["rms_j1", "compute_mean_us"], {"PD"}).set_index("condition")
    for cond in ("one", "same"):  # no CI: NaN bounds
        assert summary.loc[cond, ["rms_j1_ci_low", "rms_j1_ci_high"]].isna().all()
    assert summary.loc["two", "rms_j1_ci_low"] == 1.0 and summary.loc["two", "rms_j1_ci_high"] == 2.0
    assert summary["distinct_episodes"].to_dict() == {"one": 1, "two": 2, "same": 1}
    cells = {r["condition"]: r["rms_j1"] for r in benchmark.report_rows(summary.reset_index(), ["rms_j1"], {"PD"})}
    assert cells == {"one": "1", "two": "1.5 [1, 2] (IQM 1.5)", "same": "3"}
    # a real but narrow spread gets the digits that show it, not a zero-width-looking "[0.0244, 0.0244]"
    assert benchmark.format_ci(0.0243953, 0.0243966) == "[0.024395, 0.024397]"
    assert benchmark.format_ci(1.0, 2.0) == "[1, 2]"


def test_classical_baselines_run_on_the_digger_and_score_it() -> None:
    from fuzzybench.benchmark.leaderboard import left_out, normalized_scores
    from fuzzybench.policies import DIGGER, JOINT_SPACE_ENVS, available_policies

    assert set(JOINT_SPACE_ENVS) == set(benchmark.TRACKING_ENVS) | set(DIGGER)

    policies = {k: v for k, v in available_policies().items() if k in ("PD", "CTC", "FuzzyModelBased", "FIKM")}
    tasks = benchmark.plan(benchmark.conditions(list(DIGGER), quick=True), policies, (0, 1))
    planned = {(t.env_id, t.condition): set() for t in tasks}
    for t in tasks:
        planned[(t.env_id, t.condition)].add(t.policy)
    assert len(planned) == 4 and all(p == {"PD", "CTC", "FuzzyModelBased"} for p in planned.values())
    # a digger task with a PD episode is normalised like a tracking task: PD = 1 on every joint with an error
    table = pd.DataFrame([{"env_id": "WireDiggerDig-v0", "condition": "c", "policy": pol, "seed": 0,
                           "failed": False, "rms_j1": 0.0, "rms_j2": 2.0 * k, "rms_j3": 3.0 * k, "rms_j4": k}
                          for pol, k in (("PD", 1.0), ("CTC", 0.5))])
    scores = normalized_scores(table).set_index("policy")["score"]
    assert left_out(table) == [] and scores["PD"] == pytest.approx(1.0) and scores["CTC"] == pytest.approx(0.5)
