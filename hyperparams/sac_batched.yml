# SAC on the batched envs (fuzzy_envs.vector), rl-baselines3-zoo format; trained with the batched backend only:
#   python scripts/train_suite.py SAC Planar2Track-v0 --seed 0 --print      (see fuzzybench/rl_suite.py)
# 64 arms stepped as arrays; after every batched step (64 transitions) 8 gradient steps of 512 samples
# (a replay ratio of 1/8 per transition); the budget is wall time, not steps: n_timesteps is what fits in
# about 6 minutes here with another training on the second core (~900 env steps/s: 300 k steps).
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
# the wall time: not adopted yet, since the 9 shipped SAC models would have to be retrained (about 70 min here) and
# only Planar2Track was tried; the entry stays 64x64 until then.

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
  policy_kwargs: "dict(net_arch=[64, 64])"
  normalize: "dict(norm_obs=True, norm_reward=True)"
  env_wrapper:
    - gymnasium.wrappers.RescaleAction:
        min_action: -1.0
        max_action: 1.0
  monitor_kwargs: "dict(info_keywords=('error',))"

DirectDrive2Track-v0: *sac_batched
ScaraTrack-v0: *sac_batched
