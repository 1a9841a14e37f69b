# SAC hyperparameters keyed by env id, in the RL Zoo's format (rl_zoo3): read by
#   python -m rl_zoo3.train --algo sac --env ID --gym-packages quadgym \
#       -conf train/hyperparams/sac.yml
# (`quadgym train` runs PPO only). The env kwargs are the PPO entries' (ppo.yml) for the same
# id, so that both algorithms learn the same reward.

# The per-step env as the task of tracking the preset's optimum. Measured with
# these settings, seeds 0, 1 and 2 (150 k steps, 24-25 min each on one core; `quadgym
# baselines`, 10 seeded mean-action episodes per seed): 20 strides in 57 of 60 episodes, but
# every stride within 5 % of D' in all 10 episodes for 1 of 3 seeds at the Labrador and 0 of 3
# at the Dalmatian; cost of transport 1.6-1.75 (Labrador) and 3.7-4.5 (Dalmatian) times the
# optimum's. SAC keeps the gait but not yet the stride or the cost at this budget; PPO
# (ppo.yml) holds every stride at 1.05-1.5.
quadgym/QuadrupedTracking-Labrador-v0: &quadruped_tracking
  n_timesteps: 150000
  policy: MlpPolicy
  n_envs: 1
  env_kwargs:
    healthy_reward: 20.0
    speed_weight: 200.0
    cost_weight: 5.0
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  train_freq: 8
  gradient_steps: 8
  gamma: 0.99
  tau: 0.005
  ent_coef: auto_0.1
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-2.0)"

quadgym/QuadrupedTracking-Dalmatian-v0: *quadruped_tracking
