"""The command line: ``fuzzy-envs <command> [flags]`` (console script of the installed project) and the
scripts in ``scripts/`` (``python scripts/<command>.py [flags]``) parse the same flags here and call
the same library functions.

Commands: ``benchmark`` (:func:`fuzzybench.benchmark.run_benchmark`), ``reproduce``
(:func:`fuzzybench.repro.reproduce`), ``train`` (:func:`fuzzybench.train.build_spec` →
:func:`baselines.rl.train`), ``evaluate`` (:func:`fuzzy_envs.evaluation.compare` of a listed policy)
``train-suite`` (:mod:`fuzzybench.rl_suite`), ``sweep`` (:func:`fuzzybench.sweep.run`) and
``collect-id-data`` (:func:`fuzzybench.id_data.collect`). The commands import what they need
(agents, baselines, SB3, Ray) when they run, not when the parser is built.
"""

from __future__ import annotations

import argparse
import shlex
import signal
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

from fuzzybench.repro.common import PAPERS


@dataclass(frozen=True)
class Invocation:
    """What a command's handler gets besides its flags: its parser (for ``parser.error``) and the
    command line as typed (``train`` records it)."""

    parser: argparse.ArgumentParser
    argv: list[str]
    prefix: str  #: e.g. ``python scripts/train.py`` or ``fuzzy-envs train``

    @property
    def command(self) -> str:
        return " ".join([self.prefix, *(shlex.quote(a) for a in self.argv)])


class Command(NamedTuple):
    description: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    handler: Callable[[argparse.Namespace, Invocation], int]


def _literal_items(items: list[str] | None, sep: str, what: str) -> dict[str, Any]:
    """``["a<sep>1", "b<sep>x"]`` → ``{"a": 1, "b": "x"}`` (:func:`fuzzybench.rl_suite.literal_items`); a bad
    item exits with its message."""
    from fuzzybench.rl_suite import literal_items

    try:
        return literal_items(items, sep, what)
    except ValueError as exc:
        raise SystemExit(f"error: {exc}") from exc


# --- benchmark --------------------------------------------------------------------------------------------------


def _benchmark_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--out", type=Path, default=Path("results/benchmark"))
    ap.add_argument("--quick", action="store_true", help="shortened episodes and quick reproductions")
    ap.add_argument("--seeds", type=int, default=None,
                    help="seeds per multi-seed condition (default 5, quick as well); one-episode ones: seed 0")
    ap.add_argument("--executor", default="local", help="local (processes) or ray")
    ap.add_argument("--workers", type=int, default=2, help="parallel processes / Ray CPUs")
    ap.add_argument("--policies", nargs="*", default=None, help="restrict to these policy names")
    ap.add_argument("--envs", nargs="*", default=None, help="restrict to these env ids")
    ap.add_argument("--no-repro", action="store_true", help="skip the paper reproductions")


def _benchmark(args: argparse.Namespace, call: Invocation) -> int:
    import time

    from fuzzybench.benchmark import BenchmarkOptions, IdenticalSeedsError, run_benchmark, select

    start = time.perf_counter()
    try:
        options = BenchmarkOptions(args.out, args.quick, args.seeds or 5, args.executor, args.workers,
                                   args.policies, args.envs, not args.no_repro)
        policies, env_ids = select(options.policies, options.envs)
    except ValueError as exc:
        call.parser.error(str(exc))
    try:
        result = run_benchmark(options, policies, env_ids)
    except IdenticalSeedsError as exc:  # results.csv is written, the report refused
        raise SystemExit(str(exc)) from exc
    summary = result.summary
    print(summary[["env_id", "condition", "policy", *[m for m in ("rms_j1", "l2_deg") if m in summary]]]
          .to_string(index=False))
    print(f"wrote {result.report} ({time.perf_counter() - start:.0f} s)")
    return 0


# --- reproduce --------------------------------------------------------------------------------------------------


def _reproduce_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--paper", required=True, help=f"one of {', '.join(PAPERS)} or 'all'")
    ap.add_argument("--out", type=Path, default=Path("results"), help="output folder")
    ap.add_argument("--quick", action="store_true", help="shortened settings for CI")


def _reproduce(args: argparse.Namespace, call: Invocation) -> int:
    from fuzzybench.repro import reproduce

    papers = list(PAPERS) if args.paper == "all" else [args.paper]
    for paper in papers:
        if paper not in PAPERS:
            call.parser.error(f"unknown paper {paper!r}; allowed: {', '.join(PAPERS)} or 'all'")
    for paper in papers:
        out = args.out / paper if len(papers) > 1 else args.out
        reproduce(paper, out, quick=args.quick)
        print(f"paper {paper}: wrote {out / 'results.json'}")
    return 0


