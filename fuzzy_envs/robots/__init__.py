"""Robot specifications (one module per robot) and the models built from them.

``ROBOTS`` maps a robot id to its spec builder ``f(payload_kg=0.0) -> RobotSpec``.
"""

from __future__ import annotations

from collections.abc import Callable

from fuzzy_envs.robots.direct_drive2 import direct_drive2_spec
from fuzzy_envs.robots.dynamics import RigidBodyModel, TwoLinkPlanarModel, two_link_parameters
from fuzzy_envs.robots.planar2 import planar2_spec
from fuzzy_envs.robots.scara import scara_spec
from fuzzy_envs.robots.spec import (
    DCMotorActuator,
    Friction,
    Inertial,
    JointSpec,
    LinkSpec,
    RobotSpec,
    TorqueActuator,
)

ROBOTS: dict[str, Callable[..., RobotSpec]] = {
    "planar2": planar2_spec,
    "direct_drive2": direct_drive2_spec,
    "scara": scara_spec,
}


def analytic_model(spec: RobotSpec, include_friction: bool = True) -> RigidBodyModel | TwoLinkPlanarModel:
    """The analytic model of ``spec``: the closed form for 2R parallel-axis arms, RNEA otherwise."""
    if spec.n_dof == 2 and all(j.axis == (0.0, 0.0, 1.0) for j in spec.joints):
        frictions = tuple(j.friction for j in spec.joints) if include_friction else None
        return TwoLinkPlanarModel(two_link_parameters(spec), frictions)
    return RigidBodyModel(spec, include_friction=include_friction)


__all__ = [
    "ROBOTS",
    "DCMotorActuator",
    "Friction",
    "Inertial",
    "JointSpec",
    "LinkSpec",
    "RigidBodyModel",
    "RobotSpec",
    "TorqueActuator",
    "TwoLinkPlanarModel",
    "analytic_model",
]
