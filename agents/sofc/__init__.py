"""Self-organizing fuzzy controller (SOFC) of seed 003, after Procyk & Mamdani (1979), and its
fixed-rule ("conventional") counterpart.

Per joint i, every control period T (1 ms on ``ScaraTrack-v0``):

1. **Basic fuzzy controller.** Normalised inputs e_n = sat₆(GE·e), ė_n = sat₆(GC·ė) with
   e = q_d − q [rad], ė = q̇_d − q̇ [rad/s] (the error change per sample divided by T, read from the
   measured velocity so it carries no differencing noise) and sat₆ clipping to [−6, 6]. Seven
   linguistic values NB NM NS ZO PS PM PB with *exactly* the grades of the seed's Table 4.1 at the
   13 integer levels (linear in between: the seed's "equidistant triangular function"). 49 rules
   "IF e is A_k AND ė is B_l THEN y = r_kl" with consequent levels r_kl ∈ [−6, 6], product
   t-norm and weighted average y = Σ w_kl r_kl, w_kl = μ_k(e_n) μ_l(ė_n) / (Σμ(e_n) Σμ(ė_n)).
   Output u = GU·y [N·m], clipped to the actuator range. Initial table: the standard diagonal
   PD table r_kl = sat₆(c_k + c_l) with set centres c = (−6, −4, …, 6) (the seed prints no rule
   table), so y ≈ e_n + ė_n inside the range: small-signal gains K_p = GU·GE, K_d = GU·GC.
2. **Performance (correction) table** — the seed's five rules "IF e is NB/NS/ZO/PS/PB THEN the
   correction is NB/NS/ZO/PS/PB" with set values that are read off directly ("outputs already
   set values", no inference): triangles at −6, −3, 0, 3, 6 on e_n with corrections
   (−1, −½, 0, ½, 1)·(30 % of the full-scale output 6), i.e. p = 0.3·e_n levels, PB → 1.8.
3. **Rule modification** with delay-in-penalty d (Procyk & Mamdani 1979, eq. 7): the rules that
   produced the output d samples earlier are held responsible, r_kl ← sat₆(r_kl + γ w_kl(t−d) p(t)).
   Rules that did not fire at t−d (w = 0) are untouched. Near e = ė = 0 this acts like a local
   integrator stored in the table, which is what removes the ramp's friction lag.
   **Convergence gate** (``convergence_gate``, default 1 level — our addition, from the zero region
   of Procyk & Mamdani's performance table): no correction while the error already shrinks
   (e·ė < 0) and |e_n| > gate. With the seed's error-only rules (``convergence_gate=None``) a
   0.5 rad step is rewarded for pushing harder all the way in and overshoots; the reproduction
   (``fuzzybench/repro/paper003.py``, controller ``SOFC_paper_rules``) reports by how much.
4. **Scaling-factor modification** ("normalise so the inputs use −6..6", seed section 4): every
   ``scaling_interval`` samples (and at the end of a trial when learning is kept) the peak
   |GE·e| (|GC·ė|) seen since the last update is mapped to ``scaling_target``:
   GE ← GE·clip(target/peak, 1/κ, κ) with step limit κ, GE kept in GE₀·``scaling_bounds``
   and GC in GC₀·``rate_scaling_bounds``. GU is not changed, so the learned consequents keep
   their meaning in N·m. Both modifications run together, as the seed proposes.

Choices the seed leaves open (all constructor arguments): delay-in-penalty d = 10 samples
(10 ms); learning gain γ = 0.1; scaling update every 100 samples (0.1 s) with target 5 levels and
step κ = 1.25; GE within [1, 8]·GE₀ (the scaling only sharpens the resolution near ZO and never
makes the controller softer than the fixed-rule one) and GC within [0.5, 1]·GC₀ (GC may shrink
when ė saturates, never grow, so the approach speed of a large step, ≈ 6/GC rad/s while e_n is
saturated, is not reduced); output scaling GU = the actuator bound / 6, so PB is full torque.
``from_env`` takes K_p, K_d equal to the PD baseline's preset (scara: 1500, 400 N·m/rad; 120, 30
N·m·s/rad), making SOFC, :class:`FixedRuleFuzzy` and PD identical at small errors before any
learning. ``keep_learning=True`` keeps the table (and scaling) across ``reset()`` for learning
over repeated trials; ``False`` restores the initial ones every reset. The defaults were chosen
on ``ScaraTrack-v0`` (step and ramp, 0 and 4 kg); the comparison controllers were not changed.

References: T. J. Procyk, E. H. Mamdani, "A linguistic self-organizing process controller",
Automatica 15 (1979) 15–30; seed 003, sections 3–4, Table 4.1.

Modules: :mod:`~agents.sofc.tables` (Table 4.1 grades — as an :class:`agents.fuzzy.FuzzyVariable` of
:class:`agents.fuzzy.Polyline` sets, evaluated by agents.fuzzy —, the initial rule table, the
performance table), :mod:`~agents.sofc.learning` (penalty, rule modification, scaling-factor modification),
:mod:`~agents.sofc.controller` (:class:`SelfOrganizingFuzzy`, :class:`FixedRuleFuzzy`),
:mod:`~agents.sofc.io` (versioned save/load and plot of a learned rule table), :mod:`~agents.sofc.batch`
(``SelfOrganizingFuzzy.batch(N)``: N independent controllers as one object, one plant per row of an
``(N, obs_dim)`` batch, each row bit for bit a per-plant instance — for residual RL on the batched envs).
"""

from agents.sofc.controller import GAIN_PRESETS, FixedRuleFuzzy, SelfOrganizingFuzzy
from agents.sofc.tables import (
    CORRECTION_FRACTION,
    LABELS,
    LEVELS,
    TABLE41,
    TABLE_4_1,
    initial_rule_table,
    performance_correction,
    table41_memberships,
)

__all__ = [
    "CORRECTION_FRACTION",
    "GAIN_PRESETS",
    "LABELS",
    "LEVELS",
    "TABLE41",
    "TABLE_4_1",
    "FixedRuleFuzzy",
    "SelfOrganizingFuzzy",
    "initial_rule_table",
    "performance_correction",
    "table41_memberships",
]
