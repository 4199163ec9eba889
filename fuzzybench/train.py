"""One SB3 training run from command-line options: validate everything and build the
:class:`baselines.rl.TrainSpec` (writes nothing) — what ``scripts/train.py`` and ``fuzzy-envs train``
hand to :func:`baselines.rl.train`.

Hyperparameters come from ``hyperparams/<algo>.yml`` of the project folder (rl-baselines3-zoo
format; ``conf_file`` overrides); the default output folder is ``logs/<algo>/<env>_seed<seed>``.
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: the project folder: hyperparams/ and the default logs/ live here
ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class TrainArgs:
    """Command-line options (see ``scripts/train.py --help``)."""

    algo: str  #: ppo, sac, td3 (a2c, ddpg also accepted)
    env: str  #: registered env id
    conf_file: Path | None = None  #: zoo YAML; default hyperparams/<algo>.yml
    out: Path | None = None  #: default logs/<algo>/<env>_seed<seed>
    seed: int = 0
    n_timesteps: int = -1  #: > 0 overrides the YAML's n_timesteps
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    hyperparams: dict[str, Any] = field(default_factory=dict)
    vec_env: str = "auto"
    save_freq: int = 10_000  #: checkpoint period [env steps]; <= 0 disables
    tensorboard: bool = True
    progress: bool = True
    residual_base: str | None = None  #: policy name (fuzzybench/policies.py) or dotted class
    #: correction bound, fraction of the half actuator range: one for every joint, or one per joint
    residual_fraction: float | tuple[float, ...] = 0.2
    residual_cost: float = 0.0  #: correction cost, reward per step at the full bound (baselines.rl.residual)
    residual_deadzone: float = 0.0  #: correction dead zone, fraction in [0, 1) of the bound (baselines.rl.residual)
    threads: int = 1
    verbose: int = 0
    backend: str | None = None  #: pybullet or batched; None: the YAML's ``backend`` key (default pybullet)
    n_envs: int | None = None  #: overrides the YAML's n_envs (e.g. 64-1024 arms on the batched backend)
    curve_freq: int = 0  #: held-out learning-curve period [env steps]; 0: none (batched backend)
    curve_seeds: int = 16  #: held-out seeds per randomised curve setting
    resume: bool = False  #: continue ``out`` from its last checkpoint


def build_spec(args: TrainArgs, command: str) -> Any:
    """Validate everything and build the :class:`baselines.rl.TrainSpec` (writes nothing)."""
    import gymnasium as gym

    import fuzzy_envs
    from baselines.rl import ResidualSpec, TrainSpec, check_output_dir
    from baselines.rl.config import algo_class, preprocess, read_entry

    algo_class(args.algo)
    if args.env not in gym.registry:
        raise ValueError(f"unknown env id {args.env!r}; registered fuzzy_envs ids: {fuzzy_envs.ENV_IDS}")
    conf = args.conf_file or ROOT / "hyperparams" / f"{args.algo.lower()}.yml"
    overrides = dict(args.hyperparams)
    if args.n_timesteps > 0:
        overrides["n_timesteps"] = args.n_timesteps
    if args.n_envs is not None:
        overrides["n_envs"] = args.n_envs
    if args.backend is not None:
        overrides["backend"] = args.backend
    config = preprocess(
        args.algo, args.env, read_entry(conf, args.env), source=str(conf), overrides=overrides
    )
    out = args.out or ROOT / "logs" / args.algo.lower() / f"{args.env}_seed{args.seed}"
    if args.curve_freq < 0 or args.curve_seeds < 1:
        raise ValueError(f"--curve-freq must be >= 0 and --curve-seeds >= 1, got {args.curve_freq}, {args.curve_seeds}")
    from baselines.rl.training import latest_checkpoint

    if not (args.resume and latest_checkpoint(out) is not None):
        check_output_dir(out)
    residual = None
    if args.residual_base is not None:
        fraction = args.residual_fraction
        if not all(math.isfinite(f) and 0 < f <= 1 for f in (fraction if isinstance(fraction, tuple) else (fraction,))):
            raise ValueError(f"--residual-fraction must be in (0, 1] (one, or one per joint), got {fraction}")
        if not (math.isfinite(args.residual_cost) and args.residual_cost >= 0):
            raise ValueError(f"--residual-cost must be a finite number >= 0, got {args.residual_cost}")
        if not (math.isfinite(args.residual_deadzone) and 0 <= args.residual_deadzone < 1):
            raise ValueError(f"--residual-deadzone must be in [0, 1) (of the correction bound), "
                             f"got {args.residual_deadzone}")
        residual = residual_spec(args.residual_base, args.residual_fraction, ResidualSpec, args.residual_cost,
                                 args.residual_deadzone)
    elif args.residual_cost != 0:
        raise ValueError(f"--residual-cost {args.residual_cost} needs --residual-base (it prices the correction)")
    elif args.residual_deadzone != 0:
        raise ValueError(f"--residual-deadzone {args.residual_deadzone} needs --residual-base (a correction's)")
    return TrainSpec(
        algo=args.algo.lower(),
        env_id=args.env,
        out=out,
        config=config,
        env_kwargs=args.env_kwargs,
        seed=args.seed,
        save_freq=args.save_freq,
        vec_env=args.vec_env,
        tensorboard=args.tensorboard,
        progress_bar=args.progress,
        residual=residual,
        command=command,
        torch_threads=args.threads,
        verbose=args.verbose,
        backend=config.backend,
        curve_freq=args.curve_freq,
        curve_seeds=args.curve_seeds,
        resume=args.resume,
    )


def residual_spec(name: str, fraction: float | tuple[float, ...], spec_cls: Any, cost: float = 0.0,
                  deadzone: float = 0.0) -> Any:
    """The residual base policy ``name`` (a listed policy or a dotted ``module.Class`` with ``from_env``)
    as a ``spec_cls`` (:class:`baselines.rl.ResidualSpec`) with the correction bound ``fraction``, ``cost``
    and ``deadzone``."""
    from fuzzybench.policies import CANDIDATES, available_policies

    avail = available_policies()
    if name in avail:
        klass = getattr(avail[name][0], "__self__", None)  # the factory is Class.from_env
        dotted = f"{klass.__module__}.{klass.__qualname__}" if klass is not None else ".".join(CANDIDATES[name][:2])
        return spec_cls(base=avail[name][0], name=dotted, fraction=fraction, cost=cost, deadzone=deadzone)
    module, _, attr = name.rpartition(".")
    try:
        klass = getattr(importlib.import_module(module), attr) if module else None
    except (ImportError, AttributeError):
        klass = None
    if klass is None or not hasattr(klass, "from_env"):
        raise ValueError(
            f"unknown residual base policy {name!r}; available: {sorted(avail)} "
            "or a dotted 'module.Class' with from_env"
        )
    return spec_cls(base=klass.from_env, name=name, fraction=fraction, cost=cost, deadzone=deadzone)
