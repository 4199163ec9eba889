"""Lyapunov-synthesised fuzzy PD controller of seed 002 (section 4, Table 2, eq. (11)).

Closed form, per joint i (decoupled; no model of the arm is used):

    u_i = a_u,i · [tanh(a_ep,i · e_p,i) + tanh(a_ev,i · e_v,i)],   e_p = q_ref − q,  e_v = q̇_ref − q̇,

clipped to the actuator range [V]. Since |tanh| < 1, |u_i| < 2 a_u,i (the seed's ±10 V with a_u = 5 V).

**Sign.** The seed writes u = −a_u[…] for its own sign convention (its eq. (10) assumes the input
acts like ė_v). Here a positive voltage produces a positive joint torque, so the joint
acceleration rises with u and ė_v = q̈_ref − q̈ *falls* with u. For one joint modelled as
J q̈ + b q̇ = k u (k > 0: torque constant × gear ratio / armature resistance; b ≥ 0: viscous
friction plus back-EMF damping), regulation to a constant q_ref (e_v = −q̇) and the law above,
take V = (k a_u / a_ep) ln cosh(a_ep e_p) + ½ J q̇² (positive definite, radially unbounded):

    V̇ = −k a_u tanh(a_ep e_p) q̇ + q̇ (k u − b q̇) = −k a_u q̇ tanh(a_ev q̇) − b q̇² ≤ 0,

and V̇ ≡ 0 forces q̇ ≡ 0, hence tanh(a_ep e_p) = 0, i.e. e_p = 0 (LaSalle): the equilibrium is
globally asymptotically stable. With the opposite sign the same computation gives
V̇ = +k a_u q̇ tanh(a_ev q̇) − b q̇² plus an indefinite cross term — positive feedback. For the
coupled horizontal arm (no gravity) the same V with ½ q̇ᵀM(q)q̇ works by skew-symmetry of
Ṁ − 2C. Near zero error the law is a PD with K_p = a_u a_ep = (50, 45) V/rad and
K_d = a_u a_ev = (0.25, 0.225) V·s/rad, both positive, as a stabilising PD must be.

**Rule form** (``form="rules"``) builds the same controller from fuzzy rules with
:mod:`agents.fuzzy`: Gaussian sets P/N on e_p and e_v with centre ±c and width σ, the four
rules of Table 2 (in this sign convention: P∧P → U_P, N∧N → U_N, P∧N and N∧P → U_Z), product
t-norm and centre of gravity over singleton output centres (U_P, U_Z, U_N) = (+2a_u, 0, −2a_u).
With α = c e/σ² the Gaussians satisfy P/N = e^{2α}, and the four firing strengths give

    u = 2a_u (P_p P_v − N_p N_v) / ((P_p + N_p)(P_v + N_v))
      = 2a_u sinh(α + β) / (2 cosh α cosh β) = a_u (tanh α + tanh β),

so the rule form equals the closed form *exactly* when c/σ² = a. We take c = σ = 1/a
(P is centred where tanh reaches 0.76: 0.1 rad for a_ep = 10, 20 rad/s for a_ev = 0.05).
The inputs are clipped to |a e| ≤ 20, beyond which tanh is 1.0 in float64 anyway, so the
clipping changes nothing and keeps every Gaussian above underflow. The seed's own display
(two 2-rule systems, one per error, summed) is the same identity split in two.

Module: :mod:`~agents.lyapunov_pd.controller` (:class:`LyapunovFuzzyPD`, :func:`lyapunov_fuzzy_pd_law`).
"""

from agents.lyapunov_pd.controller import PAPER002_GAINS, SEED002_GAINS, TABLE2, LyapunovFuzzyPD, lyapunov_fuzzy_pd_law

__all__ = ["PAPER002_GAINS", "SEED002_GAINS", "TABLE2", "LyapunovFuzzyPD", "lyapunov_fuzzy_pd_law"]
