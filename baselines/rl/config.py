"""Hyperparameters in rl-baselines3-zoo's format, read with the zoo's semantics.

A file ``hyperparams/<algo>.yml`` maps env ids to entries; an entry holds the algorithm's
constructor arguments plus the zoo's own keys, which are taken out before the constructor is
called (``rl_zoo3/exp_manager.py``, ``_preprocess_hyperparams``):

=================  ==========================================================================
key                meaning (zoo semantics)
=================  ==========================================================================
``n_timesteps``    training budget [env steps] (required)
``n_envs``         parallel envs (default 1)
``normalize``      ``true``, or a Python dict expression of :class:`VecNormalize` kwargs; the
                   algorithm's ``gamma`` is copied into it
``env_wrapper``    a dotted class name, or a list of names / ``{name: kwargs}`` applied in order
``frame_stack``    :class:`VecFrameStack` depth
``monitor_kwargs`` kwargs of SB3's ``Monitor`` (e.g. ``info_keywords``), dict or Python string
``policy_kwargs``  Python dict expression (``nn`` = ``torch.nn``)
``noise_type``     ``normal`` / ``ornstein-uhlenbeck`` with ``noise_std`` (off-policy only)
``learning_rate``  number or ``lin_<initial>`` (linear schedule); same for ``clip_range``
``backend``        *ours, not the zoo's*: ``pybullet`` (default: ``gym.make`` envs in SB3's
                   ``DummyVecEnv``/``SubprocVecEnv``) or ``batched`` (``n_envs`` arms of
                   :mod:`fuzzy_envs.vector` in one process, :mod:`fuzzy_envs.vector.sb3`). The
                   zoo would hand it to the algorithm's constructor and fail, so the shipped
                   files leave it out; ``--backend`` sets it from the command line
``error_integral`` *ours, not the zoo's*: append the leaky integral of the tracking error with
                   this time constant [s] to the observation (:mod:`baselines.rl.features`)
=================  ==========================================================================

Every other key must be an argument of the algorithm's constructor (checked here, so a typo is
an error naming the key rather than a ``TypeError`` deep inside SB3). The zoo's ``eval`` of
strings is done with no builtins and only ``dict``, ``nn``, ``th`` in scope.

Why this module does not call rl_zoo3: rl_zoo3 is in the ``zoo``/``dev`` extras and not in ``rl``,
and stays out of it. On top of the ``rl`` extra it installs 32 more distributions (optuna with
SQLAlchemy, Alembic, Mako, colorlog; sb3-contrib; sb3-team-hf-integration with huggingface-hub,
httpx, hf-xet, moviepy, imageio-ffmpeg; pytablewriter with six helpers; shimmy; ...), and importing
any of its modules runs ``rl_zoo3/gym_patches.py``, which replaces gymnasium's ``TimeLimit``
process-wide by its ``PatchedTimeLimit`` (no truncation on a terminating step, a
``TimeLimit.truncated`` info key): a side effect on everything in the process that makes a
``TimeLimit`` afterwards (any id registered with ``max_episode_steps``). ``fuzzy_envs``'
``EpisodeTimeLimit`` would escape it only because ``baselines`` happens to import ``fuzzy_envs``
first; imported the other way round it subclasses the patched class.
Piece by piece (``tests/baselines/test_rl.py`` checks, where rl_zoo3 is installed, that
:func:`preprocess` gives what ``ExperimentManager`` gives for every shipped entry):

=====================================  =====================================================
rl_zoo3                                here, and why not the zoo's
=====================================  =====================================================
``yaml.safe_load`` of the file          the same call (:func:`read_entry`)
``utils.get_class_by_name``             :func:`get_class_by_name`: the same lookup, failing
                                        with a ValueError that names the dotted name
``utils.get_wrapper_class``             :func:`parse_wrappers` + :func:`chain_wrappers`: the
                                        same chain; the parsed ``(name, kwargs)`` list is what
                                        the metadata records and :class:`SB3Policy` relies on
``ExperimentManager.                    :func:`_preprocess_schedules`: ``lin_<x>`` is SB3's
_preprocess_schedules``                 ``LinearSchedule(x, 0, 1)``, the zoo's
(``utils.linear_schedule``)             ``SimpleLinearSchedule`` line up to rounding (≤ 2e-16
                                        × x); model.zip pickles the schedule, so the zoo's
                                        class would make a ``lin_`` model need rl_zoo3 to load
``_preprocess_normalization``,          same semantics in :func:`_preprocess_normalization`,
``_preprocess_hyperparams``             :func:`_preprocess_kwargs`, :func:`_preprocess_monitor`;
                                        the zoo's are methods that store their results on an
                                        ``ExperimentManager`` (built from the CLI's namespace)
                                        and ``eval`` with full builtins and the module's globals
``_preprocess_action_noise``            :func:`_preprocess_noise` + :func:`action_noise` (the
                                        zoo's needs the built env for the action dimension)
``utils.ALGOS``                         :data:`ALGO_CLASSES` (the zoo's imports sb3-contrib)
=====================================  =====================================================
"""