# --- evaluate ---------------------------------------------------------------------------------------------------


def _evaluate_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--policy", required=True)
    ap.add_argument("--env", required=True, help="a registered env id (fuzzy_envs.ENV_IDS)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--kw", nargs="*", default=[], help="env kwargs as name=value")
    ap.add_argument("--out", type=Path, default=Path("results/eval"))
    ap.add_argument(
        "--backend", choices=("pybullet", "batched"), default="pybullet",
        help="batched: every seed in one rollout on the numpy envs of fuzzy_envs.vector (tracking, Reach, PathTrack)",
    )  # fmt: skip


def _evaluate(args: argparse.Namespace, call: Invocation) -> int:
    import gymnasium as gym

    import fuzzy_envs
    from fuzzy_envs.evaluation import Condition, compare
    from fuzzybench.policies import policy_factory

    if args.env not in gym.registry:
        call.parser.error(f"unknown env {args.env!r}; registered: {', '.join(fuzzy_envs.ENV_IDS)}")
    try:
        factory = policy_factory(args.policy)
    except KeyError as exc:
        raise SystemExit(exc.args[0]) from exc
    kwargs = _literal_items(args.kw, "=", "--kw")
    try:
        table = compare({args.policy: factory}, [Condition(args.env, args.env, kwargs)], seeds=args.seeds,
                        out_dir=args.out, backend=args.backend)  # fmt: skip
    except ValueError as exc:
        if args.backend != "batched":
            raise
        print(f"error: {exc}", file=sys.stderr)
        return 2
    shown = ("rms_", "max_error", "l2_deg", "e_avg", "e_ss", "peak_input", "input_variation", "compute_mean")
    cols = [c for c in table.columns if c.startswith(shown)]
    print(table[["policy", "seed", *cols]].to_string(index=False))
    print(f"wrote {args.out / 'results.csv'}")
    return 0


# --- train ------------------------------------------------------------------------------------------------------


