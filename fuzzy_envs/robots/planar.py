"""Builder shared by the 2R arms with parallel joint axes (planar2, direct_drive2, scara)."""

from __future__ import annotations

import math

from fuzzy_envs.robots.spec import (
    Actuator,
    Friction,
    Inertial,
    JointSpec,
    LinkSpec,
    RobotSpec,
    planar_inertia,
)

#: URDF rpy of the first joint for a *vertical* arm: rotating the joint frame by +90° about y maps
#: the link's x axis to world −z, so q = 0 is the arm hanging down and the joint axes are world +x.
VERTICAL_RPY = (0.0, math.pi / 2.0, 0.0)
HORIZONTAL_RPY = (0.0, 0.0, 0.0)


def two_link_spec(
    name: str,
    *,
    lengths: tuple[float, float],
    masses: tuple[float, float],
    com: tuple[float, float],
    inertia_zz: tuple[float, float],
    frictions: tuple[Friction, Friction],
    actuators: tuple[Actuator, Actuator],
    vertical: bool,
    joint_range: tuple[float, float] = (-math.pi, math.pi),
    velocity_limit: float = 10.0,
    base_height: float = 0.0,
    description: str = "",
) -> RobotSpec:
    """A 2R arm: joint axes z (link frames), link 2 at (l1, 0, 0) of link 1, COMs on the x axes,
    tool point at (l2, 0, 0) of link 2. ``inertia_zz`` [kg·m²] are the moments about the axes
    through the COMs parallel to the joint axes (the only ones that matter for planar motion)."""
    l1, l2 = lengths
    joints = (
        JointSpec(
            "joint1",
            (0.0, 0.0, base_height),
            VERTICAL_RPY if vertical else HORIZONTAL_RPY,
            (0.0, 0.0, 1.0),
            *joint_range,
            velocity_limit,
            frictions[0],
            actuators[0],
        ),
        JointSpec(
            "joint2", (l1, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), *joint_range, velocity_limit,
            frictions[1], actuators[1],
        ),
    )
    links = tuple(
        LinkSpec(
            f"link{i + 1}",
            Inertial(masses[i], (com[i], 0.0, 0.0), planar_inertia(inertia_zz[i])),
            visual_length=lengths[i],
            visual_width=0.03 if max(lengths) < 0.5 else 0.06,
            rgba=((0.8, 0.4, 0.1, 1.0), (0.2, 0.5, 0.8, 1.0))[i],
        )
        for i in range(2)
    )
    return RobotSpec(
        name=name,
        joints=joints,
        links=links,
        tool_offset=(l2, 0.0, 0.0),
        gravity=(0.0, 0.0, -9.81),
        description=description,
    )
