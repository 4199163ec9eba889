"""The RL suite (fuzzybench.rl_suite): every entry is a valid training command, models are found where the
suite installs them, and an unfinished run is never installed."""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

from fuzzybench import rl_suite
from fuzzybench.cli import train_args
from fuzzybench.policies import RL_FAMILIES, discover_models
from fuzzybench.train import build_spec


@pytest.mark.parametrize(("family", "env_id"), list(rl_suite.SUITE))
def test_every_suite_entry_is_a_valid_training_command(family: str, env_id: str, tmp_path: Path) -> None:
    argv = rl_suite.train_argv(family, env_id, 2, out=tmp_path / "run")
    spec = build_spec(train_args(argv), "test")  # validates YAML entry, env kwargs, residual base; writes nothing
    assert spec.backend == "batched" and spec.resume and spec.curve_freq > 0
    share = rl_suite.entry(family, env_id).nominal_fraction
    mixture = {"nominal_fraction": share} if share else {}
    assert dict(spec.env_kwargs) == {**rl_suite.training_kwargs(env_id), **mixture}
    assert spec.seed == 2 and spec.config.n_timesteps >= 100_000
    assert (spec.residual is not None) == (RL_FAMILIES[family][1] is not None)
    assert not (tmp_path / "run").exists()


def test_the_afc_residual_entry_is_the_ctc_one_plus_the_error_integral(monkeypatch: pytest.MonkeyPatch) -> None:
    # residual_ppo_afc_batched.yml is a copy of residual_ppo_batched.yml's entry with error_integral added (its
    # header says so): a change to the shared settings must reach both files. The suite's CTC entry adds the same
    # error integral by a hyperparameter override, so the two trained configurations are equal, and without the
    # override the CTC one is the AFC one less the integral
    def cfg(family: str) -> dict:
        spec = build_spec(train_args(rl_suite.train_argv(family, "DirectDrive2Track-v0", 0, out=Path("x"))), "t")
        return json.loads(json.dumps(spec.config.saved, default=str))
    afc, ctc = cfg("ResidualPPO+AFC"), cfg("ResidualPPO+CTC")
    assert afc["error_integral"] == ctc["error_integral"] == 0.5
    assert afc == ctc
    key = ("ResidualPPO+CTC", "DirectDrive2Track-v0")
    monkeypatch.setitem(rl_suite.SUITE, key, dataclasses.replace(rl_suite.SUITE[key], hyperparams=()))
    bare = cfg("ResidualPPO+CTC")
    assert "error_integral" not in bare
    afc.pop("error_integral")
    assert afc == bare


def test_shipped_models_have_the_budget_and_hyperparameters_their_suite_command_trains() -> None:
    # the command a shipped model's folder is retrained with must train what is shipped: same budget and the same
    # YAML entry (n_timesteps aside: a continued model recorded its first budget), so a changed entry (SAC's
    # network size) cannot sit beside models trained with the old one
    shipped = 0
    for (family, env_id) in rl_suite.SUITE:
        for seed_dir in sorted(rl_suite.folder(family, env_id, 0).parent.glob("s*")):
            meta = json.loads((seed_dir / "metadata.json").read_text())
            seed = int(seed_dir.name[1:])
            spec = build_spec(train_args(rl_suite.train_argv(family, env_id, seed, out=seed_dir.parent / "x")), "t")
            assert int(meta["n_timesteps"]) == int(spec.config.n_timesteps), (family, env_id, seed)
            assert int(meta["steps_done"]) >= int(meta["n_timesteps"]), (family, env_id, seed)
            trained = {k: v for k, v in meta["hyperparams"].items() if k != "n_timesteps"}
            entry = {k: v for k, v in json.loads(json.dumps(spec.config.saved, default=str)).items()
                     if k != "n_timesteps"}  # fmt: skip
            assert trained == entry, (family, env_id, seed)
            assert meta.get("error_integral") == spec.config.error_integral, (family, env_id, seed)
            kwargs = json.loads(json.dumps(dict(spec.env_kwargs)))  # the randomisation (and nominal share) trained
            assert meta["env_kwargs"] == kwargs, (family, env_id, seed)
            if spec.residual is not None:  # the residual's bound and correction cost are flags, not YAML
                res = meta["residual"]
                assert json.loads(json.dumps(spec.residual.fraction)) == res["fraction"], (family, env_id, seed)
                assert float(res.get("cost", 0.0)) == spec.residual.cost, (family, env_id, seed)
                assert float(res.get("deadzone", 0.0)) == spec.residual.deadzone, (family, env_id, seed)
            shipped += 1
    if shipped == 0:
        pytest.skip("no shipped suite models in this checkout")


