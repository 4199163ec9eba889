"""The held-out learning curve (``curve_freq``: HeldOutCurveCallback, curve_settings, curve_score) and ``resume``
(latest_checkpoint, _resume) of baselines.rl.training, on tiny batched PPO runs."""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

import fuzzy_envs  # noqa: F401 - registers the ids
from baselines.rl import TrainSpec, read_metadata, train
from baselines.rl import callbacks as rl_callbacks
from baselines.rl.config import preprocess
from baselines.rl.training import RESUME_SEED_STRIDE, curve_settings, latest_checkpoint, randomises

ENV_ID = "Planar2Track-v0"
KW = {"control_dt": 0.01, "duration": 0.5}
#: domain randomisation: random references and a payload range (batched only, probed at its upper end)
DR_KW = {**KW, "trajectory": "random", "payload_kg": (0.0, 0.5)}
RESCALE = [{"gymnasium.wrappers.RescaleAction": {"min_action": -1.0, "max_action": 1.0}}]
N_ENVS = 16  # × n_steps 64 = 1024 env steps per PPO rollout


def entry(n_timesteps: int, **extra: Any) -> dict[str, Any]:
    return {"n_timesteps": n_timesteps, "n_envs": N_ENVS, "policy": "MlpPolicy",
            "policy_kwargs": "dict(net_arch=[16, 16])", "n_steps": 64, "batch_size": 256, "n_epochs": 1,
            "normalize": "dict(norm_obs=True, norm_reward=True)", "env_wrapper": RESCALE, **extra}  # fmt: skip


def spec(out: Path, n_timesteps: int, env_kwargs: dict[str, Any] | None = None, **kw: Any) -> TrainSpec:
    hyper = kw.pop("hyper", {})
    return TrainSpec(algo="ppo", env_id=ENV_ID, out=out, config=preprocess("ppo", ENV_ID, entry(n_timesteps, **hyper)),
                     env_kwargs=KW if env_kwargs is None else env_kwargs, progress_bar=False, tensorboard=False,
                     backend="batched", **{"save_freq": 0, "curve_seeds": 2, **kw})  # fmt: skip


def listing(folder: Path) -> dict[str, float]:
    return {str(p.relative_to(folder)): p.stat().st_mtime for p in sorted(folder.rglob("*"))}


def test_curve_csv_rows_from_zero_to_n_timesteps(tmp_path: Path) -> None:
    out = train(spec(tmp_path / "run", 2048, DR_KW, curve_freq=1024))
    curve = pd.read_csv(out / "curve.csv")
    assert list(curve.columns) == ["steps", "wall_s", "heldout", "paper"]
    assert curve["steps"].tolist() == [0, 1024, 2048]
    assert np.all(np.isfinite(curve.to_numpy(float)))
    assert np.all(curve[["heldout", "paper"]].to_numpy() > 0)  # RMS tracking errors [rad]
    assert curve["wall_s"].iloc[0] >= 0 and np.all(np.diff(curve["wall_s"]) > 0)
    meta = read_metadata(out)[1]
    assert meta["steps_done"] == 2048 and meta["env_kwargs"]["payload_kg"] == [0.0, 0.5]


def test_curve_settings_of_domain_randomisation() -> None:
    settings = curve_settings({**DR_KW, "sensor_noise": 0.01})
    assert settings == {
        "heldout": {**KW, "trajectory": "random", "payload_kg": 0.5, "sensor_noise": 0.01},  # the upper end
        "paper": {**KW, "payload_kg": 0.5},  # nothing randomised
    }
    assert curve_settings(KW) == {"heldout": KW}  # nothing randomised: no second setting
    assert randomises(settings["heldout"]) and not randomises(settings["paper"])
    assert not randomises({"trajectory": "cubic", "sensor_noise": 0.0}) and randomises({"random_initial_error": 0.1})
    assert randomises({"path": "random_line"}) and not randomises({"path": "circle"})  # the path envs' random lines


def test_curve_freq_needs_the_batched_backend(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="needs backend 'batched'"):
        train(TrainSpec(**{**spec(tmp_path / "run", 1024, curve_freq=512).__dict__, "backend": "pybullet"}))
    assert not (tmp_path / "run").exists()


