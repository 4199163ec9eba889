# Residual PPO over the AFC (seed 001's adaptive fuzzy computed torque) on the batched DirectDrive2Track-v0: the
# settings of residual_ppo_batched.yml plus the leaky integral of the tracking error in the observation
# (error_integral: its time constant [s], baselines.rl.features). The suite entry (fuzzybench/rl_suite.py) adds a
# correction cost of 1 per step at the full bound (--residual-cost 1.0, baselines.rl.residual). Trained with
#   python scripts/train_suite.py ResidualPPO+AFC DirectDrive2Track-v0 --seed K       (K = 0, 1, 2)
# Why these two: the trial ia1 of residual_ppo_batched.yml (3 M, seed 0) was better than AFC in all six quick
# benchmark conditions, where the earlier entry (no integral, no cost; 20 M) was worse than AFC with the unknown
# payload and on the random references (its table there).
# The shipped models: 3 training seeds x 20 M env steps from scratch, 1886-1907 s each with AFC called arm by arm
# (two trainings at a time); s0 retrained with AFC driven as one batched object (AdaptiveFuzzyCTC.batch) in 1460 s
# to the same policy, optimiser and VecNormalize tensors (the zip's start time and episode-info buffer differ),
# scored in every quick benchmark condition at 10 ms (the leaderboard's score, PD = 1; 5 seeds per multi-seed
# condition) by
#   python scripts/score_conditions.py DirectDrive2Track-v0 AdaptiveFuzzyCTC models/residual_ppo_afc/DirectDrive2Track-v0/s0 \
#       models/residual_ppo_afc/DirectDrive2Track-v0/s1 models/residual_ppo_afc/DirectDrive2Track-v0/s2
#   condition (@10 ms)        AFC      s0       s1       s2       (the earlier entry's s0, 20 M, at commit 878e970)
#   paper reference           0.1117   0.0970   0.0942   0.1061   0.0771
#   nominal                   0.1106   0.1010   0.1064   0.1057   0.0918
#   payload 0.5 kg (unknown)  0.0493   0.0480   0.0481   0.0479   0.0536
#   plant +-20 %              0.1493   0.1337   0.1325   0.1321   0.1125
#   disturbance + noise       0.1522   0.1433   0.1453   0.1385   0.1235
#   random references         0.0531   0.0496   0.0478   0.0488   0.0644
# Every seed is better than AFC in every condition (-2.4 % with the payload to -16 % on the paper reference); the
# earlier entry's models were better by more on the paper, nominal, plant and disturbance tasks and worse in two.
DirectDrive2Track-v0:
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
  error_integral: 0.5
  env_wrapper:
    - gymnasium.wrappers.RescaleAction:
        min_action: -1.0
        max_action: 1.0
  monitor_kwargs: "dict(info_keywords=('error',))"
