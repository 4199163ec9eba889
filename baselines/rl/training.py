"""Training of a stable-baselines3 agent with rl-baselines3-zoo hyperparameters into a model folder
(loaded back by :class:`baselines.rl.policy.SB3Policy`).

Pipeline of one training env (the zoo's ``create_envs`` order)::

    gym.make(env_id, **env_kwargs)          # control_dt = action repeat, duration = episode length
    → Monitor(**monitor_kwargs)             # episode return/length (+ info_keywords) to monitor/*.csv
    → [ResidualAction(base, fraction)]      # only for residual RL (baselines.rl.residual)
    → env_wrapper chain from the YAML       # e.g. gymnasium.wrappers.RescaleAction to [-1, 1]
    → DummyVecEnv / SubprocVecEnv(n_envs) → [VecNormalize] → [VecFrameStack]

With ``backend="batched"`` (``TrainSpec.backend``, the YAML's ``backend`` key or ``--backend``) the
training env is instead the batched env of the id (:mod:`fuzzy_envs.vector`: ``n_envs`` arms stepped
as arrays in this process)::

    gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", **env_kwargs)
    → [ResidualVectorAction(base, fraction)]   # only for residual RL: bases built on the single env
    → [the RescaleAction to [-1, 1] of the YAML, applied to the whole batch]   # the only wrapper allowed
    → SB3VecEnv → VecMonitor(info_keywords) to monitor/ → [VecNormalize] → [VecFrameStack]

Everything else (algorithm, callbacks, checkpoints, the model folder) is the same; the metadata records
``backend`` and the probe of the single env, so the model loads with :class:`SB3Policy` (or, for residual
RL, :class:`~baselines.rl.residual.ResidualPolicy`: the same ``wrappers``, ``residual`` and correction
bounds as the pybullet backend writes) against ``gym.make(env_id, **env_kwargs)`` (same observation layout,
action bounds and control period). Env wrappers other than that RescaleAction are refused on the batched
backend. The residual bases are built by their factory on the single env of :func:`single_env_kwargs`
(a payload range at its upper end), one shared instance if the base is stateless, else one per env.

A goal-conditioned ``Dict`` observation (``observation``/``achieved_goal``/``desired_goal``)
switches off-policy algorithms to ``HerReplayBuffer`` (``n_sampled_goal=4``, ``future``, unless
the entry sets ``replay_buffer_kwargs``) and the policy to ``MultiInputPolicy``.

A model folder holds ``model.zip``, ``vecnormalize.pkl`` (if used), ``metadata.json`` (written
last: a folder with it is complete; its ``file_sha256`` records the SHA-256 of ``model.zip`` and
``vecnormalize.pkl``, which :class:`SB3Policy` checks on load) and ``command.txt``.
"""

from __future__ import annotations

import platform
import shutil
import subprocess
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from baselines.rl.callbacks import AtomicCheckpointCallback, HeldOutCurveCallback, TrackingMetricsCallback
from baselines.rl.config import (
    OFF_POLICY,
    ZooConfig,
    action_noise,
    algo_class,
    as_box,
    chain_wrappers,
    is_goal_space,
)
from baselines.rl.features import vec_error_integral
from baselines.rl.folder import (
    check_file_hashes,
    check_output_dir,
    is_finished,
    jsonable,
    read_metadata,
    record_file_hashes,
    save_folder,
)
from baselines.rl.policy import SB3Policy
from baselines.rl.residual import ResidualAction, ResidualPolicy, ResidualVectorAction, resolve_base

__all__ = ["ResidualSpec", "SB3Policy", "TrainSpec", "read_metadata", "record_file_hashes", "train"]

REPO_ROOT = Path(__file__).resolve().parents[2]
METADATA_VERSION = 1
#: the residual wrapper's name in the metadata's ``wrappers``: its path before the move into
#: baselines.rl (the shipped model folders record it; it still resolves through the alias)
RESIDUAL_WRAPPER = "baselines.residual.ResidualAction"
#: wrappers that change only the action, so :class:`SB3Policy` can undo them exactly
ACTION_WRAPPERS = (
    "gymnasium.wrappers.RescaleAction",
    "gymnasium.wrappers.ClipAction",
    RESIDUAL_WRAPPER,
)


@dataclass(frozen=True)
class ResidualSpec:
    """Residual RL: ``base`` (Policy factory ``env -> Policy`` or dotted name), its recorded
    ``name``, the correction bound ``fraction`` of the half actuator range (one, or one per joint) and the
    correction ``cost`` (reward per step at the full bound, :mod:`baselines.rl.residual`; 0: none) and its
    ``deadzone`` (a fraction in [0, 1) of the bound that applies zero; 0: none)."""

    base: Any
    name: str
    fraction: float | tuple[float, ...] = 0.2
    cost: float = 0.0
    deadzone: float = 0.0


