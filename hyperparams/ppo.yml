# PPO hyperparameters in rl-baselines3-zoo format (top-level keys = env ids of fuzzy_envs).
# Valid for:  python -m rl_zoo3.train --algo ppo --env Planar2Track-v0 --gym-packages fuzzy_envs \
#               --conf-file hyperparams/ppo.yml --vec-env subproc --env-kwargs control_dt:0.01
# and for:    python scripts/train.py --algo ppo --env Planar2Track-v0 --env-kwargs control_dt:0.01
# Action repeat is the env's control period passed as an env kwarg (zoo: --env-kwargs), see sac.yml.
# 4 envs in parallel (SubprocVecEnv), rollouts of 4 x 512 steps, small networks.
# Batched simulation (fuzzy_envs.vector, tracking/Reach/PathTrack ids; README "Batched simulation"):
#   python scripts/train.py --algo ppo --env Planar2Track-v0 --env-kwargs control_dt:0.01 \
#       --backend batched --n-envs 256 --hyperparams n_steps:8    # the same 2048-step rollouts
# An entry may also set `backend: batched` (with `n_envs: 256`): scripts/train.py reads it, rl_zoo3 would
# hand it to PPO() and fail, so the shipped entries leave it out (tests/baselines/test_rl.py runs the zoo).

Planar2Track-v0:
  n_envs: 4
  n_timesteps: 200000
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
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

DirectDrive2Track-v0:
  n_envs: 4
  n_timesteps: 200000
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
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

ScaraTrack-v0:
  n_envs: 4
  n_timesteps: 200000
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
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

# Seed-000 kinematic arms (20 ms control, joint-increment actions) and the seed-001 wire digger:
# untuned starting points with the same settings as above. For HER on a reach id pass
# --env-kwargs goal_conditioned:True (the Dict observation switches SAC/TD3 to HerReplayBuffer).
# WireDigger ids step at 1 ms (~23 ms wall per step): pass e.g. --env-kwargs control_dt:0.01.

Planar2Reach-v0:
  n_envs: 4
  n_timesteps: 200000
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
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

Planar4Reach-v0:
  n_envs: 4
  n_timesteps: 200000
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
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

Arm7Reach-v0:
  n_envs: 4
  n_timesteps: 200000
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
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

Planar2PathTrack-v0:
  n_envs: 4
  n_timesteps: 200000
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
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

Planar4PathTrack-v0:
  n_envs: 4
  n_timesteps: 200000
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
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

Arm7PathTrack-v0:
  n_envs: 4
  n_timesteps: 200000
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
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

WireDiggerTrack-v0:
  n_envs: 4
  n_timesteps: 200000
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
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

WireDiggerDig-v0:
  n_envs: 4
  n_timesteps: 200000
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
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
