"""Name → policy factory for the benchmark and the command line (picks up each fuzzy method once it exists).

A factory takes an env and returns a :class:`~fuzzy_envs.policy.Policy` with the paper's preset
for that env. ``ENVS_FOR`` says on which env ids a policy is meaningful (a voltage PD preset is
not, say, a 7-DOF IK method).
"""

from __future__ import annotations

import importlib
import json
import re
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any, NamedTuple

KINEMATIC = tuple(f"{arm}{task}-v0" for task in ("Reach", "PathTrack") for arm in ("Planar2", "Planar4", "Arm7"))
#: the wire-digger envs (joint space, 4 joints driven by 5 actuators)
DIGGER = ("WireDiggerTrack-v0", "WireDiggerDig-v0")

#: name → (module, class, env ids it applies to or None for every joint-space env: the tracking envs and the
#: digger's, where the classical controllers map their joint torques onto the wires)
CANDIDATES: dict[str, tuple[str, str, tuple[str, ...] | None]] = {
    "PD": ("baselines", "PD", None),
    "PD+g": ("baselines", "PDGravity", None),
    "CTC": ("baselines", "ComputedTorque", None),
    "LyapunovFuzzyPD": ("agents", "LyapunovFuzzyPD", ("Planar2Track-v0",)),
    "AdaptiveFuzzyCTC": ("agents", "AdaptiveFuzzyCTC", ("DirectDrive2Track-v0",)),
    "SelfOrganizingFuzzy": ("agents", "SelfOrganizingFuzzy", ("ScaraTrack-v0",)),
    "FixedRuleFuzzy": ("agents", "FixedRuleFuzzy", ("ScaraTrack-v0",)),
    "FuzzyModelBased": ("agents", "FuzzyModelBasedController", DIGGER),
    "FIKM": ("agents", "FuzzyInverseKinematics", KINEMATIC),
    "PseudoInverseIK": ("baselines.ik", "PseudoInverseIK", KINEMATIC),
    "DampedLeastSquaresIK": ("baselines.ik", "DampedLeastSquaresIK", KINEMATIC),
}


#: tracking env id → the paper's own controller there (a name of :data:`CANDIDATES`)
PAPER_CONTROLLERS: dict[str, str] = {
    "Planar2Track-v0": "LyapunovFuzzyPD",
    "DirectDrive2Track-v0": "AdaptiveFuzzyCTC",
    "ScaraTrack-v0": "SelfOrganizingFuzzy",
}


#: the joint-space envs a policy listed with ``None`` env ids runs on: the tracking envs and the digger's
JOINT_SPACE_ENVS = (*PAPER_CONTROLLERS, *DIGGER)


class PolicyEntry(NamedTuple):
    """A listed policy: its factory ``env -> Policy``, the env ids it applies to (``None``: every
    joint-space env, :data:`JOINT_SPACE_ENVS`) and env kwargs it requires (a shipped RL model acts at its
    training period)."""

    factory: Callable[[Any], Any]
    envs: tuple[str, ...] | None
    env_kwargs: dict[str, Any]

    def applies_to(self, env_id: str) -> bool:
        """Whether the policy is meaningful on ``env_id`` (its env ids, or :data:`JOINT_SPACE_ENVS`)."""
        return env_id in (JOINT_SPACE_ENVS if self.envs is None else self.envs)


#: the project folder (the shipped models live in its ``models/``; an install without them lists no RL model)
ROOT = Path(__file__).resolve().parent.parent
#: shipped SB3 model families: family → (folder under ``models/``, base policy name for residual RL or None).
#: A model trained with training seed k on env id E lives in ``models/<folder>/<E>/s<k>/`` (a model folder of
#: :func:`baselines.rl.train`) and is listed as policy ``"<family>@s<k>"`` on E, in the conditions at the
#: control period it was trained at (the ``control_dt`` of its training env kwargs, if it had one). The
#: leaderboard pools a family's training seeds.
RL_FAMILIES: dict[str, tuple[str, str | None]] = {
    "PPO": ("ppo", None),
    "SAC": ("sac", None),
    "ResidualPPO+FuzzyPD": ("residual_ppo_fuzzypd", "LyapunovFuzzyPD"),
    "ResidualPPO+CTC": ("residual_ppo_ctc", "CTC"),
    "ResidualPPO+AFC": ("residual_ppo_afc", "AdaptiveFuzzyCTC"),
    "ResidualPPO+SOFC": ("residual_ppo_sofc", "SelfOrganizingFuzzy"),
    "PPO-path": ("ppo_path", None),
    "SAC-HER": ("sac_her", None),
}
#: the first shipped models (one training seed, trained on one reference; kept for comparison)
LEGACY_MODELS: dict[str, tuple[str, str | None, tuple[str, ...], dict[str, Any]]] = {
    "SAC-90k (paper ref only)": ("models/sac_planar2", None, ("Planar2Track-v0",), {"control_dt": 0.01}),
    "ResidualSAC-30k+FuzzyPD (paper ref only)": (
        "models/residual_sac_fuzzypd_planar2", "LyapunovFuzzyPD", ("Planar2Track-v0",), {"control_dt": 0.01}),
    "ResidualSAC-30k+CTC (paper ref only)": (
        "models/residual_sac_ctc_directdrive2", "CTC", ("DirectDrive2Track-v0",), {"control_dt": 0.01}),
}
_SEED_FOLDER = re.compile(r"s(\d+)")