@dataclass(frozen=True)
class TrainSpec:
    """One training run (what ``scripts/train.py`` parses)."""

    algo: str  #: ppo, sac, td3 (also a2c, ddpg)
    env_id: str  #: a registered id (``fuzzy_envs.ENV_IDS``)
    out: Path  #: output folder (must not exist, or be empty)
    config: ZooConfig  #: the env's entry, preprocessed (:func:`baselines.rl.config.preprocess`)
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)  #: kwargs of gym.make (control_dt [s], ...)
    seed: int = 0
    save_freq: int = 10_000  #: checkpoint period [env steps, all envs]; <= 0: none
    vec_env: str = "auto"  #: dummy, subproc, or auto (subproc when n_envs > 1)
    tensorboard: bool = True
    progress_bar: bool = True
    residual: ResidualSpec | None = None
    command: str = ""
    device: str = "cpu"
    torch_threads: int = 1  #: torch intra-op threads (the machine is shared)
    verbose: int = 0
    backend: str = "pybullet"  #: pybullet (gym.make envs) or batched (fuzzy_envs.vector, module docstring)
    curve_freq: int = 0  #: held-out learning-curve period [env steps, all envs]; 0: none (batched backend only)
    curve_seeds: int = 16  #: held-out seeds per randomised curve setting
    #: curve setting name → env kwargs; None: :func:`curve_settings` of ``env_kwargs``
    curve_settings: Mapping[str, Mapping[str, Any]] | None = None
    resume: bool = False  #: continue from the last checkpoint in ``out/checkpoints`` (see :func:`train`)


