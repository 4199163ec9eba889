# SAC + HER on the goal-conditioned seed-000 reach variant (gym.make(<arm>Reach-v0, goal_conditioned=True):
# Dict(observation=[q, qd, ee_pos], achieved_goal=ee_pos, desired_goal=target)), batched backend only,
# rl-baselines3-zoo format:
#   python scripts/train_suite.py SAC-HER Planar2Reach-v0 --seed 0 --print      (see fuzzybench/rl_suite.py)
# Trained on random reachable targets (target: random); the seed's paper targets are never trained on.
# A goal-conditioned observation switches SAC to HerReplayBuffer (n_sampled_goal 4, "future"; see
# baselines/rl/training.py); no VecNormalize (a normalised reward would disagree with the relabelled
# goals' compute_reward). 64 arms stepped as arrays, 8 gradient steps of 512 samples per batched step.
# Budget: wall time, 12-18 min per model here with another training on the second core (400-460 env steps/s;
# models/evaluation/models.csv).
# Sweep aimed at settling (the shipped models stop 1.3-13 cm short of the target; the report's e_ss):
#   python scripts/sweep.py SAC-HER Planar2Reach-v0 --steps 150000 --trial A --trial B \
#       'normalize:dict(norm_obs=True,norm_reward=False)' --trial C gamma:0.98 --trial D target_entropy:-6 \
#       --trial E target_entropy:-12 --trial F "replay_buffer_kwargs:dict(n_sampled_goal=4,goal_selection_strategy='final')" \
#       --trial G "policy_kwargs:dict(net_arch=[256,256])"
# (logs/sweep/sac_her/Planar2Reach-v0/sweep.csv; training seed 0, 150 k steps, scored on the PyBullet env: 16 held-out
# random targets / the paper targets; e_avg and final error e_ss [m]):
#   A  this entry                                   e_avg 0.302 / 0.253   e_ss 0.047 / 0.043
#   B  observation normalisation (VecNormalize)     e_avg 0.289 / 0.248   e_ss 0.056 / 0.036
#   C  gamma 0.98                                   e_avg 0.305 / 0.275   e_ss 0.062 / 0.079
#   D  target entropy -6 (default -2)               e_avg 0.297 / 0.282   e_ss 0.060 / 0.073
#   E  target entropy -12                           e_avg 0.292 / 0.250   e_ss 0.047 / 0.034
#   F  HER goal strategy 'final'                    e_avg 0.291 / 0.257   e_ss 0.043 / 0.052
#   G  256x256 networks                             e_avg 0.278 / 0.228   e_ss 0.027 / 0.016   (937 s: 2.4x A's 385 s)
# None settles to the seed's 1 mm: B-F stay at 3-8 cm; G halves the final error (one training seed) at 2.4x the
# wall time, which would put a 300 k model at ~30 min here. The entry is kept (64x64) for the shipped seeds;
# G is the next thing to try with more machine time.

Planar2Reach-v0: &sac_her_batched
  n_envs: 64
  n_timesteps: !!float 5e5
  policy: 'MultiInputPolicy'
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
  env_wrapper:
    - gymnasium.wrappers.RescaleAction:
        min_action: -1.0
        max_action: 1.0

# The 4R and 7-DOF arms step slower (more joints, more gradient work per second of wall time): 300 k steps.
Planar4Reach-v0: &sac_her_batched_long_arms
  <<: *sac_her_batched
  n_timesteps: !!float 3e5
Arm7Reach-v0: *sac_her_batched_long_arms
