"""Robot specifications (one module per robot) and the models built from them.

``ROBOTS`` maps a robot id to its spec builder ``f(payload_kg=0.0) -> RobotSpec``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from fuzzy_envs.robots.direct_drive2 import direct_drive2_spec
from fuzzy_envs.robots.dynamics import RigidBodyModel, TwoLinkPlanarModel, rpy_matrix, two_link_parameters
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


def closed_form_applies(spec: RobotSpec) -> tuple[bool, str]:
    """Whether the 2R closed form (:class:`TwoLinkPlanarModel`) is exact for ``spec``, and if not, why.

    The closed form assumes: two joints rotating about their local z axes; joint 2 at (l1, 0, 0) of
    link 1 with no rotation of its origin; both centres of mass on their link's x axis (any offset
    along z is allowed: it does not enter planar dynamics); and gravity either along the joint axis
    (a horizontal arm) or in the plane of motion along link 1's x axis at q = 0 (the sin form, link
    hanging down at q = 0). Anything else gets the RNEA.
    """
    if spec.n_dof != 2:
        return False, f"{spec.n_dof} joints"
    j1, j2 = spec.joints
    if not all(j.axis == (0.0, 0.0, 1.0) for j in spec.joints):
        return False, "a joint axis is not the local z axis"
    if j2.origin_rpy != (0.0, 0.0, 0.0) or j2.origin_xyz[1] != 0.0 or j2.origin_xyz[2] != 0.0:
        return False, f"joint 2's origin {j2.origin_xyz} / rpy {j2.origin_rpy} is not on link 1's x axis"
    if any(link.inertial.com[1] != 0.0 for link in spec.links):
        return False, "a centre of mass is off its link's x axis"
    axis = rpy_matrix(j1.origin_rpy) @ np.array([0.0, 0.0, 1.0])
    g = np.asarray(spec.gravity, float)
    g_plane = g - (g @ axis) * axis
    scale = float(np.linalg.norm(g))
    if float(np.linalg.norm(g_plane)) > 1e-12 * max(scale, 1.0):
        x0 = rpy_matrix(j1.origin_rpy) @ np.array([1.0, 0.0, 0.0])
        if float(np.linalg.norm(np.cross(x0, g_plane))) > 1e-9 * scale or float(x0 @ g_plane) <= 0.0:
            return False, "gravity in the plane of motion is not along link 1's x axis at q = 0"
    return True, ""


def analytic_model(spec: RobotSpec, include_friction: bool = True) -> RigidBodyModel | TwoLinkPlanarModel:
    """The analytic model of ``spec``: the closed form for the 2R arms it is exact for
    (:func:`closed_form_applies`), the RNEA otherwise."""
    if closed_form_applies(spec)[0]:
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
    "closed_form_applies",
]