def test_on_policy_tracking_runs_train_the_issue_budget_and_an_entry_budget_is_passed(
        monkeypatch: pytest.MonkeyPatch) -> None:
    for (family, env_id), e in rl_suite.SUITE.items():
        if e.algo == "ppo" and env_id in rl_suite.TRACKING_ENVS:  # >= 20 M env steps per on-policy model
            spec = build_spec(train_args(rl_suite.train_argv(family, env_id, 0, out=Path("x"))), "t")
            assert int(spec.config.n_timesteps) >= 20_000_000, (family, env_id)
    key = ("ResidualPPO+AFC", "DirectDrive2Track-v0")
    monkeypatch.setitem(rl_suite.SUITE, key, dataclasses.replace(rl_suite.SUITE[key], n_timesteps=3_000_000))
    argv = rl_suite.train_argv(*key, 0)
    assert argv[-2:] == ["--n-timesteps", "3000000"]
    assert int(build_spec(train_args(argv), "t").config.n_timesteps) == 3_000_000
    key = ("ResidualPPO+CTC", "DirectDrive2Track-v0")
    monkeypatch.setitem(rl_suite.SUITE, key, dataclasses.replace(rl_suite.SUITE[key], residual_cost=5.0))
    spec = build_spec(train_args(rl_suite.train_argv(*key, 0, out=Path("x"))), "t")
    assert spec.residual is not None and spec.residual.cost == 5.0  # an entry's correction cost reaches the run
    monkeypatch.setitem(rl_suite.SUITE, key, dataclasses.replace(rl_suite.SUITE[key], nominal_fraction=0.25))
    spec = build_spec(train_args(rl_suite.train_argv(*key, 0, out=Path("x"))), "t")
    assert spec.env_kwargs["nominal_fraction"] == 0.25  # and its share of nominal episodes
    monkeypatch.setitem(rl_suite.SUITE, key, dataclasses.replace(rl_suite.SUITE[key], residual_deadzone=0.2))
    spec = build_spec(train_args(rl_suite.train_argv(*key, 0, out=Path("x"))), "t")
    assert spec.residual is not None and spec.residual.deadzone == 0.2  # and its dead zone
    monkeypatch.setitem(rl_suite.SUITE, key, dataclasses.replace(rl_suite.SUITE[key], hyperparams=(("gamma", 0.9),)))
    spec = build_spec(train_args(rl_suite.train_argv(*key, 0, out=Path("x"))), "t")
    assert spec.config.saved["gamma"] == 0.9  # and its overrides of the YAML entry


def test_training_kwargs_randomise_every_benchmark_factor() -> None:
    kw = rl_suite.training_kwargs("DirectDrive2Track-v0")
    assert kw == {"control_dt": 0.01, "trajectory": "random", "payload_kg": (0.0, 0.5), "plant_perturbation": 0.2,
                  "torque_disturbance": 1.0, "sensor_noise": 1e-3, "random_initial_error": 0.02}
    with pytest.raises(ValueError, match="WireDiggerTrack-v0"):
        rl_suite.training_kwargs("WireDiggerTrack-v0")


