"""The papers' fuzzy methods, each a :class:`fuzzy_envs.policy.Policy` or ``DynamicsModel``.

One package per method, its docstring laying out the method and its ``controller`` module holding
the policy — a :class:`fuzzy_envs.controller.Controller`, which owns ``predict`` (checks, batches,
``episode_start``, clipping) so that each controller writes only its control law:
:mod:`agents.lyapunov_pd` (seed 002), :mod:`agents.adaptive_ctc` (004), :mod:`agents.sofc` (003),
:mod:`agents.fikm` (000), :mod:`agents.fuzzy_id` (001: the identified model and its controller).
Every fuzzy method takes its membership functions and rule evaluation from :mod:`agents.fuzzy`.

Imports are lazy so that ``import agents`` stays cheap and one method's optional
dependencies never break another's.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "LyapunovFuzzyPD": "agents.lyapunov_pd",  # seed 002
    "AdaptiveFuzzyCTC": "agents.adaptive_ctc",  # seed 004
    "SelfOrganizingFuzzy": "agents.sofc",  # seed 003
    "FixedRuleFuzzy": "agents.sofc",  # seed 003 comparison
    "FuzzyInverseKinematics": "agents.fikm",  # seed 000
    "FuzzyInverseDynamics": "agents.fuzzy_id",  # seed 001
    "FuzzyModelBasedController": "agents.fuzzy_id",  # seed 001's controller
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module 'agents' has no attribute {name!r}; available: {__all__}")
    return getattr(importlib.import_module(_EXPORTS[name]), name)
