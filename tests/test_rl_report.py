"""fuzzybench.rl_report and models/evaluate.py on a tiny batched PPO model laid out as an installed one
(``<root>/models/ppo/Planar2Track-v0/s0``)."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import fuzzy_envs  # noqa: F401 - registers the ids
from baselines.rl import TrainSpec, train
from baselines.rl.config import preprocess
from fuzzybench import rl_report
from fuzzybench.policies import ROOT, policy_factory

ENV_ID = "Planar2Track-v0"
#: short episodes, domain randomisation (random references, a payload range): both curve settings exist
KW = {"control_dt": 0.01, "duration": 0.5, "trajectory": "random", "payload_kg": (0.0, 0.205)}
RESCALE = [{"gymnasium.wrappers.RescaleAction": {"min_action": -1.0, "max_action": 1.0}}]


@pytest.fixture(scope="module")
def root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A project folder with one installed model: PPO, 16 batched envs, 4096 steps, a curve every 2048."""
    base = tmp_path_factory.mktemp("rl_report")
    entry = {"n_timesteps": 4096, "n_envs": 16, "policy": "MlpPolicy", "policy_kwargs": "dict(net_arch=[16, 16])",
             "n_steps": 64, "batch_size": 256, "n_epochs": 1, "normalize": "dict(norm_obs=True, norm_reward=True)",
             "env_wrapper": RESCALE}  # fmt: skip
    run = train(TrainSpec(algo="ppo", env_id=ENV_ID, out=base / "run", config=preprocess("ppo", ENV_ID, entry),
                          env_kwargs=KW, progress_bar=False, tensorboard=False, backend="batched", save_freq=0,
                          curve_freq=2048, curve_seeds=4))  # fmt: skip
    dst = base / "models" / "ppo" / ENV_ID / "s0"
    dst.mkdir(parents=True)
    for name in ("model.zip", "vecnormalize.pkl", "metadata.json", "command.txt", "curve.csv"):
        shutil.copy2(run / name, dst / name)
    return base


def test_model_table_reads_metadata_and_curve(root: Path) -> None:
    table = rl_report.model_table(root)
    assert len(table) == 1
    row = table.iloc[0]
    folder = root / "models" / "ppo" / ENV_ID / "s0"
    meta = json.loads((folder / "metadata.json").read_text())
    curve = pd.read_csv(folder / "curve.csv")
    assert (row["family"], row["env_id"], row["seed"], row["algo"], row["residual_base"]) == (
        "PPO", ENV_ID, 0, "ppo", "")
    assert row["steps"] == meta["steps_done"] == 4096 and row["n_timesteps"] == 4096 and row["finished"]
    assert row["wall_time_s"] == meta["wall_time_s"] and row["steps_per_s"] == meta["steps_per_s"]
    assert curve["steps"].tolist() == [0, 2048, 4096]
    assert row["final_heldout_rms"] == curve["heldout"].iloc[-1]
    assert row["final_paper_rms"] == curve["paper"].iloc[-1]
    assert row["best_heldout_rms"] == curve["heldout"].min()
    assert row["best_heldout_steps"] == curve["steps"][curve["heldout"].idxmin()]
    # the same row from the folder itself (the logs/suite/... way); a folder without metadata is skipped
    unfinished = root / "other" / "ppo" / ENV_ID / "s1"
    unfinished.mkdir(parents=True)
    with pytest.warns(UserWarning, match="no metadata.json"):
        listed = rl_report.model_table([folder, unfinished])
    pd.testing.assert_frame_equal(listed, table)


def test_legacy_models_stay_out_of_the_table() -> None:
    names = set(rl_report.legacy_table(ROOT)["name"])
    table = rl_report.model_table(ROOT)
    assert not any(str(f).startswith(str(ROOT / "models" / "sac_planar2")) for f in table["folder"])
    assert names <= set(rl_report.LEGACY_MODELS)


def test_reference_scores_match_the_curve_evaluation(root: Path) -> None:
    from baselines.joint_control import PD
    from fuzzy_envs.evaluation import evaluate

    refs = rl_report.reference_scores(ENV_ID, KW, policies=["PD"], curve_seeds=4)
    assert refs["setting"].tolist() == ["heldout", "paper"] and refs["episodes"].tolist() == [4, 1]
    held = evaluate(PD.from_env, ENV_ID, [10**6 + k for k in range(4)], backend="batched",
                    **{**KW, "payload_kg": 0.205})
    assert math.isclose(refs["rms"].iloc[0], float(np.nanmean(held[["rms_j1", "rms_j2"]].to_numpy())))


def test_reference_scores_of_a_goal_conditioned_curve_run_on_the_plain_reach_env() -> None:
    from fuzzy_envs.evaluation import evaluate

    kw = {"goal_conditioned": True, "target": "random"}  # the SAC-HER training kwargs: pinv cannot read a Dict
    refs = rl_report.reference_scores("Planar2Reach-v0", kw, policies=["PseudoInverseIK"], curve_seeds=3)
    assert refs["setting"].tolist() == ["heldout", "paper"] and refs["failed"].tolist() == [0, 0]
    plain = evaluate(policy_factory("PseudoInverseIK"), "Planar2Reach-v0", [10**6 + k for k in range(3)],
                     backend="batched", target="random")
    assert math.isclose(refs["rms"].iloc[0], float(plain["e_avg"].mean()))