def _versions() -> dict[str, str]:
    import importlib.metadata as md

    out = {"python": platform.python_version()}
    for pkg in ("fuzzy_envs", "stable_baselines3", "torch", "gymnasium", "numpy", "pybullet"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def git_revision() -> str | None:
    """``git rev-parse HEAD`` of the repo, or ``None`` (no git, not a checkout)."""
    try:
        res = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=REPO_ROOT, capture_output=True, text=True, timeout=10
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return res.stdout.strip() or None if res.returncode == 0 else None


def wrapper_names(spec: TrainSpec) -> list[dict[str, Any]]:
    """The applied wrapper chain (after Monitor) as ``[{name, kwargs}]``."""
    chain = []
    if spec.residual is not None:
        chain.append(
            {
                "name": RESIDUAL_WRAPPER,
                "kwargs": {"base_policy": spec.residual.name, "fraction": spec.residual.fraction,
                           **({"cost": spec.residual.cost} if spec.residual.cost else {}),
                           **({"deadzone": spec.residual.deadzone} if spec.residual.deadzone else {})},
            }
        )
    chain += [{"name": n, "kwargs": jsonable(k)} for n, k in spec.config.wrappers]
    return chain


def make_wrapper(spec: TrainSpec) -> Callable[[gym.Env], gym.Env] | None:
    """The callable applied after Monitor: residual (if any), then the YAML's env_wrapper chain."""
    yaml_chain = chain_wrappers(spec.config.wrappers)
    if spec.residual is None:
        return yaml_chain
    residual = spec.residual

    def wrap(env: gym.Env) -> gym.Env:
        env = ResidualAction(env, residual.base, residual.fraction, cost=residual.cost, deadzone=residual.deadzone)
        return yaml_chain(env) if yaml_chain is not None else env

    return wrap


def physical_bounds(env: gym.Env) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """The bounds ``RescaleAction`` maps [-1, 1] onto (its inner env's space), or ``None``."""
    from gymnasium.wrappers import RescaleAction

    layer = env
    while isinstance(layer, gym.Wrapper):
        if isinstance(layer, RescaleAction):
            inner = as_box(layer.env.action_space)
            return inner.low.astype(float), inner.high.astype(float)
        layer = layer.env
    return None


#: env kwargs that randomise episodes (domain randomisation): left out of the "paper" curve setting
RANDOMISING_KWARGS = ("trajectory", "plant_perturbation", "torque_disturbance", "sensor_noise",
                      "random_initial_error", "target", "path")


#: of those, the ones that take a named choice: they randomise only as "random" (a named or given reference,
#: target or path is the same every episode)
CHOICE_KWARGS = ("trajectory", "target", "path")


def randomises(env_kwargs: Mapping[str, Any]) -> bool:
    """Whether env kwargs draw something per episode: a non-zero amount of a :data:`RANDOMISING_KWARGS` entry,
    or a choice named ``"random…"`` (``"random"``, the path envs' ``"random_line"``) for a :data:`CHOICE_KWARGS`
    one (seeds then give different episodes)."""
    for key in RANDOMISING_KWARGS:
        value = env_kwargs.get(key)
        if key in CHOICE_KWARGS:
            if isinstance(value, str) and value.startswith("random"):
                return True
        elif value not in (None, 0, 0.0, False):
            return True
    return False


def single_env_kwargs(env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The kwargs of the single PyBullet env for training kwargs that only the batched envs take: a payload
    range ``payload_kg=(lo, hi)`` [kg] (drawn per env and episode, :mod:`fuzzy_envs.vector.tracking`)
    becomes its upper end ``hi`` — the observation layout, bounds and control period do not depend on it — and
    the training mixture ``nominal_fraction`` (a share of nominal episodes) is left out."""
    out = dict(env_kwargs)
    out.pop("nominal_fraction", None)
    payload = out.get("payload_kg")
    if isinstance(payload, (tuple, list)):
        if len(payload) != 2:
            raise ValueError(f"payload_kg must be a number or a (lo, hi) range [kg], got {payload!r}")
        out["payload_kg"] = float(payload[1])
    return out


def curve_settings(env_kwargs: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """The default held-out curve settings of a training run: ``heldout`` — the training distribution at its
    hardest payload (:func:`single_env_kwargs`), on seeds the training never starts from — and, if the run
    randomises anything, ``paper`` — the env's paper reference at that payload with nothing randomised (a
    reference the training never saw when it trained on ``trajectory="random"``)."""
    held = single_env_kwargs(env_kwargs)
    out = {"heldout": held}
    paper = {k: v for k, v in held.items() if k not in RANDOMISING_KWARGS}
    if paper != held:
        out["paper"] = paper
    return out


#: held-out seeds of a randomised curve setting: ``CURVE_SEED0 + k`` for k < the run's ``curve_seeds``
CURVE_SEED0 = 10**6


def curve_seeds(env_kwargs: Mapping[str, Any], n: int) -> list[int]:
    """The seeds a curve setting is scored on: ``CURVE_SEED0 + k`` (k < ``n``) where it randomises
    (:func:`randomises`), else the one deterministic episode, seed 0."""
    return [CURVE_SEED0 + k for k in range(n)] if randomises(env_kwargs) else [0]


def curve_metric(table: Any) -> float:
    """What a curve point is, from :func:`fuzzy_envs.evaluation.evaluate`'s rows: the mean over episodes and
    joints of ``rms_j*`` [rad] (tracking envs) or of ``e_avg`` [m] (kinematic envs); NaN of failed episodes left
    out, NaN if nothing is finite."""
    cols = [c for c in table.columns if c.startswith("rms_j")] or [c for c in ("e_avg",) if c in table.columns]
    values = table[cols].to_numpy(float) if cols else np.array([np.nan])
    return float(np.nanmean(values)) if np.isfinite(values).any() else float("nan")


def _curve_settings(spec: TrainSpec) -> dict[str, dict[str, Any]]:
    """The run's curve settings: ``spec.curve_settings`` or :func:`curve_settings` of its env kwargs."""
    return {k: dict(v) for k, v in (spec.curve_settings or curve_settings(spec.env_kwargs)).items()}


def curve_score(spec: TrainSpec, probe: Mapping[str, Any]) -> Callable[[Any], dict[str, float]]:
    """``score(model)``: per curve setting, the mean over seeds and joints of the RMS tracking error after the
    metric start [rad] (``rms_j*``; ``e_avg`` [m] for the kinematic envs) of the current deterministic policy,
    evaluated on the batched env (:func:`fuzzy_envs.evaluation.evaluate`, ``backend="batched"``): held-out seeds
    (:func:`curve_seeds`) and scored by :func:`curve_metric`.
    For residual RL the policy is base + correction (:func:`_curve_policy`)."""
    from fuzzy_envs.evaluation import evaluate

    settings = _curve_settings(spec)

    def score(model: Any) -> dict[str, float]:
        policy = _curve_policy(spec, model, probe)
        return {name: curve_metric(evaluate(policy, spec.env_id, curve_seeds(kwargs, spec.curve_seeds),
                                            backend="batched", **kwargs))
                for name, kwargs in settings.items()}

    return score


def _curve_policy(spec: TrainSpec, model: Any, probe: Mapping[str, Any]) -> Any:
    """The deterministic policy the held-out curve scores: the model's (:class:`SB3Policy`) or, for residual RL,
    a factory ``env -> ResidualPolicy(base built on env, the model's correction)`` — what
    :meth:`ResidualPolicy.load` builds from the saved folder — which the batched evaluation calls once (a
    stateless base and correction: one instance for the batch) or once per seed. With ``frame_stack`` the
    model's policy stacks frames per plant (as the saved model does, :class:`SB3Policy`), so it is a factory too;
    the same with ``error_integral`` (the integral is per plant)."""
    normalizer = model.get_vec_normalize_env()
    meta = {**probe, "frame_stack": spec.config.frame_stack, "error_integral": spec.config.error_integral}
    if spec.residual is None:
        if int(spec.config.frame_stack or 0) <= 1 and spec.config.error_integral is None:  # SB3Policy.stateful
            return SB3Policy(model, meta, normalizer)
        return lambda env: SB3Policy(model, meta, normalizer)
    base, low, high = spec.residual.base, probe["env_action_low"], probe["env_action_high"]

    def build(env: gym.Env) -> ResidualPolicy:
        return ResidualPolicy(resolve_base(base, env), SB3Policy(model, meta, normalizer), low, high)

    return build


def probe_env(spec: TrainSpec) -> dict[str, Any]:
    """Build one wrapped env to validate kwargs and wrappers and read layout/bounds (then close it).
    A batched-only payload range is probed at its upper end (:func:`single_env_kwargs`)."""
    try:
        raw = gym.make(spec.env_id, **single_env_kwargs(spec.env_kwargs))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"cannot make {spec.env_id} with env_kwargs {dict(spec.env_kwargs)}: {exc}") from exc
    try:
        wrap = make_wrapper(spec)
        env = wrap(raw) if wrap is not None else raw
        base = env.unwrapped
        layout = getattr(base, "obs_layout", None)
        bounds = physical_bounds(env)
        return {
            "obs_layout": None if layout is None else {k: [s.start, s.stop] for k, s in layout.items()},
            "observation_space": repr(env.observation_space),
            "goal_conditioned": is_goal_space(env.observation_space),
            "env_action_low": as_box(base.action_space).low.tolist(),
            "env_action_high": as_box(base.action_space).high.tolist(),
            "model_action_space": repr(env.action_space),
            "physical_action_low": None if bounds is None else bounds[0].tolist(),
            "physical_action_high": None if bounds is None else bounds[1].tolist(),
            "control_dt": getattr(base, "control_dt", None),
            "max_episode_steps": env.spec.max_episode_steps if env.spec is not None else None,
            "robot_name": getattr(base, "robot_name", None),
        }
    finally:
        raw.close()


