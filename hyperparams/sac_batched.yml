# SAC on the batched envs (fuzzy_envs.vector), rl-baselines3-zoo format; trained with the batched backend only:
#   python scripts/train_suite.py SAC Planar2Track-v0 --seed 0 --print      (see fuzzybench/rl_suite.py)
# 64 arms stepped as arrays; after every batched step (64 transitions) 8 gradient steps of 512 samples
# (a replay ratio of 1/8 per transition); the budget is wall time, not steps: n_timesteps is what fitted in
# about 6 minutes here at 64x64 with another training on the second core (~900 env steps/s: 300 k steps); at
# 256x256 the same 300 k steps take 19-23 min.
# A 300 k-step trial on Planar2Track-v0: held-out RMS 0.036 / 0.034 / 0.029 rad at 100 k / 200 k / 300 k (PD 0.052).
# Sweep on Planar2Track-v0 at the shipped budget (training seed 0, scored on PyBullet: RMS [rad] on 16 held-out
# episodes / the paper reference at the 0.205 kg payload; logs/sweep/sac/Planar2Track-v0/sweep.csv):
#   python scripts/sweep.py SAC Planar2Track-v0 --steps 300000 --trial base --trial g98 gamma:0.98 \
#       --trial lr3e4 learning_rate:0.0003 --trial n256 'policy_kwargs:dict(net_arch=[256, 256])'
#   base   (this entry)             0.0289 / 0.0380   456 s
#   g98    gamma 0.98               0.0508 / 0.0584   389 s
#   lr3e4  learning rate 3e-4       0.0424 / 0.0467   413 s
#   n256   256x256 networks         0.0178 / 0.0088   938 s (stopped at 150 k and resumed a session later; both
#                                                      halves shared the cores with other jobs)
# gamma 0.98 and lr 3e-4 are worse on both scores. 256x256 networks are better on both (-38 % / -77 %) at about twice
# the wall time: adopted for Planar2Track-v0 and DirectDrive2Track-v0 (their 6 shipped models retrained with them,
# 1119-1377 s each with another training on the second core, against 282-333 s at 64x64); ScaraTrack-v0 keeps 64x64
# (its trial below is worse on the paper step). Last batched-curve row, held-out / paper [rad], per
# training seed 0 / 1 / 2, 256x256 (64x64 before):
#   Planar2Track-v0       0.0222 / 0.0156   0.0202 / 0.0189   0.0313 / 0.0314   (0.0289 / 0.0366, 0.0328 / 0.0456,
#                                                                                 0.0435 / 0.0508)
#   DirectDrive2Track-v0  0.0583 / 0.178    0.105 / 0.202     0.0724 / 0.177    (0.120 / 0.285, 0.0869 / 0.449,
#                                                                                 0.0699 / 0.355)
# (models/*/curve.csv; the PyBullet scores are the README's.)
# The same trial on ScaraTrack-v0 (after the retraining; logs/sweep/sac/ScaraTrack-v0/sweep.csv):
#   python scripts/sweep.py SAC ScaraTrack-v0 --steps 300000 --trial n256 'policy_kwargs:dict(net_arch=[256, 256])'
#   n256   256x256 networks         0.121 / 0.211 / 0.211   1297 s   (held-out / paper at 4 kg / paper unloaded)
#   the shipped 64x64 s0            0.128 / 0.128 / 0.128            (sweep.score of models/sac/ScaraTrack-v0/s0)
# -5 % held-out, +65 % on the paper step: ScaraTrack keeps 64x64.
# Two more ScaraTrack-v0 trials at 64x64, for its weak paper step: slower target updates, and the error integral
# (baselines.rl.features) that would let the policy see a steady error:
#   python scripts/sweep.py SAC ScaraTrack-v0 --steps 300000 --trial t005 tau:0.005 --trial ei05 error_integral:0.5
#   t005   target update tau 0.005  0.124 / 0.085 / 0.086    482 s
#   ei05   error integral, 0.5 s    0.151 / 0.210 / 0.209    459 s
# t005 is -3 % held-out and -33 % on the paper step against the shipped s0, still ~4x PD (0.083 / 0.075), one seed:
# not adopted on that alone; the error integral does not help SAC here. (gamma 0.98 and lr 3e-4 were queued in the
# same command and stopped for time.)

Planar2Track-v0: &sac_batched
  n_envs: 64
  n_timesteps: !!float 3e5
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 1000000
  batch_size: 512
  learning_starts: 10000
  gamma: 0.95
  tau: 0.02
  train_freq: 1
  gradient_steps: 8
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[256, 256])"
  normalize: "dict(norm_obs=True, norm_reward=True)"
  env_wrapper:
    - gymnasium.wrappers.RescaleAction:
        min_action: -1.0
        max_action: 1.0
  monitor_kwargs: "dict(info_keywords=('error',))"

DirectDrive2Track-v0: *sac_batched
ScaraTrack-v0:
  <<: *sac_batched
  policy_kwargs: "dict(net_arch=[64, 64])"
