"""Train an SB3 comparison agent (PPO, SAC, TD3; optionally residual) on a fuzzy_envs env id.

    python scripts/train.py --algo sac --env Planar2Track-v0 --env-kwargs control_dt:0.01 \
        --out models/sac_planar2 --seed 0
    python scripts/train.py --algo sac --env Planar2Track-v0 --residual-base LyapunovFuzzyPD \
        --env-kwargs control_dt:0.01 payload_kg:0.205 --out models/residual_sac_fuzzypd_planar2

Hyperparameters come from ``hyperparams/<algo>.yml`` (rl-baselines3-zoo format; ``--conf-file``
overrides), the same file the zoo reads with
``python -m rl_zoo3.train --algo sac --env Planar2Track-v0 --gym-packages fuzzy_envs
--conf-file hyperparams/sac.yml --env-kwargs control_dt:0.01``. ``--env-kwargs`` and
``--hyperparams`` take the zoo's ``key:value`` items (values read as Python literals).
The output folder gets the model folder (model.zip, vecnormalize.pkl, metadata.json,
command.txt), ``checkpoints/step_*`` (the last complete checkpoint), ``tb/`` (TensorBoard,
tracking metrics under ``tracking/``) and ``monitor/``. Bad input (unknown algo, env id,
base policy, a file without an entry for the env, unknown hyperparameters, an existing non-empty
output folder) exits with status 2 and a message, before anything is written.
"""

from __future__ import annotations

import argparse
import ast
import shlex
import signal
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Args:
    """Command-line options (see ``--help``)."""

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
    residual_fraction: float = 0.2  #: correction bound, fraction of the half actuator range
    threads: int = 1
    verbose: int = 0


def _store_dict(items: list[str] | None, what: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, value = item.partition(":")
        if not sep or not key:
            raise SystemExit(f"error: {what} items must be key:value, got {item!r}")
        try:
            out[key] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            out[key] = value
    return out


def parse_args(argv: list[str] | None = None) -> Args:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--algo", required=True, help="ppo, sac or td3")
    ap.add_argument("--env", required=True, help="env id, e.g. Planar2Track-v0")
    ap.add_argument("--conf-file", "-conf", type=Path, default=None)
    ap.add_argument("--out", "-f", type=Path, default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--n-timesteps", "-n", type=int, default=-1)
    ap.add_argument("--env-kwargs", nargs="+", action="extend", default=None, help="key:value items for gym.make")
    ap.add_argument("--hyperparams", "-params", nargs="+", action="extend", default=None, help="key:value overrides")
    ap.add_argument("--vec-env", choices=("auto", "dummy", "subproc"), default="auto")
    ap.add_argument("--save-freq", type=int, default=10_000)
    ap.add_argument("--no-tensorboard", action="store_true")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument(
        "--residual-base", default=None, help="base policy for residual RL (e.g. LyapunovFuzzyPD, CTC)"
    )
    ap.add_argument("--residual-fraction", type=float, default=0.2)
    ap.add_argument("--threads", type=int, default=1, help="torch threads")
    ap.add_argument("--verbose", type=int, default=0)
    a = ap.parse_args(argv)
    return Args(
        algo=a.algo,
        env=a.env,
        conf_file=a.conf_file,
        out=a.out,
        seed=a.seed,
        n_timesteps=a.n_timesteps,
        env_kwargs=_store_dict(a.env_kwargs, "--env-kwargs"),
        hyperparams=_store_dict(a.hyperparams, "--hyperparams"),
        vec_env=a.vec_env,
        save_freq=a.save_freq,
        tensorboard=not a.no_tensorboard,
        progress=not a.no_progress,
        residual_base=a.residual_base,
        residual_fraction=a.residual_fraction,
        threads=a.threads,
        verbose=a.verbose,
    )


def build_spec(args: Args, command: str) -> Any:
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
    config = preprocess(
        args.algo, args.env, read_entry(conf, args.env), source=str(conf), overrides=overrides
    )
    out = args.out or ROOT / "logs" / args.algo.lower() / f"{args.env}_seed{args.seed}"
    check_output_dir(out)
    residual = None
    if args.residual_base is not None:
        if not 0 < args.residual_fraction <= 1:
            raise ValueError(f"--residual-fraction must be in (0, 1], got {args.residual_fraction}")
        residual = _residual(args.residual_base, args.residual_fraction, ResidualSpec)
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
    )


def _residual(name: str, fraction: float, spec_cls: Any) -> Any:
    import importlib

    from fuzzybench.policies import CANDIDATES, available_policies

    avail = available_policies()
    if name in avail:
        klass = getattr(avail[name][0], "__self__", None)  # the factory is Class.from_env
        dotted = f"{klass.__module__}.{klass.__qualname__}" if klass is not None else ".".join(CANDIDATES[name][:2])
        return spec_cls(base=avail[name][0], name=dotted, fraction=fraction)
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
    return spec_cls(base=klass.from_env, name=name, fraction=fraction)


def _interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = parse_args(argv)
    command = "python scripts/train.py " + " ".join(shlex.quote(a) for a in argv)
    try:
        spec = build_spec(args, command)
    except (ValueError, TypeError, FileNotFoundError, FileExistsError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    from baselines.rl import train

    # SIGTERM (and SIGINT, even when a background shell ignores it) stop training like Ctrl-C:
    # the current model is saved and the last checkpoint stays intact.
    signal.signal(signal.SIGTERM, _interrupt)
    signal.signal(signal.SIGINT, _interrupt)
    try:
        out = train(spec)
    except (ValueError, TypeError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        print(f"\n{exc}", file=sys.stderr)
        return 130
    print(f"saved model folder {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
