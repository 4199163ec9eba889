"""``KinematicArmEnv``: seed 000's inverse-kinematics tasks (large-step reach, Cartesian path tracking)
on the DH arms ``planar2r_kin``, ``planar4r_kin``, ``arm7``, and its goal-conditioned variant
``GoalKinematicArmEnv`` (presets in :mod:`fuzzy_envs.kinematic_presets`; registered by
:mod:`fuzzy_envs.registration`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from fuzzy_envs import validation as check
from fuzzy_envs.envs.base import ArmEnv
from fuzzy_envs.envs.kinematic_presets import (
    DEFAULT_PATH,
    DH_TABLES,
    REACH_DEFAULTS,
    SERVOS,
    TASKS,
    _reachable,
    _start_ik,
)
from fuzzy_envs.robots import analytic_model
from fuzzy_envs.robots.dh import DHTable
from fuzzy_envs.robots.dh_spec import dh_to_spec
from fuzzy_envs.tasks.cartesian import HOLD_TIME, CartesianPath, line_path, paper000_path

Array = NDArray[np.float64]


class KinematicArmEnv(ArmEnv):
    """Move a DH arm's end effector by joint-angle increments (seed 000, FIKM; SPEC §2 "large-step reach",
    "path tracking").

    **Description.**  ``task="reach"``: from a start configuration move the tool to a far target held
    constant from t = 0 (seed Figs. 9–10: 2R (1.5, 0) → (0, 1.5) m, 4R (1.5, 0) → (0, 1.0) m, both start and
    end singular; runs 1 s).  ``task="path"``: follow a Cartesian path x_d(t) (``fuzzy_envs.tasks.cartesian``,
    seed eqs. 32–41) and hold its end for 0.4 s; the arm starts on the path.

    **Action space.**  ``Box(−Δq_max, Δq_max, (n,), float32)``: joint-angle increments Δq [rad] per control
    step (50 Hz), ``Δq_max = max_increment`` (default 0.2 rad per step = 10 rad/s).  The commanded position
    is q_c = clip(q_meas + Δq, q_min, q_max) — increments act on the *measured* angles (seed Fig. 1), so no
    command wind-up; ``info["saturated"]`` flags joints whose increment was clipped by either bound.

    **Plant and servo.**  The arm is the PyBullet body of :func:`~fuzzy_envs.robots.dh_spec.dh_to_spec`
    (gravity off: the task is kinematic and a position-controlled drive compensates gravity).  ``servo="pd"``
    (default): every 1 ms physics step a stiff inverse-dynamics joint PD,
    τ = M(q_k)[K_p(q_d − q) + K_d(q̇_d − q̇)] + c(q, q̇), tracks the ramp q_d(s) = q_meas + Δq·s/Δt, q̇_d = Δq/Δt,
    with K_p = ω², K_d = 2ω (critically damped), ω = ``servo_bandwidth`` (150 rad/s ≈ 24 Hz); M(q_k) is
    evaluated once per control step, c every physics step; where |τ| would exceed the spec's 2000 N·m the
    commanded acceleration is scaled down as a whole (keeping its joint-space direction).
    ``servo="kinematic"``: q ← q_c exactly (the seed's kinematic simulation; no dynamics).

    **Observation space.**  Flat ``Box(−inf, inf, (2n + 3m,), float32)`` (m = 2 planar, 3 for arm7), layout
    ``env.unwrapped.obs_layout``: ``q`` (n) joint angles [rad], ``qd`` (n) joint rates [rad/s], ``ee_pos`` (m)
    tool position [m] (PyBullet), ``ee_ref`` (m) the reference the arm should reach at the end of this
    control step, x_d(t + Δt) [m] (the seed's "new data point", §IV-B), ``ee_ref_vel`` (m) ẋ_d(t + Δt) [m/s]
    (0 for reach).  ``goal_conditioned=True`` (reach only): ``Dict(observation=[q, qd, ee_pos],
    achieved_goal=ee_pos, desired_goal=target)``; ``obs_layout`` then indexes ``observation``.

    **Reward.**  r = −‖x_d − x‖ [m] − w·mean((Δq_applied/Δq_max)²), w = ``action_cost`` (0.01); terms in
    ``info["reward_terms"]``; :meth:`GoalKinematicArmEnv.compute_reward` is the same, vectorised (HER).

    **Starting state.**  At rest at ``start_q`` (reach default q = 0; path: on the path start, from a fixed
    DLS IK for planar arms, q = 0 for arm7).  ``target="random"``: each reset draws q ~ U(0.9·q_min,
    0.9·q_max) from ``np_random`` and uses FK(q) (≥ 5 cm from the start), so targets are always reachable.
    ``reset(options={"target": x})`` sets the target of that episode only; a later plain reset goes back to
    the constructor's.  A fixed target (kwarg or reset option) that is NaN or outside the workspace
    (:func:`~fuzzy_envs.tasks.cartesian.is_reachable`) raises ``ValueError``.

    **Episode end.**  Truncation only, by ``TimeLimit`` at registration: reach ``duration`` (1 s), path
    t_f + 0.4 s.  Termination only on a non-finite physics state.

    ``motion_end_time`` [s] tells :func:`fuzzy_envs.evaluation.evaluate` when the reference stops (path: t_f;
    reach: duration − 0.4 s, so its e_ss is the error at the end of the run, the seed's "within 1 mm in 1 s").

    **Info.**  t [s], q, ee_pos, ee_ref (x_d(t)), error (x_d − x) [m], cartesian_error ‖·‖ [m], is_success
    (‖e‖ < 1 mm), action, applied_action [rad], saturated, servo_torque [N·m], reward_terms, action_cost.

    **Arguments.**  ``robot`` (``planar2r_kin``/``planar4r_kin``/``arm7``), ``task`` (``reach``/``path``),
    ``target`` (reach: None = default, ``"random"`` or m coordinates [m]), ``start_q`` [rad], ``path``
    (name — planar: ``curved``; arm7: ``complex``, ``curved``, ``line``; any robot: ``random_line``, a straight
    line from the default path's start to a random reachable point (drawn each reset, as for
    ``target="random"``) in ``path_duration`` (default: the default path's t_f) — or a ``CartesianPath``),
    ``path_duration`` t_f [s] or ``path_speed`` [m/s] (Table III), ``duration`` [s] (episode length),
    ``goal_conditioned``, ``max_increment`` [rad], ``servo``, ``servo_bandwidth`` [rad/s], ``action_cost``,
    ``control_dt`` (0.02 s), ``physics_dt`` (0.001 s), ``render_mode`` (``rgb_array``/``human``).

    **Public helpers** (reused by :mod:`fuzzy_envs.vector`): ``default_target``, ``random_target``,
    ``random_path``, ``check_target(x)`` (a reachable target or ``ValueError``), ``sample_reachable()``
    (a random reachable target from ``np_random``).

    **Version history.**  v0: initial release.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 50}  # noqa: RUF012 - gymnasium API

    def __init__(
        self,
        robot: str = "planar2r_kin",
        task: str = "reach",
        target: str | Sequence[float] | None = None,
        start_q: Sequence[float] | None = None,
        path: str | CartesianPath | None = None,
        path_duration: float | None = None,
        path_speed: float | None = None,
        duration: float | None = None,
        goal_conditioned: bool = False,
        max_increment: float = 0.2,
        servo: str = "pd",
        servo_bandwidth: float = 150.0,
        action_cost: float = 0.01,
        control_dt: float = 0.02,
        physics_dt: float = 0.001,
        render_mode: str | None = None,
    ) -> None:
        check.choice("robot", robot, DH_TABLES)
        check.choice("task", task, TASKS)
        check.choice("servo", servo, SERVOS)
        self._init_render_mode(render_mode)
        if goal_conditioned and not isinstance(self, GoalKinematicArmEnv):
            raise ValueError("goal_conditioned=True: build GoalKinematicArmEnv (gym.make does this)")
        if goal_conditioned and task != "reach":
            raise ValueError("goal_conditioned=True needs task='reach' (a path has no single goal)")
        self.robot_name, self.task, self.servo = robot, task, servo
        self.dh_table: DHTable = DH_TABLES[robot]()
        n, m = self.dh_table.n_joints, self.dh_table.task_dim
        self.n_dof, self.task_dim = n, m
        self._init_timing(control_dt, physics_dt)
        self.max_increment = check.positive("max_increment", max_increment, unit="rad")
        self.servo_bandwidth = check.positive("servo_bandwidth", servo_bandwidth, unit="rad/s")
        self.action_cost = check.positive("action_cost", action_cost, allow_zero=True)
        self.goal_conditioned = bool(goal_conditioned)
        self._q_lo, self._q_hi = np.asarray(self.dh_table.q_min), np.asarray(self.dh_table.q_max)

        default_q, default_target = REACH_DEFAULTS[robot]
        self.path: CartesianPath | None = None
        self.random_target = self.random_path = False
        if task == "reach":
            if path is not None or path_duration is not None or path_speed is not None:
                raise ValueError("path, path_duration and path_speed apply to task='path' only")
            q0 = np.asarray(default_q if start_q is None else start_q, float)
            if isinstance(target, str):
                if target != "random":
                    raise ValueError(f"target must be None, 'random' or {m} coordinates [m], got {target!r}")
                self.random_target = True
                target = default_target
            self.target = self.check_target(default_target if target is None else target)
            episode = 1.0 if duration is None else check.positive("duration", duration, unit="s")
        else:
            if target is not None:
                raise ValueError("target applies to task='reach' only; use path=... for task='path'")
            if isinstance(path, CartesianPath):
                if path_duration is not None or path_speed is not None:
                    raise ValueError("path_duration/path_speed apply to a named path, not a CartesianPath")
                self.path = path
            elif path == "random_line":
                if path_speed is not None:
                    raise ValueError("path='random_line' has a random length: give path_duration [s], not path_speed")
                base_path = paper000_path(robot, DEFAULT_PATH[robot], path_duration)
                self.random_path = True  # a new end point every reset, from the default path's start
                self.path = line_path(base_path.start, default_target, base_path.duration)
            else:
                self.path = paper000_path(
                    robot, DEFAULT_PATH[robot] if path is None else path, path_duration, path_speed
                )
            if self.path.dim != m:
                raise ValueError(f"path is {self.path.dim}-D; {robot} needs a {m}-D path")
            q0 = np.asarray(default_q if start_q is None else start_q, float)
            start = self.path.start
            if start_q is None and np.linalg.norm(self.dh_table.forward_kinematics(q0) - start) > 1e-9:
                seeds = np.vstack((q0, [0.0, 1.0] + [0.5] * (n - 2), [0.0, -1.0] + [-0.5] * (n - 2)))
                q0, res = _start_ik(robot, tuple(start.tolist()), tuple(map(tuple, seeds.tolist())))
                if res > 1e-6:
                    raise ValueError(f"path start {start.tolist()} is not reachable by {robot} (residual {res:.2e} m)")
            self.target = start
            episode = (
                self.path.duration + HOLD_TIME if duration is None else check.positive("duration", duration, unit="s")
            )
        if q0.shape != (n,) or not np.all(np.isfinite(q0)) or np.any(q0 < self._q_lo) or np.any(q0 > self._q_hi):
            raise ValueError(f"start_q must be {n} finite angles inside the joint limits [rad], got {start_q!r}")
        self.q_start = np.array(q0, dtype=float)  # a private copy (the cached IK result is read-only)
        self.default_target = self.target  # a reset option's target holds for that episode only
        self._init_episode(episode)
        # when the reference stops [s], read by fuzzy_envs.evaluation (e_ss is taken HOLD_TIME later): the
        # path's t_f; for a reach (a step at t = 0) duration − 0.4 s, so e_ss is the error at the run's end
        self.motion_end_time = self.path.duration if self.path is not None else max(0.0, episode - HOLD_TIME)

        # --- spaces ---------------------------------------------------------------------------------
        dq = np.full(n, self.max_increment, dtype=np.float32)
        self.action_space = spaces.Box(-dq, dq, dtype=np.float32)
        names = [("q", n), ("qd", n), ("ee_pos", m)] + ([] if goal_conditioned else [("ee_ref", m), ("ee_ref_vel", m)])
        flat = self._publish_layout(names)
        if goal_conditioned:
            goal = spaces.Box(-np.inf, np.inf, (m,), dtype=np.float32)
            self.observation_space = spaces.Dict({"observation": flat, "achieved_goal": goal, "desired_goal": goal})
        else:
            self.observation_space = flat

        # --- plant ----------------------------------------------------------------------------------
        self.base_spec = replace(dh_to_spec(self.dh_table), gravity=(0.0, 0.0, 0.0))
        self._tau_max = self.base_spec.input_limits
        self._tool = self.base_spec.tool_offset
        self._init_simulation((0.0, 0.0, 0.0))
        self.sim.load_robot(self.base_spec)
        self._zeros = np.zeros(n)
        self.t = 0.0
        self._q, self._qd = q0.copy(), np.zeros(n)

    # --- helpers ----------------------------------------------------------------------------------
    def check_target(self, target: Any) -> Array:
        x = np.asarray(target, dtype=float).reshape(-1)
        if x.size != self.task_dim or not np.all(np.isfinite(x)):
            raise ValueError(f"target must be {self.task_dim} finite coordinates [m], got {target!r}")
        if not _reachable(self.robot_name, tuple(x.tolist())):
            raise ValueError(
                f"target {x.tolist()} m is outside the workspace of {self.robot_name} "
                f"(reach {self.dh_table.reach:.3f} m, joint limits respected)"
            )
        return x

    def sample_reachable(self) -> Array:
        """FK of q ~ U(0.9·q_min, 0.9·q_max) from ``np_random``, ≥ 5 cm from the start (reachable by
        construction) [m]."""
        x0 = self.dh_table.forward_kinematics(self.q_start)
        for _ in range(100):
            x = self.dh_table.forward_kinematics(self.np_random.uniform(0.9 * self._q_lo, 0.9 * self._q_hi))
            if np.linalg.norm(x - x0) >= 0.05:
                break
        return x

    def nominal_model(self, include_payload: bool = False, include_friction: bool = True) -> Any:
        """The analytic :class:`~fuzzy_envs.policy.DynamicsModel` of the simulated arm (gravity off, no
        payload: ``include_payload`` has nothing to add)."""
        return analytic_model(self.base_spec, include_friction=include_friction)

    def reference(self, t: float) -> tuple[Array, Array]:
        """x_d(t) [m] and ẋ_d(t) [m/s] of this episode."""
        if self.path is None:
            return self.target, np.zeros(self.task_dim)
        return self.path(t)

    def ee_position(self) -> Array:
        """Tool position [m] from PyBullet (base frame)."""
        return self.sim.link_position(self.n_dof - 1, self._tool)[: self.task_dim]

    def _observe(self) -> Any:
        x = self.ee_position()
        self._x = x
        ref, ref_vel = self.reference(self.t + self.control_dt)
        if self.goal_conditioned:
            obs = np.concatenate((self._q, self._qd, x)).astype(np.float32)
            return {
                "observation": obs,
                "achieved_goal": x.astype(np.float32),
                "desired_goal": ref.astype(np.float32),
            }
        return np.concatenate((self._q, self._qd, x, ref, ref_vel)).astype(np.float32)

    # --- gymnasium API ----------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: Mapping[str, Any] | None = None) -> tuple[Any, dict]:
        options = self._begin_reset(seed, options, ("target",))
        if "target" in options:
            if self.task != "reach":
                raise ValueError("reset option 'target' applies to task='reach' only")
            self.target = self.check_target(options["target"])
        elif self.random_target:
            self.target = self.sample_reachable()
        else:
            self.target = self.default_target
        if self.random_path:
            assert self.path is not None
            self.path = line_path(self.path.start, self.sample_reachable(), self.path.duration)
        self._q, self._qd = self.q_start.copy(), np.zeros(self.n_dof)
        self.sim.reset_state(self._q, self._qd)
        self.t = 0.0
        self._ready = True
        obs = self._observe()
        ref, _ = self.reference(0.0)
        err = ref - self._x
        return obs, {
            "t": 0.0,
            "ee_pos": self._x.copy(),
            "ee_ref": ref.copy(),
            "error": err,
            "cartesian_error": float(np.linalg.norm(err)),
        }

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        self._check_ready()
        u = np.asarray(action, dtype=float).reshape(-1)
        if u.shape != (self.n_dof,):
            raise ValueError(f"action must have shape ({self.n_dof},) [rad], got {np.shape(action)}")
        if not np.all(np.isfinite(u)):
            raise ValueError(f"action must be finite joint increments in ±{self.max_increment} rad, got {u.tolist()}")
        bounded = np.clip(u, -self.max_increment, self.max_increment)
        q_cmd = np.clip(self._q + bounded, self._q_lo, self._q_hi)
        applied = q_cmd - self._q
        saturated = np.abs(applied - u) > 1e-9
        tau_peak = self._drive(applied)
        self.t += self.control_dt
        if not (np.all(np.isfinite(self._q)) and np.all(np.isfinite(self._qd))):
            return self._observe_failed(applied, saturated)
        obs = self._observe()
        ref, _ = self.reference(self.t)
        err = ref - self._x
        dist = float(np.linalg.norm(err))
        cost = float(np.mean((applied / self.max_increment) ** 2))
        terms = {"distance": -dist, "action": -self.action_cost * cost}
        info = {
            "t": self.t, "q": self._q.copy(), "ee_pos": self._x.copy(), "ee_ref": ref.copy(), "error": err,
            "cartesian_error": dist, "is_success": dist < 1e-3, "action": u, "applied_action": applied,
            "saturated": saturated, "servo_torque": tau_peak, "reward_terms": terms, "action_cost": cost,
        }  # fmt: skip
        reward = terms["distance"] + terms["action"]
        if self.goal_conditioned:  # bit-identical to compute_reward on the float32 goals (HER relabelling)
            reward = float(self.compute_reward(obs["achieved_goal"], obs["desired_goal"], info))  # type: ignore[attr-defined]
        return obs, reward, False, False, info

    def _drive(self, applied: Array) -> Array:
        """Move the joints by ``applied`` [rad] over one control step; returns peak |τ| per joint [N·m]."""
        q0, vel = self._q.copy(), applied / self.control_dt
        if self.servo == "kinematic":
            self._q, self._qd = q0 + applied, vel
            self.sim.reset_state(self._q, self._qd)
            return self._zeros.copy()
        w = self.servo_bandwidth
        kp, kd = w * w, 2.0 * w
        sim, h = self.sim, self.physics_dt
        mass = sim.mass_matrix(q0)
        q, qd = q0, self._qd
        peak = np.zeros(self.n_dof)
        for j in range(self.n_substeps):
            q_des = q0 + vel * ((j + 1) * h)
            bias = sim.inverse_dynamics(q, qd, self._zeros)
            tau_acc = mass @ (kp * (q_des - q) + kd * (vel - qd))
            # saturate by scaling the commanded acceleration as a whole: keeps its joint-space direction
            room = np.maximum(self._tau_max - np.abs(bias), 0.0)
            over = np.abs(tau_acc) > room
            if over.any():
                tau_acc = tau_acc * float(np.min(room[over] / np.abs(tau_acc[over])))
            tau = tau_acc + bias
            np.maximum(peak, np.abs(tau), out=peak)
            sim.step(tau)
            q, qd = sim.joint_state()
        self._q, self._qd = q, qd
        return peak

    def _observe_failed(self, applied: Array, saturated: Array) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        self._q, self._qd = self.q_start.copy(), np.zeros(self.n_dof)
        info = {
            "t": self.t,
            "failure": "non-finite joint state",
            "applied_action": applied,
            "saturated": saturated,
        }
        return self._observe(), -1e3, True, False, info

    def render(self) -> NDArray[np.uint8] | None:
        if self.render_mode != "rgb_array":
            return None
        reach = self.dh_table.reach
        if self.dh_table.is_planar:
            return self.sim.render(target=(0.0, 0.0, 0.0), distance=2.2 * reach, yaw=0.0, pitch=-89.0)
        return self.sim.render(target=(0.3, -0.3, 0.3), distance=2.0 * reach, yaw=45.0, pitch=-30.0)

class GoalKinematicArmEnv(KinematicArmEnv):
    """The goal-conditioned (``Dict``) reach variant of :class:`KinematicArmEnv`, for HER; made by
    ``gym.make(<Reach id>, goal_conditioned=True)``.  A separate class because SB3 treats any env with a
    ``compute_reward`` method as a goal env."""

    def __init__(self, **kwargs: Any) -> None:
        kwargs["goal_conditioned"] = True
        super().__init__(**kwargs)

    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any) -> Any:
        """r = −‖desired − achieved‖ − w·action_cost, batched over leading axes; ``info`` is one dict, a
        sequence/array of dicts (SB3 HER) or None (no action term)."""
        dist = np.linalg.norm(np.asarray(desired_goal, float) - np.asarray(achieved_goal, float), axis=-1)
        cost: float | Array
        if info is None:
            cost = 0.0
        elif isinstance(info, Mapping):
            cost = float(info.get("action_cost", 0.0))
        else:
            costs = np.array([float(i.get("action_cost", 0.0)) for i in np.asarray(info, dtype=object).reshape(-1)])
            cost = costs.reshape(np.shape(dist)) if costs.size == np.size(dist) else costs
        return -dist - self.action_cost * cost