def train(spec: TrainSpec) -> Path:
    """Train ``spec.algo`` on ``spec.env_id``; returns the model folder (``spec.out``).

    Everything is validated before ``spec.out`` is created. A KeyboardInterrupt stops training,
    saves the current model (metadata ``interrupted: true``) and leaves the last checkpoint.

    ``spec.resume``: continue a run (same command) from its last complete checkpoint
    ``out/checkpoints/step_N`` — model, optimiser state and VecNormalize statistics — for the remaining
    ``n_timesteps − N`` steps; the wall time continues from the checkpoint's, the held-out curve keeps its
    rows before N (its ``wall_s`` continues from the checkpoint's, evaluations excluded), the episode monitor
    of the resumed part goes to ``out/monitor/resumed_step_N/`` (the first part's files are kept) and the
    metadata lists the resumes. A resume with other settings than the checkpoint's (env kwargs,
    hyperparameters other than ``n_timesteps``, backend, n_envs, residual base) is refused, and so is one of a
    finished run (``out/metadata.json`` not interrupted, ``steps_done >= n_timesteps``). Not restored: the env
    generators' states and the RNGs — resume k (k ≥ 1) reseeds the model and env i with
    ``seed + k·10**7 + i``, so the resumed episodes are other draws of the same distribution (not the run's
    first episodes again) and a resumed run is not bit-identical to an uninterrupted one — and an off-policy
    replay buffer (refilled from scratch). Without a checkpoint the run starts fresh (``out`` must then be
    empty, as without ``resume``).
    """
    import torch

    cls = algo_class(spec.algo)
    cfg = spec.config
    if spec.env_id not in gym.registry:
        import fuzzy_envs

        raise ValueError(f"unknown env id {spec.env_id!r}; registered tracking ids: {fuzzy_envs.ENV_IDS}")
    if spec.vec_env not in ("auto", "dummy", "subproc"):
        raise ValueError(f"vec_env must be auto, dummy or subproc, got {spec.vec_env!r}")
    if spec.backend == "batched":
        _check_batched(spec)
    elif spec.backend != "pybullet":
        raise ValueError(f"backend must be 'pybullet' or 'batched', got {spec.backend!r}")
    else:
        batched_only = [k for k, v in spec.env_kwargs.items()
                        if k == "nominal_fraction" or (k == "payload_kg" and isinstance(v, (tuple, list)))]
        if batched_only:  # a payload range or a nominal-episode share: extensions of fuzzy_envs.vector
            raise ValueError(f"env kwargs {batched_only} need backend 'batched' (fuzzy_envs.vector); "
                             f"got backend 'pybullet' with {dict(spec.env_kwargs)}")
    out = Path(spec.out)
    resume_from = latest_checkpoint(out) if spec.resume else None
    if resume_from is None:
        check_output_dir(out)
    else:
        _check_unfinished(out, cfg.n_timesteps)
    if spec.curve_freq > 0 and spec.backend != "batched":
        raise ValueError("curve_freq (the held-out learning curve) needs backend 'batched'")
    probe = probe_env(spec)
    saved = None if resume_from is None else _check_resume(spec, resume_from, _metadata(
        spec, cfg, probe, _vec_env_class(spec), her=False))  # fmt: skip
    torch.set_num_threads(max(1, spec.torch_threads))

    env_spec = gym.spec(spec.env_id)  # a subprocess may not have imported fuzzy_envs (the zoo does the same)

    def make_env(**kwargs: Any) -> gym.Env:
        return gym.make(env_spec, **kwargs)

    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    try:
        monitor = out / "monitor" if resume_from is None else out / "monitor" / f"resumed_{resume_from.name}"
        venv, model, meta = _build(spec, cls, cfg, probe, make_env, _vec_env_class(spec), out, monitor)
        offset, curve_offset = 0.0, 0.0
        if resume_from is not None and saved is not None:
            try:
                model, offset, curve_offset, meta = _resume(spec, cls, venv, model, meta, resume_from, saved)
            except BaseException:
                venv.close()
                raise
    except BaseException:
        if created:  # nothing half-written: a run that never started leaves no folder
            shutil.rmtree(out, ignore_errors=True)
        raise
    _learn_and_save(spec, venv, model, meta, out, probe, offset, curve_offset)
    return out