from __future__ import annotations

import copy
import importlib
import inspect
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml  # type: ignore[import-untyped]  # PyYAML (rl extra), the zoo's reader

from baselines.rl.features import check_tau

#: algorithm name → (module, class) in stable-baselines3
ALGO_CLASSES: dict[str, str] = {"ppo": "PPO", "sac": "SAC", "td3": "TD3", "a2c": "A2C", "ddpg": "DDPG"}
OFF_POLICY = ("sac", "td3", "ddpg")
ZOO_KEYS = (
    "n_timesteps",
    "n_envs",
    "normalize",
    "env_wrapper",
    "frame_stack",
    "monitor_kwargs",
    "noise_type",
    "noise_std",
    "callback",
    "vec_env_wrapper",
    "backend",
    "error_integral",
)
#: simulation backends of a training run (the ``backend`` key)
BACKENDS = ("pybullet", "batched")


def algo_class(algo: str) -> Any:
    """The SB3 class of ``algo`` (lower case, as the zoo's ``--algo``)."""
    if not isinstance(algo, str) or algo.lower() not in ALGO_CLASSES:
        raise ValueError(f"unknown algo {algo!r}; allowed: {sorted(ALGO_CLASSES)}")
    import stable_baselines3

    return getattr(stable_baselines3, ALGO_CLASSES[algo.lower()])


def _eval(expr: str, key: str) -> Any:
    import torch as th
    from torch import nn

    try:
        return eval(expr, {"__builtins__": {}, "dict": dict, "nn": nn, "th": th})  # zoo semantics
    except Exception as exc:
        raise ValueError(f"hyperparameter {key}={expr!r} is not a valid Python expression: {exc}") from exc


def get_class_by_name(name: str) -> Any:
    """``"package.module.Class"`` → the object (as the zoo's ``get_class_by_name``)."""
    module, _, attr = name.rpartition(".")
    if not module:
        raise ValueError(f"{name!r} is not a dotted 'module.Class' name")
    try:
        return getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"cannot import {name!r}: {exc}") from exc


def parse_wrappers(spec: Any) -> list[tuple[str, dict[str, Any]]]:
    """The zoo's ``env_wrapper`` value → ``[(dotted name, kwargs), ...]`` (not imported yet)."""
    if spec is None:
        return []
    items = spec if isinstance(spec, list) else [spec]
    out: list[tuple[str, dict[str, Any]]] = []
    for item in items:
        if isinstance(item, str):
            out.append((item, {}))
        elif isinstance(item, dict) and len(item) == 1:
            ((name, kwargs),) = item.items()
            if kwargs is not None and not isinstance(kwargs, dict):
                raise ValueError(f"env_wrapper {name!r}: kwargs must be a mapping, got {kwargs!r}")
            out.append((str(name), dict(kwargs or {})))
        else:
            raise ValueError(f"env_wrapper items must be a name or {{name: kwargs}}, got {item!r}")
    return out


def chain_wrappers(wrappers: list[tuple[str, dict[str, Any]]]) -> Callable[[gym.Env], gym.Env] | None:
    """One callable applying the wrappers in order (the zoo's ``get_wrapper_class``)."""
    if not wrappers:
        return None
    classes = [(get_class_by_name(name), kwargs) for name, kwargs in wrappers]

    def wrap(env: gym.Env) -> gym.Env:
        for cls, kwargs in classes:
            env = cls(env, **kwargs)
        return env

    return wrap


@dataclass
class ZooConfig:
    """One env's entry after the zoo's preprocessing."""

    algo: str
    env_id: str
    source: str
    saved: dict[str, Any]  # the entry as written (plus overrides), for the metadata
    model_kwargs: dict[str, Any]  # what goes to the SB3 constructor
    n_timesteps: int
    n_envs: int = 1
    normalize: bool = False
    normalize_kwargs: dict[str, Any] = field(default_factory=dict)
    wrappers: list[tuple[str, dict[str, Any]]] = field(default_factory=list)
    frame_stack: int | None = None
    monitor_kwargs: dict[str, Any] = field(default_factory=dict)
    noise: tuple[str, float] | None = None
    backend: str = "pybullet"
    error_integral: float | None = None  #: the error integral's time constant [s] (baselines.rl.features)