def test_unknown_entries_are_refused_with_the_known_ones() -> None:
    with pytest.raises(KeyError, match="known: PPO Planar2Track-v0"):
        rl_suite.entry("PPO", "WireDiggerDig-v0")
    with pytest.raises(ValueError, match="seed"):
        rl_suite.folder("PPO", "Planar2Track-v0", -1)
    with pytest.raises(KeyError, match="unknown RL family"):
        rl_suite.folder("A2C", "Planar2Track-v0", 0)


def _fake_run(folder: Path, **meta: object) -> None:
    folder.mkdir(parents=True)
    for name in ("model.zip", "vecnormalize.pkl", "command.txt", "curve.csv"):
        (folder / name).write_text(name)
    (folder / "checkpoints").mkdir()
    base = {"algo": "ppo", "env_id": "Planar2Track-v0", "obs_layout": {}, "control_dt": 0.01,
            "env_kwargs": {"control_dt": 0.01, "trajectory": "random"},
            "n_timesteps": 100, "steps_done": 100, "interrupted": False}
    (folder / "metadata.json").write_text(json.dumps({**base, **meta}))


def test_install_copies_a_finished_run_and_refuses_an_unfinished_one(tmp_path: Path,
                                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(rl_suite, "LOGS", tmp_path / "logs")
    monkeypatch.setattr(rl_suite, "MODELS", tmp_path / "models")
    src = rl_suite.folder("PPO", "Planar2Track-v0", 0, tmp_path / "logs")
    _fake_run(src, steps_done=40)
    with pytest.raises(ValueError, match="not finished"):
        rl_suite.install("PPO", "Planar2Track-v0", 0)
    assert not (tmp_path / "models").exists()
    shutil.rmtree(src)
    _fake_run(src)
    dst = rl_suite.install("PPO", "Planar2Track-v0", 0)
    assert dst == tmp_path / "models" / "ppo" / "Planar2Track-v0" / "s0"
    assert sorted(p.name for p in dst.iterdir()) == sorted(rl_suite.SHIPPED_FILES)  # no checkpoints
    found = discover_models(tmp_path)
    assert found["PPO@s0"] == ({"Planar2Track-v0": "models/ppo/Planar2Track-v0/s0"}, None, ("Planar2Track-v0",),
                               {"control_dt": 0.01})
    assert rl_suite.install("PPO", "Planar2Track-v0", 0) == dst  # re-install replaces it
    assert [p.name for p in dst.parent.iterdir()] == ["s0"]


def test_discovery_skips_unfinished_folders_and_names_residual_bases(tmp_path: Path) -> None:
    (tmp_path / "models" / "residual_ppo_sofc" / "ScaraTrack-v0" / "s1").mkdir(parents=True)  # no metadata
    _fake_run(tmp_path / "models" / "residual_ppo_sofc" / "ScaraTrack-v0" / "s3", env_id="ScaraTrack-v0")
    found = discover_models(tmp_path)
    assert list(found) == ["ResidualPPO+SOFC@s3"]
    assert found["ResidualPPO+SOFC@s3"][1] == "SelfOrganizingFuzzy"


def test_a_model_at_the_env_default_period_needs_no_control_dt(tmp_path: Path) -> None:
    _fake_run(tmp_path / "models" / "ppo_path" / "Planar2PathTrack-v0" / "s0", env_id="Planar2PathTrack-v0",
              control_dt=0.02, env_kwargs={"path": "random_line"})
    assert discover_models(tmp_path)["PPO-path@s0"][3] == {}  # runs in the path env's own conditions


def test_one_policy_name_covers_a_family_seed_on_every_env(tmp_path: Path) -> None:
    for env in ("Planar2Track-v0", "ScaraTrack-v0"):
        _fake_run(tmp_path / "models" / "sac" / env / "s1", env_id=env)
    folders, base, envs, need = discover_models(tmp_path)["SAC@s1"]
    assert folders == {env: f"models/sac/{env}/s1" for env in ("Planar2Track-v0", "ScaraTrack-v0")}
    assert envs == ("Planar2Track-v0", "ScaraTrack-v0") and need == {"control_dt": 0.01} and base is None
    _fake_run(tmp_path / "models" / "sac" / "Planar2PathTrack-v0" / "s1", env_kwargs={})
    with pytest.raises(ValueError, match="share their control period"):
        discover_models(tmp_path)


def test_reach_models_train_goal_conditioned_and_score_on_the_plain_reach_conditions(tmp_path: Path) -> None:
    from fuzzybench.benchmark.conditions import KINEMATIC_REACH, conditions, plan
    from fuzzybench.policies import PolicyEntry

    for env in KINEMATIC_REACH:
        assert rl_suite.training_kwargs(env) == {"goal_conditioned": True, "target": "random"}
        assert rl_suite.entry("SAC-HER", env).algo == "sac"
    _fake_run(tmp_path / "models" / "sac_her" / "Arm7Reach-v0" / "s0", env_id="Arm7Reach-v0", algo="sac",
              control_dt=0.02, env_kwargs={"goal_conditioned": True, "target": "random"})
    _, base, envs, need = discover_models(tmp_path)["SAC-HER@s0"]
    assert envs == ("Arm7Reach-v0",) and need == {} and base is None
    tasks = plan(conditions(["Arm7Reach-v0"], quick=True), {"SAC-HER@s0": PolicyEntry(None, envs, need)}, (0, 1))
    assert sorted(t.condition for t in tasks) == ["paper reference", "random targets"]  # the flat env's conditions


def test_reopen_continues_an_installed_model_once_the_budget_is_raised(tmp_path: Path,
                                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    import pandas as pd

    from baselines.rl import TrainSpec, read_metadata, train
    from baselines.rl.config import preprocess

    monkeypatch.setattr(rl_suite, "LOGS", tmp_path / "logs")
    monkeypatch.setattr(rl_suite, "MODELS", tmp_path / "models")
    kw = {"control_dt": 0.01, "duration": 0.5}

    def spec(out: Path, n: int, resume: bool) -> TrainSpec:
        hyper = {"n_timesteps": n, "n_envs": 16, "policy": "MlpPolicy", "policy_kwargs": "dict(net_arch=[16, 16])",
                 "n_steps": 64, "batch_size": 256, "n_epochs": 1, "normalize": "dict(norm_obs=True)",
                 "env_wrapper": [{"gymnasium.wrappers.RescaleAction": {"min_action": -1.0, "max_action": 1.0}}]}
        return TrainSpec(algo="ppo", env_id="Planar2Track-v0", out=out, config=preprocess("ppo", "Planar2Track-v0",
                         hyper), env_kwargs=kw, progress_bar=False, tensorboard=False, backend="batched",
                         save_freq=0, curve_freq=1024, curve_seeds=2, resume=resume)  # fmt: skip

    installed = rl_suite.folder("PPO", "Planar2Track-v0", 0)
    train(spec(installed, 1024, resume=False))  # stands for an installed suite model
    logs = rl_suite.reopen("PPO", "Planar2Track-v0", 0)
    assert logs == rl_suite.folder("PPO", "Planar2Track-v0", 0, tmp_path / "logs")
    ckpt = logs / "checkpoints" / "step_000001024"
    assert (ckpt / "model.zip").read_bytes() == (installed / "model.zip").read_bytes()
    with pytest.raises(ValueError, match="not empty"):  # never over a run
        rl_suite.reopen("PPO", "Planar2Track-v0", 0)
    with pytest.raises(ValueError, match="raise n_timesteps"):  # the budget not raised: nothing to continue
        train(spec(logs, 1024, resume=True))
    train(spec(logs, 2048, resume=True))
    meta = read_metadata(logs)[1]
    assert meta["steps_done"] == 2048 and [r["from_steps"] for r in meta["resumed"]] == [1024]
    assert pd.read_csv(logs / "curve.csv")["steps"].tolist() == [0, 1024, 2048]
    assert read_metadata(installed)[1]["steps_done"] == 1024  # the installed copy is untouched until --install
