"""The env layer: one base (:class:`ArmEnv`: simulation lifetime, reset/step order, numeric guards)
and the three families as its subclasses — joint tracking (:class:`RobotTaskEnv`, seeds 002–004),
inverse-kinematics reach and path tracking (:class:`KinematicArmEnv`, :class:`GoalKinematicArmEnv`,
seed 000) and the wire-actuated digger (:class:`WireDiggerEnv`, seed 001). The ids are registered by
:mod:`fuzzy_envs.registration` from one table.
"""

from fuzzy_envs.envs.base import ArmEnv
from fuzzy_envs.envs.digger import WireDiggerEnv
from fuzzy_envs.envs.kinematic import GoalKinematicArmEnv, KinematicArmEnv
from fuzzy_envs.envs.tracking import RobotTaskEnv

__all__ = ["ArmEnv", "GoalKinematicArmEnv", "KinematicArmEnv", "RobotTaskEnv", "WireDiggerEnv"]