def read_entry(conf_file: str | Path, env_id: str) -> dict[str, Any]:
    """The entry of ``env_id`` in ``conf_file`` (a copy); clear errors for a missing file/entry."""
    path = Path(conf_file)
    if not path.is_file():
        raise FileNotFoundError(f"hyperparameter file {str(path)!r} does not exist")
    data = yaml.safe_load(path.read_text(encoding="utf-8"))  # the zoo's reader
    if not isinstance(data, dict):
        raise ValueError(f"{path}: top level must map env ids to hyperparameters, got {type(data).__name__}")
    if env_id not in data:
        raise ValueError(
            f"Hyperparameters not found for {env_id!r} in {path}; it has entries for: {sorted(data)}. "
            "Add an entry for this env id (rl-baselines3-zoo format)."
        )
    entry = data[env_id]
    if not isinstance(entry, dict):
        raise ValueError(f"{path}: the entry of {env_id!r} must be a mapping, got {entry!r}")
    return copy.deepcopy(entry)


def _schedule(key: str, value: Any) -> Any:
    from stable_baselines3.common.utils import ConstantSchedule, LinearSchedule

    if isinstance(value, str):
        kind, _, init = value.partition("_")
        if kind != "lin":
            raise ValueError(f"{key}={value!r}: a string schedule must be 'lin_<initial value>'")
        return LinearSchedule(float(init), 0.0, 1.0)
    if isinstance(value, int | float) and not isinstance(value, bool):
        return value if value < 0 else ConstantSchedule(float(value))
    raise ValueError(f"invalid value for {key}: {value!r}")


def _check_keys(cls: Any, algo: str, env_id: str, hp: Mapping[str, Any], source: str) -> None:
    """Refuse an entry without ``n_timesteps``, a key that is neither the zoo's nor an argument of the
    algorithm's constructor (a typo names the key), and the zoo keys this trainer does not run."""
    if "n_timesteps" not in hp:
        raise ValueError(f"{source}: the entry of {env_id!r} has no n_timesteps")
    allowed = set(inspect.signature(cls).parameters) - {
        "self",
        "env",
        "seed",
        "verbose",
        "device",
        "tensorboard_log",
        "_init_setup_model",
    }
    unknown = sorted(set(hp) - allowed - set(ZOO_KEYS))
    if unknown:
        raise ValueError(
            f"{source}: unknown hyperparameter(s) {unknown} for {algo}; allowed: "
            f"{sorted(allowed | set(ZOO_KEYS))}"
        )
    if "callback" in hp or "vec_env_wrapper" in hp:
        raise ValueError(f"{source}: 'callback' and 'vec_env_wrapper' are not supported by this trainer")


def _preprocess_schedules(hp: dict[str, Any]) -> None:
    """Schedules and ``train_freq`` in place (the zoo's ``_preprocess_schedules`` and its
    ``train_freq`` list → tuple)."""
    for key in ("learning_rate", "clip_range", "clip_range_vf"):
        if key in hp:
            hp[key] = _schedule(key, hp[key])
    if isinstance(hp.get("train_freq"), list):
        hp["train_freq"] = tuple(hp["train_freq"])


def _pop_budget(hp: dict[str, Any], source: str) -> tuple[int | float, int]:
    """Take ``n_timesteps`` [env steps] and ``n_envs`` out of ``hp``, checked."""
    n_timesteps = hp.pop("n_timesteps")
    if not isinstance(n_timesteps, int | float) or isinstance(n_timesteps, bool) or n_timesteps < 1:
        raise ValueError(f"{source}: n_timesteps must be a number >= 1, got {n_timesteps!r}")
    n_envs = hp.pop("n_envs", 1)
    if not isinstance(n_envs, int) or isinstance(n_envs, bool) or n_envs < 1:
        raise ValueError(f"{source}: n_envs must be an int >= 1, got {n_envs!r}")
    return n_timesteps, n_envs


def _preprocess_normalization(hp: dict[str, Any], source: str) -> tuple[bool, dict[str, Any]]:
    """Take ``normalize`` out of ``hp`` → (normalize, VecNormalize kwargs incl. the algorithm's
    ``gamma``), as the zoo's ``_preprocess_normalization``."""
    normalize, norm_kwargs = hp.pop("normalize", False), {}
    if isinstance(normalize, str):
        normalize = _eval(normalize, "normalize")
    if isinstance(normalize, dict):
        norm_kwargs, normalize = dict(normalize), True
    if not isinstance(normalize, bool):
        raise ValueError(
            f"{source}: normalize must be a bool or a dict of VecNormalize kwargs, got {normalize!r}"
        )
    if normalize and "gamma" in hp:
        norm_kwargs["gamma"] = hp["gamma"]
    return normalize, norm_kwargs


def _preprocess_kwargs(hp: dict[str, Any]) -> None:
    """Python-string kwargs and the replay buffer class in place (the zoo's ``eval`` of
    ``policy_kwargs``/``replay_buffer_kwargs``; ``replay_buffer_class`` by dotted name)."""
    for key in ("policy_kwargs", "replay_buffer_kwargs"):
        if isinstance(hp.get(key), str):
            hp[key] = _eval(hp[key], key)
    if isinstance(hp.get("replay_buffer_class"), str):
        hp["replay_buffer_class"] = get_class_by_name(hp["replay_buffer_class"])


