"""The shipped RL models: every training run behind ``models/<family folder>/<env id>/s<k>/`` as one command.

Each entry of :data:`SUITE` is one (family, env id): algorithm, hyperparameter file (rl-baselines3-zoo
format, ``hyperparams/*_batched.yml``), residual base policy, the batched backend and the domain
randomisation of :func:`training_kwargs`. :func:`train_argv` turns an entry and a training seed into the flags
of ``scripts/train.py``, so retraining one model is::

    python scripts/train_suite.py PPO Planar2Track-v0 --seed 0            # trains into logs/suite/...
    python scripts/train_suite.py PPO Planar2Track-v0 --seed 0 --install  # then copies it into models/

``--print`` shows the ``scripts/train.py`` command without running it. Training always passes ``--resume``,
so running the same command again after an interruption continues from the last checkpoint. ``--install``
copies the finished folder's ``model.zip``, ``vecnormalize.pkl``, ``metadata.json``, ``command.txt`` and
``curve.csv`` (not the checkpoints, TensorBoard logs or Monitor files) into ``models/``, atomically.

**Domain randomisation** (:func:`training_kwargs`), per tracking env, drawn per env and episode by the batched
env: a random sum-of-sines reference (``trajectory="random"``), the payload from U(0, the benchmark's
"unknown payload") [kg], link masses and inertias × U(0.8, 1.2), the benchmark's torque disturbance σ [N·m]
and 1e-3 rad position noise per step, and the benchmark's random initial error ±E [rad] — every factor of the
benchmark's conditions at once, at the RL control period of 10 ms (:data:`CONTROL_DT`; the papers' controllers
run at 1–2.5 ms). The paper references are never trained on. One entry departs from it: the residual over CTC
(``ResidualPPO+CTC``) trains with ``nominal_fraction=0.9`` — 90 % of its episodes nominal (payload 0, links
unscaled, no disturbance or noise, on random references), 10 % with all of the above — since a correction over an
exact-model base learned under the full randomisation costs accuracy where the model is right
(``hyperparams/residual_ppo_batched.yml``).
"""

from __future__ import annotations

import ast
import shlex
import shutil
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fuzzybench.benchmark.conditions import KINEMATIC_PATH, KINEMATIC_REACH, TRACKING_ENVS
from fuzzybench.policies import RL_FAMILIES, ROOT

#: the RL control period [s] (the envs' ``control_dt``: action repeat over the 0.5 ms physics step)
CONTROL_DT = 0.01
#: where the suite trains (checkpoints, TensorBoard, Monitor files stay here) and where it installs
LOGS = ROOT / "logs" / "suite"
MODELS = ROOT / "models"
#: the files of a model folder that are shipped
SHIPPED_FILES = ("model.zip", "vecnormalize.pkl", "metadata.json", "command.txt", "curve.csv")


@dataclass(frozen=True)
class SuiteEntry:
    """One trained family on one env: algorithm, zoo hyperparameter file (relative to the project folder),
    residual base (a policy name of :mod:`fuzzybench.policies`), the held-out curve's period, where the
    shipped models are trained for less than the YAML's ``n_timesteps``, their budget (passed as
    ``--n-timesteps``; the YAML keeps the target budget), a residual's correction cost (``--residual-cost``,
    :mod:`baselines.rl.residual`; 0: none) and dead zone (``--residual-deadzone``; 0: none), and the share of
    nominal training episodes (the batched env's ``nominal_fraction``, added to :func:`training_kwargs`; 0: none),
    and overrides of the YAML entry (``--hyperparams key:value``; the file's entry is the shared settings)."""

    algo: str
    conf_file: str
    residual_base: str | None = None
    curve_freq: int = 1_000_000  #: held-out learning-curve period [env steps]
    n_timesteps: int | None = None  #: the shipped models' budget [env steps] where short of the YAML's
    residual_cost: float = 0.0  #: the residual correction's cost per step at the full bound
    residual_deadzone: float = 0.0  #: the residual correction's dead zone, a fraction of its bound
    nominal_fraction: float = 0.0  #: probability that a training episode is nominal (fuzzy_envs.vector.tracking)
    hyperparams: tuple[tuple[str, Any], ...] = ()  #: (key, value) overrides of the YAML entry


