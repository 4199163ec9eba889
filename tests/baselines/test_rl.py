"""SB3 training pipeline (zoo-format hyperparameters, wrappers, HER, checkpoints) and SB3Policy."""

from __future__ import annotations

import json
import pickle
import shutil
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import yaml  # type: ignore[import-untyped]

import fuzzy_envs
from baselines.rl import SB3Policy, TrainSpec, read_metadata, train
from baselines.rl import callbacks as rl_callbacks
from baselines.rl.config import algo_class, parse_wrappers, preprocess, read_entry
from fuzzy_envs.evaluation import evaluate

ROOT = Path(__file__).resolve().parents[2]
#: what the shipped hyperparams/*.yml parsed to with the project's own YAML reader (baselines/rl_yaml.py,
#: deleted in favour of yaml.safe_load; recorded with its parse_yaml before the deletion)
EXPECTED_YAML = Path(__file__).with_name("hyperparams_expected.json")
FAST_KW = {"control_dt": 0.01, "duration": 0.5}
RESCALE = [{"gymnasium.wrappers.RescaleAction": {"min_action": -1.0, "max_action": 1.0}}]
TRACKING_IDS = ("Planar2Track-v0", "DirectDrive2Track-v0", "ScaraTrack-v0")


def tiny_entry(algo: str, n: int = 96, **extra: Any) -> dict[str, Any]:
    """A minimal zoo entry: small networks, a few steps."""
    entry: dict[str, Any] = {"n_timesteps": n, "policy": "MlpPolicy", "policy_kwargs": "dict(net_arch=[16, 16])",
                             "env_wrapper": RESCALE, "normalize": "dict(norm_obs=True, norm_reward=False)",
                             "monitor_kwargs": "dict(info_keywords=('error',))"}
    if algo in ("sac", "td3"):
        entry.update(learning_starts=32, batch_size=32, buffer_size=1000, train_freq=8, gradient_steps=2)
    else:
        entry.update(n_steps=32, batch_size=32, n_epochs=1)
    entry.update(extra)
    return entry


def run(tmp: Path, algo: str, env_id: str, env_kwargs: dict[str, Any], **kw: Any) -> Path:
    entry = kw.pop("entry", None) or tiny_entry(algo)
    cfg = preprocess(algo, env_id, entry, source="test")
    spec = TrainSpec(algo=algo, env_id=env_id, out=tmp, config=cfg, env_kwargs=env_kwargs, seed=0,
                     progress_bar=False, tensorboard=kw.pop("tensorboard", False), save_freq=kw.pop("save_freq", 0),
                     **kw)
    return train(spec)


