"""Stable-baselines3 comparison agents: training with rl-baselines3-zoo hyperparameters, and the
adapter that makes a saved model a deterministic Policy in physical units.

=============================  ===============================================================
module                         what it holds
=============================  ===============================================================
:mod:`baselines.rl.training`   :func:`train` a :class:`TrainSpec` (env → Monitor → wrappers →
                               vectorised env → VecNormalize → SB3 model → model folder), the
                               probe of the wrapped env, the metadata
:mod:`baselines.rl.config`     a ``hyperparams/<algo>.yml`` entry read and preprocessed with the
                               zoo's semantics (:func:`~baselines.rl.config.read_entry`,
                               :func:`~baselines.rl.config.preprocess` → ``ZooConfig``)
:mod:`baselines.rl.callbacks`  tracking metrics to TensorBoard, atomic checkpoints
:mod:`baselines.rl.folder`     the model folder (model.zip, vecnormalize.pkl, command.txt,
                               metadata.json last): atomic writes, :func:`read_metadata`, the
                               SHA-256 record and check, :func:`record_file_hashes`
:mod:`baselines.rl.policy`     :class:`SB3Policy` (a model folder as a Policy; refuses another env,
                               layout, control period, bounds or swapped files)
:mod:`baselines.rl.residual`   residual RL over any base Policy: the training wrapper
                               :class:`ResidualAction` and :class:`ResidualPolicy` (base + model)
:mod:`baselines.rl.features`   the leaky error integral appended to observations (the
                               ``error_integral`` key), in training and in :class:`SB3Policy`
=============================  ===============================================================

Imports go one way: ``features`` ← ``config`` and ``folder`` ← ``policy`` ← ``residual`` ← ``training``, which
also imports ``callbacks``. ``baselines.residual`` is a deprecated alias of
:mod:`baselines.rl.residual`.
"""

from __future__ import annotations

from baselines.rl.policy import SB3Policy, read_metadata
from baselines.rl.residual import ResidualAction, ResidualPolicy
from baselines.rl.training import ResidualSpec, TrainSpec, check_output_dir, record_file_hashes, train

__all__ = [
    "ResidualAction",
    "ResidualPolicy",
    "ResidualSpec",
    "SB3Policy",
    "TrainSpec",
    "check_output_dir",
    "read_metadata",
    "record_file_hashes",
    "train",
]
