"""Classical and learned comparison controllers; depends on ``fuzzy_envs`` only.

The RL pieces (``SB3Policy``, ``ResidualAction``, ``ResidualPolicy``) are imported lazily so that
``import baselines`` does not pull in stable-baselines3 and torch.
"""

from __future__ import annotations

import importlib
from typing import Any

from baselines.joint_control import PD, ComputedTorque, PDGravity

_LAZY = {
    "SB3Policy": "baselines.rl.policy",
    "ResidualAction": "baselines.rl.residual",
    "ResidualPolicy": "baselines.rl.residual",
    "PseudoInverseIK": "baselines.ik",
    "DampedLeastSquaresIK": "baselines.ik",
}

__all__ = ["PD", "ComputedTorque", "PDGravity", *sorted(_LAZY)]


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module 'baselines' has no attribute {name!r}; available: {__all__}")
    return getattr(importlib.import_module(_LAZY[name]), name)