def test_latest_checkpoint_is_the_largest_step(tmp_path: Path) -> None:
    for name in ("step_999999999", "step_1000000000", "step_000000512"):
        (tmp_path / "checkpoints" / name).mkdir(parents=True)
        (tmp_path / "checkpoints" / name / "metadata.json").write_text("{}")
    (tmp_path / "checkpoints" / "step_2000000000").mkdir()  # incomplete: no metadata.json
    assert latest_checkpoint(tmp_path) == tmp_path / "checkpoints" / "step_1000000000"
    assert latest_checkpoint(tmp_path / "none") is None


def test_curve_callback_keeps_old_rows_and_its_grid(tmp_path: Path) -> None:
    """A callback resumed at 3000 steps (off the 2048 grid) keeps the CSV's rows before 3000, evaluates at 3000 and
    then at the first rollout start reaching 4096, 6144, ... (never inside a rollout: the model there has not been
    trained on its latest steps); wall_s starts at the offset."""
    path = tmp_path / "curve.csv"
    old = pd.DataFrame({"steps": [0.0, 2048.0, 4096.0], "wall_s": [0.0, 1.0, 2.0], "x": [3.0, 2.0, 1.0]})
    old.to_csv(path, index=False)

    class Model:
        num_timesteps = 3000
        logger = None

        def get_env(self) -> None:
            return None

    model = Model()
    callback = rl_callbacks.HeldOutCurveCallback(lambda m: {"x": m.num_timesteps / 1e4}, 2048, path, wall_offset_s=1.5)
    callback.init_callback(model)  # type: ignore[arg-type]
    callback.on_training_start({}, {})
    for steps in range(4000, 8000, 1000):
        model.num_timesteps = steps
        callback.on_step()  # inside the rollout: not scored
        callback.on_rollout_start()
    callback.on_training_end()
    curve = pd.read_csv(path)
    assert curve["steps"].tolist() == [0, 2048, 3000, 5000, 7000]
    assert curve["x"].tolist() == [3.0, 2.0, 0.3, 0.5, 0.7]
    assert 1.5 <= curve["wall_s"].iloc[2] < 2.0 and np.all(np.diff(curve["wall_s"].iloc[2:]) > 0)
    # resumed at a step the CSV has a row for (a reopened final model, a checkpoint on the curve's grid): that row is
    # kept, not scored again, and the grid continues after it
    old.to_csv(path, index=False)
    model.num_timesteps = 4096
    calls: list[int] = []
    callback = rl_callbacks.HeldOutCurveCallback(lambda m: calls.append(m.num_timesteps) or {"x": 9.0}, 2048, path)
    callback.init_callback(model)  # type: ignore[arg-type]
    callback.on_training_start({}, {})
    model.num_timesteps = 5000
    callback.on_rollout_start()
    model.num_timesteps = 6200
    callback.on_step()
    assert calls == []
    callback.on_rollout_start()
    assert calls == [6200]
    pd.testing.assert_frame_equal(pd.read_csv(path).iloc[:3], old)


INTERRUPT_AT = 6400  # env steps: after the checkpoint at 4096 and the curve row at 6144


