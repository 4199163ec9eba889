"""Deprecated alias of :mod:`baselines.rl.residual` (README names ``baselines.residual``).

Import from :mod:`baselines.rl` (``ResidualAction``, ``ResidualPolicy``) or :mod:`baselines.rl.residual`;
``import baselines.residual`` still works and warns (``DeprecationWarning``).
"""

from __future__ import annotations

import warnings

from baselines.rl.residual import (
    DEFAULT_FRACTION,
    BaseLike,
    ResidualAction,
    ResidualPolicy,
    policy_name,
    resolve_base,
)

__all__ = ["DEFAULT_FRACTION", "BaseLike", "ResidualAction", "ResidualPolicy", "policy_name", "resolve_base"]

warnings.warn(
    "baselines.residual is deprecated; import from baselines.rl (ResidualAction, ResidualPolicy) "
    "or baselines.rl.residual",
    DeprecationWarning,
    stacklevel=2,
)
