"""``planar2`` — the 2-DOF horizontal geared arm of seed 002 (Assiut University Mechatronics lab).

Numbers from SPEC.md §1: m = (0.471, 0.096) kg, l_c = (0.154, 0.1025) m, I = (0.00093, 0.00033)
kg·m², l = 2·l_c = (0.308, 0.205) m; payload 0.205 kg at the tip of link 2. The arm moves in a
horizontal plane, so gravity produces no joint torque.

Actuators (not in the seed beyond "24 V, 2 rpm, 1.5 N·m", and "2 rpm" is very likely an OCR error):
brushed DC gear-motors driven in voltage, saturated at ±10 V (the seed's hardware range). Chosen::

    gear ratio N = 30, efficiency η = 0.7, k_t = k_e = 0.3 N·m/A (V·s/rad), R = 12.6 Ω
    → 0.5 N·m/V at the joint (5 N·m stall at 10 V) and N·k_e = 9 V·s/rad back-EMF,
      no-load output speed 24 V / 9 V·s/rad ≈ 2.7 rad/s (25 rpm — the seed's "2 rpm" with a lost digit?)

Why: with the seed's PD gains (K_p = 40, 30 V/rad; K_d = 0.01, 0.005 V·s/rad) the derivative gain
is negligible, and the loop is damped by back-EMF; the ramp-tracking error is then N·k_e·q̇_d/K_p,
≈ 0.027 rad (joint 1) and 0.036 rad (joint 2) at the seed's 0.12 rad/s — the seed's measured
0.028 / 0.044 rad maxima. Rotor inertia J_m = 2·10⁻⁶ kg·m² reflected as N²J_m = 0.0018 kg·m² is
lumped into each link's moment of inertia (an approximation: it slightly over-counts the coupling
of motor 2's rotor into M11 and M12), which also keeps the explicit integration of the strong
back-EMF damping stable at a 0.5 ms physics step. Gear friction: 0.01 N·m·s/rad viscous and
0.05 N·m Coulomb per joint (regularised over 0.02 rad/s).
"""

from __future__ import annotations

from fuzzy_envs.robots.planar import two_link_spec
from fuzzy_envs.robots.spec import DCMotorActuator, Friction, RobotSpec

GEAR_RATIO = 30.0
ROTOR_INERTIA = 2e-6  # kg·m², motor side
REFLECTED_INERTIA = GEAR_RATIO**2 * ROTOR_INERTIA
PAYLOAD_KG = 0.205

MOTOR = DCMotorActuator(
    gear_ratio=GEAR_RATIO,
    torque_constant=0.3,
    back_emf_constant=0.3,
    resistance=12.6,
    voltage_limit=10.0,
    efficiency=0.7,
)
GEAR_FRICTION = Friction(viscous=0.01, coulomb=0.05, smoothing_velocity=0.02)


def planar2_spec(payload_kg: float = 0.0) -> RobotSpec:
    """The seed-002 arm, optionally carrying ``payload_kg`` [kg] at the tip of link 2."""
    spec = two_link_spec(
        "planar2",
        lengths=(0.308, 0.205),
        masses=(0.471, 0.096),
        com=(0.154, 0.1025),
        inertia_zz=(0.00093 + REFLECTED_INERTIA, 0.00033 + REFLECTED_INERTIA),
        frictions=(GEAR_FRICTION, GEAR_FRICTION),
        actuators=(MOTOR, MOTOR),
        vertical=False,
        joint_range=(-2.6, 2.6),
        velocity_limit=3.0,
        base_height=0.05,
        description="seed 002: 2-DOF horizontal arm with geared DC motors (voltage input, ±10 V)",
    )
    return spec.with_payload(payload_kg)
