"""Fuzzy-logic core shared by every fuzzy method of the project (seeds 000–004).

Membership functions (:mod:`~agents.fuzzy.membership`), linguistic variables and partitions
(:mod:`~agents.fuzzy.variable`), grid, list and cluster rule bases with product/min t-norms
(:mod:`~agents.fuzzy.rules`), Takagi–Sugeno and Mamdani inference
(:mod:`~agents.fuzzy.inference`) and plots (:mod:`~agents.fuzzy.plotting`, imported on
demand so matplotlib is not loaded by controllers). All evaluation is numpy-vectorised:
one input ``(n_inputs,)`` or a batch ``(N, n_inputs)``, no Python loop over rules.

Example — a 5 × 5 singleton fuzzy PD table::

    e = uniform_triangular("e", [-1, -0.5, 0, 0.5, 1])
    de = uniform_triangular("de", [-2, -1, 0, 1, 2])
    fis = SugenoSystem(GridRuleBase([e, de]), table_5x5)
    u = fis([0.1, -0.3])          # one input -> float
    U = fis(np.random.rand(1000, 2))   # batch -> (1000,)
"""

from agents.fuzzy.inference import (
    MamdaniSystem,
    Rule,
    SugenoSystem,
    centre_average,
    centroid,
    centroid_weights,
)
from agents.fuzzy.membership import (
    Gaussian,
    LeftShoulder,
    MembershipFunction,
    PiecewiseLinear,
    Polyline,
    RightShoulder,
    Trapezoidal,
    TrapezoidBank,
    Triangular,
)
from agents.fuzzy.rules import ClusterRuleBase, GridRuleBase, ListRuleBase, RuleBase, TNorm
from agents.fuzzy.variable import (
    FuzzyVariable,
    default_set_names,
    partition_segment,
    partition_segments,
    uniform_triangular,
)

__all__ = [
    "ClusterRuleBase",
    "FuzzyVariable",
    "Gaussian",
    "GridRuleBase",
    "LeftShoulder",
    "ListRuleBase",
    "MamdaniSystem",
    "MembershipFunction",
    "PiecewiseLinear",
    "Polyline",
    "RightShoulder",
    "Rule",
    "RuleBase",
    "SugenoSystem",
    "TNorm",
    "TrapezoidBank",
    "Trapezoidal",
    "Triangular",
    "centre_average",
    "centroid",
    "centroid_weights",
    "default_set_names",
    "partition_segment",
    "partition_segments",
    "uniform_triangular",
]