def _preprocess_monitor(hp: dict[str, Any], source: str) -> dict[str, Any]:
    """Take ``monitor_kwargs`` out of ``hp`` (dict or Python string; ``info_keywords`` a tuple)."""
    monitor = hp.pop("monitor_kwargs", {}) or {}
    if isinstance(monitor, str):
        monitor = _eval(monitor, "monitor_kwargs")
    if not isinstance(monitor, dict):
        raise ValueError(f"{source}: monitor_kwargs must be a dict, got {monitor!r}")
    if "info_keywords" in monitor:
        monitor["info_keywords"] = tuple(monitor["info_keywords"])
    return monitor


def _preprocess_noise(hp: dict[str, Any], algo: str, source: str) -> tuple[str, float] | None:
    """Take ``noise_type``/``noise_std`` out of ``hp`` → (kind, std) or ``None`` (built into an SB3
    noise object by :func:`action_noise` once the action dimension is known)."""
    noise = None
    if hp.get("noise_type") is not None:
        if algo not in OFF_POLICY:
            raise ValueError(f"{source}: noise_type is only for off-policy algorithms {OFF_POLICY}")
        kind = str(hp.pop("noise_type")).strip()
        if kind not in ("normal", "ornstein-uhlenbeck"):
            raise ValueError(f"{source}: unknown noise_type {kind!r}; allowed: normal, ornstein-uhlenbeck")
        noise = (kind, float(hp.pop("noise_std", 0.1)))
    hp.pop("noise_type", None)
    return noise


def preprocess(
    algo: str,
    env_id: str,
    entry: Mapping[str, Any],
    source: str = "<entry>",
    overrides: Mapping[str, Any] | None = None,
) -> ZooConfig:
    """Apply the zoo's preprocessing to one entry; unknown keys raise listing the allowed ones.

    The steps run in the zoo's order (``ExperimentManager._preprocess_hyperparams``); what is left
    of the entry is the SB3 constructor's ``model_kwargs``.
    """
    cls = algo_class(algo)
    algo = algo.lower()
    hp = dict(entry)
    hp.update(overrides or {})
    saved = dict(sorted(hp.items()))
    _check_keys(cls, algo, env_id, hp, source)
    _preprocess_schedules(hp)
    n_timesteps, n_envs = _pop_budget(hp, source)
    normalize, norm_kwargs = _preprocess_normalization(hp, source)
    _preprocess_kwargs(hp)
    monitor = _preprocess_monitor(hp, source)
    frame_stack = hp.pop("frame_stack", None)
    wrappers = parse_wrappers(hp.pop("env_wrapper", None))
    noise = _preprocess_noise(hp, algo, source)
    error_integral = hp.pop("error_integral", None)
    if error_integral is not None:
        error_integral = check_tau(error_integral, f"{source}: error_integral")
    backend = hp.pop("backend", "pybullet")
    if backend not in BACKENDS:
        raise ValueError(f"{source}: backend must be one of {BACKENDS}, got {backend!r}")
    if isinstance(hp.get("policy"), str) and "." in hp["policy"]:
        hp["policy"] = get_class_by_name(hp["policy"])
    return ZooConfig(
        algo=algo,
        env_id=env_id,
        source=source,
        saved=saved,
        model_kwargs=hp,
        n_timesteps=int(n_timesteps),
        n_envs=n_envs,
        normalize=normalize,
        normalize_kwargs=norm_kwargs,
        wrappers=wrappers,
        frame_stack=frame_stack,
        monitor_kwargs=monitor,
        noise=noise,
        backend=backend,
        error_integral=error_integral,
    )


def action_noise(noise: tuple[str, float] | None, n_actions: int) -> Any:
    """The zoo's ``noise_type``/``noise_std`` → an SB3 action-noise object (or ``None``)."""
    if noise is None:
        return None
    from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

    kind, std = noise
    cls = NormalActionNoise if kind == "normal" else OrnsteinUhlenbeckActionNoise
    return cls(mean=np.zeros(n_actions), sigma=std * np.ones(n_actions))


def as_box(space: gym.Space) -> gym.spaces.Box:
    """``space`` as a Box (the action spaces here are Boxes); anything else is a TypeError."""
    if not isinstance(space, gym.spaces.Box):
        raise TypeError(f"expected a Box action space, got {space}")
    return space


def is_goal_space(space: gym.Space) -> bool:
    """A goal-conditioned ``Dict`` observation (``observation``, ``achieved_goal``, ``desired_goal``)."""
    return isinstance(space, gym.spaces.Dict) and {"observation", "achieved_goal", "desired_goal"} <= set(
        space.spaces
    )