def latest_checkpoint(out: Path) -> Path | None:
    """The last complete checkpoint folder ``out/checkpoints/step_N`` (one with ``metadata.json``, the largest
    N), or None."""
    done = [p for p in (Path(out) / "checkpoints").glob("step_*")
            if p.name[5:].isdigit() and (p / "metadata.json").is_file()]  # fmt: skip
    return max(done, key=lambda p: int(p.name[5:])) if done else None  # numeric: past 10**9 steps too


def _check_unfinished(out: Path, n_timesteps: int) -> None:
    """Refuse to resume a finished run (its model would be overwritten by one retrained from a checkpoint)."""
    if not (out / "metadata.json").is_file():
        return  # killed before the final save
    _, top = read_metadata(out)
    if is_finished(top, n_timesteps):
        raise ValueError(
            f"{out}: a finished run ({top.get('steps_done')} of {n_timesteps} steps, not interrupted); nothing to "
            "resume (raise n_timesteps to extend it, or choose a new output folder)"
        )


#: metadata entries a resumed run must share with its checkpoint (besides algo, env id, seed, env kwargs and
#: the hyperparameters other than n_timesteps): what the loaded model or the rebuilt env would silently mix
RESUME_KEYS = ("backend", "n_envs", "residual", "frame_stack", "error_integral")


def _resume_mismatches(saved: Mapping[str, Any], meta: Mapping[str, Any]) -> list[str]:
    """What differs between a checkpoint's metadata ``saved`` and this run's ``meta`` (compared as JSON)."""
    import json

    def as_json(value: Any) -> Any:
        return json.loads(json.dumps(jsonable(value)))

    out: list[str] = []
    for section, skip in (("env_kwargs", ()), ("hyperparams", ("n_timesteps",))):
        old, new = saved.get(section) or {}, as_json(meta.get(section) or {})
        for key in sorted(set(old) | set(new)):
            if key not in skip and old.get(key) != new.get(key):
                was, now = old.get(key, "(unset)"), new.get(key, "(unset)")
                out.append(f"{section} {key}: checkpoint {was!r}, this run {now!r}")
    out += [f"{key}: checkpoint {saved.get(key)!r}, this run {as_json(meta.get(key))!r}"
            for key in RESUME_KEYS if saved.get(key) != as_json(meta.get(key))]  # fmt: skip
    return out


