"""Fuzzy-logic inverse dynamic modelling from data (seed 001).

Pipeline: :mod:`~agents.fuzzy_id.preprocess` (Butterworth + central differences, 80/10/10 split)
→ :mod:`~agents.fuzzy_id.clustering` (fuzzy c-means on the outputs, validity S_c, eqs. 6–7)
→ :mod:`~agents.fuzzy_id.structure` (π index, eq. 8; trapezoidal antecedents, eq. 9)
→ :mod:`~agents.fuzzy_id.rules` (weighted reasoning and gradient-descent weights, eqs. 10–13)
→ :mod:`~agents.fuzzy_id.miso` (one model per actuator, m by performance index, Fig. 4)
→ :class:`FuzzyInverseDynamics` (:mod:`~agents.fuzzy_id.model`: the ``DynamicsModel``, residual mode;
save/load through :mod:`~agents.fuzzy_id.io`).

The controller the seed validates the model in (:mod:`~agents.fuzzy_id.controller`):
:class:`FuzzyModelBasedController` — the model's feed-forward at the desired motion plus PD and a
boundary-layer robust term, mapped to the joint motors and the pull-only wires, with optional
online adaptation of the model's rule weights (eq. 13, N = 1); ``law="ctc"`` for computed torque.
"""

from agents.fuzzy_id.clustering import cluster_validity, fcm_memberships, fuzzy_c_means, select_n_clusters
from agents.fuzzy_id.controller import ActuatorNominalModel, FuzzyModelBasedController
from agents.fuzzy_id.miso import FitSettings, MisoFuzzyModel, MisoReport, fit_miso
from agents.fuzzy_id.model import FuzzyInverseDynamics, nrmse
from agents.fuzzy_id.preprocess import (
    JOINT_CUTOFF_HZ,
    WIRE_CUTOFF_HZ,
    butter_lowpass,
    central_differences,
    prepare_identification_data,
    split_indices,
)
from agents.fuzzy_id.structure import pi_index, select_main_inputs

__all__ = [
    "JOINT_CUTOFF_HZ",
    "WIRE_CUTOFF_HZ",
    "ActuatorNominalModel",
    "FitSettings",
    "FuzzyInverseDynamics",
    "FuzzyModelBasedController",
    "MisoFuzzyModel",
    "MisoReport",
    "butter_lowpass",
    "central_differences",
    "cluster_validity",
    "fcm_memberships",
    "fit_miso",
    "fuzzy_c_means",
    "nrmse",
    "pi_index",
    "prepare_identification_data",
    "select_main_inputs",
    "select_n_clusters",
    "split_indices",
]
