"""The PyBullet wrapper: one physics client per env, torque control, fixed physics step, camera.

Every env owns exactly one :class:`Simulation`, which owns exactly one PyBullet client (DIRECT,
or GUI for ``render_mode="human"`` where a display exists), disconnected by
:meth:`Simulation.close` (idempotent). A copy (``copy.deepcopy``, ``pickle``) of a simulation
connects its own new client, loads the same robot, and restores the joint state and the link
masses changed since the load, so it continues bit for bit like the original and never shares or
disconnects the original's client; a copy of a closed simulation is closed.
The robot is loaded from the URDF generated from its spec with ``URDF_USE_INERTIA_FROM_FILE``;
PyBullet's default velocity motors are disabled (``VELOCITY_CONTROL`` with zero force) and its
link/joint damping is set to zero, so the torques on the joints are the ones this project
applies — actuator torque minus the spec's friction, plus any disturbance — and, at the spec's
joint position limits, PyBullet's hard stops (the analytic model has no limits; no task of this
project drives an arm to its limits, but a policy can).
"""

from __future__ import annotations

import os
import warnings
from typing import Any

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from fuzzy_envs.io import atomic_path
from fuzzy_envs.robots.spec import RobotSpec
from fuzzy_envs.robots.urdf import robot_urdf, urdf_cache_dir

Array = NDArray[np.float64]


