"""URDF generation from a :class:`RobotSpec` (the PyBullet plant is always built from the spec).

Links carry visual boxes only: no collision shapes, because none of the tasks involves contact
between links (tool–soil interaction is an explicit force model), and collision detection would
only cost time. Joint damping and friction in the URDF are zero: friction is applied as explicit
torques from the spec by the simulation, so plant and analytic model share one friction law.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

from fuzzy_envs.io import write_text_atomic
from fuzzy_envs.robots.spec import LinkSpec, RobotSpec


def _fmt(values: tuple[float, ...] | list[float]) -> str:
    return " ".join(repr(float(v)) for v in values)


def _link_xml(link: LinkSpec) -> str:
    inertial = link.inertial
    ixx, iyy, izz, ixy, ixz, iyz = inertial.inertia
    half = link.visual_start + link.visual_length / 2.0
    w = link.visual_width
    return f"""  <link name="{link.name}">
    <inertial>
      <origin xyz="{_fmt(inertial.com)}" rpy="0 0 0"/>
      <mass value="{inertial.mass!r}"/>
      <inertia ixx="{ixx!r}" iyy="{iyy!r}" izz="{izz!r}" ixy="{ixy!r}" ixz="{ixz!r}" iyz="{iyz!r}"/>
    </inertial>
    <visual>
      <origin xyz="{half!r} 0 0" rpy="0 0 0"/>
      <geometry><box size="{link.visual_length!r} {w!r} {w!r}"/></geometry>
      <material name="{link.name}_mat"><color rgba="{_fmt(link.rgba)}"/></material>
    </visual>
  </link>
"""


def robot_urdf(spec: RobotSpec) -> str:
    """The URDF text of ``spec`` (base link ``base`` + one link per joint)."""
    parts = [f'<?xml version="1.0"?>\n<robot name="{spec.name}">\n']
    # The base needs an inertial block or PyBullet invents one; it is fixed, so its value is moot.
    parts.append(
        """  <link name="base">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.0"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><cylinder radius="0.04" length="0.04"/></geometry>
      <material name="base_mat"><color rgba="0.2 0.2 0.2 1"/></material></visual>
  </link>
"""
    )
    parent = "base"
    for joint, link in zip(spec.joints, spec.links):
        parts.append(_link_xml(link))
        parts.append(
            f"""  <joint name="{joint.name}" type="revolute">
    <parent link="{parent}"/>
    <child link="{link.name}"/>
    <origin xyz="{_fmt(joint.origin_xyz)}" rpy="{_fmt(joint.origin_rpy)}"/>
    <axis xyz="{_fmt(joint.axis)}"/>
    <limit lower="{joint.lower!r}" upper="{joint.upper!r}" effort="1e6" velocity="{joint.velocity_limit!r}"/>
    <dynamics damping="0" friction="0"/>
  </joint>
"""
        )
        parent = link.name
    parts.append("</robot>\n")
    return "".join(parts)


def urdf_cache_dir() -> Path:
    """Folder for generated URDF files (``$FUZZY_ENVS_CACHE`` or the system temp folder)."""
    root = os.environ.get("FUZZY_ENVS_CACHE")
    base = Path(root) if root else Path(tempfile.gettempdir()) / "fuzzy_envs_urdf"
    base.mkdir(parents=True, exist_ok=True)
    return base


def write_urdf(spec: RobotSpec) -> Path:
    """Write the URDF of ``spec`` to the cache (content-addressed, atomic) and return its path.

    Identical specs share one file; a write goes through a temporary file and a rename so a
    concurrent reader never sees a half-written URDF.
    """
    text = robot_urdf(spec)
    digest = hashlib.sha256(text.encode()).hexdigest()[:20]
    path = urdf_cache_dir() / f"{spec.name}_{digest}.urdf"
    if not path.exists():
        write_text_atomic(path, text)
    return path
