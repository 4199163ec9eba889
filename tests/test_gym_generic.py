"""Gymnasium's generic env checks, run on every registered id as Gymnasium's own suite runs them on its
envs: ``check_env`` with default arguments (render modes included, on a headless machine), same-seed
determinism, pickling and deepcopy into an independent client, the ``gym.make(env.spec)`` round trip,
``rgb_array`` rendering, ``reset(seed=None)`` after a seeded reset, ``gym.make_vec`` (sync and async)
and SB3's ``DummyVecEnv``/``SubprocVecEnv``; plus: the simulated masses are the plant's after every reset.
"""

from __future__ import annotations

import copy
import pickle
import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pybullet as p
import pytest
from gymnasium.utils.env_checker import check_env, data_equivalence

import fuzzy_envs
from fuzzy_envs.registration import TRACKING_IDS

ENV_IDS = list(fuzzy_envs.ENV_IDS)
#: short episodes keep the suite fast; every id still runs its own physics and task
SHORT = {"WireDiggerTrack-v0": {"duration": 0.2}, "WireDiggerDig-v0": {"duration": 0.2}}
RANDOMISED = {  # a setting of each family that draws something at reset
    "Planar2Track-v0": {"trajectory": "random", "plant_perturbation": 0.2, "random_initial_error": 0.05},
    "DirectDrive2Track-v0": {"trajectory": "random", "plant_perturbation": 0.2, "sensor_noise": 1e-4},
    "ScaraTrack-v0": {"trajectory": "random", "plant_perturbation": 0.2, "torque_disturbance": 1.0},
    "Planar2Reach-v0": {"target": "random"},
    "Arm7PathTrack-v0": {"path": "random_line", "path_duration": 1.0},
    "WireDiggerTrack-v0": {"trajectory": "random", "duration": 0.2},
    "WireDiggerDig-v0": {"soil_spread": 0.3, "duration": 0.2},
}


def _make(env_id: str, **kw: Any) -> gym.Env:
    return gym.make(env_id, **{**SHORT.get(env_id, {}), **kw})


def _rollout(env: gym.Env, actions: list[np.ndarray]) -> list[Any]:
    out = []
    for a in actions:
        obs, r, term, trunc, _ = env.step(a)
        out.append((obs, r, term, trunc))
        if term or trunc:
            break
    return out


def _actions(env: gym.Env, n: int, seed: int = 0) -> list[np.ndarray]:
    space = env.action_space
    space.seed(seed)
    return [(0.3 * space.sample()).astype(space.dtype) for _ in range(n)]


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_check_env_with_default_arguments(env_id: str) -> None:
    env = _make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "human" without a display warns; check_env itself warns on wrappers
        check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize("env_id", [e for e in ENV_IDS if "Reach" in e])