@pytest.fixture(scope="module")
def sac_model(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return run(tmp_path_factory.mktemp("sac") / "model", "sac", "Planar2Track-v0", FAST_KW, tensorboard=True,
               save_freq=64)


def test_public_names() -> None:
    import baselines
    import baselines.rl
    from baselines.rl import training

    assert baselines.rl.train is training.train and callable(baselines.rl.train)
    assert baselines.SB3Policy is baselines.rl.SB3Policy is SB3Policy


def test_rl_package_imports_form_no_cycle() -> None:
    """Every import of baselines.* inside baselines/rl is absolute and at module level (none hidden in a
    function), and the module graph they form is acyclic (each module imports only the ones below it)."""
    import ast

    graph: dict[str, set[str]] = {}
    for path in sorted((ROOT / "baselines" / "rl").glob("*.py")):
        tree = ast.parse(path.read_text())
        top = {id(node) for node in tree.body}
        deps = graph.setdefault("baselines.rl" if path.stem == "__init__" else f"baselines.rl.{path.stem}", set())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                assert node.level == 0, f"{path.name}:{node.lineno}: relative import"
                names = [node.module or ""]
            elif isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            else:
                continue
            ours = {n for n in names if n == "baselines" or n.startswith("baselines.")}
            assert not ours or id(node) in top, f"{path.name}:{node.lineno}: function-level import of {ours}"
            deps |= ours

    def visit(module: str, stack: tuple[str, ...]) -> None:
        assert module not in stack, f"import cycle: {' -> '.join((*stack, module))}"
        for dep in graph.get(module, ()):
            visit(dep, (*stack, module))

    for module in graph:
        visit(module, ())


# --- YAML and zoo semantics --------------------------------------------------------------------
def test_pyyaml_reads_zoo_scalars_as_the_zoo_does() -> None:
    text = """
# comment
Env-v0:
  n_timesteps: !!float 2e4   # tagged float
  lr: 1e-3
  gamma: 0.98
  flag: True
  none: null
  name: 'MlpPolicy'
  freq: [1, "episode"]
  env_wrapper:
    - a.B
    - c.D:
        k: -1.0
"""
    # YAML 1.1: 1e-3 without a dot is a string, which is why the zoo's files write !!float 1e-3
    assert yaml.safe_load(text) == {"Env-v0": {"n_timesteps": 20000.0, "lr": "1e-3", "gamma": 0.98, "flag": True,
                                               "none": None, "name": "MlpPolicy", "freq": [1, "episode"],
                                               "env_wrapper": ["a.B", {"c.D": {"k": -1.0}}]}}


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_shipped_yaml_loads_as_with_the_old_reader(algo: str) -> None:
    """yaml.safe_load gives the dicts the deleted own reader gave: same keys in the same order, same values
    and the same types (json.dumps tells 1 from 1.0 and True from 1)."""
    expected = json.loads(EXPECTED_YAML.read_text())[f"{algo}.yml"]
    path = ROOT / "hyperparams" / f"{algo}.yml"
    got = yaml.safe_load(path.read_text(encoding="utf-8"))
    assert json.dumps(got) == json.dumps(expected)
    for env_id, entry in expected.items():
        assert json.dumps(read_entry(path, env_id)) == json.dumps(entry)


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_every_yaml_entry_is_a_registered_id(algo: str) -> None:
    entries = yaml.safe_load((ROOT / "hyperparams" / f"{algo}.yml").read_text(encoding="utf-8"))
    assert set(TRACKING_IDS) <= set(entries)
    for env_id, entry in entries.items():
        assert env_id in gym.registry, f"{algo}.yml has an entry for unregistered {env_id}"
        preprocess(algo, env_id, entry)


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
@pytest.mark.parametrize("env_id", TRACKING_IDS)
def test_shipped_hyperparams_preprocess(algo: str, env_id: str) -> None:
    cfg = preprocess(algo, env_id, read_entry(ROOT / "hyperparams" / f"{algo}.yml", env_id))
    assert cfg.n_timesteps > 0 and cfg.normalize
    assert cfg.wrappers[0][0] == "gymnasium.wrappers.RescaleAction"
    assert cfg.monitor_kwargs["info_keywords"] == ("error",)
    assert "n_timesteps" not in cfg.model_kwargs and "env_wrapper" not in cfg.model_kwargs
    if algo == "ppo":
        assert cfg.n_envs == 4


@pytest.fixture
def zoo(monkeypatch: pytest.MonkeyPatch) -> Any:
    """rl_zoo3's ExperimentManager; gymnasium's TimeLimit, which importing rl_zoo3 replaces process-wide
    (rl_zoo3/gym_patches.py; fuzzy_envs' EpisodeTimeLimit is already bound to the original), is put back
    after the test."""
    import gymnasium.envs.registration
    import gymnasium.wrappers.common

    for module in (gym.wrappers, gymnasium.wrappers.common, gymnasium.envs.registration):
        # undo restores the attribute, or deletes it where the patch added one
        monkeypatch.setattr(module, "TimeLimit", getattr(module, "TimeLimit", None), raising=False)
    return pytest.importorskip("rl_zoo3.exp_manager").ExperimentManager


def _same_value(a: Any, b: Any) -> bool:
    """Equal values, or schedules of one class with equal state."""
    if callable(a) and not isinstance(a, type):
        return type(a) is type(b) and vars(a) == vars(b)
    return type(a) is type(b) and a == b


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_preprocess_agrees_with_the_zoos_experiment_manager(zoo: Any, algo: str, tmp_path: Path,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    """For every shipped entry, what preprocess + chain_wrappers + action_noise give is what rl_zoo3's
    ExperimentManager gives (read_hyperparameters, _preprocess_hyperparams, _preprocess_action_noise)."""
    import argparse
    from types import SimpleNamespace

    from baselines.rl.config import action_noise, chain_wrappers

    path = ROOT / "hyperparams" / f"{algo}.yml"
    for env_id in yaml.safe_load(path.read_text(encoding="utf-8")):
        em = zoo(argparse.Namespace(), algo, env_id, str(tmp_path), config=str(path), verbose=0)
        hp, saved = em.read_hyperparameters()
        zoo_kwargs, zoo_wrapper, callbacks, vec_wrapper = em._preprocess_hyperparams(hp)
        n = 2
        zoo_kwargs = em._preprocess_action_noise(zoo_kwargs, saved, SimpleNamespace(action_space=gym.spaces.Box(
            -1.0, 1.0, (n,))))
        cfg = preprocess(algo, env_id, read_entry(path, env_id))
        assert dict(saved) == cfg.saved and callbacks == [] and vec_wrapper is None
        assert (em.n_timesteps, em.n_envs, em.frame_stack) == (cfg.n_timesteps, cfg.n_envs, cfg.frame_stack)
        assert (em.normalize, em.normalize_kwargs, em.monitor_kwargs) == (
            cfg.normalize, cfg.normalize_kwargs, cfg.monitor_kwargs)
        zoo_noise, noise = zoo_kwargs.pop("action_noise", None), action_noise(cfg.noise, n)
        assert type(zoo_noise) is type(noise)
        if noise is not None:
            assert vars(zoo_noise).keys() == vars(noise).keys()
            assert all(np.array_equal(vars(zoo_noise)[k], vars(noise)[k]) for k in vars(noise))
        assert list(zoo_kwargs) == list(cfg.model_kwargs)
        for key, value in cfg.model_kwargs.items():
            assert _same_value(zoo_kwargs[key], value), key
        ours = chain_wrappers(cfg.wrappers)
        assert zoo_wrapper is not None and ours is not None
        a, b = zoo_wrapper(gym.make(env_id)), ours(gym.make(env_id))
        while isinstance(a, gym.Wrapper) or isinstance(b, gym.Wrapper):
            assert type(a) is type(b) and a.action_space == b.action_space
            a, b = a.env, b.env  # type: ignore[attr-defined]
        a.close()
        b.close()
    capsys.readouterr()  # the zoo prints the hyperparameters


def test_schedules_and_lookups_agree_with_the_zoo(zoo: Any) -> None:
    """lin_<x>: SB3's LinearSchedule here, the zoo's SimpleLinearSchedule there: the same line up to rounding."""
    from rl_zoo3.utils import get_class_by_name as zoo_class_by_name
    from rl_zoo3.utils import get_wrapper_class

    from baselines.rl.config import chain_wrappers, get_class_by_name

    entry = {"n_timesteps": 10, "policy": "MlpPolicy", "learning_rate": "lin_7.3e-4", "clip_range": 0.2,
             "clip_range_vf": -1}
    ours = preprocess("ppo", "Planar2Track-v0", entry).model_kwargs
    theirs = zoo._preprocess_schedules(dict(entry))
    progress = np.linspace(0.0, 1.0, 1001)
    np.testing.assert_allclose([ours["learning_rate"](p) for p in progress],
                               [theirs["learning_rate"](p) for p in progress], rtol=0, atol=1e-15 * 7.3e-4)
    assert _same_value(ours["clip_range"], theirs["clip_range"]) and ours["clip_range_vf"] == -1
    name = "gymnasium.wrappers.ClipAction"
    assert get_class_by_name(name) is zoo_class_by_name(name)
    spec = [{"gymnasium.wrappers.RescaleAction": {"min_action": -1.0, "max_action": 1.0}}, name]
    chain, zoo_chain = chain_wrappers(parse_wrappers(spec)), get_wrapper_class({"env_wrapper": spec})
    assert chain is not None and zoo_chain is not None
    a, b = chain(gym.make("Planar2Track-v0")), zoo_chain(gym.make("Planar2Track-v0"))
    assert [type(a), type(a.env)] == [type(b), type(b.env)] and a.action_space == b.action_space


def test_zoo_errors(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"unknown algo 'dqn2'.*allowed"):
        algo_class("dqn2")
    conf = tmp_path / "other.yml"
    conf.write_text("Other-v0:\n  n_timesteps: 10\n")
    with pytest.raises(ValueError, match=r"Hyperparameters not found for 'Planar2Track-v0'.*Other-v0"):
        read_entry(conf, "Planar2Track-v0")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        read_entry(tmp_path / "missing.yml", "Planar2Track-v0")
    with pytest.raises(ValueError, match=r"unknown hyperparameter\(s\) \['learning_rat'\]"):
        preprocess("sac", "Planar2Track-v0", {"n_timesteps": 10, "policy": "MlpPolicy", "learning_rat": 0.1})
    with pytest.raises(ValueError, match="no n_timesteps"):
        preprocess("sac", "Planar2Track-v0", {"policy": "MlpPolicy"})
    with pytest.raises(ValueError, match="noise_type is only"):
        preprocess("ppo", "Planar2Track-v0", {"n_timesteps": 10, "policy": "MlpPolicy", "noise_type": "normal"})
    with pytest.raises(ValueError, match="env_wrapper items"):
        parse_wrappers([{"a": {}, "b": {}}])
    cfg = preprocess("ppo", "X-v0", {"n_timesteps": 10, "policy": "MlpPolicy", "learning_rate": "lin_0.001",
                                     "normalize": True, "gamma": 0.9})
    assert cfg.model_kwargs["learning_rate"](0.5) == pytest.approx(5e-4)
    assert cfg.normalize_kwargs == {"gamma": 0.9}


# --- training ----------------------------------------------------------------------------------
def test_training_outputs(sac_model: Path) -> None:
    folder, meta = read_metadata(sac_model)
    for name in ("model.zip", "vecnormalize.pkl", "metadata.json", "command.txt"):
        assert (folder / name).is_file()
    assert meta["env_id"] == "Planar2Track-v0" and meta["env_kwargs"] == FAST_KW
    assert meta["obs_layout"]["q"] == [0, 2] and meta["physical_action_high"] == [10.0, 10.0]
    assert meta["steps_done"] >= 96 and meta["seed"] == 0 and not meta["interrupted"]
    assert {"stable_baselines3", "torch", "gymnasium"} <= set(meta["versions"])
    assert meta["wrappers"][0]["name"] == "gymnasium.wrappers.RescaleAction"
    ckpts = list((folder / "checkpoints").glob("step_*"))
    assert len(ckpts) == 1 and (ckpts[0] / "metadata.json").is_file()
    tb_files = list((folder / "tb").rglob("events.out.tfevents*"))
    assert tb_files
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(tb_files[0].parent))
    acc.Reload()
    assert "tracking/rms_error_rad" in acc.Tags()["scalars"]
    assert (folder / "monitor" / "0.monitor.csv").read_text().splitlines()[1].startswith("r,l,t,error")


@pytest.mark.parametrize(("algo", "env_id", "kwargs"), [
    ("ppo", "Planar2Track-v0", FAST_KW),
    ("td3", "DirectDrive2Track-v0", {"control_dt": 0.01, "duration": 0.5}),
    ("td3", "ScaraTrack-v0", {"control_dt": 0.01, "duration": 0.5}),
])
def test_short_learn_fast_subset(tmp_path: Path, algo: str, env_id: str, kwargs: dict[str, Any]) -> None:
    entry = tiny_entry(algo, n=64, noise_type="normal", noise_std=0.1) if algo == "td3" else None
    out = run(tmp_path / "m", algo, env_id, kwargs, entry=entry)
    assert read_metadata(out)[1]["steps_done"] >= 64


@pytest.mark.slow
def test_subproc_vec_env(tmp_path: Path) -> None:
    out = run(tmp_path / "ppo", "ppo", "Planar2Track-v0", FAST_KW, entry=tiny_entry("ppo", n=64, n_envs=2))
    assert read_metadata(out)[1]["vec_env"] == "SubprocVecEnv"


def test_her_for_goal_conditioned_dict_env(tmp_path: Path) -> None:
    if "Planar2Reach-v0" not in gym.registry:
        pytest.skip("no goal-conditioned env registered")
    out = run(tmp_path / "her", "sac", "Planar2Reach-v0", {"goal_conditioned": True},
              entry=tiny_entry("sac", n=120, learning_starts=100))
    meta = read_metadata(out)[1]
    assert meta["her"] and meta["goal_conditioned"]
    env = gym.make("Planar2Reach-v0", goal_conditioned=True)
    u, _ = SB3Policy.load(out, env).predict(env.reset(seed=0)[0])
    assert np.all(np.abs(u) <= env.action_space.high + 1e-6)
    # on the plain (flat) reach env the model sees the Dict it was trained on, built from q, qd, ee_pos and
    # ee_ref (the target): the same actions and the same episode as on the goal-conditioned env
    flat = gym.make("Planar2Reach-v0", target="random")
    goal = gym.make("Planar2Reach-v0", target="random", goal_conditioned=True)
    on_flat, on_goal = SB3Policy.load(out, flat), SB3Policy.load(out, goal)
    assert on_flat.goal_keys is not None and on_goal.goal_keys is None
    (o_flat, _), (o_goal, _) = flat.reset(seed=4), goal.reset(seed=4)
    for _ in range(20):
        a_flat, a_goal = on_flat.predict(o_flat)[0], on_goal.predict(o_goal)[0]
        np.testing.assert_array_equal(a_flat, a_goal)
        o_flat, _, _, _, i_flat = flat.step(a_flat)
        o_goal, _, _, _, i_goal = goal.step(a_goal)
        assert i_flat["cartesian_error"] == i_goal["cartesian_error"]
    with pytest.raises(ValueError, match="refusing env Planar2PathTrack-v0"):  # a path has no single goal
        SB3Policy.load(out, gym.make("Planar2PathTrack-v0"))


@pytest.mark.parametrize("env_id", fuzzy_envs.ENV_IDS)
def test_check_env_and_learn_every_id(tmp_path: Path, env_id: str) -> None:
    from gymnasium.wrappers import RescaleAction
    from stable_baselines3.common.env_checker import check_env

    env = RescaleAction(gym.make(env_id), -1.0, 1.0)
    check_env(env, warn=True)
    env.close()
    for algo in ("ppo", "sac"):
        out = run(tmp_path / algo, algo, env_id, {}, entry=tiny_entry(algo, n=64))
        assert read_metadata(out)[1]["steps_done"] >= 64


def test_interrupt_keeps_checkpoint(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    original = rl_callbacks.TrackingMetricsCallback._on_step

    def interrupting(self: Any) -> bool:
        if self.num_timesteps >= 80:
            raise KeyboardInterrupt
        return original(self)

    monkeypatch.setattr(rl_callbacks.TrackingMetricsCallback, "_on_step", interrupting)
    with pytest.raises(KeyboardInterrupt):
        run(tmp_path / "m", "sac", "Planar2Track-v0", FAST_KW, entry=tiny_entry("sac", n=500), save_freq=32)
    folder, meta = read_metadata(tmp_path / "m")
    assert meta["interrupted"] and meta["steps_done"] < 500
    (ckpt,) = (folder / "checkpoints").glob("step_*")
    env = gym.make("Planar2Track-v0", **FAST_KW)
    SB3Policy.load(ckpt, env).predict(env.reset(seed=0)[0])
    assert not list(folder.glob(".*tmp*"))


def test_atomic_dir_leaves_nothing_on_failure(tmp_path: Path) -> None:
    def fill(tmp: Path) -> None:
        (tmp / "half.bin").write_bytes(b"x")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        rl_callbacks.atomic_dir(tmp_path / "final", fill)
    assert list(tmp_path.iterdir()) == []


# --- SB3Policy ---------------------------------------------------------------------------------
def test_sb3_policy_round_trip(sac_model: Path) -> None:
    env = gym.make("Planar2Track-v0", **FAST_KW)
    policy = SB3Policy.from_env(env, path=sac_model)
    obs, _ = env.reset(seed=3)
    u, state = policy.predict(obs)
    # by hand: normalise, model action in [-1, 1], rescale to ±10 V
    vn = pickle.loads((sac_model / "vecnormalize.pkl").read_bytes())
    model = algo_class("sac").load(sac_model / "model.zip", device="cpu")
    a, _ = model.predict(vn.normalize_obs(obs.astype(np.float32)), deterministic=True)
    np.testing.assert_allclose(u, 10.0 * np.clip(a, -1, 1), rtol=1e-5, atol=1e-5)
    assert state is None and u.dtype == np.float32 and np.all(np.abs(u) <= 10.0)
    np.testing.assert_array_equal(policy.predict(obs)[0], u)  # deterministic
    df = evaluate(policy, env, seeds=[0, 1])
    assert len(df) == 2 and np.isfinite(df["rms_j1"]).all()
    env.close()


def test_sb3_policy_refusals(sac_model: Path, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="trained on Planar2Track-v0, refusing env DirectDrive2Track-v0"):
        SB3Policy.load(sac_model, gym.make("DirectDrive2Track-v0", control_dt=0.01))
    with pytest.raises(ValueError, match=r"control_dt=0\.01"):
        SB3Policy.load(sac_model, gym.make("Planar2Track-v0"))
    with pytest.raises(ValueError, match="observation layout"):
        SB3Policy.load(sac_model, gym.make("Planar2Track-v0", reference_lookahead=2, **FAST_KW))
    bad = tmp_path / "corrupt"
    shutil.copytree(sac_model, bad, ignore=shutil.ignore_patterns("checkpoints", "tb", "monitor"))
    (bad / "model.zip").write_bytes(b"not a zip file")
    env = gym.make("Planar2Track-v0", **FAST_KW)
    with pytest.raises(ValueError, match="corrupt or unreadable SB3 model"):
        SB3Policy.load(bad, env)
    (bad / "metadata.json").write_text("{not json")
    with pytest.raises(ValueError, match="corrupt metadata"):
        SB3Policy.load(bad, env)
    with pytest.raises(FileNotFoundError, match=r"no metadata\.json"):
        SB3Policy.load(tmp_path, env)
    with pytest.raises(ValueError, match="needs path"):
        SB3Policy.from_env(env)
    meta = json.loads((sac_model / "metadata.json").read_text())
    assert meta["residual"] is None


def test_zoo_cli_accepts_the_files(tmp_path: Path) -> None:
    pytest.importorskip("rl_zoo3")
    import subprocess
    import sys

    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "sac", "--env", "Planar2Track-v0", "--gym-packages",
           "fuzzy_envs", "--conf-file", str(ROOT / "hyperparams" / "sac.yml"), "--env-kwargs", "control_dt:0.01",
           "duration:0.5", "-n", "64", "-params", "learning_starts:32", "--eval-freq", "-1", "-f", str(tmp_path)]
    assert subprocess.run(cmd, cwd=ROOT, capture_output=True, timeout=600).returncode == 0
