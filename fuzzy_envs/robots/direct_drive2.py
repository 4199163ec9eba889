"""``direct_drive2`` — the 2-DOF vertical direct-drive arm of seed 004 (CICESE, Llama et al.).

The seed gives the lumped model (SI units, angles from the downward vertical)::

    M(q) = [[2.351 + 0.168 c2, 0.102 + 0.084 c2], [0.102 + 0.084 c2, 0.102]]
    g(q) = 9.81 · [3.921 s1 + 0.186 s12, 0.186 s12]
    f(q̇) = [2.288 q̇1 + 8.049 sgn q̇1, 0.186 q̇2 + 1.734 sgn q̇2]

Link parameters reproducing these values exactly: l1 = 0.084/0.186 m; m2 = 3.880 kg and
m1 = 23.902 kg (the published CICESE arm's masses, Kelly et al. 2005); l_c2 = 0.186/m2,
I2 = 0.102 − m2 l_c2², l_c1 = (3.921 − m2 l1)/m1, I1 = 2.351 − I2 − m1 l_c1² − m2 (l1² + l_c2²).
Direct-drive motors take torque: |τ1| ≤ 150 N·m, |τ2| ≤ 15 N·m. The sign function of the seed's
friction is regularised as tanh(q̇/0.02 rad/s) (see :class:`~fuzzy_envs.robots.spec.Friction`).
"""

from __future__ import annotations

from fuzzy_envs.robots.planar import two_link_spec
from fuzzy_envs.robots.spec import Friction, RobotSpec, TorqueActuator

G0 = 9.81
L1 = 0.084 / 0.186
M1, M2 = 23.902, 3.880
LC2 = 0.186 / M2
I2 = 0.102 - M2 * LC2**2
LC1 = (3.921 - M2 * L1) / M1
I1 = 2.351 - I2 - M1 * LC1**2 - M2 * (L1**2 + LC2**2)
L2 = 0.45  # link 2 length to the tool point [m] (Kelly et al.); does not enter the dynamics

PAPER_FRICTION = (
    Friction(viscous=2.288, coulomb=8.049, smoothing_velocity=0.02),
    Friction(viscous=0.186, coulomb=1.734, smoothing_velocity=0.02),
)
TORQUE_LIMITS = (150.0, 15.0)


def direct_drive2_spec(payload_kg: float = 0.0) -> RobotSpec:
    """The seed-004 arm, optionally carrying ``payload_kg`` [kg] at the tool point of link 2."""
    spec = two_link_spec(
        "direct_drive2",
        lengths=(L1, L2),
        masses=(M1, M2),
        com=(LC1, LC2),
        inertia_zz=(I1, I2),
        frictions=PAPER_FRICTION,
        actuators=(TorqueActuator(TORQUE_LIMITS[0]), TorqueActuator(TORQUE_LIMITS[1])),
        vertical=True,
        joint_range=(-3.0, 3.0),
        velocity_limit=6.0,
        base_height=1.0,
        description="seed 004: 2-DOF vertical direct-drive arm (torque input, 150/15 N·m)",
    )
    return spec.with_payload(payload_kg)
