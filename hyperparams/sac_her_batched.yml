# SAC + HER on the goal-conditioned seed-000 reach variant (gym.make(<arm>Reach-v0, goal_conditioned=True):
# Dict(observation=[q, qd, ee_pos], achieved_goal=ee_pos, desired_goal=target)), batched backend only,
# rl-baselines3-zoo format:
#   python scripts/train_suite.py SAC-HER Planar2Reach-v0 --seed 0 --print      (see fuzzybench/rl_suite.py)
# Trained on random reachable targets (target: random); the seed's paper targets are never trained on.
# A goal-conditioned observation switches SAC to HerReplayBuffer (n_sampled_goal 4, "future"; see
# baselines/rl/training.py); no VecNormalize (a normalised reward would disagree with the relabelled
# goals' compute_reward). 64 arms stepped as arrays, 8 gradient steps of 512 samples per batched step.
# Budget: wall time, 12-18 min per model here with another training on the second core (400-460 env steps/s;
# models/evaluation/models.csv). Not swept.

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