def _train_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--algo", required=True, help="ppo, sac or td3")
    ap.add_argument("--env", required=True, help="env id, e.g. Planar2Track-v0")
    ap.add_argument("--conf-file", "-conf", type=Path, default=None)
    ap.add_argument("--out", "-f", type=Path, default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--n-timesteps", "-n", type=int, default=-1)
    ap.add_argument("--env-kwargs", nargs="+", action="extend", default=None, help="key:value items for gym.make")
    ap.add_argument("--hyperparams", "-params", nargs="+", action="extend", default=None, help="key:value overrides")
    ap.add_argument("--vec-env", choices=("auto", "dummy", "subproc"), default="auto")
    ap.add_argument(
        "--backend", choices=("pybullet", "batched"), default=None,
        help="simulation: pybullet envs (default) or the batched numpy envs of fuzzy_envs.vector",
    )  # fmt: skip
    ap.add_argument("--n-envs", type=int, default=None, help="parallel envs (overrides the YAML's n_envs)")
    ap.add_argument("--save-freq", type=int, default=10_000)
    ap.add_argument("--no-tensorboard", action="store_true")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument(
        "--residual-base", default=None, help="base policy for residual RL (e.g. LyapunovFuzzyPD, CTC)"
    )
    ap.add_argument("--residual-fraction", type=float, nargs="+", default=[0.2],
                    help="correction bound, fraction of the half actuator range: one for every joint or one per joint")
    ap.add_argument("--residual-cost", type=float, default=0.0,
                    help="correction cost: reward per step at the full correction bound (0: none)")
    ap.add_argument("--residual-deadzone", type=float, default=0.0,
                    help="correction dead zone: fraction in [0, 1) of the bound that applies zero (0: none)")
    ap.add_argument("--threads", type=int, default=1, help="torch threads")
    ap.add_argument("--verbose", type=int, default=0)
    ap.add_argument("--curve-freq", type=int, default=0,
                    help="held-out learning curve every N env steps into OUT/curve.csv (batched backend)")
    ap.add_argument("--curve-seeds", type=int, default=16, help="held-out seeds per randomised curve setting")
    ap.add_argument("--resume", action="store_true",
                    help="continue OUT from its last checkpoint (same command); start fresh if it has none")


def _interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def train_args(argv: list[str]) -> Any:
    """The :class:`fuzzybench.train.TrainArgs` of ``scripts/train.py`` flags (parsed, not validated)."""
    ap = argparse.ArgumentParser()
    _train_arguments(ap)
    return _train_args(ap.parse_args(argv))


def _train_args(a: argparse.Namespace) -> Any:
    from fuzzybench.train import TrainArgs

    fraction = a.residual_fraction[0] if len(a.residual_fraction) == 1 else tuple(a.residual_fraction)  # per joint
    return TrainArgs(
        algo=a.algo, env=a.env, conf_file=a.conf_file, out=a.out, seed=a.seed, n_timesteps=a.n_timesteps,
        env_kwargs=_literal_items(a.env_kwargs, ":", "--env-kwargs"),
        hyperparams=_literal_items(a.hyperparams, ":", "--hyperparams"),
        vec_env=a.vec_env, save_freq=a.save_freq, tensorboard=not a.no_tensorboard, progress=not a.no_progress,
        residual_base=a.residual_base, residual_fraction=fraction,
        residual_cost=a.residual_cost, residual_deadzone=a.residual_deadzone, threads=a.threads, verbose=a.verbose,
        backend=a.backend, n_envs=a.n_envs, curve_freq=a.curve_freq, curve_seeds=a.curve_seeds, resume=a.resume,
    )


def _train(a: argparse.Namespace, call: Invocation) -> int:
    from fuzzybench.train import build_spec

    args = _train_args(a)
    try:
        spec = build_spec(args, call.command)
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


# --- train-suite ------------------------------------------------------------------------------------------------


def _suite_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("family", nargs="?", help="RL family, e.g. PPO, SAC, ResidualPPO+FuzzyPD")
    ap.add_argument("env", nargs="?", help="env id, e.g. Planar2Track-v0")
    ap.add_argument("--seed", type=int, default=0, help="training seed")
    ap.add_argument("--print", action="store_true", help="print the scripts/train.py command and exit")
    ap.add_argument("--install", action="store_true", help="copy the finished run into models/ (no training)")
    ap.add_argument("--list", action="store_true", help="list the suite's (family, env) entries")
    ap.add_argument("--reopen", action="store_true",
                    help="copy the installed model back into logs/suite/ as its run's last checkpoint, so the "
                         "same command continues it once n_timesteps is raised in the YAML (no training)")


def _suite(a: argparse.Namespace, call: Invocation) -> int:
    from fuzzybench import rl_suite

    if a.list:
        for family, env_id in rl_suite.SUITE:
            print(f"{family:24s} {env_id}")
        return 0
    if a.family is None or a.env is None:
        call.parser.error("family and env are required (or --list)")
    try:
        argv = rl_suite.train_argv(a.family, a.env, a.seed)
        if a.print:
            print(rl_suite.command(a.family, a.env, a.seed))
            return 0
        if a.install:
            print(f"installed {rl_suite.install(a.family, a.env, a.seed)}")
            return 0
        if a.reopen:
            print(f"reopened {rl_suite.reopen(a.family, a.env, a.seed)}: raise n_timesteps in its YAML entry and "
                  "run the same command without --reopen to continue it")
            return 0
    except (KeyError, ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return run_command("train", argv, prefix="python scripts/train.py")


# --- sweep ------------------------------------------------------------------------------------------------------


def _sweep_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("family", help="RL family of the suite, e.g. SAC-HER, PPO")
    ap.add_argument("env", help="env id, e.g. Planar2Reach-v0")
    ap.add_argument("--steps", type=int, required=True, help="env steps per trial")
    ap.add_argument("--trial", nargs="+", action="append", required=True, metavar="NAME [KEY:VALUE ...]",
                    help="one trial: a name, then overrides of the YAML entry (repeat for more trials)")
    ap.add_argument("--seed", type=int, default=0, help="training seed of every trial")
    ap.add_argument("--eval-seeds", type=int, default=16, help="held-out episodes per randomised setting")
    ap.add_argument("--env-kwargs", nargs="+", action="extend", default=None,
                    help="key:value items added to the suite's training kwargs (training and scoring)")


def _sweep(a: argparse.Namespace, call: Invocation) -> int:
    from fuzzybench import sweep

    try:
        trials = [sweep.parse_trial(items) for items in a.trial]
        env_kwargs = _literal_items(a.env_kwargs, ":", "--env-kwargs")
        table = sweep.run(a.family, a.env, trials, a.steps,
                          lambda argv: run_command("train", argv, prefix="python scripts/train.py"),
                          a.seed, a.eval_seeds, env_kwargs=env_kwargs)
    except (KeyError, ValueError, RuntimeError) as exc:
        print(f"error: {exc.args[0] if isinstance(exc, KeyError) else exc}", file=sys.stderr)
        return 2
    print(table.drop(columns=["family", "env_id"]).to_string(index=False))
    print(f"wrote {sweep.table_file(a.family, a.env, env_kwargs=env_kwargs)}")
    return 0


# --- collect-id-data --------------------------------------------------------------------------------------------


def _collect_arguments(ap: argparse.ArgumentParser) -> None:
    # defaults: fuzzybench.id_data.CollectArgs (filled in by the handler, so --help imports nothing heavy)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--duration", type=float, default=None)
    ap.add_argument("--no-harmonic", action="store_true")
    ap.add_argument("--random-seeds", type=int, nargs="*", default=None)
    ap.add_argument("--torque-noise", type=float, default=None)
    ap.add_argument("--fit", type=Path, default=None, help="also fit a FuzzyInverseDynamics and save it here")


def _collect(a: argparse.Namespace, call: Invocation) -> int:
    import numpy as np

    from fuzzybench.id_data import CollectArgs, collect, fit, save_npz_atomic

    given = {"out": a.out, "duration": a.duration, "torque_noise": a.torque_noise,
             "random_seeds": None if a.random_seeds is None else tuple(a.random_seeds)}
    args = CollectArgs(harmonic=not a.no_harmonic, **{k: v for k, v in given.items() if v is not None})
    data = collect(args)
    save_npz_atomic(args.out, data)
    print(f"wrote {args.out}: {len(data['q'])} samples, {len(np.unique(data['segment']))} segments")
    if a.fit is not None:
        model = fit(data)
        model.save(a.fit)
        print(f"wrote {a.fit}: rules {[m.n_rules for m in model.models]}, validation NRMSE {model.validation_nrmse}")
    return 0


COMMANDS: dict[str, Command] = {
    "benchmark": Command("The benchmark report — the project's main job.", _benchmark_arguments, _benchmark),
    "reproduce": Command("Reproduce a paper's comparison (000–004 or all): report, figures, results.json.",
                         _reproduce_arguments, _reproduce),
    "train": Command("Train an SB3 comparison agent (PPO, SAC, TD3; optionally residual) on a fuzzy_envs env id.",
                     _train_arguments, _train),
    "train-suite": Command("Train (or --install, --print) one shipped RL model of the suite (fuzzybench.rl_suite).",
                           _suite_arguments, _suite),
    "sweep": Command("A small hyperparameter sweep of one suite family on one env, scored on PyBullet "
                     "(fuzzybench.sweep).", _sweep_arguments, _sweep),
    "evaluate": Command("Evaluate one policy on one env: results.csv and tracking plots.",
                        _evaluate_arguments, _evaluate),
    "collect-id-data": Command("Collect identification data of the wire digger (seed 001, §2.1) and save it as "
                               ".npz (atomically).", _collect_arguments, _collect),
}


def run_command(name: str, argv: list[str] | None = None, prefix: str | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``) with command ``name``'s flags and run it — what each
    ``scripts/<command>.py`` calls. ``prefix``: how the command was typed (default
    ``python scripts/<name>.py``)."""
    command = COMMANDS[name]
    argv = sys.argv[1:] if argv is None else list(argv)
    ap = argparse.ArgumentParser(description=command.description)
    command.add_arguments(ap)
    args = ap.parse_args(argv)
    script = name.replace("-", "_")
    return command.handler(args, Invocation(ap, argv, prefix or f"python scripts/{script}.py"))


def main(argv: list[str] | None = None) -> int:
    """``fuzzy-envs <command> [flags]``."""
    argv = sys.argv[1:] if argv is None else list(argv)
    ap = argparse.ArgumentParser(prog="fuzzy-envs", description="fuzzy_envs experiments: " + ", ".join(COMMANDS))
    sub = ap.add_subparsers(dest="command", required=True, metavar="command")
    parsers = {}
    for name, command in COMMANDS.items():
        parsers[name] = sub.add_parser(name, help=command.description, description=command.description)
        command.add_arguments(parsers[name])
    args = ap.parse_args(argv)
    rest = argv[argv.index(args.command) + 1:]
    return COMMANDS[args.command].handler(args, Invocation(parsers[args.command], rest, f"fuzzy-envs {args.command}"))


if __name__ == "__main__":
    raise SystemExit(main())
