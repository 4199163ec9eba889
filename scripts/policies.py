"""Name → policy factory for the command-line scripts (picks up each fuzzy method once it exists).

A factory takes an env and returns a :class:`~fuzzy_envs.policy.Policy` with the paper's preset
for that env. ``ENVS_FOR`` says on which env ids a policy is meaningful (a voltage PD preset is
not, say, a 7-DOF IK method).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any

KINEMATIC = tuple(f"{arm}{task}-v0" for task in ("Reach", "PathTrack") for arm in ("Planar2", "Planar4", "Arm7"))

#: name → (module, class, env ids it applies to or None for every joint-tracking env)
CANDIDATES: dict[str, tuple[str, str, tuple[str, ...] | None]] = {
    "PD": ("baselines", "PD", None),
    "PD+g": ("baselines", "PDGravity", None),
    "CTC": ("baselines", "ComputedTorque", None),
    "LyapunovFuzzyPD": ("agents", "LyapunovFuzzyPD", ("Planar2Track-v0",)),
    "AdaptiveFuzzyCTC": ("agents", "AdaptiveFuzzyCTC", ("DirectDrive2Track-v0",)),
    "SelfOrganizingFuzzy": ("agents", "SelfOrganizingFuzzy", ("ScaraTrack-v0",)),
    "FixedRuleFuzzy": ("agents", "FixedRuleFuzzy", ("ScaraTrack-v0",)),
    "FuzzyModelBased": ("agents", "FuzzyModelBasedController", ("WireDiggerTrack-v0", "WireDiggerDig-v0")),
    "FIKM": ("agents", "FuzzyInverseKinematics", KINEMATIC),
    "PseudoInverseIK": ("baselines.ik", "PseudoInverseIK", KINEMATIC),
    "DampedLeastSquaresIK": ("baselines.ik", "DampedLeastSquaresIK", KINEMATIC),
}


def available_policies() -> dict[str, tuple[Callable[[Any], Any], tuple[str, ...] | None]]:
    """The policies whose code is present: name → (factory env → Policy, env ids or None)."""
    out = {}
    for name, (module, cls, envs) in CANDIDATES.items():
        try:
            klass = getattr(importlib.import_module(module), cls)
        except (ImportError, AttributeError):
            continue
        out[name] = (klass.from_env, envs)
    return out


def policy_factory(name: str) -> Callable[[Any], Any]:
    """The factory of policy ``name``; an unknown name raises listing the available ones."""
    avail = available_policies()
    if name not in avail:
        raise SystemExit(f"unknown policy {name!r}; available: {', '.join(sorted(avail))}")
    return avail[name][0]