@pytest.fixture(scope="module")
def interrupted(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """A run of 8192 steps (checkpoint every 4096, curve every 2048) interrupted by a KeyboardInterrupt at 6400."""
    out = tmp_path_factory.mktemp("interrupted") / "run"
    original = rl_callbacks.TrackingMetricsCallback._on_step

    def interrupting(self: Any) -> bool:
        if self.num_timesteps >= INTERRUPT_AT:
            raise KeyboardInterrupt
        return original(self)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(rl_callbacks.TrackingMetricsCallback, "_on_step", interrupting)
        with pytest.raises(KeyboardInterrupt):
            train(spec(out, 8192, save_freq=4096, curve_freq=2048))
    yield out


def resume_spec(out: Path, **kw: Any) -> TrainSpec:
    return spec(out, 8192, save_freq=4096, curve_freq=2048, resume=True, **kw)


def test_interrupted_run(interrupted: Path) -> None:
    meta = read_metadata(interrupted)[1]
    assert meta["interrupted"] and meta["steps_done"] == INTERRUPT_AT and "resumed" not in meta
    assert latest_checkpoint(interrupted) == interrupted / "checkpoints" / "step_000004096"
    ckpt = read_metadata(interrupted / "checkpoints" / "step_000004096")[1]
    assert ckpt["steps_done"] == 4096 and 0 < ckpt["curve_wall_s"] <= ckpt["wall_time_s"]
    curve = pd.read_csv(interrupted / "curve.csv")
    assert curve["steps"].tolist() == [0, 2048, 4096, 6144]  # an interrupt ends learn() without a final row
    assert np.all(np.diff(curve["wall_s"]) > 0)


def test_resume_continues_from_the_checkpoint(interrupted: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    shutil.copytree(interrupted, out)
    before = pd.read_csv(out / "curve.csv")
    starts: list[int] = []
    original = rl_callbacks.HeldOutCurveCallback._on_training_start

    def record(self: Any) -> None:
        starts.append(int(self.num_timesteps))
        original(self)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(rl_callbacks.HeldOutCurveCallback, "_on_training_start", record)
        train(resume_spec(out))
    assert starts == [4096]  # num_timesteps continues from the checkpoint's step
    meta = read_metadata(out)[1]
    assert meta["steps_done"] == 8192 and not meta["interrupted"]
    (resumed,) = meta["resumed"]
    assert resumed["from_steps"] == 4096 and resumed["seed"] == RESUME_SEED_STRIDE  # seed 0, resume 1
    assert latest_checkpoint(out) == out / "checkpoints" / "step_000008192"
    curve = pd.read_csv(out / "curve.csv")
    assert curve["steps"].tolist() == [0, 2048, 4096, 6144, 8192]
    pd.testing.assert_frame_equal(curve.iloc[:2], before.iloc[:2])  # the rows before the checkpoint are kept
    # the row at the checkpoint's step is the first run's (its model as checkpointed), not scored again after the
    # resumed envs' reset observations entered VecNormalize's statistics
    pd.testing.assert_frame_equal(curve.iloc[:3], before.iloc[:3])
    assert np.all(np.isfinite(curve.to_numpy(float))) and np.all(np.diff(curve["wall_s"]) > 0)
    assert curve["wall_s"].iloc[3] > before["wall_s"].iloc[2]  # continues from the checkpoint's training time
    # the first part's episode log is kept, the resumed part's beside it
    assert (out / "monitor" / "batched.monitor.csv").is_file()
    assert (out / "monitor" / "resumed_step_000004096" / "batched.monitor.csv").is_file()
    with pytest.raises(ValueError, match="finished run"):  # nothing left to resume
        train(resume_spec(out))


@pytest.mark.parametrize(("change", "message"), [
    ({"env_kwargs": {**KW, "duration": 0.6}}, r"env_kwargs duration: checkpoint 0\.5, this run 0\.6"),
    ({"env_kwargs": {**KW, "payload_kg": 0.2}}, r"env_kwargs payload_kg: checkpoint '\(unset\)', this run 0\.2"),
    ({"hyper": {"learning_rate": 1e-3}}, "hyperparams learning_rate"),
])  # fmt: skip
def test_resume_with_other_settings_is_refused(interrupted: Path, change: dict[str, Any], message: str) -> None:
    before = listing(interrupted)
    with pytest.raises(ValueError, match=message):
        train(resume_spec(interrupted, **change))
    assert listing(interrupted) == before  # refused before anything is written


def test_resume_without_checkpoint(tmp_path: Path) -> None:
    stray = tmp_path / "stray"
    stray.mkdir()
    (stray / "notes.txt").write_text("not a run")
    with pytest.raises(FileExistsError, match="not empty"):
        train(spec(stray, 1024, resume=True))
    fresh = train(spec(tmp_path / "fresh", 1024, resume=True))  # nothing to resume: a fresh run
    meta = read_metadata(fresh)[1]
    assert meta["steps_done"] == 1024 and "resumed" not in meta
    assert json.loads((fresh / "metadata.json").read_text())["interrupted"] is False
