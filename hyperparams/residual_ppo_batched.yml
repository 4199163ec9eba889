# Residual PPO on the batched envs: a bounded correction (±20 % of the half actuator range, the residual
# wrapper's default fraction) added to a paper controller's input (baselines.rl.residual). Same settings as
# ppo_batched.yml; the RescaleAction maps [-1, 1] onto the correction box. Trained with
#   python scripts/train_suite.py ResidualPPO+FuzzyPD Planar2Track-v0 --seed 0     (see fuzzybench/rl_suite.py)
# gSDE's initial std exp(-2) = 0.14 of the correction range keeps early exploration close to the base.
# 20 M env steps per model (python scripts/train_suite.py FAMILY ENV --seed K), every shipped model 20 M from scratch
# by that command, two trainings at a time: over the fuzzy PD 21 min, over CTC 25-26 min, over SOFC 22-23 min
# (1343 / 1372 / 1409 s, the SOFC driven as one batched object, SelfOrganizingFuzzy.batch; the earlier models over
# SOFC, 3 M then continued to 20 M with --reopen and the SOFC called arm by arm, took 43-48 min).
# The shipped models over SOFC (with the dead zone of trial dz3 below), scored in every quick benchmark condition
# at 10 ms (PD = 1; 5 seeds per multi-seed condition; measured before commit b86ed00, when PD at 10 ms was the
# SCARA's 1 ms preset, chattering there: today's PD.from_env lowers its gains to 10 ms, so rerunning gives
# other values, the same ratios to SOFC to within the per-joint weighting) by
#   python scripts/score_conditions.py ScaraTrack-v0 SelfOrganizingFuzzy models/residual_ppo_sofc/ScaraTrack-v0/s0 \
#       models/residual_ppo_sofc/ScaraTrack-v0/s1 models/residual_ppo_sofc/ScaraTrack-v0/s2
#   condition (@10 ms)       SOFC     s0       s1       s2       (the models without the dead zone, s0, s1, s2)
#   paper reference          0.2216   0.0689   0.0469   0.0652   0.2687   0.1257   0.0922
#   nominal                  0.1696   0.0543   0.0376   0.0497   0.2020   0.0943   0.0693
#   payload 4 kg (unknown)   0.0772   0.0390   0.0993   0.0266   0.1059   0.0594   0.0258
#   plant +-20 %             0.2218   0.0596   0.0522   0.0824   0.1875   0.0896   0.0647
#   disturbance + noise      0.1875   0.0757   0.0632   0.0728   0.2390   0.1171   0.0920
#   random references        0.1662   0.1133   0.1236   0.0915   0.1132   0.1325   0.0975
# Better than SOFC in 17 of the 18 (seed, condition) pairs (-26 to -79 %); seed 1 is worse with the unknown 4 kg
# payload (+29 %). Without the dead zone 14 of 18 (seed 0 worse in the four on the paper step without a wrong plant,
# +19 to +37 %; then a steady offset while the step held still, 4.6 / 3.9 mrad against SOFC's 0.57 / 1.65; with
# the dead zone seed 0 holds 0.58 / 1.67 mrad, python scripts/evaluate.py --policy <s0> --env ScaraTrack-v0 --seeds 0
# --kw control_dt=0.01, ss_error_j*). Full length on PyBullet (sweep.score: held-out / paper step at 4 kg / paper step
# unloaded; SOFC 0.0354 / 0.00357 / 0.00552 rad): s0 0.0166 / 0.00241 / 0.00186, s1 0.0161 / 0.00574 / 0.00145,
# s2 0.0153 / 0.00214 / 0.00197 (seed 1 +61 % at 4 kg); without the dead zone s0 0.0157 / 0.00511 / 0.00495,
# s1 0.0156 / 0.00254 / 0.00224, s2 0.0160 / 0.00150 / 0.00211.
# Trials against the seed 0 loss of the entry without the dead zone. One, 20 M, training seed 0, the error
# integral and correction cost of the AFC entry:
#   python scripts/sweep.py ResidualPPO+SOFC ScaraTrack-v0 --steps 20000000 --trial ia1 error_integral:0.5 residual_cost:1.0
#   ia1   0.0239 / 0.00751 / 0.00831 (sweep.csv); quick conditions 0.390 / 0.297 / 0.133 / 0.291 / 0.332 / 0.0959
# worse than that s0 and than SOFC in five of six: not adopted (a trial with a cost of 5 was stopped).
# A second: a training family that also stands still (trajectory "random_steps", fuzzy_envs.tasks.joint_tracking:
# sines only / held steps only / both, targets within +-0.6 rad, holds 0.2-2 s), 20 M, training seed 0:
#   python scripts/sweep.py ResidualPPO+SOFC ScaraTrack-v0 --steps 20000000 --trial steps --env-kwargs trajectory:random_steps
#   steps 0.0204 / 0.0214 / 0.0132 (by sweep.score on this entry's kwargs; its own table
#         sweep_trajectory-random_steps.csv: held-out on random_steps 0.123, SOFC 0.144); quick conditions
#         1.148 / 0.843 / 0.402 / 0.830 / 0.982 / 0.184
# six times SOFC's error on the paper step (its held-out curve on the step 0.0036-0.022, never settling): at the
# step's hold its correction sits on its bound (-30 / +12 N*m, the SOFC countering with +30 / -12) with an offset of
# 18 / -27 mrad at 4 kg (that s0: 7 / 1 N*m, -4.1 / -5.0 mrad): not adopted. (Hold figures, the last 0.5 s of the
# paper step: python scripts/residual_hold.py <model folder> --payload 4.0; that s0 is git show
# 617956f:models/residual_ppo_sofc/ScaraTrack-v0/s0/<file>.)
# A third: the correction's dead zone (baselines.rl.residual.gate) at 30 % of its bound (9 / 3.6 N*m): seed 0 of
# the entry without it held 7.1 +- 9.0 N*m on joint 1 at the step's hold (scripts/residual_hold.py <that s0>
# --payload 0.0), which the SOFC countered with an offset; the shipped s0 with the dead zone applies 0.00 there.
#   python scripts/sweep.py ResidualPPO+SOFC ScaraTrack-v0 --steps 20000000 --trial dz3 residual_deadzone:0.3
#   python scripts/score_conditions.py ScaraTrack-v0 SelfOrganizingFuzzy logs/sweep/residual_ppo_sofc/ScaraTrack-v0/dz3
#   dz3   0.0166 / 0.00241 / 0.00186 (sweep.csv); quick conditions 0.0689 / 0.0543 / 0.0390 / 0.0596 / 0.0757 / 0.1133
# better than SOFC in all six (-32 to -73 %) and than that s0 in all six: adopted for the
# suite's SOFC entry (residual_deadzone=0.3, fuzzybench/rl_suite.py), its three seeds retrained from scratch.
# Sweep of the correction bound over SOFC (the residual at 3 M was worse than SOFC on its paper step):
#   python scripts/sweep.py ResidualPPO+SOFC ScaraTrack-v0 --steps 3000000 --trial f20 residual_fraction:0.2 \
#       --trial f10 residual_fraction:0.1 --trial f05 residual_fraction:0.05
# (logs/sweep/residual_ppo_sofc/ScaraTrack-v0/sweep.csv; training seed 0, scored on PyBullet: RMS [rad] on 16 held-out
# episodes / the paper step at the 4 kg payload; SOFC alone 0.035 / 0.0036):
#   f20  +-20 % (this entry; = the shipped s0's batched curve at 3 M)   0.0225 / 0.0066
#   f10  +-10 %                                                         0.0304 / 0.0068
#   f05  +-5 %                                                          0.0339 / 0.0042
# A smaller bound gives up the held-out gain (-36 % -> -3 %) without making the paper step no worse than SOFC
# (x1.83 -> x1.17): the bound is kept at 20 %.
# The same over CTC (worse than CTC on the unloaded paper reference; the sweep also scores paper_unloaded and CTC alone):
#   python scripts/sweep.py ResidualPPO+CTC DirectDrive2Track-v0 --steps 3000000 --trial f05 residual_fraction:0.05
# (logs/sweep/residual_ppo_ctc/DirectDrive2Track-v0/sweep.csv; RMS [rad]: held-out / paper at 0.5 kg / paper unloaded):
#   CTC alone (row base:CTC)                                               0.00450 / 0.00939 / 0.00206
#   f20  +-20 %, the shipped s0 at 20 M (sweep.score of its folder)        0.00205 / 0.00508 / 0.00603
#   f05  +-5 %, 3 M                                                        0.00304 / 0.00721 / 0.00400
# (the f20 row: python -c "from fuzzybench import rl_suite, sweep; e = 'DirectDrive2Track-v0'; print(sweep.score(
#   'models/residual_ppo_ctc/DirectDrive2Track-v0/s0', e, rl_suite.training_kwargs(e), 16))")
# A smaller bound shrinks the loss on the unloaded reference (x2.93 -> x1.94 of CTC) and gives up most of the gain
# at the payload (-46 % -> -23 %); no bound tried is no worse than CTC there: the bound is kept at 20 %.
# Three more ways to let the residual tell when CTC is right, each 3 M steps, training seed 0, same columns:
#   python scripts/sweep.py ResidualPPO+CTC DirectDrive2Track-v0 --steps 3000000 --trial c20 residual_cost:0.2 \
#       --trial s8 frame_stack:8 --trial s32 frame_stack:32
#   python scripts/sweep.py ResidualPPO+CTC DirectDrive2Track-v0 --steps 3000000 --trial w20 \
#       --env-kwargs trajectory:random_wide        (its own table: sweep_trajectory-random_wide.csv)
#   c20  correction cost 0.2 per step at the full bound                   0.00278 / 0.00782 / 0.00637
#   s8   the last 8 observations (80 ms of history)                       0.00236 / 0.00392 / 0.00582
#   s32  the last 32 observations (320 ms)                                0.00365 / 0.00433 / 0.00481
#   w20  trained on random_wide (covers the paper reference's speeds)     0.00626* / 0.00586 / 0.00691
#   (* held-out on random_wide at 0.5 kg, where CTC alone scores 0.0105)
# None is no worse than CTC on the unloaded paper reference (x2.3-3.4). The residual's error there is about its error
# at the 0.5 kg payload (0.0048-0.0069 vs 0.0039-0.0078 rad), as for CTC given the mean payload's model (0.25 kg of
# the training's U(0, 0.5 kg)): 0.00449 unloaded / 0.00401 at 0.5 kg, by
#   python -c "import gymnasium as gym, fuzzy_envs; from baselines.joint_control import ComputedTorque as C; from
#   fuzzy_envs.evaluation import evaluate; from baselines.rl.training import curve_metric as m; E='DirectDrive2Track-v0';
#   M=gym.make(E, control_dt=0.01, payload_kg=0.25).unwrapped.nominal_model(include_payload=True); print([m(evaluate(
#   lambda e: C.from_env(e, model=M), E, [0], control_dt=0.01, payload_kg=p)) for p in (0.0, 0.5)])"
# The correction compensates a payload it cannot tell from the observations (not with 80-320 ms of history, not
# with a price on it, not with references at the paper's speeds): one that is not there costs what one that is
# there saves. The shipped entry stays as it is; "no worse than the base on unseen references" is not met over CTC.
# An estimate in the observation: the leaky integral of the tracking error (key error_integral: its time constant
# [s], baselines.rl.features; with the model right the error averages to ~0, with a payload it has a bias), alone and
# with a correction cost (3 M, training seed 0, same columns; the random_wide rows in sweep_trajectory-random_wide.csv,
# held-out there on random_wide, CTC 0.0105):
#   python scripts/sweep.py ResidualPPO+CTC DirectDrive2Track-v0 --steps 3000000 --trial i05 error_integral:0.5 \
#       --trial i20 error_integral:2.0 --trial ic05 error_integral:0.5 residual_cost:0.2 \
#       --trial ic1 error_integral:0.5 residual_cost:1.0 --trial ic5 error_integral:0.5 residual_cost:5.0 \
#       --trial ic10 error_integral:0.5 residual_cost:10.0 --trial ic20 error_integral:0.5 residual_cost:20.0 \
#       --trial icj error_integral:0.5 residual_cost:1.0 'residual_fraction:[0.2,0.05]' --trial c5 residual_cost:5.0
#   python scripts/sweep.py ResidualPPO+CTC DirectDrive2Track-v0 --steps 3000000 --env-kwargs trajectory:random_wide \
#       --trial iw05 error_integral:0.5 --trial icw05 error_integral:0.5 residual_cost:0.2 \
#       --trial icw1 error_integral:0.5 residual_cost:1.0 --trial icw5 error_integral:0.5 residual_cost:5.0
#   i05   integral, tau 0.5 s                                             0.00198 / 0.00891 / 0.00465
#   i20   integral, tau 2 s                                               0.00205 / 0.00992 / 0.00643
#   ic05  tau 0.5 s, cost 0.2                                             0.00221 / 0.00789 / 0.00360
#   ic1   tau 0.5 s, cost 1                                               0.00268 / 0.00743 / 0.00309
#   ic5   tau 0.5 s, cost 5                                               0.00361 / 0.00863 / 0.00230
#   ic10  tau 0.5 s, cost 10                                              0.00392 / 0.00922 / 0.00215
#   ic20  tau 0.5 s, cost 20                                              0.00416 / 0.00928 / 0.00210
#   icj   tau 0.5 s, cost 1, bound 20 % / 5 % (joint 1 / joint 2)         0.00364 / 0.00850 / 0.00245
#   c5    cost 5, no integral                                             0.00407 / 0.00860 / 0.00268
#   iw05  tau 0.5 s, random_wide                                          0.00672* / 0.00486 / 0.00365
#   icw05 tau 0.5 s, cost 0.2, random_wide                                0.00625* / 0.00462 / 0.00332
#   icw1  tau 0.5 s, cost 1, random_wide                                  0.00655* / 0.00497 / 0.00259
#   icw5  tau 0.5 s, cost 5, random_wide                                  0.00838* / 0.00733 / 0.00236
# The integral helps at every cost tried (c 0.2: 0.00360 vs 0.00637 unloaded; c 5: 0.00230 vs 0.00268, and -11 %
# held-out), and the cost trades the gain where CTC's model is wrong for the loss where it is right: -56 % held-out /
# +126 % unloaded without a cost, -20 % / +12 % at c 5, -8 % / +2 % at c 20. No seed-0 trial is no worse than CTC on
# the unloaded paper reference (one seed of three at c 20 is, below); the loss shrinks as the correction shrinks
# towards zero (the base itself). Unloaded, i05
# reduces joint 1's RMS error (0.00239 vs CTC's 0.00309 rad) and raises joint 2's (0.00691 vs 0.00103; joint 2's
# +-3 N*m bound acts on a 0.102 kg*m^2 inertia), by
#   python -c "from baselines.rl.residual import ResidualPolicy as R; from fuzzybench.policies import policy_factory as
#   P; from fuzzy_envs.evaluation import evaluate as ev; E='DirectDrive2Track-v0'; F='logs/sweep/residual_ppo_ctc/'+E+
#   '/i05'; print([ev(p, E, [0], control_dt=0.01, payload_kg=0.0)[['rms_j1','rms_j2']].values for p in (P('CTC'),
#   lambda e: R.load(F, e))])"
# Seeds and budget (python scripts/sweep.py ... --seed K --trial ic20sK error_integral:0.5 residual_cost:20.0 --trial
# ic5sK error_integral:0.5 residual_cost:5.0, K = 1, 2; and --steps 20000000 --trial ic5L error_integral:0.5
# residual_cost:5.0), against CTC, held-out / paper at 0.5 kg / paper unloaded:
#   cost 20, seeds 0 / 1 / 2    -7.6 / -1.2 / +1.9 %    -7.6 / -1.7 / -0.3 %    -7.5 / -3.2 / +3.1 %
#   cost 5,  seeds 0 / 1 / 2    -19.9 / -8.1 / +11.4 %  -19.7 / -7.0 / +9.7 %   -20.4 / -12.8 / +10.6 %
#   cost 5, seed 0, 20 M        -19.0 / -9.6 / +12.4 %  (1920 s: the 3 M trade-off, unchanged)
# The shipped entry was then unchanged (20 M, no integral, no cost): no variant was no worse than CTC unloaded on
# every seed (until the nominal mixture below).
# Which randomisation costs the unloaded reference (ic5's settings, 3 M, seed 0; each its own table):
#   python scripts/sweep.py ResidualPPO+CTC DirectDrive2Track-v0 --steps 3000000 --env-kwargs plant_perturbation:0.0 \
#       --trial np5 error_integral:0.5 residual_cost:5.0     (sweep_plant_perturbation-0.0.csv)
#   python scripts/sweep.py ResidualPPO+CTC DirectDrive2Track-v0 --steps 3000000 --env-kwargs payload_kg:0.0 \
#       --trial pl5 error_integral:0.5 residual_cost:5.0     (sweep_payload_kg-0.0.csv; its paper column is unloaded)
#   np5  no plant +-20 % in training        0.00367 / 0.00850 / 0.00230   (ic5 0.00361 / 0.00863 / 0.00230)
#   pl5  no payload in training             held-out (unloaded) 0.00236, CTC 0.00254; paper unloaded 0.00217
# The plant randomisation changes little (+11.8 % unloaded, ic5 +11.4 %); without the payload the loss unloaded is +5.3 %
# (0.00217 vs 0.00206) and is not gone. The same with the disturbance and the sensor noise off too (--env-kwargs
# torque_disturbance:0.0 sensor_noise:0.0, with and without payload_kg:0.0; trials dn5, pdn5, their own tables):
#   dn5  payload, no disturbance / noise    0.00312* / 0.00874 / 0.00223  (* CTC 0.00377 there): unloaded +8.1 %
#   pdn5 plant +-20 % only                  held-out (unloaded, no noise) 0.000807, CTC 0.000892; paper 0.00203 (-1.4 %)
# Trained on the plant randomisation alone the residual is no worse than CTC on the unloaded paper reference; the
# payload and the disturbance / noise each cost it there — the randomisation the issue asks for is what the
# correction cannot tell apart from CTC's model being right.
# The same over AFC (3 M, training seed 0; the AFC entry was then this file's, and its 20 M models, shipped until
# commit 878e970, are worse than AFC with the unknown payload and on the random references; "shipped s0" below is
# that model, git show 878e970:models/residual_ppo_afc/DirectDrive2Track-v0/s0/model.zip etc.), scored in every
# quick benchmark condition at 10 ms by scripts/score_conditions.py (the leaderboard's score, PD = 1; 5 seeds per
# multi-seed condition):
#   python scripts/sweep.py ResidualPPO+AFC DirectDrive2Track-v0 --steps 3000000 \
#       --trial ia1 error_integral:0.5 residual_cost:1.0 --trial ia5 error_integral:0.5 residual_cost:5.0
#   python scripts/score_conditions.py DirectDrive2Track-v0 AdaptiveFuzzyCTC \
#       models/residual_ppo_afc/DirectDrive2Track-v0/s0 logs/sweep/residual_ppo_afc/DirectDrive2Track-v0/ia1 \
#       logs/sweep/residual_ppo_afc/DirectDrive2Track-v0/ia5
#   condition (@10 ms)        AFC      shipped s0 (20 M)   ia1 (3 M)   ia5 (3 M)
#   paper reference           0.1117   0.0771              0.0958      0.1071
#   nominal                   0.1106   0.0918              0.1072      0.1066
#   payload 0.5 kg (unknown)  0.0493   0.0536              0.0491      0.0487
#   plant +-20 %              0.1493   0.1125              0.1280      0.1445
#   disturbance + noise       0.1522   0.1235              0.1394      0.1455
#   random references         0.0531   0.0644              0.0480      0.0513
# (sweep columns held-out / paper at 0.5 kg / paper unloaded: AFC 0.00692 / 0.00554 / 0.0157; ia1 0.00592 / 0.00542
# / 0.0137; ia5 0.00662 / 0.00556 / 0.0136.) With the integral and a cost of 1, one training seed at 3 M is better
# than AFC in all six conditions (-0.4 % with the payload to -14 %), where the shipped 20 M s0 is worse in two;
# its gains elsewhere are smaller than s0's. Adopted for the AFC entry (3 seeds x 20 M): residual_ppo_afc_batched.yml,
# whose table scores the shipped models.
# A mixture of nominal training episodes over CTC (the batched env's nominal_fraction f: with probability f an
# episode has payload 0, unscaled links, no disturbance and no noise, on its random reference; the rest as before;
# ic5's settings, 3 M, seed 0; each f its own table sweep_nominal_fraction-<f>.csv; residual_deadzone: the correction
# dead zone of baselines.rl.residual):
#   python scripts/sweep.py ResidualPPO+CTC DirectDrive2Track-v0 --steps 3000000 --env-kwargs nominal_fraction:0.9 \
#       --trial nf9c5 error_integral:0.5 residual_cost:5.0        (and f 0.25 / 0.5 / 0.75, cost 10, dead zone 0.2 / 0.4)
#   python scripts/score_conditions.py DirectDrive2Track-v0 CTC logs/sweep/residual_ppo_ctc/DirectDrive2Track-v0/nf9c5
#   trial     f     cost  dead zone   held-out / paper at 0.5 kg / paper unloaded    score vs CTC: paper / nominal /
#                                                                                    payload / plant / dist. / random
#   CTC                               0.00450 / 0.00939 / 0.00206
#   nf25c5    0.25  5                 0.00361 / 0.00863 / 0.00219                    +4.4 / +3.3 / -7.7 / +0.5 / +0.5 / +0.8 %
#   nf5c5     0.5   5                 0.00360 / 0.00884 / 0.00215                    +2.6 / +2.0 / -5.4 / 0.0 / -0.7 / -0.4 %
#   nf5c10    0.5   10                0.00400 / 0.00919 / 0.00209                    +0.4 / +0.3 / -2.3 / -0.5 / -0.7 / -0.4 %
#   nf5c5z2   0.5   5     0.2         0.00416 / 0.00921 / 0.00207
#   nf5c5z4   0.5   5     0.4         0.00446 / 0.00942 / 0.00206
#   nf75c5    0.75  5                 0.00373 / 0.00895 / 0.00209                    +0.7 / +0.7 / -4.6 / -1.4 / -1.4 / -1.5 %
#   nf75c10   0.75  10                0.00395 / 0.00908 / 0.00210                    +3.1 / +2.7 / -3.0 / +1.3 / +0.6 / -0.3 %
#   nf9c5     0.9   5                 0.00372 / 0.00937 / 0.00201                    -3.4 / -2.5 / -0.4 / -3.2 / -2.4 / -1.6 %
#   nf9c1     0.9   1                 0.00281 / 0.00785 / 0.00266                    +28.0 / +22.7 / -17.5 / +11.7 / +6.1 / -2.6 %
# (score columns: the leaderboard's score of each quick condition at 10 ms, PD = 1, relative to CTC's
# 0.0271 / 0.0300 / 0.0783 / 0.0366 / 0.0423 / 0.0265.) Nominal episodes shrink the unloaded loss (ic5 +11.4 % ->
# +4.2 % at f 0.5 -> -2.7 % at f 0.9) and keep most of the held-out gain (-20 % -> -17 %); the dead zone gives up
# the held-out gain faster than it closes the unloaded gap. nf9c5 is better than CTC in all six conditions (by
# 0.4-3.4 %: small, and at the payload almost nothing where the shipped 20 M model without a mixture was -48 %):
# adopted for the suite's CTC entry (fuzzybench/rl_suite.py). At f 0.9 a cost of 1 (nf9c1, for comparison) keeps
# more of the gain at the payload and loses unloaded again (+29 %): the mixture works with the price, not alone.
# The shipped models (3 training seeds x 20 M from scratch, 25-26 min each two at a time; python
# scripts/train_suite.py ResidualPPO+CTC DirectDrive2Track-v0 --seed K), the sweep's columns by
# sweep.score(folder, env, rl_suite.training_kwargs(env), 16) and the score columns by
#   python scripts/score_conditions.py DirectDrive2Track-v0 CTC models/residual_ppo_ctc/DirectDrive2Track-v0/s0 \
#       models/residual_ppo_ctc/DirectDrive2Track-v0/s1 models/residual_ppo_ctc/DirectDrive2Track-v0/s2
#   s0        0.00382 / 0.00909 / 0.00193 (-15.1 / -3.2 / -6.4 %)        -7.6 / -5.4 / -3.4 / -4.7 / -2.2 / -1.8 %
#   s1        0.00367 / 0.00884 / 0.00207 (-18.6 / -5.9 / +0.25 %)       -3.2 / -1.3 / -5.7 / -1.4 / -0.8 / -1.5 %
#   s2        0.00385 / 0.00941 / 0.00204 (-14.4 / +0.18 / -1.1 %)       -3.3 / -1.8 / -0.4 / -2.4 / -2.3 / -1.5 %
# Every seed is better than CTC in all six benchmark conditions (quick, 4 s episodes); on the full-length paper
# reference s1 is level with CTC unloaded (+0.25 %) and s2 at 0.5 kg (+0.18 %), the others better.

Planar2Track-v0: &residual_ppo_batched
  n_envs: 1024
  n_timesteps: !!float 20e6
  policy: 'MlpPolicy'
  n_steps: 16
  batch_size: 4096
  n_epochs: 10
  gamma: 0.95
  gae_lambda: 0.95
  learning_rate: !!float 1e-3
  clip_range: 0.2
  ent_coef: 0.0
  use_sde: True
  sde_sample_freq: 4
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  normalize: "dict(norm_obs=True, norm_reward=True)"
  env_wrapper:
    - gymnasium.wrappers.RescaleAction:
        min_action: -1.0
        max_action: 1.0
  monitor_kwargs: "dict(info_keywords=('error',))"

DirectDrive2Track-v0: *residual_ppo_batched     # over CTC; over AFC: residual_ppo_afc_batched.yml
ScaraTrack-v0: *residual_ppo_batched