#: seed offset of resume k (env i of resume k is seeded seed + k·RESUME_SEED_STRIDE + i; held-out seeds: 10**6 + k)
RESUME_SEED_STRIDE = 10**7


def _check_resume(spec: TrainSpec, ckpt: Path, meta: Mapping[str, Any]) -> dict[str, Any]:
    """The metadata of checkpoint ``ckpt`` if this run (``meta``: its metadata) may resume from it, else a
    ``ValueError`` naming what differs (before anything is written); the model files' hashes are checked."""
    _, saved = read_metadata(ckpt)
    if saved.get("algo") != spec.algo or saved.get("env_id") != spec.env_id or saved.get("seed") != spec.seed:
        raise ValueError(f"{ckpt}: a checkpoint of {saved.get('algo')} on {saved.get('env_id')} seed "
                         f"{saved.get('seed')}, not of this run ({spec.algo} on {spec.env_id} seed {spec.seed})")
    differ = _resume_mismatches(saved, meta)
    if differ:
        raise ValueError(f"{ckpt}: cannot resume with other settings than the checkpoint's: " + "; ".join(differ))
    check_file_hashes(ckpt, saved)
    return saved


def _resume(
    spec: TrainSpec, cls: type, venv: Any, model: Any, meta: dict[str, Any], ckpt: Path, saved: Mapping[str, Any]
) -> tuple[Any, float, float, dict[str, Any]]:
    """Model and VecNormalize statistics from checkpoint ``ckpt`` (its metadata ``saved``, checked by
    :func:`_check_resume`), reseeded for resume k (:func:`train`);
    (model, wall time so far [s], held-out curve training time so far [s], metadata)."""
    import pickle

    resumed = cls.load(ckpt / "model.zip", env=venv, device=spec.device,
                       tensorboard_log=model.tensorboard_log)
    vn = resumed.get_vec_normalize_env()
    if vn is not None and (ckpt / "vecnormalize.pkl").is_file():
        with open(ckpt / "vecnormalize.pkl", "rb") as fh:
            stats = pickle.load(fh)  # our own checkpoint, hash-checked above
        vn.obs_rms, vn.ret_rms = stats.obs_rms, stats.ret_rms
    steps = int(saved["steps_done"])
    previous = list(saved.get("resumed", []))
    seed = spec.seed + (len(previous) + 1) * RESUME_SEED_STRIDE
    resumed.set_random_seed(seed)  # torch, numpy, the action space and the env (applied at the next reset)
    now = datetime.now(timezone.utc).isoformat(timespec="seconds")
    meta = {**meta, "resumed": [*previous, {"from_steps": steps, "utc": now, "seed": seed}]}
    wall = float(saved.get("wall_time_s", 0.0))
    return resumed, wall, float(saved.get("curve_wall_s", wall)), meta


def _vec_env_class(spec: TrainSpec) -> type:
    """SubprocVecEnv for ``vec_env="subproc"`` or ``"auto"`` with ``n_envs > 1``, else DummyVecEnv;
    the batched backend's SB3VecEnv."""
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    if spec.backend == "batched":
        from fuzzy_envs.vector.sb3 import SB3VecEnv

        return SB3VecEnv
    if spec.vec_env == "subproc" or (spec.vec_env == "auto" and spec.config.n_envs > 1):
        return SubprocVecEnv
    return DummyVecEnv