def training_kwargs(env_id: str) -> dict[str, Any]:
    """The env kwargs of a training run: for a tracking env the domain randomisation of the module docstring;
    for a seed-000 path env random straight lines (``path="random_line"``, the benchmark's "random lines"); for
    a seed-000 reach env the goal-conditioned variant with random reachable targets (``goal_conditioned=True,
    target="random"``, the benchmark's "random targets"; HER relabels the goals)."""
    if env_id in KINEMATIC_PATH:
        return {"path": "random_line"}
    if env_id in KINEMATIC_REACH:
        return {"goal_conditioned": True, "target": "random"}
    if env_id not in TRACKING_ENVS:
        known = sorted(TRACKING_ENVS) + list(KINEMATIC_PATH + KINEMATIC_REACH)
        raise ValueError(f"no domain randomisation defined for {env_id!r}; known: {known}")
    payload, disturbance, e_max = TRACKING_ENVS[env_id]
    return {"control_dt": CONTROL_DT, "trajectory": "random", "payload_kg": (0.0, payload),
            "plant_perturbation": 0.2, "torque_disturbance": disturbance, "sensor_noise": 1e-3,
            "random_initial_error": round(e_max, 6)}


_TRACKING = tuple(TRACKING_ENVS)
#: (family, env id) → entry
SUITE: dict[tuple[str, str], SuiteEntry] = {
    **{("PPO", env): SuiteEntry("ppo", "hyperparams/ppo_batched.yml") for env in _TRACKING},
    **{("SAC", env): SuiteEntry("sac", "hyperparams/sac_batched.yml", curve_freq=100_000) for env in _TRACKING},
    **{("PPO-path", env): SuiteEntry("ppo", "hyperparams/ppo_batched.yml", curve_freq=500_000)
       for env in KINEMATIC_PATH},
    **{("SAC-HER", env): SuiteEntry("sac", "hyperparams/sac_her_batched.yml", curve_freq=50_000)
       for env in KINEMATIC_REACH},
    ("ResidualPPO+FuzzyPD", "Planar2Track-v0"): SuiteEntry(
        "ppo", "hyperparams/residual_ppo_batched.yml", "LyapunovFuzzyPD"),
    ("ResidualPPO+CTC", "DirectDrive2Track-v0"): SuiteEntry(  # trial nf9c5 of residual_ppo_batched.yml
        "ppo", "hyperparams/residual_ppo_batched.yml", "CTC", residual_cost=5.0, nominal_fraction=0.9,
        hyperparams=(("error_integral", 0.5),)),
    ("ResidualPPO+AFC", "DirectDrive2Track-v0"): SuiteEntry(
        "ppo", "hyperparams/residual_ppo_afc_batched.yml", "AdaptiveFuzzyCTC", residual_cost=1.0),
    ("ResidualPPO+SOFC", "ScaraTrack-v0"): SuiteEntry(  # trial dz3 of residual_ppo_batched.yml
        "ppo", "hyperparams/residual_ppo_batched.yml", "SelfOrganizingFuzzy", residual_deadzone=0.3),
}


def entry(family: str, env_id: str) -> SuiteEntry:
    """The suite's entry of (family, env id); an unknown pair raises ``KeyError`` listing the known ones."""
    if (family, env_id) not in SUITE:
        known = ", ".join(f"{f} {e}" for f, e in SUITE)
        raise KeyError(f"no suite entry for family {family!r} on {env_id!r}; known: {known}")
    return SUITE[(family, env_id)]


