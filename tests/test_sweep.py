"""fuzzybench.sweep on two tiny PPO trials of the suite's Planar2Track-v0 run (batched training, PyBullet scoring)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fuzzybench import cli, rl_suite, sweep

pytest.importorskip("stable_baselines3")

from baselines.rl.training import curve_metric
from fuzzy_envs.evaluation import evaluate
from fuzzybench.policies import policy_factory

ENV_ID = "Planar2Track-v0"
TINY = {"n_envs": 16, "n_steps": 64, "batch_size": 256, "n_epochs": 1, "policy_kwargs": "dict(net_arch=[16, 16])"}
SHORT = {"duration": 0.3}


def _train(argv: list[str]) -> int:
    return cli.run_command("train", argv)


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, pd.DataFrame]:
    root = tmp_path_factory.mktemp("sweep")
    trials = [sweep.Trial("a", TINY), sweep.Trial("b", {**TINY, "gamma": 0.9})]
    return root, sweep.run("PPO", ENV_ID, trials, 1024, _train, n_seeds=2, root=root, env_kwargs=SHORT)


def test_trials_train_with_their_overrides_and_are_scored(swept: tuple[Path, pd.DataFrame]) -> None:
    root, table = swept
    assert table["trial"].tolist() == ["a", "b"]
    assert (table["steps"] >= 1024).all() and (table["wall_time_s"] > 0).all()
    assert np.isfinite(table[["heldout", "paper", "paper_unloaded"]].to_numpy()).all()
    assert (table[["heldout_failed", "paper_failed", "paper_unloaded_failed"]] == 0).all().all()
    gammas = [json.loads((root / "ppo" / ENV_ID / t / "metadata.json").read_text())["hyperparams"]["gamma"]
              for t in "ab"]
    assert gammas == [0.95, 0.9]  # the suite entry's, then the override
    assert json.loads(table["overrides"].iloc[1])["gamma"] == 0.9
    written = sweep.table_file("PPO", ENV_ID, root, SHORT)  # a sweep with env kwargs: its own table
    assert written.name.startswith("sweep_duration-") and not (written.parent / "sweep.csv").exists()
    pd.testing.assert_frame_equal(pd.read_csv(written), table, check_dtype=False)


def test_a_finished_trial_is_scored_again_not_retrained(swept: tuple[Path, pd.DataFrame]) -> None:
    root, table = swept
    model = root / "ppo" / ENV_ID / "a" / "model.zip"
    before = model.stat().st_mtime_ns
    again = sweep.run("PPO", ENV_ID, [sweep.Trial("a", TINY)], 1024, _train, n_seeds=2, root=root, env_kwargs=SHORT)
    assert model.stat().st_mtime_ns == before
    assert again["trial"].tolist() == ["b", "a"]  # b kept, a's row replaced by its new scoring
    cols = ["heldout", "paper", "steps"]
    pd.testing.assert_frame_equal(again[again.trial == "a"][cols].reset_index(drop=True),
                                  table[table.trial == "a"][cols].reset_index(drop=True))
    refused = {"trained for 1024 steps, the sweep asks 2048": (2048, 0, SHORT, TINY),
               "training seed 0, the sweep asks 1": (1024, 1, SHORT, TINY),
               "env kwargs": (1024, 0, {"duration": 0.4}, TINY),
               "gamma=0.95, the trial asks 0.9": (1024, 0, SHORT, {**TINY, "gamma": 0.9})}
    for message, (steps, seed, kw, over) in refused.items():
        with pytest.raises(ValueError, match=message):
            sweep.run("PPO", ENV_ID, [sweep.Trial("a", over)], steps, _train, seed=seed, n_seeds=2, root=root,
                      env_kwargs=kw)
    assert model.stat().st_mtime_ns == before


def test_the_unloaded_paper_reference_is_scored_where_the_paper_setting_has_a_payload() -> None:
    for env_id in ("Planar2Track-v0", "DirectDrive2Track-v0", "ScaraTrack-v0"):
        settings = sweep.sweep_settings(rl_suite.training_kwargs(env_id))
        assert settings["paper"]["payload_kg"] > 0, env_id
        assert settings["paper_unloaded"] == {**settings["paper"], "payload_kg": 0.0}
    assert list(sweep.sweep_settings(rl_suite.training_kwargs("Planar2PathTrack-v0"))) == ["heldout", "paper"]
    assert "paper_unloaded" not in sweep.sweep_settings({**rl_suite.training_kwargs(ENV_ID), "payload_kg": 0.0})


def test_a_residual_sweep_scores_its_base_alone_in_the_same_settings(tmp_path: Path) -> None:
    table = sweep.run("ResidualPPO+CTC", "DirectDrive2Track-v0", [sweep.Trial("f", TINY)], 1024, _train,
                      n_seeds=2, root=tmp_path, env_kwargs=SHORT)
    assert table["trial"].tolist() == ["base:CTC", "f"]
    base, trial = table.iloc[0], table.iloc[1]
    assert base["steps"] == 0 and trial["steps"] >= 1024
    cols = ["heldout", "paper", "paper_unloaded"]
    assert np.isfinite(table[cols].to_numpy()).all()
    assert not np.allclose(base[cols].to_numpy(float), trial[cols].to_numpy(float))  # the correction acts
    unloaded = sweep.sweep_settings({**rl_suite.training_kwargs("DirectDrive2Track-v0"), **SHORT})["paper_unloaded"]
    ctc = evaluate(policy_factory("CTC"), "DirectDrive2Track-v0", [0], **unloaded)  # the one deterministic episode
    assert base["paper_unloaded"] == pytest.approx(curve_metric(ctc), rel=1e-12)


def test_an_unfinished_trial_without_checkpoints_is_refused_and_names_round_trip(tmp_path: Path) -> None:
    folder = sweep.trial_folder("PPO", ENV_ID, sweep.Trial("x"), tmp_path)
    folder.mkdir(parents=True)
    (folder / "model.zip").write_bytes(b"")  # a run killed before its first checkpoint
    with pytest.raises(ValueError, match="unfinished trial without checkpoints"):
        sweep.run("PPO", ENV_ID, [sweep.Trial("x", TINY)], 1024, _train, n_seeds=2, root=tmp_path)
    table = pd.DataFrame({"trial": ["NA", "b001"], "overrides": ["{}", "{}"], "heldout": [0.1, np.nan]})
    table.to_csv(tmp_path / "t.csv", index=False)
    back = sweep._read_table(tmp_path / "t.csv")
    assert back["trial"].tolist() == ["NA", "b001"] and np.isnan(back["heldout"].iloc[1])


def test_a_sweep_with_other_training_kwargs_writes_its_own_table(tmp_path: Path) -> None:
    assert sweep.table_file("PPO", ENV_ID, tmp_path) == tmp_path / "ppo" / ENV_ID / "sweep.csv"
    named = sweep.table_file("PPO", ENV_ID, tmp_path, {"trajectory": "random_wide", "payload_kg": (0.0, 0.5)})
    assert named == tmp_path / "ppo" / ENV_ID / "sweep_payload_kg--0.0-0.5-_trajectory-random_wide.csv"


def test_a_run_without_a_recorded_correction_cost_was_trained_at_cost_zero() -> None:
    meta = {"n_timesteps": 10, "seed": 0, "env_kwargs": {}, "hyperparams": {},
            "residual": {"base": "baselines.joint_control.PD", "fraction": 0.2}}  # fmt: skip
    assert sweep._trained_as(meta, sweep.Trial("c", {"residual_cost": 0.0}), 10, 0, {}) == []
    assert sweep._trained_as(meta, sweep.Trial("c", {"residual_cost": 0.2}), 10, 0, {}) == [
        "residual_cost=0.0, the trial asks 0.2"]
    meta["residual"]["cost"] = 0.2
    assert sweep._trained_as(meta, sweep.Trial("c", {"residual_cost": 0.2}), 10, 0, {}) == []


def test_bad_sweeps_are_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert sweep.parse_trial(["g", "gamma:0.98", "normalize:dict(norm_obs=True)"]) == sweep.Trial(
        "g", {"gamma": 0.98, "normalize": "dict(norm_obs=True)"})
    with pytest.raises(ValueError, match="key:value"):
        sweep.parse_trial(["g", "gamma=0.98"])
    for bad in ("../x", "001", "sweep.csv", ""):
        with pytest.raises(ValueError, match="trial name must be a letter"):
            sweep.Trial(bad)
    with pytest.raises(ValueError, match="n_timesteps is the sweep's budget"):
        sweep.parse_trial(["g", "n_timesteps:10"])
    with pytest.raises(ValueError, match="steps must be a positive integer"):
        sweep.trial_argv("PPO", ENV_ID, sweep.Trial("a"), 0)
    with pytest.raises(ValueError, match="seed must be an integer >= 0"):
        sweep.trial_argv("PPO", ENV_ID, sweep.Trial("a"), 10, seed=-1)
    with pytest.raises(ValueError, match=r"\['residual_fraction'\] applies to a residual family, not 'PPO'"):
        sweep.trial_argv("PPO", ENV_ID, sweep.Trial("f", {"residual_fraction": 0.1}), 10)
    argv = sweep.trial_argv("ResidualPPO+FuzzyPD", ENV_ID, sweep.Trial("f", {"residual_fraction": 0.1}), 10)
    assert argv[argv.index("--residual-fraction") + 1] == "0.1" and "--hyperparams" not in argv
    argv = sweep.trial_argv("ResidualPPO+FuzzyPD", ENV_ID, sweep.Trial("f", {"residual_fraction": [0.2, 0.05]}), 10)
    i = argv.index("--residual-fraction")
    assert argv[i + 1:i + 3] == ["0.2", "0.05"] and (len(argv) == i + 3 or argv[i + 3].startswith("--"))
    argv = sweep.trial_argv("ResidualPPO+FuzzyPD", ENV_ID, sweep.Trial("c", {"residual_cost": 0.2}), 10)
    assert argv[argv.index("--residual-cost") + 1] == "0.2" and "--hyperparams" not in argv
    with pytest.raises(ValueError, match="trial names must differ"):
        sweep.run("PPO", ENV_ID, [sweep.Trial("a"), sweep.Trial("a")], 10, _train, root=tmp_path)
    assert not any(tmp_path.iterdir())  # nothing written by a refused sweep
    assert cli.main(["sweep", "PPO9", ENV_ID, "--steps", "10", "--trial", "a"]) == 2
    assert "unknown RL family 'PPO9'" in capsys.readouterr().err


def test_condition_scores_are_normalised_to_pd_and_refuse_bad_input(monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib

    cond = importlib.import_module("fuzzybench.benchmark.conditions")  # the module (the package exports a function)
    real = cond.conditions
    monkeypatch.setattr(cond, "conditions", lambda envs, quick: [  # two short conditions keep it fast
        cond.Setting(s.name, s.env_id, {**s.env_kwargs, "duration": 0.5}, s.draws) for s in real(envs, quick)
        if s.name in ("paper reference @10 ms", "random references @10 ms")])
    table = sweep.condition_scores("DirectDrive2Track-v0", ["CTC"], n_seeds=2)
    assert list(table.index) == ["paper reference @10 ms", "random references @10 ms"]
    assert list(table.columns) == ["PD", "CTC"] and np.allclose(table["PD"], 1.0)
    assert (table["CTC"] < 1).all()  # the nominal-model CTC beats PD here
    with pytest.raises(KeyError, match="unknown policy 'NoSuch'"):
        sweep.condition_scores("DirectDrive2Track-v0", ["NoSuch"])
    with pytest.raises(ValueError, match="tracking envs"):
        sweep.condition_scores("Planar2Reach-v0", ["PD"])
    with pytest.raises(ValueError, match="n_seeds must be an integer >= 1, got 0"):
        sweep.condition_scores("DirectDrive2Track-v0", ["PD"], n_seeds=0)


def test_score_conditions_script_refuses_an_unknown_policy_and_writes_nothing(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "score_conditions", Path(__file__).resolve().parent.parent / "scripts" / "score_conditions.py")
    assert spec is not None and spec.loader is not None
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    out = tmp_path / "t.csv"
    assert script.main(["DirectDrive2Track-v0", "NoSuch", "--csv", str(out)]) == 2
    assert "unknown policy 'NoSuch'" in capsys.readouterr().err and not out.exists()
