"""Classical and learned comparison controllers; depends on ``fuzzy_envs`` only."""

from __future__ import annotations

from baselines.joint_control import PD, ComputedTorque, PDGravity

__all__ = ["PD", "ComputedTorque", "PDGravity"]
