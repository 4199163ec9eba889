"""Residual RL: ResidualAction bounds, zero correction == base policy, ResidualPolicy load/refusal."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import fuzzy_envs  # noqa: F401
from baselines.joint_control import PD, ComputedTorque
from baselines.rl import ResidualSpec, SB3Policy, TrainSpec, read_metadata, train
from baselines.rl.config import preprocess
from baselines.rl.residual import ResidualAction, ResidualPolicy, resolve_base
from fuzzy_envs.evaluation import evaluate

KW = {"control_dt": 0.01, "duration": 0.5}


def test_public_names_and_deprecated_alias() -> None:
    import importlib
    import sys

    import baselines
    import baselines.rl

    assert baselines.ResidualPolicy is baselines.rl.ResidualPolicy is ResidualPolicy
    assert baselines.ResidualAction is baselines.rl.ResidualAction is ResidualAction
    sys.modules.pop("baselines.residual", None)  # README names baselines.residual: kept as a warning alias
    with pytest.warns(DeprecationWarning, match=r"baselines\.residual is deprecated"):
        alias = importlib.import_module("baselines.residual")
    assert alias.ResidualPolicy is ResidualPolicy and alias.ResidualAction is ResidualAction
    assert alias.resolve_base is resolve_base


def test_bounds_are_a_fraction_of_the_actuator_range() -> None:
    env = ResidualAction(gym.make("DirectDrive2Track-v0", **KW), ComputedTorque.from_env, fraction=0.2)
    np.testing.assert_allclose(env.action_space.high, [30.0, 3.0])  # 0.2 × (150, 15) N·m
    np.testing.assert_allclose(env.action_space.low, [-30.0, -3.0])
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([1e3, -1e3], np.float32))  # beyond the bound → clipped
    np.testing.assert_allclose(info["residual_action"], [30.0, -3.0])
    np.testing.assert_allclose(info["action"], info["base_action"] + info["residual_action"], rtol=1e-6)
    with pytest.raises(ValueError, match=r"fraction must be .* in \(0, 1\]"):
        ResidualAction(gym.make("Planar2Track-v0", **KW), PD.from_env, fraction=1.5)
    with pytest.raises(TypeError, match="base_policy must be"):
        ResidualAction(gym.make("Planar2Track-v0", **KW), 42)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="cannot import base policy"):
        resolve_base("nowhere.Nothing", gym.make("Planar2Track-v0", **KW))


def test_the_correction_cost_prices_the_single_env_correction() -> None:
    free, priced = (ResidualAction(gym.make("DirectDrive2Track-v0", **KW), ComputedTorque.from_env, cost=c)
                    for c in (0.0, 2.0))  # fmt: skip
    free.reset(seed=3)
    priced.reset(seed=3)
    delta = np.array([-30.0, 1.5], np.float32)  # the full bound, half of it
    obs_f, r_f, _, _, info_f = free.step(delta)
    obs_p, r_p, _, _, info_p = priced.step(delta)
    np.testing.assert_array_equal(obs_f, obs_p)
    assert info_p["correction_cost"] == pytest.approx(2.0 * (1.0 + 0.25) / 2)
    assert r_f - r_p == pytest.approx(info_p["correction_cost"])
    assert "correction_cost" not in info_f
    with pytest.raises(ValueError, match=r"correction cost must be a finite number >= 0 \(reward .*\), got -1"):
        ResidualAction(gym.make("DirectDrive2Track-v0", **KW), ComputedTorque.from_env, cost=-1)


@pytest.mark.parametrize("base_name", ["PD", "LyapunovFuzzyPD"])
def test_zero_correction_equals_base_policy(base_name: str) -> None:
    if base_name == "PD":
        factory = PD.from_env
    else:
        module = pytest.importorskip("agents.lyapunov_pd")  # tests/agents shadows the lazy `agents` exports
        factory = module.LyapunovFuzzyPD.from_env
    plain = gym.make("Planar2Track-v0", payload_kg=0.205, **KW)
    base = factory(plain)
    wrapped = ResidualAction(gym.make("Planar2Track-v0", payload_kg=0.205, **KW), factory)
    obs_a, _ = plain.reset(seed=4)
    obs_b, _ = wrapped.reset(seed=4)
    for _ in range(50):
        u, _ = base.predict(obs_a)
        obs_a, r_a, *_ = plain.step(u)
        obs_b, r_b, *_ = wrapped.step(np.zeros(2, np.float32))
        np.testing.assert_array_equal(obs_a, obs_b)
        assert r_a == r_b


@pytest.fixture(scope="module")
def residual_model(tmp_path_factory: pytest.TempPathFactory) -> Path:
    entry = {"n_timesteps": 64, "policy": "MlpPolicy", "policy_kwargs": "dict(net_arch=[16, 16])",
             "learning_starts": 32, "batch_size": 32, "buffer_size": 500, "train_freq": 8, "gradient_steps": 1,
             "env_wrapper": [{"gymnasium.wrappers.RescaleAction": {"min_action": -1.0, "max_action": 1.0}}]}
    spec = TrainSpec(algo="sac", env_id="Planar2Track-v0", out=tmp_path_factory.mktemp("res") / "m",
                     config=preprocess("sac", "Planar2Track-v0", entry), env_kwargs=KW, progress_bar=False,
                     tensorboard=False, save_freq=0,
                     residual=ResidualSpec(base=PD.from_env, name="baselines.joint_control.PD", fraction=0.1))
    return train(spec)


def test_residual_policy_matches_wrapper(residual_model: Path) -> None:
    meta = read_metadata(residual_model)[1]
    assert meta["residual"]["base"] == "baselines.joint_control.PD"
    np.testing.assert_allclose(meta["physical_action_high"], [1.0, 1.0])  # 0.1 × 10 V
    env = gym.make("Planar2Track-v0", **KW)
    policy = ResidualPolicy.from_env(env, path=residual_model, base=PD.from_env)
    obs, _ = env.reset(seed=1)
    u, _ = policy.predict(obs)
    u_base, _ = PD.from_env(env).predict(obs)
    assert np.all(np.abs(u - u_base) <= 1.0 + 1e-5)  # the correction stays inside its bound
    delta, _ = policy.correction.predict(obs)
    np.testing.assert_allclose(u, np.clip(u_base + delta, -10, 10), rtol=1e-6)
    part_base, part_delta = policy.parts(obs)  # what predict sums (no dead zone here: the correction itself)
    assert np.array_equal(part_base, np.asarray(u_base, float)) and np.array_equal(part_delta, np.asarray(delta, float))
    assert np.array_equal(u, np.clip(part_base + part_delta, -10, 10).astype(np.float32))
    assert len(evaluate(policy, env, seeds=[0])) == 1
    # the metadata's base is used when none is given
    assert type(ResidualPolicy.load(residual_model, env).base).__name__ == "PD"


def test_residual_refusals(residual_model: Path) -> None:
    env = gym.make("Planar2Track-v0", **KW)
    with pytest.raises(ValueError, match=r"trained as a residual on baselines\.joint_control\.PD"):
        ResidualPolicy.load(residual_model, env, base=ComputedTorque.from_env)
    with pytest.raises(ValueError, match="a residual model"):
        SB3Policy.load(residual_model, env)
    with pytest.raises(ValueError, match="needs path"):
        ResidualPolicy.from_env(env)


def test_residual_hold_script_shows_the_dead_zone_at_rest(capsys: pytest.CaptureFixture[str]) -> None:
    """scripts/residual_hold.py on the shipped residual over SOFC (seed 0, dead zone 30 %): while the paper step
    holds still at 4 kg no correction reaches joint 1 (the README's claim); a non-residual folder is refused."""
    import importlib.util

    root = Path(__file__).resolve().parents[2]
    spec = importlib.util.spec_from_file_location("residual_hold", root / "scripts" / "residual_hold.py")
    assert spec is not None and spec.loader is not None
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    assert script.main([str(root / "models/residual_ppo_sofc/ScaraTrack-v0/s0"), "--payload", "4.0"]) == 0
    joint1 = next(line for line in capsys.readouterr().out.splitlines() if "joint 1" in line)
    assert "correction    0.00 ±  0.00" in joint1, joint1
    assert script.main([str(root / "models/ppo/ScaraTrack-v0/s0")]) == 2
    assert "is not a residual model" in capsys.readouterr().err
