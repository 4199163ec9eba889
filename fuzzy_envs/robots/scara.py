"""``scara`` — the SCARA arm of seed 003, joints 1–2 dynamic (joints 3–4 held).

The seed gives no numbers; this is a realistic industrial SCARA of the 4–5 kg payload class
(proportions of e.g. an Epson G6-65 / Yamaha YK600), documented here:

* arm lengths l1 = 0.35 m, l2 = 0.30 m (0.65 m reach);
* link 1: 9.0 kg (structure + elbow motor), COM at 0.20 m, I_zz,c = 0.12 kg·m²;
* link 2: 6.0 kg (structure + the held quill/wrist of joints 3–4), COM at 0.20 m, I_zz,c = 0.05 kg·m²;
* reflected rotor inertia of the harmonic drives lumped into the links: joint 1 N = 80,
  J_m = 1.2·10⁻⁵ kg·m² → 0.077 kg·m²; joint 2 N = 50, J_m = 6·10⁻⁶ kg·m² → 0.015 kg·m²;
* actuators in torque mode (current-controlled servo amplifiers): |τ1| ≤ 150 N·m, |τ2| ≤ 60 N·m;
* joint friction (harmonic drives): viscous 1.5 / 0.8 N·m·s/rad, Coulomb 4.0 / 2.0 N·m;
* payload 0–4 kg as a point mass at the tool point (end of link 2).

Joints 1–2 rotate about vertical axes, so gravity produces no torque on them.
"""

from __future__ import annotations

from fuzzy_envs.robots.planar import two_link_spec
from fuzzy_envs.robots.spec import Friction, RobotSpec, TorqueActuator

TORQUE_LIMITS = (150.0, 60.0)
REFLECTED = (80.0**2 * 1.2e-5, 50.0**2 * 6e-6)
MAX_PAYLOAD_KG = 4.0


def scara_spec(payload_kg: float = 0.0) -> RobotSpec:
    """The SCARA arm, optionally carrying ``payload_kg`` [kg] at the tool point."""
    spec = two_link_spec(
        "scara",
        lengths=(0.35, 0.30),
        masses=(9.0, 6.0),
        com=(0.20, 0.20),
        inertia_zz=(0.12 + REFLECTED[0], 0.05 + REFLECTED[1]),
        frictions=(
            Friction(viscous=1.5, coulomb=4.0, smoothing_velocity=0.02),
            Friction(viscous=0.8, coulomb=2.0, smoothing_velocity=0.02),
        ),
        actuators=(TorqueActuator(TORQUE_LIMITS[0]), TorqueActuator(TORQUE_LIMITS[1])),
        vertical=False,
        joint_range=(-2.5, 2.5),
        velocity_limit=6.0,
        base_height=0.4,
        description="seed 003: SCARA joints 1-2 (torque input, 150/60 N·m), payload 0-4 kg",
    )
    return spec.with_payload(payload_kg)
