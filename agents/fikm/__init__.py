"""Fuzzy Inverse Kinematic Mapping (seed 000): rule generation from DH parameters and the controller.

* :mod:`agents.fikm.generation` — Jacobian ranges (eq. 8), I/O table (eqs. 9–10), rule/set generation
  by region splitting (eqs. 11–22, Figs. 3–4);
* :mod:`agents.fikm.rulebase` — the rule base of a whole arm, Table II printing, versioned save/load;
* :mod:`agents.fikm.gain` — adaptive fuzzy gain, oscillation detection, low-pass filters (§II-F);
* :mod:`agents.fikm.controller` — :class:`FuzzyInverseKinematics` (eqs. 23–25, 28–30), the policy;
* :mod:`agents.fikm.plots` — Figs. 7–8 (membership functions).
"""

from agents.fikm.controller import FuzzyInverseKinematics
from agents.fikm.gain import AdaptiveGain, GainConfig
from agents.fikm.generation import ElementModel, GenerationConfig, generate_element_model, jacobian_bounds
from agents.fikm.rulebase import FIKMRuleBase, generate_rule_base

__all__ = [
    "AdaptiveGain",
    "ElementModel",
    "FIKMRuleBase",
    "FuzzyInverseKinematics",
    "GainConfig",
    "GenerationConfig",
    "generate_element_model",
    "generate_rule_base",
    "jacobian_bounds",
]
