# PPO on the batched envs (fuzzy_envs.vector), rl-baselines3-zoo format (top-level keys = env ids).
# These entries are trained with the batched backend only (the zoo runs PyBullet envs, for which the
# ppo.yml entries are meant):
#   python scripts/train_suite.py PPO Planar2Track-v0 --seed 0 --print    # shows the full command:
#   python scripts/train.py --algo ppo --env Planar2Track-v0 --conf-file hyperparams/ppo_batched.yml \
#       --backend batched --seed 0 --env-kwargs control_dt:0.01 trajectory:random ...   (rl_suite.py)
# 1024 arms stepped as arrays, rollouts of 16 steps (16 384 transitions), minibatches of 4096, 10 epochs,
# 20 M env steps per model. DirectDrive2Track-v0: 20 M from scratch by the one suite command (1255-1305 s each,
# two at a time; held-out / paper RMS at the end 0.042, 0.040, 0.036 / 0.48, 0.45, 0.57 rad, where the earlier
# 10 M + continued models ended at 0.020, 0.060, 0.040 / 0.45, 0.52, 0.70). ScaraTrack-v0: 20 M from scratch by
# the suite command too (1399 / 1415 / 1268 s; held-out / paper at 4 kg 0.038, 0.020, 0.032 / 0.059, 0.0073, 0.045
# rad, the earlier 10 M + continued models 0.031, 0.025, 0.036 / 0.040, 0.024, 0.039); on PyBullet
# (scripts/score_conditions.py ScaraTrack-v0 SelfOrganizingFuzzy <new> <earlier>, PD = 1 [the 1 ms preset at
# 10 ms, before commit b86ed00 lowered PD's gains there], paper / nominal /
# payload 4 kg / plant / dist / random): s0 3.59 / 2.70 / 1.57 / 2.72 / 3.10 / 0.44 (earlier 2.88 / 2.14 / 1.08 /
# 1.87 / 2.28 / 0.36), s1 0.55 / 0.41 / 0.21 / 0.39 / 0.50 / 0.43 (1.86 / 1.36 / 0.72 / 1.30 / 1.54 / 0.51),
# s2 4.02 / 2.96 / 1.44 / 2.82 / 3.45 / 0.43 (3.65 / 2.78 / 1.16 / 2.61 / 2.96 / 0.44): seed 1 now beats PD in every
# condition, seeds 0 and 2 are worse than before. Planar2Track-v0: seeds 0 and 1 20 M from scratch by the suite
# command (2985 / 2853 s two at a time, 6.7-7.5 k steps/s that day; held-out / paper 0.0135, 0.0153 / 0.0255, 0.0131
# rad, where the earlier 10 M + continued models ended at 0.0134, 0.0151 / 0.0171, 0.0099; on PyBullet, quick
# conditions @10 ms, PD = 1, paper / nominal / payload / plant / dist / random: s0 0.47 / 0.54 / 0.53 / 0.57 / 0.58 /
# 0.40, was 0.54 / 0.52 / 0.40 / 0.52 / 0.52 / 0.41; s1 0.43 / 0.41 / 0.46 / 0.36 / 0.37 / 0.42, was 0.52 / 0.64 /
# 0.21 / 0.58 / 0.59 / 0.35); seed 2 20 M from scratch too (3184 s, 6.3 k steps/s beside another training;
# held-out / paper 0.0312 / 0.0210 rad, the 10 M + continued model 0.035 / 0.016; on PyBullet 0.31 / 0.27 / 0.24 /
# 0.29 / 0.26 / 0.86, was 0.33 / 0.32 / 0.29 / 0.30 / 0.24 / 0.78).
# Small sweep that chose gamma and the learning rate (Planar2Track-v0 with the
# suite's domain randomisation, 3 M steps, held-out RMS error [rad] on 16 held-out seeds; PD: 0.052):
#   A  gamma 0.98, lr 3e-4, 64x64, gSDE                         0.116   (1 M: 0.64)
#   B  as A with 256x256 nets, lr 1e-3                          stopped at 0.9 M: 3 k steps/s (5x slower)
#   C  gamma 0.95, lr 1e-3, 64x64, gSDE                         0.077   (1 M: 0.17)   <- chosen
#   D  n_steps 32, batch 8192, 5 epochs, lr 1e-3, 128x128, no gSDE    1.15 at 1 M (stopped)
#   E  as C with 5 epochs                                       0.37 at 1 M (stopped; only 6 % faster)
#   F  as C with gamma 0.9                                      0.074   (1 M: 0.18; paper ref 0.13 vs C 0.105)
# (`python scripts/train.py ... --n-timesteps 3000000 --curve-freq 1000000 --hyperparams <override>`.)

Planar2Track-v0: &ppo_batched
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

DirectDrive2Track-v0: *ppo_batched
ScaraTrack-v0: *ppo_batched

# Seed-000 path tracking (20 ms joint-increment actions, Cartesian error reward), trained on random straight
# lines (path: random_line), 20 M steps per model (this entry's n_timesteps), two trainings at a time on the 2 cores
# (models/evaluation/models.csv). Not swept: the tracking entries' settings with 256 arms. 2R: 4 M steps in
# 366-490 s, then continued to 20 M (train_suite.py --reopen); seed 0 retrained 20 M from scratch by the suite
# command, 4455 s (4.5 k steps/s), held-out / paper e_avg 0.0749 / 0.287 m where the 4 M + continued model ended at
# 0.0636 / 0.240. 4R: 20 M from scratch on the compiled servo in 3192-3750 s (5.3-6.3 k steps/s), held-out / paper
# e_avg 0.0175 / 0.445, 0.0676 / 0.790, 0.0278 / 0.147 m (the earlier 4 M models on the numpy servo, 720-974 s:
# 0.0566 / 0.250, 0.0520 / 0.861, 0.0729 / 0.298). 7-DOF: 20 M from scratch on the compiled servo, resumed once
# from a checkpoint, 4650-4853 s (4.1-4.3 k steps/s), held-out / paper 0.0825 / 0.723, 0.263 / 0.729, 0.0508 /
# 0.408 m (4 M on the numpy servo, 2000-2235 s: 0.115 / 0.684, 0.225 / 0.759, 0.192 / 0.751; seed 1's best
# held-out, 0.158, was at 11.5 M).
Planar2PathTrack-v0: &ppo_batched_path
  n_envs: 256
  n_timesteps: !!float 20e6
  policy: 'MlpPolicy'
  n_steps: 32
  batch_size: 2048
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

Planar4PathTrack-v0: *ppo_batched_path
Arm7PathTrack-v0: *ppo_batched_path
