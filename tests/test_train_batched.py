"""Training on the batched backend (``--backend batched``): SB3 unchanged on fuzzy_envs.vector, and the saved
model loads with SB3Policy against the PyBullet env."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import gymnasium as gym
import pytest
import yaml

import fuzzy_envs  # noqa: F401 - registers the ids
from baselines import SB3Policy
from baselines.rl.config import preprocess
from fuzzy_envs.evaluation import evaluate
from fuzzybench.train import TrainArgs, build_spec

ROOT = Path(__file__).resolve().parent.parent
ENV_KW = {"control_dt": 0.01, "duration": 0.5}
ENTRY = {
    "n_timesteps": 2000,
    "policy": "MlpPolicy",
    "n_steps": 32,
    "batch_size": 256,
    "n_epochs": 1,
    "policy_kwargs": "dict(net_arch=[16, 16])",
    "normalize": "dict(norm_obs=True, norm_reward=True)",
    "env_wrapper": [{"gymnasium.wrappers.RescaleAction": {"min_action": -1.0, "max_action": 1.0}}],
    "monitor_kwargs": "dict(info_keywords=('error',))",
}


def _load_train():
    spec = importlib.util.spec_from_file_location("train_script_batched", ROOT / "scripts" / "train.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["train_script_batched"] = module
    spec.loader.exec_module(module)
    return module


def _conf(tmp_path: Path, **extra) -> Path:
    path = tmp_path / "ppo.yml"
    path.write_text(yaml.safe_dump({"Planar2Track-v0": {**ENTRY, **extra}}), encoding="utf-8")
    return path


def test_ppo_on_batched_backend_loads_against_pybullet(tmp_path: Path) -> None:
    out = tmp_path / "run"
    argv = ["--algo", "ppo", "--env", "Planar2Track-v0", "--conf-file", str(_conf(tmp_path)), "--backend", "batched",
            "--n-envs", "64", "--out", str(out), "--env-kwargs", "control_dt:0.01", "duration:0.5", "--no-progress",
            "--no-tensorboard", "--save-freq", "1024"]  # fmt: skip
    assert _load_train().main(argv) == 0
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["backend"] == "batched" and meta["vec_env"] == "SB3VecEnv" and meta["n_envs"] == 64
    assert meta["steps_done"] >= 2000 and meta["normalize"]
    assert (out / "checkpoints").is_dir() and list((out / "monitor").glob("*.csv"))
    env = gym.make("Planar2Track-v0", **ENV_KW)
    try:
        policy = SB3Policy.load(out, env)
        row = evaluate(policy, env, seeds=[0]).iloc[0]
    finally:
        env.close()
    assert row["steps"] == env.unwrapped.max_episode_steps and not row["failed"]
    assert 0.0 < row["rms_j1"] < 1.0  # a finite tracking error [rad]


def test_backend_key_in_yaml(tmp_path: Path) -> None:
    cfg = preprocess("ppo", "Planar2Track-v0", {**ENTRY, "backend": "batched", "n_envs": 8})
    assert cfg.backend == "batched" and cfg.n_envs == 8 and "backend" not in cfg.model_kwargs
    assert preprocess("ppo", "Planar2Track-v0", ENTRY).backend == "pybullet"
    with pytest.raises(ValueError, match="backend must be one of"):
        preprocess("ppo", "Planar2Track-v0", {**ENTRY, "backend": "gpu"})
    spec = build_spec(TrainArgs(algo="ppo", env="Planar2Track-v0", conf_file=_conf(tmp_path, backend="batched"),
                                out=tmp_path / "x"), "test")  # fmt: skip
    assert spec.backend == "batched"
    spec = build_spec(TrainArgs(algo="ppo", env="Planar2Track-v0", conf_file=_conf(tmp_path, backend="batched"),
                                out=tmp_path / "x", backend="pybullet"), "test")  # fmt: skip
    assert spec.backend == "pybullet"  # the flag wins over the file


@pytest.mark.parametrize(("argv", "message"), [
    (["--env", "WireDiggerTrack-v0"], "no batched env"),
    (["--env", "Planar2Track-v0", "--residual-base", "NoSuchPolicy"], "unknown residual base policy"),
])  # fmt: skip
def test_batched_refusals_write_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv, message) -> None:
    out = tmp_path / "run"
    args = ["--algo", "ppo", *argv, "--backend", "batched", "--out", str(out), "--no-progress", "--no-tensorboard"]
    assert _load_train().main(args) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("kwarg", ["nominal_fraction:0.3", "payload_kg:(0.0,0.5)"])
def test_batched_only_env_kwargs_refused_on_pybullet(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                     kwarg: str) -> None:
    """The batched envs' training extensions (a nominal-episode share, a payload range) are refused on the
    PyBullet backend before anything is written, naming the kwarg and the backend it needs."""
    out = tmp_path / "run"
    args = ["--algo", "ppo", "--env", "Planar2Track-v0", "--conf-file", str(_conf(tmp_path)), "--out", str(out),
            "--env-kwargs", "control_dt:0.01", kwarg, "--no-progress", "--no-tensorboard"]
    assert _load_train().main(args) == 2
    err = capsys.readouterr().err
    assert kwarg.split(":")[0] in err and "need backend 'batched'" in err
    assert not out.exists()


def test_single_env_kwargs_leave_out_the_nominal_share() -> None:
    from baselines.rl.training import curve_settings, single_env_kwargs

    kw = {"trajectory": "random", "payload_kg": (0.0, 0.5), "nominal_fraction": 0.3, "control_dt": 0.01}
    assert single_env_kwargs(kw) == {"trajectory": "random", "payload_kg": 0.5, "control_dt": 0.01}
    assert "nominal_fraction" not in curve_settings(kw)["heldout"]
    gym.make("DirectDrive2Track-v0", **single_env_kwargs(kw)).close()  # the single env takes them