def test_check_env_goal_conditioned(env_id: str) -> None:
    env = gym.make(env_id, goal_conditioned=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_same_seed_same_rollout(env_id: str) -> None:
    kw = RANDOMISED.get(env_id, {})
    a, b = _make(env_id, **kw), _make(env_id, **kw)
    oa, _ = a.reset(seed=11)
    ob, _ = b.reset(seed=11)
    assert data_equivalence(oa, ob)
    acts = _actions(a, 30)
    assert data_equivalence(_rollout(a, acts), _rollout(b, acts))
    a.close()
    b.close()


@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_copy_is_independent_and_continues_identically(env_id: str, how: str) -> None:
    env = _make(env_id, **RANDOMISED.get(env_id, {}))
    env.reset(seed=3)
    acts = _actions(env, 40)
    _rollout(env, acts[:10])
    clone = pickle.loads(pickle.dumps(env)) if how == "pickle" else copy.deepcopy(env)
    assert clone.unwrapped.sim.client != env.unwrapped.sim.client
    assert data_equivalence(_rollout(clone, acts[10:]), _rollout(env, acts[10:]))
    # the random generator was copied too: the next episodes agree
    assert data_equivalence(clone.reset()[0], env.reset()[0])
    client = env.unwrapped.sim.client
    clone.close()
    del clone
    assert p.isConnected(client), "closing the copy disconnected the original"
    env.step(acts[0])
    env.close()


def test_copy_keeps_link_masses_changed_after_the_load() -> None:
    """The digger changes the scoop's mass as soil fills it; a copy must simulate the same mass."""
    env = gym.make("WireDiggerDig-v0", duration=0.2)
    env.reset(seed=0)
    sim = env.unwrapped.sim
    sim.set_link_mass(3, 1.7, (0.01, 0.02, 0.03))
    clone = copy.deepcopy(env)
    assert clone.unwrapped.sim.link_dynamics(3) == sim.link_dynamics(3) == (1.7, (0.01, 0.02, 0.03))
    acts = _actions(env, 20)
    assert data_equivalence(_rollout(clone, acts), _rollout(env, acts))
    clone.close()
    env.close()


def test_copy_of_a_closed_env_is_closed() -> None:
    env = gym.make("Planar2Track-v0", duration=0.1)
    env.reset(seed=0)
    env.close()
    clone = copy.deepcopy(env)
    with pytest.raises(RuntimeError, match="after close"):
        clone.reset()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_make_from_spec_gives_the_same_env(env_id: str) -> None:
    env = _make(env_id, **RANDOMISED.get(env_id, {}))
    again = gym.make(env.spec)
    assert str(again) == str(env)
    assert again.spec == env.spec
    assert again.unwrapped.max_episode_steps == env.unwrapped.max_episode_steps
    o1, _ = env.reset(seed=5)
    o2, _ = again.reset(seed=5)
    assert data_equivalence(o1, o2)
    acts = _actions(env, 20)
    assert data_equivalence(_rollout(env, acts), _rollout(again, acts))
    env.close()
    again.close()


def test_make_from_spec_with_a_new_duration_gets_the_new_length() -> None:
    env = gym.make("Planar2Track-v0", duration=0.5)
    shorter = gym.make(env.spec, duration=0.01)
    shorter.reset(seed=0)
    steps = 0
    trunc = False
    while not trunc:
        *_, trunc, _ = shorter.step(np.zeros(2, np.float32))
        steps += 1
    assert steps == 10
    env.close()
    shorter.close()


@pytest.mark.parametrize(
    ("env_id", "kwargs", "name"),
    [
        ("Planar2Reach-v0", {"robot": "arm7"}, "robot"),
        ("Arm7PathTrack-v0", {"task": "reach"}, "task"),
        ("ScaraTrack-v0", {"robot": "planar2"}, "robot"),
        ("ScaraTrack-v0", {"_robot": "planar2"}, "_robot"),
        ("WireDiggerTrack-v0", {"task": "dig"}, "task"),
    ],
)
def test_arguments_an_id_fixes_are_refused(env_id: str, kwargs: dict, name: str) -> None:
    with pytest.raises(TypeError, match=name):
        gym.make(env_id, **kwargs)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_rgb_array_render(env_id: str) -> None:
    env = _make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert isinstance(img, np.ndarray) and img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert img.std() > 0  # not a blank frame
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_reset_without_seed_after_seeded_reset(env_id: str) -> None:
    env = _make(env_id, **RANDOMISED.get(env_id, {}))
    env.reset(seed=1)
    obs, info = env.reset(seed=None)
    assert env.observation_space.contains(obs)
    assert isinstance(info, dict)
    env.close()
    env.close()  # twice is allowed


@pytest.mark.parametrize("mode", ["sync", "async"])
@pytest.mark.parametrize("env_id", ["Planar2Track-v0", "Arm7Reach-v0", "WireDiggerDig-v0"])
def test_make_vec(env_id: str, mode: str) -> None:
    vec = gym.make_vec(env_id, num_envs=2, vectorization_mode=mode, **SHORT.get(env_id, {}))
    obs, _ = vec.reset(seed=0)
    assert obs.shape == (2, *vec.single_observation_space.shape)
    for _ in range(3):
        obs, rew, _term, _trunc, _ = vec.step(vec.action_space.sample() * 0)
    assert np.isfinite(obs).all() and np.isfinite(rew).all()
    vec.close()


@pytest.mark.parametrize("cls", ["DummyVecEnv", "SubprocVecEnv"])
def test_sb3_vec_envs(cls: str) -> None:
    vec_env = pytest.importorskip("stable_baselines3.common.vec_env")
    maker = getattr(vec_env, cls)
    kwargs = {"start_method": "spawn"} if cls == "SubprocVecEnv" else {}
    # "module:id" imports the module (and so registers the ids) in a spawned worker too
    vec = maker([lambda: gym.make("fuzzy_envs:ScaraTrack-v0")] * 2, **kwargs)
    vec.seed(0)
    obs = vec.reset()
    for _ in range(3):
        obs, rew, _done, _ = vec.step(np.zeros((2, 2), np.float32))
    assert obs.shape[0] == 2 and np.isfinite(obs).all() and np.isfinite(rew).all()
    vec.close()


# --- the simulated plant is the one the env says ------------------------------------------------------
def _simulated(env: gym.Env) -> list[tuple[float, list[float]]]:
    u = env.unwrapped
    n = p.getNumJoints(u.sim.body, physicsClientId=u.sim.client)
    return [(m, sorted(i)) for m, i in (u.sim.link_dynamics(k) for k in range(n))]


def _declared(spec: Any) -> list[tuple[float, list[float]]]:
    out = []
    for link in spec.links:
        ixx, iyy, izz, ixy, ixz, iyz = link.inertial.inertia
        tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        out.append((link.inertial.mass, sorted(np.linalg.eigvalsh(tensor))))
    return out


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_simulated_masses_and_inertias_equal_the_plant_after_every_reset(env_id: str) -> None:
    kw = dict(RANDOMISED.get(env_id, {}))
    if env_id in TRACKING_IDS:
        kw["payload_kg"] = 0.1
    env = _make(env_id, **kw)
    seen = set()
    for seed in range(4):
        env.reset(seed=seed)
        u = env.unwrapped
        spec = getattr(u, "plant_spec", u.base_spec)
        sim, declared = _simulated(env), _declared(spec)
        assert len(sim) == len(declared)
        for (m_sim, i_sim), (m_dec, i_dec) in zip(sim, declared):
            assert m_sim == pytest.approx(m_dec, rel=1e-12)
            np.testing.assert_allclose(i_sim, i_dec, rtol=1e-9, atol=1e-15)
        seen.add(tuple(m for m, _ in sim))
        _rollout(env, _actions(env, 5, seed))
    if env_id in TRACKING_IDS:  # perturbation draws a new plant per seed, and the simulation has it
        assert len(seen) == 4
    env.close()


@pytest.mark.parametrize("env_id", list(TRACKING_IDS))
def test_pd_error_differs_between_seeds_under_plant_perturbation(env_id: str) -> None:
    from baselines import PD

    def rms(seed: int, perturbation: float) -> float:
        env = gym.make(env_id, plant_perturbation=perturbation, duration=0.5)
        pd = PD.from_env(env)
        obs, _ = env.reset(seed=seed)
        errs = []
        for _ in range(env.unwrapped.max_episode_steps):
            obs, _, term, trunc, info = env.step(pd.predict(obs)[0])
            errs.append(info["error"])
            if term or trunc:
                break
        env.close()
        return float(np.sqrt(np.mean(np.square(errs))))

    nominal = [rms(s, 0.0) for s in (0, 1)]
    perturbed = [rms(s, 0.2) for s in (0, 1)]
    assert nominal[0] == nominal[1]
    assert perturbed[0] != perturbed[1]
    assert perturbed[0] != nominal[0] and perturbed[1] != nominal[0]
