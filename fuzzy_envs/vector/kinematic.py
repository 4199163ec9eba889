"""``KinematicVectorEnv``: N seed-000 arms (Planar2/Planar4/Arm7 Reach and PathTrack) stepped as arrays.

``gym.make_vec("Arm7Reach-v0", num_envs=N, vectorization_mode="vector_entry_point", **kwargs)`` builds it with
the single env's keyword arguments (:class:`~fuzzy_envs.envs.kinematic.KinematicArmEnv`, also
``goal_conditioned=True``: a ``Dict`` observation and :meth:`KinematicVectorEnv.compute_reward`). Env i is the
PyBullet env reset with seed s + i: same observation layout, action bounds (joint increments), servo, reward
and terms, info, time limit, and the random targets / random lines drawn from env i's generator as the single
env draws them. Seeding, reset masks and autoreset: :mod:`fuzzy_envs.vector.base`; reset options also take
``target`` (reach).

**Plant.** The single env's joint servo — every physics step τ = M(q_k)[K_p(q_d − q) + K_d(q̇_d − q̇)] + c(q, q̇)
with M(q_k) once per control step and the same saturation — on the PyBullet multibody, here
:class:`~fuzzy_envs.vector.chain.SerialChainBatch` (Jacobian-form M, RNEA bias) integrated as PyBullet
integrates it (semi-implicit Euler, ±100 rad/s clamp, joint-limit rows; :mod:`fuzzy_envs.vector.dynamics`).
``servo="kinematic"`` sets q ← q_c as the single env does.

On the 4R and 7-DOF arms that loop runs compiled (:mod:`fuzzy_envs.vector.servo_jit`; ``compiled_servo=False``
keeps the numpy arrays).

**Differences from the PyBullet env** (measured by ``tests/test_vector_kinematic.py``):

* joint angles agree to round-off (≤ 2e-13 rad over the tested episodes — 1.5e-13 on the numpy servo, 1.8e-13 on
  the compiled one, Arm7's, ~1e-14 on the 4R arm —; ≤ 1e-9 rad asserted): the mass matrix
  and bias come from the spec instead of Featherstone's recursion. Where joints rest on their limits round-off
  can decide whether a limit row exists in a step (a row exists only at or past the limit) and the runs then
  separate: in a 13 s run of large random increments that keeps Arm7's joints on their limits the largest
  |Δq| was 2.4e-7 rad (3 s of such contact: below 1e-9 rad, tested);
* the tool position: PyBullet reports a link's world frame (``getLinkState``) in single precision — its
  position is off by up to ~6e-8 m while the COM frame it reports agrees with ours to 1e-16 — so the PyBullet
  env's ``ee_pos`` carries that error and this env's (double precision FK of the same URDF frames) does not:
  ``ee_pos``, ``error``, ``cartesian_error`` and the reward differ by ≲ 1e-7 m;
* ``render_mode`` must be ``None``; a non-finite state (never reached by the stiff, torque-limited servo)
  terminates with the single env's observation (start angles, the failed tool position) and reward −1000.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from fuzzy_envs import registration
from fuzzy_envs.envs.kinematic import KinematicArmEnv
from fuzzy_envs.tasks.cartesian import line_path
from fuzzy_envs.vector.base import BatchedArmEnv, masked_info, scatter_info
from fuzzy_envs.vector.chain import SerialChainBatch, batched_chain
from fuzzy_envs.vector.dynamics import clamp_velocity, joint_limit_impulses

Array = NDArray[np.float64]
FAILURE_REWARD = -1e3


class KinematicVectorEnv(BatchedArmEnv):
    """N copies of a seed-000 Reach/PathTrack id as one ``gymnasium.vector.VectorEnv`` (module docstring).

    Args:
        env_id: a ``*Reach-v0`` or ``*PathTrack-v0`` id.
        num_envs: N ≥ 1.
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (default) or ``AutoresetMode.SAME_STEP``.
        compiled_servo: run the 4R / 7-DOF servo as one compiled loop (:mod:`fuzzy_envs.vector.servo_jit`,
            numba; 5–7× the numpy model's env steps/s at N = 256, 2.4–3.7× at 1024, ``scripts/bench_vector.py``)
            instead of the numpy arrays of
            :class:`~fuzzy_envs.vector.chain.SerialChainBatch`. The two agree to round-off, not bit for bit. The 2R
            arms always use the numpy closed form.
        **kwargs: the single env's keyword arguments, checked by it.
    """

    reset_option_names = ("target",)

    def __init__(
        self, env_id: str, num_envs: int = 1, autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        compiled_servo: bool = True, **kwargs: Any,
    ) -> None:  # fmt: skip
        if env_id not in registration.KINEMATIC_IDS:
            raise ValueError(f"KinematicVectorEnv covers {sorted(registration.KINEMATIC_IDS)}, not {env_id!r}")
        self._init_batch(num_envs, autoreset_mode, render_fps=50)
        if kwargs.get("render_mode") is not None:
            raise ValueError("the batched env has no camera: render_mode must be None (use gym.make for images)")
        template = registration.make(env_id, **kwargs).unwrapped
        assert isinstance(template, KinematicArmEnv)
        template.close()  # its validated configuration is used, never its PyBullet client
        self.template, self.env_id = template, env_id
        n_envs, t = self.num_envs, template
        self.robot_name, self.task, self.servo, self.n_dof, self.task_dim = (
            t.robot_name, t.task, t.servo, t.n_dof, t.task_dim
        )
        self.control_dt, self.physics_dt, self.n_substeps = t.control_dt, t.physics_dt, t.n_substeps
        self.max_episode_steps, self.duration, self.motion_end_time = t.max_episode_steps, t.duration, t.motion_end_time
        self.obs_layout, self.goal_conditioned = dict(t.obs_layout), t.goal_conditioned
        self.max_increment, self.action_cost, self.base_spec = t.max_increment, t.action_cost, t.base_spec
        self.dh_table, self.q_start = t.dh_table, t.q_start.copy()
        self.single_observation_space, self.single_action_space = t.observation_space, t.action_space
        self.observation_space = batch_space(t.observation_space, n_envs)
        self.action_space = batch_space(t.action_space, n_envs)
        n, m = self.n_dof, self.task_dim

        self._chain = batched_chain(t.base_spec)
        self._q_lo, self._q_hi = np.asarray(t.dh_table.q_min, float), np.asarray(t.dh_table.q_max, float)
        self._lower = np.array([j.lower for j in t.base_spec.joints])
        self._upper = np.array([j.upper for j in t.base_spec.joints])
        self._tau_max = np.asarray(t.base_spec.input_limits, float)
        w = t.servo_bandwidth
        self._kp, self._kd = w * w, 2.0 * w
        self._servo: Any = None  # the compiled servo of the 4R / 7-DOF chains (the 2R closed form stays numpy)
        if compiled_servo and isinstance(self._chain, SerialChainBatch) and self.servo != "kinematic":
            from fuzzy_envs.vector.servo_jit import CompiledServo  # numba compiles on first use

            self._servo = CompiledServo(self._chain, self._kp, self._kd, self._tau_max, self._lower, self._upper)

        # task: per-env targets (reach) or lines (random_line), else one shared path
        self.random_target, self.random_path = t.random_target, t.random_path
        self.target = np.tile(t.default_target, (n_envs, 1))
        self.path = t.path
        if self.random_path:
            assert t.path is not None
            self._line_start = np.asarray(t.path.start, float)
            self._line_u = np.zeros((n_envs, m))
            self._line_speed = np.zeros(n_envs)
            self._lines: list[Any] = [t.path] * n_envs

        self._q = np.tile(self.q_start, (n_envs, 1))
        self._qd = np.zeros((n_envs, n))
        self._t = np.zeros(n_envs)
        self._k = np.zeros(n_envs, dtype=np.intp)
        self._x = np.zeros((n_envs, m))
        width = n + n + m if self.goal_conditioned else 2 * n + 3 * m
        self._obs = np.zeros((n_envs, width), dtype=np.float32)
        self._goal = np.zeros((n_envs, m), dtype=np.float32)

    # --- the task ----------------------------------------------------------------------------------------------
    def reference(self, t: Array, idx: NDArray[np.intp] | slice = slice(None)) -> tuple[Array, Array]:
        """x_d(t) and ẋ_d(t) (k, m) [m, m/s] of the envs ``idx`` at their times ``t`` (k,) [s]."""
        if self.path is None:
            x = self.target[idx]
            return x, np.zeros_like(x)
        if not self.random_path:
            return self.path(t)
        # the single env's PolylinePath of two points, evaluated for every env's line at once
        dur = self.path.duration
        speed = self._line_speed[idx]
        s = speed * np.clip(t, 0.0, dur)
        u = self._line_u[idx]
        moving = ((t >= 0.0) & (t < dur)).astype(float)
        return self._line_start + u * (s - 0.0)[:, None], u * (speed * moving)[:, None]

    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any) -> Any:
        """The goal-conditioned single env's ``compute_reward`` (HER relabelling), batched."""
        return self.template.compute_reward(achieved_goal, desired_goal, info)  # type: ignore[attr-defined]

    def nominal_model(self, include_payload: bool = False, include_friction: bool = True) -> Any:
        return self.template.nominal_model(include_payload=include_payload, include_friction=include_friction)

    # --- BatchedArmEnv hooks --------------------------------------------------------------------------------------
    def _check_options(self, options: dict[str, Any]) -> dict[str, Any]:
        if "target" in options:
            if self.task != "reach":
                raise ValueError("reset option 'target' applies to task='reach' only")
            options = {"target": self.template.check_target(options["target"])}
        return options

    def sample_reachable(self, i: int) -> Array:
        """The single env's ``sample_reachable`` on env ``i``'s generator."""
        self.template.np_random = self._rng(i)
        return self.template.sample_reachable()

    def _observations(self) -> Any:
        if self.goal_conditioned:
            return {"observation": self._obs.copy(), "achieved_goal": self._x.astype(np.float32),
                    "desired_goal": self._goal.copy()}  # fmt: skip
        return self._obs.copy()

    def _final_observation(self, i: int) -> Any:
        if self.goal_conditioned:
            return {"observation": self._obs[i].copy(), "achieved_goal": self._x[i].astype(np.float32),
                    "desired_goal": self._goal[i].copy()}  # fmt: skip
        return self._obs[i].copy()

    def _write_obs(self, idx: Any) -> None:
        """Observation rows of the envs ``idx`` from their state and time (reference at t + Δt)."""
        n, m = self.n_dof, self.task_dim
        x = self._chain.tool_position(self._q[idx])[:, :m]
        self._x[idx] = x
        ref, ref_vel = self.reference(self._t[idx] + self.control_dt, idx)
        obs = self._obs
        obs[idx, :n], obs[idx, n : 2 * n], obs[idx, 2 * n : 2 * n + m] = self._q[idx], self._qd[idx], x
        if self.goal_conditioned:
            self._goal[idx] = ref
        else:
            obs[idx, 2 * n + m : 2 * n + 2 * m], obs[idx, 2 * n + 2 * m :] = ref, ref_vel

    def _reset_envs(self, idx: NDArray[np.intp], options: dict[str, Any] | None) -> dict[str, Any]:
        options = options or {}
        for i in idx.tolist():  # draws only where the single env draws (its generator is created lazily too)
            if "target" in options:
                self.target[i] = options["target"]
            elif self.random_target:
                self.target[i] = self.sample_reachable(i)
            else:
                self.target[i] = self.template.default_target
            if self.random_path:
                line = line_path(self._line_start, self.sample_reachable(i), self.path.duration)  # type: ignore[union-attr]
                self._lines[i] = line
                self._line_speed[i] = line.speed
                pts = line._pts
                self._line_u[i] = (pts[1] - pts[0]) / (line._cum[1] - line._cum[0])
        self._q[idx], self._qd[idx], self._t[idx], self._k[idx] = self.q_start, 0.0, 0.0, 0
        self._write_obs(idx)
        ref, _ = self.reference(self._t[idx], idx)
        err = ref - self._x[idx]
        info = {"t": self._t[idx].copy(), "ee_pos": self._x[idx].copy(), "ee_ref": ref.copy(), "error": err,
                "cartesian_error": np.linalg.norm(err, axis=1)}  # fmt: skip
        return scatter_info(info, idx, self.num_envs)

    def _advance(
        self, actions: Any, stepping: NDArray[np.bool_] | None
    ) -> tuple[Array, NDArray[np.bool_], NDArray[np.bool_], dict[str, Any]]:
        n, n_envs = self.n_dof, self.num_envs
        u = self._actions(actions, n, f"joint increments in ±{self.max_increment} rad")
        bounded = np.clip(u, -self.max_increment, self.max_increment)
        q_cmd = np.clip(self._q + bounded, self._q_lo, self._q_hi)
        applied = q_cmd - self._q
        saturated = np.abs(applied - u) > 1e-9
        with np.errstate(all="ignore"):
            peak = self._drive(applied)
        self._t += self.control_dt
        self._k += 1
        finite = np.isfinite(self._q).all(axis=1) & np.isfinite(self._qd).all(axis=1)
        failed = ~finite if stepping is None else (~finite & stepping)
        with np.errstate(invalid="ignore"):
            self._write_obs(slice(None))
        if failed.any():  # the single env's _observe_failed: start angles, zero rates, the failed tool position
            self._q[failed], self._qd[failed] = self.q_start, 0.0
            self._obs[failed, :n], self._obs[failed, n : 2 * n] = self.q_start, 0.0
        ref, _ = self.reference(self._t)
        err = ref - self._x
        dist = np.linalg.norm(err, axis=1)
        cost = np.mean((applied / self.max_increment) ** 2, axis=1)
        terms = {"distance": -dist, "action": -self.action_cost * cost}
        info: dict[str, Any] = {
            "t": self._t.copy(), "q": self._q.copy(), "ee_pos": self._x.copy(), "ee_ref": ref, "error": err,
            "cartesian_error": dist, "is_success": dist < 1e-3, "action": u, "applied_action": applied,
            "saturated": saturated, "servo_torque": peak, "reward_terms": terms, "action_cost": cost,
        }  # fmt: skip
        reward = terms["distance"] + terms["action"]
        if self.goal_conditioned:  # as the single env: compute_reward's formula on the float32 goals
            achieved, desired = self._x.astype(np.float32).astype(float), self._goal.astype(float)
            reward = -np.linalg.norm(desired - achieved, axis=-1) - self.action_cost * cost
        info = masked_info(info, self._all)
        terminated = failed.copy()
        if failed.any():
            reward[failed] = FAILURE_REWARD
            reasons = np.full(n_envs, None, dtype=object)
            reasons[failed] = "non-finite joint state"
            info["failure"], info["_failure"] = reasons, failed.copy()
            for key in [k for k in info if not k.startswith("_")]:
                if key not in ("t", "failure", "applied_action", "saturated"):  # the single env's failure info
                    info[f"_{key}"] = ~failed
        truncated = self._k >= self.max_episode_steps
        return reward, terminated, truncated, info

    def _drive(self, applied: Array) -> Array:
        """Move every arm by ``applied`` [rad] over one control step (the single env's ``_drive``); returns the
        peak |τ| per joint [N·m]."""
        if self._servo is not None:
            return self._servo.drive(self._q, self._qd, applied, self.control_dt, self.physics_dt, self.n_substeps)
        q0, vel = self._q.copy(), applied / self.control_dt
        if self.servo == "kinematic":
            self._q, self._qd = q0 + applied, vel
            return np.zeros_like(applied)
        chain, h = self._chain, self.physics_dt
        mass0 = chain.mass_matrix(q0)
        q, qd = self._q, self._qd
        peak = np.zeros_like(applied)
        for j in range(self.n_substeps):
            q_des = q0 + vel * ((j + 1) * h)
            mass, bias = chain.dynamics(q, qd)  # M(q) for the plant's step, c(q, q̇) for servo and plant
            tau_acc = np.einsum("bij,bj->bi", mass0, self._kp * (q_des - q) + self._kd * (vel - qd))
            room = np.maximum(self._tau_max - np.abs(bias), 0.0)
            over = np.abs(tau_acc) > room
            if over.any():  # scale the commanded acceleration as a whole, per arm
                ratio = np.where(over, room / np.where(over, np.abs(tau_acc), 1.0), np.inf).min(axis=1)
                tau_acc = np.where(over.any(axis=1)[:, None], tau_acc * ratio[:, None], tau_acc)
            tau = tau_acc + bias
            np.maximum(peak, np.abs(tau), out=peak)
            qd += h * _solve(mass, tau - bias)
            clamp_velocity(qd)
            hit = (q <= self._lower) | (q >= self._upper)
            if hit.any():
                rows = np.flatnonzero(hit.any(axis=1))
                m_inv = np.asarray(np.linalg.inv(mass[rows]), float)
                dv = joint_limit_impulses(q[rows], qd[rows], m_inv, self._lower, self._upper, h)
                qd[rows] = clamp_velocity(qd[rows] + dv)
            q += h * qd
        return peak


def _solve(mass: Array, rhs: Array) -> Array:
    """M⁻¹ r for (N, n, n) and (N, n): the adjugate for n = 2, LU otherwise."""
    if mass.shape[1] == 2:
        m11, m12, m21, m22 = mass[:, 0, 0], mass[:, 0, 1], mass[:, 1, 0], mass[:, 1, 1]
        inv_det = 1.0 / (m11 * m22 - m12 * m21)
        first = (m22 * rhs[:, 0] - m12 * rhs[:, 1]) * inv_det
        return np.stack((first, (m11 * rhs[:, 1] - m21 * rhs[:, 0]) * inv_det), 1)
    return np.asarray(np.linalg.solve(mass, rhs[..., None])[..., 0], float)
