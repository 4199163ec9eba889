# SAC hyperparameters in rl-baselines3-zoo format (top-level keys = env ids of fuzzy_envs).
# Valid for:  python -m rl_zoo3.train --algo sac --env Planar2Track-v0 --gym-packages fuzzy_envs \
#               --conf-file hyperparams/sac.yml --env-kwargs control_dt:0.01
# and for:    python scripts/train.py --algo sac --env Planar2Track-v0 --env-kwargs control_dt:0.01
# Action repeat is the env's own control period, passed as an env kwarg (zoo: --env-kwargs),
# because the zoo's YAML has no env_kwargs key: control_dt 10 ms = 20 physics steps of 0.5 ms on
# planar2 (10 actuator-level steps of its 1 ms paper rate), 4 on direct_drive2 (2.5 ms), 10 on scara (1 ms).
# Small networks and train_freq 8 / gradient_steps 4 (0.5 gradient steps per env step); the
# Planar2Track-v0 entry uses 30k steps and gradient_steps 2 (0.25 per env step) to stay inside
# ~15 min on the shared 2-core machine (67-390 env steps/s measured). The shipped residual model
# uses this entry as is; the shipped pure SAC adds -n 90000 and norm_reward=True on the command
# line (without reward normalisation SAC learned far slower here; see models/README.md).
# Batched simulation (fuzzy_envs.vector, tracking/Reach/PathTrack ids): add --backend batched --n-envs N
# to scripts/train.py (train_freq/gradient_steps count per vectorised step, so scale them with N). An
# entry may also set `backend: batched`: scripts/train.py reads it, rl_zoo3 would hand it to SAC()
# and fail, so the shipped entries leave it out.

Planar2Track-v0:
  n_timesteps: 30000
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  learning_starts: 1000
  gamma: 0.98
  tau: 0.02
  train_freq: 8
  gradient_steps: 2
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64])"
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_wrapper:
    - gymnasium.wrappers.RescaleAction:
        min_action: -1.0
        max_action: 1.0
  monitor_kwargs: "dict(info_keywords=('error',))"

DirectDrive2Track-v0:
  n_timesteps: 60000
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.98
  tau: 0.02
  train_freq: 8
  gradient_steps: 4
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64])"
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_wrapper:
    - gymnasium.wrappers.RescaleAction:
        min_action: -1.0
        max_action: 1.0
  monitor_kwargs: "dict(info_keywords=('error',))"

ScaraTrack-v0:
  n_timesteps: 60000
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.98
  tau: 0.02
  train_freq: 8
  gradient_steps: 4
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64])"
  normalize: "dict(norm_obs=True, norm_reward=False)"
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
  n_timesteps: 60000
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.98
  tau: 0.02
  train_freq: 8
  gradient_steps: 4
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64])"
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_wrapper:
    - gymnasium.wrappers.RescaleAction:
        min_action: -1.0
        max_action: 1.0
  monitor_kwargs: "dict(info_keywords=('error',))"

Planar4Reach-v0:
  n_timesteps: 60000
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.98
  tau: 0.02
  train_freq: 8
  gradient_steps: 4
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64])"
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_wrapper:
    - gymnasium.wrappers.RescaleAction:
        min_action: -1.0
        max_action: 1.0
  monitor_kwargs: "dict(info_keywords=('error',))"

Arm7Reach-v0:
  n_timesteps: 60000
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.98
  tau: 0.02
  train_freq: 8
  gradient_steps: 4
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64])"
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_wrapper:
    - gymnasium.wrappers.RescaleAction:
        min_action: -1.0
        max_action: 1.0
  monitor_kwargs: "dict(info_keywords=('error',))"

Planar2PathTrack-v0:
  n_timesteps: 60000
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.98
  tau: 0.02
  train_freq: 8
  gradient_steps: 4
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64])"
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_wrapper:
    - gymnasium.wrappers.RescaleAction:
        min_action: -1.0
        max_action: 1.0
  monitor_kwargs: "dict(info_keywords=('error',))"

Planar4PathTrack-v0:
  n_timesteps: 60000
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.98
  tau: 0.02
  train_freq: 8
  gradient_steps: 4
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64])"
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_wrapper:
    - gymnasium.wrappers.RescaleAction:
        min_action: -1.0
        max_action: 1.0
  monitor_kwargs: "dict(info_keywords=('error',))"

Arm7PathTrack-v0:
  n_timesteps: 60000
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.98
  tau: 0.02
  train_freq: 8
  gradient_steps: 4
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64])"
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_wrapper:
    - gymnasium.wrappers.RescaleAction:
        min_action: -1.0
        max_action: 1.0
  monitor_kwargs: "dict(info_keywords=('error',))"

WireDiggerTrack-v0:
  n_timesteps: 60000
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.98
  tau: 0.02
  train_freq: 8
  gradient_steps: 4
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64])"
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_wrapper:
    - gymnasium.wrappers.RescaleAction:
        min_action: -1.0
        max_action: 1.0
  monitor_kwargs: "dict(info_keywords=('error',))"

WireDiggerDig-v0:
  n_timesteps: 60000
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.98
  tau: 0.02
  train_freq: 8
  gradient_steps: 4
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64])"
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_wrapper:
    - gymnasium.wrappers.RescaleAction:
        min_action: -1.0
        max_action: 1.0
  monitor_kwargs: "dict(info_keywords=('error',))"