#: an :data:`RL_MODELS` entry: (env id → model folder relative to the project folder, base policy name or None,
#: env ids, env kwargs the model needs)
ModelEntry = tuple[dict[str, str], str | None, tuple[str, ...], dict[str, Any]]


def discover_models(root: Path | None = None) -> dict[str, ModelEntry]:
    """The shipped model folders under ``root/models`` (default: the project folder's): policy name →
    (env id → folder relative to ``root``, base policy name or None, env ids, env kwargs it needs: ``control_dt``).
    The families of :data:`RL_FAMILIES` (``<family>@s<k>``: one name for a family's training seed k on every env
    it has a model for), then :data:`LEGACY_MODELS`; a folder without ``metadata.json`` (an unfinished training)
    is not listed."""
    root = ROOT if root is None else Path(root)
    out: dict[str, ModelEntry] = {}
    for family, (folder, base) in RL_FAMILIES.items():
        for env_dir in sorted((root / "models" / folder).glob("*-v*")):
            for seed_dir in sorted(env_dir.iterdir(), key=lambda p: p.name):
                match = _SEED_FOLDER.fullmatch(seed_dir.name)
                if match is None or not (seed_dir / "metadata.json").is_file():
                    continue
                meta = json.loads((seed_dir / "metadata.json").read_text())
                # a model trained at another period than the env's default needs that period (the kwarg it got)
                dt = (meta.get("env_kwargs") or {}).get("control_dt")
                need = {"control_dt": dt} if dt is not None else {}
                name = f"{family}@s{match.group(1)}"
                folders, _, envs, before = out.get(name, ({}, base, (), need))
                if before != need:
                    raise ValueError(f"{seed_dir}: {name} needs env kwargs {need} here but {before} on {envs}; "
                                     "a family's models must share their control period (make another family)")
                out[name] = ({**folders, env_dir.name: str(seed_dir.relative_to(root))}, base,
                             (*envs, env_dir.name), need)
    for name, (folder, base, envs, need) in LEGACY_MODELS.items():
        if (root / folder / "metadata.json").is_file():
            out[name] = ({env: folder for env in envs}, base, envs, need)
    return out


#: every shipped SB3 model: name → :data:`ModelEntry`
RL_MODELS = discover_models()


def _load_model(folders: dict[str, Path], base: Any, env: Any) -> Any:
    """The shipped model of ``env``'s id (an SB3Policy, or a ResidualPolicy over ``base``'s factory)."""
    from baselines.rl import ResidualPolicy, SB3Policy

    spec = getattr(env, "spec", None) or getattr(env.unwrapped, "spec", None)
    env_id = getattr(spec, "id", None)
    if env_id not in folders:
        raise ValueError(f"no shipped model for env {env_id!r}; this policy has models for {sorted(folders)}")
    path = folders[env_id]
    return SB3Policy.load(path, env) if base is None else ResidualPolicy.load(path, env, base=base)


def available_policies() -> dict[str, PolicyEntry]:
    """The policies whose code (and, for RL, model files) are present, by name."""
    out: dict[str, PolicyEntry] = {}
    for name, (module, cls, envs) in CANDIDATES.items():
        try:
            klass = getattr(importlib.import_module(module), cls)
        except ModuleNotFoundError as exc:
            if not (exc.name or "").startswith(("agents.", "baselines.")):
                raise  # a broken dependency must fail loudly, not shrink the benchmark
            continue  # that method's module is not in this checkout
        out[name] = PolicyEntry(klass.from_env, envs, {})
    try:
        import baselines.rl  # noqa: F401  (the RL extra: _load_model imports from it when a model is built)
    except ModuleNotFoundError as exc:
        if exc.name not in ("stable_baselines3", "torch"):
            raise
        return out  # the RL extra is not installed
    for name, (folders, base, envs, need) in RL_MODELS.items():
        paths = {env: ROOT / rel for env, rel in folders.items()}
        if not all((p / "metadata.json").is_file() for p in paths.values()) or (base is not None and base not in out):
            continue
        factory = partial(_load_model, paths, None if base is None else out[base].factory)
        out[name] = PolicyEntry(factory, envs, need)
    return out


def _load_folder(folder: Path, env: Any) -> Any:
    """The SB3 model folder ``folder`` (any :func:`baselines.rl.train` output, e.g. a sweep trial) for ``env``:
    an SB3Policy, or a ResidualPolicy over the base its metadata names."""
    from baselines.rl import ResidualPolicy, SB3Policy
    from baselines.rl.folder import read_metadata

    _, meta = read_metadata(folder)
    return ResidualPolicy.load(folder, env) if meta.get("residual") else SB3Policy.load(folder, env)


def policy_factory(name: str) -> Callable[[Any], Any]:
    """The factory of policy ``name``: a name of :func:`available_policies`, or the path of a trained model
    folder (one with ``metadata.json``, e.g. ``logs/sweep/<family folder>/<env id>/<trial>``). An unknown name
    raises ``KeyError`` listing the available ones."""
    avail = available_policies()
    if name not in avail:
        folder = Path(name)
        if (folder / "metadata.json").is_file():
            return partial(_load_folder, folder)
        raise KeyError(f"unknown policy {name!r} (and not a model folder with metadata.json); "
                       f"available: {', '.join(sorted(avail))}")
    return avail[name].factory
