"""Saved files refuse tampering (issue 11): every format ends in a ValueError naming the file and the
field — never a bare KeyError/RecursionError, never a model that loads and then predicts NaN."""

from __future__ import annotations

import json
import os
import shutil
import stat
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import fuzzy_envs  # noqa: F401  (registers the envs)
from agents.fikm import FIKMRuleBase, GenerationConfig, generate_rule_base
from agents.fuzzy_id import io as fid_io
from agents.fuzzy_id.miso import FitSettings
from agents.fuzzy_id.model import FuzzyInverseDynamics
from agents.sofc import LABELS
from agents.sofc.io import read_rule_table, write_rule_table
from baselines.rl import SB3Policy, TrainSpec, train
from baselines.rl.config import preprocess
from fuzzy_envs.io import write_text_atomic
from fuzzy_envs.robots.dh import planar2r_kin

FAST_KW = {"control_dt": 0.01, "duration": 0.5}


def _npz(path: Path) -> dict[str, np.ndarray]:
    with np.load(path) as f:
        return {k: f[k] for k in f.files}


def _write_npz(path: Path, arrays: dict[str, np.ndarray]) -> Path:
    with open(path, "wb") as fh:
        np.savez(fh, **arrays)
    return path


# ------------------------------------------------------------------ fuzzy inverse dynamics
@pytest.fixture(scope="module")
def fid_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 2-joint model fitted in ~0.1 s on 3 s of a smooth synthetic trajectory."""
    t = np.arange(3000) * 1e-3
    q = np.stack([np.sin(2 * np.pi * 0.7 * t), np.cos(2 * np.pi * 1.3 * t)], axis=1)
    qd = np.gradient(q, 1e-3, axis=0)
    qdd = np.gradient(qd, 1e-3, axis=0)
    tau = np.stack([2 * qdd[:, 0] + 9.8 * np.sin(q[:, 0]) + 0.3 * qd[:, 0], 0.5 * qdd[:, 1] + 0.2 * qd[:, 1]], 1)
    model = FuzzyInverseDynamics.fit(
        q, qd, qdd, tau, settings=FitSettings(m_grid=(2.0,), n_clusters=3, max_inputs=2, n_epochs=100)
    )
    return model.save(tmp_path_factory.mktemp("fid") / "fid.npz")


def _edit_fid_header(src: Path, dst: Path, edit: Any, checksum: str = "stale") -> Path:
    """Rewrite ``src`` with ``edit(header)`` applied; ``checksum``: "stale" (keep the stored one),
    "v2" (recompute it, as a tamperer could) or "v1" (write a version-1 file: arrays-only sum)."""
    arrays = _npz(src)
    header = json.loads(arrays.pop("header").tobytes())
    edit(header)
    if checksum == "v2":
        header["sha256"] = fid_io._file_digest(header, arrays)
    elif checksum == "v1":
        del header["sha256"]
        header["format_version"] = 1
        header["arrays_sha256"] = fid_io._arrays_digest(arrays)
    blob = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)
    return _write_npz(dst, {"header": blob, **arrays})


def test_fid_header_n_dof_changed_is_refused(fid_file: Path, tmp_path: Path) -> None:
    assert FuzzyInverseDynamics.load(fid_file).n_dof == 2

    def three(h: dict[str, Any]) -> None:
        h["n_dof"] = 3

    bad = tmp_path / "bad.npz"
    _edit_fid_header(fid_file, bad, three)
    with pytest.raises(ValueError, match=r"bad\.npz: checksum mismatch in header field 'sha256'"):
        FuzzyInverseDynamics.load(bad)
    for kind in ("v2", "v1"):  # checksum recomputed, or an old-format file: the arrays still disagree
        _edit_fid_header(fid_file, bad, three, checksum=kind)
        with pytest.raises(ValueError, match=r"bad\.npz: array 'fd_step' .* expected float of shape \(3,\)"):
            FuzzyInverseDynamics.load(bad)
    _edit_fid_header(fid_file, bad, lambda h: None, checksum="v1")  # an untouched version-1 file still loads
    assert FuzzyInverseDynamics.load(bad).n_dof == 2


def test_fid_header_m_nan_is_refused(fid_file: Path, tmp_path: Path) -> None:
    def nan_m(h: dict[str, Any]) -> None:
        h["outputs"][0]["m"] = float("nan")

    bad = tmp_path / "bad.npz"
    _edit_fid_header(fid_file, bad, nan_m)
    with pytest.raises(ValueError, match="checksum mismatch"):
        FuzzyInverseDynamics.load(bad)
    _edit_fid_header(fid_file, bad, nan_m, checksum="v2")
    with pytest.raises(ValueError, match=r"bad\.npz: header field 'outputs\[0\]\.m' = nan; expected a finite"):
        FuzzyInverseDynamics.load(bad)


# ------------------------------------------------------------------ FIKM rule base
@pytest.fixture(scope="module")
def fikm_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    rb = generate_rule_base(planar2r_kin(), GenerationConfig(max_sets=5))  # ~0.2 s
    return rb.save(tmp_path_factory.mktemp("fikm") / "rb.npz")


def test_fikm_file_without_version_is_refused(fikm_file: Path, tmp_path: Path) -> None:
    assert FIKMRuleBase.load(fikm_file, planar2r_kin()).elements
    arrays = _npz(fikm_file)
    del arrays["version"]
    bad = _write_npz(tmp_path / "bad.npz", arrays)
    with pytest.raises(ValueError, match=r"bad\.npz' has no 'version' entry"):
        FIKMRuleBase.load(bad)


def test_fikm_nan_weights_are_refused(fikm_file: Path, tmp_path: Path) -> None:
    arrays = _npz(fikm_file)
    arrays["e0_w"][0, 0] = np.nan
    bad = _write_npz(tmp_path / "bad.npz", arrays)
    with pytest.raises(ValueError, match=r"bad\.npz': checksum mismatch in entry 'sha256'"):
        FIKMRuleBase.load(bad)
    from agents.fikm.rulebase import _digest

    arrays["sha256"] = np.array(_digest(arrays))  # a recomputed checksum does not make NaN acceptable
    _write_npz(bad, arrays)
    with pytest.raises(ValueError, match=r"entry 'e0_w' .* is not a finite 2-D float array"):
        FIKMRuleBase.load(bad)


# ------------------------------------------------------------------ SOFC rule table
def test_sofc_deeply_nested_table_is_refused(tmp_path: Path) -> None:
    good = write_rule_table(tmp_path / "t.json", np.zeros((2, 7, 7)), np.ones(2), np.ones(2), np.ones(2), LABELS, 0)
    assert read_rule_table(good, 2, LABELS)["trials"] == 0
    payload = json.loads(good.read_text())
    text = json.dumps({**payload, "rule_table": "@"})
    deep = tmp_path / "deep.json"
    deep.write_text(text.replace('"@"', "[" * 100_000 + "]" * 100_000))  # beyond the JSON parser's depth
    with pytest.raises(ValueError, match=r"deep\.json: not a readable SOFC .*RecursionError"):
        read_rule_table(deep, 2, LABELS)
    deep.write_text(text.replace('"@"', "[" * 500 + "0" + "]" * 500))  # parses, but is no 2 × 7 × 7 table
    with pytest.raises(ValueError, match=r"deep\.json: rule_table must be .* \(nested exactly 3 deep\)"):
        read_rule_table(deep, 2, LABELS)


# ------------------------------------------------------------------ SB3 model folders
@pytest.fixture(scope="module")
def sb3_models(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """Two tiny PPO models (seeds 0 and 1) on the same env, saved by baselines.rl.train (~2 s)."""
    entry = {"n_timesteps": 32, "policy": "MlpPolicy", "policy_kwargs": "dict(net_arch=[8])",
             "env_wrapper": [{"gymnasium.wrappers.RescaleAction": {"min_action": -1.0, "max_action": 1.0}}],
             "normalize": "dict(norm_obs=True, norm_reward=False)", "n_steps": 32, "batch_size": 32, "n_epochs": 1}
    root = tmp_path_factory.mktemp("sb3")
    cfg = preprocess("ppo", "Planar2Track-v0", entry, source="test")
    return tuple(  # type: ignore[return-value]
        train(TrainSpec(algo="ppo", env_id="Planar2Track-v0", out=root / f"m{s}", config=cfg, env_kwargs=FAST_KW,
                        seed=s, progress_bar=False, tensorboard=False, save_freq=0))
        for s in (0, 1)
    )


def _swap(models: tuple[Path, Path], name: str, tmp_path: Path) -> Path:
    own, other = models
    assert (own / name).read_bytes() != (other / name).read_bytes()
    folder = tmp_path / "swapped"
    shutil.copytree(own, folder, ignore=shutil.ignore_patterns("monitor"))
    shutil.copy(other / name, folder / name)
    return folder


def test_swapped_model_zip_is_refused(sb3_models: tuple[Path, Path], tmp_path: Path) -> None:
    env = gym.make("Planar2Track-v0", **FAST_KW)
    SB3Policy.load(sb3_models[0], env)
    folder = _swap(sb3_models, "model.zip", tmp_path)
    with pytest.raises(ValueError, match=r"swapped/model\.zip: .*SHA-256 is [0-9a-f]{64}, .*expects") as info:
        SB3Policy.load(folder, env)
    assert json.loads((folder / "metadata.json").read_text())["file_sha256"]["model.zip"] in str(info.value)
    env.close()


def test_swapped_vecnormalize_is_refused(sb3_models: tuple[Path, Path], tmp_path: Path) -> None:
    env = gym.make("Planar2Track-v0", **FAST_KW)
    folder = _swap(sb3_models, "vecnormalize.pkl", tmp_path)
    with pytest.raises(ValueError, match=r"swapped/vecnormalize\.pkl: .*swapped in from another model folder"):
        SB3Policy.load(folder, env)
    env.close()


# ------------------------------------------------------------------ atomic writes
@pytest.mark.parametrize(("umask", "existing_mode"), [(0o022, 0o640), (0o077, 0o644)], ids=["umask022", "umask077"])
def test_atomic_write_mode_is_that_of_a_plain_write(tmp_path: Path, umask: int, existing_mode: int) -> None:
    old = os.umask(umask)
    try:
        new = tmp_path / "new.txt"
        write_text_atomic(new, "x")
        plain = tmp_path / "plain.txt"
        plain.write_text("x")
        mode = stat.S_IMODE(new.stat().st_mode)
        assert mode == stat.S_IMODE(plain.stat().st_mode) == 0o666 & ~umask
        new.chmod(existing_mode)  # an existing file keeps its mode, as open(path, "w") keeps it
        write_text_atomic(new, "y")
        assert stat.S_IMODE(new.stat().st_mode) == existing_mode and new.read_text() == "y"
    finally:
        os.umask(old)