class Simulation:
    """A PyBullet world with one fixed-base robot under torque control.

    Args:
        physics_dt: physics step [s].
        render_mode: ``None``/``"rgb_array"`` (DIRECT client, off-screen camera) or ``"human"`` (GUI).
        gravity: world gravity [m/s²].
    """

    def __init__(
        self,
        physics_dt: float,
        render_mode: str | None = None,
        gravity: tuple[float, float, float] = (0.0, 0.0, -9.81),
    ) -> None:
        if not (np.isfinite(physics_dt) and physics_dt > 0):
            raise ValueError(f"physics_dt must be a positive number of seconds, got {physics_dt!r}")
        self.physics_dt = float(physics_dt)
        self.render_mode = render_mode
        self.gravity = tuple(float(g) for g in gravity)
        self._connect()
        self.body: int | None = None
        self.n_dof = 0
        self._joints: list[int] = []
        self._zeros: list[float] = []
        self._spec: RobotSpec | None = None
        self._link_masses: dict[int, tuple[float, tuple[float, ...]]] = {}

    @property
    def gui(self) -> bool:
        """Whether this simulation draws in a PyBullet GUI window (``render_mode="human"`` with a display)."""
        return self.render_mode == "human" and bool(os.environ.get("DISPLAY"))

    def _connect(self) -> None:
        if self.render_mode == "human" and not self.gui:
            # PyBullet's GUI client aborts the whole process without an X display: run DIRECT and
            # draw nothing (gymnasium's "human" mode returns None from render() either way).
            warnings.warn(
                "render_mode='human' without a display (DISPLAY is not set): the simulation runs without a "
                "window; use render_mode='rgb_array' for images",
                stacklevel=3,
            )
        mode = p.GUI if self.gui else p.DIRECT
        self.client: int | None = p.connect(mode)
        if self.client < 0:
            raise RuntimeError("could not connect to a PyBullet physics server")
        cid = self.client
        p.setGravity(*self.gravity, physicsClientId=cid)
        # PyBullet caches a loaded file by its path within a client: a changed URDF written under the
        # same name would load as the old model (a perturbed plant silently nominal). Caching off, and
        # each load gets its own file name as well.
        p.setPhysicsEngineParameter(
            fixedTimeStep=self.physics_dt, numSubSteps=0, enableFileCaching=0, physicsClientId=cid
        )
        self._loads = 0

    # --- robot ----------------------------------------------------------------------------------
    def load_robot(self, spec: RobotSpec) -> int:
        """Load ``spec`` (replacing a robot loaded before), torque mode, no hidden damping."""
        cid = self._cid
        if self.body is not None:
            p.removeBody(self.body, physicsClientId=cid)
        # PyBullet reads URDFs from files only: write one, load it, delete it (a perturbed plant per
        # reset would otherwise grow a cache without bound).
        self._loads += 1
        target = urdf_cache_dir() / f"{spec.name}_{os.getpid()}_{id(self)}_{self._loads}.urdf"
        try:
            with atomic_path(target) as tmp:
                tmp.write_text(robot_urdf(spec))
            self.body = p.loadURDF(
                str(target), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid
            )
        finally:
            target.unlink(missing_ok=True)
        self.n_dof = spec.n_dof
        self._joints = list(range(spec.n_dof))
        self._zeros = [0.0] * spec.n_dof
        for link in [-1, *self._joints]:
            p.changeDynamics(
                self.body, link, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0, physicsClientId=cid
            )
        p.setJointMotorControlArray(
            self.body, self._joints, p.VELOCITY_CONTROL, forces=self._zeros, physicsClientId=cid
        )
        self._spec = spec
        self._link_masses = {}
        return self.body

    def set_link_mass(self, link: int, mass: float, inertia_diagonal: tuple[float, ...] | list[float]) -> None:
        """Change one link's mass [kg] and principal inertia [kg·m²] (kept by copies of this simulation)."""
        # PyBullet resets the local inertia when only the mass is given, so both are always passed.
        inertia = tuple(float(v) for v in inertia_diagonal)
        p.changeDynamics(self.body, link, mass=float(mass), localInertiaDiagonal=inertia, physicsClientId=self._cid)
        self._link_masses[link] = (float(mass), inertia)

    def link_dynamics(self, link: int) -> tuple[float, tuple[float, float, float]]:
        """PyBullet's mass [kg] and principal inertia [kg·m²] of ``link`` as simulated now."""
        info = p.getDynamicsInfo(self.body, link, physicsClientId=self._cid)
        return float(info[0]), tuple(float(v) for v in info[2])  # type: ignore[return-value]

    @property
    def spec(self) -> RobotSpec:
        if self._spec is None:
            raise RuntimeError("no robot loaded")
        return self._spec

    def reset_state(self, q: Array, qd: Array) -> None:
        """Set joint positions [rad] and velocities [rad/s]."""
        for j in self._joints:
            p.resetJointState(self.body, j, float(q[j]), float(qd[j]), physicsClientId=self._cid)

    def joint_state(self) -> tuple[Array, Array]:
        """Joint positions [rad] and velocities [rad/s]."""
        states = p.getJointStates(self.body, self._joints, physicsClientId=self._cid)
        q, qd = np.array([s[:2] for s in states], dtype=float).T
        return q, qd

    def raw_joint_states(self) -> Any:
        """PyBullet's joint state tuples (position, velocity, reaction, applied torque) per joint."""
        return p.getJointStates(self.body, self._joints, physicsClientId=self._cid)

    def step(self, torque: Array | list[float]) -> None:
        """Apply joint torques [N·m] for one physics step and advance."""
        cid = self._cid
        p.setJointMotorControlArray(self.body, self._joints, p.TORQUE_CONTROL, forces=torque, physicsClientId=cid)
        p.stepSimulation(physicsClientId=cid)

    def link_position(self, link: int, offset: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Array:
        """World position [m] of a point at ``offset`` [m] in link ``link``'s frame."""
        state = p.getLinkState(self.body, link, computeForwardKinematics=True, physicsClientId=self._cid)
        pos, orn = state[4], state[5]
        rot = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        return np.asarray(pos) + rot @ np.asarray(offset)

    # --- model queries (used by tests to check the analytic model) -------------------------------
    def mass_matrix(self, q: Array) -> Array:
        return np.array(p.calculateMassMatrix(self.body, [float(v) for v in q], physicsClientId=self._cid))

    def inverse_dynamics(self, q: Array, qd: Array, qdd: Array) -> Array:
        """PyBullet's RNEA (gravity included, no friction) [N·m]."""
        args = [[float(v) for v in a] for a in (q, qd, qdd)]
        return np.array(p.calculateInverseDynamics(self.body, *args, physicsClientId=self._cid))

    # --- rendering --------------------------------------------------------------------------------
    def render(
        self,
        width: int = 480,
        height: int = 360,
        target: tuple[float, float, float] = (0.0, 0.0, 0.0),
        distance: float = 1.5,
        yaw: float = 0.0,
        pitch: float = -89.0,
    ) -> NDArray[np.uint8]:
        """An RGB image (height, width, 3) from an off-screen camera (no display needed)."""
        cid = self._cid
        view = p.computeViewMatrixFromYawPitchRoll(target, distance, yaw, pitch, 0.0, 2, physicsClientId=cid)
        proj = p.computeProjectionMatrixFOV(60.0, width / height, 0.05, 20.0, physicsClientId=cid)
        _, _, rgba, _, _ = p.getCameraImage(
            width, height, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=cid
        )
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()

    # --- lifetime ---------------------------------------------------------------------------------
    @property
    def _cid(self) -> int:
        if self.client is None:
            raise RuntimeError("the simulation is closed")
        return self.client

    @property
    def connected(self) -> bool:
        return self.client is not None and p.isConnected(self.client)

    def close(self) -> None:
        """Disconnect the client; safe to call more than once."""
        if self.client is not None:
            try:
                if p.isConnected(self.client):
                    p.disconnect(self.client)
            finally:
                self.client = None
                self.body = None

    # --- copies ---------------------------------------------------------------------------------------
    def __getstate__(self) -> dict[str, Any]:
        state = {k: v for k, v in self.__dict__.items() if k not in ("client", "body")}
        state["_closed"] = self.client is None
        state["_state"] = None
        if self.client is not None and self.body is not None:
            q, qd = self.joint_state()
            state["_state"] = (q.tolist(), qd.tolist())
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        closed, joint_state = state.pop("_closed"), state.pop("_state")
        spec, masses = state["_spec"], dict(state["_link_masses"])
        self.__dict__.update(state)
        self.client, self.body = None, None
        if closed:
            return
        self._connect()
        if spec is not None:
            self.load_robot(spec)
            for link, (mass, inertia) in masses.items():
                self.set_link_mass(link, mass, inertia)
            if joint_state is not None:
                self.reset_state(*joint_state)

    def __del__(self) -> None:  # last resort; envs call close()
        try:
            self.close()
        except Exception:
            pass

    def __enter__(self) -> Simulation:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
