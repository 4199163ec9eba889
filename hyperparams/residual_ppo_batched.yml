# Residual PPO on the batched envs: a bounded correction (±20 % of the half actuator range, the residual
# wrapper's default fraction) added to a paper controller's input (baselines.rl.residual). Same settings as
# ppo_batched.yml; the RescaleAction maps [-1, 1] onto the correction box. Trained with
#   python scripts/train_suite.py ResidualPPO+FuzzyPD Planar2Track-v0 --seed 0     (see fuzzybench/rl_suite.py)
# gSDE's initial std exp(-2) = 0.14 of the correction range keeps early exploration close to the base.
# 20 M env steps per model. Over the fuzzy PD and CTC the shipped models were trained 3 M, then continued to 20 M
# (train_suite.py --reopen); over AFC and SOFC they are still the 3 M models: fuzzybench/rl_suite.py gives those two
# entries n_timesteps = 3 M (their retraining command passes --n-timesteps 3000000; see models/README.md).
# Sweep of the correction bound over SOFC (the one base the residual is worse than on its paper reference):
#   python scripts/sweep.py ResidualPPO+SOFC ScaraTrack-v0 --steps 3000000 --trial f20 residual_fraction:0.2 \
#       --trial f10 residual_fraction:0.1 --trial f05 residual_fraction:0.05
# (logs/sweep/residual_ppo_sofc/ScaraTrack-v0/sweep.csv; training seed 0, scored on PyBullet: RMS [rad] on 16 held-out
# episodes / the paper step at the 4 kg payload; SOFC alone 0.035 / 0.0036):
#   f20  +-20 % (this entry; = the shipped s0's batched curve)   0.0225 / 0.0066
#   f10  +-10 %                                                  0.0304 / 0.0068
#   f05  +-5 %                                                   0.0339 / 0.0042
# A smaller bound gives up the held-out gain (-36 % -> -3 %) without making the paper step no worse than SOFC
# (x1.83 -> x1.17): the bound is kept at 20 %.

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

DirectDrive2Track-v0: *residual_ppo_batched
ScaraTrack-v0: *residual_ppo_batched