def folder(family: str, env_id: str, seed: int, base: Path | None = None) -> Path:
    """``base/<family folder>/<env id>/s<seed>`` (default base :data:`MODELS`; the layout
    :func:`fuzzybench.policies.discover_models` reads)."""
    if family not in RL_FAMILIES:
        raise KeyError(f"unknown RL family {family!r}; known: {sorted(RL_FAMILIES)}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    return (MODELS if base is None else base) / RL_FAMILIES[family][0] / env_id / f"s{seed}"


def literal(value: Any) -> str:
    """A ``key:value`` item's value as ``train.py`` reads it back (a Python literal; a bare string)."""
    return value if isinstance(value, str) else repr(value).replace(" ", "")


def literal_items(items: Sequence[str] | None, sep: str, what: str) -> dict[str, Any]:
    """``["a<sep>1", "b<sep>x"]`` → ``{"a": 1, "b": "x"}``, the inverse of :func:`literal`: values parsed as
    Python literals where they parse as one, else kept as strings. An item without ``sep`` or without a key
    raises ``ValueError`` naming it and ``what`` (the flag it came from)."""
    out: dict[str, Any] = {}
    for item in items or []:
        key, found, raw = item.partition(sep)
        if not found or not key:
            raise ValueError(f"{what} items must be key{sep}value, got {item!r}")
        try:
            out[key] = ast.literal_eval(raw)
        except (ValueError, SyntaxError):
            out[key] = raw
    return out


def entry_env_kwargs(family: str, env_id: str) -> dict[str, Any]:
    """The env kwargs an entry trains with: :func:`training_kwargs`, plus its ``nominal_fraction`` if set."""
    e = entry(family, env_id)
    return {**training_kwargs(env_id), **({"nominal_fraction": e.nominal_fraction} if e.nominal_fraction else {})}


def train_argv(family: str, env_id: str, seed: int, out: Path | None = None) -> list[str]:
    """The ``scripts/train.py`` flags of one suite run (``out`` defaults to :data:`LOGS`'s folder)."""
    e = entry(family, env_id)
    if out is None:
        out = folder(family, env_id, seed, LOGS).relative_to(ROOT)  # commands run from the project folder
    argv = ["--algo", e.algo, "--env", env_id, "--conf-file", e.conf_file, "--seed", str(seed),
            "--backend", "batched", "--out", str(out), "--resume", "--curve-freq", str(e.curve_freq),
            "--save-freq", str(min(e.curve_freq, 1_000_000)), "--no-progress", "--env-kwargs",
            *(f"{k}:{literal(v)}" for k, v in entry_env_kwargs(family, env_id).items())]
    if e.residual_base is not None:
        argv += ["--residual-base", e.residual_base]
    if e.residual_cost:
        argv += ["--residual-cost", str(e.residual_cost)]
    if e.residual_deadzone:
        argv += ["--residual-deadzone", str(e.residual_deadzone)]
    if e.hyperparams:
        argv += ["--hyperparams", *(f"{k}:{literal(v)}" for k, v in e.hyperparams)]
    if e.n_timesteps is not None:
        argv += ["--n-timesteps", str(e.n_timesteps)]
    return argv


def command(family: str, env_id: str, seed: int) -> str:
    """The shell command of one suite run (``python scripts/train.py …``, from the project folder)."""
    return " ".join(["python", "scripts/train.py", *(shlex.quote(a) for a in train_argv(family, env_id, seed))])


def install(family: str, env_id: str, seed: int) -> Path:
    """Copy the finished training folder (``metadata.json`` present, not interrupted, all steps done) into
    ``models/``: the :data:`SHIPPED_FILES`, through a temporary sibling renamed into place, replacing an older
    installed copy. Returns the installed folder."""
    from baselines.rl import read_metadata
    from baselines.rl.callbacks import atomic_dir
    from baselines.rl.folder import is_finished

    src = folder(family, env_id, seed, LOGS)
    _, meta = read_metadata(src)
    if not is_finished(meta):
        raise ValueError(f"{src}: training not finished ({meta.get('steps_done')} of {meta.get('n_timesteps')} "
                         "steps); run the same command again to resume it")
    dst = folder(family, env_id, seed)

    def fill(tmp: Path) -> None:
        for name in SHIPPED_FILES:
            if (src / name).is_file():
                shutil.copy2(src / name, tmp / name)

    if dst.exists():
        old = dst.with_name(f".old-{dst.name}")
        shutil.rmtree(old, ignore_errors=True)
        dst.rename(old)
        try:
            atomic_dir(dst, fill)
        except BaseException:
            old.rename(dst)
            raise
        shutil.rmtree(old, ignore_errors=True)
        return dst
    return atomic_dir(dst, fill)


def reopen(family: str, env_id: str, seed: int) -> Path:
    """Put an installed model back into its training folder (``logs/suite/…``) as that run's last checkpoint
    ``checkpoints/step_<steps_done>``, so that after raising ``n_timesteps`` in the entry's YAML the suite
    command (which always passes ``--resume``) continues the shipped model — model, optimiser state and
    VecNormalize statistics — instead of starting again; the resume reseeds as any resume does
    (:func:`baselines.rl.train`). The held-out curve continues from the installed ``curve.csv`` (its last
    ``wall_s`` is the training time so far). A training folder that exists and is not empty is refused, so no
    run is overwritten; the folder is written atomically. Returns the training folder."""
    import json

    import pandas as pd

    from baselines.rl import read_metadata
    from baselines.rl.callbacks import atomic_dir, checkpoint_name

    src = folder(family, env_id, seed)
    _, meta = read_metadata(src)
    dst = folder(family, env_id, seed, LOGS)
    if dst.exists():
        if any(dst.iterdir()):
            raise ValueError(f"{dst} exists and is not empty: a training run is there already (resume it, or "
                             "remove it to continue the installed model instead)")
        dst.rmdir()
    steps = int(meta["steps_done"])
    extra: dict[str, Any] = {}
    if (src / "curve.csv").is_file():
        curve = pd.read_csv(src / "curve.csv")
        if len(curve):
            extra["curve_wall_s"] = float(curve["wall_s"].iloc[-1])

    def fill(tmp: Path) -> None:
        ckpt = tmp / "checkpoints" / checkpoint_name(steps)
        ckpt.mkdir(parents=True)
        for name in SHIPPED_FILES:
            if (src / name).is_file():
                shutil.copy2(src / name, tmp / name)
                if name in ("model.zip", "vecnormalize.pkl"):
                    shutil.copy2(src / name, ckpt / name)
        (ckpt / "metadata.json").write_text(json.dumps({**meta, "checkpoint": True, **extra}, indent=2))

    return atomic_dir(dst, fill)
