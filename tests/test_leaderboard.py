"""The leaderboard on small synthetic per-episode tables (no env runs): normalisation, ranks,
families, the stratified bootstrap, left-out tasks, the performance profile and the report section."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
import scipy.stats

import fuzzybench.benchmark.run
from fuzzybench.benchmark import BenchmarkOptions, Task, run_benchmark
from fuzzybench.benchmark.leaderboard import (
    CHATTER,
    aggregate,
    input_variation_summary,
    leaderboard,
    leaderboard_section,
    left_out,
    normalized_scores,
    performance_profile,
    policy_family,
    stratified_bootstrap_indices,
    training_seed,
)
from fuzzybench.policies import PolicyEntry

ENV = "ScaraTrack-v0"
PD_RMS = np.array([[0.010, 0.020, 3.0e-4], [0.012, 0.018, 2.0e-4], [0.008, 0.025, 4.0e-4], [0.011, 0.021, 3.5e-4],
                   [0.009, 0.019, 2.5e-4]])  # seeds × joints; joint 3 as if prismatic [m]


def _rows(policy: str, rms: np.ndarray, condition: str = "nominal", env_id: str = ENV,
          failed: Any = False) -> list[dict[str, Any]]:
    failed = np.broadcast_to(np.asarray(failed, bool), (len(rms),))
    return [{"policy": policy, "condition": condition, "env_id": env_id, "seed": s,
             **{f"rms_j{j + 1}": (np.nan if failed[s] else float(v)) for j, v in enumerate(row)},
             "failed": bool(failed[s])} for s, row in enumerate(rms)]


def _table(*groups: list[dict[str, Any]]) -> pd.DataFrame:
    return pd.DataFrame([r for g in groups for r in g])


def _mean_of(board: pd.DataFrame, family: str, condition: str = "nominal") -> float:
    row = board[(board["family"] == family) & (board["condition"] == condition)]
    assert len(row) == 1, row
    return float(row["score_mean"].iloc[0])


def test_pd_scores_one_and_half_the_error_scores_half() -> None:
    table = _table(_rows("PD", PD_RMS), _rows("Fuzzy", 0.5 * PD_RMS), _rows("CTC", PD_RMS * [1.0, 3.0, 2.0]))
    board = leaderboard(table)
    assert _mean_of(board, "PD") == pytest.approx(1.0, abs=1e-12)
    assert _mean_of(board, "Fuzzy") == pytest.approx(0.5, abs=1e-12)
    assert _mean_of(board, "CTC") == pytest.approx(2.0, abs=1e-12)  # mean over joints of 1, 3, 2
    scores = normalized_scores(table)
    np.testing.assert_allclose(scores.loc[scores["policy"] == "Fuzzy", "score"].to_numpy(),
                               0.5 * scores.loc[scores["policy"] == "PD", "score"].to_numpy(), rtol=1e-12)


def test_per_joint_normalisation_is_unit_free() -> None:
    """Joint 3 in mm instead of m (× 1000 for every policy) changes no score; a raw mean over joints would."""
    other = PD_RMS * [0.5, 2.0, 4.0]
    base = normalized_scores(_table(_rows("PD", PD_RMS), _rows("X", other)))
    scaled = normalized_scores(_table(_rows("PD", PD_RMS * [1, 1, 1000]), _rows("X", other * [1, 1, 1000])))
    np.testing.assert_allclose(scaled["score"].to_numpy(), base["score"].to_numpy(), rtol=1e-12)
    assert base.loc[base["policy"] == "X", "score"].mean() == pytest.approx((0.5 + 2.0 + 4.0) / 3)


def test_kinematic_env_is_normalised_to_pseudo_inverse_ik() -> None:
    e_avg = np.array([0.002, 0.004, 0.003])
    table = pd.DataFrame([{"policy": p, "condition": "random targets", "env_id": "Planar2Reach-v0", "seed": s,
                           "e_avg": f * e, "rms_j1": np.nan, "failed": False}
                          for p, f in (("PseudoInverseIK", 1.0), ("FIKM", 0.25)) for s, e in enumerate(e_avg)])
    board = leaderboard(table)
    assert set(board["reference"]) == {"PseudoInverseIK"}
    assert _mean_of(board, "FIKM", "random targets") == pytest.approx(0.25)
    assert _mean_of(board, "PseudoInverseIK", "random targets") == pytest.approx(1.0)


def test_ranks_ties_and_failures() -> None:
    table = _table(_rows("PD", PD_RMS), _rows("Good", 0.5 * PD_RMS), _rows("Twin", 0.5 * PD_RMS),
                   _rows("Worse", 2.0 * PD_RMS),
                   _rows("Crashy", 0.1 * PD_RMS, failed=[True, False, False, False, False]))
    board = leaderboard(table).set_index("family")
    assert board.loc["Good", "rank"] == board.loc["Twin", "rank"] == 1  # a tie shares the best rank
    assert board.loc["PD", "rank"] == 3 and board.loc["Worse", "rank"] == 4
    # the failure ranks Crashy last though its finished episodes are the best
    assert board.loc["Crashy", "rank"] == 5 and board.loc["Crashy", "failed"] == 1 and board.loc["Crashy", "runs"] == 5
    scores = normalized_scores(table)
    pd_finished = scores.loc[(scores["policy"] == "PD") & (scores["seed"] > 0), "score"]
    assert board.loc["Crashy", "score_mean"] == pytest.approx(0.1 * pd_finished.mean())  # over the finished ones
    assert np.isinf(scores.loc[scores["failed"], "score"]).all()


def test_training_seeds_are_pooled_into_a_family() -> None:
    assert policy_family("PPO@s0") == "PPO" and policy_family("ResidualPPO+FuzzyPD@s2") == "ResidualPPO+FuzzyPD"
    assert policy_family("PD+g") == "PD+g" and training_seed("PPO@s12") == 12 and training_seed("PD") is None
    table = _table(_rows("PD", PD_RMS), _rows("PPO@s0", 0.5 * PD_RMS), _rows("PPO@s1", 1.5 * PD_RMS),
                   _rows("SAC", PD_RMS))
    board = leaderboard(table, rl_families={"SAC"}).set_index("family")
    assert sorted(board.index) == ["PD", "PPO", "SAC"]
    assert board.loc["PPO", "runs"] == 10 and board.loc["PPO", "training_seeds"] == 2
    assert board.loc["PPO", "score_mean"] == pytest.approx(1.0)
    assert board.loc["SAC", "training_seeds"] == 1 and pd.isna(board.loc["PD", "training_seeds"])
    assert board.loc["PPO", "ci_low"] < 1.0 < board.loc["PPO", "ci_high"]


def test_task_without_pd_is_left_out() -> None:
    table = _table(_rows("PD", PD_RMS), _rows("Fuzzy", PD_RMS),
                   _rows("Fuzzy", PD_RMS, condition="digging", env_id="WireDiggerDig-v0"),
                   _rows("PD", PD_RMS, condition="all failed", failed=True), _rows("X", PD_RMS, condition="all failed"))
    assert set(map(tuple, normalized_scores(table)[["env_id", "condition"]].drop_duplicates().to_numpy())) == {
        (ENV, "nominal")}
    assert left_out(table) == [("WireDiggerDig-v0", "digging", "no PD episode"),
                               (ENV, "all failed", "every PD episode failed")]
    assert set(leaderboard(table)["env_id"]) == {ENV}


def _scores(tasks: dict[tuple[str, str], dict[str, list[float]]]) -> pd.DataFrame:
    """A scores table from (env, condition) → family → scores."""
    return pd.DataFrame([{"env_id": env, "condition": cond, "family": fam, "score": s}
                         for (env, cond), fams in tasks.items() for fam, vals in fams.items() for s in vals])


def test_stratified_bootstrap_keeps_each_task_and_its_run_count() -> None:
    sizes = [1, 3, 5]
    idx = stratified_bootstrap_indices(sizes, 500, np.random.default_rng(0))
    assert idx.shape == (500, 9)
    assert (idx[:, 0] == 0).all()
    assert ((idx[:, 1:4] >= 1) & (idx[:, 1:4] < 4)).all() and ((idx[:, 4:] >= 4) & (idx[:, 4:] < 9)).all()
    assert len(np.unique(idx[:, 4:])) == 5  # it does resample within a stratum
    # tasks whose runs are identical: every stratified resample is the same multiset, so no width —
    # a bootstrap pooling the runs across tasks would give one
    agg = aggregate(_scores({("E", "a"): {"F": [1.0] * 4}, ("E", "b"): {"F": [3.0] * 4},
                             ("E", "c"): {"F": [2.0] * 4}}))
    row = agg[(agg["scope"] == "all") & (agg["family"] == "F")].iloc[0]
    assert row["ci_low"] == row["ci_high"] == row["iqm"] == pytest.approx(2.0)
    assert row["tasks"] == 3 and row["runs"] == 12


def test_aggregate_iqm_ci_failures_and_common_tasks() -> None:
    rng = np.random.default_rng(3)
    scores = _scores({("E1", "a"): {"A": list(rng.uniform(0.5, 1.5, 5)), "B": list(rng.uniform(1, 2, 5))},
                      ("E1", "b"): {"A": list(rng.uniform(0.5, 1.5, 5))},
                      ("E2", "a"): {"A": [*rng.uniform(0.5, 1.5, 7), np.inf]}})  # one rare failure
    agg = aggregate(scores)
    own = agg[(agg["scope"] == "all") & (agg["task_set"] == "own")].set_index("family")
    assert own.loc["A", "iqm"] == pytest.approx(scipy.stats.trim_mean(scores.loc[scores["family"] == "A", "score"],
                                                                       0.25))
    assert np.isfinite(own.loc["A", "iqm"]) and own.loc["A", "failed"] == 1  # the rare failure is trimmed
    assert own.loc["A", "ci_low"] < own.loc["A", "iqm"] < own.loc["A", "ci_high"]
    assert own.loc["A", "tasks"] == 3 and own.loc["B", "tasks"] == 1
    common = agg[(agg["scope"] == "all") & (agg["task_set"] == "common")].set_index("family")
    assert list(common["tasks"]) == [1, 1]  # only E1 / a is run by both
    assert set(agg["scope"]) == {"all", "E1", "E2"}
    pd.testing.assert_frame_equal(agg, aggregate(scores))  # a fixed seed: reproducible


def test_performance_profile_at_tau_one_is_the_hand_fraction() -> None:
    scores = _scores({("E", "a"): {"F": [0.5, 1.5, 0.8, 2.0], "PD": [0.9, 1.1]},
                      ("E", "b"): {"F": [0.9], "PD": [1.0, 1.0]},
                      ("E", "c"): {"F": [0.7, np.inf]}})
    profile = performance_profile(scores, np.array([0.1, 1.0, 1e9]))
    assert profile.loc[1.0, "F"] == pytest.approx((2 / 4 + 1 + 1 / 2) / 3)  # each task weighted equally
    assert profile.loc[1.0, "PD"] == pytest.approx((1 / 2 + 1) / 2)
    assert profile.loc[0.1, "F"] == 0.0 and profile.loc[1e9, "F"] == pytest.approx((1 + 1 + 1 / 2) / 3)


def test_section_renders_and_writes_the_profile(tmp_path: Path) -> None:
    table = _table(_rows("PD", PD_RMS), _rows("Fuzzy", 0.5 * PD_RMS), _rows("PPO@s0", 0.7 * PD_RMS),
                   _rows("PPO@s1", 0.9 * PD_RMS), _rows("PD", PD_RMS[:1], condition="paper reference"),
                   _rows("Fuzzy", 0.4 * PD_RMS[:1], condition="paper reference"))
    lines = leaderboard_section(table, tmp_path)
    text = "\n".join(lines)
    assert lines[0] == "## Leaderboard" and f"### {ENV} (normalised to PD)" in text
    assert "| family | nominal | paper reference |" in text
    fuzzy = next(line for line in text.splitlines() if line.startswith("| Fuzzy "))
    assert "(#1)" in fuzzy and fuzzy.rstrip(" |").endswith("0.4 (#1)")  # one episode: no CI
    assert "[" in fuzzy.split("|")[2]  # the multi-seed cell has one
    assert "| PPO (2 training seeds) |" in text
    assert "IQM [95 % CI]" in text and "![performance profile](plots/performance_profile.png)" in text
    assert (tmp_path / "plots" / "performance_profile.png").stat().st_size > 0


def test_input_variation_columns_per_control_period(tmp_path: Path) -> None:
    """Δu per family and control period: the worst joint's input variation averaged over finished episodes,
    bold from CHATTER on; a failed episode does not count."""
    def with_variation(rows: list[dict[str, Any]], j1: float, j2: float) -> list[dict[str, Any]]:
        return [{**r, "input_variation_j1": j1, "input_variation_j2": j2} for r in rows]

    table = _table(with_variation(_rows("PD", PD_RMS), 0.001, 0.002),
                   with_variation(_rows("PD", PD_RMS, condition="nominal @10 ms"), 0.9, 0.4),
                   with_variation(_rows("PPO@s0", 0.7 * PD_RMS, condition="nominal @10 ms"), 0.01, 0.03),
                   with_variation(_rows("PPO@s1", 0.8 * PD_RMS, condition="nominal @10 ms",
                                        failed=[True, False, False, False, False]), 0.05, 0.07))
    summary = input_variation_summary(table).set_index(["family", "period"])
    assert summary.loc[("PD", "native"), "input_variation"] == pytest.approx(0.002)
    assert summary.loc[("PD", "@10 ms"), "input_variation"] == pytest.approx(0.9)
    assert summary.loc[("PPO", "@10 ms"), "input_variation"] == pytest.approx((5 * 0.03 + 4 * 0.07) / 9)
    assert summary.loc[("PPO", "@10 ms"), "episodes"] == 9  # the failed episode left out
    assert ("PPO", "native") not in summary.index
    text = "\n".join(leaderboard_section(table, tmp_path))
    assert "| family | nominal | nominal @10 ms | Δu native | Δu @10 ms |" in text
    pd_row = next(line for line in text.splitlines() if line.startswith("| PD "))
    assert pd_row.rstrip(" |").endswith("| 0.002 | **0.9**") and 0.9 >= CHATTER
    assert input_variation_summary(_table(_rows("PD", PD_RMS))).empty  # no column: no Δu


def test_run_benchmark_writes_the_leaderboard_before_the_env_sections(tmp_path: Path,
                                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    """The wiring, with the sweep replaced by synthetic episodes (no env runs)."""
    def fake_execute(tasks: list[Task], executor: str, workers: int) -> list[tuple[pd.DataFrame, None]]:
        factor = {"PD": 1.0, "CTC": 0.5}
        return [(pd.DataFrame(_rows(t.policy, factor[t.policy] * PD_RMS[list(t.seeds), :2], t.condition, t.env_id)),
                 None) for t in tasks]

    monkeypatch.setattr(fuzzybench.benchmark.run, "execute", fake_execute)
    entry = PolicyEntry(lambda env: None, None, {})
    run_benchmark(BenchmarkOptions(out=tmp_path, quick=True, seeds=3, workers=1, repro=False),
                  {"PD": entry, "CTC": entry}, [ENV])
    board = pd.read_csv(tmp_path / "leaderboard.csv")
    assert set(board["family"]) == {"PD", "CTC"} and (board.loc[board["family"] == "CTC", "rank"] == 1).all()
    text = (tmp_path / "report.md").read_text()
    assert text.index("## Leaderboard") < text.index(f"## {ENV}")
    assert (tmp_path / "plots" / "performance_profile.png").is_file()


def test_rl_verdicts_name_the_best_rl_family_and_its_ratios() -> None:
    from fuzzybench.benchmark.leaderboard import rl_verdicts

    rows = []
    for fam, score, ci in [("PD", 1.0, (0.9, 1.1)), ("CTC", 0.2, (0.1, 0.3)), ("LyapunovFuzzyPD", 0.8, (0.7, 0.9)),
                           ("PPO", 0.9, (0.6, 1.2)), ("SAC", 0.4, (0.3, 0.5))]:
        rows.append({"env_id": "Planar2Track-v0", "condition": "nominal @10 ms", "family": fam, "reference": "PD",
                     "runs": 6, "failed": 0, "training_seeds": 3 if fam in ("PPO", "SAC") else pd.NA,
                     "score_mean": score, "ci_low": ci[0], "ci_high": ci[1], "rank": 0})
    board = pd.DataFrame(rows)
    board["rank"] = board["score_mean"].rank(method="min").astype(int)
    board["training_seeds"] = board["training_seeds"].astype("Int64")
    v = rl_verdicts(board, {"PPO", "SAC"}).iloc[0]
    assert v["best_rl"] == "SAC" and v["beats_pd"] and v["best_pure_rl"] == "SAC" and v["pure_beats_pd"]
    assert v["vs_paper"] == pytest.approx(0.5) and v["vs_ctc"] == pytest.approx(2.0)
    board.loc[board["family"] == "SAC", ["score_mean", "ci_low", "ci_high"]] = [0.95, 0.8, 1.1]
    board["rank"] = board["score_mean"].rank(method="min").astype(int)
    v = rl_verdicts(board, {"PPO", "SAC"}).iloc[0]
    assert v["best_rl"] == "PPO" and not v["beats_pd"]  # best by mean, but its CI reaches PD's 1
    assert rl_verdicts(board[~board["family"].isin(["PPO", "SAC"])], {"PPO", "SAC"}).empty


def test_rl_verdicts_separate_residual_from_pure_rl() -> None:
    from fuzzybench.benchmark.leaderboard import rl_verdicts

    rows = [{"env_id": "DirectDrive2Track-v0", "condition": "nominal @10 ms", "family": fam, "reference": "PD",
             "runs": 6, "failed": 0, "training_seeds": seeds, "score_mean": score, "ci_low": score * 0.9,
             "ci_high": score * 1.1, "rank": rank}
            for rank, (fam, score, seeds) in enumerate([("ResidualPPO+CTC", 0.05, 1), ("CTC", 0.09, pd.NA),
                                                        ("PD", 1.0, pd.NA), ("SAC", 2.0, 3)], start=1)]
    board = pd.DataFrame(rows)
    board["training_seeds"] = board["training_seeds"].astype("Int64")
    v = rl_verdicts(board, {"ResidualPPO+CTC", "SAC"}, residual_families={"ResidualPPO+CTC"}).iloc[0]
    assert v["best_rl"] == "ResidualPPO+CTC" and v["beats_pd"] and v["vs_ctc"] == pytest.approx(0.05 / 0.09)
    assert v["best_pure_rl"] == "SAC" and v["pure_score"] == 2.0 and not v["pure_beats_pd"]
