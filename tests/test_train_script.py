"""scripts/train.py: bad input exits with status 2 and a message before anything is written."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _load_train():
    spec = importlib.util.spec_from_file_location("train_script", ROOT / "scripts" / "train.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["train_script"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


train_script = _load_train()
FAST = ["--env-kwargs", "control_dt:0.01", "duration:0.5", "--no-progress", "--no-tensorboard", "--save-freq", "0"]


@pytest.mark.parametrize(("argv", "message"), [
    (["--algo", "dqn9", "--env", "Planar2Track-v0"], "unknown algo 'dqn9'"),
    (["--algo", "sac", "--env", "NoSuchEnv-v0"], "unknown env id 'NoSuchEnv-v0'"),
    (["--algo", "sac", "--env", "Planar2Track-v0", "--hyperparams", "learning_rat:0.1"], "learning_rat"),
    (["--algo", "sac", "--env", "Planar2Track-v0", "--env-kwargs", "payload:1.0"], "unknown keyword argument"),
    (["--algo", "sac", "--env", "Planar2Track-v0", "--residual-base", "NoSuchPolicy"], "unknown residual base"),
    (["--algo", "sac", "--env", "Planar2Track-v0", "--residual-base", "PD", "--residual-fraction", "2"],
     "residual-fraction"),
    (["--algo", "sac", "--env", "Planar2Track-v0", "--residual-base", "PD", "--residual-fraction", "0.2", "0"],
     "--residual-fraction must be in (0, 1] (one, or one per joint), got (0.2, 0.0)"),
    (["--algo", "sac", "--env", "Planar2Track-v0", "--residual-base", "PD", "--residual-fraction", "0.2", "0.1",
      "0.1"], "fraction must be a number or 2 numbers in (0, 1]"),
    (["--algo", "sac", "--env", "Planar2Track-v0", "--residual-base", "PD", "--residual-cost", "-1"],
     "--residual-cost must be a finite number >= 0, got -1.0"),
    (["--algo", "sac", "--env", "Planar2Track-v0", "--residual-base", "PD", "--residual-cost", "nan"],
     "--residual-cost must be a finite number >= 0, got nan"),
    (["--algo", "sac", "--env", "Planar2Track-v0", "--residual-cost", "0.1"], "needs --residual-base"),
])
def test_bad_input_writes_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
                                  message: str) -> None:
    out = tmp_path / "run"
    assert train_script.main([*argv, "--out", str(out), *FAST]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_conf_file_without_entry_for_env(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    conf = tmp_path / "sac.yml"
    conf.write_text("DirectDrive2Track-v0:\n  n_timesteps: 10\n  policy: 'MlpPolicy'\n")
    out = tmp_path / "run"
    code = train_script.main(["--algo", "sac", "--env", "Planar2Track-v0", "--conf-file", str(conf),
                              "--out", str(out), *FAST])
    err = capsys.readouterr().err
    assert code == 2 and "Hyperparameters not found for 'Planar2Track-v0'" in err and "DirectDrive2Track-v0" in err
    assert train_script.main(["--algo", "sac", "--env", "Planar2Track-v0", "--conf-file", str(tmp_path / "no.yml"),
                              "--out", str(out), *FAST]) == 2
    assert not out.exists()


def test_refuses_non_empty_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "keep.txt").write_text("other run")
    assert train_script.main(["--algo", "sac", "--env", "Planar2Track-v0", "--out", str(tmp_path), *FAST]) == 2
    assert "not empty" in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir()] == ["keep.txt"]


def test_short_run_records_command(tmp_path: Path) -> None:
    out = tmp_path / "run"
    argv = ["--algo", "sac", "--env", "Planar2Track-v0", "-n", "64", "--hyperparams", "learning_starts:32",
            "batch_size:32", "--out", str(out), *FAST]
    assert train_script.main(argv) == 0
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["steps_done"] >= 64 and meta["hyperparams"]["learning_starts"] == 32
    assert meta["command"].startswith("python scripts/train.py --algo sac")
    assert (out / "command.txt").read_text().strip() == meta["command"]