def test_learning_curve_figure_is_written(root: Path, tmp_path: Path) -> None:
    refs = {ENV_ID: rl_report.reference_scores(ENV_ID, KW, curve_seeds=4)}
    assert set(refs[ENV_ID]["policy"]) == {"PD", "CTC", "LyapunovFuzzyPD"}
    assert np.all(np.isfinite(refs[ENV_ID]["rms"]))
    paths = rl_report.plot_learning_curves(rl_report.discover(root), tmp_path / "out", refs)
    assert paths == [tmp_path / "out" / f"curves_{ENV_ID}.png"]
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_curve_title_names_each_env_kinds_metric_and_held_out_draw() -> None:
    tracking, arm = rl_report.curve_title(ENV_ID), rl_report.curve_title("Arm7PathTrack-v0")
    assert "RMS" in tracking and "payload" in tracking
    assert "e_avg" in arm and "random lines" in arm and "RMS" not in arm and "payload" not in arm
    reach = rl_report.curve_title("Planar2Reach-v0")
    assert "e_avg" in reach and "random targets" in reach and "random lines" not in reach


def test_rl_conditions_are_the_benchmarks_at_the_control_period() -> None:
    conds = rl_report.rl_conditions(ENV_ID, 0.01, quick=True)
    assert [c.name for c in conds][:2] == ["paper reference @10 ms", "nominal @10 ms"]
    assert all(c.env_kwargs["control_dt"] == 0.01 and c.env_kwargs["duration"] == 4.0 for c in conds)
    assert len(conds) == 6 and not conds[0].multi_seed and all(c.multi_seed for c in conds[1:])


@pytest.mark.slow
def test_sim_gap_one_seed(root: Path) -> None:
    gap = rl_report.sim_gap(root, quick=True, seeds=1)
    assert len(gap) == 6 and set(gap["model"]) == {"PPO@s0"}
    for col in ("rms_pybullet", "rms_batched", "rms_batched_1"):
        assert np.all(np.isfinite(gap[col])) and np.all(gap[col] > 0)
    assert np.all(np.abs(gap["rel_gap"]) < 1e-6) and np.all(np.abs(gap["rel_gap_1"]) < 1e-6)
    assert (gap[["failed_pybullet", "failed_batched"]] == 0).all().all()


@pytest.mark.slow
def test_evaluate_script_writes_the_four_files(root: Path, tmp_path: Path) -> None:
    out = tmp_path / "eval"
    proc = subprocess.run([sys.executable, str(ROOT / "models" / "evaluate.py"), "--quick", "--seeds", "1",
                           "--root", str(root), "--out", str(out)], capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert sorted(p.name for p in out.iterdir()) == ["curves_Planar2Track-v0.png", "models.csv", "results.md",
                                                     "sim_gap.csv"]
    assert len(pd.read_csv(out / "models.csv")) == 1 and len(pd.read_csv(out / "sim_gap.csv")) == 6
    text = (out / "results.md").read_text()
    assert "](curves_Planar2Track-v0.png)" in text and "PPO@s0" in text and "Legacy" not in text


def test_a_model_folder_path_is_a_policy_name(root: Path, tmp_path: Path) -> None:
    """``evaluate --policy <model folder>`` (how a sweep trial is scored) acts as ``SB3Policy.load`` of it; a
    path without ``metadata.json`` is an unknown policy that says so."""
    from baselines.rl import SB3Policy
    from fuzzy_envs.evaluation import evaluate

    folder = root / "models" / "ppo" / ENV_ID / "s0"
    kw = {"control_dt": 0.01, "duration": 0.3}
    by_path = evaluate(policy_factory(str(folder)), ENV_ID, [3], **kw)
    direct = evaluate(lambda env: SB3Policy.load(folder, env), ENV_ID, [3], **kw)
    timing = ["policy", "compute_mean_us", "compute_p99_us"]
    pd.testing.assert_frame_equal(by_path.drop(columns=timing), direct.drop(columns=timing))
    with pytest.raises(KeyError, match=r"not a model folder with metadata\.json"):
        policy_factory(str(tmp_path))


def test_a_residual_model_folder_path_acts_as_its_listed_policy() -> None:
    """A residual model folder given by path builds its base from the metadata: the same episode as the listed
    ``ResidualPPO+FuzzyPD@s0``."""
    from fuzzy_envs.evaluation import evaluate

    folder = ROOT / "models" / "residual_ppo_fuzzypd" / ENV_ID / "s0"
    if not (folder / "metadata.json").is_file():
        pytest.skip("the shipped residual model is not in this checkout")
    kw = {"control_dt": 0.01, "duration": 0.3}
    tables = [evaluate(policy_factory(name), ENV_ID, [4], **kw).drop(columns=["policy", "compute_mean_us",
                                                                              "compute_p99_us"])
              for name in (str(folder), "ResidualPPO+FuzzyPD@s0")]
    pd.testing.assert_frame_equal(*tables)