def _learn_and_save(
    spec: TrainSpec, venv: Any, model: Any, meta: Mapping[str, Any], out: Path,
    probe: Mapping[str, Any], wall_offset_s: float = 0.0, curve_offset_s: float = 0.0,
) -> None:
    """``model.learn`` with the tracking, checkpoint and (``curve_freq``) held-out curve callbacks, then the
    model folder ``out`` (also after a KeyboardInterrupt, which is raised again once the folder is saved).
    ``wall_offset_s``/``curve_offset_s``: a resumed run's wall time and curve training time so far [s]."""
    cfg = spec.config
    started = time.perf_counter() - wall_offset_s
    curve: HeldOutCurveCallback | None = None

    def checkpoint(folder: Path, steps: int) -> None:
        extra = {} if curve is None else {"curve_wall_s": curve.training_seconds()}  # what a resume continues
        save_folder(
            folder,
            model,
            {**meta, "steps_done": steps, "checkpoint": True, "wall_time_s": time.perf_counter() - started, **extra},
            spec.command,
        )

    callbacks: list[Any] = [TrackingMetricsCallback()]
    if spec.save_freq > 0:
        callbacks.append(
            AtomicCheckpointCallback(
                max(1, spec.save_freq // cfg.n_envs), out / "checkpoints", checkpoint, verbose=spec.verbose
            )
        )
    if spec.curve_freq > 0:
        curve = HeldOutCurveCallback(curve_score(spec, probe), spec.curve_freq, out / "curve.csv", curve_offset_s,
                                     verbose=spec.verbose)  # fmt: skip
        callbacks.append(curve)
    interrupted = False
    remaining = max(0, cfg.n_timesteps - int(model.num_timesteps))
    try:
        model.learn(remaining, callback=callbacks, progress_bar=spec.progress_bar, tb_log_name=cfg.algo,
                    reset_num_timesteps=model.num_timesteps == 0)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        wall = time.perf_counter() - started
        try:
            save_folder(
                out,
                model,
                {
                    **meta,
                    "steps_done": int(model.num_timesteps),
                    "interrupted": interrupted,
                    "wall_time_s": wall,
                    "steps_per_s": model.num_timesteps / max(wall, 1e-9),
                    "created_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                },
                spec.command,
            )
        finally:
            venv.close()
    if interrupted:
        raise KeyboardInterrupt(f"training interrupted; model saved to {out}")


#: the one env wrapper the batched backend applies (to the whole batch, in fuzzy_envs.vector.sb3)
BATCHED_RESCALE = ("gymnasium.wrappers.RescaleAction", {"min_action": -1.0, "max_action": 1.0})


def _check_batched(spec: TrainSpec) -> None:
    """What the batched backend cannot run, refused before anything is written."""
    from fuzzy_envs.vector import VECTOR_IDS

    if spec.env_id not in VECTOR_IDS:
        raise ValueError(f"backend 'batched': no batched env for {spec.env_id!r}; available: {list(VECTOR_IDS)}")
    wrappers = [(name, {k: float(v) for k, v in kw.items()}) for name, kw in spec.config.wrappers]
    if wrappers not in ([], [BATCHED_RESCALE]):
        raise ValueError(
            "backend 'batched' applies no env wrapper but RescaleAction to [-1, 1]; "
            f"the entry has {spec.config.wrappers}"
        )
    unknown = sorted(set(spec.config.monitor_kwargs) - {"info_keywords"})
    if unknown:
        raise ValueError(f"backend 'batched': VecMonitor takes info_keywords only, not monitor_kwargs {unknown}")


def _batched_vec_env(spec: TrainSpec, cfg: ZooConfig, monitor: Path) -> Any:
    """The batched backend's SB3 VecEnv (module docstring), seeded s + i like make_vec_env; episodes logged to
    ``monitor/batched.monitor.csv``."""
    from stable_baselines3.common.vec_env import VecMonitor

    from fuzzy_envs.vector.sb3 import make_sb3_vec_env

    keywords = tuple(cfg.monitor_kwargs.get("info_keywords", ()))
    info_keys = tuple(dict.fromkeys((*keywords, "error", "saturated", "t")))  # + what TrackingMetricsCallback reads
    residual, single = spec.residual, None
    wrapper: Callable[[Any], Any] | None = None
    if residual is not None:
        single = gym.make(spec.env_id, **single_env_kwargs(spec.env_kwargs))  # what the bases' from_env reads

        def wrapper(venv: Any) -> Any:
            return ResidualVectorAction(venv, residual.base, residual.fraction, single_env=single, cost=residual.cost,
                                        deadzone=residual.deadzone)

    try:
        venv = make_sb3_vec_env(
            spec.env_id,
            cfg.n_envs,
            rescale_action=bool(cfg.wrappers),
            monitor=False,
            info_keys=info_keys,
            vector_wrapper=wrapper,
            **dict(spec.env_kwargs),
        )
    finally:
        if single is not None:  # the bases are built: they keep no reference to it
            single.close()
    monitor.mkdir(parents=True, exist_ok=True)
    venv = VecMonitor(venv, filename=str(monitor / "batched"), info_keywords=keywords)
    venv.seed(spec.seed)
    return venv


def _vec_env(
    spec: TrainSpec, cfg: ZooConfig, make_env: Callable[..., gym.Env], vec_cls: type, monitor: Path,
    probe: Mapping[str, Any],
) -> Any:
    """The vectorised training env: make_vec_env (Monitor to the folder ``monitor``, then :func:`make_wrapper`)
    or the batched env, then the error integral (:mod:`baselines.rl.features`), VecNormalize and VecFrameStack
    if the entry asks for them."""
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecFrameStack, VecNormalize

    if spec.backend == "batched":
        venv = _batched_vec_env(spec, cfg, monitor)
    else:
        venv = make_vec_env(
            make_env,
            n_envs=cfg.n_envs,
            seed=spec.seed,
            env_kwargs=dict(spec.env_kwargs),
            monitor_dir=str(monitor),
            wrapper_class=make_wrapper(spec),
            vec_env_cls=vec_cls,
            monitor_kwargs=dict(cfg.monitor_kwargs),
        )
    if cfg.error_integral is not None:
        venv = vec_error_integral(venv, cfg.error_integral, probe["control_dt"], probe["obs_layout"])
    if cfg.normalize:
        venv = VecNormalize(venv, **cfg.normalize_kwargs)
    if cfg.frame_stack:
        venv = VecFrameStack(venv, int(cfg.frame_stack))
    return venv


def _model_kwargs(cfg: ZooConfig, probe: Mapping[str, Any], venv: Any) -> dict[str, Any]:
    """The SB3 constructor's kwargs: the entry's, ``MultiInputPolicy`` for a ``Dict`` observation, HER
    for a goal-conditioned one (off-policy, unless the entry names a buffer), the action noise."""
    from stable_baselines3 import HerReplayBuffer

    kwargs = dict(cfg.model_kwargs)
    if probe["goal_conditioned"] or isinstance(venv.observation_space, gym.spaces.Dict):
        if kwargs.get("policy") == "MlpPolicy":
            kwargs["policy"] = "MultiInputPolicy"
        if probe["goal_conditioned"] and cfg.algo in OFF_POLICY and "replay_buffer_class" not in kwargs:
            kwargs["replay_buffer_class"] = HerReplayBuffer
            kwargs.setdefault(
                "replay_buffer_kwargs", {"n_sampled_goal": 4, "goal_selection_strategy": "future"}
            )
    noise = action_noise(cfg.noise, int(np.prod(venv.action_space.shape or ())))
    if noise is not None:
        kwargs["action_noise"] = noise
    return kwargs


def _metadata(
    spec: TrainSpec, cfg: ZooConfig, probe: Mapping[str, Any], vec_cls: type, her: bool
) -> dict[str, Any]:
    """The run's ``metadata.json`` content (steps, times and hashes are added when a folder is saved)."""
    return {
        "format_version": METADATA_VERSION,
        "algo": cfg.algo,
        "env_id": spec.env_id,
        "env_kwargs": dict(spec.env_kwargs),
        "wrappers": wrapper_names(spec),
        "monitor_kwargs": cfg.monitor_kwargs,
        "normalize": cfg.normalize,
        "normalize_kwargs": cfg.normalize_kwargs,
        "frame_stack": cfg.frame_stack,
        **({"error_integral": cfg.error_integral} if cfg.error_integral is not None else {}),
        "residual": None
        if spec.residual is None
        else {
            "base": spec.residual.name,
            "fraction": spec.residual.fraction,
            "bound": probe["physical_action_high"],
            **({"cost": spec.residual.cost} if spec.residual.cost else {}),
            **({"deadzone": spec.residual.deadzone} if spec.residual.deadzone else {}),
        },
        "hyperparams": cfg.saved,
        "hyperparams_file": cfg.source,
        "n_envs": cfg.n_envs,
        "backend": spec.backend,
        "curve": None if spec.curve_freq <= 0 else {
            "freq": spec.curve_freq, "seeds": spec.curve_seeds, "settings": _curve_settings(spec)},
        "vec_env": vec_cls.__name__,
        "n_timesteps": cfg.n_timesteps,
        "seed": spec.seed,
        "her": her,
        **probe,
        "versions": _versions(),
        "git_revision": git_revision(),
        "command": spec.command,
    }


def _build(
    spec: TrainSpec,
    cls: type,
    cfg: ZooConfig,
    probe: dict[str, Any],
    make_env: Callable[..., gym.Env],
    vec_cls: type,
    out: Path,
    monitor: Path | None = None,
) -> tuple[Any, Any, dict[str, Any]]:
    """The vectorised, wrapped training env, the SB3 model and the metadata of a run (episode monitor files
    to ``monitor``, default ``out/monitor``)."""
    from stable_baselines3 import HerReplayBuffer

    venv = _vec_env(spec, cfg, make_env, vec_cls, out / "monitor" if monitor is None else monitor, probe)
    kwargs = _model_kwargs(cfg, probe, venv)
    meta = _metadata(spec, cfg, probe, vec_cls, her=kwargs.get("replay_buffer_class") is HerReplayBuffer)
    try:
        model = cls(
            env=venv,
            seed=spec.seed,
            verbose=spec.verbose,
            device=spec.device,
            tensorboard_log=str(out / "tb") if spec.tensorboard else None,
            **kwargs,
        )
    except BaseException:
        venv.close()
        raise
    return venv, model, meta
