"""Indirect adaptive fuzzy computed-torque control (AFC) of seed 004 (Llama, Kelly, Santibáñez, Centeno).

The robot ``M(q)q̈ + C(q,q̇)q̇ + g(q) + f(q̇) = τ`` (2.1) is rewritten as ``q̈ = F(q,q̇) + G(q,q̇)τ``
(3.3) with ``F = −M⁻¹(Cq̇ + g + f)`` [rad/s²] and ``G = M⁻¹``, so ``G⁻¹ = M`` [kg·m²]. Fuzzy systems
estimate F and G⁻¹ and the control is the computed torque with the estimates (3.4)::

    τ = Ĝ⁻¹(q, q̇ | θ_g) [q̈_d + K_v q̃̇ + K_p q̃ − F̂(q, q̇ | θ_f)],     q̃ = q_d − q.

**Fuzzy systems** (eqs. 3.9–3.16, section 4.2). Every system has two inputs with five triangular
sets NB, NS, ZE, PS, PB (shouldered ends; memberships of each input sum to 1, so the centre-average
denominator is 1 and at most four of the 25 product rules fire), singleton consequents θ (the
adaptive parameters, in the order of Table 3.1) and centre-average defuzzification:
``y = Σ_r θ_r ξ_r(x)``, ξ_r = μ_i(x_1)·ν_j(x_2). Partitions: q ∈ {−60, −30, 0, 30, 60}°,
q̇ ∈ {−180, −60, 0, 60, 180} °/s. F̂_1, F̂_2 take (q1, q2); Ĝ⁻¹_11, Ĝ⁻¹_12 = Ĝ⁻¹_21, Ĝ⁻¹_22 take
(q2, q̇2): five systems. The rule base is :class:`agents.fuzzy.GridRuleBase` over
:func:`agents.fuzzy.uniform_triangular` variables (:meth:`AdaptiveFuzzyCTC.fuzzy_systems` builds the
equivalent :class:`~agents.fuzzy.SugenoSystem` objects); ``predict`` evaluates the same systems on
the two active sets per input only, with scalar arithmetic, because only 4 of 25 rules fire
(inside ±60° / ±180 °/s; fewer on the shoulders).

**Update laws.** With P = [[K_p + εK_v, εI], [εI, I]] (3.21) the Lyapunov equation gives
Q = −(AᵀP + PA) = diag(2εK_p, 2(K_v − ε)) > 0 for 0 < ε < min K_v, and the weighted error that
enters every law is s = ε q̃ + q̃̇ [rad/s]. Eq. (3.23) is used as published::

    θ̇_f,i = −γ_f,i · s_i · ξ(q1, q2)                                         [rad/s³]

The seed's (3.24), θ̇_g,ij = −γ_ij s_i ξ τ_j, is derived for fuzzy systems approximating G = M⁻¹
(the error term (Ĝ − G)τ of (3.17)); the seed's own experiment (section 4.2) and this project's SPEC
instead let the systems approximate **G⁻¹ = M** directly. Repeating the step from (3.20) to (3.22)
for that parametrisation, the error term is M⁻¹(M − Ĝ⁻¹)w with w = q̈_d + K_v q̃̇ + K_p q̃ − F̂ the
commanded acceleration; replacing the unknown M⁻¹ by a positive diagonal absorbed into γ_g gives::

    θ̇_g,ij = +γ_g,ij · s_i · w_j · ξ(q2, q̇2),   θ̇_g,12 = γ_g,12 (s_1 w_2 + s_2 w_1) ξ / 2

(the sign flips because G⁻¹, not G, is estimated; the symmetric entry takes the mean of both
gradients). This is a deviation from the printed (3.24) and is not covered by the seed's proof; the
projection below is what keeps the parameters bounded. ``estimate="G"`` runs the seed's theory
literally instead: the systems approximate G = M⁻¹, the 2×2 estimate is inverted for (3.4), and
θ̇_g,ij = −γ_ij s_i τ_j ξ (3.24) (symmetric entry: mean of both gradients). Laws are integrated
by forward Euler at the control period ``control_dt`` (2.5 ms on the CICESE arm).

**Projection** (not in the seed). After each step F̂'s singletons are clipped to ±``f_bound``, and
every active rule's symmetric 2×2 matrix [[θ11, θ12], [θ12, θ22]] is projected (eigenvalue
clipping, the Frobenius projection) onto λ ∈ [``ginv_eig_min``, ``ginv_eig_max``]. Ĝ⁻¹ is a convex
combination of those rule matrices, so it stays symmetric positive definite with the same
eigenvalue bounds. When ``freeze_on_saturation`` and the torque is clipped to the actuator bound,
the parameters are not updated that period (the law assumes the commanded torque acts).

**No model parameter used.** Initial θ: F̂ ≡ ``f0`` = 0 and Ĝ⁻¹ ≡ diag(u_max,i / ``a_design``),
a crude inertia guess from the action bounds and a design acceleration a_design = 100 rad/s²
(direct_drive2: diag(1.5, 0.15) kg·m²; the seed model's M has M11 ∈ [2.18, 2.52], M22 = 0.102).
Gains default to K_p = 1500 s⁻², K_v = 77.5 s⁻¹ (critically damped, ω_n ≈ 39 rad/s, the same as the
project's CTC preset for this arm, for a like-for-like comparison) and ε = 10 s⁻¹. The seed gives
none of these values. γ_f = 5000 s⁻²: for a constant F error the linearised loop per joint is
λ³ + K_v λ² + (K_p + γ)λ + γε with γ = γ_f Σξ² ≤ γ_f; γ_f = 5000 gives roots −8.45 and
−34.5 ± 68.7j (ζ ≈ 0.45, ω_n = 77 rad/s), 20000 gives ζ = 0.24 (``numpy.roots``): 5000 keeps the
loop well damped even where one rule carries the whole weight (Σξ² = 1).
γ_g = (0.2, 0.02, 0.02) kg·m²·s² — γ_g,ii / Ĝ⁻¹_ii,0 ≈ 0.13 s² for both joints — lets the inertia
estimates move slowly next to F̂ (they are the riskier ones: they scale the whole torque).
On ``DirectDrive2Track-v0`` (paper plant, 10 s, seed 0) this gives L2[q̃] = 0.293°
(``estimate="G"``: 0.288°); γ = 0 (no adaptation) gives 1.03° (``scripts/reproduce.py --paper 004``).

**State.** The policy is stateful (its θ) and drives one plant: it takes one observation
``(obs_dim,)`` or ``(1, obs_dim)``, and a larger batch raises ``ValueError``. ``reset()`` restores
the initial θ unless ``warm_start=True``. ``batch(N)`` gives N independent copies as one object
(:class:`~agents.adaptive_ctc.batch.AdaptiveFuzzyCTCBatch`, one plant per row of an ``(N, obs_dim)`` batch, each
row bit for bit a per-plant instance), for residual RL on the batched envs.

Modules: :mod:`~agents.adaptive_ctc.sets` (the NB..PB input partitions, argument checks),
:mod:`~agents.adaptive_ctc.controller` (:class:`AdaptiveFuzzyCTC`), :mod:`~agents.adaptive_ctc.batch` (its batch).
"""

from agents.adaptive_ctc.controller import G_NAMES, Q_CENTRES_DEG, QD_CENTRES_DEG_S, AdaptiveFuzzyCTC
from agents.adaptive_ctc.sets import memberships

__all__ = ["G_NAMES", "QD_CENTRES_DEG_S", "Q_CENTRES_DEG", "AdaptiveFuzzyCTC", "memberships"]
