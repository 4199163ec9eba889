"""Residual RL on the batched backend: ResidualVectorAction (zero correction == the base's batched rollout,
per-env resets of stateful bases), and a batched residual training that ResidualPolicy loads on the PyBullet env."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import fuzzy_envs  # noqa: F401 - registers the ids
from agents.adaptive_ctc import AdaptiveFuzzyCTC
from baselines.rl import ResidualSpec, TrainSpec, read_metadata, train
from baselines.rl.config import preprocess
from baselines.rl.residual import ResidualPolicy, ResidualVectorAction, gate
from baselines.rl.training import probe_env
from fuzzy_envs.evaluation import batched_rollout, evaluate
from fuzzy_envs.vector import make_vector
from fuzzybench.train import residual_spec

KW = {"control_dt": 0.01, "duration": 0.5}
#: the residual bases of issue 14 with their env ids (names of fuzzybench/policies.py)
BASES = [("LyapunovFuzzyPD", "Planar2Track-v0"), ("CTC", "DirectDrive2Track-v0"),
         ("AdaptiveFuzzyCTC", "DirectDrive2Track-v0"), ("SelfOrganizingFuzzy", "ScaraTrack-v0")]  # fmt: skip
RESCALE = [{"gymnasium.wrappers.RescaleAction": {"min_action": -1.0, "max_action": 1.0}}]


def residual_venv(env_id: str, base: Any, n: int, fraction: float = 0.2, cost: float = 0.0, deadzone: float = 0.0,
                  **kwargs: Any) -> ResidualVectorAction:
    single = gym.make(env_id, **kwargs)
    try:
        vec = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point",
                           autoreset_mode=AutoresetMode.SAME_STEP, **kwargs)  # fmt: skip
        return ResidualVectorAction(vec, base, fraction, single_env=single, cost=cost, deadzone=deadzone)
    finally:
        single.close()


@pytest.mark.parametrize(("name", "env_id"), BASES)
def test_zero_correction_equals_the_base_batched_rollout(name: str, env_id: str) -> None:
    base = residual_spec(name, 0.2, ResidualSpec).base  # Class.from_env
    seeds = [3, 4, 5]
    venv = residual_venv(env_id, base, len(seeds), **KW)
    reference = make_vector(env_id, num_envs=len(seeds), **KW)
    single = gym.make(env_id, **KW)
    try:
        stateless = getattr(base(single), "stateful", True) is False
        batched = hasattr(base(single), "batch")  # the SOFC: one batch object holds the per-env states
        assert venv.shared is stateless and (venv.batch is not None) is batched
        assert len(venv.bases) == (1 if stateless or batched else len(seeds))
        policies = [base(single)] if stateless else [base(single) for _ in seeds]
        trajs = batched_rollout(policies, reference, seeds)
        venv.reset(seed=seeds)
        steps = venv.unwrapped.max_episode_steps
        for k in range(steps):
            _, _, terminated, truncated, info = venv.step(np.zeros((len(seeds), 2), np.float32))
            for i in range(len(seeds)):
                np.testing.assert_array_equal(info["q"][i], trajs[i].q[k])
                np.testing.assert_array_equal(info["action"][i], trajs[i].action[k])
            np.testing.assert_array_equal(info["residual_action"], 0.0)
            np.testing.assert_allclose(info["base_action"], info["action"], rtol=1e-6)
        assert np.all(terminated | truncated) and all(len(t.t) == steps for t in trajs)
    finally:
        venv.close()
        reference.close()
        single.close()


def test_the_correction_cost_is_subtracted_from_the_reward_and_nothing_else_changes() -> None:
    base = residual_spec("CTC", 0.2, ResidualSpec).base
    free, priced = (residual_venv("DirectDrive2Track-v0", base, 2, cost=c, **KW) for c in (0.0, 0.5))
    try:
        assert priced.cost == 0.5 and free.cost == 0.0
        free.reset(seed=[1, 2])
        priced.reset(seed=[1, 2])
        delta = np.array([[15.0, -3.0], [0.0, 1.5]], np.float32)  # (1/2, 1) and (0, 1/2) of the bound (30, 3)
        obs_f, r_f, _, _, info_f = free.step(delta)
        obs_p, r_p, _, _, info_p = priced.step(delta)
        np.testing.assert_array_equal(obs_f, obs_p)
        expected = 0.5 * np.array([(0.25 + 1.0) / 2, (0.0 + 0.25) / 2])
        np.testing.assert_allclose(info_p["correction_cost"], expected)
        np.testing.assert_allclose(r_f - r_p, expected, rtol=1e-6)
        assert "correction_cost" not in info_f
    finally:
        free.close()
        priced.close()
    for bad in (-0.1, float("nan"), float("inf"), True):
        with pytest.raises(ValueError, match="correction cost must be a finite number >= 0"):
            residual_venv("DirectDrive2Track-v0", base, 1, cost=bad, **KW)  # type: ignore[arg-type]


def test_correction_bounds_and_clipping() -> None:
    venv = residual_venv("DirectDrive2Track-v0", residual_spec("CTC", 0.2, ResidualSpec).base, 2, **KW)
    try:
        np.testing.assert_allclose(venv.single_action_space.high, [30.0, 3.0])  # 0.2 × (150, 15) N·m
        assert venv.action_space.shape == (2, 2)
        venv.reset(seed=0)
        _, _, _, _, info = venv.step(np.array([[1e3, -1e3], [-1e3, 1e3]], np.float32))
        np.testing.assert_allclose(info["residual_action"], [[30.0, -3.0], [-30.0, 3.0]])
        np.testing.assert_allclose(info["action"], np.clip(info["base_action"] + info["residual_action"],
                                                           [-150, -15], [150, 15]), rtol=1e-6)  # fmt: skip
    finally:
        venv.close()


class PerPlantAFC(AdaptiveFuzzyCTC):
    """The AFC without its batch: ResidualVectorAction falls back to one instance per env."""

    batch = None  # type: ignore[assignment]


def test_stateful_base_is_reset_at_its_own_episode_end() -> None:
    """Env 0 restarts (reset_mask) 10 steps after env 1 started, so env 1's episode ends first: at that step
    base 1 is reset (before it acts on the next episode's first observation), base 0 is not."""
    base = PerPlantAFC.from_env
    venv = residual_venv("DirectDrive2Track-v0", base, 2, **KW)
    try:
        assert not venv.shared and venv.batch is None and venv.bases[0] is not venv.bases[1]
        calls = [0, 0]
        for i, b in enumerate(venv.bases):
            original = b.reset

            def counted(i: int = i, original: Any = original) -> None:
                calls[i] += 1
                original()

            b.reset = counted  # type: ignore[method-assign]
        zero = np.zeros((2, 2), np.float32)
        venv.reset(seed=[7, 8])
        assert calls == [1, 1]
        for _ in range(10):
            venv.step(zero)
        venv.reset(options={"reset_mask": np.array([True, False])})
        assert calls == [2, 1]  # only env 0's base
        steps = venv.unwrapped.max_episode_steps
        for _ in range(steps - 11):
            *_, terminated, truncated, _ = venv.step(zero)
            assert not np.any(terminated | truncated)
        _, _, terminated, truncated, _ = venv.step(zero)  # env 1's last step
        assert list(terminated | truncated) == [False, True]
        assert calls == [2, 2]
        fresh = base(gym.make("DirectDrive2Track-v0", **KW))
        np.testing.assert_array_equal(venv.bases[1].theta_f, fresh.theta_f)  # reset before acting again
        assert venv.bases[1].n_updates == 0 and venv.bases[0].n_updates > 0
        for _ in range(10):
            *_, terminated, truncated, _ = venv.step(zero)
        assert list(terminated | truncated) == [True, False] and calls == [3, 2]
    finally:
        venv.close()


def test_a_batched_stateful_base_resets_only_the_rows_whose_episode_ended() -> None:
    """The same schedule with the AFC's batch (one object for both envs): row 1 restarts at its episode end."""
    venv = residual_venv("DirectDrive2Track-v0", residual_spec("AdaptiveFuzzyCTC", 0.2, ResidualSpec).base, 2, **KW)
    try:
        assert venv.batch is not None and len(venv.bases) == 1
        resets: list[list[int]] = []
        original = venv.batch.reset

        def recorded(envs: Any = None) -> None:
            resets.append(np.asarray(envs).tolist())
            original(envs)

        venv.batch.reset = recorded
        zero = np.zeros((2, 2), np.float32)
        venv.reset(seed=[7, 8])
        for _ in range(10):
            venv.step(zero)
        venv.reset(options={"reset_mask": np.array([True, False])})
        steps = venv.unwrapped.max_episode_steps
        for _ in range(steps - 10):
            venv.step(zero)
        assert resets == [[0, 1], [0], [1]]
        fresh = AdaptiveFuzzyCTC.from_env(gym.make("DirectDrive2Track-v0", **KW))
        np.testing.assert_array_equal(venv.batch.theta_f[1], fresh.theta_f)
        assert venv.batch.n_updates[1] == 0 and venv.batch.n_updates[0] > 0
    finally:
        venv.close()


def test_residual_vector_refusals() -> None:
    base = residual_spec("AdaptiveFuzzyCTC", 0.2, ResidualSpec).base
    single = gym.make("DirectDrive2Track-v0", **KW)
    try:
        with pytest.raises(ValueError, match="SAME_STEP"):
            ResidualVectorAction(make_vector("DirectDrive2Track-v0", num_envs=2, **KW), base, single_env=single)
        same_step = {"autoreset_mode": AutoresetMode.SAME_STEP, **KW}
        with pytest.raises(ValueError, match="stateful"):  # one instance cannot drive two plants
            ResidualVectorAction(make_vector("DirectDrive2Track-v0", num_envs=2, **same_step), base(single))
        with pytest.raises(ValueError, match="needs single_env"):
            ResidualVectorAction(make_vector("DirectDrive2Track-v0", num_envs=2, **same_step), base)
        with pytest.raises(ValueError, match=r"fraction must be"):
            ResidualVectorAction(make_vector("DirectDrive2Track-v0", num_envs=2, **same_step), base, 1.5,
                                 single_env=single)  # fmt: skip
        venv = ResidualVectorAction(make_vector("DirectDrive2Track-v0", num_envs=2, **same_step), base,
                                    single_env=single)  # fmt: skip
        with pytest.raises(RuntimeError, match="reset"):
            venv.step(np.zeros((2, 2), np.float32))
    finally:
        single.close()


@pytest.mark.parametrize(("name", "env_id", "cost", "deadzone"), [
    ("AdaptiveFuzzyCTC", "DirectDrive2Track-v0", 0.0, 0.0),
    ("LyapunovFuzzyPD", "Planar2Track-v0", 0.3, 0.0),
    ("CTC", "DirectDrive2Track-v0", 1.0, 0.3),
])  # fmt: skip
def test_batched_residual_training_loads_on_pybullet(tmp_path: Path, name: str, env_id: str, cost: float,
                                                     deadzone: float) -> None:
    entry = {"n_timesteps": 4096, "n_envs": 16, "policy": "MlpPolicy", "policy_kwargs": "dict(net_arch=[16, 16])",
             "n_steps": 64, "batch_size": 256, "n_epochs": 1, "normalize": "dict(norm_obs=True, norm_reward=True)",
             "env_wrapper": RESCALE}  # fmt: skip
    residual = residual_spec(name, 0.2, ResidualSpec, cost, deadzone)
    spec = TrainSpec(algo="ppo", env_id=env_id, out=tmp_path / "run", config=preprocess("ppo", env_id, entry),
                     env_kwargs=KW, progress_bar=False, tensorboard=False, save_freq=0, backend="batched",
                     residual=residual, curve_freq=2048, curve_seeds=2)  # fmt: skip
    out = train(spec)
    folder, meta = read_metadata(out)
    assert meta["backend"] == "batched" and meta["steps_done"] == 4096
    # the residual entries as the pybullet backend writes them (from the probe of the single env)
    pybullet = probe_env(TrainSpec(**{**spec.__dict__, "backend": "pybullet", "curve_freq": 0}))
    for key in ("physical_action_low", "physical_action_high", "model_action_space", "env_action_high"):
        assert meta[key] == pybullet[key], key
    priced = {"cost": cost} if cost else {}  # a run without a correction cost (or dead zone) records none
    priced |= {"deadzone": deadzone} if deadzone else {}
    assert meta["wrappers"][0] == {"name": "baselines.residual.ResidualAction",
                                   "kwargs": {"base_policy": residual.name, "fraction": 0.2, **priced}}  # fmt: skip
    assert meta["residual"] == {"base": residual.name, "fraction": 0.2, "bound": meta["physical_action_high"],
                                **priced}  # fmt: skip
    curve = (folder / "curve.csv").read_text().splitlines()
    assert curve[0] == "steps,wall_s,heldout" and len(curve) == 4  # 0, 2048, 4096: base + correction scored

    env = gym.make(env_id, control_dt=0.01)
    try:
        policy = ResidualPolicy.load(out, env)
        assert type(policy.base).__name__ == {"CTC": "ComputedTorque"}.get(name, name)
        twin = type(policy.base).from_env(env)  # a stateful base adapts in predict: a twin sees the same inputs
        obs, _ = env.reset(seed=1)
        policy.reset()
        for _ in range(5):
            u, _ = policy.predict(obs)
            u_base, _ = twin.predict(obs)
            delta, _ = policy.correction.predict(obs)
            bound = np.asarray(meta["physical_action_high"])
            assert np.all(np.abs(delta) <= bound + 1e-5)
            applied = gate(np.clip(np.asarray(delta, float), -bound, bound), bound, deadzone)
            space = env.action_space
            np.testing.assert_allclose(u, np.clip(u_base + applied, space.low, space.high), rtol=1e-6)
            obs, *_ = env.step(u)
    finally:
        env.close()
    # the curve's batched scoring of base + correction is the PyBullet evaluation's
    single = gym.make(env_id, **KW)
    try:
        row = evaluate(ResidualPolicy.load(out, single), single, seeds=[0]).iloc[0]
    finally:
        single.close()
    batched = evaluate(lambda e: ResidualPolicy.load(out, e), env_id, [0], backend="batched", **KW).iloc[0]
    assert not row["failed"] and abs(row["rms_j1"] - batched["rms_j1"]) < 1e-6


@pytest.mark.parametrize(("stack", "tau"), [(1, None), (3, None), (1, 0.5)])
def test_the_last_curve_row_scores_the_saved_model(tmp_path: Path, stack: int, tau: float | None) -> None:
    """The curve's last row is the saved model's score: scored after the last update (rows used to be scored
    inside a rollout, before the policy's latest update), and with ``frame_stack`` by a policy that stacks frames
    per plant like the loaded model (the curve used to score single frames and failed on its first row); the
    same with the error integral (per plant as well)."""
    from baselines.rl.training import curve_metric, curve_seeds, curve_settings

    entry = {"n_timesteps": 2048, "n_envs": 16, "policy": "MlpPolicy", "policy_kwargs": "dict(net_arch=[16, 16])",
             "n_steps": 64, "batch_size": 256, "n_epochs": 1, "normalize": "dict(norm_obs=True, norm_reward=True)",
             "frame_stack": stack, "env_wrapper": RESCALE,
             **({} if tau is None else {"error_integral": tau})}  # fmt: skip
    env_id = "DirectDrive2Track-v0"
    spec = TrainSpec(algo="ppo", env_id=env_id, out=tmp_path / "run", config=preprocess("ppo", env_id, entry),
                     env_kwargs=KW, progress_bar=False, tensorboard=False, save_freq=0, backend="batched",
                     residual=residual_spec("CTC", 0.2, ResidualSpec), curve_freq=2048, curve_seeds=2)  # fmt: skip
    folder, meta = read_metadata(train(spec))
    assert meta["frame_stack"] == stack and meta.get("error_integral") == tau
    rows = (folder / "curve.csv").read_text().splitlines()
    assert rows[0] == "steps,wall_s,heldout" and len(rows) == 3  # 0 and 2048
    single = gym.make(env_id, **KW)
    try:
        correction = ResidualPolicy.load(folder, single).correction
        assert correction.n_stack == stack and (correction.integral is None) == (tau is None)
    finally:
        single.close()
    kwargs = curve_settings(KW)["heldout"]
    saved = curve_metric(evaluate(lambda e: ResidualPolicy.load(folder, e), env_id, curve_seeds(kwargs, 2),
                                  backend="batched", **kwargs))  # fmt: skip
    assert float(rows[-1].split(",")[2]) == pytest.approx(saved, rel=1e-6)


def test_the_dead_zone_applies_zero_inside_it_and_still_reaches_the_bound() -> None:
    bound = np.array([30.0, 3.0])  # N*m, the direct_drive2 correction bound at 20 %
    np.testing.assert_array_equal(gate(np.array([10.0, -2.0]), bound, 0.5), [0.0, -1.0])  # -(2 - 1.5) / 0.5
    np.testing.assert_array_equal(gate(bound, bound, 0.5), bound)
    np.testing.assert_array_equal(gate(-bound, bound, 0.3), -bound)
    np.testing.assert_array_equal(gate(np.array([0.1, 0.01]), bound, 0.0), [0.1, 0.01])
    base = residual_spec("CTC", 0.2, ResidualSpec).base
    gated, free = (residual_venv("DirectDrive2Track-v0", base, 2, cost=1.0, deadzone=d, **KW) for d in (0.5, 0.0))
    zero = residual_venv("DirectDrive2Track-v0", base, 2, **KW)
    try:
        o_g, o_z = gated.reset(seed=4)[0], zero.reset(seed=4)[0]
        free.reset(seed=4)
        rng = np.random.default_rng(0)
        for _ in range(30):  # inside the dead zone: exactly the base, bit for bit, and no correction cost
            a = rng.uniform(-0.5, 0.5, (2, 2)) * bound
            o_g, r_g, *_, info = gated.step(a)
            o_z, r_z, *_ = zero.step(np.zeros((2, 2)))
            assert np.array_equal(o_g, o_z) and np.array_equal(r_g, r_z)
            assert np.all(info["residual_action"] == 0.0) and np.all(info["correction_cost"] == 0.0)
        a = np.array([[30.0, -2.0], [20.0, 3.0]])  # outside: the gated correction is applied and priced
        info_g, info_f = gated.step(a)[4], free.step(gate(a, bound, 0.5))[4]
        np.testing.assert_array_equal(info_g["residual_action"], [[30.0, -1.0], [10.0, 3.0]])
        np.testing.assert_array_equal(info_g["residual_action"], info_f["residual_action"])
        np.testing.assert_allclose(info_g["correction_cost"], info_f["correction_cost"])
    finally:
        for v in (gated, free, zero):
            v.close()
    for bad in (1.0, -0.1, True, float("nan")):
        with pytest.raises(ValueError, match=r"dead zone must be a number in \[0, 1\)"):
            residual_venv("DirectDrive2Track-v0", base, 1, deadzone=bad, **KW)  # type: ignore[arg-type]
