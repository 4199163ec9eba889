"""The stepped plant (actuator model, back-EMF, friction, substeps in PyBullet) against an
independent integration of the analytic model's ODE: catches sign or unit errors in env.step."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import fuzzy_envs  # noqa: F401
from fuzzy_envs.robots import analytic_model


@pytest.mark.parametrize(
    ("env_id", "u", "horizon", "tol"),
    [
        ("Planar2Track-v0", [3.0, -2.0], 0.2, 1e-3),  # volts through the DC-motor model
        ("DirectDrive2Track-v0", [60.0, 8.0], 0.5, 5e-3),  # torques against gravity and friction
        ("ScaraTrack-v0", [20.0, -6.0], 0.3, 5e-3),  # stays clear of the ±2.5 rad stops
    ],
)
def test_env_step_matches_analytic_ode(env_id: str, u: list[float], horizon: float, tol: float) -> None:
    env = gym.make(env_id, realism="ideal", initial_error=0.0, trajectory="sinusoid" if "Scara" in env_id else None)
    base = env.unwrapped
    obs, _ = env.reset(seed=0)
    q0 = obs[base.obs_layout["q"]].astype(float)
    spec = base.plant_spec
    model = analytic_model(spec)
    gain = np.array([j.actuator.input_gain for j in spec.joints])
    emf = np.array([j.actuator.velocity_damping for j in spec.joints])
    u = np.asarray(u)

    def rhs(_t: float, x: np.ndarray) -> np.ndarray:
        q, qd = x[:2], x[2:]
        tau = gain * u - emf * qd
        return np.concatenate([qd, model.forward_dynamics(q, qd, tau)])

    steps = round(horizon / base.control_dt)
    for _ in range(steps):
        obs, *_ = env.step(np.asarray(u, np.float32))
    sol = solve_ivp(rhs, (0.0, steps * base.control_dt), np.concatenate([q0, np.zeros(2)]), rtol=1e-9, atol=1e-12)
    q_sim = obs[base.obs_layout["q"]].astype(float)
    moved = np.abs(sol.y[:2, -1] - q0)
    assert np.all(moved > 10 * tol), "the input must move the arm well beyond the tolerance"
    np.testing.assert_allclose(q_sim, sol.y[:2, -1], atol=tol)
    env.close()
